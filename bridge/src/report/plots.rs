//! The report's plots: series collected tick by tick and decimated as they
//! come (at most [`MAX_PLOT_POINTS`] per series), then drawn as SVG.

use super::rows::Row;
use super::{Report, ReportError, SeatMetrics, Xy, MAX_PLOT_POINTS, STILL_SEAT};
use crate::plot::{bar_chart, line_chart, BarSeries, PlotError, Series};
use std::path::{Path, PathBuf};

/// A streaming min/max decimator: points go into buckets of `size`
/// consecutive samples, each keeping its minimum and maximum in time order;
/// when the buckets would hold more than the point budget, neighbours merge
/// and `size` doubles. A series shorter than the budget is kept whole.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Decimator {
    max: usize,
    size: usize,
    /// Finished buckets: (min point, max point).
    buckets: Vec<((f64, f64), (f64, f64))>,
    /// The bucket being filled and its sample count.
    open: Option<((f64, f64), (f64, f64))>,
    in_open: usize,
}

fn merge(a: ((f64, f64), (f64, f64)), b: ((f64, f64), (f64, f64))) -> ((f64, f64), (f64, f64)) {
    let lo = if b.0 .1 < a.0 .1 { b.0 } else { a.0 };
    let hi = if b.1 .1 > a.1 .1 { b.1 } else { a.1 };
    (lo, hi)
}

impl Decimator {
    pub(crate) fn new(max: usize) -> Self {
        Self {
            max: max.max(2),
            size: 1,
            buckets: Vec::new(),
            open: None,
            in_open: 0,
        }
    }

    /// Buckets allowed at the current size: one point each at size 1, two
    /// (min and max) above.
    fn cap(&self) -> usize {
        if self.size == 1 {
            self.max
        } else {
            self.max / 2
        }
    }

    pub(crate) fn push(&mut self, t: f64, v: f64) {
        let p = (t, v);
        self.open = Some(match self.open {
            None => (p, p),
            Some(b) => merge(b, (p, p)),
        });
        self.in_open += 1;
        if self.in_open == self.size {
            if let Some(b) = self.open.take() {
                self.buckets.push(b);
            }
            self.in_open = 0;
            if self.buckets.len() > self.cap() {
                let old = std::mem::take(&mut self.buckets);
                self.buckets = old
                    .chunks(2)
                    .map(|c| {
                        if c.len() == 2 {
                            merge(c[0], c[1])
                        } else {
                            c[0]
                        }
                    })
                    .collect();
                self.size *= 2;
            }
        }
    }

    /// The points kept, in time order.
    pub(crate) fn points(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(2 * self.buckets.len() + 2);
        for &(lo, hi) in self.buckets.iter().chain(&self.open) {
            let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            out.push(a);
            if b != a {
                out.push(b);
            }
        }
        out
    }
}

/// Per-seat series (indices into [`PlotCollector`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct SeatSeries(usize);

/// What one algorithm's seat plots, one decimator per quantity.
const SEAT_SERIES: usize = 14;
/// The reference: demand x/y, aircraft f x/y, body rates p/r/y, perceived
/// aircraft x/y/roll/pitch.
const REF_SERIES: usize = 11;
/// The still seat: f x/y, perceived x/y/roll/pitch.
const STILL_SERIES: usize = 6;

/// Collects the plot series as the ticks come.
#[derive(Debug, Clone)]
pub(crate) struct PlotCollector {
    reference: Vec<Decimator>,
    seats: Vec<(String, Vec<Decimator>)>,
    still: Vec<Decimator>,
}

fn decimators(n: usize) -> Vec<Decimator> {
    (0..n).map(|_| Decimator::new(MAX_PLOT_POINTS)).collect()
}

impl PlotCollector {
    pub(crate) fn new() -> Self {
        Self {
            reference: decimators(REF_SERIES),
            seats: Vec::new(),
            still: decimators(STILL_SERIES),
        }
    }

    /// Series for the algorithm `name`.
    pub(crate) fn seat(&mut self, name: &str) -> SeatSeries {
        self.seats.push((name.to_string(), decimators(SEAT_SERIES)));
        SeatSeries(self.seats.len() - 1)
    }

    /// One row of an algorithm and its perceived channels.
    pub(crate) fn push(&mut self, s: &SeatSeries, r: &Row, ps: &[f64; 6]) {
        let Some((_, d)) = self.seats.get_mut(s.0) else {
            return;
        };
        let deg = f64::to_degrees;
        let v = [
            r.onset[0],
            r.onset[1],
            r.f_seat[0],
            r.f_seat[1],
            deg(r.pose.pitch),
            deg(r.pose.roll),
            deg(r.pose.yaw),
            deg(r.rate.pitch),
            deg(r.rate.roll),
            deg(r.rate.yaw),
            ps[0],
            ps[1],
            deg(ps[3]),
            deg(ps[4]),
        ];
        for (d, v) in d.iter_mut().zip(v) {
            d.push(r.t, v);
        }
    }

    /// The reference of one tick (first algorithm's row), the aircraft's
    /// perceived channels `pa` and the still seat's `pst`.
    pub(crate) fn push_reference(&mut self, r: &Row, pa: &[f64; 6], pst: &[f64; 6]) {
        let deg = f64::to_degrees;
        let v = [
            r.demand[0],
            r.demand[1],
            r.f_ref[0],
            r.f_ref[1],
            deg(r.w_ref[1]),
            deg(r.w_ref[0]),
            deg(r.w_ref[2]),
            pa[0],
            pa[1],
            deg(pa[3]),
            deg(pa[4]),
        ];
        for (d, v) in self.reference.iter_mut().zip(v) {
            d.push(r.t, v);
        }
        let still = super::rows::still_row_force();
        let v = [still[0], still[1], pst[0], pst[1], deg(pst[3]), deg(pst[4])];
        for (d, v) in self.still.iter_mut().zip(v) {
            d.push(r.t, v);
        }
    }

    pub(crate) fn finish(&self) -> PlotData {
        let pts = |d: &Decimator| d.points();
        let seat = |j: usize| -> Vec<(String, Vec<(f64, f64)>)> {
            self.seats
                .iter()
                .map(|(n, d)| (n.clone(), pts(&d[j])))
                .collect()
        };
        let mut charts = Vec::new();
        let mut chart =
            |file: String, title: String, y: String, series: Vec<(String, Vec<(f64, f64)>)>| {
                charts.push(Chart {
                    file,
                    title,
                    y_label: y,
                    series,
                })
            };
        for (i, axis) in ["x", "y"].iter().enumerate() {
            let mut s = vec![("scaled demand â_hp".to_string(), pts(&self.reference[i]))];
            s.extend(
                seat(i)
                    .into_iter()
                    .map(|(n, p)| (format!("{n} delivered"), p)),
            );
            chart(
                format!("onset_{axis}.svg"),
                format!("Onset acceleration {axis} at the head"),
                format!("onset a_{axis} (m/s²)"),
                s,
            );
        }
        for (i, axis) in ["x", "y"].iter().enumerate() {
            let mut s = vec![("aircraft".to_string(), pts(&self.reference[2 + i]))];
            s.extend(
                seat(2 + i)
                    .into_iter()
                    .map(|(n, p)| (format!("{n} seat"), p)),
            );
            s.push(("still seat".to_string(), pts(&self.still[i])));
            chart(
                format!("total_specific_force_{axis}.svg"),
                format!("Total specific force {axis} at the head"),
                format!("f_{axis} (m/s²)"),
                s,
            );
        }
        for (k, name) in ["pitch", "roll", "yaw"].iter().enumerate() {
            chart(
                format!("{name}.svg"),
                format!("Sent {name} angle"),
                format!("{name} (deg)"),
                seat(4 + k),
            );
            let mut s = seat(7 + k);
            if !self.seats.is_empty() {
                s.push((
                    "aircraft body rate".to_string(),
                    pts(&self.reference[4 + k]),
                ));
            }
            chart(
                format!("{name}_rate.svg"),
                format!("Sent {name} rate"),
                format!("{name} rate (deg/s)"),
                s,
            );
        }
        let perceived = [
            ("x", "perceived specific force x", "f̂_x (m/s²)"),
            ("y", "perceived specific force y", "f̂_y (m/s²)"),
            ("roll", "perceived roll rate", "ω̂_x (deg/s)"),
            ("pitch", "perceived pitch rate", "ω̂_y (deg/s)"),
        ];
        for (k, (file, title, y)) in perceived.iter().enumerate() {
            let mut s = vec![("aircraft".to_string(), pts(&self.reference[7 + k]))];
            s.extend(seat(10 + k));
            s.push(("still seat".to_string(), pts(&self.still[2 + k])));
            chart(
                format!("perceived_{file}.svg"),
                format!("{title}: aircraft against seats"),
                y.to_string(),
                s,
            );
        }
        if self.seats.is_empty() {
            charts.clear();
        }
        PlotData { charts }
    }
}

/// One line chart's data.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chart {
    /// File name under `plots/`.
    pub file: String,
    /// Title.
    pub title: String,
    /// Y-axis label (with unit).
    pub y_label: String,
    /// Labelled series of (time s, value) points.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

/// The decimated series of a report's line charts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotData {
    /// The charts, in drawing order.
    pub charts: Vec<Chart>,
}

/// Draws every chart of `report` into `dir`; returns the files written.
pub(crate) fn write_plots(report: &Report, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    for c in &report.plots.charts {
        let path = dir.join(&c.file);
        let series: Vec<Series> = c
            .series
            .iter()
            .map(|(l, p)| Series::new(l.clone(), p.clone()))
            .collect();
        match line_chart(&path, &c.title, "time (s)", &c.y_label, &series) {
            Ok(()) => written.push(path),
            Err(PlotError::NoData { .. }) => {}
            Err(e) => return Err(e.into()),
        }
    }
    // Per-segment onset RMS errors (Figs. 31–32) and perceived scores.
    let cats: Vec<String> = report.segments.iter().map(|s| s.name.clone()).collect();
    let seat_names: Vec<String> = report
        .whole_flight
        .seats
        .iter()
        .map(|s| s.seat.clone())
        .collect();
    let label = |name: &String| {
        if name == STILL_SEAT {
            "still seat".to_string()
        } else {
            name.clone()
        }
    };
    let mut bars = |file: String, title: String, y: String, pick: &dyn Fn(&SeatMetrics) -> f64| {
        let series: Vec<BarSeries> = seat_names
            .iter()
            .map(|name| {
                let values = report
                    .segments
                    .iter()
                    .map(|seg| seg.seat(name).map_or(f64::NAN, pick))
                    .collect();
                BarSeries::new(label(name), values)
            })
            .collect();
        let path = dir.join(file);
        match bar_chart(&path, &title, "flight segment", &y, &cats, &series) {
            Ok(()) => {
                written.push(path);
                Ok(())
            }
            Err(PlotError::NoData { .. }) => Ok(()),
            Err(e) => Err(ReportError::from(e)),
        }
    };
    type Pick = fn(&SeatMetrics) -> Xy<f64>;
    let against: [(&str, &str, Pick); 2] = [
        ("demand", "scaled demand", |m| m.onset_rms_error_demand_mps2),
        ("unscaled", "unscaled high-passed specific force", |m| {
            m.onset_rms_error_unscaled_mps2
        }),
    ];
    for (file, label, pick) in against {
        for axis in ["x", "y"] {
            bars(
                format!("onset_rms_{file}_{axis}.svg"),
                format!("Onset RMS error {axis} per segment, against the {label}"),
                format!("RMS error a_{axis} (m/s²)"),
                &|m| {
                    let e = pick(m);
                    if axis == "x" {
                        e.x
                    } else {
                        e.y
                    }
                },
            )?;
        }
    }
    bars(
        "perceived_score.svg".into(),
        "Perceived score per segment (lower is better)".into(),
        "perceived score".into(),
        &|m| m.perceived.score,
    )?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_bounds_points_and_keeps_peaks() {
        let mut d = Decimator::new(MAX_PLOT_POINTS);
        for i in 0..100_000 {
            let v = if i == 54_321 {
                9.0
            } else if i == 777 {
                -9.0
            } else {
                (i as f64 * 0.01).sin()
            };
            d.push(i as f64, v);
        }
        let p = d.points();
        assert!(p.len() <= MAX_PLOT_POINTS, "{}", p.len());
        assert!(p.len() > MAX_PLOT_POINTS / 4, "{}", p.len());
        assert!(p.iter().any(|p| p.1 == 9.0) && p.iter().any(|p| p.1 == -9.0));
        assert!(p.windows(2).all(|w| w[0].0 < w[1].0), "time order kept");
        let mut s = Decimator::new(MAX_PLOT_POINTS);
        for i in 0..MAX_PLOT_POINTS {
            s.push(i as f64, i as f64);
        }
        assert_eq!(
            s.points().len(),
            MAX_PLOT_POINTS,
            "a short series is kept whole"
        );
    }
}
