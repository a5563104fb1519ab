//! The vehicle trace: one CSV row per JSBSim step.
//!
//! Columns (body axes, SI units; the unit is in every name):
//!
//! | column | meaning |
//! |---|---|
//! | `t_s` | simulation time, s |
//! | `fx_mps2`, `fy_mps2`, `fz_mps2` | specific force at the pilot's eye point, body axes (x fwd, y right, z down), m/s² |
//! | `p_radps`, `q_radps`, `r_radps` | body rates, rad/s |
//! | `pdot_radps2`, `qdot_radps2`, `rdot_radps2` | body angular accelerations, rad/s² |
//! | `phi_rad`, `theta_rad`, `psi_rad` | Euler angles (roll, pitch, heading), rad |
//! | `vc_mps` | calibrated airspeed, m/s |
//! | `h_agl_m` | altitude above ground, m |
//! | `wow` | weight on wheels, 0 or 1 |
//! | `segment` | flight segment number (the script's `bridge/segment`) |
//!
//! Numbers are written in their shortest round-trip form, so a trace read
//! back gives the very same `f64`s.

use crate::fdm::VehicleSample;
use std::io::{self, Write};

/// The header line of `vehicle.csv` (without the newline).
pub const VEHICLE_CSV_HEADER: &str = "t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps,r_radps,\
pdot_radps2,qdot_radps2,rdot_radps2,phi_rad,theta_rad,psi_rad,vc_mps,h_agl_m,wow,segment";

/// Writes vehicle samples as CSV rows, without allocating per row.
pub struct VehicleCsvWriter<W: Write> {
    out: W,
    fmt: ryu::Buffer,
}

impl<W: Write> std::fmt::Debug for VehicleCsvWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VehicleCsvWriter").finish_non_exhaustive()
    }
}

impl<W: Write> VehicleCsvWriter<W> {
    /// Starts a trace on `out` and writes the header.
    pub fn new(mut out: W) -> io::Result<Self> {
        out.write_all(VEHICLE_CSV_HEADER.as_bytes())?;
        out.write_all(b"\n")?;
        Ok(Self {
            out,
            fmt: ryu::Buffer::new(),
        })
    }

    fn num(&mut self, v: f64, sep: u8) -> io::Result<()> {
        if v.is_finite() {
            self.out.write_all(self.fmt.format_finite(v).as_bytes())?;
        } else {
            // Non-finite values are written as such (NaN, inf, -inf) so a
            // reader can reject the row and name it.
            let s: &[u8] = if v.is_nan() {
                b"NaN"
            } else if v > 0.0 {
                b"inf"
            } else {
                b"-inf"
            };
            self.out.write_all(s)?;
        }
        self.out.write_all(&[sep])
    }

    /// Writes one row.
    pub fn write(&mut self, s: &VehicleSample) -> io::Result<()> {
        self.num(s.t_s, b',')?;
        for v in s
            .specific_force_body
            .iter()
            .chain(&s.body_rates)
            .chain(&s.body_accel)
            .chain(&s.euler)
        {
            self.num(*v, b',')?;
        }
        self.num(s.vc_mps, b',')?;
        self.num(s.h_agl_m, b',')?;
        self.out
            .write_all(if s.weight_on_wheels { b"1," } else { b"0," })?;
        let mut b = itoa::Buffer::new();
        self.out.write_all(b.format(s.segment).as_bytes())?;
        self.out.write_all(b"\n")
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_row_have_the_same_column_count() {
        let mut w = VehicleCsvWriter::new(Vec::new()).unwrap();
        let s = VehicleSample {
            t_s: 0.5,
            specific_force_body: [0.1, -0.2, -9.81],
            weight_on_wheels: true,
            ..Default::default()
        };
        w.write(&s).unwrap();
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].split(',').count(), lines[1].split(',').count());
        assert!(lines[1].starts_with("0.5,0.1,-0.2,-9.81,"), "{}", lines[1]);
        assert!(lines[1].ends_with(",1,0"));
    }
}
