//! The washout parts of the chain (dissertation Fig. 8, docs/design.md §5):
//! the classical linear washout filter [`Clwf`] with tilt coordination, the
//! yaw washout filter [`ywf_target`] (3.54) and the adaptive washout filter
//! [`awf_yaw`], [`awf_pitch_roll`] (3.55–3.58).

use crate::bounds::Interval;
use crate::filters::{HighPass2, HighPass3, LowPass2, RateLimiter};
use crate::frames::{Angle, MotionInput, G0};
use crate::params::{CueingParams, ParamError};
use crate::roma::braking_step;

/// What the classical washout produces from one input sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClwfOutput {
    /// Scaled onset demand `â_hp` (gain × 3rd-order high-pass of the specific
    /// force), x and y, m/s².
    pub onset: [f64; 2],
    /// The same high-pass without the gain, x and y, m/s².
    pub onset_unscaled: [f64; 2],
    /// Low-passed specific force `â_lp`, x and y, m/s².
    pub sustained: [f64; 2],
    /// Rate-limited tilt-coordination angles, pitch and roll, rad
    /// (pitch `−k_s·â_x,lp/g`, roll `+k_s·â_y,lp/g`).
    pub tilt: [f64; 2],
    /// Body rates mapped to Euler rates at the current cockpit pose, then
    /// high-passed, `[yaw, pitch, roll]`, rad/s.
    pub euler_rate_hp: [f64; 3],
    /// The integrated rate channel `θ_att`, `[yaw, pitch, roll]`, rad.
    pub attitude: [f64; 3],
    /// The classical command `b = θ_att + θ_tilt`, `[yaw, pitch, roll]`, rad
    /// (yaw has no tilt).
    pub command: [f64; 3],
}

/// The classical linear washout filter (CLWF) of docs/design.md §5 step 1, all axes.
///
/// The rate channel's integral `θ_att` is its own state (docs/design.md §5): it is never
/// re-seeded from the commanded angle.
///
/// ```
/// use cueing::params::CueingParams;
/// use cueing::washout::Clwf;
/// use cueing::frames::{MotionInput, Vec3, G0};
/// let p = CueingParams::default();
/// let mut f = Clwf::new(&p).unwrap();
/// // A sustained 1 m/s² forward push, from level flight.
/// let rest = MotionInput { specific_force: Vec3::new(0.0, 0.0, G0), angular_velocity: Vec3::zeros() };
/// f.start(&rest);
/// let push = MotionInput { specific_force: Vec3::new(1.0, 0.0, G0), ..rest };
/// let mut out = f.step(&push, 0.0, 0.0);
/// for _ in 0..3000 { out = f.step(&push, 0.0, 0.0); }
/// // Nose-up tilt (negative pitch) of k_s·a/g.
/// assert!((out.tilt[0] + 1.0 / G0).abs() < 1e-6);
/// ```
#[derive(Debug, Clone)]
pub struct Clwf {
    period: f64,
    gain: f64,
    ks_over_g: f64,
    onset: [HighPass3; 2],
    sustained: [LowPass2; 2],
    tilt: [RateLimiter; 2],
    rate_hp: [HighPass2; 3],
    attitude: [f64; 3],
}

impl Clwf {
    /// Builds the filters from the parameters (validated here).
    pub fn new(p: &CueingParams) -> Result<Self, ParamError> {
        p.validate()?;
        let t = p.period_s;
        let f = |field: &'static str| move |source| ParamError::Filter { field, source };
        let onset = HighPass3::new(
            p.onset.hp_freq_rad_s,
            p.onset.hp_damping,
            p.onset.washout_freq_rad_s,
            t,
        )
        .map_err(f("onset.hp_freq_rad_s"))?;
        let lp = LowPass2::new(p.tilt.lp_freq_rad_s, p.tilt.lp_damping, t)
            .map_err(f("tilt.lp_freq_rad_s"))?;
        let rl =
            RateLimiter::new(p.tilt.rate_limit_rad_s, t).map_err(f("tilt.rate_limit_rad_s"))?;
        let hp_pr = HighPass2::new(
            p.rotation.pitch_roll_hp_freq_rad_s,
            p.rotation.hp_damping,
            t,
        )
        .map_err(f("rotation.pitch_roll_hp_freq_rad_s"))?;
        let hp_y = HighPass2::new(p.rotation.yaw_hp_freq_rad_s, p.rotation.hp_damping, t)
            .map_err(f("rotation.yaw_hp_freq_rad_s"))?;
        Ok(Self {
            period: t,
            gain: p.onset.gain,
            ks_over_g: p.tilt.ks / G0,
            onset: [onset; 2],
            sustained: [lp; 2],
            tilt: [rl; 2],
            rate_hp: [hp_y, hp_pr, hp_pr],
            attitude: [0.0; 3],
        })
    }

    /// Puts every filter in steady state for the constant input `u` (docs/design.md
    /// 5.1): high-passes at zero output, low-passes at the input. The tilt
    /// rate limiter and `θ_att` start at the seat's home (0): a flight that
    /// starts in a sustained condition gets its tilt at the tilt-rate
    /// threshold rather than as a step.
    pub fn start(&mut self, u: &MotionInput) {
        let f = &u.specific_force;
        let w = &u.angular_velocity;
        for (i, v) in [f.x, f.y].into_iter().enumerate() {
            self.onset[i].reset_steady(v);
            self.sustained[i].reset_steady(v);
            self.tilt[i].reset_to(0.0);
        }
        // [yaw, pitch, roll] ← [ω_z, ω_y, ω_x] (the Euler rates at home);
        // the rate high-passes are steady at their inputs.
        for (i, v) in [w.z, w.y, w.x].into_iter().enumerate() {
            self.rate_hp[i].reset_steady(v);
        }
        self.attitude = [0.0; 3];
    }

    /// Advances one period with a finite input; `pitch`, `roll` are the
    /// current cockpit angles (rad) used to map body rates to Euler rates.
    #[inline]
    pub fn step(&mut self, u: &MotionInput, pitch: f64, roll: f64) -> ClwfOutput {
        self.step_at(u, &Angle::new(pitch), &Angle::new(roll))
    }

    /// [`Clwf::step`] with the cockpit angles as [`Angle`]s (rad), whose
    /// sines and cosines the stage shares with the workspace queries.
    #[inline]
    pub fn step_at(&mut self, u: &MotionInput, pitch: &Angle, roll: &Angle) -> ClwfOutput {
        let f = &u.specific_force;
        let w = &u.angular_velocity;
        let raw = [self.onset[0].step(f.x), self.onset[1].step(f.y)];
        let lp = [self.sustained[0].step(f.x), self.sustained[1].step(f.y)];
        let tilt = [
            self.tilt[0].step(-self.ks_over_g * lp[0]),
            self.tilt[1].step(self.ks_over_g * lp[1]),
        ];
        // Body rates to Z-Y-X Euler rates at the cockpit pose (platform frame,
        // right-handed), *then* the high-pass: the washout acts on what is
        // integrated, so θ_att returns to 0 whenever the rates settle (a
        // pose-dependent transform after the high-pass would leave a residue).
        let (sg, cg) = roll.sin_cos();
        let (sb, cb) = pitch.sin_cos();
        let cb = cb.max(1e-3);
        let q = sg * w.y + cg * w.z;
        let euler = [q / cb, cg * w.y - sg * w.z, w.x + q * sb / cb];
        let rates = [
            self.rate_hp[0].step(euler[0]),
            self.rate_hp[1].step(euler[1]),
            self.rate_hp[2].step(euler[2]),
        ];
        for (a, r) in self.attitude.iter_mut().zip(rates) {
            *a += self.period * r;
        }
        let att = self.attitude;
        ClwfOutput {
            onset: [self.gain * raw[0], self.gain * raw[1]],
            onset_unscaled: raw,
            sustained: lp,
            tilt,
            euler_rate_hp: rates,
            attitude: att,
            command: [att[0], att[1] + tilt[0], att[2] + tilt[1]],
        }
    }

    /// The tilt rate limit per step (rad).
    pub fn tilt_max_step(&self) -> f64 {
        self.tilt[0].max_step()
    }
}

/// Yaw washout (3.54): when `|ω̂_z,hp| ≤ ω_z,indiff`, the yaw target is a step
/// toward home at the indifference rate; otherwise `None` (ROMA's yaw target
/// `θ_z,k + T·ω̂_z,hp` stands).
///
/// The step is also limited by [`braking_step`] toward home (0) with the yaw
/// acceleration `a = α_z·T²`, so the seat arrives at home without overshoot
/// and the anti-hunting snap (3.56) finds it still; this is a decision of this
/// project (at 1 ms the literal 3.54 would overshoot home under the
/// acceleration bound and hunt).
///
/// ```
/// use cueing::washout::ywf_target;
/// // Yaw at 0.2 rad, no yaw rate: return at 0.035 rad/s (T = 10 ms).
/// let t = ywf_target(0.2, 0.0, 0.035, 0.01, 4e-4).unwrap();
/// assert!((t - (0.2 - 0.035 * 0.01)).abs() < 1e-15);
/// assert!(ywf_target(0.2, 0.5, 0.035, 0.01, 4e-4).is_none());
/// ```
#[inline]
pub fn ywf_target(theta_k: f64, yaw_rate_hp: f64, indiff: f64, period: f64, a: f64) -> Option<f64> {
    if yaw_rate_hp.abs() > indiff {
        return None;
    }
    let d = theta_k.abs();
    let step = (indiff * period).min(braking_step(d, a)).min(d);
    Some(theta_k - theta_k.signum() * step)
}

/// Adaptive washout for yaw (3.55, 3.56): beyond the software interval the
/// yaw returns home at the indifference rate; a washing-out yaw that crosses
/// home or ends within `eps` of it is snapped to 0, provided home is in the
/// step's feasible set `feasible` (snapping from speed would break the
/// acceleration bound; the braking YWF target gets there a few steps later).
/// `washing` says whether a washout (YWF or 3.55) is acting this step.
/// Returns the new proposal and whether the AWF changed it.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn awf_yaw(
    theta_k: f64,
    proposal: f64,
    soft_lo: f64,
    soft_hi: f64,
    step: f64,
    eps: f64,
    mut washing: bool,
    feasible: Interval,
) -> (f64, bool) {
    let mut x = proposal;
    let mut acted = false;
    if theta_k > soft_hi || theta_k < soft_lo {
        x = theta_k - theta_k.signum() * step.min(theta_k.abs());
        washing = true;
        acted = true;
    }
    if washing && x != 0.0 && (theta_k * x < 0.0 || x.abs() <= eps) && feasible.contains(0.0) {
        x = 0.0;
        acted = true;
    }
    (x, acted)
}

/// Adaptive washout for pitch and roll (3.57, 3.58, as fixed by docs/design.md §5):
/// beyond the software interval `[soft_lo, soft_hi]` the angle may not move
/// further outward; moving back in stays allowed. Returns the new proposal
/// and whether the AWF changed it.
///
/// ```
/// use cueing::washout::awf_pitch_roll;
/// assert_eq!(awf_pitch_roll(0.19, 0.195, -0.18, 0.18), (0.19, true));
/// assert_eq!(awf_pitch_roll(0.19, 0.185, -0.18, 0.18), (0.185, false));
/// ```
#[inline]
pub fn awf_pitch_roll(theta_k: f64, proposal: f64, soft_lo: f64, soft_hi: f64) -> (f64, bool) {
    if (theta_k > soft_hi && proposal > theta_k) || (theta_k < soft_lo && proposal < theta_k) {
        (theta_k, true)
    } else {
        (proposal, false)
    }
}
