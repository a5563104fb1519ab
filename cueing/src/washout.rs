//! The washout parts of the chain (dissertation Fig. 8, docs/design.md §5):
//! the classical linear washout filter [`Clwf`] with tilt coordination, the
//! yaw washout filter [`ywf_target`] (3.54) and the adaptive washout filter
//! [`awf_yaw`], [`awf_pitch_roll`] (3.55–3.58).

use crate::after_effect::AfterEffect;
use crate::bounds::Interval;
use crate::filters::{FilterError, HighPass2, HighPass3, LowPass2};
use crate::frames::{Angle, MotionInput, G0};
use crate::full_tilt::FullTilt;
#[cfg(test)]
use crate::params::TILT_ONSET_THRESHOLD_MPS2;
use crate::params::{Algorithm, CueingParams, ParamError};
use crate::perceptual::PerceptualWashout;
use crate::roma::braking_step;
use crate::tilt_return::TiltReturn;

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
    /// Rate- and acceleration-limited tilt-coordination angles, pitch and
    /// roll, rad (pitch `−k_s·â_x,lp/g`, roll `+k_s·â_y,lp/g`; see
    /// [`TiltLimiter`]).
    pub tilt: [f64; 2],
    /// Body rates mapped to Euler rates at the current cockpit pose, then
    /// high-passed, `[yaw, pitch, roll]`, rad/s (pitch and roll under the
    /// perceptual washout: the rate it decided, [`crate::perceptual`]).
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
    /// Tilt scale over g per axis (pitch, roll), s²/m: `k_s/g`, or the
    /// full tilt's scales (docs/design.md §5.6) in the ROMA chain.
    ks_over_g: [f64; 2],
    /// Whether the tilt renders the force's change since the first sample
    /// (the full tilt's `from_start`, docs/design.md §5.6).
    tilt_from_start: bool,
    /// The sustained force the tilt is measured from, x and y, m/s² (0
    /// unless `tilt_from_start`).
    tilt_origin: [f64; 2],
    /// How far the tilt may lead the seat outward, rad (the full tilt's
    /// `max_lead_rad`, docs/design.md §5.8; `None` when not set or not in
    /// the ROMA chain).
    max_lead: Option<f64>,
    /// The otoliths' after-effect on the pitch tilt (docs/design.md §5.8),
    /// when the full tilt's `after_effect_gain` is above 0 in the ROMA chain.
    after: Option<AfterEffect>,
    onset: [HighPass3; 2],
    sustained: [LowPass2; 2],
    tilt: [TiltLimiter; 2],
    rate_hp: [HighPass2; 3],
    /// The ROMA chain's perceptual washout of pitch and roll
    /// (docs/design.md §5.4), in place of their rate high-passes.
    perceptual: Option<PerceptualWashout>,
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
        let tilt = |l: f64| {
            TiltLimiter::new(p.tilt.rate_limit_rad_s, p.tilt.accel_limit_for(l), t)
                .map_err(f("tilt.accel_limit_rad_s2"))
        };
        let mut tilt = [tilt(p.head_height_pitch_m)?, tilt(p.head_height_roll_m)?];
        let roma_chain = p.algorithm != Algorithm::Clwf;
        // The full tilt (docs/design.md §5.6): the ROMA chain's own scales.
        let full = p.full_tilt.enabled && roma_chain;
        let scale = if full {
            [p.full_tilt.pitch_scale, p.full_tilt.roll_scale]
        } else {
            [p.tilt.ks; 2]
        };
        // An option of the ROMA chain, like the perceptual washout
        // (docs/design.md §5.5); the classical CLWF keeps the plain limit.
        if p.tilt_return.enabled && roma_chain {
            for (l, s) in tilt.iter_mut().zip(scale) {
                let ret = TiltReturn::new(&p.tilt_return, p.tilt.rate_limit_rad_s, s);
                *l = l.with_return(ret);
            }
        }
        if full {
            for (l, s) in tilt.iter_mut().zip(scale) {
                *l = l.with_full_tilt(FullTilt::new(&p.full_tilt, p.tilt.rate_limit_rad_s, s));
            }
        }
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
            ks_over_g: scale.map(|s| s / G0),
            tilt_from_start: full && p.full_tilt.from_start,
            tilt_origin: [0.0; 2],
            max_lead: p.full_tilt.max_lead_rad.filter(|_| full),
            after: (full && p.full_tilt.after_effect_gain > 0.0)
                .then(|| AfterEffect::new(p.full_tilt.after_effect_gain, t)),
            onset: [onset; 2],
            sustained: [lp; 2],
            tilt,
            rate_hp: [hp_y, hp_pr, hp_pr],
            // An option of the ROMA chain; the classical CLWF keeps its
            // high-passes (docs/design.md §5.4).
            perceptual: (p.perceptual.enabled && p.algorithm != Algorithm::Clwf)
                .then(|| PerceptualWashout::new(&p.perceptual)),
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
            self.tilt_origin[i] = if self.tilt_from_start { v } else { 0.0 };
        }
        if let Some(a) = &mut self.after {
            a.reset();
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
        if let Some(m) = self.max_lead {
            // The tilt waits where the seat is held (docs/design.md §5.8):
            // its command (rate attitude + tilt) at most `m` beyond the
            // seat's angle, outward.
            for (i, seat) in [pitch.rad(), roll.rad()].into_iter().enumerate() {
                self.tilt[i].hold_lead(seat - self.attitude[i + 1], m);
            }
        }
        let u_pitch = -self.ks_over_g[0] * (lp[0] - self.tilt_origin[0]);
        // The otoliths' after-effect (docs/design.md §5.8): the seat's tilt
        // is its pitch less the rate attitude.
        let u_pitch = match &mut self.after {
            Some(a) => a.target(u_pitch, pitch.rad() - self.attitude[1]),
            None => u_pitch,
        };
        let tilt = [
            self.tilt[0].step(u_pitch),
            self.tilt[1].step(self.ks_over_g[1] * (lp[1] - self.tilt_origin[1])),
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
        let rates = match &self.perceptual {
            None => [
                self.rate_hp[0].step(euler[0]),
                self.rate_hp[1].step(euler[1]),
                self.rate_hp[2].step(euler[2]),
            ],
            Some(pw) => [
                self.rate_hp[0].step(euler[0]),
                pw.rate(euler[1], self.attitude[1]),
                pw.rate(euler[2], self.attitude[2]),
            ],
        };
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

/// A second-order rate limiter for tilt coordination (docs/design.md §5):
/// the output follows its target with `|θ̇| ≤ ω_max` and `|θ̈| ≤ α_max`, so a
/// tilt is neither felt as a rotation (rate below the tilt-rate threshold,
/// ≈ 3°/s, Groen & Bles 2004) nor as a linear onset (`ℓ·α_max` below the
/// otoliths' threshold).
///
/// Per step with `r = ω_max·T`, `a = α_max·T²`, target `u` and its change
/// `u̇·T` since the last step, the wanted step is `u̇·T + sign(e)·s(|e|)`
/// (`e = u − θ`, `s` = [`braking_step`]: the largest step after which
/// braking at `a` still stops on a still target), clamped to `±r` and to the
/// previous step `± a`. Both bounds hold on every step whatever the target
/// does; the target is reached without overshoot when it stands still.
///
/// ```
/// use cueing::washout::TiltLimiter;
/// let mut t = TiltLimiter::new(0.05, 0.2, 0.01).unwrap();
/// let (mut x0, mut x1) = (0.0, 0.0);
/// for _ in 0..1000 {
///     let x = t.step(0.1);
///     assert!((x - x1).abs() <= 0.05 * 0.01 + 1e-15);
///     assert!((x - 2.0 * x1 + x0).abs() <= 0.2 * 1e-4 + 1e-15);
///     (x0, x1) = (x1, x);
/// }
/// assert!((x1 - 0.1).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltLimiter {
    /// Largest step, rad.
    max_step: f64,
    /// Largest change of the step, rad.
    accel_step: f64,
    /// Output θ_k, rad.
    y: f64,
    /// Last step θ_k − θ_(k−1), rad.
    v: f64,
    /// Last target, rad (`None` before the first step).
    last_target: Option<f64>,
    /// The return-rate law of docs/design.md §5.5, when the option is on.
    ret: Option<TiltReturn>,
    /// The outward rate law of docs/design.md §5.6, when the option is on.
    full: Option<FullTilt>,
    /// Period `T`, s.
    period: f64,
}

impl TiltLimiter {
    /// A limiter for `rate` (rad/s) and `accel` (rad/s²) at period `period`
    /// (s), at rest at 0.
    pub fn new(rate: f64, accel: f64, period: f64) -> Result<Self, FilterError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(FilterError::Period(period));
        }
        if !(rate.is_finite() && rate > 0.0) {
            return Err(FilterError::Rate(rate));
        }
        if !(accel.is_finite() && accel > 0.0) {
            return Err(FilterError::Rate(accel));
        }
        Ok(Self {
            max_step: rate * period,
            accel_step: accel * period * period,
            y: 0.0,
            v: 0.0,
            last_target: None,
            ret: None,
            full: None,
            period,
        })
    }

    /// The same limiter with the tilt return of docs/design.md §5.5: while
    /// the tilt returns toward home its rate bound is `ret`'s
    /// ([`TiltReturn::rate_bound`]) instead of the fixed one; the
    /// acceleration bound is unchanged.
    pub fn with_return(mut self, ret: TiltReturn) -> Self {
        self.ret = Some(ret);
        self
    }

    /// The same limiter with the full tilt's outward law of docs/design.md
    /// §5.6: while the tilt moves out toward a target beyond it its rate
    /// bound is `full`'s ([`FullTilt::rate_bound`]); the acceleration bound
    /// is unchanged.
    pub fn with_full_tilt(mut self, full: FullTilt) -> Self {
        self.full = Some(full);
        self
    }

    /// Advances one period toward `u` (rad); returns the limited output, rad.
    #[inline(always)]
    pub fn step(&mut self, u: f64) -> f64 {
        let drift = self.last_target.map_or(0.0, |p| u - p);
        self.last_target = Some(u);
        // Move with the target (its last change) plus a pull on the error
        // that would remain, braked so that it closes without overshoot:
        // when the output already tracks the target exactly, the error left
        // after moving with it is 0 and the output lands on the target.
        let rest = (u - self.y) - drift;
        let pull = braking_step(rest.abs(), self.accel_step).copysign(rest);
        let mut r = match &self.ret {
            None => self.max_step,
            Some(ret) => ret.rate_bound(self.y, u) * self.period,
        };
        // Returning and tilting out exclude each other: at most one of the
        // two laws departs from the plain bound on a step.
        if let Some(full) = &self.full {
            r = r.max(full.rate_bound(self.y, u) * self.period);
        }
        let want = (drift + pull).clamp(-r, r);
        let a = self.accel_step;
        let v = want.clamp(self.v - a, self.v + a);
        self.y += v;
        self.v = v;
        self.y
    }

    /// The current output, rad.
    pub fn value(&self) -> f64 {
        self.y
    }

    /// The largest change per step, rad.
    pub fn max_step(&self) -> f64 {
        self.max_step
    }

    /// Holds the output within `m` (rad) beyond `seat` (rad) on the side away
    /// from home (docs/design.md §5.8): an output further out than
    /// `seat ± m` is moved back to it, and its last step, if outward, is
    /// dropped. Inward of the seat it is left alone.
    pub fn hold_lead(&mut self, seat: f64, m: f64) {
        if let Some(b) = crate::tilt_lead::lead_bound(self.y, seat, m) {
            // Moved back toward home: an outward last step is dropped.
            self.v = if b > 0.0 {
                self.v.min(0.0)
            } else {
                self.v.max(0.0)
            };
            self.y = b;
        }
    }

    /// At rest at `y` (rad).
    pub fn reset_to(&mut self, y: f64) {
        self.y = y;
        self.v = 0.0;
        self.last_target = None;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Vec3;

    /// A step of sustained specific force, forward and sideways, through the
    /// whole CLWF: the tilt's own head onset `ℓ·θ̈` never exceeds the
    /// linear threshold, its rate never exceeds 3°/s, and it reaches the
    /// steady tilt `k_s·a/g`.
    #[test]
    fn tilt_of_a_sustained_step_is_below_both_thresholds_and_arrives() {
        for (lp, lr) in [(0.9, 0.9), (1.2, 0.7)] {
            let p = CueingParams {
                head_height_pitch_m: lp,
                head_height_roll_m: lr,
                ..CueingParams::default()
            };
            let t = p.period_s;
            let mut f = Clwf::new(&p).unwrap();
            let rest = MotionInput {
                specific_force: Vec3::new(0.0, 0.0, G0),
                angular_velocity: Vec3::zeros(),
            };
            f.start(&rest);
            let (ax, ay) = (2.0, -1.5);
            let push = MotionInput {
                specific_force: Vec3::new(ax, ay, G0),
                ..rest
            };
            let rate_max = 3f64.to_radians();
            let mut hist = [[0.0f64; 2]; 2]; // θ_(k−1), θ_k per axis
            let (mut max_onset, mut max_rate) = ([0.0f64; 2], 0.0f64);
            let mut last = [0.0; 2];
            for _ in 0..3000 {
                let out = f.step(&push, 0.0, 0.0);
                for ax_i in 0..2 {
                    let th = out.tilt[ax_i];
                    let l = [lp, lr][ax_i];
                    let acc = (th - 2.0 * hist[1][ax_i] + hist[0][ax_i]) / (t * t);
                    max_onset[ax_i] = max_onset[ax_i].max(l * acc.abs());
                    max_rate = max_rate.max((th - hist[1][ax_i]).abs() / t);
                    hist[0][ax_i] = hist[1][ax_i];
                    last[ax_i] = th;
                }
                hist[1] = last;
            }
            for o in max_onset {
                assert!(o <= TILT_ONSET_THRESHOLD_MPS2 * (1.0 + 1e-9), "onset {o}");
                // The limit is used, not left idle (a test that could not fail).
                assert!(o > 0.5 * TILT_ONSET_THRESHOLD_MPS2, "onset {o}");
            }
            assert!(max_rate <= rate_max * (1.0 + 1e-9), "rate {max_rate}");
            assert!((last[0] + ax / G0).abs() < 1e-6, "pitch tilt {}", last[0]);
            assert!((last[1] - ay / G0).abs() < 1e-6, "roll tilt {}", last[1]);
        }
    }

    #[test]
    fn configured_tilt_accel_limit_is_used_and_validated() {
        let mut p = CueingParams::default();
        p.tilt.accel_limit_rad_s2 = Some(0.05);
        let mut f = Clwf::new(&p).unwrap();
        let rest = MotionInput {
            specific_force: Vec3::new(0.0, 0.0, G0),
            angular_velocity: Vec3::zeros(),
        };
        f.start(&rest);
        let push = MotionInput {
            specific_force: Vec3::new(3.0, 0.0, G0),
            ..rest
        };
        let t = p.period_s;
        let (mut a, mut b) = (0.0, 0.0);
        let mut max_acc = 0.0f64;
        for _ in 0..2000 {
            let x = f.step(&push, 0.0, 0.0).tilt[0];
            max_acc = max_acc.max(((x - 2.0 * b + a) / (t * t)).abs());
            (a, b) = (b, x);
        }
        assert!(
            max_acc <= 0.05 * (1.0 + 1e-9) && max_acc > 0.04,
            "{max_acc}"
        );
        p.tilt.accel_limit_rad_s2 = Some(-1.0);
        let e = Clwf::new(&p).unwrap_err().to_string();
        assert!(e.contains("tilt.accel_limit_rad_s2"), "{e}");
    }
}
