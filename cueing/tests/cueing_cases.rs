//! ROMA's KKT clamp and the classical washout (CLWF) on cases solved by hand
//! (docs/design.md §5). Every expected number is worked out in the comment
//! above it, from the problem statement, not from the code.

use cueing::bounds::Interval;
use cueing::frames::{MotionInput, Vec3, G0};
use cueing::params::CueingParams;
use cueing::roma::{solve, AxisConstraints, KktCase};
use cueing::washout::Clwf;
use nalgebra::Complex;

type C = Complex<f64>;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

// ---- ROMA: min (θ − b)² + W (θ − c)² over the constraint intervals -------
//
// K1 with the active constraint written g = (θ − m)² − r² (m its midpoint):
// 2[(1 + W)θ − (b + Wc)] + 2μ(θ − m) = 0, so μ = (b + Wc − (1 + W)θ)/(θ − m).

#[test]
fn roma_interior_case() {
    // b = 0.02, c = 0.01, W = 1: θ_u = (0.02 + 0.01)/2 = 0.015.
    // State θ_k = 0.014, θ_(k−1) = 0.013; ±0.2 rad, 1 rad/s, 6 rad/s², T = 10 ms:
    // rate [0.004, 0.024]; a = 6e-4, prediction 2·0.014 − 0.013 = 0.015 so the
    // acceleration window is [0.0144, 0.0156]; braking toward 0.2 from 0.014
    // allows √(a² + 2a·0.186) − a ≈ 0.01435, i.e. up to ≈ 0.0284.
    // 0.015 is inside everything: Case 1, θ* = 0.015, μ = 0.
    let k = AxisConstraints::new(0.014, 0.013, Interval::symmetric(0.2), 1.0, 6.0, 0.01);
    let s = solve(0.02, 0.01, 1.0, &k);
    assert_eq!(s.case, KktCase::Interior);
    assert!(close(s.theta, 0.015, 1e-15), "{}", s.theta);
    assert!(close(s.unconstrained, 0.015, 1e-15));
    assert_eq!(
        s.mu.position + s.mu.rate + s.mu.acceleration + s.mu.braking,
        0.0
    );
    assert!(close(
        k.braking.hi,
        0.014 + ((6e-4f64).powi(2) + 2.0 * 6e-4 * 0.186).sqrt() - 6e-4,
        1e-15
    ));
}

#[test]
fn roma_position_case() {
    // b = 0.3, c = 0.1, W = 3: θ_u = (0.3 + 0.3)/4 = 0.15.
    // Position [−0.1, 0.12]; at rest on the upper bound (θ_k = θ_(k−1) = 0.12).
    // Rate (1 rad/s) [0.11, 0.13], acceleration (6 rad/s²) [0.1194, 0.1206],
    // braking toward 0.12 from 0.12: a step of 0. Feasible [0.1194, 0.12]:
    // θ* = 0.12, on the position bound (Case 2).
    // μ₁ = (0.3 + 0.3 − 4·0.12)/(0.12 − 0.01) = 0.12/0.11 = 12/11.
    let k = AxisConstraints::new(0.12, 0.12, Interval::new(-0.1, 0.12), 1.0, 6.0, 0.01);
    let s = solve(0.3, 0.1, 3.0, &k);
    assert_eq!(s.case, KktCase::Position);
    assert_eq!(s.theta, 0.12);
    assert!(
        close(s.mu.position, 12.0 / 11.0, 1e-12),
        "μ₁ {}",
        s.mu.position
    );
    assert_eq!(s.mu.rate, 0.0);
}

#[test]
fn roma_rate_case() {
    // W = 0, b = 0.05. θ_k = 0, θ_(k−1) = −0.005 (0.5 rad/s up); ±0.5 rad,
    // 0.6 rad/s → rate window [−0.006, 0.006]; 20 rad/s² → a = 0.002,
    // prediction 0.005, acceleration window [0.003, 0.007]; braking toward
    // 0.5 allows √(4e-6 + 2e-3) − 0.002 ≈ 0.0428. Feasible [0.003, 0.006]:
    // θ* = 0.006 on the rate bound (Case 3).
    // μ₂ = (0.05 − 0.006)/(0.006 − 0) = 0.044/0.006 = 22/3.
    let k = AxisConstraints::new(0.0, -0.005, Interval::symmetric(0.5), 0.6, 20.0, 0.01);
    let s = solve(0.05, 0.0, 0.0, &k);
    assert_eq!(s.case, KktCase::Rate);
    assert!(close(s.theta, 0.006, 1e-15), "{}", s.theta);
    assert!(close(s.mu.rate, 22.0 / 3.0, 1e-9), "μ₂ {}", s.mu.rate);
    assert_eq!(s.mu.position, 0.0);
}

#[test]
fn roma_acceleration_case() {
    // At rest at 0, W = 0, b = 0.1; ±0.2 rad, 1 rad/s, 6 rad/s², 10 ms:
    // acceleration window ±6e-4 is the tightest: θ* = 6e-4.
    // μ = (0.1 − 6e-4)/(6e-4 − 0) = 0.0994/0.0006 = 165.666…
    let k = AxisConstraints::new(0.0, 0.0, Interval::symmetric(0.2), 1.0, 6.0, 0.01);
    let s = solve(0.1, 0.0, 0.0, &k);
    assert_eq!(s.case, KktCase::Acceleration);
    assert!(close(s.theta, 6e-4, 1e-15));
    assert!(
        close(s.mu.acceleration, 0.0994 / 0.0006, 1e-9),
        "{}",
        s.mu.acceleration
    );
    // Mirrored problem, mirrored answer.
    let s = solve(-0.1, 0.0, 0.0, &k);
    assert!(close(s.theta, -6e-4, 1e-15));
}

#[test]
fn roma_braking_case() {
    // θ_k = 0.095, θ_(k−1) = 0.09 (0.5 rad/s up), bound 0.1 is d = 0.005 away;
    // 50 rad/s² → a = 0.005. Braking: Δ ≤ √(a² + 2ad) − a = √(7.5e-5) − 0.005
    // = 0.0086602540378 − 0.005 = 0.0036602540378, so θ ≤ 0.0986602540378.
    // Rate (1 rad/s) [0.085, 0.105], acceleration [0.095, 0.105], position
    // ≤ 0.1: the braking bound is the tightest. b = 0.2 pulls up to it.
    // Check: Δ + Δ²/(2a) = 0.00366025 + 0.00133975 = 0.005 = d (stops on the bound).
    let k = AxisConstraints::new(0.095, 0.09, Interval::new(-0.1, 0.1), 1.0, 50.0, 0.01);
    let s = solve(0.2, 0.0, 0.0, &k);
    assert_eq!(s.case, KktCase::Braking);
    assert!(close(s.theta, 0.0986602540378, 1e-12), "{}", s.theta);
    let step = s.theta - 0.095;
    assert!(close(step + step * step / (2.0 * 0.005), 0.005, 1e-15));
}

#[test]
fn roma_recovery_case() {
    // Left outside: θ_k = θ_(k−1) = 0.2 with the position [−0.1, 0.1]. Rate
    // [0.19, 0.21], acceleration (6 rad/s², a = 6e-4) [0.1994, 0.2006];
    // position ∩ braking is empty (braking allows ≥ 0.2 − (√(a² + 0.6a) − a)
    // ≈ 0.1816 but the position ends at 0.1). Recovery: the point of the
    // acceleration ∩ rate set nearest the target set's middle: θ* = 0.1994,
    // back toward the workspace at full deceleration.
    let k = AxisConstraints::new(0.2, 0.2, Interval::new(-0.1, 0.1), 1.0, 6.0, 0.01);
    let s = solve(0.0, 0.0, 0.0, &k);
    assert_eq!(s.case, KktCase::Recovery);
    assert!(close(s.theta, 0.1994, 1e-15), "{}", s.theta);
}

// ---- CLWF --------------------------------------------------------------------

const T: f64 = 0.01;

fn rest() -> MotionInput {
    MotionInput {
        specific_force: Vec3::new(0.0, 0.0, G0),
        angular_velocity: Vec3::zeros(),
    }
}

/// Tustin pole of a continuous pole `s` with pre-warped constant `k`.
fn tustin_pole(k: f64, s: C) -> C {
    (C::new(k, 0.0) + s) / (C::new(k, 0.0) - s)
}

fn prewarp(w: f64) -> f64 {
    w / (w * T / 2.0).tan()
}

fn hp2_poles_and_gain(w: f64, zeta: f64) -> ([C; 2], C, f64) {
    let k = prewarp(w);
    let d = C::new(zeta * zeta - 1.0, 0.0).sqrt() * w;
    let s1 = C::new(-zeta * w, 0.0) + d;
    let s2 = C::new(-zeta * w, 0.0) - d;
    // H(z) = K² (z − 1)² / ((K − s1)(K − s2)(z − z1)(z − z2)).
    let g = (C::new(k, 0.0) - s1) * (C::new(k, 0.0) - s2);
    ([tustin_pole(k, s1), tustin_pole(k, s2)], g, k)
}

#[test]
fn clwf_yaw_rate_step_integrates_the_high_passed_rate_and_washes_out() {
    // A yaw-rate step r0 at the level seat: the Euler yaw rate is r0, its
    // second-order high-pass has the step response (partial fractions)
    //   y[n] = Σ_k R_k z_kⁿ,  R_k = K²(z_k − 1)² / (g (z_k − 1)(z_k − z_j)) · r0,
    // and θ_att[n] = T Σ_{m≤n} y[m] = T Σ_k R_k (1 − z_k^{n+1})/(1 − z_k),
    // which tends to T Σ_k R_k/(1 − z_k) = 0 (the (z − 1)² zero): the yaw
    // washes back home.
    // Damping 0.8 rather than the default 1 (distinct poles, so the
    // partial fractions have simple residues).
    let mut p = CueingParams {
        period_s: T,
        ..CueingParams::default()
    };
    p.rotation.hp_damping = 0.8;
    let (w, zeta) = (p.rotation.yaw_hp_freq_rad_s, p.rotation.hp_damping);
    let mut f = Clwf::new(&p).unwrap();
    f.start(&rest());
    let r0 = 0.3;
    let ([z1, z2], g, k) = hp2_poles_and_gain(w, zeta);
    let one = C::new(1.0, 0.0);
    let res = |zk: C, zj: C| (zk - one) * (zk - one) * (k * k * r0) / (g * (zk - one) * (zk - zj));
    let (r1, r2) = (res(z1, z2), res(z2, z1));
    let input = MotionInput {
        angular_velocity: Vec3::new(0.0, 0.0, r0),
        ..rest()
    };
    let mut peak = 0.0f64;
    let n_end = (40.0 / (zeta * w * T)) as i32;
    let mut last = 0.0;
    for n in 0..n_end {
        let out = f.step(&input, 0.0, 0.0);
        let y = r1 * z1.powi(n) + r2 * z2.powi(n);
        let att = (r1 * (one - z1.powi(n + 1)) / (one - z1)
            + r2 * (one - z2.powi(n + 1)) / (one - z2))
            * T;
        assert!(
            close(out.euler_rate_hp[0], y.re, 1e-12),
            "n {n}: rate {} vs {}",
            out.euler_rate_hp[0],
            y.re
        );
        assert!(
            close(out.attitude[0], att.re, 1e-12),
            "n {n}: θ_att {} vs {}",
            out.attitude[0],
            att.re
        );
        assert_eq!(out.command[0], out.attitude[0], "yaw has no tilt");
        // Pitch and roll untouched by a level yaw.
        assert_eq!(out.attitude[1], 0.0);
        assert_eq!(out.attitude[2], 0.0);
        peak = peak.max(out.attitude[0]);
        last = out.attitude[0];
    }
    assert!(
        peak > 0.01,
        "the seat yawed left (positive) for a positive ω_z: {peak}"
    );
    assert!(last.abs() < 1e-9 * peak.max(1.0), "washed out: {last}");
}

#[test]
fn clwf_specific_force_step_gives_the_onset_and_a_rate_and_acceleration_limited_tilt() {
    // A forward step a0 = 3 m/s² from rest.
    // * Onset: gain × third-order high-pass step response (partial fractions
    //   over the two HP2 poles and the washout pole).
    // * Tilt target −k_s·â_lp/g; the tilt moves toward it at most rate·T per
    //   step, changes its step by at most α_tilt·T², reaches the full rate
    //   on the way, and ends at −k_s·a0/g (nose up).
    let mut p = CueingParams {
        period_s: T,
        ..CueingParams::default()
    };
    p.onset.hp_damping = 0.8; // distinct poles (see above)
    let mut f = Clwf::new(&p).unwrap();
    f.start(&rest());
    let a0 = 3.0;
    let input = MotionInput {
        specific_force: Vec3::new(a0, 0.0, G0),
        ..rest()
    };
    let (w, zeta, wb) = (
        p.onset.hp_freq_rad_s,
        p.onset.hp_damping,
        p.onset.washout_freq_rad_s,
    );
    let ([z1, z2], g2, k) = hp2_poles_and_gain(w, zeta);
    let kb = prewarp(wb);
    let zb = C::new((kb - wb) / (kb + wb), 0.0);
    let poles = [z1, z2, zb];
    let one = C::new(1.0, 0.0);
    let num = |z: C| (z - one).powi(3) * (k * k * kb / (kb + wb)) / g2;
    let step_hp3 = |n: i32| {
        let mut y = C::new(0.0, 0.0);
        for (i, &zk) in poles.iter().enumerate() {
            let mut d = zk - one;
            for (j, &zj) in poles.iter().enumerate() {
                if i != j {
                    d *= zk - zj;
                }
            }
            y += num(zk) * zk.powi(n) / d;
        }
        y.re
    };
    let rate_step = p.tilt.rate_limit_rad_s * T;
    assert_eq!(f.tilt_max_step(), rate_step);
    let final_tilt = -p.tilt.ks * a0 / G0;
    let mut prev_tilt = 0.0;
    let mut prev_step = 0.0;
    let accel_step = p.tilt.accel_limit_for(p.head_height_pitch_m) * T * T;
    let mut limited_steps = 0;
    let n_end =
        (60.0 / (p.tilt.lp_freq_rad_s * T)).max(1.2 * final_tilt.abs() / rate_step) as i32 + 200;
    let mut out = f.step(&rest(), 0.0, 0.0);
    assert_eq!(out.tilt, [0.0, 0.0]);
    for n in 0..n_end {
        out = f.step(&input, 0.0, 0.0);
        if n < 2000 {
            let want = a0 * step_hp3(n);
            assert!(
                close(out.onset_unscaled[0], want, 1e-9),
                "n {n}: onset {} vs {want}",
                out.onset_unscaled[0]
            );
            assert_eq!(out.onset[0], p.onset.gain * out.onset_unscaled[0]);
        }
        let d = out.tilt[0] - prev_tilt;
        // The tilt moves toward its target at most at the rate limit, and
        // changes its step by at most the acceleration limit (the tilt's own
        // head onset under the threshold, docs/design.md §5.3).
        assert!(
            d.abs() <= rate_step * (1.0 + 1e-12),
            "n {n}: step {d} above {rate_step}"
        );
        assert!(
            (d - prev_step).abs() <= accel_step * (1.0 + 1e-9),
            "n {n}: step change {} above {accel_step}",
            d - prev_step
        );
        assert!(d <= 1e-15, "n {n}: nose-up tilt for a forward push");
        if close(d.abs(), rate_step, 1e-15) {
            limited_steps += 1;
        }
        prev_step = d;
        prev_tilt = out.tilt[0];
        assert_eq!(out.tilt[1], 0.0);
    }
    assert!(
        limited_steps > 0,
        "the case never reached the tilt-rate limit"
    );
    assert!(
        close(out.tilt[0], final_tilt, 1e-9),
        "tilt {} vs {final_tilt}",
        out.tilt[0]
    );
    assert!(close(out.command[1], out.attitude[1] + out.tilt[0], 0.0));
}

#[test]
fn clwf_ramp_in_specific_force_lags_by_the_low_pass_delay() {
    // A lateral specific-force ramp j·t through the sustained channel's
    // low-pass ω²/(s² + 2ζωs + ω²), Tustin with pre-warping: in steady state
    // the output is the ramp delayed by τ = −T·H_d′(1) = T·(2ζ/ω)·(K/2)
    // = (2ζ/ω)·(ωT/2)/tan(ωT/2) (H_c′(0) = −2ζ/ω, ds/dz at z = 1 is K/2).
    // The onset high-pass (three zeros at z = 1) of a ramp tends to 0.
    let p = CueingParams {
        period_s: T,
        ..CueingParams::default()
    };
    let mut f = Clwf::new(&p).unwrap();
    f.start(&rest());
    let (w, zeta) = (p.tilt.lp_freq_rad_s, p.tilt.lp_damping);
    let tau = (2.0 * zeta / w) * (w * T / 2.0) / (w * T / 2.0).tan();
    let slope = 0.05;
    let n_end = (80.0 / (zeta * w * T)) as usize;
    let mut out = f.step(&rest(), 0.0, 0.0);
    for n in 0..n_end {
        let t = n as f64 * T;
        let input = MotionInput {
            specific_force: Vec3::new(0.0, slope * t, G0),
            ..rest()
        };
        out = f.step(&input, 0.0, 0.0);
    }
    let t_last = (n_end - 1) as f64 * T;
    let want = slope * (t_last - tau);
    assert!(
        close(out.sustained[1], want, 1e-9),
        "lp {} vs ramp − lag {want} (τ {tau} s)",
        out.sustained[1]
    );
    assert!(
        out.onset_unscaled[1].abs() < 1e-6,
        "onset of a ramp: {}",
        out.onset_unscaled[1]
    );
    // The roll tilt leans the seat toward +k_s·â_y/g (positive roll for a
    // leftward platform force).
    assert!(out.tilt[1] > 0.0);
}
