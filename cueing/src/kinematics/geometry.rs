//! The X-2 / X-360 platform geometry (docs/design.md §2, the dissertation's
//! Table 1), validated once on construction.

use crate::bounds::Interval;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a set of geometry parameters is not a platform.
///
/// Each variant names the offending field and carries its value (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum GeometryError {
    /// A length (or speed) that must be positive is zero or negative.
    #[error("{field} must be positive, got {value} m")]
    NonPositiveLength {
        /// The field's name.
        field: &'static str,
        /// Its value, m.
        value: f64,
    },
    /// A parameter is NaN or infinite where a finite value is required.
    #[error("{field} must be finite, got {value}")]
    NotFinite {
        /// The field's name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The spread angle is not inside (0°, 90°).
    #[error("spread_angle must lie in (0°, 90°), got {value} rad ({:.3}°)", value.to_degrees())]
    SpreadAngle {
        /// The spread angle, rad.
        value: f64,
    },
    /// The stroke is empty or reversed: `p_min >= p_max`.
    #[error("p_min must be below p_max, got p_min = {p_min} m, p_max = {p_max} m")]
    StrokeOrder {
        /// Slider lower limit, m.
        p_min: f64,
        /// Slider upper limit, m.
        p_max: f64,
    },
    /// The link is not longer than the pivot height, so the level home pose
    /// cannot be assembled (`ℓ ≤ h`).
    #[error("link_length must exceed pivot_height for a level home pose, got link_length = {link_length} m, pivot_height = {pivot_height} m")]
    LinkTooShort {
        /// Link length ℓ, m.
        link_length: f64,
        /// Pivot height h, m.
        pivot_height: f64,
    },
    /// The home slider position `u + sqrt(ℓ² − h²)` lies outside the stroke.
    #[error("home slider position {home} m lies outside the stroke [p_min = {p_min} m, p_max = {p_max} m]")]
    HomeOutsideStroke {
        /// Home slider position, m.
        home: f64,
        /// Slider lower limit, m.
        p_min: f64,
        /// Slider upper limit, m.
        p_max: f64,
    },
    /// The turntable range is empty, reversed or NaN (`turntable_min >= turntable_max`).
    #[error("turntable_min must be below turntable_max, got [{lo}, {hi}] rad")]
    TurntableRange {
        /// Lower end, rad.
        lo: f64,
        /// Upper end, rad.
        hi: f64,
    },
}

/// The unvalidated geometry parameters of an X-2 base with the X-360
/// turntable on top, with public fields (SI units).
///
/// [`Default`] is the experimental platform of the dissertation's Table 1
/// (docs/design.md §2) at a spread angle of 45°, the middle of its adjustable
/// range 21°–69°, with an unbounded turntable. Turn it into a [`Geometry`]
/// with [`GeometryParams::validate`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GeometryParams {
    /// Spread angle φ between each slider rail and the forward x axis, rad;
    /// must lie in (0, π/2). Table 1: adjustable 21°–69°.
    pub spread_angle: f64,
    /// Pivot height h of the ball joint G above the base origin, m (Table 1: 0.156).
    pub pivot_height: f64,
    /// Plate radius u: distance from G to each link's plate joint, m (Table 1: 0.170).
    pub plate_radius: f64,
    /// Link length ℓ between a slider and its plate joint, m (Table 1: 0.183).
    pub link_length: f64,
    /// Lower slider limit p_min along the rail, from the base origin, m (Table 1: 0.203).
    pub p_min: f64,
    /// Upper slider limit p_max along the rail, from the base origin, m (Table 1: 0.2925).
    pub p_max: f64,
    /// Lower end of the turntable range, rad (default −∞: no stop).
    pub turntable_min: f64,
    /// Upper end of the turntable range, rad (default +∞: no stop).
    pub turntable_max: f64,
}

impl GeometryParams {
    /// Table 1 of the dissertation at spread angle `phi` (rad).
    pub fn table1_at(phi: f64) -> Self {
        Self {
            spread_angle: phi,
            ..Self::default()
        }
    }

    /// Checks the parameters and builds the platform [`Geometry`].
    ///
    /// ```
    /// use cueing::kinematics::{GeometryParams, GeometryError};
    /// let mut p = GeometryParams::default();
    /// assert!(p.validate().is_ok());
    /// p.p_min = 0.3; // above p_max
    /// assert!(matches!(p.validate(), Err(GeometryError::StrokeOrder { .. })));
    /// ```
    pub fn validate(&self) -> Result<Geometry, GeometryError> {
        Geometry::new(*self)
    }
}

impl Default for GeometryParams {
    fn default() -> Self {
        Self {
            spread_angle: 45f64.to_radians(),
            pivot_height: 0.156,
            plate_radius: 0.170,
            link_length: 0.183,
            p_min: 0.203,
            p_max: 0.2925,
            turntable_min: f64::NEG_INFINITY,
            turntable_max: f64::INFINITY,
        }
    }
}

/// A validated X-2 / X-360 platform geometry (SI units), with the spread
/// angle's sine and cosine cached for the kinematics.
///
/// Build it with [`Geometry::new`], [`GeometryParams::validate`] or
/// [`Geometry::table1`]. It guarantees: every length finite and positive,
/// φ ∈ (0, π/2), `p_min < p_max`, `ℓ > h`, the home slider position
/// `u + sqrt(ℓ² − h²)` inside `[p_min, p_max]`, and a non-empty turntable range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    params: GeometryParams,
    pub(crate) cphi: f64,
    pub(crate) sphi: f64,
    home: f64,
}

impl Geometry {
    /// Validates `params` (see [`GeometryError`] for each rule).
    pub fn new(params: GeometryParams) -> Result<Self, GeometryError> {
        let p = params;
        let finite = [
            ("spread_angle", p.spread_angle),
            ("pivot_height", p.pivot_height),
            ("plate_radius", p.plate_radius),
            ("link_length", p.link_length),
            ("p_min", p.p_min),
            ("p_max", p.p_max),
        ];
        for (field, value) in finite {
            if !value.is_finite() {
                return Err(GeometryError::NotFinite { field, value });
            }
        }
        if !(p.spread_angle > 0.0 && p.spread_angle < std::f64::consts::FRAC_PI_2) {
            return Err(GeometryError::SpreadAngle {
                value: p.spread_angle,
            });
        }
        for (field, value) in [
            ("pivot_height", p.pivot_height),
            ("plate_radius", p.plate_radius),
            ("link_length", p.link_length),
            ("p_min", p.p_min),
            ("p_max", p.p_max),
        ] {
            if value <= 0.0 {
                return Err(GeometryError::NonPositiveLength { field, value });
            }
        }
        if p.p_min >= p.p_max {
            return Err(GeometryError::StrokeOrder {
                p_min: p.p_min,
                p_max: p.p_max,
            });
        }
        if p.link_length <= p.pivot_height {
            return Err(GeometryError::LinkTooShort {
                link_length: p.link_length,
                pivot_height: p.pivot_height,
            });
        }
        let home = p.plate_radius
            + (p.link_length * p.link_length - p.pivot_height * p.pivot_height).sqrt();
        if !(p.p_min <= home && home <= p.p_max) {
            return Err(GeometryError::HomeOutsideStroke {
                home,
                p_min: p.p_min,
                p_max: p.p_max,
            });
        }
        if !(p.turntable_min < p.turntable_max) {
            return Err(GeometryError::TurntableRange {
                lo: p.turntable_min,
                hi: p.turntable_max,
            });
        }
        let (sphi, cphi) = p.spread_angle.sin_cos();
        Ok(Self {
            params: p,
            cphi,
            sphi,
            home,
        })
    }

    /// The Table 1 platform at φ = 45° (see [`GeometryParams::default`]).
    ///
    /// ```
    /// let g = cueing::kinematics::Geometry::table1();
    /// assert!((g.home_slider() - 0.2657).abs() < 1e-4);
    /// ```
    pub fn table1() -> Self {
        Self::new(GeometryParams::default()).expect("Table 1 is a valid geometry")
    }

    /// The Table 1 platform at spread angle `phi` (rad).
    pub fn table1_at(phi: f64) -> Result<Self, GeometryError> {
        Self::new(GeometryParams::table1_at(phi))
    }

    /// The same platform with another spread angle `phi` (rad).
    pub fn with_spread_angle(&self, phi: f64) -> Result<Self, GeometryError> {
        Self::new(GeometryParams {
            spread_angle: phi,
            ..self.params
        })
    }

    /// The parameters this geometry was built from.
    pub fn params(&self) -> &GeometryParams {
        &self.params
    }

    /// Spread angle φ, rad.
    pub fn spread_angle(&self) -> f64 {
        self.params.spread_angle
    }
    /// Pivot height h, m.
    pub fn pivot_height(&self) -> f64 {
        self.params.pivot_height
    }
    /// Plate radius u, m.
    pub fn plate_radius(&self) -> f64 {
        self.params.plate_radius
    }
    /// Link length ℓ, m.
    pub fn link_length(&self) -> f64 {
        self.params.link_length
    }
    /// Lower slider limit, m.
    pub fn p_min(&self) -> f64 {
        self.params.p_min
    }
    /// Upper slider limit, m.
    pub fn p_max(&self) -> f64 {
        self.params.p_max
    }
    /// Slider stroke `[p_min, p_max]`, m.
    pub fn stroke(&self) -> Interval {
        Interval::new(self.params.p_min, self.params.p_max)
    }
    /// Turntable range, rad (may be unbounded).
    pub fn turntable_range(&self) -> Interval {
        Interval::new(self.params.turntable_min, self.params.turntable_max)
    }
    /// Home (level pose) slider position `u + sqrt(ℓ² − h²)`, m; both sliders
    /// sit there at home.
    pub fn home_slider(&self) -> f64 {
        self.home
    }
    /// Unit vector `e_i` of slider `i` (0 = slider 1, left; 1 = slider 2, right)
    /// in the platform frame.
    pub fn rail(&self, i: usize) -> [f64; 3] {
        [self.cphi, sigma(i) * self.sphi, 0.0]
    }
}

/// `(-1)^(i+1)` for slider number `i + 1`: +1 for slider 1 (left), −1 for slider 2.
#[inline]
pub(crate) fn sigma(i: usize) -> f64 {
    if i == 0 {
        1.0
    } else {
        -1.0
    }
}
