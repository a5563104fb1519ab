//! FlightGear's native FDM packet, version 24: the 408-byte, big-endian UDP
//! datagram FlightGear reads with `--native-fdm=socket,in,…` and writes with
//! `--native-fdm=socket,out,…`, and that JSBSim's `FLIGHTGEAR` output sends.
//!
//! The layout (docs/design.md §12): a `u32` version and a `u32` of padding,
//! three `f64` (longitude, latitude in rad, altitude above sea level in m),
//! then 4-byte fields only: position and angle floats, velocities, the
//! pilot's accelerations, engines (4), tanks (4), wheels (3), time and
//! visibility, and ten control-surface positions. Every multi-byte field is
//! big-endian. The offsets below are derived from that order, once, by
//! [`Layout`]; the encoder and the decoder both walk it, so they cannot
//! disagree.
//!
//! Units are the packet's own (a mix of SI, knots and feet); the conversion to
//! the bridge's SI body-axis sample happens in the source that reads it, not
//! here.

/// The packet version this module speaks (`FG_NET_FDM_VERSION`).
pub const VERSION: u32 = 24;
/// The size of one packet, bytes.
pub const PACKET_LEN: usize = 408;
/// Engines the packet has room for.
pub const MAX_ENGINES: usize = 4;
/// Fuel tanks the packet has room for.
pub const MAX_TANKS: usize = 4;
/// Landing-gear wheels the packet has room for.
pub const MAX_WHEELS: usize = 3;

/// One engine's status in the packet.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Engine {
    /// Engine state: 0 off, 1 cranking, 2 running.
    pub state: u32,
    /// Shaft speed, rev/min.
    pub rpm: f32,
    /// Fuel flow, US gallons per hour.
    pub fuel_flow: f32,
    /// Fuel pressure, psi.
    pub fuel_px: f32,
    /// Exhaust gas temperature, °F.
    pub egt: f32,
    /// Cylinder head temperature, °F.
    pub cht: f32,
    /// Manifold pressure, inHg.
    pub mp_osi: f32,
    /// Turbine inlet temperature, °F.
    pub tit: f32,
    /// Oil temperature, °F.
    pub oil_temp: f32,
    /// Oil pressure, psi.
    pub oil_px: f32,
}

/// One landing-gear wheel in the packet.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wheel {
    /// Weight on wheel: 1 when it carries load.
    pub wow: u32,
    /// Gear position, 0 (up) to 1 (down).
    pub pos: f32,
    /// Steering angle, normalised.
    pub steer: f32,
    /// Strut compression, normalised.
    pub compression: f32,
}

/// The decoded contents of one native FDM packet, in the packet's units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NetFdm {
    /// Geodetic longitude, rad.
    pub longitude_rad: f64,
    /// Geodetic latitude, rad.
    pub latitude_rad: f64,
    /// Altitude above sea level, m.
    pub altitude_m: f64,
    /// Altitude above ground level, m.
    pub agl_m: f32,
    /// Roll angle φ, rad.
    pub phi_rad: f32,
    /// Pitch angle θ, rad.
    pub theta_rad: f32,
    /// True heading ψ, rad.
    pub psi_rad: f32,
    /// Angle of attack, rad.
    pub alpha_rad: f32,
    /// Sideslip angle, rad.
    pub beta_rad: f32,
    /// Euler-angle rate φ̇, rad/s (not the body rate p).
    pub phidot_radps: f32,
    /// Euler-angle rate θ̇, rad/s (not the body rate q).
    pub thetadot_radps: f32,
    /// Euler-angle rate ψ̇, rad/s (not the body rate r).
    pub psidot_radps: f32,
    /// Calibrated airspeed, kn.
    pub vcas_kt: f32,
    /// Climb rate, ft/s.
    pub climb_rate_fps: f32,
    /// North velocity, ft/s.
    pub v_north_fps: f32,
    /// East velocity, ft/s.
    pub v_east_fps: f32,
    /// Down velocity, ft/s.
    pub v_down_fps: f32,
    /// Body-axis velocity u, ft/s.
    pub v_body_u_fps: f32,
    /// Body-axis velocity v, ft/s.
    pub v_body_v_fps: f32,
    /// Body-axis velocity w, ft/s.
    pub v_body_w_fps: f32,
    /// Acceleration at the pilot, body x, ft/s² (JSBSim fills in the
    /// specific force: about −32.2 on z at rest).
    pub a_x_pilot_fps2: f32,
    /// Acceleration at the pilot, body y, ft/s².
    pub a_y_pilot_fps2: f32,
    /// Acceleration at the pilot, body z, ft/s².
    pub a_z_pilot_fps2: f32,
    /// Stall warning, 0 to 1.
    pub stall_warning: f32,
    /// Slip-ball deflection, degrees.
    pub slip_deg: f32,
    /// Number of valid engines.
    pub num_engines: u32,
    /// Engines (the first `num_engines` are valid).
    pub engines: [Engine; MAX_ENGINES],
    /// Number of valid fuel tanks.
    pub num_tanks: u32,
    /// Fuel quantity per tank, US gallons.
    pub fuel_quantity: [f32; MAX_TANKS],
    /// Number of valid wheels.
    pub num_wheels: u32,
    /// Wheels (the first `num_wheels` are valid).
    pub wheels: [Wheel; MAX_WHEELS],
    /// The sender's clock, s since the Unix epoch (JSBSim writes its
    /// simulation time, whole seconds, here).
    pub cur_time_s: u32,
    /// Offset added to `cur_time_s`, s.
    pub warp_s: i32,
    /// Visibility, m.
    pub visibility_m: f32,
    /// Elevator position, normalised.
    pub elevator: f32,
    /// Elevator trim tab position, normalised.
    pub elevator_trim_tab: f32,
    /// Left flap position, normalised.
    pub left_flap: f32,
    /// Right flap position, normalised.
    pub right_flap: f32,
    /// Left aileron position, normalised.
    pub left_aileron: f32,
    /// Right aileron position, normalised.
    pub right_aileron: f32,
    /// Rudder position, normalised.
    pub rudder: f32,
    /// Nose-wheel position, normalised.
    pub nose_wheel: f32,
    /// Speed-brake position, normalised.
    pub speedbrake: f32,
    /// Spoiler position, normalised.
    pub spoilers: f32,
}

/// Why a datagram is not a native FDM packet this module can decode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum NetFdmError {
    /// The datagram is not 408 bytes long.
    #[error("a FlightGear native FDM packet is {PACKET_LEN} bytes; this one is {0}")]
    Length(usize),
    /// The version field is not 24.
    #[error("FlightGear native FDM version {0}; version {VERSION} expected")]
    Version(u32),
}

/// Visits every field of a [`NetFdm`] in wire order; the encoder and the
/// decoder are the two implementations.
trait Layout {
    fn u32(&mut self, v: &mut u32);
    fn f32(&mut self, v: &mut f32);
    fn f64(&mut self, v: &mut f64);
    fn i32(&mut self, v: &mut i32) {
        let mut u = *v as u32;
        self.u32(&mut u);
        *v = u as i32;
    }
}

/// Walks the packet's fields in wire order.
fn walk(p: &mut NetFdm, l: &mut impl Layout) {
    let mut version = VERSION;
    let mut padding = 0u32;
    l.u32(&mut version);
    l.u32(&mut padding);
    l.f64(&mut p.longitude_rad);
    l.f64(&mut p.latitude_rad);
    l.f64(&mut p.altitude_m);
    for v in [
        &mut p.agl_m,
        &mut p.phi_rad,
        &mut p.theta_rad,
        &mut p.psi_rad,
        &mut p.alpha_rad,
        &mut p.beta_rad,
        &mut p.phidot_radps,
        &mut p.thetadot_radps,
        &mut p.psidot_radps,
        &mut p.vcas_kt,
        &mut p.climb_rate_fps,
        &mut p.v_north_fps,
        &mut p.v_east_fps,
        &mut p.v_down_fps,
        &mut p.v_body_u_fps,
        &mut p.v_body_v_fps,
        &mut p.v_body_w_fps,
        &mut p.a_x_pilot_fps2,
        &mut p.a_y_pilot_fps2,
        &mut p.a_z_pilot_fps2,
        &mut p.stall_warning,
        &mut p.slip_deg,
    ] {
        l.f32(v);
    }
    l.u32(&mut p.num_engines);
    for e in &mut p.engines {
        l.u32(&mut e.state);
    }
    // Each engine quantity is an array of MAX_ENGINES floats, one after the other.
    let fields: [fn(&mut Engine) -> &mut f32; 9] = [
        |e| &mut e.rpm,
        |e| &mut e.fuel_flow,
        |e| &mut e.fuel_px,
        |e| &mut e.egt,
        |e| &mut e.cht,
        |e| &mut e.mp_osi,
        |e| &mut e.tit,
        |e| &mut e.oil_temp,
        |e| &mut e.oil_px,
    ];
    for field in fields {
        for e in &mut p.engines {
            l.f32(field(e));
        }
    }
    l.u32(&mut p.num_tanks);
    for q in &mut p.fuel_quantity {
        l.f32(q);
    }
    l.u32(&mut p.num_wheels);
    for w in &mut p.wheels {
        l.u32(&mut w.wow);
    }
    let wheel_fields: [fn(&mut Wheel) -> &mut f32; 3] =
        [|w| &mut w.pos, |w| &mut w.steer, |w| &mut w.compression];
    for field in wheel_fields {
        for w in &mut p.wheels {
            l.f32(field(w));
        }
    }
    l.u32(&mut p.cur_time_s);
    l.i32(&mut p.warp_s);
    for v in [
        &mut p.visibility_m,
        &mut p.elevator,
        &mut p.elevator_trim_tab,
        &mut p.left_flap,
        &mut p.right_flap,
        &mut p.left_aileron,
        &mut p.right_aileron,
        &mut p.rudder,
        &mut p.nose_wheel,
        &mut p.speedbrake,
        &mut p.spoilers,
    ] {
        l.f32(v);
    }
}

/// Writes fields big-endian into a packet buffer.
struct Writer<'a> {
    buf: &'a mut [u8; PACKET_LEN],
    at: usize,
}

impl Writer<'_> {
    fn put(&mut self, bytes: &[u8]) {
        self.buf[self.at..self.at + bytes.len()].copy_from_slice(bytes);
        self.at += bytes.len();
    }
}

impl Layout for Writer<'_> {
    fn u32(&mut self, v: &mut u32) {
        self.put(&v.to_be_bytes());
    }
    fn f32(&mut self, v: &mut f32) {
        self.put(&v.to_be_bytes());
    }
    fn f64(&mut self, v: &mut f64) {
        self.put(&v.to_be_bytes());
    }
}

/// Reads fields big-endian from a packet; the length was checked first.
struct Reader<'a> {
    buf: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        out.copy_from_slice(&self.buf[self.at..self.at + N]);
        self.at += N;
        out
    }
}

impl Layout for Reader<'_> {
    fn u32(&mut self, v: &mut u32) {
        *v = u32::from_be_bytes(self.take());
    }
    fn f32(&mut self, v: &mut f32) {
        *v = f32::from_be_bytes(self.take());
    }
    fn f64(&mut self, v: &mut f64) {
        *v = f64::from_be_bytes(self.take());
    }
}

impl NetFdm {
    /// Encodes the packet: version 24, big-endian, 408 bytes.
    pub fn encode(&self) -> [u8; PACKET_LEN] {
        let mut buf = [0u8; PACKET_LEN];
        let mut copy = *self;
        let mut w = Writer {
            buf: &mut buf,
            at: 0,
        };
        walk(&mut copy, &mut w);
        debug_assert_eq!(w.at, PACKET_LEN);
        buf
    }

    /// Decodes one datagram; anything that is not 408 bytes of version 24 is
    /// refused without reading further.
    pub fn decode(bytes: &[u8]) -> Result<Self, NetFdmError> {
        if bytes.len() != PACKET_LEN {
            return Err(NetFdmError::Length(bytes.len()));
        }
        let version = u32::from_be_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
        if version != VERSION {
            return Err(NetFdmError::Version(version));
        }
        let mut p = NetFdm::default();
        let mut r = Reader { buf: bytes, at: 0 };
        walk(&mut p, &mut r);
        debug_assert_eq!(r.at, PACKET_LEN);
        Ok(p)
    }

    /// Body rates `p, q, r` in rad/s from the packet's Euler angles and
    /// Euler-angle rates (the packet carries φ̇, θ̇, ψ̇, not body rates):
    /// `p = φ̇ − ψ̇ sin θ`, `q = θ̇ cos φ + ψ̇ cos θ sin φ`,
    /// `r = −θ̇ sin φ + ψ̇ cos θ cos φ` (docs/design.md §12).
    pub fn body_rates(&self) -> [f64; 3] {
        let (phi, theta) = (f64::from(self.phi_rad), f64::from(self.theta_rad));
        let (dphi, dtheta, dpsi) = (
            f64::from(self.phidot_radps),
            f64::from(self.thetadot_radps),
            f64::from(self.psidot_radps),
        );
        let (sp, cp) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        [
            dphi - dpsi * st,
            dtheta * cp + dpsi * ct * sp,
            -dtheta * sp + dpsi * ct * cp,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A packet with a distinct value in every field.
    fn sample() -> NetFdm {
        let mut p = NetFdm {
            longitude_rad: -2.137,
            latitude_rad: 0.6596,
            altitude_m: 1234.5,
            agl_m: 321.0,
            phi_rad: 0.1,
            theta_rad: -0.05,
            psi_rad: 3.0,
            a_x_pilot_fps2: 1.5,
            a_y_pilot_fps2: -0.25,
            a_z_pilot_fps2: -32.174,
            num_engines: 1,
            num_tanks: 2,
            num_wheels: 3,
            cur_time_s: 42,
            warp_s: -7,
            spoilers: 0.75,
            ..NetFdm::default()
        };
        for (i, e) in p.engines.iter_mut().enumerate() {
            e.state = i as u32;
            e.rpm = 2000.0 + i as f32;
            e.oil_px = 60.0 + i as f32;
        }
        for (i, w) in p.wheels.iter_mut().enumerate() {
            w.wow = (i % 2) as u32;
            w.compression = 0.1 * i as f32;
        }
        p
    }

    #[test]
    fn encodes_408_big_endian_bytes_in_the_documented_order() {
        let p = sample();
        let b = p.encode();
        assert_eq!(b.len(), 408);
        assert_eq!(&b[0..4], &24u32.to_be_bytes());
        assert_eq!(&b[8..16], &(-2.137f64).to_be_bytes());
        assert_eq!(&b[24..32], &1234.5f64.to_be_bytes());
        // agl first float, then phi: offsets 32 and 36.
        assert_eq!(&b[32..36], &321.0f32.to_be_bytes());
        assert_eq!(&b[36..40], &0.1f32.to_be_bytes());
        // A_Z_pilot is the 20th float after the doubles: 32 + 19·4.
        assert_eq!(&b[108..112], &(-32.174f32).to_be_bytes());
        // num_engines follows the 22 floats, then the four engine states.
        assert_eq!(&b[120..124], &1u32.to_be_bytes());
        assert_eq!(&b[124 + 12..128 + 12], &3u32.to_be_bytes());
        // rpm[1] follows the states.
        assert_eq!(&b[144..148], &2001.0f32.to_be_bytes());
        // cur_time and warp sit before the 11 trailing floats.
        assert_eq!(&b[356..360], &42u32.to_be_bytes());
        assert_eq!(&b[360..364], &(-7i32).to_be_bytes());
        assert_eq!(&b[404..408], &0.75f32.to_be_bytes());
    }

    #[test]
    fn decode_inverts_encode() {
        let p = sample();
        assert_eq!(NetFdm::decode(&p.encode()), Ok(p));
    }

    #[test]
    fn refuses_wrong_length_and_version() {
        let b = sample().encode();
        assert_eq!(NetFdm::decode(&b[..407]), Err(NetFdmError::Length(407)));
        let mut v = b;
        v[3] = 23;
        assert_eq!(NetFdm::decode(&v), Err(NetFdmError::Version(23)));
    }

    #[test]
    fn body_rates_from_euler_rates() {
        // Level: Euler rates are body rates.
        let p = NetFdm {
            phidot_radps: 0.1,
            thetadot_radps: 0.2,
            psidot_radps: 0.3,
            ..NetFdm::default()
        };
        let r = p.body_rates();
        for (a, b) in r.iter().zip([0.1, 0.2, 0.3]) {
            assert!((a - b).abs() < 1e-7, "{r:?}");
        }
        // Banked 90° right, a pure heading rate is a body pitch rate.
        let q = NetFdm {
            phi_rad: std::f32::consts::FRAC_PI_2,
            psidot_radps: 0.5,
            ..NetFdm::default()
        };
        let r = q.body_rates();
        assert!(
            r[0].abs() < 1e-7 && (r[1] - 0.5).abs() < 1e-7 && r[2].abs() < 1e-7,
            "{r:?}"
        );
    }
}
