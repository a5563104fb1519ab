//! The dissertation's qualitative results on synthetic inputs: CLWF gives no
//! onset cue on a rotation-only seat, ROMA does (bounded by the workspace),
//! the yaw washout returns home at the indifference rate (Figs. 35–36), and a
//! sustained push gives a sustained tilt.

mod common;

use common::*;
use cueing::frames::{MotionInput, G0};
use cueing::{Algorithm, CueingOutput};

/// Rest, then a surge/sway pulse train (the onset branch), then rest.
fn pulses(t: f64) -> Vec<MotionInput> {
    let n = |s: f64| (s / t).round() as usize;
    let mut v = vec![rest(); n(1.0)];
    for k in 0..4 {
        let a = if k % 2 == 0 { 2.0 } else { -2.0 };
        v.extend(std::iter::repeat_n(input(a, -a, 0.0, 0.0, 0.0), n(0.5)));
        v.extend(std::iter::repeat_n(rest(), n(1.5)));
    }
    v
}

/// Regression gain of delivered onset on the demand, `Σ d·r / Σ r²`.
fn onset_gain(out: &[CueingOutput], axis: usize) -> f64 {
    let (mut dr, mut rr) = (0.0, 0.0);
    for o in out {
        dr += o.onset_delivered[axis] * o.diag.onset_demand[axis];
        rr += o.diag.onset_demand[axis].powi(2);
    }
    dr / rr
}

#[test]
fn roma_delivers_onset_where_clwf_does_not() {
    for t in [0.01, 0.001] {
        let ws = seat();
        let inputs = pulses(t);
        let clwf = run_checked(&mut stage(Algorithm::Clwf, t), &ws, &inputs);
        let roma = run_checked(&mut stage(Algorithm::Roma, t), &ws, &inputs);
        for axis in 0..2 {
            let gc = onset_gain(&clwf, axis);
            let gr = onset_gain(&roma, axis);
            eprintln!("T={t} axis {axis}: onset gain CLWF {gc:.3}, ROMA {gr:.3}");
            // CLWF: no onset channel, at best tilt transients (which cue the
            // wrong way); ROMA follows a good part of the demand.
            assert!(gc < 0.05, "CLWF onset gain {gc}");
            assert!(gr > 0.3, "ROMA onset gain {gr}");
            // ROMA's onset is bounded by the acceleration bound.
            let l = 0.9;
            let amax = l * cueing::CueingParams::default()
                .limits
                .pitch_roll_accel_rad_s2;
            assert!(roma
                .iter()
                .all(|o| o.onset_delivered[axis].abs() <= amax * (1.0 + 1e-9)));
        }
        // Some ROMA steps were decided by the onset weight.
        assert!(roma.iter().any(|o| o.diag.pitch.w > 1.0));
    }
}

#[test]
fn sustained_push_gives_sustained_tilt() {
    for alg in [Algorithm::Clwf, Algorithm::Roma] {
        for t in [0.01, 0.001] {
            let ws = seat();
            let n = (60.0 / t) as usize;
            let mut inputs = vec![rest()];
            inputs.extend(std::iter::repeat_n(input(1.0, 0.8, 0.0, 0.0, 0.0), n));
            let out = run_checked(&mut stage(alg, t), &ws, &inputs);
            let last = out.last().unwrap();
            // Forward push: nose up (negative pitch) k_s·a/g; left push: left
            // side up... positive roll = k_s·a_y/g.
            assert!(
                (last.pose.pitch + 1.0 / G0).abs() < 1e-3,
                "{alg:?}: {:?}",
                last.pose
            );
            assert!(
                (last.pose.roll - 0.8 / G0).abs() < 1e-3,
                "{alg:?}: {:?}",
                last.pose
            );
            // And it stays: the last 10 s barely move.
            let ten = (10.0 / t) as usize;
            let early = out[out.len() - ten].pose;
            assert!((early.pitch - last.pose.pitch).abs() < 1e-3);
        }
    }
}

#[test]
fn yaw_washout_returns_home_at_indifference_rate() {
    for t in [0.01, 0.001] {
        let ws = seat();
        let n = |s: f64| (s / t).round() as usize;
        let mut inputs = vec![rest()];
        inputs.extend(std::iter::repeat_n(input(0.0, 0.0, 0.0, 0.0, 0.5), n(2.0)));
        inputs.extend(std::iter::repeat_n(rest(), n(60.0)));
        let mut cue = stage(Algorithm::Roma, t);
        let indiff = cue.params().washout.yaw_indifference_rad_s;
        let out = run_checked(&mut cue, &ws, &inputs);
        let peak = out.iter().map(|o| o.pose.yaw.abs()).fold(0.0, f64::max);
        assert!(peak > 0.1, "yaw peak {peak}");
        // While the YWF acts and the seat is not yet braking into home, the
        // seat turns back at exactly the indifference rate.
        let active: Vec<_> = out.iter().filter(|o| o.diag.ywf_active).collect();
        assert!(!active.is_empty());
        let at_rate = active
            .iter()
            .filter(|o| (o.rate.yaw.abs() - indiff).abs() < 1e-9 * indiff)
            .count();
        eprintln!(
            "T={t}: {at_rate} of {} YWF steps at the indifference rate",
            active.len()
        );
        assert!(at_rate * 10 >= active.len() * 8);
        // The YWF never speeds the seat up beyond the indifference rate (it
        // may take a few steps to slow down to it under the acceleration bound).
        for w in out.windows(2) {
            if w[1].diag.ywf_active {
                let lim = indiff.max(w[0].rate.yaw.abs());
                assert!(
                    w[1].rate.yaw.abs() <= lim * (1.0 + 1e-9),
                    "T={t}: {:?} {:?} then {:?} {:?} {:?}",
                    w[0].pose,
                    w[0].rate,
                    w[1].pose,
                    w[1].rate,
                    w[1].diag.yaw
                );
            }
        }
        // Home, exactly (the anti-hunting snap), and stays.
        assert!(out[out.len() - n(5.0)..].iter().all(|o| o.pose.yaw == 0.0));
    }
}
