//! The washout parts of the chain (`cueing::washout`, `cueing::perceptual`,
//! `cueing::blend`, docs/design.md §5, §5.3, §5.4) and the parameter checks
//! (`cueing::params`), on cases worked by hand from the equations in those
//! sections: the CLWF's steady start, its body-to-Euler rate map (against
//! the same filters fed the Euler rates at home), its outputs' relations,
//! the tilt limiter's bounds and exact tracking, the yaw washout and the
//! adaptive washouts (3.54–3.58), the perceptual rate law, the
//! acceleration-space blend, and each parameter refused at its limit.

use cueing::blend::AccelBlend;
use cueing::bounds::Interval;
use cueing::frames::{MotionInput, Vec3, G0};
use cueing::params::{
    Algorithm, CueingParams, PerceptualParams, RomaAccelParams, TiltParams,
    TILT_ONSET_THRESHOLD_MPS2,
};
use cueing::perceptual::PerceptualWashout;
use cueing::roma::AxisConstraints;
use cueing::washout::{awf_pitch_roll, awf_yaw, ywf_target, Clwf, TiltLimiter};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn motion(f: [f64; 3], w: [f64; 3]) -> MotionInput {
    MotionInput {
        specific_force: Vec3::new(f[0], f[1], f[2]),
        angular_velocity: Vec3::new(w[0], w[1], w[2]),
    }
}

/// Started on a constant input, the CLWF is in steady state: the
/// high-passes give 0, the low-pass gives the input, the tilt starts at home.
#[test]
fn clwf_starts_in_steady_state() {
    let p = CueingParams::default();
    let mut f = Clwf::new(&p).unwrap();
    let u = motion([2.0, -1.0, G0], [0.1, -0.2, 0.3]);
    f.start(&u);
    let o = f.step(&u, 0.0, 0.0);
    for i in 0..2 {
        assert!(o.onset_unscaled[i].abs() < 1e-12, "{:?}", o.onset_unscaled);
    }
    assert!(close(o.sustained[0], 2.0, 1e-12) && close(o.sustained[1], -1.0, 1e-12));
    for r in o.euler_rate_hp {
        assert!(r.abs() < 1e-12, "{:?}", o.euler_rate_hp);
    }
    // The tilt moves from home toward −k_s·a_x/g at no more than its rate.
    assert!(o.tilt[0] < 0.0 && o.tilt[0].abs() <= f.tilt_max_step() * (1.0 + 1e-12));
    assert!(o.tilt[1] < 0.0);
    assert!(close(
        f.tilt_max_step(),
        p.tilt.rate_limit_rad_s * p.period_s,
        1e-18
    ));
}

/// Z-Y-X Euler rates of body rates `(p, q, r)` at pitch β, roll γ:
/// `α̇ = (sinγ·q + cosγ·r)/cosβ`, `β̇ = cosγ·q − sinγ·r`,
/// `γ̇ = p + (sinγ·q + cosγ·r)·tanβ`.
fn euler_rates(w: [f64; 3], pitch: f64, roll: f64) -> [f64; 3] {
    let (sg, cg) = roll.sin_cos();
    let (sb, cb) = pitch.sin_cos();
    let q = sg * w[1] + cg * w[2];
    [q / cb, cg * w[1] - sg * w[2], w[0] + q * sb / cb]
}

/// The rate channel acts on the Euler rates at the cockpit pose: a CLWF fed
/// body rates at (β, γ) gives exactly the rates, attitude and command of one
/// fed those Euler rates at home (where body and Euler rates coincide:
/// `[yaw, pitch, roll] = [r, q, p]`); the attitude is the running sum of
/// `T·θ̇`, the command `θ_att + θ_tilt`, the onset `gain × high-pass`.
#[test]
fn the_rate_channel_integrates_the_euler_rates_at_the_pose() {
    for perceptual in [false, true] {
        let mut p = CueingParams {
            onset: cueing::params::OnsetParams {
                gain: 0.6,
                ..Default::default()
            },
            ..CueingParams::default()
        };
        p.perceptual.enabled = perceptual;
        let t = p.period_s;
        let (pitch, roll) = (0.12, -0.2);
        let mut at_pose = Clwf::new(&p).unwrap();
        let mut at_home = Clwf::new(&p).unwrap();
        let rest = motion([0.0, 0.0, G0], [0.0; 3]);
        at_pose.start(&rest);
        at_home.start(&rest);
        let mut att = [0.0f64; 3];
        for k in 0..400 {
            let s = (k as f64 * 0.05).sin();
            let w = [0.3 * s, -0.2 + 0.1 * s, 0.25];
            let f = [1.5 * s, -0.8, G0];
            let e = euler_rates(w, pitch, roll);
            let a = at_pose.step(&motion(f, w), pitch, roll);
            let b = at_home.step(&motion(f, [e[2], e[1], e[0]]), 0.0, 0.0);
            #[allow(clippy::needless_range_loop)]
            for i in 0..3 {
                assert!(
                    close(a.euler_rate_hp[i], b.euler_rate_hp[i], 1e-12),
                    "{perceptual} {k} axis {i}: {} {}",
                    a.euler_rate_hp[i],
                    b.euler_rate_hp[i]
                );
                att[i] += t * a.euler_rate_hp[i];
                assert!(close(a.attitude[i], att[i], 1e-12), "{k} axis {i}");
            }
            assert_eq!(a.command[0], a.attitude[0]);
            assert_eq!(a.command[1], a.attitude[1] + a.tilt[0]);
            assert_eq!(a.command[2], a.attitude[2] + a.tilt[1]);
            for i in 0..2 {
                assert!(close(a.onset[i], 0.6 * a.onset_unscaled[i], 1e-15));
            }
        }
        assert!(att.iter().all(|x| x.abs() > 1e-3), "{att:?}");
    }
}

/// A sustained sideways force tilts the roll toward `+k_s·a_y/g` (a left
/// force, +y, lifts the right side: positive roll), a forward one the pitch
/// toward `−k_s·a_x/g`, at `k_s = 0.5`.
#[test]
fn the_tilt_targets_are_ks_times_the_sustained_force_over_g() {
    let p = CueingParams {
        tilt: TiltParams {
            ks: 0.5,
            ..TiltParams::default()
        },
        ..CueingParams::default()
    };
    let mut f = Clwf::new(&p).unwrap();
    f.start(&motion([0.0, 0.0, G0], [0.0; 3]));
    let mut o = f.step(&motion([1.2, -0.9, G0], [0.0; 3]), 0.0, 0.0);
    for _ in 0..4000 {
        o = f.step(&motion([1.2, -0.9, G0], [0.0; 3]), 0.0, 0.0);
    }
    assert!(close(o.tilt[0], -0.5 * 1.2 / G0, 1e-9), "{:?}", o.tilt);
    assert!(close(o.tilt[1], 0.5 * -0.9 / G0, 1e-9), "{:?}", o.tilt);
}

/// Rate and acceleration bounds of the tilt limiter hold on every step; a
/// still target is reached exactly, without overshoot; a target moving at a
/// constant rate below the bound is then tracked exactly (the step follows
/// the target's change); `reset_to` puts it at rest where asked.
#[test]
fn the_tilt_limiter_bounds_and_tracks() {
    let (rate, accel, t) = (0.05, 0.2, 0.01);
    let (r, a) = (rate * t, accel * t * t);
    let mut l = TiltLimiter::new(rate, accel, t).unwrap();
    assert_eq!(l.value(), 0.0);
    assert!(close(l.max_step(), r, 1e-18));
    let (mut x0, mut x1) = (0.0, 0.0);
    let mut peak = 0.0f64;
    for k in 0..1500 {
        let x = l.step(0.1);
        if k == 0 {
            // From rest, far from the target: the acceleration bound.
            assert!(close(x, a, 1e-18), "{x}");
        }
        assert!((x - x1).abs() <= r * (1.0 + 1e-12), "{k}");
        assert!((x - 2.0 * x1 + x0).abs() <= a * (1.0 + 1e-9), "{k}");
        assert!(x <= 0.1 + 1e-15, "overshoot at {k}: {x}");
        peak = peak.max((x - x1).abs());
        (x0, x1) = (x1, x);
    }
    assert!(
        peak >= r * (1.0 - 1e-9),
        "the rate bound is reached: {peak}"
    );
    assert!(close(x1, 0.1, 1e-12) && l.value() == x1);
    // A ramp at 0.02 rad/s from 0.1: tracked exactly once caught up.
    let mut u = 0.1;
    for k in 0..2000 {
        u += 0.02 * t;
        let x = l.step(u);
        if k > 500 {
            assert!(close(x, u, 1e-12), "{k}: {x} {u}");
        }
    }
    l.reset_to(-0.03);
    assert_eq!(l.value(), -0.03);
    // At rest on its target it stays there.
    for _ in 0..10 {
        assert!(close(l.step(-0.03), -0.03, 1e-15));
    }
    // Bad settings are refused.
    for (rate, accel, t) in [
        (0.0, 0.2, 0.01),
        (0.05, 0.0, 0.01),
        (0.05, 0.2, 0.0),
        (f64::NAN, 0.2, 0.01),
        (0.05, f64::INFINITY, 0.01),
        (0.05, 0.2, -0.01),
    ] {
        assert!(
            TiltLimiter::new(rate, accel, t).is_err(),
            "{rate} {accel} {t}"
        );
    }
}

/// 3.54: at or below the indifference rate the yaw steps home by
/// `min(ω_indiff·T, braking_step(|θ|, a), |θ|)`; above it, no target.
#[test]
fn yaw_washout_by_hand() {
    let (ind, t, a) = (0.035, 0.01, 4e-4);
    // Far out: the indifference step, 3.5e-4.
    assert!(close(
        ywf_target(0.2, 0.0, ind, t, a).unwrap(),
        0.2 - 3.5e-4,
        1e-16
    ));
    assert!(close(
        ywf_target(-0.2, 0.01, ind, t, a).unwrap(),
        -0.2 + 3.5e-4,
        1e-16
    ));
    // Exactly at the indifference rate it still acts; just above, it does not.
    assert!(ywf_target(0.2, ind, ind, t, a).is_some());
    assert!(ywf_target(0.2, -ind, ind, t, a).is_some());
    assert!(ywf_target(0.2, ind * (1.0 + 1e-12), ind, t, a).is_none());
    // Near home the braking step binds: d = 1e-4, s = √(a² + 2ad) − a
    // = √(1.6e-7 + 8e-8) − 4e-4 ≈ 8.99e-5 < 3.5e-4.
    let s = (a * a + 2.0 * a * 1e-4f64).sqrt() - a;
    assert!(close(
        ywf_target(1e-4, 0.0, ind, t, a).unwrap(),
        1e-4 - s,
        1e-18
    ));
    // At home it stays.
    assert_eq!(ywf_target(0.0, 0.0, ind, t, a), Some(0.0));
}

/// 3.55/3.56: beyond the software interval the yaw returns by `step` toward
/// home; a washing-out yaw that crosses home or ends within ε of it snaps to
/// home when home is feasible this step.
#[test]
fn adaptive_yaw_washout_by_hand() {
    let all = Interval::EVERYTHING;
    // Inside the soft interval, not washing: the proposal stands.
    assert_eq!(
        awf_yaw(0.3, 0.31, -0.5, 0.5, 0.001, 1e-4, false, all),
        (0.31, false)
    );
    // Beyond either end: a step of 0.001 back toward home.
    let (x, acted) = awf_yaw(0.6, 0.61, -0.5, 0.5, 0.001, 1e-4, false, all);
    assert!(close(x, 0.599, 1e-15) && acted);
    let (x, acted) = awf_yaw(-0.6, -0.61, -0.5, 0.5, 0.001, 1e-4, false, all);
    assert!(close(x, -0.599, 1e-15) && acted);
    // An asymmetric soft interval: −0.2 is beyond its low end only.
    let (x, acted) = awf_yaw(-0.2, -0.21, -0.1, 0.5, 0.001, 1e-4, false, all);
    assert!(close(x, -0.199, 1e-15) && acted);
    // The step never carries it past home: from 0.6 with a step of 1 →
    // home (and then the snap has nothing to do).
    assert_eq!(
        awf_yaw(0.6, 0.7, -0.5, 0.5, 1.0, 1e-4, false, all),
        (0.0, true)
    );
    // Washing out (the YWF acting) and crossing home: snap to 0.
    assert_eq!(
        awf_yaw(1e-3, -1e-3, -0.5, 0.5, 0.001, 1e-4, true, all),
        (0.0, true)
    );
    // Washing out and within ε: snap.
    assert_eq!(
        awf_yaw(2e-4, 5e-5, -0.5, 0.5, 0.001, 1e-4, true, all),
        (0.0, true)
    );
    assert_eq!(
        awf_yaw(-2e-4, -1e-4, -0.5, 0.5, 0.001, 1e-4, true, all),
        (0.0, true)
    );
    // Neither crossing nor within ε: no snap.
    assert_eq!(
        awf_yaw(3e-3, 2e-3, -0.5, 0.5, 0.001, 1e-4, true, all),
        (2e-3, false)
    );
    // Not washing: no snap even when crossing.
    assert_eq!(
        awf_yaw(1e-3, -1e-3, -0.5, 0.5, 0.001, 1e-4, false, all),
        (-1e-3, false)
    );
    // Home not feasible this step: no snap.
    let far = Interval::new(4e-5, 1.0);
    assert_eq!(
        awf_yaw(2e-4, 5e-5, -0.5, 0.5, 0.001, 1e-4, true, far),
        (5e-5, false)
    );
}

/// 3.57/3.58 as fixed by docs/design.md §5: beyond the software interval a
/// pitch or roll may not move further out; moving back in stays allowed.
#[test]
fn adaptive_pitch_roll_washout_by_hand() {
    assert_eq!(awf_pitch_roll(0.19, 0.195, -0.18, 0.18), (0.19, true));
    assert_eq!(awf_pitch_roll(0.19, 0.185, -0.18, 0.18), (0.185, false));
    assert_eq!(awf_pitch_roll(-0.19, -0.195, -0.18, 0.18), (-0.19, true));
    assert_eq!(awf_pitch_roll(-0.19, -0.185, -0.18, 0.18), (-0.185, false));
    // Inside: anything goes, even outward.
    assert_eq!(awf_pitch_roll(0.17, 0.175, -0.18, 0.18), (0.175, false));
    assert_eq!(awf_pitch_roll(-0.17, -0.175, -0.18, 0.18), (-0.175, false));
    // Beyond the high end, a proposal that goes down (even far) is allowed.
    assert_eq!(awf_pitch_roll(0.19, -0.3, -0.18, 0.18), (-0.3, false));
    assert_eq!(awf_pitch_roll(-0.19, 0.3, -0.18, 0.18), (0.3, false));
    // An asymmetric interval: 0.1 is beyond a high end of 0.05 only.
    assert_eq!(awf_pitch_roll(0.1, 0.12, -0.18, 0.05), (0.1, true));
    assert_eq!(awf_pitch_roll(-0.1, -0.12, -0.18, 0.05), (-0.12, false));
}

/// docs/design.md §5.4's law, each term by hand:
/// `r = sign(e)·max(|e| − d, 0)`, `r_out = r·max(0, 1 − |θ|/B)` outward,
/// `ret = −sign(θ)·min(ω_r·|θ|, v_r)`, `θ̇ = r_out + ret`.
#[test]
fn perceptual_rate_law_by_hand() {
    let p = PerceptualParams {
        enabled: true,
        dead_band_rad_s: 0.01,
        excursion_rad: 0.05,
        return_freq_rad_s: 0.5,
        return_rate_rad_s: 0.02,
    };
    let w = PerceptualWashout::new(&p);
    // At home: the rate less the dead band, either sign; nothing inside it.
    assert!(close(w.rate(0.3, 0.0), 0.29, 1e-15));
    assert!(close(w.rate(-0.3, 0.0), -0.29, 1e-15));
    assert_eq!(w.rate(0.01, 0.0), 0.0);
    assert_eq!(w.rate(-0.005, 0.0), 0.0);
    // At θ = 0.02 (40 % of the budget), outward: r·0.6, return
    // min(0.5·0.02, 0.02) = 0.01 back: 0.29·0.6 − 0.01.
    assert!(close(w.rate(0.3, 0.02), 0.29 * 0.6 - 0.01, 1e-15));
    assert!(close(w.rate(-0.3, -0.02), -(0.29 * 0.6 - 0.01), 1e-15));
    // Inward at θ = 0.02: the whole rate plus the return.
    assert!(close(w.rate(-0.3, 0.02), -0.29 - 0.01, 1e-15));
    // Far out the return is capped at v_r, and past the budget nothing
    // outward is rendered.
    assert!(close(w.rate(0.0, 0.3), -0.02, 1e-15));
    assert!(close(w.rate(0.0, -0.3), 0.02, 1e-15));
    assert!(close(w.rate(0.3, 0.06), -0.02, 1e-15));
    // First-order return below the cap: ω_r·θ.
    assert!(close(w.rate(0.0, 0.01), -0.005, 1e-15));
    assert!(close(w.rate(0.0, -0.01), 0.005, 1e-15));
}

/// docs/design.md §5.1's `roma-accel`, by hand: `θ̈_b = ω_b²·(b − θ_k) −
/// 2ω_b·θ̇_k`, `W = K_p·|â|·exp(−K_e·|θ_k|)`, `θ̈ = (θ̈_b + W·â/ℓ)/(1 + W)`,
/// the blended angle `θ_pred + T²·θ̈` and `c = θ_pred + T²·â/ℓ`.
#[test]
fn acceleration_blend_by_hand() {
    let rp = RomaAccelParams {
        kp: 3.0,
        ke: 8.0,
        pull_freq_rad_s: 2.0,
    };
    let t = 0.01;
    let bl = AccelBlend::new(&rp, t);
    let (th, thm, b, onset, l) = (0.02, 0.019, 0.05, 0.8, 1.1);
    let k = AxisConstraints::new(th, thm, Interval::symmetric(0.3), 2.0, 20.0, t);
    let s = bl.solve(b, onset, l, &k, 0.0205);
    let pred = 2.0 * th - thm;
    let rate = (th - thm) / t;
    let w = 3.0 * onset * (-8.0f64 * th).exp();
    let pull = 4.0 * (b - th) - 4.0 * rate;
    let acc = (pull + w * onset / l) / (1.0 + w);
    assert!(close(s.w, w, 1e-12), "{} {w}", s.w);
    assert!(close(s.c, pred + t * t * onset / l, 1e-15));
    assert!(close(s.solution.unconstrained, pred + t * t * acc, 1e-15));
    // Reachable: the answer is the blended angle.
    assert!(close(s.solution.theta, pred + t * t * acc, 1e-15));
    // A negative onset weighs by its size; the demand keeps its sign.
    let s = bl.solve(b, -onset, l, &k, 0.0205);
    let acc = (pull - w * onset / l) / (1.0 + w);
    assert!(close(s.w, w, 1e-12));
    assert!(close(s.solution.theta, pred + t * t * acc, 1e-15));
}

/// The default tilt acceleration limit is the otoliths' threshold over the
/// head height; a configured one is used as it is.
#[test]
fn tilt_acceleration_limit_per_head_height() {
    let tp = TiltParams::default();
    assert!(close(
        tp.accel_limit_for(0.9),
        TILT_ONSET_THRESHOLD_MPS2 / 0.9,
        1e-15
    ));
    assert!(close(tp.accel_limit_for(1.2), 0.17 / 1.2, 1e-15));
    let tp = TiltParams {
        accel_limit_rad_s2: Some(0.05),
        ..tp
    };
    assert_eq!(tp.accel_limit_for(0.9), 0.05);
}

/// Each check refuses the value at or past its limit, names the field, and
/// accepts the value just inside it.
#[test]
fn parameters_are_refused_at_their_limits() {
    let ok = CueingParams::default();
    ok.validate().unwrap();
    let refuse = |p: CueingParams, field: &str| {
        let e = p.validate().expect_err(field).to_string();
        assert!(e.contains(field), "{field}: {e}");
        let e = Clwf::new(&p).expect_err(field).to_string();
        assert!(e.contains(field), "{field}: {e}");
    };
    // positive: 0 and negative refused, a small positive accepted.
    for v in [0.0, -1.0, f64::NAN] {
        refuse(
            CueingParams {
                head_height_pitch_m: v,
                ..ok
            },
            "head_height_pitch_m",
        );
    }
    CueingParams {
        head_height_pitch_m: 1e-3,
        ..ok
    }
    .validate()
    .unwrap();
    // non_negative: 0 accepted, negative refused.
    let mut p = ok;
    p.tilt.ks = 0.0;
    p.validate().unwrap();
    p.tilt.ks = -1e-9;
    refuse(p, "tilt.ks");
    // unit_fraction: 1 accepted, 0 and above 1 refused.
    let mut p = ok;
    p.onset.gain = 1.0;
    p.validate().unwrap();
    for v in [0.0, 1.0 + 1e-12] {
        p.onset.gain = v;
        refuse(p, "onset.gain");
    }
    // Nyquist: a break frequency at π/T refused, well below accepted.
    let mut p = ok;
    p.tilt.lp_freq_rad_s = std::f64::consts::PI / p.period_s;
    refuse(p, "tilt.lp_freq_rad_s");
    p.tilt.lp_freq_rad_s = 0.9 * std::f64::consts::PI / p.period_s;
    p.validate().unwrap();
    // The indifference rate may equal the yaw rate bound, not exceed it.
    let mut p = ok;
    p.washout.yaw_indifference_rad_s = p.limits.yaw_rate_rad_s;
    p.validate().unwrap();
    p.washout.yaw_indifference_rad_s = p.limits.yaw_rate_rad_s * (1.0 + 1e-9);
    refuse(p, "washout.yaw_indifference_rad_s");
    // The perceptual return at exactly 1/T is accepted, above refused.
    let mut p = ok;
    p.perceptual.return_freq_rad_s = 1.0 / p.period_s;
    p.validate().unwrap();
    p.perceptual.return_freq_rad_s = 1.0 / p.period_s * (1.0 + 1e-9);
    refuse(p, "perceptual.return_freq_rad_s");
    // The tilt return's cap: at least the tilt rate limit, and finite.
    let mut p = ok;
    p.tilt_return.max_rate_rad_s = p.tilt.rate_limit_rad_s;
    p.validate().unwrap();
    for v in [
        p.tilt.rate_limit_rad_s * (1.0 - 1e-9),
        f64::INFINITY,
        f64::NAN,
    ] {
        p.tilt_return.max_rate_rad_s = v;
        refuse(p, "tilt_return.max_rate_rad_s");
    }
    // The period: at most 0.1 s.
    CueingParams {
        period_s: 0.1,
        ..ok
    }
    .validate()
    .unwrap_or_else(|e| {
        // 0.1 s may fail a Nyquist check of a default break frequency;
        // the period itself is not the field named then.
        assert!(!e.to_string().starts_with("period_s"), "{e}");
    });
    refuse(
        CueingParams {
            period_s: 0.1 + 1e-9,
            ..ok
        },
        "period_s",
    );
    let _ = Algorithm::Roma;
}
