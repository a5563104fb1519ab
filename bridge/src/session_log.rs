//! The session log `out/session/vehicle.csv`: every JSBSim step of a
//! `bridge run` in the `vehicle.csv` format (`crate::trace`), so a ride is
//! scored afterwards with `bridge cue --input out/session/vehicle.csv`.
//!
//! Columns: the trace's own ([`VEHICLE_CSV_HEADER`], which `bridge cue`
//! reads), then the position (`lat_rad`, `lon_rad`, `h_sl_m`: what the
//! visual showed) and `flight` (how many resets came before the row). The
//! pilot's controls go after those ([`CONTROLS_COLUMNS_GO_HERE`]). `t_s` is
//! the session's flown time: it goes on across resets (JSBSim's own clock
//! starts again at each reset) and stands still while the flight is frozen,
//! so the trace is one increasing flight the resampler can read.

use crate::fdm::VehicleSample;
use crate::trace::VEHICLE_CSV_HEADER;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// The columns after the trace's own, before the controls.
pub const SESSION_EXTRA_HEADER: &str = "lat_rad,lon_rad,h_sl_m,flight";

/// Where the controls columns go: after [`SESSION_EXTRA_HEADER`], each row's
/// controls after its `flight` number (empty today).
pub const CONTROLS_COLUMNS_GO_HERE: &str = "";

/// Where the aircraft is, for the log (what the visual shows).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Position {
    /// Geodetic latitude, rad.
    pub lat_rad: f64,
    /// Longitude, rad.
    pub lon_rad: f64,
    /// Altitude above sea level, m.
    pub h_sl_m: f64,
}

/// Writes the session log, one row per JSBSim step (buffered).
pub struct SessionLog {
    out: BufWriter<File>,
    fmt: ryu::Buffer,
    line: Vec<u8>,
}

impl std::fmt::Debug for SessionLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SessionLog").finish_non_exhaustive()
    }
}

impl SessionLog {
    /// Creates `path` (and its folder) and writes the header.
    pub fn create(path: &Path) -> io::Result<Self> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(
            out,
            "{VEHICLE_CSV_HEADER},{SESSION_EXTRA_HEADER}{CONTROLS_COLUMNS_GO_HERE}"
        )?;
        Ok(Self {
            out,
            fmt: ryu::Buffer::new(),
            line: Vec::with_capacity(512),
        })
    }

    fn num(&mut self, v: f64) {
        if v.is_finite() {
            self.line
                .extend_from_slice(self.fmt.format_finite(v).as_bytes());
        } else {
            self.line.extend_from_slice(b"NaN");
        }
        self.line.push(b',');
    }

    /// Writes one row: `s` at session time `t_s`, at `pos`, in flight
    /// number `flight` (resets before it).
    pub fn row(
        &mut self,
        t_s: f64,
        s: &VehicleSample,
        pos: &Position,
        flight: u32,
    ) -> io::Result<()> {
        self.line.clear();
        self.num(t_s);
        let v: [f64; 14] = [
            s.specific_force_body[0],
            s.specific_force_body[1],
            s.specific_force_body[2],
            s.body_rates[0],
            s.body_rates[1],
            s.body_rates[2],
            s.body_accel[0],
            s.body_accel[1],
            s.body_accel[2],
            s.euler[0],
            s.euler[1],
            s.euler[2],
            s.vc_mps,
            s.h_agl_m,
        ];
        for x in v {
            self.num(x);
        }
        self.line
            .extend_from_slice(if s.weight_on_wheels { b"1," } else { b"0," });
        let mut b = itoa::Buffer::new();
        self.line.extend_from_slice(b.format(s.segment).as_bytes());
        self.line.push(b',');
        self.num(pos.lat_rad);
        self.num(pos.lon_rad);
        self.num(pos.h_sl_m);
        self.line.extend_from_slice(b.format(flight).as_bytes());
        // The controls columns go here.
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    /// Flushes the log.
    pub fn finish(mut self) -> io::Result<()> {
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_session_log_reads_back_as_a_trace() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("session").join("vehicle.csv");
        let mut log = SessionLog::create(&path).unwrap();
        let pos = Position {
            lat_rad: 0.6,
            lon_rad: -2.1,
            h_sl_m: 300.0,
        };
        for k in 0..3 {
            let s = VehicleSample {
                t_s: 0.01 * f64::from(k),
                specific_force_body: [0.1 * f64::from(k), 0.2, -9.81],
                euler: [0.01, 0.02, 1.5],
                weight_on_wheels: k == 2,
                segment: 1,
                ..VehicleSample::default()
            };
            log.row(10.0 + s.t_s, &s, &pos, 1).unwrap();
        }
        log.finish().unwrap();
        let rows = crate::trace::read_vehicle_csv(&path).unwrap();
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[1].t_s, 10.0 + 0.01);
        assert_eq!(rows[2].specific_force_body[0], 0.2);
        assert_eq!(rows[2].euler, [0.01, 0.02, 1.5]);
        assert!(rows[2].weight_on_wheels && !rows[0].weight_on_wheels);
        let text = std::fs::read_to_string(&path).unwrap();
        let header = text.lines().next().unwrap();
        assert!(header.ends_with(",segment,lat_rad,lon_rad,h_sl_m,flight"));
        assert!(text
            .lines()
            .nth(1)
            .unwrap()
            .ends_with(",1,0.6,-2.1,300.0,1"));
    }
}
