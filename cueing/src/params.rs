//! Motion-cueing parameters: one serde-deserialisable struct with
//! documented units, literature defaults and validation that names the field.
//!
//! Defaults follow the classical washout practice of Reid & Nahon (1985):
//! second-order high-passes with unit damping and break frequencies of a few
//! rad/s for the specific-force onset channel, a low-pass tilt channel
//! rate-limited to the tilt-rate perception threshold (≈ 3°/s, Groen & Bles
//! 2004), and a yaw indifference threshold of 2°/s. The platform numbers
//! (head height 0.9 m, rate and acceleration bounds) are the the design's (docs/design.md) seat; the
//! ROMA weights `K_p`, `K_e` are this project's choice (the dissertation gives
//! no values) and are tuned for the 10 ms period.

use crate::filters::FilterError;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A parameter that failed validation; `field` is its path in
/// [`CueingParams`] (as in the TOML/JSON file).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// The value is out of its allowed range.
    #[error("parameter `{field}` = {value}: {reason}")]
    Invalid {
        /// Dotted path of the field, e.g. `onset.hp_freq_rad_s`.
        field: &'static str,
        /// The offending value (in the field's unit).
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// A filter built from the named fields could not be discretised.
    #[error("filter from `{field}`: {source}")]
    Filter {
        /// Dotted path of the (first) field involved.
        field: &'static str,
        /// The filter's complaint.
        #[source]
        source: FilterError,
    },
}

/// Which cueing chain runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Algorithm {
    /// The classical linear washout alone (its command `b`), still clamped
    /// to the workspace, rate and acceleration bounds for what is sent.
    Clwf,
    /// The full chain of the dissertation's Fig. 8: CLWF, YWF, ROMA, AWF.
    #[default]
    Roma,
    /// The same chain with pitch and roll blended in acceleration space
    /// (docs/design.md §5, [`crate::blend`]): `θ̈ = (θ̈_b + W·â_hp/ℓ)/(1 + W)`
    /// with `θ̈_b` a critically damped pull toward `b`, the next angle clamped
    /// into ROMA's feasible set. A named variant beside `Roma`, never a
    /// substitute for it.
    #[serde(rename = "roma-accel", alias = "roma_accel")]
    RomaAccel,
    /// The causal MPC baseline (docs/design.md §8; it runs in the bridge,
    /// not in this crate's stage): the reference held over the horizon.
    Mpc,
    /// The oracle MPC: it sees the recorded reference over its horizon.
    MpcOracle,
}

/// The onset (high-frequency specific force) channel, shared by x and y.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OnsetParams {
    /// Gain on the high-passed specific force, dimensionless, in (0, 1]
    /// (docs/design.md §5.1: the onset demand must fit the workspace). Default 0.5.
    pub gain: f64,
    /// Natural frequency of the 2nd-order high-pass, rad/s. Default 2.5.
    pub hp_freq_rad_s: f64,
    /// Damping ratio of the 2nd-order high-pass. Default 1.0.
    pub hp_damping: f64,
    /// Break frequency of the cascaded 1st-order washout, rad/s. Default 0.5.
    pub washout_freq_rad_s: f64,
}

impl Default for OnsetParams {
    fn default() -> Self {
        Self {
            gain: 0.5,
            hp_freq_rad_s: 2.5,
            hp_damping: 1.0,
            washout_freq_rad_s: 0.5,
        }
    }
}

/// The tilt-coordination (sustained specific force) channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TiltParams {
    /// Tilt scale `k_s`, dimensionless (tilt = `k_s·â_lp/g` rad). Default 1.0.
    pub ks: f64,
    /// Natural frequency of the 2nd-order low-pass, rad/s. Default 2.5.
    pub lp_freq_rad_s: f64,
    /// Damping ratio of the low-pass. Default 1.0.
    pub lp_damping: f64,
    /// Tilt-rate limit, rad/s (perception threshold). Default 3°/s.
    pub rate_limit_rad_s: f64,
    /// Tilt angular-acceleration limit, rad/s² (docs/design.md §5): the
    /// tilt's own head onset `ℓ·θ̈` then stays below the linear-acceleration
    /// threshold. `None` (the default) means
    /// [`TILT_ONSET_THRESHOLD_MPS2`]` / ℓ` per axis (0.17 m/s² / ℓ_pitch for
    /// pitch, / ℓ_roll for roll: 0.189 rad/s² at 0.9 m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accel_limit_rad_s2: Option<f64>,
}

/// The linear-acceleration perception threshold the tilt's own head onset
/// stays below by default, m/s² (otoliths, x and y).
pub const TILT_ONSET_THRESHOLD_MPS2: f64 = 0.17;

impl TiltParams {
    /// The tilt acceleration limit (rad/s²) for an axis whose head sits
    /// `head_height_m` (m) above the pivot: the configured value, or
    /// [`TILT_ONSET_THRESHOLD_MPS2`]` / head_height_m`.
    pub fn accel_limit_for(&self, head_height_m: f64) -> f64 {
        self.accel_limit_rad_s2
            .unwrap_or(TILT_ONSET_THRESHOLD_MPS2 / head_height_m)
    }
}

impl Default for TiltParams {
    fn default() -> Self {
        Self {
            ks: 1.0,
            lp_freq_rad_s: 2.5,
            lp_damping: 1.0,
            rate_limit_rad_s: 3f64.to_radians(),
            accel_limit_rad_s2: None,
        }
    }
}

/// The angular-rate channel: 2nd-order high-passes on the body rates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RotationParams {
    /// Natural frequency of the pitch and roll rate high-pass, rad/s.
    /// Default 1.0.
    pub pitch_roll_hp_freq_rad_s: f64,
    /// Natural frequency of the yaw rate high-pass, rad/s. Default 0.5.
    pub yaw_hp_freq_rad_s: f64,
    /// Damping ratio of the rate high-passes. Default 1.0.
    pub hp_damping: f64,
}

impl Default for RotationParams {
    fn default() -> Self {
        Self {
            pitch_roll_hp_freq_rad_s: 1.0,
            yaw_hp_freq_rad_s: 0.5,
            hp_damping: 1.0,
        }
    }
}

/// ROMA's weighting `W = K_p·(T_ref/T)²·|â_hp|·exp(−K_e·|θ_k|)` (3.16).
///
/// The onset term moves θ by only `T²·â/ℓ` per step, so the balance between
/// the attitude pull `(θ − b)²` and the onset term scales with `1/T²`: the
/// factor `(T_ref/T)²` keeps a tuning valid at any period. At `T = T_ref` this
/// is exactly the dissertation's `W = K_p·|â_hp|·exp(−K_e·|θ_k|)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RomaParams {
    /// `K_p`, s²/m (W is dimensionless, `â_hp` the scaled onset demand in
    /// m/s²), at the reference period. Default 5000.
    pub kp: f64,
    /// `K_e`, 1/rad. Default 10.
    pub ke: f64,
    /// Reference period `T_ref` for `K_p`, s. Default 0.01.
    pub kp_reference_period_s: f64,
}

impl Default for RomaParams {
    fn default() -> Self {
        Self {
            kp: 5000.0,
            ke: 10.0,
            kp_reference_period_s: 0.01,
        }
    }
}

/// The acceleration-space blend of [`Algorithm::RomaAccel`]
/// (docs/design.md §5): `θ̈ = (θ̈_b + W·â_hp/ℓ)/(1 + W)`, with the pull
/// `θ̈_b = ω_b²·(b − θ_k) − 2ω_b·θ̇_k` and `W = K_p·|â_hp|·exp(−K_e·|θ_k|)`.
///
/// Both terms are accelerations, so `W` needs no period scaling and `K_p`
/// is of order 1 (unlike [`RomaParams::kp`], which weighs an angle-space
/// term of size `T²·â/ℓ`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RomaAccelParams {
    /// `K_p`, s²/m (`â_hp` the scaled onset demand in m/s²). Default 4.
    pub kp: f64,
    /// `K_e`, 1/rad. Default 10.
    pub ke: f64,
    /// Natural frequency `ω_b` of the critically damped pull toward `b`,
    /// rad/s. Default 1.5.
    pub pull_freq_rad_s: f64,
}

impl Default for RomaAccelParams {
    fn default() -> Self {
        Self {
            kp: 4.0,
            ke: 10.0,
            pull_freq_rad_s: 1.5,
        }
    }
}

/// The perceptual rotation washout of the ROMA chain (docs/design.md §5.4,
/// [`crate::perceptual`]): a named option, off by default (the
/// dissertation's high-passed rate channel). When `enabled`, `roma` and
/// `roma-accel` decide the pitch and roll rate channel with a dead band, an
/// excursion budget and a return whose rate is capped below the canal
/// threshold, in place of `rotation.pitch_roll_hp_freq_rad_s`; `clwf` (the
/// classical baseline) keeps its high-pass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptualParams {
    /// Whether the ROMA chain uses it. Default false.
    pub enabled: bool,
    /// Dead band `d` on the pitch and roll Euler rates, rad/s (validated
    /// ≥ 0). Default 0.5°/s.
    pub dead_band_rad_s: f64,
    /// Excursion budget `B`, rad (validated > 0): the outward rendering fades
    /// to nothing at `|θ_att| = B`. Default 2°.
    pub excursion_rad: f64,
    /// Break frequency `ω_r` of the return to neutral, rad/s (validated > 0
    /// and at most `1/period_s`, so the return never crosses home). Default 1.
    pub return_freq_rad_s: f64,
    /// Cap `v_r` on the return rate, rad/s (validated > 0). Default 1.5°/s,
    /// below the canal thresholds (2.04°/s roll, 2.07°/s pitch).
    pub return_rate_rad_s: f64,
}

impl Default for PerceptualParams {
    fn default() -> Self {
        Self {
            enabled: false,
            dead_band_rad_s: 0.5f64.to_radians(),
            excursion_rad: 2f64.to_radians(),
            return_freq_rad_s: 1.0,
            return_rate_rad_s: 1.5f64.to_radians(),
        }
    }
}

/// The tilt return that knows the force is gone (docs/design.md §5.5,
/// [`crate::tilt_return`]): a named option of the ROMA chain, off by
/// default. When `enabled`, `roma` and `roma-accel` let the tilt return
/// toward home faster than `tilt.rate_limit_rad_s` while the tilt it still
/// holds beyond its target renders a force above the otoliths' threshold;
/// `clwf` (the classical baseline) keeps the plain rate limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TiltReturnParams {
    /// Whether the ROMA chain uses it. Default false.
    pub enabled: bool,
    /// Weight `w` of the false force against the felt rotation,
    /// dimensionless (validated ≥ 0; 0 gives the plain rate limit). Default 1:
    /// both normalised by their thresholds, as the perception score weighs them.
    pub force_weight: f64,
    /// Cap on the return rate, rad/s (validated finite and at least
    /// `tilt.rate_limit_rad_s`). Default 10°/s.
    pub max_rate_rad_s: f64,
}

impl Default for TiltReturnParams {
    fn default() -> Self {
        Self {
            enabled: false,
            force_weight: 1.0,
            max_rate_rad_s: 10f64.to_radians(),
        }
    }
}

/// The full tilt (docs/design.md §5.6, [`crate::full_tilt`]): a named
/// option of the ROMA chain, off by default. When `enabled`, `roma` and
/// `roma-accel` tilt by their own scale per axis instead of `tilt.ks`, and
/// tilt out faster than `tilt.rate_limit_rad_s` while the force the tilt does
/// not yet render is above the otoliths' threshold; `clwf` (the classical
/// baseline) keeps `tilt.ks` and the plain rate limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FullTiltParams {
    /// Whether the ROMA chain uses it. Default false.
    pub enabled: bool,
    /// The ROMA chain's pitch tilt scale (tilt = `s·â_x,lp/g` rad),
    /// dimensionless, validated in (0, 1]. Default 1: the whole force.
    pub pitch_scale: f64,
    /// The ROMA chain's roll tilt scale (tilt = `s·â_y,lp/g` rad),
    /// dimensionless, validated in (0, 1]. Default 1.
    pub roll_scale: f64,
    /// Weight `w` of the missing force against the felt rotation,
    /// dimensionless (validated finite and ≥ 0; 0 gives the plain rate limit
    /// tilting out). Default 1, as the perception score weighs them.
    pub force_weight: f64,
    /// Cap on the outward tilt rate, rad/s (validated finite and > 0, and
    /// when enabled at least `tilt.rate_limit_rad_s`). Default 5°/s.
    pub max_rate_rad_s: f64,
    /// Whether the tilt renders the sustained force's change since the
    /// first sample rather than the force itself: the force a flight starts
    /// in is the one the rider's perception starts adapted to (the report's
    /// models start in its steady state), so tilting to it from home is a
    /// cue the aircraft does not give. Only right when the first sample is a
    /// steady state, which a recorded trace need not be (docs/design.md
    /// §5.6). Default false.
    pub from_start: bool,
    /// How far the ROMA chain's tilt may lead the seat's angle outward, both
    /// axes, rad (validated finite and > 0 when set; docs/design.md §5.8).
    /// Where the workspace holds the seat, a tilt beyond it only winds up,
    /// and when the force ends it must come back from there before the seat
    /// moves; with a lead limit it waits within that distance of the seat.
    /// Default none (no limit).
    pub max_lead_rad: Option<f64>,
    /// Gain `k` on the otoliths' memory of the pitch tilt the seat did not
    /// render (docs/design.md §5.8, [`crate::after_effect`]), dimensionless,
    /// validated in [0, 1) (a feedback on the seat's own angle: 1 and above
    /// never decays or grows). `1 − τL/τa` = 0.596 cancels the perceived
    /// after-effect. Default 0 (off).
    pub after_effect_gain: f64,
}

impl Default for FullTiltParams {
    fn default() -> Self {
        Self {
            enabled: false,
            pitch_scale: 1.0,
            roll_scale: 1.0,
            force_weight: 1.0,
            max_rate_rad_s: 5f64.to_radians(),
            from_start: false,
            max_lead_rad: None,
            after_effect_gain: 0.0,
        }
    }
}

/// The yaw follow (docs/design.md §5.7, [`crate::yaw_follow`]): a named
/// option of the ROMA chain, off by default (the dissertation's yaw
/// high-pass and YWF). When `enabled`, `roma` and `roma-accel` turn the
/// turntable with the aircraft's yaw rate 1:1 and bring it home only at a
/// rate that, added to the aircraft's yaw as the canal perceives it, stays
/// under `quiet_rad_s`; `clwf` (the classical baseline) keeps its high-pass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct YawFollowParams {
    /// Whether the ROMA chain uses it. Default false.
    pub enabled: bool,
    /// The level, rad/s, that the aircraft's perceived yaw rate plus the
    /// return's rate stay under (validated > 0). Default 1.2°/s, 0.8 of the
    /// yaw threshold (1.5°/s, Benson et al. 1989).
    pub quiet_rad_s: f64,
    /// Cap `v_r` on the return rate, rad/s (validated > 0 and at most
    /// `quiet_rad_s`). Default 1°/s.
    pub return_rate_rad_s: f64,
    /// Break frequency `ω_r` of the return near home, rad/s (validated > 0
    /// and at most `1/period_s`, so the return never crosses home). Default
    /// 0.1: proportional within `v_r/ω_r` (10°) of home.
    pub return_freq_rad_s: f64,
}

impl Default for YawFollowParams {
    fn default() -> Self {
        Self {
            enabled: false,
            quiet_rad_s: 1.2f64.to_radians(),
            return_rate_rad_s: 1f64.to_radians(),
            return_freq_rad_s: 0.1,
        }
    }
}

/// Bounds the cueing imposes on the commanded cockpit angles beyond the
/// workspace's position intervals.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LimitParams {
    /// Yaw rate bound `ω_z,bound`, rad/s. Default 1.5.
    pub yaw_rate_rad_s: f64,
    /// Pitch and roll rate bound `ω_bound`, rad/s (the smaller of this and the
    /// workspace's `rate_limits` is used). Default 1.0.
    pub pitch_roll_rate_rad_s: f64,
    /// Yaw acceleration bound `α_z,bound`, rad/s² (docs/design.md §5.1). Default 4.0.
    pub yaw_accel_rad_s2: f64,
    /// Pitch and roll acceleration bound `α_bound`, rad/s² (docs/design.md §5.1).
    /// Default 6.0 (≈ 5.4 m/s² at a 0.9 m head height).
    pub pitch_roll_accel_rad_s2: f64,
}

impl Default for LimitParams {
    fn default() -> Self {
        Self {
            yaw_rate_rad_s: 1.5,
            pitch_roll_rate_rad_s: 1.0,
            yaw_accel_rad_s2: 4.0,
            pitch_roll_accel_rad_s2: 6.0,
        }
    }
}

/// Yaw and adaptive washout (3.54–3.58).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WashoutParams {
    /// Yaw indifference threshold `ω_z,indiff`, rad/s: below it the yaw
    /// returns home at this rate. Default 2°/s.
    pub yaw_indifference_rad_s: f64,
    /// Software bounds as a fraction of the workspace interval ends,
    /// dimensionless in (0, 1]: beyond `fraction·hi` (or `fraction·lo`) a
    /// pitch or roll may not move further outward, and the yaw returns home at
    /// the indifference rate. Default 0.9.
    pub software_bound_fraction: f64,
    /// Anti-hunting snap `ε`, rad: a washing-out yaw within ε of home (or
    /// crossing it) is set to 0. Default 1e-4.
    pub snap_epsilon_rad: f64,
}

impl Default for WashoutParams {
    fn default() -> Self {
        Self {
            yaw_indifference_rad_s: 2f64.to_radians(),
            software_bound_fraction: 0.9,
            snap_epsilon_rad: 1e-4,
        }
    }
}

/// Every parameter of the cueing stage.
///
/// ```
/// use cueing::params::{Algorithm, CueingParams};
/// let p: CueingParams = toml::from_str("period_s = 0.001\nalgorithm = \"clwf\"\n[onset]\ngain = 0.3\n").unwrap();
/// assert_eq!(p.algorithm, Algorithm::Clwf);
/// assert_eq!(p.onset.gain, 0.3);
/// assert_eq!(p.tilt, Default::default());
/// p.validate().unwrap();
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CueingParams {
    /// Which chain runs. Default `roma`.
    pub algorithm: Algorithm,
    /// Control period `T`, s. Default 0.01 (the dissertation's cabinet).
    pub period_s: f64,
    /// Pilot's head height above the pivot for pitch, `ℓ_pitch`, m.
    /// Default 0.9.
    pub head_height_pitch_m: f64,
    /// Pilot's head height above the pivot for roll, `ℓ_roll`, m.
    /// Default 0.9.
    pub head_height_roll_m: f64,
    /// Onset channel.
    pub onset: OnsetParams,
    /// Tilt coordination.
    pub tilt: TiltParams,
    /// Angular-rate channel.
    pub rotation: RotationParams,
    /// ROMA weighting.
    pub roma: RomaParams,
    /// The acceleration-space blend of `roma-accel`.
    pub roma_accel: RomaAccelParams,
    /// Rate and acceleration bounds.
    pub limits: LimitParams,
    /// Yaw and adaptive washout.
    pub washout: WashoutParams,
    /// The perceptual rotation washout of the ROMA chain (off by default).
    pub perceptual: PerceptualParams,
    /// The ROMA chain's tilt return that knows the force is gone (off by
    /// default).
    pub tilt_return: TiltReturnParams,
    /// The ROMA chain's full tilt (off by default).
    pub full_tilt: FullTiltParams,
    /// The ROMA chain's yaw follow (off by default).
    pub yaw_follow: YawFollowParams,
}

impl Default for CueingParams {
    fn default() -> Self {
        Self {
            algorithm: Algorithm::Roma,
            period_s: 0.01,
            head_height_pitch_m: 0.9,
            head_height_roll_m: 0.9,
            onset: OnsetParams::default(),
            tilt: TiltParams::default(),
            rotation: RotationParams::default(),
            roma: RomaParams::default(),
            roma_accel: RomaAccelParams::default(),
            limits: LimitParams::default(),
            washout: WashoutParams::default(),
            perceptual: PerceptualParams::default(),
            tilt_return: TiltReturnParams::default(),
            full_tilt: FullTiltParams::default(),
            yaw_follow: YawFollowParams::default(),
        }
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field,
            value: v,
            reason: "must be finite and > 0",
        })
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field,
            value: v,
            reason: "must be finite and >= 0",
        })
    }
}

fn unit_fraction(field: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 && v <= 1.0 {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field,
            value: v,
            reason: "must be in (0, 1]",
        })
    }
}

/// A first-order return's frequency (rad/s), integrated once per step of
/// `period` s: above `1 / period` it would cross home in one step.
fn per_step_return(field: &'static str, freq: f64, period: f64) -> Result<(), ParamError> {
    if freq * period > 1.0 {
        Err(ParamError::Invalid {
            field,
            value: freq,
            reason: "must be at most 1 / period_s",
        })
    } else {
        Ok(())
    }
}

fn nyquist(field: &'static str, omega: f64, period: f64) -> Result<(), ParamError> {
    if omega * period < std::f64::consts::PI * 0.999 {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field,
            value: omega,
            reason: "break frequency must be below Nyquist (pi / period_s)",
        })
    }
}

impl CueingParams {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        let t = self.period_s;
        positive("period_s", t)?;
        if t > 0.1 {
            return Err(ParamError::Invalid {
                field: "period_s",
                value: t,
                reason: "must be at most 0.1 s",
            });
        }
        positive("head_height_pitch_m", self.head_height_pitch_m)?;
        positive("head_height_roll_m", self.head_height_roll_m)?;
        unit_fraction("onset.gain", self.onset.gain)?;
        positive("onset.hp_freq_rad_s", self.onset.hp_freq_rad_s)?;
        nyquist("onset.hp_freq_rad_s", self.onset.hp_freq_rad_s, t)?;
        positive("onset.hp_damping", self.onset.hp_damping)?;
        positive("onset.washout_freq_rad_s", self.onset.washout_freq_rad_s)?;
        nyquist("onset.washout_freq_rad_s", self.onset.washout_freq_rad_s, t)?;
        non_negative("tilt.ks", self.tilt.ks)?;
        positive("tilt.lp_freq_rad_s", self.tilt.lp_freq_rad_s)?;
        nyquist("tilt.lp_freq_rad_s", self.tilt.lp_freq_rad_s, t)?;
        positive("tilt.lp_damping", self.tilt.lp_damping)?;
        positive("tilt.rate_limit_rad_s", self.tilt.rate_limit_rad_s)?;
        if let Some(a) = self.tilt.accel_limit_rad_s2 {
            positive("tilt.accel_limit_rad_s2", a)?;
        }
        positive(
            "rotation.pitch_roll_hp_freq_rad_s",
            self.rotation.pitch_roll_hp_freq_rad_s,
        )?;
        nyquist(
            "rotation.pitch_roll_hp_freq_rad_s",
            self.rotation.pitch_roll_hp_freq_rad_s,
            t,
        )?;
        positive(
            "rotation.yaw_hp_freq_rad_s",
            self.rotation.yaw_hp_freq_rad_s,
        )?;
        nyquist(
            "rotation.yaw_hp_freq_rad_s",
            self.rotation.yaw_hp_freq_rad_s,
            t,
        )?;
        positive("rotation.hp_damping", self.rotation.hp_damping)?;
        non_negative("roma.kp", self.roma.kp)?;
        non_negative("roma.ke", self.roma.ke)?;
        positive(
            "roma.kp_reference_period_s",
            self.roma.kp_reference_period_s,
        )?;
        non_negative("roma_accel.kp", self.roma_accel.kp)?;
        non_negative("roma_accel.ke", self.roma_accel.ke)?;
        positive(
            "roma_accel.pull_freq_rad_s",
            self.roma_accel.pull_freq_rad_s,
        )?;
        nyquist(
            "roma_accel.pull_freq_rad_s",
            self.roma_accel.pull_freq_rad_s,
            t,
        )?;
        positive("limits.yaw_rate_rad_s", self.limits.yaw_rate_rad_s)?;
        positive(
            "limits.pitch_roll_rate_rad_s",
            self.limits.pitch_roll_rate_rad_s,
        )?;
        positive("limits.yaw_accel_rad_s2", self.limits.yaw_accel_rad_s2)?;
        positive(
            "limits.pitch_roll_accel_rad_s2",
            self.limits.pitch_roll_accel_rad_s2,
        )?;
        positive(
            "washout.yaw_indifference_rad_s",
            self.washout.yaw_indifference_rad_s,
        )?;
        if self.washout.yaw_indifference_rad_s > self.limits.yaw_rate_rad_s {
            return Err(ParamError::Invalid {
                field: "washout.yaw_indifference_rad_s",
                value: self.washout.yaw_indifference_rad_s,
                reason: "must not exceed limits.yaw_rate_rad_s",
            });
        }
        unit_fraction(
            "washout.software_bound_fraction",
            self.washout.software_bound_fraction,
        )?;
        non_negative("washout.snap_epsilon_rad", self.washout.snap_epsilon_rad)?;
        let pw = &self.perceptual;
        non_negative("perceptual.dead_band_rad_s", pw.dead_band_rad_s)?;
        positive("perceptual.excursion_rad", pw.excursion_rad)?;
        positive("perceptual.return_freq_rad_s", pw.return_freq_rad_s)?;
        per_step_return("perceptual.return_freq_rad_s", pw.return_freq_rad_s, t)?;
        positive("perceptual.return_rate_rad_s", pw.return_rate_rad_s)?;
        let tr = &self.tilt_return;
        non_negative("tilt_return.force_weight", tr.force_weight)?;
        if !(tr.max_rate_rad_s.is_finite() && tr.max_rate_rad_s >= self.tilt.rate_limit_rad_s) {
            return Err(ParamError::Invalid {
                field: "tilt_return.max_rate_rad_s",
                value: tr.max_rate_rad_s,
                reason: "must be finite and at least tilt.rate_limit_rad_s",
            });
        }
        let ft = &self.full_tilt;
        unit_fraction("full_tilt.pitch_scale", ft.pitch_scale)?;
        unit_fraction("full_tilt.roll_scale", ft.roll_scale)?;
        non_negative("full_tilt.force_weight", ft.force_weight)?;
        positive("full_tilt.max_rate_rad_s", ft.max_rate_rad_s)?;
        if !(0.0..1.0).contains(&ft.after_effect_gain) {
            return Err(ParamError::Invalid {
                field: "full_tilt.after_effect_gain",
                value: ft.after_effect_gain,
                reason: "must be in [0, 1)",
            });
        }
        if let Some(c) = ft.max_lead_rad {
            positive("full_tilt.max_lead_rad", c)?;
        }
        if ft.enabled && ft.max_rate_rad_s < self.tilt.rate_limit_rad_s {
            return Err(ParamError::Invalid {
                field: "full_tilt.max_rate_rad_s",
                value: ft.max_rate_rad_s,
                reason: "must be at least tilt.rate_limit_rad_s when enabled",
            });
        }
        let yf = &self.yaw_follow;
        positive("yaw_follow.quiet_rad_s", yf.quiet_rad_s)?;
        positive("yaw_follow.return_rate_rad_s", yf.return_rate_rad_s)?;
        if yf.return_rate_rad_s > yf.quiet_rad_s {
            return Err(ParamError::Invalid {
                field: "yaw_follow.return_rate_rad_s",
                value: yf.return_rate_rad_s,
                reason: "must be at most yaw_follow.quiet_rad_s",
            });
        }
        positive("yaw_follow.return_freq_rad_s", yf.return_freq_rad_s)?;
        per_step_return("yaw_follow.return_freq_rad_s", yf.return_freq_rad_s, t)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate() {
        CueingParams::default().validate().unwrap();
    }

    #[test]
    fn error_names_the_field() {
        let mut p = CueingParams::default();
        p.tilt.rate_limit_rad_s = -1.0;
        let e = p.validate().unwrap_err();
        assert!(e.to_string().contains("tilt.rate_limit_rad_s"), "{e}");
        let mut p = CueingParams::default();
        p.onset.hp_freq_rad_s = 1000.0;
        let e = p.validate().unwrap_err();
        assert!(e.to_string().contains("onset.hp_freq_rad_s"), "{e}");
        let mut p = CueingParams::default();
        p.onset.gain = 1.5;
        assert!(p.validate().unwrap_err().to_string().contains("onset.gain"));
    }

    #[test]
    fn unknown_field_rejected() {
        let r: Result<CueingParams, _> = toml::from_str("period = 0.01");
        assert!(r.is_err());
    }
}
