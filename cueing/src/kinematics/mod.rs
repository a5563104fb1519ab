//! Platform kinematics of the X-2 (two sliders, pitch and roll) and the
//! X-360 (an X-2 with a turntable on its plate), docs/design.md sections 2 and 4.
//!
//! * [`geometry`]: the validated platform [`Geometry`] (Table 1 by default).
//! * [`x2`]: X-2 inverse kinematics (closed form, A9), forward kinematics
//!   (Newton from a seed, and an all-branches solver), the Jacobian
//!   ∂(β,γ)/∂(p1,p2).
//! * [`x360`]: cockpit Euler angles ↔ base pitch/roll plus turntable angle,
//!   and the full chain pose ↔ motor coordinates `(p1, p2, ψ_t)`.
//! * [`workspace`]: reachable pitch/roll intervals and rate limits, and the
//!   [`crate::bounds::Workspace`] implementation for [`X360`].
//!
//! Units: metres, radians, seconds. Slider positions are measured along each
//! rail from the base origin; slider 1 is the left one (`+y`).

// `!(x > 0.0)` is deliberate throughout: it is true for NaN as well.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod geometry;
pub mod workspace;
pub mod x2;
pub mod x360;

pub use geometry::{Geometry, GeometryError, GeometryParams};
pub use workspace::{SearchStats, EMPTY_INTERVAL};
pub use x2::{BaseAngles, X2};
pub use x360::{MotorCommand, X360};

use std::f64::consts::{PI, TAU};
use std::ops::{Add, Div, Mul, Neg, Sub};
use thiserror::Error;

/// Slack on the stroke check, m: a slider position within this distance
/// outside `[p_min, p_max]` still counts as inside (so poses clamped to a
/// workspace bound, which is exact to ~1e-12 rad, always pass).
pub const STROKE_TOLERANCE: f64 = 1e-9;

/// Why a pose or a set of motor coordinates cannot be realised.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum KinematicsError {
    /// A link cannot reach its rail at this pose (negative discriminant in A9).
    #[error(
        "slider {slider}: link cannot reach the rail at this pose (discriminant {discriminant} m²)"
    )]
    LinkCannotReach {
        /// Slider number, 1 (left) or 2 (right).
        slider: u8,
        /// The negative discriminant `(q·e)² − ‖q‖² + ℓ²`, m².
        discriminant: f64,
    },
    /// A slider position lies outside the stroke.
    #[error("slider {slider} at {position} m is outside the stroke [{p_min}, {p_max}] m")]
    OutsideStroke {
        /// Slider number, 1 (left) or 2 (right).
        slider: u8,
        /// The slider position, m.
        position: f64,
        /// Lower limit, m.
        p_min: f64,
        /// Upper limit, m.
        p_max: f64,
    },
    /// The turntable angle lies outside the turntable range.
    #[error("turntable angle {angle} rad is outside its range [{lo}, {hi}] rad")]
    TurntableRange {
        /// Turntable angle, rad.
        angle: f64,
        /// Lower end, rad.
        lo: f64,
        /// Upper end, rad.
        hi: f64,
    },
    /// Forward kinematics found no pose for these slider positions.
    #[error("no pose for slider positions p1 = {p1} m, p2 = {p2} m")]
    NoForwardSolution {
        /// Slider 1 position, m.
        p1: f64,
        /// Slider 2 position, m.
        p2: f64,
    },
    /// The Jacobian is singular at this pose.
    #[error("the kinematics are singular at this pose")]
    Singular,
    /// An input was NaN or infinite.
    #[error("input is not finite")]
    NotFinite,
    /// The plate is tilted beyond the reachable tilt ([`X2::tilt_limit`]), or
    /// beyond 90° where the X-360 split is undefined.
    #[error("tilt of {tilt} rad is beyond the reachable tilt")]
    TiltBeyondRange {
        /// Angle between the plate normal and the vertical, rad.
        tilt: f64,
    },
}

/// `angle + 2πk` for the integer `k` that brings it nearest `reference`
/// (both rad): the unwrapping that keeps the turntable from taking the long
/// way round.
///
/// ```
/// use cueing::kinematics::unwrap_near;
/// use std::f64::consts::PI;
/// let a = unwrap_near(-0.9 * PI, 0.95 * PI); // just past +π
/// assert!((a - 1.1 * PI).abs() < 1e-12);
/// ```
#[inline]
pub fn unwrap_near(angle: f64, reference: f64) -> f64 {
    let d = angle - reference;
    let k = ((d + PI) / TAU).floor();
    angle - k * TAU
}

/// Forward-mode dual number `v + d·ε` (value and one derivative), used to get
/// slider positions and their derivative along one angle in a single pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dual {
    pub v: f64,
    pub d: f64,
}

/// The scalar operations the kinematic formulas need (f64 and [`Dual`]).
pub(crate) trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + Add<f64, Output = Self>
{
    fn value(self) -> f64;
    fn sqrt(self) -> Self;
    /// `1/sqrt(self)`.
    fn rsqrt(self) -> Self;
}

impl Scalar for f64 {
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn rsqrt(self) -> Self {
        1.0 / f64::sqrt(self)
    }
}

impl Dual {
    #[inline(always)]
    pub fn new(v: f64, d: f64) -> Self {
        Self { v, d }
    }
    /// `(sin x, cos x)` of a dual angle `x` (value, derivative).
    #[inline(always)]
    pub fn sin_cos_of(x: f64, dx: f64) -> (Dual, Dual) {
        let (s, c) = x.sin_cos();
        (Dual::new(s, c * dx), Dual::new(c, -s * dx))
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.v + o.v, self.d + o.d)
    }
}
impl Sub for Dual {
    type Output = Dual;
    #[inline(always)]
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.v - o.v, self.d - o.d)
    }
}
impl Mul for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.v * o.v, self.v * o.d + self.d * o.v)
    }
}
impl Div for Dual {
    type Output = Dual;
    #[inline(always)]
    fn div(self, o: Dual) -> Dual {
        let inv = 1.0 / o.v;
        Dual::new(self.v * inv, (self.d * o.v - self.v * o.d) * inv * inv)
    }
}
impl Neg for Dual {
    type Output = Dual;
    #[inline(always)]
    fn neg(self) -> Dual {
        Dual::new(-self.v, -self.d)
    }
}
impl Mul<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn mul(self, k: f64) -> Dual {
        Dual::new(self.v * k, self.d * k)
    }
}
impl Add<f64> for Dual {
    type Output = Dual;
    #[inline(always)]
    fn add(self, k: f64) -> Dual {
        Dual::new(self.v + k, self.d)
    }
}
impl Scalar for Dual {
    #[inline(always)]
    fn value(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        Dual::new(s, if s > 0.0 { self.d / (2.0 * s) } else { 0.0 })
    }
    #[inline(always)]
    fn rsqrt(self) -> Self {
        let y = 1.0 / self.v.sqrt();
        Dual::new(y, -0.5 * self.d * y * y * y)
    }
}

/// Forward-mode dual number with two derivatives `v + d₀·ε₀ + d₁·ε₁`: the
/// derivatives along two angles in one pass. Each lane follows exactly the
/// arithmetic of [`Dual`], so lane `i` is bit for bit the [`Dual`] seeded
/// with that lane's derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dual2 {
    pub v: f64,
    pub d: [f64; 2],
}

impl Dual2 {
    #[inline(always)]
    pub fn new(v: f64, d: [f64; 2]) -> Self {
        Self { v, d }
    }
}

impl Add for Dual2 {
    type Output = Dual2;
    #[inline(always)]
    fn add(self, o: Dual2) -> Dual2 {
        Dual2::new(self.v + o.v, [self.d[0] + o.d[0], self.d[1] + o.d[1]])
    }
}
impl Sub for Dual2 {
    type Output = Dual2;
    #[inline(always)]
    fn sub(self, o: Dual2) -> Dual2 {
        Dual2::new(self.v - o.v, [self.d[0] - o.d[0], self.d[1] - o.d[1]])
    }
}
impl Mul for Dual2 {
    type Output = Dual2;
    #[inline(always)]
    #[allow(clippy::suspicious_arithmetic_impl)] // the product rule
    fn mul(self, o: Dual2) -> Dual2 {
        let d = |i: usize| self.v * o.d[i] + self.d[i] * o.v;
        Dual2::new(self.v * o.v, [d(0), d(1)])
    }
}
impl Div for Dual2 {
    type Output = Dual2;
    #[inline(always)]
    fn div(self, o: Dual2) -> Dual2 {
        let inv = 1.0 / o.v;
        let d = |i: usize| (self.d[i] * o.v - self.v * o.d[i]) * inv * inv;
        Dual2::new(self.v * inv, [d(0), d(1)])
    }
}
impl Neg for Dual2 {
    type Output = Dual2;
    #[inline(always)]
    fn neg(self) -> Dual2 {
        Dual2::new(-self.v, [-self.d[0], -self.d[1]])
    }
}
impl Mul<f64> for Dual2 {
    type Output = Dual2;
    #[inline(always)]
    fn mul(self, k: f64) -> Dual2 {
        Dual2::new(self.v * k, [self.d[0] * k, self.d[1] * k])
    }
}
impl Add<f64> for Dual2 {
    type Output = Dual2;
    #[inline(always)]
    fn add(self, k: f64) -> Dual2 {
        Dual2::new(self.v + k, self.d)
    }
}
impl Scalar for Dual2 {
    #[inline(always)]
    fn value(self) -> f64 {
        self.v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        let d = |i: usize| if s > 0.0 { self.d[i] / (2.0 * s) } else { 0.0 };
        Dual2::new(s, [d(0), d(1)])
    }
    #[inline(always)]
    fn rsqrt(self) -> Self {
        let y = 1.0 / self.v.sqrt();
        let d = |i: usize| -0.5 * self.d[i] * y * y * y;
        Dual2::new(y, [d(0), d(1)])
    }
}

/// Truncated Taylor series `Σ c_k·t^k`, k < N, of a quantity along one
/// angle (`c_k` = k-th derivative / k!): the slider positions and their first
/// N − 1 derivatives in one pass, for the workspace's edge predictions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Jet<const N: usize>(pub [f64; N]);

impl<const N: usize> Jet<N> {
    /// `(sin t, cos t)` about t = 0.
    #[inline(always)]
    pub fn sin_cos_at_zero() -> (Self, Self) {
        let (mut s, mut c) = ([0.0; N], [0.0; N]);
        let mut f = 1.0;
        for k in 0..N {
            if k > 0 {
                f /= k as f64;
            }
            match k % 4 {
                0 => c[k] = f,
                1 => s[k] = f,
                2 => c[k] = -f,
                _ => s[k] = -f,
            }
        }
        (Jet(s), Jet(c))
    }
    /// The reciprocal `1/self`.
    #[inline(always)]
    fn recip(self) -> Self {
        let a = self.0;
        let mut q = [0.0; N];
        let inv = 1.0 / a[0];
        q[0] = inv;
        for k in 1..N {
            let mut acc = 0.0;
            for j in 1..=k {
                acc += a[j] * q[k - j];
            }
            q[k] = -acc * inv;
        }
        Jet(q)
    }
}

/// `Add` and `Sub` of two jets: coefficient by coefficient.
macro_rules! jet_elementwise {
    ($($op:ident, $f:ident, $assign:tt;)*) => {$(
        impl<const N: usize> $op for Jet<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                let mut c = self.0;
                for (x, y) in c.iter_mut().zip(o.0) {
                    *x $assign y;
                }
                Jet(c)
            }
        }
    )*};
}
jet_elementwise! {
    Add, add, +=;
    Sub, sub, -=;
}
impl<const N: usize> Mul for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        let (a, b) = (self.0, o.0);
        let mut c = [0.0; N];
        for k in 0..N {
            let mut acc = 0.0;
            for j in 0..=k {
                acc += a[j] * b[k - j];
            }
            c[k] = acc;
        }
        Jet(c)
    }
}
impl<const N: usize> Div for Jet<N> {
    type Output = Self;
    #[inline(always)]
    #[allow(clippy::suspicious_arithmetic_impl)] // a/b = a·(1/b) on series
    fn div(self, o: Self) -> Self {
        self * o.recip()
    }
}
impl<const N: usize> Neg for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self * -1.0
    }
}
impl<const N: usize> Mul<f64> for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, k: f64) -> Self {
        let mut c = self.0;
        for x in &mut c {
            *x *= k;
        }
        Jet(c)
    }
}
impl<const N: usize> Add<f64> for Jet<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, k: f64) -> Self {
        let mut c = self.0;
        c[0] += k;
        Jet(c)
    }
}
impl<const N: usize> Scalar for Jet<N> {
    #[inline(always)]
    fn value(self) -> f64 {
        self.0[0]
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let a = self.0;
        let mut r = [0.0; N];
        r[0] = a[0].sqrt();
        if !(r[0] > 0.0) {
            return Jet(r);
        }
        let inv = 0.5 / r[0];
        for k in 1..N {
            let mut acc = a[k];
            for j in 1..k {
                acc -= r[j] * r[k - j];
            }
            r[k] = acc * inv;
        }
        Jet(r)
    }
    #[inline(always)]
    fn rsqrt(self) -> Self {
        // y = a^α with α = −1/2: k·a0·y_k = Σ_{j=1..k} (α·j − (k − j))·a_j·y_{k−j}.
        let a = self.0;
        let mut y = [0.0; N];
        y[0] = 1.0 / a[0].sqrt();
        let inv = 1.0 / a[0];
        for k in 1..N {
            let mut acc = 0.0;
            for j in 1..=k {
                acc += (-0.5 * j as f64 - (k - j) as f64) * a[j] * y[k - j];
            }
            y[k] = acc * inv / k as f64;
        }
        Jet(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_picks_nearest_branch() {
        for &r in &[-10.0, -3.0, 0.0, 2.5, 40.0] {
            for &a in &[-3.1, -1.0, 0.0, 1.0, 3.1] {
                let w = unwrap_near(a, r);
                assert!((w - r).abs() <= PI + 1e-12, "{a} near {r} gave {w}");
                let k = (w - a) / TAU;
                assert!((k - k.round()).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn jet_series_of_sqrt_quotient() {
        // f(t) = sqrt(1 + t) / (2 − sin t) about 0, against the function's
        // value at small t: the truncation error is O(t⁵).
        let (s, _) = Jet::<5>::sin_cos_at_zero();
        let t = Jet::<5>([0.0, 1.0, 0.0, 0.0, 0.0]);
        let f = (t + 1.0).sqrt() / (-s + 2.0);
        let exact = |t: f64| (1.0 + t).sqrt() / (2.0 - t.sin());
        for h in [1e-2, -2e-2, 3e-2] {
            let series: f64 = f.0.iter().rev().fold(0.0, |acc, &c| acc * h + c);
            let tol = 0.1 * h.abs().powi(5);
            assert!(
                (series - exact(h)).abs() < tol,
                "{h}: {series} vs {}",
                exact(h)
            );
        }
        let g = (t + 1.0).rsqrt() * (t + 1.0).sqrt();
        assert!((g.0[0] - 1.0).abs() < 1e-15 && g.0[1..].iter().all(|c| c.abs() < 1e-15));
        let d = Dual::new(2.0, 1.0).rsqrt();
        assert!((d.d + 0.5 * 2f64.powf(-1.5)).abs() < 1e-15);
    }

    /// `rsqrt` of `f64` and of both lanes of [`Dual2`] against
    /// `1/sqrt(v)` and its derivative `−v'/(2·v^1.5)`, and each lane against
    /// [`Dual`] bit for bit (the doc's promise). No workspace search calls
    /// these two today (only the [`Jet`] and [`Dual`] forms), so nothing
    /// else would see them wrong.
    #[test]
    fn rsqrt_of_f64_and_dual2_is_the_reciprocal_root_and_its_derivative() {
        for v in [0.25, 2.0, 7.5] {
            let want = 1.0 / v.sqrt();
            assert!((Scalar::rsqrt(v) - want).abs() < 1e-15 * want, "{v}");
            let d = [0.3, -1.7];
            let x = Dual2::new(v, d).rsqrt();
            assert!((x.v - want).abs() < 1e-15 * want, "{v}");
            for (k, &dk) in d.iter().enumerate() {
                let slope = -0.5 * dk * v.powf(-1.5);
                assert!((x.d[k] - slope).abs() < 1e-14 * slope.abs(), "{v} lane {k}");
                let lane = Dual::new(v, dk).rsqrt();
                assert_eq!(
                    (x.v.to_bits(), x.d[k].to_bits()),
                    (lane.v.to_bits(), lane.d.to_bits())
                );
            }
        }
    }

    #[test]
    fn dual_derivative_of_sqrt_product() {
        // f(x) = sqrt(x·x + 1) at x = 2: f' = x / f.
        let x = Dual::new(2.0, 1.0);
        let f = (x * x + 1.0).sqrt();
        assert!((f.v - 5f64.sqrt()).abs() < 1e-15);
        assert!((f.d - 2.0 / 5f64.sqrt()).abs() < 1e-15);
    }
}
