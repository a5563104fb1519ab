//! The report as text: `report.md` and the terminal summary table.

use super::{Report, SeatMetrics, SegmentReport};
use std::fmt::Write as _;
use std::path::PathBuf;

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
        "{:<10} {:>17} {:>17} {:>15} {:>9} {:>5} {:>8} {:>18}",
        "seat",
        "onset err x/y",
        "vs unscaled x/y",
        "corr f x/y",
        "perceived",
        "viol",
        "head>bnd",
        "compute med/p99"
    );
    let _ = writeln!(
        s,
        "{:<10} {:>17} {:>17} {:>15} {:>9} {:>5} {:>8} {:>18}",
        "", "(m/s²)", "(m/s²)", "", "score", "ticks", "ticks", "(µs)"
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
            "{:<10} {:>17} {:>17} {:>15} {:>9} {:>5} {:>8} {:>18}",
            m.seat,
            format!("{} / {}", num(e.x, 3), num(e.y, 3)),
            format!("{} / {}", num(u.x, 3), num(u.y, 3)),
            format!("{} / {}", opt(k.x, 2), opt(k.y, 2)),
            num(m.perceived.score, 3),
            m.violations.ticks,
            m.head.over_bound_ticks,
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

pub(crate) fn markdown(report: &Report, plots: &[PathBuf]) -> String {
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
    perceived_segments(&mut s, report);
    let t = &report.thresholds;
    let _ = writeln!(s, "\n## Definitions\n");
    let _ = writeln!(
        s,
        "- Delivered onset: `ℓ_pitch·β̈`, `−ℓ_roll·γ̈` of the sent pose (backward second differences at T).\n\
         - Total specific force at the head (cockpit frame): `Rᵀ·(p̈_head + [0, 0, g])` of the sent pose history — gravity through the tilt, `ℓ·θ̈`, `ℓ·θ̇²` and the turntable — \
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
    let _ = writeln!(
        s,
        "- Perceived (docs/design.md §7): the aircraft's specific force and body rates and the seat's head motion through the same otolith and canal models; \
           per channel the RMS of the error after a dead-zone at the threshold (f x/y {} m/s², z {} m/s²; ω roll {:.2}°/s, pitch {:.2}°/s, yaw {:.2}°/s); \
           score = RMS over the six channels of (dead-zoned RMS / threshold). Perception false cue: the seat's perceived signal above threshold while the aircraft's is not, or of the opposite sign while both are.\n\
         - Head onset: |ℓ·θ̈| of the sent pose; bound ℓ·(pitch/roll angular acceleration limit), relative tolerance {:e}; p99: the largest value in the histogram bucket holding the rank (buckets 1 µm/s² wide to 1 mm/s², 1 % wide above).",
        report.perception.thresholds.specific_force_mps2[0],
        report.perception.thresholds.specific_force_mps2[2],
        report.perception.thresholds.angular_velocity_rad_s[0].to_degrees(),
        report.perception.thresholds.angular_velocity_rad_s[1].to_degrees(),
        report.perception.thresholds.angular_velocity_rad_s[2].to_degrees(),
        t.bound_relative_tolerance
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
    row(s, "perceived score", &|m| num(m.perceived.score, 3));
    row(
        s,
        "perceived f error x / y / z (m/s², dead-zoned RMS)",
        &|m| {
            let e = &m.perceived.rms_error;
            format!("{} / {} / {}", num(e.x, 3), num(e.y, 3), num(e.z, 3))
        },
    );
    row(
        s,
        "perceived ω error roll / pitch / yaw (°/s, dead-zoned RMS)",
        &|m| {
            let e = &m.perceived.rms_error;
            format!(
                "{} / {} / {}",
                num(e.roll.to_degrees(), 2),
                num(e.pitch.to_degrees(), 2),
                num(e.yaw.to_degrees(), 2)
            )
        },
    );
    row(s, "perceived correlation x / y / roll / pitch", &|m| {
        let c = &m.perceived.correlation;
        format!(
            "{} / {} / {} / {}",
            opt(c.x, 2),
            opt(c.y, 2),
            opt(c.roll, 2),
            opt(c.pitch, 2)
        )
    });
    row(
        s,
        "perception false cues, any channel (ticks, fraction)",
        &|m| {
            let f = &m.perceived.false_cues;
            format!("{} ({})", f.any_ticks, num(f.any_fraction, 4))
        },
    );
    row(s, "head onset max x / y (m/s²)", &|m| {
        format!(
            "{} / {}",
            num(m.head.onset_max_mps2.x, 3),
            num(m.head.onset_max_mps2.y, 3)
        )
    });
    row(s, "head onset p99 x / y (m/s²)", &|m| {
        format!(
            "{} / {}",
            num(m.head.onset_p99_mps2.x, 3),
            num(m.head.onset_p99_mps2.y, 3)
        )
    });
    row(s, "head jerk max x / y (m/s³)", &|m| {
        format!(
            "{} / {}",
            num(m.head.jerk_max_mps3.x, 2),
            num(m.head.jerk_max_mps3.y, 2)
        )
    });
    row(s, "head onset above the bound (ticks)", &|m| {
        m.head.over_bound_ticks.to_string()
    });
}

/// The per-segment perceived and head table.
fn perceived_segments(s: &mut String, report: &Report) {
    let _ = writeln!(s, "\n## Perceived and head onset, per segment\n");
    let _ = writeln!(
        s,
        "Perceived score (dimensionless, lower is better); dead-zoned perceived error RMS f x/y (m/s²), ω roll/pitch/yaw (°/s); perception false cues on any channel (fraction of ticks); \
         head onset max and p99 x/y (m/s²); ticks above the head bound; ticks the last limiter acted.\n"
    );
    let _ = writeln!(
        s,
        "| segment | seat | score | f err x/y | ω err r/p/y | false cues | onset max x/y | onset p99 x/y | above bound | limited |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for seg in &report.segments {
        for (j, m) in seg.seats.iter().enumerate() {
            let name = if j == 0 {
                format!("{} ({})", seg.name, seg.segment.unwrap_or_default())
            } else {
                String::new()
            };
            let e = &m.perceived.rms_error;
            let h = &m.head;
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} / {} | {} / {} / {} | {} | {} / {} | {} / {} | {} | {} |",
                m.seat,
                num(m.perceived.score, 3),
                num(e.x, 3),
                num(e.y, 3),
                num(e.roll.to_degrees(), 2),
                num(e.pitch.to_degrees(), 2),
                num(e.yaw.to_degrees(), 2),
                num(m.perceived.false_cues.any_fraction, 4),
                num(h.onset_max_mps2.x, 3),
                num(h.onset_max_mps2.y, 3),
                num(h.onset_p99_mps2.x, 3),
                num(h.onset_p99_mps2.y, 3),
                h.over_bound_ticks,
                h.limited_ticks
            );
        }
    }
}
