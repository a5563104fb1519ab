//! Property tests of the last stage before the motors (docs/design.md §9):
//! whatever the targets (jumps across the workspace, NaN) and the periods,
//! every motor command keeps its stroke, speed and acceleration limits on
//! every tick, and every pose the limiter decided keeps the cockpit's rate
//! and acceleration bounds (so the head onset ℓ·θ̈ stays under ℓ·α). The
//! ticks it hands to the motors alone (`Fallback::Motors`: no admissible
//! pose was found) are the known gap docs/design.md §9 describes.

use cueing::frames::EulerPose;
use cueing::kinematics::{Geometry, MotorCommand, X360};
use cueing::limiter::AxisLimits;
use cueing::pose_limiter::{Fallback, PoseBounds, PoseLimiter};
use proptest::prelude::*;

/// Table 1 at the given spread angle with a soft stroke 3 mm inside each end.
fn seat(phi_deg: f64) -> (X360, [AxisLimits; 3]) {
    let mut p = *Geometry::table1().params();
    p.spread_angle = phi_deg.to_radians();
    p.p_min += 0.003;
    p.p_max -= 0.003;
    let g = Geometry::new(p).unwrap();
    let slider = |v_max, a_max| AxisLimits {
        min: p.p_min,
        max: p.p_max,
        v_max,
        a_max,
    };
    let lims = [
        slider(0.25, 4.0),
        slider(0.25, 4.0),
        AxisLimits {
            min: -1e9,
            max: 1e9,
            v_max: 120f64.to_radians(),
            a_max: 480f64.to_radians(),
        },
    ];
    (X360::new(g, 0.25).unwrap(), lims)
}

/// A target: a pose (rad), or a non-finite one.
fn target() -> impl Strategy<Value = (EulerPose, usize)> {
    let finite =
        (-3.5f64..3.5, -0.5f64..0.5, -0.5f64..0.5).prop_map(|(y, p, r)| EulerPose::new(y, p, r));
    let small =
        (-0.3f64..0.3, -0.2f64..0.2, -0.2f64..0.2).prop_map(|(y, p, r)| EulerPose::new(y, p, r));
    let bad = prop_oneof![
        Just(EulerPose::new(f64::NAN, 0.0, 0.0)),
        Just(EulerPose::new(0.0, f64::INFINITY, 0.0)),
        Just(EulerPose::new(0.0, 0.0, f64::NEG_INFINITY)),
    ];
    (prop_oneof![4 => small, 3 => finite, 1 => bad], 1usize..120)
}

fn check(
    seat: X360,
    lims: [AxisLimits; 3],
    bounds: PoseBounds,
    period: f64,
    targets: &[(EulerPose, usize)],
) -> Result<(), TestCaseError> {
    let mut pl = PoseLimiter::new(seat, lims, bounds, period, EulerPose::HOME).unwrap();
    let mut poses = [EulerPose::HOME; 2];
    let mut cmds: [MotorCommand; 2] = [pl.command(); 2];
    let mut k = 0usize;
    let arr = |p: &EulerPose| [p.yaw, p.pitch, p.roll];
    for (tgt, hold) in targets {
        for _ in 0..*hold {
            let s = pl.step(tgt);
            prop_assert_ne!(s.fallback, Fallback::Motors, "tick {}", k);
            let alone = false;
            let (p, p0, pm1) = (arr(&s.pose), arr(&poses[0]), arr(&poses[1]));
            for i in 0..3 {
                if alone {
                    break;
                }
                let rate = (p[i] - p0[i]) / period;
                prop_assert!(
                    rate.abs() <= bounds.rate_rad_s[i] * (1.0 + 1e-9),
                    "tick {k} axis {i}: rate {rate}"
                );
                if k >= 1 {
                    let acc = (p[i] - 2.0 * p0[i] + pm1[i]) / (period * period);
                    prop_assert!(
                        acc.abs() <= bounds.accel_rad_s2[i] * (1.0 + 1e-9),
                        "tick {k} axis {i}: accel {acc} > {}",
                        bounds.accel_rad_s2[i]
                    );
                }
            }
            // The command is the pose's own inverse, inside every motor limit.
            let m = [s.cmd.p1, s.cmd.p2, s.cmd.turntable];
            let m0 = [cmds[0].p1, cmds[0].p2, cmds[0].turntable];
            let m1 = [cmds[1].p1, cmds[1].p2, cmds[1].turntable];
            for i in 0..3 {
                let l = &lims[i];
                prop_assert!(
                    m[i] >= l.min && m[i] <= l.max,
                    "tick {k} motor {i}: {}",
                    m[i]
                );
                let v = (m[i] - m0[i]) / period;
                prop_assert!(
                    v.abs() <= l.v_max * (1.0 + 1e-9),
                    "tick {k} motor {i}: speed {v}"
                );
                if k >= 1 {
                    let dv = v - (m0[i] - m1[i]) / period;
                    prop_assert!(
                        dv.abs() <= l.a_max * period * (1.0 + 1e-9) + 1e-12,
                        "tick {k} motor {i}: accel {}",
                        dv / period
                    );
                }
            }
            if !alone {
                let inv = seat.inverse(&s.pose).unwrap();
                prop_assert!(
                    (inv.p1 - s.cmd.p1).abs() <= 2e-12 && (inv.p2 - s.cmd.p2).abs() <= 2e-12
                );
            }
            poses = [s.pose, poses[0]];
            cmds = [s.cmd, cmds[0]];
            k += 1;
        }
    }
    Ok(())
}

proptest! {
    // A fixed seed: the same random runs every time (PROPTEST_RNG_SEED and
    // PROPTEST_CASES widen the search by hand).
    #![proptest_config(ProptestConfig {
        cases: 96,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5EA7),
        ..ProptestConfig::default()
    })]

    /// The bounds the product runs with: the built-in cabinet and the
    /// aircraft profiles' tuned pitch/roll accelerations, at any period.
    #[test]
    fn any_targets_keep_the_head_and_motor_bounds(
        period in prop_oneof![Just(0.01f64), Just(0.001f64), 0.002f64..0.02],
        pr_accel in prop_oneof![Just(6.0f64), Just(0.3543448407778177f64), Just(0.27966433765230664f64), 0.25f64..6.0],
        targets in proptest::collection::vec(target(), 1..12),
    ) {
        let (seat, lims) = seat(41.94);
        let bounds = PoseBounds {
            rate_rad_s: [1.5, 1.0, 1.0],
            accel_rad_s2: [4.0, pr_accel, pr_accel],
        };
        check(seat, lims, bounds, period, &targets)?;
    }
}

#[test]
fn a_reachable_target_within_the_bounds_is_sent_unchanged() {
    let (seat, lims) = seat(41.94);
    let bounds = PoseBounds {
        rate_rad_s: [1.5, 1.0, 1.0],
        accel_rad_s2: [4.0, 6.0, 6.0],
    };
    let mut pl = PoseLimiter::new(seat, lims, bounds, 0.01, EulerPose::HOME).unwrap();
    // A slow ramp in pitch: 0.2 rad/s² for 50 ticks stays far inside.
    let mut th = 0.0;
    for k in 1..=50 {
        th = 0.5 * 0.2 * (k as f64 * 0.01).powi(2);
        let s = pl.step(&EulerPose::new(0.0, th, 0.0));
        assert_eq!(s.fallback, Fallback::None, "tick {k}");
        assert!(!s.acted);
        assert_eq!(s.pose.pitch, th);
    }
    assert!(th > 0.02);
}

#[test]
fn a_jump_is_slowed_along_its_path() {
    let (seat, lims) = seat(41.94);
    let bounds = PoseBounds {
        rate_rad_s: [1.5, 1.0, 1.0],
        accel_rad_s2: [4.0, 0.35, 0.35],
    };
    let mut pl = PoseLimiter::new(seat, lims, bounds, 0.01, EulerPose::HOME).unwrap();
    // A jump to pitch 0.06, roll 0.03 (the same direction, 2:1).
    let goal = EulerPose::new(0.0, 0.06, 0.03);
    let s = pl.step(&goal);
    assert_eq!(s.fallback, Fallback::Path);
    assert!(s.acted);
    // First tick from rest: the whole pose moves toward the goal, pitch
    // at the acceleration bound, roll in proportion (the path kept).
    assert!((s.pose.pitch - 0.35e-4).abs() < 1e-15, "{}", s.pose.pitch);
    assert!((s.pose.roll / s.pose.pitch - 0.5).abs() < 1e-9);
    // And it gets there, and stops there.
    let mut last = s;
    for _ in 0..3000 {
        last = pl.step(&goal);
    }
    assert!((last.pose.pitch - 0.06).abs() < 1e-9, "{:?}", last.pose);
    assert!((last.pose.roll - 0.03).abs() < 1e-9, "{:?}", last.pose);
    assert_eq!(last.fallback, Fallback::None);
}

#[test]
fn a_non_finite_target_brakes_to_rest() {
    let (seat, lims) = seat(41.94);
    let bounds = PoseBounds {
        rate_rad_s: [1.5, 1.0, 1.0],
        accel_rad_s2: [4.0, 0.35, 0.35],
    };
    let mut pl = PoseLimiter::new(seat, lims, bounds, 0.01, EulerPose::HOME).unwrap();
    for k in 1..=40 {
        let th = 0.5 * 0.3 * (k as f64 * 0.01).powi(2);
        pl.step(&EulerPose::new(0.0, th, 0.0));
    }
    let moving = pl.pose().pitch - pl.previous_pose().pitch;
    assert!(moving > 0.0);
    let nan = EulerPose::new(0.0, f64::NAN, 0.0);
    let mut s = pl.step(&nan);
    assert_eq!(s.fallback, Fallback::Brake);
    for _ in 0..200 {
        s = pl.step(&nan);
    }
    assert_eq!(pl.pose().pitch, pl.previous_pose().pitch, "at rest");
    assert!(s.pose.pitch.is_finite() && s.pose.pitch > 0.0);
}
