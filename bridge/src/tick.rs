//! The control-tick record: one row per tick and algorithm of `ticks.csv`.
//!
//! `ticks.csv` is written in long form: one row per control tick **and per
//! algorithm**, ordered by tick, then algorithm (`roma` before `clwf` when
//! both run). Columns (platform frame P: x fwd, y left, z up; SI units,
//! the unit is in every name):
//!
//! | columns | meaning |
//! |---|---|
//! | `k`, `t_s`, `segment`, `algorithm` | tick index, time (s), flight segment, `roma`, `clwf`, `mpc` or `mpc-oracle` |
//! | `ax_ref_mps2 ay_ref_mps2 az_ref_mps2` | reference specific force at the head |
//! | `wx_ref_radps wy_ref_radps wz_ref_radps` | reference body angular velocity |
//! | `ax_demand_mps2 ay_demand_mps2` | scaled, high-passed onset demand `â_hp` |
//! | `ax_vehicle_hp_mps2 ay_vehicle_hp_mps2` | unscaled high-passed specific force |
//! | `yaw_rad pitch_rad roll_rad` | cockpit pose the cueing commands |
//! | `yaw_rate_radps pitch_rate_radps roll_rate_radps` | its Euler-angle rates |
//! | `b_yaw_rad b_pitch_rad b_roll_rad` | the raw classical command |
//! | `w_pitch w_roll` | ROMA weights (dimensionless) |
//! | `kkt_yaw kkt_pitch kkt_roll` | the active KKT case per axis |
//! | `p1_m p2_m turntable_rad` | motor coordinates sent (after the limiter) |
//! | `p1_counts p2_counts turntable_counts` | the same in motor counts |
//! | `sent_yaw_rad sent_pitch_rad sent_roll_rad` | pose the sent command produces |
//! | `ax_onset_mps2 ay_onset_mps2` | onset acceleration the sent motion delivers at the head |
//! | `limited ik_failed rejected` | limiter acted, no inverse kinematics, input rejected (0/1) |
//! | `supervisor_state` | the safety supervisor's state after the tick (`running`, …) |
//! | `supervisor_limited` | the supervisor changed the command: its limiter acted, or it was not running (0/1) |
//!
//! Compute times are not written (they differ run to run and would break
//! byte-identical traces); the report summarises them.

use crate::controller::TickOut;
use crate::servo::supervisor::SupervisorState;
use crate::trace::CsvRow;
use cueing::roma::KktCase;
use cueing::Algorithm;
use std::io::{self, Write};

/// One control tick of one algorithm, as the pipeline records it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickRecord {
    /// What the controller produced.
    pub out: TickOut,
    /// Flight segment (0 before the first segment event).
    pub segment: u32,
    /// Which algorithm.
    pub algorithm: Algorithm,
    /// Time the controller took for this tick, ns.
    pub compute_ns: u64,
    /// What the safety supervisor did with the command (docs/design.md §10).
    pub seat: SeatRecord,
}

/// The supervisor's part of one tick record (`ticks.csv`'s last columns).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SeatRecord {
    /// The supervisor's state after the tick.
    pub state: SupervisorState,
    /// The supervisor changed the controller's command: its limiter acted,
    /// or it was not running and sent its own.
    pub limited: bool,
}

/// The name of a supervisor state in files.
pub fn supervisor_state_name(s: SupervisorState) -> &'static str {
    match s {
        SupervisorState::Parked => "parked",
        SupervisorState::Engaging => "engaging",
        SupervisorState::Running => "running",
        SupervisorState::Washout => "washout",
        SupervisorState::Parking => "parking",
        SupervisorState::Fault => "fault",
        SupervisorState::Paused => "paused",
        SupervisorState::PausedNeutral => "paused-neutral",
    }
}

/// The header of `ticks.csv` (without the newline).
pub const TICKS_CSV_HEADER: &str = "k,t_s,segment,algorithm,\
ax_ref_mps2,ay_ref_mps2,az_ref_mps2,wx_ref_radps,wy_ref_radps,wz_ref_radps,\
ax_demand_mps2,ay_demand_mps2,ax_vehicle_hp_mps2,ay_vehicle_hp_mps2,\
yaw_rad,pitch_rad,roll_rad,yaw_rate_radps,pitch_rate_radps,roll_rate_radps,\
b_yaw_rad,b_pitch_rad,b_roll_rad,w_pitch,w_roll,kkt_yaw,kkt_pitch,kkt_roll,\
p1_m,p2_m,turntable_rad,p1_counts,p2_counts,turntable_counts,\
sent_yaw_rad,sent_pitch_rad,sent_roll_rad,ax_onset_mps2,ay_onset_mps2,\
limited,ik_failed,rejected,supervisor_state,supervisor_limited";

/// The name of an algorithm in files and reports.
pub fn algorithm_name(a: Algorithm) -> &'static str {
    match a {
        Algorithm::Roma => "roma",
        Algorithm::Clwf => "clwf",
        Algorithm::RomaAccel => "roma-accel",
        Algorithm::Mpc => "mpc",
        Algorithm::MpcOracle => "mpc-oracle",
    }
}

/// The name of a KKT case in files and reports.
pub fn kkt_name(c: KktCase) -> &'static str {
    match c {
        KktCase::Interior => "interior",
        KktCase::Position => "position",
        KktCase::Rate => "rate",
        KktCase::Acceleration => "acceleration",
        KktCase::Braking => "braking",
        KktCase::TargetBraking => "target_braking",
        KktCase::Recovery => "recovery",
    }
}

/// Writes tick records as CSV rows, without allocating per row (each row is
/// formatted in a [`CsvRow`] and written in one call).
pub struct TicksCsvWriter<W: Write> {
    out: W,
    row: CsvRow,
}

impl<W: Write> std::fmt::Debug for TicksCsvWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TicksCsvWriter").finish_non_exhaustive()
    }
}

impl<W: Write> TicksCsvWriter<W> {
    /// Starts `ticks.csv` on `out` and writes the header.
    pub fn new(mut out: W) -> io::Result<Self> {
        out.write_all(TICKS_CSV_HEADER.as_bytes())?;
        out.write_all(b"\n")?;
        Ok(Self {
            out,
            row: CsvRow::new(),
        })
    }

    /// Writes one row.
    pub fn write(&mut self, r: &TickRecord) -> io::Result<()> {
        let o = &r.out;
        let d = &o.cue.diag;
        let row = &mut self.row;
        row.int(o.k as i64);
        row.byte(b',');
        row.float(o.t_s);
        row.byte(b',');
        row.int(r.segment as i64);
        row.byte(b',');
        row.text(algorithm_name(r.algorithm).as_bytes());
        row.byte(b',');
        let p = o.cue.pose;
        let w = o.cue.rate;
        let s = o.sent_pose;
        for v in o
            .input
            .specific_force
            .iter()
            .chain(o.input.angular_velocity.iter())
            .chain(&d.onset_demand)
            .chain(&d.onset_unscaled)
            .chain(&[p.yaw, p.pitch, p.roll, w.yaw, w.pitch, w.roll])
            .chain(&d.classical_command)
            .chain(&[d.pitch.w, d.roll.w])
        {
            row.float(*v);
            row.byte(b',');
        }
        for c in [d.yaw.case, d.pitch.case, d.roll.case] {
            row.text(kkt_name(c).as_bytes());
            row.byte(b',');
        }
        for v in [o.cmd.p1, o.cmd.p2, o.cmd.turntable] {
            row.float(v);
            row.byte(b',');
        }
        for c in o.counts {
            row.int(c);
            row.byte(b',');
        }
        for v in [s.yaw, s.pitch, s.roll, o.onset_sent[0], o.onset_sent[1]] {
            row.float(v);
            row.byte(b',');
        }
        for flag in [o.limited, o.ik_failed, d.input_rejected] {
            row.text(if flag { b"1," } else { b"0," });
        }
        row.text(supervisor_state_name(r.seat.state).as_bytes());
        row.text(if r.seat.limited { b",1\n" } else { b",0\n" });
        row.write_to(&mut self.out)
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
    fn row_matches_header() {
        let mut w = TicksCsvWriter::new(Vec::new()).unwrap();
        w.write(&TickRecord {
            out: TickOut::default(),
            segment: 3,
            algorithm: Algorithm::Clwf,
            compute_ns: 5,
            seat: SeatRecord::default(),
        })
        .unwrap();
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let lines: Vec<_> = text.lines().collect();
        assert_eq!(lines[0].split(',').count(), lines[1].split(',').count());
        assert!(lines[1].starts_with("0,0.0,3,clwf,"), "{}", lines[1]);
    }
}
