//! The reachable workspace: pitch and roll intervals the stroke allows, and
//! rate limits from the slider speed limit (docs/design.md sections 2–5).
//!
//! * X-2 base angles, closed form ([`X2::pitch_interval_at_roll`],
//!   [`X2::roll_interval_at_pitch`]): at fixed roll each closure is
//!   `a·cos β + b·sin β = r`, so the β where a slider meets a stroke end are
//!   two `atan2 ± acos` roots. Used by the design indices.
//! * X-360 cockpit angles (the [`Workspace`] impl): along the cockpit pitch at
//!   fixed yaw and roll the base angles follow a curve, so the stroke ends are
//!   found by a safeguarded Newton iteration on the slider positions, whose
//!   derivatives come in the same pass (forward-mode dual numbers). No
//!   allocation; a few hundred nanoseconds.
//!
//! What is returned when nothing is reachable: [`EMPTY_INTERVAL`]
//! (`[+∞, −∞]`, empty by [`Interval::is_empty`]); never NaN. The intervals do
//! not depend on the current value of the axis they bound, so a pose left
//! outside gets the true reachable interval (which then does not contain it).
//! Searches stop at ±[`SEARCH_LIMIT`]: an axis that no stroke end limits
//! before that reports that value.
//!
//! Only the workspace connected to home counts: poses tilted beyond
//! [`X2::tilt_limit`] are outside even where the closure and the stroke alone
//! would allow them (other assembly modes the seat cannot reach).

use super::geometry::sigma;
use super::x2::{base_dirs, positions_from_dirs, BaseAngles, X2};
use super::x360::{cockpit_dirs, X360};
use super::{Dual, Dual2, Jet, Scalar};
use crate::bounds::{Interval, Workspace};
use crate::frames::{Angle, EulerPose, PoseAngles};
use std::cell::Cell;

/// The empty interval `[+∞, −∞]` returned when no angle is reachable.
pub const EMPTY_INTERVAL: Interval = Interval {
    lo: f64::INFINITY,
    hi: f64::NEG_INFINITY,
};

/// Largest |angle| the interval searches consider, rad (80°).
pub const SEARCH_LIMIT: f64 = 1.396_263_401_595_463_4;

/// A Newton step below this (rad) ends the search at the predicted crossing.
const CONVERGED_STEP: f64 = 1e-6;

/// Largest Newton step along an axis, rad.
const MAX_STEP: f64 = 0.35;

/// Counts of the work the cockpit-interval searches did, summed over every
/// search they were passed to (diagnostics for tests and benchmarks:
/// [`X360::pitch_interval_with_stats`], [`X360::roll_interval_with_stats`]).
/// The plain [`Workspace`] methods count nothing and pay nothing for it;
/// the intervals are the same bit for bit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SearchStats {
    /// Searches, count.
    pub searches: u32,
    /// Ends found by the series fast path at the reachable origin, count.
    pub series_ends: u32,
    /// Exact probes the series path made (all ends, those handed on to the
    /// fallback included), count.
    pub series_probes: u32,
    /// Ends handed to the fallback edge search, count.
    pub fallback_edges: u32,
    /// Searches whose origin was not reachable, so that the fallback first
    /// looked for a reachable start, count.
    pub start_searches: u32,
    /// Exact probes the fallback made (start and edge searches), count.
    pub fallback_probes: u32,
}

/// Where a search counts its work: `()` (the plain API; every call is a
/// no-op the optimiser removes) or a [`Cell`] of [`SearchStats`].
trait Tally {
    fn add(&self, f: impl FnOnce(&mut SearchStats));
}

impl Tally for () {
    #[inline(always)]
    fn add(&self, _: impl FnOnce(&mut SearchStats)) {}
}

impl Tally for Cell<SearchStats> {
    #[inline(always)]
    fn add(&self, f: impl FnOnce(&mut SearchStats)) {
        let mut s = self.get();
        f(&mut s);
        self.set(s);
    }
}

/// Up to two roots in (−π, π] of `a·cos x + b·sin x = r`.
fn trig_roots(a: f64, b: f64, r: f64) -> ([f64; 2], usize) {
    let rho = a.hypot(b);
    if !(rho > 0.0) || r.abs() > rho {
        return ([0.0; 2], 0);
    }
    let base = b.atan2(a);
    let off = (r / rho).clamp(-1.0, 1.0).acos();
    let wrap = |x: f64| super::unwrap_near(x, 0.0);
    ([wrap(base + off), wrap(base - off)], 2)
}

impl X2 {
    /// The interval of base pitch β (rad) reachable at base roll `roll` (rad)
    /// with both sliders inside the stroke: the connected piece containing
    /// β = 0 if that is reachable, otherwise the piece nearest it;
    /// [`EMPTY_INTERVAL`] when none. Closed form.
    ///
    /// ```
    /// use cueing::kinematics::X2;
    /// let x2 = X2::table1();
    /// let i = x2.pitch_interval_at_roll(0.0);
    /// // Nose up (both sliders at p_min) reaches further than nose down.
    /// assert!(i.lo < 0.0 && i.hi > 0.0 && -i.lo > i.hi);
    /// ```
    pub fn pitch_interval_at_roll(&self, roll: f64) -> Interval {
        let (sg, cg) = roll.sin_cos();
        self.interval_closed_form(false, sg, cg, |beta| BaseAngles::new(beta, roll))
    }

    /// The interval of base roll γ (rad) reachable at base pitch `pitch`
    /// (rad), as [`X2::pitch_interval_at_roll`] with the axes swapped.
    pub fn roll_interval_at_pitch(&self, pitch: f64) -> Interval {
        let (sb, cb) = pitch.sin_cos();
        self.interval_closed_form(true, sb, cb, |gamma| BaseAngles::new(pitch, gamma))
    }

    fn interval_closed_form(
        &self,
        along_roll: bool,
        s_fix: f64,
        c_fix: f64,
        pose_at: impl Fn(f64) -> BaseAngles,
    ) -> Interval {
        if !(s_fix.is_finite() && c_fix.is_finite()) {
            return EMPTY_INTERVAL;
        }
        let g = self.geometry();
        let gp = g.params();
        let (h, u, l) = (gp.pivot_height, gp.plate_radius, gp.link_length);
        let (c, s) = (g.cphi, g.sphi);
        let mut cuts = [0.0f64; 10];
        let mut n = 0;
        cuts[n] = -SEARCH_LIMIT;
        n += 1;
        cuts[n] = SEARCH_LIMIT;
        n += 1;
        for i in 0..2 {
            let sig = sigma(i);
            for p in [gp.p_min, gp.p_max] {
                let cc = (l * l - h * h - p * p - u * u) / 2.0;
                let (a, b, r) = if along_roll {
                    // fixed β: −p s² cγ + σ s (h cβ − p c sβ) sγ = cc/u + p c² cβ + h c sβ
                    (
                        -p * s * s,
                        sig * s * (h * c_fix - p * c * s_fix),
                        cc / u + p * c * c * c_fix + h * c * s_fix,
                    )
                } else {
                    // fixed γ: (−p c² + σ h s sγ) cβ + (−σ p c s sγ − h c) sβ = cc/u + p s² cγ
                    (
                        -p * c * c + sig * h * s * s_fix,
                        -sig * p * c * s * s_fix - h * c,
                        cc / u + p * s * s * c_fix,
                    )
                };
                let (roots, k) = trig_roots(a, b, r);
                for &x in &roots[..k] {
                    if x.abs() >= SEARCH_LIMIT {
                        continue;
                    }
                    // Keep only roots on the A9 branch (p ≥ u·d_i).
                    let pose = pose_at(x);
                    let (sb, cb) = pose.pitch.sin_cos();
                    let (sg, cg) = pose.roll.sin_cos();
                    let (d, _) = base_dirs(g, sb, cb, sg, cg);
                    if p >= u * d[i] {
                        cuts[n] = x;
                        n += 1;
                    }
                }
            }
        }
        let cuts = &mut cuts[..n];
        cuts.sort_by(f64::total_cmp);
        let inside = |x: f64| {
            let pose = pose_at(x);
            if pose.pitch.cos() * pose.roll.cos() < self.cos_tilt_limit() {
                return false;
            }
            match self.closure_positions(pose) {
                Ok(p) => p.iter().all(|&q| q >= gp.p_min && q <= gp.p_max),
                Err(_) => false,
            }
        };
        let mut best = EMPTY_INTERVAL;
        let mut best_dist = f64::INFINITY;
        let mut consider = |c: Interval| {
            let dist = if c.contains(0.0) {
                0.0
            } else {
                c.lo.abs().min(c.hi.abs())
            };
            if dist < best_dist {
                best = c;
                best_dist = dist;
            }
        };
        // Merge consecutive feasible windows into pieces.
        let mut piece: Option<Interval> = None;
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b - a < 1e-15 {
                continue;
            }
            if inside(0.5 * (a + b)) {
                piece = Some(match piece {
                    Some(c) => Interval::new(c.lo, b),
                    None => Interval::new(a, b),
                });
            } else if let Some(c) = piece.take() {
                consider(c);
            }
        }
        if let Some(c) = piece {
            consider(c);
        }
        best
    }
}

/// A probe along one axis: slider positions, their derivatives, and the
/// stroke violation `g = max_i max(p_i − p_max, p_min − p_i)` (m, ≤ 0 inside)
/// with the derivative of its active piece.
#[derive(Clone, Copy)]
struct Probe {
    x: f64,
    p: [f64; 2],
    dp: [f64; 2],
    g: f64,
    dg: f64,
}

/// Number of Taylor coefficients of the slider positions taken at the axis
/// origin (the series is exact to O(x⁶)).
const SERIES: usize = 6;

/// A corrected edge step at least this large (rad) is not trusted: the
/// neglected terms of its cubic model are O(step²·1e-3) rad.
const ACCEPT_STEP: f64 = 2e-5;

/// Exact probes per edge before the series path gives up.
const MAX_SERIES_PROBES: usize = 3;

/// A correction larger than this (rad) means the series was no guide.
const MAX_SERIES_STEP: f64 = 0.02;

/// Series about the axis origin (coefficients of x^k) of the direction
/// terms `d_i`, `z_i` of both sliders, with the slider positions there.
struct AxisSeries {
    d: [[f64; SERIES]; 2],
    z: [[f64; SERIES]; 2],
    p: [f64; 2],
}

impl AxisSeries {
    /// The [`Probe`] at the axis origin: `p_i' = u·(p_i·d_i' − h·z_i') /
    /// (p_i − u·d_i)` from the closure.
    fn probe(&self, g: &super::Geometry) -> Probe {
        let (h, u) = (g.pivot_height(), g.plate_radius());
        let (lo, hi) = (g.p_min(), g.p_max());
        let p = self.p;
        let mut dp = [0.0; 2];
        let mut gv = f64::NEG_INFINITY;
        let mut dg = 0.0;
        for i in 0..2 {
            let root = p[i] - u * self.d[i][0];
            dp[i] = if root > 0.0 {
                u * (p[i] * self.d[i][1] - h * self.z[i][1]) / root
            } else {
                0.0
            };
            if p[i] - hi > gv {
                gv = p[i] - hi;
                dg = dp[i];
            }
            if lo - p[i] > gv {
                gv = lo - p[i];
                dg = -dp[i];
            }
        }
        Probe {
            x: 0.0,
            p,
            dp,
            g: gv,
            dg,
        }
    }
}

/// `Σ c_k·x^k` and its derivative.
#[inline(always)]
fn horner(c: &[f64; SERIES], x: f64) -> (f64, f64) {
    let mut v = c[SERIES - 1];
    let mut d = 0.0;
    for k in (0..SERIES - 1).rev() {
        d = d * x + v;
        v = v * x + c[k];
    }
    (v, d)
}

/// The plate normal `n = R(α, β, γ)·e_z` along cockpit pitch (`along_roll
/// == false`: `(sx, cx)` are sin and cos of β, `fixed` of γ) or roll.
#[inline(always)]
fn axis_normal<T: Scalar>(
    sa: f64,
    ca: f64,
    sx: T,
    cx: T,
    fixed: (f64, f64),
    along_roll: bool,
) -> (T, T, T) {
    let (sf, cf) = fixed;
    if along_roll {
        // n = (ca·sβ·cγ + sa·sγ, sa·sβ·cγ − ca·sγ, cβ·cγ)
        (cx * (ca * sf) + sx * sa, cx * (sa * sf) - sx * ca, cx * cf)
    } else {
        (
            sx * (ca * cf) + sa * sf,
            sx * (sa * cf) + -(ca * sf),
            cx * cf,
        )
    }
}

/// Direction terms `(d_i, z_i)` of both plate joints from the plate normal
/// (as [`cockpit_dirs`], with `k = cos γ′ = sqrt(1 − n_y²)` and one
/// reciprocal square root).
#[inline(always)]
fn dirs_from_normal<T: Scalar>(g: &super::Geometry, nx: T, ny: T, nz: T) -> ([T; 2], [T; 2]) {
    let (c, s) = (g.cphi, g.sphi);
    let k2 = -(ny * ny) + 1.0;
    let ik = k2.rsqrt();
    let k = k2 * ik;
    let (ux, uz) = (nx * ik, nz * ik);
    let (a, b) = (ux * ny * (c * s), uz * ny * s);
    let base = uz * (c * c) + k * (s * s);
    let zc = -(ux * c);
    ([base - a, base + a], [zc - b, zc + b])
}

/// What [`X360::series_ends`] knows about both ends once the series
/// predicted them: the residual series `r[i][j]` of slider `i` toward end
/// `j` (0 down, 1 up the axis), the stroke end `ends[i][j]` (m) it meets
/// there and its `k_end` (m), the slider `active[j]` that meets it first,
/// and the geometry (m) and tilt bound (dimensionless) the checks need.
struct EndRounds<'a> {
    r: &'a [[[f64; SERIES]; 2]; 2],
    ends: &'a [[f64; 2]; 2],
    k_ends: &'a [[f64; 2]; 2],
    active: [usize; 2],
    h: f64,
    u: f64,
    lo: f64,
    hi: f64,
    k_lo: f64,
    k_hi: f64,
    k0: f64,
    cos_tilt: f64,
}

impl EndRounds<'_> {
    /// One exact probe `pr` at `x` (rad) for end `j` and its cubic
    /// correction: the end (`Ok(Some)`, rad), a failed check (`Ok(None)`),
    /// or the corrected point to probe again (`Err`, rad).
    #[inline(always)]
    fn round(
        &self,
        j: usize,
        x: f64,
        pr: Option<([Dual; 2], [Dual; 2], f64)>,
    ) -> Result<Option<f64>, f64> {
        let Some((d, z, nz)) = pr else {
            return Ok(None);
        };
        let dir = if j == 0 { -1.0 } else { 1.0 };
        let (h, u, lo, hi) = (self.h, self.u, self.lo, self.hi);
        let (a, o) = (self.active[j], 1 - self.active[j]);
        let c = &self.r[a][j];
        let e = self.ends[a][j];
        // Residual and slope, exact; curvature from the series.
        let res = h * z[a].v - e * d[a].v + self.k_ends[a][j];
        let d1 = h * z[a].d - e * d[a].d;
        if !(d1 * c[0] * dir < 0.0) {
            return Ok(None);
        }
        let m2 = 2.0 * c[2] + x * (6.0 * c[3] + x * (12.0 * c[4] + x * 20.0 * c[5]));
        let m3 = 6.0 * c[3] + x * (24.0 * c[4] + x * 60.0 * c[5]);
        let inv = 1.0 / d1;
        let mut dx = -res * inv;
        for _ in 0..2 {
            dx = -(res + dx * dx * (0.5 * m2 + dx * m3 * (1.0 / 6.0))) * inv;
        }
        if !(dx.abs() < ACCEPT_STEP) {
            // Not yet exact: probe again at the corrected point.
            if !(dx.abs() < MAX_SERIES_STEP) {
                return Ok(None);
            }
            return Err(x + dx);
        }
        let end = x + dx;
        if !(end.abs() < SEARCH_LIMIT && nz - dx.abs() > self.cos_tilt) {
            return Ok(None);
        }
        // At the end: both links reach their rails and the other
        // slider is strictly inside (both residuals clear of 0).
        let margin = 1e-10;
        let di = [d[0].v + d[0].d * dx, d[1].v + d[1].d * dx];
        let zi = [z[0].v + z[0].d * dx, z[1].v + z[1].d * dx];
        for i in 0..2 {
            let qe = u * di[i];
            if !(qe * qe - 2.0 * h * u * zi[i] + self.k0 > margin) {
                return Ok(None);
            }
        }
        let r_hi = h * zi[o] - hi * di[o] + self.k_hi;
        let r_lo = h * zi[o] - lo * di[o] + self.k_lo;
        if !(r_hi > margin && r_lo < -margin) {
            return Ok(None);
        }
        Ok(Some(end))
    }
}

impl X360 {
    /// Slider positions and derivatives along cockpit pitch (`along_roll ==
    /// false`) or roll at the cockpit angles `(yaw, pitch, roll)`.
    #[inline(always)]
    fn probe(
        &self,
        sa: f64,
        ca: f64,
        x: f64,
        fixed: (f64, f64),
        along_roll: bool,
    ) -> Option<Probe> {
        let g = self.geometry();
        let (sx, cx) = Dual::sin_cos_of(x, 1.0);
        let (sf, cf) = (Dual::new(fixed.0, 0.0), Dual::new(fixed.1, 0.0));
        let (sb, cb, sg, cg) = if along_roll {
            (sf, cf, sx, cx)
        } else {
            (sx, cx, sf, cf)
        };
        if !(cb.v * cg.v > self.x2().cos_tilt_limit()) {
            // Beyond the tilt of the workspace connected to home.
            return None;
        }
        let (d, z) = cockpit_dirs(g, sa, ca, sb, cb, sg, cg);
        let p = positions_from_dirs(g, d, z).ok()?;
        let (lo, hi) = (g.p_min(), g.p_max());
        let mut gv = f64::NEG_INFINITY;
        let mut dg = 0.0;
        for q in &p {
            if q.v - hi > gv {
                gv = q.v - hi;
                dg = q.d;
            }
            if lo - q.v > gv {
                gv = lo - q.v;
                dg = -q.d;
            }
        }
        Some(Probe {
            x,
            p: [p[0].v, p[1].v],
            dp: [p[0].d, p[1].d],
            g: gv,
            dg,
        })
    }

    /// The series of the plate-joint direction terms along the axis about 0
    /// (no trigonometric calls: the series of sin and cos are known), if 0 is
    /// reachable (inside the tilt limit and the stroke).
    #[inline(always)]
    fn series_at_zero(
        &self,
        sa: f64,
        ca: f64,
        fixed: (f64, f64),
        along_roll: bool,
    ) -> Option<AxisSeries> {
        let g = self.geometry();
        if !(fixed.1 > self.x2().cos_tilt_limit()) {
            return None;
        }
        let (sx, cx) = Jet::<SERIES>::sin_cos_at_zero();
        let (nx, ny, nz) = axis_normal(sa, ca, sx, cx, fixed, along_roll);
        let (d, z) = dirs_from_normal(g, nx, ny, nz);
        let p = positions_from_dirs(g, [d[0].0[0], d[1].0[0]], [z[0].0[0], z[1].0[0]]).ok()?;
        let (lo, hi) = (g.p_min(), g.p_max());
        if !p.iter().all(|&q| q >= lo && q <= hi) {
            return None;
        }
        Some(AxisSeries {
            d: [d[0].0, d[1].0],
            z: [z[0].0, z[1].0],
            p,
        })
    }

    /// Direction terms `(d_i, z_i)` and their derivatives at `x` along the
    /// axis, and `n_z`; `None` beyond the tilt limit.
    #[inline(always)]
    fn dirs_probe(
        &self,
        sa: f64,
        ca: f64,
        x: f64,
        fixed: (f64, f64),
        along_roll: bool,
    ) -> Option<([Dual; 2], [Dual; 2], f64)> {
        let (sx, cx) = Dual::sin_cos_of(x, 1.0);
        let (nx, ny, nz) = axis_normal(sa, ca, sx, cx, fixed, along_roll);
        if !(nz.v > self.x2().cos_tilt_limit()) {
            return None;
        }
        let (d, z) = dirs_from_normal(self.geometry(), nx, ny, nz);
        Some((d, z, nz.v))
    }

    /// Both ends `[lo, hi]` of the piece around the reachable origin, from
    /// the series there; an end is `None` where the caller must fall back to
    /// [`X360::edge`].
    ///
    /// Slider `i` sits at the stroke end `E` exactly where the closure
    /// residual `R_E = h·z_i − E·d_i + (h² + u² + E² − ℓ²)/(2u)` vanishes
    /// (`R_E > 0` while `p_i < E`, for `E` above the smaller closure root):
    /// unlike `p_i`, which has a square-root branch point within ~0.25 rad,
    /// `R_E` is smooth far out, so its series at 0 predicts the crossing to
    /// ~1e-7 rad (series reversion, polished by one Newton step on the
    /// series). One exact probe there and one cubic correction step (exact
    /// value and slope, the series' curvature) finish it; a second or third
    /// probe only when the correction is not yet below [`ACCEPT_STEP`].
    ///
    /// An end is `None` when any check fails: no slider moving toward an
    /// end, a prediction out of range or inconsistent, a correction too large
    /// to trust the series, the other slider, a link's reach or the tilt
    /// limit near the end.
    #[inline(always)]
    fn series_ends(
        &self,
        s: &AxisSeries,
        sa: f64,
        ca: f64,
        fixed: (f64, f64),
        along_roll: bool,
        tally: &impl Tally,
    ) -> [Option<f64>; 2] {
        let gp = self.geometry().params();
        let (h, u, l) = (gp.pivot_height, gp.plate_radius, gp.link_length);
        let (lo, hi) = (gp.p_min, gp.p_max);
        let k_end = |e: f64| (h * h + u * u + e * e - l * l) / (2.0 * u);
        let (k_lo, k_hi) = (k_end(lo), k_end(hi));
        // Residual series (in x) of slider i at the end it meets going down
        // (r[i][0]) and going up (r[i][1]) the axis; sign of p_i' = sign of
        // p_i·d_i' − h·z_i'. `k_ends` holds `k_end` of each of those ends.
        let mut r = [[[0.0; SERIES]; 2]; 2];
        let mut ends = [[0.0; 2]; 2];
        let mut k_ends = [[0.0; 2]; 2];
        for i in 0..2 {
            let rising = s.p[i] * s.d[i][1] - h * s.z[i][1] > 0.0;
            (ends[i], k_ends[i]) = if rising {
                ([lo, hi], [k_lo, k_hi])
            } else {
                ([hi, lo], [k_hi, k_lo])
            };
            for j in 0..2 {
                let e = ends[i][j];
                for (k, rk) in r[i][j].iter_mut().enumerate() {
                    *rk = h * s.z[i][k] - e * s.d[i][k];
                }
                r[i][j][0] += k_ends[i][j];
            }
        }
        // The nearest predicted root on each side: x = w·(1 + …) by series
        // reversion, w = −R(0)/R'(0).
        let mut x1 = [f64::NEG_INFINITY, f64::INFINITY];
        let mut active = [0usize; 2];
        for (j, dir) in [(0, -1.0), (1, 1.0)] {
            for (i, ri) in r.iter().enumerate() {
                let c = &ri[j];
                let b1 = c[1];
                // Heading for 0 in this direction.
                if !(b1 * c[0] * dir < 0.0) {
                    continue;
                }
                let inv = 1.0 / b1;
                let w = -c[0] * inv;
                let (q2, q3, q4, q5) = (c[2] * inv, c[3] * inv, c[4] * inv, c[5] * inv);
                if !((q2 * w).abs() < 0.5) {
                    continue;
                }
                let q22 = q2 * q2;
                let r2 = -q2;
                let r3 = 2.0 * q22 - q3;
                let r4 = 5.0 * q2 * q3 - q4 - 5.0 * q22 * q2;
                let r5 = 6.0 * q2 * q4 + 3.0 * q3 * q3 + 14.0 * q22 * q22 - q5 - 21.0 * q22 * q3;
                let mut x = w * (1.0 + w * (r2 + w * (r3 + w * (r4 + w * r5))));
                let (v, d) = horner(c, x);
                if !(d * b1 > 0.0) {
                    continue;
                }
                x -= v / d;
                if x * dir > 0.0 && x * dir < x1[j] * dir {
                    x1[j] = x;
                    active[j] = i;
                }
            }
        }
        let k0 = l * l - h * h - u * u;
        // Where end j's exact probes start, if its prediction can be used.
        let first = |j: usize| -> Option<f64> {
            let x1 = x1[j];
            if !(x1.abs() < SEARCH_LIMIT) {
                return None;
            }
            // Halfway there, the series keeps the other slider inside.
            let ro = &r[1 - active[j]][j];
            if !(horner(ro, 0.5 * x1).0 * ro[0] > 0.0) {
                return None;
            }
            Some(x1)
        };
        let ctx = EndRounds {
            r: &r,
            ends: &ends,
            k_ends: &k_ends,
            active,
            h,
            u,
            lo,
            hi,
            k_lo,
            k_hi,
            k0,
            cos_tilt: self.x2().cos_tilt_limit(),
        };
        // Both ends' first probes side by side (independent), then their
        // corrections; a further probe only where one is not yet exact.
        let x = [first(0), first(1)];
        let probe = |x: Option<f64>| {
            x.and_then(|x| {
                tally.add(|s| s.series_probes += 1);
                self.dirs_probe(sa, ca, x, fixed, along_roll)
            })
        };
        let pr = [probe(x[0]), probe(x[1])];
        let mut out = [None; 2];
        for j in 0..2 {
            let Some(x) = x[j] else { continue };
            let mut step = ctx.round(j, x, pr[j]);
            let mut probes = 1;
            while let Err(x) = step {
                if probes == MAX_SERIES_PROBES {
                    step = Ok(None);
                    break;
                }
                step = ctx.round(j, x, probe(Some(x)));
                probes += 1;
            }
            out[j] = step.unwrap_or(None);
        }
        out
    }

    /// The reachable interval along one cockpit axis.
    #[inline(always)]
    fn axis_interval(&self, yaw: &Angle, fixed: &Angle, along_roll: bool) -> Interval {
        self.axis_interval_counted(yaw, fixed, along_roll, &())
    }

    /// [`X360::pitch_interval_at`](Workspace::pitch_interval_at) at `yaw`
    /// and `roll` (rad), adding the work it did to `stats`.
    pub fn pitch_interval_with_stats(
        &self,
        yaw: f64,
        roll: f64,
        stats: &mut SearchStats,
    ) -> Interval {
        let cell = Cell::new(*stats);
        let i = self.axis_interval_counted(&Angle::new(yaw), &Angle::new(roll), false, &cell);
        *stats = cell.get();
        i
    }

    /// [`X360::roll_interval_at`](Workspace::roll_interval_at) at `yaw` and
    /// `pitch` (rad), adding the work it did to `stats`.
    pub fn roll_interval_with_stats(
        &self,
        yaw: f64,
        pitch: f64,
        stats: &mut SearchStats,
    ) -> Interval {
        let cell = Cell::new(*stats);
        let i = self.axis_interval_counted(&Angle::new(yaw), &Angle::new(pitch), true, &cell);
        *stats = cell.get();
        i
    }

    /// [`X360::axis_interval`], counting its work into `tally`.
    #[inline(always)]
    fn axis_interval_counted(
        &self,
        yaw: &Angle,
        fixed: &Angle,
        along_roll: bool,
        tally: &impl Tally,
    ) -> Interval {
        tally.add(|s| s.searches += 1);
        if !(yaw.rad().is_finite() && fixed.rad().is_finite()) {
            return EMPTY_INTERVAL;
        }
        let (sa, ca) = yaw.sin_cos();
        let fixed = fixed.sin_cos();
        let probe = |x: f64| {
            tally.add(|s| s.fallback_probes += 1);
            self.probe(sa, ca, x, fixed, along_roll)
        };
        if let Some(series) = self.series_at_zero(sa, ca, fixed, along_roll) {
            // The usual case: 0 is reachable and the series there predicts
            // both ends closely; one exact probe per end finishes them.
            let [lo, hi] = self.series_ends(&series, sa, ca, fixed, along_roll, tally);
            let found = lo.is_some() as u32 + hi.is_some() as u32;
            tally.add(|s| {
                s.series_ends += found;
                s.fallback_edges += 2 - found;
            });
            if let (Some(lo), Some(hi)) = (lo, hi) {
                return Interval::new(lo, hi);
            }
            let start = series.probe(self.geometry());
            let lo = lo.unwrap_or_else(|| self.edge(&probe, start, -1.0));
            let hi = hi.unwrap_or_else(|| self.edge(&probe, start, 1.0));
            return Interval::new(lo, hi);
        }
        tally.add(|s| s.start_searches += 1);
        let Some(start) = self.find_inside(&probe) else {
            return EMPTY_INTERVAL;
        };
        tally.add(|s| s.fallback_edges += 2);
        let lo = self.edge(&probe, start, -1.0);
        let hi = self.edge(&probe, start, 1.0);
        Interval::new(lo, hi)
    }

    /// A reachable point on the axis: 0 if reachable, else a few linearised
    /// jumps toward the feasible set, else a coarse scan outward from 0.
    fn find_inside(&self, probe: &impl Fn(f64) -> Option<Probe>) -> Option<Probe> {
        let (lo, hi) = (self.geometry().p_min(), self.geometry().p_max());
        let mut x = 0.0;
        for _ in 0..6 {
            let Some(pr) = probe(x) else { break };
            if pr.g <= 0.0 {
                return Some(pr);
            }
            // Linearised feasible step interval.
            let mut win = Interval::EVERYTHING;
            for i in 0..2 {
                let (p, d) = (pr.p[i], pr.dp[i]);
                if d.abs() < 1e-12 {
                    if p < lo || p > hi {
                        win = EMPTY_INTERVAL;
                    }
                    continue;
                }
                let (a, b) = ((lo - p) / d, (hi - p) / d);
                win = win.intersect(&Interval::new(a.min(b), a.max(b)));
            }
            if win.is_empty() {
                break;
            }
            let step = 0.5 * (win.lo.max(-MAX_STEP) + win.hi.min(MAX_STEP));
            x = (x + step).clamp(-SEARCH_LIMIT, SEARCH_LIMIT);
        }
        const N: usize = 40;
        for k in 1..=N {
            for sgn in [1.0, -1.0] {
                let x = sgn * SEARCH_LIMIT * k as f64 / N as f64;
                if let Some(pr) = probe(x) {
                    if pr.g <= 0.0 {
                        return Some(pr);
                    }
                }
            }
        }
        None
    }

    /// The end of the reachable piece from `start` (inside) in direction
    /// `dir` (±1), by safeguarded Newton on the active stroke constraint.
    fn edge(&self, probe: &impl Fn(f64) -> Option<Probe>, start: Probe, dir: f64) -> f64 {
        let (lo, hi) = (self.geometry().p_min(), self.geometry().p_max());
        let limit = dir * SEARCH_LIMIT;
        let mut a = start.x; // last inside point
        let mut b: Option<f64> = None; // first known outside point
        let mut cur = Some(start);
        for _ in 0..60 {
            let proposal = match cur {
                Some(c) if c.g <= 0.0 => {
                    // From inside: the nearest predicted stroke crossing ahead.
                    let mut step = f64::INFINITY;
                    for i in 0..2 {
                        let d = c.dp[i] * dir;
                        let t = if d > 0.0 {
                            (hi - c.p[i]) / d
                        } else if d < 0.0 {
                            (lo - c.p[i]) / d
                        } else {
                            f64::INFINITY
                        };
                        step = step.min(t.max(0.0));
                    }
                    if step < CONVERGED_STEP {
                        // Newton converges quadratically: the predicted
                        // crossing is exact to ~1e-12 rad.
                        return c.x + dir * step;
                    }
                    Some(c.x + dir * step.min(MAX_STEP))
                }
                Some(c) if c.dg != 0.0 => {
                    // From outside: Newton on the violated constraint.
                    let step = -c.g / c.dg;
                    if step.abs() < CONVERGED_STEP && (step * dir) < 0.0 {
                        return c.x + step;
                    }
                    Some(c.x + step.clamp(-MAX_STEP, MAX_STEP))
                }
                _ => None,
            };
            // Keep the proposal strictly between the inside point and the
            // outside point (bisect otherwise).
            let far = b.unwrap_or(limit);
            let between = |x: f64| (x - a) * dir > 0.0 && (far - x) * dir > 0.0;
            let x = match proposal {
                Some(x) if between(x) => x,
                Some(x) if b.is_none() && (x - limit) * dir >= 0.0 => {
                    // Predicted beyond the search limit: test the limit itself.
                    limit
                }
                _ => 0.5 * (a + far),
            };
            let prev = cur.map_or(a, |c| c.x);
            cur = probe(x);
            match cur {
                Some(c) if c.g <= 0.0 => {
                    a = x;
                    if x == limit {
                        return limit;
                    }
                }
                _ => b = Some(x),
            }
            let done_step = (x - prev).abs() < 1e-12;
            let done_bracket = b.is_some_and(|bx| (bx - a).abs() < 1e-12);
            if done_step || done_bracket {
                break;
            }
        }
        match cur {
            Some(c) if c.g <= 1e-13 => c.x,
            _ => a,
        }
    }

    /// Largest cockpit pitch and roll rates `[|β̇|max, |γ̇|max]` (rad/s) at
    /// `pose`, each with the other angles held, such that no slider exceeds
    /// the slider speed limit: `v_max / max_i |∂p_i/∂x|`. Moving both axes at
    /// once at these rates may exceed the limit (the slider rates add).
    /// `[0, 0]` when a link cannot reach its rail at `pose` or the pose is
    /// tilted beyond [`X2::tilt_limit`].
    pub fn axis_rate_limits(&self, pose: &EulerPose) -> [f64; 2] {
        self.axis_rate_limits_at(&PoseAngles::new(pose))
    }

    /// [`X360::axis_rate_limits`] (rad/s) with the pose's sines and cosines
    /// shared: both derivatives come from one pass of a two-lane dual number
    /// (each lane the single-derivative probe along its axis).
    pub fn axis_rate_limits_at(&self, pose: &PoseAngles) -> [f64; 2] {
        if !pose.pose().is_finite() {
            return [0.0, 0.0];
        }
        let (sa, ca) = pose.yaw.sin_cos();
        let (sp, cp) = pose.pitch.sin_cos();
        let (sr, cr) = pose.roll.sin_cos();
        // Lane 0 along pitch, lane 1 along roll (d/dx sin x = cos x, ...).
        let sb = Dual2::new(sp, [cp * 1.0, 0.0]);
        let cb = Dual2::new(cp, [-sp * 1.0, 0.0]);
        let sg = Dual2::new(sr, [0.0, cr * 1.0]);
        let cg = Dual2::new(cr, [0.0, -sr * 1.0]);
        if !(cb.v * cg.v > self.x2().cos_tilt_limit()) {
            // Beyond the tilt of the workspace connected to home.
            return [0.0, 0.0];
        }
        let g = self.geometry();
        let (d, z) = cockpit_dirs(g, sa, ca, sb, cb, sg, cg);
        let Ok(p) = positions_from_dirs(g, d, z) else {
            return [0.0, 0.0];
        };
        let v = self.slider_speed();
        let mut out = [0.0; 2];
        for (k, o) in out.iter_mut().enumerate() {
            let m = p[0].d[k].abs().max(p[1].d[k].abs());
            *o = if m > 0.0 { v / m } else { f64::INFINITY };
        }
        out
    }
}

/// The X-360 workspace in cockpit Euler angles (docs/design.md sections 4–5).
///
/// * `pitch_interval(yaw, roll)`: cockpit pitch reachable at that cockpit
///   yaw and roll, via the X-360 split and the stroke `[p_min, p_max]`;
/// * `roll_interval(yaw, pitch)`: likewise for roll;
/// * `yaw_interval()`: the turntable range (cockpit yaw equals the turntable
///   angle at level; under tilt they differ by the split's twist);
/// * `rate_limits(pose)`: [`X360::axis_rate_limits`].
///
/// Empty intervals are [`EMPTY_INTERVAL`]; nothing here returns NaN or
/// allocates.
impl Workspace for X360 {
    #[inline]
    fn pitch_interval(&self, yaw: f64, roll: f64) -> Interval {
        self.axis_interval(&Angle::new(yaw), &Angle::new(roll), false)
    }
    #[inline]
    fn roll_interval(&self, yaw: f64, pitch: f64) -> Interval {
        self.axis_interval(&Angle::new(yaw), &Angle::new(pitch), true)
    }
    fn yaw_interval(&self) -> Interval {
        self.geometry().turntable_range()
    }
    #[inline]
    fn rate_limits(&self, pose: &EulerPose) -> [f64; 2] {
        self.axis_rate_limits(pose)
    }
    #[inline]
    fn pitch_interval_at(&self, yaw: &Angle, roll: &Angle) -> Interval {
        self.axis_interval(yaw, roll, false)
    }
    #[inline]
    fn roll_interval_at(&self, yaw: &Angle, pitch: &Angle) -> Interval {
        self.axis_interval(yaw, pitch, true)
    }
    #[inline]
    fn rate_limits_at(&self, pose: &PoseAngles) -> [f64; 2] {
        self.axis_rate_limits_at(pose)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trig_roots_solve_the_equation() {
        let (r, n) = trig_roots(0.3, -0.4, 0.1);
        assert_eq!(n, 2);
        for x in r {
            assert!((0.3 * x.cos() - 0.4 * x.sin() - 0.1).abs() < 1e-14);
        }
        assert_eq!(trig_roots(0.3, 0.4, 0.6).1, 0);
    }

    /// The rate limits one axis at a time, each from its own
    /// single-derivative probe (what the two-lane pass must equal).
    fn rate_limits_by_probes(seat: &X360, pose: &EulerPose) -> [f64; 2] {
        if !pose.is_finite() {
            return [0.0, 0.0];
        }
        let (sa, ca) = pose.yaw.sin_cos();
        let mut out = [0.0; 2];
        for (k, (x, fixed, along_roll)) in [
            (pose.pitch, pose.roll, false),
            (pose.roll, pose.pitch, true),
        ]
        .into_iter()
        .enumerate()
        {
            match seat.probe(sa, ca, x, fixed.sin_cos(), along_roll) {
                Some(pr) => {
                    let m = pr.dp[0].abs().max(pr.dp[1].abs());
                    out[k] = if m > 0.0 {
                        seat.slider_speed() / m
                    } else {
                        f64::INFINITY
                    };
                }
                None => return [0.0, 0.0],
            }
        }
        out
    }

    #[test]
    fn two_lane_rate_limits_equal_the_single_axis_probes_bit_for_bit() {
        let seat = X360::table1();
        let mut n_inside = 0;
        for iy in 0..41 {
            for ip in 0..41 {
                for ir in 0..41 {
                    let pose = EulerPose::new(
                        -3.5 + 7.0 * iy as f64 / 40.0,
                        -0.8 + 1.6 * ip as f64 / 40.0,
                        -0.8 + 1.6 * ir as f64 / 40.0,
                    );
                    let want = rate_limits_by_probes(&seat, &pose);
                    let got = seat.axis_rate_limits(&pose);
                    assert_eq!(want.map(f64::to_bits), got.map(f64::to_bits), "{pose:?}");
                    n_inside += (got[0] > 0.0) as usize;
                }
            }
        }
        assert!(n_inside > 1000, "{n_inside}");
        for bad in [f64::NAN, f64::INFINITY] {
            let pose = EulerPose::new(0.1, bad, 0.0);
            assert_eq!(seat.axis_rate_limits(&pose), [0.0, 0.0]);
        }
    }

    #[test]
    fn shared_angles_give_the_same_answers() {
        let seat = X360::table1();
        for k in 0..200 {
            let t = k as f64 / 200.0;
            let pose = EulerPose::new(-3.0 + 6.0 * t, 0.3 * (7.0 * t).sin(), 0.3 * (5.0 * t).cos());
            // Sines computed beforehand (as the stage shares them) or not.
            let fresh = PoseAngles::new(&pose);
            let used = PoseAngles::new(&pose);
            used.yaw.sin_cos();
            used.pitch.sin_cos();
            used.roll.sin_cos();
            for a in [&fresh, &used] {
                let pi = seat.pitch_interval_at(&a.yaw, &a.roll);
                let ri = seat.roll_interval_at(&a.yaw, &a.pitch);
                assert_eq!(pi, seat.pitch_interval(pose.yaw, pose.roll));
                assert_eq!(ri, seat.roll_interval(pose.yaw, pose.pitch));
                assert_eq!(seat.rate_limits_at(a), seat.rate_limits(&pose));
                assert_eq!(seat.inverse_at(a), seat.inverse(&pose));
            }
        }
    }

    /// The probe the fallback starts from when 0 is reachable
    /// ([`AxisSeries::probe`], from the series' first two coefficients) is
    /// the exact probe at 0 ([`X360::probe`], dual numbers through the trig
    /// functions): slider positions, slopes, the violation and the slope of
    /// its active piece. Yaw 0 at fixed 0 is included: there both sliders sit
    /// at the same place along roll, with opposite slopes, so the tie in the
    /// active piece must break the same way.
    #[test]
    fn the_series_start_probe_is_the_exact_probe_at_the_origin() {
        let seat = X360::table1();
        let g = seat.geometry();
        let mut n = 0;
        for iy in -12..=12 {
            let yaw = 0.25 * iy as f64;
            let (sa, ca) = f64::sin_cos(yaw);
            for ix in -40..=40 {
                let fixed = f64::sin_cos(0.005 * ix as f64);
                for along_roll in [false, true] {
                    let Some(series) = seat.series_at_zero(sa, ca, fixed, along_roll) else {
                        continue;
                    };
                    let got = series.probe(g);
                    let want = seat.probe(sa, ca, 0.0, fixed, along_roll).unwrap();
                    let at = (yaw, ix, along_roll);
                    assert_eq!(got.x, 0.0);
                    for i in 0..2 {
                        assert!((got.p[i] - want.p[i]).abs() < 1e-15, "{at:?}");
                        assert!((got.dp[i] - want.dp[i]).abs() < 1e-14, "{at:?}");
                    }
                    assert!((got.g - want.g).abs() < 1e-15, "{at:?}");
                    assert!(got.g <= 0.0, "{at:?}");
                    assert!((got.dg - want.dg).abs() < 1e-14, "{at:?}");
                    n += 1;
                }
            }
        }
        assert!(n > 2500, "{n}");
    }

    #[test]
    fn closed_form_ends_sit_on_the_stroke() {
        let x2 = X2::table1();
        let g = *x2.geometry();
        for roll in [-0.1, 0.0, 0.05] {
            let i = x2.pitch_interval_at_roll(roll);
            for end in [i.lo, i.hi] {
                let p = x2.closure_positions(BaseAngles::new(end, roll)).unwrap();
                let on = p
                    .iter()
                    .any(|&q| (q - g.p_min()).abs() < 1e-12 || (q - g.p_max()).abs() < 1e-12);
                assert!(on, "roll {roll}: end {end} gives {p:?}");
            }
        }
    }
}
