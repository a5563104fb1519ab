//! ROMA's scalar problem (docs/design.md §5 step 3 and §5.1), the parts the
//! brute-force and KKT checks of `cueing_roma.rs` leave open: the windows
//! `AxisConstraints::new` builds, the braking step's defining equation, the
//! multiplier of a constraint without a quadratic form, the recovery point on
//! either side, the guards for a bad weight or target, and the braking toward
//! a moving target, on cases worked by hand in the comments.

use cueing::bounds::Interval;
use cueing::roma::{
    braking_step, solve, solve_tracking, AxisConstraints, AxisSolution, KktCase, Multipliers,
};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// `Δ = braking_step(d, a)` is the root of `Δ + Δ²/(2a) = d` (the seat then
/// stops exactly on the bound), and a distance already passed is given back.
#[test]
fn braking_step_solves_its_defining_equation() {
    for a in [1e-5, 6e-4, 4e-3] {
        for d in [0.0, 1e-6, 3e-4, 0.01, 0.2, 1.5] {
            let s = braking_step(d, a);
            assert!(s >= 0.0, "d {d} a {a}: {s}");
            assert!(
                close(s + s * s / (2.0 * a), d, 1e-12 * (1.0 + d)),
                "d {d} a {a}: {s}"
            );
        }
        // Behind the bound: the step back inside is the distance itself.
        assert_eq!(braking_step(-0.01, a), -0.01);
        assert_eq!(braking_step(-2.5, a), -2.5);
    }
    // d = 0.01, a = 6e-4: √(3.6e-7 + 1.2e-5) − 6e-4 = √1.236e-5 − 6e-4.
    assert!(close(
        braking_step(0.01, 6e-4),
        1.236e-5f64.sqrt() - 6e-4,
        1e-16
    ));
}

/// The windows of one axis, from θ_k = 0.05, θ_(k−1) = 0.04, position
/// [−0.1, 0.2], 1.5 rad/s, 8 rad/s², T = 0.02 s:
/// rate 0.05 ± 0.03, a = 8·4e-4 = 3.2e-3, prediction 0.06 so acceleration
/// [0.0568, 0.0632]; braking up over d = 0.15, down over d = 0.15.
#[test]
fn the_windows_are_the_ones_of_the_problem_statement() {
    let k = AxisConstraints::new(0.05, 0.04, Interval::new(-0.1, 0.2), 1.5, 8.0, 0.02);
    let a = 3.2e-3;
    assert_eq!(k.position, Interval::new(-0.1, 0.2));
    assert_eq!(k.theta_k, 0.05);
    assert!(close(k.accel_step, a, 1e-18));
    assert!(close(k.rate.lo, 0.02, 1e-15) && close(k.rate.hi, 0.08, 1e-15));
    assert!(close(k.acceleration.lo, 0.06 - a, 1e-15));
    assert!(close(k.acceleration.hi, 0.06 + a, 1e-15));
    let s = |d: f64| (a * a + 2.0 * a * d).sqrt() - a;
    assert!(
        close(k.braking.hi, 0.05 + s(0.15), 1e-15),
        "{:?}",
        k.braking
    );
    assert!(
        close(k.braking.lo, 0.05 - s(0.15), 1e-15),
        "{:?}",
        k.braking
    );
    // An asymmetric state: the braking window is asymmetric too.
    let k = AxisConstraints::new(0.15, 0.15, Interval::new(-0.1, 0.2), 1.5, 8.0, 0.02);
    assert!(close(k.braking.hi, 0.15 + s(0.05), 1e-15));
    assert!(close(k.braking.lo, 0.15 - s(0.25), 1e-15));
    // A NaN end means "hold here".
    for iv in [Interval::new(f64::NAN, 0.2), Interval::new(-0.1, f64::NAN)] {
        let k = AxisConstraints::new(0.05, 0.04, iv, 1.5, 8.0, 0.02);
        assert_eq!(k.position, Interval::new(0.05, 0.05));
    }
}

/// The default constraints are home at rest with no position bound and
/// zero-width rate and acceleration windows: the only answer is home.
#[test]
fn default_constraints_hold_home() {
    let k = AxisConstraints::default();
    assert_eq!(k.position, Interval::EVERYTHING);
    assert_eq!(k.rate, Interval::new(0.0, 0.0));
    assert_eq!(k.acceleration, Interval::new(0.0, 0.0));
    assert_eq!((k.theta_k, k.accel_step), (0.0, 0.0));
    let s = AxisSolution::default();
    assert_eq!((s.theta, s.unconstrained), (0.0, 0.0));
    assert_eq!(s.case, KktCase::Interior);
    assert_eq!(s.mu, Multipliers::default());
    assert_eq!(s.set, Interval::EVERYTHING);
    assert_eq!(s.target_braking, Interval::EVERYTHING);
}

/// `Multipliers::only` puts the value on the named constraint and nowhere
/// else, and `active` reads it back.
#[test]
fn multipliers_only_and_active_are_inverse() {
    let named = [
        KktCase::Position,
        KktCase::Rate,
        KktCase::Acceleration,
        KktCase::Braking,
        KktCase::TargetBraking,
    ];
    for (i, &case) in named.iter().enumerate() {
        let m = Multipliers::only(case, 2.5);
        let all = [m.position, m.rate, m.acceleration, m.braking, m.target];
        for (j, &v) in all.iter().enumerate() {
            assert_eq!(v, if i == j { 2.5 } else { 0.0 }, "{case:?}");
        }
        assert_eq!(m.active(case), 2.5, "{case:?}");
        for &other in named.iter().filter(|&&c| c != case) {
            assert_eq!(m.active(other), 0.0, "{case:?} read as {other:?}");
        }
    }
    let full = Multipliers {
        position: 1.0,
        rate: 2.0,
        acceleration: 3.0,
        braking: 4.0,
        target: 5.0,
    };
    assert_eq!(full.active(KktCase::Interior), 0.0);
    assert_eq!(full.active(KktCase::Recovery), 0.0);
    assert_eq!(
        Multipliers::only(KktCase::Interior, 7.0),
        Multipliers::default()
    );
    assert_eq!(
        Multipliers::only(KktCase::Recovery, 7.0),
        Multipliers::default()
    );
}

/// A constraint with an infinite end or no width has no quadratic form; its
/// multiplier is that of the linear form `±(θ − end) ≤ 0`, from K1:
/// `2((1 + W)θ* − (b + W·c)) ± μ = 0`, so `μ = 2·|(1 + W)θ* − (b + W·c)|`.
#[test]
fn a_bound_without_a_quadratic_form_has_the_linear_multiplier() {
    // At rest at 0.05 on a zero-width position [0.05, 0.05]; b = 0.2, W = 0:
    // the feasible set is the point 0.05, θ* = 0.05 on the position bound,
    // μ = 2·(0.2 − 0.05) = 0.3.
    let k = AxisConstraints::new(0.05, 0.05, Interval::new(0.05, 0.05), 1.0, 6.0, 0.01);
    let s = solve(0.2, 0.0, 0.0, &k);
    assert_eq!((s.case, s.theta), (KktCase::Position, 0.05));
    assert!(close(s.mu.position, 0.3, 1e-15), "{:?}", s.mu);
    // The same from below: b = −0.1, W = 1, c = 0.1: θ_u = 0,
    // μ = 2·|2·0.05 − 0| = 0.2.
    let s = solve(-0.1, 0.1, 1.0, &k);
    assert_eq!((s.case, s.theta), (KktCase::Position, 0.05));
    assert!(close(s.mu.position, 0.2, 1e-15), "{:?}", s.mu);
    // A half-line: position (−∞, 0.05], at rest at 0.05, b = 0.3, W = 0:
    // θ* = 0.05 on the bound, μ = 2·0.25 = 0.5.
    let k = AxisConstraints::new(
        0.05,
        0.05,
        Interval::new(f64::NEG_INFINITY, 0.05),
        1.0,
        6.0,
        0.01,
    );
    let s = solve(0.3, 0.0, 0.0, &k);
    assert_eq!((s.case, s.theta), (KktCase::Position, 0.05));
    assert!(close(s.mu.position, 0.5, 1e-15), "{:?}", s.mu);
    // The finite, wide interval keeps the quadratic form (cueing_cases.rs):
    // position [−0.1, 0.05], same state: μ = (0.3 − 0.05)/(0.05 − (−0.025)).
    let k = AxisConstraints::new(0.05, 0.05, Interval::new(-0.1, 0.05), 1.0, 6.0, 0.01);
    let s = solve(0.3, 0.0, 0.0, &k);
    assert!(close(s.mu.position, 0.25 / 0.075, 1e-12), "{:?}", s.mu);
}

/// A negative, NaN or infinite weight counts as W = 0 (the problem is only
/// convex for W ≥ 0); a non-finite target holds the coasting-free point,
/// the middle of the rate window (θ_k).
#[test]
fn bad_weights_and_targets_are_guarded() {
    let k = AxisConstraints::new(0.02, 0.02, Interval::symmetric(0.2), 1.0, 6.0, 0.01);
    // The acceleration window is 0.02 ± 6e-4: 0.0203 is inside.
    let plain = solve(0.0203, 0.5, 0.0, &k);
    assert!(close(plain.theta, 0.0203, 1e-16) && plain.case == KktCase::Interior);
    for w in [-1.0, -1e-9, f64::NAN, f64::INFINITY] {
        assert_eq!(solve(0.0203, 0.5, w, &k), plain, "w = {w}");
    }
    // A positive weight does count: θ_u = (0.0203 + 0.5·0.0205)/1.5.
    let s = solve(0.0203, 0.0205, 0.5, &k);
    assert!(close(s.unconstrained, (0.0203 + 0.5 * 0.0205) / 1.5, 1e-16));
    assert!(close(s.theta, s.unconstrained, 1e-18));
    for b in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let s = solve(b, 0.0, 0.0, &k);
        assert_eq!(s.unconstrained, 0.02, "b = {b}");
        assert_eq!(s.theta, 0.02, "b = {b}");
    }
}

/// When the constraints do not meet, the seat moves toward the feasible set
/// by at most the acceleration bound, from either side.
#[test]
fn recovery_moves_toward_the_position_interval_from_both_sides() {
    // At rest at ±0.3, the bound shrank to [−0.2, 0.25]: a = 6e-4, the
    // acceleration window is ±0.3 ∓ … [0.3 − a, 0.3 + a], which misses the
    // position; the nearest point of it toward the interval is 0.3 − a
    // (and −0.3 + a below), whatever the target.
    let iv = Interval::new(-0.2, 0.25);
    let a = 6e-4;
    for b in [0.0, 0.3, 1.0, -1.0] {
        let k = AxisConstraints::new(0.3, 0.3, iv, 1.0, 6.0, 0.01);
        let s = solve(b, 0.0, 0.0, &k);
        assert_eq!(s.case, KktCase::Recovery);
        assert!(close(s.theta, 0.3 - a, 1e-15), "b {b}: {}", s.theta);
        assert_eq!(s.set, Interval::new(s.theta, s.theta));
        let k = AxisConstraints::new(-0.3, -0.3, iv, 1.0, 6.0, 0.01);
        let s = solve(b, 0.0, 0.0, &k);
        assert_eq!(s.case, KktCase::Recovery);
        assert!(close(s.theta, -0.3 + a, 1e-15), "b {b}: {}", s.theta);
    }
    // Just outside, the answer lands on the bound, not beyond: at rest at
    // 0.2503 above [−0.2, 0.25], the acceleration window [0.2497, 0.2509]
    // meets the position and the braking window (a step of −0.0003 back to
    // the bound): the feasible set is [0.2497, 0.25], θ* = 0.25.
    let k = AxisConstraints::new(0.2503, 0.2503, iv, 1.0, 6.0, 0.01);
    let s = solve(0.2503, 0.0, 0.0, &k);
    assert!(close(s.theta, 0.25, 1e-15), "{}", s.theta);
}

/// Tracking a moving target, hand-solved. T = 10 ms, α = 6 rad/s², so
/// a = 6e-4 rad; ±1 rad, 1 rad/s. A still target at 0.01 (previous optimum
/// 0.01 as well, so u = 0 and e = 0.01 − θ_k):
/// `s(0.01) = √(a² + 2a·0.01) − a = √1.236e-5 − 6e-4 ≈ 2.9157e-3`.
#[test]
fn braking_toward_a_moving_target_by_hand() {
    let a = 6e-4;
    let s01 = (a * a + 2.0 * a * 0.01f64).sqrt() - a;
    // At rest at 0: the plain answer 6e-4 (acceleration bound) is inside
    // (−∞, s(0.01)]: the plain answer, with the interval reported.
    let k = AxisConstraints::new(0.0, 0.0, Interval::symmetric(1.0), 1.0, 6.0, 0.01);
    let s = solve_tracking(0.01, 0.0, 0.0, &k, 0.01);
    assert_eq!(s.case, KktCase::Acceleration);
    assert!(close(s.theta, a, 1e-16));
    assert_eq!(s.target_braking.lo, f64::NEG_INFINITY);
    assert!(close(s.target_braking.hi, s01, 1e-16));
    // Moving up at 0.3 rad/s (θ_(k−1) = −0.003): the acceleration window is
    // [0.0024, 0.0036], the plain answer 0.0036; braking allows s(0.01) ≈
    // 0.0029157 inside the window: θ* = s(0.01) on the target-braking bound,
    // whose interval is a half-line: μ = 2·(0.01 − θ*).
    let k = AxisConstraints::new(0.0, -0.003, Interval::symmetric(1.0), 1.0, 6.0, 0.01);
    let s = solve_tracking(0.01, 0.0, 0.0, &k, 0.01);
    assert_eq!(s.case, KktCase::TargetBraking);
    assert!(close(s.theta, s01, 1e-16), "{}", s.theta);
    assert!(close(s.mu.target, 2.0 * (0.01 - s01), 1e-15), "{:?}", s.mu);
    assert_eq!(s.unconstrained, 0.01);
    assert!(close(s.set.lo, 0.0024, 1e-15) && close(s.set.hi, 0.0036, 1e-15));
    // Moving up at 0.4 rad/s: window [0.0034, 0.0046], entirely above
    // s(0.01): the window's point nearest the braking bound, 0.0034.
    let k = AxisConstraints::new(0.0, -0.004, Interval::symmetric(1.0), 1.0, 6.0, 0.01);
    let s = solve_tracking(0.01, 0.0, 0.0, &k, 0.01);
    assert_eq!(s.case, KktCase::TargetBraking);
    assert!(close(s.theta, 0.0034, 1e-15), "{}", s.theta);
    assert_eq!(s.mu, Multipliers::default());
    // Mirrored (everything negated): the same answers negated, the
    // braking bound now below.
    let k = AxisConstraints::new(0.0, 0.003, Interval::symmetric(1.0), 1.0, 6.0, 0.01);
    let s = solve_tracking(-0.01, 0.0, 0.0, &k, -0.01);
    assert_eq!(s.case, KktCase::TargetBraking);
    assert!(close(s.theta, -s01, 1e-16), "{}", s.theta);
    assert!(close(s.target_braking.lo, -s01, 1e-16));
    assert_eq!(s.target_braking.hi, f64::INFINITY);
    assert!(close(s.mu.target, 2.0 * (0.01 - s01), 1e-15), "{:?}", s.mu);
    let k = AxisConstraints::new(0.0, 0.004, Interval::symmetric(1.0), 1.0, 6.0, 0.01);
    let s = solve_tracking(-0.01, 0.0, 0.0, &k, -0.01);
    assert!(close(s.theta, -0.0034, 1e-15), "{}", s.theta);
    // A target that moves: u = θ_u − prev_target = 0.012 − 0.01 = 0.002 is
    // added to the braking bound: θ_k + u + s(e) with e = 0.01 − 0, which
    // at 0.5 rad/s (window [0.0044, 0.0056]) is inside the window.
    let k = AxisConstraints::new(0.0, -0.005, Interval::symmetric(1.0), 1.0, 6.0, 0.01);
    let s = solve_tracking(0.012, 0.0, 0.0, &k, 0.01);
    assert!(close(s.target_braking.hi, 0.002 + s01, 1e-16));
    assert!(close(s.theta, 0.002 + s01, 1e-16), "{}", s.theta);
    // A weighted target: μ uses b + W·c − (1 + W)θ*, here b = 0.01, c = 0.01,
    // W = 1 (θ_u = 0.01 as above): μ = 2·|0.02 − 2θ*|.
    let k = AxisConstraints::new(0.0, -0.003, Interval::symmetric(1.0), 1.0, 6.0, 0.01);
    let s = solve_tracking(0.01, 0.01, 1.0, &k, 0.01);
    assert!(close(s.theta, s01, 1e-16));
    assert!(
        close(s.mu.target, 2.0 * (0.02 - 2.0 * s01), 1e-15),
        "{:?}",
        s.mu
    );
}

/// With the optimum reachable (interior), in recovery, or with no previous
/// target, the tracking answer is exactly the plain one.
#[test]
fn tracking_changes_nothing_where_it_must_not() {
    let k = AxisConstraints::new(0.0, -0.004, Interval::symmetric(1.0), 1.0, 6.0, 0.01);
    for prev in [f64::NAN, f64::INFINITY] {
        assert_eq!(
            solve_tracking(0.01, 0.0, 0.0, &k, prev),
            solve(0.01, 0.0, 0.0, &k)
        );
    }
    // Interior: θ_u = 0.004 inside [0.0034, 0.0046].
    let s = solve_tracking(0.004, 0.0, 0.0, &k, 0.5);
    assert_eq!(s, solve(0.004, 0.0, 0.0, &k));
    assert_eq!(s.target_braking, Interval::EVERYTHING);
    // Recovery.
    let k = AxisConstraints::new(0.3, 0.3, Interval::symmetric(0.2), 1.0, 6.0, 0.01);
    let s = solve_tracking(0.0, 0.0, 0.0, &k, 0.25);
    assert_eq!(s, solve(0.0, 0.0, 0.0, &k));
    assert_eq!(s.case, KktCase::Recovery);
}

/// An inverted position interval (its ends crossed, as after a bound
/// change) has no nearest point: the seat heads for the middle of what is
/// left of position ∩ braking. At rest at 0 with wide rate and acceleration
/// windows (100 rad/s, 10⁶ rad/s², T = 10 ms: a = 100 rad), position
/// [0.3, 0.1]: braking up over 0.1 allows `√(a² + 0.2a) − a`, down over
/// −0.3 is −0.3 (the window is [0.3, …]), so position ∩ braking is
/// [0.3, s(0.1)] and the step goes to its middle, inside the rate window.
#[test]
fn an_inverted_interval_is_left_toward_its_middle() {
    let k = AxisConstraints::new(0.0, 0.0, Interval::new(0.3, 0.1), 100.0, 1e6, 0.01);
    let a = 100.0f64;
    let up = (a * a + 2.0 * a * 0.1).sqrt() - a;
    let s = solve(0.0, 0.0, 0.0, &k);
    assert_eq!(s.case, KktCase::Recovery);
    assert!(
        close(s.theta, 0.5 * (0.3 + up), 1e-12),
        "{} {}",
        s.theta,
        0.5 * (0.3 + up)
    );
    // Mirrored.
    let k = AxisConstraints::new(0.0, 0.0, Interval::new(-0.1, -0.3), 100.0, 1e6, 0.01);
    let s = solve(0.0, 0.0, 0.0, &k);
    assert!(close(s.theta, -0.5 * (0.3 + up), 1e-12), "{}", s.theta);
}

/// A position interval with no middle at all (from +∞ down to −∞, so the
/// middle of position ∩ braking is ∞ − ∞) leaves the seat coasting: the
/// middle of the acceleration ∩ rate window, here `2θ_k − θ_(k−1)`.
#[test]
fn an_interval_without_a_middle_leaves_the_seat_coasting() {
    let nothing = Interval::new(f64::INFINITY, f64::NEG_INFINITY);
    let k = AxisConstraints::new(0.02, 0.019, nothing, 1.0, 6.0, 0.01);
    let s = solve(0.5, 0.0, 0.0, &k);
    assert_eq!(s.case, KktCase::Recovery);
    assert!(close(s.theta, 0.021, 1e-15), "{}", s.theta);
    let k = AxisConstraints::new(-0.02, -0.02, nothing, 1.0, 6.0, 0.01);
    assert!(close(solve(0.5, 0.0, 0.0, &k).theta, -0.02, 1e-15));
}
