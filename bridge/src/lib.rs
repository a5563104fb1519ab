//! The motion-seat bridge: a safe JSBSim wrapper, the pipeline from flight
//! dynamics to motor commands, and the reports.

pub mod fdm;
pub mod flight;
pub mod logging;
pub mod plot;
pub mod script;
pub mod trace;
