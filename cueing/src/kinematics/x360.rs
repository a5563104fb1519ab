//! X-360: a turntable on the X-2 plate (docs/design.md §4, appendix D).
//!
//! The cockpit orientation is `R(α, β, γ) = R_X2(0, β′, γ′) · Rz(ψ_t)`: the
//! X-2 tilts the plate (base angles β′, γ′) and the turntable turns the
//! cockpit about the plate normal by ψ_t. For a cockpit pose, with
//! `n = R(α,β,γ)·e_z`: `β′ = atan2(n_x, n_z)`, `γ′ = asin(−n_y)`, and
//! `ψ_t = atan2(M[1][0], M[0][0])` with `M = R_X2(0,β′,γ′)ᵀ·R(α,β,γ)`.
//! The turntable angle is unwrapped to lie within π of the cockpit yaw, so a
//! continuous cockpit yaw gives a continuous turntable command.

use super::geometry::{Geometry, GeometryError};
use super::x2::{check_stroke, positions_from_dirs, BaseAngles, X2};
use super::{unwrap_near, KinematicsError, Scalar};
use crate::frames::{rotation_zyx, EulerPose, PoseAngles};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// Motor coordinates of the X-360: the two slider positions and the
/// turntable angle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MotorCommand {
    /// Slider 1 (left) position along its rail from the base origin, m.
    pub p1: f64,
    /// Slider 2 (right) position along its rail from the base origin, m.
    pub p2: f64,
    /// Turntable angle ψ_t about the plate normal, rad (unwrapped, may exceed ±π).
    pub turntable: f64,
}

/// The X-360 platform: X-2 geometry, turntable range and the slider speed
/// limit. It implements [`crate::bounds::Workspace`] (see
/// [`crate::kinematics::workspace`]).
///
/// ```
/// use cueing::kinematics::X360;
/// use cueing::frames::EulerPose;
/// let seat = X360::table1();
/// let pose = EulerPose::from_degrees(30.0, 4.0, -3.0);
/// let m = seat.inverse(&pose).unwrap();
/// let back = seat.forward(&m, None).unwrap();
/// assert!((back.yaw - pose.yaw).abs() < 1e-9);
/// assert!((back.pitch - pose.pitch).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct X360 {
    x2: X2,
    slider_speed: f64,
}

/// Default slider speed limit, m/s. Not given in the dissertation: an
/// assumed value for a 3000 rpm servo on a ball screw of 5 mm lead.
pub const DEFAULT_SLIDER_SPEED: f64 = 0.25;

/// Direction terms `(d_i, z_i)` of the two plate joints for a cockpit pose
/// given by `(sin α, cos α)` and the sines and cosines of β and γ, through
/// the plate normal `n` (no trigonometric calls).
#[inline(always)]
pub(crate) fn cockpit_dirs<T: Scalar>(
    g: &Geometry,
    sa: f64,
    ca: f64,
    sb: T,
    cb: T,
    sg: T,
    cg: T,
) -> ([T; 2], [T; 2]) {
    let (c, s) = (g.cphi, g.sphi);
    let sbcg = sb * cg;
    let nx = sbcg * ca + sg * sa;
    let ny = sbcg * sa - sg * ca;
    let nz = cb * cg;
    let k = (nx * nx + nz * nz).sqrt();
    // R_base e_i = [(c·nz ∓ s·nx·ny)/k, ±s·k, (−c·nx ∓ s·nz·ny)/k]
    let da = nz * (c * c);
    let db = nx * ny * (c * s);
    let ks2 = k * (s * s);
    let za = -(nx * c);
    let zb = nz * ny * s;
    (
        [(da - db) / k + ks2, (da + db) / k + ks2],
        [(za - zb) / k, (za + zb) / k],
    )
}

impl X360 {
    /// An X-360 on `geometry` with the slider speed limit `slider_speed`
    /// (m/s, positive; `f64::INFINITY` for none).
    pub fn new(geometry: Geometry, slider_speed: f64) -> Result<Self, GeometryError> {
        if !(slider_speed > 0.0) {
            return Err(GeometryError::NonPositiveLength {
                field: "slider_speed",
                value: slider_speed,
            });
        }
        Ok(Self {
            x2: X2::new(geometry),
            slider_speed,
        })
    }

    /// Table 1 at φ = 45° with the [`DEFAULT_SLIDER_SPEED`] and an unbounded
    /// turntable.
    pub fn table1() -> Self {
        Self::new(Geometry::table1(), DEFAULT_SLIDER_SPEED).expect("valid defaults")
    }

    /// The X-2 base.
    pub fn x2(&self) -> &X2 {
        &self.x2
    }

    /// The geometry.
    pub fn geometry(&self) -> &Geometry {
        self.x2.geometry()
    }

    /// Slider speed limit, m/s.
    pub fn slider_speed(&self) -> f64 {
        self.slider_speed
    }

    /// Splits a cockpit pose into X-2 base angles and the turntable angle
    /// (rad; unwrapped to within π of `pose.yaw`).
    ///
    /// ```
    /// use cueing::kinematics::X360;
    /// use cueing::frames::EulerPose;
    /// // Facing 90° left, a cockpit pitch is a base roll.
    /// let (base, psi) = X360::split(&EulerPose::from_degrees(90.0, 5.0, 0.0)).unwrap();
    /// assert!(base.pitch.abs() < 1e-12);
    /// assert!((base.roll + 5f64.to_radians()).abs() < 1e-12);
    /// assert!((psi - 90f64.to_radians()).abs() < 1e-12);
    /// ```
    pub fn split(pose: &EulerPose) -> Result<(BaseAngles, f64), KinematicsError> {
        if !pose.is_finite() {
            return Err(KinematicsError::NotFinite);
        }
        let r = pose.rotation();
        let (nx, ny, nz) = (r[(0, 2)], r[(1, 2)], r[(2, 2)]);
        if !(nz > 0.0) {
            return Err(KinematicsError::TiltBeyondRange {
                tilt: nz.clamp(-1.0, 1.0).acos(),
            });
        }
        let k2 = nx * nx + nz * nz;
        let base = BaseAngles::new(nx.atan2(nz), (-ny).atan2(k2.sqrt()));
        // M = R_baseᵀ·R; M00 ∝ col0_base·col0, M10 ∝ col1_base·col0 (common 1/k).
        let (c0x, c0y, c0z) = (r[(0, 0)], r[(1, 0)], r[(2, 0)]);
        let m00 = nz * c0x - nx * c0z;
        let m10 = -nx * ny * c0x + k2 * c0y - nz * ny * c0z;
        let psi = unwrap_near(m10.atan2(m00), pose.yaw);
        Ok((base, psi))
    }

    /// The cockpit pose from base angles and the turntable angle (rad); the
    /// yaw is unwrapped to within π of `turntable`.
    pub fn compose(base: BaseAngles, turntable: f64) -> EulerPose {
        let rb = rotation_zyx(0.0, base.pitch, base.roll);
        let (s, c) = turntable.sin_cos();
        let rz = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
        let r = rb * rz;
        let yaw = r[(1, 0)].atan2(r[(0, 0)]);
        let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
        let roll = r[(2, 1)].atan2(r[(2, 2)]);
        EulerPose::new(unwrap_near(yaw, turntable), pitch, roll)
    }

    /// The full inverse chain: cockpit pose → motor coordinates
    /// `(p1, p2, ψ_t)`, checked against the stroke and the turntable range.
    ///
    /// A pose out of reach is an error, never NaN. This is the per-tick call:
    /// it avoids the inverse trigonometry of [`X360::split`] for the sliders.
    #[inline]
    pub fn inverse(&self, pose: &EulerPose) -> Result<MotorCommand, KinematicsError> {
        self.inverse_at(&PoseAngles::new(pose))
    }

    /// [`X360::inverse`] at a pose given as [`PoseAngles`], so that sines and
    /// cosines already computed for it (by the cueing's workspace queries)
    /// are not computed again.
    #[inline]
    pub fn inverse_at(&self, angles: &PoseAngles) -> Result<MotorCommand, KinematicsError> {
        let pose = angles.pose();
        if !pose.is_finite() {
            return Err(KinematicsError::NotFinite);
        }
        let g = self.geometry();
        let (sa, ca) = angles.yaw.sin_cos();
        let (sb, cb) = angles.pitch.sin_cos();
        let (sg, cg) = angles.roll.sin_cos();
        let nz = cb * cg;
        if !(nz > 0.0) {
            return Err(KinematicsError::TiltBeyondRange {
                tilt: nz.clamp(-1.0, 1.0).acos(),
            });
        }
        let (d, z) = cockpit_dirs(g, sa, ca, sb, cb, sg, cg);
        let p = positions_from_dirs(g, d, z)?;
        check_stroke(g, p)?;
        if nz < self.x2.cos_tilt_limit() {
            return Err(KinematicsError::TiltBeyondRange {
                tilt: nz.clamp(-1.0, 1.0).acos(),
            });
        }
        // Turntable: ψ_t = atan2(M10, M00) as in `split`.
        let sbcg = sb * cg;
        let nx = sbcg * ca + sg * sa;
        let ny = sbcg * sa - sg * ca;
        let (c0x, c0y, c0z) = (ca * cb, sa * cb, -sb);
        let m00 = nz * c0x - nx * c0z;
        let m10 = -nx * ny * c0x + (nx * nx + nz * nz) * c0y - nz * ny * c0z;
        let psi = unwrap_near(m10.atan2(m00), pose.yaw);
        let range = g.turntable_range();
        if !(range.lo <= psi && psi <= range.hi) {
            return Err(KinematicsError::TurntableRange {
                angle: psi,
                lo: range.lo,
                hi: range.hi,
            });
        }
        Ok(MotorCommand {
            p1: p[0],
            p2: p[1],
            turntable: psi,
        })
    }

    /// The full forward chain: motor coordinates → cockpit pose, by Newton
    /// from `seed` (the last base angles), or from the all-branches solver
    /// (branch nearest home) when `seed` is `None`.
    pub fn forward(
        &self,
        m: &MotorCommand,
        seed: Option<BaseAngles>,
    ) -> Result<EulerPose, KinematicsError> {
        if !m.turntable.is_finite() {
            return Err(KinematicsError::NotFinite);
        }
        let p = [m.p1, m.p2];
        let base = match seed {
            Some(s) => self.x2.forward(p, s)?,
            None => self.x2.forward_from_home(p)?,
        };
        Ok(Self::compose(base, m.turntable))
    }
}
