//! The plain-language findings of a report: the onset comparison, the
//! perceived comparison against the still seat, the head-onset bound
//! (`docs/design.md` §6, §7, §9).

use super::stats::below;
use super::{Report, Xy, ONSET_CONTENT_RMS_MPS2, STILL_SEAT};

/// The plain-language lines of a report.
pub(crate) fn findings(report: &Report) -> Vec<String> {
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
            // The onset target (docs/design.md §6): ROMA below the still
            // seat wherever the oracle MPC is; where even the oracle is not,
            // the seat cannot be, and the report says so.
            let oracle = seg
                .seat(ORACLE_SEAT)
                .map(|o| pick(&o.onset_rms_error_demand_mps2, i));
            let verdict = match oracle {
                Some(o) if !below(o, st) => format!(
                    " Even {}'s error ({o:.3}) is not below the still seat's: this seat cannot beat the still seat's onset error in this segment.",
                    ORACLE_SEAT.to_uppercase()
                ),
                Some(o) if !below(r, st) => format!(
                    " {}'s error ({o:.3}) is below the still seat's: the onset target is missed here.",
                    ORACLE_SEAT.to_uppercase()
                ),
                _ => String::new(),
            };
            out.push(if worse.is_empty() {
                format!(
                    "Segment \"{}\", onset {axis}: ROMA's error is below {} ({numbers}).{verdict}",
                    seg.name,
                    if c.is_some() {
                        "CLWF's and the still seat's"
                    } else {
                        "the still seat's"
                    }
                )
            } else {
                format!(
                    "ROMA no better than {} in segment \"{}\", onset {axis} ({numbers}).{verdict}",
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
    perceived_findings(report, &mut out);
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

/// The name of the oracle MPC seat, the best this seat can do.
const ORACLE_SEAT: &str = "mpc-oracle";

/// Perceived-score and head-bound lines.
fn perceived_findings(report: &Report, out: &mut Vec<String>) {
    let w = &report.whole_flight;
    if let Some(still) = w.seat(STILL_SEAT) {
        let scores: Vec<String> = w
            .seats
            .iter()
            .map(|s| format!("{} {:.3}", s.seat, s.perceived.score))
            .collect();
        out.push(format!(
            "Perceived score, whole flight (0 = nothing felt wrong; still seat {:.3}): {}.",
            still.perceived.score,
            scores.join(", ")
        ));
    }
    for seg in &report.segments {
        let Some(still) = seg.seat(STILL_SEAT) else {
            continue;
        };
        let st = still.perceived.score;
        for s in seg.seats.iter().filter(|s| s.seat != STILL_SEAT) {
            let v = s.perceived.score;
            if !below(st, v) {
                continue;
            }
            out.push(format!(
                "Segment \"{}\": {}'s perceived score {v:.3} is above the still seat's {st:.3}.",
                seg.name,
                s.seat.to_uppercase()
            ));
        }
        if let Some(oracle) = seg.seat(ORACLE_SEAT) {
            let v = oracle.perceived.score;
            if !below(v, st) {
                out.push(format!(
                    "Segment \"{}\": even {} (perceived score {v:.3}) is not below the still seat ({st:.3}): this seat cannot beat the still seat in this segment.",
                    seg.name,
                    ORACLE_SEAT.to_uppercase()
                ));
            }
        }
    }
    for s in w.seats.iter().filter(|s| s.seat != STILL_SEAT) {
        let h = &s.head;
        out.push(if h.over_bound_ticks == 0 {
            format!(
                "{}: sent head onset within the bound (max x {:.3} / y {:.3} m/s², bound {:.3} / {:.3}); the last limiter acted on {} ticks.",
                s.seat.to_uppercase(),
                h.onset_max_mps2.x,
                h.onset_max_mps2.y,
                h.bound_mps2.x,
                h.bound_mps2.y,
                h.limited_ticks
            )
        } else {
            format!(
                "{}: HEAD ONSET ABOVE THE BOUND on {} ticks (max x {:.3} / y {:.3} m/s², bound {:.3} / {:.3}); the last limiter acted on {} ticks.",
                s.seat.to_uppercase(),
                h.over_bound_ticks,
                h.onset_max_mps2.x,
                h.onset_max_mps2.y,
                h.bound_mps2.x,
                h.bound_mps2.y,
                h.limited_ticks
            )
        });
    }
}
