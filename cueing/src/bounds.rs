//! The workspace interface the cueing asks every step: which pitch, roll and
//! yaw the seat can reach from where it is, and how fast it may turn there.
//!
//! The workspace is not a box (pitch and roll limit each other),
//! so the cueing asks for one axis's interval *given* the others. A
//! [`BoxWorkspace`] serves where the real kinematics are not wanted (tests,
//! other platforms).

use crate::frames::{Angle, EulerPose, PoseAngles};
use serde::{Deserialize, Serialize};

/// A closed interval `[lo, hi]` (units given where it is used).
///
/// An interval with `lo > hi` is *empty*; code that intersects intervals must
/// handle that case (a pose left outside after a bound change).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// The interval `[lo, hi]`.
    pub const fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    /// The interval `[-r, r]`.
    pub const fn symmetric(r: f64) -> Self {
        Self { lo: -r, hi: r }
    }

    /// The whole real line.
    pub const EVERYTHING: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// Whether the interval has no points (`lo > hi`) or a NaN end.
    pub fn is_empty(&self) -> bool {
        // Written so that a NaN end also counts as empty.
        !matches!(
            self.lo.partial_cmp(&self.hi),
            Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
        )
    }

    /// Whether `x` lies in the interval.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// The intersection (possibly empty).
    pub fn intersect(&self, other: &Interval) -> Interval {
        Interval::new(self.lo.max(other.lo), self.hi.min(other.hi))
    }

    /// `x` clamped into a non-empty interval.
    pub fn clamp(&self, x: f64) -> f64 {
        x.max(self.lo).min(self.hi)
    }
}

/// `a.max(b)` for an `a` that is not NaN, the same bits as `f64::max`
/// (`b` when `b > a`, else `a`, also when `b` is NaN or equal) in one
/// compare instead of its NaN handling of `a`: a speed-only helper of the
/// step (units of `a`).
#[inline(always)]
pub(crate) fn max_from(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// `a.min(b)` for an `a` that is not NaN, the same bits as `f64::min` (see
/// [`max_from`]; units of `a`).
#[inline(always)]
pub(crate) fn min_from(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// The reachable set of cockpit poses, as the cueing needs it each step.
///
/// All angles are cockpit Euler angles in the platform frame (rad), rates in
/// rad/s. Implementations must be cheap (they are called every control tick)
/// and must not allocate.
pub trait Workspace {
    /// Pitch interval (rad) reachable at this yaw and roll.
    fn pitch_interval(&self, yaw: f64, roll: f64) -> Interval;
    /// Roll interval (rad) reachable at this yaw and pitch.
    fn roll_interval(&self, yaw: f64, pitch: f64) -> Interval;
    /// Yaw interval (rad) the turntable allows (may be unbounded).
    fn yaw_interval(&self) -> Interval;
    /// Largest pitch and roll rates `[|β̇|max, |γ̇|max]` (rad/s) the actuators
    /// allow at this pose; `[∞, ∞]` when the platform has no such limit.
    fn rate_limits(&self, _pose: &EulerPose) -> [f64; 2] {
        [f64::INFINITY, f64::INFINITY]
    }
    /// [`Workspace::pitch_interval`] (rad) with the angles as [`Angle`]s, so
    /// that queries at the same yaw or roll share their sines and cosines;
    /// must return exactly what `pitch_interval(yaw.rad(), roll.rad())` does.
    #[inline]
    fn pitch_interval_at(&self, yaw: &Angle, roll: &Angle) -> Interval {
        self.pitch_interval(yaw.rad(), roll.rad())
    }
    /// [`Workspace::roll_interval`] (rad) with the angles as [`Angle`]s; must
    /// return exactly what `roll_interval(yaw.rad(), pitch.rad())` does.
    #[inline]
    fn roll_interval_at(&self, yaw: &Angle, pitch: &Angle) -> Interval {
        self.roll_interval(yaw.rad(), pitch.rad())
    }
    /// [`Workspace::rate_limits`] (rad/s) at a pose given as [`PoseAngles`];
    /// must return exactly what `rate_limits(&pose.pose())` does.
    #[inline]
    fn rate_limits_at(&self, pose: &PoseAngles) -> [f64; 2] {
        self.rate_limits(&pose.pose())
    }
}

/// A box workspace: fixed, independent intervals per axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxWorkspace {
    /// Pitch interval, rad.
    pub pitch: Interval,
    /// Roll interval, rad.
    pub roll: Interval,
    /// Yaw interval, rad.
    pub yaw: Interval,
}

impl BoxWorkspace {
    /// A symmetric box of ± `pitch`, ± `roll`, ± `yaw` radians.
    pub const fn symmetric(pitch: f64, roll: f64, yaw: f64) -> Self {
        Self {
            pitch: Interval::symmetric(pitch),
            roll: Interval::symmetric(roll),
            yaw: Interval::symmetric(yaw),
        }
    }
}

impl Workspace for BoxWorkspace {
    fn pitch_interval(&self, _yaw: f64, _roll: f64) -> Interval {
        self.pitch
    }
    fn roll_interval(&self, _yaw: f64, _pitch: f64) -> Interval {
        self.roll
    }
    fn yaw_interval(&self) -> Interval {
        self.yaw
    }
}

impl<W: Workspace + ?Sized> Workspace for &W {
    fn pitch_interval(&self, yaw: f64, roll: f64) -> Interval {
        (**self).pitch_interval(yaw, roll)
    }
    fn roll_interval(&self, yaw: f64, pitch: f64) -> Interval {
        (**self).roll_interval(yaw, pitch)
    }
    fn yaw_interval(&self) -> Interval {
        (**self).yaw_interval()
    }
    fn rate_limits(&self, pose: &EulerPose) -> [f64; 2] {
        (**self).rate_limits(pose)
    }
    #[inline]
    fn pitch_interval_at(&self, yaw: &Angle, roll: &Angle) -> Interval {
        (**self).pitch_interval_at(yaw, roll)
    }
    #[inline]
    fn roll_interval_at(&self, yaw: &Angle, pitch: &Angle) -> Interval {
        (**self).roll_interval_at(yaw, pitch)
    }
    #[inline]
    fn rate_limits_at(&self, pose: &PoseAngles) -> [f64; 2] {
        (**self).rate_limits_at(pose)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_interval_detected() {
        let a = Interval::new(0.0, 1.0);
        let b = Interval::new(2.0, 3.0);
        assert!(a.intersect(&b).is_empty());
        assert!(!a.is_empty());
        assert!(Interval::new(f64::NAN, 1.0).is_empty());
    }

    /// The NaN-free `max`/`min` give `f64::max`/`min`'s bits for every `a`
    /// that is not NaN, whatever `b` is (signed zeros, infinities, NaN).
    #[test]
    fn nan_free_max_min_match_the_std_ones_bit_for_bit() {
        use std::hint::black_box;
        let v = [
            f64::NEG_INFINITY,
            -1.5,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            5e-324,
            0.25,
            1.5,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        for &a in v.iter().filter(|a| !a.is_nan()) {
            for &b in &v {
                let (a, b) = (black_box(a), black_box(b));
                assert_eq!(
                    max_from(a, b).to_bits(),
                    a.max(b).to_bits(),
                    "max({a}, {b})"
                );
                assert_eq!(
                    min_from(a, b).to_bits(),
                    a.min(b).to_bits(),
                    "min({a}, {b})"
                );
            }
        }
    }
}
