//! The design indices of chapter 2 (`docs/design.md §3`): workspace size and
//! symmetry, the kinetic-energy index and the gravity index.

use crate::frames::G0;
use crate::kinematics::{BaseAngles, Geometry, X2};
use serde::{Deserialize, Serialize};

/// The inputs of the indices that the dissertation leaves blank (Table 1's
/// centre-of-mass row is empty; mass, inertia and slider speed are not given).
///
/// The defaults are assumptions, chosen so the published trends appear:
/// * the kinetic-energy index rises with φ over 21°–69° only if pitch inertia
///   dominates (under the `|ṗ_i| ≤ v_max` definition of `docs/design.md §3` it does for
///   `I_y/I_x ≳ 7`; with `I_x = I_y` its minimum is near 45°): `I_x = 10`,
///   `I_y = 80` kg·m²;
/// * the gravity index `‖∇V‖∞` has its minimum near φ ≈ 33° with the centre
///   of mass 0.2 m ahead of and 0.1 m above the pivot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignInputs {
    /// Moving mass (cockpit, pilot, turntable), kg. Default 120.
    pub mass: f64,
    /// Roll moment of inertia I_x about the pivot, kg·m². Default 10.
    pub inertia_roll: f64,
    /// Pitch moment of inertia I_y about the pivot, kg·m². Default 80.
    pub inertia_pitch: f64,
    /// Centre of mass ahead of the pivot G along the plate's x axis (H_x), m. Default 0.2.
    pub com_x: f64,
    /// Centre of mass above the pivot G along the plate normal (H_z), m. Default 0.1.
    pub com_z: f64,
    /// Slider speed limit v_max, m/s. Default 0.25 (see
    /// [`crate::kinematics::x360::DEFAULT_SLIDER_SPEED`]).
    pub slider_speed: f64,
    /// Weight w_p of the pitch range in the symmetry index (2.19), 1. Default 1.
    pub symmetry_pitch_weight: f64,
    /// Weight w_r of the roll range in the symmetry index (2.19), 1. Default 1.
    pub symmetry_roll_weight: f64,
    /// Grid points per slider over the stroke for the maxima of T and ‖∇V‖
    /// (the maxima are taken over this grid). Default 21.
    pub grid: usize,
}

impl Default for DesignInputs {
    fn default() -> Self {
        Self {
            mass: 120.0,
            inertia_roll: 10.0,
            inertia_pitch: 80.0,
            com_x: 0.2,
            com_z: 0.1,
            slider_speed: crate::kinematics::x360::DEFAULT_SLIDER_SPEED,
            symmetry_pitch_weight: 1.0,
            symmetry_roll_weight: 1.0,
            grid: 21,
        }
    }
}

/// The design indices at one geometry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Indices {
    /// β_max (2.9): |pitch| with both sliders at p_min and no roll (nose up), rad.
    pub pitch_up_max: f64,
    /// The opposite direction: pitch with both sliders at p_max (nose down), rad.
    pub pitch_down_max: f64,
    /// γ_max (2.17): largest roll with no pitch, one slider at a stroke end
    /// and the other inside (left side up), rad.
    pub roll_left_max: f64,
    /// The opposite direction (right side up), |roll|, rad; equal to
    /// `roll_left_max` by the mirror symmetry.
    pub roll_right_max: f64,
    /// Symmetry index Δ = |w_r·β_max − w_p·γ_max| (2.19), rad.
    pub symmetry: f64,
    /// Kinetic-energy index T_max (2.23): the largest ½(I_x γ̇² + I_y β̇²) over
    /// the stroke grid and over `|ṗ_i| ≤ v_max`, J.
    pub kinetic: f64,
    /// Gravity index ‖∇V‖∞ = m·g·max‖∇_p h_c‖∞ over the stroke grid (2.26), N.
    pub gravity: f64,
    /// Base pose (rad) where the gravity index is attained.
    pub gravity_argmax: BaseAngles,
    /// Grid points where forward kinematics found no pose (left out of the maxima).
    pub skipped_points: usize,
}

impl Indices {
    /// Computes the indices for `geometry` with `inputs`.
    ///
    /// ```
    /// use cueing::design::{DesignInputs, Indices};
    /// use cueing::kinematics::Geometry;
    /// let i21 = Indices::compute(&Geometry::table1_at(21f64.to_radians()).unwrap(), &DesignInputs::default());
    /// let i69 = Indices::compute(&Geometry::table1_at(69f64.to_radians()).unwrap(), &DesignInputs::default());
    /// assert!(i21.roll_left_max > i21.pitch_up_max); // small φ: roll-wide
    /// assert!(i69.pitch_up_max > i69.roll_left_max); // large φ: pitch-wide
    /// ```
    pub fn compute(geometry: &Geometry, inputs: &DesignInputs) -> Indices {
        let x2 = X2::without_tilt_limit(*geometry);
        let pitch = x2.pitch_interval_at_roll(0.0);
        let roll = x2.roll_interval_at_pitch(0.0);
        let pitch_up_max = (-pitch.lo).max(0.0);
        let pitch_down_max = pitch.hi.max(0.0);
        let roll_left_max = roll.hi.max(0.0);
        let roll_right_max = (-roll.lo).max(0.0);
        let symmetry = (inputs.symmetry_roll_weight * pitch_up_max
            - inputs.symmetry_pitch_weight * roll_left_max)
            .abs();

        let n = inputs.grid.max(2);
        let (lo, hi) = (geometry.p_min(), geometry.p_max());
        let at = |k: usize| lo + (hi - lo) * k as f64 / (n - 1) as f64;
        let v2 = inputs.slider_speed * inputs.slider_speed;
        let (ix, iy) = (inputs.inertia_roll, inputs.inertia_pitch);
        let (hx, hz) = (inputs.com_x, inputs.com_z);
        let mut t_max: f64 = 0.0;
        let mut grad_max: f64 = 0.0;
        let mut argmax = BaseAngles::HOME;
        let mut skipped = 0;
        let mut diag_seed = BaseAngles::HOME;
        // Mirror symmetry (p1 ↔ p2 gives roll → −roll and swaps the gradient's
        // components): the half grid p1 ≤ p2 carries both maxima.
        for i in 0..n {
            let mut seed = diag_seed;
            for j in i..n {
                let p = [at(i), at(j)];
                let pose = x2.forward(p, seed).or_else(|_| x2.forward_from_home(p));
                let Ok(pose) = pose else {
                    skipped += 1;
                    continue;
                };
                seed = pose;
                if j == i {
                    diag_seed = pose;
                }
                let Ok(jac) = x2.jacobian(pose) else {
                    skipped += 1;
                    continue;
                };
                for s in [1.0, -1.0] {
                    let bd = jac[(0, 0)] + s * jac[(0, 1)];
                    let gd = jac[(1, 0)] + s * jac[(1, 1)];
                    t_max = t_max.max(0.5 * v2 * (ix * gd * gd + iy * bd * bd));
                }
                let (sb, cb) = pose.pitch.sin_cos();
                let (sg, cg) = pose.roll.sin_cos();
                let dh_db = -hx * cb - hz * sb * cg;
                let dh_dg = -hz * cb * sg;
                for k in 0..2 {
                    let gk = (dh_db * jac[(0, k)] + dh_dg * jac[(1, k)]).abs();
                    if gk > grad_max {
                        grad_max = gk;
                        argmax = pose;
                    }
                }
            }
        }
        Indices {
            pitch_up_max,
            pitch_down_max,
            roll_left_max,
            roll_right_max,
            symmetry,
            kinetic: t_max,
            gravity: inputs.mass * G0 * grad_max,
            gravity_argmax: argmax,
            skipped_points: skipped,
        }
    }
}

/// The indices over a sweep of spread angles `phis` (rad) on `base` (the
/// curves of Figs. 14, 16, 21 and 22); angles that make no valid geometry
/// are left out.
pub fn sweep_spread_angle(
    base: &Geometry,
    inputs: &DesignInputs,
    phis: impl IntoIterator<Item = f64>,
) -> Vec<(f64, Indices)> {
    phis.into_iter()
        .filter_map(|phi| {
            let g = base.with_spread_angle(phi).ok()?;
            Some((phi, Indices::compute(&g, inputs)))
        })
        .collect()
}
