//! The report of a flight: how well each cueing algorithm did, per flight
//! segment and for the whole flight, beside a seat that never moves.
//!
//! [`ReportBuilder`] takes the tick records one by one (`push`) and
//! [`ReportBuilder::finish`] gives the [`Report`]; memory does not grow
//! with the flight (streaming statistics, fixed-size histograms, plot
//! series decimated as they come; `docs/design.md` §6). [`build`] does the
//! same over a [`PipelineResult`]. [`write`] puts `report.json`, `report.md`
//! and SVG plots (`plots/*.svg`) in a directory; [`summary_table`] is the
//! short table for the terminal; [`flight_score`] is what the tuner scores.
//!
//! One file per concern: `rows` (each tick turned once into what the
//! metrics use), `stats` (streaming statistics), `metrics` (one seat's and
//! one segment's accumulators), `perceived` (perception-grade scoring),
//! `findings`, `markdown`, `plots`.
//!
//! # Seats
//!
//! Every algorithm in the result (named by `tick::algorithm_name`) is
//! scored on **what was sent** to the motors (after the limiter), and beside
//! them the **still seat** (`still`): a seat that never moves, so it
//! delivers zero onset acceleration and a constant `[0, 0, g]` of specific
//! force (`docs/design.md` §5.1: an algorithm whose error is above the still
//! seat's is adding false cues). The reference (input, onset demand) of the
//! still seat is that of the first algorithm in the result; all algorithms
//! share the same filters.
//!
//! # Metric definitions (platform frame P: x fwd, y left, z up; SI units)
//!
//! Ticks `k` are the control ticks of one algorithm, period `T`
//! (`cueing.period_s`); finite differences run over the whole flight, so a
//! segment boundary never creates a step. Before the first tick the seat
//! rests at home (as the controller's limiters start there).
//!
//! 1. **Onset RMS error** (`docs/design.md` §6), x and y:
//!    `sqrt(mean_k (o_k − r_k)²)` with `o` the onset acceleration the sent
//!    motion delivers at the head (`TickOut::onset_sent`:
//!    `ℓ_pitch·β̈`, `−ℓ_roll·γ̈`) and `r` either the scaled onset demand
//!    `â_hp` (`diag.onset_demand`: did the algorithm do what it was asked)
//!    or the unscaled high-passed vehicle specific force
//!    (`diag.onset_unscaled`: what the pilot would have felt in the
//!    aircraft). The still seat's error is the RMS of the reference itself.
//! 2. **Total specific force at the head**: `cueing::perception::head_motion`
//!    of the sent pose history (`θ_k`, `θ_(k−1)`, `θ_(k−2)`): gravity
//!    through the tilt, the tangential `ℓ·θ̈`, the centripetal `ℓ·θ̇²` and
//!    the turntable's terms, exactly, in the cockpit frame. Tilting about an
//!    offset pivot also tilts gravity, which fights the onset cue
//!    (`docs/design.md` §5.2). The error against the aircraft's specific
//!    force (`input.specific_force`) is given as RMS on x, y and as the RMS
//!    of the 3-D error norm `‖f_ref − f_seat‖` (z included: the seat cannot
//!    heave). **Correlation** is Pearson's r between reference and
//!    delivered, per axis (one pass); `null` when either series is constant
//!    (standard deviation below `1e-12·(1 + |mean|)`), as it always is for
//!    the still seat.
//! 3. **Estimated delay**, x and y: the lag `L·T` (`|L·T| ≤ 0.5 s`, at most
//!    half the series) maximising the normalised cross-correlation
//!    `Σ d_k·o_(k+L) / sqrt(Σ d_k² · Σ o_(k+L)²)` (over the overlap) between
//!    the scaled demand `d` and the delivered onset `o`; positive means the
//!    seat lags the demand. Ties go to the smallest `|L|`. `null` when the
//!    demand has no energy (RMS below [`DELAY_MIN_RMS_MPS2`]) or the seat
//!    delivers none (RMS below 1e-12 m/s², the still seat). The peak
//!    correlation is reported beside it: a delay at a low peak means little.
//! 4. **False cues** (tick counts):
//!    (a) *wrong sign*, per axis: `|d_k| > ` [`WRONG_SIGN_THRESHOLD_MPS2`] and
//!    the delivered onset has the opposite sign with `|o_k|` above the same
//!    threshold (d: the scaled demand);
//!    (b) *tilt rate*, pitch and roll: the sent pose's Euler rate
//!    `|β̇_k|` (`|γ̇_k|`) is above the tilt-rate perception threshold
//!    (`cueing.tilt.rate_limit_rad_s`, ≈ 3°/s) while the aircraft's angular
//!    rate on that axis (`|ω_y|`, `|ω_x|`) is at or below it: a rotation the
//!    pilot would feel that the aircraft did not do.
//! 5. **Workspace use**: each slider's excursion from its home position as a
//!    fraction of the stroke available from home in that direction (home to
//!    the soft stop, `axis_limits()`; 1 = at the stop; for a home at mid
//!    stroke this is the half-stroke). Peak and mean over the ticks, each
//!    the larger of the two sliders'. Peak `|pitch|`, `|roll|`, `|yaw|` of
//!    the sent pose.
//! 6. **Bound violations** in what was sent, from `cmd` (p1, p2 m, turntable
//!    rad): ticks where an axis is outside `[min, max]`, `|v| > v_max` or
//!    `|a| > a_max` (`v`, `a` by backward differences at `T`), each with a
//!    relative tolerance of [`BOUND_RELATIVE_TOLERANCE`] on the limit; a
//!    non-finite command counts as a position violation. Must be 0; the
//!    report says so either way. Ticks on which the limiter acted or the
//!    inverse kinematics failed are counted beside (they are not violations:
//!    they show how often the algorithm asked for more than the seat can do).
//! 7. **Compute time** per tick (`compute_ns`: the whole controller tick —
//!    cueing, inverse kinematics, limiter, forward kinematics), whole flight:
//!    median, 99th percentile (nearest rank, from a histogram exact to the
//!    nanosecond below 65.5 µs and in 1 % buckets above) and maximum.
//! 8. **Perceived** (`docs/design.md` §7): the aircraft's specific force and
//!    body rates and the seat's head motion (2.) each pass through the
//!    vestibular models of `cueing::perception` (otoliths per axis, canals
//!    per axis, each starting in the steady state of its first sample, run
//!    over the whole flight). Per channel (f x, y, z; ω roll, pitch, yaw):
//!    the RMS of the dead-zoned error `e′ = sign(e)·max(|e| − thr, 0)`,
//!    `e = seat − aircraft`; Pearson's r; the delay as in 3. between the
//!    two perceived signals less their first values (`null` below the
//!    threshold); perception false cues (the seat's perceived signal above
//!    threshold while the aircraft's is below it, or of the opposite sign
//!    while both are above), counted per channel and on any channel; and
//!    the **score** `sqrt(mean_c (rms_c / thr_c)²)` over the six channels.
//! 9. **Head**: max and p99 of `|ℓ·θ̈|` of the sent pose (`onset_sent`),
//!    max head jerk `|Δ(ℓ·θ̈)|/T`, the ticks the last limiter acted, and the
//!    ticks whose onset exceeds `ℓ·cueing.limits.pitch_roll_accel_rad_s2`
//!    (relative tolerance [`BOUND_RELATIVE_TOLERANCE`]).
//!
//! A segment has **onset content** on an axis when its scaled demand RMS on
//! that axis is above [`ONSET_CONTENT_RMS_MPS2`] (about the otolith
//! threshold); `report.md` then says plainly whether ROMA's onset error is
//! below CLWF's and the still seat's.

mod findings;
mod markdown;
mod metrics;
mod perceived;
mod plots;
mod rows;
mod stats;

pub use markdown::summary_table;
pub use metrics::HeadMetrics;
pub use perceived::{Channels, PerceivedFalseCues, PerceivedMetrics};
pub use plots::PlotData;

use crate::config::CabinetConfig;
use crate::pipeline::PipelineResult;
use crate::plot::PlotError;
use crate::script::ScriptInfo;
use crate::tick::{algorithm_name, TickRecord};
use cueing::perception::{HeadMotion, PerceptionParams, Vestibular};
use cueing::Algorithm;
use metrics::{SeatAcc, SegmentAcc};
use rows::{AlgorithmRows, Geometry};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Wrong-sign false-cue threshold on demand and delivered onset, m/s².
pub const WRONG_SIGN_THRESHOLD_MPS2: f64 = 0.1;
/// Scaled-demand RMS above which a segment has onset content on an axis, m/s².
pub const ONSET_CONTENT_RMS_MPS2: f64 = 0.05;
/// Half-width of the lag window searched for the delay, s.
pub const DELAY_WINDOW_S: f64 = 0.5;
/// Demand RMS below which no delay is estimated, m/s².
pub const DELAY_MIN_RMS_MPS2: f64 = 0.01;
/// Relative tolerance on every bound in the violation check, dimensionless.
pub const BOUND_RELATIVE_TOLERANCE: f64 = 1e-9;
/// Most points drawn per plotted series (longer flights are decimated).
pub const MAX_PLOT_POINTS: usize = 4000;
/// The name of the still-seat baseline in reports.
pub const STILL_SEAT: &str = "still";

/// Errors writing a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or directory cannot be written.
    #[error("writing {path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The report cannot be serialised.
    #[error("serialising the report: {0}")]
    Json(#[from] serde_json::Error),
    /// A plot cannot be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// A pair of values on the platform x and y axes (unit given where used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Xy<T> {
    /// On x (forward).
    pub x: T,
    /// On y (left).
    pub y: T,
}

/// A pair of values for the pitch and roll axes (unit given where used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PitchRoll<T> {
    /// Pitch (about y).
    pub pitch: T,
    /// Roll (about x).
    pub roll: T,
}

/// The thresholds and constants the metrics used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Thresholds {
    /// Wrong-sign threshold on demand and delivered onset, m/s².
    pub wrong_sign_mps2: f64,
    /// Tilt-rate perception threshold, rad/s (`cueing.tilt.rate_limit_rad_s`).
    pub tilt_rate_radps: f64,
    /// Demand RMS above which a segment has onset content, m/s².
    pub onset_content_rms_mps2: f64,
    /// Half-width of the delay search window, s.
    pub delay_window_s: f64,
    /// Demand RMS below which the delay is `null`, m/s².
    pub delay_min_rms_mps2: f64,
    /// Relative tolerance on the bounds in the violation check, dimensionless.
    pub bound_relative_tolerance: f64,
}

/// RMS errors of the total specific force at the head.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForceError {
    /// RMS error on x, m/s².
    pub x: f64,
    /// RMS error on y, m/s².
    pub y: f64,
    /// RMS of the 3-D error norm `‖f_ref − f_seat‖`, m/s².
    pub norm: f64,
}

/// Total specific force at the head: seat against aircraft.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TotalForceMetrics {
    /// RMS errors, m/s².
    pub rms_error_mps2: ForceError,
    /// Pearson correlation, dimensionless; `null` when a series is constant.
    pub correlation: Xy<Option<f64>>,
}

/// False-cue counts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FalseCues {
    /// Ticks with delivered onset of the wrong sign, per axis (count).
    pub wrong_sign: Xy<u64>,
    /// Ticks with a sent tilt rate above threshold the aircraft did not
    /// have, per axis (count).
    pub tilt_rate: PitchRoll<u64>,
}

/// Workspace use of the sent motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WorkspaceUse {
    /// Peak slider excursion from home, fraction of the stroke available
    /// from home (dimensionless; larger slider).
    pub slider_peak_fraction: f64,
    /// Mean slider excursion from home, same fraction (larger slider).
    pub slider_mean_fraction: f64,
    /// Peak |pitch| of the sent pose, rad.
    pub peak_abs_pitch_rad: f64,
    /// Peak |roll| of the sent pose, rad.
    pub peak_abs_roll_rad: f64,
    /// Peak |yaw| of the sent pose, rad.
    pub peak_abs_yaw_rad: f64,
}

/// Bound violations in the sent command (tick counts).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Violations {
    /// Ticks with any violation (count).
    pub ticks: u64,
    /// Ticks with an axis outside `[min, max]` (count).
    pub position: u64,
    /// Ticks with an axis faster than `v_max` (count).
    pub velocity: u64,
    /// Ticks with an axis accelerating beyond `a_max` (count).
    pub acceleration: u64,
}

/// Every metric of one seat (algorithm or still seat) over some ticks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeatMetrics {
    /// The algorithm's name (`tick::algorithm_name`) or `still`.
    pub seat: String,
    /// Onset RMS error against the scaled demand `â_hp`, m/s².
    pub onset_rms_error_demand_mps2: Xy<f64>,
    /// Onset RMS error against the unscaled high-passed specific force, m/s².
    pub onset_rms_error_unscaled_mps2: Xy<f64>,
    /// RMS of the delivered onset itself, m/s².
    pub onset_rms_delivered_mps2: Xy<f64>,
    /// Total specific force at the head against the aircraft's.
    pub total_specific_force: TotalForceMetrics,
    /// Estimated delay of the delivered onset behind the demand, s.
    pub delay_s: Xy<Option<f64>>,
    /// Normalised cross-correlation at that delay, dimensionless.
    pub delay_peak_correlation: Xy<Option<f64>>,
    /// False-cue counts.
    pub false_cues: FalseCues,
    /// Workspace use.
    pub workspace: WorkspaceUse,
    /// Bound violations in what was sent.
    pub violations: Violations,
    /// Ticks on which the limiter changed the target (count).
    pub limited_ticks: u64,
    /// Ticks on which the cueing's pose had no inverse kinematics (count).
    pub ik_failed_ticks: u64,
    /// Perception-grade metrics (`docs/design.md` §7).
    pub perceived: PerceivedMetrics,
    /// Head onset, jerk and the bound in what was sent.
    pub head: HeadMetrics,
}

/// The metrics of one flight segment (or of the whole flight).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentReport {
    /// Segment number (`null` for the whole flight).
    pub segment: Option<u32>,
    /// Segment name (from the script).
    pub name: String,
    /// Time of the segment's first tick, s.
    pub t_start_s: f64,
    /// Time of the segment's last tick, s.
    pub t_end_s: f64,
    /// Ticks in the segment, per algorithm (count).
    pub ticks: usize,
    /// RMS of the scaled onset demand, m/s².
    pub demand_rms_mps2: Xy<f64>,
    /// RMS of the unscaled high-passed specific force, m/s².
    pub unscaled_rms_mps2: Xy<f64>,
    /// Whether the demand RMS is above the onset-content threshold, per axis.
    pub onset_content: Xy<bool>,
    /// One entry per algorithm (in run order), then the still seat.
    pub seats: Vec<SeatMetrics>,
}

/// Compute time per controller tick of one algorithm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComputeStats {
    /// The algorithm.
    pub algorithm: String,
    /// Median, ns.
    pub median_ns: u64,
    /// 99th percentile (nearest rank), ns.
    pub p99_ns: u64,
    /// Maximum, ns.
    pub max_ns: u64,
}

/// The report of one flight.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The script's name.
    pub script: String,
    /// The aircraft.
    pub aircraft: String,
    /// Control period `T`, s.
    pub period_s: f64,
    /// Head height above the pivot for pitch, m.
    pub head_height_pitch_m: f64,
    /// Head height above the pivot for roll, m.
    pub head_height_roll_m: f64,
    /// Algorithms run, in run order.
    pub algorithms: Vec<String>,
    /// The thresholds the metrics used.
    pub thresholds: Thresholds,
    /// The whole flight.
    pub whole_flight: SegmentReport,
    /// Each flight segment, in order of first appearance.
    pub segments: Vec<SegmentReport>,
    /// Compute time per algorithm (whole flight).
    pub compute: Vec<ComputeStats>,
    /// Bound violations in everything sent, all algorithms (count of ticks).
    pub violations_total: u64,
    /// Plain-language findings (also in `report.md`).
    pub findings: Vec<String>,
    /// The perception models and thresholds the perceived metrics used.
    pub perception: PerceptionParams,
    /// Decimated series for the plots (not serialised).
    #[serde(skip)]
    pub plots: PlotData,
}

impl SegmentReport {
    /// The metrics of the seat named `name`, if it ran.
    pub fn seat(&self, name: &str) -> Option<&SeatMetrics> {
        self.seats.iter().find(|s| s.seat == name)
    }
}

// ---------------------------------------------------------------------------
// Building the report, tick by tick.

/// One algorithm's running state.
#[derive(Debug, Clone)]
struct AlgorithmState {
    algorithm: Algorithm,
    rows: AlgorithmRows,
    /// The pilot in the aircraft.
    aircraft: Vestibular,
    /// The rider on the seat.
    seat: Vestibular,
    /// Compute time per tick, ns.
    compute: stats::Histogram,
    plot: plots::SeatSeries,
}

/// Builds a [`Report`] from tick records pushed one by one (ordered by tick,
/// then algorithm, as the pipeline makes them); memory is bounded by the
/// number of algorithms and segments, not the flight's length.
#[derive(Debug, Clone)]
pub struct ReportBuilder {
    g: Geometry,
    perception: PerceptionParams,
    algorithms: Vec<AlgorithmState>,
    /// The still seat's rider.
    still: Vestibular,
    whole: SegmentAcc,
    /// Segments keyed by number, and their order of first appearance.
    segments: BTreeMap<u32, SegmentAcc>,
    order: Vec<u32>,
    plots: plots::PlotCollector,
}

fn segment_name(script: &ScriptInfo, k: u32) -> String {
    script
        .segments
        .get(k as usize)
        .filter(|s| !s.is_empty())
        .cloned()
        .unwrap_or_else(|| format!("segment {k}"))
}

fn vestibular(p: &PerceptionParams, period: f64) -> Vestibular {
    Vestibular::new(p, period)
        .or_else(|_| Vestibular::new(&PerceptionParams::default(), period))
        .or_else(|_| Vestibular::new(&PerceptionParams::default(), 0.01))
        .expect("the default perception model at 10 ms is valid")
}

impl ReportBuilder {
    /// A builder for a flight on `cabinet`, with the default perception
    /// models.
    pub fn new(cabinet: &CabinetConfig) -> Self {
        Self::with_perception(cabinet, PerceptionParams::default())
    }

    /// A builder with the perception models `perception`.
    pub fn with_perception(cabinet: &CabinetConfig, perception: PerceptionParams) -> Self {
        let g = Geometry::new(cabinet);
        Self {
            g,
            perception,
            algorithms: Vec::new(),
            still: vestibular(&perception, g.period),
            whole: SegmentAcc::new(None),
            segments: BTreeMap::new(),
            order: Vec::new(),
            plots: plots::PlotCollector::new(),
        }
    }

    /// Adds one tick record.
    pub fn push(&mut self, r: &TickRecord) {
        let i = match self
            .algorithms
            .iter()
            .position(|a| a.algorithm == r.algorithm)
        {
            Some(i) => i,
            None => {
                let name = algorithm_name(r.algorithm);
                self.algorithms.push(AlgorithmState {
                    algorithm: r.algorithm,
                    rows: AlgorithmRows::new(self.g),
                    aircraft: vestibular(&self.perception, self.g.period),
                    seat: vestibular(&self.perception, self.g.period),
                    compute: stats::Histogram::new(1.0, 65_536, 1e12),
                    plot: self.plots.seat(name),
                });
                self.algorithms.len() - 1
            }
        };
        let first = i == 0;
        let (g, p) = (self.g, self.perception);
        let a = &mut self.algorithms[i];
        a.compute.push(r.compute_ns as f64);
        let row = a.rows.row(r);
        let input = &r.out.input;
        let pa = perceived::channels(
            &a.aircraft
                .step(&input.specific_force, &input.angular_velocity),
        );
        let f_seat = row.f_seat.into();
        let w_seat = row.w_seat.into();
        let ps = perceived::channels(&a.seat.step(&f_seat, &w_seat));
        let name = algorithm_name(r.algorithm);
        let make = || SeatAcc::new(name, &g, &p);
        let seg = match self.segments.get_mut(&r.segment) {
            Some(s) => s,
            None => {
                self.order.push(r.segment);
                self.segments
                    .entry(r.segment)
                    .or_insert_with(|| SegmentAcc::new(Some(r.segment)))
            }
        };
        if first {
            self.whole.push_reference(&row);
            seg.push_reference(&row);
        }
        self.whole.seat(Some(i), make).push(&row, &pa, &ps);
        seg.seat(Some(i), make).push(&row, &pa, &ps);
        self.plots.push(&a.plot, &row, &ps);
        if first {
            let still = rows::still_row(r);
            let st = &HeadMotion::STILL;
            let pst =
                perceived::channels(&self.still.step(&st.specific_force, &st.angular_velocity));
            let make = || SeatAcc::new(STILL_SEAT, &g, &p);
            self.whole.seat(None, make).push(&still, &pa, &pst);
            seg.seat(None, make).push(&still, &pa, &pst);
            self.plots.push_reference(&row, &pa, &pst);
        }
    }

    /// The report of the flight of `script` (which names the segments).
    pub fn finish(self, script: &ScriptInfo) -> Report {
        let whole_flight = self.whole.finish("whole flight".into());
        let segments: Vec<SegmentReport> = self
            .order
            .iter()
            .filter_map(|k| Some((*k, self.segments.get(k)?)))
            .map(|(k, s)| s.finish(segment_name(script, k)))
            .collect();
        let compute = self
            .algorithms
            .iter()
            .map(|a| ComputeStats {
                algorithm: algorithm_name(a.algorithm).to_string(),
                median_ns: a.compute.percentile(0.5) as u64,
                p99_ns: a.compute.percentile(0.99) as u64,
                max_ns: a.compute.max() as u64,
            })
            .collect();
        let violations_total = whole_flight
            .seats
            .iter()
            .filter(|s| s.seat != STILL_SEAT)
            .map(|s| s.violations.ticks)
            .sum();
        let g = self.g;
        let mut report = Report {
            script: script.name.clone(),
            aircraft: script.aircraft.clone(),
            period_s: g.period,
            head_height_pitch_m: g.l_pitch,
            head_height_roll_m: g.l_roll,
            algorithms: self
                .algorithms
                .iter()
                .map(|a| algorithm_name(a.algorithm).to_string())
                .collect(),
            thresholds: Thresholds {
                wrong_sign_mps2: WRONG_SIGN_THRESHOLD_MPS2,
                tilt_rate_radps: g.tilt_rate,
                onset_content_rms_mps2: ONSET_CONTENT_RMS_MPS2,
                delay_window_s: DELAY_WINDOW_S,
                delay_min_rms_mps2: DELAY_MIN_RMS_MPS2,
                bound_relative_tolerance: BOUND_RELATIVE_TOLERANCE,
            },
            whole_flight,
            segments,
            compute,
            violations_total,
            findings: Vec::new(),
            perception: self.perception,
            plots: self.plots.finish(),
        };
        report.findings = findings::findings(&report);
        report
    }
}

/// Computes the report of a flight (pure: no I/O).
pub fn build(result: &PipelineResult, cabinet: &CabinetConfig) -> Report {
    let mut b = ReportBuilder::new(cabinet);
    for r in &result.ticks {
        b.push(r);
    }
    b.finish(&result.script)
}

/// What the tuner scores of one seat's flight, from the report's own
/// metrics (the same code as `report.json`).
#[derive(Debug, Clone, PartialEq)]
pub struct FlightScore {
    /// Whole-flight perceived score (dimensionless; lower is better).
    pub perceived_score: f64,
    /// Perceived score per segment: segment number and score.
    pub segment_scores: Vec<(u32, f64)>,
    /// Whole-flight fraction of ticks with a perception false cue on any
    /// channel.
    pub false_cue_fraction: f64,
    /// Ticks whose sent head onset exceeds the bound (count).
    pub head_bound_ticks: u64,
    /// Ticks on which the last limiter acted (count).
    pub limited_ticks: u64,
    /// Bound violations in what was sent (count of ticks).
    pub violation_ticks: u64,
    /// Whole-flight onset RMS error against the scaled demand, m/s².
    pub onset_rms_error_demand_mps2: Xy<f64>,
}

/// The tuner's score of `seat` (an algorithm name or `still`) in `report`;
/// `None` when that seat did not run.
pub fn flight_score(report: &Report, seat: &str) -> Option<FlightScore> {
    let w = report.whole_flight.seat(seat)?;
    Some(FlightScore {
        perceived_score: w.perceived.score,
        segment_scores: report
            .segments
            .iter()
            .filter_map(|s| Some((s.segment?, s.seat(seat)?.perceived.score)))
            .collect(),
        false_cue_fraction: w.perceived.false_cues.any_fraction,
        head_bound_ticks: w.head.over_bound_ticks,
        limited_ticks: w.limited_ticks,
        violation_ticks: w.violations.ticks,
        onset_rms_error_demand_mps2: w.onset_rms_error_demand_mps2,
    })
}

/// Writes `report.json`, `report.md` and `plots/*.svg` into `out_dir`
/// (created if missing); returns the files written. A plot with no finite
/// data (an empty flight) is skipped.
pub fn write(report: &Report, out_dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let plot_dir = out_dir.join("plots");
    std::fs::create_dir_all(&plot_dir).map_err(|source| ReportError::Io {
        path: plot_dir.clone(),
        source,
    })?;
    let svgs = plots::write_plots(report, &plot_dir)?;
    let json_path = out_dir.join("report.json");
    let json = serde_json::to_string_pretty(report)?;
    std::fs::write(&json_path, json + "\n").map_err(|source| ReportError::Io {
        path: json_path.clone(),
        source,
    })?;
    let md_path = out_dir.join("report.md");
    std::fs::write(&md_path, markdown::markdown(report, &svgs)).map_err(|source| {
        ReportError::Io {
            path: md_path.clone(),
            source,
        }
    })?;
    let mut files = vec![json_path, md_path];
    files.extend(svgs);
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::TickOut;
    use crate::script::ScriptInfo;
    use cueing::frames::{rotation_zyx, EulerPose, Vec3, G0};
    use cueing::kinematics::MotorCommand;
    use cueing::perception::{PerceptionParams, Vestibular};
    use std::f64::consts::PI;

    const T: f64 = 0.01;

    fn home() -> MotorCommand {
        CabinetConfig::default()
            .soft_seat()
            .unwrap()
            .inverse(&EulerPose::HOME)
            .unwrap()
    }

    /// Records for `n` ticks, `roma` then `clwf` at each; `f` fills a tick
    /// (which starts at rest at home, 1 g up) and returns its segment.
    fn flight(n: usize, f: impl Fn(usize, Algorithm, &mut TickOut) -> u32) -> Vec<TickRecord> {
        let h = home();
        let mut v = Vec::new();
        for k in 0..n {
            for a in [Algorithm::Roma, Algorithm::Clwf] {
                let mut out = TickOut {
                    k: k as u64,
                    t_s: k as f64 * T,
                    cmd: h,
                    ..Default::default()
                };
                out.input.specific_force = Vec3::new(0.0, 0.0, G0);
                let segment = f(k, a, &mut out);
                v.push(TickRecord {
                    out,
                    segment,
                    algorithm: a,
                    compute_ns: 100,
                    seat: Default::default(),
                });
            }
        }
        v
    }

    fn result(ticks: Vec<TickRecord>, segments: &[&str]) -> PipelineResult {
        PipelineResult {
            script: ScriptInfo {
                name: "test".into(),
                aircraft: "c172x".into(),
                initialize: "ic".into(),
                start_s: 0.0,
                end_s: 10.0,
                dt_s: None,
                segments: segments.iter().map(|s| s.to_string()).collect(),
            },
            ticks,
            samples: 0,
            sim_time_s: 10.0,
            wall_s: 1.0,
            vehicle_csv: PathBuf::new(),
            ticks_csv: PathBuf::new(),
        }
    }

    fn report(ticks: Vec<TickRecord>) -> Report {
        build(&result(ticks, &["only"]), &CabinetConfig::default())
    }

    fn demand(k: usize) -> [f64; 2] {
        let t = k as f64 * T;
        [(2.0 * PI * 0.5 * t).sin(), 0.5 * (2.0 * PI * 1.3 * t).sin()]
    }

    #[test]
    fn a_seat_that_does_not_move_scores_the_demand_rms() {
        let n = 1000;
        let r = report(flight(n, |k, _, o| {
            o.cue.diag.onset_demand = demand(k);
            o.cue.diag.onset_unscaled = [2.0 * demand(k)[0], 2.0 * demand(k)[1]];
            0
        }));
        let want_x = (demand_sq(n, 0) / n as f64).sqrt();
        let want_y = (demand_sq(n, 1) / n as f64).sqrt();
        let w = &r.whole_flight;
        assert!((w.demand_rms_mps2.x - want_x).abs() < 1e-12);
        assert_eq!(w.seats.len(), 3);
        for s in &w.seats {
            assert!(
                (s.onset_rms_error_demand_mps2.x - want_x).abs() < 1e-12,
                "{}",
                s.seat
            );
            assert!(
                (s.onset_rms_error_demand_mps2.y - want_y).abs() < 1e-12,
                "{}",
                s.seat
            );
            assert!((s.onset_rms_error_unscaled_mps2.x - 2.0 * want_x).abs() < 1e-12);
            // Nothing delivered: no delay, no correlation of a constant seat.
            assert_eq!(s.delay_s.x, None);
            assert_eq!(s.total_specific_force.correlation.x, None);
            assert_eq!(s.violations.ticks, 0, "{}", s.seat);
        }
        assert_eq!(w.seats[2].seat, STILL_SEAT);
        // A ROMA that is no better than the others must be called so.
        assert!(
            r.findings.iter().any(|f| f.starts_with(
                "ROMA no better than CLWF or the still seat in segment \"only\", onset x"
            )),
            "{:#?}",
            r.findings
        );
        assert!(r.findings.iter().any(|f| f.contains("no bound violations")));
        // With an oracle seat, the onset line says whether the seat could
        // have beaten the still seat: an oracle no better than it cannot.
        let mut r = r;
        let as_oracle = |r: &mut Report, from: &str| {
            for seg in std::iter::once(&mut r.whole_flight).chain(r.segments.iter_mut()) {
                for s in &mut seg.seats {
                    if s.seat == from {
                        s.seat = "mpc-oracle".into();
                    }
                }
            }
        };
        as_oracle(&mut r, "clwf");
        let f = findings::findings(&r);
        let line = f
            .iter()
            .find(|f| f.contains("segment \"only\", onset x"))
            .expect("an onset line for x");
        assert!(
            line.contains("this seat cannot beat the still seat's onset error"),
            "{line}"
        );
        // An oracle below the still seat while ROMA is not: a missed target.
        for seg in &mut r.segments {
            for s in &mut seg.seats {
                if s.seat == "mpc-oracle" {
                    s.onset_rms_error_demand_mps2.x = 0.0;
                }
            }
        }
        let f = findings::findings(&r);
        let line = f
            .iter()
            .find(|f| f.contains("segment \"only\", onset x"))
            .expect("an onset line for x");
        assert!(line.contains("the onset target is missed here"), "{line}");
    }

    fn demand_sq(n: usize, i: usize) -> f64 {
        (0..n).map(|k| demand(k)[i].powi(2)).sum()
    }

    /// Specific force at a head `ℓ` above the pivot of a rigid seat with the
    /// pose `pose(t)`, from the head's path by fine central differences.
    fn rigid_body_force(pose: &dyn Fn(f64) -> EulerPose, t: f64, l: f64) -> [f64; 3] {
        let head = |t: f64| pose(t).rotation() * Vec3::new(0.0, 0.0, l);
        let h = 1e-4;
        let a = (head(t + h) - 2.0 * head(t) + head(t - h)) / (h * h);
        let p = pose(t);
        let f = rotation_zyx(p.yaw, p.pitch, p.roll).transpose() * (a + Vec3::new(0.0, 0.0, G0));
        [f.x, f.y, f.z]
    }

    #[test]
    fn perfect_tracking_has_zero_onset_error_and_unit_correlation() {
        let l = 0.9;
        let amp = 0.04;
        let pose = move |t: f64| {
            EulerPose::new(
                0.0,
                amp * (1.0 - (PI * t).cos()),
                -amp * (1.0 - (0.8 * PI * t).cos()),
            )
        };
        let n = 800;
        let poses: Vec<EulerPose> = (0..n).map(|k| pose(k as f64 * T)).collect();
        let ticks = flight(n, |k, _, o| {
            let p = poses[k];
            let (p1, p2) = (
                if k >= 1 {
                    poses[k - 1]
                } else {
                    EulerPose::HOME
                },
                if k >= 2 {
                    poses[k - 2]
                } else {
                    EulerPose::HOME
                },
            );
            // What the controller computes for the sent motion.
            o.onset_sent = if k >= 1 {
                [
                    l * (p.pitch - 2.0 * p1.pitch + p2.pitch) / (T * T),
                    -l * (p.roll - 2.0 * p1.roll + p2.roll) / (T * T),
                ]
            } else {
                [0.0; 2]
            };
            o.cue.diag.onset_demand = o.onset_sent;
            o.sent_pose = p;
            let f = rigid_body_force(&pose, k as f64 * T, l);
            o.input.specific_force = Vec3::new(f[0], f[1], f[2]);
            0
        });
        let r = report(ticks.clone());
        let roma = r.whole_flight.seat("roma").unwrap();
        assert!(roma.onset_rms_error_demand_mps2.x < 1e-12);
        assert!(roma.onset_rms_error_demand_mps2.y < 1e-12);
        assert_eq!(roma.delay_s.x, Some(0.0));
        assert!(roma.delay_peak_correlation.x.unwrap() > 1.0 - 1e-12);
        let f = &roma.total_specific_force;
        // Only the one-tick lag of the backward second difference remains.
        assert!(f.rms_error_mps2.x < 0.02, "{f:?}");
        assert!(f.rms_error_mps2.y < 0.02, "{f:?}");
        assert!(f.rms_error_mps2.norm < 0.03, "{f:?}");
        assert!(f.correlation.x.unwrap() > 0.999, "{f:?}");
        assert!(f.correlation.y.unwrap() > 0.999, "{f:?}");
        // The still seat misses the whole tilt and rotation signal.
        let still = r.whole_flight.seat(STILL_SEAT).unwrap();
        assert!(
            still.total_specific_force.rms_error_mps2.x > 0.2,
            "{still:?}"
        );
    }

    #[test]
    fn pure_pitch_force_is_tilted_gravity_plus_the_sent_onset() {
        // For pitch alone the exact head motion is `ℓ·β̈ − g·sin β` on x: the
        // tangential term equals the sent onset.
        let l = 0.9;
        let g = Geometry::new(&CabinetConfig::default());
        let mut rows = AlgorithmRows::new(g);
        let mut prev = [EulerPose::HOME; 2];
        for k in 0..300 {
            let p = EulerPose::new(0.0, 0.05 * (1.0 - (0.02 * k as f64).cos()), 0.0);
            let mut r = TickRecord::default();
            r.out.sent_pose = p;
            r.out.onset_sent = [
                l * (p.pitch - 2.0 * prev[0].pitch + prev[1].pitch) / (T * T),
                0.0,
            ];
            prev = [p, prev[0]];
            let row = rows.row(&r);
            let tangential = row.f_seat[0] + G0 * p.pitch.sin();
            assert!((tangential - row.onset[0]).abs() < 1e-9, "{k}");
        }
    }

    #[test]
    fn opposite_sign_onset_counts_wrong_sign_cues() {
        let n = 1000;
        let flipped = report(flight(n, |k, _, o| {
            o.cue.diag.onset_demand = demand(k);
            o.onset_sent = [-demand(k)[0], demand(k)[1]];
            0
        }));
        let want = (0..n)
            .filter(|&k| demand(k)[0].abs() > WRONG_SIGN_THRESHOLD_MPS2)
            .count() as u64;
        assert!(want > n as u64 / 2);
        let roma = flipped.whole_flight.seat("roma").unwrap();
        assert_eq!(roma.false_cues.wrong_sign.x, want);
        assert_eq!(roma.false_cues.wrong_sign.y, 0);
        assert_eq!(
            flipped
                .whole_flight
                .seat(STILL_SEAT)
                .unwrap()
                .false_cues
                .wrong_sign
                .x,
            0
        );
        // Delivered at twice the demand, the right way: no wrong-sign cue,
        // but an error as large as the demand itself.
        let doubled = report(flight(n, |k, _, o| {
            o.cue.diag.onset_demand = demand(k);
            o.onset_sent = [2.0 * demand(k)[0], 2.0 * demand(k)[1]];
            0
        }));
        let roma = doubled.whole_flight.seat("roma").unwrap();
        assert_eq!(roma.false_cues.wrong_sign.x, 0);
        assert!(
            (roma.onset_rms_error_demand_mps2.x - doubled.whole_flight.demand_rms_mps2.x).abs()
                < 1e-12
        );
    }

    #[test]
    fn out_of_bounds_commands_are_violations() {
        let lim = CabinetConfig::default().axis_limits()[0];
        let r = report(flight(200, |k, a, o| {
            if k == 100 && a == Algorithm::Clwf {
                o.cmd.p1 = lim.max + 0.01;
            }
            0
        }));
        let clwf = r.whole_flight.seat("clwf").unwrap();
        assert_eq!(clwf.violations.position, 1);
        // Jumping out and back is also far too fast and too abrupt.
        assert!(clwf.violations.velocity >= 2 && clwf.violations.acceleration >= 2);
        assert_eq!(clwf.violations.ticks, 3, "{:?}", clwf.violations);
        assert_eq!(r.whole_flight.seat("roma").unwrap().violations.ticks, 0);
        assert_eq!(r.violations_total, 3);
        assert!(r
            .findings
            .iter()
            .any(|f| f.starts_with("CLWF: BOUND VIOLATIONS") && f.contains("on 3 ticks")));
        assert!(summary_table(&r).contains("BOUND VIOLATIONS in what was sent: 3 ticks"));
        // A NaN command is not inside anything.
        let r = report(flight(10, |k, a, o| {
            if k == 5 && a == Algorithm::Roma {
                o.cmd.turntable = f64::NAN;
            }
            0
        }));
        assert!(r.whole_flight.seat("roma").unwrap().violations.position >= 1);
        // Too fast inside the stroke: a speed violation only.
        let h = home();
        assert!(h.p1 - 5.0 * 1.5 * lim.v_max * T > lim.min);
        let r = report(flight(16, |k, _, o| {
            o.cmd.p1 = h.p1 - 1.5 * lim.v_max * T * (k as f64 - 10.0).max(0.0);
            0
        }));
        let v = r.whole_flight.seat("roma").unwrap().violations;
        assert_eq!(v.position, 0, "{v:?}");
        assert_eq!(v.velocity, 5, "{v:?}");
    }

    #[test]
    fn the_delay_of_a_shifted_sine_is_recovered() {
        let lag = 7;
        let d = |k: i64| (2.0 * PI * 0.8 * k as f64 * T).sin();
        let r = report(flight(1500, |k, _, o| {
            o.cue.diag.onset_demand = [d(k as i64), 0.0];
            o.onset_sent = [0.6 * d(k as i64 - lag), 0.0];
            0
        }));
        let roma = r.whole_flight.seat("roma").unwrap();
        let got = roma.delay_s.x.unwrap();
        assert!((got - lag as f64 * T).abs() <= T + 1e-12, "{got}");
        assert!(roma.delay_peak_correlation.x.unwrap() > 0.99);
        assert_eq!(roma.delay_s.y, None, "no demand on y");
        // Leading the demand is a negative delay.
        let mut lead = stats::Delay::new(50);
        for k in 0..1500 {
            lead.push(d(k), d(k + 5));
        }
        let (l, _) = lead.value(T, DELAY_MIN_RMS_MPS2);
        assert!((l.unwrap() + 0.05).abs() <= T + 1e-12, "{l:?}");
    }

    #[test]
    fn tilt_rate_above_threshold_without_aircraft_rotation_is_a_false_cue() {
        let fast = 5f64.to_radians();
        let slow = 2f64.to_radians();
        let run = |aircraft_roll_rate: f64| {
            report(flight(300, |k, _, o| {
                let t = (k as f64 - 100.0).clamp(0.0, 100.0) * T;
                o.sent_pose = EulerPose::new(0.0, slow * t, fast * t);
                o.input.angular_velocity = Vec3::new(aircraft_roll_rate, 0.0, 0.0);
                0
            }))
        };
        let r = run(0.0);
        let roma = r.whole_flight.seat("roma").unwrap();
        // The roll ramp moves on ticks 101..=200.
        assert_eq!(roma.false_cues.tilt_rate.roll, 100);
        assert_eq!(roma.false_cues.tilt_rate.pitch, 0, "2°/s is below 3°/s");
        assert!((roma.workspace.peak_abs_roll_rad - fast).abs() < 1e-12);
        // The aircraft rolled as fast: the pilot should feel it.
        let r = run(fast);
        assert_eq!(
            r.whole_flight
                .seat("roma")
                .unwrap()
                .false_cues
                .tilt_rate
                .roll,
            0
        );
    }

    #[test]
    fn slider_use_is_a_fraction_of_the_stroke_from_home() {
        let lim = CabinetConfig::default().axis_limits()[0];
        let h = home();
        let r = report(flight(100, |_, _, o| {
            o.cmd.p2 = h.p2 + 0.5 * (lim.max - h.p2);
            o.cmd.p1 = h.p1 - 0.25 * (h.p1 - lim.min);
            0
        }));
        let w = r.whole_flight.seat("roma").unwrap().workspace;
        assert!((w.slider_peak_fraction - 0.5).abs() < 1e-9, "{w:?}");
        assert!((w.slider_mean_fraction - 0.5).abs() < 1e-9, "{w:?}");
        let still = r.whole_flight.seat(STILL_SEAT).unwrap().workspace;
        assert_eq!(still.slider_peak_fraction, 0.0);
    }

    #[test]
    fn compute_time_percentiles() {
        let mut ticks = flight(100, |_, _, _| 0);
        for (i, t) in ticks.iter_mut().enumerate() {
            t.compute_ns = (i / 2 + 1) as u64;
        }
        let r = report(ticks);
        let c = &r.compute[0];
        assert_eq!(c.algorithm, "roma");
        assert_eq!((c.median_ns, c.p99_ns, c.max_ns), (50, 99, 100));
    }

    #[test]
    fn segments_are_split_in_order_and_named() {
        let r = build(
            &result(
                flight(300, |k, _, o| {
                    let seg = if k < 100 { 2 } else { 1 };
                    if seg == 1 {
                        o.cue.diag.onset_demand = demand(k);
                    }
                    seg
                }),
                &["before", "doublets", "trim"],
            ),
            &CabinetConfig::default(),
        );
        let names: Vec<&str> = r.segments.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["trim", "doublets"]);
        assert_eq!(r.segments[0].ticks, 100);
        assert_eq!(r.segments[1].ticks, 200);
        assert!((r.segments[1].t_start_s - 1.0).abs() < 1e-12);
        assert_eq!(r.segments[0].demand_rms_mps2.x, 0.0);
        assert!(!r.segments[0].onset_content.x && r.segments[1].onset_content.x);
        assert_eq!(r.whole_flight.ticks, 300);
        assert_eq!(r.algorithms, ["roma", "clwf"]);
        // Only the segment with onset content gets a plain-language line.
        assert!(r.findings.iter().any(|f| f.contains("\"doublets\"")));
        assert!(!r.findings.iter().any(|f| f.contains("\"trim\"")));
    }

    #[test]
    fn roma_better_than_both_is_said_so() {
        let r = report(flight(500, |k, a, o| {
            o.cue.diag.onset_demand = demand(k);
            if a == Algorithm::Roma {
                o.onset_sent = [0.9 * demand(k)[0], 0.9 * demand(k)[1]];
            }
            0
        }));
        assert!(
            r.findings.iter().any(|f| f.starts_with(
                "Segment \"only\", onset x: ROMA's error is below CLWF's and the still seat's"
            )),
            "{:#?}",
            r.findings
        );
        assert!(!r.findings.iter().any(|f| f.contains("no better")));
    }

    /// An aircraft input with rotation and force content on every axis.
    fn lively(k: usize, o: &mut TickOut) {
        let t = k as f64 * T;
        o.input.specific_force = Vec3::new(
            1.5 * (0.7 * t).sin(),
            -0.8 * (1.1 * t).sin(),
            G0 + 0.9 * (0.5 * t).cos(),
        );
        o.input.angular_velocity = Vec3::new(
            0.3 * (0.9 * t).sin(),
            0.2 * (0.4 * t).cos(),
            -0.15 * (0.6 * t).sin(),
        );
    }

    #[test]
    fn the_still_seats_perceived_error_is_the_aircrafts_perceived_signal_dead_zoned() {
        let n = 3000;
        let ticks = flight(n, |k, _, o| {
            lively(k, o);
            0
        });
        let r = report(ticks.clone());
        // Independently: the aircraft through the models, minus what a still
        // rider perceives (K·g on z, nothing else), dead-zoned.
        let p = PerceptionParams::default();
        let mut v = Vestibular::new(&p, T).unwrap();
        let thr = perceived::thresholds(&p);
        let still = [0.0, 0.0, p.otolith.gain * G0, 0.0, 0.0, 0.0];
        let mut sum = [0.0; 6];
        for t in ticks.iter().filter(|t| t.algorithm == Algorithm::Roma) {
            let i = &t.out.input;
            let a = perceived::channels(&v.step(&i.specific_force, &i.angular_velocity));
            for c in 0..6 {
                sum[c] += cueing::perception::dead_zone(still[c] - a[c], thr[c]).powi(2);
            }
        }
        let want = sum.map(|x| (x / n as f64).sqrt());
        let got = r.whole_flight.seat(STILL_SEAT).unwrap().perceived;
        for (c, (g, w)) in got.rms_error.to_array().iter().zip(want).enumerate() {
            assert!((g - w).abs() < 1e-9 * (1.0 + w), "channel {c}: {g} vs {w}");
        }
        assert!(
            want.iter().all(|w| *w > 0.0),
            "every channel has content: {want:?}"
        );
        let score = (want
            .iter()
            .zip(thr)
            .map(|(w, t)| (w / t).powi(2))
            .sum::<f64>()
            / 6.0)
            .sqrt();
        assert!((got.score - score).abs() < 1e-9 * score);
        // A still rider feels nothing, so it never gives a false cue on the
        // rotation channels.
        assert_eq!(got.false_cues.ticks.roll + got.false_cues.ticks.pitch, 0);
        assert_eq!(got.correlation.roll, None);
    }

    #[test]
    fn a_seat_that_reproduces_the_aircrafts_rotation_scores_zero_on_rotation() {
        let pose = |k: usize| {
            let t = k as f64 * T;
            EulerPose::new(
                0.3 * (0.5 * t).sin(),
                0.1 * (0.8 * t).sin(),
                -0.12 * (0.6 * t).cos(),
            )
        };
        let at = |k: usize| {
            if k == usize::MAX {
                EulerPose::HOME
            } else {
                pose(k)
            }
        };
        let r = report(flight(3000, |k, _, o| {
            o.sent_pose = pose(k);
            // The aircraft rotates exactly as the seat does (the seat's
            // cockpit angular velocity from its pose history).
            let m = cueing::perception::head_motion(
                &pose(k),
                &at(k.wrapping_sub(1)),
                &at(k.wrapping_sub(2)),
                T,
                0.9,
                0.9,
            );
            o.input.angular_velocity = m.angular_velocity;
            0
        }));
        let roma = r.whole_flight.seat("roma").unwrap().perceived;
        assert_eq!(roma.rms_error.roll, 0.0);
        assert_eq!(roma.rms_error.pitch, 0.0);
        assert_eq!(roma.rms_error.yaw, 0.0);
        assert_eq!(
            roma.false_cues.ticks.roll + roma.false_cues.ticks.pitch + roma.false_cues.ticks.yaw,
            0
        );
        assert!(roma.correlation.roll.unwrap() > 1.0 - 1e-12);
        // The still seat misses that rotation.
        let still = r.whole_flight.seat(STILL_SEAT).unwrap().perceived;
        assert!(still.rms_error.roll > 0.0 && still.rms_error.yaw > 0.0);
    }

    #[test]
    fn head_onset_jerk_and_bound_counts() {
        let cab = CabinetConfig::default();
        let bound = cab.cueing.head_height_pitch_m * cab.cueing.limits.pitch_roll_accel_rad_s2;
        // Onset x: 0 except ticks 10..20 at 0.5·bound, tick 50 at exactly the
        // bound and tick 60 at 2·bound (over); the limiter acts on tick 60.
        let onset = |k: usize| match k {
            10..=19 => 0.5 * bound,
            50 => bound,
            60 => 2.0 * bound,
            _ => 0.0,
        };
        let r = report(flight(1000, |k, a, o| {
            if a == Algorithm::Roma {
                o.onset_sent = [onset(k), -onset(k) / 4.0];
                o.limited = k == 60;
            }
            0
        }));
        let h = r.whole_flight.seat("roma").unwrap().head;
        assert_eq!(h.onset_max_mps2.x, 2.0 * bound);
        assert_eq!(h.onset_max_mps2.y, 0.5 * bound);
        assert_eq!(h.over_bound_ticks, 1, "{h:?}");
        assert_eq!(h.limited_ticks, 1);
        assert_eq!(h.jerk_max_mps3.x, 2.0 * bound / T);
        // 988 zeros, 10 at half the bound, then the bound and twice it: the
        // p99 (rank 990) is half the bound, a value that was sent.
        assert_eq!(h.onset_p99_mps2.x, 0.5 * bound);
        assert_eq!(h.bound_mps2.x, bound);
        let c = r.whole_flight.seat("clwf").unwrap().head;
        assert_eq!((c.over_bound_ticks, c.onset_max_mps2.x), (0, 0.0));
        assert!(r
            .findings
            .iter()
            .any(|f| f.starts_with("ROMA: HEAD ONSET ABOVE THE BOUND on 1 ticks")));
        let score = flight_score(&r, "roma").unwrap();
        assert_eq!((score.head_bound_ticks, score.limited_ticks), (1, 1));
        assert_eq!(score.segment_scores.len(), 1);
        assert_eq!(
            score.perceived_score,
            r.whole_flight.seat("roma").unwrap().perceived.score
        );
        assert!(flight_score(&r, "nope").is_none());
    }

    #[test]
    fn findings_name_segments_where_a_seat_feels_worse_than_the_still_seat() {
        let mut r = report(flight(2000, |k, a, o| {
            lively(k, o);
            if a == Algorithm::Roma {
                // A roll the aircraft does not do.
                o.sent_pose = EulerPose::new(0.0, 0.0, 0.2 * (k as f64 * T).sin());
            }
            0
        }));
        let roma = r.segments[0].seat("roma").unwrap().perceived.score;
        let still = r.segments[0].seat(STILL_SEAT).unwrap().perceived.score;
        assert!(roma > still, "{roma} vs {still}");
        assert!(
            r.findings
                .iter()
                .any(|f| f.starts_with("Segment \"only\": ROMA's perceived score")),
            "{:#?}",
            r.findings
        );
        // Call the worse seat the oracle: the report must say the seat
        // cannot beat the still seat there.
        for seg in std::iter::once(&mut r.whole_flight).chain(r.segments.iter_mut()) {
            for s in &mut seg.seats {
                if s.seat == "roma" {
                    s.seat = "mpc-oracle".into();
                }
            }
        }
        let f = findings::findings(&r);
        assert!(
            f.iter()
                .any(|f| f.contains("this seat cannot beat the still seat in this segment")),
            "{f:#?}"
        );
    }

    #[test]
    fn write_produces_json_markdown_and_plots() {
        let dir = tempfile::tempdir().unwrap();
        let res = result(
            flight(6000, |k, _, o| {
                o.cue.diag.onset_demand = demand(k);
                o.sent_pose.pitch = 0.01 * (k as f64 * T).sin();
                (k >= 3000) as u32
            }),
            &["trim", "doublets"],
        );
        let rep = build(&res, &CabinetConfig::default());
        let files = write(&rep, dir.path()).unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap())
                .unwrap();
        assert_eq!(json["segments"].as_array().unwrap().len(), 2);
        let still = &json["whole_flight"]["seats"][2];
        assert_eq!(still["seat"], "still");
        assert!(still["total_specific_force"]["correlation"]["x"].is_null());
        assert!(still["delay_s"]["x"].is_null());
        for seg in json["segments"]
            .as_array()
            .unwrap()
            .iter()
            .chain([&json["whole_flight"]])
        {
            for seat in seg["seats"].as_array().unwrap() {
                assert!(seat["perceived"]["score"].is_f64(), "{seat}");
                assert!(seat["head"]["over_bound_ticks"].is_u64(), "{seat}");
            }
        }
        let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
        assert!(md.contains("## Findings") && md.contains("doublets") && md.contains("still"));
        for name in [
            "onset_x.svg",
            "onset_y.svg",
            "onset_rms_demand_x.svg",
            "onset_rms_unscaled_y.svg",
            "total_specific_force_x.svg",
            "pitch.svg",
            "roll_rate.svg",
            "yaw.svg",
            "perceived_score.svg",
            "perceived_roll.svg",
        ] {
            let p = dir.path().join("plots").join(name);
            assert!(files.contains(&p), "{name} not written");
            let svg = std::fs::read_to_string(&p).unwrap();
            assert!(svg.contains("(s)") || svg.contains("segment"), "{name}");
            assert!(md.contains(&format!("plots/{name}")));
        }
        let table = summary_table(&rep);
        assert!(table.contains("roma") && table.contains("clwf") && table.contains("still"));
        assert!(
            table.contains("bound violations in what was sent: 0"),
            "{table}"
        );
    }
}
