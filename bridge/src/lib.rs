//! The motion-seat bridge: a safe JSBSim wrapper, the pipeline from flight
//! dynamics to motor commands, and the reports.

pub mod config;
pub mod controller;
pub mod fdm;
pub mod flight;
pub mod logging;
pub mod pipeline;
pub mod plot;
pub mod report;
pub mod rt;
pub mod runtime;
pub mod script;
pub mod servo;
pub mod tick;
pub mod timing;
pub mod trace;
pub mod tune;
pub mod vehicle;
