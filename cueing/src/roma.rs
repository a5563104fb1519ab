//! ROMA's scalar problem per axis (dissertation 3.22–3.53, docs/design.md §5 and 5.1):
//!
//! ```text
//! minimise  f(θ) = (θ − b)² + W·(θ − c)²      (W ≥ 0; yaw: W = 0, b = θ̂_z,hp)
//! subject to θ ∈ P   position       [lo, hi] from the workspace
//!            θ ∈ R   rate           |θ − θ_k| ≤ ω_bound·T
//!            θ ∈ A   acceleration   |θ − 2θ_k + θ_(k−1)| ≤ α_bound·T²   (docs/design.md §5.1)
//!            θ ∈ B   braking        the step still lets the seat stop inside P
//! ```
//!
//! `f` is a convex parabola in θ, so the optimum is the clamp of the
//! unconstrained optimum `(b + W·c)/(1 + W)` to the intersection of the
//! intervals: the dissertation's Case 1 (interior), Case 2 (position bound)
//! and Case 3 (rate bound), plus docs/design.md §5.1's acceleration bound and braking
//! envelope. The dissertation assumes symmetric bounds and a non-empty
//! intersection; here bounds are arbitrary intervals, and when the
//! intersection is empty (a pose left outside after a bound change, a rate
//! limit that dropped below the current speed) the constraints are met in
//! priority order **acceleration > rate > position/braking**: the seat moves
//! back toward the feasible set as fast as the rate and acceleration bounds
//! allow, never jumps ([`KktCase::Recovery`]).
//!
//! # Braking envelope
//! With `a = α_bound·T²` (the largest change of the per-step increment), a step
//! `Δ = θ − θ_k` toward a bound at distance `d` is allowed when
//! `Δ + Δ²/(2a) ≤ d`, i.e. `Δ ≤ √(a² + 2ad) − a` ([`braking_step`]): then the
//! discrete braking sequence `Δ − a, Δ − 2a, …` covers at most `Δ²/(2a)`, so
//! the seat stops inside. The condition is recursively feasible (after such a
//! step, braking at `a` satisfies it again), which is the discrete form of
//! docs/design.md §5.1's `|θ̇| ≤ √(2·α_bound·d)`.
//!
//! # Multipliers
//! Each constraint is written as in 3.22/3.33, `g = (θ − m)² − r² ≤ 0` with `m`
//! the interval's midpoint and `r` its half-width (the dissertation's
//! `θ² − θ_bound²` and `(θ − θ_k)² − (ω_bound·T)²` are the symmetric cases).
//! K2 then gives the active constraint's multiplier
//! `μ = (b + W·c − (1 + W)·θ*) / (θ* − m)` (3.40, 3.42) and every other
//! multiplier is 0. A constraint with an infinite end or zero width has no
//! such form; its multiplier is then given for the linear form
//! `±(θ − end) ≤ 0`: `μ = |2·((1 + W)·θ* − (b + W·c))|`.

use crate::bounds::{max_from, min_from, Interval};
use serde::{Deserialize, Serialize};

/// Which constraint decided the step (the dissertation's cases, extended).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KktCase {
    /// Case 1: no constraint active, `θ* = (b + W·c)/(1 + W)`.
    #[default]
    Interior,
    /// Case 2: a position bound is active (μ₁ > 0).
    Position,
    /// Case 3: the rate bound is active (μ₂ > 0).
    Rate,
    /// docs/design.md §5.1: the acceleration bound is active.
    Acceleration,
    /// docs/design.md §5.1: the braking envelope before a position bound is active.
    Braking,
    /// The braking toward a moving target ([`solve_tracking`]) is active.
    TargetBraking,
    /// The constraints had no common point; the seat moved toward the
    /// feasible set within the acceleration and rate bounds.
    Recovery,
}

/// KKT multipliers of one axis, dimensionless (quadratic constraint form,
/// see the module docs); all zero except the active one.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Multipliers {
    /// Position constraint (the dissertation's μ₁).
    pub position: f64,
    /// Rate constraint (the dissertation's μ₂).
    pub rate: f64,
    /// Acceleration constraint.
    pub acceleration: f64,
    /// Braking-envelope constraint.
    pub braking: f64,
    /// Target-braking constraint ([`solve_tracking`]).
    pub target: f64,
}

impl Multipliers {
    /// The multipliers with `mu` (dimensionless) on the constraint that
    /// `case` names and 0 on every other one (all 0 for
    /// [`KktCase::Interior`] and [`KktCase::Recovery`]): the inverse of
    /// [`Multipliers::active`] for what [`solve`] and [`solve_tracking`]
    /// return.
    ///
    /// ```
    /// use cueing::roma::{KktCase, Multipliers};
    /// let m = Multipliers::only(KktCase::Rate, 2.5);
    /// assert_eq!(m.rate, 2.5);
    /// assert_eq!(m.active(KktCase::Rate), 2.5);
    /// assert_eq!(Multipliers::only(KktCase::Interior, 0.0), Multipliers::default());
    /// ```
    pub fn only(case: KktCase, mu: f64) -> Self {
        let mut m = Multipliers::default();
        match case {
            KktCase::Position => m.position = mu,
            KktCase::Rate => m.rate = mu,
            KktCase::Acceleration => m.acceleration = mu,
            KktCase::Braking => m.braking = mu,
            KktCase::TargetBraking => m.target = mu,
            KktCase::Interior | KktCase::Recovery => {}
        }
        m
    }

    /// The multiplier (dimensionless) of the constraint that `case` names;
    /// 0 for [`KktCase::Interior`] and [`KktCase::Recovery`].
    #[inline]
    pub fn active(&self, case: KktCase) -> f64 {
        match case {
            KktCase::Position => self.position,
            KktCase::Rate => self.rate,
            KktCase::Acceleration => self.acceleration,
            KktCase::Braking => self.braking,
            KktCase::TargetBraking => self.target,
            KktCase::Interior | KktCase::Recovery => 0.0,
        }
    }
}

/// The constraint intervals on the next angle `θ_(k+1)` of one axis, rad.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisConstraints {
    /// Position interval `P`, rad (may be empty or unbounded).
    pub position: Interval,
    /// Rate window `θ_k ± ω_bound·T`, rad.
    pub rate: Interval,
    /// Acceleration window `2θ_k − θ_(k−1) ± α_bound·T²`, rad.
    pub acceleration: Interval,
    /// Braking window, rad (see the module docs).
    pub braking: Interval,
    /// The current angle `θ_k`, rad.
    pub theta_k: f64,
    /// The acceleration bound per step, `a = α_bound·T²`, rad.
    pub accel_step: f64,
}

impl Default for AxisConstraints {
    /// Home at rest with no bounds and zero rate and acceleration windows.
    fn default() -> Self {
        AxisConstraints::new(0.0, 0.0, Interval::EVERYTHING, 0.0, 0.0, 0.0)
    }
}

/// The largest step (rad) toward a bound at distance `d` (rad) after which
/// braking at `a = α·T²` (rad per step²) stops inside: `√(a² + 2ad) − a` for
/// `d ≥ 0`, and `d` itself (a step back inside) for `d < 0`.
///
/// ```
/// use cueing::roma::braking_step;
/// let a = 1e-3;
/// let s = braking_step(0.05, a);
/// assert!(s + s * s / (2.0 * a) <= 0.05 + 1e-15);
/// assert_eq!(braking_step(-0.01, a), -0.01);
/// ```
#[inline]
pub fn braking_step(d: f64, a: f64) -> f64 {
    if d >= 0.0 {
        (a * a + 2.0 * a * d).sqrt() - a
    } else {
        d
    }
}

impl AxisConstraints {
    /// Builds the intervals from the state `θ_k`, `θ_(k−1)` (rad), the position
    /// interval (rad), the rate bound (rad/s), the acceleration bound (rad/s²)
    /// and the period `T` (s).
    ///
    /// A position interval with a NaN end is treated as "hold here"
    /// (`[θ_k, θ_k]`), so a broken workspace can never produce a NaN command.
    #[inline]
    pub fn new(
        theta_k: f64,
        theta_km1: f64,
        position: Interval,
        rate_bound: f64,
        accel_bound: f64,
        period: f64,
    ) -> Self {
        let position = if position.lo.is_nan() || position.hi.is_nan() {
            Interval::new(theta_k, theta_k)
        } else {
            position
        };
        let r = rate_bound * period;
        let a = accel_bound * period * period;
        let pred = 2.0 * theta_k - theta_km1;
        let up = braking_step(position.hi - theta_k, a);
        let down = braking_step(theta_k - position.lo, a);
        Self {
            position,
            rate: Interval::new(theta_k - r, theta_k + r),
            acceleration: Interval::new(pred - a, pred + a),
            braking: Interval::new(theta_k - down, theta_k + up),
            theta_k,
            accel_step: a,
        }
    }

    /// The set the step is chosen from, and whether it is the true
    /// intersection (`true`) or a recovery point (`false`): acceleration,
    /// then rate, then position ∩ braking, each stage collapsing to its point
    /// nearest the next set when they do not meet.
    #[inline]
    pub fn feasible_set(&self) -> (Interval, bool) {
        let mut s = self.acceleration;
        let mut ok = true;
        for next in [self.rate, self.position.intersect(&self.braking)] {
            let i = s.intersect(&next);
            if i.is_empty() {
                ok = false;
                let x = toward(&s, &next);
                s = Interval::new(x, x);
            } else {
                s = i;
            }
        }
        (s, ok)
    }

    /// [`AxisConstraints::feasible_set`], the same bits, for acceleration
    /// window ends that are not NaN (then every interval it starts a
    /// `max`/`min` from is free of NaN too, see [`max_from`]; speed only).
    #[inline(always)]
    fn feasible_set_no_nan(&self) -> (Interval, bool) {
        let mut s = self.acceleration;
        let mut ok = true;
        for next in [self.rate, meet_from(&self.position, &self.braking)] {
            let i = meet_from(&s, &next);
            if i.is_empty() {
                ok = false;
                let x = toward(&s, &next);
                s = Interval::new(x, x);
            } else {
                s = i;
            }
        }
        (s, ok)
    }
}

/// `s.intersect(t)` for an `s` with no NaN end, the same bits.
#[inline(always)]
fn meet_from(s: &Interval, t: &Interval) -> Interval {
    Interval::new(max_from(s.lo, t.lo), min_from(s.hi, t.hi))
}

/// The point of the non-empty `s` nearest to `target` (or to its midpoint
/// when `target` is empty/inverted).
fn toward(s: &Interval, target: &Interval) -> f64 {
    let x = if target.is_empty() {
        let m = 0.5 * (target.lo + target.hi);
        if m.is_nan() {
            0.5 * (s.lo + s.hi)
        } else {
            m
        }
    } else if target.hi < s.lo {
        target.hi
    } else {
        target.lo
    };
    s.clamp(x)
}

/// One axis's answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisSolution {
    /// The next angle `θ*_(k+1)`, rad.
    pub theta: f64,
    /// The unconstrained optimum `(b + W·c)/(1 + W)`, rad.
    pub unconstrained: f64,
    /// Which constraint was active.
    pub case: KktCase,
    /// The multipliers (dimensionless).
    pub mu: Multipliers,
    /// The set `θ*` was chosen from (acceleration ∩ rate ∩ position ∩
    /// braking, or the recovery point), rad. Later stages (AWF) must stay in it.
    pub set: Interval,
    /// The target-braking interval that was imposed, rad
    /// ([`Interval::EVERYTHING`] when none).
    pub target_braking: Interval,
}

impl Default for AxisSolution {
    /// Home, interior, no multipliers.
    fn default() -> Self {
        Self {
            theta: 0.0,
            unconstrained: 0.0,
            case: KktCase::Interior,
            mu: Multipliers::default(),
            set: Interval::EVERYTHING,
            target_braking: Interval::EVERYTHING,
        }
    }
}

/// Multiplier of the constraint interval `iv` active at `theta`, for the
/// quadratic form when possible (see module docs). `grad_num` is
/// `b + W·c − (1 + W)·θ*`.
fn multiplier(iv: &Interval, theta: f64, grad_num: f64) -> f64 {
    let m = 0.5 * (iv.lo + iv.hi);
    let half = 0.5 * (iv.hi - iv.lo);
    let mu = if iv.lo.is_finite() && iv.hi.is_finite() && half > 1e-300 {
        grad_num / (theta - m)
    } else {
        2.0 * grad_num.abs()
    };
    mu.max(0.0)
}

fn sane_weight(w: f64) -> f64 {
    if w.is_finite() && w > 0.0 {
        w
    } else {
        0.0
    }
}

/// Solves the scalar problem `min (θ − b)² + W·(θ − c)²` over the
/// constraints (rad; `w` dimensionless, ≥ 0).
///
/// ```
/// use cueing::bounds::Interval;
/// use cueing::roma::{solve, AxisConstraints, KktCase};
/// // At rest at 0, bound ±0.2 rad, 1 rad/s, 6 rad/s², T = 10 ms: a target of
/// // 0.1 rad is beyond the acceleration window (6e-4 rad).
/// let k = AxisConstraints::new(0.0, 0.0, Interval::symmetric(0.2), 1.0, 6.0, 0.01);
/// let s = solve(0.1, 0.0, 0.0, &k);
/// assert_eq!(s.case, KktCase::Acceleration);
/// assert!((s.theta - 6e-4).abs() < 1e-15);
/// ```
#[inline]
pub fn solve(b: f64, c: f64, w: f64, k: &AxisConstraints) -> AxisSolution {
    let w = sane_weight(w);
    let num = b + w * c;
    let den = 1.0 + w;
    // With W = 0 (yaw, CLWF) `den` is exactly 1 and `num / 1` is `num`.
    let mut unconstrained = if w == 0.0 { num } else { num / den };
    let finite = unconstrained.is_finite();
    if !finite {
        // b or c non-finite (never from the stage; guard for direct callers).
        unconstrained = 0.5 * (k.rate.lo + k.rate.hi);
    }
    // With no NaN in the acceleration window (every stage's answer) the
    // feasible set, and with a finite optimum the clamp, take the NaN-free
    // forms: the same bits, fewer instructions.
    let no_nan = !(k.acceleration.lo.is_nan() || k.acceleration.hi.is_nan());
    let (s, ok) = if no_nan {
        k.feasible_set_no_nan()
    } else {
        k.feasible_set()
    };
    let theta = if no_nan && finite {
        min_from(max_from(unconstrained, s.lo), s.hi)
    } else {
        s.clamp(unconstrained)
    };
    let mut mu = Multipliers::default();
    let case = if !ok {
        KktCase::Recovery
    } else if theta == unconstrained {
        KktCase::Interior
    } else {
        let at_lo = theta == s.lo && unconstrained < s.lo;
        let grad_num = num - den * theta;
        let end = |iv: &Interval| if at_lo { iv.lo } else { iv.hi };
        if end(&k.position) == theta {
            mu.position = multiplier(&k.position, theta, grad_num);
            KktCase::Position
        } else if end(&k.rate) == theta {
            mu.rate = multiplier(&k.rate, theta, grad_num);
            KktCase::Rate
        } else if end(&k.acceleration) == theta {
            mu.acceleration = multiplier(&k.acceleration, theta, grad_num);
            KktCase::Acceleration
        } else {
            mu.braking = multiplier(&k.braking, theta, grad_num);
            KktCase::Braking
        }
    };
    AxisSolution {
        theta,
        unconstrained,
        case,
        mu,
        set: s,
        target_braking: Interval::EVERYTHING,
    }
}

/// [`solve`] with braking toward a moving target: when the optimum
/// `θ_u = (b + W·c)/(1 + W)` is out of reach this step, the seat's closing
/// speed on it is limited so that it can still stop on it, which removes the
/// overshoot-and-hunt of a bang-bang pull under an acceleration bound (docs/design.md §5.1,
/// "snapping when W falls").
///
/// `prev_target` is the previous step's optimum (rad): the target velocity
/// is `u = θ_u − prev_target` and the tracking error `e = prev_target − θ_k`;
/// the constraint is `θ ≤ θ_k + u + braking_step(e)` for `e ≥ 0` (mirrored
/// for `e < 0`). When the optimum is reachable the answer is exactly
/// [`solve`]'s (no lag while tracking is feasible). A target-braking interval
/// that misses the feasible set gives that set's nearest point.
///
/// ```
/// use cueing::bounds::Interval;
/// use cueing::roma::{solve_tracking, AxisConstraints, KktCase};
/// // Seat moving up fast toward a still target 0.01 rad above: brake.
/// let k = AxisConstraints::new(0.0, -0.004, Interval::symmetric(1.0), 1.0, 6.0, 0.01);
/// let s = solve_tracking(0.01, 0.0, 0.0, &k, 0.01);
/// assert!(s.theta < 0.004);
/// ```
#[inline]
pub fn solve_tracking(
    b: f64,
    c: f64,
    w: f64,
    k: &AxisConstraints,
    prev_target: f64,
) -> AxisSolution {
    let plain = solve(b, c, w, k);
    if plain.case == KktCase::Interior
        || plain.case == KktCase::Recovery
        || !prev_target.is_finite()
    {
        return plain;
    }
    let theta_k = k.theta_k;
    let a = k.accel_step;
    let u = plain.unconstrained - prev_target;
    let e = prev_target - theta_k;
    let tb = if e >= 0.0 {
        Interval::new(f64::NEG_INFINITY, theta_k + u + braking_step(e, a))
    } else {
        Interval::new(theta_k + u - braking_step(-e, a), f64::INFINITY)
    };
    if tb.contains(plain.theta) {
        return AxisSolution {
            target_braking: tb,
            ..plain
        };
    }
    let s = plain.set;
    let i = s.intersect(&tb);
    let mut mu = Multipliers::default();
    let theta = if i.is_empty() {
        toward(&s, &tb)
    } else {
        let theta = i.clamp(plain.unconstrained);
        let w = sane_weight(w);
        let grad_num = b + w * c - (1.0 + w) * theta;
        mu.target = multiplier(&tb, theta, grad_num);
        theta
    };
    AxisSolution {
        theta,
        unconstrained: plain.unconstrained,
        case: KktCase::TargetBraking,
        mu,
        set: s,
        target_braking: tb,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interior_case_is_weighted_mean() {
        let k = AxisConstraints::new(0.0, 0.0, Interval::symmetric(1.0), 100.0, 1e6, 0.01);
        let s = solve(0.01, 0.02, 1.0, &k);
        assert_eq!(s.case, KktCase::Interior);
        assert!((s.theta - 0.015).abs() < 1e-15);
    }

    #[test]
    fn empty_position_recovers_at_allowed_rate() {
        // Seat at rest at 0.3 rad, the bound shrank to ±0.2: move back in
        // at the acceleration bound, not by a jump.
        let k = AxisConstraints::new(0.3, 0.3, Interval::symmetric(0.2), 1.0, 6.0, 0.01);
        let s = solve(0.3, 0.0, 0.0, &k);
        assert_eq!(s.case, KktCase::Recovery);
        assert!((s.theta - (0.3 - 6e-4)).abs() < 1e-12);
    }

    /// The NaN-free feasible set (the speed path of [`solve`]) is the plain
    /// one bit for bit, over windows that meet, miss, are empty, unbounded
    /// or NaN, whenever the acceleration window has no NaN end.
    #[test]
    fn nan_free_feasible_set_is_the_plain_one() {
        let v = [
            f64::NEG_INFINITY,
            -0.3,
            -0.1,
            -0.0,
            0.0,
            1e-4,
            0.1,
            0.3,
            f64::INFINITY,
            f64::NAN,
        ];
        let ivs: Vec<Interval> = v
            .iter()
            .flat_map(|&lo| v.iter().map(move |&hi| Interval::new(lo, hi)))
            .collect();
        let bits = |(s, ok): (Interval, bool)| (s.lo.to_bits(), s.hi.to_bits(), ok);
        let mut n = 0;
        for acc in ivs.iter().filter(|i| !(i.lo.is_nan() || i.hi.is_nan())) {
            for rate in ivs.iter().step_by(3) {
                for pos in ivs.iter().filter(|i| !(i.lo.is_nan() || i.hi.is_nan())) {
                    for brk in ivs.iter().step_by(7) {
                        let k = AxisConstraints {
                            position: *pos,
                            rate: *rate,
                            acceleration: *acc,
                            braking: *brk,
                            theta_k: 0.0,
                            accel_step: 1e-4,
                        };
                        let (want, got) = (bits(k.feasible_set()), bits(k.feasible_set_no_nan()));
                        assert_eq!(got, want, "{k:?}");
                        n += 1;
                    }
                }
            }
        }
        assert!(n > 100_000, "{n}");
    }
}
