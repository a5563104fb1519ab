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
//! 3. the seat can still stop: braking from `θ` at the acceleration bound
//!    (each axis on its own) stays reachable (every corner of the box between
//!    `θ` and where each axis stops has an inverse), so the braking pose of the next tick is
//!    admissible again; and every motor
//!    could stop inside its range at half its own acceleration limit (the
//!    other half is kept for what the cockpit's braking asks of it through
//!    the Jacobian, which grows toward the edges of the workspace).
//!
//! Each tick tries, in order:
//!
//! * the target itself (normal flight: the cueing planned inside the limits,
//!   nothing changes and [`PoseStep::acted`] is false);
//! * the straight path from the coasting pose `2θ_k − θ_(k−1)` (zero
//!   acceleration) toward the target, scaled down uniformly to the largest
//!   admissible fraction (bisection): the whole pose slows along its path;
//! * the same from the braking pose (each axis's velocity reduced by its
//!   bound), which shares the stopping point that the last tick's
//!   condition 3 checked;
//! * only if none is admissible (a state the checks above never leave, which
//!   the property tests probe): each motor's own limiter, which keeps the
//!   motor limits but not the head bound ([`Fallback::Motors`], counted).
//!
//! A non-finite target is treated as "stop here": the pose brakes. Pure and preallocated: no allocation, no I/O.

use crate::frames::EulerPose;
use crate::kinematics::{MotorCommand, X360};
use crate::limiter::{AxisLimiter, AxisLimits, LimitError};
use serde::Serialize;

/// Bisection halvings on a path (the fraction is found to 2⁻¹⁴ of the step).
const HALVINGS: u32 = 14;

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
    /// The path from the braking pose toward the target, scaled down.
    Brake,
    /// Neither coasting nor the full brake was possible: the hardest
    /// deceleration the motors accept (the head bound still holds).
    Emergency,
    /// No pose was admissible: each motor's limiter acted alone (the head
    /// bound may not hold on this tick).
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
        Ok(Self {
            seat,
            motors: lims,
            bounds,
            period,
            pose: start,
            prev: start,
            accel_step: bounds.accel_rad_s2.map(|a| a * t2),
            rate_step: bounds.rate_rad_s.map(|w| w * period),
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

    /// Where braking from `at` after the step `v` (rad per tick) has got
    /// after `n` ticks, each axis slowing by its bound `α_i·T²` per tick
    /// and staying at rest once stopped, rad.
    #[inline]
    fn braked(&self, at: [f64; 3], v: [f64; 3], n: f64) -> [f64; 3] {
        let mut out = at;
        for i in 0..3 {
            let (speed, a) = (v[i].abs(), self.accel_step[i]);
            // Steps |v| − j·a for j = 1..m while positive, m = ⌊|v|/a⌋.
            let m = (speed / a).floor().min(n);
            let travel = (m * speed - a * m * (m + 1.0) * 0.5).max(0.0);
            out[i] += v[i].signum() * travel;
        }
        out
    }

    /// The braking pose: each axis's step `v` (rad per tick) reduced by its
    /// bound, rad.
    #[inline]
    fn brake_pose(&self, v: [f64; 3]) -> [f64; 3] {
        let here = arr(&self.pose);
        let mut out = here;
        for i in 0..3 {
            let a = self.accel_step[i];
            out[i] += v[i] - v[i].clamp(-a, a);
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

    /// The motor command for `th` if `th` is admissible (module docs,
    /// conditions 1–3), else `None`.
    fn admissible(&self, th: [f64; 3], coast: &[f64; 3]) -> Option<MotorCommand> {
        let m = self.admissible_now(th, coast)?;
        let here = arr(&self.pose);
        // Each motor must be able to stop inside its range at half its own
        // acceleration limit: the cockpit's braking (below) loads a motor
        // through the Jacobian, which grows near the edges of the workspace,
        // so the motors keep half their deceleration in hand for it.
        for (lim, x) in self.motors.iter().zip([m.p1, m.p2, m.turntable]) {
            let l = lim.limits();
            let u = x - lim.position();
            let room = if u > 0.0 { l.max - x } else { x - l.min };
            if u * u > l.a_max * self.period * self.period * room {
                return None;
            }
        }
        let v = [th[0] - here[0], th[1] - here[1], th[2] - here[2]];
        if v.iter().any(|x| *x != 0.0) {
            // Braking moves each axis monotonically from `th` to its stop,
            // so the path lies in the box they span; every corner of that
            // box must be reachable (the axes stop at different times, and
            // the reachable set is only locally convex).
            let stop = self.braked(th, v, f64::INFINITY);
            for corner in 1..8u32 {
                let mut c = th;
                for (i, ci) in c.iter_mut().enumerate() {
                    if corner & (1 << i) != 0 {
                        if stop[i] == th[i] {
                            continue;
                        }
                        *ci = stop[i];
                    }
                }
                if c != th {
                    self.reach(c)?;
                }
            }
        }
        Some(m)
    }

    /// The largest fraction `s ∈ [0, s_max]` of the way from `from` to `to`
    /// that is admissible, given that `from` is, with its command.
    fn along(
        &self,
        from: [f64; 3],
        from_cmd: MotorCommand,
        to: [f64; 3],
        coast: &[f64; 3],
    ) -> (f64, [f64; 3], MotorCommand) {
        let here = arr(&self.pose);
        let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
        // The largest fraction the acceleration and rate windows allow
        // (both are boxes that contain `from`).
        let mut s_max: f64 = 1.0;
        for i in 0..3 {
            if d[i] == 0.0 || !d[i].is_finite() {
                if !d[i].is_finite() {
                    s_max = 0.0;
                }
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
        let at = |s: f64| [from[0] + s * d[0], from[1] + s * d[1], from[2] + s * d[2]];
        if s_max > 0.0 {
            if let Some(m) = self.admissible(at(s_max), coast) {
                return (s_max, at(s_max), m);
            }
        }
        let (mut lo, mut hi) = (0.0, s_max);
        let mut best = (0.0, from, from_cmd);
        for _ in 0..HALVINGS {
            let mid = 0.5 * (lo + hi);
            let p = at(mid);
            match self.admissible(p, coast) {
                Some(m) => {
                    lo = mid;
                    best = (mid, p, m);
                }
                None => hi = mid,
            }
        }
        best
    }

    /// When neither the coasting nor the braking pose is admissible (the
    /// motors cannot follow a full brake near a singular edge of the
    /// workspace, or coasting runs into a stop): the hardest deceleration
    /// between coasting and the full brake whose command the motors accept,
    /// without the stopping check. It still keeps the head bound on this
    /// tick.
    fn emergency(
        &self,
        v: [f64; 3],
        coast: &[f64; 3],
    ) -> Option<(Fallback, f64, [f64; 3], MotorCommand)> {
        let here = arr(&self.pose);
        let at = |mu: f64| {
            let mut out = here;
            for i in 0..3 {
                let a = self.accel_step[i];
                out[i] += v[i] - mu * v[i].clamp(-a, a);
            }
            out
        };
        let ok = |p: [f64; 3]| self.admissible_now(p, coast);
        // The strongest deceleration first, then weaker ones down to coasting.
        for k in 0..=HALVINGS {
            let mu = 1.0 - k as f64 / HALVINGS as f64;
            let p = at(mu);
            if let Some(m) = ok(p) {
                return Some((Fallback::Emergency, mu, p, m));
            }
        }
        // Retreat: pitch and roll toward home as fast as their windows allow
        // (less tilt brings both sliders back toward mid-stroke), yaw braking
        // first at its own bound, then as hard as the turntable can (yaw
        // about the head's own axis moves no mass at the head: the head
        // bound is pitch's and roll's).
        let mut retreat = here;
        for i in 1..3 {
            let (a, r) = (self.accel_step[i], self.rate_step[i]);
            let lo = (coast[i] - a).max(here[i] - r);
            let hi = (coast[i] + a).min(here[i] + r);
            retreat[i] = if lo <= hi {
                0f64.clamp(lo, hi)
            } else {
                coast[i]
            };
        }
        let hard = self.motors[2].limits().a_max * self.period * self.period;
        for yaw_step in [self.accel_step[0], hard.max(self.accel_step[0])] {
            retreat[0] = here[0] + v[0] - v[0].clamp(-yaw_step, yaw_step);
            if let Some(m) = self.admissible_with(retreat, coast, yaw_step) {
                return Some((Fallback::Emergency, 0.0, retreat, m));
            }
        }
        None
    }

    /// Conditions 1 and 2 of the module docs only (no stopping check).
    fn admissible_now(&self, th: [f64; 3], coast: &[f64; 3]) -> Option<MotorCommand> {
        self.admissible_with(th, coast, self.accel_step[0])
    }

    /// [`PoseLimiter::admissible_now`] with the yaw acceleration window
    /// `yaw_step` (rad per tick²) instead of the bound's.
    fn admissible_with(
        &self,
        th: [f64; 3],
        coast: &[f64; 3],
        yaw_step: f64,
    ) -> Option<MotorCommand> {
        let here = arr(&self.pose);
        for i in 0..3 {
            if !th[i].is_finite() {
                return None;
            }
            let a = if i == 0 { yaw_step } else { self.accel_step[i] };
            if (th[i] - coast[i]).abs() > a * (1.0 + REL_TOL) + a * f64::EPSILON {
                return None;
            }
            let r = self.rate_step[i];
            if (th[i] - here[i]).abs() > r * (1.0 + REL_TOL) + r * f64::EPSILON {
                return None;
            }
        }
        let m = self.reach(th)?;
        for (lim, x) in self.motors.iter().zip([m.p1, m.p2, m.turntable]) {
            let mut probe = *lim;
            probe.step(x);
            if probe.limited() {
                return None;
            }
        }
        Some(m)
    }

    /// One tick toward the cockpit pose `target` (rad; may be unreachable or
    /// non-finite).
    pub fn step(&mut self, target: &EulerPose) -> PoseStep {
        let coast = self.coast();
        let here = arr(&self.pose);
        let finite = target.is_finite();
        let want = if finite { arr(target) } else { here };
        let target_unreachable = !finite || self.seat.inverse(target).is_err();

        let chosen = if let Some(m) = finite.then(|| self.admissible(want, &coast)).flatten() {
            Some((Fallback::None, 1.0, want, m))
        } else if let Some(m) = finite.then(|| self.admissible(coast, &coast)).flatten() {
            let (s, p, m) = self.along(coast, m, want, &coast);
            Some((Fallback::Path, s, p, m))
        } else {
            let v = [coast[0] - here[0], coast[1] - here[1], coast[2] - here[2]];
            let brake = self.brake_pose(v);
            match self.admissible(brake, &coast) {
                Some(m) if finite => {
                    let (s, p, m) = self.along(brake, m, want, &coast);
                    Some((Fallback::Brake, s, p, m))
                }
                Some(m) => Some((Fallback::Brake, 0.0, brake, m)),
                None => self.emergency(v, &coast),
            }
        };

        let step = match chosen {
            Some((fallback, fraction, p, m)) => {
                for (lim, x) in self.motors.iter_mut().zip([m.p1, m.p2, m.turntable]) {
                    lim.step(x);
                }
                PoseStep {
                    pose: pose(p),
                    cmd: m,
                    acted: fallback != Fallback::None,
                    fallback,
                    fraction,
                    target_unreachable,
                }
            }
            None => self.motors_alone(target),
        };
        self.prev = self.pose;
        self.pose = step.pose;
        step
    }

    /// The last resort: each motor's limiter toward the target's command (or
    /// holding), and the pose the result makes.
    fn motors_alone(&mut self, target: &EulerPose) -> PoseStep {
        let last = self.command();
        let goal = self.seat.inverse(target).unwrap_or(last);
        let cmd = MotorCommand {
            p1: self.motors[0].step(goal.p1),
            p2: self.motors[1].step(goal.p2),
            turntable: self.motors[2].step(goal.turntable),
        };
        let seed = X360::split(&self.pose).ok().map(|(b, _)| b);
        let sent = self.seat.forward(&cmd, seed).unwrap_or(self.pose);
        PoseStep {
            pose: sent,
            cmd,
            acted: true,
            fallback: Fallback::Motors,
            fraction: 0.0,
            target_unreachable: self.seat.inverse(target).is_err(),
        }
    }

    /// The period `T`, s.
    pub fn period(&self) -> f64 {
        self.period
    }
}
