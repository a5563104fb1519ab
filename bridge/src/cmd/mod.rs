//! The subcommands of the `bridge` binary.

pub mod design;
pub mod fly;
