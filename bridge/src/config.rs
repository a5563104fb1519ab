//! The cabinet configuration (one TOML file) and the per-aircraft motion
//! profiles of `aircraft/`.
//!
//! Every field has a default: the built-in cabinet is the dissertation's
//! Table 1 X-360 at the symmetric-workspace spread angle, so no file is needed
//! to start (`bridge config --print-default` prints it). A file gives only
//! what it changes; unknown fields are errors. Field names carry their unit
//! (`_m`, `_mps`, `_deg`, …); inside, everything is SI.
//!
//! Validation refuses a configuration before any motion, with an error that
//! names the field and the limit it broke.

use cueing::kinematics::{Geometry, GeometryParams, X360};
use cueing::limiter::AxisLimits;
use cueing::CueingParams;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Errors in a configuration or a motion profile.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// A file cannot be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A file is not valid TOML for this structure (unknown or mistyped field).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (names the field and line).
        message: String,
    },
    /// A value breaks its limit.
    #[error("config field `{field}` = {value}: {limit}")]
    Invalid {
        /// The field, as a dotted TOML path.
        field: String,
        /// The value given.
        value: f64,
        /// The limit it must respect.
        limit: String,
    },
}

fn invalid(field: &str, value: f64, limit: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        field: field.to_string(),
        value,
        limit: limit.into(),
    }
}

/// The mechanism (the dissertation's Table 1 by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlatformConfig {
    /// Spread angle φ of the slider rails, degrees, in (0, 90).
    /// Default 41.94 (the symmetric workspace the dissertation's GA found).
    pub spread_angle_deg: f64,
    /// Pivot height h above the base origin, m. Default 0.156.
    pub pivot_height_m: f64,
    /// Plate radius u, m. Default 0.170.
    pub plate_radius_m: f64,
    /// Link length ℓ, m. Default 0.183.
    pub link_length_m: f64,
    /// Hard lower slider stop p_min, m. Default 0.203.
    pub p_min_m: f64,
    /// Hard upper slider stop p_max, m. Default 0.2925.
    pub p_max_m: f64,
    /// Turntable lower stop, degrees (`-inf`: none). Default −inf.
    pub turntable_min_deg: f64,
    /// Turntable upper stop, degrees (`inf`: none). Default +inf.
    pub turntable_max_deg: f64,
}

impl Default for PlatformConfig {
    fn default() -> Self {
        Self {
            spread_angle_deg: 41.94,
            pivot_height_m: 0.156,
            plate_radius_m: 0.170,
            link_length_m: 0.183,
            p_min_m: 0.203,
            p_max_m: 0.2925,
            turntable_min_deg: f64::NEG_INFINITY,
            turntable_max_deg: f64::INFINITY,
        }
    }
}

/// Motion limits of the three axes, enforced on every command sent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LimitsConfig {
    /// Soft-limit margin inside each hard slider stop, m (≥ 0). Default 0.003.
    pub slider_soft_margin_m: f64,
    /// Slider speed limit, m/s. Default 0.25.
    pub slider_speed_mps: f64,
    /// Slider acceleration limit, m/s². Default 4.0.
    pub slider_accel_mps2: f64,
    /// Soft-limit margin inside each turntable stop, degrees (≥ 0). Default 2.
    pub turntable_soft_margin_deg: f64,
    /// Turntable speed limit, degrees/s. Default 120.
    pub turntable_speed_dps: f64,
    /// Turntable acceleration limit, degrees/s². Default 480.
    pub turntable_accel_dps2: f64,
}

impl Default for LimitsConfig {
    fn default() -> Self {
        Self {
            slider_soft_margin_m: 0.003,
            slider_speed_mps: 0.25,
            slider_accel_mps2: 4.0,
            turntable_soft_margin_deg: 2.0,
            turntable_speed_dps: 120.0,
            turntable_accel_dps2: 480.0,
        }
    }
}

/// How a slider's position becomes motor counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SliderUnits {
    /// Screw lead, m per screw revolution. Default 0.005.
    pub lead_m_per_rev: f64,
    /// Motor revolutions per screw revolution. Default 1.
    pub gear_ratio: f64,
    /// Encoder counts per motor revolution. Default 10000.
    pub counts_per_rev: f64,
    /// Slider position at count 0, m. Default 0.203 (the lower stop).
    pub zero_m: f64,
}

impl Default for SliderUnits {
    fn default() -> Self {
        Self {
            lead_m_per_rev: 0.005,
            gear_ratio: 1.0,
            counts_per_rev: 10000.0,
            zero_m: 0.203,
        }
    }
}

/// How the turntable angle becomes motor counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TurntableUnits {
    /// Motor revolutions per turntable revolution. Default 50.
    pub gear_ratio: f64,
    /// Encoder counts per motor revolution. Default 10000.
    pub counts_per_rev: f64,
}

impl Default for TurntableUnits {
    fn default() -> Self {
        Self {
            gear_ratio: 50.0,
            counts_per_rev: 10000.0,
        }
    }
}

/// Motor units of the three axes.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AxesConfig {
    /// Both slider drives.
    pub slider: SliderUnits,
    /// The turntable drive.
    pub turntable: TurntableUnits,
}

impl AxesConfig {
    /// Motor counts of a slider position (m).
    pub fn slider_counts(&self, p_m: f64) -> i64 {
        let s = &self.slider;
        ((p_m - s.zero_m) / s.lead_m_per_rev * s.gear_ratio * s.counts_per_rev).round() as i64
    }

    /// Motor counts of a turntable angle (rad).
    pub fn turntable_counts(&self, angle_rad: f64) -> i64 {
        let t = &self.turntable;
        (angle_rad / std::f64::consts::TAU * t.gear_ratio * t.counts_per_rev).round() as i64
    }
}

/// The whole cabinet: mechanism, limits, motor units and cueing.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CabinetConfig {
    /// The mechanism.
    pub platform: PlatformConfig,
    /// Axis limits.
    pub limits: LimitsConfig,
    /// Motor units.
    pub axes: AxesConfig,
    /// Motion cueing (algorithm, period, filters, bounds).
    pub cueing: CueingParams,
}

impl CabinetConfig {
    /// Reads a cabinet file (fields it omits keep their defaults) and
    /// validates it.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates TOML text; `path` names it in errors. A
    /// `[servo]` table (the cabinet runtime's port and thresholds) is
    /// validated too; [`CabinetConfig::from_toml_with_servo`] returns it.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ConfigError> {
        Self::from_toml_with_servo(text, path).map(|(c, _)| c)
    }

    /// Reads a cabinet file with its `[servo]` table (defaults when absent).
    pub fn from_file_with_servo(
        path: &Path,
    ) -> Result<(Self, crate::servo::ServoConfig), ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_with_servo(&text, path)
    }

    /// Parses and validates TOML text with its `[servo]` table.
    pub fn from_toml_with_servo(
        text: &str,
        path: &Path,
    ) -> Result<(Self, crate::servo::ServoConfig), ConfigError> {
        let parse = |e: toml::de::Error| ConfigError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut table: toml::Table = toml::from_str(text).map_err(parse)?;
        let servo: crate::servo::ServoConfig = match table.remove("servo") {
            Some(v) => v
                .try_into()
                .map_err(|e: toml::de::Error| ConfigError::Parse {
                    path: path.to_path_buf(),
                    message: format!("[servo]: {e}"),
                })?,
            None => Default::default(),
        };
        let cfg: Self = toml::Value::Table(table).try_into().map_err(parse)?;
        cfg.validate()?;
        servo.validate(&cfg)?;
        Ok((cfg, servo))
    }

    /// The built-in default, as TOML (with the default `[servo]` table).
    pub fn default_toml() -> String {
        Self::default().to_toml_with_servo(&Default::default())
    }

    /// This cabinet and a `[servo]` table as one TOML file.
    pub fn to_toml_with_servo(&self, servo: &crate::servo::ServoConfig) -> String {
        let mut t = toml::Table::try_from(self).expect("a cabinet serialises");
        t.insert(
            "servo".into(),
            toml::Value::try_from(servo).expect("a servo table serialises"),
        );
        toml::to_string_pretty(&t).expect("a cabinet serialises")
    }

    /// The hard geometry (the real stops).
    pub fn geometry(&self) -> Result<Geometry, ConfigError> {
        let p = &self.platform;
        let params = GeometryParams {
            spread_angle: p.spread_angle_deg.to_radians(),
            pivot_height: p.pivot_height_m,
            plate_radius: p.plate_radius_m,
            link_length: p.link_length_m,
            p_min: p.p_min_m,
            p_max: p.p_max_m,
            turntable_min: p.turntable_min_deg.to_radians(),
            turntable_max: p.turntable_max_deg.to_radians(),
        };
        Geometry::new(params).map_err(|e| ConfigError::Invalid {
            field: "platform".into(),
            value: f64::NAN,
            limit: e.to_string(),
        })
    }

    /// The seat the cueing plans in: the geometry with the soft limits as
    /// its stops and the slider speed limit, so every pose the cueing picks
    /// lies inside the soft stroke.
    pub fn soft_seat(&self) -> Result<X360, ConfigError> {
        let hard = self.geometry()?;
        let l = &self.limits;
        let mut params = *hard.params();
        params.p_min += l.slider_soft_margin_m;
        params.p_max -= l.slider_soft_margin_m;
        params.turntable_min += l.turntable_soft_margin_deg.to_radians();
        params.turntable_max -= l.turntable_soft_margin_deg.to_radians();
        let soft = Geometry::new(params).map_err(|e| ConfigError::Invalid {
            field: "limits.slider_soft_margin_m".into(),
            value: l.slider_soft_margin_m,
            limit: format!("the soft stroke must still reach home: {e}"),
        })?;
        X360::new(soft, l.slider_speed_mps).map_err(|e| ConfigError::Invalid {
            field: "limits.slider_speed_mps".into(),
            value: l.slider_speed_mps,
            limit: e.to_string(),
        })
    }

    /// The motor command of the home (neutral) pose on the soft seat:
    /// slider positions (m) and turntable angle (rad).
    pub fn home_command(&self) -> Result<cueing::kinematics::MotorCommand, ConfigError> {
        self.soft_seat()?
            .inverse(&cueing::EulerPose::HOME)
            .map_err(|e| ConfigError::Invalid {
                field: "platform".into(),
                value: f64::NAN,
                limit: format!("home is not reachable: {e}"),
            })
    }

    /// Limits of the three limiter axes `[slider 1, slider 2, turntable]`
    /// (m, m, rad), on the soft stroke.
    pub fn axis_limits(&self) -> [AxisLimits; 3] {
        let p = &self.platform;
        let l = &self.limits;
        let slider = AxisLimits {
            min: p.p_min_m + l.slider_soft_margin_m,
            max: p.p_max_m - l.slider_soft_margin_m,
            v_max: l.slider_speed_mps,
            a_max: l.slider_accel_mps2,
        };
        let turntable = AxisLimits {
            min: (p.turntable_min_deg + l.turntable_soft_margin_deg).to_radians(),
            max: (p.turntable_max_deg - l.turntable_soft_margin_deg).to_radians(),
            v_max: l.turntable_speed_dps.to_radians(),
            a_max: l.turntable_accel_dps2.to_radians(),
        };
        [slider, slider, turntable]
    }

    /// Checks every field; the error names the first bad one and its limit.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let p = &self.platform;
        if !(p.spread_angle_deg > 0.0 && p.spread_angle_deg < 90.0) {
            return Err(invalid(
                "platform.spread_angle_deg",
                p.spread_angle_deg,
                "must lie in (0, 90) degrees",
            ));
        }
        for (field, v) in [
            ("platform.pivot_height_m", p.pivot_height_m),
            ("platform.plate_radius_m", p.plate_radius_m),
            ("platform.link_length_m", p.link_length_m),
            ("platform.p_min_m", p.p_min_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, v, "must be a positive length in m"));
            }
        }
        if !(p.p_min_m < p.p_max_m) {
            return Err(invalid(
                "platform.p_max_m",
                p.p_max_m,
                format!("must be greater than platform.p_min_m = {}", p.p_min_m),
            ));
        }
        if !(p.turntable_min_deg < p.turntable_max_deg) {
            return Err(invalid(
                "platform.turntable_max_deg",
                p.turntable_max_deg,
                format!(
                    "must be greater than platform.turntable_min_deg = {}",
                    p.turntable_min_deg
                ),
            ));
        }
        let l = &self.limits;
        for (field, v) in [
            ("limits.slider_speed_mps", l.slider_speed_mps),
            ("limits.slider_accel_mps2", l.slider_accel_mps2),
            ("limits.turntable_speed_dps", l.turntable_speed_dps),
            ("limits.turntable_accel_dps2", l.turntable_accel_dps2),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(
                    field,
                    v,
                    "must be finite and > 0 (a zero rate limit would freeze the seat)",
                ));
            }
        }
        let half_stroke = 0.5 * (p.p_max_m - p.p_min_m);
        if !(l.slider_soft_margin_m >= 0.0 && l.slider_soft_margin_m < half_stroke) {
            return Err(invalid(
                "limits.slider_soft_margin_m",
                l.slider_soft_margin_m,
                format!("must lie in [0, {half_stroke}) m so the soft limits stay inside the hard stroke"),
            ));
        }
        if !(l.turntable_soft_margin_deg >= 0.0 && l.turntable_soft_margin_deg.is_finite()) {
            return Err(invalid(
                "limits.turntable_soft_margin_deg",
                l.turntable_soft_margin_deg,
                "must be finite and >= 0",
            ));
        }
        let a = &self.axes;
        for (field, v) in [
            ("axes.slider.lead_m_per_rev", a.slider.lead_m_per_rev),
            ("axes.slider.gear_ratio", a.slider.gear_ratio),
            ("axes.slider.counts_per_rev", a.slider.counts_per_rev),
            ("axes.turntable.gear_ratio", a.turntable.gear_ratio),
            ("axes.turntable.counts_per_rev", a.turntable.counts_per_rev),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, v, "must be finite and > 0"));
            }
        }
        if !a.slider.zero_m.is_finite() {
            return Err(invalid(
                "axes.slider.zero_m",
                a.slider.zero_m,
                "must be finite",
            ));
        }
        self.cueing.validate().map_err(|e| ConfigError::Invalid {
            field: "cueing".into(),
            value: f64::NAN,
            limit: e.to_string(),
        })?;
        self.soft_seat()?;
        for (lim, axis) in self
            .axis_limits()
            .iter()
            .zip(["slider 1", "slider 2", "turntable"])
        {
            lim.validate(axis).map_err(|e| ConfigError::Invalid {
                field: "limits".into(),
                value: f64::NAN,
                limit: e.to_string(),
            })?;
        }
        Ok(())
    }
}

/// A motion profile: how one aircraft is cued on this cabinet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionProfile {
    /// The JSBSim model it applies to (e.g. `c172x`).
    pub aircraft: String,
    /// What the profile is for.
    #[serde(default)]
    pub description: String,
    /// The pilot's head height above the pivot, m (sets both
    /// `cueing.head_height_pitch_m` and `cueing.head_height_roll_m`).
    pub head_height_m: Option<f64>,
    /// How the cueing table was obtained (e.g. the `bridge tune` command).
    #[serde(default)]
    pub tuned_by: String,
    /// Cueing settings that override the cabinet's (same fields as the
    /// cabinet's `[cueing]` table).
    #[serde(default)]
    pub cueing: toml::Table,
}

impl MotionProfile {
    /// Reads a profile file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        toml::from_str(&text).map_err(|e| ConfigError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }

    /// The profile of `aircraft` in `dir` (`dir/<aircraft>.toml`), if any.
    pub fn find(dir: &Path, aircraft: &str) -> Result<Option<(Self, PathBuf)>, ConfigError> {
        let path = dir.join(format!("{aircraft}.toml"));
        if !path.is_file() {
            return Ok(None);
        }
        let p = Self::from_file(&path)?;
        Ok(Some((p, path)))
    }

    /// The cabinet with this profile's cueing overrides applied, validated.
    pub fn apply(
        &self,
        cabinet: &CabinetConfig,
        path: &Path,
    ) -> Result<CabinetConfig, ConfigError> {
        let mut base = toml::Table::try_from(cabinet.cueing).expect("cueing params serialise");
        merge(&mut base, &self.cueing);
        let mut cueing: CueingParams =
            toml::Value::Table(base)
                .try_into()
                .map_err(|e: toml::de::Error| ConfigError::Parse {
                    path: path.to_path_buf(),
                    message: format!("[cueing]: {e}"),
                })?;
        if let Some(h) = self.head_height_m {
            if !(h.is_finite() && h > 0.0) {
                return Err(invalid(
                    "head_height_m",
                    h,
                    "must be a positive height in m",
                ));
            }
            cueing.head_height_pitch_m = h;
            cueing.head_height_roll_m = h;
        }
        let mut out = *cabinet;
        out.cueing = cueing;
        out.validate()?;
        Ok(out)
    }
}

/// Overlays `top` on `base`, table by table.
fn merge(base: &mut toml::Table, top: &toml::Table) {
    for (k, v) in top {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => merge(b, t),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips() {
        let d = CabinetConfig::default();
        d.validate().unwrap();
        let text = CabinetConfig::default_toml();
        let back = CabinetConfig::from_toml(&text, Path::new("default.toml")).unwrap();
        assert_eq!(back, d);
    }

    #[test]
    fn partial_file_keeps_defaults() {
        let c = CabinetConfig::from_toml("[limits]\nslider_speed_mps = 0.1\n", Path::new("c.toml"))
            .unwrap();
        assert_eq!(c.limits.slider_speed_mps, 0.1);
        assert_eq!(c.platform, PlatformConfig::default());
    }

    #[test]
    fn bad_values_name_field_and_limit() {
        let cases = [
            ("[platform]\np_min_m = 0.3\n", "platform.p_max_m"),
            (
                "[limits]\nslider_speed_mps = 0.0\n",
                "limits.slider_speed_mps",
            ),
            (
                "[limits]\nslider_soft_margin_m = 0.05\n",
                "limits.slider_soft_margin_m",
            ),
            (
                "[limits]\nslider_soft_margin_m = -0.001\n",
                "limits.slider_soft_margin_m",
            ),
            (
                "[platform]\nspread_angle_deg = 95.0\n",
                "platform.spread_angle_deg",
            ),
            (
                "[axes.slider]\nlead_m_per_rev = 0\n",
                "axes.slider.lead_m_per_rev",
            ),
        ];
        for (text, field) in cases {
            let e = CabinetConfig::from_toml(text, Path::new("c.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(field), "{text:?} -> {e}");
        }
        let e =
            CabinetConfig::from_toml("[limits]\nbogus = 1\n", Path::new("cab.toml")).unwrap_err();
        let e = e.to_string();
        assert!(e.contains("cab.toml") && e.contains("bogus"), "{e}");
    }

    #[test]
    fn counts_follow_the_units() {
        let a = AxesConfig::default();
        // One lead (5 mm) above zero is one motor revolution.
        assert_eq!(a.slider_counts(0.203 + 0.005), 10000);
        // Half a turntable turn is 25 motor revolutions.
        assert_eq!(a.turntable_counts(std::f64::consts::PI), 250_000);
    }

    #[test]
    fn profile_overrides_cueing() {
        let prof: MotionProfile = toml::from_str(
            "aircraft = \"c172x\"\nhead_height_m = 0.8\n[cueing.onset]\ngain = 0.3\n",
        )
        .unwrap();
        let c = prof
            .apply(&CabinetConfig::default(), Path::new("c172x.toml"))
            .unwrap();
        assert_eq!(c.cueing.onset.gain, 0.3);
        assert_eq!(c.cueing.head_height_pitch_m, 0.8);
        assert_eq!(c.cueing.tilt, CabinetConfig::default().cueing.tilt);
        let bad: MotionProfile =
            toml::from_str("aircraft = \"x\"\n[cueing.onset]\ngainz = 0.3\n").unwrap();
        let e = bad
            .apply(&CabinetConfig::default(), Path::new("x.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("gainz") && e.contains("x.toml"), "{e}");
    }
}
