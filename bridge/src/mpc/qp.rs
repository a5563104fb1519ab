//! One axis's receding-horizon QP (docs/design.md §8).
//!
//! The decision is the axis's angular acceleration, held over `n` blocks of
//! ticks (move blocking: short blocks first, long ones at the end of the
//! horizon). Everything is linear, so every predicted signal is its free
//! response (no acceleration from now on) plus a fixed matrix times the
//! blocked accelerations `u`. The matrices depend only on the model, so the
//! QP's `P` and `A` are built once; each tick only the free response, hence
//! `q` and the constraint bounds `b`, change, and the solver is updated in
//! place (no allocation, the same sparsity pattern).
//!
//! ```text
//! minimise  Σ_s [ (e_f,s/τ_f)² + (e_ω,s/τ_ω)² + λ_h·(θ_s/θ_h)² + λ_a·(u_s/α_max)² ]
//! subject to θ at every block end in the position interval,
//!            |θ̇| at every block end ≤ the rate bound,
//!            |u_i| ≤ the acceleration bound,
//! ```
//! over the ticks `s` of the horizon, `e_f`, `e_ω` the perceived
//! specific-force and angular-velocity errors and `τ` their thresholds.

use super::model::{AxisModel, AxisState, ErrorFilters, HeadMotion};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus, SupportedConeT,
};
use cueing::bounds::Interval;
use cueing::frames::MotionInput;

/// A bound standing in for an infinite interval end in the QP, rad or rad/s
/// (the solver wants finite data).
const FINITE: f64 = 1e6;

/// The cost weights and horizon of the MPC.
#[derive(Debug, Clone, PartialEq)]
pub struct MpcWeights {
    /// Home pull `λ_h`, dimensionless per tick, on `(θ/θ_h)²`: a held
    /// angle the rider does not feel (yaw, or a tilt the otoliths have
    /// adapted to) still costs, so the seat washes out and keeps its
    /// stroke. Default 0.02.
    pub home: f64,
    /// The angle `θ_h` the home pull is normalised by, rad. Default 0.2.
    pub home_scale_rad: f64,
    /// Acceleration regulariser `λ_a`, dimensionless per tick, on
    /// `(u/α_max)²`: keeps `P` positive definite where a channel is blind
    /// (yaw has no otolith term) and the motion smooth. Default 0.01.
    pub accel: f64,
}

impl Default for MpcWeights {
    fn default() -> Self {
        Self {
            home: 0.02,
            home_scale_rad: 0.2,
            accel: 0.01,
        }
    }
}

/// Block lengths of the default horizon at a 10 ms period, ticks (2 s in
/// 15 blocks).
pub const BLOCKS_AT_10MS: [usize; 15] = [1, 1, 2, 3, 4, 6, 8, 10, 12, 15, 18, 22, 26, 32, 40];

/// Block lengths (ticks) for period `t` (s): the durations of
/// [`BLOCKS_AT_10MS`], at least one tick each.
pub fn blocks_for_period(t: f64) -> Vec<usize> {
    BLOCKS_AT_10MS
        .iter()
        .map(|&b| ((b as f64 * 0.01 / t).round() as usize).max(1))
        .collect()
}

/// The limits one axis plans in at a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisLimits {
    /// Position interval, rad (held over the horizon).
    pub position: Interval,
    /// Rate bound, rad/s.
    pub rate: f64,
    /// Acceleration bound, rad/s².
    pub accel: f64,
}

/// The QP of one axis, built once, updated every tick.
pub struct AxisQp {
    model: AxisModel,
    /// Ticks per block.
    blocks: Vec<usize>,
    /// The block of every tick of the horizon.
    block_of: Vec<usize>,
    /// Horizon, ticks.
    horizon: usize,
    /// Per-tick weights of `[force, omega, angle]` (1/unit²).
    weights: [f64; 3],
    /// Response of `[force, omega, angle]` at tick `s` to a unit
    /// acceleration in block `i`: `g[c][s·n + i]`.
    g: [Vec<f64>; 3],
    solver: DefaultSolver<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    /// The free response this tick: `[force, omega, angle]` per tick.
    free: [Vec<f64>; 3],
    free_theta_end: Vec<f64>,
    free_rate_end: Vec<f64>,
    /// The weights it was built with.
    w: MpcWeights,
    /// The acceleration bound the regulariser is normalised by, rad/s².
    accel_bound: f64,
    /// Cholesky factor `L` of `P` (row-major, lower triangle).
    chol: Vec<f64>,
    /// `A` column by column (`m` rows each).
    a_dense: Vec<f64>,
    /// The unconstrained optimum, rad/s² per block.
    x: Vec<f64>,
    /// Whether the last plan needed the solver (a constraint was active).
    solved_by_qp: bool,
}

impl std::fmt::Debug for AxisQp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AxisQp")
            .field("axis", &self.model.axis)
            .field("blocks", &self.blocks)
            .finish_non_exhaustive()
    }
}

impl Clone for AxisQp {
    fn clone(&self) -> Self {
        // The solver holds no state between solves that matters: rebuild it.
        AxisQp::new(
            self.model.clone(),
            self.blocks.clone(),
            &self.w,
            self.accel_bound,
        )
    }
}

/// The per-tick simulation of the error filters and the seat.
#[inline]
fn tick(
    m: &AxisModel,
    s: AxisState,
    f: &mut ErrorFilters,
    u: f64,
    r: &HeadMotion,
) -> (AxisState, [f64; 2]) {
    let next = s.advance(u, m.period);
    let h = m.head(&next, u);
    let e = f.step(HeadMotion {
        force: h.force - r.force,
        omega: h.omega - r.omega,
    });
    (next, e)
}

impl AxisQp {
    /// The QP of `model` with `blocks` (ticks each), weights `w` and
    /// acceleration bound `accel` (rad/s², used to normalise the
    /// regulariser).
    pub fn new(model: AxisModel, blocks: Vec<usize>, w: &MpcWeights, accel: f64) -> Self {
        let n = blocks.len();
        let horizon: usize = blocks.iter().sum();
        let block_of: Vec<usize> = blocks
            .iter()
            .enumerate()
            .flat_map(|(i, &len)| std::iter::repeat_n(i, len))
            .collect();
        let weights = [
            if model.otolith.is_some() {
                1.0 / (model.force_threshold * model.force_threshold)
            } else {
                0.0
            },
            1.0 / (model.omega_threshold * model.omega_threshold),
            w.home / (w.home_scale_rad * w.home_scale_rad),
        ];
        // Impulse responses: zero state, zero reference, unit acceleration
        // in one block.
        let mut g = [
            vec![0.0; horizon * n],
            vec![0.0; horizon * n],
            vec![0.0; horizon * n],
        ];
        // Angle and rate at the end of block `j` per unit acceleration in
        // block `i`, `[j·n + i]` (rad and rad/s per rad/s²).
        let mut theta_end = vec![0.0; n * n];
        let mut rate_end = vec![0.0; n * n];
        let zero = HeadMotion::default();
        for i in 0..n {
            let mut s = AxisState::default();
            let mut f = ErrorFilters::new(&model);
            let mut j = 0;
            for k in 0..horizon {
                let u = if block_of[k] == i { 1.0 } else { 0.0 };
                let (next, e) = tick(&model, s, &mut f, u, &zero);
                s = next;
                g[0][k * n + i] = e[0];
                g[1][k * n + i] = e[1];
                g[2][k * n + i] = s.theta;
                if k + 1 == horizon || block_of[k + 1] != block_of[k] {
                    theta_end[j * n + i] = s.theta;
                    rate_end[j * n + i] = s.rate;
                    j += 1;
                }
            }
        }
        // P = Σ_c w_c·G_cᵀ·G_c + R (upper triangle, dense), scaled by 1/H.
        let scale = 1.0 / horizon as f64;
        let reg = w.accel / (accel * accel);
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        for c in 0..n {
            for r in 0..=c {
                let mut v = 0.0;
                for (gc, wc) in g.iter().zip(weights) {
                    for k in 0..horizon {
                        v += wc * gc[k * n + r] * gc[k * n + c];
                    }
                }
                if r == c {
                    v += reg * blocks[c] as f64;
                }
                rowval.push(r);
                nzval.push(v * scale);
            }
            colptr.push(rowval.len());
        }
        // The dense P and its Cholesky factor, for the unconstrained optimum.
        let mut chol = vec![0.0; n * n];
        for c in 0..n {
            for r in 0..=c {
                let v = nzval[colptr[c] + r];
                chol[r * n + c] = v;
                chol[c * n + r] = v;
            }
        }
        cholesky(&mut chol, n);
        let p = CscMatrix::new(n, n, colptr, rowval, nzval);
        // A: [θ_end; −θ_end; v_end; −v_end; I; −I], dense.
        let m = 6 * n;
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        for c in 0..n {
            for blk in 0..6 {
                for j in 0..n {
                    let v = match blk {
                        0 => theta_end[j * n + c],
                        1 => -theta_end[j * n + c],
                        2 => rate_end[j * n + c],
                        3 => -rate_end[j * n + c],
                        4 => f64::from(u8::from(j == c)),
                        _ => -f64::from(u8::from(j == c)),
                    };
                    rowval.push(blk * n + j);
                    nzval.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        let a_dense = nzval.clone();
        let a = CscMatrix::new(m, n, colptr, rowval, nzval);
        let q = vec![0.0; n];
        let b = vec![1.0; m];
        let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(m)];
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings())
            .expect("the MPC's QP data are well formed");
        Self {
            model,
            blocks,
            block_of,
            horizon,
            weights,
            g,
            solver,
            q,
            b,
            free: [vec![0.0; horizon], vec![0.0; horizon], vec![0.0; horizon]],
            free_theta_end: vec![0.0; n],
            free_rate_end: vec![0.0; n],
            w: w.clone(),
            accel_bound: accel,
            chol,
            a_dense,
            x: vec![0.0; n],
            solved_by_qp: false,
        }
    }

    /// The model.
    pub fn model(&self) -> &AxisModel {
        &self.model
    }

    /// Whether the last [`AxisQp::plan`] needed the solver (a constraint
    /// was active at the unconstrained optimum).
    pub fn used_solver(&self) -> bool {
        self.solved_by_qp
    }

    /// Horizon, ticks.
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// The optimal acceleration for the coming tick, rad/s², from the seat
    /// state `s` and error filters `f` now, for the references `refs`
    /// (`refs[k]` pairs with the seat after `k + 1` ticks; past its end the
    /// last one holds; at least one), within `lim`. `None` when the QP has no
    /// solution (the constraints conflict, e.g. a rate bound that fell below
    /// the current rate): the caller then brakes.
    pub fn plan(
        &mut self,
        s: AxisState,
        f: &ErrorFilters,
        refs: &[MotionInput],
        lim: &AxisLimits,
    ) -> Option<f64> {
        let n = self.blocks.len();
        let m = &self.model;
        // Free response.
        let mut st = s;
        let mut fl = *f;
        let mut j = 0;
        let last = refs.len().saturating_sub(1);
        for k in 0..self.horizon {
            let r = m.reference(&refs[k.min(last)]);
            let (next, e) = tick(m, st, &mut fl, 0.0, &r);
            st = next;
            self.free[0][k] = e[0];
            self.free[1][k] = e[1];
            self.free[2][k] = st.theta;
            if k + 1 == self.horizon || self.block_of[k + 1] != self.block_of[k] {
                self.free_theta_end[j] = st.theta;
                self.free_rate_end[j] = st.rate;
                j += 1;
            }
        }
        let scale = 1.0 / self.horizon as f64;
        for i in 0..n {
            let mut v = 0.0;
            for c in 0..3 {
                let (gc, fc) = (&self.g[c], &self.free[c]);
                let mut acc = 0.0;
                for k in 0..self.horizon {
                    acc += gc[k * n + i] * fc[k];
                }
                v += self.weights[c] * acc;
            }
            self.q[i] = v * scale;
        }
        let fin = |x: f64| x.clamp(-FINITE, FINITE);
        let (lo, hi) = (fin(lim.position.lo), fin(lim.position.hi));
        let (rate, acc) = (fin(lim.rate), fin(lim.accel));
        for j in 0..n {
            let (th, v) = (self.free_theta_end[j], self.free_rate_end[j]);
            self.b[j] = hi - th;
            self.b[n + j] = th - lo;
            self.b[2 * n + j] = rate - v;
            self.b[3 * n + j] = rate + v;
            self.b[4 * n + j] = acc;
            self.b[5 * n + j] = acc;
        }
        if !(self.q.iter().chain(&self.b).all(|x| x.is_finite())) {
            return None;
        }
        // The unconstrained optimum −P⁻¹q: when it meets every constraint
        // it is the QP's optimum (convex QP), and the solver is not needed.
        for (x, q) in self.x.iter_mut().zip(&self.q) {
            *x = -q;
        }
        chol_solve(&self.chol, n, &mut self.x);
        let rows = 6 * n;
        let feasible = (0..rows).all(|r| {
            let ax: f64 = (0..n).map(|c| self.a_dense[c * rows + r] * self.x[c]).sum();
            ax <= self.b[r]
        });
        self.solved_by_qp = !feasible;
        if feasible {
            return Some(self.x[0]);
        }
        self.solve_qp()
    }

    /// The solver's answer for the current `q` and `b`: the first block's
    /// acceleration, rad/s².
    fn solve_qp(&mut self) -> Option<f64> {
        self.solver.update_q(&self.q).ok()?;
        self.solver.update_b(&self.b).ok()?;
        self.solver.solve();
        let sol = &self.solver.solution;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let u = sol.x[0];
                u.is_finite().then_some(u)
            }
            _ => None,
        }
    }
}

/// In-place Cholesky `P = L·Lᵀ` of a dense symmetric positive-definite
/// `n × n` matrix (row-major); `L` is left in the lower triangle.
fn cholesky(a: &mut [f64], n: usize) {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        // P ⪰ λ_a·diag(blocks) > 0; guard against round-off all the same.
        let d = d.max(1e-300).sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut v = a[i * n + j];
            for k in 0..j {
                v -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = v / d;
        }
    }
}

/// Solves `L·Lᵀ·x = b` in place (`b` in, `x` out) with the factor of
/// [`cholesky`].
fn chol_solve(l: &[f64], n: usize, x: &mut [f64]) {
    for i in 0..n {
        let mut v = x[i];
        for k in 0..i {
            v -= l[i * n + k] * x[k];
        }
        x[i] = v / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut v = x[i];
        for k in i + 1..n {
            v -= l[k * n + i] * x[k];
        }
        x[i] = v / l[i * n + i];
    }
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .max_iter(100)
        .build()
        .expect("valid solver settings")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mpc::model::Axis;
    use cueing::frames::{Vec3, G0};
    use cueing::perception::PerceptionParams;

    /// Where no constraint is active, the shortcut (−P⁻¹q) is the solver's
    /// optimum; where one is, the solver runs and its answer meets it.
    #[test]
    fn the_unconstrained_shortcut_agrees_with_the_solver() {
        let per = PerceptionParams::default();
        let m = AxisModel::new(Axis::Pitch, 0.01, 0.9, &per).unwrap();
        let mut qp = AxisQp::new(
            m.clone(),
            blocks_for_period(0.01),
            &MpcWeights::default(),
            6.0,
        );
        let f = ErrorFilters::new(&m);
        let push = MotionInput {
            specific_force: Vec3::new(0.3, 0.0, G0),
            angular_velocity: Vec3::zeros(),
        };
        let loose = AxisLimits {
            position: Interval::new(-1.0, 1.0),
            rate: 10.0,
            accel: 100.0,
        };
        let u = qp.plan(AxisState::default(), &f, &[push], &loose).unwrap();
        assert!(!qp.used_solver());
        let v = qp.solve_qp().unwrap();
        assert!((u - v).abs() <= 1e-4 * u.abs().max(1e-3), "{u} vs {v}");
        // A tight acceleration bound binds: the solver runs and stays in it.
        let tight = AxisLimits {
            accel: 0.2 * u.abs(),
            ..loose
        };
        let w = qp.plan(AxisState::default(), &f, &[push], &tight).unwrap();
        assert!(qp.used_solver());
        assert!(w.abs() <= tight.accel * (1.0 + 1e-6), "{w}");
    }
}
