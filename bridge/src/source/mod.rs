//! Network sources: vehicle motion from another simulator over UDP
//! (FlightGear's native FDM packet, our FlightGear generic protocol, X-Plane's
//! `DATA` packets), turned into the same [`VehicleSample`] the JSBSim path
//! makes (docs/design.md §12).
//!
//! * [`fgfs_native`], [`fgfs_generic`], [`xplane`]: one decoder per packet
//!   family, pure (no sockets); each gives a [`Decoded`] sample in SI body
//!   axes, with the sender's sim time where the packet has one.
//! * [`units`]: the one place feet, knots, degrees and g become SI.
//! * [`timeline`]: the live-feed rules (docs/design.md §12.4): sim time
//!   decides which samples are new; repeats, reordered and stale samples are
//!   dropped and counted; a sender restart re-syncs the timeline.
//! * [`receiver`]: the UDP socket on its own thread, the allow list, and the
//!   counters reported at the end of a run.

pub mod fgfs_generic;
pub mod fgfs_native;
pub mod receiver;
pub mod timeline;
pub mod xplane;

use crate::fdm::VehicleSample;
use std::fmt;
use std::str::FromStr;

/// The unit conversions of every network source (the one place they live).
pub mod units {
    /// Metres per foot.
    pub const M_PER_FT: f64 = 0.3048;
    /// Metres per second per knot.
    pub const MPS_PER_KT: f64 = 1852.0 / 3600.0;
    /// Standard gravity, m/s² per g.
    pub const G0_MPS2: f64 = 9.80665;

    /// Feet (or ft/s, ft/s²) to metres (m/s, m/s²).
    #[inline]
    pub fn ft(v: f64) -> f64 {
        v * M_PER_FT
    }

    /// Knots to m/s.
    #[inline]
    pub fn kt(v: f64) -> f64 {
        v * MPS_PER_KT
    }

    /// Degrees (or deg/s) to radians (rad/s).
    #[inline]
    pub fn deg(v: f64) -> f64 {
        v.to_radians()
    }

    /// g to m/s².
    #[inline]
    pub fn g(v: f64) -> f64 {
        v * G0_MPS2
    }
}

/// Which packet family a source speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SourceKind {
    /// FlightGear's native FDM packet, version 24 (also JSBSim's
    /// `FLIGHTGEAR` output).
    FgfsNative,
    /// Our FlightGear generic protocol (`flightgear/Protocol/xmotion.xml`).
    FgfsGeneric,
    /// X-Plane's UDP `DATA` packets.
    XPlane,
}

impl SourceKind {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::FgfsNative => "fgfs-native",
            Self::FgfsGeneric => "fgfs-generic",
            Self::XPlane => "xplane",
        }
    }

    /// The UDP port used when the command line gives none.
    pub fn default_port(self) -> u16 {
        match self {
            Self::FgfsNative => 5600,
            Self::FgfsGeneric => 5601,
            Self::XPlane => 49001,
        }
    }
}

/// A source on the command line: `KIND[:PORT]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SourceSpec {
    /// The packet family.
    pub kind: SourceKind,
    /// The UDP port to listen on.
    pub port: u16,
}

/// A `--source` value that is not `KIND[:PORT]`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--source {value:?}: {why} (expected fgfs-native[:PORT], fgfs-generic[:PORT] or xplane[:PORT], PORT 1..=65535)")]
pub struct SourceSpecError {
    /// The value given.
    pub value: String,
    /// What is wrong with it.
    pub why: &'static str,
}

impl FromStr for SourceSpec {
    type Err = SourceSpecError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = |why| SourceSpecError {
            value: s.to_string(),
            why,
        };
        let (name, port) = match s.split_once(':') {
            Some((n, p)) => (n, Some(p)),
            None => (s, None),
        };
        let kind = match name {
            "fgfs-native" => SourceKind::FgfsNative,
            "fgfs-generic" => SourceKind::FgfsGeneric,
            "xplane" => SourceKind::XPlane,
            _ => return Err(err("unknown source")),
        };
        let port = match port {
            None => kind.default_port(),
            Some(p) => match p.parse::<u16>() {
                Ok(0) | Err(_) => return Err(err("bad port")),
                Ok(p) => p,
            },
        };
        Ok(Self { kind, port })
    }
}

impl fmt::Display for SourceSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.kind.name(), self.port)
    }
}

/// One decoded packet: the sample (its `t_s` is not yet set: the
/// [`timeline`] sets it) and the sender's sim time, if the packet has one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Decoded {
    /// The sender's simulation time, s (`None`: the packet has none, the
    /// arrival time stands in).
    pub sim_t_s: Option<f64>,
    /// Whether the sender says its simulation is paused or frozen.
    pub paused: bool,
    /// The packet is byte-identical to the previous one and has no sim time
    /// (a duplicate or a frozen sender: nothing new).
    pub repeat: bool,
    /// The vehicle state in SI body axes.
    pub sample: VehicleSample,
}

/// Why a datagram was not decoded (nothing from it is used).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// The datagram has the wrong size.
    #[error("{family}: {got} bytes; expected {expected}")]
    Size {
        /// The packet family.
        family: &'static str,
        /// What was expected, in words.
        expected: String,
        /// The datagram's length, bytes.
        got: usize,
    },
    /// The datagram has the wrong version, header or tag.
    #[error("{family}: {got}; expected {expected}")]
    Version {
        /// The packet family.
        family: &'static str,
        /// What was expected, in words.
        expected: String,
        /// What came, in words.
        got: String,
    },
    /// The datagram has the right shape but a field cannot be read.
    #[error("{family}: {why}")]
    Malformed {
        /// The packet family.
        family: &'static str,
        /// What is wrong, naming the field.
        why: String,
    },
    /// The packet lacks a row the cueing needs.
    #[error("{family}: {why}")]
    Missing {
        /// The packet family.
        family: &'static str,
        /// Which rows are missing and how to enable them.
        why: String,
    },
}

impl DecodeError {
    /// Which counter the error goes to.
    pub fn class(&self) -> DropClass {
        match self {
            Self::Size { .. } => DropClass::Size,
            Self::Version { .. } => DropClass::Version,
            Self::Malformed { .. } => DropClass::Malformed,
            Self::Missing { .. } => DropClass::Missing,
        }
    }
}

/// The kinds of undecodable datagrams, each counted separately.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DropClass {
    /// Wrong size.
    Size,
    /// Wrong version or header.
    Version,
    /// A field that cannot be read.
    Malformed,
    /// A needed row missing.
    Missing,
}

/// A decoder for one packet family.
#[derive(Debug, Clone)]
pub enum Decoder {
    /// FlightGear native FDM.
    FgfsNative(fgfs_native::NativeDecoder),
    /// Our generic protocol.
    FgfsGeneric,
    /// X-Plane `DATA`.
    XPlane(xplane::XPlaneDecoder),
}

impl Decoder {
    /// The decoder for `kind` (`native_time_resolution_s`: see
    /// [`fgfs_native::NativeDecoder`]).
    pub fn new(kind: SourceKind, native_time_resolution_s: Option<f64>) -> Self {
        match kind {
            SourceKind::FgfsNative => {
                Self::FgfsNative(fgfs_native::NativeDecoder::new(native_time_resolution_s))
            }
            SourceKind::FgfsGeneric => Self::FgfsGeneric,
            SourceKind::XPlane => Self::XPlane(xplane::XPlaneDecoder::default()),
        }
    }

    /// Decodes one datagram.
    pub fn decode(&mut self, bytes: &[u8]) -> Result<Decoded, DecodeError> {
        match self {
            Self::FgfsNative(d) => d.decode(bytes),
            Self::FgfsGeneric => fgfs_generic::decode(bytes),
            Self::XPlane(d) => d.decode(bytes),
        }
    }

    /// Notes about the stream to say once (X-Plane: optional rows missing),
    /// taken (each is returned once).
    pub fn take_notes(&mut self) -> Vec<String> {
        match self {
            Self::XPlane(d) => d.take_notes(),
            _ => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn source_specs_parse_with_and_without_port_and_refuse_bad_ones() {
        let s: SourceSpec = "fgfs-native".parse().unwrap();
        assert_eq!((s.kind, s.port), (SourceKind::FgfsNative, 5600));
        let s: SourceSpec = "xplane:49005".parse().unwrap();
        assert_eq!((s.kind, s.port), (SourceKind::XPlane, 49005));
        let s: SourceSpec = "fgfs-generic:7000".parse().unwrap();
        assert_eq!(s.to_string(), "fgfs-generic:7000");
        for bad in ["xplane:0", "xplane:70000", "msfs", "fgfs-native:x", ""] {
            let e = bad.parse::<SourceSpec>().unwrap_err().to_string();
            assert!(e.contains("expected fgfs-native"), "{bad}: {e}");
        }
    }

    #[test]
    fn units_convert_to_si() {
        assert!((units::ft(1.0) - 0.3048).abs() < 1e-15);
        assert!((units::kt(3600.0) - 1852.0).abs() < 1e-9);
        assert!((units::g(1.0) - 9.80665).abs() < 1e-15);
        assert!((units::deg(180.0) - std::f64::consts::PI).abs() < 1e-15);
    }
}
