//! The per-tick controller: cueing → the pose limiter (inverse kinematics,
//! motor limits and the head-acceleration bound, docs/design.md §9) → motor
//! units.
//!
//! The cueing plans on the **planning seat**: the soft stroke narrowed by
//! [`PLAN_MARGIN_M`] on each slider, so that a pose the cueing recovers from
//! just outside its own bounds (the bounds of one axis move with the others)
//! is still inside the motors' stroke and the last stage need not act. The
//! [`PoseLimiter`] then checks every pose against the soft stroke, the motors'
//! speed and acceleration limits and the cockpit's rate and acceleration
//! bounds, and when it must change the pose it slows the whole pose along its
//! path; the cueing then re-plans from what was sent ([`Cueing::follow`]).
//!
//! Pure and preallocated: no I/O, no locks, no allocation in
//! [`Controller::tick`]. The runtime (headless pipeline or cabinet) owns the
//! threads and clocks around it.

use crate::config::{CabinetConfig, ConfigError};
use crate::mpc::Planner;
use cueing::frames::{EulerPose, MotionInput};
use cueing::kinematics::{Geometry, MotorCommand, X360};
use cueing::pose_limiter::{Fallback, PoseBounds, PoseLimiter};
use cueing::{Algorithm, CueingOutput};

/// How much farther inside the soft stroke than the motors the cueing plans,
/// per slider end, m (1 mm of the 89.5 mm Table 1 stroke).
///
/// The cueing decides yaw, then pitch, then roll, each within an interval
/// that depends on the others; when a bound moves toward a pose faster than
/// the braking allows, the pose recovers from just outside it (a few tenths
/// of a millimetre of slider travel on the scripted flights). This margin
/// keeps such poses inside the stroke the motors may use.
pub const PLAN_MARGIN_M: f64 = 0.001;

/// What one control tick produced.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickOut {
    /// Tick index from the start of the run.
    pub k: u64,
    /// Time of the tick, s.
    pub t_s: f64,
    /// The reference the cueing received (platform frame).
    pub input: MotionInput,
    /// The cueing's output and diagnostics.
    pub cue: CueingOutput,
    /// Motor coordinates sent (m, m, rad).
    pub cmd: MotorCommand,
    /// The sent command in motor counts `[slider 1, slider 2, turntable]`.
    pub counts: [i64; 3],
    /// Cockpit pose the sent command produces, rad.
    pub sent_pose: EulerPose,
    /// Onset specific force the sent motion delivers at the head, x and y,
    /// m/s² (`ℓ·β̈` and `−ℓ·γ̈` of the sent pose).
    pub onset_sent: [f64; 2],
    /// The last stage changed the cueing's pose this tick.
    pub limited: bool,
    /// Which path the last stage took.
    pub fallback: Fallback,
    /// The cueing's pose had no inverse kinematics on the soft stroke.
    pub ik_failed: bool,
}

/// One algorithm's chain from vehicle reference to motor commands.
#[derive(Debug, Clone)]
pub struct Controller {
    cueing: Planner,
    plan_seat: X360,
    limiter: PoseLimiter,
    config: CabinetConfig,
    period: f64,
    k: u64,
}

/// The seat the cueing plans on: the soft seat with each slider end moved in
/// by [`PLAN_MARGIN_M`].
fn planning_seat(config: &CabinetConfig, soft: &X360) -> Result<X360, ConfigError> {
    let mut params = *soft.geometry().params();
    params.p_min += PLAN_MARGIN_M;
    params.p_max -= PLAN_MARGIN_M;
    let g = Geometry::new(params).map_err(|e| ConfigError::Invalid {
        field: "limits.slider_soft_margin_m".into(),
        value: config.limits.slider_soft_margin_m,
        limit: format!("the planning stroke ({PLAN_MARGIN_M} m inside the soft stroke) must still reach home: {e}"),
    })?;
    X360::new(g, soft.slider_speed()).map_err(|e| ConfigError::Invalid {
        field: "limits.slider_speed_mps".into(),
        value: config.limits.slider_speed_mps,
        limit: e.to_string(),
    })
}

impl Controller {
    /// A controller for `config` running `algorithm`, at rest at home.
    pub fn new(config: &CabinetConfig, algorithm: Algorithm) -> Result<Self, ConfigError> {
        config.validate()?;
        let mut params = config.cueing;
        params.algorithm = algorithm;
        let cueing = Planner::new(params).map_err(|e| ConfigError::Invalid {
            field: "cueing".into(),
            value: f64::NAN,
            limit: e.to_string(),
        })?;
        let soft = config.soft_seat()?;
        let plan_seat = planning_seat(config, &soft)?;
        let period = params.period_s;
        let l = &params.limits;
        let bounds = PoseBounds {
            rate_rad_s: [
                l.yaw_rate_rad_s,
                l.pitch_roll_rate_rad_s,
                l.pitch_roll_rate_rad_s,
            ],
            accel_rad_s2: [
                l.yaw_accel_rad_s2,
                l.pitch_roll_accel_rad_s2,
                l.pitch_roll_accel_rad_s2,
            ],
        };
        let limiter = PoseLimiter::new(soft, config.axis_limits(), bounds, period, EulerPose::HOME)
            .map_err(|e| ConfigError::Invalid {
                field: "limits".into(),
                value: f64::NAN,
                limit: e.to_string(),
            })?;
        Ok(Self {
            cueing,
            plan_seat,
            limiter,
            config: *config,
            period,
            k: 0,
        })
    }

    /// The algorithm this controller runs.
    pub fn algorithm(&self) -> Algorithm {
        self.cueing.params().algorithm
    }

    /// The configuration in force.
    pub fn config(&self) -> &CabinetConfig {
        &self.config
    }

    /// Inputs after the current one that [`Controller::tick_ahead`] looks
    /// at (the oracle MPC's horizon), ticks; 0 for the causal algorithms.
    pub fn lookahead(&self) -> usize {
        self.cueing.lookahead()
    }

    /// Runs one control tick at time `t_s` on a platform-frame reference.
    pub fn tick(&mut self, t_s: f64, input: &MotionInput) -> TickOut {
        self.tick_ahead(t_s, std::slice::from_ref(input))
    }

    /// Runs one control tick at time `t_s`: `window[0]` is this tick's
    /// platform-frame reference, `window[1..]` the next ticks' (only the
    /// oracle MPC reads them).
    pub fn tick_ahead(&mut self, t_s: f64, window: &[MotionInput]) -> TickOut {
        let input = &window[0];
        let cue = self.cueing.step(window, &self.plan_seat);
        let (before, before_prev) = (self.limiter.pose(), self.limiter.previous_pose());
        let step = self.limiter.step(&cue.pose);
        if step.acted {
            self.cueing.follow(&step.pose, &before);
        }
        let sent_pose = step.pose;
        let t2 = self.period * self.period;
        let onset_sent = if self.k >= 1 {
            [
                self.config.cueing.head_height_pitch_m
                    * (sent_pose.pitch - 2.0 * before.pitch + before_prev.pitch)
                    / t2,
                -self.config.cueing.head_height_roll_m
                    * (sent_pose.roll - 2.0 * before.roll + before_prev.roll)
                    / t2,
            ]
        } else {
            [0.0; 2]
        };
        let axes = &self.config.axes;
        let cmd = step.cmd;
        let out = TickOut {
            k: self.k,
            t_s,
            input: *input,
            cue,
            cmd,
            counts: axes
                .to_counts([cmd.p1, cmd.p2, cmd.turntable])
                .map(i64::from),
            sent_pose,
            onset_sent,
            limited: step.acted,
            fallback: step.fallback,
            ik_failed: step.target_unreachable,
        };
        self.k += 1;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cueing::frames::{Vec3, G0};

    #[test]
    fn at_rest_stays_home() {
        let mut c = Controller::new(&CabinetConfig::default(), Algorithm::Roma).unwrap();
        let rest = MotionInput {
            specific_force: Vec3::new(0.0, 0.0, G0),
            angular_velocity: Vec3::zeros(),
        };
        for k in 0..200 {
            let o = c.tick(k as f64 * 0.01, &rest);
            assert!(o.sent_pose.pitch.abs() < 1e-9 && o.sent_pose.roll.abs() < 1e-9);
            assert!(!o.ik_failed);
        }
    }

    #[test]
    fn nan_input_never_reaches_the_motors() {
        let mut c = Controller::new(&CabinetConfig::default(), Algorithm::Roma).unwrap();
        let lims = CabinetConfig::default().axis_limits();
        let bad = MotionInput {
            specific_force: Vec3::new(f64::NAN, 3.0, f64::INFINITY),
            angular_velocity: Vec3::new(0.0, f64::NAN, 0.0),
        };
        for k in 0..100 {
            let o = c.tick(k as f64 * 0.01, &bad);
            assert!(o.cmd.p1.is_finite() && o.cmd.p2.is_finite() && o.cmd.turntable.is_finite());
            assert!(o.cmd.p1 >= lims[0].min && o.cmd.p1 <= lims[0].max);
        }
    }
}
