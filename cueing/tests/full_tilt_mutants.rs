//! The full tilt (`[cueing.full_tilt]`, docs/design.md §5.6) where its own
//! unit tests left it open (found with `cargo mutants --in-diff`, see
//! docs/testing.md): `from_start` on both axes (the unit tests had pitch
//! only), and the cap allowed to equal the tilt-rate limit.

use cueing::frames::{MotionInput, Vec3, G0};
use cueing::params::{CueingParams, FullTiltParams};
use cueing::washout::Clwf;

/// With `from_start`, a flight that starts in a sustained force does not
/// tilt to it, and a change after the start is rendered at the scale; on
/// both axes (pitch tilts to `−f_x/g`, roll to `+f_y/g`, both scales 1 by
/// default).
#[test]
fn from_start_renders_the_force_change_since_the_first_sample_on_both_axes() {
    // (axis, unit force along it, sign of the tilt it asks for)
    for (axis, unit, sign) in [
        (0, Vec3::new(1.0, 0.0, 0.0), -1.0),
        (1, Vec3::new(0.0, 1.0, 0.0), 1.0),
    ] {
        let run = |from_start: bool| {
            let p = CueingParams {
                full_tilt: FullTiltParams {
                    enabled: true,
                    from_start,
                    ..FullTiltParams::default()
                },
                ..CueingParams::default()
            };
            let mut f = Clwf::new(&p).unwrap();
            let up = Vec3::new(0.0, 0.0, G0);
            let cruise = MotionInput {
                specific_force: up + unit * 0.3,
                angular_velocity: Vec3::zeros(),
            };
            f.start(&cruise);
            let mut held = f.step(&cruise, 0.0, 0.0).tilt[axis];
            for _ in 0..3000 {
                held = f.step(&cruise, 0.0, 0.0).tilt[axis];
            }
            let push = MotionInput {
                specific_force: up + unit * 1.3,
                ..cruise
            };
            let mut pushed = held;
            for _ in 0..4000 {
                pushed = f.step(&push, 0.0, 0.0).tilt[axis];
            }
            (held, pushed)
        };
        let (held, pushed) = run(true);
        assert!(held.abs() < 1e-12, "axis {axis}: {held}");
        assert!(
            (pushed - sign * 1.0 / G0).abs() < 1e-9,
            "axis {axis}: {pushed}"
        );
        let (held, pushed) = run(false);
        assert!((held - sign * 0.3 / G0).abs() < 1e-9, "axis {axis}: {held}");
        assert!(
            (pushed - sign * 1.3 / G0).abs() < 1e-9,
            "axis {axis}: {pushed}"
        );
    }
}

#[test]
fn the_cap_may_equal_the_tilt_rate_limit() {
    // "At least tilt.rate_limit_rad_s when enabled": equal is allowed, just
    // below is refused and names the field.
    let mut p = CueingParams::default();
    p.full_tilt.enabled = true;
    p.full_tilt.max_rate_rad_s = p.tilt.rate_limit_rad_s;
    assert!(p.validate().is_ok(), "{:?}", p.validate());
    p.full_tilt.max_rate_rad_s = p.tilt.rate_limit_rad_s * (1.0 - 1e-12);
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("full_tilt.max_rate_rad_s"), "{e}");
}
