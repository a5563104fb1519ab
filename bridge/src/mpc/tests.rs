//! The MPC against the still seat, the classical washout and itself with
//! foresight, on short signals, and its limits on every tick.

use super::controller::{trajectory_cost, MpcPlanner};
use crate::config::CabinetConfig;
use cueing::bounds::Workspace;
use cueing::frames::{EulerPose, MotionInput, Vec3, G0};
use cueing::kinematics::X360;
use cueing::params::{Algorithm, CueingParams};
use cueing::Cueing;

fn setup() -> (CueingParams, X360) {
    let c = CabinetConfig::default();
    (c.cueing, c.soft_seat().unwrap())
}

fn rest() -> MotionInput {
    MotionInput {
        specific_force: Vec3::new(0.0, 0.0, G0),
        angular_velocity: Vec3::zeros(),
    }
}

/// 0.3 s at rest, then a sustained forward acceleration of 1.5 m/s².
fn accel_step(ticks: usize) -> Vec<MotionInput> {
    (0..ticks)
        .map(|k| {
            let mut r = rest();
            if k >= 30 {
                r.specific_force[0] = 1.5;
            }
            r
        })
        .collect()
}

/// A roll-rate pulse of 0.2 rad/s for `len` ticks from tick `start`.
fn roll_pulse(ticks: usize, start: usize, len: usize) -> Vec<MotionInput> {
    (0..ticks)
        .map(|k| {
            let mut r = rest();
            if (start..start + len).contains(&k) {
                r.angular_velocity[0] = 0.2;
            }
            r
        })
        .collect()
}

/// The poses an MPC commands on `refs`, checking every tick's limits.
fn run_mpc(alg: Algorithm, refs: &[MotionInput]) -> Vec<EulerPose> {
    run_mpc_w(alg, refs, &super::qp::MpcWeights::default())
}

fn run_mpc_w(alg: Algorithm, refs: &[MotionInput], w: &super::qp::MpcWeights) -> Vec<EulerPose> {
    let (mut p, seat) = setup();
    p.algorithm = alg;
    let mut m = MpcPlanner::with_weights(p, w).unwrap();
    let h = m.lookahead() + 1;
    let t = p.period_s;
    let mut poses = Vec::new();
    let (mut cur, mut prev) = (EulerPose::HOME, EulerPose::HOME);
    for k in 0..refs.len() {
        let rl = seat.rate_limits(&cur);
        let o = m.step(&refs[k..(k + h).min(refs.len())], &seat);
        let x = o.pose;
        // Position: the seat reaches the pose, and each angle lies in the
        // workspace's interval at the others.
        assert!(seat.inverse(&x).is_ok(), "tick {k}: {x:?} unreachable");
        assert!(
            seat.roll_interval(x.yaw, x.pitch).contains(x.roll),
            "tick {k}"
        );
        let piv = seat.pitch_interval(x.yaw, x.roll);
        assert!(
            x.pitch >= piv.lo - 1e-6 && x.pitch <= piv.hi + 1e-6,
            "tick {k}"
        );
        assert!(seat.yaw_interval().contains(x.yaw), "tick {k}");
        let tol = 1.0 + 1e-9;
        let lim = &p.limits;
        let rates = [
            (x.yaw - cur.yaw, lim.yaw_rate_rad_s),
            (x.pitch - cur.pitch, lim.pitch_roll_rate_rad_s.min(rl[0])),
            (x.roll - cur.roll, lim.pitch_roll_rate_rad_s.min(rl[1])),
        ];
        for (d, r) in rates {
            assert!(
                (d / t).abs() <= r * tol + 1e-12,
                "tick {k}: rate {} > {r}",
                d / t
            );
        }
        let accs = [
            (x.yaw - 2.0 * cur.yaw + prev.yaw, lim.yaw_accel_rad_s2),
            (
                x.pitch - 2.0 * cur.pitch + prev.pitch,
                lim.pitch_roll_accel_rad_s2,
            ),
            (
                x.roll - 2.0 * cur.roll + prev.roll,
                lim.pitch_roll_accel_rad_s2,
            ),
        ];
        for (d, a) in accs {
            let acc = d / (t * t);
            assert!(acc.abs() <= a * tol + 1e-9, "tick {k}: accel {acc} > {a}");
        }
        prev = cur;
        cur = x;
        poses.push(x);
    }
    poses
}

fn run_clwf(refs: &[MotionInput]) -> Vec<EulerPose> {
    let (mut p, seat) = setup();
    p.algorithm = Algorithm::Clwf;
    let mut c = Cueing::new(p).unwrap();
    refs.iter().map(|r| c.step(r, &seat).pose).collect()
}

fn costs(alg: Algorithm, refs: &[MotionInput]) -> [(f64, f64); 3] {
    let (p, _) = setup();
    let still = vec![EulerPose::HOME; refs.len()];
    [
        trajectory_cost(&run_mpc(alg, refs), refs, &p),
        trajectory_cost(&still, refs, &p),
        trajectory_cost(&run_clwf(refs), refs, &p),
    ]
}

#[test]
fn mpc_beats_still_and_clwf_on_a_sustained_acceleration() {
    let refs = accel_step(300);
    let [mpc, still, clwf] = costs(Algorithm::Mpc, &refs);
    assert!(mpc.0 <= still.0, "mpc {} still {}", mpc.0, still.0);
    assert!(mpc.0 <= clwf.0, "mpc {} clwf {}", mpc.0, clwf.0);
    // Not by a hair: the tilt must cue the sustained force.
    assert!(mpc.0 < 0.8 * still.0, "mpc {} still {}", mpc.0, still.0);
}

#[test]
fn mpc_beats_still_and_clwf_on_a_roll_rate_pulse() {
    // A 1 s pulse: the causal MPC, which takes the rate to last its whole
    // 2 s horizon, still wins.
    let refs = roll_pulse(250, 20, 100);
    let [mpc, still, clwf] = costs(Algorithm::Mpc, &refs);
    assert!(mpc.0 <= still.0, "mpc {} still {}", mpc.0, still.0);
    assert!(mpc.0 <= clwf.0, "mpc {} clwf {}", mpc.0, clwf.0);
    assert!(mpc.0 < 0.9 * still.0, "mpc {} still {}", mpc.0, still.0);
}

#[test]
fn on_a_short_roll_pulse_the_oracle_beats_still_and_clwf() {
    // 0.5 s: here the causal MPC's held reference mispredicts (it loses to
    // CLWF, docs/design.md §8); the oracle, which sees the pulse end, wins.
    let refs = roll_pulse(200, 20, 50);
    let [oracle, still, clwf] = costs(Algorithm::MpcOracle, &refs);
    assert!(oracle.0 <= still.0, "oracle {} still {}", oracle.0, still.0);
    assert!(oracle.0 <= clwf.0, "oracle {} clwf {}", oracle.0, clwf.0);
    assert!(
        oracle.0 < 0.7 * still.0,
        "oracle {} still {}",
        oracle.0,
        still.0
    );
}

#[test]
fn oracle_is_no_worse_than_the_causal_mpc() {
    let (p, _) = setup();
    for refs in [roll_pulse(250, 80, 50), accel_step(250)] {
        let causal = trajectory_cost(&run_mpc(Algorithm::Mpc, &refs), &refs, &p);
        let oracle = trajectory_cost(&run_mpc(Algorithm::MpcOracle, &refs), &refs, &p);
        assert!(
            oracle.1 <= causal.1,
            "oracle {} causal {}",
            oracle.1,
            causal.1
        );
    }
}

#[test]
fn a_rejected_input_washes_out_within_the_limits() {
    let mut refs = accel_step(150);
    for r in refs.iter_mut().skip(100) {
        r.specific_force[0] = f64::NAN;
    }
    let poses = run_mpc(Algorithm::Mpc, &refs);
    assert!(poses.iter().all(|x| x.is_finite()));
}

#[test]
fn deterministic() {
    let refs = roll_pulse(60, 5, 20);
    assert_eq!(
        run_mpc(Algorithm::MpcOracle, &refs),
        run_mpc(Algorithm::MpcOracle, &refs)
    );
}
