//! Motion cueing and platform kinematics for rotation-only motion seats.
//!
//! Everything here is pure math: no I/O, no threads, and no allocation in the
//! per-step functions. SI units throughout (metres, radians, seconds, m/s²,
//! rad/s); the unit of every field is in its doc.
//!
//! Frames follow `docs/design.md` section 1: the platform frame P has x forward,
//! y left, z up; orientation is Z-Y-X Euler angles (yaw α, pitch β, roll γ)
//! with positive pitch tipping the nose **down** and positive roll lifting the
//! **left** side. [`frames`] holds the one conversion from JSBSim's body axes.

pub mod after_effect;
pub mod blend;
pub mod bounds;
pub mod design;
pub mod filters;
pub mod frames;
pub mod full_tilt;
pub mod kinematics;
pub mod limiter;
pub mod params;
pub mod perception;
pub mod perceptual;
pub mod pose_limiter;
pub mod roma;
pub mod stage;
pub mod tilt_lead;
pub mod tilt_return;
pub mod washout;
pub mod yaw_follow;

pub use bounds::{BoxWorkspace, Interval, Workspace};
pub use frames::{EulerPose, Vec3};
pub use params::{Algorithm, CueingParams};
pub use stage::{Cueing, CueingOutput, StepDiagnostics};
