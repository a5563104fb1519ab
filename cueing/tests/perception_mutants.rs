//! `cueing::perception::head_motion_from_rates` (docs/design.md §7): the
//! cockpit angular acceleration it reports is the time derivative of the
//! angular velocity it reports, along a smooth pose trajectory with every
//! Euler angle moving (central differences, step 1e-5 s).

use cueing::frames::EulerPose;
use cueing::perception::head_motion_from_rates;

/// A smooth trajectory with its exact Euler rates and accelerations, rad.
fn at(t: f64) -> (EulerPose, EulerPose, EulerPose) {
    let (a, b, g) = (
        0.6 * (0.7 * t).sin(),
        0.2 * (1.3 * t).sin(),
        0.25 * (0.9 * t).cos(),
    );
    let rate = EulerPose::new(
        0.42 * (0.7 * t).cos(),
        0.26 * (1.3 * t).cos(),
        -0.225 * (0.9 * t).sin(),
    );
    let acc = EulerPose::new(
        -0.7 * 0.42 * (0.7 * t).sin(),
        -1.3 * 0.26 * (1.3 * t).sin(),
        -0.9 * 0.225 * (0.9 * t).cos(),
    );
    (EulerPose::new(a, b, g), rate, acc)
}

#[test]
fn angular_acceleration_is_the_derivative_of_the_angular_velocity() {
    let h = 1e-5;
    let mut checked = 0;
    for k in 0..200 {
        let t = 0.05 * k as f64;
        let w = |t: f64| {
            let (p, r, a) = at(t);
            head_motion_from_rates(&p, &r, &a, 1.05, 0.85)
        };
        let here = w(t);
        let d = (w(t + h).angular_velocity - w(t - h).angular_velocity) / (2.0 * h);
        for i in 0..3 {
            assert!(
                (here.angular_acceleration[i] - d[i]).abs() < 1e-6,
                "t {t} axis {i}: {} against {}",
                here.angular_acceleration[i],
                d[i]
            );
        }
        if here.angular_acceleration.norm() > 0.1 {
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
}
