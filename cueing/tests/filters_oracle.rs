//! Independent oracles for every filter in `cueing::filters`.
//!
//! Nothing here reads a filter coefficient. The oracle is worked out in the
//! test from the continuous prototype and the bilinear transform with the
//! break frequency pre-warped (docs/design.md §5):
//!
//! * `K = ω₀ / tan(ω₀T/2)` and `s = K (z − 1)/(z + 1)`, so the discrete
//!   response at frequency Ω is exactly the continuous one at
//!   `ω_a = K tan(ΩT/2)`: `H_d(e^{jΩT}) = H_c(j ω_a)`, and at the break
//!   frequency (Ω = ω₀) it is `H_c(j ω₀)`;
//! * each continuous pole `s_k` maps to `z_k = (K + s_k)/(K − s_k)` and
//!   `s − s_k = (K − s_k)(z − z_k)/(z + 1)`, which gives `H_d(z)` as a
//!   numerator over `∏ (z − z_k)`; the step response then follows from
//!   partial fractions: `y[n] = H_d(1) + Σ_k N(z_k) z_kⁿ / ((z_k − 1) ∏_{j≠k} (z_k − z_j))`.
//!
//! The filter's own frequency response is measured from its impulse response,
//! `Σ h[n] e^{−jΩTn}` (truncated where the tail is below 1e-20).

use cueing::filters::{HighPass1, HighPass2, HighPass3, LowPass1, LowPass2, RateLimiter};
use nalgebra::Complex;
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, FRAC_PI_4, PI};

type C = Complex<f64>;

const PERIODS: [f64; 2] = [0.01, 0.001];

fn j() -> C {
    C::new(0.0, 1.0)
}

/// The pre-warped bilinear constant, rad/s.
fn prewarp(omega: f64, period: f64) -> f64 {
    omega / (omega * period / 2.0).tan()
}

/// The continuous frequency at which the discrete filter's response at `big_omega` is read, rad/s.
fn analog_frequency(omega0: f64, period: f64, big_omega: f64) -> f64 {
    prewarp(omega0, period) * (big_omega * period / 2.0).tan()
}

/// Samples after which the impulse response of a second-order section
/// (ω rad/s, ζ) is below e^{-60} of its start: its slowest pole decays at
/// `ω(ζ − √(ζ² − 1))` for ζ > 1, at `ζω` otherwise.
fn second_order_samples(omega: f64, zeta: f64, period: f64) -> usize {
    let sigma = if zeta > 1.0 {
        omega * (zeta - (zeta * zeta - 1.0).sqrt())
    } else {
        zeta * omega
    };
    (70.0 / (sigma * period)) as usize
}

/// Roots of `s² + 2ζωs + ω²` (rad/s).
fn second_order_poles(omega: f64, zeta: f64) -> [C; 2] {
    let d = C::new(zeta * zeta - 1.0, 0.0).sqrt() * omega;
    [
        C::new(-zeta * omega, 0.0) + d,
        C::new(-zeta * omega, 0.0) - d,
    ]
}

/// Maps a continuous pole to the z plane through `s = K (z−1)/(z+1)`.
fn tustin_pole(k: f64, s: C) -> C {
    (C::new(k, 0.0) + s) / (C::new(k, 0.0) - s)
}

/// The filter's measured frequency response at `big_omega` (rad/s): the DTFT
/// of its impulse response, `n` samples.
fn measured_response(mut step: impl FnMut(f64) -> f64, period: f64, big_omega: f64, n: usize) -> C {
    let mut acc = C::new(0.0, 0.0);
    for k in 0..n {
        let h = step(if k == 0 { 1.0 } else { 0.0 });
        acc += C::from_polar(h, -big_omega * period * k as f64);
    }
    acc
}

/// Step response `y[n]` of `N(z) / ∏(z − z_k)` by partial fractions (distinct poles).
fn step_by_partial_fractions(num: &dyn Fn(C) -> C, poles: &[C], n: i32) -> f64 {
    let one = C::new(1.0, 0.0);
    let mut den_at_1 = one;
    for &p in poles {
        den_at_1 *= one - p;
    }
    let mut y = num(one) / den_at_1;
    for (k, &zk) in poles.iter().enumerate() {
        let mut d = zk - one;
        for (i, &zi) in poles.iter().enumerate() {
            if i != k {
                d *= zk - zi;
            }
        }
        y += num(zk) * zk.powi(n) / d;
    }
    assert!(y.im.abs() < 1e-9, "step response not real: {y}");
    y.re
}

fn assert_close(got: C, want: C, tol: f64, what: &str) {
    assert!(
        (got - want).norm() < tol,
        "{what}: measured {got} (|.| {}, arg {}°) vs oracle {want} (|.| {}, arg {}°)",
        got.norm(),
        got.arg().to_degrees(),
        want.norm(),
        want.arg().to_degrees()
    );
}

// ---- First order ---------------------------------------------------------

#[test]
fn first_order_break_frequency_magnitude_and_phase() {
    for &t in &PERIODS {
        for w0 in [0.5, 2.0, 8.0] {
            let n = (60.0 / (w0 * t)) as usize;
            let mut lp = LowPass1::new(w0, t).unwrap();
            let h = measured_response(|u| lp.step(u), t, w0, n);
            // ω₀/(jω₀ + ω₀) = 1/(1 + j): |H| = 1/√2, phase −45°.
            assert!(
                (h.norm() - FRAC_1_SQRT_2).abs() < 1e-9,
                "LP1 |H| {}",
                h.norm()
            );
            assert!((h.arg() + FRAC_PI_4).abs() < 1e-9, "LP1 arg {}", h.arg());
            let mut hp = HighPass1::new(w0, t).unwrap();
            let h = measured_response(|u| hp.step(u), t, w0, n);
            // jω₀/(jω₀ + ω₀) = j/(1 + j): |H| = 1/√2, phase +45°.
            assert!(
                (h.norm() - FRAC_1_SQRT_2).abs() < 1e-9,
                "HP1 |H| {}",
                h.norm()
            );
            assert!((h.arg() - FRAC_PI_4).abs() < 1e-9, "HP1 arg {}", h.arg());
        }
    }
}

#[test]
fn first_order_response_around_the_break_frequency() {
    for &t in &PERIODS {
        let w0 = 2.0;
        let n = (60.0 / (w0 * t)) as usize;
        for ratio in [0.1, 0.5, 0.8, 1.25, 2.0, 10.0] {
            let big = w0 * ratio;
            let wa = analog_frequency(w0, t, big);
            let s = j() * wa;
            let mut lp = LowPass1::new(w0, t).unwrap();
            let want = C::new(w0, 0.0) / (s + w0);
            assert_close(
                measured_response(|u| lp.step(u), t, big, n),
                want,
                1e-9,
                "LP1",
            );
            let mut hp = HighPass1::new(w0, t).unwrap();
            let want = s / (s + w0);
            assert_close(
                measured_response(|u| hp.step(u), t, big, n),
                want,
                1e-9,
                "HP1",
            );
        }
    }
}

#[test]
fn first_order_step_responses_are_the_closed_form() {
    for &t in &PERIODS {
        let w0 = 1.5;
        let k = prewarp(w0, t);
        // s + ω₀ = ((K + ω₀) z − (K − ω₀))/(z + 1): one pole p = (K − ω₀)/(K + ω₀).
        let p = tustin_pole(k, C::new(-w0, 0.0));
        let g = k + w0;
        let lp_num = move |z: C| (z + 1.0) * (w0 / g);
        let hp_num = move |z: C| (z - 1.0) * (k / g);
        let mut lp = LowPass1::new(w0, t).unwrap();
        let mut hp = HighPass1::new(w0, t).unwrap();
        for n in 0..((8.0 / (w0 * t)) as i32) {
            let y_lp = lp.step(1.0);
            let y_hp = hp.step(1.0);
            let want_lp = step_by_partial_fractions(&lp_num, &[p], n);
            let want_hp = step_by_partial_fractions(&hp_num, &[p], n);
            assert!(
                (y_lp - want_lp).abs() < 1e-12,
                "LP1 n {n}: {y_lp} vs {want_lp}"
            );
            assert!(
                (y_hp - want_hp).abs() < 1e-12,
                "HP1 n {n}: {y_hp} vs {want_hp}"
            );
            // The two are complementary: LP + HP = 1 for a unit step.
            assert!((y_lp + y_hp - 1.0).abs() < 1e-12);
        }
    }
}

// ---- Second order --------------------------------------------------------

#[test]
fn second_order_break_frequency_magnitude_and_phase() {
    for &t in &PERIODS {
        for (w0, zeta) in [(2.5, 1.0), (2.0, 0.7), (1.0, 0.3), (4.0, 1.6)] {
            let n = second_order_samples(w0, zeta, t);
            let mut lp = LowPass2::new(w0, zeta, t).unwrap();
            let h = measured_response(|u| lp.step(u), t, w0, n);
            // ω₀²/(−ω₀² + 2jζω₀² + ω₀²) = 1/(2jζ): |H| = 1/(2ζ), phase −90°.
            assert!((h.norm() - 0.5 / zeta).abs() < 1e-8, "LP2 |H| {}", h.norm());
            assert!((h.arg() + FRAC_PI_2).abs() < 1e-8, "LP2 arg {}", h.arg());
            let mut hp = HighPass2::new(w0, zeta, t).unwrap();
            let h = measured_response(|u| hp.step(u), t, w0, n);
            // −ω₀²/(2jζω₀²) = j/(2ζ): |H| = 1/(2ζ), phase +90°.
            assert!((h.norm() - 0.5 / zeta).abs() < 1e-8, "HP2 |H| {}", h.norm());
            assert!((h.arg() - FRAC_PI_2).abs() < 1e-8, "HP2 arg {}", h.arg());
        }
    }
}

#[test]
fn second_order_response_around_the_break_frequency() {
    for &t in &PERIODS {
        for (w0, zeta) in [(2.5, 1.0), (2.0, 0.7), (4.0, 1.6)] {
            let n = second_order_samples(w0, zeta, t);
            for ratio in [0.2, 0.6, 0.9, 1.1, 1.7, 5.0] {
                let big = w0 * ratio;
                let s = j() * analog_frequency(w0, t, big);
                let den = s * s + s * (2.0 * zeta * w0) + w0 * w0;
                let mut lp = LowPass2::new(w0, zeta, t).unwrap();
                let want = C::new(w0 * w0, 0.0) / den;
                assert_close(
                    measured_response(|u| lp.step(u), t, big, n),
                    want,
                    1e-8,
                    "LP2",
                );
                let mut hp = HighPass2::new(w0, zeta, t).unwrap();
                let want = s * s / den;
                assert_close(
                    measured_response(|u| hp.step(u), t, big, n),
                    want,
                    1e-8,
                    "HP2",
                );
            }
        }
    }
}

#[test]
fn second_order_step_responses_are_the_closed_form() {
    for &t in &PERIODS {
        // Complex poles (ζ < 1) and two real poles (ζ > 1).
        for (w0, zeta) in [(2.0, 0.7), (3.0, 0.2), (4.0, 1.6)] {
            let k = prewarp(w0, t);
            let [s1, s2] = second_order_poles(w0, zeta);
            let poles = [tustin_pole(k, s1), tustin_pole(k, s2)];
            let g = (C::new(k, 0.0) - s1) * (C::new(k, 0.0) - s2);
            let lp_num = move |z: C| (z + 1.0) * (z + 1.0) * (w0 * w0) / g;
            let hp_num = move |z: C| (z - 1.0) * (z - 1.0) * (k * k) / g;
            let mut lp = LowPass2::new(w0, zeta, t).unwrap();
            let mut hp = HighPass2::new(w0, zeta, t).unwrap();
            for n in 0..((10.0 / (zeta * w0 * t)) as i32) {
                let y_lp = lp.step(1.0);
                let y_hp = hp.step(1.0);
                let want_lp = step_by_partial_fractions(&lp_num, &poles, n);
                let want_hp = step_by_partial_fractions(&hp_num, &poles, n);
                assert!(
                    (y_lp - want_lp).abs() < 1e-9,
                    "LP2 ζ {zeta} n {n}: {y_lp} vs {want_lp}"
                );
                assert!(
                    (y_hp - want_hp).abs() < 1e-9,
                    "HP2 ζ {zeta} n {n}: {y_hp} vs {want_hp}"
                );
            }
        }
    }
}

#[test]
fn critically_damped_step_response_is_the_repeated_pole_form() {
    // ζ = 1: one double pole z_p = (K − ω)/(K + ω). With x = 1 − z_p, the
    // unit step of the low-pass is y[n] = 1 − z_pⁿ (1 + c n) where
    // y[0] = ω²/(K + ω)² fixes the constant: 1 − 1 = 0 at n = 0 would
    // disagree, so y[n] = 1 + (A + B n) z_pⁿ with A = y[0] − 1 and B from y[1].
    // Instead of solving from the filter's own outputs, derive A and B from
    // the residues of H(z) zⁿ/(z − 1) at the double pole:
    //   H(z) = G (z + 1)² / (z − z_p)², G = ω²/(K + ω)²,
    //   y[n] = H(1) + d/dz [G (z + 1)² zⁿ / (z − 1)] at z_p.
    for &t in &PERIODS {
        let w = 2.5;
        let k = prewarp(w, t);
        let zp = (k - w) / (k + w);
        let g = w * w / ((k + w) * (k + w));
        let mut lp = LowPass2::new(w, 1.0, t).unwrap();
        for n in 0..((10.0 / (w * t)) as i32) {
            let nf = n as f64;
            // f(z) = G (z+1)² zⁿ / (z−1); f' = G zⁿ⁻¹ (z+1) [ (2z + n(z+1))(z−1) − z(z+1) ] / (z−1)².
            let z = zp;
            let deriv = g
                * z.powi(n - 1)
                * (z + 1.0)
                * ((2.0 * z + nf * (z + 1.0)) * (z - 1.0) - z * (z + 1.0))
                / ((z - 1.0) * (z - 1.0));
            let want = 1.0 + deriv;
            let got = lp.step(1.0);
            assert!((got - want).abs() < 1e-10, "n {n}: {got} vs {want}");
        }
    }
}

// ---- Third order ---------------------------------------------------------

#[test]
fn third_order_response_at_and_around_the_break_frequencies() {
    for &t in &PERIODS {
        let (w0, zeta, wb) = (2.5, 1.0, 0.5);
        let n = (60.0 / (wb * t)) as usize;
        for big in [0.25, wb, 1.0, w0, 6.0] {
            let s = j() * analog_frequency(w0, t, big);
            let sb = j() * analog_frequency(wb, t, big);
            let want = s * s / (s * s + s * (2.0 * zeta * w0) + w0 * w0) * (sb / (sb + wb));
            let mut f = HighPass3::new(w0, zeta, wb, t).unwrap();
            assert_close(
                measured_response(|u| f.step(u), t, big, n),
                want,
                1e-8,
                "HP3",
            );
        }
        // At the first-order washout's break: its factor is j/(1+j) (+45°).
        let mut f = HighPass3::new(w0, zeta, wb, t).unwrap();
        let mut hp2 = HighPass2::new(w0, zeta, t).unwrap();
        let h3 = measured_response(|u| f.step(u), t, wb, n);
        let h2 = measured_response(|u| hp2.step(u), t, wb, n);
        let ratio = h3 / h2;
        assert!(
            (ratio.norm() - FRAC_1_SQRT_2).abs() < 1e-8 && (ratio.arg() - FRAC_PI_4).abs() < 1e-8
        );
    }
}

#[test]
fn third_order_step_response_is_the_closed_form() {
    for &t in &PERIODS {
        let (w0, zeta, wb) = (2.0, 0.7, 0.4);
        let k = prewarp(w0, t);
        let kb = prewarp(wb, t);
        let [s1, s2] = second_order_poles(w0, zeta);
        let poles = [
            tustin_pole(k, s1),
            tustin_pole(k, s2),
            tustin_pole(kb, C::new(-wb, 0.0)),
        ];
        let g = (C::new(k, 0.0) - s1) * (C::new(k, 0.0) - s2) * (kb + wb);
        let num = move |z: C| (z - 1.0) * (z - 1.0) * (z - 1.0) * (k * k * kb) / g;
        let mut f = HighPass3::new(w0, zeta, wb, t).unwrap();
        for n in 0..((10.0 / (wb * t)) as i32) {
            let got = f.step(1.0);
            let want = step_by_partial_fractions(&num, &poles, n);
            assert!((got - want).abs() < 1e-10, "HP3 n {n}: {got} vs {want}");
        }
    }
}

// ---- State handling ------------------------------------------------------

#[test]
fn reset_forgets_the_past_and_reset_steady_holds_a_constant() {
    let t = 0.01;
    let fresh = (
        LowPass1::new(1.0, t).unwrap(),
        HighPass1::new(1.0, t).unwrap(),
        LowPass2::new(2.0, 0.7, t).unwrap(),
        HighPass2::new(2.0, 0.7, t).unwrap(),
        HighPass3::new(2.0, 0.7, 0.3, t).unwrap(),
    );
    let mut used = fresh;
    for k in 0..50 {
        let u = (k as f64 * 0.37).sin() * 3.0;
        used.0.step(u);
        used.1.step(u);
        used.2.step(u);
        used.3.step(u);
        used.4.step(u);
    }
    used.0.reset();
    used.1.reset();
    used.2.reset();
    used.3.reset();
    used.4.reset();
    assert_eq!(used, fresh, "reset returns every filter to its zero state");

    // Steady state for u = 2.5: the low-passes output 2.5, the high-passes 0,
    // on every later step, whatever came before.
    let u = 2.5;
    used.0.reset_steady(u);
    used.1.reset_steady(u);
    used.2.reset_steady(u);
    used.3.reset_steady(u);
    used.4.reset_steady(u);
    for _ in 0..500 {
        assert!((used.0.step(u) - u).abs() < 1e-12);
        assert!(used.1.step(u).abs() < 1e-12);
        // 1 + a1 + a2 ~ (ωT)²: the second-order fixed point is the
        // prototype's DC gain to ~1e-12 relative, not to the last bit.
        assert!((used.2.step(u) - u).abs() < 1e-10);
        assert!(used.3.step(u).abs() < 1e-10);
        assert!(used.4.step(u).abs() < 1e-10);
    }
    // And from the steady state the next change is the fresh step response
    // of the change (linearity).
    let mut a = LowPass2::new(2.0, 0.7, t).unwrap();
    let mut b = a;
    a.reset_steady(u);
    for _ in 0..100 {
        let ya = a.step(u + 1.0);
        let yb = b.step(1.0);
        assert!((ya - u - yb).abs() < 1e-10);
    }
}

#[test]
fn dc_gains_are_the_prototypes() {
    for &t in &PERIODS {
        for w in [0.3, 2.0, 20.0] {
            assert!((LowPass1::new(w, t).unwrap().dc_gain() - 1.0).abs() < 1e-12);
            assert!(HighPass1::new(w, t).unwrap().dc_gain().abs() < 1e-12);
            assert!((LowPass2::new(w, 0.8, t).unwrap().dc_gain() - 1.0).abs() < 1e-8);
            assert!(HighPass2::new(w, 0.8, t).unwrap().dc_gain().abs() < 1e-8);
        }
    }
}

#[test]
fn nyquist_limit_is_just_below_pi_over_t() {
    let t = 0.01;
    let nyq = PI / t;
    assert!(LowPass1::new(0.998 * nyq, t).is_ok());
    assert!(LowPass1::new(0.9991 * nyq, t).is_err());
    assert!(LowPass2::new(0.998 * nyq, 1.0, t).is_ok());
    assert!(HighPass2::new(0.9991 * nyq, 1.0, t).is_err());
    assert!(HighPass2::new(1.0, 0.0, t).is_err());
    assert!(HighPass2::new(1.0, -0.5, t).is_err());
    assert!(HighPass2::new(1.0, f64::INFINITY, t).is_err());
    assert!(HighPass3::new(1.0, 1.0, 0.0, t).is_err());
    assert!(LowPass1::new(1.0, f64::NAN).is_err());
    assert!(LowPass1::new(f64::INFINITY, t).is_err());
    assert!(LowPass1::new(1.0, 0.0).is_err());
}

// ---- Rate limiter --------------------------------------------------------

#[test]
fn rate_limiter_ramps_at_its_rate_and_then_follows() {
    // 0.5 units/s at 10 ms: 0.005 per step. A step to 0.1 is a ramp of
    // exactly 20 steps, then the output sits on the input.
    let mut r = RateLimiter::new(0.5, 0.01).unwrap();
    assert_eq!(r.max_step(), 0.5 * 0.01);
    for n in 1..=20 {
        let y = r.step(0.1);
        assert!((y - 0.005 * n as f64).abs() < 1e-15, "n {n}: {y}");
        assert_eq!(y, r.value());
    }
    assert!((r.step(0.1) - 0.1).abs() < 1e-15);
    // A small change within one step is followed exactly.
    assert_eq!(r.step(0.102), 0.102);
    // Downwards at the same rate.
    let start = r.value();
    for n in 1..=10 {
        let y = r.step(-1.0);
        assert!(
            (y - (start - 0.005 * n as f64)).abs() < 1e-15,
            "down n {n}: {y}"
        );
    }
    r.reset_to(-0.25);
    assert_eq!(r.value(), -0.25);
    assert!((r.step(0.0) - (-0.245)).abs() < 1e-15);
    assert!(RateLimiter::new(1.0, 0.0).is_err());
    assert!(RateLimiter::new(f64::NAN, 0.01).is_err());
}
