//! Deterministic bounded 1-D minimisers: golden-section search and Brent's
//! method (golden sections with parabolic steps), to check the GA.

/// A 1-D minimum found by [`golden_section`] or [`brent`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Minimum {
    /// The minimiser (units of the argument).
    pub x: f64,
    /// The cost there.
    pub fx: f64,
    /// How many times the cost was evaluated.
    pub evaluations: usize,
}

const GOLD: f64 = 0.381_966_011_250_105_1; // (3 − √5)/2

/// Golden-section search for a minimum of `f` on `[a, b]`, to an interval
/// width of `tol` (same units as x). Finds the global minimum of a unimodal
/// function; a local one otherwise.
///
/// ```
/// let m = cueing::design::golden_section(|x| (x - 1.3).abs(), 0.0, 3.0, 1e-9);
/// assert!((m.x - 1.3).abs() < 1e-8);
/// ```
pub fn golden_section(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> Minimum {
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x1 = a + GOLD * (b - a);
    let mut x2 = b - GOLD * (b - a);
    let mut f1 = f(x1);
    let mut f2 = f(x2);
    let mut n = 2;
    while b - a > tol && n < 10_000 {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = a + GOLD * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = b - GOLD * (b - a);
            f2 = f(x2);
        }
        n += 1;
    }
    if f1 <= f2 {
        Minimum {
            x: x1,
            fx: f1,
            evaluations: n,
        }
    } else {
        Minimum {
            x: x2,
            fx: f2,
            evaluations: n,
        }
    }
}

/// Brent's method for a minimum of `f` on `[a, b]` to an absolute tolerance
/// `tol` in x: parabolic interpolation where it behaves, golden sections
/// where it does not. The end points themselves are also compared, so a
/// minimum on a bound is found.
///
/// ```
/// let m = cueing::design::brent(|x| (x - 0.7) * (x - 0.7), -1.0, 2.0, 1e-10);
/// assert!((m.x - 0.7).abs() < 1e-8);
/// ```
pub fn brent(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> Minimum {
    let (mut a, mut b) = (a.min(b), a.max(b));
    let (lo0, hi0) = (a, b);
    let mut x = a + GOLD * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let mut d: f64 = 0.0;
    let mut e: f64 = 0.0;
    let mut n = 1;
    let eps = f64::EPSILON.sqrt();
    for _ in 0..500 {
        let m = 0.5 * (a + b);
        let tol1 = eps * x.abs() + tol / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // Parabola through x, w, v.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_old = e;
            e = d;
            if p.abs() < (0.5 * q * e_old).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if x < m { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = GOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else if d > 0.0 {
            x + tol1
        } else {
            x - tol1
        };
        let fu = f(u);
        n += 1;
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            v = w;
            fv = fw;
            w = x;
            fw = fx;
            x = u;
            fx = fu;
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                v = w;
                fv = fw;
                w = u;
                fw = fu;
            } else if fu <= fv || v == x || v == w {
                v = u;
                fv = fu;
            }
        }
    }
    let mut best = Minimum {
        x,
        fx,
        evaluations: n,
    };
    for end in [lo0, hi0] {
        let fe = f(end);
        best.evaluations += 1;
        if fe < best.fx {
            best.x = end;
            best.fx = fe;
        }
    }
    best
}
