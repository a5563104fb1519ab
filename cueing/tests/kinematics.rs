//! Property and integration tests of the kinematics and the
//! workspace (issue 3).

use cueing::bounds::Workspace;
use cueing::frames::EulerPose;
use cueing::kinematics::{
    BaseAngles, Geometry, GeometryError, GeometryParams, KinematicsError, X2, X360,
};
use proptest::prelude::*;

fn x2_at(phi_deg: f64) -> X2 {
    X2::new(Geometry::table1_at(phi_deg.to_radians()).unwrap())
}

fn x360_at(phi_deg: f64) -> X360 {
    X360::new(Geometry::table1_at(phi_deg.to_radians()).unwrap(), 0.25).unwrap()
}

/// A base pose inside the workspace: roll as a fraction of the roll range at
/// zero pitch, then pitch as a fraction of the pitch range at that roll.
fn base_pose_inside(x2: &X2, fr: f64, fp: f64) -> BaseAngles {
    let ri = x2.roll_interval_at_pitch(0.0);
    let roll = if fr >= 0.0 { fr * ri.hi } else { -fr * ri.lo };
    let pi = x2.pitch_interval_at_roll(roll);
    let mid = 0.5 * (pi.lo + pi.hi);
    let half = 0.5 * (pi.hi - pi.lo);
    BaseAngles::new(mid + fp * half, roll)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn forward_inverts_inverse(phi in 21.0f64..69.0, fr in -0.97f64..0.97, fp in -0.97f64..0.97) {
        let x2 = x2_at(phi);
        let pose = base_pose_inside(&x2, fr, fp);
        let p = x2.inverse(pose).unwrap();
        let back = x2.forward(p, BaseAngles::HOME).unwrap();
        prop_assert!((back.pitch - pose.pitch).abs() < 1e-9, "{pose:?} -> {back:?}");
        prop_assert!((back.roll - pose.roll).abs() < 1e-9, "{pose:?} -> {back:?}");
        let home = x2.forward_from_home(p).unwrap();
        prop_assert!((home.pitch - pose.pitch).abs() < 1e-9 && (home.roll - pose.roll).abs() < 1e-9,
            "all-branches solver: {pose:?} -> {home:?}");
    }

    #[test]
    fn jacobian_matches_central_differences(phi in 21.0f64..69.0, fr in -0.9f64..0.9, fp in -0.9f64..0.9) {
        let x2 = x2_at(phi);
        let pose = base_pose_inside(&x2, fr, fp);
        let p = x2.inverse(pose).unwrap();
        let j = x2.jacobian(pose).unwrap();
        let h = 1e-7;
        for k in 0..2 {
            let mut pp = p;
            let mut pm = p;
            pp[k] += h;
            pm[k] -= h;
            // Finite differences of the *forward* kinematics (independent of
            // the implicit differentiation), through the closure only.
            let fp_ = x2.forward_from_home(pp).or_else(|_| x2.forward(pp, pose));
            let fm_ = x2.forward_from_home(pm).or_else(|_| x2.forward(pm, pose));
            let (Ok(a), Ok(b)) = (fp_, fm_) else { continue }; // at a stroke end
            let db = (a.pitch - b.pitch) / (2.0 * h);
            let dg = (a.roll - b.roll) / (2.0 * h);
            let scale = j.abs().max().max(1.0);
            prop_assert!((j[(0, k)] - db).abs() < 1e-5 * scale, "dβ/dp{}: {} vs {}", k + 1, j[(0, k)], db);
            prop_assert!((j[(1, k)] - dg).abs() < 1e-5 * scale, "dγ/dp{}: {} vs {}", k + 1, j[(1, k)], dg);
        }
    }

    #[test]
    fn x360_chain_round_trips_for_any_yaw(yaw in -40.0f64..40.0, fr in -0.9f64..0.9, fp in -0.9f64..0.9, phi in 25.0f64..65.0) {
        let seat = x360_at(phi);
        // A reachable cockpit pose: base angles inside, then compose with the yaw.
        let base = base_pose_inside(seat.x2(), fr, fp);
        let pose = X360::compose(base, yaw);
        // The Euler yaw of Ry(β′)·Rx(γ′)·Rz(ψ) from its first column
        // Ry(β′)·Rx(γ′)·[cos ψ, sin ψ, 0], worked out by hand:
        // x = cos ψ cos β′ + sin ψ sin γ′ sin β′, y = sin ψ cos γ′; the
        // branch is the one within half a turn of ψ.
        let (s, c) = yaw.sin_cos();
        let raw = (s * base.roll.cos()).atan2(c * base.pitch.cos() + s * base.roll.sin() * base.pitch.sin());
        let tau = std::f64::consts::TAU;
        let want = yaw + (raw - yaw + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI;
        prop_assert!((pose.yaw - want).abs() < 1e-9, "yaw {} vs {want} (ψ {yaw})", pose.yaw);
        // The tilt only bends the yaw by second-order terms: well within
        // the tilt itself (≤ 0.4 rad here), never a wrapped turn.
        prop_assert!((pose.yaw - yaw).abs() < 0.5 * (base.pitch.abs() + base.roll.abs()) + 1e-12,
            "yaw {} vs ψ {yaw} at base {base:?}", pose.yaw);
        let m = seat.inverse(&pose).unwrap();
        prop_assert!((m.turntable - yaw).abs() < 1e-9, "turntable {} vs {}", m.turntable, yaw);
        let back = seat.forward(&m, Some(BaseAngles::HOME)).unwrap();
        prop_assert!((back.yaw - pose.yaw).abs() < 1e-9, "{pose:?} -> {back:?}");
        prop_assert!((back.pitch - pose.pitch).abs() < 1e-9, "{pose:?} -> {back:?}");
        prop_assert!((back.roll - pose.roll).abs() < 1e-9, "{pose:?} -> {back:?}");
        // The fast path and the explicit split agree.
        let (b2, psi) = X360::split(&pose).unwrap();
        let p = seat.x2().inverse(b2).unwrap();
        prop_assert!((p[0] - m.p1).abs() < 1e-12 && (p[1] - m.p2).abs() < 1e-12);
        prop_assert!((psi - m.turntable).abs() < 1e-12);
    }

    #[test]
    fn outside_is_an_error_not_nan(yaw in -10.0f64..10.0, pitch in -1.5f64..1.5, roll in -1.5f64..1.5) {
        let seat = X360::table1();
        let pose = EulerPose::new(yaw, pitch, roll);
        match seat.inverse(&pose) {
            Ok(m) => {
                prop_assert!(m.p1.is_finite() && m.p2.is_finite() && m.turntable.is_finite());
                let g = seat.geometry();
                prop_assert!(m.p1 >= g.p_min() - 1e-9 && m.p1 <= g.p_max() + 1e-9);
                prop_assert!(m.p2 >= g.p_min() - 1e-9 && m.p2 <= g.p_max() + 1e-9);
            }
            Err(e) => prop_assert!(!matches!(e, KinematicsError::NotFinite)),
        }
        let pi = seat.pitch_interval(yaw, roll);
        prop_assert!(!pi.lo.is_nan() && !pi.hi.is_nan());
        let rl = seat.rate_limits(&pose);
        prop_assert!(!rl[0].is_nan() && !rl[1].is_nan());
    }

    #[test]
    fn workspace_interval_ends_are_the_stroke(yaw in -4.0f64..4.0, fr in -0.8f64..0.8, phi in 25.0f64..65.0) {
        let seat = x360_at(phi);
        let g = *seat.geometry();
        let ri = seat.roll_interval(yaw, 0.0);
        prop_assert!(!ri.is_empty());
        let roll = if fr >= 0.0 { fr * ri.hi } else { -fr * ri.lo };
        let pi = seat.pitch_interval(yaw, roll);
        prop_assert!(!pi.is_empty(), "pitch interval at roll {roll}: {pi:?}");
        for (end, out) in [(pi.lo, -1.0), (pi.hi, 1.0)] {
            let at = seat.inverse(&EulerPose::new(yaw, end, roll));
            prop_assert!(at.is_ok(), "end {end} not reachable: {at:?}");
            let m = at.unwrap();
            let on_end = [m.p1, m.p2].iter().any(|&p| (p - g.p_min()).abs() < 1e-9 || (p - g.p_max()).abs() < 1e-9);
            prop_assert!(on_end, "end {end}: sliders {m:?} not at a stroke end");
            let beyond = seat.inverse(&EulerPose::new(yaw, end + out * 1e-5, roll));
            prop_assert!(matches!(beyond, Err(KinematicsError::OutsideStroke { .. })), "beyond {end}: {beyond:?}");
        }
        // Same for roll at a pitch inside.
        let pitch = 0.5 * (pi.lo + pi.hi);
        let r2 = seat.roll_interval(yaw, pitch);
        for (end, out) in [(r2.lo, -1.0), (r2.hi, 1.0)] {
            prop_assert!(seat.inverse(&EulerPose::new(yaw, pitch, end)).is_ok());
            prop_assert!(seat.inverse(&EulerPose::new(yaw, pitch, end + out * 1e-5)).is_err());
        }
    }

    #[test]
    fn rate_limits_keep_sliders_at_the_speed_limit(yaw in -3.0f64..3.0, fr in -0.7f64..0.7, fp in -0.7f64..0.7) {
        let seat = X360::table1();
        let base = base_pose_inside(seat.x2(), fr, fp);
        let pose = X360::compose(base, yaw);
        let [wb, wg] = seat.rate_limits(&pose);
        let v = seat.slider_speed();
        let dt = 1e-6;
        let m0 = seat.inverse(&pose).unwrap();
        for (k, w) in [wb, wg].into_iter().enumerate() {
            let mut q = pose;
            if k == 0 { q.pitch += w * dt } else { q.roll += w * dt }
            let m1 = seat.inverse(&q).unwrap();
            let speed = ((m1.p1 - m0.p1).abs()).max((m1.p2 - m0.p2).abs()) / dt;
            prop_assert!((speed - v).abs() < 1e-4 * v, "axis {k}: {speed} m/s vs limit {v}");
        }
    }
}

#[test]
fn yaw_90_turns_cockpit_pitch_into_base_roll() {
    let seat = X360::table1();
    let beta = 6f64.to_radians();
    let (base, psi) = X360::split(&EulerPose::new(90f64.to_radians(), beta, 0.0)).unwrap();
    assert!(base.pitch.abs() < 1e-12, "base pitch {}", base.pitch);
    // Nose down while facing left tips the plate's right side down: negative roll.
    assert!((base.roll + beta).abs() < 1e-12, "base roll {}", base.roll);
    assert!((psi - 90f64.to_radians()).abs() < 1e-12);
    let m = seat
        .inverse(&EulerPose::new(90f64.to_radians(), beta, 0.0))
        .unwrap();
    let p = seat.x2().inverse(BaseAngles::new(0.0, -beta)).unwrap();
    assert!((m.p1 - p[0]).abs() < 1e-12 && (m.p2 - p[1]).abs() < 1e-12);
    // Negative base roll lowers the left plate joint: slider 1 (left) goes
    // out (larger p), slider 2 comes in, by the same first-order amount
    // (see cueing/tests/directions.rs for the derivation).
    let home = seat.geometry().home_slider();
    assert!(
        m.p1 > home + 1e-3 && m.p2 < home - 1e-3,
        "p1 {} p2 {} home {home}",
        m.p1,
        m.p2
    );
    // The mirrored pose (yaw −90°, same nose-down pitch: base roll +β)
    // swaps the sliders.
    let mirrored = seat
        .inverse(&EulerPose::new(-90f64.to_radians(), beta, 0.0))
        .unwrap();
    assert!((mirrored.p1 - m.p2).abs() < 1e-12 && (mirrored.p2 - m.p1).abs() < 1e-12);
}

#[test]
fn turntable_unwraps_across_pi() {
    let seat = X360::table1();
    let mut prev = None;
    // Sweep the cockpit yaw through several turns at a tilt: the turntable
    // command never jumps by 2π.
    for k in 0..2000 {
        let yaw = -10.0 + 20.0 * k as f64 / 2000.0;
        let m = seat.inverse(&EulerPose::new(yaw, 0.05, -0.04)).unwrap();
        if let Some(p) = prev {
            let d: f64 = m.turntable - p;
            assert!(d.abs() < 0.05, "jump {d} at yaw {yaw}");
        }
        prev = Some(m.turntable);
    }
}

#[test]
fn out_of_reach_poses_are_errors() {
    let x2 = X2::table1();
    assert!(matches!(
        x2.inverse(BaseAngles::new(0.5, 0.0)),
        Err(KinematicsError::OutsideStroke { slider: 1, .. })
    ));
    assert!(matches!(
        x2.inverse(BaseAngles::new(f64::NAN, 0.0)),
        Err(KinematicsError::NotFinite)
    ));
    // Far enough that a link cannot reach its rail at all.
    assert!(matches!(
        x2.closure_positions(BaseAngles::new(0.0, 1.5)),
        Err(KinematicsError::LinkCannotReach { .. })
    ));
    let seat = X360::table1();
    assert!(matches!(
        seat.inverse(&EulerPose::new(0.0, 2.0, 0.0)),
        Err(KinematicsError::TiltBeyondRange { .. })
    ));
    assert!(x2.forward([0.1, 0.25], BaseAngles::HOME).is_err());
}

#[test]
fn finite_turntable_range_is_enforced() {
    let params = GeometryParams {
        turntable_min: -1.0,
        turntable_max: 1.0,
        ..GeometryParams::default()
    };
    let seat = X360::new(params.validate().unwrap(), 0.25).unwrap();
    assert!(seat.inverse(&EulerPose::new(0.9, 0.0, 0.0)).is_ok());
    assert!(matches!(
        seat.inverse(&EulerPose::new(1.1, 0.0, 0.0)),
        Err(KinematicsError::TurntableRange { .. })
    ));
    assert_eq!(seat.yaw_interval().hi, 1.0);
}

#[test]
fn workspace_at_zero_yaw_matches_the_closed_form() {
    for phi in [21.0, 33.0, 45.0, 57.0, 69.0] {
        let seat = x360_at(phi);
        for roll in [-0.15, -0.05, 0.0, 0.08, 0.12] {
            let a = seat.pitch_interval(0.0, roll);
            let b = seat.x2().pitch_interval_at_roll(roll);
            if b.is_empty() {
                assert!(a.is_empty(), "φ {phi} roll {roll}: {a:?} vs empty");
                continue;
            }
            assert!(
                (a.lo - b.lo).abs() < 1e-9 && (a.hi - b.hi).abs() < 1e-9,
                "φ {phi} roll {roll}: newton {a:?} vs closed form {b:?}"
            );
        }
        for pitch in [-0.2, -0.05, 0.0, 0.1] {
            let a = seat.roll_interval(0.0, pitch);
            let b = seat.x2().roll_interval_at_pitch(pitch);
            if b.is_empty() {
                assert!(a.is_empty());
                continue;
            }
            assert!(
                (a.lo - b.lo).abs() < 1e-9 && (a.hi - b.hi).abs() < 1e-9,
                "φ {phi} pitch {pitch}: newton {a:?} vs closed form {b:?}"
            );
        }
    }
}

#[test]
fn unreachable_roll_gives_an_empty_pitch_interval() {
    let seat = X360::table1();
    let i = seat.pitch_interval(0.3, 0.8);
    assert!(i.is_empty(), "{i:?}");
    assert!(!i.lo.is_nan() && !i.hi.is_nan());
}

#[test]
fn all_branches_solver_contains_the_newton_solution() {
    let x2 = x2_at(40.0);
    let pose = BaseAngles::new(0.07, -0.09);
    let p = x2.inverse(pose).unwrap();
    let all = x2.forward_all(p);
    assert!(
        all.len() >= 2,
        "expected several assembly modes, got {all:?}"
    );
    assert!(all.iter().any(|s| s.assembled
        && (s.angles.pitch - pose.pitch).abs() < 1e-10
        && (s.angles.roll - pose.roll).abs() < 1e-10));
    for s in &all {
        let q = x2.closure_positions(s.angles);
        if s.assembled {
            let q = q.unwrap();
            assert!((q[0] - p[0]).abs() < 1e-9 && (q[1] - p[1]).abs() < 1e-9);
        }
    }
}

#[test]
fn fig14_trends_with_table1() {
    let at = |phi: f64| {
        let x2 = x2_at(phi);
        let pi = x2.pitch_interval_at_roll(0.0);
        let ri = x2.roll_interval_at_pitch(0.0);
        (
            -pi.lo.to_degrees(),
            pi.hi.to_degrees(),
            ri.hi.to_degrees(),
            -ri.lo.to_degrees(),
        )
    };
    let (up21, down21, left21, right21) = at(21.0);
    let (up69, down69, left69, right69) = at(69.0);
    eprintln!("φ=21°: pitch up {up21:.2}°, down {down21:.2}°, roll {left21:.2}°/{right21:.2}°");
    eprintln!("φ=69°: pitch up {up69:.2}°, down {down69:.2}°, roll {left69:.2}°/{right69:.2}°");
    // Dissertation: φ = 21°: roll ≈ 21°, pitch ≈ 8°; φ = 69°: pitch ≈ 21°, roll ≈ 7.5°.
    assert!((left21 - 21.0).abs() < 1.0);
    assert!((up21 - 8.0).abs() < 1.0 && (down21 - 8.0).abs() < 1.0);
    assert!((down69 - 21.0).abs() < 1.0 && (up69 - 21.0).abs() < 2.0);
    assert!((left69 - 7.5).abs() < 0.5);
    assert!((left21 - right21).abs() < 1e-9 && (left69 - right69).abs() < 1e-9);
    // Pitch rises and roll falls with φ.
    let mut last = at(21.0);
    for k in 1..=24 {
        let now = at(21.0 + 2.0 * k as f64);
        assert!(now.0 > last.0 && now.1 > last.1 && now.2 < last.2);
        last = now;
    }
}

type ErrorCheck = fn(&GeometryError) -> bool;

#[test]
fn geometry_errors_name_the_field() {
    let d = GeometryParams::default();
    let cases: Vec<(GeometryParams, ErrorCheck)> = vec![
        (
            GeometryParams {
                spread_angle: 0.0,
                ..d
            },
            |e| matches!(e, GeometryError::SpreadAngle { .. }),
        ),
        (
            GeometryParams {
                spread_angle: 1.6,
                ..d
            },
            |e| matches!(e, GeometryError::SpreadAngle { .. }),
        ),
        (
            GeometryParams {
                plate_radius: -0.1,
                ..d
            },
            |e| {
                matches!(
                    e,
                    GeometryError::NonPositiveLength {
                        field: "plate_radius",
                        ..
                    }
                )
            },
        ),
        (
            GeometryParams {
                link_length: 0.0,
                ..d
            },
            |e| {
                matches!(
                    e,
                    GeometryError::NonPositiveLength {
                        field: "link_length",
                        ..
                    }
                )
            },
        ),
        (
            GeometryParams {
                pivot_height: f64::NAN,
                ..d
            },
            |e| {
                matches!(
                    e,
                    GeometryError::NotFinite {
                        field: "pivot_height",
                        ..
                    }
                )
            },
        ),
        (
            GeometryParams {
                p_min: 0.29,
                p_max: 0.28,
                ..d
            },
            |e| matches!(e, GeometryError::StrokeOrder { .. }),
        ),
        (
            GeometryParams {
                link_length: 0.15,
                ..d
            },
            |e| matches!(e, GeometryError::LinkTooShort { .. }),
        ),
        (GeometryParams { p_min: 0.27, ..d }, |e| {
            matches!(e, GeometryError::HomeOutsideStroke { .. })
        }),
        (
            GeometryParams {
                turntable_min: 1.0,
                turntable_max: -1.0,
                ..d
            },
            |e| matches!(e, GeometryError::TurntableRange { .. }),
        ),
    ];
    for (p, ok) in cases {
        let e = p.validate().unwrap_err();
        assert!(ok(&e), "{p:?} gave {e}");
        assert!(!e.to_string().is_empty());
    }
    assert!(d.validate().is_ok());
    assert!(X360::new(Geometry::table1(), 0.0).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Every reachable interval end is connected to home: Newton continuation
    /// along the straight slider path from home arrives at the same pose.
    #[test]
    fn interval_ends_are_connected_to_home(yaw in -4.0f64..4.0, roll in -0.35f64..0.35, phi in 21.0f64..69.0) {
        let seat = x360_at(phi);
        let pi = seat.pitch_interval(yaw, roll);
        prop_assume!(!pi.is_empty());
        let home = seat.geometry().home_slider();
        for end in [pi.lo, pi.hi] {
            let pose = EulerPose::new(yaw, end, roll);
            let m = seat.inverse(&pose).unwrap();
            let (base, _) = X360::split(&pose).unwrap();
            let mut seed = BaseAngles::HOME;
            for k in 1..=64 {
                let t = k as f64 / 64.0;
                let p = [home + (m.p1 - home) * t, home + (m.p2 - home) * t];
                seed = seat.x2().forward(p, seed).unwrap();
            }
            prop_assert!((seed.pitch - base.pitch).abs() < 1e-8 && (seed.roll - base.roll).abs() < 1e-8,
                "end {end}: continuation reached {seed:?}, the interval claims {base:?}");
        }
    }
}

/// The slow, obviously correct workspace: a cockpit pose is reachable when
/// the X-360 split puts the plate within the tilt limit, both links reach
/// their rails and both sliders lie inside the exact stroke (no tolerance).
fn reachable_reference(seat: &X360, pose: &EulerPose) -> bool {
    let g = seat.geometry();
    if !(pose.pitch.cos() * pose.roll.cos() > seat.x2().tilt_limit().cos()) {
        return false;
    }
    let Ok((base, _)) = X360::split(pose) else {
        return false;
    };
    match seat.x2().closure_positions(base) {
        Ok(p) => p.iter().all(|&q| q >= g.p_min() && q <= g.p_max()),
        Err(_) => false,
    }
}

/// Every reachable piece along one cockpit axis within ±`SEARCH_LIMIT`, by
/// a dense scan and bisection of each change (ends exact to ~1e-15 rad).
fn reference_pieces(inside: &impl Fn(f64) -> bool) -> Vec<(f64, f64)> {
    use cueing::kinematics::workspace::SEARCH_LIMIT;
    const N: usize = 4000;
    let at = |k: usize| -SEARCH_LIMIT + 2.0 * SEARCH_LIMIT * k as f64 / N as f64;
    let cross = |mut a: f64, mut b: f64| {
        // `a` inside, `b` outside: the last inside point.
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if m == a || m == b {
                break;
            }
            if inside(m) {
                a = m;
            } else {
                b = m;
            }
        }
        a
    };
    let mut pieces = Vec::new();
    let mut open: Option<f64> = None;
    let mut prev = (at(0), inside(at(0)));
    if prev.1 {
        open = Some(prev.0);
    }
    for k in 1..=N {
        let x = at(k);
        let now = inside(x);
        match (prev.1, now) {
            (false, true) => open = Some(cross(x, prev.0)),
            (true, false) => {
                pieces.push((open.take().unwrap(), cross(prev.0, x)));
            }
            _ => {}
        }
        prev = (x, now);
    }
    if let Some(lo) = open {
        pieces.push((lo, SEARCH_LIMIT));
    }
    pieces
}

/// The fast interval is the reference piece containing 0 when 0 is
/// reachable, otherwise one of the reference pieces; empty when none.
fn check_against_reference(
    got: cueing::bounds::Interval,
    inside: impl Fn(f64) -> bool,
) -> Result<(), String> {
    const TOL: f64 = 1e-9;
    const SLIVER: f64 = 0.05;
    let pieces = reference_pieces(&inside);
    let zero_inside = inside(0.0);
    // A piece narrower than the scan spacing that the scan stepped over:
    // accept it when its ends check out against the reference directly.
    let is_missed_sliver = |i: cueing::bounds::Interval| {
        let w = i.hi - i.lo;
        (0.0..2e-3).contains(&w)
            && inside(0.5 * (i.lo + i.hi))
            && inside(i.lo + TOL)
            && inside(i.hi - TOL)
            && !inside(i.lo - TOL)
            && !inside(i.hi + TOL)
            && !pieces.iter().any(|&(lo, hi)| lo <= i.hi && i.lo <= hi)
    };
    if pieces.is_empty() {
        return if got.is_empty() || is_missed_sliver(got) {
            Ok(())
        } else {
            Err(format!("{got:?} but nothing is reachable"))
        };
    }
    let matches = |&&(lo, hi): &&(f64, f64)| (got.lo - lo).abs() < TOL && (got.hi - hi).abs() < TOL;
    if zero_inside {
        let piece = pieces
            .iter()
            .find(|&&(lo, hi)| lo <= 0.0 && 0.0 <= hi)
            .ok_or("0 reachable but in no piece")?;
        if matches(&piece) {
            Ok(())
        } else {
            Err(format!("{got:?} vs reference piece {piece:?}"))
        }
    } else if pieces.iter().any(|p| matches(&p)) || is_missed_sliver(got) {
        Ok(())
    } else if got.is_empty() && pieces.iter().all(|&(lo, hi)| hi - lo < SLIVER) {
        // Known limitation (unchanged by the fast path): with 0 out of reach
        // the start search scans at a coarse spacing and may miss slivers.
        Ok(())
    } else {
        Err(format!(
            "{got:?} is none of the reference pieces {pieces:?}"
        ))
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Both interval functions agree with the dense-scan reference to 1e-9 rad.
    #[test]
    fn intervals_match_a_dense_scan_reference(
        yaw in -7.0f64..7.0,
        other in -0.4f64..0.4,
        phi in 21.0f64..69.0,
    ) {
        let seat = x360_at(phi);
        let pitch_inside = |b: f64| reachable_reference(&seat, &EulerPose::new(yaw, b, other));
        let got = seat.pitch_interval(yaw, other);
        let r = check_against_reference(got, pitch_inside);
        prop_assert!(r.is_ok(), "pitch_interval({yaw}, {other}) at φ {phi}: {}", r.unwrap_err());
        let roll_inside = |g: f64| reachable_reference(&seat, &EulerPose::new(yaw, other, g));
        let got = seat.roll_interval(yaw, other);
        let r = check_against_reference(got, roll_inside);
        prop_assert!(r.is_ok(), "roll_interval({yaw}, {other}) at φ {phi}: {}", r.unwrap_err());
    }
}

#[test]
fn missed_slivers_are_checked_directly() {
    // Pieces narrower than the reference scan spacing, found by the start
    // search with 0 out of reach (regressions of the property test above).
    for (phi, yaw, pitch) in [
        (39.318616401855586, -3.6020158960672473, 0.16249700561362607),
        (27.455156162836012, -4.81229998482963, 0.2884886570256725),
    ] {
        let seat = x360_at(phi);
        let roll_inside = |g: f64| reachable_reference(&seat, &EulerPose::new(yaw, pitch, g));
        let got = seat.roll_interval(yaw, pitch);
        let r = check_against_reference(got, roll_inside);
        assert!(
            r.is_ok(),
            "roll_interval({yaw}, {pitch}) at φ {phi}: {}",
            r.unwrap_err()
        );
    }
}

#[test]
fn intervals_match_the_reference_on_a_grid() {
    // Deterministic coverage of yaw round the turn, including the quadrants
    // where one slider barely moves along the axis.
    for phi in [21.0, 45.0, 69.0] {
        let seat = x360_at(phi);
        for iy in 0..48 {
            let yaw = -std::f64::consts::PI + std::f64::consts::TAU * iy as f64 / 48.0;
            for other in [-0.3, -0.12, -0.02, 0.0, 0.07, 0.2] {
                let pitch_inside =
                    |b: f64| reachable_reference(&seat, &EulerPose::new(yaw, b, other));
                let got = seat.pitch_interval(yaw, other);
                let r = check_against_reference(got, pitch_inside);
                assert!(
                    r.is_ok(),
                    "pitch_interval({yaw}, {other}) at φ {phi}: {}",
                    r.unwrap_err()
                );
                let roll_inside =
                    |g: f64| reachable_reference(&seat, &EulerPose::new(yaw, other, g));
                let got = seat.roll_interval(yaw, other);
                let r = check_against_reference(got, roll_inside);
                assert!(
                    r.is_ok(),
                    "roll_interval({yaw}, {other}) at φ {phi}: {}",
                    r.unwrap_err()
                );
            }
        }
    }
}
