//! X-2 kinematics (docs/design.md §2, dissertation appendices A–C).
//!
//! Slider `i` moves along `e_i = [cos φ, ±sin φ, 0]` (slider 1 on the left,
//! `+`); the plate turns about the pivot `G = [0, 0, h]` by
//! `R = R(0, β, γ) = Ry(β)·Rx(γ)`; the plate joint of link `i` sits at
//! `G + R·u·e_i` and the closure is `‖G + R·u·e_i − p_i·e_i‖ = ℓ`.
//!
//! Expanding the closure gives, per slider, one equation that is *linear* in
//! `(cos γ, sin γ)` at fixed β and linear in `(cos β, sin β)` at fixed γ:
//! that structure gives the closed-form workspace intervals
//! ([`X2::pitch_interval_at_roll`]) and the all-branches forward solver
//! ([`X2::forward_all`]).

use super::geometry::{sigma, Geometry};
use super::{KinematicsError, Scalar, STROKE_TOLERANCE};
use nalgebra::Matrix2;
use serde::{Deserialize, Serialize};

/// Pitch and roll of the X-2 plate (the X-360's *base* angles β′, γ′), rad.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BaseAngles {
    /// Base pitch β′ about +y, rad; positive tips the front down.
    pub pitch: f64,
    /// Base roll γ′ about +x, rad; positive lifts the left side.
    pub roll: f64,
}

impl BaseAngles {
    /// The level home pose.
    pub const HOME: BaseAngles = BaseAngles {
        pitch: 0.0,
        roll: 0.0,
    };
    /// Base angles from pitch and roll, rad.
    pub const fn new(pitch: f64, roll: f64) -> Self {
        Self { pitch, roll }
    }
}

/// One forward-kinematics solution from [`X2::forward_all`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForwardSolution {
    /// The plate angles, rad.
    pub angles: BaseAngles,
    /// Whether both links are on the assembly branch of A9 (`p_i ≥ q_i·e_i`,
    /// the slider outboard of the plate joint's projection), i.e. the branch
    /// the inverse kinematics returns.
    pub assembled: bool,
}

/// X-2 kinematics on a validated [`Geometry`].
///
/// ```
/// use cueing::kinematics::{BaseAngles, X2};
/// let x2 = X2::table1();
/// let pose = BaseAngles::new(0.05, -0.08);
/// let p = x2.inverse(pose).unwrap();
/// let back = x2.forward(p, BaseAngles::HOME).unwrap();
/// assert!((back.pitch - pose.pitch).abs() < 1e-12);
/// assert!((back.roll - pose.roll).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct X2 {
    g: Geometry,
    /// Largest tilt (rad) of the workspace connected to home, plus a margin;
    /// poses tilted further count as outside (see [`X2::tilt_limit`]).
    tilt_limit: f64,
    cos_tilt_limit: f64,
}

/// Margin added to the home workspace's largest tilt, rad.
const TILT_MARGIN: f64 = 0.02;

/// Plate-joint direction terms of slider `i` for base angles given by their
/// sines and cosines: `d_i = (R e_i)·e_i` and `z_i = (R e_i)_z`.
#[inline(always)]
pub(crate) fn base_dirs<T: Scalar>(g: &Geometry, sb: T, cb: T, sg: T, cg: T) -> ([T; 2], [T; 2]) {
    let (c, s) = (g.cphi, g.sphi);
    let a = cb * (c * c) + cg * (s * s);
    let b = sb * sg * (c * s);
    let zc = -(sb * c);
    let zs = cb * sg * s;
    ([a + b, a - b], [zc + zs, zc - zs])
}

/// Slider positions (A9) from the direction terms of [`base_dirs`].
#[inline(always)]
pub(crate) fn positions_from_dirs<T: Scalar>(
    g: &Geometry,
    d: [T; 2],
    z: [T; 2],
) -> Result<[T; 2], KinematicsError> {
    let p = g.params();
    let (h, u, l) = (p.pivot_height, p.plate_radius, p.link_length);
    let k0 = l * l - h * h - u * u;
    let mut out = [d[0]; 2];
    for i in 0..2 {
        let qe = d[i] * u;
        // (q·e)² − ‖q‖² + ℓ², with ‖q‖² = h² + u² + 2hu·z.
        let disc = qe * qe + z[i] * (-2.0 * h * u) + k0;
        if !(disc.value() >= 0.0) {
            return Err(KinematicsError::LinkCannotReach {
                slider: i as u8 + 1,
                discriminant: disc.value(),
            });
        }
        out[i] = qe + disc.sqrt();
    }
    Ok(out)
}

/// Checks slider positions against the stroke (with [`STROKE_TOLERANCE`]).
#[inline]
pub(crate) fn check_stroke(g: &Geometry, p: [f64; 2]) -> Result<(), KinematicsError> {
    let (lo, hi) = (g.p_min(), g.p_max());
    for (i, &pi) in p.iter().enumerate() {
        if !(pi >= lo - STROKE_TOLERANCE && pi <= hi + STROKE_TOLERANCE) {
            return Err(KinematicsError::OutsideStroke {
                slider: i as u8 + 1,
                position: pi,
                p_min: lo,
                p_max: hi,
            });
        }
    }
    Ok(())
}

impl X2 {
    /// X-2 kinematics for `geometry`. Traces the edge of the stroke square
    /// once (about 250 Newton solves) to find [`X2::tilt_limit`].
    pub fn new(geometry: Geometry) -> Self {
        let mut x2 = Self::without_tilt_limit(geometry);
        let t = x2.home_component_max_tilt() + TILT_MARGIN;
        x2.tilt_limit = t;
        x2.cos_tilt_limit = t.cos();
        x2
    }

    /// Without the tilt limit (for the design indices, which only ask about
    /// pieces of the workspace that contain the home pose).
    pub(crate) fn without_tilt_limit(geometry: Geometry) -> Self {
        Self {
            g: geometry,
            tilt_limit: std::f64::consts::FRAC_PI_2,
            cos_tilt_limit: 0.0,
        }
    }

    /// The largest plate tilt (angle of the plate normal from vertical, rad)
    /// that counts as reachable: the largest tilt over the edge of the stroke
    /// square, reached continuously from home, plus 0.02 rad.
    ///
    /// Why: the closure and the stroke alone also admit poses tilted 40° and
    /// more (other assembly modes with both sliders inside the stroke) that
    /// are not connected to home: the seat can never get there. The workspace
    /// functions leave them out through this limit.
    pub fn tilt_limit(&self) -> f64 {
        self.tilt_limit
    }

    /// `cos` of [`X2::tilt_limit`]: a pose is out when `cos β·cos γ` is below it.
    #[inline]
    pub(crate) fn cos_tilt_limit(&self) -> f64 {
        self.cos_tilt_limit
    }

    fn home_component_max_tilt(&self) -> f64 {
        let (lo, hi, home) = (self.g.p_min(), self.g.p_max(), self.g.home_slider());
        const N: usize = 48;
        let lerp =
            |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
        let corners = [
            [home, home],
            [lo, lo],
            [hi, lo],
            [hi, hi],
            [lo, hi],
            [lo, lo],
        ];
        let mut seed = BaseAngles::HOME;
        let mut max_tilt: f64 = 0.0;
        for w in corners.windows(2) {
            for k in 1..=N {
                let p = lerp(w[0], w[1], k as f64 / N as f64);
                if let Ok(x) = self.newton(p, seed) {
                    seed = x;
                    let c = (x.pitch.cos() * x.roll.cos()).clamp(-1.0, 1.0);
                    max_tilt = max_tilt.max(c.acos());
                }
            }
        }
        max_tilt
    }

    /// The Table 1 platform at φ = 45°.
    pub fn table1() -> Self {
        Self::new(Geometry::table1())
    }

    /// The geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.g
    }

    /// Slider positions `[p1, p2]` (m) that close the loop at `pose`, on the
    /// A9 branch, without checking the stroke.
    ///
    /// Errors: [`KinematicsError::LinkCannotReach`] when a link cannot reach
    /// its rail, [`KinematicsError::NotFinite`] for NaN input.
    #[inline]
    pub fn closure_positions(&self, pose: BaseAngles) -> Result<[f64; 2], KinematicsError> {
        if !(pose.pitch.is_finite() && pose.roll.is_finite()) {
            return Err(KinematicsError::NotFinite);
        }
        let (sb, cb) = pose.pitch.sin_cos();
        let (sg, cg) = pose.roll.sin_cos();
        let (d, z) = base_dirs(&self.g, sb, cb, sg, cg);
        positions_from_dirs(&self.g, d, z)
    }

    /// Inverse kinematics (A9): slider positions `[p1, p2]` (m) for the
    /// plate angles `pose`, checked against the stroke.
    ///
    /// A pose out of reach (a link short of its rail, a slider outside the
    /// stroke, a tilt beyond [`X2::tilt_limit`]) is an error, never NaN.
    ///
    /// ```
    /// use cueing::kinematics::{BaseAngles, X2, KinematicsError};
    /// let x2 = X2::table1();
    /// let home = x2.inverse(BaseAngles::HOME).unwrap();
    /// assert!((home[0] - x2.geometry().home_slider()).abs() < 1e-15);
    /// let far = x2.inverse(BaseAngles::new(0.6, 0.0));
    /// assert!(matches!(far, Err(KinematicsError::OutsideStroke { .. })));
    /// ```
    #[inline]
    pub fn inverse(&self, pose: BaseAngles) -> Result<[f64; 2], KinematicsError> {
        let p = self.closure_positions(pose)?;
        check_stroke(&self.g, p)?;
        let c = pose.pitch.cos() * pose.roll.cos();
        if c < self.cos_tilt_limit {
            return Err(KinematicsError::TiltBeyondRange {
                tilt: c.clamp(-1.0, 1.0).acos(),
            });
        }
        Ok(p)
    }

    /// `K = ∂(p1, p2)/∂(β, γ)` at `pose` (rows: sliders; columns: pitch, roll;
    /// m/rad), by implicit differentiation of the closure (appendix C).
    pub fn slider_jacobian(&self, pose: BaseAngles) -> Result<Matrix2<f64>, KinematicsError> {
        let p = self.closure_positions(pose)?;
        let gp = self.g.params();
        let (h, u) = (gp.pivot_height, gp.plate_radius);
        let (c, s) = (self.g.cphi, self.g.sphi);
        let (sb, cb) = pose.pitch.sin_cos();
        let (sg, cg) = pose.roll.sin_cos();
        let (d, z) = base_dirs(&self.g, sb, cb, sg, cg);
        let mut k = Matrix2::zeros();
        for i in 0..2 {
            let sig = sigma(i);
            // ∂F/∂p = p − u·d_i = sqrt(discriminant) > 0 on the A9 branch.
            let dfdp = p[i] - u * d[i];
            if dfdp.abs() < 1e-15 {
                return Err(KinematicsError::Singular);
            }
            let dd_db = c * z[i];
            let dd_dg = sig * sb * cg * c * s - s * s * sg;
            let dz_db = -cb * c - sig * sb * sg * s;
            let dz_dg = sig * cb * cg * s;
            // F = u·(h·z − p·d) − c(p);  ∂p/∂x = −(∂F/∂x)/(∂F/∂p).
            k[(i, 0)] = -u * (h * dz_db - p[i] * dd_db) / dfdp;
            k[(i, 1)] = -u * (h * dz_dg - p[i] * dd_dg) / dfdp;
        }
        Ok(k)
    }

    /// The Jacobian `J = ∂(β, γ)/∂(p1, p2)` at `pose` (rows: pitch, roll;
    /// columns: sliders; rad/m), the inverse of [`X2::slider_jacobian`].
    ///
    /// ```
    /// use cueing::kinematics::{BaseAngles, X2};
    /// let x2 = X2::table1();
    /// let j = x2.jacobian(BaseAngles::HOME).unwrap();
    /// // Both sliders out together pitch the nose down, and roll not at all.
    /// assert!(j[(0, 0)] + j[(0, 1)] > 0.0);
    /// assert!((j[(1, 0)] + j[(1, 1)]).abs() < 1e-12);
    /// ```
    pub fn jacobian(&self, pose: BaseAngles) -> Result<Matrix2<f64>, KinematicsError> {
        let k = self.slider_jacobian(pose)?;
        let det = k.determinant();
        if !(det.abs() > 1e-14) {
            return Err(KinematicsError::Singular);
        }
        Ok(Matrix2::new(k[(1, 1)], -k[(0, 1)], -k[(1, 0)], k[(0, 0)]) / det)
    }

    /// Forward kinematics by Newton's method from `seed` (use the last pose in
    /// a control loop): the plate angles at slider positions `p` (m).
    ///
    /// Converges to the branch nearest the seed; errors with
    /// [`KinematicsError::NoForwardSolution`] when it does not converge, and
    /// with [`KinematicsError::OutsideStroke`] when `p` is outside the stroke.
    pub fn forward(&self, p: [f64; 2], seed: BaseAngles) -> Result<BaseAngles, KinematicsError> {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(KinematicsError::NotFinite);
        }
        check_stroke(&self.g, p)?;
        self.newton(p, seed)
    }

    fn newton(&self, p: [f64; 2], seed: BaseAngles) -> Result<BaseAngles, KinematicsError> {
        let fail = KinematicsError::NoForwardSolution { p1: p[0], p2: p[1] };
        let mut x = seed;
        let mut cur = self.closure_positions(x).map_err(|_| fail)?;
        for _ in 0..40 {
            let r = [cur[0] - p[0], cur[1] - p[1]];
            let k = self.slider_jacobian(x).map_err(|_| fail)?;
            let det = k.determinant();
            if !(det.abs() > 1e-14) {
                return Err(fail);
            }
            let db = (k[(1, 1)] * r[0] - k[(0, 1)] * r[1]) / det;
            let dg = (-k[(1, 0)] * r[0] + k[(0, 0)] * r[1]) / det;
            // Damped step: halve until the loop closes again.
            let mut t = 1.0;
            let mut accepted = None;
            for _ in 0..20 {
                let y = BaseAngles::new(x.pitch - t * db, x.roll - t * dg);
                if let Ok(q) = self.closure_positions(y) {
                    accepted = Some((y, q));
                    break;
                }
                t *= 0.5;
            }
            let (y, q) = accepted.ok_or(fail)?;
            x = y;
            cur = q;
            if (t * db).abs().max((t * dg).abs()) < 1e-14 {
                break;
            }
        }
        let res = (cur[0] - p[0]).abs().max((cur[1] - p[1]).abs());
        if res < 1e-11 {
            Ok(x)
        } else {
            Err(fail)
        }
    }

    /// All forward-kinematics solutions at slider positions `p` (m), every
    /// assembly branch, with pitch in (−π, π].
    ///
    /// This is the independent solver for tests and start-up (appendix B's
    /// idea in an equivalent form): at fixed β the two closure equations are
    /// linear in `(cos γ, sin γ)`; Cramer's rule and `cos² + sin² = 1` leave
    /// one trigonometric polynomial in β, whose roots are bracketed on a fine
    /// grid and bisected, then polished by Newton. Roots where that polynomial
    /// only touches zero (singular configurations) may be missed. Allocates.
    pub fn forward_all(&self, p: [f64; 2]) -> Vec<ForwardSolution> {
        let f = |beta: f64| self.reduced(p, beta);
        const N: usize = 4000;
        let lo = -std::f64::consts::PI;
        let step = std::f64::consts::TAU / N as f64;
        let mut out: Vec<ForwardSolution> = Vec::new();
        let mut xa = lo;
        let mut fa = f(xa).0;
        for k in 1..=N {
            let xb = lo + step * k as f64;
            let fb = f(xb).0;
            if fa == 0.0 || (fa < 0.0) != (fb < 0.0) {
                let (mut a, mut b, mut fa2) = (xa, xb, fa);
                for _ in 0..80 {
                    let m = 0.5 * (a + b);
                    let fm = f(m).0;
                    if (fm < 0.0) == (fa2 < 0.0) && fm != 0.0 {
                        a = m;
                        fa2 = fm;
                    } else {
                        b = m;
                    }
                }
                let beta = 0.5 * (a + b);
                let (_, gamma) = f(beta);
                let mut angles = BaseAngles::new(beta, gamma);
                if let Ok(polished) = self.newton(p, angles) {
                    if (polished.pitch - beta).abs() < 1e-6 {
                        angles = polished;
                    }
                }
                if let Some(sol) = self.classify(p, angles) {
                    let dup = out.iter().any(|o| {
                        (o.angles.pitch - sol.angles.pitch).abs() < 1e-9
                            && (o.angles.roll - sol.angles.roll).abs() < 1e-9
                    });
                    if !dup {
                        out.push(sol);
                    }
                }
            }
            xa = xb;
            fa = fb;
        }
        out
    }

    /// The assembled forward solution nearest the home pose, from
    /// [`X2::forward_all`] (for start-up, when there is no seed).
    pub fn forward_from_home(&self, p: [f64; 2]) -> Result<BaseAngles, KinematicsError> {
        check_stroke(&self.g, p)?;
        self.forward_all(p)
            .into_iter()
            .filter(|s| s.assembled)
            .map(|s| s.angles)
            .min_by(|a, b| {
                let da = a.pitch * a.pitch + a.roll * a.roll;
                let db = b.pitch * b.pitch + b.roll * b.roll;
                da.total_cmp(&db)
            })
            .ok_or(KinematicsError::NoForwardSolution { p1: p[0], p2: p[1] })
    }

    /// The reduced equation in β: `(Nc² + Ns² − D², γ)` from Cramer's rule on
    /// the two closures, linear in `(cos γ, sin γ)` at this β.
    fn reduced(&self, p: [f64; 2], beta: f64) -> (f64, f64) {
        let gp = self.g.params();
        let (h, u, l) = (gp.pivot_height, gp.plate_radius, gp.link_length);
        let (c, s) = (self.g.cphi, self.g.sphi);
        let (sb, cb) = beta.sin_cos();
        let mut a = [0.0; 2];
        let mut b = [0.0; 2];
        let mut r = [0.0; 2];
        for i in 0..2 {
            let cc = (l * l - h * h - p[i] * p[i] - u * u) / 2.0;
            a[i] = -p[i] * s * s;
            b[i] = sigma(i) * s * (h * cb - p[i] * c * sb);
            r[i] = cc / u + p[i] * c * c * cb + h * c * sb;
        }
        let d = a[0] * b[1] - a[1] * b[0];
        let nc = r[0] * b[1] - r[1] * b[0];
        let ns = a[0] * r[1] - a[1] * r[0];
        let sgn = if d < 0.0 { -1.0 } else { 1.0 };
        (nc * nc + ns * ns - d * d, (ns * sgn).atan2(nc * sgn))
    }

    /// Verifies a candidate solution and tells its branch.
    fn classify(&self, p: [f64; 2], angles: BaseAngles) -> Option<ForwardSolution> {
        let gp = self.g.params();
        let (h, u, l) = (gp.pivot_height, gp.plate_radius, gp.link_length);
        let (sb, cb) = angles.pitch.sin_cos();
        let (sg, cg) = angles.roll.sin_cos();
        let (d, z) = base_dirs(&self.g, sb, cb, sg, cg);
        let mut assembled = true;
        for i in 0..2 {
            // ‖q − p e‖² = ‖q‖² − 2p q·e + p²
            let qq = h * h + u * u + 2.0 * h * u * z[i];
            let len2 = qq - 2.0 * p[i] * u * d[i] + p[i] * p[i];
            if (len2.sqrt() - l).abs() > 1e-9 {
                return None;
            }
            if p[i] < u * d[i] {
                assembled = false;
            }
        }
        Some(ForwardSolution { angles, assembled })
    }
}
