//! The MPC baseline (docs/design.md §8): a receding-horizon controller over
//! pitch, roll and yaw that minimises the perceived error (vestibular models
//! of docs/design.md §7) within the cueing's position, rate and
//! acceleration limits, one QP per axis and tick.
//!
//! [`Planner`] is what a [`crate::controller::Controller`] runs to turn the
//! reference into a pose: the cueing stage (ROMA, CLWF) or the MPC.

pub mod controller;
pub mod model;
pub mod qp;

pub use controller::{AxisPlan, MpcPlanner};

use cueing::bounds::Workspace;
use cueing::frames::{EulerPose, MotionInput, PoseAngles};
use cueing::params::{Algorithm, CueingParams, ParamError};
use cueing::{Cueing, CueingOutput};

/// An input the cueing rejects (non-finite), for an empty window.
const REJECTED: MotionInput = MotionInput {
    specific_force: cueing::Vec3::new(f64::NAN, f64::NAN, f64::NAN),
    angular_velocity: cueing::Vec3::new(f64::NAN, f64::NAN, f64::NAN),
};

/// What turns a reference into the next pose.
// The stage is the per-tick hot path and stays inline; the MPC (large, with
// its solvers) is boxed. The size difference is the point.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Planner {
    /// The cueing stage (ROMA or CLWF).
    Stage(Cueing),
    /// The MPC (causal or oracle).
    Mpc(Box<MpcPlanner>),
}

impl Planner {
    /// The planner for `params.algorithm`.
    pub fn new(params: CueingParams) -> Result<Self, ParamError> {
        Ok(match params.algorithm {
            Algorithm::Mpc | Algorithm::MpcOracle => {
                Planner::Mpc(Box::new(MpcPlanner::new(params)?))
            }
            _ => Planner::Stage(Cueing::new(params)?),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &CueingParams {
        match self {
            Planner::Stage(c) => c.params(),
            Planner::Mpc(m) => m.params(),
        }
    }

    /// Inputs after the current one this planner looks at, ticks.
    pub fn lookahead(&self) -> usize {
        match self {
            Planner::Stage(_) => 0,
            Planner::Mpc(m) => m.lookahead(),
        }
    }

    /// One tick; `window[0]` is this tick's input, the rest the next ticks'
    /// (see [`MpcPlanner::step`]).
    #[inline]
    pub fn step<W: Workspace>(&mut self, window: &[MotionInput], ws: &W) -> CueingOutput {
        match self {
            Planner::Stage(c) => match window.first() {
                Some(input) => c.step(input, ws),
                None => c.step(&REJECTED, ws),
            },
            Planner::Mpc(m) => m.step(window, ws),
        }
    }

    /// Re-plans from what was sent (the controller's last stage changed the
    /// pose): the stage takes the sent poses as its own
    /// ([`Cueing::follow`]); the MPC keeps its own state (its filters are
    /// not re-synchronised: a known simplification of the baseline).
    pub fn follow(&mut self, sent: &EulerPose, sent_prev: &EulerPose) {
        if let Planner::Stage(c) = self {
            c.follow(sent, sent_prev);
        }
    }

    /// The current commanded pose as [`PoseAngles`], rad.
    pub fn pose_angles(&self) -> PoseAngles {
        match self {
            Planner::Stage(c) => c.pose_angles(),
            Planner::Mpc(m) => PoseAngles::new(&m.pose()),
        }
    }
}

#[cfg(test)]
mod tests;
