//! The limiter's braking near a stop, through its public API (docs/design.md
//! §9, §10).
//!
//! `AxisLimiter` skips its braking envelope while the axis is farther than a
//! "free distance" `D = (v_max + a·T/2)²/(2a)` from both ends. If `D` were
//! too small, an axis arriving at full speed would find the envelope too late:
//! it could not stop, and the stroke clamp would end the motion with a jump
//! in velocity far above `a_max·T` — the axis hitting its stop at speed.
//!
//! These tests drive each axis at full speed into each end from many start
//! offsets (so that the positions sampled step by step fall everywhere
//! within one step of the critical distance) and check every tick against an
//! oracle worked out here: speed and acceleration limits, the stroke, and
//! that the distance left is never less than the exact discrete stopping
//! distance `S(v) = T·Σ_{j≥1} max(|v| − j·a·T, 0)`.

use cueing::limiter::{AxisLimiter, AxisLimits};

/// Exact discrete stopping distance from speed `v` braking `a·T` per step.
fn stopping_distance(v: f64, a: f64, t: f64) -> f64 {
    let mut s = 0.0;
    let mut w = v.abs() - a * t;
    while w > 0.0 {
        s += w * t;
        w -= a * t;
    }
    s
}

/// Limits chosen so that each way of getting the free distance wrong shows:
/// a slider (a·T/2 comparable with v_max, 2a > 1), a slow-accelerating axis
/// (2a < 1) and an axis whose free distance is several units (above 1).
fn cases() -> [(AxisLimits, f64); 4] {
    [
        (
            AxisLimits {
                min: 0.203,
                max: 0.2925,
                v_max: 0.25,
                a_max: 5.0,
            },
            0.01,
        ),
        (
            AxisLimits {
                min: -0.5,
                max: 0.5,
                v_max: 0.1,
                a_max: 0.2,
            },
            0.01,
        ),
        (
            AxisLimits {
                min: -20.0,
                max: 20.0,
                v_max: 2.0,
                a_max: 0.5,
            },
            0.01,
        ),
        (
            AxisLimits {
                min: -3.0,
                max: 3.0,
                v_max: 1.2,
                a_max: 3.0,
            },
            0.001,
        ),
    ]
}

/// Runs `ax` toward `target` until it rests, checking every tick; returns
/// the number of ticks.
fn run_into_the_stop(mut ax: AxisLimiter, target: f64, what: &str) -> usize {
    let l = *ax.limits();
    let period = period_of(&ax);
    let mut v_prev = ax.velocity();
    let tol_v = l.a_max * period * (1.0 + 1e-9) + 1e-12;
    for k in 0..2_000_000 {
        let p_prev = ax.position();
        let p = ax.step(target);
        let v = (p - p_prev) / period;
        assert!(p >= l.min && p <= l.max, "{what} tick {k}: position {p}");
        assert!(
            v.abs() <= l.v_max * (1.0 + 1e-9),
            "{what} tick {k}: speed {v}"
        );
        assert!(
            (v - v_prev).abs() <= tol_v,
            "{what} tick {k}: velocity jumped {v_prev} → {v} (at most {} per tick): the axis hit its stop at speed",
            l.a_max * period
        );
        let left = if v > 0.0 { l.max - p } else { p - l.min };
        let need = stopping_distance(v, l.a_max, period);
        assert!(
            left >= need - 1e-9 * (l.max - l.min),
            "{what} tick {k}: {left} left but {need} needed to stop from {v}"
        );
        if v == 0.0 && v_prev == 0.0 && k > 0 {
            return k;
        }
        v_prev = v;
    }
    panic!("{what}: never came to rest");
}

/// The period the case table gives for `ax`'s limits, s.
fn period_of(ax: &AxisLimiter) -> f64 {
    cases()
        .iter()
        .find(|(l, _)| l == ax.limits())
        .map(|&(_, t)| t)
        .expect("a known case")
}

#[test]
fn full_speed_into_either_end_never_hits_the_stop() {
    for (l, period) in cases() {
        let span = l.max - l.min;
        let step = l.v_max * period;
        // Cruise distance before the end: enough to reach v_max, then any
        // fraction of one step so that some tick lands just inside and just
        // outside the distance where braking must begin.
        let accel_dist = l.v_max * l.v_max / l.a_max + 2.0 * step;
        let free = (l.v_max + 0.5 * l.a_max * period).powi(2) / (2.0 * l.a_max);
        assert!(accel_dist + free < span, "case too short: {l:?}");
        const OFFSETS: usize = 97;
        for i in 0..OFFSETS {
            let frac = i as f64 / OFFSETS as f64;
            // Toward max from near min.
            let start = l.min + frac * step;
            let ax = AxisLimiter::new(l, period, start).unwrap();
            let what = format!("{l:?} T {period} up from {start}");
            run_into_the_stop(ax, l.max + 10.0 * span, &what);
            // Toward min from near max.
            let start = l.max - frac * step;
            let ax = AxisLimiter::new(l, period, start).unwrap();
            let what = format!("{l:?} T {period} down from {start}");
            run_into_the_stop(ax, l.min - 10.0 * span, &what);
        }
    }
}

#[test]
fn the_axis_arrives_at_the_end_and_rests_there() {
    for (l, period) in cases() {
        let mut ax = AxisLimiter::new(l, period, l.min).unwrap();
        let mut reached_full_speed = false;
        for _ in 0..((4.0 * (l.max - l.min) / (l.v_max * period)) as usize) {
            ax.step(l.max + 1.0);
            reached_full_speed |= ax.velocity() >= l.v_max * (1.0 - 1e-12);
        }
        assert!(reached_full_speed, "{l:?}: the run never reached v_max");
        assert!(
            (ax.position() - l.max).abs() <= 1e-9 * (l.max - l.min),
            "{l:?}: stopped at {} short of {}",
            ax.position(),
            l.max
        );
        assert_eq!(ax.velocity(), 0.0);
    }
}

#[test]
fn braking_starts_only_when_it_must() {
    // Time-optimal: the axis keeps v_max while one more full-speed step
    // still leaves the stopping distance, `d − v·T ≥ S(v)`, and brakes on the
    // first tick where it does not. So braking begins at a distance left
    // `d ∈ [S(v_max), S(v_max) + v_max·T)`.
    for (l, period) in cases() {
        let mut ax = AxisLimiter::new(l, period, l.min).unwrap();
        let mut at_speed = false;
        let mut began_braking_at = None;
        for _ in 0..((4.0 * (l.max - l.min) / (l.v_max * period)) as usize) {
            let p_prev = ax.position();
            ax.step(l.max + 1.0);
            let v = (ax.position() - p_prev) / period;
            if v >= l.v_max * (1.0 - 1e-12) {
                at_speed = true;
            } else if at_speed && began_braking_at.is_none() {
                began_braking_at = Some(l.max - p_prev);
            }
        }
        let d = began_braking_at.expect("braked");
        let s = stopping_distance(l.v_max, l.a_max, period);
        let tol = 1e-9 * (l.max - l.min);
        assert!(
            d >= s - tol && d < s + l.v_max * period + tol,
            "{l:?}: braking began {d} before the end, expected within [{s}, {})",
            s + l.v_max * period
        );
    }
}

#[test]
fn an_empty_or_unbounded_range_is_refused() {
    let ok = AxisLimits {
        min: 0.1,
        max: 0.2,
        v_max: 1.0,
        a_max: 1.0,
    };
    assert!(ok.validate("a").is_ok());
    // A single point is not a stroke: min must be strictly below max.
    for (min, max) in [(0.1, 0.1), (0.2, 0.1), (f64::NAN, 0.1), (0.1, f64::NAN)] {
        let l = AxisLimits { min, max, ..ok };
        assert!(l.validate("a").is_err(), "{min}..{max} accepted");
        assert!(AxisLimiter::new(l, 0.01, 0.1).is_err());
    }
    for (v_max, a_max) in [
        (0.0, 1.0),
        (1.0, 0.0),
        (-1.0, 1.0),
        (f64::INFINITY, 1.0),
        (1.0, f64::NAN),
    ] {
        let l = AxisLimits { v_max, a_max, ..ok };
        assert!(l.validate("a").is_err(), "v {v_max} a {a_max} accepted");
    }
    for period in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(
            AxisLimiter::new(ok, period, 0.15).is_err(),
            "period {period}"
        );
    }
}

#[test]
fn start_and_reset_are_clamped_into_the_stroke_at_rest() {
    let l = AxisLimits {
        min: 0.1,
        max: 0.2,
        v_max: 1.0,
        a_max: 10.0,
    };
    assert_eq!(AxisLimiter::new(l, 0.01, 5.0).unwrap().position(), 0.2);
    assert_eq!(AxisLimiter::new(l, 0.01, -5.0).unwrap().position(), 0.1);
    // A non-finite start is the middle of the stroke.
    assert_eq!(
        AxisLimiter::new(l, 0.01, f64::NAN).unwrap().position(),
        0.15000000000000002
    );
    let mut ax = AxisLimiter::new(l, 0.01, 0.15).unwrap();
    assert_eq!(ax.limits(), &l);
    for _ in 0..5 {
        ax.step(0.2);
    }
    assert!(ax.velocity() > 0.0);
    ax.reset(0.5);
    assert_eq!(
        (ax.position(), ax.velocity(), ax.limited()),
        (0.2, 0.0, false)
    );
    ax.reset(f64::NAN);
    assert_eq!(
        (ax.position(), ax.velocity()),
        (0.2, 0.0),
        "NaN keeps the position"
    );
    ax.reset(0.12);
    assert_eq!(ax.position(), 0.12);
}

#[test]
fn limited_says_whether_the_target_was_changed() {
    let l = AxisLimits {
        min: 0.0,
        max: 1.0,
        v_max: 0.5,
        a_max: 5.0,
    };
    let mut ax = AxisLimiter::new(l, 0.01, 0.5).unwrap();
    // A target within one step's reach from rest (a·T² = 5e-4) is met.
    ax.step(0.5004);
    assert!(!ax.limited(), "a reachable target is sent as it is");
    assert!((ax.position() - 0.5004).abs() < 1e-15);
    // A far target is limited, whether inside or outside the stroke.
    ax.step(0.9);
    assert!(ax.limited());
    ax.step(7.0);
    assert!(ax.limited());
    // A target the axis is already at, once at rest there, is not.
    let mut ax = AxisLimiter::new(l, 0.01, 0.3).unwrap();
    ax.step(0.3);
    assert!(!ax.limited());
    // Not a number: the axis holds, and that is a change of the target.
    ax.step(f64::NAN);
    assert!(ax.limited());
    assert_eq!(ax.position(), 0.3);
}
