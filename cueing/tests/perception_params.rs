//! The perception models' parameter checks (found with `cargo mutants`, see
//! docs/testing.md): every time constant, the otolith gain and every
//! threshold must be finite and > 0, and the error says which kind of value
//! broke the rule (a threshold is not a time constant).

use cueing::perception::{PerceptionError, PerceptionParams};

#[test]
fn the_published_values_pass() {
    assert_eq!(PerceptionParams::default().check(), Ok(()));
}

#[test]
fn each_time_constant_that_is_not_finite_and_positive_is_named() {
    type Edit = fn(&mut PerceptionParams, f64);
    let cases: [(&str, Edit); 8] = [
        ("canal.tau_l_s[0]", |p, v| p.canal.tau_l_s[0] = v),
        ("canal.tau_l_s[1]", |p, v| p.canal.tau_l_s[1] = v),
        ("canal.tau_l_s[2]", |p, v| p.canal.tau_l_s[2] = v),
        ("canal.tau_s_s", |p, v| p.canal.tau_s_s = v),
        ("canal.tau_a_s", |p, v| p.canal.tau_a_s = v),
        ("otolith.tau_a_s", |p, v| p.otolith.tau_a_s = v),
        ("otolith.tau_l_s", |p, v| p.otolith.tau_l_s = v),
        ("otolith.tau_s_s", |p, v| p.otolith.tau_s_s = v),
    ];
    for (name, edit) in cases {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut p = PerceptionParams::default();
            edit(&mut p, bad);
            match p.check() {
                Err(PerceptionError::TimeConstant { name: n, value }) => {
                    assert_eq!(n, name);
                    assert!(
                        value.is_nan() && bad.is_nan() || value == bad,
                        "{name}: {value}"
                    );
                }
                other => panic!("{name} = {bad}: {other:?}"),
            }
        }
        // The smallest positive value is allowed.
        let mut p = PerceptionParams::default();
        edit(&mut p, f64::MIN_POSITIVE);
        assert_eq!(p.check(), Ok(()), "{name}");
    }
}

#[test]
fn an_otolith_gain_of_zero_or_less_or_not_finite_is_refused() {
    for bad in [0.0, -0.4, f64::NAN, f64::INFINITY] {
        let mut p = PerceptionParams::default();
        p.otolith.gain = bad;
        assert!(
            matches!(p.check(), Err(PerceptionError::Gain(g)) if g.is_nan() || g == bad),
            "{bad}: {:?}",
            p.check()
        );
    }
    let mut p = PerceptionParams::default();
    p.otolith.gain = f64::MIN_POSITIVE;
    assert_eq!(p.check(), Ok(()));
}

#[test]
fn every_threshold_is_checked_and_reported_as_a_threshold() {
    for i in 0..6 {
        for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            let mut p = PerceptionParams::default();
            if i < 3 {
                p.thresholds.angular_velocity_rad_s[i] = bad;
            } else {
                p.thresholds.specific_force_mps2[i - 3] = bad;
            }
            let e = p.check();
            assert!(
                matches!(e, Err(PerceptionError::Threshold(v)) if v.is_nan() || v == bad),
                "threshold {i} = {bad}: {e:?}"
            );
            assert!(e.unwrap_err().to_string().contains("threshold"));
        }
    }
}
