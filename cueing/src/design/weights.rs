//! Weights normalised at φ = 45° (2.31–2.35), cost (2.29) and fitness (2.30).

use super::indices::Indices;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a set of weights is not usable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WeightsError {
    /// The text is not three comma-separated numbers.
    #[error("weights must be three comma-separated percentages k_b,k_T,k_V (e.g. 80,10,10), got {text:?}")]
    Syntax {
        /// The text given.
        text: String,
    },
    /// A percentage is negative or not finite.
    #[error("weight {field} must be a finite percentage >= 0, got {value}")]
    Negative {
        /// Which weight.
        field: &'static str,
        /// Its value, %.
        value: f64,
    },
    /// All percentages are zero.
    #[error("at least one weight must be positive, got 0,0,0")]
    AllZero,
    /// The reference index at φ = 45° is zero, so it cannot normalise.
    #[error("the {field} index at the 45° reference is {value}: cannot normalise by it")]
    ZeroReference {
        /// Which index.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

/// The desired importance of each index in percent: `k_b, k_T, k_V`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percentages {
    /// k_b: workspace symmetry, %.
    pub symmetry: f64,
    /// k_T: kinetic energy, %.
    pub kinetic: f64,
    /// k_V: gravity (potential-energy gradient), %.
    pub gravity: f64,
}

impl Percentages {
    /// Percentages `k_b, k_T, k_V`, checked (finite, ≥ 0, not all zero).
    pub fn new(symmetry: f64, kinetic: f64, gravity: f64) -> Result<Self, WeightsError> {
        for (field, value) in [
            ("k_b (symmetry)", symmetry),
            ("k_T (kinetic)", kinetic),
            ("k_V (gravity)", gravity),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(WeightsError::Negative { field, value });
            }
        }
        if symmetry + kinetic + gravity <= 0.0 {
            return Err(WeightsError::AllZero);
        }
        Ok(Self {
            symmetry,
            kinetic,
            gravity,
        })
    }

    /// Parses `"80,10,10"` (k_b, k_T, k_V in percent).
    ///
    /// ```
    /// use cueing::design::Percentages;
    /// let p = Percentages::parse("80,10,10").unwrap();
    /// assert_eq!(p.symmetry, 80.0);
    /// assert!(Percentages::parse("80,10").is_err());
    /// assert!(Percentages::parse("80,-1,10").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Self, WeightsError> {
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(WeightsError::Syntax { text: text.into() });
        }
        let mut v = [0.0; 3];
        for (slot, part) in v.iter_mut().zip(&parts) {
            *slot = part
                .parse::<f64>()
                .map_err(|_| WeightsError::Syntax { text: text.into() })?;
        }
        Self::new(v[0], v[1], v[2])
    }
}

/// What the symmetry weight w_b divides by (2.33).
///
/// Read literally, (2.33) divides by `|β_max − γ_max|` at 45°; with Table 1
/// that is only 1.17° because 45° is close to the symmetric 41.9°, so any
/// k_b > 0 then outweighs the other indices and every weight set lands on
/// 41.9° (against the dissertation's 21.22°, 33.49°, 36.53°). Dividing by the
/// workspace size at 45°, `max(β_max, γ_max)` (the scale of 2.31–2.32), lets
/// the other indices count as the published results show; it is the default.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SymmetryScale {
    /// `max(β_max, γ_max)` at 45° (default).
    #[default]
    RangeAt45,
    /// `|β_max − γ_max|` at 45°, the literal (2.33).
    DifferenceAt45,
}

/// Weights that make each index dimensionless: `w = (k/100) / index(45°)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Weights {
    /// w_b, 1/rad.
    pub symmetry: f64,
    /// w_T, 1/J.
    pub kinetic: f64,
    /// w_V, 1/N.
    pub gravity: f64,
}

impl Weights {
    /// Normalises `pct` by the indices at the reference geometry (φ = 45°);
    /// a zero reference with a non-zero percentage is an error.
    pub fn normalised(
        pct: &Percentages,
        reference: &Indices,
        scale: SymmetryScale,
    ) -> Result<Self, WeightsError> {
        let sym_ref = match scale {
            SymmetryScale::RangeAt45 => reference.pitch_up_max.max(reference.roll_left_max),
            SymmetryScale::DifferenceAt45 => reference.symmetry,
        };
        let w = |k: f64, r: f64, field: &'static str| {
            if k == 0.0 {
                Ok(0.0)
            } else if r > 0.0 && r.is_finite() {
                Ok(k / 100.0 / r)
            } else {
                Err(WeightsError::ZeroReference { field, value: r })
            }
        };
        Ok(Self {
            symmetry: w(pct.symmetry, sym_ref, "symmetry")?,
            kinetic: w(pct.kinetic, reference.kinetic, "kinetic")?,
            gravity: w(pct.gravity, reference.gravity, "gravity")?,
        })
    }

    /// Cost (2.29): `w_b·Δ + w_T·T_max + w_V·‖∇V‖∞` (dimensionless).
    pub fn cost(&self, i: &Indices) -> f64 {
        self.symmetry * i.symmetry + self.kinetic * i.kinetic + self.gravity * i.gravity
    }

    /// Fitness (2.30): `exp(−cost)`, in (0, 1].
    pub fn fitness(&self, i: &Indices) -> f64 {
        (-self.cost(i)).exp()
    }
}
