//! The motion-seat bridge: a safe JSBSim wrapper ([`fdm`]), the per-tick
//! controller (cueing, kinematics, limiter: [`controller`]), the one control
//! loop through the safety supervisor to the servo link ([`control_loop`],
//! [`servo`]), the headless pipeline behind `bridge fly` and `bridge cue`
//! ([`pipeline`]), the real-time runtime behind `bridge run` ([`runtime`]),
//! and the reports, plots and tuning. The wire protocol itself is the
//! `no_std` crate `xmotion-protocol` (re-exported as [`servo::protocol`]).

pub mod config;
pub mod control_loop;
pub mod controller;
pub mod controls;
pub mod fdm;
pub mod flight;
pub mod logging;
pub mod mpc;
pub mod net;
pub mod pipeline;
pub mod plot;
pub mod report;
pub mod ride;
pub mod rt;
pub mod runtime;
pub mod script;
pub mod servo;
pub mod session_log;
pub mod source;
pub mod tick;
pub mod timing;
pub mod trace;
pub mod tune;
pub mod vehicle;
pub mod visual;
