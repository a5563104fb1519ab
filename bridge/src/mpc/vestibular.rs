//! Vestibular models for the MPC's cost, local until the shared ones in
//! `cueing::perception` are in (docs/design.md §7).
//!
//! Canals `τa·τL·s² / ((1+τa s)(1+τL s)(1+τS s))` and otoliths
//! `K(1+τa s)/((1+τL s)(1+τS s))`, discretised with the bilinear transform
//! and run in transposed direct form II.

/// Canal model constants (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanalParams {
    /// Adaptation time constant τa, s.
    pub tau_a_s: f64,
    /// Long time constant τL for roll, s.
    pub tau_l_roll_s: f64,
    /// Long time constant τL for pitch, s.
    pub tau_l_pitch_s: f64,
    /// Long time constant τL for yaw, s.
    pub tau_l_yaw_s: f64,
    /// Short time constant τS, s.
    pub tau_s_s: f64,
}

/// Otolith model constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OtolithParams {
    /// Gain K, dimensionless.
    pub gain: f64,
    /// Lead time constant τa, s.
    pub tau_a_s: f64,
    /// Long time constant τL, s.
    pub tau_l_s: f64,
    /// Short time constant τS, s.
    pub tau_s_s: f64,
}

/// Perception thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Roll rate, rad/s.
    pub roll_rad_s: f64,
    /// Pitch rate, rad/s.
    pub pitch_rad_s: f64,
    /// Yaw rate, rad/s.
    pub yaw_rad_s: f64,
    /// Specific force along x and y, m/s².
    pub force_xy_mps2: f64,
    /// Specific force along z, m/s².
    pub force_z_mps2: f64,
}

/// Every constant of the vestibular models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptionParams {
    /// Semicircular canals.
    pub canal: CanalParams,
    /// Otoliths.
    pub otolith: OtolithParams,
    /// Thresholds.
    pub thresholds: Thresholds,
}

impl Default for PerceptionParams {
    fn default() -> Self {
        Self {
            canal: CanalParams {
                tau_a_s: 30.0,
                tau_l_roll_s: 6.1,
                tau_l_pitch_s: 5.3,
                tau_l_yaw_s: 10.2,
                tau_s_s: 0.1,
            },
            otolith: OtolithParams {
                gain: 0.4,
                tau_a_s: 13.2,
                tau_l_s: 5.33,
                tau_s_s: 0.66,
            },
            thresholds: Thresholds {
                roll_rad_s: 2.04f64.to_radians(),
                pitch_rad_s: 2.07f64.to_radians(),
                yaw_rad_s: 1.5f64.to_radians(),
                force_xy_mps2: 0.17,
                force_z_mps2: 0.28,
            },
        }
    }
}

/// A discrete filter of order ≤ 3 (transposed direct form II).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tf3 {
    b: [f64; 4],
    a: [f64; 4],
    s: [f64; 3],
}

/// Product of polynomials in `z⁻¹` (ascending), truncated to degree 3.
fn mul(p: &[f64; 4], q: &[f64; 4]) -> [f64; 4] {
    let mut r = [0.0; 4];
    for i in 0..4 {
        for j in 0..4 - i {
            r[i + j] += p[i] * q[j];
        }
    }
    r
}

/// The bilinear transform of `Σ n_k s^k / Σ d_k s^k` (ascending in s,
/// degree ≤ 3) at period `t`, normalised so that `a[0] = 1`.
fn bilinear(n: [f64; 4], d: [f64; 4], t: f64) -> Tf3 {
    let c = 2.0 / t;
    let minus = [1.0, -1.0, 0.0, 0.0];
    let plus = [1.0, 1.0, 0.0, 0.0];
    let (mut b, mut a) = ([0.0; 4], [0.0; 4]);
    for k in 0..4 {
        let mut term = [1.0, 0.0, 0.0, 0.0];
        for _ in 0..k {
            term = mul(&term, &minus);
        }
        for _ in k..3 {
            term = mul(&term, &plus);
        }
        let ck = c.powi(k as i32);
        for i in 0..4 {
            b[i] += n[k] * ck * term[i];
            a[i] += d[k] * ck * term[i];
        }
    }
    let a0 = a[0];
    for i in 0..4 {
        b[i] /= a0;
        a[i] /= a0;
    }
    Tf3 { b, a, s: [0.0; 3] }
}

/// `(1 + x s)(1 + y s)` … as ascending coefficients in s.
fn lags(taus: &[f64]) -> [f64; 4] {
    let mut p = [1.0, 0.0, 0.0, 0.0];
    for &tau in taus {
        let mut r = [0.0; 4];
        for i in 0..4 {
            r[i] += p[i];
            if i + 1 < 4 {
                r[i + 1] += tau * p[i];
            }
        }
        p = r;
    }
    p
}

impl Tf3 {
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

    fn reset_steady(&mut self, u: f64) {
        let y = self.dc_gain() * u;
        self.s[2] = self.b[3] * u - self.a[3] * y;
        self.s[1] = self.b[2] * u - self.a[2] * y + self.s[2];
        self.s[0] = self.b[1] * u - self.a[1] * y + self.s[1];
    }
}

/// A semicircular-canal model: angular velocity (rad/s) in, perceived
/// angular velocity (rad/s) out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Canal(Tf3);

impl Canal {
    /// The canal with long time constant `tau_l` (s) at period `t` (s).
    pub fn new(p: &CanalParams, tau_l: f64, t: f64) -> Self {
        let n = [0.0, 0.0, p.tau_a_s * tau_l, 0.0];
        Canal(bilinear(n, lags(&[p.tau_a_s, tau_l, p.tau_s_s]), t))
    }

    /// One tick: the perceived value, rad/s.
    #[inline]
    pub fn step(&mut self, w: f64) -> f64 {
        self.0.step(w)
    }

    /// Steady state on a constant input (rad/s).
    pub fn reset_steady(&mut self, w: f64) {
        self.0.reset_steady(w)
    }
}

/// An otolith model: specific force (m/s²) in, perceived specific force
/// (m/s²) out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Otolith(Tf3);

impl Otolith {
    /// The otolith at period `t` (s).
    pub fn new(p: &OtolithParams, t: f64) -> Self {
        let n = [p.gain, p.gain * p.tau_a_s, 0.0, 0.0];
        Otolith(bilinear(n, lags(&[p.tau_l_s, p.tau_s_s]), t))
    }

    /// One tick: the perceived value, m/s².
    #[inline]
    pub fn step(&mut self, f: f64) -> f64 {
        self.0.step(f)
    }

    /// Steady state on a constant input (m/s²).
    pub fn reset_steady(&mut self, f: f64) {
        self.0.reset_steady(f)
    }
}
