//! The kinematics against the geometry written out again from
//! docs/design.md §2 and §4 (rotation matrices, the link closure, the
//! turntable split), not from the code's own formulas; found with
//! `cargo mutants` (see "Kinematics and design" in `docs/testing.md`).
//!
//! The round trips in `kinematics.rs` pass for any pair of consistent
//! mistakes (a wrong inverse undone by the matching wrong forward); here
//! every answer is checked against the closure `‖G + R·u·e_i − p_i·e_i‖ = ℓ`
//! itself.

use cueing::bounds::Workspace;
use cueing::frames::{EulerPose, PoseAngles};
use cueing::kinematics::{
    BaseAngles, Geometry, GeometryError, GeometryParams, KinematicsError, MotorCommand,
    SearchStats, STROKE_TOLERANCE, X2, X360,
};
use nalgebra::{Matrix2, Matrix3, Vector3};
use std::f64::consts::{PI, TAU};

fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rail direction of slider `i` (0 = left, +y), from the spread angle.
fn rail(p: &GeometryParams, i: usize) -> Vector3<f64> {
    let sign = if i == 0 { 1.0 } else { -1.0 };
    Vector3::new(p.spread_angle.cos(), sign * p.spread_angle.sin(), 0.0)
}

/// Plate joint `q_i = G + R·u·e_i` of link `i` at base angles `b`.
fn joint(p: &GeometryParams, b: BaseAngles, i: usize) -> Vector3<f64> {
    let r = rot_y(b.pitch) * rot_x(b.roll);
    Vector3::new(0.0, 0.0, p.pivot_height) + r * (rail(p, i) * p.plate_radius)
}

/// The slider positions that close both links at `b`, on the assembly
/// branch (the slider outboard of the joint's projection): the larger root
/// of `‖q − p·e‖² = ℓ²`. `None` where a link cannot reach its rail.
fn closure(p: &GeometryParams, b: BaseAngles) -> Option<[f64; 2]> {
    let mut out = [0.0; 2];
    for (i, o) in out.iter_mut().enumerate() {
        let q = joint(p, b, i);
        let qe = q.dot(&rail(p, i));
        let disc = qe * qe - q.norm_squared() + p.link_length * p.link_length;
        if disc < 0.0 {
            return None;
        }
        *o = qe + disc.sqrt();
    }
    Some(out)
}

/// The link length at slider positions `s` and base angles `b`, both links.
fn link_lengths(p: &GeometryParams, b: BaseAngles, s: [f64; 2]) -> [f64; 2] {
    [0, 1].map(|i| (joint(p, b, i) - rail(p, i) * s[i]).norm())
}

/// Base angles and turntable angle of a cockpit pose from the rotation
/// matrices (docs/design.md §4): the plate normal `n = R·e_z` gives
/// `β′ = atan2(n_x, n_z)`, `γ′ = asin(−n_y)`, and the rest is `Rz(ψ)`.
fn split_by_matrices(pose: &EulerPose) -> (BaseAngles, f64) {
    let r = rot_z(pose.yaw) * rot_y(pose.pitch) * rot_x(pose.roll);
    let n = r * Vector3::z();
    let base = BaseAngles::new(n.x.atan2(n.z), (-n.y).asin());
    let m = (rot_y(base.pitch) * rot_x(base.roll)).transpose() * r;
    // M is a pure turn about z.
    assert!((m[(2, 2)] - 1.0).abs() < 1e-12, "{m}");
    (base, m[(1, 0)].atan2(m[(0, 0)]))
}

fn table1() -> GeometryParams {
    GeometryParams::default()
}

/// Poses spread over the reachable base workspace (pitch, roll in rad).
fn base_poses() -> Vec<BaseAngles> {
    let mut v = Vec::new();
    for ip in -4..=4 {
        for ir in -4..=4 {
            v.push(BaseAngles::new(0.03 * ip as f64, 0.025 * ir as f64));
        }
    }
    v
}

#[test]
fn closure_positions_close_both_links_on_the_assembly_branch() {
    for phi in [21.0f64, 45.0, 69.0] {
        let params = GeometryParams::table1_at(phi.to_radians());
        let x2 = X2::new(params.validate().unwrap());
        for b in base_poses() {
            let want = closure(&params, b).unwrap();
            let got = x2.closure_positions(b).unwrap();
            for i in 0..2 {
                assert!(
                    (got[i] - want[i]).abs() < 1e-12,
                    "φ {phi}°, {b:?}: slider {}: {} vs {}",
                    i + 1,
                    got[i],
                    want[i]
                );
            }
            let len = link_lengths(&params, b, got);
            assert!((len[0] - params.link_length).abs() < 1e-12, "{len:?}");
            assert!((len[1] - params.link_length).abs() < 1e-12, "{len:?}");
            if let Ok(p) = x2.inverse(b) {
                assert_eq!(p, got);
            }
        }
    }
}

#[test]
fn a_link_that_cannot_reach_names_its_slider_and_discriminant() {
    let params = table1();
    let x2 = X2::table1();
    // Rolled 80° either way, a link cannot reach its rail: the error names
    // the first slider whose discriminant is negative, with its value.
    for roll in [1.4f64, -1.4] {
        let b = BaseAngles::new(0.0, roll);
        let err = x2.closure_positions(b).unwrap_err();
        let KinematicsError::LinkCannotReach {
            slider,
            discriminant,
        } = err
        else {
            panic!("{err:?}")
        };
        let i = (slider - 1) as usize;
        let q = joint(&params, b, i);
        let qe = q.dot(&rail(&params, i));
        let disc = qe * qe - q.norm_squared() + params.link_length * params.link_length;
        assert!(disc < 0.0, "slider {slider}: {disc}");
        assert!(
            (discriminant - disc).abs() < 1e-12,
            "{discriminant} vs {disc}"
        );
        // The first failing slider is the one reported.
        if i == 1 {
            let q0 = joint(&params, b, 0);
            let qe0 = q0.dot(&rail(&params, 0));
            assert!(qe0 * qe0 - q0.norm_squared() + params.link_length.powi(2) >= 0.0);
        }
    }
    assert!(matches!(
        x2.closure_positions(BaseAngles::new(0.0, f64::INFINITY)),
        Err(KinematicsError::NotFinite)
    ));
    assert!(matches!(
        x2.closure_positions(BaseAngles::new(f64::NAN, 0.0)),
        Err(KinematicsError::NotFinite)
    ));
}

/// A geometry whose stroke ends sit `lo_off` below and `hi_off` above the
/// given slider positions.
fn stroke_around(p: [f64; 2], lo_off: f64, hi_off: f64) -> X2 {
    let params = GeometryParams {
        p_min: p[0].min(p[1]) - lo_off,
        p_max: p[0].max(p[1]) + hi_off,
        ..table1()
    };
    X2::new(params.validate().unwrap())
}

#[test]
fn the_stroke_check_allows_exactly_its_tolerance() {
    // A pose whose sliders are apart: p1 < p2.
    let b = BaseAngles::new(-0.02, 0.03);
    let p = closure(&table1(), b).unwrap();
    assert!(p[0] + 1e-3 < p[1], "{p:?}");
    let t = STROKE_TOLERANCE;
    assert_eq!(t, 1e-9);
    // Inside by a hair, on the ends, outside within the tolerance: all accepted.
    for (lo, hi) in [(1e-6, 1e-6), (0.0, 0.0), (-0.5 * t, -0.5 * t)] {
        let x2 = stroke_around(p, lo, hi);
        assert!(x2.inverse(b).is_ok(), "lo {lo}, hi {hi}");
        assert!(x2.forward(p, b).is_ok(), "lo {lo}, hi {hi}");
    }
    // Past the tolerance at the top: slider 2 is out, and the error says so.
    let x2 = stroke_around(p, 1e-6, -3.0 * t);
    let g = *x2.geometry();
    assert_eq!(
        x2.inverse(b),
        Err(KinematicsError::OutsideStroke {
            slider: 2,
            position: x2.closure_positions(b).unwrap()[1],
            p_min: g.p_min(),
            p_max: g.p_max(),
        })
    );
    assert!(matches!(
        x2.forward(p, b),
        Err(KinematicsError::OutsideStroke { slider: 2, .. })
    ));
    // Past it at the bottom: slider 1 is out.
    let x2 = stroke_around(p, -3.0 * t, 1e-6);
    let g = *x2.geometry();
    assert_eq!(
        x2.inverse(b),
        Err(KinematicsError::OutsideStroke {
            slider: 1,
            position: x2.closure_positions(b).unwrap()[0],
            p_min: g.p_min(),
            p_max: g.p_max(),
        })
    );
    assert!(matches!(
        x2.forward(p, b),
        Err(KinematicsError::OutsideStroke { slider: 1, .. })
    ));
}

/// The largest tilt over the edge of the stroke square, traced continuously
/// from home with forward kinematics (the definition of the tilt limit, on a
/// finer path than the code's).
fn traced_max_tilt(x2: &X2) -> f64 {
    let g = x2.geometry();
    let (lo, hi, home) = (g.p_min(), g.p_max(), g.home_slider());
    let path = [
        [home, home],
        [lo, lo],
        [hi, lo],
        [hi, hi],
        [lo, hi],
        [lo, lo],
    ];
    let mut seed = BaseAngles::HOME;
    let mut best: f64 = 0.0;
    const N: usize = 400;
    for w in path.windows(2) {
        for k in 1..=N {
            let t = k as f64 / N as f64;
            let p = [
                w[0][0] + (w[1][0] - w[0][0]) * t,
                w[0][1] + (w[1][1] - w[0][1]) * t,
            ];
            if let Ok(b) = x2.forward(p, seed) {
                seed = b;
                let n = rot_y(b.pitch) * rot_x(b.roll) * Vector3::z();
                best = best.max(n.z.clamp(-1.0, 1.0).acos());
            }
        }
    }
    best
}

#[test]
fn the_tilt_limit_is_the_largest_tilt_on_the_stroke_edge_plus_its_margin() {
    for phi in [21.0f64, 45.0, 69.0] {
        let x2 = X2::new(Geometry::table1_at(phi.to_radians()).unwrap());
        let want = traced_max_tilt(&x2) + 0.02;
        let got = x2.tilt_limit();
        assert!(
            (got - want).abs() < 1e-9,
            "φ {phi}°: tilt limit {got} vs traced {want}"
        );
        // Sanity: between 10° and 40° for Table 1.
        assert!(
            got > 10f64.to_radians() && got < 40f64.to_radians(),
            "{got}"
        );
    }
}

#[test]
fn newton_lands_on_the_closure_from_nearby_seeds() {
    let params = table1();
    let x2 = X2::table1();
    for b in base_poses() {
        let p = closure(&params, b).unwrap();
        if x2.inverse(b).is_err() {
            continue;
        }
        for seed in [
            BaseAngles::HOME,
            BaseAngles::new(0.5 * b.pitch + 0.05, 0.5 * b.roll - 0.04),
            BaseAngles::new(-0.5 * b.pitch, 0.03 - b.roll),
        ] {
            let got = x2
                .forward(p, seed)
                .unwrap_or_else(|e| panic!("{b:?} from {seed:?}: {e:?}"));
            // It solves the closure to the code's 1e-11 m (checked by the
            // geometry here, not by the inverse).
            let len = link_lengths(&params, got, p);
            for l in len {
                assert!(
                    (l - params.link_length).abs() < 1e-10,
                    "{b:?} from {seed:?}: {len:?}"
                );
            }
            // Seeds on the home side, off by up to 0.2 rad, lead back to this pose.
            assert!(
                (got.pitch - b.pitch).abs() < 1e-9 && (got.roll - b.roll).abs() < 1e-9,
                "{b:?} from {seed:?}: {got:?}"
            );
        }
    }
    // No pose puts both sliders at the bottom and one link at the top of a
    // far wider stroke: forward says so and names the positions.
    let wide = GeometryParams {
        p_min: 0.01,
        p_max: 0.9,
        ..params
    };
    let x2 = X2::new(wide.validate().unwrap());
    assert_eq!(
        x2.forward([0.02, 0.85], BaseAngles::HOME),
        Err(KinematicsError::NoForwardSolution { p1: 0.02, p2: 0.85 })
    );
    assert_eq!(
        x2.forward([f64::NAN, 0.25], BaseAngles::HOME),
        Err(KinematicsError::NotFinite)
    );
}

#[test]
fn every_branch_found_closes_the_links_and_is_classified_by_the_geometry() {
    let params = table1();
    let x2 = X2::table1();
    let mut total = 0;
    for b in base_poses() {
        let Ok(p) = x2.inverse(b) else { continue };
        let all = x2.forward_all(p);
        assert!(!all.is_empty());
        let mut assembled_near = 0;
        for s in &all {
            total += 1;
            let a = s.angles;
            assert!(a.pitch > -PI - 1e-12 && a.pitch <= PI + 1e-12, "{a:?}");
            let len = link_lengths(&params, a, p);
            for l in len {
                assert!(
                    (l - params.link_length).abs() < 1e-9,
                    "{b:?}: {s:?}: {len:?}"
                );
            }
            let outboard = (0..2).all(|i| p[i] >= joint(&params, a, i).dot(&rail(&params, i)));
            assert_eq!(s.assembled, outboard, "{b:?}: {s:?}");
            if s.assembled && (a.pitch - b.pitch).abs() < 1e-9 && (a.roll - b.roll).abs() < 1e-9 {
                assembled_near += 1;
            }
        }
        assert_eq!(assembled_near, 1, "{b:?}: {all:?}");
        // No duplicates.
        for (k, s) in all.iter().enumerate() {
            for o in &all[k + 1..] {
                let d = (s.angles.pitch - o.angles.pitch)
                    .abs()
                    .max((s.angles.roll - o.angles.roll).abs());
                assert!(d > 1e-9, "{all:?}");
            }
        }
        let home = x2.forward_from_home(p).unwrap();
        assert!((home.pitch - b.pitch).abs() < 1e-10 && (home.roll - b.roll).abs() < 1e-10);
    }
    // Other branches than the home one exist (more than one per pose).
    assert!(total > base_poses().len(), "{total}");
    assert!(matches!(
        x2.forward_from_home([0.1, 0.25]),
        Err(KinematicsError::OutsideStroke { slider: 1, .. })
    ));
}

#[test]
fn the_jacobians_are_the_closures_derivatives_and_inverse_to_each_other() {
    let params = table1();
    let x2 = X2::table1();
    let h = 1e-6;
    for b in base_poses() {
        if x2.inverse(b).is_err() {
            continue;
        }
        let k = x2.slider_jacobian(b).unwrap();
        for (col, db) in [(0, [h, 0.0]), (1, [0.0, h])] {
            let plus = closure(&params, BaseAngles::new(b.pitch + db[0], b.roll + db[1])).unwrap();
            let minus = closure(&params, BaseAngles::new(b.pitch - db[0], b.roll - db[1])).unwrap();
            for row in 0..2 {
                let fd = (plus[row] - minus[row]) / (2.0 * h);
                assert!(
                    (k[(row, col)] - fd).abs() < 1e-7,
                    "{b:?} K[{row},{col}] {} vs {fd}",
                    k[(row, col)]
                );
            }
        }
        let j = x2.jacobian(b).unwrap();
        let id = j * k;
        assert!((id - Matrix2::identity()).norm() < 1e-9, "{b:?}: {id}");
    }
}

#[test]
fn the_x360_inverse_is_the_matrix_split_then_the_closure() {
    let params = table1();
    let seat = X360::table1();
    let mut n = 0;
    for yaw in [-7.0, -3.0, -1.2, 0.0, 0.7, 2.9, 3.3, 8.0] {
        for pitch in [-0.12, -0.05, 0.0, 0.06, 0.11] {
            for roll in [-0.1, -0.03, 0.0, 0.04, 0.09] {
                let pose = EulerPose::new(yaw, pitch, roll);
                let (base, psi) = split_by_matrices(&pose);
                let (b2, psi2) = X360::split(&pose).unwrap();
                assert!((b2.pitch - base.pitch).abs() < 1e-12, "{pose:?}");
                assert!((b2.roll - base.roll).abs() < 1e-12, "{pose:?}");
                // Same turn, unwrapped to within π of the cockpit yaw.
                let k = ((psi2 - psi) / TAU).round();
                assert!((psi2 - psi - k * TAU).abs() < 1e-12, "{pose:?}");
                assert!((psi2 - yaw).abs() <= PI + 1e-12, "{pose:?}: {psi2}");
                let Ok(m) = seat.inverse(&pose) else { continue };
                n += 1;
                let p = closure(&params, base).unwrap();
                assert!(
                    (m.p1 - p[0]).abs() < 1e-12,
                    "{pose:?}: {} vs {}",
                    m.p1,
                    p[0]
                );
                assert!(
                    (m.p2 - p[1]).abs() < 1e-12,
                    "{pose:?}: {} vs {}",
                    m.p2,
                    p[1]
                );
                assert!((m.turntable - psi2).abs() < 1e-12, "{pose:?}");
                assert_eq!(seat.inverse_at(&PoseAngles::new(&pose)), Ok(m));
                // compose undoes split, as a rotation, with the yaw near ψ.
                let back = X360::compose(base, m.turntable);
                let want = rot_y(base.pitch) * rot_x(base.roll) * rot_z(m.turntable);
                let got = rot_z(back.yaw) * rot_y(back.pitch) * rot_x(back.roll);
                assert!((got - want).norm() < 1e-12, "{pose:?}: {back:?}");
                assert!((back.yaw - m.turntable).abs() <= PI + 1e-12);
                assert!((back.pitch - pose.pitch).abs() < 1e-12);
                assert!((back.roll - pose.roll).abs() < 1e-12);
                assert!((back.yaw - pose.yaw).abs() < 1e-12);
                let fwd = seat.forward(&m, Some(BaseAngles::HOME)).unwrap();
                assert!((fwd.yaw - pose.yaw).abs() < 1e-9);
                assert!((fwd.pitch - pose.pitch).abs() < 1e-9);
                assert!((fwd.roll - pose.roll).abs() < 1e-9);
                let fwd = seat.forward(&m, None).unwrap();
                assert!((fwd.pitch - pose.pitch).abs() < 1e-9);
                assert!((fwd.roll - pose.roll).abs() < 1e-9);
            }
        }
    }
    assert!(n > 100, "{n}");
}

#[test]
fn the_x360_errors_say_what_is_wrong() {
    let seat = X360::table1();
    for pose in [
        EulerPose::new(f64::NAN, 0.0, 0.0),
        EulerPose::new(0.0, f64::INFINITY, 0.0),
        EulerPose::new(0.0, 0.0, f64::NAN),
    ] {
        assert_eq!(seat.inverse(&pose), Err(KinematicsError::NotFinite));
        assert_eq!(X360::split(&pose), Err(KinematicsError::NotFinite));
    }
    // Upside down (pitch 120°): the normal points down, tilt 120°.
    let flipped = EulerPose::new(0.0, 120f64.to_radians(), 0.0);
    for r in [
        seat.inverse(&flipped).map(|_| ()),
        X360::split(&flipped).map(|_| ()),
    ] {
        let Err(KinematicsError::TiltBeyondRange { tilt }) = r else {
            panic!("{r:?}")
        };
        assert!((tilt - 120f64.to_radians()).abs() < 1e-12, "{tilt}");
    }
    // Level but yawed beyond a bounded turntable: the error carries the angle
    // and the range.
    let params = GeometryParams {
        turntable_min: -1.0,
        turntable_max: 1.5,
        ..table1()
    };
    let bounded = X360::new(params.validate().unwrap(), 0.3).unwrap();
    assert_eq!(bounded.slider_speed(), 0.3);
    assert_eq!(bounded.geometry().turntable_range().lo, -1.0);
    assert_eq!(*bounded.x2().geometry(), *bounded.geometry());
    for (yaw, ok) in [(-1.0, true), (1.5, true), (-1.01, false), (1.51, false)] {
        let r = bounded.inverse(&EulerPose::new(yaw, 0.0, 0.0));
        if ok {
            let m = r.unwrap();
            assert!((m.turntable - yaw).abs() < 1e-12);
        } else {
            let Err(KinematicsError::TurntableRange { angle, lo, hi }) = r else {
                panic!("{yaw}: {r:?}")
            };
            assert!((angle - yaw).abs() < 1e-12);
            assert_eq!((lo, hi), (-1.0, 1.5));
        }
    }
    for bad in [0.0, -0.1, f64::NAN] {
        let r = X360::new(Geometry::table1(), bad);
        assert!(
            matches!(
                r,
                Err(GeometryError::NonPositiveLength {
                    field: "slider_speed",
                    ..
                })
            ),
            "{bad}: {r:?}"
        );
    }
    assert_eq!(X360::table1().slider_speed(), 0.25);
    let m = MotorCommand {
        p1: 0.26,
        p2: 0.26,
        turntable: f64::NAN,
    };
    assert_eq!(seat.forward(&m, None), Err(KinematicsError::NotFinite));
}

#[test]
fn each_end_of_a_cockpit_interval_puts_a_slider_on_its_stroke_end() {
    let params = table1();
    let seat = X360::table1();
    let mut ends = 0;
    let mut worst: f64 = 0.0;
    for iy in 0..24 {
        let yaw = -3.0 + 0.25 * iy as f64;
        for ix in -4..=4 {
            let fixed = 0.03 * ix as f64;
            for along_roll in [false, true] {
                let i = if along_roll {
                    seat.roll_interval(yaw, fixed)
                } else {
                    seat.pitch_interval(yaw, fixed)
                };
                assert!(!i.is_empty(), "{yaw} {fixed} {along_roll}");
                for end in [i.lo, i.hi] {
                    let pose = if along_roll {
                        EulerPose::new(yaw, fixed, end)
                    } else {
                        EulerPose::new(yaw, end, fixed)
                    };
                    let (base, _) = split_by_matrices(&pose);
                    let p = closure(&params, base).unwrap();
                    let off = p
                        .iter()
                        .map(|&q| (q - params.p_min).abs().min((q - params.p_max).abs()))
                        .fold(f64::INFINITY, f64::min);
                    worst = worst.max(off);
                    ends += 1;
                    // The other slider is inside the stroke.
                    for q in p {
                        assert!(q > params.p_min - 1e-12 && q < params.p_max + 1e-12);
                    }
                }
            }
        }
    }
    assert!(ends > 800, "{ends}");
    assert!(worst < 1e-13, "an end is {worst} m off its stroke end");
}

/// Every end of the cockpit pitch and roll intervals over a dense grid
/// (48 yaws × 161 fixed angles in ±0.2 rad × both axes, 15 456 searches)
/// against the closure written out here: the end's slider sits on its
/// stroke end, the other inside, to what each search path promises.
///
/// * Ends from the series fast path ([`SearchStats::series_ends`] = 2 for
///   the search): within 3e-15 m. Its cubic correction is accepted once the
///   step is below 2e-5 rad, and the terms it neglects are then of order
///   step⁴·|R⁗/R′| ≈ 1e-19 rad, so what is left is the rounding of the
///   closure (positions ≈ 0.25 m, ulp 5.6e-17 m, a dozen operations in the
///   split and the closure): 5.8e-16 m is the worst seen, the bound five
///   times that. A wrong curvature term in the correction moves ends by
///   ~1e-12 rad (~1e-13 m), which the 432 ordinary poses above miss.
/// * Ends from the fallback edge search: within 1e-10 m (a tenth of
///   [`STROKE_TOLERANCE`]); its Newton stops at a step below 1e-6 rad, exact
///   to ~1e-12 rad (1.06e-11 m is the worst seen).
#[test]
fn every_end_of_a_dense_grid_of_intervals_is_exact_to_rounding() {
    let params = table1();
    let seat = X360::table1();
    let mut ends = [0, 0];
    let mut worst = [0.0f64; 2];
    let mut worst_at = [(0.0, 0.0, false); 2];
    for iy in 0..48 {
        let yaw = -3.1 + 6.2 * iy as f64 / 47.0;
        for ix in -80..=80 {
            let fixed = 0.0025 * ix as f64;
            for along_roll in [false, true] {
                let mut st = SearchStats::default();
                let i = if along_roll {
                    seat.roll_interval_with_stats(yaw, fixed, &mut st)
                } else {
                    seat.pitch_interval_with_stats(yaw, fixed, &mut st)
                };
                if i.is_empty() {
                    continue;
                }
                // 0: both ends from the series; 1: a fallback in the search.
                let path = (st.series_ends < 2) as usize;
                for end in [i.lo, i.hi] {
                    let pose = if along_roll {
                        EulerPose::new(yaw, fixed, end)
                    } else {
                        EulerPose::new(yaw, end, fixed)
                    };
                    let (base, _) = split_by_matrices(&pose);
                    let p = closure(&params, base).unwrap();
                    let on_end = p
                        .iter()
                        .map(|&q| (q - params.p_min).abs().min((q - params.p_max).abs()))
                        .fold(f64::INFINITY, f64::min);
                    let outside = p
                        .iter()
                        .map(|&q| (params.p_min - q).max(q - params.p_max))
                        .fold(f64::NEG_INFINITY, f64::max);
                    let off = on_end.max(outside);
                    if off > worst[path] {
                        worst[path] = off;
                        worst_at[path] = (yaw, fixed, along_roll);
                    }
                    ends[path] += 1;
                }
            }
        }
    }
    assert!(ends[0] > 20_000 && ends[1] > 2_000, "{ends:?}");
    assert!(
        worst[0] < 3e-15,
        "a series end is {} m off its stroke end at {:?}",
        worst[0],
        worst_at[0]
    );
    assert!(
        worst[1] < 1e-10,
        "a fallback end is {} m off its stroke end at {:?}",
        worst[1],
        worst_at[1]
    );
}
