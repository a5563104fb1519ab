//! Tuning a motion profile's cueing parameters with the project's GA
//! (docs/design.md §5, "the tuning method").
//!
//! The dissertation gives no filter break frequencies, weights or onset
//! gain, and the onset term only helps when they fit the workspace. [`tune`]
//! searches them with [`cueing::design::minimise_ga_batch`] on the
//! **training** flights of `scripts/flights.toml` ([`read_manifest`]) and
//! scores the result, and the start, on the **held-out** flights, which the
//! search never sees. Candidates of a generation are scored in parallel
//! (rayon); each candidate's score is computed by one thread in a fixed
//! order, so a run gives the same bits whatever the number of threads.
//!
//! What is tuned ([`tuned_params`]): the onset channel (gain, high-pass and
//! washout break frequencies), the tilt scale and its low-pass break
//! frequency, the rotation channel's high-pass break frequencies (yaw's
//! down to 0.01 rad/s, on log10), the yaw washout's return rate (at most the
//! default 2°/s), the perceptual rotation washout's dead band, excursion
//! budget, return frequency and return rate (at most the canal threshold;
//! docs/design.md §5.4), the pitch/roll acceleration
//! bound — which may only **tighten** ([`apply`] caps it at the start's
//! value; `bridge tune` starts from the profile's, the head-onset bound
//! `ℓ·α` its riders have) — and `roma`'s weights `K_p`, `K_e`; for
//! `roma-accel`, its own `K_p`, `K_e` and pull frequency on top of the
//! shared values the profile has (tuned with `roma`), so one profile serves
//! both algorithms. No other limit
//! is among them, the tilt's rate and acceleration limits (perception
//! thresholds) included, and every candidate runs through the same limiter.
//!
//! # Objective
//!
//! Each flight is flown by the candidate and scored by the report's own code
//! ([`crate::report::flight_score`], docs/design.md §7, via
//! [`flight_metrics`]): per segment (the whole flight when the script numbers
//! none), the seat's combined perceived score `P_seat` and the still seat's
//! `P_still` (the aircraft's motion perceived against a seat that never
//! moves). Over every segment with `P_still > 0` of every flight,
//!
//! ```text
//! cost = mean(P_seat / P_still)
//!      + above_still_weight · mean(max(0, P_seat / P_still − 1))
//!      + clwf_weight        · mean(max(0, P_seat / P_clwf − 0.7))
//!      + onset_weight       · mean over flights and x, y of max(0, E_seat / E_clwf − 1)
//!      + false_cue_weight   · max(0, false-cue fraction − still seat's − false_cue_allowance)
//!      + head_bound_weight  · fraction of ticks whose sent head onset is above the bound
//!      + limiter_weight     · fraction of ticks on which the last limiter acted
//! ```
//!
//! A ratio of 1 is the still seat; below 1 the seat is better than not
//! moving. CLWF flies beside the candidate (with the candidate's shared
//! values): `P_clwf` is its perceived score, and `E` the seed's whole-flight
//! onset error against the scaled demand (docs/design.md §6), so the
//! perception gain is not bought with the onset metric. The false-cue fraction is the report's (the share of ticks on
//! which the seat's perceived signal is above threshold on some channel
//! while the aircraft's is below it, or both are above with opposite signs),
//! over all ticks of all flights, less the still seat's on the same ticks
//! (the floor no rotation seat can lower: mostly `f_z` while the aircraft is
//! near 0 g, which a seat that cannot heave always misses); up to
//! `false_cue_allowance` (1 %) of ticks above that floor costs nothing. The head-bound and limiter counts are the report's too.

use crate::config::CabinetConfig;
use crate::fdm::VehicleSample;
use crate::pipeline::CueingRun;
use crate::report::{flight_score, ReportBuilder};
use crate::script::ScriptInfo;
use crate::tick::algorithm_name;
use cueing::design::{minimise_ga_batch, GaConfig, GaError, Generation};
use cueing::{Algorithm, CueingParams};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a tuning cannot start.
#[derive(Debug, Error)]
pub enum TuneError {
    /// The manifest could not be read.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The manifest is not valid.
    #[error("{path}: {message}")]
    Manifest {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The algorithm has no tuned parameters.
    #[error("algorithm {0:?} cannot be tuned (roma and roma-accel can)")]
    Algorithm(Algorithm),
    /// The GA refused its settings.
    #[error(transparent)]
    Ga(#[from] GaError),
}

/// Which set a flight belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FlightSet {
    /// Tuned on.
    Train,
    /// Only reported on.
    Heldout,
}

/// One entry of `scripts/flights.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlightEntry {
    /// The script: a path relative to the repository root, or
    /// `jsbsim:PATH` inside JSBSim's data root.
    pub script: String,
    /// The aircraft it flies.
    pub aircraft: String,
    /// Train or held-out.
    pub set: FlightSet,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    flight: Vec<FlightEntry>,
}

/// Reads a flights manifest (`[[flight]]` tables of script, aircraft, set).
pub fn read_manifest(path: &Path) -> Result<Vec<FlightEntry>, TuneError> {
    let text = std::fs::read_to_string(path).map_err(|source| TuneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_manifest(&text, path)
}

/// Parses a flights manifest's text (`path` for messages).
pub fn parse_manifest(text: &str, path: &Path) -> Result<Vec<FlightEntry>, TuneError> {
    let m: Manifest = toml::from_str(text).map_err(|e| TuneError::Manifest {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(m.flight)
}

/// The file a manifest's script names: `jsbsim:REL` is `REL` inside
/// `jsbsim_root`; anything else is relative to `repo_root`.
pub fn resolve_script(script: &str, repo_root: &Path, jsbsim_root: &Path) -> PathBuf {
    match script.strip_prefix("jsbsim:") {
        Some(rel) => jsbsim_root.join(rel),
        None => repo_root.join(script),
    }
}

/// One tunable cueing parameter and its search range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TunedParam {
    /// The dotted name in the `[cueing]` table (e.g. `onset.gain`).
    pub name: &'static str,
    /// Lower end of the search, in the parameter's unit (log10 of it when
    /// `log` is set).
    pub lo: f64,
    /// Upper end of the search, same unit as `lo`.
    pub hi: f64,
    /// The search runs on log10 of the value.
    pub log: bool,
}

const fn param(name: &'static str, lo: f64, hi: f64, log: bool) -> TunedParam {
    TunedParam { name, lo, hi, log }
}

/// `roma`'s parameters: the onset, tilt and rotation channels, the yaw
/// return rate, the acceleration bound, ROMA's weights, and the perceptual
/// rotation washout (docs/design.md §5.4; it acts only where the profile
/// sets `perceptual.enabled`).
const ROMA: [TunedParam; 15] = [
    param("onset.gain", 0.05, 1.0, false),
    param("onset.hp_freq_rad_s", 0.5, 6.0, false),
    param("onset.washout_freq_rad_s", 0.05, 2.0, false),
    param("tilt.ks", 0.0, 1.0, false),
    param("rotation.pitch_roll_hp_freq_rad_s", 0.2, 8.0, false),
    // Down to 0.01 rad/s: on an unlimited turntable the yaw need hardly wash out.
    param("rotation.yaw_hp_freq_rad_s", -2.0, 0.5, true),
    // 0.1°/s to 2°/s: at most the default (the yaw canal threshold is 1.5°/s).
    param("washout.yaw_indifference_rad_s", 0.002, 0.035, false),
    param("limits.pitch_roll_accel_rad_s2", 0.2, 6.0, false),
    param("roma.kp", 0.0, 5.0, true),
    param("roma.ke", 0.0, 30.0, false),
    // The perceptual washout: its return rate at most the canal threshold
    // (2.04°/s roll, 2.07°/s pitch), so going back is not felt.
    param("perceptual.dead_band_rad_s", 0.0, 0.035, false),
    param("perceptual.excursion_rad", 0.002, 0.1, false),
    param("perceptual.return_freq_rad_s", 0.1, 5.0, false),
    param("perceptual.return_rate_rad_s", 0.005, 0.035, false),
    // How fast the tilt follows a sustained force (its rate and acceleration
    // limits, perception thresholds, are not tuned).
    param("tilt.lp_freq_rad_s", 0.5, 8.0, false),
];

/// `roma-accel`'s parameters: its own only; the shared ones are the
/// profile's (tuned with `roma`), so one profile serves both.
const ROMA_ACCEL: [TunedParam; 3] = [
    param("roma_accel.kp", -1.0, 2.0, true),
    param("roma_accel.ke", 0.0, 30.0, false),
    param("roma_accel.pull_freq_rad_s", 0.2, 4.0, false),
];

/// The parameters [`tune`] searches for `algorithm`, with their ranges, or
/// `None` for an algorithm that is not tuned.
pub fn tuned_params(algorithm: Algorithm) -> Option<&'static [TunedParam]> {
    match algorithm {
        Algorithm::Roma => Some(&ROMA),
        Algorithm::RomaAccel => Some(&ROMA_ACCEL),
        _ => None,
    }
}

/// Sets the parameters `tuned` of `p` from a GA vector (search units).
///
/// With `perceptual.enabled` the pitch/roll rate high-pass is left as it
/// is: ROMA does not use it then, and only the CLWF beside it would move.
///
/// The acceleration bound may only tighten: it is capped at the value `p`
/// had (the cabinet's), so tuning never relaxes a limit.
pub fn apply(p: &mut CueingParams, tuned: &[TunedParam], x: &[f64]) {
    for (t, v) in tuned.iter().zip(x) {
        let v = if t.log { 10f64.powf(*v) } else { *v };
        match t.name {
            "onset.gain" => p.onset.gain = v,
            "onset.hp_freq_rad_s" => p.onset.hp_freq_rad_s = v,
            "onset.washout_freq_rad_s" => p.onset.washout_freq_rad_s = v,
            "tilt.ks" => p.tilt.ks = v,
            "tilt.lp_freq_rad_s" => p.tilt.lp_freq_rad_s = v,
            // Under the perceptual washout ROMA does not use this high-pass,
            // only CLWF does: tuning it would only move the CLWF the cost
            // compares against, so the start's value stays.
            "rotation.pitch_roll_hp_freq_rad_s" if p.perceptual.enabled => {}
            "rotation.pitch_roll_hp_freq_rad_s" => p.rotation.pitch_roll_hp_freq_rad_s = v,
            "rotation.yaw_hp_freq_rad_s" => p.rotation.yaw_hp_freq_rad_s = v,
            "washout.yaw_indifference_rad_s" => p.washout.yaw_indifference_rad_s = v,
            "roma.kp" => p.roma.kp = v,
            "roma.ke" => p.roma.ke = v,
            "roma_accel.kp" => p.roma_accel.kp = v,
            "roma_accel.ke" => p.roma_accel.ke = v,
            "roma_accel.pull_freq_rad_s" => p.roma_accel.pull_freq_rad_s = v,
            "perceptual.dead_band_rad_s" => p.perceptual.dead_band_rad_s = v,
            "perceptual.excursion_rad" => p.perceptual.excursion_rad = v,
            "perceptual.return_freq_rad_s" => p.perceptual.return_freq_rad_s = v,
            "perceptual.return_rate_rad_s" => p.perceptual.return_rate_rad_s = v,
            "limits.pitch_roll_accel_rad_s2" => {
                p.limits.pitch_roll_accel_rad_s2 = v.min(p.limits.pitch_roll_accel_rad_s2)
            }
            other => unreachable!("no such tuned parameter {other}"),
        }
    }
}

/// The values (in their units) of the parameters `tuned` in `p`, as
/// `(name, value)`.
pub fn values(p: &CueingParams, tuned: &[TunedParam]) -> Vec<(&'static str, f64)> {
    tuned
        .iter()
        .map(|t| {
            let v = match t.name {
                "onset.gain" => p.onset.gain,
                "onset.hp_freq_rad_s" => p.onset.hp_freq_rad_s,
                "onset.washout_freq_rad_s" => p.onset.washout_freq_rad_s,
                "tilt.ks" => p.tilt.ks,
                "tilt.lp_freq_rad_s" => p.tilt.lp_freq_rad_s,
                "rotation.pitch_roll_hp_freq_rad_s" => p.rotation.pitch_roll_hp_freq_rad_s,
                "rotation.yaw_hp_freq_rad_s" => p.rotation.yaw_hp_freq_rad_s,
                "washout.yaw_indifference_rad_s" => p.washout.yaw_indifference_rad_s,
                "roma.kp" => p.roma.kp,
                "roma.ke" => p.roma.ke,
                "roma_accel.kp" => p.roma_accel.kp,
                "roma_accel.ke" => p.roma_accel.ke,
                "roma_accel.pull_freq_rad_s" => p.roma_accel.pull_freq_rad_s,
                "perceptual.dead_band_rad_s" => p.perceptual.dead_band_rad_s,
                "perceptual.excursion_rad" => p.perceptual.excursion_rad,
                "perceptual.return_freq_rad_s" => p.perceptual.return_freq_rad_s,
                "perceptual.return_rate_rad_s" => p.perceptual.return_rate_rad_s,
                "limits.pitch_roll_accel_rad_s2" => p.limits.pitch_roll_accel_rad_s2,
                other => unreachable!("no such tuned parameter {other}"),
            };
            (t.name, v)
        })
        .collect()
}

/// The weights of the objective (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Objective {
    /// Weight of the mean excess of a segment's perceived-score ratio over
    /// the still seat's, dimensionless. Default 1.
    pub above_still_weight: f64,
    /// The target ratio of the seat's perceived score to CLWF's, per
    /// segment, dimensionless. Default 0.7.
    pub clwf_ratio_target: f64,
    /// Weight of the mean excess of that ratio over its target,
    /// dimensionless. Default 0.5.
    pub clwf_weight: f64,
    /// Weight of the mean excess (over flights and the x, y axes) of the
    /// seat's whole-flight onset error over CLWF's, as a ratio above 1
    /// (the seed's onset metric, docs/design.md §6), dimensionless.
    /// Default 20.
    pub onset_weight: f64,
    /// Weight of the false-cue fraction above the allowance,
    /// dimensionless. Default 20.
    pub false_cue_weight: f64,
    /// Fraction of ticks with a perception false cue that costs nothing,
    /// dimensionless. Default 0.01 (the target).
    pub false_cue_allowance: f64,
    /// Weight of the fraction of ticks whose sent head onset is above the
    /// bound, dimensionless. Default 50.
    pub head_bound_weight: f64,
    /// Weight of the fraction of ticks on which the last limiter acted,
    /// dimensionless. Default 50.
    pub limiter_weight: f64,
}

impl Default for Objective {
    fn default() -> Self {
        Self {
            above_still_weight: 1.0,
            clwf_ratio_target: 0.7,
            clwf_weight: 0.5,
            onset_weight: 20.0,
            false_cue_weight: 20.0,
            false_cue_allowance: 0.01,
            head_bound_weight: 50.0,
            limiter_weight: 50.0,
        }
    }
}

/// One recorded flight for tuning.
#[derive(Debug, Clone)]
pub struct TuneFlight {
    /// A name for messages (the script).
    pub name: String,
    /// The script's header (segment names for the report).
    pub script: ScriptInfo,
    /// The JSBSim samples, one per step.
    pub samples: Vec<VehicleSample>,
}

/// What the objective needs from one flight flown by one seat: the
/// report's own scores ([`crate::report::flight_score`]) of the seat and of
/// the still seat.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightMetrics {
    /// Per segment `(seat's perceived score, still seat's, CLWF's)`,
    /// dimensionless; the whole flight's when the script numbers no segment.
    pub ratios: Vec<(f64, f64, f64)>,
    /// Whole-flight onset RMS error against the scaled demand, x and y, of
    /// the seat over CLWF's on the same flight (dimensionless).
    pub onset_vs_clwf: [f64; 2],
    /// Fraction of the flight's ticks with a perception false cue on any
    /// channel.
    pub false_cue_fraction: f64,
    /// The same fraction for the still seat (the floor no rotation seat
    /// can lower: mostly `f_z` when the aircraft is near 0 g).
    pub still_false_cue_fraction: f64,
    /// Ticks whose sent head onset exceeds the bound.
    pub head_bound_ticks: u64,
    /// Ticks on which the last limiter acted.
    pub limited_ticks: u64,
    /// Control ticks flown.
    pub ticks: u64,
}

/// Flies `f` with `params` on `cabinet` (under `params.algorithm`) and
/// scores it with the report's code (docs/design.md §6, §7); `None` when the
/// controller refuses the parameters or the report has no such seat.
pub fn flight_metrics(
    cabinet: &CabinetConfig,
    params: &CueingParams,
    f: &TuneFlight,
) -> Option<FlightMetrics> {
    let mut cab = *cabinet;
    cab.cueing = *params;
    let mut run = CueingRun::new(&cab, &[params.algorithm, Algorithm::Clwf]).ok()?;
    let mut b = ReportBuilder::new(&cab);
    let mut ticks = 0u64;
    for s in &f.samples {
        run.push(s, |r| {
            ticks += (r.algorithm == params.algorithm) as u64;
            b.push(&r);
        });
    }
    let report = b.finish(&f.script);
    let seat = flight_score(&report, algorithm_name(params.algorithm))?;
    let still = flight_score(&report, "still")?;
    let clwf = flight_score(&report, algorithm_name(Algorithm::Clwf))?;
    let ratios = if seat.segment_scores.is_empty() {
        vec![(
            seat.perceived_score,
            still.perceived_score,
            clwf.perceived_score,
        )]
    } else {
        let find = |f: &crate::report::FlightScore, k: u32| {
            f.segment_scores.iter().find(|s| s.0 == k).map(|s| s.1)
        };
        seat.segment_scores
            .iter()
            .filter_map(|(k, v)| Some((*v, find(&still, *k)?, find(&clwf, *k)?)))
            .collect()
    };
    let (o, oc) = (
        seat.onset_rms_error_demand_mps2,
        clwf.onset_rms_error_demand_mps2,
    );
    let rel = |a: f64, b: f64| if b > 0.0 { a / b } else { 1.0 };
    Some(FlightMetrics {
        ratios,
        onset_vs_clwf: [rel(o.x, oc.x), rel(o.y, oc.y)],
        false_cue_fraction: seat.false_cue_fraction,
        still_false_cue_fraction: still.false_cue_fraction,
        head_bound_ticks: seat.head_bound_ticks,
        limited_ticks: seat.limited_ticks,
        ticks,
    })
}

/// The score of one parameter set on a set of flights.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Score {
    /// The cost (see the module docs); infinite for invalid parameters.
    pub cost: f64,
    /// Mean over the scored segments of the seat's perceived score over the
    /// still seat's (1 = the still seat).
    pub mean_ratio: f64,
    /// The largest such ratio.
    pub worst_ratio: f64,
    /// The largest ratio of the seat's perceived score to CLWF's over the
    /// segments.
    pub worst_clwf_ratio: f64,
    /// Segments whose ratio to CLWF is above the target (0.7).
    pub segments_above_clwf_target: usize,
    /// Flights on which the seat's whole-flight onset error is above
    /// CLWF's on x or y.
    pub onset_worse_than_clwf: usize,
    /// Segments scored (still seat's perceived score above 0).
    pub segments: usize,
    /// Segments whose ratio is above 1 (the seat worse than a still one).
    pub segments_above_still: usize,
    /// Fraction of all ticks with a perception false cue.
    pub false_cue_fraction: f64,
    /// The still seat's fraction on the same ticks (the floor the cost
    /// does not charge).
    pub still_false_cue_fraction: f64,
    /// Fraction of all ticks whose sent head onset is above the bound.
    pub head_bound_fraction: f64,
    /// Fraction of all ticks on which the last limiter acted.
    pub limited_fraction: f64,
}

impl Score {
    fn invalid() -> Self {
        Self {
            cost: f64::INFINITY,
            mean_ratio: f64::NAN,
            worst_ratio: f64::NAN,
            worst_clwf_ratio: f64::NAN,
            segments_above_clwf_target: 0,
            onset_worse_than_clwf: 0,
            segments: 0,
            segments_above_still: 0,
            false_cue_fraction: f64::NAN,
            still_false_cue_fraction: f64::NAN,
            head_bound_fraction: f64::NAN,
            limited_fraction: f64::NAN,
        }
    }
}

/// Scores a parameter set on the flights (see the module docs).
pub fn score(
    cabinet: &CabinetConfig,
    params: &CueingParams,
    flights: &[TuneFlight],
    obj: &Objective,
) -> Score {
    if params.validate().is_err() {
        return Score::invalid();
    }
    let (mut ratios, mut fc, mut fc_still, mut hb, mut lim, mut n) =
        (Vec::new(), 0.0, 0.0, 0, 0, 0);
    let (mut vs_clwf, mut onset_excess, mut onset_worse) = (Vec::new(), 0.0, 0);
    for f in flights {
        let Some(m) = flight_metrics(cabinet, params, f) else {
            return Score::invalid();
        };
        for &(seat, still, clwf) in &m.ratios {
            if still > 0.0 {
                ratios.push(seat / still);
            }
            if clwf > 0.0 {
                vs_clwf.push(seat / clwf);
            }
        }
        onset_worse += m.onset_vs_clwf.iter().any(|r| *r > 1.0) as usize;
        onset_excess += m
            .onset_vs_clwf
            .iter()
            .map(|r| (r - 1.0).max(0.0))
            .sum::<f64>()
            / 2.0;
        fc += m.false_cue_fraction * m.ticks as f64;
        fc_still += m.still_false_cue_fraction * m.ticks as f64;
        hb += m.head_bound_ticks;
        lim += m.limited_ticks;
        n += m.ticks;
    }
    let frac = |k: f64| if n > 0 { k / n as f64 } else { 0.0 };
    let k = ratios.len().max(1) as f64;
    let mean = ratios.iter().sum::<f64>() / k;
    let excess = ratios.iter().map(|r| (r - 1.0).max(0.0)).sum::<f64>() / k;
    let (fcf, hbf, limf) = (frac(fc), frac(hb as f64), frac(lim as f64));
    let fcs = frac(fc_still);
    let kc = vs_clwf.len().max(1) as f64;
    let clwf_excess = vs_clwf
        .iter()
        .map(|r| (r - obj.clwf_ratio_target).max(0.0))
        .sum::<f64>()
        / kc;
    let onset_excess = onset_excess / flights.len().max(1) as f64;
    let cost = mean
        + obj.above_still_weight * excess
        + obj.clwf_weight * clwf_excess
        + obj.onset_weight * onset_excess
        + obj.false_cue_weight * (fcf - fcs - obj.false_cue_allowance).max(0.0)
        + obj.head_bound_weight * hbf
        + obj.limiter_weight * limf;
    Score {
        cost: if cost.is_nan() { f64::INFINITY } else { cost },
        mean_ratio: mean,
        worst_ratio: ratios.iter().copied().fold(0.0, f64::max),
        worst_clwf_ratio: vs_clwf.iter().copied().fold(0.0, f64::max),
        segments_above_clwf_target: vs_clwf
            .iter()
            .filter(|r| **r > obj.clwf_ratio_target)
            .count(),
        onset_worse_than_clwf: onset_worse,
        segments: ratios.len(),
        segments_above_still: ratios.iter().filter(|r| **r > 1.0).count(),
        false_cue_fraction: fcf,
        still_false_cue_fraction: fcs,
        head_bound_fraction: hbf,
        limited_fraction: limf,
    }
}

/// The outcome of [`tune`].
#[derive(Debug, Clone, Serialize)]
pub struct TuneResult {
    /// The cueing parameters found (the start's with the tuned ones set),
    /// or the start's when the search found nothing better on the training
    /// set.
    pub params: CueingParams,
    /// Whether `params` are the GA's (`false`: the start was kept).
    pub improved: bool,
    /// The GA's best parameters, kept or not.
    pub best: CueingParams,
    /// `params` scored on the training flights.
    pub train: Score,
    /// `params` scored on the held-out flights.
    pub heldout: Score,
    /// The start scored on the training flights.
    pub start_train: Score,
    /// The start scored on the held-out flights.
    pub start_heldout: Score,
    /// Best-so-far per generation.
    pub history: Vec<Generation>,
    /// Cost evaluations made.
    pub evaluations: usize,
}

/// Tunes [`tuned_params`]`(start.algorithm)` on the `train` flights from
/// `start` (the cabinet's `cueing` is replaced by the candidates), scores
/// both on `heldout`. Candidates are scored in parallel on the current
/// rayon pool; `on_evaluation` is called after each (from any thread),
/// `on_generation` after each generation.
#[allow(clippy::too_many_arguments)]
pub fn tune(
    cabinet: &CabinetConfig,
    start: &CueingParams,
    train: &[TuneFlight],
    heldout: &[TuneFlight],
    obj: &Objective,
    ga: &GaConfig,
    on_evaluation: &(dyn Fn() + Sync),
    on_generation: impl FnMut(&Generation),
) -> Result<TuneResult, TuneError> {
    let tuned = tuned_params(start.algorithm).ok_or(TuneError::Algorithm(start.algorithm))?;
    let start_train = score(cabinet, start, train, obj);
    let bounds: Vec<(f64, f64)> = tuned.iter().map(|t| (t.lo, t.hi)).collect();
    let candidate = |x: &[f64]| {
        let mut p = *start;
        apply(&mut p, tuned, x);
        p
    };
    let ga_result = minimise_ga_batch(
        |xs| {
            xs.par_iter()
                .map(|x| {
                    let c = score(cabinet, &candidate(x), train, obj).cost;
                    on_evaluation();
                    c
                })
                .collect()
        },
        &bounds,
        ga,
        on_generation,
    )?;
    let best = candidate(&ga_result.best_x);
    let best_train = score(cabinet, &best, train, obj);
    let improved = best_train.cost < start_train.cost;
    let (params, train_score) = if improved {
        (best, best_train)
    } else {
        (*start, start_train)
    };
    Ok(TuneResult {
        params,
        improved,
        best,
        train: train_score,
        heldout: score(cabinet, &params, heldout, obj),
        start_train,
        start_heldout: score(cabinet, start, heldout, obj),
        history: ga_result.history,
        evaluations: ga_result.evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn synthetic_flight(amp: f64) -> TuneFlight {
        // A forward surge pulse and a lateral pulse at 120 Hz, segments 1-2.
        let samples = (0..1800)
            .map(|j| {
                let t = (j + 1) as f64 / 120.0;
                let pulse = |t0: f64| if t > t0 && t < t0 + 1.0 { amp } else { 0.0 };
                VehicleSample {
                    t_s: t,
                    specific_force_body: [pulse(2.0), pulse(9.0), -9.80665],
                    body_rates: [0.0, 0.1 * pulse(4.0), 0.0],
                    segment: if t < 7.0 { 1 } else { 2 },
                    ..Default::default()
                }
            })
            .collect();
        TuneFlight {
            name: format!("synthetic {amp}"),
            script: ScriptInfo {
                name: "synthetic".into(),
                aircraft: "test".into(),
                initialize: String::new(),
                start_s: 0.0,
                end_s: 15.0,
                dt_s: None,
                segments: vec!["before".into(), "surge".into(), "sway".into()],
            },
            samples,
        }
    }

    #[test]
    fn apply_and_values_agree() {
        let mut p = CueingParams::default();
        let x = [
            0.4, 2.0, 0.3, 0.5, 1.5, -1.0, 0.02, 9.0, 3.0, 5.0, 0.01, 0.03, 2.0, 0.02, 4.0,
        ];
        apply(&mut p, &ROMA, &x);
        let v = values(&p, &ROMA);
        assert_eq!(v[0], ("onset.gain", 0.4));
        assert!(
            (v[5].1 - 0.1).abs() < 1e-12,
            "yaw high-pass searched on log10"
        );
        assert_eq!(v[10], ("perceptual.dead_band_rad_s", 0.01));
        assert_eq!(v[11], ("perceptual.excursion_rad", 0.03));
        assert_eq!(v[12], ("perceptual.return_freq_rad_s", 2.0));
        assert_eq!(v[13], ("perceptual.return_rate_rad_s", 0.02));
        assert_eq!(v[14], ("tilt.lp_freq_rad_s", 4.0));
        assert_eq!(v[3], ("tilt.ks", 0.5));
        assert_eq!(v[4], ("rotation.pitch_roll_hp_freq_rad_s", 1.5));
        assert_eq!(v[6], ("washout.yaw_indifference_rad_s", 0.02));
        // 9 rad/s² would relax the default 6: capped.
        assert_eq!(
            v[7].1,
            CueingParams::default().limits.pitch_roll_accel_rad_s2
        );
        assert!((v[8].1 - 1000.0).abs() < 1e-9, "kp searched on log10");
        assert_eq!(v[9], ("roma.ke", 5.0));
        let mut q = CueingParams::default();
        let mut y = x;
        y[7] = 1.0;
        apply(&mut q, &ROMA, &y);
        assert_eq!(
            q.limits.pitch_roll_accel_rad_s2, 1.0,
            "a tighter bound is taken"
        );
        apply(&mut q, &ROMA_ACCEL, &[0.0, 5.0, 2.5]);
        let v = values(&q, &ROMA_ACCEL);
        assert!((v[0].1 - 1.0).abs() < 1e-12);
        assert_eq!(v[2], ("roma_accel.pull_freq_rad_s", 2.5));
        assert!(tuned_params(Algorithm::Clwf).is_none());
    }

    #[test]
    fn manifest_parses_and_resolves() {
        let text = r#"
            [[flight]]
            script = "scripts/c172x_turns.xml"
            aircraft = "c172x"
            set = "train"
            [[flight]]
            script = "jsbsim:scripts/c172_elevator_doublet.xml"
            aircraft = "c172x"
            set = "heldout"
        "#;
        let m = parse_manifest(text, Path::new("flights.toml")).unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(m[1].set, FlightSet::Heldout);
        let (repo, data) = (Path::new("/repo"), Path::new("/data"));
        assert_eq!(
            resolve_script(&m[0].script, repo, data),
            Path::new("/repo/scripts/c172x_turns.xml")
        );
        assert_eq!(
            resolve_script(&m[1].script, repo, data),
            Path::new("/data/scripts/c172_elevator_doublet.xml")
        );
        let bad = parse_manifest(
            "[[flight]]\nscript = \"x\"\naircraft = \"a\"\nset = \"test\"\n",
            Path::new("f"),
        );
        assert!(bad.is_err());
    }

    #[test]
    fn perception_metrics_score_every_segment() {
        let cab = CabinetConfig::default();
        let f = synthetic_flight(3.0);
        let m = flight_metrics(&cab, &cab.cueing, &f).unwrap();
        assert_eq!(m.ratios.len(), 2);
        assert!(
            m.ratios.iter().all(|s| s.1 > 0.0 && s.2 > 0.0),
            "{:?}",
            m.ratios
        );
        // The moving seats differ from the still one and from each other.
        assert!(m.ratios.iter().any(|s| (s.0 - s.1).abs() > 1e-6));
        assert!(m.ratios.iter().any(|s| (s.0 - s.2).abs() > 1e-6));
        assert!(m.onset_vs_clwf.iter().all(|r| r.is_finite() && *r > 0.0));
        assert_eq!(m.ticks, 1500);
    }

    fn tiny_ga() -> GaConfig {
        GaConfig {
            population: 6,
            generations: 2,
            seed: 3,
            ..GaConfig::default()
        }
    }

    #[test]
    fn same_bits_on_one_and_two_threads() {
        let cab = CabinetConfig::default();
        let train = [synthetic_flight(3.0)];
        let held = [synthetic_flight(2.0)];
        let obj = Objective::default();
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    tune(
                        &cab,
                        &cab.cueing,
                        &train,
                        &held,
                        &obj,
                        &tiny_ga(),
                        &|| {},
                        |_| {},
                    )
                    .unwrap()
                })
        };
        let (a, b) = (run(1), run(2));
        let bits = |r: &TuneResult| {
            let mut v: Vec<u64> = values(&r.best, &ROMA)
                .iter()
                .map(|x| x.1.to_bits())
                .collect();
            v.extend(r.history.iter().map(|g| g.best_cost.to_bits()));
            v.extend(r.history.iter().map(|g| g.mean_cost.to_bits()));
            v.push(r.heldout.cost.to_bits());
            v
        };
        assert_eq!(bits(&a), bits(&b));
        // The first generation, then 4 children a generation (2 elites kept).
        assert_eq!(a.evaluations, 6 + 2 * 4);
    }

    #[test]
    fn a_search_that_does_not_beat_the_start_returns_the_start() {
        // A flight with nothing to cue: every valid candidate ties with the
        // start (no segment has perceived content, no false cue), so the GA's
        // best is not better and the start must come back, not the GA's
        // (different) parameters.
        let cab = CabinetConfig::default();
        let mut flat = synthetic_flight(0.0);
        for s in &mut flat.samples {
            s.body_rates = [0.0; 3];
        }
        let obj = Objective::default();
        let r = tune(
            &cab,
            &cab.cueing,
            &[flat],
            &[],
            &obj,
            &tiny_ga(),
            &|| {},
            |_| {},
        )
        .unwrap();
        assert!(!r.improved);
        assert_ne!(r.best, cab.cueing, "the GA proposed other parameters");
        assert_eq!(r.params, cab.cueing);
        assert_eq!(r.train, r.start_train);
    }

    #[test]
    fn the_result_is_the_better_of_start_and_search() {
        // A start that is hard to beat, and a GA confined by a one-generation
        // run of two candidates: whatever the GA finds, the result is the
        // better of the two on the training set, and `improved` says which.
        let cab = CabinetConfig::default();
        let train = [synthetic_flight(3.0)];
        let obj = Objective::default();
        let ga = GaConfig {
            population: 2,
            generations: 0,
            elitism: 1,
            seed: 5,
            ..GaConfig::default()
        };
        let r = tune(&cab, &cab.cueing, &train, &[], &obj, &ga, &|| {}, |_| {}).unwrap();
        let best = score(&cab, &r.best, &train, &obj);
        let start = score(&cab, &cab.cueing, &train, &obj);
        assert_eq!(r.start_train, start);
        if best.cost < start.cost {
            assert!(r.improved);
            assert_eq!(r.params, r.best);
            assert_eq!(r.train, best);
        } else {
            assert!(!r.improved);
            assert_eq!(r.params, cab.cueing);
            assert_eq!(r.train, start);
        }
        assert!(r.train.cost <= start.cost && r.train.cost <= best.cost);
    }
}
