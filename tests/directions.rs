//! Which way the seat moves, pinned at the controller (cueing → X-360 →
//! limiter → motor counts), the chain whose output reaches the motors
//! (docs/design.md §1, §2, §10).
//!
//! The derivation is in `cueing/tests/directions.rs`: with slider 1 on the
//! left and JSBSim's body axes (x fwd, y right, z down) converted once to
//! the platform frame (x fwd, y left, z up),
//!
//! * a right roll (JSBSim `p > 0`) lifts the seat's left side: slider 1
//!   comes in (below home), slider 2 goes out;
//! * a pitch-up (JSBSim `q > 0`) pulls both sliders in by the same amount;
//! * a yaw to the right (JSBSim `r > 0`) turns the turntable negative;
//! * mirrored inputs (`f_y`, `p`, `r` negated) swap the slider commands and
//!   counts and negate the turntable's, exactly.

use bridge::config::CabinetConfig;
use bridge::controller::{Controller, TickOut};
use cueing::frames::{MotionInput, Vec3, G0};
use cueing::Algorithm;

const ALGORITHMS: [Algorithm; 2] = [Algorithm::Clwf, Algorithm::Roma];

fn jsb(fx: f64, fy: f64, fz: f64, p: f64, q: f64, r: f64) -> MotionInput {
    MotionInput::from_jsbsim_body(Vec3::new(fx, fy, fz), Vec3::new(p, q, r))
}

fn run(alg: Algorithm, n: usize, input: impl Fn(usize) -> MotionInput) -> Vec<TickOut> {
    let config = CabinetConfig::default();
    let mut c = Controller::new(&config, alg).unwrap();
    let t = config.cueing.period_s;
    (0..n).map(|k| c.tick(k as f64 * t, &input(k))).collect()
}

fn pulse(k: usize, amp: f64) -> f64 {
    if (10..60).contains(&k) {
        amp
    } else {
        0.0
    }
}

fn home() -> (f64, [i64; 3]) {
    let config = CabinetConfig::default();
    let h = config.home_command().unwrap();
    assert_eq!(h.p1, h.p2);
    let counts = config
        .axes
        .to_counts([h.p1, h.p2, h.turntable])
        .map(i64::from);
    (h.p1, counts)
}

#[test]
fn a_right_roll_brings_slider_1_in_and_slider_2_out() {
    let (home, home_counts) = home();
    for alg in ALGORITHMS {
        let ticks = run(alg, 80, |k| jsb(0.0, 0.0, -G0, pulse(k, 0.4), 0.0, 0.0));
        let o = &ticks[50];
        assert!(
            o.sent_pose.roll > 1e-3,
            "{alg:?}: sent roll {}",
            o.sent_pose.roll
        );
        assert!(
            o.cmd.p1 < home - 1e-5 && o.cmd.p2 > home + 1e-5,
            "{alg:?}: p1 {} p2 {} home {home}",
            o.cmd.p1,
            o.cmd.p2
        );
        assert!(
            o.counts[0] < home_counts[0] && o.counts[1] > home_counts[1],
            "{alg:?}: {:?}",
            o.counts
        );
        assert_eq!(o.counts[2], home_counts[2], "{alg:?}: the turntable stays");
    }
}

#[test]
fn a_pitch_up_brings_both_sliders_in_together() {
    let (home, _) = home();
    for alg in ALGORITHMS {
        let ticks = run(alg, 80, |k| jsb(0.0, 0.0, -G0, 0.0, pulse(k, 0.3), 0.0));
        let o = &ticks[50];
        assert!(
            o.sent_pose.pitch < -1e-3,
            "{alg:?}: sent pitch {}",
            o.sent_pose.pitch
        );
        assert!(o.cmd.p1 < home - 1e-5, "{alg:?}");
        assert_eq!(o.cmd.p1, o.cmd.p2, "{alg:?}");
        assert_eq!(o.counts[0], o.counts[1], "{alg:?}");
    }
}

#[test]
fn a_right_yaw_turns_the_turntable_negative() {
    let (home, home_counts) = home();
    for alg in ALGORITHMS {
        let ticks = run(alg, 80, |k| jsb(0.0, 0.0, -G0, 0.0, 0.0, pulse(k, 0.5)));
        let o = &ticks[50];
        assert!(
            o.sent_pose.yaw < -1e-3,
            "{alg:?}: sent yaw {}",
            o.sent_pose.yaw
        );
        assert!(
            o.cmd.turntable < -1e-3,
            "{alg:?}: turntable {}",
            o.cmd.turntable
        );
        assert!(o.counts[2] < home_counts[2], "{alg:?}");
        assert!((o.cmd.p1 - home).abs() < 1e-12 && (o.cmd.p2 - home).abs() < 1e-12);
    }
}

#[test]
fn mirrored_inputs_give_the_mirrored_commands_exactly() {
    let input = |k: usize, s: f64| {
        let t = k as f64 * 0.01;
        jsb(
            1.5 * (0.7 * t).sin(),
            s * (2.5 * (1.3 * t).sin() + 0.8 * (3.1 * t).cos()),
            -G0 + 1.5 * (0.5 * t).sin(),
            s * 0.5 * (1.1 * t).sin(),
            0.25 * (0.9 * t).cos() - 0.1,
            s * (0.4 * (0.6 * t).sin() + 0.1),
        )
    };
    for alg in ALGORITHMS {
        let right = run(alg, 1500, |k| input(k, 1.0));
        let left = run(alg, 1500, |k| input(k, -1.0));
        let mut apart = 0.0f64;
        let mut limited = 0;
        for (r, l) in right.iter().zip(&left) {
            let what = format!("{alg:?} tick {}: {:?} vs mirrored {:?}", r.k, r.cmd, l.cmd);
            assert!((r.cmd.p1 - l.cmd.p2).abs() <= 1e-12, "{what}");
            assert!((r.cmd.p2 - l.cmd.p1).abs() <= 1e-12, "{what}");
            assert!((r.cmd.turntable + l.cmd.turntable).abs() <= 1e-12, "{what}");
            assert_eq!(
                [r.counts[0], r.counts[1], r.counts[2]],
                [l.counts[1], l.counts[0], -l.counts[2]],
                "{what}"
            );
            assert!(
                (r.sent_pose.pitch - l.sent_pose.pitch).abs() <= 1e-12,
                "{what}"
            );
            assert!(
                (r.sent_pose.roll + l.sent_pose.roll).abs() <= 1e-12,
                "{what}"
            );
            assert!((r.sent_pose.yaw + l.sent_pose.yaw).abs() <= 1e-12, "{what}");
            assert!((r.onset_sent[0] - l.onset_sent[0]).abs() <= 1e-9, "{what}");
            assert!((r.onset_sent[1] + l.onset_sent[1]).abs() <= 1e-9, "{what}");
            assert_eq!(r.limited, l.limited, "{what}");
            assert_eq!(r.ik_failed, l.ik_failed, "{what}");
            apart = apart.max((r.cmd.p1 - r.cmd.p2).abs());
            limited += usize::from(r.limited);
        }
        assert!(
            apart > 1e-3,
            "{alg:?}: the sliders never moved apart ({apart})"
        );
        eprintln!("{alg:?}: {limited} limited ticks of 1500, sliders apart up to {apart} m");
    }
}
