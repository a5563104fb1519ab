//! Regression of the cueing's onset-acceleration error per flight segment,
//! against committed golden values, and the dissertation's claims as the
//! report states them.
//!
//! The golden files (`tests/golden/<script>.json`) hold, for every scripted
//! flight, segment and seat (ROMA, CLWF, still seat), the onset RMS error
//! against the scaled demand and against the unscaled high-passed specific
//! force, x and y, in m/s². A run must match them within
//! [`REL_TOL`] relative plus [`ABS_TOL`] absolute (the flights are
//! deterministic; the tolerance only absorbs floating-point differences
//! between compilers or C libraries).
//!
//! They change only on purpose: after a deliberate change to the cueing, a
//! profile or a script, regenerate them with
//!
//! ```sh
//! XMOTION_UPDATE_GOLDEN=1 cargo test -p bridge --test golden
//! ```
//!
//! (that run writes the files and then fails on purpose: it checked
//! nothing), review the diff, re-run without the variable, and commit the
//! new files with the reason.

mod common;

use bridge::report::{build, Report};
use serde_json::{json, Value};

/// Relative tolerance on each golden figure.
const REL_TOL: f64 = 0.02;
/// Absolute tolerance on each golden figure, m/s².
const ABS_TOL: f64 = 1e-3;

const SCRIPTS: [&str; 11] = [
    "c172x_takeoff_climb",
    "c172x_turns",
    "c172x_doublets",
    "c172x_pullup_pushover",
    "c172x_rudder_kicks",
    "c172x_approach_landing",
    "f16_aerobatics",
    "c172x_taxi",
    "c172x_stall",
    "c172x_gusty_approach",
    "f16_jinks",
];

fn report(script: &str) -> Report {
    let out = tempfile::tempdir().unwrap();
    let (result, cabinet) = common::fly_pipeline(&format!("{script}.xml"), out.path());
    build(&result, &cabinet)
}

fn figures(r: &Report) -> Value {
    let seg = |s: &bridge::report::SegmentReport| {
        let seats: serde_json::Map<String, Value> = s
            .seats
            .iter()
            .map(|m| {
                (
                    m.seat.clone(),
                    json!({
                        "demand_mps2": [m.onset_rms_error_demand_mps2.x, m.onset_rms_error_demand_mps2.y],
                        "unscaled_mps2": [m.onset_rms_error_unscaled_mps2.x, m.onset_rms_error_unscaled_mps2.y],
                    }),
                )
            })
            .collect();
        json!({ "segment": s.segment, "name": s.name, "seats": seats })
    };
    let mut segs: Vec<Value> = vec![seg(&r.whole_flight)];
    segs.extend(r.segments.iter().map(seg));
    json!({ "script": r.script, "segments": segs })
}

#[test]
fn onset_errors_per_segment_match_the_golden_values() {
    let update = std::env::var_os("XMOTION_UPDATE_GOLDEN").is_some();
    let mut errors = Vec::new();
    let mut written = Vec::new();
    for script in SCRIPTS {
        let got = figures(&report(script));
        let file = common::workspace_root().join(format!("tests/golden/{script}.json"));
        if update {
            std::fs::write(&file, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
            written.push(file.display().to_string());
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap_or_else(|e| {
            panic!(
                "{}: {e} (create it with XMOTION_UPDATE_GOLDEN=1)",
                file.display()
            )
        });
        let want: Value = serde_json::from_str(&text).unwrap();
        common::compare_golden(script, &got, &want, (ABS_TOL, REL_TOL), &mut errors);
    }
    // A run that rewrote the goldens compared nothing: it must not pass.
    assert!(
        written.is_empty(),
        "XMOTION_UPDATE_GOLDEN is set: wrote {} golden files and checked none of them:\n{}\n\
         review the diff, commit it with the reason, and re-run without XMOTION_UPDATE_GOLDEN",
        written.len(),
        written.join("\n")
    );
    assert!(
        errors.is_empty(),
        "{} figures moved beyond {REL_TOL} relative + {ABS_TOL} m/s²:\n{}",
        errors.len(),
        errors.join("\n")
    );
}

/// The dissertation claims ROMA delivers onset cues better than CLWF. For
/// every segment with onset content the report must say, in plain words,
/// whether ROMA's error is below both CLWF's and the still seat's — and
/// what it says must match its own numbers. The metric is never bent.
#[test]
fn the_report_states_the_comparison_truthfully() {
    for script in SCRIPTS {
        let r = report(script);
        for s in &r.segments {
            for (axis, content) in [("x", s.onset_content.x), ("y", s.onset_content.y)] {
                if !content {
                    continue;
                }
                let err = |seat: &str| {
                    let m = s.seats.iter().find(|m| m.seat == seat).unwrap();
                    if axis == "x" {
                        m.onset_rms_error_demand_mps2.x
                    } else {
                        m.onset_rms_error_demand_mps2.y
                    }
                };
                let better = err("roma") < err("clwf") && err("roma") < err("still");
                let said_better = r.findings.iter().any(|f| {
                    f.contains(&format!(
                        "Segment \"{}\", onset {axis}: ROMA's error is below",
                        s.name
                    ))
                });
                let said_worse = r.findings.iter().any(|f| {
                    f.starts_with("ROMA no better")
                        && f.contains(&format!("\"{}\", onset {axis}", s.name))
                });
                assert!(
                    said_better == better && said_worse != better,
                    "{script}, segment {:?} onset {axis}: ROMA {} CLWF {} still {}; report said better={said_better} worse={said_worse}",
                    s.name,
                    err("roma"),
                    err("clwf"),
                    err("still")
                );
            }
        }
    }
}
