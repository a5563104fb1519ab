//! The report of a flight: how well each cueing algorithm did, per flight
//! segment and for the whole flight, beside a seat that never moves.
//!
//! [`build`] computes a [`Report`] from a [`PipelineResult`] (pure, no I/O);
//! [`write`] puts `report.json`, `report.md` and SVG plots (`plots/*.svg`)
//! in a directory; [`summary_table`] is the short table for the terminal.
//!
//! # Seats
//!
//! Every algorithm in the result (`roma`, `clwf`) is scored on **what was
//! sent** to the motors (after the limiter), and beside them the **still
//! seat** (`still`): a seat that never moves, so it delivers zero onset
//! acceleration and a constant `[0, 0, g]` of specific force. SPEC 5.1: an
//! algorithm whose error is above the still seat's is adding false cues.
//! The reference (input, onset demand) of the still seat is that of the first
//! algorithm in the result; all algorithms share the same filters.
//!
//! # Metric definitions (platform frame P: x fwd, y left, z up; SI units)
//!
//! Ticks `k` are the control ticks of one algorithm, period `T`
//! (`cueing.period_s`); finite differences run over the whole flight, so a
//! segment boundary never creates a step. Before the first tick the seat
//! rests at home (as the controller's limiters start there).
//!
//! 1. **Onset RMS error** (SPEC 6), x and y:
//!    `sqrt(mean_k (o_k − r_k)²)` with `o` the onset acceleration the sent
//!    motion delivers at the head (`TickOut::onset_sent`:
//!    `ℓ_pitch·β̈`, `−ℓ_roll·γ̈`) and `r` either the scaled onset demand
//!    `â_hp` (`diag.onset_demand`: did the algorithm do what it was asked)
//!    or the unscaled high-passed vehicle specific force
//!    (`diag.onset_unscaled`: what the pilot would have felt in the
//!    aircraft). The still seat's error is the RMS of the reference itself.
//! 2. **Total specific force at the head**: the seat delivers, in the seat's
//!    own frame (the pilot's body axes), gravity seen in the tilted seat plus
//!    the head's acceleration from rotating about the pivot, the head being
//!    `ℓ_pitch` / `ℓ_roll` above it:
//!
//!    ```text
//!    f_x = −g·sin β                + ℓ_pitch·β̈
//!    f_y =  g·cos β·sin γ          − ℓ_roll·γ̈
//!    f_z =  g·cos β·cos γ          − ℓ_pitch·β̇² − ℓ_roll·γ̇²
//!    ```
//!
//!    (`R(α,β,γ)ᵀ·[0,0,g]` is the third row of `R`; the tangential terms
//!    `ℓ·θ̈` and the centripetal terms `ℓ·θ̇²`, toward the pivot, are exact for
//!    rotation in one plane and neglect the pitch–roll coupling terms, which
//!    are of second order in the angles; yaw about the vertical does not
//!    change either). Here `β̈_k = (β_k − 2β_(k−1) + β_(k−2))/T²` (so the x and
//!    y tangential terms equal `onset_sent`), `β̇_k = (β_k − β_(k−1))/T` and
//!    the gravity term uses `β_k`, `γ_k` of the sent pose. This shows what
//!    SPEC 6 warns of: tilting about an offset pivot also tilts gravity,
//!    which fights the onset cue (a nose-down pitch acceleration pushes the
//!    head forward, the nose-down tilt it leaves behind reads as braking).
//!    The error against the aircraft's reference specific force
//!    (`input.specific_force`) is given as RMS on x, y and as the RMS of the
//!    3-D error norm `‖f_ref − f_seat‖` (z included: the seat cannot heave,
//!    so the norm error never goes below the reference's heave content).
//!    **Correlation** is Pearson's r between reference and delivered, per
//!    axis; `null` when either series is constant (standard deviation below
//!    `1e-12·(1 + |mean|)`), as it always is for the still seat.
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
//!    median, 99th percentile (nearest rank) and maximum.
//!
//! A segment has **onset content** on an axis when its scaled demand RMS on
//! that axis is above [`ONSET_CONTENT_RMS_MPS2`] (about the otolith
//! threshold); `report.md` then says plainly whether ROMA's onset error is
//! below CLWF's and the still seat's.

use crate::config::CabinetConfig;
use crate::pipeline::PipelineResult;
use crate::plot::{bar_chart, line_chart, BarSeries, PlotError, Series};
use crate::tick::{algorithm_name, TickRecord};
use cueing::frames::{EulerPose, G0};
use cueing::limiter::AxisLimits;
use cueing::Algorithm;
use serde::Serialize;
use std::fmt::Write as _;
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
    /// `roma`, `clwf` or `still`.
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
}

// ---------------------------------------------------------------------------
// Per-tick derived data.

/// What the report needs of the cabinet.
#[derive(Debug, Clone, Copy)]
struct Geometry {
    period: f64,
    l_pitch: f64,
    l_roll: f64,
    limits: [AxisLimits; 3],
    home: Option<[f64; 3]>,
    tilt_rate: f64,
}

impl Geometry {
    fn new(cabinet: &CabinetConfig) -> Self {
        let home = cabinet
            .soft_seat()
            .ok()
            .and_then(|s| s.inverse(&EulerPose::HOME).ok())
            .map(|m| [m.p1, m.p2, m.turntable]);
        Self {
            period: cabinet.cueing.period_s,
            l_pitch: cabinet.cueing.head_height_pitch_m,
            l_roll: cabinet.cueing.head_height_roll_m,
            limits: cabinet.axis_limits(),
            home,
            tilt_rate: cabinet.cueing.tilt.rate_limit_rad_s,
        }
    }
}

/// One tick of one seat, with everything the metrics use.
#[derive(Debug, Clone, Copy)]
struct Row {
    t: f64,
    segment: u32,
    demand: [f64; 2],
    unscaled: [f64; 2],
    onset: [f64; 2],
    f_ref: [f64; 3],
    f_seat: [f64; 3],
    w_ref: [f64; 3],
    pose: EulerPose,
    rate: EulerPose,
    slider_fraction: [f64; 2],
    violation: [bool; 3],
    limited: bool,
    ik_failed: bool,
}

/// Euler rates and accelerations of a pose sequence by backward
/// differences at `period`, the seat resting at home before the first.
fn pose_derivatives(poses: &[EulerPose], period: f64) -> Vec<(EulerPose, EulerPose)> {
    let mut prev = [EulerPose::HOME; 2];
    let d = |a: f64, b: f64| (a - b) / period;
    let dd = |a: f64, b: f64, c: f64| (a - 2.0 * b + c) / (period * period);
    poses
        .iter()
        .map(|p| {
            let [p1, p2] = prev;
            let rate = EulerPose::new(d(p.yaw, p1.yaw), d(p.pitch, p1.pitch), d(p.roll, p1.roll));
            let acc = EulerPose::new(
                dd(p.yaw, p1.yaw, p2.yaw),
                dd(p.pitch, p1.pitch, p2.pitch),
                dd(p.roll, p1.roll, p2.roll),
            );
            prev = [*p, p1];
            (rate, acc)
        })
        .collect()
}

/// Specific force at the head of a seat at `pose` moving with Euler rates
/// `rate` and accelerations `acc` (seat frame, m/s²; see the module docs).
fn seat_specific_force(
    pose: &EulerPose,
    rate: &EulerPose,
    acc: &EulerPose,
    l_pitch: f64,
    l_roll: f64,
) -> [f64; 3] {
    let (sb, cb) = pose.pitch.sin_cos();
    let (sg, cg) = pose.roll.sin_cos();
    [
        -G0 * sb + l_pitch * acc.pitch,
        G0 * cb * sg - l_roll * acc.roll,
        G0 * cb * cg - l_pitch * rate.pitch * rate.pitch - l_roll * rate.roll * rate.roll,
    ]
}

fn reference(r: &TickRecord) -> ([f64; 2], [f64; 2], [f64; 3], [f64; 3]) {
    let i = &r.out.input;
    let d = &r.out.cue.diag;
    let f = i.specific_force;
    let w = i.angular_velocity;
    (
        d.onset_demand,
        d.onset_unscaled,
        [f.x, f.y, f.z],
        [w.x, w.y, w.z],
    )
}

/// The rows of one algorithm's records (in tick order).
fn algorithm_rows(recs: &[&TickRecord], g: &Geometry) -> Vec<Row> {
    let poses: Vec<EulerPose> = recs.iter().map(|r| r.out.sent_pose).collect();
    let derivs = pose_derivatives(&poses, g.period);
    let home = g.home.unwrap_or_else(|| {
        recs.first()
            .map(|r| [r.out.cmd.p1, r.out.cmd.p2, r.out.cmd.turntable])
            .unwrap_or([0.0; 3])
    });
    let mut prev = [home, home];
    let t = g.period;
    let tol = BOUND_RELATIVE_TOLERANCE;
    recs.iter()
        .zip(derivs)
        .map(|(r, (rate, acc))| {
            let o = &r.out;
            let c = [o.cmd.p1, o.cmd.p2, o.cmd.turntable];
            let mut violation = [false; 3];
            for (i, lim) in g.limits.iter().enumerate() {
                let x = c[i];
                let v = (x - prev[0][i]) / t;
                let a = (x - 2.0 * prev[0][i] + prev[1][i]) / (t * t);
                let inside =
                    x >= lim.min - tol * lim.min.abs() && x <= lim.max + tol * lim.max.abs();
                violation[0] |= !inside;
                violation[1] |= !at_most(v.abs(), lim.v_max * (1.0 + tol));
                violation[2] |= !at_most(a.abs(), lim.a_max * (1.0 + tol));
            }
            prev = [c, prev[0]];
            let mut slider_fraction = [0.0; 2];
            for (i, f) in slider_fraction.iter_mut().enumerate() {
                let lim = &g.limits[i];
                let e = c[i] - home[i];
                let avail = if e >= 0.0 {
                    lim.max - home[i]
                } else {
                    home[i] - lim.min
                };
                *f = if avail > 0.0 {
                    e.abs() / avail
                } else if e == 0.0 {
                    0.0
                } else {
                    f64::INFINITY
                };
            }
            let (demand, unscaled, f_ref, w_ref) = reference(r);
            Row {
                t: o.t_s,
                segment: r.segment,
                demand,
                unscaled,
                onset: o.onset_sent,
                f_ref,
                f_seat: seat_specific_force(&o.sent_pose, &rate, &acc, g.l_pitch, g.l_roll),
                w_ref,
                pose: o.sent_pose,
                rate,
                slider_fraction,
                violation,
                limited: o.limited,
                ik_failed: o.ik_failed,
            }
        })
        .collect()
}

/// The still seat's rows on the reference of `recs`.
fn still_rows(recs: &[&TickRecord]) -> Vec<Row> {
    recs.iter()
        .map(|r| {
            let (demand, unscaled, f_ref, w_ref) = reference(r);
            Row {
                t: r.out.t_s,
                segment: r.segment,
                demand,
                unscaled,
                onset: [0.0; 2],
                f_ref,
                f_seat: [0.0, 0.0, G0],
                w_ref,
                pose: EulerPose::HOME,
                rate: EulerPose::HOME,
                slider_fraction: [0.0; 2],
                violation: [false; 3],
                limited: false,
                ik_failed: false,
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------
// Statistics.

/// `x ≤ limit`; false when either is NaN (a NaN is never within a bound).
fn at_most(x: f64, limit: f64) -> bool {
    x <= limit
}

/// `a < b`; false when either is NaN (a NaN error is never better).
fn below(a: f64, b: f64) -> bool {
    a < b
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        (s / n as f64).sqrt()
    }
}

/// Pearson's r; `None` when a series is constant or too short.
fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len().min(b.len());
    if n < 2 {
        return None;
    }
    let ma = a[..n].iter().sum::<f64>() / n as f64;
    let mb = b[..n].iter().sum::<f64>() / n as f64;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a[..n].iter().zip(&b[..n]) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    let sd = |s: f64| (s / n as f64).sqrt();
    if !(sd(saa) > 1e-12 * (1.0 + ma.abs()) && sd(sbb) > 1e-12 * (1.0 + mb.abs())) {
        return None;
    }
    Some((sab / (saa * sbb).sqrt()).clamp(-1.0, 1.0))
}

/// Lag (s) maximising the normalised cross-correlation of `d` and `o`, and
/// the peak; see the module docs.
fn delay(d: &[f64], o: &[f64], period: f64) -> (Option<f64>, Option<f64>) {
    let n = d.len().min(o.len());
    if n < 2
        || !at_most(DELAY_MIN_RMS_MPS2, rms(d.iter().copied()))
        || !below(1e-12, rms(o.iter().copied()))
    {
        return (None, None);
    }
    let max_lag = ((DELAY_WINDOW_S / period).round() as usize).min(n / 2) as i64;
    let mut best: Option<(i64, f64)> = None;
    for step in 0..=2 * max_lag {
        // 0, 1, −1, 2, −2, …: ties go to the smallest |lag|.
        let lag = if step % 2 == 1 {
            (step + 1) / 2
        } else {
            -(step / 2)
        };
        let (k0, k1) = if lag >= 0 {
            (0, n as i64 - lag)
        } else {
            (-lag, n as i64)
        };
        let (mut sdo, mut sdd, mut soo) = (0.0, 0.0, 0.0);
        for k in k0..k1 {
            let a = d[k as usize];
            let b = o[(k + lag) as usize];
            sdo += a * b;
            sdd += a * a;
            soo += b * b;
        }
        if sdd > 0.0 && soo > 0.0 {
            let r = sdo / (sdd * soo).sqrt();
            if best.is_none_or(|(_, b)| r > b) {
                best = Some((lag, r));
            }
        }
    }
    match best {
        Some((lag, r)) => (Some(lag as f64 * period), Some(r)),
        None => (None, None),
    }
}

/// Nearest-rank percentile `q` in (0, 1] of sorted values.
fn percentile(sorted: &[u64], q: f64) -> u64 {
    if sorted.is_empty() {
        return 0;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

fn seat_metrics(seat: &str, rows: &[&Row], g: &Geometry) -> SeatMetrics {
    let col = |f: &dyn Fn(&Row) -> f64| rows.iter().map(|r| f(r)).collect::<Vec<f64>>();
    let err = |i: usize, reference: &dyn Fn(&Row) -> [f64; 2]| {
        rms(rows.iter().map(|r| r.onset[i] - reference(r)[i]))
    };
    let xy = |f: &dyn Fn(usize) -> f64| Xy { x: f(0), y: f(1) };
    let onset_rms_error_demand_mps2 = xy(&|i| err(i, &|r| r.demand));
    let onset_rms_error_unscaled_mps2 = xy(&|i| err(i, &|r| r.unscaled));
    let onset_rms_delivered_mps2 = xy(&|i| rms(rows.iter().map(|r| r.onset[i])));
    let f_err = |i: usize| rms(rows.iter().map(|r| r.f_ref[i] - r.f_seat[i]));
    let norm = rms(rows.iter().map(|r| {
        let e: f64 = (0..3).map(|i| (r.f_ref[i] - r.f_seat[i]).powi(2)).sum();
        e.sqrt()
    }));
    let corr = |i: usize| pearson(&col(&|r| r.f_ref[i]), &col(&|r| r.f_seat[i]));
    let delays = [0, 1].map(|i| delay(&col(&|r| r.demand[i]), &col(&|r| r.onset[i]), g.period));
    let th = WRONG_SIGN_THRESHOLD_MPS2;
    let wrong = |i: usize| {
        rows.iter()
            .filter(|r| {
                let (d, o) = (r.demand[i], r.onset[i]);
                d.abs() > th && o.abs() > th && d.signum() != o.signum()
            })
            .count() as u64
    };
    let tr = g.tilt_rate;
    let tilt = |rate: &dyn Fn(&Row) -> f64, w: &dyn Fn(&Row) -> f64| {
        rows.iter()
            .filter(|r| rate(r).abs() > tr * (1.0 + BOUND_RELATIVE_TOLERANCE) && w(r).abs() <= tr)
            .count() as u64
    };
    let peak = |f: &dyn Fn(&Row) -> f64| rows.iter().map(|r| f(r).abs()).fold(0.0, f64::max);
    let slider_mean = |i: usize| {
        if rows.is_empty() {
            0.0
        } else {
            rows.iter().map(|r| r.slider_fraction[i]).sum::<f64>() / rows.len() as f64
        }
    };
    let mut violations = Violations::default();
    for r in rows {
        let [p, v, a] = r.violation;
        violations.ticks += (p || v || a) as u64;
        violations.position += p as u64;
        violations.velocity += v as u64;
        violations.acceleration += a as u64;
    }
    SeatMetrics {
        seat: seat.to_string(),
        onset_rms_error_demand_mps2,
        onset_rms_error_unscaled_mps2,
        onset_rms_delivered_mps2,
        total_specific_force: TotalForceMetrics {
            rms_error_mps2: ForceError {
                x: f_err(0),
                y: f_err(1),
                norm,
            },
            correlation: Xy {
                x: corr(0),
                y: corr(1),
            },
        },
        delay_s: Xy {
            x: delays[0].0,
            y: delays[1].0,
        },
        delay_peak_correlation: Xy {
            x: delays[0].1,
            y: delays[1].1,
        },
        false_cues: FalseCues {
            wrong_sign: Xy {
                x: wrong(0),
                y: wrong(1),
            },
            tilt_rate: PitchRoll {
                pitch: tilt(&|r| r.rate.pitch, &|r| r.w_ref[1]),
                roll: tilt(&|r| r.rate.roll, &|r| r.w_ref[0]),
            },
        },
        workspace: WorkspaceUse {
            slider_peak_fraction: peak(&|r| r.slider_fraction[0])
                .max(peak(&|r| r.slider_fraction[1])),
            slider_mean_fraction: slider_mean(0).max(slider_mean(1)),
            peak_abs_pitch_rad: peak(&|r| r.pose.pitch),
            peak_abs_roll_rad: peak(&|r| r.pose.roll),
            peak_abs_yaw_rad: peak(&|r| r.pose.yaw),
        },
        violations,
        limited_ticks: rows.iter().filter(|r| r.limited).count() as u64,
        ik_failed_ticks: rows.iter().filter(|r| r.ik_failed).count() as u64,
    }
}

// ---------------------------------------------------------------------------
// Building the report.

/// The algorithms of a result in run order, and each one's records.
fn split(result: &PipelineResult) -> Vec<(Algorithm, Vec<&TickRecord>)> {
    let mut out: Vec<(Algorithm, Vec<&TickRecord>)> = Vec::new();
    for r in &result.ticks {
        match out.iter_mut().find(|(a, _)| *a == r.algorithm) {
            Some((_, v)) => v.push(r),
            None => out.push((r.algorithm, vec![r])),
        }
    }
    out
}

fn segment_name(result: &PipelineResult, k: u32) -> String {
    result
        .script
        .segments
        .get(k as usize)
        .filter(|s| !s.is_empty())
        .cloned()
        .unwrap_or_else(|| format!("segment {k}"))
}

fn segment_report(
    segment: Option<u32>,
    name: String,
    seats: &[(&str, Vec<Row>)],
    g: &Geometry,
) -> SegmentReport {
    let pick = |rows: &[Row]| -> Vec<Row> {
        rows.iter()
            .filter(|r| segment.is_none_or(|s| r.segment == s))
            .copied()
            .collect()
    };
    let base = seats.first().map(|(_, r)| pick(r)).unwrap_or_default();
    let demand_rms_mps2 = Xy {
        x: rms(base.iter().map(|r| r.demand[0])),
        y: rms(base.iter().map(|r| r.demand[1])),
    };
    let unscaled_rms_mps2 = Xy {
        x: rms(base.iter().map(|r| r.unscaled[0])),
        y: rms(base.iter().map(|r| r.unscaled[1])),
    };
    let metrics = seats
        .iter()
        .map(|(name, rows)| {
            let picked = pick(rows);
            let refs: Vec<&Row> = picked.iter().collect();
            seat_metrics(name, &refs, g)
        })
        .collect();
    SegmentReport {
        segment,
        name,
        t_start_s: base.first().map_or(f64::NAN, |r| r.t),
        t_end_s: base.last().map_or(f64::NAN, |r| r.t),
        ticks: base.len(),
        demand_rms_mps2,
        unscaled_rms_mps2,
        onset_content: Xy {
            x: demand_rms_mps2.x > ONSET_CONTENT_RMS_MPS2,
            y: demand_rms_mps2.y > ONSET_CONTENT_RMS_MPS2,
        },
        seats: metrics,
    }
}

/// Computes the report of a flight (pure: no I/O).
pub fn build(result: &PipelineResult, cabinet: &CabinetConfig) -> Report {
    let g = Geometry::new(cabinet);
    let runs = split(result);
    let mut seats: Vec<(&str, Vec<Row>)> = runs
        .iter()
        .map(|(a, recs)| (algorithm_name(*a), algorithm_rows(recs, &g)))
        .collect();
    if let Some((_, recs)) = runs.first() {
        seats.push((STILL_SEAT, still_rows(recs)));
    }
    let mut order: Vec<u32> = Vec::new();
    if let Some((_, rows)) = seats.first() {
        for r in rows {
            if !order.contains(&r.segment) {
                order.push(r.segment);
            }
        }
    }
    let whole_flight = segment_report(None, "whole flight".into(), &seats, &g);
    let segments: Vec<SegmentReport> = order
        .iter()
        .map(|&k| segment_report(Some(k), segment_name(result, k), &seats, &g))
        .collect();
    let compute = runs
        .iter()
        .map(|(a, recs)| {
            let mut ns: Vec<u64> = recs.iter().map(|r| r.compute_ns).collect();
            ns.sort_unstable();
            ComputeStats {
                algorithm: algorithm_name(*a).to_string(),
                median_ns: percentile(&ns, 0.5),
                p99_ns: percentile(&ns, 0.99),
                max_ns: ns.last().copied().unwrap_or(0),
            }
        })
        .collect();
    let violations_total = whole_flight
        .seats
        .iter()
        .filter(|s| s.seat != STILL_SEAT)
        .map(|s| s.violations.ticks)
        .sum();
    let mut report = Report {
        script: result.script.name.clone(),
        aircraft: result.script.aircraft.clone(),
        period_s: g.period,
        head_height_pitch_m: g.l_pitch,
        head_height_roll_m: g.l_roll,
        algorithms: runs
            .iter()
            .map(|(a, _)| algorithm_name(*a).to_string())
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
    };
    report.findings = findings(&report);
    report
}

impl SegmentReport {
    /// The metrics of the seat named `name`, if it ran.
    pub fn seat(&self, name: &str) -> Option<&SeatMetrics> {
        self.seats.iter().find(|s| s.seat == name)
    }
}

/// The plain-language lines of a report.
fn findings(report: &Report) -> Vec<String> {
    let mut out = Vec::new();
    for s in report
        .whole_flight
        .seats
        .iter()
        .filter(|s| s.seat != STILL_SEAT)
    {
        let v = &s.violations;
        out.push(if v.ticks == 0 {
            format!(
                "{}: no bound violations in what was sent (0 ticks outside position, speed or acceleration limits).",
                s.seat.to_uppercase()
            )
        } else {
            format!(
                "{}: BOUND VIOLATIONS in what was sent on {} ticks (position {}, speed {}, acceleration {}).",
                s.seat.to_uppercase(),
                v.ticks,
                v.position,
                v.velocity,
                v.acceleration
            )
        });
    }
    let axes = [("x", 0usize), ("y", 1usize)];
    let pick = |m: &Xy<f64>, i: usize| if i == 0 { m.x } else { m.y };
    let mut any_content = false;
    for seg in &report.segments {
        let (Some(roma), Some(still)) = (seg.seat("roma"), seg.seat(STILL_SEAT)) else {
            continue;
        };
        let clwf = seg.seat("clwf");
        for (axis, i) in axes {
            let content = if i == 0 {
                seg.onset_content.x
            } else {
                seg.onset_content.y
            };
            if !content {
                continue;
            }
            any_content = true;
            let r = pick(&roma.onset_rms_error_demand_mps2, i);
            let st = pick(&still.onset_rms_error_demand_mps2, i);
            let c = clwf.map(|c| pick(&c.onset_rms_error_demand_mps2, i));
            let mut worse = Vec::new();
            if let Some(c) = c {
                if !below(r, c) {
                    worse.push("CLWF");
                }
            }
            if !below(r, st) {
                worse.push("the still seat");
            }
            let numbers = match c {
                Some(c) => format!("ROMA {r:.3} m/s², CLWF {c:.3}, still seat {st:.3}"),
                None => format!("ROMA {r:.3} m/s², still seat {st:.3}"),
            };
            out.push(if worse.is_empty() {
                format!(
                    "Segment \"{}\", onset {axis}: ROMA's error is below {} ({numbers}).",
                    seg.name,
                    if c.is_some() {
                        "CLWF's and the still seat's"
                    } else {
                        "the still seat's"
                    }
                )
            } else {
                format!(
                    "ROMA no better than {} in segment \"{}\", onset {axis} ({numbers}).",
                    worse.join(" or "),
                    seg.name
                )
            });
        }
    }
    if !any_content && report.whole_flight.seat("roma").is_some() {
        out.push(format!(
            "No segment has onset content (scaled demand RMS above {ONSET_CONTENT_RMS_MPS2} m/s²): the onset comparison says nothing about this flight."
        ));
    }
    let w = &report.whole_flight;
    if let Some(still) = w.seat(STILL_SEAT) {
        for s in w.seats.iter().filter(|s| s.seat != STILL_SEAT) {
            let e = &s.total_specific_force.rms_error_mps2;
            let b = &still.total_specific_force.rms_error_mps2;
            let cmp = |a: f64, b: f64| if a < b { "below" } else { "NOT below" };
            out.push(format!(
                "{}: total specific force error at the head, whole flight: x {:.3} m/s² ({} the still seat's {:.3}), y {:.3} ({} {:.3}).",
                s.seat.to_uppercase(),
                e.x,
                cmp(e.x, b.x),
                b.x,
                e.y,
                cmp(e.y, b.y),
                b.y
            ));
        }
    }
    for c in &report.compute {
        out.push(format!(
            "{}: controller tick (cueing + kinematics + limiter) median {:.2} µs, p99 {:.2} µs, max {:.2} µs ({} 1 µs at the p99).",
            c.algorithm.to_uppercase(),
            c.median_ns as f64 / 1e3,
            c.p99_ns as f64 / 1e3,
            c.max_ns as f64 / 1e3,
            if c.p99_ns < 1000 { "under" } else { "NOT under" }
        ));
    }
    out
}

// ---------------------------------------------------------------------------
// Text output.

fn num(v: f64, prec: usize) -> String {
    if v.is_finite() {
        format!("{v:.prec$}")
    } else {
        "—".into()
    }
}

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or_else(|| "—".into(), |v| num(v, prec))
}

/// The short fixed-width whole-flight table for the terminal.
pub fn summary_table(report: &Report) -> String {
    let mut s = String::new();
    let w = &report.whole_flight;
    let _ = writeln!(
        s,
        "{:<6} {:>17} {:>17} {:>15} {:>5} {:>18}",
        "seat", "onset err x/y", "vs unscaled x/y", "corr f x/y", "viol", "compute med/p99"
    );
    let _ = writeln!(
        s,
        "{:<6} {:>17} {:>17} {:>15} {:>5} {:>18}",
        "", "(m/s²)", "(m/s²)", "", "ticks", "(µs)"
    );
    for m in &w.seats {
        let c = report.compute.iter().find(|c| c.algorithm == m.seat);
        let compute = c.map_or_else(
            || "—".to_string(),
            |c| {
                format!(
                    "{:.2} / {:.2}",
                    c.median_ns as f64 / 1e3,
                    c.p99_ns as f64 / 1e3
                )
            },
        );
        let e = &m.onset_rms_error_demand_mps2;
        let u = &m.onset_rms_error_unscaled_mps2;
        let k = &m.total_specific_force.correlation;
        let _ = writeln!(
            s,
            "{:<6} {:>17} {:>17} {:>15} {:>5} {:>18}",
            m.seat,
            format!("{} / {}", num(e.x, 3), num(e.y, 3)),
            format!("{} / {}", num(u.x, 3), num(u.y, 3)),
            format!("{} / {}", opt(k.x, 2), opt(k.y, 2)),
            m.violations.ticks,
            compute
        );
    }
    let _ = writeln!(
        s,
        "{}",
        if report.violations_total == 0 {
            "bound violations in what was sent: 0".to_string()
        } else {
            format!(
                "BOUND VIOLATIONS in what was sent: {} ticks",
                report.violations_total
            )
        }
    );
    s
}

fn markdown(report: &Report, plots: &[PathBuf]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Flight report: {}\n", report.script);
    let _ = writeln!(
        s,
        "Aircraft `{}`, control period {} s, head {} m (pitch) / {} m (roll) above the pivot, {} ticks over {:.1}–{:.1} s, algorithms: {}. \
         The still seat never moves (zero onset, constant 1 g up): an algorithm above it adds false cues.\n",
        report.aircraft,
        report.period_s,
        report.head_height_pitch_m,
        report.head_height_roll_m,
        report.whole_flight.ticks,
        report.whole_flight.t_start_s,
        report.whole_flight.t_end_s,
        report.algorithms.join(", ")
    );
    let _ = writeln!(s, "## Findings\n");
    for f in &report.findings {
        let _ = writeln!(s, "- {f}");
    }
    let _ = writeln!(s, "\n## Whole flight\n");
    whole_table(&mut s, &report.whole_flight);
    let _ = writeln!(s, "\n## Compute time per controller tick\n");
    let _ = writeln!(
        s,
        "| algorithm | median (µs) | p99 (µs) | max (µs) |\n|---|---:|---:|---:|"
    );
    for c in &report.compute {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.3} |",
            c.algorithm,
            c.median_ns as f64 / 1e3,
            c.p99_ns as f64 / 1e3,
            c.max_ns as f64 / 1e3
        );
    }
    let _ = writeln!(s, "\n## Segments\n");
    let _ = writeln!(
        s,
        "Onset RMS error (m/s²) against the scaled demand and against the unscaled high-passed specific force; \
         total specific force RMS error norm (m/s²); wrong-sign and tilt-rate false cues (ticks); violations (ticks).\n"
    );
    let _ = writeln!(
        s,
        "| segment | t (s) | demand RMS x/y | seat | err x | err y | err unscaled x | err unscaled y | total f err norm | corr x | corr y | wrong sign x/y | tilt rate p/r | viol |"
    );
    let _ = writeln!(
        s,
        "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for seg in &report.segments {
        for (j, m) in seg.seats.iter().enumerate() {
            let (name, t, d) = if j == 0 {
                (
                    format!("{} ({})", seg.name, seg.segment.unwrap_or_default()),
                    format!("{:.1}–{:.1}", seg.t_start_s, seg.t_end_s),
                    format!(
                        "{} / {}",
                        num(seg.demand_rms_mps2.x, 3),
                        num(seg.demand_rms_mps2.y, 3)
                    ),
                )
            } else {
                Default::default()
            };
            let f = &m.false_cues;
            let _ = writeln!(
                s,
                "| {name} | {t} | {d} | {} | {} | {} | {} | {} | {} | {} | {} | {}/{} | {}/{} | {} |",
                m.seat,
                num(m.onset_rms_error_demand_mps2.x, 3),
                num(m.onset_rms_error_demand_mps2.y, 3),
                num(m.onset_rms_error_unscaled_mps2.x, 3),
                num(m.onset_rms_error_unscaled_mps2.y, 3),
                num(m.total_specific_force.rms_error_mps2.norm, 3),
                opt(m.total_specific_force.correlation.x, 3),
                opt(m.total_specific_force.correlation.y, 3),
                f.wrong_sign.x,
                f.wrong_sign.y,
                f.tilt_rate.pitch,
                f.tilt_rate.roll,
                m.violations.ticks
            );
        }
    }
    let t = &report.thresholds;
    let _ = writeln!(s, "\n## Definitions\n");
    let _ = writeln!(
        s,
        "- Delivered onset: `ℓ_pitch·β̈`, `−ℓ_roll·γ̈` of the sent pose (backward second differences at T).\n\
         - Total specific force at the head (seat frame): `f = g·[−sin β, cos β·sin γ, cos β·cos γ] + [ℓ_pitch·β̈, −ℓ_roll·γ̈, −ℓ_pitch·β̇² − ℓ_roll·γ̇²]`, \
           against the aircraft's specific force at the head; correlation is Pearson's r, `—` when a series is constant.\n\
         - Delay: lag within ±{} s maximising the normalised cross-correlation of delivered onset and scaled demand (positive: the seat lags); `—` when the demand RMS is below {} m/s² or nothing is delivered.\n\
         - Wrong-sign cue: |demand| > {} m/s² and the delivered onset of the opposite sign, |onset| > {} m/s².\n\
         - Tilt-rate false cue: sent |pitch rate| (|roll rate|) above {:.4} rad/s ({:.2}°/s) while the aircraft's |ω_y| (|ω_x|) is at or below it.\n\
         - Slider use: excursion from home over the stroke available from home in that direction (1 = at the soft stop).\n\
         - Violation: a sent axis outside [min, max], |v| > v_max or |a| > a_max (backward differences at T, relative tolerance {:e}).\n\
         - Onset content: scaled demand RMS above {} m/s² on that axis.",
        t.delay_window_s,
        t.delay_min_rms_mps2,
        t.wrong_sign_mps2,
        t.wrong_sign_mps2,
        t.tilt_rate_radps,
        t.tilt_rate_radps.to_degrees(),
        t.bound_relative_tolerance,
        t.onset_content_rms_mps2
    );
    if !plots.is_empty() {
        let _ = writeln!(s, "\n## Plots\n");
        for p in plots {
            if let Some(name) = p.file_name().and_then(|n| n.to_str()) {
                let _ = writeln!(s, "![{name}](plots/{name})");
            }
        }
    }
    s
}

fn whole_table(s: &mut String, w: &SegmentReport) {
    let _ = writeln!(
        s,
        "Scaled demand RMS x {} / y {} m/s²; unscaled high-passed specific force RMS x {} / y {} m/s².\n",
        num(w.demand_rms_mps2.x, 3),
        num(w.demand_rms_mps2.y, 3),
        num(w.unscaled_rms_mps2.x, 3),
        num(w.unscaled_rms_mps2.y, 3)
    );
    let header: Vec<&str> = w.seats.iter().map(|m| m.seat.as_str()).collect();
    let _ = writeln!(s, "| metric | {} |", header.join(" | "));
    let _ = writeln!(s, "|---|{}", "---:|".repeat(header.len()));
    let row = |s: &mut String, label: &str, f: &dyn Fn(&SeatMetrics) -> String| {
        let cells: Vec<String> = w.seats.iter().map(f).collect();
        let _ = writeln!(s, "| {label} | {} |", cells.join(" | "));
    };
    row(s, "onset RMS error x vs demand (m/s²)", &|m| {
        num(m.onset_rms_error_demand_mps2.x, 3)
    });
    row(s, "onset RMS error y vs demand (m/s²)", &|m| {
        num(m.onset_rms_error_demand_mps2.y, 3)
    });
    row(s, "onset RMS error x vs unscaled (m/s²)", &|m| {
        num(m.onset_rms_error_unscaled_mps2.x, 3)
    });
    row(s, "onset RMS error y vs unscaled (m/s²)", &|m| {
        num(m.onset_rms_error_unscaled_mps2.y, 3)
    });
    row(s, "delivered onset RMS x / y (m/s²)", &|m| {
        format!(
            "{} / {}",
            num(m.onset_rms_delivered_mps2.x, 3),
            num(m.onset_rms_delivered_mps2.y, 3)
        )
    });
    row(s, "total f RMS error x (m/s²)", &|m| {
        num(m.total_specific_force.rms_error_mps2.x, 3)
    });
    row(s, "total f RMS error y (m/s²)", &|m| {
        num(m.total_specific_force.rms_error_mps2.y, 3)
    });
    row(s, "total f RMS error norm (m/s²)", &|m| {
        num(m.total_specific_force.rms_error_mps2.norm, 3)
    });
    row(s, "total f correlation x / y", &|m| {
        format!(
            "{} / {}",
            opt(m.total_specific_force.correlation.x, 3),
            opt(m.total_specific_force.correlation.y, 3)
        )
    });
    row(s, "delay x / y (s)", &|m| {
        format!("{} / {}", opt(m.delay_s.x, 2), opt(m.delay_s.y, 2))
    });
    row(s, "delay peak correlation x / y", &|m| {
        format!(
            "{} / {}",
            opt(m.delay_peak_correlation.x, 2),
            opt(m.delay_peak_correlation.y, 2)
        )
    });
    row(s, "wrong-sign cues x / y (ticks)", &|m| {
        format!(
            "{} / {}",
            m.false_cues.wrong_sign.x, m.false_cues.wrong_sign.y
        )
    });
    row(s, "tilt-rate false cues pitch / roll (ticks)", &|m| {
        format!(
            "{} / {}",
            m.false_cues.tilt_rate.pitch, m.false_cues.tilt_rate.roll
        )
    });
    row(s, "slider use peak / mean (fraction)", &|m| {
        format!(
            "{} / {}",
            num(m.workspace.slider_peak_fraction, 3),
            num(m.workspace.slider_mean_fraction, 3)
        )
    });
    row(s, "peak |pitch| / |roll| (deg)", &|m| {
        format!(
            "{} / {}",
            num(m.workspace.peak_abs_pitch_rad.to_degrees(), 2),
            num(m.workspace.peak_abs_roll_rad.to_degrees(), 2)
        )
    });
    row(s, "peak |yaw| (deg)", &|m| {
        num(m.workspace.peak_abs_yaw_rad.to_degrees(), 1)
    });
    row(s, "bound violations (ticks)", &|m| {
        format!(
            "{} (pos {}, vel {}, acc {})",
            m.violations.ticks,
            m.violations.position,
            m.violations.velocity,
            m.violations.acceleration
        )
    });
    row(s, "limiter acted / IK failed (ticks)", &|m| {
        format!("{} / {}", m.limited_ticks, m.ik_failed_ticks)
    });
}

// ---------------------------------------------------------------------------
// Plots and files.

/// At most `max` points of `pts`: the minimum and the maximum of each of
/// `max / 2` buckets, in order, so peaks survive.
fn decimate(pts: Vec<(f64, f64)>, max: usize) -> Vec<(f64, f64)> {
    if pts.len() <= max || max < 2 {
        return pts;
    }
    let buckets = max / 2;
    let size = pts.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    for chunk in pts.chunks(size) {
        let lo = chunk
            .iter()
            .enumerate()
            .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
            .map(|(i, _)| i);
        let hi = chunk
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
            .map(|(i, _)| i);
        if let (Some(lo), Some(hi)) = (lo, hi) {
            let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
            out.push(chunk[a]);
            if b != a {
                out.push(chunk[b]);
            }
        }
    }
    out
}

fn series(label: impl Into<String>, pts: Vec<(f64, f64)>) -> Series {
    Series::new(label, decimate(pts, MAX_PLOT_POINTS))
}

fn plots(
    report: &Report,
    result: &PipelineResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let runs = split(result);
    let mut written = Vec::new();
    let mut chart = |file: &str, title: &str, y: &str, s: Vec<Series>| -> Result<(), ReportError> {
        let path = dir.join(file);
        match line_chart(&path, title, "time (s)", y, &s) {
            Ok(()) => {
                written.push(path);
                Ok(())
            }
            Err(PlotError::NoData { .. }) => Ok(()),
            Err(e) => Err(e.into()),
        }
    };
    let Some((_, first)) = runs.first() else {
        return Ok(written);
    };
    let t = |r: &TickRecord| r.out.t_s;
    for (i, axis) in ["x", "y"].iter().enumerate() {
        let mut s = vec![series(
            "scaled demand â_hp",
            first
                .iter()
                .map(|r| (t(r), r.out.cue.diag.onset_demand[i]))
                .collect(),
        )];
        for (a, recs) in &runs {
            s.push(series(
                format!("{} delivered", algorithm_name(*a)),
                recs.iter().map(|r| (t(r), r.out.onset_sent[i])).collect(),
            ));
        }
        chart(
            &format!("onset_{axis}.svg"),
            &format!("Onset acceleration {axis} at the head"),
            &format!("onset a_{axis} (m/s²)"),
            s,
        )?;
    }
    // Total specific force: reference against each algorithm's seat (the
    // plots need only the period and head heights; no limits are checked).
    let g = Geometry {
        period: report.period_s,
        l_pitch: report.head_height_pitch_m,
        l_roll: report.head_height_roll_m,
        limits: [AxisLimits {
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            v_max: f64::INFINITY,
            a_max: f64::INFINITY,
        }; 3],
        home: Some([0.0; 3]),
        tilt_rate: report.thresholds.tilt_rate_radps,
    };
    let rows: Vec<(Algorithm, Vec<Row>)> = runs
        .iter()
        .map(|(a, recs)| (*a, algorithm_rows(recs, &g)))
        .collect();
    for (i, axis) in ["x", "y"].iter().enumerate() {
        let mut s = vec![series(
            "aircraft",
            first
                .iter()
                .map(|r| (t(r), r.out.input.specific_force[i]))
                .collect(),
        )];
        for (a, rs) in &rows {
            s.push(series(
                format!("{} seat", algorithm_name(*a)),
                rs.iter().map(|r| (r.t, r.f_seat[i])).collect(),
            ));
        }
        s.push(series(
            "still seat",
            first.iter().map(|r| (t(r), 0.0)).collect(),
        ));
        chart(
            &format!("total_specific_force_{axis}.svg"),
            &format!("Total specific force {axis} at the head"),
            &format!("f_{axis} (m/s²)"),
            s,
        )?;
    }
    // Angles and rates of the sent pose (rates with the aircraft's body rate).
    type Pick = fn(&EulerPose) -> f64;
    let axes: [(&str, Pick, Option<usize>); 3] = [
        ("pitch", |p| p.pitch, Some(1)),
        ("roll", |p| p.roll, Some(0)),
        ("yaw", |p| p.yaw, Some(2)),
    ];
    for (name, pick, w) in axes {
        let s = rows
            .iter()
            .map(|(a, rs)| {
                series(
                    algorithm_name(*a),
                    rs.iter()
                        .map(|r| (r.t, pick(&r.pose).to_degrees()))
                        .collect(),
                )
            })
            .collect();
        chart(
            &format!("{name}.svg"),
            &format!("Sent {name} angle"),
            &format!("{name} (deg)"),
            s,
        )?;
        let mut s: Vec<Series> = rows
            .iter()
            .map(|(a, rs)| {
                series(
                    algorithm_name(*a),
                    rs.iter()
                        .map(|r| (r.t, pick(&r.rate).to_degrees()))
                        .collect(),
                )
            })
            .collect();
        if let (Some(w), Some((_, rs))) = (w, rows.first()) {
            s.push(series(
                "aircraft body rate",
                rs.iter().map(|r| (r.t, r.w_ref[w].to_degrees())).collect(),
            ));
        }
        chart(
            &format!("{name}_rate.svg"),
            &format!("Sent {name} rate"),
            &format!("{name} rate (deg/s)"),
            s,
        )?;
    }
    // Per-segment onset RMS errors (Figs. 31–32).
    let cats: Vec<String> = report.segments.iter().map(|s| s.name.clone()).collect();
    let seat_names: Vec<String> = report
        .whole_flight
        .seats
        .iter()
        .map(|s| s.seat.clone())
        .collect();
    for (against, label, pick) in [
        (
            "demand",
            "scaled demand",
            (|m: &SeatMetrics| m.onset_rms_error_demand_mps2) as fn(&SeatMetrics) -> Xy<f64>,
        ),
        ("unscaled", "unscaled high-passed specific force", |m| {
            m.onset_rms_error_unscaled_mps2
        }),
    ] {
        for axis in ["x", "y"] {
            let bars: Vec<BarSeries> = seat_names
                .iter()
                .map(|name| {
                    let values = report
                        .segments
                        .iter()
                        .map(|seg| {
                            seg.seat(name).map_or(f64::NAN, |m| {
                                let e = pick(m);
                                if axis == "x" {
                                    e.x
                                } else {
                                    e.y
                                }
                            })
                        })
                        .collect();
                    let label = if name == STILL_SEAT {
                        "still seat".to_string()
                    } else {
                        name.clone()
                    };
                    BarSeries::new(label, values)
                })
                .collect();
            let path = dir.join(format!("onset_rms_{against}_{axis}.svg"));
            match bar_chart(
                &path,
                &format!("Onset RMS error {axis} per segment, against the {label}"),
                "flight segment",
                &format!("RMS error a_{axis} (m/s²)"),
                &cats,
                &bars,
            ) {
                Ok(()) => written.push(path),
                Err(PlotError::NoData { .. }) => {}
                Err(e) => return Err(e.into()),
            }
        }
    }
    Ok(written)
}

/// Writes `report.json`, `report.md` and `plots/*.svg` into `out_dir`
/// (created if missing); returns the files written. A plot with no finite
/// data (an empty flight) is skipped.
pub fn write(
    report: &Report,
    result: &PipelineResult,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let plot_dir = out_dir.join("plots");
    std::fs::create_dir_all(&plot_dir).map_err(|source| ReportError::Io {
        path: plot_dir.clone(),
        source,
    })?;
    let svgs = plots(report, result, &plot_dir)?;
    let json_path = out_dir.join("report.json");
    let json = serde_json::to_string_pretty(report)?;
    std::fs::write(&json_path, json + "\n").map_err(|source| ReportError::Io {
        path: json_path.clone(),
        source,
    })?;
    let md_path = out_dir.join("report.md");
    std::fs::write(&md_path, markdown(report, &svgs)).map_err(|source| ReportError::Io {
        path: md_path.clone(),
        source,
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
    use cueing::frames::{rotation_zyx, Vec3};
    use cueing::kinematics::MotorCommand;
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
                events: vec![],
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
        // The tangential terms recomputed from the poses are the sent onset.
        let g = Geometry::new(&CabinetConfig::default());
        let recs: Vec<&TickRecord> = ticks
            .iter()
            .filter(|t| t.algorithm == Algorithm::Roma)
            .collect();
        for row in algorithm_rows(&recs, &g) {
            let tangential = row.f_seat[0] + G0 * row.pose.pitch.sin();
            assert!((tangential - row.onset[0]).abs() < 1e-9);
        }
        // Sanity of the sign convention: pitching nose down reads as braking.
        let tilted = seat_specific_force(
            &EulerPose::new(0.0, 0.1, 0.0),
            &EulerPose::HOME,
            &EulerPose::HOME,
            l,
            l,
        );
        assert!(tilted[0] < 0.0 && (tilted[0] + G0 * 0.1f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn rotating_about_the_pivot_adds_the_centripetal_term() {
        let (l, w) = (0.9, 1.0);
        for spin in [
            (|t: f64| EulerPose::new(0.0, t, 0.0)) as fn(f64) -> EulerPose,
            |t: f64| EulerPose::new(0.0, 0.0, -t),
        ] {
            let rigid = rigid_body_force(&spin, 0.0, l);
            let rate = spin(w);
            let ours = seat_specific_force(&EulerPose::HOME, &rate, &EulerPose::HOME, l, l);
            for i in 0..3 {
                assert!((rigid[i] - ours[i]).abs() < 1e-5, "{rigid:?} vs {ours:?}");
            }
            assert!((ours[2] - (G0 - l * w * w)).abs() < 1e-12);
        }
        // Angular acceleration at a tilt: tangential plus tilted gravity.
        let pose = |t: f64| EulerPose::new(0.0, 0.1 + t * t, 0.0);
        let rigid = rigid_body_force(&pose, 0.0, l);
        let ours = seat_specific_force(
            &pose(0.0),
            &EulerPose::HOME,
            &EulerPose::new(0.0, 2.0, 0.0),
            l,
            l,
        );
        for i in 0..3 {
            assert!((rigid[i] - ours[i]).abs() < 1e-5, "{rigid:?} vs {ours:?}");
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
        let ds: Vec<f64> = (0..1500).map(d).collect();
        let lead: Vec<f64> = (0..1500).map(|k| d(k + 5)).collect();
        let (l, _) = delay(&ds, &lead, T);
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
        assert_eq!(percentile(&[], 0.5), 0);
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

    #[test]
    fn decimation_bounds_points_and_keeps_peaks() {
        let pts: Vec<(f64, f64)> = (0..100_000)
            .map(|i| {
                (
                    i as f64,
                    if i == 54_321 {
                        9.0
                    } else {
                        (i as f64 * 0.01).sin()
                    },
                )
            })
            .collect();
        let d = decimate(pts, MAX_PLOT_POINTS);
        assert!(d.len() <= MAX_PLOT_POINTS, "{}", d.len());
        assert!(d.iter().any(|p| p.1 == 9.0));
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "time order kept");
        let short = vec![(0.0, 1.0), (1.0, 2.0)];
        assert_eq!(decimate(short.clone(), MAX_PLOT_POINTS), short);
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
        let files = write(&rep, &res, dir.path()).unwrap();
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap())
                .unwrap();
        assert_eq!(json["segments"].as_array().unwrap().len(), 2);
        let still = &json["whole_flight"]["seats"][2];
        assert_eq!(still["seat"], "still");
        assert!(still["total_specific_force"]["correlation"]["x"].is_null());
        assert!(still["delay_s"]["x"].is_null());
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
