//! The visual: FlightGear as the cabinet's display (`bridge run --visual
//! fgfs[:HOST:PORT]`). FlightGear runs without its own flight model and
//! draws what it is sent:
//!
//! ```text
//! fgfs --fdm=null --native-fdm=socket,in,60,,5500,udp
//! ```
//!
//! The flight (the dynamics thread) fills a [`NetFdm`] from JSBSim after
//! each step ([`VisualProbe::packet`]) and puts it in a [`VisualSlot`] (the
//! newest value wins); the sender, on its own thread, encodes the newest one
//! with [`NetFdm::encode`] (the one layout, `crate::net::fgfs_native`) and
//! sends it at [`VISUAL_RATE_HZ`] of wall time on a non-blocking UDP socket.
//! The control thread never touches any of it, and a display that is not
//! there costs one refused datagram per period (counted, not reported).

use crate::fdm::{Fdm, FT_TO_M};
use crate::net::fgfs_native::{NetFdm, MAX_ENGINES, MAX_TANKS, MAX_WHEELS};
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Where the visual goes unless told: FlightGear on this machine.
pub const DEFAULT_VISUAL_ADDR: &str = "127.0.0.1:5500";

/// How often the packet is sent, Hz of wall time.
pub const VISUAL_RATE_HZ: f64 = 60.0;

/// Why a `--visual` value is refused.
#[derive(Debug, thiserror::Error)]
pub enum VisualError {
    /// Not `fgfs` or `fgfs:HOST:PORT`.
    #[error("--visual {0:?}: expected fgfs or fgfs:HOST:PORT (e.g. fgfs:127.0.0.1:5500)")]
    Syntax(String),
    /// The host and port do not resolve.
    #[error("--visual {spec:?}: {host_port} does not resolve to an address: {reason}")]
    Address {
        /// The whole value.
        spec: String,
        /// The `HOST:PORT` part.
        host_port: String,
        /// The resolver's words.
        reason: String,
    },
    /// The local socket cannot be opened.
    #[error("opening the visual's UDP socket: {0}")]
    Socket(#[from] std::io::Error),
}

/// The address of a `--visual` value: `fgfs` (FlightGear on
/// [`DEFAULT_VISUAL_ADDR`]) or `fgfs:HOST:PORT`.
pub fn parse_visual(spec: &str) -> Result<SocketAddr, VisualError> {
    let host_port = match spec.strip_prefix("fgfs") {
        Some("") => DEFAULT_VISUAL_ADDR,
        Some(rest) => match rest.strip_prefix(':') {
            Some(hp) if hp.contains(':') => hp,
            _ => return Err(VisualError::Syntax(spec.into())),
        },
        None => return Err(VisualError::Syntax(spec.into())),
    };
    let address = |reason: String| VisualError::Address {
        spec: spec.into(),
        host_port: host_port.into(),
        reason,
    };
    host_port
        .to_socket_addrs()
        .map_err(|e| address(e.to_string()))?
        .next()
        .ok_or_else(|| address("no address".into()))
}

/// The newest packet, handed from the flight to the sender (the newest
/// value wins; the sender never waits for one).
#[derive(Debug, Default)]
pub struct VisualSlot {
    latest: Mutex<Option<NetFdm>>,
}

impl VisualSlot {
    /// Puts the newest packet.
    pub fn put(&self, p: NetFdm) {
        if let Ok(mut g) = self.latest.lock() {
            *g = Some(p);
        }
    }

    /// The newest packet, if any has come.
    pub fn latest(&self) -> Option<NetFdm> {
        self.latest.lock().ok().and_then(|g| *g)
    }
}

/// The JSBSim property names a packet is filled from, found once.
#[derive(Debug, Clone)]
pub struct VisualProbe {
    engines: Vec<(String, Option<String>)>,
    tanks: Vec<String>,
    wheels: Vec<(String, String, String)>,
}

const SCALARS: [&str; 31] = [
    "position/long-gc-rad",
    "position/lat-geod-rad",
    "position/h-sl-ft",
    "position/h-agl-ft",
    "attitude/phi-rad",
    "attitude/theta-rad",
    "attitude/psi-rad",
    "aero/alpha-rad",
    "aero/beta-rad",
    "velocities/phidot-rad_sec",
    "velocities/thetadot-rad_sec",
    "velocities/psidot-rad_sec",
    "velocities/vc-kts",
    "velocities/h-dot-fps",
    "velocities/v-north-fps",
    "velocities/v-east-fps",
    "velocities/v-down-fps",
    "velocities/u-fps",
    "velocities/v-fps",
    "velocities/w-fps",
    "accelerations/a-pilot-x-ft_sec2",
    "accelerations/a-pilot-y-ft_sec2",
    "accelerations/a-pilot-z-ft_sec2",
    "aero/beta-deg",
    "fcs/elevator-pos-norm",
    "fcs/pitch-trim-cmd-norm",
    "fcs/flap-pos-norm",
    "fcs/left-aileron-pos-norm",
    "fcs/right-aileron-pos-norm",
    "fcs/rudder-pos-norm",
    "fcs/speedbrake-pos-norm",
];

impl VisualProbe {
    /// Finds the engines, tanks and wheels of the loaded aircraft (up to
    /// the packet's room for each).
    pub fn new(fdm: &Fdm) -> Self {
        let engines = (0..MAX_ENGINES)
            .map(|i| format!("propulsion/engine[{i}]/set-running"))
            .take_while(|n| fdm.has_property(n))
            .enumerate()
            .map(|(i, running)| {
                let rpm = format!("propulsion/engine[{i}]/engine-rpm");
                let rpm = fdm.has_property(&rpm).then_some(rpm);
                (running, rpm)
            })
            .collect();
        let tanks = (0..MAX_TANKS)
            .map(|i| format!("propulsion/tank[{i}]/contents-lbs"))
            .take_while(|n| fdm.has_property(n))
            .collect();
        let wheels = (0..MAX_WHEELS)
            .map(|i| {
                (
                    format!("gear/unit[{i}]/WOW"),
                    format!("gear/unit[{i}]/pos-norm"),
                    format!("gear/unit[{i}]/compression-ft"),
                )
            })
            .take_while(|(w, _, _)| fdm.has_property(w))
            .collect();
        Self {
            engines,
            tanks,
            wheels,
        }
    }

    /// The packet of JSBSim's current state (a property JSBSim does not
    /// have for this aircraft reads as 0).
    pub fn packet(&self, fdm: &Fdm) -> NetFdm {
        let g = |n: &str| fdm.get(n).unwrap_or(0.0);
        let v = SCALARS.map(g);
        let f = |i: usize| v[i] as f32;
        let mut p = NetFdm {
            longitude_rad: v[0],
            latitude_rad: v[1],
            altitude_m: v[2] * FT_TO_M,
            agl_m: (v[3] * FT_TO_M) as f32,
            phi_rad: f(4),
            theta_rad: f(5),
            psi_rad: f(6),
            alpha_rad: f(7),
            beta_rad: f(8),
            phidot_radps: f(9),
            thetadot_radps: f(10),
            psidot_radps: f(11),
            vcas_kt: f(12),
            climb_rate_fps: f(13),
            v_north_fps: f(14),
            v_east_fps: f(15),
            v_down_fps: f(16),
            v_body_u_fps: f(17),
            v_body_v_fps: f(18),
            v_body_w_fps: f(19),
            a_x_pilot_fps2: f(20),
            a_y_pilot_fps2: f(21),
            a_z_pilot_fps2: f(22),
            slip_deg: f(23),
            elevator: f(24),
            elevator_trim_tab: f(25),
            left_flap: f(26),
            right_flap: f(26),
            left_aileron: f(27),
            right_aileron: f(28),
            rudder: f(29),
            nose_wheel: f(29),
            speedbrake: f(30),
            visibility_m: 25_000.0,
            cur_time_s: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs() as u32),
            ..NetFdm::default()
        };
        p.num_engines = self.engines.len() as u32;
        for (e, (running, rpm)) in p.engines.iter_mut().zip(&self.engines) {
            e.state = if g(running.as_str()) != 0.0 { 2 } else { 0 };
            e.rpm = rpm.as_deref().map_or(0.0, g) as f32;
        }
        p.num_tanks = self.tanks.len() as u32;
        for (q, n) in p.fuel_quantity.iter_mut().zip(&self.tanks) {
            // Avgas, about 6 lb per US gallon.
            *q = (g(n.as_str()) / 6.0) as f32;
        }
        p.num_wheels = self.wheels.len() as u32;
        for (w, (wow, pos, comp)) in p.wheels.iter_mut().zip(&self.wheels) {
            w.wow = u32::from(g(wow.as_str()) != 0.0);
            w.pos = g(pos.as_str()) as f32;
            w.compression = g(comp.as_str()) as f32;
        }
        p
    }
}

/// What the sender did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VisualStats {
    /// Datagrams sent, packets.
    pub sent: u64,
    /// Sends that failed (nobody listening, a full buffer), packets.
    pub failed: u64,
}

/// A non-blocking UDP socket towards `to`, bound to an ephemeral local port.
pub fn open_socket(to: SocketAddr) -> Result<UdpSocket, VisualError> {
    let local: SocketAddr = if to.is_ipv4() {
        "0.0.0.0:0".parse().expect("a valid address")
    } else {
        "[::]:0".parse().expect("a valid address")
    };
    let s = UdpSocket::bind(local)?;
    s.set_nonblocking(true)?;
    Ok(s)
}

/// Sends the newest packet of `slot` to `to` at `rate_hz` of wall time until
/// `stop` is set (on an absolute schedule; after a stall it picks the
/// schedule up again instead of sending a burst).
pub fn run_sender(
    socket: &UdpSocket,
    to: SocketAddr,
    slot: &VisualSlot,
    stop: &AtomicBool,
    rate_hz: f64,
) -> VisualStats {
    let period = 1.0 / rate_hz;
    let start = Instant::now();
    let mut stats = VisualStats::default();
    let mut k: u64 = 0;
    while !stop.load(Ordering::Relaxed) {
        let due = start + Duration::from_secs_f64(k as f64 * period);
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
        if let Some(p) = slot.latest() {
            match socket.send_to(&p.encode(), to) {
                Ok(_) => stats.sent += 1,
                Err(_) => stats.failed += 1,
            }
        }
        let behind = (start.elapsed().as_secs_f64() / period).floor() as u64;
        k = (k + 1).max(behind);
    }
    stats
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visual_values_parse_or_are_refused_by_name() {
        assert_eq!(
            parse_visual("fgfs").unwrap(),
            "127.0.0.1:5500".parse().unwrap()
        );
        assert_eq!(
            parse_visual("fgfs:127.0.0.1:5600").unwrap(),
            "127.0.0.1:5600".parse().unwrap()
        );
        for bad in ["xplane", "fgfs:", "fgfs:5500", "fgfs5500"] {
            let e = parse_visual(bad).unwrap_err().to_string();
            assert!(e.contains("fgfs:HOST:PORT"), "{bad}: {e}");
        }
        let e = parse_visual("fgfs:127.0.0.1:notaport")
            .unwrap_err()
            .to_string();
        assert!(e.contains("does not resolve"), "{e}");
    }

    #[test]
    fn the_sender_sends_the_newest_packet_and_a_missing_display_costs_nothing() {
        let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
        rx.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let to = rx.local_addr().unwrap();
        let slot = VisualSlot::default();
        slot.put(NetFdm {
            phi_rad: 0.25,
            ..NetFdm::default()
        });
        let stop = AtomicBool::new(false);
        let socket = open_socket(to).unwrap();
        let mut buf = [0u8; 1024];
        std::thread::scope(|s| {
            let h = s.spawn(|| run_sender(&socket, to, &slot, &stop, 200.0));
            let n = rx.recv(&mut buf).unwrap();
            let p = NetFdm::decode(&buf[..n]).unwrap();
            assert_eq!(p.phi_rad, 0.25);
            slot.put(NetFdm {
                phi_rad: -0.5,
                ..NetFdm::default()
            });
            // The newest value arrives within a few periods.
            let mut seen = false;
            for _ in 0..200 {
                let n = rx.recv(&mut buf).unwrap();
                if NetFdm::decode(&buf[..n]).unwrap().phi_rad == -0.5 {
                    seen = true;
                    break;
                }
            }
            assert!(seen);
            stop.store(true, Ordering::Relaxed);
            let stats = h.join().unwrap();
            assert!(stats.sent >= 2, "{stats:?}");
        });
        // Nobody listening: sends fail or vanish, and the sender still
        // stops when told.
        drop(rx);
        let stop = AtomicBool::new(false);
        std::thread::scope(|s| {
            let h = s.spawn(|| run_sender(&socket, to, &slot, &stop, 200.0));
            std::thread::sleep(Duration::from_millis(50));
            stop.store(true, Ordering::Relaxed);
            let stats = h.join().unwrap();
            assert!(stats.sent + stats.failed >= 1, "{stats:?}");
        });
    }
}
