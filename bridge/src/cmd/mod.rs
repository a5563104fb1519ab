//! The subcommands of the `bridge` binary.

pub mod bench;
pub mod common;
pub mod config;
pub mod controls;
pub mod cue;
pub mod design;
pub mod fly;
pub mod record;
pub mod report;
pub mod run;
pub mod servo_sim;
pub mod tune;
pub mod workspace;
