//! ROMA's scalar solve (`cueing::roma::solve`) on the inputs that pick its
//! slower, NaN-aware path and on a feasible set shrunk to a point (found
//! with `cargo mutants`, see docs/testing.md). The solve keeps two forms of
//! the feasible set and the clamp, one for windows with a NaN end and a
//! faster one for the rest (the same bits there); these tests pin which
//! inputs need which, and the active constraint at a point-sized set.

use cueing::bounds::Interval;
use cueing::roma::{solve, AxisConstraints, KktCase};

/// Constraints with the given intervals, at rest at 0 (`accel_step` only
/// feeds the multipliers' windows, unused here).
fn with(position: Interval, rate: Interval, acceleration: Interval) -> AxisConstraints {
    AxisConstraints {
        position,
        rate,
        acceleration,
        braking: Interval::EVERYTHING,
        theta_k: 0.0,
        accel_step: 1e-3,
    }
}

/// A NaN end of the acceleration window is no bound on that side, as in
/// `Interval::intersect` (`f64::max`/`min` skip a NaN): the answer is the
/// one for an infinite end, bit for bit, on either end and for targets on
/// both sides and inside.
#[test]
fn a_nan_end_of_the_acceleration_window_is_no_bound() {
    let position = Interval::new(-0.2, 0.25);
    let rate = Interval::new(-0.03, 0.04);
    let cases = [
        (
            Interval::new(f64::NAN, 0.02),
            Interval::new(f64::NEG_INFINITY, 0.02),
        ),
        (
            Interval::new(-0.01, f64::NAN),
            Interval::new(-0.01, f64::INFINITY),
        ),
    ];
    for (nan, inf) in cases {
        for b in [-0.5, -0.02, 0.0, 0.015, 0.03, 0.5] {
            for (c, w) in [(0.0, 0.0), (0.01, 2.0)] {
                let got = solve(b, c, w, &with(position, rate, nan));
                let want = solve(b, c, w, &with(position, rate, inf));
                assert_eq!(got.theta.to_bits(), want.theta.to_bits(), "b {b}: {got:?}");
                assert_eq!(got.case, want.case, "b {b}");
                assert!(got.theta >= -0.03 && got.theta <= 0.04, "b {b}: {got:?}");
            }
        }
    }
}

/// A non-finite target with a rate window that has no middle (the guard's
/// stand-in is then NaN) still gives an angle in the feasible set, not NaN:
/// the set's lower end, where `f64::max` puts a NaN.
#[test]
fn a_non_finite_target_with_unbounded_windows_gives_an_angle_in_the_set() {
    let k = with(
        Interval::new(-0.2, 0.25),
        Interval::EVERYTHING,
        Interval::EVERYTHING,
    );
    for b in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let s = solve(b, 0.0, 0.0, &k);
        assert_eq!(s.theta, -0.2, "b = {b}: {s:?}");
    }
}

/// When the feasible set is a single point that is the upper end of one
/// constraint and the lower end of another, the active constraint is the
/// one the optimum pushes against: from above, the one whose upper end it
/// is; from below, the one whose lower end it is.
#[test]
fn at_a_point_sized_set_the_constraint_on_the_optimums_side_is_active() {
    // rate [0, 0.1] meets position [0.1, 0.5] in the point 0.1.
    let k = with(
        Interval::new(0.1, 0.5),
        Interval::new(0.0, 0.1),
        Interval::EVERYTHING,
    );
    let above = solve(0.3, 0.0, 0.0, &k);
    assert_eq!(above.theta, 0.1);
    assert_eq!(above.case, KktCase::Rate, "{above:?}");
    assert!(above.mu.rate > 0.0 && above.mu.position == 0.0, "{above:?}");
    let below = solve(-0.3, 0.0, 0.0, &k);
    assert_eq!(below.theta, 0.1);
    assert_eq!(below.case, KktCase::Position, "{below:?}");
    assert!(below.mu.position > 0.0 && below.mu.rate == 0.0, "{below:?}");
}
