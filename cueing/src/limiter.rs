//! The last line of defence before a motor: per-axis stroke, speed and
//! acceleration limits on every command sent.
//!
//! An [`AxisLimiter`] turns any target (even NaN or a jump across the whole
//! stroke) into a next position that
//!
//! * lies inside `[min, max]`,
//! * moved at most `v_max·T` since the last one,
//! * changed its velocity by at most `a_max·T`,
//! * and can still stop before either end with deceleration `a_max`
//!   (the discrete braking envelope),
//!
//! so the axis never hits a stop at speed. A non-finite target is treated as
//! "stop here": the axis brakes to rest at `a_max`. Pure, no allocation.

use serde::{Deserialize, Serialize};

/// Limits of one axis, in its own units (m or rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisLimits {
    /// Lowest position allowed, m or rad.
    pub min: f64,
    /// Highest position allowed, m or rad.
    pub max: f64,
    /// Largest speed, m/s or rad/s (> 0).
    pub v_max: f64,
    /// Largest acceleration, m/s² or rad/s² (> 0).
    pub a_max: f64,
}

/// Errors in axis limits.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LimitError {
    /// `min` is not below `max` (or one is NaN).
    #[error("axis {axis}: min {min} must be below max {max}")]
    EmptyRange {
        /// Which axis.
        axis: &'static str,
        /// The lower limit given.
        min: f64,
        /// The upper limit given.
        max: f64,
    },
    /// A speed or acceleration limit is not a positive finite number.
    #[error("axis {axis}: {field} must be finite and > 0, got {value}")]
    NotPositive {
        /// Which axis.
        axis: &'static str,
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The control period is not a positive finite number of seconds.
    #[error("control period must be finite and > 0 s, got {0}")]
    BadPeriod(f64),
}

impl AxisLimits {
    /// Checks the limits; `axis` names the axis in the error.
    pub fn validate(&self, axis: &'static str) -> Result<(), LimitError> {
        if !(self.min < self.max) {
            return Err(LimitError::EmptyRange {
                axis,
                min: self.min,
                max: self.max,
            });
        }
        for (field, value) in [("v_max", self.v_max), ("a_max", self.a_max)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(LimitError::NotPositive { axis, field, value });
            }
        }
        Ok(())
    }
}

/// One axis's limiter state.
///
/// ```
/// use cueing::limiter::{AxisLimiter, AxisLimits};
/// let lim = AxisLimits { min: 0.0, max: 0.1, v_max: 0.2, a_max: 2.0 };
/// let mut ax = AxisLimiter::new(lim, 0.01, 0.05).unwrap();
/// // A target far outside the stroke is approached gently and never passed.
/// for _ in 0..500 {
///     let p = ax.step(5.0);
///     assert!(p <= 0.1);
/// }
/// assert!((ax.position() - 0.1).abs() < 1e-3);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisLimiter {
    limits: AxisLimits,
    period: f64,
    position: f64,
    velocity: f64,
    limited: bool,
    /// Distance to an end (m or rad) from which on the braking envelope
    /// cannot bind: [`AxisLimiter::braking_speed`] is then above `v_max`
    /// whatever its rounding (see [`AxisLimiter::free_distance`]).
    free_distance: f64,
}

impl AxisLimiter {
    /// A limiter at rest at `start` (clamped into the stroke), period `T` in s.
    pub fn new(limits: AxisLimits, period: f64, start: f64) -> Result<Self, LimitError> {
        limits.validate("axis")?;
        if !(period.is_finite() && period > 0.0) {
            return Err(LimitError::BadPeriod(period));
        }
        let start = if start.is_finite() {
            start.clamp(limits.min, limits.max)
        } else {
            0.5 * (limits.min + limits.max)
        };
        Ok(Self {
            limits,
            period,
            position: start,
            velocity: 0.0,
            limited: false,
            free_distance: Self::free_distance(&limits, period),
        })
    }

    /// A distance `D` (m or rad) such that `braking_speed(d) > v_max` for
    /// every `d ≥ D`, so that the envelope `min(·, braking_speed(d))` leaves
    /// a velocity bound of at most `v_max` unchanged and need not be
    /// computed.
    ///
    /// For any whole `n ≥ 0`, `d/(T(n+1)) + a·T·n/2 ≥ √(2ad) − a·T/2` (the
    /// minimum over real `n`), whichever `n` the rounded `floor` picks; so
    /// `D = (v_max + a·T/2)²/(2a)`, widened by 1e-9 relative, leaves the
    /// rounded speed (a few ulp off) above `v_max` by ~4e-10 relative.
    fn free_distance(l: &AxisLimits, period: f64) -> f64 {
        let half_step = 0.5 * l.a_max * period;
        (l.v_max + half_step).powi(2) / (2.0 * l.a_max) * (1.0 + 1e-9)
    }

    /// The limits in force.
    pub fn limits(&self) -> &AxisLimits {
        &self.limits
    }

    /// Last position sent, m or rad.
    pub fn position(&self) -> f64 {
        self.position
    }

    /// Last velocity, m/s or rad/s.
    pub fn velocity(&self) -> f64 {
        self.velocity
    }

    /// Whether the last step changed the target.
    pub fn limited(&self) -> bool {
        self.limited
    }

    /// Puts the axis at rest at `position` (clamped into the stroke).
    pub fn reset(&mut self, position: f64) {
        if position.is_finite() {
            self.position = position.clamp(self.limits.min, self.limits.max);
        }
        self.velocity = 0.0;
        self.limited = false;
    }

    /// Largest velocity `v′` toward an end `d` away such that, after moving
    /// `v′·T` this step, steps of deceleration `a·T` still stop the axis
    /// before the end.
    ///
    /// With `S(v) = T·Σ_{j≥1} max(v − j·a·T, 0)` the exact discrete stopping
    /// distance, this inverts `D(v′) = v′·T + S(v′) = d`, which is piecewise
    /// linear. Because `D(v − a·T) = S(v)`, a state that could stop keeps a
    /// non-empty window: braking at `a_max` is always allowed.
    #[inline]
    fn braking_speed(&self, d: f64) -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        let at = self.limits.a_max * self.period;
        let at2 = at * self.period;
        let n = ((-1.0 + (1.0 + 8.0 * d / at2).sqrt()) * 0.5)
            .floor()
            .max(0.0);
        d / (self.period * (n + 1.0)) + at * n * 0.5
    }

    /// The next position toward `target` within every limit.
    #[inline]
    pub fn step(&mut self, target: f64) -> f64 {
        let l = self.limits;
        let t = self.period;
        let dv = l.a_max * t;
        // Desired velocity: reach the target this step, or stop if the
        // target is not a number.
        let wanted = if target.is_finite() {
            (target.clamp(l.min, l.max) - self.position) / t
        } else {
            0.0
        };
        // The window of velocities: acceleration, speed, then the braking
        // envelope toward each end (computed from the next position's
        // remaining distance, so stopping stays possible).
        let mut lo = (self.velocity - dv).max(-l.v_max);
        let mut hi = (self.velocity + dv).min(l.v_max);
        // Far from an end the envelope is above v_max (see
        // `free_distance`) and would change nothing.
        let (to_max, to_min) = (l.max - self.position, self.position - l.min);
        if to_max < self.free_distance {
            hi = hi.min(self.braking_speed(to_max));
        }
        if to_min < self.free_distance {
            lo = lo.max(-self.braking_speed(to_min));
        }
        let v = if lo <= hi {
            wanted.clamp(lo, hi)
        } else {
            // Cannot honour every limit (only after an outside reset): the
            // braking envelope wins, then the speed limit.
            (if wanted > hi { hi } else { lo }).clamp(-l.v_max, l.v_max)
        };
        let mut next = self.position + v * t;
        // Safety net: never outside the stroke whatever the arithmetic.
        next = next.clamp(l.min, l.max);
        let v = (next - self.position) / t;
        self.limited = !target.is_finite() || (target - next).abs() > 1e-12;
        self.position = next;
        self.velocity = v;
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::{prop_oneof, Just};

    fn limits() -> AxisLimits {
        AxisLimits {
            min: 0.203,
            max: 0.2925,
            v_max: 0.25,
            a_max: 5.0,
        }
    }

    fn check_run(targets: impl Iterator<Item = f64>, period: f64) {
        let l = limits();
        let mut ax = AxisLimiter::new(l, period, 0.2657).unwrap();
        let mut v_prev = 0.0;
        for target in targets {
            let p_prev = ax.position();
            let p = ax.step(target);
            let v = (p - p_prev) / period;
            assert!(p >= l.min && p <= l.max, "position {p}");
            assert!(v.abs() <= l.v_max * (1.0 + 1e-9), "speed {v}");
            assert!(
                (v - v_prev).abs() <= l.a_max * period * (1.0 + 1e-9) + 1e-12,
                "accel {}",
                (v - v_prev) / period
            );
            v_prev = v;
        }
    }

    #[test]
    fn bang_bang_targets_stay_within_all_limits() {
        let t = (0..4000).map(|k| if (k / 37) % 2 == 0 { 10.0 } else { -10.0 });
        check_run(t, 0.01);
        let t = (0..40000).map(|k| if (k / 370) % 2 == 0 { 10.0 } else { -10.0 });
        check_run(t, 0.001);
    }

    #[test]
    fn non_finite_targets_brake_to_rest() {
        let l = limits();
        let mut ax = AxisLimiter::new(l, 0.01, 0.21).unwrap();
        for _ in 0..30 {
            ax.step(0.29);
        }
        assert!(ax.velocity() > 0.0);
        let targets = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
            .into_iter()
            .cycle()
            .take(300);
        check_run(targets.clone(), 0.01);
        for t in targets {
            ax.step(t);
        }
        assert_eq!(ax.velocity(), 0.0);
        assert!(ax.limited());
    }

    #[test]
    fn reaches_reachable_targets_exactly() {
        let mut ax = AxisLimiter::new(limits(), 0.01, 0.25).unwrap();
        for _ in 0..300 {
            ax.step(0.26);
        }
        assert!((ax.position() - 0.26).abs() < 1e-12);
        assert!(!ax.limited());
    }

    #[test]
    fn bad_limits_are_refused_with_the_field() {
        let mut l = limits();
        l.min = 0.3;
        assert!(matches!(
            l.validate("slider 1"),
            Err(LimitError::EmptyRange {
                axis: "slider 1",
                ..
            })
        ));
        let mut l = limits();
        l.v_max = 0.0;
        let e = l.validate("slider 2").unwrap_err().to_string();
        assert!(e.contains("slider 2") && e.contains("v_max"), "{e}");
        assert!(AxisLimiter::new(limits(), 0.0, 0.25).is_err());
    }

    proptest::proptest! {
        #[test]
        fn skipping_a_far_envelope_changes_nothing(
            min in -1.0f64..1.0,
            span in 0.001f64..2.0,
            v_max in 0.01f64..10.0,
            a_max in 0.1f64..100.0,
            period in prop_oneof![Just(0.01f64), Just(0.001f64), 0.0005f64..0.02],
            targets in proptest::collection::vec(
                prop_oneof![-50.0f64..50.0, Just(f64::NAN), Just(f64::INFINITY)], 1..400),
        ) {
            let l = AxisLimits { min, max: min + span, v_max, a_max };
            let mut ax = AxisLimiter::new(l, period, min + 0.5 * span).unwrap();
            // The same limiter with the shortcut off: every distance is
            // below an infinite free distance, so the envelope is always
            // computed.
            let mut full = ax;
            full.free_distance = f64::INFINITY;
            for t in targets {
                let (a, b) = (ax.step(t), full.step(t));
                proptest::prop_assert_eq!(a.to_bits(), b.to_bits());
                proptest::prop_assert_eq!(ax.velocity().to_bits(), full.velocity.to_bits());
            }
        }

        #[test]
        fn any_targets_any_limits_stay_within(
            min in -1.0f64..1.0,
            span in 0.01f64..2.0,
            v_max in 0.01f64..10.0,
            a_max in 0.1f64..100.0,
            period in prop_oneof![Just(0.01f64), Just(0.001f64), 0.0005f64..0.02],
            targets in proptest::collection::vec(
                prop_oneof![-50.0f64..50.0, Just(f64::NAN), Just(f64::INFINITY)], 1..400),
        ) {
            let l = AxisLimits { min, max: min + span, v_max, a_max };
            let mut ax = AxisLimiter::new(l, period, min + 0.5 * span).unwrap();
            let mut v_prev = 0.0;
            for t in targets {
                let p_prev = ax.position();
                let p = ax.step(t);
                let v = (p - p_prev) / period;
                proptest::prop_assert!(p >= l.min && p <= l.max);
                proptest::prop_assert!(v.abs() <= v_max * (1.0 + 1e-9));
                proptest::prop_assert!((v - v_prev).abs() <= a_max * period * (1.0 + 1e-9) + 1e-12);
                v_prev = v;
            }
        }
    }
}
