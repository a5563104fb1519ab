//! The otoliths' after-effect: after a sustained force the seat could not
//! render ends, the ROMA chain's pitch tilt goes on rendering the part the
//! rider still perceives (docs/design.md §5.8), part of the full tilt option
//! (`[cueing.full_tilt] after_effect_gain`, 0 by default: off).
//!
//! With the otolith model of docs/design.md §7 without its short lag,
//! `K(1 + τa s)/(1 + τL s)`, the perceived error of a force error `r`
//! (aircraft minus seat) is `K·((τa/τL)·r + (1 − τa/τL)·x)` with `x` the
//! model's memory, a first-order low-pass of `r` with `τL`. It is zero for
//! `r = (1 − τL/τa)·x`: once a sustained error ends (the braking the seat was
//! held back from), the seat cancels what the rider still perceives by going
//! on with a decaying error of the same sign, and then `x` decays with `τa`.
//! The causal MPC does this (docs/design.md §5.8); the tilt return alone
//! (§5.5) stops at home.
//!
//! Here, in angle: `e = u − θ_seat` is the tilt target the seat does not
//! render (the seat's pitch less the rate attitude), `x ← x + (T/τL)(e − x)`,
//! and the target given to the tilt limiter is `u − k·x`. The term is a
//! feedback on the seat's own angle with loop gain `k`: for a seat that
//! follows its target the memory decays with `τL/(1 − k)`, so `k` must be
//! below 1 (validated); `k = 1 − τL/τa` = 0.596 is the value at which the
//! perceived error is zero and the memory decays with `τa`. The tilt's rate
//! and acceleration bounds, the stage's limits, the head-onset bound and the
//! last limiter (docs/design.md §9) act downstream as before. Nothing here
//! allocates.

use crate::perception::OtolithParams;

/// The after-effect term of one tilt axis (module docs): a memory `x` (rad)
/// of the tilt the seat did not render, and the target less `k·x`.
///
/// ```
/// use cueing::after_effect::AfterEffect;
/// let mut a = AfterEffect::new(0.5, 0.01);
/// // The seat held at home under a 0.1 rad target: the target shrinks.
/// let mut t = 0.1;
/// for _ in 0..1000 {
///     t = a.target(0.1, 0.0);
/// }
/// assert!(t < 0.1 && t > 0.0);
/// // The force gone, the target is across home.
/// assert!(a.target(0.0, 0.0) < 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AfterEffect {
    /// Gain `k`, dimensionless, in [0, 1).
    gain: f64,
    /// `T/τL`, dimensionless.
    alpha: f64,
    /// Memory `x`, rad.
    mem: f64,
}

impl AfterEffect {
    /// The term for gain `gain` (dimensionless, in [0, 1), validated by
    /// `CueingParams::validate`) at period `period_s` (s), with the otoliths'
    /// `τL` of docs/design.md §7; memory 0.
    pub fn new(gain: f64, period_s: f64) -> Self {
        let tau_l = OtolithParams::default().tau_l_s;
        Self {
            gain,
            alpha: (period_s / tau_l).min(1.0),
            mem: 0.0,
        }
    }

    /// The gain `1 − τL/τa` at which the perceived error of a freed seat is
    /// zero (module docs), dimensionless.
    pub fn model_gain() -> f64 {
        let o = OtolithParams::default();
        1.0 - o.tau_l_s / o.tau_a_s
    }

    /// One step: `u` the tilt target (rad), `seat` the seat's tilt (rad, its
    /// angle less the rate attitude); returns the target less `k·x` (rad).
    #[inline]
    pub fn target(&mut self, u: f64, seat: f64) -> f64 {
        self.mem += self.alpha * ((u - seat) - self.mem);
        u - self.gain * self.mem
    }

    /// Forgets the memory (the seat at rest on its target).
    pub fn reset(&mut self) {
        self.mem = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Algorithm, CueingParams};

    #[test]
    fn a_seat_on_its_target_leaves_the_target_alone() {
        let mut a = AfterEffect::new(AfterEffect::model_gain(), 0.01);
        for k in 0..5000 {
            let u = 0.1 * (k as f64 * 0.01).sin();
            assert_eq!(a.target(u, u), u);
        }
    }

    #[test]
    fn model_gain_is_one_minus_tau_l_over_tau_a() {
        assert!((AfterEffect::model_gain() - (1.0 - 5.33 / 13.2)).abs() < 1e-12);
    }

    /// A seat that follows its target after being held: the memory decays
    /// with `τL/(1 − k)` (for the model gain, `τa`), the target crosses
    /// home and comes back, and `k` = 1 would never decay.
    #[test]
    fn after_the_hold_the_target_crosses_home_and_decays_with_tau_a() {
        let t = 0.01;
        let run = |k: f64| {
            let mut a = AfterEffect::new(k, t);
            // 8 s of a 0.2 rad target with the seat held at 0.1 rad.
            for _ in 0..800 {
                a.target(0.2, 0.1);
            }
            // Then the target is 0 and the seat follows what it is given.
            let mut seat = a.target(0.0, 0.1);
            let first = seat;
            for _ in 0..1320 {
                seat = a.target(0.0, seat);
            }
            (first, seat)
        };
        let k = AfterEffect::model_gain();
        let (first, after) = run(k);
        assert!(first < -0.01, "{first}");
        // 13.2 s later (one τa), e⁻¹ of it is left, within 2 %.
        let ratio = after / first;
        assert!((ratio - (-1f64).exp()).abs() < 0.02, "{ratio}");
        // k = 0 leaves it alone; k = 1 does not decay.
        assert_eq!(run(0.0), (0.0, 0.0));
        let (f1, a1) = run(1.0);
        assert!((a1 / f1 - 1.0).abs() < 1e-9, "{f1} {a1}");
    }

    /// Through the whole CLWF of the ROMA chain as the c172x profile has it
    /// (the tilt return and the lead limit on), with the seat held at 0.1
    /// rad through a 3.5 m/s² braking: after it ends the pitch command goes
    /// across home (the after-effect), and `clwf` ignores the option.
    #[test]
    fn roma_chain_tilts_through_home_after_a_held_braking_and_clwf_does_not() {
        let run = |alg: Algorithm, gain: f64| {
            let mut p = crate::tilt_lead::tests::braking_params(alg, Some(0.001));
            p.full_tilt.after_effect_gain = gain;
            p.tilt_return.enabled = true;
            crate::tilt_lead::tests::held_braking(&p, 0.1)
                .iter()
                .fold(0.0_f64, |low, &(c, _)| low.min(c))
        };
        let g = AfterEffect::model_gain();
        let low = run(Algorithm::Roma, g);
        assert!(low < -0.01, "crosses home: {low}");
        assert!(run(Algorithm::Roma, 0.0) > -1e-9, "off: never past home");
        assert!(run(Algorithm::Clwf, g) > -1e-9, "CLWF ignores it");
    }

    #[test]
    fn bad_gains_are_named() {
        for bad in [-0.1, 1.0, 1.5, f64::NAN] {
            let mut p = CueingParams::default();
            p.full_tilt.after_effect_gain = bad;
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains("full_tilt.after_effect_gain"), "{bad}: {e}");
        }
    }
}
