//! The tilt lead limit: the ROMA chain's tilt waits where the workspace holds
//! the seat (docs/design.md §5.8), part of the full tilt option
//! (`[cueing.full_tilt] max_lead_rad`, unset by default).
//!
//! In the c172x landing's braking (−3.55 m/s² for 8 s) the full tilt's target
//! is 13.5° while the workspace holds the seat's pitch at 7.07°: the tilt's
//! rate limiter winds up to 13.5°, and when the force ends it must come back
//! the 6.4° it led the seat (1.2 s) before the seat moves at all, while the
//! rider feels the tilt's `g·θ` with no force to explain it. With the limit,
//! the tilt's command (rate attitude + tilt) is held within `m` of the seat's
//! angle on the side away from home, so the return starts when the force
//! ends. Inward of the seat, and wherever the seat follows the command, it
//! does nothing. The tilt's rate and acceleration bounds are those of the
//! limiter it acts on; the stage's limits, the head-onset bound and the last
//! limiter (docs/design.md §9) act downstream as before.

/// The tilt `y` (rad) held within `m` (rad) beyond the seat's tilt `seat`
/// (rad) on the side away from home: `Some(bound)` when `y` is further out
/// than `seat ± m` (on `y`'s side of home; a seat across home counts as home),
/// else `None`.
///
/// ```
/// use cueing::tilt_lead::lead_bound;
/// assert_eq!(lead_bound(0.2, 0.12, 0.01), Some(0.13));
/// assert_eq!(lead_bound(0.1, 0.12, 0.01), None);
/// assert_eq!(lead_bound(-0.2, 0.05, 0.01), Some(-0.01));
/// ```
#[inline]
pub fn lead_bound(y: f64, seat: f64, m: f64) -> Option<f64> {
    if y > 0.0 {
        let hi = seat.max(0.0) + m;
        (y > hi).then_some(hi)
    } else if y < 0.0 {
        let lo = seat.min(0.0) - m;
        (y < lo).then_some(lo)
    } else {
        None
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::frames::{MotionInput, Vec3, G0};
    use crate::params::{Algorithm, CueingParams, FullTiltParams};
    use crate::washout::Clwf;

    #[test]
    fn bound_is_seat_plus_margin_outward_only() {
        // Outward beyond the seat: held at seat + m, either side of home
        // (binary-exact values).
        assert_eq!(lead_bound(0.5, 0.25, 0.125), Some(0.375));
        assert_eq!(lead_bound(-0.5, -0.25, 0.125), Some(-0.375));
        // Within the margin, or inward of the seat: untouched.
        assert_eq!(lead_bound(0.375, 0.25, 0.125), None);
        assert_eq!(lead_bound(0.125, 0.25, 0.125), None);
        assert_eq!(lead_bound(-0.125, -0.25, 0.125), None);
        // A seat across home counts as home.
        assert_eq!(lead_bound(0.5, -0.25, 0.125), Some(0.125));
        assert_eq!(lead_bound(-0.5, 0.25, 0.125), Some(-0.125));
        // At home nothing is held.
        assert_eq!(lead_bound(0.0, 0.25, 0.125), None);
    }

    /// Flies a 3.5 m/s² braking for 8 s then none through the CLWF of `p`,
    /// with the seat's pitch held within ±`hold` rad (a workspace bound) and
    /// otherwise following the command; returns per tick (command pitch,
    /// seat pitch), rad. Shared with `after_effect`'s tests.
    pub(crate) fn held_braking(p: &CueingParams, hold: f64) -> Vec<(f64, f64)> {
        let mut f = Clwf::new(p).unwrap();
        let rest = MotionInput {
            specific_force: Vec3::new(0.0, 0.0, G0),
            angular_velocity: Vec3::zeros(),
        };
        f.start(&rest);
        let brake = MotionInput {
            specific_force: Vec3::new(-3.5, 0.0, G0),
            ..rest
        };
        let n = (8.0 / p.period_s) as usize;
        let mut seat = 0.0_f64;
        let mut out = Vec::new();
        for k in 0..3 * n {
            let u = if k < n { &brake } else { &rest };
            let c = f.step(u, seat, 0.0).command[1];
            seat = c.clamp(-hold, hold);
            out.push((c, seat));
        }
        out
    }

    /// [`held_braking`] with the full tilt of scale 0.65 and the lead limit
    /// `lead`, for `alg`.
    fn braking(alg: Algorithm, lead: Option<f64>, hold: f64) -> Vec<(f64, f64)> {
        held_braking(&braking_params(alg, lead), hold)
    }

    /// The parameters of these tests: `alg` with a 2°/s tilt rate and the
    /// full tilt of scale 0.65 with the lead limit `lead`. Shared with
    /// `after_effect`'s tests.
    pub(crate) fn braking_params(alg: Algorithm, lead: Option<f64>) -> CueingParams {
        let mut p = CueingParams {
            algorithm: alg,
            ..CueingParams::default()
        };
        p.tilt.rate_limit_rad_s = 2f64.to_radians();
        p.full_tilt = FullTiltParams {
            enabled: true,
            pitch_scale: 0.65,
            max_lead_rad: lead,
            ..FullTiltParams::default()
        };
        p
    }

    #[test]
    fn tilt_waits_at_the_held_seat_and_returns_when_the_force_ends() {
        let (m, hold) = (0.0087, 0.1234);
        let with = braking(Algorithm::Roma, Some(m), hold);
        let without = braking(Algorithm::Roma, None, hold);
        // The target (0.65·3.5/g = 13.3°) is beyond the held 7.07°: without
        // the limit the command winds up past the seat, with it never more
        // than m beyond it, plus the one step the tilt takes after the hold
        // (at most the full tilt's 5°/s cap for a period).
        let step = FullTiltParams::default().max_rate_rad_s * CueingParams::default().period_s;
        let peak = |v: &[(f64, f64)]| v.iter().map(|c| c.0).fold(0.0, f64::max);
        assert!(peak(&without) > hold + 0.05, "{}", peak(&without));
        for (k, &(c, s)) in with.iter().enumerate() {
            assert!(
                c <= s.max(0.0) + m + step + 1e-12,
                "tick {k}: {c} vs seat {s}"
            );
        }
        assert!(peak(&with) > hold, "the seat still reaches its bound");
        // The seat leaves its bound sooner after the force ends (at 8 s).
        let n = with.len() / 3;
        let leave = |v: &[(f64, f64)]| {
            v[n..]
                .iter()
                .position(|c| c.1 < 0.5 * hold)
                .expect("the seat comes back")
        };
        let (a, b) = (leave(&with), leave(&without));
        assert!(
            (a as f64) < 0.7 * b as f64,
            "with {a} ticks, without {b} ticks"
        );
        // It still comes home, and never past it by more than rounding.
        assert!(with.last().unwrap().1.abs() < 1e-6);
        assert!(with.iter().all(|c| c.0 > -1e-9), "no overshoot");
    }

    #[test]
    fn does_nothing_where_the_seat_follows_or_in_clwf() {
        // The seat is never held: the command is the same with and without.
        let free = braking(Algorithm::Roma, Some(0.0087), 1.0);
        let plain = braking(Algorithm::Roma, None, 1.0);
        assert_eq!(free, plain);
        // CLWF, the classical baseline, ignores the option.
        let clwf = braking(Algorithm::Clwf, Some(0.0087), 0.05);
        let clwf_plain = braking(Algorithm::Clwf, None, 0.05);
        assert_eq!(clwf, clwf_plain);
        assert!(clwf.iter().any(|c| c.0 > 0.05 + 0.01), "CLWF winds up");
    }

    #[test]
    fn bad_margin_is_named() {
        for bad in [0.0, -0.01, f64::NAN, f64::INFINITY] {
            let mut p = CueingParams::default();
            p.full_tilt.max_lead_rad = Some(bad);
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains("full_tilt.max_lead_rad"), "{bad}: {e}");
        }
    }
}
