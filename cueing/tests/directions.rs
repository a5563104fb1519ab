//! Which way the seat moves, worked out from the geometry and pinned at the
//! cueing + kinematics level (docs/design.md §1, §2).
//!
//! Frames: JSBSim body axes are x forward, y right, z down; the platform
//! frame is x forward, y left, z up, and `frames::MotionInput::from_jsbsim_body`
//! is the one conversion (`diag(1, −1, −1)`). Positive platform roll γ lifts
//! the left side, positive pitch β tips the nose down, positive yaw α turns
//! the nose left.
//!
//! slider `i` runs along `e_i = [cos φ, (−1)^(i+1) sin φ, 0]` (slider 1
//! on the left, `+y`); the plate joint of link `i` sits at `G + R·u·e_i` with
//! `G = [0, 0, h]`, and the closure `‖q_i − p_i e_i‖ = ℓ` on the assembly
//! branch gives `p_i = q_i·e_i + √(ℓ² − ‖q_i‖² + (q_i·e_i)²)`. To first order
//! in the angles only the joint height `q_{i,z} = h + u (R e_i)_z` moves,
//! and `∂p_i/∂q_{i,z} = −q_{i,z}/√(…) < 0`: **raising a plate joint pulls its
//! slider in (smaller `p_i`)**. With `R = Ry(β)·Rx(γ)`,
//! `(R e_i)_z = −cos φ sin β + (−1)^(i+1) sin φ cos β sin γ`, so:
//!
//! * a right roll of the aircraft (JSBSim `p > 0`, `φ_jsb > 0`) is `γ > 0`:
//!   the left joint rises and the right one falls, so `p1` **falls** below
//!   home and `p2` **rises** above it;
//! * a pitch-up (JSBSim `q > 0`) is `β < 0`: both joints rise equally, so
//!   both sliders fall by the same amount;
//! * a yaw to the right (JSBSim `r > 0`) is `α < 0`: the turntable turns
//!   negative.
//!
//! Mirrored inputs (JSBSim `f_y`, `p`, `r` negated) must give exactly the
//! mirrored seat: the sliders swapped, the turntable negated, pitch unchanged.

mod common;

use cueing::frames::{MotionInput, Vec3, G0};
use cueing::kinematics::{MotorCommand, X360};
use cueing::{Algorithm, Cueing, CueingParams};

const T: f64 = 0.01;

fn params(alg: Algorithm) -> CueingParams {
    CueingParams {
        algorithm: alg,
        period_s: T,
        ..CueingParams::default()
    }
}

/// JSBSim body-axis inputs at the head: specific force (m/s², body axes,
/// about `[0, 0, −g]` level) and body rates `p, q, r` (rad/s).
fn jsb(fx: f64, fy: f64, fz: f64, p: f64, q: f64, r: f64) -> MotionInput {
    MotionInput::from_jsbsim_body(Vec3::new(fx, fy, fz), Vec3::new(p, q, r))
}

/// Runs `n` ticks of `input(k)` through the cueing on the X-360 workspace
/// and returns every tick's motor command.
fn run(
    alg: Algorithm,
    n: usize,
    input: impl Fn(usize) -> MotionInput,
) -> Vec<(cueing::EulerPose, MotorCommand)> {
    let seat = X360::table1();
    let mut c = Cueing::new(params(alg)).unwrap();
    (0..n)
        .map(|k| {
            let out = c.step(&input(k), &seat);
            let m = seat
                .inverse(&out.pose)
                .expect("the cueing plans inside the workspace");
            (out.pose, m)
        })
        .collect()
}

/// A short pulse of body rate, then nothing (the seat washes back out).
fn pulse(k: usize, amp: f64) -> f64 {
    if (10..40).contains(&k) {
        amp
    } else {
        0.0
    }
}

#[test]
fn a_right_roll_rolls_the_seat_right_and_pulls_slider_1_in() {
    let home = X360::table1().geometry().home_slider();
    for alg in [Algorithm::Clwf, Algorithm::Roma] {
        let ticks = run(alg, 60, |k| jsb(0.0, 0.0, -G0, pulse(k, 0.4), 0.0, 0.0));
        // Mid-pulse the seat has rolled right (left side up, γ > 0).
        let (pose, m) = ticks[30];
        assert!(pose.roll > 1e-3, "{alg:?}: roll {}", pose.roll);
        assert!(
            m.p1 < home - 1e-5 && m.p2 > home + 1e-5,
            "{alg:?}: left slider must come in, right one go out: p1 {} p2 {} home {home}",
            m.p1,
            m.p2
        );
        assert!(
            m.turntable.abs() < 1e-12,
            "{alg:?}: no yaw, turntable {}",
            m.turntable
        );
    }
}

#[test]
fn a_pitch_up_pulls_both_sliders_in_equally() {
    let home = X360::table1().geometry().home_slider();
    for alg in [Algorithm::Clwf, Algorithm::Roma] {
        let ticks = run(alg, 60, |k| jsb(0.0, 0.0, -G0, 0.0, pulse(k, 0.3), 0.0));
        let (pose, m) = ticks[30];
        // Nose up is negative platform pitch.
        assert!(pose.pitch < -1e-3, "{alg:?}: pitch {}", pose.pitch);
        assert!(m.p1 < home - 1e-5, "{alg:?}: p1 {} home {home}", m.p1);
        // Left–right symmetric: bit-identical sliders, no roll, no yaw.
        assert_eq!(m.p1, m.p2, "{alg:?}");
        assert_eq!(pose.roll, 0.0);
        assert!(m.turntable.abs() < 1e-12);
    }
}

#[test]
fn a_right_yaw_turns_the_turntable_negative() {
    let home = X360::table1().geometry().home_slider();
    for alg in [Algorithm::Clwf, Algorithm::Roma] {
        let ticks = run(alg, 60, |k| jsb(0.0, 0.0, -G0, 0.0, 0.0, pulse(k, 0.5)));
        let (pose, m) = ticks[30];
        assert!(pose.yaw < -1e-3, "{alg:?}: yaw {}", pose.yaw);
        assert!(
            (m.turntable - pose.yaw).abs() < 1e-12,
            "{alg:?}: level seat, turntable {} = yaw {}",
            m.turntable,
            pose.yaw
        );
        assert!((m.p1 - home).abs() < 1e-12 && (m.p2 - home).abs() < 1e-12);
    }
}

#[test]
fn a_forward_acceleration_tips_the_nose_up() {
    // Onset and tilt coordination of a forward push (JSBSim f_x > 0): the
    // seat pitches nose-up (β < 0) so the pilot is pressed into the seat
    // back, and both sliders come in together.
    let home = X360::table1().geometry().home_slider();
    for alg in [Algorithm::Clwf, Algorithm::Roma] {
        let ticks = run(alg, 80, |k| {
            jsb(if k >= 10 { 1.5 } else { 0.0 }, 0.0, -G0, 0.0, 0.0, 0.0)
        });
        let (pose, m) = ticks[60];
        assert!(pose.pitch < -1e-3, "{alg:?}: pitch {}", pose.pitch);
        assert_eq!(m.p1, m.p2);
        assert!(m.p1 < home, "{alg:?}");
    }
}

#[test]
fn mirrored_inputs_give_the_mirrored_seat_exactly() {
    // A rich input: forward, lateral and vertical specific force and all
    // three rates, changing every tick.
    let input = |k: usize, s: f64| {
        let t = k as f64 * T;
        jsb(
            1.2 * (0.7 * t).sin(),
            s * (2.0 * (1.3 * t).sin() + 0.8 * (3.1 * t).cos()),
            -G0 + 0.9 * (0.5 * t).sin(),
            s * 0.35 * (1.1 * t).sin(),
            0.2 * (0.9 * t).cos() - 0.1,
            s * 0.3 * (0.6 * t).sin() + s * 0.1,
        )
    };
    for alg in [Algorithm::Clwf, Algorithm::Roma] {
        let right = run(alg, 800, |k| input(k, 1.0));
        let left = run(alg, 800, |k| input(k, -1.0));
        let mut moved = 0.0f64;
        for (k, ((pr, mr), (pl, ml))) in right.iter().zip(&left).enumerate() {
            let what = format!("{alg:?} tick {k}: {mr:?} vs mirrored {ml:?}");
            assert!((mr.p1 - ml.p2).abs() <= 1e-12, "{what}");
            assert!((mr.p2 - ml.p1).abs() <= 1e-12, "{what}");
            assert!((mr.turntable + ml.turntable).abs() <= 1e-12, "{what}");
            assert!((pr.pitch - pl.pitch).abs() <= 1e-12, "{what}");
            assert!((pr.roll + pl.roll).abs() <= 1e-12, "{what}");
            assert!((pr.yaw + pl.yaw).abs() <= 1e-12, "{what}");
            moved = moved.max((mr.p1 - mr.p2).abs()).max(mr.turntable.abs());
        }
        // Not vacuous: the seat did roll and yaw.
        assert!(
            moved > 1e-3,
            "{alg:?}: the mirrored motion never left home ({moved})"
        );
    }
}
