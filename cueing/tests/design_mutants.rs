//! The design module's pieces against hand-made answers: the weights'
//! normalisation (2.31–2.35) and cost (2.29), the problem's parameter
//! mapping, the indices' closed-form ends against a bisection of the link
//! closure, the 1-D minimisers on functions with a known minimum, and the
//! GA's bookkeeping; found with `cargo mutants` (see "Kinematics and design"
//! in `docs/testing.md`). Fast: no full GA run of the design cost.

use cueing::design::{
    brent, golden_section, minimise_ga, sweep_spread_angle, DesignError, DesignInputs, DesignParam,
    DesignProblem, GaConfig, GaError, Indices, ParamBound, Percentages, SymmetryScale, Weights,
    WeightsError,
};
use cueing::kinematics::{Geometry, GeometryParams};

fn deg(x: f64) -> f64 {
    x.to_radians()
}

// ---------------------------------------------------------------- weights

#[test]
fn percentages_are_checked_field_by_field() {
    let p = Percentages::new(80.0, 10.0, 0.0).unwrap();
    assert_eq!((p.symmetry, p.kinetic, p.gravity), (80.0, 10.0, 0.0));
    for (k, field) in ["k_b (symmetry)", "k_T (kinetic)", "k_V (gravity)"]
        .into_iter()
        .enumerate()
    {
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            let mut v = [10.0; 3];
            v[k] = bad;
            let e = Percentages::new(v[0], v[1], v[2]).unwrap_err();
            let WeightsError::Negative { field: f, value } = e else {
                panic!("{e:?}")
            };
            assert_eq!(f, field);
            assert!(value.is_nan() || value == bad);
        }
    }
    assert_eq!(Percentages::new(0.0, 0.0, 0.0), Err(WeightsError::AllZero));
    assert!(Percentages::new(0.0, 0.0, 1e-9).is_ok());
    assert_eq!(
        Percentages::parse(" 10 , 20,70 ").unwrap(),
        Percentages::new(10.0, 20.0, 70.0).unwrap()
    );
    for text in ["10,20", "10,20,30,40", "10,x,30", ""] {
        assert_eq!(
            Percentages::parse(text),
            Err(WeightsError::Syntax { text: text.into() }),
            "{text:?}"
        );
    }
    assert!(matches!(
        Percentages::parse("10,-5,30"),
        Err(WeightsError::Negative {
            field: "k_T (kinetic)",
            ..
        })
    ));
}

fn indices(pitch_up: f64, roll_left: f64, sym: f64, kin: f64, grav: f64) -> Indices {
    Indices {
        pitch_up_max: pitch_up,
        pitch_down_max: 0.3,
        roll_left_max: roll_left,
        roll_right_max: roll_left,
        symmetry: sym,
        kinetic: kin,
        gravity: grav,
        gravity_argmax: Default::default(),
        skipped_points: 0,
    }
}

#[test]
fn weights_divide_each_share_by_its_reference() {
    let pct = Percentages::new(50.0, 30.0, 20.0).unwrap();
    // β_max 0.4 < γ_max 0.5: the range scale takes the larger.
    let r = indices(0.4, 0.5, 0.1, 2.0, 8.0);
    let w = Weights::normalised(&pct, &r, SymmetryScale::RangeAt45).unwrap();
    assert!((w.symmetry - 0.5 / 0.5).abs() < 1e-15, "{w:?}");
    assert!((w.kinetic - 0.3 / 2.0).abs() < 1e-15, "{w:?}");
    assert!((w.gravity - 0.2 / 8.0).abs() < 1e-15, "{w:?}");
    let r2 = indices(0.6, 0.5, 0.1, 2.0, 8.0);
    let w2 = Weights::normalised(&pct, &r2, SymmetryScale::RangeAt45).unwrap();
    assert!((w2.symmetry - 0.5 / 0.6).abs() < 1e-15, "{w2:?}");
    let wl = Weights::normalised(&pct, &r, SymmetryScale::DifferenceAt45).unwrap();
    assert!((wl.symmetry - 0.5 / 0.1).abs() < 1e-12, "{wl:?}");
    // The cost is the weighted sum, the fitness its exp(−·).
    let at = indices(0.2, 0.3, 0.05, 1.0, 4.0);
    let cost = 1.0 * 0.05 + 0.15 * 1.0 + 0.025 * 4.0;
    assert!((w.cost(&at) - cost).abs() < 1e-15);
    assert!((w.fitness(&at) - (-cost).exp()).abs() < 1e-15);
    // At the reference every share counts its percentage.
    let wr = Weights::normalised(&pct, &r, SymmetryScale::DifferenceAt45).unwrap();
    assert!((wr.cost(&r) - 1.0).abs() < 1e-12);
}

#[test]
fn a_zero_reference_is_refused_only_where_its_weight_counts() {
    let r = indices(0.4, 0.5, 0.0, 0.0, f64::INFINITY);
    // Zero percentages need no reference.
    let pct = Percentages::new(10.0, 0.0, 0.0).unwrap();
    let w = Weights::normalised(&pct, &r, SymmetryScale::RangeAt45).unwrap();
    assert_eq!((w.kinetic, w.gravity), (0.0, 0.0));
    assert_eq!(
        Weights::normalised(&pct, &r, SymmetryScale::DifferenceAt45),
        Err(WeightsError::ZeroReference {
            field: "symmetry",
            value: 0.0
        })
    );
    let pct = Percentages::new(0.0, 10.0, 0.0).unwrap();
    assert_eq!(
        Weights::normalised(&pct, &r, SymmetryScale::RangeAt45),
        Err(WeightsError::ZeroReference {
            field: "kinetic",
            value: 0.0
        })
    );
    let pct = Percentages::new(0.0, 0.0, 10.0).unwrap();
    assert_eq!(
        Weights::normalised(&pct, &r, SymmetryScale::RangeAt45),
        Err(WeightsError::ZeroReference {
            field: "gravity",
            value: f64::INFINITY
        })
    );
    let neg = indices(0.4, 0.5, 0.1, -2.0, 1.0);
    assert!(Weights::normalised(&pct, &neg, SymmetryScale::RangeAt45).is_ok());
    let pct = Percentages::new(0.0, 10.0, 0.0).unwrap();
    assert!(matches!(
        Weights::normalised(&pct, &neg, SymmetryScale::RangeAt45),
        Err(WeightsError::ZeroReference {
            field: "kinetic",
            ..
        })
    ));
}

// ---------------------------------------------------------------- problem

#[test]
fn design_parameters_have_their_names() {
    let names = ["phi", "u", "l", "h", "stroke"];
    for (p, name) in DesignParam::ALL.into_iter().zip(names) {
        assert_eq!(p.name(), name);
        assert_eq!(p.to_string(), name);
        assert_eq!(DesignParam::from_name(name), Some(p));
        assert_eq!(p.is_angle(), name == "phi");
    }
    assert_eq!(DesignParam::from_name("x"), None);
}

fn bound(param: DesignParam, lo: f64, hi: f64) -> ParamBound {
    ParamBound { param, lo, hi }
}

fn problem_with(params: Vec<ParamBound>) -> Result<DesignProblem, DesignError> {
    DesignProblem::new(
        GeometryParams::default(),
        params,
        DesignInputs {
            grid: 5,
            ..DesignInputs::default()
        },
        Percentages::new(40.0, 30.0, 30.0).unwrap(),
    )
}

#[test]
fn the_problem_maps_each_parameter_onto_the_geometry() {
    let all = vec![
        bound(DesignParam::SpreadAngle, deg(21.0), deg(69.0)),
        bound(DesignParam::PlateRadius, 0.15, 0.19),
        bound(DesignParam::LinkLength, 0.17, 0.2),
        bound(DesignParam::PivotHeight, 0.14, 0.16),
        bound(DesignParam::Stroke, 0.07, 0.11),
    ];
    let pr = problem_with(all.clone()).unwrap();
    assert_eq!(pr.params(), &all[..]);
    assert_eq!(
        pr.bounds(),
        all.iter().map(|b| (b.lo, b.hi)).collect::<Vec<_>>()
    );
    assert_eq!(pr.inputs().grid, 5);
    let x = [0.6, 0.16, 0.19, 0.15, 0.1];
    let g = pr.geometry_at(&x).unwrap();
    assert_eq!(g.spread_angle(), 0.6);
    assert_eq!(g.plate_radius(), 0.16);
    assert_eq!(g.link_length(), 0.19);
    assert_eq!(g.pivot_height(), 0.15);
    assert!((g.p_max() - g.p_min() - 0.1).abs() < 1e-15);
    // The home slider keeps its share of the stroke (Table 1's), and sits
    // at u + sqrt(ℓ² − h²) of the new geometry.
    let t1 = Geometry::table1();
    let share = (t1.home_slider() - t1.p_min()) / (t1.p_max() - t1.p_min());
    let home = 0.16 + (0.19f64 * 0.19 - 0.15 * 0.15).sqrt();
    assert!((g.home_slider() - home).abs() < 1e-15);
    assert!(
        (g.p_min() - (home - share * 0.1)).abs() < 1e-15,
        "{}",
        g.p_min()
    );
    assert!(
        (g.p_max() - (home + (1.0 - share) * 0.1)).abs() < 1e-15,
        "{}",
        g.p_max()
    );
    // The reference is the base geometry at 45°.
    let r = Indices::compute(&Geometry::table1(), pr.inputs());
    assert_eq!(*pr.reference(), r);
    // indices_at and cost agree with the weights at that geometry.
    let i = pr.indices_at(&x).unwrap();
    assert_eq!(i, Indices::compute(&g, pr.inputs()));
    assert_eq!(pr.cost(&x), pr.weights().cost(&i));
    // A link no longer than the pivot height is no geometry: +∞.
    let pr = problem_with(vec![bound(DesignParam::LinkLength, 0.1, 0.2)]).unwrap();
    assert!(pr.geometry_at(&[0.156]).is_err());
    assert!(pr.geometry_at(&[0.15]).is_err());
    assert_eq!(pr.cost(&[0.15]), f64::INFINITY);
    // Only the varied parameters change.
    let g = pr.geometry_at(&[0.183]).unwrap();
    assert_eq!(*g.params(), *Geometry::table1().params());
}

#[test]
fn a_bad_problem_is_refused_with_the_reason() {
    assert_eq!(problem_with(vec![]).unwrap_err(), DesignError::NoParameters);
    for (lo, hi) in [
        (0.5, 0.5),
        (0.6, 0.5),
        (f64::NAN, 0.5),
        (0.1, f64::INFINITY),
    ] {
        let e = problem_with(vec![bound(DesignParam::PlateRadius, lo, hi)]).unwrap_err();
        let DesignError::Bounds { param, .. } = e else {
            panic!("{lo} {hi}: {e:?}")
        };
        assert_eq!(param, DesignParam::PlateRadius);
    }
    let e = problem_with(vec![
        bound(DesignParam::PlateRadius, 0.1, 0.2),
        bound(DesignParam::Stroke, 0.05, 0.1),
        bound(DesignParam::PlateRadius, 0.1, 0.2),
    ])
    .unwrap_err();
    assert_eq!(e, DesignError::Duplicate(DesignParam::PlateRadius));
    assert!(problem_with(vec![
        bound(DesignParam::PlateRadius, 0.1, 0.2),
        bound(DesignParam::Stroke, 0.05, 0.1),
    ])
    .is_ok());
    let base = GeometryParams {
        p_min: 0.3,
        ..GeometryParams::default()
    };
    let e = DesignProblem::new(
        base,
        vec![bound(DesignParam::Stroke, 0.05, 0.1)],
        DesignInputs::default(),
        Percentages::new(1.0, 0.0, 0.0).unwrap(),
    )
    .unwrap_err();
    assert!(matches!(e, DesignError::Geometry(_)), "{e:?}");
    // The literal scale with a symmetric reference cannot normalise.
    let pr = problem_with(vec![bound(DesignParam::Stroke, 0.05, 0.1)]).unwrap();
    let lit = pr
        .clone()
        .with_symmetry_scale(SymmetryScale::DifferenceAt45)
        .unwrap();
    let r = *lit.reference();
    let want = Weights::normalised(
        &Percentages::new(40.0, 30.0, 30.0).unwrap(),
        &r,
        SymmetryScale::DifferenceAt45,
    )
    .unwrap();
    assert_eq!(*lit.weights(), want);
    assert_ne!(*lit.weights(), *pr.weights());
}

// ---------------------------------------------------------------- indices

/// Slider positions at base pitch `b`, roll `g` from the closure (docs/design.md
/// §2), written out here: joint `q = G + Ry(β)Rx(γ)·u·e`, `p = q·e + sqrt((q·e)² − ‖q‖² + ℓ²)`.
fn sliders(p: &GeometryParams, b: f64, g: f64) -> Option<[f64; 2]> {
    let (sb, cb) = b.sin_cos();
    let (sg, cg) = g.sin_cos();
    let mut out = [0.0; 2];
    for (i, o) in out.iter_mut().enumerate() {
        let sign = if i == 0 { 1.0 } else { -1.0 };
        let e = [p.spread_angle.cos(), sign * p.spread_angle.sin(), 0.0];
        // R·e for R = Ry(β)·Rx(γ).
        let rx = [e[0], cg * e[1], sg * e[1]];
        let re = [cb * rx[0] + sb * rx[2], rx[1], -sb * rx[0] + cb * rx[2]];
        let q = [
            p.plate_radius * re[0],
            p.plate_radius * re[1],
            p.pivot_height + p.plate_radius * re[2],
        ];
        let qe = q[0] * e[0] + q[1] * e[1];
        let qq = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
        let disc = qe * qe - qq + p.link_length * p.link_length;
        if disc < 0.0 {
            return None;
        }
        *o = qe + disc.sqrt();
    }
    Some(out)
}

/// The first angle from 0 in direction `dir` where `inside` stops holding,
/// by a scan and bisection.
fn first_exit(inside: impl Fn(f64) -> bool, dir: f64) -> f64 {
    let mut a = 0.0;
    let step = 1e-3;
    while inside(a + dir * step) {
        a += dir * step;
    }
    let mut b = a + dir * step;
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if inside(m) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn the_range_indices_are_where_a_slider_meets_its_stroke() {
    for phi in [25.0, 41.9, 60.0] {
        let g = Geometry::table1_at(deg(phi)).unwrap();
        let p = *g.params();
        let inside = |b: f64, r: f64| {
            sliders(&p, b, r).is_some_and(|s| s.iter().all(|&x| x >= p.p_min && x <= p.p_max))
        };
        let pitch_up = -first_exit(|b| inside(b, 0.0), -1.0);
        let pitch_down = first_exit(|b| inside(b, 0.0), 1.0);
        let roll_left = first_exit(|r| inside(0.0, r), 1.0);
        let roll_right = -first_exit(|r| inside(0.0, r), -1.0);
        let inputs = DesignInputs {
            grid: 3,
            symmetry_pitch_weight: 2.0,
            symmetry_roll_weight: 0.5,
            ..DesignInputs::default()
        };
        let i = Indices::compute(&g, &inputs);
        let tol = 1e-9;
        assert!(
            (i.pitch_up_max - pitch_up).abs() < tol,
            "φ {phi}: {} vs {pitch_up}",
            i.pitch_up_max
        );
        assert!(
            (i.pitch_down_max - pitch_down).abs() < tol,
            "φ {phi}: {} vs {pitch_down}",
            i.pitch_down_max
        );
        assert!(
            (i.roll_left_max - roll_left).abs() < tol,
            "φ {phi}: {} vs {roll_left}",
            i.roll_left_max
        );
        assert!(
            (i.roll_right_max - roll_right).abs() < tol,
            "φ {phi}: {} vs {roll_right}",
            i.roll_right_max
        );
        // Nose up is both sliders at p_min.
        let s = sliders(&p, -pitch_up, 0.0).unwrap();
        assert!(
            (s[0] - p.p_min).abs() < 1e-9 && (s[1] - p.p_min).abs() < 1e-9,
            "{s:?}"
        );
        // Δ = |w_r·β_max − w_p·γ_max| with distinct weights.
        let want = (0.5 * pitch_up - 2.0 * roll_left).abs();
        assert!((i.symmetry - want).abs() < 1e-8, "{} vs {want}", i.symmetry);
    }
}

#[test]
fn the_gravity_index_is_attained_at_its_argmax_pose() {
    let inputs = DesignInputs {
        grid: 7,
        ..DesignInputs::default()
    };
    let g = Geometry::table1();
    let i = Indices::compute(&g, &inputs);
    assert_eq!(i.skipped_points, 0);
    // The gradient of the centre-of-mass height h_c = −H_x sin β + H_z cos β cos γ
    // with respect to each slider, by finite differences of the closure in
    // angle space: ∇_p h_c = (∂h/∂(β,γ))·J.
    let x2 = cueing::kinematics::X2::new(g);
    let a = i.gravity_argmax;
    let jac = x2.jacobian(a).unwrap();
    let hc = |b: f64, r: f64| -inputs.com_x * b.sin() + inputs.com_z * b.cos() * r.cos();
    let e = 1e-6;
    let dh_db = (hc(a.pitch + e, a.roll) - hc(a.pitch - e, a.roll)) / (2.0 * e);
    let dh_dg = (hc(a.pitch, a.roll + e) - hc(a.pitch, a.roll - e)) / (2.0 * e);
    let grad = (0..2)
        .map(|k| (dh_db * jac[(0, k)] + dh_dg * jac[(1, k)]).abs())
        .fold(0.0, f64::max);
    let want = inputs.mass * cueing::frames::G0 * grad;
    assert!(
        (i.gravity - want).abs() < 1e-6 * want,
        "{} vs {want}",
        i.gravity
    );
    // The argmax is a grid point: its sliders are on the 7-point grid.
    let s = x2.inverse(a).unwrap();
    for x in s {
        let t = (x - g.p_min()) / (g.p_max() - g.p_min()) * 6.0;
        assert!((t - t.round()).abs() < 1e-6, "{s:?}");
    }
    // A grid of 0 or 1 is taken as 2 (the stroke's ends).
    let two = Indices::compute(&g, &DesignInputs { grid: 2, ..inputs });
    for n in [0, 1] {
        assert_eq!(
            Indices::compute(&g, &DesignInputs { grid: n, ..inputs }),
            two
        );
    }
    assert!(two.kinetic > 0.0 && two.gravity > 0.0);
}

#[test]
fn a_sweep_leaves_out_the_angles_that_make_no_geometry() {
    let g = Geometry::table1();
    let inputs = DesignInputs {
        grid: 3,
        ..DesignInputs::default()
    };
    let s = sweep_spread_angle(&g, &inputs, [deg(30.0), deg(95.0), -0.1, deg(50.0)]);
    assert_eq!(s.len(), 2);
    assert_eq!(s[0].0, deg(30.0));
    assert_eq!(s[1].0, deg(50.0));
    assert_eq!(
        s[1].1,
        Indices::compute(&g.with_spread_angle(deg(50.0)).unwrap(), &inputs)
    );
}

// ---------------------------------------------------------------- brent

/// A cost, its bounds and where its minimum is.
type Case<'a> = (&'a dyn Fn(f64) -> f64, f64, f64, f64);

#[test]
fn the_one_dimensional_minimisers_find_known_minima() {
    let cases: [Case; 6] = [
        (&|x: f64| (x - 0.7) * (x - 0.7) + 2.0, -1.0, 2.0, 0.7),
        (&|x: f64| (x + 0.25).abs(), -1.0, 2.0, -0.25),
        (
            &|x: f64| (x - 1.2).powi(4) - x,
            0.0,
            3.0,
            1.2 + 0.25f64.cbrt(),
        ),
        (&|x: f64| x.cos(), 0.5, 5.0, std::f64::consts::PI),
        // Minima on a bound.
        (&|x: f64| x, 1.0, 4.0, 1.0),
        (&|x: f64| -x, 1.0, 4.0, 4.0),
    ];
    for (k, (f, a, b, want)) in cases.into_iter().enumerate() {
        for (lo, hi) in [(a, b), (b, a)] {
            let m = brent(f, lo, hi, 1e-9);
            assert!(
                (m.x - want).abs() < 1e-6,
                "case {k}: brent {} vs {want}",
                m.x
            );
            assert_eq!(m.fx, f(m.x), "case {k}");
            let g = golden_section(f, lo, hi, 1e-9);
            assert!(
                (g.x - want).abs() < 1e-6,
                "case {k}: golden {} vs {want}",
                g.x
            );
            assert_eq!(g.fx, f(g.x), "case {k}");
            assert!(g.x >= a.min(b) && g.x <= a.max(b));
        }
    }
}

#[test]
fn brent_takes_parabolic_steps_and_counts_its_evaluations() {
    let calls = std::cell::Cell::new(0usize);
    let f = |x: f64| {
        calls.set(calls.get() + 1);
        (x - 0.3).powi(2) + 0.1 * (x - 0.3).powi(3)
    };
    let m = brent(f, -1.0, 1.0, 1e-10);
    assert_eq!(m.evaluations, calls.get());
    assert!((m.x - 0.3).abs() < 1e-7, "{}", m.x);
    // Golden sections alone need about 50 evaluations for 2/1e-10; the
    // parabolic steps need far fewer.
    assert!(m.evaluations < 25, "{}", m.evaluations);
    calls.set(0);
    let g = golden_section(f, -1.0, 1.0, 1e-10);
    assert_eq!(g.evaluations, calls.get());
    // Golden section: each step keeps 0.618 of the bracket; count the steps
    // to shrink 2 below 1e-10.
    let mut width = 2.0f64;
    let mut n = 2;
    while width > 1e-10 {
        width *= 1.0 - 0.381_966_011_250_105_1;
        n += 1;
    }
    assert!(
        (g.evaluations as i64 - n as i64).abs() <= 1,
        "{} vs {n}",
        g.evaluations
    );
    assert!((g.x - 0.3).abs() < 1e-7);
    // The tolerance is in x: a coarse one stops early but still brackets.
    let coarse = brent(|x| (x - 0.3).powi(2), -1.0, 1.0, 1e-2);
    assert!((coarse.x - 0.3).abs() < 1e-2, "{}", coarse.x);
    let coarse_g = golden_section(|x| (x - 0.3).powi(2), -1.0, 1.0, 1e-2);
    assert!((coarse_g.x - 0.3).abs() < 1e-2);
    assert!(coarse_g.evaluations < 20, "{}", coarse_g.evaluations);
}

// ---------------------------------------------------------------- GA

fn quick() -> GaConfig {
    GaConfig {
        population: 12,
        generations: 15,
        ..GaConfig::default()
    }
}

#[test]
fn the_ga_refuses_bad_settings_by_name() {
    let b = [(0.0, 1.0)];
    let f = |x: &[f64]| x[0];
    let cases: [(GaConfig, &str); 8] = [
        (
            GaConfig {
                population: 1,
                ..quick()
            },
            "population",
        ),
        (
            GaConfig {
                elitism: 12,
                ..quick()
            },
            "elitism",
        ),
        (
            GaConfig {
                tournament: 0,
                ..quick()
            },
            "tournament",
        ),
        (
            GaConfig {
                crossover_rate: 1.1,
                ..quick()
            },
            "crossover_rate",
        ),
        (
            GaConfig {
                crossover_rate: -0.1,
                ..quick()
            },
            "crossover_rate",
        ),
        (
            GaConfig {
                mutation_rate: 1.5,
                ..quick()
            },
            "mutation_rate",
        ),
        (
            GaConfig {
                mutation_scale: -0.1,
                ..quick()
            },
            "mutation_scale/blend_alpha",
        ),
        (
            GaConfig {
                blend_alpha: f64::NAN,
                ..quick()
            },
            "mutation_scale/blend_alpha",
        ),
    ];
    for (cfg, name) in cases {
        let e = minimise_ga(f, &b, &cfg, |_| {}).unwrap_err();
        let GaError::Config { field, .. } = e else {
            panic!("{e:?}")
        };
        assert_eq!(field, name);
    }
    // The edges of the ranges are allowed.
    for cfg in [
        GaConfig {
            population: 2,
            elitism: 1,
            ..quick()
        },
        GaConfig {
            elitism: 11,
            ..quick()
        },
        GaConfig {
            tournament: 1,
            crossover_rate: 0.0,
            mutation_rate: 1.0,
            ..quick()
        },
        GaConfig {
            crossover_rate: 1.0,
            mutation_rate: 0.0,
            mutation_scale: 0.0,
            blend_alpha: 0.0,
            ..quick()
        },
    ] {
        assert!(minimise_ga(f, &b, &cfg, |_| {}).is_ok(), "{cfg:?}");
    }
    assert!(matches!(
        minimise_ga(f, &[], &quick(), |_| {}),
        Err(GaError::Config {
            field: "bounds",
            ..
        })
    ));
    for bad in [
        (1.0, 1.0),
        (2.0, 1.0),
        (0.0, f64::INFINITY),
        (f64::NAN, 1.0),
    ] {
        let e = minimise_ga(f, &[(0.0, 1.0), bad], &quick(), |_| {}).unwrap_err();
        assert!(
            matches!(e, GaError::Bounds { index: 1, .. }),
            "{bad:?}: {e:?}"
        );
    }
}

#[test]
fn the_ga_keeps_its_books() {
    let cfg = quick();
    let b = [(-2.0, 2.0), (1.0, 3.0)];
    let mut seen = Vec::new();
    let calls = std::cell::Cell::new(0usize);
    let r = minimise_ga(
        |x| {
            calls.set(calls.get() + 1);
            assert!(
                x[0] >= -2.0 && x[0] <= 2.0 && x[1] >= 1.0 && x[1] <= 3.0,
                "{x:?}"
            );
            (x[0] - 0.5).powi(2) + (x[1] - 2.5).powi(2)
        },
        &b,
        &cfg,
        |g| seen.push(g.clone()),
    )
    .unwrap();
    // Every generation after the first scores all but the elite.
    let want = cfg.population + cfg.generations * (cfg.population - cfg.elitism);
    assert_eq!(r.evaluations, want);
    assert_eq!(calls.get(), want);
    assert_eq!(seen, r.history);
    for (k, g) in r.history.iter().enumerate() {
        assert_eq!(g.generation, k);
        assert_eq!(g.best_fitness, (-g.best_cost).exp());
        let c = (g.best_x[0] - 0.5).powi(2) + (g.best_x[1] - 2.5).powi(2);
        assert!((c - g.best_cost).abs() < 1e-12, "{g:?}");
        assert!(g.mean_cost >= g.best_cost && g.mean_cost.is_finite());
    }
    let last = r.history.last().unwrap();
    assert_eq!(last.best_cost, r.best_cost);
    assert_eq!(last.best_x, r.best_x);
    assert!(r.history[0].best_cost > r.best_cost, "it improved");
}

#[test]
fn the_ga_treats_nan_as_worst_and_averages_finite_costs_only() {
    // Half the box is NaN, a quarter +∞: the best is found in the rest and
    // the mean is over finite costs.
    let f = |x: &[f64]| {
        if x[0] < 0.0 {
            f64::NAN
        } else if x[0] > 0.5 {
            f64::INFINITY
        } else {
            (x[0] - 0.2).abs()
        }
    };
    let r = minimise_ga(f, &[(-1.0, 1.0)], &GaConfig { seed: 5, ..quick() }, |_| {}).unwrap();
    assert!(r.best_cost.is_finite() && r.best_x[0] >= 0.0 && r.best_x[0] <= 0.5);
    for g in &r.history {
        assert!(
            g.mean_cost.is_finite() && g.mean_cost <= 0.3 + 1e-12,
            "{g:?}"
        );
    }
    // All NaN: the best cost is +∞ and so is the mean.
    let r = minimise_ga(|_| f64::NAN, &[(0.0, 1.0)], &quick(), |_| {}).unwrap();
    assert_eq!(r.best_cost, f64::INFINITY);
    assert!(r.history.iter().all(|g| g.mean_cost == f64::INFINITY));
}

#[test]
fn without_crossover_or_mutation_the_ga_only_selects() {
    // Children are copies of tournament winners: the best never changes
    // from the initial population's.
    let cfg = GaConfig {
        crossover_rate: 0.0,
        mutation_rate: 0.0,
        ..quick()
    };
    let r = minimise_ga(|x| x[0], &[(0.0, 1.0)], &cfg, |_| {}).unwrap();
    assert!(r
        .history
        .iter()
        .all(|g| g.best_cost == r.history[0].best_cost));
    // Selection pressure: the mean falls to the best (tournaments of 3
    // copy the better ones).
    let last = r.history.last().unwrap();
    assert!(last.mean_cost < r.history[0].mean_cost, "{r:?}");
    // With a tournament of 1 selection is blind: the mean does not fall to
    // the best within 15 generations.
    let blind = GaConfig {
        tournament: 1,
        elitism: 0,
        ..cfg
    };
    let r1 = minimise_ga(|x| x[0], &[(0.0, 1.0)], &blind, |_| {}).unwrap();
    let tight = |r: &cueing::design::GaResult| {
        let l = r.history.last().unwrap();
        l.mean_cost - l.best_cost
    };
    assert!(tight(&r) < tight(&r1), "{} vs {}", tight(&r), tight(&r1));
}

#[test]
fn mutation_alone_explores_and_crossover_alone_blends() {
    // Mutation only: the GA finds a minimum away from the initial samples.
    let cfg = GaConfig {
        crossover_rate: 0.0,
        mutation_rate: 1.0,
        mutation_scale: 0.2,
        population: 20,
        generations: 40,
        ..GaConfig::default()
    };
    let f = |x: &[f64]| (x[0] - 0.123).abs();
    let r = minimise_ga(f, &[(0.0, 1.0)], &cfg, |_| {}).unwrap();
    assert!(r.best_cost < 2e-3, "{}", r.best_cost);
    assert!(r.best_cost < r.history[0].best_cost);
    // Crossover only with α = 0: children lie between their parents, so
    // nothing leaves the initial population's span.
    let cfg = GaConfig {
        crossover_rate: 1.0,
        mutation_rate: 0.0,
        blend_alpha: 0.0,
        ..quick()
    };
    let lo_seen = std::cell::Cell::new(f64::INFINITY);
    let hi_seen = std::cell::Cell::new(f64::NEG_INFINITY);
    let mut first = true;
    let mut span = (0.0, 0.0);
    let r = minimise_ga_batch_span(&cfg, &lo_seen, &hi_seen, &mut first, &mut span);
    assert!(lo_seen.get() >= span.0 - 1e-15 && hi_seen.get() <= span.1 + 1e-15);
    assert!(r.best_cost.is_finite());
}

/// Runs the GA on `x → |x − 0.9|` recording the initial population's span
/// and every later candidate's extremes.
fn minimise_ga_batch_span(
    cfg: &GaConfig,
    lo_seen: &std::cell::Cell<f64>,
    hi_seen: &std::cell::Cell<f64>,
    first: &mut bool,
    span: &mut (f64, f64),
) -> cueing::design::GaResult {
    cueing::design::minimise_ga_batch(
        |xs| {
            let v: Vec<f64> = xs.iter().map(|x| x[0]).collect();
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            if *first {
                *span = (lo, hi);
                *first = false;
            } else {
                lo_seen.set(lo_seen.get().min(lo));
                hi_seen.set(hi_seen.get().max(hi));
            }
            v.iter().map(|x| (x - 0.9).abs()).collect()
        },
        &[(0.0, 1.0)],
        cfg,
        |_| {},
    )
    .unwrap()
}

#[test]
fn brent_stops_within_its_tolerance_and_not_much_sooner() {
    // Kinks, where parabolic steps do not help: the answer is within `tol`
    // of the minimum, and the cost evaluations grow as the tolerance shrinks.
    for c in [0.3137, -0.52, 0.0071, 0.77] {
        for tol in [1e-2, 1e-3, 1e-4] {
            let m = brent(|x| (x - c).abs(), -1.0, 1.0, tol);
            assert!((m.x - c).abs() < tol, "c {c}, tol {tol}: {}", m.x);
            let g = golden_section(|x| (x - c).abs(), -1.0, 1.0, tol);
            assert!((g.x - c).abs() < tol, "c {c}, tol {tol}: {}", g.x);
        }
        let coarse = brent(|x| (x - c).abs(), -1.0, 1.0, 1e-2).evaluations;
        let fine = brent(|x| (x - c).abs(), -1.0, 1.0, 1e-8).evaluations;
        assert!(fine > coarse + 5, "c {c}: {coarse} then {fine}");
    }
}

#[test]
fn grid_points_no_pose_reaches_are_counted_as_skipped() {
    // A stroke longer than the links allow: 0.15–0.35 m on Table 1's other
    // dimensions, on the default 21-point grid (step 0.01 m; the indices walk
    // the half grid p1 ≤ p2, 231 points).
    let params = GeometryParams {
        p_min: 0.15,
        p_max: 0.35,
        ..GeometryParams::default()
    };
    let g = params.validate().unwrap();
    let inputs = DesignInputs::default();
    assert_eq!(inputs.grid, 21);
    let i = Indices::compute(&g, &inputs);
    let (h, u, l) = (params.pivot_height, params.plate_radius, params.link_length);
    let at = |k: usize| 0.15 + 0.2 * k as f64 / 20.0;
    // Certainly unreachable: a slider farther from the pivot G than u + ℓ
    // (its plate joint lies on the sphere of radius u about G, at height h
    // above the rail). Certainly reachable: both sliders inside Table 1's own
    // stroke, 0.203–0.2925 m, where Table 1 skips no point.
    let out_of_reach = |p: f64| (p * p + h * h).sqrt() - u > l;
    let in_table1 = |p: f64| (0.203..=0.2925).contains(&p);
    let (mut must_skip, mut must_keep, mut half) = (0, 0, 0);
    for a in 0..21 {
        for b in a..21 {
            half += 1;
            let (p1, p2) = (at(a), at(b));
            if out_of_reach(p1) || out_of_reach(p2) {
                must_skip += 1;
            }
            if in_table1(p1) && in_table1(p2) {
                must_keep += 1;
            }
        }
    }
    assert_eq!((half, must_skip, must_keep), (231, 78, 45));
    assert!(
        (must_skip..=half - must_keep).contains(&i.skipped_points),
        "{} skipped, expected {must_skip} to {}",
        i.skipped_points,
        half - must_keep
    );
    // Table 1 itself: every point has a pose.
    let t1 = Indices::compute(&Geometry::table1(), &inputs);
    assert_eq!(t1.skipped_points, 0);
}
