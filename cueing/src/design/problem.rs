//! The design problem: which geometry parameters vary, within which bounds,
//! and the cost that the GA and the bounded 1-D optimiser minimise.

use super::indices::{DesignInputs, Indices};
use super::weights::{Percentages, SymmetryScale, Weights, WeightsError};
use crate::kinematics::{Geometry, GeometryError, GeometryParams};
use serde::{Deserialize, Serialize};
use std::fmt;
use thiserror::Error;

/// A geometry parameter the design may vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum DesignParam {
    /// Spread angle φ, rad (CLI name `phi`, degrees).
    SpreadAngle,
    /// Plate radius u, m (`u`).
    PlateRadius,
    /// Link length ℓ, m (`l`).
    LinkLength,
    /// Pivot height h, m (`h`).
    PivotHeight,
    /// Stroke length `p_max − p_min`, m (`stroke`); the stroke keeps the base
    /// geometry's share below and above the home slider position.
    Stroke,
}

impl DesignParam {
    /// All parameters.
    pub const ALL: [DesignParam; 5] = [
        DesignParam::SpreadAngle,
        DesignParam::PlateRadius,
        DesignParam::LinkLength,
        DesignParam::PivotHeight,
        DesignParam::Stroke,
    ];

    /// The short name (`phi`, `u`, `l`, `h`, `stroke`).
    pub fn name(&self) -> &'static str {
        match self {
            DesignParam::SpreadAngle => "phi",
            DesignParam::PlateRadius => "u",
            DesignParam::LinkLength => "l",
            DesignParam::PivotHeight => "h",
            DesignParam::Stroke => "stroke",
        }
    }

    /// The parameter with this short name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Whether the parameter is an angle (rad) rather than a length (m).
    pub fn is_angle(&self) -> bool {
        matches!(self, DesignParam::SpreadAngle)
    }
}

impl fmt::Display for DesignParam {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One varied parameter and its bounds (rad or m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ParamBound {
    /// Which parameter.
    pub param: DesignParam,
    /// Lower bound, rad or m.
    pub lo: f64,
    /// Upper bound, rad or m.
    pub hi: f64,
}

/// Why a design problem cannot be set up.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DesignError {
    /// A bound pair is reversed, empty or not finite.
    #[error("bounds of {param}: lower bound {lo} must be below upper bound {hi}")]
    Bounds {
        /// The parameter.
        param: DesignParam,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// A parameter appears twice.
    #[error("parameter {0} is listed twice")]
    Duplicate(DesignParam),
    /// No parameter to optimise.
    #[error("no parameter to optimise")]
    NoParameters,
    /// The base or reference geometry is invalid.
    #[error("geometry: {0}")]
    Geometry(#[from] GeometryError),
    /// The weights cannot be normalised.
    #[error("weights: {0}")]
    Weights(#[from] WeightsError),
}

/// A design problem: base geometry, varied parameters, inputs and weights.
#[derive(Debug, Clone)]
pub struct DesignProblem {
    base: GeometryParams,
    params: Vec<ParamBound>,
    inputs: DesignInputs,
    pct: Percentages,
    weights: Weights,
    reference: Indices,
    home_fraction: f64,
}

impl DesignProblem {
    /// Sets up the problem; the weights are normalised at the base geometry
    /// with φ = 45° (2.31–2.35).
    ///
    /// ```
    /// use cueing::design::{DesignInputs, DesignParam, DesignProblem, ParamBound, Percentages};
    /// use cueing::kinematics::GeometryParams;
    /// let phi = ParamBound { param: DesignParam::SpreadAngle, lo: 21f64.to_radians(), hi: 69f64.to_radians() };
    /// let pr = DesignProblem::new(GeometryParams::default(), vec![phi], DesignInputs::default(),
    ///     Percentages::parse("0,50,50").unwrap()).unwrap();
    /// // At the 45° reference every index weighs its percentage: the cost is 1.
    /// assert!((pr.cost(&[45f64.to_radians()]) - 1.0).abs() < 1e-12);
    /// ```
    pub fn new(
        base: GeometryParams,
        params: Vec<ParamBound>,
        inputs: DesignInputs,
        pct: Percentages,
    ) -> Result<Self, DesignError> {
        if params.is_empty() {
            return Err(DesignError::NoParameters);
        }
        for (k, b) in params.iter().enumerate() {
            if !(b.lo.is_finite() && b.hi.is_finite() && b.lo < b.hi) {
                return Err(DesignError::Bounds {
                    param: b.param,
                    lo: b.lo,
                    hi: b.hi,
                });
            }
            if params[..k].iter().any(|o| o.param == b.param) {
                return Err(DesignError::Duplicate(b.param));
            }
        }
        let g = Geometry::new(base)?;
        let home_fraction = (g.home_slider() - g.p_min()) / (g.p_max() - g.p_min());
        let reference_geometry = g.with_spread_angle(45f64.to_radians())?;
        let reference = Indices::compute(&reference_geometry, &inputs);
        let weights = Weights::normalised(&pct, &reference, SymmetryScale::default())?;
        Ok(Self {
            base,
            params,
            inputs,
            pct,
            weights,
            reference,
            home_fraction,
        })
    }

    /// The same problem with the symmetry weight normalised by `scale`
    /// instead of the default [`SymmetryScale::RangeAt45`] (the weights are
    /// recomputed from the 45° reference).
    pub fn with_symmetry_scale(mut self, scale: SymmetryScale) -> Result<Self, DesignError> {
        self.weights = Weights::normalised(&self.pct, &self.reference, scale)?;
        Ok(self)
    }

    /// The varied parameters and their bounds.
    pub fn params(&self) -> &[ParamBound] {
        &self.params
    }
    /// Bounds as `(lo, hi)` pairs, in parameter order.
    pub fn bounds(&self) -> Vec<(f64, f64)> {
        self.params.iter().map(|b| (b.lo, b.hi)).collect()
    }
    /// The normalised weights.
    pub fn weights(&self) -> &Weights {
        &self.weights
    }
    /// The indices at the 45° reference.
    pub fn reference(&self) -> &Indices {
        &self.reference
    }
    /// The inputs.
    pub fn inputs(&self) -> &DesignInputs {
        &self.inputs
    }

    /// The geometry at parameter values `x` (same order as [`Self::params`]).
    pub fn geometry_at(&self, x: &[f64]) -> Result<Geometry, GeometryError> {
        let mut p = self.base;
        let mut stroke = self.base.p_max - self.base.p_min;
        for (b, &v) in self.params.iter().zip(x) {
            match b.param {
                DesignParam::SpreadAngle => p.spread_angle = v,
                DesignParam::PlateRadius => p.plate_radius = v,
                DesignParam::LinkLength => p.link_length = v,
                DesignParam::PivotHeight => p.pivot_height = v,
                DesignParam::Stroke => stroke = v,
            }
        }
        let l2h2 = p.link_length * p.link_length - p.pivot_height * p.pivot_height;
        if l2h2 > 0.0 {
            let home = p.plate_radius + l2h2.sqrt();
            p.p_min = home - self.home_fraction * stroke;
            p.p_max = home + (1.0 - self.home_fraction) * stroke;
        }
        Geometry::new(p)
    }

    /// The indices at `x`.
    pub fn indices_at(&self, x: &[f64]) -> Result<Indices, GeometryError> {
        Ok(Indices::compute(&self.geometry_at(x)?, &self.inputs))
    }

    /// The cost (2.29) at `x`; `+∞` where the geometry is invalid.
    pub fn cost(&self, x: &[f64]) -> f64 {
        match self.indices_at(x) {
            Ok(i) => self.weights.cost(&i),
            Err(_) => f64::INFINITY,
        }
    }
}
