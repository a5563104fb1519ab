//! Optimal design of the X-2 (dissertation chapter 2, docs/design.md §3):
//! design indices, weights normalised at φ = 45°, cost and fitness, a seeded
//! genetic algorithm and deterministic 1-D optimisers to check it.
//!
//! ```
//! use cueing::design::{brent, DesignInputs, DesignParam, DesignProblem, ParamBound, Percentages};
//! use cueing::kinematics::GeometryParams;
//! let phi = ParamBound { param: DesignParam::SpreadAngle, lo: 21f64.to_radians(), hi: 69f64.to_radians() };
//! let pr = DesignProblem::new(GeometryParams::default(), vec![phi], DesignInputs::default(),
//!     Percentages::parse("100,0,0").unwrap()).unwrap();
//! let m = brent(|x| pr.cost(&[x]), phi.lo, phi.hi, 1e-7);
//! assert!((m.x.to_degrees() - 41.9).abs() < 0.1); // the symmetric workspace
//! ```

pub mod brent;
pub mod ga;
pub mod indices;
pub mod problem;
pub mod weights;

pub use brent::{brent, golden_section, Minimum};
pub use ga::{minimise_ga, minimise_ga_batch, GaConfig, GaError, GaResult, Generation};
pub use indices::{sweep_spread_angle, DesignInputs, Indices};
pub use problem::{DesignError, DesignParam, DesignProblem, ParamBound};
pub use weights::{Percentages, SymmetryScale, Weights, WeightsError};
