//! Discrete filters for the washout: first- and second-order high-pass and
//! low-pass sections and a rate limiter.
//!
//! Every section is the bilinear (Tustin) transform of its continuous
//! prototype with the break frequency pre-warped, so the discrete filter has
//! exactly the prototype's DC gain (1 for a low-pass, 0 for a high-pass) and
//! its break frequency at any control period `T` for which `ω·T < π`
//! (10 ms as in the dissertation down to 1 ms and below). Coefficients are
//! computed once in the constructor; `step` is a handful of multiply-adds.
//!
//! State is held in transposed direct form II and can be reset either to
//! zero or to the steady state for a constant input (docs/design.md §5.1: every filter
//! starts in steady state from its first sample).

use thiserror::Error;

/// Why a filter or rate limiter could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum FilterError {
    /// The control period is not a finite positive number of seconds.
    #[error("control period must be finite and > 0 s, got {0}")]
    Period(f64),
    /// The break frequency is not a finite positive number of rad/s.
    #[error("break frequency must be finite and > 0 rad/s, got {0}")]
    Frequency(f64),
    /// The break frequency is at or above the Nyquist frequency `π/T`.
    #[error("break frequency {omega} rad/s is at or above Nyquist ({nyquist} rad/s)")]
    AboveNyquist {
        /// Requested break frequency, rad/s.
        omega: f64,
        /// `π/T`, rad/s.
        nyquist: f64,
    },
    /// The damping ratio is not finite and > 0.
    #[error("damping ratio must be finite and > 0, got {0}")]
    Damping(f64),
    /// The rate limit is not finite and > 0.
    #[error("rate limit must be finite and > 0 (units/s), got {0}")]
    Rate(f64),
}

/// Pre-warped Tustin constant `K = ω / tan(ωT/2)` (rad/s), after checking
/// the period and frequency.
fn tustin_k(omega: f64, period: f64) -> Result<f64, FilterError> {
    if !(period.is_finite() && period > 0.0) {
        return Err(FilterError::Period(period));
    }
    if !(omega.is_finite() && omega > 0.0) {
        return Err(FilterError::Frequency(omega));
    }
    let nyquist = std::f64::consts::PI / period;
    if omega >= nyquist * 0.999 {
        return Err(FilterError::AboveNyquist { omega, nyquist });
    }
    Ok(omega / (0.5 * omega * period).tan())
}

fn check_damping(zeta: f64) -> Result<(), FilterError> {
    if zeta.is_finite() && zeta > 0.0 {
        Ok(())
    } else {
        Err(FilterError::Damping(zeta))
    }
}

/// A first-order section `y = b0·u + s; s ← b1·u − a1·y` (no units of its
/// own: output has the input's unit).
#[derive(Debug, Clone, Copy, PartialEq)]
struct FirstOrder {
    b0: f64,
    b1: f64,
    a1: f64,
    s: f64,
}

impl FirstOrder {
    #[inline]
    fn step(&mut self, u: f64) -> f64 {
        let y = self.b0 * u + self.s;
        self.s = self.b1 * u - self.a1 * y;
        y
    }

    fn dc_gain(&self) -> f64 {
        (self.b0 + self.b1) / (1.0 + self.a1)
    }

    fn reset_steady(&mut self, u: f64, dc: f64) {
        let y = dc * u;
        self.s = y - self.b0 * u;
    }
}

/// A second-order (biquad) section in transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SecondOrder {
    b0: f64,
    b1: f64,
    b2: f64,
    a1: f64,
    a2: f64,
    s1: f64,
    s2: f64,
}

impl SecondOrder {
    /// Tustin transform of `num(s) / (s² + 2ζωs + ω²)`; `high` selects the
    /// numerator `s²` (high-pass) instead of `ω²` (low-pass).
    fn new(omega: f64, zeta: f64, period: f64, high: bool) -> Result<Self, FilterError> {
        let k = tustin_k(omega, period)?;
        check_damping(zeta)?;
        let k2 = k * k;
        let w2 = omega * omega;
        let d0 = k2 + 2.0 * zeta * omega * k + w2;
        let a1 = (2.0 * w2 - 2.0 * k2) / d0;
        let a2 = (k2 - 2.0 * zeta * omega * k + w2) / d0;
        let (b0, b1, b2) = if high {
            (k2 / d0, -2.0 * k2 / d0, k2 / d0)
        } else {
            (w2 / d0, 2.0 * w2 / d0, w2 / d0)
        };
        Ok(Self {
            b0,
            b1,
            b2,
            a1,
            a2,
            s1: 0.0,
            s2: 0.0,
        })
    }

    #[inline]
    fn step(&mut self, u: f64) -> f64 {
        let y = self.b0 * u + self.s1;
        self.s1 = self.b1 * u - self.a1 * y + self.s2;
        self.s2 = self.b2 * u - self.a2 * y;
        y
    }

    fn reset_steady(&mut self, u: f64, dc: f64) {
        let y = dc * u;
        self.s2 = self.b2 * u - self.a2 * y;
        self.s1 = y - self.b0 * u;
    }
}

macro_rules! first_order_type {
    ($(#[$doc:meta])* $name:ident, $high:expr, $dc:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            sec: FirstOrder,
        }

        impl $name {
            /// Builds the filter for break frequency `omega` (rad/s) and
            /// control period `period` (s).
            pub fn new(omega: f64, period: f64) -> Result<Self, FilterError> {
                let k = tustin_k(omega, period)?;
                let d = k + omega;
                let a1 = (omega - k) / d;
                let (b0, b1) = if $high { (k / d, -k / d) } else { (omega / d, omega / d) };
                Ok(Self { sec: FirstOrder { b0, b1, a1, s: 0.0 } })
            }

            /// Advances one period with input `u`; returns the output (the
            /// input's unit).
            #[inline]
            pub fn step(&mut self, u: f64) -> f64 {
                self.sec.step(u)
            }

            /// Clears the state (as if every past input had been zero).
            pub fn reset(&mut self) {
                self.sec.s = 0.0;
            }

            /// Sets the state to the steady state for a constant input `u`,
            /// so the next `step(u)` returns the DC response exactly.
            pub fn reset_steady(&mut self, u: f64) {
                self.sec.reset_steady(u, $dc);
            }

            /// The discrete DC gain (1 for a low-pass, 0 for a high-pass,
            /// up to rounding).
            pub fn dc_gain(&self) -> f64 {
                self.sec.dc_gain()
            }
        }
    };
}

macro_rules! second_order_type {
    ($(#[$doc:meta])* $name:ident, $high:expr, $dc:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            sec: SecondOrder,
        }

        impl $name {
            /// Builds the filter for natural frequency `omega` (rad/s),
            /// damping ratio `zeta` (dimensionless) and control period
            /// `period` (s).
            pub fn new(omega: f64, zeta: f64, period: f64) -> Result<Self, FilterError> {
                Ok(Self { sec: SecondOrder::new(omega, zeta, period, $high)? })
            }

            /// Advances one period with input `u`; returns the output (the
            /// input's unit).
            #[inline]
            pub fn step(&mut self, u: f64) -> f64 {
                self.sec.step(u)
            }

            /// Clears the state (as if every past input had been zero).
            pub fn reset(&mut self) {
                self.sec.s1 = 0.0;
                self.sec.s2 = 0.0;
            }

            /// Sets the state to the steady state for a constant input `u`,
            /// so the next `step(u)` returns the DC response exactly.
            pub fn reset_steady(&mut self, u: f64) {
                self.sec.reset_steady(u, $dc);
            }

            /// The discrete DC gain (1 for a low-pass, 0 for a high-pass,
            /// up to rounding).
            pub fn dc_gain(&self) -> f64 {
                let s = &self.sec;
                (s.b0 + s.b1 + s.b2) / (1.0 + s.a1 + s.a2)
            }
        }
    };
}

first_order_type!(
    /// A first-order high-pass `s / (s + ω)`, Tustin-discretised.
    ///
    /// ```
    /// use cueing::filters::HighPass1;
    /// let mut f = HighPass1::new(1.0, 0.01).unwrap();
    /// f.reset_steady(5.0);
    /// assert!(f.step(5.0).abs() < 1e-12); // a constant is washed out
    /// ```
    HighPass1,
    true,
    0.0
);
first_order_type!(
    /// A first-order low-pass `ω / (s + ω)`, Tustin-discretised.
    ///
    /// ```
    /// use cueing::filters::LowPass1;
    /// let mut f = LowPass1::new(2.0, 0.001).unwrap();
    /// f.reset_steady(3.0);
    /// assert!((f.step(3.0) - 3.0).abs() < 1e-12);
    /// ```
    LowPass1,
    false,
    1.0
);
second_order_type!(
    /// A second-order high-pass `s² / (s² + 2ζωs + ω²)`, Tustin-discretised.
    ///
    /// ```
    /// use cueing::filters::HighPass2;
    /// let mut f = HighPass2::new(2.5, 1.0, 0.01).unwrap();
    /// // A unit step: the output jumps, then decays to zero.
    /// let first = f.step(1.0);
    /// let mut last = first;
    /// for _ in 0..2000 { last = f.step(1.0); }
    /// assert!(first > 0.9 && last.abs() < 1e-6);
    /// ```
    HighPass2,
    true,
    0.0
);
second_order_type!(
    /// A second-order low-pass `ω² / (s² + 2ζωs + ω²)`, Tustin-discretised.
    ///
    /// ```
    /// use cueing::filters::LowPass2;
    /// let mut f = LowPass2::new(2.5, 1.0, 0.01).unwrap();
    /// let mut y = 0.0;
    /// for _ in 0..2000 { y = f.step(1.0); }
    /// assert!((y - 1.0).abs() < 1e-9);
    /// ```
    LowPass2,
    false,
    1.0
);

/// A third-order high-pass: a [`HighPass2`] cascaded with a first-order
/// washout [`HighPass1`] (docs/design.md §5.1: band-limits the onset channel so its
/// double integral returns to zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HighPass3 {
    hp2: HighPass2,
    hp1: HighPass1,
}

impl HighPass3 {
    /// Builds the cascade: `omega` and `zeta` for the second-order part
    /// (rad/s, dimensionless), `omega_b` for the first-order washout (rad/s),
    /// `period` in s.
    pub fn new(omega: f64, zeta: f64, omega_b: f64, period: f64) -> Result<Self, FilterError> {
        Ok(Self {
            hp2: HighPass2::new(omega, zeta, period)?,
            hp1: HighPass1::new(omega_b, period)?,
        })
    }

    /// Advances one period; output in the input's unit.
    #[inline]
    pub fn step(&mut self, u: f64) -> f64 {
        self.hp1.step(self.hp2.step(u))
    }

    /// Clears the state.
    pub fn reset(&mut self) {
        self.hp2.reset();
        self.hp1.reset();
    }

    /// Steady state for a constant input `u` (output 0).
    pub fn reset_steady(&mut self, u: f64) {
        self.hp2.reset_steady(u);
        self.hp1.reset_steady(0.0);
    }
}

/// A rate limiter: the output follows the input but moves at most
/// `rate·T` per step (output unit = input unit; `rate` in that unit per
/// second).
///
/// ```
/// use cueing::filters::RateLimiter;
/// let mut r = RateLimiter::new(0.5, 0.01).unwrap();
/// assert!((r.step(10.0) - 0.005).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateLimiter {
    max_step: f64,
    y: f64,
}

impl RateLimiter {
    /// A limiter for `rate` (units/s) at control period `period` (s),
    /// starting at 0.
    pub fn new(rate: f64, period: f64) -> Result<Self, FilterError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(FilterError::Period(period));
        }
        if !(rate.is_finite() && rate > 0.0) {
            return Err(FilterError::Rate(rate));
        }
        Ok(Self {
            max_step: rate * period,
            y: 0.0,
        })
    }

    /// Advances one period toward `u`; returns the limited output.
    #[inline]
    pub fn step(&mut self, u: f64) -> f64 {
        let d = (u - self.y).clamp(-self.max_step, self.max_step);
        self.y += d;
        self.y
    }

    /// The current output.
    pub fn value(&self) -> f64 {
        self.y
    }

    /// The largest change per step (units).
    pub fn max_step(&self) -> f64 {
        self.max_step
    }

    /// Sets the output to `y`.
    pub fn reset_to(&mut self, y: f64) {
        self.y = y;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dc_gains_exact() {
        for &t in &[0.01, 0.001] {
            assert!((LowPass1::new(2.0, t).unwrap().dc_gain() - 1.0).abs() < 1e-12);
            assert!(HighPass1::new(2.0, t).unwrap().dc_gain().abs() < 1e-12);
            // 1 + a1 + a2 ~ (ωT)²: the quotient loses digits at small ωT.
            assert!((LowPass2::new(2.0, 0.7, t).unwrap().dc_gain() - 1.0).abs() < 1e-9);
            assert!(HighPass2::new(2.0, 0.7, t).unwrap().dc_gain().abs() < 1e-9);
        }
    }

    #[test]
    fn steady_state_reset_is_a_fixed_point() {
        for &t in &[0.01, 0.001] {
            let mut lp = LowPass2::new(2.5, 1.0, t).unwrap();
            let mut hp = HighPass3::new(2.5, 1.0, 0.5, t).unwrap();
            lp.reset_steady(4.2);
            hp.reset_steady(4.2);
            for _ in 0..1000 {
                assert!((lp.step(4.2) - 4.2).abs() < 1e-12);
                assert!(hp.step(4.2).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn break_frequency_is_exact_at_any_period() {
        // Pre-warped Tustin: |H(e^{jωT})| at the break frequency is 1/√2.
        for &t in &[0.01, 0.001] {
            let w = 2.0;
            let f = LowPass1::new(w, t).unwrap();
            let s = f.sec;
            let (c, sn) = ((w * t).cos(), (w * t).sin());
            // H(z) = (b0 + b1 z⁻¹)/(1 + a1 z⁻¹), z⁻¹ = e^{−jωT}.
            let num = ((s.b0 + s.b1 * c).powi(2) + (s.b1 * sn).powi(2)).sqrt();
            let den = ((1.0 + s.a1 * c).powi(2) + (s.a1 * sn).powi(2)).sqrt();
            assert!((num / den - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(matches!(
            LowPass1::new(0.0, 0.01),
            Err(FilterError::Frequency(_))
        ));
        assert!(matches!(
            LowPass1::new(1.0, -1.0),
            Err(FilterError::Period(_))
        ));
        assert!(matches!(
            HighPass2::new(400.0, 1.0, 0.01),
            Err(FilterError::AboveNyquist { .. })
        ));
        assert!(matches!(
            HighPass2::new(1.0, f64::NAN, 0.01),
            Err(FilterError::Damping(_))
        ));
        assert!(matches!(
            RateLimiter::new(0.0, 0.01),
            Err(FilterError::Rate(_))
        ));
    }
}
