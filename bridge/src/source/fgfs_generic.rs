//! The `fgfs-generic` source: one text line of our FlightGear generic
//! protocol (`flightgear/Protocol/xmotion.xml`, docs/design.md §12.2) per
//! datagram, to a vehicle sample.
//!
//! The line is `XM1,t,p,q,r,ax,ay,az,phi,theta,psi,vkt,agl,wow,frozen`:
//! the version tag, sim time (s), body rates (deg/s), specific force at the
//! pilot in body axes (ft/s²), roll, pitch, heading (deg), airspeed (kt),
//! altitude above ground (ft), weight on wheels and the freeze flag (0/1).
//! [`FIELDS`] lists the property behind each number, in order; a unit test
//! checks the protocol file against it.

use super::{units, DecodeError, Decoded};
use crate::fdm::VehicleSample;

/// The version tag that starts every line.
pub const TAG: &str = "XM1";

/// The longest line accepted, bytes.
pub const MAX_LEN: usize = 512;

/// The numbers of a line after the tag: name, FlightGear property, unit.
pub const FIELDS: [(&str, &str, &str); 14] = [
    ("t", "/sim/time/elapsed-sec", "s"),
    ("p", "/orientation/roll-rate-degps", "deg/s"),
    ("q", "/orientation/pitch-rate-degps", "deg/s"),
    ("r", "/orientation/yaw-rate-degps", "deg/s"),
    ("ax", "/accelerations/pilot/x-accel-fps_sec", "ft/s^2"),
    ("ay", "/accelerations/pilot/y-accel-fps_sec", "ft/s^2"),
    ("az", "/accelerations/pilot/z-accel-fps_sec", "ft/s^2"),
    ("phi", "/orientation/roll-deg", "deg"),
    ("theta", "/orientation/pitch-deg", "deg"),
    ("psi", "/orientation/heading-deg", "deg"),
    ("vkt", "/velocities/airspeed-kt", "kt"),
    ("agl", "/position/altitude-agl-ft", "ft"),
    ("wow", "/gear/gear/wow", "0/1"),
    ("frozen", "/sim/freeze/master", "0/1"),
];

const SOURCE: &str = "fgfs-generic";

/// Decodes one datagram (one line; a trailing newline is allowed).
pub fn decode(bytes: &[u8]) -> Result<Decoded, DecodeError> {
    let expected_fields = || format!("a line of {} comma-separated fields", FIELDS.len() + 1);
    if bytes.is_empty() || bytes.len() > MAX_LEN {
        return Err(DecodeError::Size {
            family: SOURCE,
            expected: format!("1 to {MAX_LEN} bytes ({})", expected_fields()),
            got: bytes.len(),
        });
    }
    let text = std::str::from_utf8(bytes).map_err(|_| DecodeError::Malformed {
        family: SOURCE,
        why: "not text (UTF-8)".into(),
    })?;
    let text = text.trim_end_matches(['\n', '\r']);
    let mut parts = text.split(',');
    let tag = parts.next().unwrap_or("");
    if tag != TAG {
        return Err(DecodeError::Version {
            family: SOURCE,
            expected: format!("the tag {TAG} first (flightgear/Protocol/xmotion.xml)"),
            got: format!("tag {:?}", tag.chars().take(16).collect::<String>()),
        });
    }
    let mut v = [0.0f64; FIELDS.len()];
    let mut n = 0;
    for part in parts {
        if n == FIELDS.len() {
            n += 1;
            break;
        }
        let x: f64 = part.trim().parse().map_err(|_| DecodeError::Malformed {
            family: SOURCE,
            why: format!(
                "field {} ({}, {}) is {:?}, not a number",
                n + 2,
                FIELDS[n].0,
                FIELDS[n].2,
                part.chars().take(24).collect::<String>()
            ),
        })?;
        if !x.is_finite() {
            return Err(DecodeError::Malformed {
                family: SOURCE,
                why: format!("field {} ({}) is not finite", n + 2, FIELDS[n].0),
            });
        }
        v[n] = x;
        n += 1;
    }
    if n != FIELDS.len() {
        return Err(DecodeError::Size {
            family: SOURCE,
            expected: expected_fields(),
            got: bytes.len(),
        });
    }
    let [t, p, q, r, ax, ay, az, phi, theta, psi, vkt, agl, wow, frozen] = v;
    Ok(Decoded {
        sim_t_s: Some(t),
        paused: frozen != 0.0,
        repeat: false,
        sample: VehicleSample {
            t_s: 0.0,
            specific_force_body: [units::ft(ax), units::ft(ay), units::ft(az)],
            body_rates: [units::deg(p), units::deg(q), units::deg(r)],
            body_accel: [0.0; 3],
            euler: [units::deg(phi), units::deg(theta), units::deg(psi)],
            vc_mps: units::kt(vkt),
            h_agl_m: units::ft(agl),
            weight_on_wheels: wow != 0.0,
            segment: 0,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINE: &[u8] = b"XM1,12.5000,1.00000,-2.00000,3.00000,1.50000,0.25000,-32.17400,10.0000,-5.0000,270.0000,95.000,1200.00,0,1\n";

    #[test]
    fn decodes_a_line_into_si_body_axes() {
        let d = decode(LINE).unwrap();
        assert_eq!(d.sim_t_s, Some(12.5));
        assert!(d.paused);
        let s = d.sample;
        assert!((s.body_rates[1] - (-2.0f64).to_radians()).abs() < 1e-15);
        assert!((s.specific_force_body[2] - (-32.174 * 0.3048)).abs() < 1e-12);
        assert!((s.euler[2] - 270f64.to_radians()).abs() < 1e-12);
        assert!((s.h_agl_m - 1200.0 * 0.3048).abs() < 1e-9);
        assert!(!s.weight_on_wheels);
    }

    #[test]
    fn refuses_other_tags_counts_and_numbers_naming_them() {
        let e = decode(b"XM2,1,2").unwrap_err().to_string();
        assert!(e.contains("XM1") && e.contains("XM2"), "{e}");
        let e = decode(b"XM1,1,2,3").unwrap_err().to_string();
        assert!(e.contains("15 comma-separated fields"), "{e}");
        let long = [LINE.strip_suffix(b"\n").unwrap(), b",7"].concat();
        assert!(decode(&long).is_err());
        let e = decode(b"XM1,1,2,x,4,5,6,7,8,9,10,11,12,0,0")
            .unwrap_err()
            .to_string();
        assert!(e.contains("field 4 (q, deg/s)"), "{e}");
        let e = decode(b"XM1,1,2,3,4,5,6,7,8,9,10,11,12,NaN,0")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not finite"), "{e}");
        assert!(decode(&[b'X'; 600]).is_err());
        assert!(decode(&[0xff, 0xfe]).is_err());
    }

    /// The shipped protocol file has the tag first and exactly [`FIELDS`],
    /// in order, as its chunks' properties.
    #[test]
    fn the_shipped_protocol_file_matches_the_decoder() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../flightgear/Protocol/xmotion.xml"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let chunks: Vec<_> = doc
            .descendants()
            .filter(|n| n.has_tag_name("chunk"))
            .collect();
        let child = |n: &roxmltree::Node, tag: &str| {
            n.children()
                .find(|c| c.has_tag_name(tag))
                .and_then(|c| c.text())
                .unwrap_or("")
                .to_string()
        };
        let nodes: Vec<String> = chunks.iter().map(|c| child(c, "node")).collect();
        let want: Vec<String> = FIELDS.iter().map(|f| f.1.to_string()).collect();
        assert_eq!(nodes, want);
        assert!(child(&chunks[0], "format").starts_with("XM1,"));
        let sep = doc
            .descendants()
            .find(|n| n.has_tag_name("var_separator"))
            .and_then(|n| n.text());
        assert_eq!(sep, Some(","));
    }
}
