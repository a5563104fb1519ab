//! `Controller` bookkeeping that the flight tests do not pin (found with
//! `cargo mutants`, see the mutation section of `docs/testing.md`): the onset
//! force of the sent motion recomputed from the sent poses, the tick count,
//! the planning stroke 1 mm inside the soft stroke, and the accessors.

use bridge::config::CabinetConfig;
use bridge::controller::{Controller, TickOut, PLAN_MARGIN_M};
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

/// Long one-sided surge and sway cues (m/s²), alone and combined, 3 s each:
/// each drives the tilt to the workspace edge and holds it there.
fn pushes(t: f64) -> MotionInput {
    const SEGS: [(f64, f64); 8] = [
        (6.0, 0.0),
        (-6.0, 0.0),
        (0.0, 6.0),
        (0.0, -6.0),
        (6.0, 6.0),
        (6.0, -6.0),
        (-6.0, 6.0),
        (-6.0, -6.0),
    ];
    let (fx, fy) = SEGS[(t / 3.0) as usize % SEGS.len()];
    MotionInput {
        specific_force: Vec3::new(fx, fy, G0),
        angular_velocity: Vec3::zeros(),
    }
}

/// ROMA plans on the soft stroke moved in by `PLAN_MARGIN_M` at each end,
/// so that what it plans stays inside the stroke the motors may use (the
/// module docs of `bridge::controller`): every planned pose's sliders lie
/// inside the soft stroke (seen: 0.2 mm inside at the top, 0.7 mm at the
/// bottom), and the planner uses its stroke (both ends are approached to
/// within twice the margin), so a planning stroke a margin wider at either
/// end shows.
#[test]
fn the_cueing_plans_inside_the_soft_stroke_and_uses_it() {
    let cab = cabinet();
    let soft = cab.soft_seat().unwrap();
    let lims = cab.axis_limits();
    let (lo, hi) = (lims[0].min, lims[0].max);
    let mut c = Controller::new(&cab, Algorithm::Roma).unwrap();
    let outs = run(&mut c, 2400, pushes);
    let mut seen = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
    for (k, o) in outs.iter().enumerate() {
        let m = soft.inverse(&o.cue.pose).unwrap();
        for (i, p) in [m.p1, m.p2].into_iter().enumerate() {
            assert!(
                p >= lo && p <= hi,
                "tick {k} slider {i}: planned {p} outside the soft stroke [{lo}, {hi}]"
            );
            seen[i] = [seen[i][0].min(p), seen[i][1].max(p)];
        }
    }
    // Over both sliders: the lowest and the highest planned position.
    let low = seen[0][0].min(seen[1][0]);
    let high = seen[0][1].max(seen[1][1]);
    assert!(
        low - lo < 2.0 * PLAN_MARGIN_M && hi - high < 2.0 * PLAN_MARGIN_M,
        "planned [{low}, {high}] of the soft stroke [{lo}, {hi}]: {seen:?}"
    );
}
