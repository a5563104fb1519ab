//! One vehicle sample: the aircraft's state after one JSBSim step, in SI
//! units. Pure data (no JSBSim), shared by the FDM wrapper, the trace
//! reader and writer, and the fuzz target (which includes this file by path).

/// The state of the aircraft after one JSBSim step, in SI units.
///
/// Vectors are in JSBSim's **body axes** (x forward, y right, z down); the
/// cueing converts them to the platform frame once, at its boundary
/// (`cueing::frames`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleSample {
    /// Simulation time, s.
    pub t_s: f64,
    /// Specific force at the pilot's eye point, body axes, m/s² (gravity
    /// excluded from the forces: about `[0, 0, −9.81]` at rest).
    pub specific_force_body: [f64; 3],
    /// Body angular rates `p, q, r`, rad/s.
    pub body_rates: [f64; 3],
    /// Body angular accelerations `ṗ, q̇, ṙ`, rad/s².
    pub body_accel: [f64; 3],
    /// Euler angles `φ` (roll), `θ` (pitch), `ψ` (heading), rad.
    pub euler: [f64; 3],
    /// Calibrated airspeed, m/s.
    pub vc_mps: f64,
    /// Altitude above ground level, m.
    pub h_agl_m: f64,
    /// Whether any landing gear carries weight.
    pub weight_on_wheels: bool,
    /// Flight segment: the script's `bridge/segment` property (0 when the
    /// script declares none).
    pub segment: u32,
}

impl VehicleSample {
    /// Whether every number in the sample is finite.
    pub fn is_finite(&self) -> bool {
        let v = [self.t_s, self.vc_mps, self.h_agl_m];
        v.iter()
            .chain(&self.specific_force_body)
            .chain(&self.body_rates)
            .chain(&self.body_accel)
            .chain(&self.euler)
            .all(|x| x.is_finite())
    }
}
