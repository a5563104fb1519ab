//! SVG line charts on `plotters` (svg backend), for the design tool and
//! flight reports: labelled axes with units, one line per series, a legend.
//! [`bar_chart`] draws grouped bars (e.g. an error per flight segment and
//! algorithm) with the same conventions.
//!
//! ```no_run
//! use bridge::plot::{line_chart, Series};
//! let s = Series::new("T_max", vec![(21.0, 1.0), (45.0, 2.0), (69.0, 4.0)]);
//! line_chart("t.svg", "Kinetic-energy index", "spread angle φ (deg)", "T_max (J)", &[s]).unwrap();
//! ```

use plotters::prelude::*;
use std::path::Path;
use thiserror::Error;

/// Why a chart could not be drawn.
#[derive(Debug, Error)]
pub enum PlotError {
    /// There is nothing to draw (no series, or no finite point).
    #[error("chart {title:?}: no finite data points to plot")]
    NoData {
        /// The chart's title.
        title: String,
    },
    /// The plotting backend failed (e.g. the file cannot be written).
    #[error("chart {title:?}: {message}")]
    Backend {
        /// The chart's title.
        title: String,
        /// The backend's message.
        message: String,
    },
}

/// One line of a chart: a legend label and its `(x, y)` points (units given
/// by the chart's axis labels).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points in drawing order; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series from a label and points.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
        }
    }
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Draws `series` as lines into an 800×500 SVG at `path`, with a title, the
/// axis labels (give the unit in each, e.g. `"roll (deg)"`) and a legend.
pub fn line_chart(
    path: impl AsRef<Path>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), PlotError> {
    let finite = || {
        series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in finite() {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        return Err(PlotError::NoData {
            title: title.into(),
        });
    }
    if x1 - x0 <= 0.0 {
        x0 -= 0.5;
        x1 += 0.5;
    }
    let pad = if y1 > y0 { 0.05 * (y1 - y0) } else { 0.5 };
    let (y0, y1) = (y0 - pad, y1 + pad);
    let err = |e: &dyn std::fmt::Display| PlotError::Backend {
        title: title.into(),
        message: e.to_string(),
    };
    let root = SVGBackend::new(path.as_ref(), (800, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| err(&e))?;
    for (k, s) in series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(s.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// One series of a grouped bar chart: a legend label and one value per
/// category (units given by the chart's y-axis label; a non-finite value
/// draws no bar).
#[derive(Debug, Clone, PartialEq)]
pub struct BarSeries {
    /// Legend label.
    pub label: String,
    /// One value per category, in category order.
    pub values: Vec<f64>,
}

impl BarSeries {
    /// A bar series from a label and its values.
    pub fn new(label: impl Into<String>, values: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            values,
        }
    }
}

/// Draws a grouped bar chart into an SVG at `path`: one group per category
/// (named under the x axis), one bar per series in each group, a legend,
/// and the axis labels (give the unit in `y_label`). The chart widens with
/// the number of bars (800 px at least); long category names are shortened.
pub fn bar_chart(
    path: impl AsRef<Path>,
    title: &str,
    x_label: &str,
    y_label: &str,
    categories: &[String],
    series: &[BarSeries],
) -> Result<(), PlotError> {
    let n = categories.len();
    let m = series.len().max(1);
    let finite = || {
        series
            .iter()
            .flat_map(|s| s.values.iter().take(n))
            .copied()
            .filter(|v| v.is_finite())
    };
    if n == 0 || finite().next().is_none() {
        return Err(PlotError::NoData {
            title: title.into(),
        });
    }
    let y_top = finite().fold(0.0f64, f64::max);
    let y_bottom = finite().fold(0.0f64, f64::min);
    let span = if y_top > y_bottom {
        y_top - y_bottom
    } else {
        1.0
    };
    let (y0, y1) = (
        if y_bottom < 0.0 {
            y_bottom - 0.05 * span
        } else {
            0.0
        },
        // Headroom for the legend in the upper right corner.
        y_top + 0.25 * span,
    );
    let err = |e: &dyn std::fmt::Display| PlotError::Backend {
        title: title.into(),
        message: e.to_string(),
    };
    let group_px = (m as u32 * 18 + 30).max(60);
    let width = (140 + n as u32 * group_px).clamp(800, 6000);
    let root = SVGBackend::new(path.as_ref(), (width, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(60)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..n as f64, y0..y1)
        .map_err(|e| err(&e))?;
    let blank = |_: &f64| String::new();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n + 1)
        .x_label_formatter(&blank)
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| err(&e))?;
    let bar_w = 0.8 / m as f64;
    for (j, s) in series.iter().enumerate() {
        let color = PALETTE[j % PALETTE.len()];
        let bars = s
            .values
            .iter()
            .take(n)
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(move |(i, &v)| {
                let x = i as f64 + 0.1 + j as f64 * bar_w;
                Rectangle::new([(x, 0.0), (x + bar_w, v)], color.filled())
            });
        chart
            .draw_series(bars)
            .map_err(|e| err(&e))?
            .label(s.label.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], color.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    // Category names centred under their groups, shortened to fit.
    let per_group_px = chart.backend_coord(&(1.0, y0)).0 - chart.backend_coord(&(0.0, y0)).0;
    let max_chars = (per_group_px.max(0) as usize / 7).max(4);
    use plotters::style::text_anchor;
    let style = TextStyle::from(("sans-serif", 13).into_font())
        .pos(text_anchor::Pos::new(
            text_anchor::HPos::Center,
            text_anchor::VPos::Top,
        ))
        .color(&BLACK);
    for (i, name) in categories.iter().enumerate() {
        let label: String = if name.chars().count() > max_chars {
            let mut s: String = name.chars().take(max_chars - 1).collect();
            s.push('…');
            s
        } else {
            name.clone()
        };
        let (px, py) = chart.backend_coord(&(i as f64 + 0.5, y0));
        root.draw(&Text::new(label, (px, py + 6), style.clone()))
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_an_svg_with_labels() {
        let dir = std::env::temp_dir().join(format!("bridge-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c.svg");
        let s = vec![
            Series::new("a", vec![(0.0, 1.0), (1.0, 3.0), (2.0, f64::NAN)]),
            Series::new("b", vec![(0.0, 2.0), (2.0, 0.5)]),
        ];
        line_chart(&path, "Test chart", "x (m)", "y (rad)", &s).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains("<svg"));
        assert!(svg.contains("Test chart") && svg.contains("x (m)") && svg.contains("y (rad)"));
        assert!(svg.contains("polyline") || svg.contains("<path"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn no_data_is_an_error() {
        let r = line_chart(
            "/nonexistent/x.svg",
            "t",
            "x",
            "y",
            &[Series::new("a", vec![])],
        );
        assert!(matches!(r, Err(PlotError::NoData { .. })));
    }

    #[test]
    fn bar_chart_names_categories_and_draws_bars() {
        let dir = std::env::temp_dir().join(format!("bridge-bar-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("b.svg");
        let cats = vec!["cruise".to_string(), "doublets".to_string()];
        let s = vec![
            BarSeries::new("clwf", vec![0.3, 0.5]),
            BarSeries::new("roma", vec![0.1, f64::NAN]),
        ];
        bar_chart(&path, "Bars", "segment", "RMS (m/s²)", &cats, &s).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains("Bars") && svg.contains("RMS (m/s²)"));
        assert!(svg.contains("cruise") && svg.contains("doublets"));
        assert!(svg.contains("clwf") && svg.contains("roma"));
        // Three finite bars plus two legend swatches (and the backgrounds).
        assert!(svg.matches("<rect").count() >= 5, "{svg}");
        std::fs::remove_dir_all(&dir).ok();
        let none = bar_chart(
            "/nonexistent/b.svg",
            "t",
            "x",
            "y",
            &cats,
            &[BarSeries::new("a", vec![f64::NAN, f64::NAN])],
        );
        assert!(matches!(none, Err(PlotError::NoData { .. })));
    }
}
