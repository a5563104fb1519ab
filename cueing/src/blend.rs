//! `roma-accel`: ROMA's pitch and roll blended in acceleration space
//! (docs/design.md §5), a named variant beside the dissertation's form.
//!
//! The dissertation's problem `min (θ − b)² + W·(θ − c)²` written in the
//! step's angular acceleration `θ̈ = (θ − 2θ_k + θ_(k−1))/T²` is
//!
//! ```text
//! θ̈* = ( (b − θ_pred)/T² + W·â/ℓ ) / (1 + W),   θ_pred = 2θ_k − θ_(k−1)
//! ```
//!
//! so its pull toward `b` is a dead-beat one (all the way to `b` in one
//! step): the onset term matters only while `W ≫ 1`, and when `W` falls the
//! seat snaps back toward `b`. This variant replaces the dead-beat pull by a
//! critically damped one of natural frequency `ω_b`,
//!
//! ```text
//! θ̈_b = ω_b²·(b − θ_k) − 2ω_b·θ̇_k,   θ̇_k = (θ_k − θ_(k−1))/T
//! θ̈   = (θ̈_b + W·â/ℓ) / (1 + W),     W = K_p·|â|·exp(−K_e·|θ_k|)
//! ```
//!
//! and the next angle `θ_pred + T²·θ̈` is then clamped into exactly ROMA's
//! feasible set (position, rate, acceleration, braking, and the braking on
//! a moving target: [`solve_tracking`] with `W = 0`), so it can never leave
//! it. Both terms are accelerations, so `W` is of order 1 and needs no
//! period scaling.

use crate::params::RomaAccelParams;
use crate::roma::{solve_tracking, AxisConstraints, AxisSolution};

/// The acceleration-space blend of one axis, built once from the parameters.
///
/// ```
/// use cueing::blend::AccelBlend;
/// use cueing::bounds::Interval;
/// use cueing::params::RomaAccelParams;
/// use cueing::roma::AxisConstraints;
/// let t = 0.01;
/// let blend = AccelBlend::new(&RomaAccelParams::default(), t);
/// // At rest at home, b = 0, an onset demand â = 1 m/s² at ℓ = 1 m
/// // (1 rad/s²): the seat accelerates by W/(1 + W) of it, W = K_p·|â|.
/// let k = AxisConstraints::new(0.0, 0.0, Interval::symmetric(0.2), 1.0, 6.0, t);
/// let s = blend.solve(0.0, 1.0, 1.0, &k, 0.0);
/// let w = 4.0 * 1.0;
/// assert!((s.w - w).abs() < 1e-12);
/// assert!((s.solution.theta - t * t * w / (1.0 + w)).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelBlend {
    /// `K_p`, s²/m.
    kp: f64,
    /// `K_e`, 1/rad.
    ke: f64,
    /// `ω_b²`, 1/s².
    pull_k: f64,
    /// `2ω_b`, 1/s.
    pull_d: f64,
    /// `1/T`, 1/s.
    inv_t: f64,
    /// `T²`, s².
    t2: f64,
}

/// One axis's answer of [`AccelBlend::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlendStep {
    /// The clamped answer (its `unconstrained` is the blended angle
    /// `θ_pred + T²·θ̈`), rad.
    pub solution: AxisSolution,
    /// The onset target `c = θ_pred + T²·â/ℓ`, rad (as ROMA's `c`).
    pub c: f64,
    /// The weight `W`, dimensionless.
    pub w: f64,
}

impl AccelBlend {
    /// The blend for period `period` (s); `p` validated by
    /// [`crate::CueingParams::validate`].
    pub fn new(p: &RomaAccelParams, period: f64) -> Self {
        let w = p.pull_freq_rad_s;
        Self {
            kp: p.kp,
            ke: p.ke,
            pull_k: w * w,
            pull_d: 2.0 * w,
            inv_t: 1.0 / period,
            t2: period * period,
        }
    }

    /// One step: `b` the attitude target (rad), `onset` the signed onset
    /// demand at the head (pitch `+â_x`, roll `−â_y`, m/s²), `head_height`
    /// ℓ (m), `k` the axis's constraints (built from `θ_k`, `θ_(k−1)`),
    /// `prev_target` the previous step's blended angle (rad).
    #[inline]
    pub fn solve(
        &self,
        b: f64,
        onset: f64,
        head_height: f64,
        k: &AxisConstraints,
        prev_target: f64,
    ) -> BlendStep {
        let th = k.theta_k;
        // θ_pred = 2θ_k − θ_(k−1) is the acceleration window's midpoint.
        let pred = 0.5 * (k.acceleration.lo + k.acceleration.hi);
        let rate = (pred - th) * self.inv_t;
        let demand = onset / head_height;
        let w = self.kp * onset.abs() * (-self.ke * th.abs()).exp();
        let w = if w.is_finite() { w } else { 0.0 };
        let pull = self.pull_k * (b - th) - self.pull_d * rate;
        let acc = (pull + w * demand) / (1.0 + w);
        let target = pred + self.t2 * acc;
        BlendStep {
            solution: solve_tracking(target, target, 0.0, k, prev_target),
            c: pred + self.t2 * demand,
            w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::Interval;
    use crate::roma::KktCase;

    fn blend() -> AccelBlend {
        AccelBlend::new(&RomaAccelParams::default(), 0.01)
    }

    /// With no onset the pull is a critically damped second-order return:
    /// it reaches `b` without overshoot and comes to rest there.
    #[test]
    fn pull_alone_is_critically_damped() {
        let bl = blend();
        let (mut prev, mut cur, mut tgt) = (0.0, 0.0, 0.0);
        let b = 0.05;
        let mut max = 0.0f64;
        for _ in 0..2000 {
            let k = AxisConstraints::new(cur, prev, Interval::symmetric(0.2), 1.0, 6.0, 0.01);
            let s = bl.solve(b, 0.0, 0.9, &k, tgt);
            assert_eq!(s.w, 0.0);
            tgt = s.solution.unconstrained;
            (prev, cur) = (cur, s.solution.theta);
            max = max.max(cur);
        }
        assert!(max <= b * (1.0 + 1e-6), "overshoot to {max}");
        assert!((cur - b).abs() < 1e-9 && (cur - prev).abs() < 1e-12);
    }

    /// A large weight follows the onset demand: the delivered head onset
    /// `ℓ·θ̈` approaches the demand `â`, which the angle-space form cannot
    /// do with a weight of order 1.
    #[test]
    fn weight_blends_toward_the_demand() {
        let bl = AccelBlend::new(
            &RomaAccelParams {
                kp: 100.0,
                ..RomaAccelParams::default()
            },
            0.01,
        );
        let k = AxisConstraints::new(0.0, 0.0, Interval::symmetric(0.2), 1.0, 6.0, 0.01);
        let s = bl.solve(0.0, 0.5, 0.9, &k, 0.0);
        let delivered = 0.9 * s.solution.theta / 1e-4;
        assert!((delivered - 0.5 * s.w / (1.0 + s.w)).abs() < 1e-9);
        assert!(delivered > 0.49, "{delivered}");
    }

    /// The answer is always in ROMA's feasible set, however large the demand.
    #[test]
    fn never_leaves_the_feasible_set() {
        let bl = blend();
        let (mut prev, mut cur, mut tgt) = (0.0, 0.0, 0.0);
        let iv = Interval::new(-0.15, 0.1);
        let mut hit_bound = false;
        for j in 0..3000 {
            let onset = if (j / 300) % 2 == 0 { 40.0 } else { -40.0 };
            let k = AxisConstraints::new(cur, prev, iv, 1.0, 0.35, 0.01);
            let s = bl.solve(0.3, onset, 0.9, &k, tgt);
            let (set, _) = k.feasible_set();
            assert!(set.contains(s.solution.theta), "step {j}");
            assert!(iv.contains(s.solution.theta), "step {j}");
            let acc = (s.solution.theta - 2.0 * cur + prev) / 1e-4;
            assert!(acc.abs() <= 0.35 * (1.0 + 1e-9), "step {j}: {acc}");
            hit_bound |= s.solution.case != KktCase::Interior;
            tgt = s.solution.unconstrained;
            (prev, cur) = (cur, s.solution.theta);
        }
        assert!(hit_bound, "the constraints were exercised");
    }
}
