//! Hard invariants of the cueing stage under random, adversarial and
//! extreme inputs: position, rate and acceleration bounds every step, the
//! seat can always brake before a position bound, no NaN leaves, the seat
//! returns home with zero input and stays there, and the CLWF tilt channel
//! respects the tilt-rate limit.

mod common;

use common::*;
use cueing::frames::MotionInput;
use cueing::{Algorithm, BoxWorkspace, Cueing, Interval};
use proptest::prelude::*;

/// One segment of an adversarial input: held for `len` steps.
#[derive(Debug, Clone)]
struct Segment {
    ax: f64,
    ay: f64,
    w: [f64; 3],
    len: usize,
}

fn segment() -> impl Strategy<Value = Segment> {
    let acc = prop_oneof![
        Just(0.0),
        -100.0..100.0f64,
        Just(100.0),
        Just(-100.0),
        -3.0..3.0f64
    ];
    let rate = prop_oneof![
        Just(0.0),
        -10.0..10.0f64,
        Just(10.0),
        Just(-10.0),
        -0.3..0.3f64
    ];
    (
        acc.clone(),
        acc,
        [rate.clone(), rate.clone(), rate],
        prop_oneof![1usize..3, 3usize..50, 200usize..800],
    )
        .prop_map(|(ax, ay, w, len)| Segment { ax, ay, w, len })
}

fn expand(segs: &[Segment]) -> Vec<MotionInput> {
    // Start from rest so the first segment is a real step.
    let mut v = vec![rest()];
    for s in segs {
        for _ in 0..s.len {
            v.push(input(s.ax, s.ay, s.w[0], s.w[1], s.w[2]));
        }
    }
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn bounds_hold_under_adversarial_inputs(
        segs in proptest::collection::vec(segment(), 1..12),
        roma in any::<bool>(),
        fast in any::<bool>(),
    ) {
        let alg = if roma { Algorithm::Roma } else { Algorithm::Clwf };
        let t = if fast { 0.001 } else { 0.01 };
        let mut cue = stage(alg, t);
        let ws = seat();
        let inputs = expand(&segs);
        let out = run_checked(&mut cue, &ws, &inputs);
        prop_assert_eq!(out.len(), inputs.len());
    }

    #[test]
    fn tilt_rate_never_exceeds_limit(
        segs in proptest::collection::vec(segment(), 1..8),
        fast in any::<bool>(),
    ) {
        let t = if fast { 0.001 } else { 0.01 };
        let mut cue = stage(Algorithm::Clwf, t);
        let lim = cue.params().tilt.rate_limit_rad_s * t;
        let ws = seat();
        let mut last = [0.0f64; 2];
        for u in expand(&segs) {
            let o = cue.step(&u, &ws);
            for (l, tilt) in last.iter_mut().zip(o.diag.tilt) {
                let d = tilt - *l;
                prop_assert!(d.abs() <= lim * (1.0 + 1e-12), "tilt rate {} > {}", d / t, lim / t);
                *l = tilt;
            }
        }
    }
}

#[test]
fn spikes_and_sustained_pushes_stay_inside() {
    for alg in [Algorithm::Roma, Algorithm::Clwf] {
        for t in [0.01, 0.001] {
            let mut cue = stage(alg, t);
            let ws = seat();
            let n = (20.0 / t) as usize;
            let mut inputs = Vec::new();
            for k in 0..n {
                // A one-tick spike every 0.5 s on top of a long push.
                let spike = if k % ((0.5 / t) as usize) == 0 {
                    100.0
                } else {
                    0.0
                };
                inputs.push(input(8.0 + spike, -6.0 - spike, 0.0, spike / 10.0, 0.5));
            }
            let out = run_checked(&mut cue, &ws, &inputs);
            // The push is sustained: the seat ends tilted nose up (negative
            // pitch), bounded by the workspace.
            let last = out.last().unwrap();
            assert!(
                last.pose.pitch < -0.05,
                "{alg:?} {t}: pitch {}",
                last.pose.pitch
            );
        }
    }
}

#[test]
fn zero_input_returns_home_and_stays() {
    for alg in [Algorithm::Roma, Algorithm::Clwf] {
        for t in [0.01, 0.001] {
            let mut cue = stage(alg, t);
            let ws = seat();
            let mut inputs = Vec::new();
            let n = |s: f64| (s / t) as usize;
            for _ in 0..n(4.0) {
                inputs.push(input(4.0, 3.0, 0.4, -0.3, 0.6));
            }
            for _ in 0..n(1.0) {
                inputs.push(input(-30.0, 20.0, 0.0, 2.0, -2.0));
            }
            for _ in 0..n(120.0) {
                inputs.push(rest());
            }
            let out = run_checked(&mut cue, &ws, &inputs);
            let tail = &out[out.len() - n(20.0)..];
            let mut prev = tail[0].pose;
            for o in tail {
                for (x, px) in [
                    (o.pose.yaw, prev.yaw),
                    (o.pose.pitch, prev.pitch),
                    (o.pose.roll, prev.roll),
                ] {
                    assert!(x.abs() < 1e-6, "{alg:?} T={t}: not home: {:?}", o.pose);
                    // No hunting: never crosses home back and forth.
                    assert!(x * px >= 0.0, "{alg:?} T={t}: crossed home");
                }
                prev = o.pose;
            }
            // After the last 10 s the yaw is exactly home (anti-hunting snap).
            if alg == Algorithm::Roma {
                assert_eq!(out.last().unwrap().pose.yaw, 0.0);
            }
        }
    }
}

#[test]
fn non_finite_input_is_rejected_and_decays_home() {
    let t = 0.01;
    let mut cue = stage(Algorithm::Roma, t);
    let ws = seat();
    let mut chk = Checker::new(*cue.params(), ws);
    // Start at rest (the filters start in steady state on the first sample).
    chk.check(&cue.step(&rest(), &ws));
    for _ in 0..150 {
        let o = cue.step(&input(2.0, 2.0, 0.0, 0.0, 0.3), &ws);
        chk.check(&o);
    }
    let before = cue.pose();
    assert!(before.pitch.abs() > 0.01 && before.yaw.abs() > 0.01);
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    for k in 0..3000 {
        let mut u = input(2.0, 2.0, 0.0, 0.0, 0.3);
        match k % 3 {
            0 => u.specific_force.x = bad[k % 3],
            1 => u.angular_velocity.z = bad[k % 3],
            _ => u.specific_force.z = bad[k % 3],
        }
        let o = cue.step(&u, &ws);
        chk.check(&o);
        assert!(o.diag.input_rejected);
        assert!(o.diag.onset_demand.iter().all(|v| v.is_finite()));
    }
    let after = cue.pose();
    assert!(
        after.pitch.abs() < 1e-9 && after.roll.abs() < 1e-9,
        "{after:?}"
    );
    assert!(after.yaw.abs() < 1e-9, "{after:?}");
    // Good input again: no rejection reported.
    let o = cue.step(&rest(), &ws);
    assert!(!o.diag.input_rejected);
}

/// A workspace whose pitch bound can be changed between steps.
struct Shrinking {
    pitch: std::cell::Cell<f64>,
}

impl cueing::Workspace for Shrinking {
    fn pitch_interval(&self, _yaw: f64, _roll: f64) -> Interval {
        let p = self.pitch.get();
        Interval::new(-p, p)
    }
    fn roll_interval(&self, _yaw: f64, _pitch: f64) -> Interval {
        Interval::symmetric(0.2)
    }
    fn yaw_interval(&self) -> Interval {
        Interval::EVERYTHING
    }
}

#[test]
fn pose_left_outside_moves_back_at_allowed_rate() {
    for alg in [Algorithm::Roma, Algorithm::Clwf] {
        let t = 0.01;
        let mut cue = stage(alg, t);
        let p = *cue.params();
        let ws = Shrinking {
            pitch: std::cell::Cell::new(0.3),
        };
        // Sustained push: nose-up tilt toward -0.3.
        for _ in 0..3000 {
            cue.step(&input(5.0, 0.0, 0.0, 0.0, 0.0), &ws);
        }
        let start = cue.pose().pitch;
        assert!(start < -0.2, "{start}");
        // The bound shrinks to ±0.05 (empty intersection with the rate window)
        // and then becomes inverted (empty) for a while.
        ws.pitch.set(0.05);
        let a = p.limits.pitch_roll_accel_rad_s2 * t * t;
        let r = p.limits.pitch_roll_rate_rad_s * t;
        let (mut th1, mut th0) = (start, start);
        let mut saw_recovery = false;
        for k in 0..2000 {
            if k == 10 {
                ws.pitch.set(-0.01); // [0.01, -0.01]: inverted
            }
            if k == 30 {
                ws.pitch.set(0.05);
            }
            let o = cue.step(&input(5.0, 0.0, 0.0, 0.0, 0.0), &ws);
            let x = o.pose.pitch;
            saw_recovery |= o.diag.pitch.case == cueing::roma::KktCase::Recovery;
            assert!((x - th1).abs() <= r * (1.0 + 1e-9), "rate exceeded at {k}");
            assert!(
                (x - 2.0 * th1 + th0).abs() <= a * (1.0 + 1e-9),
                "accel exceeded at {k}"
            );
            // Never moves away from the feasible set while outside.
            if th1 < -0.05 {
                assert!(x >= th1 - 1e-15, "moved outward at {k}");
            }
            th0 = th1;
            th1 = x;
        }
        assert!(saw_recovery, "{alg:?}");
        assert!(th1 >= -0.05 - 1e-12, "{alg:?} still outside: {th1}");
    }
}

#[test]
fn ws_with_nan_interval_never_emits_nan() {
    struct Broken;
    impl cueing::Workspace for Broken {
        fn pitch_interval(&self, _: f64, _: f64) -> Interval {
            Interval::new(f64::NAN, 0.1)
        }
        fn roll_interval(&self, _: f64, _: f64) -> Interval {
            Interval::new(0.1, f64::NAN)
        }
        fn yaw_interval(&self) -> Interval {
            Interval::new(f64::NAN, f64::NAN)
        }
        fn rate_limits(&self, _: &cueing::EulerPose) -> [f64; 2] {
            [f64::NAN, f64::NAN]
        }
    }
    let mut cue = stage(Algorithm::Roma, 0.01);
    for _ in 0..500 {
        let o = cue.step(&input(5.0, 5.0, 1.0, 1.0, 1.0), &Broken);
        assert!(o.pose.is_finite());
        assert!(o.onset_delivered.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn box_and_reference_agree_on_home() {
    // Steady-state start: a flight that starts in a sustained condition does
    // not kick the seat on the first tick.
    let ws: BoxWorkspace = seat();
    let mut cue: Cueing = stage(Algorithm::Roma, 0.01);
    let o = cue.step(&input(3.0, -2.0, 0.2, 0.1, 0.3), &ws);
    assert_eq!(o.diag.onset_demand, [0.0, 0.0]);
    // Only the tilt moves, at its rate limit.
    let tilt_step = cue.params().tilt.rate_limit_rad_s * 0.01;
    assert!(o.pose.pitch.abs() <= tilt_step * (1.0 + 1e-12));
    assert!(o.pose.roll.abs() <= tilt_step * (1.0 + 1e-12));
    assert!(o.pose.yaw.abs() <= 1e-15);
}
