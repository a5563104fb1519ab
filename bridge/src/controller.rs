//! The per-tick controller: cueing → inverse kinematics →
//! stroke/speed/acceleration limiter → motor units, and the forward
//! kinematics of what was sent.
//!
//! Pure and preallocated: no I/O, no locks, no allocation in
//! [`Controller::tick`]. The runtime (headless pipeline or cabinet) owns the
//! threads and clocks around it.

use crate::config::{CabinetConfig, ConfigError};
use crate::mpc::Planner;
use cueing::frames::{EulerPose, MotionInput};
use cueing::kinematics::{BaseAngles, MotorCommand, X360};
use cueing::limiter::AxisLimiter;
use cueing::{Algorithm, CueingOutput};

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
    /// Motor coordinates of the cueing's pose before the limiter (when the
    /// pose had no inverse: of the reachable pose nearest it on the way from
    /// the last reachable one).
    pub cmd_target: MotorCommand,
    /// Motor coordinates sent, after the limiter (m, m, rad).
    pub cmd: MotorCommand,
    /// The sent command in motor counts `[slider 1, slider 2, turntable]`.
    pub counts: [i64; 3],
    /// Cockpit pose the sent command produces (forward kinematics), rad.
    pub sent_pose: EulerPose,
    /// Onset specific force the sent motion delivers at the head, x and y,
    /// m/s² (`ℓ·β̈` and `−ℓ·γ̈` of the sent pose).
    pub onset_sent: [f64; 2],
    /// The limiter changed at least one axis's target this tick.
    pub limited: bool,
    /// The cueing's pose had no inverse kinematics (the command went to the
    /// nearest reachable pose instead).
    pub ik_failed: bool,
}

/// One algorithm's chain from vehicle reference to motor commands.
#[derive(Debug, Clone)]
pub struct Controller {
    cueing: Planner,
    seat: X360,
    limiters: [AxisLimiter; 3],
    config: CabinetConfig,
    period: f64,
    k: u64,
    last_target: MotorCommand,
    last_reachable: EulerPose,
    seed: BaseAngles,
    sent_prev: [EulerPose; 2],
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
        let seat = config.soft_seat()?;
        let home = config.home_command()?;
        let period = params.period_s;
        let lims = config.axis_limits();
        let start = [home.p1, home.p2, home.turntable];
        let mut limiters = [AxisLimiter::new(lims[0], period, start[0]).map_err(limit_err)?; 3];
        for i in 1..3 {
            limiters[i] = AxisLimiter::new(lims[i], period, start[i]).map_err(limit_err)?;
        }
        Ok(Self {
            cueing,
            seat,
            limiters,
            config: *config,
            period,
            k: 0,
            last_target: home,
            last_reachable: EulerPose::HOME,
            seed: BaseAngles::default(),
            sent_prev: [EulerPose::HOME; 2],
        })
    }

    /// The control period `T`, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The algorithm this controller runs.
    pub fn algorithm(&self) -> Algorithm {
        self.cueing.params().algorithm
    }

    /// The seat the cueing plans in (soft stops).
    pub fn seat(&self) -> &X360 {
        &self.seat
    }

    /// The configuration in force.
    pub fn config(&self) -> &CabinetConfig {
        &self.config
    }

    /// The command for the reachable pose nearest `pose` on the straight
    /// line from the last reachable pose (bisection, 12 halvings: about
    /// 0.02 % of the step); the last command if `pose` is not finite.
    fn nearest_reachable(&mut self, pose: &EulerPose) -> MotorCommand {
        if !pose.is_finite() {
            return self.last_target;
        }
        let from = self.last_reachable;
        let at = |s: f64| {
            EulerPose::new(
                from.yaw + s * (pose.yaw - from.yaw),
                from.pitch + s * (pose.pitch - from.pitch),
                from.roll + s * (pose.roll - from.roll),
            )
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut best = (self.last_target, from);
        for _ in 0..12 {
            let mid = 0.5 * (lo + hi);
            let p = at(mid);
            match self.seat.inverse(&p) {
                Ok(m) => {
                    lo = mid;
                    best = (m, p);
                }
                Err(_) => hi = mid,
            }
        }
        self.last_reachable = best.1;
        best.0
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
        let cue = self.cueing.step(window, &self.seat);
        // The cueing's pose with the sines and cosines its step computed.
        let (target, ik_failed) = match self.seat.inverse_at(&self.cueing.pose_angles()) {
            Ok(m) => {
                self.last_reachable = cue.pose;
                (m, false)
            }
            Err(_) => (self.nearest_reachable(&cue.pose), true),
        };
        self.last_target = target;
        let p1 = self.limiters[0].step(target.p1);
        let p2 = self.limiters[1].step(target.p2);
        let tt = self.limiters[2].step(target.turntable);
        let limited = self.limiters.iter().any(|l| l.limited());
        let cmd = MotorCommand {
            p1,
            p2,
            turntable: tt,
        };
        // What was sent is the cueing's pose itself unless the limiter or a
        // failed inverse changed it; only then solve the forward kinematics.
        let sent_pose = if !limited && !ik_failed {
            cue.pose
        } else {
            // Seed Newton from the last pose sent.
            if let Ok((base, _)) = X360::split(&self.sent_prev[0]) {
                self.seed = base;
            }
            match self.seat.x2().forward([p1, p2], self.seed) {
                Ok(base) => {
                    self.seed = base;
                    X360::compose(base, tt)
                }
                // The limiter keeps the sliders in the stroke, so this does
                // not happen; keep the last pose rather than invent one.
                Err(_) => self.sent_prev[0],
            }
        };

        let t2 = self.period * self.period;
        let [p0, pm1] = self.sent_prev;
        let onset_sent = if self.k >= 1 {
            [
                self.config.cueing.head_height_pitch_m
                    * (sent_pose.pitch - 2.0 * p0.pitch + pm1.pitch)
                    / t2,
                -self.config.cueing.head_height_roll_m
                    * (sent_pose.roll - 2.0 * p0.roll + pm1.roll)
                    / t2,
            ]
        } else {
            [0.0; 2]
        };
        self.sent_prev = [sent_pose, p0];
        let axes = &self.config.axes;
        let out = TickOut {
            k: self.k,
            t_s,
            input: *input,
            cue,
            cmd_target: target,
            cmd,
            counts: [
                axes.slider_counts(p1),
                axes.slider_counts(p2),
                axes.turntable_counts(tt),
            ],
            sent_pose,
            onset_sent,
            limited,
            ik_failed,
        };
        self.k += 1;
        out
    }
}

fn limit_err(e: cueing::limiter::LimitError) -> ConfigError {
    ConfigError::Invalid {
        field: "limits".into(),
        value: f64::NAN,
        limit: e.to_string(),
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
