//! Pose-limiter behaviour the property tests do not pin (found with
//! `cargo mutants`, see the mutation section of `docs/testing.md`): the
//! accessors, exact motion at the pose bounds in both directions on every
//! axis, the bisection on a path when a motor binds first, and the ticks the
//! motors' limiters decide alone (docs/design.md §9).
use cueing::frames::EulerPose;
use cueing::kinematics::{Geometry, X360};
use cueing::limiter::AxisLimits;
use cueing::pose_limiter::{Fallback, PoseBounds, PoseLimiter};

fn seat() -> (X360, [AxisLimits; 3]) {
    let mut p = *Geometry::table1().params();
    p.spread_angle = 41.94f64.to_radians();
    p.p_min += 0.003;
    p.p_max -= 0.003;
    let g = Geometry::new(p).unwrap();
    let slider = AxisLimits {
        min: p.p_min,
        max: p.p_max,
        v_max: 0.25,
        a_max: 4.0,
    };
    let table = AxisLimits {
        min: -1e9,
        max: 1e9,
        v_max: 120f64.to_radians(),
        a_max: 480f64.to_radians(),
    };
    (X360::new(g, 0.25).unwrap(), [slider, slider, table])
}

/// A start whose command lies outside the motors' limits (the turntable's
/// lower stop above the start's turntable angle; the motors start clamped
/// into their stroke): no pose is admissible, the motors' limiters alone
/// decide ([`Fallback::Motors`], the pose reported is the forward kinematics
/// of the command sent), and the stopping plan then starts from the motion
/// actually sent: each axis's step shrinks by `α·T²` a tick to rest.
#[test]
fn the_motors_tick_reports_the_pose_sent_and_braking_continues_from_it() {
    let (x, mut lims) = seat();
    let start = EulerPose::new(0.5, 0.02, 0.01);
    let table = x.inverse(&start).unwrap().turntable;
    lims[2].min = table + 1.1e-3;
    let b = PoseBounds {
        rate_rad_s: [1.5, 1.0, 1.0],
        accel_rad_s2: [4.0, 6.0, 6.0],
    };
    let t = 0.01;
    let mut pl = PoseLimiter::new(x, lims, b, t, start).unwrap();
    assert_eq!(
        pl.command().turntable,
        lims[2].min,
        "clamped into the stroke"
    );
    let s = pl.step(&start);
    assert_eq!(s.fallback, Fallback::Motors);
    assert!(s.acted);
    assert_eq!(s.cmd.turntable, lims[2].min);
    let inv = x.inverse(&s.pose).unwrap();
    for (got, want) in [
        (inv.p1, s.cmd.p1),
        (inv.p2, s.cmd.p2),
        (inv.turntable, s.cmd.turntable),
    ] {
        assert!(
            (got - want).abs() < 1e-9,
            "pose {:?} is not the command {:?}",
            s.pose,
            s.cmd
        );
    }
    let (mut prev, mut step) = (arr(&s.pose), [0.0; 3]);
    for i in 0..3 {
        step[i] = prev[i] - arr(&start)[i];
    }
    assert!(step[0] > 1e-3, "the turntable moved the yaw: {step:?}");
    let nan = EulerPose::new(f64::NAN, 0.0, 0.0);
    for k in 1..=8 {
        let s = pl.step(&nan);
        assert_eq!(s.fallback, Fallback::Brake, "tick {k}");
        assert!(
            s.target_unreachable,
            "tick {k}: a NaN target has no inverse"
        );
        let p = arr(&s.pose);
        for i in 0..3 {
            let a = b.accel_rad_s2[i] * t * t;
            let want = step[i] - step[i].clamp(-a, a);
            assert!(
                (p[i] - prev[i] - want).abs() < 1e-12,
                "tick {k} axis {i}: step {} instead of {want}",
                p[i] - prev[i]
            );
            step[i] = want;
        }
        prev = p;
    }
    assert_eq!(step, [0.0; 3], "at rest");
}

/// Table 1 at 41.94° with the soft stroke 3 mm inside each end, the sliders
/// at `v_max` (m/s) and `a_max` (m/s²), the turntable free.
fn seat_with(v_max: f64, a_max: f64) -> (X360, [AxisLimits; 3]) {
    let (x, mut lims) = seat();
    for l in &mut lims[..2] {
        l.v_max = v_max;
        l.a_max = a_max;
    }
    (x, lims)
}

fn arr(p: &EulerPose) -> [f64; 3] {
    [p.yaw, p.pitch, p.roll]
}

#[test]
fn the_accessors_report_what_it_was_built_with() {
    let (x, lims) = seat();
    let b = PoseBounds {
        rate_rad_s: [1.5, 1.0, 0.8],
        accel_rad_s2: [4.0, 6.0, 5.0],
    };
    let start = EulerPose::new(0.4, 0.03, -0.02);
    let pl = PoseLimiter::new(x, lims, b, 0.004, start).unwrap();
    assert_eq!(pl.period(), 0.004);
    assert_eq!(pl.bounds(), &b);
    assert_eq!(pl.pose(), start);
    assert_eq!(pl.previous_pose(), start);
    let m = x.inverse(&start).unwrap();
    let c = pl.command();
    assert!(
        (c.p1 - m.p1).abs() < 1e-12 && (c.p2 - m.p2).abs() < 1e-12,
        "{c:?} vs {m:?}"
    );
    assert!((c.turntable - m.turntable).abs() < 1e-12, "{c:?} vs {m:?}");
}

/// A jump on one axis, either way, then back past the start to half the
/// jump the other side (so the path starts where the pose is not zero and
/// points back across it), with the sliders fast enough that only the pose
/// bounds bind: each leg's first tick from rest moves exactly `α·T²`, the
/// motion reaches the rate bound `ω` and never exceeds it or `α`, the other
/// axes never move, and each leg ends at its goal with the target sent
/// unchanged.
#[test]
fn a_jump_either_way_runs_at_exactly_the_pose_bounds() {
    let (x, lims) = seat_with(2.0, 60.0);
    let b = PoseBounds {
        rate_rad_s: [1.5, 1.0, 1.0],
        accel_rad_s2: [4.0, 20.0, 20.0],
    };
    let t = 0.01;
    // (axis, goal): yaw ±1 rad, pitch ±0.1 rad, roll ±0.1 rad.
    for (axis, goal) in [
        (0, 1.0),
        (0, -1.0),
        (1, 0.1),
        (1, -0.1),
        (2, 0.1),
        (2, -0.1),
    ] {
        let mut pl = PoseLimiter::new(x, lims, b, t, EulerPose::HOME).unwrap();
        let (w, a) = (b.rate_rad_s[axis], b.accel_rad_s2[axis]);
        let mut at = 0.0;
        for leg in [goal, -0.5 * goal] {
            let why = format!("axis {axis} goal {goal} leg to {leg}");
            let mut g = [0.0; 3];
            g[axis] = leg;
            let target = EulerPose::new(g[0], g[1], g[2]);
            let mut peak = 0.0f64;
            let mut last = pl.step(&target);
            let first = arr(&last.pose);
            let want = (leg - at).signum() * a * t * t;
            assert!(
                (first[axis] - at - want).abs() < 1e-11 * a * t * t,
                "{why}: first tick {first:?}, want a step of {want}"
            );
            let mut hist = [first, arr(&pl.previous_pose())];
            for k in 1..2000 {
                last = pl.step(&target);
                let p = arr(&last.pose);
                let rate = (p[axis] - hist[0][axis]) / t;
                let acc = (p[axis] - 2.0 * hist[0][axis] + hist[1][axis]) / (t * t);
                assert!(
                    rate.abs() <= w * (1.0 + 1e-9),
                    "{why} tick {k}: rate {rate}"
                );
                assert!(acc.abs() <= a * (1.0 + 1e-9), "{why} tick {k}: accel {acc}");
                for j in (0..3).filter(|&j| j != axis) {
                    assert_eq!(p[j], 0.0, "{why} tick {k}: axis {j} moved");
                }
                assert!(!last.target_unreachable, "{why} tick {k}");
                peak = peak.max(rate.abs());
                hist = [p, hist[0]];
            }
            assert!(peak >= w * (1.0 - 1e-9), "{why}: peak rate {peak} < {w}");
            assert!(
                (hist[0][axis] - leg).abs() < 1e-9,
                "{why}: ended at {:?}",
                hist[0]
            );
            assert_eq!(last.fallback, Fallback::None, "{why}");
            assert_eq!(hist[0], hist[1], "{why}: at rest");
            at = hist[0][axis];
        }
    }
}

/// A target that speeds up past the rate bound by less than the
/// acceleration window: cruising at 0.99 ω it is followed exactly; the
/// first target at 1.01 ω lies inside the acceleration window but outside
/// the rate window, and the pose is sent at exactly ω instead.
#[test]
fn a_target_faster_than_the_rate_bound_is_followed_at_the_bound() {
    let (x, lims) = seat_with(2.0, 60.0);
    let b = PoseBounds {
        rate_rad_s: [1.5, 1.0, 1.0],
        accel_rad_s2: [4.0, 20.0, 20.0],
    };
    let t = 0.01;
    for axis in 0..3 {
        let (w, a) = (b.rate_rad_s[axis], b.accel_rad_s2[axis]);
        let mut pl = PoseLimiter::new(x, lims, b, t, EulerPose::HOME).unwrap();
        // Speed up at half the acceleration bound to 0.99 ω, cruise 3 ticks.
        let (mut th, mut step) = (0.0, 0.0);
        let at = |th: f64| {
            let mut g = [0.0; 3];
            g[axis] = th;
            EulerPose::new(g[0], g[1], g[2])
        };
        let cruise = 0.99 * w * t;
        let mut cruised = 0;
        for k in 0..200 {
            step = (step + 0.5 * a * t * t).min(cruise);
            th += step;
            let s = pl.step(&at(th));
            assert_eq!(s.fallback, Fallback::None, "axis {axis} tick {k}");
            assert_eq!(arr(&s.pose)[axis], th, "axis {axis} tick {k}");
            if step == cruise {
                cruised += 1;
                if cruised == 3 {
                    break;
                }
            }
        }
        assert_eq!(cruised, 3, "axis {axis}: not cruising");
        let fast = th + 1.01 * w * t;
        assert!(
            (fast - (th + step)).abs() <= a * t * t,
            "inside the acceleration window"
        );
        let s = pl.step(&at(fast));
        assert!(s.acted, "axis {axis}");
        let rate = (arr(&s.pose)[axis] - th) / t;
        assert!(
            (rate - w).abs() <= 1e-9 * w,
            "axis {axis}: rate {rate} instead of {w}"
        );
    }
}

/// Sliders slower than the pose bounds: the first tick of a pitch jump from
/// rest is found by bisection on the path and moves the busiest slider by
/// its own `a_max·T²` (to the bisection's 2⁻¹⁴ of the path), not less.
#[test]
fn a_motor_limit_inside_the_pose_bounds_is_met_on_the_path() {
    let (x, lims) = seat_with(0.25, 0.5);
    let b = PoseBounds {
        rate_rad_s: [1.5, 1.0, 1.0],
        accel_rad_s2: [4.0, 20.0, 20.0],
    };
    let t = 0.01;
    for goal in [0.1, -0.1] {
        let mut pl = PoseLimiter::new(x, lims, b, t, EulerPose::HOME).unwrap();
        let c0 = pl.command();
        let s = pl.step(&EulerPose::new(0.0, goal, 0.0));
        assert_eq!(s.fallback, Fallback::Path, "goal {goal}");
        assert!(
            s.fraction > 0.0 && s.fraction < 1.0,
            "goal {goal}: {}",
            s.fraction
        );
        let moved = (s.cmd.p1 - c0.p1).abs().max((s.cmd.p2 - c0.p2).abs());
        let allowed = 0.5 * t * t;
        assert!(
            moved <= allowed * (1.0 + 1e-9),
            "goal {goal}: {moved} > {allowed}"
        );
        assert!(
            moved >= allowed * (1.0 - 1e-2),
            "goal {goal}: {moved} ≪ {allowed}"
        );
        assert!(s.pose.pitch * goal > 0.0, "goal {goal}: {:?}", s.pose);
    }
}

/// `target_unreachable` says whether the target itself has an inverse on
/// the seat: false for a reachable one, true for a finite pose beyond the
/// workspace (the pose sent is then a reachable one) and for a NaN.
#[test]
fn an_unreachable_target_is_flagged() {
    let (x, lims) = seat();
    let b = PoseBounds {
        rate_rad_s: [1.5, 1.0, 1.0],
        accel_rad_s2: [4.0, 6.0, 6.0],
    };
    let mut pl = PoseLimiter::new(x, lims, b, 0.01, EulerPose::HOME).unwrap();
    let near = EulerPose::new(0.0, 0.01, 0.0);
    let far = EulerPose::new(0.0, 1.2, 0.0);
    let nan = EulerPose::new(0.0, 0.0, f64::NAN);
    assert!(x.inverse(&near).is_ok() && x.inverse(&far).is_err());
    for (target, want) in [(near, false), (far, true), (nan, true), (near, false)] {
        let s = pl.step(&target);
        assert_eq!(s.target_unreachable, want, "{target:?}");
        assert!(x.inverse(&s.pose).is_ok(), "sent {:?}", s.pose);
    }
}
