//! Design indices, weights, the GA and its deterministic check (issue 3).

use cueing::design::{
    brent, golden_section, minimise_ga, sweep_spread_angle, DesignError, DesignInputs, DesignParam,
    DesignProblem, GaConfig, Indices, ParamBound, Percentages,
};
use cueing::kinematics::{BaseAngles, Geometry, GeometryParams, X2};

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn phi_bound() -> ParamBound {
    ParamBound {
        param: DesignParam::SpreadAngle,
        lo: deg(21.0),
        hi: deg(69.0),
    }
}

fn problem(weights: &str) -> DesignProblem {
    DesignProblem::new(
        GeometryParams::default(),
        vec![phi_bound()],
        DesignInputs::default(),
        Percentages::parse(weights).unwrap(),
    )
    .unwrap()
}

/// GA and Brent on the same 1-D cost; returns both optima in degrees.
fn ga_and_brent(weights: &str, seed: u64) -> (f64, f64) {
    let pr = problem(weights);
    let cfg = GaConfig {
        seed,
        ..GaConfig::default()
    };
    let ga = minimise_ga(|x| pr.cost(x), &pr.bounds(), &cfg, |_| {}).unwrap();
    let b = brent(|x| pr.cost(&[x]), deg(21.0), deg(69.0), 1e-8);
    (ga.best_x[0].to_degrees(), b.x.to_degrees())
}

#[test]
fn symmetric_workspace_near_41_9_degrees() {
    let pr = problem("100,0,0");
    let b = brent(|x| pr.cost(&[x]), deg(21.0), deg(69.0), 1e-9);
    let g = golden_section(|x| pr.cost(&[x]), deg(21.0), deg(69.0), 1e-9);
    eprintln!(
        "symmetric φ: brent {:.4}°, golden {:.4}°",
        b.x.to_degrees(),
        g.x.to_degrees()
    );
    assert!((b.x - g.x).abs().to_degrees() < 1e-4);
    assert!((b.x.to_degrees() - 41.9).abs() < 0.1);
    let i = pr.indices_at(&[b.x]).unwrap();
    assert!((i.pitch_up_max - i.roll_left_max).abs() < 1e-6);
}

#[test]
fn ga_agrees_with_brent_to_a_hundredth_of_a_degree() {
    for w in ["100,0,0", "80,10,10", "10,80,10", "10,10,80", "40,30,30"] {
        let (ga, br) = ga_and_brent(w, 7);
        eprintln!("weights {w}: GA {ga:.4}°, Brent {br:.4}°");
        assert!((ga - br).abs() < 0.01, "weights {w}: GA {ga} vs Brent {br}");
    }
    // Emphasis moves the optimum the published way: kinetic toward small φ,
    // gravity toward its own minimum, symmetry stays at the symmetric point.
    let (kin, _) = ga_and_brent("10,80,10", 3);
    let (sym, _) = ga_and_brent("80,10,10", 3);
    let (grav, _) = ga_and_brent("10,10,80", 3);
    assert!(kin < grav && grav < sym, "{kin} {grav} {sym}");
    assert!((sym - 41.9).abs() < 0.1);
}

#[test]
fn ga_is_deterministic_and_its_history_is_best_so_far() {
    let pr = problem("80,10,10");
    let cfg = GaConfig {
        seed: 42,
        ..GaConfig::default()
    };
    let mut seen = Vec::new();
    let a = minimise_ga(
        |x| pr.cost(x),
        &pr.bounds(),
        &cfg,
        |g| seen.push(g.best_cost),
    )
    .unwrap();
    let b = minimise_ga(|x| pr.cost(x), &pr.bounds(), &cfg, |_| {}).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.history.len(), cfg.generations + 1);
    assert_eq!(seen.len(), cfg.generations + 1);
    for w in a.history.windows(2) {
        assert!(w[1].best_cost <= w[0].best_cost);
    }
    assert_eq!(a.history.last().unwrap().best_cost, a.best_cost);
    let c = minimise_ga(
        |x| pr.cost(x),
        &pr.bounds(),
        &GaConfig { seed: 43, ..cfg },
        |_| {},
    )
    .unwrap();
    assert_ne!(a.history, c.history, "another seed, another search");
    assert!((a.best_x[0] - c.best_x[0]).abs().to_degrees() < 0.01);
}

#[test]
fn literal_symmetry_scale_makes_symmetry_dominate() {
    let pr = DesignProblem::new(
        GeometryParams::default(),
        vec![phi_bound()],
        DesignInputs::default(),
        Percentages::parse("10,80,10").unwrap(),
    )
    .unwrap()
    .with_symmetry_scale(cueing::design::SymmetryScale::DifferenceAt45)
    .unwrap();
    let b = brent(|x| pr.cost(&[x]), deg(21.0), deg(69.0), 1e-8);
    assert!(
        (b.x.to_degrees() - 41.9).abs() < 0.1,
        "{}",
        b.x.to_degrees()
    );
}

#[test]
fn cost_is_the_weight_sum_at_the_reference() {
    // With the literal (2.33) scale every index weighs exactly its share at 45°.
    let lit = cueing::design::SymmetryScale::DifferenceAt45;
    let mk = |w: &str, scale: cueing::design::SymmetryScale| {
        DesignProblem::new(
            GeometryParams::default(),
            vec![phi_bound()],
            DesignInputs::default(),
            Percentages::parse(w).unwrap(),
        )
        .unwrap()
        .with_symmetry_scale(scale)
        .unwrap()
    };
    assert!((mk("40,30,30", lit).cost(&[deg(45.0)]) - 1.0).abs() < 1e-12);
    assert!((mk("80,10,0", lit).cost(&[deg(45.0)]) - 0.9).abs() < 1e-12);
    // With the default scale the symmetry share is Δ/max(β_max, γ_max) at 45°.
    let pr = mk("80,10,10", Default::default());
    let r = *pr.reference();
    let want = 0.8 * r.symmetry / r.pitch_up_max.max(r.roll_left_max) + 0.2;
    assert!((pr.cost(&[deg(45.0)]) - want).abs() < 1e-12);
    let i = pr.indices_at(&[deg(45.0)]).unwrap();
    assert!((pr.weights().fitness(&i) - (-want).exp()).abs() < 1e-12);
}

#[test]
fn kinetic_index_rises_with_phi() {
    let g = Geometry::table1();
    let sweep = sweep_spread_angle(
        &g,
        &DesignInputs::default(),
        (0..=48).map(|k| deg(21.0 + k as f64)),
    );
    assert_eq!(sweep.len(), 49);
    for w in sweep.windows(2) {
        assert!(
            w[1].1.kinetic > w[0].1.kinetic,
            "T falls between {:.1}° and {:.1}°",
            w[0].0.to_degrees(),
            w[1].0.to_degrees()
        );
    }
    // With equal inertias the trend is not monotonic (the minimum is inside).
    let eq = DesignInputs {
        inertia_roll: 45.0,
        inertia_pitch: 45.0,
        ..DesignInputs::default()
    };
    let s2 = sweep_spread_angle(&g, &eq, (0..=48).map(|k| deg(21.0 + k as f64)));
    let (kmin, _) = s2
        .iter()
        .enumerate()
        .min_by(|a, b| a.1 .1.kinetic.total_cmp(&b.1 .1.kinetic))
        .unwrap();
    assert!(kmin > 0 && kmin < 48);
}

#[test]
fn gravity_index_has_an_interior_minimum() {
    let pr = problem("0,0,100");
    let b = brent(|x| pr.cost(&[x]), deg(21.0), deg(69.0), 1e-8);
    let i = DesignInputs::default();
    eprintln!(
        "gravity minimum at φ = {:.3}° for H = ({}, {}) m",
        b.x.to_degrees(),
        i.com_x,
        i.com_z
    );
    assert!(b.x > deg(22.0) && b.x < deg(68.0));
    let at = |phi: f64| pr.cost(&[phi]);
    assert!(at(deg(21.0)) > b.fx && at(deg(69.0)) > b.fx);
}

#[test]
fn half_grid_equals_a_brute_force_full_grid() {
    let inputs = DesignInputs {
        grid: 9,
        ..DesignInputs::default()
    };
    for phi in [25.0, 45.0, 63.0] {
        let g = Geometry::table1_at(deg(phi)).unwrap();
        let idx = Indices::compute(&g, &inputs);
        let x2 = X2::new(g);
        let (mut t, mut grad) = (0.0f64, 0.0f64);
        for i in 0..9 {
            for j in 0..9 {
                let p = [
                    g.p_min() + (g.p_max() - g.p_min()) * i as f64 / 8.0,
                    g.p_min() + (g.p_max() - g.p_min()) * j as f64 / 8.0,
                ];
                let pose: BaseAngles = x2.forward_from_home(p).unwrap();
                let jac = x2.jacobian(pose).unwrap();
                // Brute force over the four corners of the slider-speed box.
                for s1 in [-1.0, 1.0] {
                    for s2 in [-1.0, 1.0] {
                        let v = inputs.slider_speed;
                        let bd = (jac[(0, 0)] * s1 + jac[(0, 1)] * s2) * v;
                        let gd = (jac[(1, 0)] * s1 + jac[(1, 1)] * s2) * v;
                        t = t.max(
                            0.5 * (inputs.inertia_roll * gd * gd + inputs.inertia_pitch * bd * bd),
                        );
                    }
                }
                // Gradient of the centre-of-mass height by finite differences.
                let hc = |q: BaseAngles| {
                    -q.pitch.sin() * inputs.com_x + q.pitch.cos() * q.roll.cos() * inputs.com_z
                };
                for k in 0..2 {
                    let e = 4e-10; // within the stroke tolerance at the stroke ends
                    let (mut pp, mut pm) = (p, p);
                    pp[k] += e;
                    pm[k] -= e;
                    let (Ok(a), Ok(b)) = (x2.forward(pp, pose), x2.forward(pm, pose)) else {
                        continue;
                    };
                    grad = grad.max(((hc(a) - hc(b)) / (2.0 * e)).abs());
                }
            }
        }
        let gravity = inputs.mass * cueing::frames::G0 * grad;
        assert!(
            (idx.kinetic - t).abs() < 1e-9 * t,
            "φ {phi}: T {} vs {}",
            idx.kinetic,
            t
        );
        assert!(
            (idx.gravity - gravity).abs() < 1e-5 * gravity,
            "φ {phi}: ∇V {} vs {}",
            idx.gravity,
            gravity
        );
        assert_eq!(idx.skipped_points, 0);
    }
}

#[test]
fn ga_optimises_several_parameters() {
    let bounds = vec![
        phi_bound(),
        ParamBound {
            param: DesignParam::PlateRadius,
            lo: 0.15,
            hi: 0.19,
        },
        ParamBound {
            param: DesignParam::Stroke,
            lo: 0.07,
            hi: 0.11,
        },
    ];
    let pr = DesignProblem::new(
        GeometryParams::default(),
        bounds,
        DesignInputs::default(),
        Percentages::parse("80,10,10").unwrap(),
    )
    .unwrap();
    let r = minimise_ga(|x| pr.cost(x), &pr.bounds(), &GaConfig::default(), |_| {}).unwrap();
    // At least as good as the best spread angle with the other parameters at Table 1.
    let one = problem("80,10,10");
    let b = brent(|x| one.cost(&[x]), deg(21.0), deg(69.0), 1e-8);
    let table1_u = GeometryParams::default().plate_radius;
    let table1_stroke = 0.2925 - 0.203;
    let at_table1 = pr.cost(&[b.x, table1_u, table1_stroke]);
    assert!(
        (at_table1 - b.fx).abs() < 1e-12,
        "same cost at the same geometry"
    );
    assert!(
        r.best_cost <= b.fx + 1e-9,
        "3-D GA {} vs 1-D optimum {}",
        r.best_cost,
        b.fx
    );
    for (x, pb) in r.best_x.iter().zip(pr.params()) {
        assert!(*x >= pb.lo && *x <= pb.hi);
    }
    let g = pr.geometry_at(&r.best_x).unwrap();
    assert!((g.plate_radius() - r.best_x[1]).abs() < 1e-15);
    assert!((g.p_max() - g.p_min() - r.best_x[2]).abs() < 1e-12);
}

#[test]
fn bad_problems_are_rejected() {
    let bad = ParamBound {
        param: DesignParam::SpreadAngle,
        lo: 1.0,
        hi: 0.5,
    };
    let e = DesignProblem::new(
        GeometryParams::default(),
        vec![bad],
        DesignInputs::default(),
        Percentages::parse("80,10,10").unwrap(),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        DesignError::Bounds {
            param: DesignParam::SpreadAngle,
            ..
        }
    ));
    assert!(e.to_string().contains("phi"));
    let e = DesignProblem::new(
        GeometryParams::default(),
        vec![phi_bound(), phi_bound()],
        DesignInputs::default(),
        Percentages::parse("80,10,10").unwrap(),
    )
    .unwrap_err();
    assert!(matches!(e, DesignError::Duplicate(_)));
    assert!(Percentages::parse("0,0,0").is_err());
    assert!(Percentages::parse("a,b,c").is_err());
    // An infeasible geometry costs +∞ rather than NaN.
    let pr = DesignProblem::new(
        GeometryParams::default(),
        vec![ParamBound {
            param: DesignParam::LinkLength,
            lo: 0.1,
            hi: 0.2,
        }],
        DesignInputs::default(),
        Percentages::parse("80,10,10").unwrap(),
    )
    .unwrap();
    assert_eq!(pr.cost(&[0.12]), f64::INFINITY);
}
