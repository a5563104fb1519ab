//! The whole per-tick controller (cueing on the X-360 workspace, the pose
//! limiter, inverse kinematics) under random vehicle inputs, with the
//! built-in cabinet and every aircraft profile: on every tick each motor
//! stays inside its stroke, speed and acceleration limits, and the pose sent
//! keeps the cockpit rate bound and the head-acceleration bound ℓ·α
//! (docs/design.md §9).

mod common;

use bridge::config::CabinetConfig;
use bridge::controller::Controller;
use cueing::frames::{MotionInput, Vec3, G0};
use cueing::pose_limiter::Fallback;
use cueing::Algorithm;
use proptest::prelude::*;

/// The cabinet with the named aircraft's profile, or the built-in one.
fn cabinet(aircraft: &str) -> CabinetConfig {
    common::cabinet_of(aircraft)
}

/// A stretch of constant vehicle input held for some ticks: flight-like
/// (`wild` false: up to ±3 m/s² of horizontal specific force and 0.5 rad/s
/// of body rate) or anything (`wild` true: steps of ±40 m/s² and 4 rad/s).
fn stretch(wild: bool) -> impl Strategy<Value = (MotionInput, usize)> {
    let calm = (
        -3.0f64..3.0,
        -3.0f64..3.0,
        7.0f64..13.0,
        -0.5f64..0.5,
        -0.5f64..0.5,
        -0.5f64..0.5,
    );
    let big = (
        -40.0f64..40.0,
        -40.0f64..40.0,
        -20.0f64..60.0,
        -4.0f64..4.0,
        -4.0f64..4.0,
        -4.0f64..4.0,
    );
    let w = if wild { 2 } else { 0 };
    let input = prop_oneof![3 => calm, w => big].prop_map(|(fx, fy, fz, p, q, r)| MotionInput {
        specific_force: Vec3::new(fx, fy, fz),
        angular_velocity: Vec3::new(p, q, r),
    });
    let bad = Just(MotionInput {
        specific_force: Vec3::new(f64::NAN, 0.0, G0),
        angular_velocity: Vec3::new(0.0, f64::INFINITY, 0.0),
    });
    (prop_oneof![8 => input, 1 => bad], 1usize..150)
}

/// Flies the stretches and checks every tick: no tick falls back to the
/// motors alone, and every bound holds.
fn fly(
    cab: &CabinetConfig,
    alg: Algorithm,
    stretches: &[(MotionInput, usize)],
) -> Result<(), TestCaseError> {
    let mut c = Controller::new(cab, alg).unwrap();
    let lims = cab.axis_limits();
    let t = cab.cueing.period_s;
    let l = &cab.cueing.limits;
    let rate = [
        l.yaw_rate_rad_s,
        l.pitch_roll_rate_rad_s,
        l.pitch_roll_rate_rad_s,
    ];
    let accel = [
        l.yaw_accel_rad_s2,
        l.pitch_roll_accel_rad_s2,
        l.pitch_roll_accel_rad_s2,
    ];
    let home = cab.home_command().unwrap();
    let mut m = [[home.p1, home.p2, home.turntable]; 2];
    let mut poses = [[0.0f64; 3]; 2];
    let mut k = 0u64;
    for (input, hold) in stretches {
        for _ in 0..*hold {
            let o = c.tick(k as f64 * t, input);
            prop_assert_ne!(o.fallback, Fallback::Motors, "tick {}", k);
            let cmd = [o.cmd.p1, o.cmd.p2, o.cmd.turntable];
            for i in 0..3 {
                let li = &lims[i];
                prop_assert!(
                    cmd[i] >= li.min && cmd[i] <= li.max,
                    "tick {k} motor {i}: {}",
                    cmd[i]
                );
                let v = (cmd[i] - m[0][i]) / t;
                let v0 = (m[0][i] - m[1][i]) / t;
                prop_assert!(
                    v.abs() <= li.v_max * (1.0 + 1e-9),
                    "tick {k} motor {i}: speed {v}"
                );
                prop_assert!(
                    (v - v0).abs() <= li.a_max * t * (1.0 + 1e-9) + 1e-12,
                    "tick {k} motor {i}: accel"
                );
            }
            let p = [o.sent_pose.yaw, o.sent_pose.pitch, o.sent_pose.roll];
            for i in 0..3 {
                let w = (p[i] - poses[0][i]) / t;
                prop_assert!(
                    w.abs() <= rate[i] * (1.0 + 1e-9),
                    "tick {k} axis {i}: rate {w}"
                );
                if k >= 1 {
                    let a = (p[i] - 2.0 * poses[0][i] + poses[1][i]) / (t * t);
                    prop_assert!(
                        a.abs() <= accel[i] * (1.0 + 1e-9),
                        "tick {k} axis {i}: accel {a} > {}",
                        accel[i]
                    );
                }
            }
            // The head onset the report scores is the same bound times ℓ.
            let bound = cab.cueing.head_height_pitch_m * l.pitch_roll_accel_rad_s2;
            prop_assert!(
                o.onset_sent[0].abs() <= bound * (1.0 + 1e-9),
                "tick {k}: onset x {}",
                o.onset_sent[0]
            );
            prop_assert!(
                o.onset_sent[1].abs()
                    <= cab.cueing.head_height_roll_m * l.pitch_roll_accel_rad_s2 * (1.0 + 1e-9)
            );
            m = [cmd, m[0]];
            poses = [p, poses[0]];
            k += 1;
        }
    }
    Ok(())
}

proptest! {
    // A fixed seed: the same random flights on every run, so the verdict
    // never depends on the draw (PROPTEST_RNG_SEED and PROPTEST_CASES widen it
    // by hand).
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5EA7),
        ..ProptestConfig::default()
    })]

    /// Flight-like inputs: every motor limit and the head bound on every
    /// tick.
    #[test]
    fn flight_like_inputs_keep_every_limit_on_every_tick(
        aircraft in prop_oneof![Just("none"), Just("c172x"), Just("f16")],
        alg in prop_oneof![Just(Algorithm::Roma), Just(Algorithm::Clwf)],
        period in Just(0.01f64),
        stretches in proptest::collection::vec(stretch(false), 1..10),
    ) {
        let mut cab = cabinet(aircraft);
        cab.cueing.period_s = period;
        fly(&cab, alg, &stretches)?;
    }

    /// Any inputs (steps of ±40 m/s² and ±4 rad/s, NaN): every motor limit
    /// and the head bound on every tick.
    #[test]
    fn any_inputs_keep_the_motor_limits_on_every_tick(
        aircraft in prop_oneof![Just("none"), Just("c172x"), Just("f16")],
        alg in prop_oneof![Just(Algorithm::Roma), Just(Algorithm::Clwf)],
        period in prop_oneof![Just(0.01f64), Just(0.005f64), Just(0.002f64)],
        stretches in proptest::collection::vec(stretch(true), 1..10),
    ) {
        let mut cab = cabinet(aircraft);
        cab.cueing.period_s = period;
        fly(&cab, alg, &stretches)?;
    }
}
