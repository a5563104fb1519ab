//! `Controller` bookkeeping that the flight tests do not pin (found with
//! `cargo mutants`, see the mutation section of `docs/testing.md`): the onset
//! force of the sent motion recomputed from the sent poses, the tick count,
//! the planning stroke 1 mm inside the soft stroke, and the accessors.

use bridge::config::CabinetConfig;
use bridge::controller::{Controller, TickOut};
use cueing::frames::{EulerPose, MotionInput, Vec3, G0};
use cueing::Algorithm;

fn cabinet() -> CabinetConfig {
    let mut c = CabinetConfig::default();
    // Different heights for pitch and roll, so neither stands in for the other.
    c.cueing.head_height_pitch_m = 0.85;
    c.cueing.head_height_roll_m = 1.05;
    c
}

fn run(c: &mut Controller, n: usize, f: impl Fn(f64) -> MotionInput) -> Vec<TickOut> {
    let t = c.config().cueing.period_s;
    (0..n)
        .map(|k| {
            let t_s = k as f64 * t;
            c.tick(t_s, &f(t_s))
        })
        .collect()
}

/// A gusty manoeuvre: surge, sway and all three rates.
fn manoeuvre(t: f64) -> MotionInput {
    MotionInput {
        specific_force: Vec3::new(2.0 * (1.7 * t).sin(), -1.5 * (2.3 * t).cos(), G0),
        angular_velocity: Vec3::new(0.2 * (1.1 * t).sin(), 0.15 * (0.9 * t).cos(), 0.1),
    }
}

#[test]
fn the_onset_of_the_sent_motion_is_the_head_height_times_the_tilt_acceleration() {
    let cab = cabinet();
    let mut c = Controller::new(&cab, Algorithm::Roma).unwrap();
    let outs = run(&mut c, 600, manoeuvre);
    let t2 = cab.cueing.period_s * cab.cueing.period_s;
    let (lp, lr) = (
        cab.cueing.head_height_pitch_m,
        cab.cueing.head_height_roll_m,
    );
    assert_eq!(outs[0].onset_sent, [0.0; 2], "no history at the first tick");
    let mut moved = [0.0f64; 2];
    for k in 1..outs.len() {
        let prev2 = if k >= 2 {
            outs[k - 2].sent_pose
        } else {
            EulerPose::HOME
        };
        let (p0, p1, p2) = (prev2, outs[k - 1].sent_pose, outs[k].sent_pose);
        let pitch = lp * (p2.pitch - 2.0 * p1.pitch + p0.pitch) / t2;
        let roll = -lr * (p2.roll - 2.0 * p1.roll + p0.roll) / t2;
        let got = outs[k].onset_sent;
        assert!(
            (got[0] - pitch).abs() < 1e-9 && (got[1] - roll).abs() < 1e-9,
            "tick {k}: {got:?} vs [{pitch}, {roll}]"
        );
        moved[0] = moved[0].max(pitch.abs());
        moved[1] = moved[1].max(roll.abs());
    }
    // The check means something: both channels carried onset.
    assert!(moved[0] > 0.05 && moved[1] > 0.05, "{moved:?}");
}

#[test]
fn ticks_are_counted_and_stamped_as_given() {
    let mut c = Controller::new(&cabinet(), Algorithm::Clwf).unwrap();
    for k in 0..50u64 {
        let t_s = 100.0 + 0.37 * k as f64;
        let out = c.tick(t_s, &manoeuvre(t_s));
        assert_eq!(out.k, k);
        assert_eq!(out.t_s, t_s);
        assert_eq!(out.input, manoeuvre(t_s));
    }
}

#[test]
fn the_accessors_report_the_controller_built() {
    let cab = cabinet();
    for a in [Algorithm::Clwf, Algorithm::Roma, Algorithm::Mpc] {
        let c = Controller::new(&cab, a).unwrap();
        assert_eq!(c.algorithm(), a);
        assert_eq!(c.lookahead(), 0, "{a:?} is causal");
        assert_eq!(*c.config(), cab);
    }
    let c = Controller::new(&cab, Algorithm::MpcOracle).unwrap();
    assert_eq!(c.algorithm(), Algorithm::MpcOracle);
    assert!(
        c.lookahead() >= 2,
        "the oracle looks ahead over its horizon"
    );
}
