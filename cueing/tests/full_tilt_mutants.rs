//! The full tilt (`[cueing.full_tilt]`, docs/design.md §5.6) where its own
//! unit tests left it open (found with `cargo mutants --in-diff`, see
//! docs/testing.md): `from_start` on the roll axis, and the cap allowed to
//! equal the tilt-rate limit.

use cueing::frames::{MotionInput, Vec3, G0};
use cueing::params::{CueingParams, FullTiltParams};
use cueing::washout::Clwf;

#[test]
fn from_start_renders_the_lateral_force_change_since_the_first_sample() {
    // Cruise with a steady sideways force, then more of it: with
    // `from_start` the roll tilt renders only the change, g·γ = Δf_y (the
    // default roll scale is 1); without, the whole force.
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
        let cruise = MotionInput {
            specific_force: Vec3::new(0.0, 0.3, G0),
            angular_velocity: Vec3::zeros(),
        };
        f.start(&cruise);
        let mut held = 0.0;
        for _ in 0..3000 {
            held = f.step(&cruise, 0.0, 0.0).tilt[1];
        }
        let push = MotionInput {
            specific_force: Vec3::new(0.0, 1.3, G0),
            ..cruise
        };
        let mut pushed = held;
        for _ in 0..4000 {
            pushed = f.step(&push, 0.0, 0.0).tilt[1];
        }
        (held, pushed)
    };
    let (held, pushed) = run(true);
    assert!(held.abs() < 1e-12, "{held}");
    assert!((pushed - 1.0 / G0).abs() < 1e-9, "{pushed}");
    let (held, pushed) = run(false);
    assert!((held - 0.3 / G0).abs() < 1e-9, "{held}");
    assert!((pushed - 1.3 / G0).abs() < 1e-9, "{pushed}");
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
