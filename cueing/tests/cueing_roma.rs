//! ROMA's scalar problem: the closed-form answer is the constrained optimum
//! (against an independent brute-force minimisation) and its reported case
//! and multipliers satisfy the KKT conditions K1–K4 (dissertation 3.3.1).

use cueing::bounds::Interval;
use cueing::roma::{solve, solve_tracking, AxisConstraints, AxisSolution, KktCase, Multipliers};
use proptest::prelude::*;

#[derive(Debug, Clone, Copy)]
struct Case {
    b: f64,
    c: f64,
    w: f64,
    theta_k: f64,
    theta_km1: f64,
    lo: f64,
    hi: f64,
    rate: f64,
    accel: f64,
    t: f64,
}

fn case() -> impl Strategy<Value = Case> {
    (
        -1.0..1.0f64,
        -0.2..0.2f64,
        prop_oneof![Just(0.0), 0.0..10.0f64, 0.0..1e4f64],
        0.0..1.0f64,
        -0.02..0.02f64,
        -0.5..0.0f64,
        0.0..0.5f64,
        0.1..3.0f64,
        0.5..20.0f64,
        prop_oneof![Just(0.01), Just(0.001), 0.001..0.01f64],
        any::<bool>(),
    )
        .prop_map(|(b, dc, w, frac, dv, lo, hi, rate, accel, t, c_near)| {
            let theta_k = lo + frac * (hi - lo);
            let theta_km1 = theta_k - dv * t / 0.01;
            // c is either near the predicted pose (as in the stage) or anywhere.
            let c = if c_near {
                2.0 * theta_k - theta_km1 + dc * t * t
            } else {
                dc * 5.0
            };
            Case {
                b,
                c,
                w,
                theta_k,
                theta_km1,
                lo,
                hi,
                rate,
                accel,
                t,
            }
        })
}

fn f(c: &Case, x: f64) -> f64 {
    (x - c.b).powi(2) + c.w * (x - c.c).powi(2)
}

/// The feasible interval computed here from the raw constraints.
fn raw_bounds(c: &Case) -> (f64, f64) {
    let r = c.rate * c.t;
    let a = c.accel * c.t * c.t;
    let pred = 2.0 * c.theta_k - c.theta_km1;
    // Largest step s toward a bound at distance d with s + s²/(2a) ≤ d.
    let brake = |d: f64| {
        if d >= 0.0 {
            (a * a + 2.0 * a * d).sqrt() - a
        } else {
            d
        }
    };
    let lo =
        c.lo.max(c.theta_k - r)
            .max(pred - a)
            .max(c.theta_k - brake(c.theta_k - c.lo));
    let hi =
        c.hi.min(c.theta_k + r)
            .min(pred + a)
            .min(c.theta_k + brake(c.hi - c.theta_k));
    (lo, hi)
}

/// Brute force: bisection on the sign of f' over [lo, hi] (f is convex),
/// independent of the closed form.
fn brute_min(c: &Case, lo: f64, hi: f64) -> f64 {
    let df = |x: f64| 2.0 * (x - c.b) + 2.0 * c.w * (x - c.c);
    if df(lo) >= 0.0 {
        return lo;
    }
    if df(hi) <= 0.0 {
        return hi;
    }
    let (mut a, mut b) = (lo, hi);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if df(m) > 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

fn constraints(c: &Case) -> AxisConstraints {
    AxisConstraints::new(
        c.theta_k,
        c.theta_km1,
        Interval::new(c.lo, c.hi),
        c.rate,
        c.accel,
        c.t,
    )
}

/// K1–K4 for g_i = (θ − m_i)² − r_i² with the reported multipliers.
fn check_kkt(c: &Case, k: &AxisConstraints, s: &AxisSolution, extra: Option<(Interval, f64)>) {
    let x = s.theta;
    let scale = (1.0 + c.w) * (1.0 + c.b.abs() + c.c.abs());
    let mut cons = vec![
        (k.position, s.mu.position),
        (k.rate, s.mu.rate),
        (k.acceleration, s.mu.acceleration),
        (k.braking, s.mu.braking),
    ];
    if let Some(e) = extra {
        cons.push(e);
    }
    let mut grad = 2.0 * (x - c.b) + 2.0 * c.w * (x - c.c);
    for (iv, mu) in cons {
        assert!(mu >= 0.0, "K1: mu {mu} < 0 for {iv:?}");
        // Quadratic form (θ − m)² − r² for a bounded interval; a half-line
        // has only the linear form ±(θ − end) ≤ 0.
        let (g, dg, tol_g) = if iv.lo.is_finite() && iv.hi.is_finite() {
            let m = 0.5 * (iv.lo + iv.hi);
            let r = 0.5 * (iv.hi - iv.lo);
            (
                (x - m).powi(2) - r * r,
                2.0 * (x - m),
                1e-12 * (1.0 + r * r + m * m),
            )
        } else if iv.hi.is_finite() {
            (x - iv.hi, 1.0, 1e-12)
        } else {
            (iv.lo - x, -1.0, 1e-12)
        };
        assert!(g <= tol_g, "K4: g = {g} > 0 for {iv:?} at {x}");
        assert!((mu * g).abs() <= 1e-9 * scale, "K3: mu·g = {}", mu * g);
        grad += mu * dg;
    }
    assert!(
        grad.abs() <= 1e-8 * scale,
        "K2: gradient {grad} (case {:?})",
        s.case
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn closed_form_is_the_constrained_optimum(c in case()) {
        let k = constraints(&c);
        let s = solve(c.b, c.c, c.w, &k);
        // Only the active constraint has a multiplier (the stage's
        // diagnostics keep just that one).
        prop_assert_eq!(Multipliers::only(s.case, s.mu.active(s.case)), s.mu);
        let (lo, hi) = raw_bounds(&c);
        if lo <= hi {
            let x = brute_min(&c, lo, hi);
            prop_assert!((s.theta - x).abs() <= 1e-12, "solve {} vs brute {} ({:?})", s.theta, x, s.case);
            prop_assert!(s.case != KktCase::Recovery);
            // No grid point of the feasible set does better.
            for i in 0..=64 {
                let g = lo + (hi - lo) * i as f64 / 64.0;
                prop_assert!(f(&c, s.theta) <= f(&c, g) * (1.0 + 1e-12) + 1e-300);
            }
            check_kkt(&c, &k, &s, None);
            if s.case == KktCase::Interior {
                prop_assert!((s.theta - (c.b + c.w * c.c) / (1.0 + c.w)).abs() <= 1e-15);
            }
        } else {
            // Infeasible: recovery, still inside the acceleration and rate windows.
            prop_assert_eq!(s.case, KktCase::Recovery);
            prop_assert!(k.acceleration.contains(s.theta));
        }
    }

    #[test]
    fn tracking_variant_is_the_optimum_with_target_braking(c in case(), prev in -1.0..1.0f64) {
        let k = constraints(&c);
        let s = solve_tracking(c.b, c.c, c.w, &k, prev);
        prop_assert_eq!(Multipliers::only(s.case, s.mu.active(s.case)), s.mu);
        let (lo, hi) = raw_bounds(&c);
        if lo > hi {
            return Ok(()); // infeasible states are covered by the test above
        }
        let tb = s.target_braking;
        if tb == Interval::EVERYTHING {
            prop_assert_eq!(s, solve(c.b, c.c, c.w, &k));
        } else {
            // The target-braking interval follows its definition.
            let a = c.accel * c.t * c.t;
            let u = s.unconstrained - prev;
            let e = prev - c.theta_k;
            let brake = |d: f64| (a * a + 2.0 * a * d).sqrt() - a;
            if e >= 0.0 {
                prop_assert!((tb.hi - (c.theta_k + u + brake(e))).abs() <= 1e-15);
            } else {
                prop_assert!((tb.lo - (c.theta_k + u - brake(-e))).abs() <= 1e-15);
            }
            let (l2, h2) = (lo.max(tb.lo), hi.min(tb.hi));
            if l2 <= h2 {
                let x = brute_min(&c, l2, h2);
                prop_assert!((s.theta - x).abs() <= 1e-12, "tracking {} vs brute {}", s.theta, x);
                check_kkt(&c, &k, &s, Some((tb, s.mu.target)));
            } else {
                // Cannot brake enough: the feasible end nearest the braking interval.
                let nearest = if tb.hi < lo { lo } else { hi };
                prop_assert!((s.theta - nearest).abs() <= 1e-15);
            }
        }
    }
}

#[test]
fn dissertation_cases_are_reported() {
    // Symmetric ±0.1 rad, 1 rad/s, generous acceleration, T = 10 ms, at rest
    // on the bound 0.1: Case 2 (position) pushing up, Case 3 (rate) pushing
    // down far.
    let k = AxisConstraints::new(0.1, 0.1, Interval::symmetric(0.1), 1.0, 1e6, 0.01);
    let up = solve(0.5, 0.0, 0.0, &k);
    assert_eq!(up.case, KktCase::Position);
    assert_eq!(up.theta, 0.1);
    // μ₁ = (b + Wc − (1 + W)θ*)/θ* (3.40).
    assert!((up.mu.position - (0.5 - 0.1) / 0.1).abs() < 1e-12);
    let down = solve(-0.5, 0.0, 0.0, &k);
    assert_eq!(down.case, KktCase::Rate);
    assert!((down.theta - 0.09).abs() < 1e-15);
    // μ₂ = (b + Wc − (1 + W)θ*)/(θ* − θ_k) (3.42).
    assert!((down.mu.rate - (-0.5 - 0.09) / (0.09 - 0.1)).abs() < 1e-9);
    let mid = solve(0.09, 0.1, 1.0, &k);
    assert_eq!(mid.case, KktCase::Interior);
}

#[test]
fn inverted_interval_moves_toward_its_middle() {
    // The workspace reports [0.05, -0.05] (empty): the seat at rest at 0.2
    // moves toward 0 at the acceleration bound.
    let k = AxisConstraints::new(0.2, 0.2, Interval::new(0.05, -0.05), 1.0, 6.0, 0.01);
    let s = solve(0.2, 0.2, 0.0, &k);
    assert_eq!(s.case, KktCase::Recovery);
    assert!((s.theta - (0.2 - 6e-4)).abs() < 1e-15);
    // Moving fast toward a bound it cannot stop before: brakes at the bound.
    let k = AxisConstraints::new(0.099, 0.089, Interval::symmetric(0.1), 2.0, 6.0, 0.01);
    let s = solve(1.0, 0.0, 0.0, &k);
    assert_eq!(s.case, KktCase::Recovery);
    assert!((s.theta - (0.099 + 0.01 - 6e-4)).abs() < 1e-15);
}
