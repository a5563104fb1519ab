//! The `fgfs-native` source: FlightGear's native FDM packet (version 24,
//! [`crate::net::fgfs_native`]) to a vehicle sample (docs/design.md §12.1).
//!
//! The packet has no sim time of its own by default: FlightGear writes the
//! wall clock into `cur_time` (whole seconds) and JSBSim a constant. JSBSim's
//! `FLIGHTGEAR` output can write its sim time there instead
//! (`<time type="simulation" resolution="0.001"/>` in the output directive:
//! sim time in units of the resolution); [`NativeDecoder::new`] takes that
//! resolution. Without it the arrival time stamps the sample, and a packet
//! byte-identical to the previous one (a duplicate, or a frozen sender) is a
//! repeat.

use super::{units, DecodeError, Decoded};
use crate::fdm::VehicleSample;
use crate::net::fgfs_native::{NetFdm, NetFdmError, PACKET_LEN, VERSION};

/// Decodes native FDM packets, remembering the previous one (to tell
/// repeats when the packet carries no sim time).
#[derive(Debug, Clone)]
pub struct NativeDecoder {
    time_resolution_s: Option<f64>,
    previous: Option<Box<[u8; PACKET_LEN]>>,
}

impl NativeDecoder {
    /// A decoder; `time_resolution_s`: `cur_time` is the sender's sim time in
    /// units of this many seconds (`None`: it is not a sim time).
    pub fn new(time_resolution_s: Option<f64>) -> Self {
        Self {
            time_resolution_s,
            previous: None,
        }
    }

    /// Decodes one datagram.
    pub fn decode(&mut self, bytes: &[u8]) -> Result<Decoded, DecodeError> {
        let p = NetFdm::decode(bytes).map_err(|e| match e {
            NetFdmError::Length(got) => DecodeError::Size {
                family: "fgfs-native",
                expected: format!("{PACKET_LEN} bytes (native FDM version {VERSION})"),
                got,
            },
            NetFdmError::Version(v) => DecodeError::Version {
                family: "fgfs-native",
                expected: format!("native FDM version {VERSION}"),
                got: format!("version {v}"),
            },
        })?;
        let mut d = decoded(&p);
        match self.time_resolution_s {
            Some(res) => d.sim_t_s = Some(f64::from(p.cur_time_s) * res),
            None => {
                let repeat = self.previous.as_deref().is_some_and(|b| b[..] == bytes[..]);
                let prev = self
                    .previous
                    .get_or_insert_with(|| Box::new([0u8; PACKET_LEN]));
                prev.copy_from_slice(bytes);
                d.repeat = repeat;
            }
        }
        Ok(d)
    }
}

/// The sample of one packet, SI body axes: the pilot accelerations (specific
/// force, ft/s²) to m/s², the Euler-angle rates to body rates
/// ([`NetFdm::body_rates`]), knots to m/s; no sim time.
pub fn decoded(p: &NetFdm) -> Decoded {
    let n = (p.num_wheels as usize).min(p.wheels.len());
    Decoded {
        sim_t_s: None,
        paused: false,
        repeat: false,
        sample: VehicleSample {
            t_s: 0.0,
            specific_force_body: [
                units::ft(f64::from(p.a_x_pilot_fps2)),
                units::ft(f64::from(p.a_y_pilot_fps2)),
                units::ft(f64::from(p.a_z_pilot_fps2)),
            ],
            body_rates: p.body_rates(),
            body_accel: [0.0; 3],
            euler: [
                f64::from(p.phi_rad),
                f64::from(p.theta_rad),
                f64::from(p.psi_rad),
            ],
            vc_mps: units::kt(f64::from(p.vcas_kt)),
            h_agl_m: f64::from(p.agl_m),
            weight_on_wheels: p.wheels[..n].iter().any(|w| w.wow != 0),
            segment: 0,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn packet() -> NetFdm {
        let mut p = NetFdm {
            phi_rad: 0.2,
            theta_rad: 0.1,
            psi_rad: 1.0,
            phidot_radps: 0.05,
            thetadot_radps: -0.02,
            psidot_radps: 0.1,
            vcas_kt: 100.0,
            a_x_pilot_fps2: 3.0,
            a_y_pilot_fps2: -1.0,
            a_z_pilot_fps2: -32.0,
            agl_m: 150.0,
            num_wheels: 3,
            cur_time_s: 12_345,
            ..NetFdm::default()
        };
        p.wheels[1].wow = 1;
        p
    }

    #[test]
    fn converts_to_si_body_axes_with_sim_time_when_configured() {
        let mut d = NativeDecoder::new(Some(0.001));
        let out = d.decode(&packet().encode()).unwrap();
        assert_eq!(out.sim_t_s, Some(12.345));
        let s = out.sample;
        assert!((s.specific_force_body[2] - (-32.0 * 0.3048)).abs() < 1e-12);
        assert!((s.specific_force_body[0] - 0.9144).abs() < 1e-6);
        assert!((s.vc_mps - 100.0 * 1852.0 / 3600.0).abs() < 1e-9);
        assert_eq!(s.body_rates, packet().body_rates());
        assert!(s.weight_on_wheels);
        assert!((s.h_agl_m - 150.0).abs() < 1e-12);
    }

    #[test]
    fn without_sim_time_a_byte_identical_packet_is_a_repeat() {
        let mut d = NativeDecoder::new(None);
        let b = packet().encode();
        assert!(!d.decode(&b).unwrap().repeat);
        let again = d.decode(&b).unwrap();
        assert!(again.repeat && again.sim_t_s.is_none());
        let mut other = packet();
        other.a_x_pilot_fps2 = 4.0;
        assert!(!d.decode(&other.encode()).unwrap().repeat);
    }

    #[test]
    fn wrong_size_and_version_name_what_was_expected() {
        let mut d = NativeDecoder::new(None);
        let e = d.decode(&[0u8; 100]).unwrap_err();
        assert!(e.to_string().contains("100 bytes; expected 408"), "{e}");
        let mut b = packet().encode();
        b[3] = 23;
        let e = d.decode(&b).unwrap_err().to_string();
        assert!(e.contains("version 23") && e.contains("version 24"), "{e}");
    }
}
