//! The platform geometry's accessors against the dissertation's Table 1 and
//! the rail directions against the spread angle (found with `cargo mutants`,
//! see the mutation section of `docs/testing.md`).

use cueing::kinematics::{Geometry, GeometryParams};

#[test]
fn table1_values_come_back_from_every_accessor() {
    let g = Geometry::table1();
    assert_eq!(g.spread_angle(), 45f64.to_radians());
    assert_eq!(g.pivot_height(), 0.156);
    assert_eq!(g.plate_radius(), 0.170);
    assert_eq!(g.link_length(), 0.183);
    assert_eq!(g.p_min(), 0.203);
    assert_eq!(g.p_max(), 0.2925);
    assert_eq!((g.stroke().lo, g.stroke().hi), (0.203, 0.2925));
    let tt = g.turntable_range();
    assert_eq!((tt.lo, tt.hi), (f64::NEG_INFINITY, f64::INFINITY));
    // u + sqrt(ℓ² − h²) by hand: 0.170 + sqrt(0.033489 − 0.024336).
    assert!((g.home_slider() - (0.170 + 0.009153f64.sqrt())).abs() < 1e-12);
    assert_eq!(*g.params(), GeometryParams::default());
}

#[test]
fn a_bounded_turntable_range_comes_back() {
    let g = GeometryParams {
        turntable_min: -2.5,
        turntable_max: 3.0,
        ..GeometryParams::default()
    }
    .validate()
    .unwrap();
    let tt = g.turntable_range();
    assert_eq!((tt.lo, tt.hi), (-2.5, 3.0));
}

#[test]
fn the_rails_point_forward_and_out_at_the_spread_angle() {
    for deg in [21.0f64, 30.0, 60.0, 69.0] {
        let phi = deg.to_radians();
        let g = Geometry::table1_at(phi).unwrap();
        assert_eq!(g.spread_angle(), phi);
        assert_eq!(GeometryParams::table1_at(phi).spread_angle, phi);
        // Slider 1 is the left one (+y), slider 2 the right one (−y).
        let (s, c) = phi.sin_cos();
        let e1 = g.rail(0);
        let e2 = g.rail(1);
        for (e, sign) in [(e1, 1.0), (e2, -1.0)] {
            assert!((e[0] - c).abs() < 1e-15, "{deg}°: {e:?}");
            assert!((e[1] - sign * s).abs() < 1e-15, "{deg}°: {e:?}");
            assert_eq!(e[2], 0.0);
        }
    }
}

#[test]
fn another_spread_angle_keeps_the_rest() {
    let base = GeometryParams {
        p_min: 0.21,
        turntable_min: -1.0,
        turntable_max: 1.0,
        ..GeometryParams::default()
    }
    .validate()
    .unwrap();
    let g = base.with_spread_angle(0.6).unwrap();
    assert_eq!(g.spread_angle(), 0.6);
    assert_eq!(
        *g.params(),
        GeometryParams {
            spread_angle: 0.6,
            ..*base.params()
        }
    );
    assert!(base.with_spread_angle(1.7).is_err(), "beyond 90°");
}
