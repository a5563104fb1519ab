//! The workspace interface (`cueing::bounds`): the interval operations on
//! hand-picked ends, a reference to a workspace answering exactly what the
//! workspace does (every method, the `_at` forms included), and a stage
//! driven through such a reference seeing the workspace's rate limits.

use cueing::bounds::{BoxWorkspace, Interval, Workspace};
use cueing::frames::{Angle, EulerPose, MotionInput, PoseAngles, Vec3, G0};
use cueing::{Cueing, CueingParams};

#[test]
fn interval_operations_by_hand() {
    let a = Interval::new(-0.1, 0.3);
    assert_eq!((a.lo, a.hi), (-0.1, 0.3));
    assert_eq!(Interval::symmetric(0.2), Interval::new(-0.2, 0.2));
    assert!(a.contains(-0.1) && a.contains(0.3) && a.contains(0.0));
    assert!(!a.contains(-0.1 - 1e-12) && !a.contains(0.3 + 1e-12));
    assert!(!a.contains(f64::NAN));
    assert_eq!(a.clamp(0.5), 0.3);
    assert_eq!(a.clamp(-0.5), -0.1);
    assert_eq!(a.clamp(0.05), 0.05);
    let b = Interval::new(0.1, 0.7);
    assert_eq!(a.intersect(&b), Interval::new(0.1, 0.3));
    assert_eq!(b.intersect(&a), Interval::new(0.1, 0.3));
    assert!(!a.is_empty());
    assert!(!Interval::new(0.2, 0.2).is_empty(), "a point is not empty");
    assert!(Interval::new(0.2, 0.1).is_empty());
    assert!(Interval::new(0.0, f64::NAN).is_empty());
    assert!(a.intersect(&Interval::new(0.4, 0.5)).is_empty());
    let e = Interval::EVERYTHING;
    assert_eq!((e.lo, e.hi), (f64::NEG_INFINITY, f64::INFINITY));
    assert!(e.contains(1e300) && e.contains(-1e300));
    assert_eq!(e.intersect(&a), a);
    let w = BoxWorkspace::symmetric(0.1, 0.2, 3.0);
    assert_eq!(w.pitch, Interval::symmetric(0.1));
    assert_eq!(w.roll, Interval::symmetric(0.2));
    assert_eq!(w.yaw, Interval::symmetric(3.0));
    assert_eq!(w.rate_limits(&EulerPose::HOME), [f64::INFINITY; 2]);
}

/// A workspace whose every answer depends on its arguments.
struct Sloped;

impl Workspace for Sloped {
    fn pitch_interval(&self, yaw: f64, roll: f64) -> Interval {
        Interval::new(-0.2 + 0.1 * yaw, 0.25 - 0.3 * roll.abs())
    }
    fn roll_interval(&self, yaw: f64, pitch: f64) -> Interval {
        Interval::new(-0.3 - 0.05 * yaw, 0.3 - 0.4 * pitch.abs())
    }
    fn yaw_interval(&self) -> Interval {
        Interval::new(-1.1, 0.9)
    }
    fn rate_limits(&self, pose: &EulerPose) -> [f64; 2] {
        [0.3 + pose.pitch, 0.4 - pose.roll]
    }
}

#[test]
fn a_reference_answers_what_the_workspace_answers() {
    let w = Sloped;
    let r = &w;
    let rr = &r;
    for (y, p, q) in [(0.3, 0.05, -0.1), (-0.7, -0.02, 0.12), (0.0, 0.0, 0.0)] {
        let pose = EulerPose::new(y, p, q);
        let angles = PoseAngles::new(&pose);
        let (ya, pa, qa) = (Angle::new(y), Angle::new(p), Angle::new(q));
        for ws in [&r as &dyn Workspace, &rr as &dyn Workspace, &w] {
            assert_eq!(ws.pitch_interval(y, q), w.pitch_interval(y, q));
            assert_eq!(ws.roll_interval(y, p), w.roll_interval(y, p));
            assert_eq!(ws.yaw_interval(), Interval::new(-1.1, 0.9));
            assert_eq!(ws.rate_limits(&pose), [0.3 + p, 0.4 - q]);
            assert_eq!(ws.pitch_interval_at(&ya, &qa), w.pitch_interval(y, q));
            assert_eq!(ws.roll_interval_at(&ya, &pa), w.roll_interval(y, p));
            assert_eq!(ws.rate_limits_at(&angles), [0.3 + p, 0.4 - q]);
        }
    }
}

/// The seat's box with the actuators' rate limits.
struct Limited(f64);

impl Workspace for Limited {
    fn pitch_interval(&self, _: f64, _: f64) -> Interval {
        Interval::symmetric(0.17)
    }
    fn roll_interval(&self, _: f64, _: f64) -> Interval {
        Interval::symmetric(0.2)
    }
    fn yaw_interval(&self) -> Interval {
        Interval::symmetric(1.0)
    }
    fn rate_limits(&self, _: &EulerPose) -> [f64; 2] {
        [self.0, self.0]
    }
}

/// Through a reference (the stage is generic over `W: Workspace`, so
/// `&Limited` goes through the forwarding impl) the stage sees the
/// workspace's rate limits: the peak pitch and roll rates of a strong drive
/// reach them and never pass them.
#[test]
fn a_stage_given_a_reference_sees_the_rate_limits() {
    for lim in [0.05, 0.3] {
        let ws = Limited(lim);
        let mut cue = Cueing::new(CueingParams::default()).unwrap();
        let mut peak = [0.0f64; 2];
        for k in 0..2000 {
            let s = if (k / 200) % 2 == 0 { 6.0 } else { -6.0 };
            let input = MotionInput {
                specific_force: Vec3::new(s, -s, G0),
                angular_velocity: Vec3::new(0.3 * s / 6.0, 0.0, 0.0),
            };
            let o = cue.step(&input, &&ws);
            peak[0] = peak[0].max(o.rate.pitch.abs());
            peak[1] = peak[1].max(o.rate.roll.abs());
        }
        for p in peak {
            assert!(
                p <= lim * (1.0 + 1e-9) && p >= 0.99 * lim,
                "{lim}: {peak:?}"
            );
        }
    }
}
