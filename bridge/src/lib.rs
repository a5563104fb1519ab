//! The motion-seat bridge: a safe JSBSim wrapper, the pipeline from flight
//! dynamics to motor commands, and the reports.

pub mod logging;
pub mod plot;
