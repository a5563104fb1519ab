//! The cueing stage: one call per control tick from the platform-frame input
//! to the commanded cockpit angles, with the step's diagnostics.
//!
//! # Per-step order (dissertation Fig. 8, docs/design.md §5)
//! 1. Input check: a non-finite input is rejected (filters hold), the targets
//!    become home (`b = 0`, `W = 0`, yaw washing out) and the seat heads home
//!    within its bounds; `input_rejected` is set.
//! 2. CLWF ([`Clwf`]): onset `â_hp`, tilt, rate channel `θ_att`, command `b`.
//! 3. Yaw: YWF ([`ywf_target`]) then ROMA on `[yaw_interval]`, then AWF 3.55/3.56.
//!    With the yaw follow (docs/design.md §5.7, [`crate::yaw_follow`]) the
//!    ROMA chain's yaw target is its rate in place of the YWF's.
//! 4. Pitch: ROMA on the pitch interval at the new yaw that holds for every
//!    roll the roll axis can reach this step (the intersection of
//!    `pitch_interval(yaw_(k+1), r)` at both ends of roll's reach), then
//!    AWF 3.58. Near a pitch bound that reach also covers where roll would
//!    come to rest braking at its bound, so the seat can stop at every
//!    corner of the box the last stage checks (docs/design.md §9).
//! 5. Roll: ROMA on `roll_interval(yaw_(k+1), pitch_(k+1))` (the **chosen**
//!    pitch; near a pitch bound also at where that pitch would come to
//!    rest), then AWF 3.57. Roll is decided last, against the final pitch, so
//!    the commanded pose lies in the set the [`Workspace`] describes whenever
//!    the constraints are feasible.
//!
//! Every axis is limited by position, rate (the smaller of the parameter and
//! [`Workspace::rate_limits`] at the current pose), acceleration and the
//! braking envelope ([`crate::roma`]); the AWF only ever picks a point of the
//! same feasible set. Under [`Algorithm::Clwf`] the classical command `b` is
//! sent through the same limits (W = 0, no YWF/AWF; yaw is `θ_att,z`).
//!
//! `step` does no allocation, takes no locks and does no I/O.

use crate::blend::AccelBlend;
use crate::bounds::{Interval, Workspace};
use crate::frames::{Angle, EulerPose, MotionInput, PoseAngles};
use crate::params::{Algorithm, CueingParams, ParamError};
use crate::roma::{solve_tracking, AxisConstraints, AxisSolution, KktCase, Multipliers};
use crate::washout::{awf_pitch_roll, awf_yaw, ywf_target, Clwf, ClwfOutput};
use crate::yaw_follow::YawFollow;
use serde::Serialize;

/// How close to a pitch bound (rad) the step re-plans pitch against every
/// roll the roll axis can reach; farther in, one step of roll motion
/// (at most `ω·T + α·T²`, a few mrad) cannot move the bound past the pose.
const PITCH_CORNER_MARGIN_RAD: f64 = 0.02;

/// Where an axis at `next` (rad), moving by `next − now` (rad) per step,
/// comes to rest when it brakes by `a` (rad per step²) every step: the
/// braking sequence `Δ − a, Δ − 2a, …` covers at most `Δ²/(2a)` beyond `next`.
#[inline]
fn stop_point(now: f64, next: f64, a: f64) -> f64 {
    let d = next - now;
    if a > 0.0 {
        next + d * d.abs() / (2.0 * a)
    } else {
        next
    }
}

/// Whether `a` and `b` have the same ends, bit for bit (rad).
#[inline]
fn same_bits(a: &Interval, b: &Interval) -> bool {
    a.lo.to_bits() == b.lo.to_bits() && a.hi.to_bits() == b.hi.to_bits()
}

/// One axis's ROMA data for the step.
///
/// Compact on purpose (it is copied with every step's output): the
/// solver's multipliers are all zero except the active one, so only that
/// one is kept ([`AxisDiagnostics::multipliers`] gives the full set).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct AxisDiagnostics {
    /// Attitude target `b`, rad (pitch/roll: CLWF's `θ_att + θ_tilt`; yaw:
    /// `θ_z,k + T·ω̂_z,hp` or the YWF target; under CLWF `θ_att,z`).
    pub b: f64,
    /// Onset target `c`, rad (`(±T²/ℓ)·â_hp + 2θ_k − θ_(k−1)`; yaw: equal to `b`).
    pub c: f64,
    /// Weight `W`, dimensionless (yaw and CLWF: 0).
    pub w: f64,
    /// The solver's next angle `θ*_(k+1)` before the AWF, rad.
    pub theta: f64,
    /// The unconstrained optimum `(b + W·c)/(1 + W)`, rad.
    pub unconstrained: f64,
    /// The KKT multiplier of the active constraint, dimensionless (0 when
    /// none is; see [`crate::roma::Multipliers`]).
    pub mu: f64,
    /// Which constraint was active (the KKT case).
    pub case: KktCase,
    /// Whether the AWF changed this axis's proposal.
    pub awf_active: bool,
}

impl AxisDiagnostics {
    /// The diagnostics of the solver's answer `s` for the targets `b`, `c`
    /// (rad) and weight `w` (dimensionless).
    #[inline]
    fn new(b: f64, c: f64, w: f64, s: &AxisSolution, awf_active: bool) -> Self {
        Self {
            b,
            c,
            w,
            theta: s.theta,
            unconstrained: s.unconstrained,
            mu: s.mu.active(s.case),
            case: s.case,
            awf_active,
        }
    }

    /// All the KKT multipliers of the step, dimensionless (zero except the
    /// active one), as [`crate::roma::solve_tracking`] returned them.
    pub fn multipliers(&self) -> Multipliers {
        Multipliers::only(self.case, self.mu)
    }
}

/// Everything the step decided besides the pose.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct StepDiagnostics {
    /// The input had a non-finite component and was ignored.
    pub input_rejected: bool,
    /// The raw classical command `b` `[yaw, pitch, roll]`, rad (unclamped).
    pub classical_command: [f64; 3],
    /// Scaled onset demand `â_hp`, x and y, m/s².
    pub onset_demand: [f64; 2],
    /// Unscaled high-passed specific force, x and y, m/s².
    pub onset_unscaled: [f64; 2],
    /// Rate-limited tilt angles, pitch and roll, rad.
    pub tilt: [f64; 2],
    /// Integrated rate channel `θ_att` `[yaw, pitch, roll]`, rad.
    pub attitude: [f64; 3],
    /// Yaw axis.
    pub yaw: AxisDiagnostics,
    /// Pitch axis.
    pub pitch: AxisDiagnostics,
    /// Roll axis.
    pub roll: AxisDiagnostics,
    /// Whether the yaw washout (3.54) set the yaw target.
    pub ywf_active: bool,
}

/// The step's result.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CueingOutput {
    /// Commanded cockpit pose `θ_(k+1)`, rad.
    pub pose: EulerPose,
    /// Euler-angle rates `(θ_(k+1) − θ_k)/T`, rad/s.
    pub rate: EulerPose,
    /// Euler-angle accelerations `(θ_(k+1) − 2θ_k + θ_(k−1))/T²`, rad/s².
    pub accel: EulerPose,
    /// Onset specific force delivered at the head, x and y, m/s²:
    /// `ℓ_pitch·β̈` and `−ℓ_roll·γ̈`.
    pub onset_delivered: [f64; 2],
    /// The step's diagnostics.
    pub diag: StepDiagnostics,
}

/// The motion-cueing stage (CLWF or the full ROMA chain, per
/// [`CueingParams::algorithm`]).
///
/// ```
/// use cueing::{BoxWorkspace, Cueing, CueingParams, frames::{MotionInput, Vec3, G0}};
/// let ws = BoxWorkspace::symmetric(0.2, 0.2, 3.0);
/// let mut cue = Cueing::new(CueingParams::default()).unwrap();
/// let rest = MotionInput { specific_force: Vec3::new(0.0, 0.0, G0), angular_velocity: Vec3::zeros() };
/// let out = cue.step(&rest, &ws);
/// assert_eq!(out.pose, cueing::EulerPose::HOME);
/// // A forward push: onset (nose down first) within the bounds.
/// let push = MotionInput { specific_force: Vec3::new(3.0, 0.0, G0), ..rest };
/// for _ in 0..20 {
///     let o = cue.step(&push, &ws);
///     assert!(o.pose.pitch.abs() <= 0.2);
/// }
/// ```
#[derive(Debug, Clone)]
pub struct Cueing {
    p: CueingParams,
    clwf: Clwf,
    started: bool,
    /// θ_k `[yaw, pitch, roll]`, rad.
    cur: [f64; 3],
    /// `(sin, cos)` of each angle of θ_k (dimensionless), where computed.
    cur_sin_cos: [Option<(f64, f64)>; 3],
    /// θ_(k−1), rad.
    prev: [f64; 3],
    /// Previous step's unconstrained optimum per axis, rad.
    prev_target: [f64; 3],
    t2_over_l: [f64; 2],
    yaw_accel_step: f64,
    /// `K_p·(T_ref/T)²`, s²/m.
    kp_eff: f64,
    /// The acceleration-space blend, under [`Algorithm::RomaAccel`].
    accel_blend: Option<AccelBlend>,
    /// The ROMA chain's yaw follow (docs/design.md §5.7), when enabled.
    yaw_follow: Option<YawFollow>,
}

impl Cueing {
    /// A stage at home, validated parameters.
    pub fn new(params: CueingParams) -> Result<Self, ParamError> {
        let clwf = Clwf::new(&params)?;
        let t = params.period_s;
        Ok(Self {
            clwf,
            started: false,
            cur: [0.0; 3],
            cur_sin_cos: [None; 3],
            prev: [0.0; 3],
            prev_target: [0.0; 3],
            t2_over_l: [
                t * t / params.head_height_pitch_m,
                t * t / params.head_height_roll_m,
            ],
            yaw_accel_step: params.limits.yaw_accel_rad_s2 * t * t,
            kp_eff: params.roma.kp * (params.roma.kp_reference_period_s / t).powi(2),
            accel_blend: (params.algorithm == Algorithm::RomaAccel)
                .then(|| AccelBlend::new(&params.roma_accel, t)),
            yaw_follow: if params.yaw_follow.enabled && params.algorithm != Algorithm::Clwf {
                Some(YawFollow::new(&params.yaw_follow, t)?)
            } else {
                None
            },
            p: params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &CueingParams {
        &self.p
    }

    /// The current commanded pose `θ_k`, rad.
    pub fn pose(&self) -> EulerPose {
        EulerPose::new(self.cur[0], self.cur[1], self.cur[2])
    }

    /// The current commanded pose `θ_k` (rad) as [`PoseAngles`], with the
    /// sines and cosines the step already computed for it: pass it to
    /// [`crate::kinematics::X360::inverse_at`] rather than computing them again.
    pub fn pose_angles(&self) -> PoseAngles {
        let a = |i: usize| Angle::with_known(self.cur[i], self.cur_sin_cos[i]);
        PoseAngles {
            yaw: a(0),
            pitch: a(1),
            roll: a(2),
        }
    }

    /// Back to home at rest; the next finite input restarts the filters in
    /// steady state.
    pub fn reset(&mut self) {
        self.started = false;
        self.cur = [0.0; 3];
        self.cur_sin_cos = [None; 3];
        self.prev = [0.0; 3];
        self.prev_target = [0.0; 3];
    }

    /// Re-plans from what was actually sent: sets `θ_k` and `θ_(k−1)` (rad)
    /// to the last two poses the motors made, keeping the filters' state.
    /// The controller calls it when its last stage changed the pose, so the
    /// next step's rate, acceleration and braking windows are those of the
    /// seat itself (docs/design.md §9).
    pub fn follow(&mut self, sent: &EulerPose, sent_prev: &EulerPose) {
        self.cur = [sent.yaw, sent.pitch, sent.roll];
        self.prev = [sent_prev.yaw, sent_prev.pitch, sent_prev.roll];
        self.cur_sin_cos = [None; 3];
    }

    /// One control tick: `input` in the platform frame (specific force at the
    /// head, m/s², and body angular velocity, rad/s), `ws` the workspace for
    /// the next pose.
    pub fn step<W: Workspace>(&mut self, input: &MotionInput, ws: &W) -> CueingOutput {
        let p = &self.p;
        let t = p.period_s;
        let rejected = !input.is_finite();
        // θ_k's sines and cosines, shared by the CLWF and every workspace query.
        let here = self.pose_angles();
        let cl = if rejected {
            ClwfOutput::default()
        } else {
            if !self.started {
                self.clwf.start(input);
                self.started = true;
                if let Some(yf) = &mut self.yaw_follow {
                    yf.start(input.angular_velocity.z);
                }
            }
            self.clwf.step_at(input, &here.pitch, &here.roll)
        };
        // YWF and AWF run under both ROMA forms (docs/design.md §5).
        let roma = matches!(p.algorithm, Algorithm::Roma | Algorithm::RomaAccel);
        let frac = p.washout.software_bound_fraction;
        let rl = ws.rate_limits_at(&here);
        let sane_rate = |r: f64, lim: f64| if r.is_nan() { lim } else { r.min(lim).max(0.0) };
        let pr_rate = [
            sane_rate(rl[0], p.limits.pitch_roll_rate_rad_s),
            sane_rate(rl[1], p.limits.pitch_roll_rate_rad_s),
        ];

        // Yaw: YWF → ROMA → AWF.
        let (tz, tz_prev) = (self.cur[0], self.prev[0]);
        let yaw_iv = ws.yaw_interval();
        let kz = AxisConstraints::new(
            tz,
            tz_prev,
            yaw_iv,
            p.limits.yaw_rate_rad_s,
            p.limits.yaw_accel_rad_s2,
            t,
        );
        let indiff = p.washout.yaw_indifference_rad_s;
        let (bz, ywf) = if roma {
            let rate = if rejected { 0.0 } else { cl.euler_rate_hp[0] };
            match self.yaw_follow.as_mut().filter(|_| !rejected) {
                // The yaw follow (docs/design.md §5.7) in place of the YWF:
                // the body yaw rate, which the seat's small pitch and roll
                // pass almost unchanged to the head (the Euler rate would add
                // `sin γ·q` of a pitch rate the seat does not render).
                Some(yf) => (tz + t * yf.rate(input.angular_velocity.z, tz), false),
                None => match ywf_target(tz, rate, indiff, t, self.yaw_accel_step) {
                    Some(x) => (x, tz != 0.0),
                    None => (tz + t * rate, false),
                },
            }
        } else {
            (cl.command[0], false)
        };
        let sz = solve_tracking(bz, bz, 0.0, &kz, self.prev_target[0]);
        let (yaw, awf_z) = if roma {
            let (x, acted) = awf_yaw(
                tz,
                sz.theta,
                frac * yaw_iv.lo,
                frac * yaw_iv.hi,
                indiff * t,
                p.washout.snap_epsilon_rad,
                ywf,
                sz.set,
            );
            // Unchanged, `x` is the solver's answer, already in its set
            // (clamping it again gives the same bits).
            (if acted { sz.set.clamp(x) } else { x }, acted)
        } else {
            (sz.theta, false)
        };
        let dz = AxisDiagnostics::new(bz, bz, 0.0, &sz, awf_z);

        // Pitch, then roll (interval at the new yaw and the chosen pitch).
        // Near a pitch bound, pitch's interval must hold for every roll the
        // roll axis can reach this step (its coasting position ± a·T²): at
        // a corner of the workspace a pitch valid only for the previous roll
        // could leave roll no reachable value, and the pose would fall
        // outside. Away from the bounds the interval at the current roll
        // serves (it saves two workspace queries on most ticks).
        let r = self.cur[2];
        let yaw_at = Angle::new(yaw);
        let iv_here = ws.pitch_interval_at(&yaw_at, &here.roll);
        let (mut pitch, mut dp) =
            self.axis(1, cl.command[1], cl.onset[0], iv_here, pr_rate[0], roma);
        let a_step = p.limits.pitch_roll_accel_rad_s2 * t * t;
        // Near a bound, or braking toward one: where pitch would come to
        // rest is what the last stage checks (docs/design.md §9).
        let rest = stop_point(self.cur[1], pitch, a_step);
        let near_corner = pitch.min(rest) - iv_here.lo < PITCH_CORNER_MARGIN_RAD
            || iv_here.hi - pitch.max(rest) < PITCH_CORNER_MARGIN_RAD;
        if near_corner {
            let coast = 2.0 * r - self.prev[2];
            let reach = a_step;
            // Where roll would come to rest, braking at its bound from
            // either end of this step's reach: the last stage checks that
            // the seat can stop at every corner of that box (docs/design.md
            // §9), so pitch is planned against those rolls too.
            let (s_lo, s_hi) = (
                stop_point(r, coast - reach, a_step),
                stop_point(r, coast + reach, a_step),
            );
            let (lo, hi) = (
                (coast - reach).min(r).min(s_lo).min(s_hi),
                (coast + reach).max(r).max(s_lo).max(s_hi),
            );
            // An end that is the current roll has the interval already
            // computed (the same query, so the same bits): reuse it.
            let iv_at = |x: f64| {
                if x.to_bits() == r.to_bits() {
                    iv_here
                } else {
                    ws.pitch_interval_at(&yaw_at, &Angle::new(x))
                }
            };
            let both = iv_at(lo).intersect(&iv_at(hi));
            // The same interval (a box workspace, or roll not mattering)
            // gives the same answer bit for bit: skip solving it again.
            if !both.is_empty() && !same_bits(&both, &iv_here) {
                (pitch, dp) = self.axis(1, cl.command[1], cl.onset[0], both, pr_rate[0], roma);
            }
        }
        let pitch_at = Angle::new(pitch);
        let mut roll_iv = ws.roll_interval_at(&yaw_at, &pitch_at);
        if near_corner {
            // Roll against the pitch it plans with and against where that
            // pitch would come to rest (see above).
            let p_stop = stop_point(self.cur[1], pitch, a_step);
            if p_stop.to_bits() != pitch.to_bits() {
                let both = roll_iv.intersect(&ws.roll_interval_at(&yaw_at, &Angle::new(p_stop)));
                if !both.is_empty() {
                    roll_iv = both;
                }
            }
        }
        let (roll, dr) = self.axis(2, cl.command[2], -cl.onset[1], roll_iv, pr_rate[1], roma);

        self.prev_target = [sz.unconstrained, dp.unconstrained, dr.unconstrained];
        // The next step's CLWF needs pitch's and roll's sines and cosines:
        // compute them here, back to back and before the divisions below.
        pitch_at.sin_cos();
        let roll_sc = roll.sin_cos();
        let next = [yaw, pitch, roll];
        let mut rate = [0.0; 3];
        let mut acc = [0.0; 3];
        for i in 0..3 {
            rate[i] = (next[i] - self.cur[i]) / t;
            acc[i] = (next[i] - 2.0 * self.cur[i] + self.prev[i]) / (t * t);
        }
        self.prev = self.cur;
        self.cur = next;
        // Every next step (CLWF, workspace) and the inverse kinematics need
        // roll's sine and cosine; yaw's and pitch's as far as computed.
        self.cur_sin_cos = [
            yaw_at.known_sin_cos(),
            pitch_at.known_sin_cos(),
            Some(roll_sc),
        ];
        CueingOutput {
            pose: EulerPose::new(yaw, pitch, roll),
            rate: EulerPose::new(rate[0], rate[1], rate[2]),
            accel: EulerPose::new(acc[0], acc[1], acc[2]),
            onset_delivered: [
                p.head_height_pitch_m * acc[1],
                -p.head_height_roll_m * acc[2],
            ],
            diag: StepDiagnostics {
                input_rejected: rejected,
                classical_command: cl.command,
                onset_demand: cl.onset,
                onset_unscaled: cl.onset_unscaled,
                tilt: cl.tilt,
                attitude: cl.attitude,
                yaw: dz,
                pitch: dp,
                roll: dr,
                ywf_active: ywf,
            },
        }
    }

    /// ROMA + AWF for pitch (`i = 1`) or roll (`i = 2`); `onset` is the signed
    /// angular-acceleration demand times ℓ (pitch `+â_x`, roll `−â_y`), m/s².
    #[inline(always)]
    fn axis(
        &self,
        i: usize,
        b: f64,
        onset: f64,
        iv: Interval,
        rate: f64,
        roma: bool,
    ) -> (f64, AxisDiagnostics) {
        let p = &self.p;
        let (th, th_prev) = (self.cur[i], self.prev[i]);
        let k = AxisConstraints::new(
            th,
            th_prev,
            iv,
            rate,
            p.limits.pitch_roll_accel_rad_s2,
            p.period_s,
        );
        let (s, c, w) = if let Some(blend) = &self.accel_blend {
            // roma-accel: blend in acceleration space (docs/design.md §5).
            let l = [p.head_height_pitch_m, p.head_height_roll_m][i - 1];
            let s = blend.solve(b, onset, l, &k, self.prev_target[i]);
            (s.solution, s.c, s.w)
        } else {
            let c = self.t2_over_l[i - 1] * onset + 2.0 * th - th_prev;
            let w = if roma {
                self.kp_eff * onset.abs() * (-p.roma.ke * th.abs()).exp()
            } else {
                0.0
            };
            (solve_tracking(b, c, w, &k, self.prev_target[i]), c, w)
        };
        let (x, awf) = if roma {
            let frac = p.washout.software_bound_fraction;
            let (x, acted) =
                awf_pitch_roll(th, s.theta, frac * k.position.lo, frac * k.position.hi);
            // As for yaw: an unchanged answer is already in its set.
            (if acted { s.set.clamp(x) } else { x }, acted)
        } else {
            (s.theta, false)
        };
        (x, AxisDiagnostics::new(b, c, w, &s, awf))
    }
}
