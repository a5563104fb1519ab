//! The metrics of one seat over some ticks, accumulated row by row
//! (`docs/design.md` §6), and those of one segment.

use super::perceived::PerceivedAcc;
use super::rows::{Geometry, Row};
use super::stats::{Delay, Histogram, Pearson, Rms};
use super::{
    FalseCues, ForceError, PitchRoll, SeatMetrics, SegmentReport, TotalForceMetrics, Violations,
    WorkspaceUse, Xy, BOUND_RELATIVE_TOLERANCE, DELAY_MIN_RMS_MPS2, DELAY_WINDOW_S,
    ONSET_CONTENT_RMS_MPS2, WRONG_SIGN_THRESHOLD_MPS2,
};
use cueing::perception::PerceptionParams;
use serde::Serialize;

/// The head's onset and jerk in what was sent, and the bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HeadMetrics {
    /// Largest `|ℓ·θ̈|` of the sent pose (x: `ℓ_pitch·β̈`, y: `−ℓ_roll·γ̈`), m/s².
    pub onset_max_mps2: Xy<f64>,
    /// 99th percentile of `|ℓ·θ̈|` (nearest rank; the largest value in the
    /// histogram bucket holding the rank, buckets 1 µm/s² wide up to
    /// 1 mm/s² and 1 % wide above), m/s².
    pub onset_p99_mps2: Xy<f64>,
    /// Largest head jerk `|Δ(ℓ·θ̈)/T|`, m/s³.
    pub jerk_max_mps3: Xy<f64>,
    /// The bound `ℓ·cueing.limits.pitch_roll_accel_rad_s2`, m/s².
    pub bound_mps2: Xy<f64>,
    /// Ticks whose sent head onset exceeds the bound on x or y (relative
    /// tolerance 1e-9; count).
    pub over_bound_ticks: u64,
    /// Ticks on which the last limiter acted (count; as `limited_ticks`).
    pub limited_ticks: u64,
}

fn onset_histogram() -> Histogram {
    Histogram::new(1e-6, 1000, 1e4)
}

/// Accumulates one seat's metrics.
#[derive(Debug, Clone)]
pub(crate) struct SeatAcc {
    name: String,
    g: Geometry,
    n: usize,
    err_demand: [Rms; 2],
    err_unscaled: [Rms; 2],
    delivered: [Rms; 2],
    f_err: [Rms; 2],
    f_norm: Rms,
    corr: [Pearson; 2],
    delay: [Delay; 2],
    wrong: [u64; 2],
    tilt: [u64; 2],
    peak_slider: f64,
    sum_slider: [f64; 2],
    peak_pose: [f64; 3],
    violations: Violations,
    limited: u64,
    ik_failed: u64,
    onset_max: [f64; 2],
    onset_hist: [Histogram; 2],
    jerk_max: [f64; 2],
    over_bound: u64,
    perceived: PerceivedAcc,
}

impl SeatAcc {
    pub(crate) fn new(name: &str, g: &Geometry, p: &PerceptionParams) -> Self {
        let lags = (DELAY_WINDOW_S / g.period).round() as usize;
        Self {
            name: name.to_string(),
            g: *g,
            n: 0,
            err_demand: Default::default(),
            err_unscaled: Default::default(),
            delivered: Default::default(),
            f_err: Default::default(),
            f_norm: Rms::default(),
            corr: Default::default(),
            delay: [Delay::new(lags), Delay::new(lags)],
            wrong: [0; 2],
            tilt: [0; 2],
            peak_slider: 0.0,
            sum_slider: [0.0; 2],
            peak_pose: [0.0; 3],
            violations: Violations::default(),
            limited: 0,
            ik_failed: 0,
            onset_max: [0.0; 2],
            onset_hist: [onset_histogram(), onset_histogram()],
            jerk_max: [0.0; 2],
            over_bound: 0,
            perceived: PerceivedAcc::new(p, g.period),
        }
    }

    /// One row, with the aircraft's (`pa`) and the seat's (`ps`) perceived
    /// channels.
    pub(crate) fn push(&mut self, r: &Row, pa: &[f64; 6], ps: &[f64; 6]) {
        self.n += 1;
        let th = WRONG_SIGN_THRESHOLD_MPS2;
        let mut over = false;
        for i in 0..2 {
            self.err_demand[i].push(r.onset[i] - r.demand[i]);
            self.err_unscaled[i].push(r.onset[i] - r.unscaled[i]);
            self.delivered[i].push(r.onset[i]);
            self.f_err[i].push(r.f_ref[i] - r.f_seat[i]);
            self.corr[i].push(r.f_ref[i], r.f_seat[i]);
            self.delay[i].push(r.demand[i], r.onset[i]);
            let (d, o) = (r.demand[i], r.onset[i]);
            self.wrong[i] += (d.abs() > th && o.abs() > th && d.signum() != o.signum()) as u64;
            self.sum_slider[i] += r.slider_fraction[i];
            self.peak_slider = self.peak_slider.max(r.slider_fraction[i].abs());
            let a = r.onset[i].abs();
            self.onset_max[i] = self.onset_max[i].max(a);
            self.onset_hist[i].push(a);
            self.jerk_max[i] = self.jerk_max[i].max(r.jerk[i].abs());
            over |=
                !super::stats::at_most(a, self.g.head_bound[i] * (1.0 + BOUND_RELATIVE_TOLERANCE));
        }
        self.over_bound += over as u64;
        let e: f64 = (0..3).map(|i| (r.f_ref[i] - r.f_seat[i]).powi(2)).sum();
        self.f_norm.push(e.sqrt());
        let tr = self.g.tilt_rate;
        let tilt =
            |rate: f64, w: f64| rate.abs() > tr * (1.0 + BOUND_RELATIVE_TOLERANCE) && w.abs() <= tr;
        self.tilt[0] += tilt(r.rate.pitch, r.w_ref[1]) as u64;
        self.tilt[1] += tilt(r.rate.roll, r.w_ref[0]) as u64;
        for (p, v) in self
            .peak_pose
            .iter_mut()
            .zip([r.pose.pitch, r.pose.roll, r.pose.yaw])
        {
            *p = p.max(v.abs());
        }
        let [p, v, a] = r.violation;
        self.violations.ticks += (p || v || a) as u64;
        self.violations.position += p as u64;
        self.violations.velocity += v as u64;
        self.violations.acceleration += a as u64;
        self.limited += r.limited as u64;
        self.ik_failed += r.ik_failed as u64;
        self.perceived.push(pa, ps);
    }

    pub(crate) fn finish(&self) -> SeatMetrics {
        let xy = |f: &dyn Fn(usize) -> f64| Xy { x: f(0), y: f(1) };
        let delays = [0, 1].map(|i| self.delay[i].value(self.g.period, DELAY_MIN_RMS_MPS2));
        let mean = |i: usize| {
            if self.n == 0 {
                0.0
            } else {
                self.sum_slider[i] / self.n as f64
            }
        };
        SeatMetrics {
            seat: self.name.clone(),
            onset_rms_error_demand_mps2: xy(&|i| self.err_demand[i].value()),
            onset_rms_error_unscaled_mps2: xy(&|i| self.err_unscaled[i].value()),
            onset_rms_delivered_mps2: xy(&|i| self.delivered[i].value()),
            total_specific_force: TotalForceMetrics {
                rms_error_mps2: ForceError {
                    x: self.f_err[0].value(),
                    y: self.f_err[1].value(),
                    norm: self.f_norm.value(),
                },
                correlation: Xy {
                    x: self.corr[0].value(),
                    y: self.corr[1].value(),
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
                    x: self.wrong[0],
                    y: self.wrong[1],
                },
                tilt_rate: PitchRoll {
                    pitch: self.tilt[0],
                    roll: self.tilt[1],
                },
            },
            workspace: WorkspaceUse {
                slider_peak_fraction: self.peak_slider,
                slider_mean_fraction: mean(0).max(mean(1)),
                peak_abs_pitch_rad: self.peak_pose[0],
                peak_abs_roll_rad: self.peak_pose[1],
                peak_abs_yaw_rad: self.peak_pose[2],
            },
            violations: self.violations,
            limited_ticks: self.limited,
            ik_failed_ticks: self.ik_failed,
            perceived: self.perceived.finish(),
            head: HeadMetrics {
                onset_max_mps2: xy(&|i| self.onset_max[i]),
                onset_p99_mps2: xy(&|i| self.onset_hist[i].percentile(0.99)),
                jerk_max_mps3: xy(&|i| self.jerk_max[i]),
                bound_mps2: xy(&|i| self.g.head_bound[i]),
                over_bound_ticks: self.over_bound,
                limited_ticks: self.limited,
            },
        }
    }
}

/// Accumulates one segment (or the whole flight): the reference of the
/// first seat and every seat's metrics.
#[derive(Debug, Clone)]
pub(crate) struct SegmentAcc {
    segment: Option<u32>,
    t_start: f64,
    t_end: f64,
    ticks: usize,
    demand: [Rms; 2],
    unscaled: [Rms; 2],
    /// One per algorithm, in run order.
    seats: Vec<SeatAcc>,
    /// The still seat.
    still: Option<SeatAcc>,
}

impl SegmentAcc {
    pub(crate) fn new(segment: Option<u32>) -> Self {
        Self {
            segment,
            t_start: f64::NAN,
            t_end: f64::NAN,
            ticks: 0,
            demand: Default::default(),
            unscaled: Default::default(),
            seats: Vec::new(),
            still: None,
        }
    }

    /// The reference of one tick (the first seat's row).
    pub(crate) fn push_reference(&mut self, r: &Row) {
        if self.ticks == 0 {
            self.t_start = r.t;
        }
        self.t_end = r.t;
        self.ticks += 1;
        for i in 0..2 {
            self.demand[i].push(r.demand[i]);
            self.unscaled[i].push(r.unscaled[i]);
        }
    }

    /// Algorithm `i`'s accumulator (`None`: the still seat's), created by
    /// `make` when first needed.
    pub(crate) fn seat(
        &mut self,
        i: Option<usize>,
        make: impl FnOnce() -> SeatAcc,
    ) -> &mut SeatAcc {
        match i {
            Some(i) => {
                // Every algorithm runs on every tick, in the same order, so
                // `i` is at most one past the last.
                if i >= self.seats.len() {
                    self.seats.push(make());
                }
                let last = self.seats.len() - 1;
                &mut self.seats[i.min(last)]
            }
            None => self.still.get_or_insert_with(make),
        }
    }

    /// The segment's report, under `name`.
    pub(crate) fn finish(&self, name: String) -> SegmentReport {
        let demand_rms_mps2 = Xy {
            x: self.demand[0].value(),
            y: self.demand[1].value(),
        };
        SegmentReport {
            segment: self.segment,
            name,
            t_start_s: self.t_start,
            t_end_s: self.t_end,
            ticks: self.ticks,
            demand_rms_mps2,
            unscaled_rms_mps2: Xy {
                x: self.unscaled[0].value(),
                y: self.unscaled[1].value(),
            },
            onset_content: Xy {
                x: demand_rms_mps2.x > ONSET_CONTENT_RMS_MPS2,
                y: demand_rms_mps2.y > ONSET_CONTENT_RMS_MPS2,
            },
            seats: self
                .seats
                .iter()
                .chain(&self.still)
                .map(SeatAcc::finish)
                .collect(),
        }
    }
}
