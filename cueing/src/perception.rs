//! Vestibular perception models and the seat's motion at the pilot's head
//! (`docs/design.md` §7).
//!
//! * [`CanalFilter`]: one semicircular canal, angular velocity in, perceived
//!   angular velocity out:
//!   `ω̂/ω = τa·τL·s² / ((1 + τa·s)(1 + τL·s)(1 + τS·s))`.
//! * [`OtolithFilter`]: one otolith axis, specific force in, perceived
//!   specific force out: `f̂/f = K·(1 + τa·s) / ((1 + τL·s)(1 + τS·s))`.
//! * [`PerceptionThresholds`]: the dead-zones applied to perceived errors.
//! * [`head_motion`]: the specific force and angular velocity a rider's head
//!   feels on the seat, from the sent pose history.
//!
//! Both filters have a mid-band gain of about 1 (canals: exactly 1 between
//! `1/τL` and `1/τS`; otoliths `K·τa/τL ≈ 0.99`), so their outputs are in the
//! units of their inputs and the thresholds apply to them directly.
//!
//! Each filter is the bilinear (Tustin) transform `s = (2/T)·(1 − z⁻¹)/(1 + z⁻¹)`
//! of its continuous transfer function, in transposed direct form II. The
//! transform keeps the DC gain exactly and maps the frequency `ω` of the
//! discrete filter to `(2/T)·tan(ωT/2)` of the prototype (0.08 % at
//! `ωT = 0.1`). `step` allocates nothing; [`CanalFilter::start`] and
//! [`OtolithFilter::start`] put the state in the steady state of a constant
//! input, so a flight starts without a transient.

use crate::frames::{EulerPose, Vec3, G0};
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a perception filter could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum PerceptionError {
    /// The sampling period is not a finite positive number of seconds.
    #[error("sampling period must be finite and > 0 s, got {0}")]
    Period(f64),
    /// A time constant is not a finite positive number of seconds.
    #[error("time constant `{name}` must be finite and > 0 s, got {value}")]
    TimeConstant {
        /// The parameter's name.
        name: &'static str,
        /// Its value, s.
        value: f64,
    },
    /// A threshold is not finite and > 0 (rad/s or m/s²).
    #[error("perception threshold must be finite and > 0, got {0}")]
    Threshold(f64),
    /// The otolith gain is not finite and > 0.
    #[error("otolith gain must be finite and > 0, got {0}")]
    Gain(f64),
}

/// Semicircular-canal model parameters (Reid & Nahon 1985).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CanalParams {
    /// Long (cupula) time constant per axis, s: roll (x), pitch (y), yaw (z).
    pub tau_l_s: [f64; 3],
    /// Short time constant, s (all axes).
    pub tau_s_s: f64,
    /// Adaptation time constant, s (all axes).
    pub tau_a_s: f64,
}

impl Default for CanalParams {
    fn default() -> Self {
        Self {
            tau_l_s: [6.1, 5.3, 10.2],
            tau_s_s: 0.1,
            tau_a_s: 30.0,
        }
    }
}

impl CanalParams {
    /// The continuous transfer function of the canal on `axis` (0 roll,
    /// 1 pitch, 2 yaw), perceived over actual angular velocity.
    pub fn transfer_function(&self, axis: usize) -> TransferFunction {
        let (ta, tl, ts) = (self.tau_a_s, self.tau_l_s[axis], self.tau_s_s);
        // (1 + ta s)(1 + tl s)(1 + ts s) in ascending powers of s.
        let den = [1.0, ta + tl + ts, ta * tl + ta * ts + tl * ts, ta * tl * ts];
        TransferFunction {
            num: [0.0, 0.0, ta * tl, 0.0],
            den,
        }
    }

    fn check(&self) -> Result<(), PerceptionError> {
        let names = ["canal.tau_l_s[0]", "canal.tau_l_s[1]", "canal.tau_l_s[2]"];
        for (name, v) in names.into_iter().zip(self.tau_l_s) {
            positive(name, v)?;
        }
        positive("canal.tau_s_s", self.tau_s_s)?;
        positive("canal.tau_a_s", self.tau_a_s)
    }
}

/// Otolith model parameters (Young & Meiry 1968), the same on every axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OtolithParams {
    /// Gain `K` (dimensionless).
    pub gain: f64,
    /// Lead (rate-sensitivity) time constant `τa`, s.
    pub tau_a_s: f64,
    /// Long time constant `τL`, s.
    pub tau_l_s: f64,
    /// Short time constant `τS`, s.
    pub tau_s_s: f64,
}

impl Default for OtolithParams {
    fn default() -> Self {
        Self {
            gain: 0.4,
            tau_a_s: 13.2,
            tau_l_s: 5.33,
            tau_s_s: 0.66,
        }
    }
}

impl OtolithParams {
    /// The continuous transfer function, perceived over actual specific force.
    pub fn transfer_function(&self) -> TransferFunction {
        let (k, ta, tl, ts) = (self.gain, self.tau_a_s, self.tau_l_s, self.tau_s_s);
        TransferFunction {
            num: [k, k * ta, 0.0, 0.0],
            den: [1.0, tl + ts, tl * ts, 0.0],
        }
    }

    fn check(&self) -> Result<(), PerceptionError> {
        if !(self.gain.is_finite() && self.gain > 0.0) {
            return Err(PerceptionError::Gain(self.gain));
        }
        positive("otolith.tau_a_s", self.tau_a_s)?;
        positive("otolith.tau_l_s", self.tau_l_s)?;
        positive("otolith.tau_s_s", self.tau_s_s)
    }
}

/// Perception thresholds, applied as a dead-zone to perceived errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionThresholds {
    /// Angular velocity per axis, rad/s: roll (x) 2.04°/s, pitch (y)
    /// 2.07°/s, yaw (z) 1.5°/s (Benson, Hutt & Brown 1989).
    pub angular_velocity_rad_s: [f64; 3],
    /// Specific force per axis, m/s²: 0.17 (x, y), 0.28 (z).
    pub specific_force_mps2: [f64; 3],
}

impl Default for PerceptionThresholds {
    fn default() -> Self {
        Self {
            angular_velocity_rad_s: [
                2.04f64.to_radians(),
                2.07f64.to_radians(),
                1.5f64.to_radians(),
            ],
            specific_force_mps2: [0.17, 0.17, 0.28],
        }
    }
}

/// All the perception-model parameters: canals, otoliths and thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionParams {
    /// The semicircular canals.
    pub canal: CanalParams,
    /// The otoliths.
    pub otolith: OtolithParams,
    /// The thresholds.
    pub thresholds: PerceptionThresholds,
}

impl PerceptionParams {
    /// Checks every time constant, the gain and the thresholds (finite, > 0).
    pub fn check(&self) -> Result<(), PerceptionError> {
        self.canal.check()?;
        self.otolith.check()?;
        let t = &self.thresholds;
        for v in t
            .angular_velocity_rad_s
            .iter()
            .chain(&t.specific_force_mps2)
        {
            if !(v.is_finite() && *v > 0.0) {
                return Err(PerceptionError::Threshold(*v));
            }
        }
        Ok(())
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), PerceptionError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PerceptionError::TimeConstant { name, value })
    }
}

/// A continuous transfer function `num(s)/den(s)` of degree at most 3, both
/// polynomials in ascending powers of `s` (`num[0] + num[1]·s + …`); the
/// coefficients of `sⁱ` have the unit sⁱ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferFunction {
    /// Numerator coefficients, ascending powers of `s`.
    pub num: [f64; 4],
    /// Denominator coefficients, ascending powers of `s` (`den[0] = 1`).
    pub den: [f64; 4],
}

impl TransferFunction {
    /// The value at the complex frequency `s` (rad/s).
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let poly = |c: &[f64; 4]| {
            c.iter()
                .rev()
                .fold(Complex::new(0.0, 0.0), |acc, &ci| acc * s + ci)
        };
        poly(&self.num) / poly(&self.den)
    }

    /// Gain (dimensionless ratio) and phase (rad) at the angular frequency
    /// `omega` (rad/s).
    pub fn response(&self, omega: f64) -> (f64, f64) {
        let h = self.eval(Complex::new(0.0, omega));
        (h.norm(), h.arg())
    }

    /// The DC gain `num(0)/den(0)`.
    pub fn dc_gain(&self) -> f64 {
        self.num[0] / self.den[0]
    }
}

/// A third-order discrete filter (bilinear transform of a
/// [`TransferFunction`]) in transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tustin3 {
    b: [f64; 4],
    a: [f64; 4],
    s: [f64; 3],
}

/// Coefficients of `(1 − x)^i·(1 + x)^(n − i)` in ascending powers of `x`
/// (`i ≤ n ≤ 3`).
fn binomial_product(i: usize, n: usize) -> [f64; 4] {
    let mut p = [1.0, 0.0, 0.0, 0.0];
    for j in 0..n {
        let sign = if j < i { -1.0 } else { 1.0 };
        // Multiply p by (1 + sign·x).
        for k in (1..4).rev() {
            p[k] += sign * p[k - 1];
        }
    }
    p
}

impl Tustin3 {
    fn new(tf: &TransferFunction, period: f64) -> Result<Self, PerceptionError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(PerceptionError::Period(period));
        }
        let k = 2.0 / period;
        // The transform of a degree-n function has degree n (a higher n
        // would add a cancelled pole at z = −1).
        let n = (0..4).rev().find(|&i| tf.den[i] != 0.0).unwrap_or(0);
        let mut b = [0.0; 4];
        let mut a = [0.0; 4];
        let mut ki = 1.0;
        for i in 0..=n {
            let p = binomial_product(i, n);
            for j in 0..4 {
                b[j] += tf.num[i] * ki * p[j];
                a[j] += tf.den[i] * ki * p[j];
            }
            ki *= k;
        }
        let a0 = a[0];
        for j in 0..4 {
            b[j] /= a0;
            a[j] /= a0;
        }
        Ok(Self { b, a, s: [0.0; 3] })
    }

    #[inline]
    fn step(&mut self, u: f64) -> f64 {
        let y = self.b[0] * u + self.s[0];
        self.s[0] = self.b[1] * u - self.a[1] * y + self.s[1];
        self.s[1] = self.b[2] * u - self.a[2] * y + self.s[2];
        self.s[2] = self.b[3] * u - self.a[3] * y;
        y
    }

    fn dc_gain(&self) -> f64 {
        self.b.iter().sum::<f64>() / self.a.iter().sum::<f64>()
    }

    /// The steady state of a constant input `u`.
    fn start(&mut self, u: f64) {
        let y = self.dc_gain() * u;
        self.s[2] = self.b[3] * u - self.a[3] * y;
        self.s[1] = self.b[2] * u - self.a[2] * y + self.s[2];
        self.s[0] = self.b[1] * u - self.a[1] * y + self.s[1];
    }
}

/// One semicircular canal: angular velocity (rad/s) in, perceived angular
/// velocity (rad/s) out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanalFilter {
    f: Tustin3,
}

impl CanalFilter {
    /// The canal on `axis` (0 roll, 1 pitch, 2 yaw) sampled every `period` s.
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn new(params: &CanalParams, axis: usize, period: f64) -> Result<Self, PerceptionError> {
        params.check()?;
        Ok(Self {
            f: Tustin3::new(&params.transfer_function(axis), period)?,
        })
    }

    /// Resets to the steady state of a constant input `x` (rad/s): the canal
    /// perceives no rotation.
    pub fn start(&mut self, x: f64) {
        self.f.start(x);
    }

    /// One sample: actual angular velocity `x` (rad/s) in, perceived out.
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        self.f.step(x)
    }
}

/// One otolith axis: specific force (m/s²) in, perceived specific force
/// (m/s²) out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OtolithFilter {
    f: Tustin3,
}

impl OtolithFilter {
    /// An otolith axis sampled every `period` s.
    pub fn new(params: &OtolithParams, period: f64) -> Result<Self, PerceptionError> {
        params.check()?;
        Ok(Self {
            f: Tustin3::new(&params.transfer_function(), period)?,
        })
    }

    /// Resets to the steady state of a constant input `x` (m/s²): output
    /// `K·x`.
    pub fn start(&mut self, x: f64) {
        self.f.start(x);
    }

    /// One sample: actual specific force `x` (m/s²) in, perceived out.
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        self.f.step(x)
    }
}

/// What one rider perceives at one instant (cockpit frame: x fwd, y left,
/// z up).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Perceived {
    /// Perceived specific force, m/s².
    pub specific_force: Vec3,
    /// Perceived angular velocity (roll, pitch, yaw about x, y, z), rad/s.
    pub angular_velocity: Vec3,
}

/// The whole vestibular model of one rider: three otolith axes and three
/// canals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vestibular {
    otolith: [OtolithFilter; 3],
    canal: [CanalFilter; 3],
    started: bool,
}

impl Vestibular {
    /// The model sampled every `period` s; it starts in the steady state of
    /// its first sample.
    pub fn new(params: &PerceptionParams, period: f64) -> Result<Self, PerceptionError> {
        params.check()?;
        let o = OtolithFilter::new(&params.otolith, period)?;
        Ok(Self {
            otolith: [o; 3],
            canal: [
                CanalFilter::new(&params.canal, 0, period)?,
                CanalFilter::new(&params.canal, 1, period)?,
                CanalFilter::new(&params.canal, 2, period)?,
            ],
            started: false,
        })
    }

    /// One sample of specific force (m/s²) and angular velocity (rad/s), both
    /// in the cockpit frame, to what is perceived.
    pub fn step(&mut self, specific_force: &Vec3, angular_velocity: &Vec3) -> Perceived {
        if !self.started {
            for i in 0..3 {
                self.otolith[i].start(specific_force[i]);
                self.canal[i].start(angular_velocity[i]);
            }
            self.started = true;
        }
        let mut p = Perceived::default();
        for i in 0..3 {
            p.specific_force[i] = self.otolith[i].step(specific_force[i]);
            p.angular_velocity[i] = self.canal[i].step(angular_velocity[i]);
        }
        p
    }
}

/// The dead-zone `sign(e)·max(|e| − thr, 0)` (units of `e`).
#[inline]
pub fn dead_zone(e: f64, thr: f64) -> f64 {
    e.signum() * (e.abs() - thr).max(0.0)
}

/// The seat's motion at the rider's head (see [`head_motion`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadMotion {
    /// Specific force at the head in the cockpit frame (x fwd, y left, z up
    /// of the tilted seat), m/s²: `Rᵀ·(p̈ + [0, 0, g])`.
    pub specific_force: Vec3,
    /// Cockpit angular velocity in the cockpit frame (roll, pitch, yaw rates
    /// about x, y, z), rad/s.
    pub angular_velocity: Vec3,
    /// Cockpit angular acceleration in the cockpit frame, rad/s².
    pub angular_acceleration: Vec3,
}

impl HeadMotion {
    /// The still seat: level, at rest, `[0, 0, g]` of specific force.
    pub const STILL: HeadMotion = HeadMotion {
        specific_force: Vec3::new(0.0, 0.0, G0),
        angular_velocity: Vec3::new(0.0, 0.0, 0.0),
        angular_acceleration: Vec3::new(0.0, 0.0, 0.0),
    };
}

/// The head's motion from the sent pose history: `pose` (θ_k), `prev`
/// (θ_(k−1)), `prev2` (θ_(k−2)), the control period `period` (s) and the
/// head heights above the pitch axis `l_pitch` and above the roll axis
/// `l_roll` (m).
///
/// The Euler rates and accelerations are the backward differences
/// `θ̇ = (θ_k − θ_(k−1))/T` and `θ̈ = (θ_k − 2θ_(k−1) + θ_(k−2))/T²` (those of
/// the onset metric and of the limiters), the angles `θ_k`; with them
/// [`head_motion_from_rates`] is exact.
pub fn head_motion(
    pose: &EulerPose,
    prev: &EulerPose,
    prev2: &EulerPose,
    period: f64,
    l_pitch: f64,
    l_roll: f64,
) -> HeadMotion {
    let d = |a: f64, b: f64| (a - b) / period;
    let dd = |a: f64, b: f64, c: f64| (a - 2.0 * b + c) / (period * period);
    let rate = EulerPose::new(
        d(pose.yaw, prev.yaw),
        d(pose.pitch, prev.pitch),
        d(pose.roll, prev.roll),
    );
    let acc = EulerPose::new(
        dd(pose.yaw, prev.yaw, prev2.yaw),
        dd(pose.pitch, prev.pitch, prev2.pitch),
        dd(pose.roll, prev.roll, prev2.roll),
    );
    head_motion_from_rates(pose, &rate, &acc, l_pitch, l_roll)
}

/// The head's motion at `pose` with Euler rates `rate` (rad/s) and Euler
/// accelerations `acc` (rad/s²), head heights `l_pitch`, `l_roll` (m).
///
/// The geometry (`docs/design.md` §7): yaw α turns the turntable about the
/// vertical through the pivot; pitch β turns about the pivot's y axis; the
/// roll axis is carried by pitch, `l_pitch − l_roll` above the pivot along
/// the pitched z axis; the head is `l_roll` above the roll axis. So the head
/// is at
///
/// ```text
/// p = Rz(α)·Ry(β)·([0, 0, l_pitch − l_roll] + Rx(γ)·[0, 0, l_roll])
/// ```
///
/// (`R·[0, 0, ℓ]` when both heights are `ℓ`). Its acceleration is that of a
/// point fixed in the pitch frame `Q = Rz·Ry` plus one fixed in the cockpit
/// frame `R = Q·Rx`, each `Ω̇ × r + Ω × (Ω × r)` in its own frame, with the
/// frame angular velocities
///
/// ```text
/// Ω_Q = [−α̇·sin β, β̇, α̇·cos β]
/// ω   = [γ̇ − α̇·sin β,  β̇·cos γ + α̇·cos β·sin γ,  −β̇·sin γ + α̇·cos β·cos γ]
/// ```
///
/// and their time derivatives. The specific force is
/// `Rᵀ·(p̈ + [0, 0, g])`: gravity through the tilt, the tangential `ℓ·θ̈`,
/// the centripetal `ℓ·θ̇²` and the turntable's terms, exactly.
pub fn head_motion_from_rates(
    pose: &EulerPose,
    rate: &EulerPose,
    acc: &EulerPose,
    l_pitch: f64,
    l_roll: f64,
) -> HeadMotion {
    let (sb, cb) = pose.pitch.sin_cos();
    let (sg, cg) = pose.roll.sin_cos();
    let (da, db, dg) = (rate.yaw, rate.pitch, rate.roll);
    let (dda, ddb, ddg) = (acc.yaw, acc.pitch, acc.roll);

    // Pitch frame Q = Rz·Ry: angular velocity and acceleration in Q's axes.
    let wq = Vec3::new(-da * sb, db, da * cb);
    let wq_dot = Vec3::new(-dda * sb - da * db * cb, ddb, dda * cb - da * db * sb);
    // Cockpit frame R = Q·Rx.
    let w = Vec3::new(
        dg - da * sb,
        db * cg + da * cb * sg,
        -db * sg + da * cb * cg,
    );
    let w_dot = Vec3::new(
        ddg - dda * sb - da * db * cb,
        ddb * cg - db * dg * sg + dda * cb * sg - da * db * sb * sg + da * dg * cb * cg,
        -ddb * sg - db * dg * cg + dda * cb * cg - da * db * sb * cg - da * dg * cb * sg,
    );

    let rigid = |om: &Vec3, om_dot: &Vec3, r: &Vec3| om_dot.cross(r) + om.cross(&om.cross(r));
    // The roll axis' point, fixed in Q, and the head relative to it, fixed in R.
    let r_q = Vec3::new(0.0, 0.0, l_pitch - l_roll);
    let r_h = Vec3::new(0.0, 0.0, l_roll);
    let a_q = rigid(&wq, &wq_dot, &r_q); // in Q's axes
    let a_h = rigid(&w, &w_dot, &r_h); // in R's axes
                                       // Rᵀ·Q = Rxᵀ maps Q's axes into the cockpit's.
    let rx_t = |v: Vec3| Vec3::new(v.x, cg * v.y + sg * v.z, -sg * v.y + cg * v.z);
    // Rᵀ·[0, 0, g] is g times the third row of R.
    let gravity = Vec3::new(-G0 * sb, G0 * cb * sg, G0 * cb * cg);
    HeadMotion {
        specific_force: rx_t(a_q) + a_h + gravity,
        angular_velocity: w,
        angular_acceleration: w_dot,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::rotation_zyx;
    use std::f64::consts::PI;

    /// Steady-state gain and phase of a discrete filter driven by
    /// `sin(ω t)`, by projection on sin and cos over whole periods after the
    /// transient has died out.
    fn measured_response(mut step: impl FnMut(f64) -> f64, omega: f64, t: f64) -> (f64, f64) {
        let cycle = 2.0 * PI / omega;
        // Settle for 400 s (over 10 × the slowest time constant), then
        // measure over a whole number of cycles.
        let settle = (400.0 / t) as usize;
        let cycles = (40.0 / cycle).ceil().max(4.0);
        let n = (cycles * cycle / t).round() as usize;
        for k in 0..settle {
            step((omega * k as f64 * t).sin());
        }
        let (mut si, mut co) = (0.0, 0.0);
        for k in settle..settle + n {
            let ph = omega * k as f64 * t;
            let y = step(ph.sin());
            si += y * ph.sin();
            co += y * ph.cos();
        }
        let (si, co) = (2.0 * si / n as f64, 2.0 * co / n as f64);
        // y = A·sin(ωt + φ) = A cos φ sin ωt + A sin φ cos ωt.
        (si.hypot(co), co.atan2(si))
    }

    fn wrap(a: f64) -> f64 {
        (a + PI).rem_euclid(2.0 * PI) - PI
    }

    #[test]
    fn canal_matches_analytic_response() {
        let p = CanalParams::default();
        let t = 0.01;
        for axis in 0..3 {
            let tf = p.transfer_function(axis);
            for omega in [0.05, 0.3, 1.0, 3.0, 10.0] {
                let mut f = CanalFilter::new(&p, axis, t).unwrap();
                let (g, ph) = measured_response(|x| f.step(x), omega, t);
                // The analytic response, computed independently from the
                // factored form.
                let s = Complex::new(0.0, omega);
                let (ta, tl, ts) = (p.tau_a_s, p.tau_l_s[axis], p.tau_s_s);
                let h = s * s * ta * tl / ((s * ta + 1.0) * (s * tl + 1.0) * (s * ts + 1.0));
                assert!(
                    (g - h.norm()).abs() < 2e-3 * h.norm() + 1e-4,
                    "axis {axis} ω {omega}: gain {g} vs {}",
                    h.norm()
                );
                assert!(
                    wrap(ph - h.arg()).abs() < 3e-3,
                    "axis {axis} ω {omega}: phase {ph} vs {}",
                    h.arg()
                );
                let (g_tf, ph_tf) = tf.response(omega);
                assert!((g_tf - h.norm()).abs() < 1e-12 && wrap(ph_tf - h.arg()).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn otolith_matches_analytic_response() {
        let p = OtolithParams::default();
        let t = 0.01;
        for omega in [0.02, 0.2, 1.0, 3.0, 10.0] {
            let mut f = OtolithFilter::new(&p, t).unwrap();
            let (g, ph) = measured_response(|x| f.step(x), omega, t);
            let s = Complex::new(0.0, omega);
            let h =
                (s * p.tau_a_s + 1.0) * p.gain / ((s * p.tau_l_s + 1.0) * (s * p.tau_s_s + 1.0));
            assert!(
                (g - h.norm()).abs() < 2e-3 * h.norm(),
                "ω {omega}: gain {g} vs {}",
                h.norm()
            );
            assert!(
                wrap(ph - h.arg()).abs() < 3e-3,
                "ω {omega}: phase {ph} vs {}",
                h.arg()
            );
        }
    }

    #[test]
    fn dc_gains() {
        let t = 0.005;
        let mut o = OtolithFilter::new(&OtolithParams::default(), t).unwrap();
        let mut c = CanalFilter::new(&CanalParams::default(), 2, t).unwrap();
        // From rest, a constant input for 400 s (30 × the slowest otolith
        // constant, 13 × the canal adaptation).
        let (mut yo, mut yc) = (0.0, 0.0);
        for _ in 0..(400.0 / t) as usize {
            yo = o.step(2.0);
            yc = c.step(0.5);
        }
        assert!((yo - 0.8).abs() < 1e-6, "otolith DC {yo}");
        assert!(yc.abs() < 1e-4, "canal DC {yc}");
        assert_eq!(OtolithParams::default().transfer_function().dc_gain(), 0.4);
        assert_eq!(CanalParams::default().transfer_function(0).dc_gain(), 0.0);
    }

    #[test]
    fn start_is_the_steady_state() {
        let mut o = OtolithFilter::new(&OtolithParams::default(), 0.01).unwrap();
        o.start(9.80665);
        for _ in 0..1000 {
            let y = o.step(9.80665);
            // Rounding in the slow poles' coefficients leaves ~1e-11.
            assert!((y - 0.4 * 9.80665).abs() < 1e-9, "{y}");
        }
        let mut c = CanalFilter::new(&CanalParams::default(), 0, 0.01).unwrap();
        c.start(0.3);
        for _ in 0..1000 {
            assert!(c.step(0.3).abs() < 1e-9);
        }
    }

    /// Closed-form unit-step response of the canal by partial fractions:
    /// `H(s)/s = ta·tl·s / ((1+ta s)(1+tl s)(1+ts s))`, poles `−1/τ_i`, so
    /// `y(t) = Σ_i c_i e^(−t/τ_i)` with
    /// `c_i = ta·tl·(−1/τ_i) / (τ_i·Π_(j≠i)(1 − τ_j/τ_i))`.
    fn canal_step_closed_form(ta: f64, tl: f64, ts: f64, t: f64) -> f64 {
        let taus = [ta, tl, ts];
        let mut y = 0.0;
        for i in 0..3 {
            let ti = taus[i];
            let mut den = ti;
            for (j, tj) in taus.iter().enumerate() {
                if j != i {
                    den *= 1.0 - tj / ti;
                }
            }
            y += ta * tl * (-1.0 / ti) / den * (-t / ti).exp();
        }
        y
    }

    /// Closed-form unit-step response of the otolith by partial fractions
    /// of `K(1+ta s)/(s(1+tl s)(1+ts s))`: `y(t) = K + r_L·e^(−t/tl) +
    /// r_S·e^(−t/ts)`, the residue at `−1/τ_i` being
    /// `K(1 − ta/τ_i) / (−(1 − τ_j/τ_i))`.
    fn otolith_step_closed_form(k: f64, ta: f64, tl: f64, ts: f64, t: f64) -> f64 {
        let r_l = k * (1.0 - ta / tl) / (-(1.0 - ts / tl));
        let r_s = k * (1.0 - ta / ts) / (-(1.0 - tl / ts));
        k + r_l * (-t / tl).exp() + r_s * (-t / ts).exp()
    }

    #[test]
    fn step_responses_match_partial_fractions() {
        let t = 0.001;
        let cp = CanalParams::default();
        let mut c = CanalFilter::new(&cp, 1, t).unwrap();
        let op = OtolithParams::default();
        let mut o = OtolithFilter::new(&op, t).unwrap();
        // The bilinear transform integrates by trapezoids, so it sees the
        // step as a ramp over the sample before it: its response is the
        // continuous one half a sample earlier, up to O(T²).
        c.step(1.0);
        o.step(1.0);
        let mut worst_c: f64 = 0.0;
        let mut worst_o: f64 = 0.0;
        for k in 1..60_000 {
            let tk = (k as f64 + 0.5) * t;
            let yc = c.step(1.0);
            let yo = o.step(1.0);
            let ec = canal_step_closed_form(cp.tau_a_s, cp.tau_l_s[1], cp.tau_s_s, tk);
            let eo = otolith_step_closed_form(op.gain, op.tau_a_s, op.tau_l_s, op.tau_s_s, tk);
            worst_c = worst_c.max((yc - ec).abs());
            worst_o = worst_o.max((yo - eo).abs());
        }
        // Both responses are of order 1 (the canal's peak ≈ 0.98, the
        // otolith's settles to K), so 3e-5 is a tight bound.
        assert!(worst_c < 3e-5, "canal step error {worst_c}");
        assert!(worst_o < 1e-5, "otolith step error {worst_o}");
        // And the otolith's closed form starts at 0 and ends at K.
        assert!(
            otolith_step_closed_form(op.gain, op.tau_a_s, op.tau_l_s, op.tau_s_s, 0.0).abs()
                < 1e-12
        );
        assert!(canal_step_closed_form(cp.tau_a_s, cp.tau_l_s[1], cp.tau_s_s, 0.0).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let p = CanalParams {
            tau_s_s: 0.0,
            ..Default::default()
        };
        assert!(CanalFilter::new(&p, 0, 0.01).is_err());
        assert!(OtolithFilter::new(&OtolithParams::default(), f64::NAN).is_err());
        let o = OtolithParams {
            gain: -1.0,
            ..Default::default()
        };
        assert_eq!(
            OtolithFilter::new(&o, 0.01),
            Err(PerceptionError::Gain(-1.0))
        );
    }

    #[test]
    fn dead_zone_values() {
        assert_eq!(dead_zone(0.5, 0.2), 0.3);
        assert_eq!(dead_zone(-0.5, 0.2), -0.3);
        assert_eq!(dead_zone(0.1, 0.2), 0.0);
        assert_eq!(dead_zone(-0.1, 0.2), 0.0);
    }

    #[test]
    fn default_thresholds_in_si() {
        let t = PerceptionThresholds::default();
        assert!((t.angular_velocity_rad_s[0] - 2.04 * PI / 180.0).abs() < 1e-15);
        assert!((t.angular_velocity_rad_s[2] - 0.026_179_938_779_914_94).abs() < 1e-15);
        assert_eq!(t.specific_force_mps2, [0.17, 0.17, 0.28]);
    }

    /// The head's position, the oracle: `Rz·Ry·([0,0,lp − lr] + Rx·[0,0,lr])`.
    fn head_position(p: &EulerPose, lp: f64, lr: f64) -> Vec3 {
        let q = rotation_zyx(p.yaw, p.pitch, 0.0);
        let r = rotation_zyx(p.yaw, p.pitch, p.roll);
        q * Vec3::new(0.0, 0.0, lp - lr) + r * Vec3::new(0.0, 0.0, lr)
    }

    fn trajectory(t: f64) -> EulerPose {
        EulerPose::new(
            0.7 * (0.9 * t).sin() + 0.2 * t,
            0.25 * (1.7 * t + 0.3).sin(),
            -0.3 * (1.3 * t).cos() + 0.05,
        )
    }

    #[test]
    fn head_motion_matches_finite_differences_of_position() {
        for (lp, lr) in [(0.9, 0.9), (1.1, 0.7), (0.6, 0.95)] {
            for tk in [0.0, 0.8, 2.3, 5.1] {
                let pose = trajectory(tk);
                // Oracle: central differences of the head position (h small),
                // the cockpit frame's rotation from the pose itself, and the
                // angular velocity from the skew part of Rᵀ·Ṙ.
                let h = 1e-4;
                let p = |t: f64| head_position(&trajectory(t), lp, lr);
                let acc = (p(tk + h) - 2.0 * p(tk) + p(tk - h)) / (h * h);
                let r = pose.rotation();
                let f_oracle = r.transpose() * (acc + Vec3::new(0.0, 0.0, G0));
                let rdot =
                    (trajectory(tk + h).rotation() - trajectory(tk - h).rotation()) / (2.0 * h);
                let wx = r.transpose() * rdot;
                let w_oracle = Vec3::new(wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]);

                // Ours, from the sampled pose history at a small period:
                // backward differences are first order, so the error shrinks
                // with T.
                let t = 1e-4;
                let m = head_motion(
                    &pose,
                    &trajectory(tk - t),
                    &trajectory(tk - 2.0 * t),
                    t,
                    lp,
                    lr,
                );
                let ef = (m.specific_force - f_oracle).norm();
                let ew = (m.angular_velocity - w_oracle).norm();
                assert!(ef < 1e-3, "lp {lp} lr {lr} t {tk}: force error {ef}");
                assert!(ew < 1e-3, "lp {lp} lr {lr} t {tk}: rate error {ew}");
            }
        }
    }

    #[test]
    fn head_motion_from_exact_rates_is_exact() {
        // With the exact Euler rates and accelerations (analytic derivatives
        // of the trajectory), the specific force matches the position's
        // second derivative to the finite-difference oracle's precision.
        let (lp, lr) = (1.0, 0.8);
        let tk = 1.234;
        let h = 1e-3;
        let e = |t: f64| trajectory(t);
        let rate = EulerPose::new(
            (e(tk + h).yaw - e(tk - h).yaw) / (2.0 * h),
            (e(tk + h).pitch - e(tk - h).pitch) / (2.0 * h),
            (e(tk + h).roll - e(tk - h).roll) / (2.0 * h),
        );
        let acc = EulerPose::new(
            (e(tk + h).yaw - 2.0 * e(tk).yaw + e(tk - h).yaw) / (h * h),
            (e(tk + h).pitch - 2.0 * e(tk).pitch + e(tk - h).pitch) / (h * h),
            (e(tk + h).roll - 2.0 * e(tk).roll + e(tk - h).roll) / (h * h),
        );
        let m = head_motion_from_rates(&e(tk), &rate, &acc, lp, lr);
        let p = |t: f64| head_position(&e(t), lp, lr);
        let a = (p(tk + h) - 2.0 * p(tk) + p(tk - h)) / (h * h);
        let f = e(tk).rotation().transpose() * (a + Vec3::new(0.0, 0.0, G0));
        assert!(
            (m.specific_force - f).norm() < 1e-5,
            "{}",
            (m.specific_force - f).norm()
        );
    }

    #[test]
    fn still_and_single_axis_cases() {
        let home = EulerPose::HOME;
        let m = head_motion(&home, &home, &home, 0.01, 0.9, 0.9);
        assert_eq!(m.specific_force, HeadMotion::STILL.specific_force);
        assert_eq!(m.angular_velocity, Vec3::zeros());
        // Pure pitch at rest: gravity through the tilt only.
        let p = EulerPose::new(0.0, 0.1, 0.0);
        let m = head_motion(&p, &p, &p, 0.01, 0.9, 0.9);
        assert!(
            (m.specific_force - Vec3::new(-G0 * 0.1f64.sin(), 0.0, G0 * 0.1f64.cos())).norm()
                < 1e-12
        );
        // A pitch-acceleration step from home: onset ℓ·β̈ forward, pitch rate β̇.
        let (t, l) = (0.01, 0.9);
        let p2 = EulerPose::new(0.0, 1e-6, 0.0);
        let m = head_motion(&p2, &home, &home, t, l, l);
        assert!((m.specific_force.x - (l * 1e-6 / (t * t) - G0 * 1e-6)).abs() < 1e-9);
        assert!((m.angular_velocity.y - 1e-6 / t).abs() < 1e-15);
        // A roll acceleration moves the head to the right (−y).
        let r2 = EulerPose::new(0.0, 0.0, 1e-6);
        let m = head_motion(&r2, &home, &home, t, l, l);
        assert!((m.specific_force.y - (-l * 1e-6 / (t * t) + G0 * 1e-6)).abs() < 1e-9);
    }

    #[test]
    fn vestibular_starts_steady() {
        let mut v = Vestibular::new(&PerceptionParams::default(), 0.01).unwrap();
        let f = Vec3::new(0.5, -0.2, 9.8);
        let w = Vec3::new(0.1, 0.0, -0.2);
        for _ in 0..100 {
            let p = v.step(&f, &w);
            assert!((p.specific_force - 0.4 * f).norm() < 1e-9);
            assert!(p.angular_velocity.norm() < 1e-9);
        }
    }

    #[test]
    fn params_round_trip_and_defaults() {
        let p: PerceptionParams = toml::from_str("[otolith]\ngain = 0.5\n").unwrap();
        assert_eq!(p.otolith.gain, 0.5);
        assert_eq!(p.canal, CanalParams::default());
        let s = serde_json::to_string(&PerceptionParams::default()).unwrap();
        let back: PerceptionParams = serde_json::from_str(&s).unwrap();
        assert_eq!(back, PerceptionParams::default());
    }
}
