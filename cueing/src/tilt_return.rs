//! The tilt return that knows the force is gone (docs/design.md §5.5), a
//! named option of the ROMA chain (`[cueing.tilt_return]`, off by default).
//!
//! Tilt coordination renders a sustained specific force by gravity through
//! the seat's tilt, `g·θ`. When the force ends (the aircraft has stopped
//! after braking, a turn is rolled out), the tilt target drops with it, but
//! the tilt may only come back at the tilt-rate limit `ω₀` (2°/s in the
//! profiles, under the canal thresholds), so for seconds the rider feels a
//! force the aircraft no longer has: a 5° tilt is 0.86 m/s² at the head, five
//! times the otoliths' threshold.
//!
//! Returning faster trades that false force against a rotation the canals
//! feel. Over a return of `Δ` at a constant rate `ω = u·ω₀` (time `Δ/ω`), the
//! squared errors the perception score charges, each normalised by its
//! threshold, are `(u − 1)²` on the canal (the part of the rate above the
//! threshold) and `F²` on the otoliths (`F` = the false force above the
//! threshold over the threshold), so the return costs `(Δ/(u·ω₀))·((u − 1)² +
//! w·F²)`, least at
//!
//! ```text
//! u* = √(1 + w·F²),   F = max(0, g·x − f_th) / f_th
//! ```
//!
//! with `x` the tilt's excess over `u/k_s` on its own side of home (`|θ| −
//! |u/k_s|` while the target `u = k_s·f_lp/g` has the tilt's sign, `|θ|` when
//! it is on the other side or zero): `u/k_s` is the tilt whose `g·θ` is the
//! aircraft's whole sustained force, so only the tilt beyond it renders a
//! force the aircraft does not have (with `k_s < 1` a tilt between `u` and
//! `u/k_s` still renders less than the aircraft has, and returns at `ω₀`).
//! `f_th` = [`TILT_ONSET_THRESHOLD_MPS2`] and `w` =
//! `force_weight`. The rate bound of a returning tilt is `min(ω_max, ω₀·u*)`:
//! the larger the false force, the faster it goes, and as the excess falls
//! under `f_th/g` (1° at 0.17 m/s²) the bound is back at `ω₀`, so the return
//! ends as gently as the plain one. Moving away from home (rendering a
//! force) the bound stays `ω₀`. The acceleration limit is unchanged, so the
//! tilt's own head onset `ℓ·θ̈` stays under the linear threshold whatever the
//! rate (docs/design.md §5.3). Nothing here allocates.

use crate::frames::G0;
use crate::params::{TiltReturnParams, TILT_ONSET_THRESHOLD_MPS2};

/// The return-rate law of one tilt axis, built from the validated
/// [`TiltReturnParams`] and the plain tilt-rate limit.
///
/// ```
/// use cueing::params::TiltReturnParams;
/// use cueing::tilt_return::TiltReturn;
/// let p = TiltReturnParams { enabled: true, ..TiltReturnParams::default() };
/// let r = TiltReturn::new(&p, 2f64.to_radians(), 1.0);
/// // Tilting out (target beyond the tilt): the plain limit.
/// assert_eq!(r.rate_bound(0.01, 0.05), 2f64.to_radians());
/// // Returning from 5° to a target of 0: faster than the plain limit.
/// assert!(r.rate_bound(5f64.to_radians(), 0.0) > 2f64.to_radians());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltReturn {
    /// The plain tilt-rate limit `ω₀`, rad/s.
    base_rate: f64,
    /// Cap `ω_max`, rad/s.
    max_rate: f64,
    /// Weight `w`, dimensionless.
    force_weight: f64,
    /// `1/k_s`, dimensionless: the target over `k_s` is the tilt that
    /// renders the aircraft's whole force.
    inv_ks: f64,
}

impl TiltReturn {
    /// The law for the validated `p` over the plain tilt-rate limit
    /// `base_rate` (rad/s), for the tilt scale `ks` (dimensionless,
    /// `tilt.ks`).
    pub fn new(p: &TiltReturnParams, base_rate: f64, ks: f64) -> Self {
        Self {
            base_rate,
            max_rate: p.max_rate_rad_s.max(base_rate),
            force_weight: p.force_weight,
            // With k_s = 0 every target is 0 and the scale does not matter.
            inv_ks: if ks > 0.0 { 1.0 / ks } else { 1.0 },
        }
    }

    /// The tilt's excess over `target` on its own side of home, rad (0 when
    /// the tilt is not returning toward home).
    #[inline]
    pub fn excess(theta: f64, target: f64) -> f64 {
        // Returning: the error points toward home.
        if theta * (target - theta) >= 0.0 {
            return 0.0;
        }
        if target * theta > 0.0 {
            theta.abs() - target.abs()
        } else {
            theta.abs()
        }
    }

    /// The rate bound, rad/s, of a tilt at `theta` (rad) whose target is
    /// `target` (rad): `min(ω_max, ω₀·√(1 + w·F²))` while returning, `ω₀`
    /// otherwise (module doc).
    #[inline]
    pub fn rate_bound(&self, theta: f64, target: f64) -> f64 {
        // Only the tilt beyond what renders the aircraft's whole force
        // (`target/k_s`) is a force the aircraft does not have.
        let x = Self::excess(theta, target * self.inv_ks);
        let f = (G0 * x - TILT_ONSET_THRESHOLD_MPS2).max(0.0) / TILT_ONSET_THRESHOLD_MPS2;
        if f == 0.0 {
            return self.base_rate;
        }
        (self.base_rate * (1.0 + self.force_weight * f * f).sqrt()).min(self.max_rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::washout::TiltLimiter;

    fn law(w: f64) -> TiltReturn {
        let p = TiltReturnParams {
            enabled: true,
            force_weight: w,
            max_rate_rad_s: 8f64.to_radians(),
        };
        TiltReturn::new(&p, 2f64.to_radians(), 1.0)
    }

    #[test]
    fn excess_is_the_tilt_beyond_its_target_toward_home() {
        assert_eq!(TiltReturn::excess(0.1, 0.04), 0.1 - 0.04);
        assert_eq!(TiltReturn::excess(-0.1, -0.04), 0.1 - 0.04);
        assert_eq!(TiltReturn::excess(0.1, -0.3), 0.1, "target across home");
        assert_eq!(TiltReturn::excess(0.1, 0.0), 0.1);
        assert_eq!(TiltReturn::excess(0.04, 0.1), 0.0, "tilting out");
        assert_eq!(TiltReturn::excess(0.0, 0.1), 0.0, "at home");
    }

    #[test]
    fn rate_bound_grows_with_the_false_force_and_is_capped() {
        let l = law(1.0);
        let w0 = 2f64.to_radians();
        // Under f_th/g (≈ 1°) of excess: the plain limit.
        assert_eq!(l.rate_bound(0.5f64.to_radians(), 0.0), w0);
        // 3°: F = (9.80665·0.05236 − 0.17)/0.17 = 2.02, u* = √(1 + F²) = 2.25.
        let x = 3f64.to_radians();
        let f = (G0 * x - 0.17) / 0.17;
        let want = w0 * (1.0 + f * f).sqrt();
        assert!((l.rate_bound(x, 0.0) - want).abs() < 1e-15);
        assert!(want > 2.2 * w0 && want < 2.3 * w0, "{}", want / w0);
        // Monotone in the excess, and capped.
        let mut last = 0.0;
        for i in 0..200 {
            let r = l.rate_bound(i as f64 * 1e-3, 0.0);
            assert!(r >= last && r <= 8f64.to_radians() + 1e-15);
            last = r;
        }
        assert_eq!(last, 8f64.to_radians());
        // With k_s = 0.5 a tilt of 3° toward a target of 1.5° renders the
        // aircraft's whole force: no excess, the plain limit.
        let half = TiltReturn::new(
            &TiltReturnParams {
                enabled: true,
                ..Default::default()
            },
            w0,
            0.5,
        );
        assert_eq!(half.rate_bound(x, 0.5 * x), w0);
        assert!(half.rate_bound(x, 0.1 * x) > w0);
        // Weight 0: always the plain limit.
        assert_eq!(law(0.0).rate_bound(0.2, 0.0), w0);
    }

    /// A 5° tilt whose target drops to 0 returns faster than the plain
    /// limiter, without overshoot, with the same acceleration bound, and
    /// ends at the plain rate.
    #[test]
    fn return_is_faster_stays_in_the_acceleration_bound_and_lands() {
        let (rate, accel, t) = (2f64.to_radians(), 0.17 / 0.9, 0.01);
        let run = |ret: Option<TiltReturn>| {
            let mut l = TiltLimiter::new(rate, accel, t).unwrap();
            if let Some(r) = ret {
                l = l.with_return(r);
            }
            l.reset_to(5f64.to_radians());
            let (mut x0, mut x1) = (l.value(), l.value());
            let mut settled = None;
            let mut peak_rate: f64 = 0.0;
            for k in 0..2000 {
                let x = l.step(0.0);
                assert!(x >= -1e-15, "no overshoot past the target: {x}");
                let a = (x - 2.0 * x1 + x0) / (t * t);
                assert!(a.abs() <= accel * (1.0 + 1e-9), "accel {a} at {k}");
                peak_rate = peak_rate.max((x - x1).abs() / t);
                if settled.is_none() && x.abs() < 1e-9 {
                    settled = Some(k);
                    // The last steps of the return were at most the plain rate.
                    assert!((x1 - x0).abs() / t <= rate * (1.0 + 1e-9));
                }
                (x0, x1) = (x1, x);
            }
            (settled.expect("reaches home"), peak_rate)
        };
        let (plain, plain_peak) = run(None);
        let (fast, fast_peak) = run(Some(law(1.0)));
        assert!(plain_peak <= rate * (1.0 + 1e-12));
        assert!(fast_peak > 1.5 * rate, "{fast_peak}");
        assert!(
            (fast as f64) < 0.75 * plain as f64,
            "fast {fast} ticks, plain {plain}"
        );
    }
}
