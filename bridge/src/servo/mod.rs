//! The servo link layer and the safety supervisor: what stands between the
//! controller's motor commands and the drives of a seat with a person in it.
//!
//! * [`protocol`]: our own binary protocol (COBS framing, CRC-32, version 1):
//!   the `no_std` crate `xmotion-protocol`, documented for firmware authors
//!   in `docs/servo-protocol.md`.
//! * [`smc3`]: the SMC3-compatible output (`[A..][B..][C..]`, 10-bit).
//! * [`link`]: the [`link::ServoLink`] trait and its two implementations
//!   over any `Read + Write` (a serial port, a pseudo-terminal, a pipe).
//! * [`sim`]: a virtual three-axis controller speaking the protocol (the
//!   model behind `bridge servo-sim` and the tests).
//! * [`supervisor`]: the pure safety state machine every command passes.
//!
//! One control tick of a runtime, in order (no allocation):
//!
//! ```text
//! let tick   = controller.tick(t, &input);                  // cueing → motor coordinates
//! let report = link.poll();                                 // statuses since the last tick
//! let health = LinkHealth::from_report(&report, &axes);
//! let out    = supervisor.tick(now, &SupervisorInput { target: tick.cmd.into(), link: health, .. });
//! link.send(&ServoCommand::new(&axes, out.position, out.flags))?;
//! ```
//!
//! [`ServoConfig`] is the `[servo]` section of the cabinet configuration;
//! it lives in [`crate::config`] with the one SI ↔ count conversion
//! ([`crate::config::AxesConfig::to_counts`]) and is re-exported here.

pub mod link;
/// The wire protocol: the `xmotion-protocol` crate (shared with firmware
/// and the fuzz target).
pub use xmotion_protocol as protocol;
pub mod sim;
pub mod smc3;
pub mod supervisor;

pub use crate::config::{ServoConfig, ServoFormat, Smc3Scaling};
