//! Frames, Euler poses and the one conversion from JSBSim body axes to the
//! platform frame (docs/design.md §1).
//!
//! * Platform frame **P**: x forward, y left, z up.
//!   `R = Rz(yaw α) · Ry(pitch β) · Rx(roll γ)`; positive pitch tips the nose
//!   down, positive roll lifts the left side.
//! * JSBSim body frame **B**: x forward, y right, z down, so
//!   `v_P = diag(1, −1, −1) · v_B` and the Euler angles map
//!   `γ = φ_jsb`, `β = −θ_jsb`, `α = −ψ_jsb`.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::cell::Cell;

/// A 3-vector of `f64` (units given where it is used).
pub type Vec3 = Vector3<f64>;

/// Standard gravity, m/s².
pub const G0: f64 = 9.806_65;

/// An orientation as Z-Y-X Euler angles in the platform frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EulerPose {
    /// Yaw α about +z (up), rad; positive turns the nose left.
    pub yaw: f64,
    /// Pitch β about +y (left), rad; positive tips the nose down.
    pub pitch: f64,
    /// Roll γ about +x (forward), rad; positive lifts the left side.
    pub roll: f64,
}

impl EulerPose {
    /// The level, forward-facing home pose.
    pub const HOME: EulerPose = EulerPose {
        yaw: 0.0,
        pitch: 0.0,
        roll: 0.0,
    };

    /// A pose from yaw, pitch and roll in radians.
    pub const fn new(yaw: f64, pitch: f64, roll: f64) -> Self {
        Self { yaw, pitch, roll }
    }

    /// A pose from yaw, pitch and roll in degrees.
    pub fn from_degrees(yaw: f64, pitch: f64, roll: f64) -> Self {
        Self::new(yaw.to_radians(), pitch.to_radians(), roll.to_radians())
    }

    /// Whether all three angles are finite.
    pub fn is_finite(&self) -> bool {
        self.yaw.is_finite() && self.pitch.is_finite() && self.roll.is_finite()
    }

    /// The rotation matrix `Rz(α) · Ry(β) · Rx(γ)` (body to platform frame).
    pub fn rotation(&self) -> Matrix3<f64> {
        rotation_zyx(self.yaw, self.pitch, self.roll)
    }
}

/// An angle that computes its sine and cosine once, on first use, so that
/// the several workspace and kinematics queries of one control tick at the
/// same pose share them (the values are exactly `f64::sin_cos`'s).
///
/// ```
/// use cueing::frames::Angle;
/// let a = Angle::new(0.3);
/// assert_eq!(a.sin_cos(), 0.3f64.sin_cos());
/// assert_eq!(a.known_sin_cos(), Some(0.3f64.sin_cos()));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Angle {
    /// The angle, rad.
    rad: f64,
    /// Its sine and cosine (dimensionless), once computed.
    sin_cos: Cell<Option<(f64, f64)>>,
}

impl Angle {
    /// The angle `rad` (rad); its sine and cosine are computed when first asked.
    #[inline]
    pub fn new(rad: f64) -> Self {
        Self {
            rad,
            sin_cos: Cell::new(None),
        }
    }

    /// The angle `rad` (rad) with `known`, its `rad.sin_cos()` if already
    /// computed (it must be exactly that value).
    #[inline]
    pub(crate) fn with_known(rad: f64, known: Option<(f64, f64)>) -> Self {
        debug_assert!(known.is_none_or(|k| k == rad.sin_cos() || rad.is_nan()));
        Self {
            rad,
            sin_cos: Cell::new(known),
        }
    }

    /// The angle, rad.
    #[inline]
    pub fn rad(&self) -> f64 {
        self.rad
    }

    /// `(sin, cos)` of the angle (dimensionless), computed on the first call.
    #[inline]
    pub fn sin_cos(&self) -> (f64, f64) {
        match self.sin_cos.get() {
            Some(sc) => sc,
            None => {
                let sc = self.rad.sin_cos();
                self.sin_cos.set(Some(sc));
                sc
            }
        }
    }

    /// `(sin, cos)` (dimensionless) if already computed.
    #[inline]
    pub fn known_sin_cos(&self) -> Option<(f64, f64)> {
        self.sin_cos.get()
    }
}

/// The three angles of a pose, each an [`Angle`] (sine and cosine shared).
#[derive(Debug, Clone, PartialEq)]
pub struct PoseAngles {
    /// Yaw α, rad (as [`EulerPose::yaw`]).
    pub yaw: Angle,
    /// Pitch β, rad (as [`EulerPose::pitch`]).
    pub pitch: Angle,
    /// Roll γ, rad (as [`EulerPose::roll`]).
    pub roll: Angle,
}

impl PoseAngles {
    /// The angles of `pose`, rad, none of their sines computed yet.
    #[inline]
    pub fn new(pose: &EulerPose) -> Self {
        Self {
            yaw: Angle::new(pose.yaw),
            pitch: Angle::new(pose.pitch),
            roll: Angle::new(pose.roll),
        }
    }

    /// The pose, rad.
    #[inline]
    pub fn pose(&self) -> EulerPose {
        EulerPose::new(self.yaw.rad(), self.pitch.rad(), self.roll.rad())
    }
}

/// `Rz(yaw) · Ry(pitch) · Rx(roll)`, angles in radians.
///
/// ```
/// use cueing::frames::rotation_zyx;
/// // Positive pitch tips the nose (x axis) down (toward −z).
/// let r = rotation_zyx(0.0, 0.1, 0.0);
/// assert!(r[(2, 0)] < 0.0);
/// ```
#[inline]
pub fn rotation_zyx(yaw: f64, pitch: f64, roll: f64) -> Matrix3<f64> {
    let (sa, ca) = yaw.sin_cos();
    let (sb, cb) = pitch.sin_cos();
    let (sg, cg) = roll.sin_cos();
    Matrix3::new(
        ca * cb,
        ca * sb * sg - sa * cg,
        ca * sb * cg + sa * sg,
        sa * cb,
        sa * sb * sg + ca * cg,
        sa * sb * cg - ca * sg,
        -sb,
        cb * sg,
        cb * cg,
    )
}

/// Maps a vector from JSBSim body axes (x fwd, y right, z down) to the
/// platform frame (x fwd, y left, z up): `diag(1, −1, −1) · v`.
///
/// ```
/// use cueing::frames::{body_to_platform, Vec3};
/// // At rest JSBSim reports about −1 g of specific force on body z;
/// // in the platform frame that is +1 g on z (up).
/// let f = body_to_platform(Vec3::new(0.0, 0.0, -9.81));
/// assert_eq!(f, Vec3::new(0.0, 0.0, 9.81));
/// ```
#[inline]
pub fn body_to_platform(v_body: Vec3) -> Vec3 {
    Vec3::new(v_body.x, -v_body.y, -v_body.z)
}

/// Maps JSBSim Euler angles (φ roll, θ pitch, ψ heading; rad) to a platform
/// pose: `γ = φ`, `β = −θ`, `α = −ψ`.
#[inline]
pub fn jsbsim_euler_to_platform(phi: f64, theta: f64, psi: f64) -> EulerPose {
    EulerPose::new(-psi, -theta, phi)
}

/// What the cueing consumes at one instant, already in the platform frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MotionInput {
    /// Specific force at the pilot's head, platform frame, m/s² (gravity
    /// included: about `[0, 0, +9.81]` at rest).
    pub specific_force: Vec3,
    /// Body angular velocity in the platform frame, rad/s.
    pub angular_velocity: Vec3,
}

impl MotionInput {
    /// Builds the platform-frame input from JSBSim body-axis quantities:
    /// specific force at the head (m/s², body axes) and body rates
    /// `p, q, r` (rad/s).
    ///
    /// This is the single place where body axes become platform axes.
    #[inline]
    pub fn from_jsbsim_body(specific_force_body: Vec3, pqr: Vec3) -> Self {
        Self {
            specific_force: body_to_platform(specific_force_body),
            angular_velocity: body_to_platform(pqr),
        }
    }

    /// Whether every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.specific_force.iter().all(|v| v.is_finite())
            && self.angular_velocity.iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_roll_lifts_left_side() {
        // The left wing tip (+y) goes up (+z) for positive roll.
        let r = rotation_zyx(0.0, 0.0, 0.2);
        let left = r * Vec3::new(0.0, 1.0, 0.0);
        assert!(left.z > 0.0);
    }

    #[test]
    fn rates_map_with_signs() {
        let m = MotionInput::from_jsbsim_body(Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(m.specific_force, Vec3::new(1.0, -2.0, -3.0));
        assert_eq!(m.angular_velocity, Vec3::new(0.1, -0.2, -0.3));
    }

    /// `Rz(a)`, `Ry(b)`, `Rx(c)` written out one by one (right-handed).
    fn elementary(yaw: f64, pitch: f64, roll: f64) -> Matrix3<f64> {
        let rz = Matrix3::new(
            yaw.cos(),
            -yaw.sin(),
            0.0,
            yaw.sin(),
            yaw.cos(),
            0.0,
            0.0,
            0.0,
            1.0,
        );
        let ry = Matrix3::new(
            pitch.cos(),
            0.0,
            pitch.sin(),
            0.0,
            1.0,
            0.0,
            -pitch.sin(),
            0.0,
            pitch.cos(),
        );
        let rx = Matrix3::new(
            1.0,
            0.0,
            0.0,
            0.0,
            roll.cos(),
            -roll.sin(),
            0.0,
            roll.sin(),
            roll.cos(),
        );
        rz * ry * rx
    }

    #[test]
    fn rotation_is_the_product_of_the_elementary_rotations() {
        // Every entry, at angles where no product of sines and cosines
        // vanishes or repeats (a sign or operator slip changes an entry).
        for (a, b, c) in [
            (0.3, -0.2, 0.7),
            (-1.1, 0.45, -0.35),
            (2.5, 1.2, 2.9),
            (0.0, 0.0, 0.0),
        ] {
            let got = rotation_zyx(a, b, c);
            let want = elementary(a, b, c);
            for i in 0..3 {
                for k in 0..3 {
                    assert!(
                        (got[(i, k)] - want[(i, k)]).abs() < 1e-15,
                        "({a}, {b}, {c}) entry ({i}, {k}): {} vs {}",
                        got[(i, k)],
                        want[(i, k)]
                    );
                }
            }
            assert_eq!(EulerPose::new(a, b, c).rotation(), got);
            // A rotation: orthonormal with determinant +1.
            assert!((got * got.transpose() - Matrix3::identity()).norm() < 1e-14);
            assert!((got.determinant() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn each_angle_turns_the_axis_it_names() {
        let e = 0.25;
        // Yaw turns the nose (x) toward +y (left).
        let nose = rotation_zyx(e, 0.0, 0.0) * Vec3::x();
        assert!((nose - Vec3::new(e.cos(), e.sin(), 0.0)).norm() < 1e-15);
        // Pitch tips the nose toward −z (down).
        let nose = rotation_zyx(0.0, e, 0.0) * Vec3::x();
        assert!((nose - Vec3::new(e.cos(), 0.0, -e.sin())).norm() < 1e-15);
        // Roll lifts the left side (+y toward +z).
        let left = rotation_zyx(0.0, 0.0, e) * Vec3::y();
        assert!((left - Vec3::new(0.0, e.cos(), e.sin())).norm() < 1e-15);
    }

    #[test]
    fn degrees_finiteness_and_cached_angles() {
        let p = EulerPose::from_degrees(90.0, -45.0, 30.0);
        assert_eq!(
            p,
            EulerPose::new(
                90f64.to_radians(),
                (-45f64).to_radians(),
                30f64.to_radians()
            )
        );
        assert!(p.is_finite());
        assert!(!EulerPose::new(f64::NAN, 0.0, 0.0).is_finite());
        assert!(!EulerPose::new(0.0, f64::INFINITY, 0.0).is_finite());
        assert!(!EulerPose::new(0.0, 0.0, f64::NAN).is_finite());
        assert_eq!(EulerPose::HOME, EulerPose::new(0.0, 0.0, 0.0));

        let a = Angle::new(0.7);
        assert_eq!(a.rad(), 0.7);
        assert_eq!(a.known_sin_cos(), None);
        assert_eq!(a.sin_cos(), 0.7f64.sin_cos());
        assert_eq!(a.known_sin_cos(), Some(0.7f64.sin_cos()));
        let k = Angle::with_known(0.2, Some(0.2f64.sin_cos()));
        assert_eq!(k.known_sin_cos(), Some(0.2f64.sin_cos()));
        assert_eq!(k.sin_cos(), 0.2f64.sin_cos());

        let pa = PoseAngles::new(&p);
        assert_eq!(pa.pose(), p);
        assert_eq!(pa.yaw.rad(), p.yaw);
        assert_eq!(pa.pitch.rad(), p.pitch);
        assert_eq!(pa.roll.rad(), p.roll);
    }

    #[test]
    fn motion_input_finiteness() {
        let mut m = MotionInput::from_jsbsim_body(Vec3::new(0.0, 0.0, -G0), Vec3::zeros());
        assert_eq!(m.specific_force, Vec3::new(0.0, 0.0, G0));
        assert!(m.is_finite());
        m.specific_force.y = f64::NAN;
        assert!(!m.is_finite());
        m.specific_force.y = 0.0;
        m.angular_velocity.z = f64::INFINITY;
        assert!(!m.is_finite());
    }

    #[test]
    fn euler_mapping_signs() {
        let p = jsbsim_euler_to_platform(0.1, 0.2, 0.3);
        assert_eq!(p, EulerPose::new(-0.3, -0.2, 0.1));
    }
}
