//! The full tilt: sustained force rendered whole and reached as fast as it is
//! worth (docs/design.md §5.6), a named option of the ROMA chain
//! (`[cueing.full_tilt]`, off by default).
//!
//! Where the causal MPC beat ROMA by more than 1.25× (the take-off roll, the
//! initial climb, the stall, the taxi's throttle-up and turns) the difference
//! was the x channel: the MPC tilts until gravity through the tilt, `g·θ`, is
//! the aircraft's whole sustained force (its model is `f_x ≈ ℓ·β̈ − g·β`, so
//! any other tilt is an error it pays for), and it gets there at 3–4°/s,
//! paying a little rotation above the canal threshold for a much larger
//! force error it removes. ROMA rendered the tilt at the tuned `k_s` (0.48 on
//! the c172x: half the force) and at the 2°/s tilt-rate limit.
//!
//! The option does the same two things:
//!
//! - the ROMA chain's tilt target is `s·f_lp/g` with its own scale `s` per
//!   axis (`pitch_scale`, `roll_scale`, in (0, 1]) in place of `k_s`; CLWF,
//!   the classical baseline, keeps `k_s`;
//! - while the tilt moves outward toward a target beyond it, its rate bound
//!   is `min(ω_max, ω₀·√(1 + w·F²))`, with `F` the force the tilt does not
//!   yet render, above the otoliths' threshold, over that threshold:
//!
//! ```text
//! d = |u| − |θ|   when u ≠ 0, θ·u ≥ 0 and |u| > |θ|; else 0    (rad)
//! F = max(0, g·d/s − f_th) / f_th                              f_th = 0.17 m/s²
//! ω = min(ω_max, ω₀·√(1 + w·F²))
//! ```
//!
//! `u/s` is the tilt whose `g·θ` is the aircraft's whole sustained force, so
//! `g·d/s` is the force still missing. It is the mirror of the tilt return
//! of docs/design.md §5.5 (`crate::tilt_return`), with the same trade: a tilt
//! at `u·ω₀` for the time `Δ/(u·ω₀)` costs `(u − 1)²` on the canal and `F²`
//! on the otoliths per unit time, least at `u* = √(1 + w·F²)`. As the missing
//! force falls under `f_th` the bound is back at `ω₀`, so the tilt arrives as
//! gently as the plain one; the acceleration bound is unchanged (`ℓ·θ̈` ≤
//! 0.17 m/s², docs/design.md §5.3), so the faster tilt is never felt as a
//! linear onset, and the stage's limits act downstream as before. Nothing
//! here allocates.

use crate::frames::G0;
use crate::params::{FullTiltParams, TILT_ONSET_THRESHOLD_MPS2};

/// The outward rate law of one tilt axis, built from the validated
/// [`FullTiltParams`], the plain tilt-rate limit and the axis's scale.
///
/// ```
/// use cueing::params::FullTiltParams;
/// use cueing::full_tilt::FullTilt;
/// let p = FullTiltParams { enabled: true, ..FullTiltParams::default() };
/// let l = FullTilt::new(&p, 2f64.to_radians(), 1.0);
/// // Returning toward home: the plain limit (the tilt return's business).
/// assert_eq!(l.rate_bound(0.05, 0.0), 2f64.to_radians());
/// // Tilting out toward 8° from 0: faster than the plain limit.
/// assert!(l.rate_bound(0.0, 8f64.to_radians()) > 2f64.to_radians());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullTilt {
    /// The plain tilt-rate limit `ω₀`, rad/s.
    base_rate: f64,
    /// Cap `ω_max`, rad/s.
    max_rate: f64,
    /// Weight `w`, dimensionless.
    force_weight: f64,
    /// `1/s`, dimensionless: the target over the scale is the tilt that
    /// renders the aircraft's whole force.
    inv_scale: f64,
}

impl FullTilt {
    /// The law for the validated `p` over the plain tilt-rate limit
    /// `base_rate` (rad/s), for the axis's tilt scale `scale`
    /// (dimensionless, in (0, 1]).
    pub fn new(p: &FullTiltParams, base_rate: f64, scale: f64) -> Self {
        Self {
            base_rate,
            max_rate: p.max_rate_rad_s.max(base_rate),
            force_weight: p.force_weight,
            inv_scale: if scale > 0.0 { 1.0 / scale } else { 1.0 },
        }
    }

    /// How far the tilt `theta` (rad) is short of `target` (rad) while
    /// tilting out toward it on its side of home, rad (0 otherwise).
    #[inline]
    pub fn deficit(theta: f64, target: f64) -> f64 {
        if target == 0.0 || theta * target < 0.0 {
            return 0.0;
        }
        (target.abs() - theta.abs()).max(0.0)
    }

    /// The rate bound, rad/s, of a tilt at `theta` (rad) whose target is
    /// `target` (rad): `min(ω_max, ω₀·√(1 + w·F²))` while tilting out,
    /// `ω₀` otherwise (module doc).
    #[inline]
    pub fn rate_bound(&self, theta: f64, target: f64) -> f64 {
        let missing = G0 * Self::deficit(theta, target) * self.inv_scale;
        let f = (missing - TILT_ONSET_THRESHOLD_MPS2).max(0.0) / TILT_ONSET_THRESHOLD_MPS2;
        if f == 0.0 {
            return self.base_rate;
        }
        (self.base_rate * (1.0 + self.force_weight * f * f).sqrt()).min(self.max_rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::{MotionInput, Vec3};
    use crate::params::{Algorithm, CueingParams};
    use crate::washout::{Clwf, TiltLimiter};

    fn law(w: f64, scale: f64) -> FullTilt {
        let p = FullTiltParams {
            enabled: true,
            force_weight: w,
            max_rate_rad_s: 6f64.to_radians(),
            ..FullTiltParams::default()
        };
        FullTilt::new(&p, 2f64.to_radians(), scale)
    }

    #[test]
    fn deficit_is_the_target_beyond_the_tilt_on_its_side() {
        assert_eq!(FullTilt::deficit(0.04, 0.1), 0.1 - 0.04);
        assert_eq!(FullTilt::deficit(-0.04, -0.1), 0.1 - 0.04);
        assert_eq!(FullTilt::deficit(0.0, 0.1), 0.1, "from home");
        assert_eq!(FullTilt::deficit(0.1, 0.04), 0.0, "returning");
        assert_eq!(FullTilt::deficit(-0.02, 0.1), 0.0, "across home");
        assert_eq!(FullTilt::deficit(0.05, 0.0), 0.0, "target home");
    }

    #[test]
    fn rate_bound_grows_with_the_missing_force_and_is_capped() {
        let l = law(1.0, 1.0);
        let w0 = 2f64.to_radians();
        // Under f_th/g (≈ 1°) missing: the plain limit.
        assert_eq!(l.rate_bound(0.0, 0.5f64.to_radians()), w0);
        // 3° missing: F = (9.80665·0.05236 − 0.17)/0.17 = 2.02, u* = 2.25.
        let d = 3f64.to_radians();
        let f = (G0 * d - 0.17) / 0.17;
        let want = w0 * (1.0 + f * f).sqrt();
        assert!((l.rate_bound(0.01, 0.01 + d) - want).abs() < 1e-15);
        assert!(want > 2.2 * w0 && want < 2.3 * w0, "{}", want / w0);
        // Monotone in the deficit, and capped.
        let mut last = 0.0;
        for i in 0..300 {
            let r = l.rate_bound(0.0, i as f64 * 1e-3);
            assert!(r >= last && r <= 6f64.to_radians() + 1e-15);
            last = r;
        }
        assert_eq!(last, 6f64.to_radians());
        // With a scale of 0.5 the same deficit misses twice the force.
        assert!(law(1.0, 0.5).rate_bound(0.0, 0.01) > l.rate_bound(0.0, 0.01));
        // Weight 0: always the plain limit.
        assert_eq!(law(0.0, 1.0).rate_bound(0.0, 0.2), w0);
        // Returning: never above the plain limit.
        assert_eq!(l.rate_bound(0.2, 0.0), w0);
        assert_eq!(l.rate_bound(0.2, -0.2), w0);
    }

    /// A step to an 8° target from home: the option's tilt arrives sooner
    /// than the plain limiter's, peaks above 1.5 ω₀, stays within the
    /// acceleration bound and the cap, does not overshoot, and ends slow.
    #[test]
    fn tilt_out_is_faster_stays_in_the_acceleration_bound_and_lands() {
        let (rate, accel, t) = (2f64.to_radians(), 0.17 / 0.9, 0.01);
        let target = 8f64.to_radians();
        let run = |law: Option<FullTilt>| {
            let mut l = TiltLimiter::new(rate, accel, t).unwrap();
            if let Some(f) = law {
                l = l.with_full_tilt(f);
            }
            let (mut x0, mut x1) = (0.0, 0.0);
            let mut arrived = None;
            let mut peak_rate: f64 = 0.0;
            for k in 0..3000 {
                let x = l.step(target);
                assert!(x <= target + 1e-15, "no overshoot: {x}");
                let a = (x - 2.0 * x1 + x0) / (t * t);
                assert!(a.abs() <= accel * (1.0 + 1e-9), "accel {a} at {k}");
                let v = (x - x1).abs() / t;
                assert!(v <= 6f64.to_radians() * (1.0 + 1e-9), "rate {v}");
                peak_rate = peak_rate.max(v);
                if arrived.is_none() && (target - x).abs() < 1e-9 {
                    arrived = Some(k);
                    assert!(v <= rate * (1.0 + 1e-9), "lands at {v}");
                }
                (x0, x1) = (x1, x);
            }
            (arrived.expect("arrives"), peak_rate)
        };
        let (plain, plain_peak) = run(None);
        let (fast, fast_peak) = run(Some(law(1.0, 1.0)));
        assert!(plain_peak <= rate * (1.0 + 1e-12));
        assert!(fast_peak > 1.5 * rate, "{fast_peak}");
        assert!(
            (fast as f64) < 0.75 * plain as f64,
            "fast {fast} ticks, plain {plain}"
        );
    }

    /// Through the whole CLWF of the ROMA chain: a sustained 1.5 m/s² push
    /// settles on the option's scale (not `k_s`), and CLWF keeps `k_s`.
    #[test]
    fn roma_chain_tilts_to_its_scale_and_clwf_keeps_ks() {
        let run = |alg: Algorithm| {
            let mut p = CueingParams {
                algorithm: alg,
                ..CueingParams::default()
            };
            p.tilt.ks = 0.4;
            p.tilt.rate_limit_rad_s = 2f64.to_radians();
            p.full_tilt = FullTiltParams {
                enabled: true,
                pitch_scale: 0.9,
                roll_scale: 0.6,
                ..FullTiltParams::default()
            };
            let mut f = Clwf::new(&p).unwrap();
            let rest = MotionInput {
                specific_force: Vec3::new(0.0, 0.0, G0),
                angular_velocity: Vec3::zeros(),
            };
            f.start(&rest);
            let push = MotionInput {
                specific_force: Vec3::new(1.5, 1.5, G0),
                ..rest
            };
            let mut out = f.step(&push, 0.0, 0.0);
            for _ in 0..4000 {
                out = f.step(&push, 0.0, 0.0);
            }
            out.tilt
        };
        let roma = run(Algorithm::Roma);
        assert!((roma[0] + 0.9 * 1.5 / G0).abs() < 1e-9, "{roma:?}");
        assert!((roma[1] - 0.6 * 1.5 / G0).abs() < 1e-9, "{roma:?}");
        let clwf = run(Algorithm::Clwf);
        assert!((clwf[0] + 0.4 * 1.5 / G0).abs() < 1e-9, "{clwf:?}");
        assert!((clwf[1] - 0.4 * 1.5 / G0).abs() < 1e-9, "{clwf:?}");
    }

    #[test]
    fn bad_values_are_named() {
        let mut p = CueingParams::default();
        p.full_tilt.pitch_scale = 1.5;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("full_tilt.pitch_scale"), "{e}");
        let mut p = CueingParams::default();
        p.full_tilt.enabled = true;
        p.full_tilt.max_rate_rad_s = 0.01;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("full_tilt.max_rate_rad_s"), "{e}");
        let mut p = CueingParams::default();
        p.full_tilt.force_weight = f64::NAN;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("full_tilt.force_weight"), "{e}");
    }
}
