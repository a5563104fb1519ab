//! Tuning a motion profile's cueing parameters with the project's GA.
//!
//! The dissertation gives no filter break frequencies, `K_p`, `K_e` or onset
//! gain, and the onset term only helps when they fit the workspace
//! (docs/design.md §5.1). [`tune`] searches them with [`cueing::design::minimise_ga`]
//! on recorded flights (the scripted flights of the aircraft, flown once),
//! against the documented [`Objective`]. Tuning never relaxes a limit: the
//! bounds, rates and accelerations of the cabinet are not among the
//! parameters, and every candidate runs through the same limiter.
//!
//! # Objective
//!
//! For each flight and each segment with onset content, the **relative
//! onset error** of ROMA
//!
//! ```text
//! e = sqrt( Σ_k ‖o_k − r_k‖² / Σ_k ‖r_k‖² )
//! ```
//!
//! where `o` is the onset acceleration the sent motion delivers at the head
//! (x and y) and `r` the reference: the vehicle's specific force through the
//! cabinet's *untuned* onset high-pass, unscaled — a fixed reference, so a
//! candidate cannot improve its score by changing what it is scored against.
//! `e = 1` is the still seat; `e < 1` is better than not moving. A segment
//! has onset content when `sqrt(mean ‖r‖²)` exceeds
//! [`Objective::onset_threshold_mps2`]. The cost is the mean of `e` over
//! those segments, plus `false_cue_weight` times the fraction of their ticks
//! with a wrong-sign cue (both `|r|` and `|o|` above the threshold on an
//! axis, with opposite signs), plus `unreachable_weight` times the fraction
//! of all ticks on which the cueing planned a pose outside the workspace (a
//! candidate that leans on the controller's edge projection is not a good
//! one, however small its onset error).

use crate::config::CabinetConfig;
use crate::fdm::VehicleSample;
use crate::pipeline::CueingRun;
use crate::tick::TickRecord;
use cueing::design::{minimise_ga, GaConfig, GaError, Generation};
use cueing::{Algorithm, CueingParams};
use serde::Serialize;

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

/// The parameters [`tune`] searches, with their ranges.
pub const TUNED: [TunedParam; 6] = [
    TunedParam {
        name: "onset.gain",
        lo: 0.05,
        hi: 1.0,
        log: false,
    },
    TunedParam {
        name: "onset.hp_freq_rad_s",
        lo: 0.5,
        hi: 6.0,
        log: false,
    },
    TunedParam {
        name: "onset.washout_freq_rad_s",
        lo: 0.05,
        hi: 2.0,
        log: false,
    },
    TunedParam {
        name: "roma.kp",
        lo: 1.0,
        hi: 5.0,
        log: true,
    },
    TunedParam {
        name: "roma.ke",
        lo: 0.0,
        hi: 30.0,
        log: false,
    },
    TunedParam {
        name: "limits.pitch_roll_accel_rad_s2",
        lo: 0.2,
        hi: 6.0,
        log: false,
    },
];

/// Sets the tuned parameters of `p` from a GA vector (search units).
///
/// The acceleration bound may only tighten: it is capped at the value `p`
/// had (the cabinet's), so tuning never relaxes a limit.
pub fn apply(p: &mut CueingParams, x: &[f64]) {
    for (t, v) in TUNED.iter().zip(x) {
        let v = if t.log { 10f64.powf(*v) } else { *v };
        match t.name {
            "onset.gain" => p.onset.gain = v,
            "onset.hp_freq_rad_s" => p.onset.hp_freq_rad_s = v,
            "onset.washout_freq_rad_s" => p.onset.washout_freq_rad_s = v,
            "roma.kp" => p.roma.kp = v,
            "roma.ke" => p.roma.ke = v,
            "limits.pitch_roll_accel_rad_s2" => {
                p.limits.pitch_roll_accel_rad_s2 = v.min(p.limits.pitch_roll_accel_rad_s2)
            }
            other => unreachable!("no such tuned parameter {other}"),
        }
    }
}

/// The values of the tuned parameters of `p`, as `(name, value)`.
pub fn values(p: &CueingParams) -> Vec<(&'static str, f64)> {
    vec![
        ("onset.gain", p.onset.gain),
        ("onset.hp_freq_rad_s", p.onset.hp_freq_rad_s),
        ("onset.washout_freq_rad_s", p.onset.washout_freq_rad_s),
        ("roma.kp", p.roma.kp),
        ("roma.ke", p.roma.ke),
        (
            "limits.pitch_roll_accel_rad_s2",
            p.limits.pitch_roll_accel_rad_s2,
        ),
    ]
}

/// The weights of the objective.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Objective {
    /// Reference onset RMS above which a segment counts, m/s². Default 0.1
    /// (about the otoliths' threshold for linear acceleration).
    pub onset_threshold_mps2: f64,
    /// Weight of the wrong-sign cue fraction, dimensionless. Default 2.
    pub false_cue_weight: f64,
    /// Weight of the fraction of ticks with an unreachable planned pose,
    /// dimensionless. Default 10.
    pub unreachable_weight: f64,
}

impl Default for Objective {
    fn default() -> Self {
        Self {
            onset_threshold_mps2: 0.1,
            false_cue_weight: 2.0,
            unreachable_weight: 10.0,
        }
    }
}

/// One recorded flight for tuning.
#[derive(Debug, Clone)]
pub struct TuneFlight {
    /// A name for messages (the script's file name).
    pub name: String,
    /// The JSBSim samples, one per step.
    pub samples: Vec<VehicleSample>,
}

/// The score of one parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Score {
    /// The cost (see the module docs).
    pub cost: f64,
    /// Mean relative onset error over the onset segments (1 = still seat).
    pub mean_relative_onset_error: f64,
    /// Fraction of onset-segment ticks with a wrong-sign cue.
    pub wrong_sign_fraction: f64,
    /// Fraction of all ticks whose planned pose was out of reach.
    pub unreachable_fraction: f64,
    /// Onset segments scored.
    pub segments: usize,
}

fn run_roma(
    cabinet: &CabinetConfig,
    params: &CueingParams,
    f: &TuneFlight,
    out: &mut Vec<TickRecord>,
) -> bool {
    let mut cab = *cabinet;
    cab.cueing = *params;
    let Ok(mut run) = CueingRun::new(&cab, &[Algorithm::Roma]) else {
        return false;
    };
    out.clear();
    for s in &f.samples {
        run.push(s, |r| out.push(r));
    }
    true
}

/// The fixed references of the flights: the unscaled onset high-pass of the
/// cabinet's own (untuned) cueing, per tick, x and y.
pub fn references(cabinet: &CabinetConfig, flights: &[TuneFlight]) -> Vec<Vec<[f64; 2]>> {
    let mut ticks = Vec::new();
    flights
        .iter()
        .map(|f| {
            run_roma(cabinet, &cabinet.cueing, f, &mut ticks);
            ticks
                .iter()
                .map(|t| t.out.cue.diag.onset_unscaled)
                .collect()
        })
        .collect()
}

/// Scores a parameter set on the flights (see the module docs).
pub fn score(
    cabinet: &CabinetConfig,
    params: &CueingParams,
    flights: &[TuneFlight],
    refs: &[Vec<[f64; 2]>],
    obj: &Objective,
) -> Score {
    let mut ticks = Vec::new();
    let (mut sum_e, mut n_seg, mut wrong, mut n_ticks) = (0.0, 0usize, 0usize, 0usize);
    let (mut unreachable, mut all_ticks) = (0usize, 0usize);
    for (f, r) in flights.iter().zip(refs) {
        if params.validate().is_err()
            || !run_roma(cabinet, params, f, &mut ticks)
            || ticks.len() != r.len()
        {
            return Score {
                cost: f64::INFINITY,
                mean_relative_onset_error: f64::NAN,
                wrong_sign_fraction: f64::NAN,
                unreachable_fraction: f64::NAN,
                segments: 0,
            };
        }
        unreachable += ticks.iter().filter(|t| t.out.ik_failed).count();
        all_ticks += ticks.len();
        let nseg = ticks.iter().map(|t| t.segment).max().unwrap_or(0) as usize + 1;
        // Per segment: Σ‖o − r‖², Σ‖r‖², ticks, wrong-sign ticks.
        let mut acc = vec![[0.0f64; 4]; nseg];
        for (t, rk) in ticks.iter().zip(r) {
            let o = t.out.onset_sent;
            let a = &mut acc[t.segment as usize];
            let mut bad = false;
            for ax in 0..2 {
                a[0] += (o[ax] - rk[ax]).powi(2);
                a[1] += rk[ax] * rk[ax];
                let th = obj.onset_threshold_mps2;
                bad |= rk[ax].abs() > th && o[ax].abs() > th && o[ax].signum() != rk[ax].signum();
            }
            a[2] += 1.0;
            a[3] += bad as u8 as f64;
        }
        for a in acc {
            if a[2] > 0.0 && (a[1] / a[2]).sqrt() > obj.onset_threshold_mps2 {
                sum_e += (a[0] / a[1]).sqrt();
                n_seg += 1;
                wrong += a[3] as usize;
                n_ticks += a[2] as usize;
            }
        }
    }
    let mean_e = if n_seg > 0 { sum_e / n_seg as f64 } else { 0.0 };
    let wf = if n_ticks > 0 {
        wrong as f64 / n_ticks as f64
    } else {
        0.0
    };
    let uf = if all_ticks > 0 {
        unreachable as f64 / all_ticks as f64
    } else {
        0.0
    };
    Score {
        cost: mean_e + obj.false_cue_weight * wf + obj.unreachable_weight * uf,
        mean_relative_onset_error: mean_e,
        wrong_sign_fraction: wf,
        unreachable_fraction: uf,
        segments: n_seg,
    }
}

/// The outcome of [`tune`].
#[derive(Debug, Clone, Serialize)]
pub struct TuneResult {
    /// The cueing parameters found (the cabinet's with the tuned ones set).
    pub params: CueingParams,
    /// Their score.
    pub tuned: Score,
    /// The score of the starting parameters.
    pub start: Score,
    /// Best-so-far per generation.
    pub history: Vec<Generation>,
    /// Cost evaluations made.
    pub evaluations: usize,
}

/// Tunes [`TUNED`] on `flights` from the cabinet's cueing (the start point
/// is scored, never worse than the result: the GA's elitism keeps the best).
pub fn tune(
    cabinet: &CabinetConfig,
    flights: &[TuneFlight],
    obj: &Objective,
    ga: &GaConfig,
    on_generation: impl FnMut(&Generation),
) -> Result<TuneResult, GaError> {
    let refs = references(cabinet, flights);
    let start = score(cabinet, &cabinet.cueing, flights, &refs, obj);
    let bounds: Vec<(f64, f64)> = TUNED.iter().map(|t| (t.lo, t.hi)).collect();
    let ga_result = minimise_ga(
        |x| {
            let mut p = cabinet.cueing;
            apply(&mut p, x);
            score(cabinet, &p, flights, &refs, obj).cost
        },
        &bounds,
        ga,
        on_generation,
    )?;
    let mut best = cabinet.cueing;
    apply(&mut best, &ga_result.best_x);
    let tuned = score(cabinet, &best, flights, &refs, obj);
    let (params, tuned) = if tuned.cost <= start.cost {
        (best, tuned)
    } else {
        (cabinet.cueing, start)
    };
    Ok(TuneResult {
        params,
        tuned,
        start,
        history: ga_result.history,
        evaluations: ga_result.evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn synthetic_flight() -> TuneFlight {
        // A forward surge pulse and a lateral pulse at 120 Hz, segments 1-2.
        let samples = (0..2400)
            .map(|j| {
                let t = (j + 1) as f64 / 120.0;
                let pulse = |t0: f64| if t > t0 && t < t0 + 1.0 { 4.0 } else { 0.0 };
                VehicleSample {
                    t_s: t,
                    specific_force_body: [pulse(3.0), pulse(12.0), -9.80665],
                    segment: if t < 10.0 { 1 } else { 2 },
                    ..Default::default()
                }
            })
            .collect();
        TuneFlight {
            name: "synthetic".into(),
            samples,
        }
    }

    #[test]
    fn apply_and_values_agree() {
        let mut p = CueingParams::default();
        apply(&mut p, &[0.4, 2.0, 0.3, 3.0, 5.0, 9.0]);
        let v = values(&p);
        assert_eq!(v[0], ("onset.gain", 0.4));
        assert!((v[3].1 - 1000.0).abs() < 1e-9, "kp searched on log10");
        assert_eq!(v[4], ("roma.ke", 5.0));
        // 9 rad/s² would relax the default 6: capped.
        assert_eq!(
            v[5].1,
            CueingParams::default().limits.pitch_roll_accel_rad_s2
        );
    }

    #[test]
    fn scoring_is_deterministic_and_tuning_never_worsens_the_start() {
        let cab = CabinetConfig::default();
        let flights = [synthetic_flight()];
        let refs = references(&cab, &flights);
        let obj = Objective::default();
        let s = score(&cab, &cab.cueing, &flights, &refs, &obj);
        assert_eq!(s.segments, 2, "both pulses carry onset content");
        assert!(s.mean_relative_onset_error.is_finite());
        let ga = GaConfig {
            population: 6,
            generations: 3,
            seed: 1,
            ..GaConfig::default()
        };
        let r = tune(&cab, &flights, &obj, &ga, |_| {}).unwrap();
        assert!(r.tuned.cost <= r.start.cost);
        assert_eq!(r.history.len(), 4);
        // The same seed gives the same result.
        let r2 = tune(&cab, &flights, &obj, &ga, |_| {}).unwrap();
        assert_eq!(r.tuned, r2.tuned);
    }
}
