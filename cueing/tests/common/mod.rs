//! Shared helpers for the cueing integration tests.
#![allow(dead_code)]

use cueing::frames::{MotionInput, Vec3, G0};
use cueing::{Algorithm, BoxWorkspace, Cueing, CueingOutput, CueingParams, Workspace};

/// Level flight at rest: `[0, 0, +g]`, no rotation.
pub fn rest() -> MotionInput {
    MotionInput {
        specific_force: Vec3::new(0.0, 0.0, G0),
        angular_velocity: Vec3::zeros(),
    }
}

/// `rest()` plus a specific-force change (m/s²) and body rates (rad/s).
pub fn input(ax: f64, ay: f64, wx: f64, wy: f64, wz: f64) -> MotionInput {
    MotionInput {
        specific_force: Vec3::new(ax, ay, G0),
        angular_velocity: Vec3::new(wx, wy, wz),
    }
}

/// The seat of the tests: ±10° pitch, ±12° roll, ±60° yaw.
pub fn seat() -> BoxWorkspace {
    BoxWorkspace::symmetric(10f64.to_radians(), 12f64.to_radians(), 60f64.to_radians())
}

pub fn params(alg: Algorithm, period: f64) -> CueingParams {
    CueingParams {
        algorithm: alg,
        period_s: period,
        ..CueingParams::default()
    }
}

pub fn stage(alg: Algorithm, period: f64) -> Cueing {
    Cueing::new(params(alg, period)).unwrap()
}

/// Per-axis history of commanded angles, for invariant checks.
#[derive(Default)]
pub struct History {
    /// θ per step for yaw, pitch, roll (starting with the home pose twice).
    pub theta: [Vec<f64>; 3],
}

/// Checks one step's hard invariants against the box workspace and the
/// parameters; panics with a message naming what failed.
pub struct Checker {
    pub p: CueingParams,
    pub ws: BoxWorkspace,
    prev: [f64; 3],
    prev2: [f64; 3],
    pub steps: usize,
}

impl Checker {
    pub fn new(p: CueingParams, ws: BoxWorkspace) -> Self {
        Self {
            p,
            ws,
            prev: [0.0; 3],
            prev2: [0.0; 3],
            steps: 0,
        }
    }

    pub fn check(&mut self, out: &CueingOutput) {
        let t = self.p.period_s;
        let next = [out.pose.yaw, out.pose.pitch, out.pose.roll];
        let pos = [
            self.ws.yaw_interval(),
            self.ws.pitch_interval(0.0, 0.0),
            self.ws.roll_interval(0.0, 0.0),
        ];
        let rate = [
            self.p.limits.yaw_rate_rad_s,
            self.p.limits.pitch_roll_rate_rad_s,
            self.p.limits.pitch_roll_rate_rad_s,
        ];
        let acc = [
            self.p.limits.yaw_accel_rad_s2,
            self.p.limits.pitch_roll_accel_rad_s2,
            self.p.limits.pitch_roll_accel_rad_s2,
        ];
        for i in 0..3 {
            let x = next[i];
            assert!(x.is_finite(), "step {}: axis {i} not finite", self.steps);
            let tol = 1e-12;
            assert!(
                pos[i].lo - tol <= x && x <= pos[i].hi + tol,
                "step {}: axis {i} at {x} outside {:?}",
                self.steps,
                pos[i]
            );
            let d = x - self.prev[i];
            assert!(
                d.abs() <= rate[i] * t * (1.0 + 1e-9) + 1e-15,
                "step {}: axis {i} rate {} > {}",
                self.steps,
                d / t,
                rate[i]
            );
            let a = acc[i] * t * t;
            let dd = x - 2.0 * self.prev[i] + self.prev2[i];
            assert!(
                dd.abs() <= a * (1.0 + 1e-9) + 1e-15,
                "step {}: axis {i} accel {} > {}",
                self.steps,
                dd / (t * t),
                acc[i]
            );
            // Braking at the bound from here never crosses a position bound.
            let (stop_hi, stop_lo) = stop_positions(x, d, a);
            assert!(
                stop_hi <= pos[i].hi + 1e-12 && stop_lo >= pos[i].lo - 1e-12,
                "step {}: axis {i} cannot brake before its bound (x {x}, v {})",
                self.steps,
                d / t
            );
        }
        self.prev2 = self.prev;
        self.prev = next;
        self.steps += 1;
    }
}

/// Where the seat stops braking at `a` per step² from `x` moving `d` per step:
/// `(highest, lowest)` position reached.
pub fn stop_positions(x: f64, d: f64, a: f64) -> (f64, f64) {
    let mut pos = x;
    let mut v = d;
    let (mut hi, mut lo) = (x, x);
    while v != 0.0 {
        v -= v.signum() * a.min(v.abs());
        pos += v;
        hi = hi.max(pos);
        lo = lo.min(pos);
    }
    (hi, lo)
}

/// Runs `inputs` and returns the outputs, checking invariants each step.
pub fn run_checked(
    cue: &mut Cueing,
    ws: &BoxWorkspace,
    inputs: &[MotionInput],
) -> Vec<CueingOutput> {
    let mut chk = Checker::new(*cue.params(), *ws);
    inputs
        .iter()
        .map(|u| {
            let o = cue.step(u, ws);
            chk.check(&o);
            o
        })
        .collect()
}
