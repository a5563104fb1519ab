//! The perceptual rotation washout of the ROMA chain (docs/design.md §5.4),
//! a named option (`[cueing.perceptual]`, off by default) that replaces the
//! pitch and roll rate high-passes of the rate channel.
//!
//! The classical rate channel integrates a 2nd-order high-pass of the body
//! rates into `θ_att`. It is linear, so the seat returns to neutral as fast as
//! it left: after a 20°/s roll pulse a 6 rad/s high-pass gives a 1.2° blip
//! and a return at 2.7°/s — above the canal threshold (2.04°/s) and opposite
//! to the aircraft's roll, a false cue — and every degree of the blip turns
//! gravity into a lateral force the aircraft does not have. A low break
//! frequency returns slowly but runs into the stops.
//!
//! This washout decides the rate `θ̇_att` itself, per axis, from the Euler
//! rate `e` and the current `θ_att`:
//!
//! ```text
//! r     = sign(e)·max(|e| − d, 0)                     dead band d
//! r_out = r·max(0, 1 − |θ_att|/B)   when r moves θ_att outward, else r
//! ret   = −sign(θ_att)·min(ω_r·|θ_att|, v_r)          return, capped at v_r
//! θ̇_att = r_out + ret
//! ```
//!
//! - the **dead band** `d` leaves the rates a rider would not perceive (or
//!   would not miss) unrendered, so they cost no tilt;
//! - the **excursion budget** `B` fades the outward rendering to nothing at
//!   `|θ_att| = B`: the rotation cue is the onset of the aircraft's rotation,
//!   and the tilt it leaves stays small;
//! - the **return** is first order at `ω_r` with its rate capped at `v_r`,
//!   which a profile sets below the canal threshold, so that going back to
//!   neutral is not itself felt as a rotation.
//!
//! The position, rate, acceleration and braking limits are still those of
//! ROMA's stage, downstream. Nothing here allocates.

use crate::params::PerceptualParams;

/// The perceptual washout of one axis (pitch or roll), built from the
/// validated [`PerceptualParams`].
///
/// ```
/// use cueing::params::PerceptualParams;
/// use cueing::perceptual::PerceptualWashout;
/// let p = PerceptualParams { enabled: true, ..PerceptualParams::default() };
/// let w = PerceptualWashout::new(&p);
/// // Below the dead band, at neutral: nothing is rendered.
/// assert_eq!(w.rate(0.5 * p.dead_band_rad_s, 0.0), 0.0);
/// // Far out and no aircraft rate: the return is capped at v_r.
/// assert_eq!(w.rate(0.0, 1.0), -p.return_rate_rad_s);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptualWashout {
    /// Dead band `d`, rad/s.
    dead_band: f64,
    /// `1/B`, 1/rad.
    inv_budget: f64,
    /// Return break frequency `ω_r`, rad/s.
    return_freq: f64,
    /// Return-rate cap `v_r`, rad/s.
    return_rate: f64,
}

impl PerceptualWashout {
    /// The washout for the parameters `p` (validated by
    /// [`crate::CueingParams::validate`]).
    pub fn new(p: &PerceptualParams) -> Self {
        Self {
            dead_band: p.dead_band_rad_s,
            inv_budget: 1.0 / p.excursion_rad,
            return_freq: p.return_freq_rad_s,
            return_rate: p.return_rate_rad_s,
        }
    }

    /// The rate channel's rate `θ̇_att` (rad/s) for the Euler rate `e`
    /// (rad/s) at the current `θ_att` (rad); see the module docs.
    #[inline]
    pub fn rate(&self, e: f64, theta: f64) -> f64 {
        let m = (e.abs() - self.dead_band).max(0.0);
        let r = m.copysign(e);
        let r_out = if r * theta > 0.0 {
            r * (1.0 - theta.abs() * self.inv_budget).max(0.0)
        } else {
            r
        };
        let ret = (self.return_freq * theta.abs()).min(self.return_rate);
        // At θ_att = 0 the return is 0 whatever its sign.
        r_out - ret.copysign(theta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> PerceptualParams {
        PerceptualParams {
            enabled: true,
            dead_band_rad_s: 0.01,
            excursion_rad: 0.05,
            return_freq_rad_s: 1.0,
            return_rate_rad_s: 0.03,
        }
    }

    /// Integrates the channel over `rates` (rad/s) at period `t` (s) and
    /// returns θ_att and θ̇_att per step.
    fn run(rates: &[f64], t: f64) -> Vec<(f64, f64)> {
        let w = PerceptualWashout::new(&params());
        let mut th = 0.0;
        rates
            .iter()
            .map(|&e| {
                let v = w.rate(e, th);
                th += t * v;
                (th, v)
            })
            .collect()
    }

    #[test]
    fn a_roll_pulse_is_rendered_then_returned_below_the_cap() {
        let t = 0.01;
        let p = params();
        // 20°/s for 0.5 s, then the aircraft holds its bank: 10 s.
        let e: Vec<f64> = (0..1000)
            .map(|k| if k < 50 { 20f64.to_radians() } else { 0.0 })
            .collect();
        let out = run(&e, t);
        // The first step renders the rate less the dead band.
        assert!((out[0].1 - (20f64.to_radians() - p.dead_band_rad_s)).abs() < 1e-12);
        // The excursion never passes the budget, and comes back home.
        let peak = out.iter().map(|x| x.0).fold(0.0, f64::max);
        assert!(
            peak > 0.5 * p.excursion_rad && peak < p.excursion_rad,
            "{peak}"
        );
        assert!(out.last().unwrap().0.abs() < 1e-3);
        // Once the aircraft stops, every step moves back home, never faster
        // than the cap and never past home.
        for (th, v) in &out[50..] {
            assert!(*v <= 0.0 && -v <= p.return_rate_rad_s + 1e-15, "{v}");
            assert!(*th >= -1e-15, "{th}");
        }
    }

    #[test]
    fn rates_inside_the_dead_band_do_not_move_the_seat() {
        let e: Vec<f64> = (0..500).map(|k| 0.009 * (k as f64 * 0.05).sin()).collect();
        assert!(run(&e, 0.01).iter().all(|x| x.0 == 0.0 && x.1 == 0.0));
    }

    #[test]
    fn a_rotation_back_toward_neutral_is_rendered_in_full() {
        let w = PerceptualWashout::new(&params());
        // At the budget, an outward rate is not rendered, an inward one is
        // (less the dead band), on top of the capped return.
        assert_eq!(w.rate(0.3, 0.05), -0.03);
        assert!((w.rate(-0.3, 0.05) - (-0.29 - 0.03)).abs() < 1e-15);
        // Signs mirror.
        assert_eq!(w.rate(-0.3, -0.05), 0.03);
    }
}
