//! The MPC's prediction model (docs/design.md §8): one rotation axis of the
//! seat at the control period, and the perceived error of the channels it
//! drives, through the vestibular models.
//!
//! An axis is a double integrator at the tick: with `θ_k` the angle (rad),
//! `v_k = (θ_k − θ_(k−1))/T` its rate (rad/s) and `u_k` the acceleration
//! (rad/s²) chosen for the tick,
//! `θ_(k+1) = θ_k + T·v_k + T²·u_k`, `v_(k+1) = v_k + T·u_k`, which is
//! exactly the second difference the cueing, the report and the limiter
//! use. Linearised at home (platform frame, x fwd, y left, z up; §1), the
//! seat's motion at the head is
//!
//! * pitch β: `f_x ≈ ℓ·β̈ − g·β`, `ω_y = β̇`;
//! * roll γ: `f_y ≈ g·γ − ℓ·γ̈`, `ω_x = γ̇`;
//! * yaw α: `ω_z = α̇` (yaw does not change the specific force);
//!
//! and `f_z ≈ g` whatever the seat does (its change is second order in the
//! angles), so the z channel is a constant the plan cannot change and is left
//! out of the cost. Each channel's perceived error is the vestibular model
//! (linear) applied to the difference seat − aircraft.

use cueing::frames::{MotionInput, G0};
use cueing::perception::{
    CanalFilter as Canal, OtolithFilter as Otolith, PerceptionError, PerceptionParams,
};

/// Which rotation axis a model describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Yaw α (platform z), rad.
    Yaw,
    /// Pitch β (platform y; positive nose down), rad.
    Pitch,
    /// Roll γ (platform x; positive left side up), rad.
    Roll,
}

impl Axis {
    /// The three axes in the cueing's order (yaw, pitch, roll).
    pub const ALL: [Axis; 3] = [Axis::Yaw, Axis::Pitch, Axis::Roll];

    /// Index in `[yaw, pitch, roll]` arrays.
    pub fn index(self) -> usize {
        match self {
            Axis::Yaw => 0,
            Axis::Pitch => 1,
            Axis::Roll => 2,
        }
    }
}

/// The state of one axis of the seat at a tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisState {
    /// Angle `θ_k`, rad.
    pub theta: f64,
    /// Rate `v_k = (θ_k − θ_(k−1))/T`, rad/s.
    pub rate: f64,
}

impl AxisState {
    /// The state after one tick at acceleration `u` (rad/s²), period `t` (s).
    #[inline]
    pub fn advance(self, u: f64, t: f64) -> Self {
        Self {
            theta: self.theta + t * self.rate + t * t * u,
            rate: self.rate + t * u,
        }
    }
}

/// The seat's head motion that one axis contributes at a tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeadMotion {
    /// The specific-force component this axis drives (pitch: `f_x`, roll:
    /// `f_y`; yaw: 0), m/s², gravity's part included.
    pub force: f64,
    /// The angular-velocity component (pitch `ω_y`, roll `ω_x`, yaw `ω_z`),
    /// rad/s.
    pub omega: f64,
}

/// One axis: its kinematics, vestibular models and reference channels.
#[derive(Debug, Clone)]
pub struct AxisModel {
    /// Which axis.
    pub axis: Axis,
    /// Control period `T`, s.
    pub period: f64,
    /// Head height above the pivot `ℓ`, m (yaw: unused).
    pub head_height: f64,
    /// Specific-force threshold of the channel, m/s² (yaw: z's, unused).
    pub force_threshold: f64,
    /// Angular-velocity threshold of the channel, rad/s.
    pub omega_threshold: f64,
    /// Otolith model of the channel's specific force (yaw: none).
    pub otolith: Option<Otolith>,
    /// Canal model of the channel's angular velocity.
    pub canal: Canal,
}

impl AxisModel {
    /// The model of `axis` at period `t` (s) with head height `l` (m), with
    /// the shared vestibular models (docs/design.md §7).
    pub fn new(axis: Axis, t: f64, l: f64, p: &PerceptionParams) -> Result<Self, PerceptionError> {
        // The perception models index axes as x (roll), y (pitch), z (yaw).
        // Pitch drives f_x and ω_y, roll f_y and ω_x, yaw ω_z only.
        let (xyz, force, otolith) = match axis {
            Axis::Yaw => (2, 2, None),
            Axis::Pitch => (1, 0, Some(Otolith::new(&p.otolith, t)?)),
            Axis::Roll => (0, 1, Some(Otolith::new(&p.otolith, t)?)),
        };
        Ok(Self {
            axis,
            period: t,
            head_height: l,
            force_threshold: p.thresholds.specific_force_mps2[force],
            omega_threshold: p.thresholds.angular_velocity_rad_s[xyz],
            otolith,
            canal: Canal::new(&p.canal, xyz, t)?,
        })
    }

    /// The head motion of the state `s` reached with acceleration `u`
    /// (rad/s²) in the tick that led to it (linearised, see the module docs).
    #[inline]
    pub fn head(&self, s: &AxisState, u: f64) -> HeadMotion {
        let l = self.head_height;
        let force = match self.axis {
            Axis::Yaw => 0.0,
            Axis::Pitch => l * u - G0 * s.theta,
            Axis::Roll => G0 * s.theta - l * u,
        };
        HeadMotion {
            force,
            omega: s.rate,
        }
    }

    /// The aircraft's motion in this axis's channels (platform frame).
    #[inline]
    pub fn reference(&self, r: &MotionInput) -> HeadMotion {
        let (f, w) = (&r.specific_force, &r.angular_velocity);
        match self.axis {
            Axis::Yaw => HeadMotion {
                force: 0.0,
                omega: w[2],
            },
            Axis::Pitch => HeadMotion {
                force: f[0],
                omega: w[1],
            },
            Axis::Roll => HeadMotion {
                force: f[1],
                omega: w[0],
            },
        }
    }
}

/// The perceived-error filters of one axis: the vestibular models run on
/// the difference seat − aircraft (they are linear, so this equals the
/// seat's perceived signal minus the aircraft's).
#[derive(Debug, Clone, Copy)]
pub struct ErrorFilters {
    /// Otolith on the specific-force difference (yaw: none).
    pub otolith: Option<Otolith>,
    /// Canal on the angular-velocity difference.
    pub canal: Canal,
}

impl ErrorFilters {
    /// Filters of `m` at rest.
    pub fn new(m: &AxisModel) -> Self {
        Self {
            otolith: m.otolith,
            canal: m.canal,
        }
    }

    /// Starts the filters in steady state on a constant difference.
    pub fn start(&mut self, d: HeadMotion) {
        if let Some(o) = &mut self.otolith {
            o.start(d.force);
        }
        self.canal.start(d.omega);
    }

    /// One tick on the difference `d`; returns the perceived errors
    /// `[specific force (m/s²), angular velocity (rad/s)]`.
    #[inline]
    pub fn step(&mut self, d: HeadMotion) -> [f64; 2] {
        let f = match &mut self.otolith {
            Some(o) => o.step(d.force),
            None => 0.0,
        };
        [f, self.canal.step(d.omega)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cueing::frames::EulerPose;

    /// The linearised head force of each axis against the exact specific
    /// force at a head `ℓ` above the pivot, by finite differences of the
    /// rotation (gravity through the tilt plus the head's tangential
    /// acceleration, small angles).
    #[test]
    fn head_force_signs_match_the_rotation() {
        let l = 0.9;
        let t = 1e-3;
        for (axis, comp) in [(Axis::Pitch, 0usize), (Axis::Roll, 1usize)] {
            let m = AxisModel::new(axis, t, l, &PerceptionParams::default()).unwrap();
            // θ(t) = θ0 + ½·a·t² around t = 0, small angles.
            let (th0, a) = (0.01, 0.5);
            let pose = |x: f64| match axis {
                Axis::Pitch => EulerPose::new(0.0, x, 0.0),
                _ => EulerPose::new(0.0, 0.0, x),
            };
            let head = |x: f64| pose(x).rotation() * cueing::Vec3::new(0.0, 0.0, l);
            let th = |s: f64| th0 + 0.5 * a * s * s;
            // World acceleration of the head, then the specific force in the
            // seat's frame: R^T·(a + g ẑ).
            let acc = (head(th(t)) - 2.0 * head(th(0.0)) + head(th(-t))) / (t * t);
            let f_world = acc + cueing::Vec3::new(0.0, 0.0, G0);
            let f_seat = pose(th0).rotation().transpose() * f_world;
            let lin = m.head(
                &AxisState {
                    theta: th0,
                    rate: 0.0,
                },
                a,
            );
            assert!(
                (lin.force - f_seat[comp]).abs() < 2e-3,
                "{axis:?}: linear {} vs exact {}",
                lin.force,
                f_seat[comp]
            );
        }
    }

    /// The linearised head motion against the shared exact one
    /// (`cueing::perception::head_motion`) on a small-angle pose history:
    /// signs and sizes of `f_x`, `f_y` and the three angular velocities.
    #[test]
    fn head_motion_matches_the_shared_exact_model() {
        let (t, l) = (0.01, 0.9);
        let per = PerceptionParams::default();
        let models =
            [Axis::Yaw, Axis::Pitch, Axis::Roll].map(|a| AxisModel::new(a, t, l, &per).unwrap());
        // θ_k, θ_(k−1), θ_(k−2) of one axis at a time (the others at
        // home: the linear model leaves out their couplings, which are
        // second order).
        let one = [
            [0.012, 0.010, 0.0085],
            [-0.02, -0.0195, -0.0192],
            [0.015, 0.0149, 0.0150],
        ];
        for (i, m) in models.iter().enumerate() {
            let mut hist = [[0.0; 3]; 3];
            hist[i] = one[i];
            let pose = |j: usize| EulerPose::new(hist[0][j], hist[1][j], hist[2][j]);
            let exact = cueing::perception::head_motion(&pose(0), &pose(1), &pose(2), t, l, l);
            let [a, b, c] = hist[i];
            let s = AxisState {
                theta: a,
                rate: (a - b) / t,
            };
            let h = m.head(&s, (a - 2.0 * b + c) / (t * t));
            let (f, w) = match m.axis {
                Axis::Yaw => (0.0, exact.angular_velocity[2]),
                Axis::Pitch => (exact.specific_force[0], exact.angular_velocity[1]),
                Axis::Roll => (exact.specific_force[1], exact.angular_velocity[0]),
            };
            assert!(
                (h.force - f).abs() < 0.01 * f.abs().max(0.1),
                "{:?}: {} vs {f}",
                m.axis,
                h.force
            );
            assert!(
                (h.omega - w).abs() < 1e-9,
                "{:?}: {} vs {w}",
                m.axis,
                h.omega
            );
        }
    }
}
