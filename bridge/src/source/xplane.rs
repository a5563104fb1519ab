//! The `xplane` source: X-Plane's UDP `DATA` packets to a vehicle sample
//! (docs/design.md §12.3).
//!
//! A packet is the 4 bytes `DATA`, one more byte (X-Plane's own use), then
//! one or more 36-byte records: a little-endian `i32` row index and eight
//! little-endian `f32` values. The rows used (enable them in X-Plane's Data
//! Output screen, "Network via UDP"), by their index in X-Plane 10, 11 and
//! 12:
//!
//! | row | what | values used | unit | needed |
//! |---|---|---|---|---|
//! | 16 | angular velocities | 0: Q, 1: P, 2: R (that order) | rad/s | yes |
//! | 4 | Mach, VVI, g-load | 4: normal, 5: axial, 6: side | g | yes |
//! | 17 | pitch, roll, headings | 0: pitch, 1: roll, 2: true heading | deg | no (attitude 0) |
//! | 1 | times | 1: total flight time | s | no (arrival time) |
//! | 3 | speeds | 0: indicated airspeed | kt | no (airspeed 0) |
//! | 20 | lat, lon, altitude | 3: altitude above ground | ft | no (0) |
//!
//! The g-loads become the specific force in body axes: `f = g0·[axial,
//! side, −normal]` (normal is +1 in level flight). A packet without rows 16
//! and 4 is refused naming them; the first packet without an optional row
//! says once which one is missing and what stands in ([`XPlaneDecoder::take_notes`]).

use super::{units, DecodeError, Decoded};
use crate::fdm::VehicleSample;

/// The header's first four bytes.
pub const HEADER: &[u8; 4] = b"DATA";
/// Header length (the tag and one byte), bytes.
pub const HEADER_LEN: usize = 5;
/// One record's length (an `i32` index and eight `f32`), bytes.
pub const RECORD_LEN: usize = 36;
/// The most records a packet may carry.
pub const MAX_RECORDS: usize = 64;

/// Row: times.
pub const ROW_TIMES: i32 = 1;
/// Row: speeds.
pub const ROW_SPEEDS: i32 = 3;
/// Row: Mach, VVI, g-loads.
pub const ROW_GLOADS: i32 = 4;
/// Row: angular velocities (Q, P, R).
pub const ROW_RATES: i32 = 16;
/// Row: pitch, roll, headings.
pub const ROW_ATTITUDE: i32 = 17;
/// Row: latitude, longitude, altitude.
pub const ROW_POSITION: i32 = 20;

const SOURCE: &str = "xplane";

/// The optional rows: index, what is used, and what stands in without it.
const OPTIONAL: [(i32, &str, &str); 4] = [
    (
        ROW_TIMES,
        "times (total flight time)",
        "samples are stamped on arrival, so a pause is not seen as such",
    ),
    (ROW_ATTITUDE, "pitch, roll, headings", "attitude reads 0"),
    (
        ROW_SPEEDS,
        "speeds (indicated airspeed)",
        "airspeed reads 0",
    ),
    (
        ROW_POSITION,
        "lat, lon, altitude (above ground)",
        "height above ground reads 0",
    ),
];

/// Decodes `DATA` packets and notes, once, the optional rows a stream lacks.
#[derive(Debug, Clone, Default)]
pub struct XPlaneDecoder {
    noted: bool,
    notes: Vec<String>,
}

/// One record: its row index and eight values.
pub type Record = (i32, [f32; 8]);

/// Builds a `DATA` packet from records (X-Plane's layout; for tests and
/// benchmarks).
pub fn encode(records: &[Record]) -> Vec<u8> {
    let mut b = Vec::with_capacity(HEADER_LEN + RECORD_LEN * records.len());
    b.extend_from_slice(HEADER);
    b.push(b'*');
    for (i, v) in records {
        b.extend_from_slice(&i.to_le_bytes());
        for x in v {
            b.extend_from_slice(&x.to_le_bytes());
        }
    }
    b
}

impl XPlaneDecoder {
    /// Decodes one datagram.
    pub fn decode(&mut self, bytes: &[u8]) -> Result<Decoded, DecodeError> {
        let n = bytes.len().saturating_sub(HEADER_LEN) / RECORD_LEN;
        if bytes.len() < HEADER_LEN + RECORD_LEN
            || (bytes.len() - HEADER_LEN) % RECORD_LEN != 0
            || n > MAX_RECORDS
        {
            return Err(DecodeError::Size {
                family: SOURCE,
                expected: format!(
                    "{HEADER_LEN} + 36·k bytes, k = 1..={MAX_RECORDS} (DATA header, 36-byte records)"
                ),
                got: bytes.len(),
            });
        }
        if &bytes[..4] != HEADER {
            return Err(DecodeError::Version {
                family: SOURCE,
                expected: "the header DATA".into(),
                got: format!("header {:?}", String::from_utf8_lossy(&bytes[..4])),
            });
        }
        let mut rows: [Option<[f32; 8]>; 2 + OPTIONAL.len()] = [None; 2 + OPTIONAL.len()];
        let slot = |i: i32| match i {
            ROW_RATES => Some(0),
            ROW_GLOADS => Some(1),
            ROW_TIMES => Some(2),
            ROW_ATTITUDE => Some(3),
            ROW_SPEEDS => Some(4),
            ROW_POSITION => Some(5),
            _ => None,
        };
        for r in bytes[HEADER_LEN..].chunks_exact(RECORD_LEN) {
            let index = i32::from_le_bytes([r[0], r[1], r[2], r[3]]);
            let Some(k) = slot(index) else { continue };
            let mut v = [0f32; 8];
            for (j, x) in v.iter_mut().enumerate() {
                let o = 4 + 4 * j;
                *x = f32::from_le_bytes([r[o], r[o + 1], r[o + 2], r[o + 3]]);
            }
            rows[k] = Some(v);
        }
        let missing: Vec<String> = [(ROW_RATES, "angular velocities"), (ROW_GLOADS, "g-loads")]
            .iter()
            .zip(&rows[..2])
            .filter(|(_, r)| r.is_none())
            .map(|((i, what), _)| format!("row {i} ({what})"))
            .collect();
        if !missing.is_empty() {
            return Err(DecodeError::Missing {
                family: SOURCE,
                why: format!(
                    "the packet lacks {}, which the cueing needs: enable {} in X-Plane's Data Output (Network via UDP)",
                    missing.join(" and "),
                    if missing.len() == 1 { "it" } else { "them" }
                ),
            });
        }
        if !self.noted {
            self.noted = true;
            for (i, (row, what, stand_in)) in OPTIONAL.iter().enumerate() {
                if rows[2 + i].is_none() {
                    self.notes.push(format!(
                        "xplane: row {row} ({what}) is not enabled: {stand_in}"
                    ));
                }
            }
        }
        let value = |k: usize, j: usize, name: &str| -> Result<f64, DecodeError> {
            let x = rows[k].map_or(0.0, |v| f64::from(v[j]));
            if x.is_finite() {
                Ok(x)
            } else {
                Err(DecodeError::Malformed {
                    family: SOURCE,
                    why: format!("{name} is not finite"),
                })
            }
        };
        let (q, p, r) = (
            value(0, 0, "row 16 Q")?,
            value(0, 1, "row 16 P")?,
            value(0, 2, "row 16 R")?,
        );
        let (normal, axial, side) = (
            value(1, 4, "row 4 normal g")?,
            value(1, 5, "row 4 axial g")?,
            value(1, 6, "row 4 side g")?,
        );
        let sim_t_s = match rows[2] {
            Some(_) => Some(value(2, 1, "row 1 total time")?),
            None => None,
        };
        Ok(Decoded {
            sim_t_s,
            paused: false,
            repeat: false,
            sample: VehicleSample {
                t_s: 0.0,
                specific_force_body: [units::g(axial), units::g(side), -units::g(normal)],
                body_rates: [p, q, r],
                body_accel: [0.0; 3],
                euler: [
                    units::deg(value(3, 1, "row 17 roll")?),
                    units::deg(value(3, 0, "row 17 pitch")?),
                    units::deg(value(3, 2, "row 17 heading")?),
                ],
                vc_mps: units::kt(value(4, 0, "row 3 airspeed")?),
                h_agl_m: units::ft(value(5, 3, "row 20 height above ground")?),
                weight_on_wheels: false,
                segment: 0,
            },
        })
    }

    /// The notes about missing optional rows, each returned once.
    pub fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_packet_without_rates_or_gloads_is_refused_naming_the_rows() {
        let mut d = XPlaneDecoder::default();
        let e = d
            .decode(&encode(&[(ROW_RATES, [0.0; 8])]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("row 4 (g-loads)") && !e.contains("row 16"),
            "{e}"
        );
        let e = d.decode(&encode(&[(3, [0.0; 8])])).unwrap_err().to_string();
        assert!(e.contains("row 16") && e.contains("row 4"), "{e}");
    }

    #[test]
    fn optional_rows_missing_are_noted_once() {
        let mut d = XPlaneDecoder::default();
        let b = encode(&[(ROW_RATES, [0.0; 8]), (ROW_GLOADS, [0.0; 8])]);
        let out = d.decode(&b).unwrap();
        assert_eq!(out.sim_t_s, None);
        let notes = d.take_notes();
        assert_eq!(notes.len(), 4, "{notes:?}");
        assert!(notes[0].contains("row 1"), "{notes:?}");
        d.decode(&b).unwrap();
        assert!(d.take_notes().is_empty());
    }

    #[test]
    fn bad_sizes_and_headers_are_refused() {
        let mut d = XPlaneDecoder::default();
        let good = encode(&[(ROW_RATES, [0.0; 8]), (ROW_GLOADS, [0.0; 8])]);
        for len in [0, 4, 5, 40, good.len() - 1] {
            let e = d.decode(&good[..len]).unwrap_err();
            assert!(matches!(e, DecodeError::Size { .. }), "{len}: {e}");
        }
        let mut bad = good.clone();
        bad[..4].copy_from_slice(b"DATB");
        assert!(matches!(
            d.decode(&bad).unwrap_err(),
            DecodeError::Version { .. }
        ));
    }
}
