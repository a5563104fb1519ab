//! The perception models' building blocks where the rest of the suite left
//! them open (found with `cargo mutants`, see docs/testing.md): a transfer
//! function's value and DC gain against hand-worked numbers (the DC gain's
//! `/` made `*` or `%` survived, since every model has `den(0) = 1` and a
//! DC gain below 1), and an otolith started in a sustained force staying in
//! its steady state.

use cueing::perception::{OtolithFilter, OtolithParams, TransferFunction};
use nalgebra::Complex;

#[test]
fn a_transfer_function_is_its_polynomials_ratio() {
    // H(s) = (2 + 3s) / (4 + s + 2s²); at s = j: num = 2 + 3j,
    // den = 4 + j − 2 = 2 + j, so H = (2 + 3j)(2 − j)/5 = (7 + 4j)/5.
    let h = TransferFunction {
        num: [2.0, 3.0, 0.0, 0.0],
        den: [4.0, 1.0, 2.0, 0.0],
    };
    let v = h.eval(Complex::new(0.0, 1.0));
    assert!(
        (v.re - 1.4).abs() < 1e-15 && (v.im - 0.8).abs() < 1e-15,
        "{v}"
    );
    // At s = 2: (2 + 6)/(4 + 2 + 8) = 8/14.
    let v = h.eval(Complex::new(2.0, 0.0));
    assert!((v.re - 8.0 / 14.0).abs() < 1e-15 && v.im == 0.0, "{v}");
    // The DC gain is num(0)/den(0), whatever den(0) is.
    assert_eq!(h.dc_gain(), 0.5);
    let h = TransferFunction {
        num: [3.0, 0.0, 0.0, 0.0],
        den: [2.0, 1.0, 0.0, 0.0],
    };
    assert_eq!(h.dc_gain(), 1.5);
}

#[test]
fn an_otolith_started_in_a_sustained_force_stays_at_k_times_it() {
    let p = OtolithParams::default();
    for f in [-3.0, 0.5, 9.80665] {
        let mut o = OtolithFilter::new(&p, 0.01).unwrap();
        o.start(f);
        for k in 0..2000 {
            let y = o.step(f);
            assert!(
                (y - p.gain * f).abs() < 1e-10 * f.abs(),
                "f {f}, tick {k}: {y}"
            );
        }
    }
}
