//! The cueing parameters' checks exactly at their limits (found with `cargo
//! mutants`, see docs/testing.md): the control period "at most 0.1 s" takes
//! 0.1 s itself, and a break frequency must lie strictly below 0.999 of the
//! Nyquist frequency, ω·T < 0.999·π.

use cueing::CueingParams;
use std::f64::consts::PI;

/// The next float above a positive `x` (`f64::next_up` is newer than the
/// crate's minimum Rust).
fn above(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1)
}

/// The next float below a positive `x`.
fn below(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

#[test]
fn a_period_of_exactly_the_limit_is_accepted_and_just_above_is_refused() {
    let mut p = CueingParams {
        period_s: 0.1,
        ..CueingParams::default()
    };
    assert!(p.validate().is_ok(), "{:?}", p.validate());
    p.period_s = above(0.1);
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("period_s"), "{e}");
}

#[test]
fn a_break_frequency_at_the_nyquist_margin_is_refused_and_just_below_is_accepted() {
    // T = 1/16 s, so ω = 16·(0.999·π) gives ω·T = 0.999·π exactly (scaling
    // by a power of two is exact).
    let limit = PI * 0.999;
    let mut p = CueingParams {
        period_s: 0.0625,
        ..CueingParams::default()
    };
    assert!(p.validate().is_ok(), "{:?}", p.validate());
    p.onset.hp_freq_rad_s = limit * 16.0;
    assert_eq!(p.onset.hp_freq_rad_s * p.period_s, limit);
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("onset.hp_freq_rad_s"), "{e}");
    p.onset.hp_freq_rad_s = below(limit * 16.0);
    assert!(p.validate().is_ok(), "{:?}", p.validate());
}
