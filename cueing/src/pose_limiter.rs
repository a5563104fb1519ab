//! The last stage before the motors: a limiter on the cockpit pose that keeps
//! what is sent inside the motor limits **and** under the head-acceleration
//! bound on every tick (docs/design.md §9).
//!
//! The per-axis [`AxisLimiter`] alone keeps each slider and the turntable
//! inside its stroke, speed and acceleration limits, but it does so one motor
//! at a time: when it acts, the pose the motors make jumps away from the path
//! the cueing planned, and the rider's head sees tens of m/s² for a tick.
//! [`PoseLimiter`] works on the whole pose instead. A candidate next pose
//! `θ` is *admissible* when
//!
//! 1. every cockpit angle's second difference obeys the acceleration bound,
//!    `|θ_i − (2θ_(k) − θ_(k−1))_i| ≤ α_i·T²` (pitch and roll: the head bound
//!    `ℓ·α`; yaw its own), and its first difference the rate bound
//!    `|θ_i − θ_(k),i| ≤ ω_i·T`;
//! 2. it has an inverse (the sliders inside their stroke, the tilt and the
//!    turntable inside their ranges), and each motor's [`AxisLimiter`] would
//!    pass that command unchanged (stroke, speed, acceleration and the
//!    motor's own braking envelope);
//! 3. its **stopping plan holds**: braking from `θ`, each axis at its bound
//!    (the step shrinks by `α_i·T²` a tick until it is zero), every pose of
//!    the plan up to rest, and one tick at rest, has an inverse whose command
//!    every motor's limiter passes unchanged, tick by tick.
//!
//! Each tick tries, in order:
//!
//! * the target itself (normal flight: the cueing planned inside the limits,
//!   nothing changes and [`PoseStep::acted`] is false);
//! * the straight path from the coasting pose `2θ_k − θ_(k−1)` (zero
//!   acceleration) toward the target, scaled down (the furthest fraction
//!   conditions 1 and 2 allow, by bisection, then half and a quarter of it,
//!   each with its plan checked; then the coasting pose): the whole pose
//!   slows along its path;
//! * the same from the plan's next pose, and finally that pose itself: the
//!   stopping plan checked on the tick before.
//!
//! The last one always exists (docs/design.md §9, recursive feasibility):
//! the plan from the plan's next pose is the rest of the same plan, and the
//! limiter keeps the step it took so that following the plan repeats the
//! check's arithmetic exactly. So every pose sent keeps the rate and
//! acceleration bounds, whatever the targets. [`Fallback::Motors`] only
//! reports a defect (a motor's limiter acting on a plan's command).
//!
//! A non-finite target follows the plan: the pose brakes to rest. Pure and
//! preallocated: no allocation, no I/O.

use crate::frames::EulerPose;
use crate::kinematics::{MotorCommand, X360};
use crate::limiter::{AxisLimiter, AxisLimits, LimitError};
use serde::Serialize;

/// Bisection halvings on a path (the fraction is found to 2⁻¹⁴ of the step).
const HALVINGS: u32 = 14;

/// Fractions of a path tried with a full stopping plan (the furthest one
/// conditions 1 and 2 allow, then half of it, and so on).
const TRIES: u32 = 3;

/// The point a fraction `s` of the way `d` from `from`, rad.
#[inline]
fn along(from: [f64; 3], d: [f64; 3], s: f64) -> [f64; 3] {
    [from[0] + s * d[0], from[1] + s * d[1], from[2] + s * d[2]]
}

/// Relative slack on the acceleration and rate bounds, dimensionless (the
/// windows are built from the same numbers, so only rounding is at stake).
const REL_TOL: f64 = 1e-12;

/// Bounds on the cockpit pose's motion, `[yaw, pitch, roll]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseBounds {
    /// Largest Euler-angle rate per axis, rad/s (> 0).
    pub rate_rad_s: [f64; 3],
    /// Largest Euler-angle acceleration per axis, rad/s² (> 0); for pitch and
    /// roll this times the head height is the head-onset bound, m/s².
    pub accel_rad_s2: [f64; 3],
}

/// Which path the pose limiter took on a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// The target was admissible and was sent unchanged.
    #[default]
    None,
    /// The path from the coasting pose toward the target, scaled down.
    Path,
    /// The stopping plan checked on an earlier tick (fraction 0), or the
    /// path from its next pose toward the target, scaled down.
    Brake,
    /// A motor's limiter acted on the stopping plan's command, which the
    /// plan's check rules out (a defect if it is ever seen): the motors'
    /// limiters alone, the head bound not kept on this tick.
    Motors,
}

/// What one tick of the pose limiter decided.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PoseStep {
    /// The pose sent (for [`Fallback::Motors`], the forward kinematics of the
    /// command), rad.
    pub pose: EulerPose,
    /// The motor command sent `(p1, p2, ψ_t)`, m, m, rad.
    pub cmd: MotorCommand,
    /// The target was changed (anything but [`Fallback::None`]).
    pub acted: bool,
    /// Which path was taken.
    pub fallback: Fallback,
    /// Fraction of the way from the path's start to the target that was
    /// sent, dimensionless in [0, 1] (1 when the target was sent).
    pub fraction: f64,
    /// The target itself had no inverse kinematics.
    pub target_unreachable: bool,
}

/// The pose limiter's state: the last two poses sent and the motors'
/// limiters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseLimiter {
    seat: X360,
    motors: [AxisLimiter; 3],
    bounds: PoseBounds,
    period: f64,
    /// θ_k, the last pose sent, rad.
    pose: EulerPose,
    /// θ_(k−1), rad.
    prev: EulerPose,
    /// The step that made θ_k from θ_(k−1) as the stopping plan computed
    /// it, rad per tick (kept rather than recomputed, so that following the
    /// plan repeats the check's arithmetic exactly).
    vel: [f64; 3],
    /// The longest stopping plan, ticks: `max_i ceil(ω_i/(α_i·T)) + 1`.
    plan_ticks: usize,
    /// Per-step windows: `α_i·T²` and `ω_i·T`, rad.
    accel_step: [f64; 3],
    rate_step: [f64; 3],
}

/// Errors building a [`PoseLimiter`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PoseLimiterError {
    /// A motor's limits or the period were refused.
    #[error(transparent)]
    Limits(#[from] LimitError),
    /// A rate or acceleration bound is not a positive finite number.
    #[error("pose bound {field} must be finite and > 0, got {value}")]
    Bound {
        /// Which bound.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The starting pose has no inverse kinematics on this seat.
    #[error("the starting pose is not reachable: {0}")]
    Start(String),
}

/// `[yaw, pitch, roll]` of a pose, rad.
#[inline]
fn arr(p: &EulerPose) -> [f64; 3] {
    [p.yaw, p.pitch, p.roll]
}

#[inline]
fn pose(a: [f64; 3]) -> EulerPose {
    EulerPose::new(a[0], a[1], a[2])
}

impl PoseLimiter {
    /// A limiter at rest at `start` on `seat`, with the motors' limits
    /// `[slider 1, slider 2, turntable]` (m or rad), the pose bounds and the
    /// period `T` (s).
    pub fn new(
        seat: X360,
        motors: [AxisLimits; 3],
        bounds: PoseBounds,
        period: f64,
        start: EulerPose,
    ) -> Result<Self, PoseLimiterError> {
        const FIELDS: [[&str; 3]; 2] = [
            ["rate_rad_s[yaw]", "rate_rad_s[pitch]", "rate_rad_s[roll]"],
            [
                "accel_rad_s2[yaw]",
                "accel_rad_s2[pitch]",
                "accel_rad_s2[roll]",
            ],
        ];
        for (names, values) in FIELDS.iter().zip([bounds.rate_rad_s, bounds.accel_rad_s2]) {
            for (field, value) in names.iter().zip(values) {
                if !(value.is_finite() && value > 0.0) {
                    return Err(PoseLimiterError::Bound { field, value });
                }
            }
        }
        let m = seat
            .inverse(&start)
            .map_err(|e| PoseLimiterError::Start(e.to_string()))?;
        let start_m = [m.p1, m.p2, m.turntable];
        let mut lims = [AxisLimiter::new(motors[0], period, start_m[0])?; 3];
        for i in 1..3 {
            lims[i] = AxisLimiter::new(motors[i], period, start_m[i])?;
        }
        let t2 = period * period;
        let accel_step = bounds.accel_rad_s2.map(|a| a * t2);
        let rate_step = bounds.rate_rad_s.map(|w| w * period);
        let plan_ticks = (0..3)
            .map(|i| (rate_step[i] / accel_step[i]).ceil())
            .fold(0.0, f64::max) as usize
            + 1;
        Ok(Self {
            seat,
            motors: lims,
            bounds,
            period,
            pose: start,
            prev: start,
            vel: [0.0; 3],
            plan_ticks,
            accel_step,
            rate_step,
        })
    }

    /// The last pose sent `θ_k`, rad.
    pub fn pose(&self) -> EulerPose {
        self.pose
    }

    /// The pose sent before it, `θ_(k−1)`, rad.
    pub fn previous_pose(&self) -> EulerPose {
        self.prev
    }

    /// The bounds in force.
    pub fn bounds(&self) -> &PoseBounds {
        &self.bounds
    }

    /// The last command sent `(p1, p2, ψ_t)`, m, m, rad.
    pub fn command(&self) -> MotorCommand {
        MotorCommand {
            p1: self.motors[0].position(),
            p2: self.motors[1].position(),
            turntable: self.motors[2].position(),
        }
    }

    /// The coasting pose `2θ_k − θ_(k−1)` (zero acceleration), rad.
    #[inline]
    fn coast(&self) -> [f64; 3] {
        let (a, b) = (arr(&self.pose), arr(&self.prev));
        [2.0 * a[0] - b[0], 2.0 * a[1] - b[1], 2.0 * a[2] - b[2]]
    }

    /// One tick of the stopping plan: each axis's step `v` (rad per tick)
    /// reduced by its bound `α_i·T²`, and zero once it would change sign.
    #[inline]
    fn brake_step(&self, v: [f64; 3]) -> [f64; 3] {
        let mut out = v;
        for (i, o) in out.iter_mut().enumerate() {
            let a = self.accel_step[i];
            *o = v[i] - v[i].clamp(-a, a);
        }
        out
    }

    /// The motor command of the pose `th` (rad) if it has an inverse and the
    /// command lies inside every motor's range exactly (the inverse allows a
    /// rounding tolerance at the stroke ends; the motors' limiters do not).
    #[inline]
    fn reach(&self, th: [f64; 3]) -> Option<MotorCommand> {
        let m = self.seat.inverse(&pose(th)).ok()?;
        let inside = self
            .motors
            .iter()
            .zip([m.p1, m.p2, m.turntable])
            .all(|(lim, x)| lim.limits().min <= x && x <= lim.limits().max);
        inside.then_some(m)
    }

    /// Conditions 1 and 2 of the module docs: the pose's own windows, its
    /// inverse, and the motors' limiters passing its command unchanged. The
    /// motors' limiters after that command, and the command.
    fn admissible_now(
        &self,
        th: [f64; 3],
        coast: &[f64; 3],
    ) -> Option<(MotorCommand, [AxisLimiter; 3])> {
        let here = arr(&self.pose);
        for i in 0..3 {
            if !th[i].is_finite() {
                return None;
            }
            let a = self.accel_step[i];
            if (th[i] - coast[i]).abs() > a * (1.0 + REL_TOL) + a * f64::EPSILON {
                return None;
            }
            let r = self.rate_step[i];
            if (th[i] - here[i]).abs() > r * (1.0 + REL_TOL) + r * f64::EPSILON {
                return None;
            }
        }
        let m = self.reach(th)?;
        let mut after = self.motors;
        for (lim, x) in after.iter_mut().zip([m.p1, m.p2, m.turntable]) {
            lim.step(x);
            if lim.limited() {
                return None;
            }
        }
        Some((m, after))
    }

    /// Condition 3: the stopping plan from `th`, reached with the step `v`
    /// (rad per tick) and the motors' limiters `motors`, is followed to rest
    /// tick by tick, and every one of its poses has an inverse whose command
    /// every motor's limiter passes unchanged (one more tick at rest
    /// included). The plan ends within `ceil(ω_i/(α_i·T))` ticks, since the
    /// windows keep `|v_i| ≤ ω_i·T`.
    fn plan_holds(&self, th: [f64; 3], v: [f64; 3], motors: [AxisLimiter; 3]) -> bool {
        let (mut p, mut v, mut motors) = (th, v, motors);
        for _ in 0..=self.plan_ticks {
            let at_rest = v == [0.0; 3];
            v = self.brake_step(v);
            for i in 0..3 {
                p[i] += v[i];
            }
            let Some(m) = self.reach(p) else {
                return false;
            };
            for (lim, x) in motors.iter_mut().zip([m.p1, m.p2, m.turntable]) {
                lim.step(x);
                if lim.limited() {
                    return false;
                }
            }
            if at_rest {
                return true;
            }
        }
        false
    }

    /// The command for `th` if `th` is admissible (module docs, conditions
    /// 1–3), else `None`.
    fn admissible(&self, th: [f64; 3], coast: &[f64; 3]) -> Option<MotorCommand> {
        let (m, after) = self.admissible_now(th, coast)?;
        let here = arr(&self.pose);
        let v = [th[0] - here[0], th[1] - here[1], th[2] - here[2]];
        self.plan_holds(th, v, after).then_some(m)
    }

    /// The largest fraction `s ∈ [0, 1]` of the way from `from` toward `to`
    /// whose pose passes conditions 1 and 2 (bisection), given that `from`
    /// does.
    fn furthest(&self, from: [f64; 3], to: [f64; 3], coast: &[f64; 3]) -> f64 {
        let here = arr(&self.pose);
        let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
        // The largest fraction the acceleration and rate windows allow
        // (both are boxes that contain `from`).
        let mut s_max: f64 = 1.0;
        for i in 0..3 {
            if !d[i].is_finite() {
                return 0.0;
            }
            if d[i] == 0.0 {
                continue;
            }
            let (ca, a) = (coast[i], self.accel_step[i]);
            let (cr, r) = (here[i], self.rate_step[i]);
            let hi = (ca + a).min(cr + r);
            let lo = (ca - a).max(cr - r);
            let room = if d[i] > 0.0 {
                hi - from[i]
            } else {
                from[i] - lo
            };
            s_max = s_max.min((room / d[i].abs()).max(0.0));
        }
        let at = |s: f64| along(from, d, s);
        if s_max > 0.0 && self.admissible_now(at(s_max), coast).is_some() {
            return s_max;
        }
        let (mut lo, mut hi) = (0.0, s_max);
        for _ in 0..HALVINGS {
            let mid = 0.5 * (lo + hi);
            if self.admissible_now(at(mid), coast).is_some() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The furthest admissible pose from `from` toward `to` among a few
    /// fractions of the way conditions 1 and 2 allow (each try runs a
    /// stopping plan, so they are few: [`TRIES`]), and `from` itself when
    /// `with_start` (the path from the coasting pose, which itself needs the
    /// check; the braking pose's own plan was checked on an earlier tick).
    fn best_along(
        &self,
        from: [f64; 3],
        to: [f64; 3],
        coast: &[f64; 3],
        with_start: bool,
    ) -> Option<(f64, [f64; 3], MotorCommand)> {
        let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
        let s_star = self.furthest(from, to, coast);
        let mut s = s_star;
        for _ in 0..TRIES {
            if s > 0.0 {
                let p = along(from, d, s);
                if let Some(m) = self.admissible(p, coast) {
                    return Some((s, p, m));
                }
            }
            s *= 0.5;
        }
        if with_start {
            return self.admissible(from, coast).map(|m| (0.0, from, m));
        }
        None
    }

    /// One tick toward the cockpit pose `target` (rad; may be unreachable or
    /// non-finite).
    pub fn step(&mut self, target: &EulerPose) -> PoseStep {
        let coast = self.coast();
        let here = arr(&self.pose);
        let finite = target.is_finite();
        let want = arr(target);
        let target_unreachable = !finite || self.seat.inverse(target).is_err();
        let plan_next = {
            let v = self.brake_step(self.vel);
            [here[0] + v[0], here[1] + v[1], here[2] + v[2]]
        };

        let chosen = if !finite {
            None
        } else if let Some(m) = self.admissible(want, &coast) {
            Some((Fallback::None, 1.0, want, m))
        } else if let Some((s, p, m)) = self.best_along(coast, want, &coast, true) {
            Some((Fallback::Path, s, p, m))
        } else if self.admissible_now(plan_next, &coast).is_some() {
            self.best_along(plan_next, want, &coast, false)
                .map(|(s, p, m)| (Fallback::Brake, s, p, m))
        } else {
            None
        };

        let step = match chosen {
            Some((fallback, fraction, p, m)) => {
                // What each motor's limiter puts out: the command itself up to
                // its 1e-12 m rounding allowance, and exactly inside its limits.
                let cmd = MotorCommand {
                    p1: self.motors[0].step(m.p1),
                    p2: self.motors[1].step(m.p2),
                    turntable: self.motors[2].step(m.turntable),
                };
                self.vel = [p[0] - here[0], p[1] - here[1], p[2] - here[2]];
                PoseStep {
                    pose: pose(p),
                    cmd,
                    acted: fallback != Fallback::None,
                    fallback,
                    fraction,
                    target_unreachable,
                }
            }
            None => self.follow_plan(plan_next, target_unreachable),
        };
        self.prev = self.pose;
        self.pose = step.pose;
        step
    }

    /// The next pose of the stopping plan checked when the last pose was
    /// chosen: its command passes every motor's limiter, because that is what
    /// the check found with these very limiters (the plan and the limiters
    /// are deterministic). Should a motor's limiter act all the same (a
    /// defect), the tick says so: [`Fallback::Motors`].
    fn follow_plan(&mut self, next: [f64; 3], target_unreachable: bool) -> PoseStep {
        self.vel = self.brake_step(self.vel);
        let goal = self.reach(next).unwrap_or(self.command());
        let cmd = MotorCommand {
            p1: self.motors[0].step(goal.p1),
            p2: self.motors[1].step(goal.p2),
            turntable: self.motors[2].step(goal.turntable),
        };
        let limited = self.motors.iter().any(|m| m.limited());
        if limited || self.reach(next).is_none() {
            let seed = X360::split(&self.pose).ok().map(|(b, _)| b);
            let sent = self.seat.forward(&cmd, seed).unwrap_or(self.pose);
            let here = arr(&self.pose);
            let s = arr(&sent);
            self.vel = [s[0] - here[0], s[1] - here[1], s[2] - here[2]];
            return PoseStep {
                pose: sent,
                cmd,
                acted: true,
                fallback: Fallback::Motors,
                fraction: 0.0,
                target_unreachable,
            };
        }
        PoseStep {
            pose: pose(next),
            cmd,
            acted: true,
            fallback: Fallback::Brake,
            fraction: 0.0,
            target_unreachable,
        }
    }

    /// The period `T`, s.
    pub fn period(&self) -> f64 {
        self.period
    }
}
