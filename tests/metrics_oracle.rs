//! The report's onset metrics recomputed from `ticks.csv` by a helper
//! written here from the formula alone (docs/design.md §6), then compared
//! with `report.json`.
//!
//! The onset the seat delivers at the head is `ℓ_pitch·(β_k − 2β_(k−1) +
//! β_(k−2))/T²` for x and `−ℓ_roll·(γ_k − 2γ_(k−1) + γ_(k−2))/T²` for y, from
//! the sent pose, the seat at rest at home before the first tick. A seat's
//! onset error in a segment is the RMS over the segment's ticks of the
//! delivered onset minus the reference: the scaled onset demand, or the
//! unscaled high-passed vehicle specific force. The still seat delivers
//! nothing, so its error is the RMS of the reference itself.

mod common;

use bridge::report::{build, write};
use serde_json::Value;
use std::collections::HashMap;

/// One row of `ticks.csv`, the columns this helper needs.
struct Tick {
    segment: u32,
    algorithm: String,
    demand: [f64; 2],
    unscaled: [f64; 2],
    sent_pitch: f64,
    sent_roll: f64,
}

fn read_ticks(text: &str) -> Vec<Tick> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("ticks.csv has no {name} column"))
    };
    let (seg, alg) = (col("segment"), col("algorithm"));
    let (dx, dy) = (col("ax_demand_mps2"), col("ay_demand_mps2"));
    let (ux, uy) = (col("ax_vehicle_hp_mps2"), col("ay_vehicle_hp_mps2"));
    let (sp, sr) = (col("sent_pitch_rad"), col("sent_roll_rad"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), header.len(), "row {l}");
            let num = |i: usize| {
                f[i].parse::<f64>()
                    .unwrap_or_else(|e| panic!("{}: {e}", f[i]))
            };
            Tick {
                segment: f[seg].parse().unwrap(),
                algorithm: f[alg].to_string(),
                demand: [num(dx), num(dy)],
                unscaled: [num(ux), num(uy)],
                sent_pitch: num(sp),
                sent_roll: num(sr),
            }
        })
        .collect()
}

/// Per-tick delivered onset `[x, y]` of one algorithm's ticks in order.
///
/// The first tick has no previous tick to difference against: the
/// controller reports 0 there, and so does this helper (the seat's move
/// away from home on that tick, if any, is left out of the score; see
/// `first_tick_move` in the test).
fn delivered_onset(ticks: &[&Tick], l_pitch: f64, l_roll: f64, period: f64) -> Vec<[f64; 2]> {
    let (mut b1, mut b2, mut g1, mut g2) = (0.0, 0.0, 0.0, 0.0);
    let t2 = period * period;
    ticks
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let x = l_pitch * (t.sent_pitch - 2.0 * b1 + b2) / t2;
            let y = -l_roll * (t.sent_roll - 2.0 * g1 + g2) / t2;
            (b2, b1, g2, g1) = (b1, t.sent_pitch, g1, t.sent_roll);
            if k == 0 {
                [0.0, 0.0]
            } else {
                [x, y]
            }
        })
        .collect()
}

fn root_mean_square(values: &[f64]) -> f64 {
    (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + b.abs())
}

#[test]
fn onset_errors_in_report_json_match_a_recomputation_from_ticks_csv() {
    let script = "c172x_rudder_kicks";
    let out = tempfile::tempdir().unwrap();
    let (result, cabinet) = common::fly_pipeline(&format!("{script}.xml"), out.path());
    write(&build(&result, &cabinet), out.path()).unwrap();

    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("report.json")).unwrap())
            .unwrap();
    let ticks = read_ticks(&std::fs::read_to_string(out.path().join("ticks.csv")).unwrap());
    let (l_pitch, l_roll, period) = (
        cabinet.cueing.head_height_pitch_m,
        cabinet.cueing.head_height_roll_m,
        cabinet.cueing.period_s,
    );

    // Delivered onset per algorithm, over the whole flight in tick order.
    let mut by_alg: HashMap<String, (Vec<&Tick>, Vec<[f64; 2]>)> = HashMap::new();
    for t in &ticks {
        by_alg.entry(t.algorithm.clone()).or_default().0.push(t);
    }
    for (rows, onset) in by_alg.values_mut() {
        *onset = delivered_onset(rows, l_pitch, l_roll, period);
    }
    assert_eq!(by_alg.len(), 2, "roma and clwf in ticks.csv");
    for (alg, (rows, _)) in &by_alg {
        eprintln!(
            "{alg}: first tick's sent pitch {} rad, roll {} rad (first_tick_move)",
            rows[0].sent_pitch, rows[0].sent_roll
        );
    }

    let mut segments: Vec<&Value> = vec![&report["whole_flight"]];
    segments.extend(report["segments"].as_array().unwrap());
    let mut checked = 0;
    let mut with_onset = 0;
    for seg in segments {
        let number = seg["segment"].as_u64().map(|n| n as u32);
        let name = seg["name"].as_str().unwrap();
        for m in seg["seats"].as_array().unwrap() {
            let seat = m["seat"].as_str().unwrap();
            // The still seat delivers zero on the reference of any algorithm.
            let (rows, onset) = by_alg
                .get(if seat == "still" { "roma" } else { seat })
                .unwrap_or_else(|| panic!("seat {seat} not in ticks.csv"));
            let keep: Vec<usize> = (0..rows.len())
                .filter(|&k| number.is_none_or(|n| rows[k].segment == n))
                .collect();
            assert_eq!(
                keep.len() as u64,
                seg["ticks"].as_u64().unwrap(),
                "{name} ticks"
            );
            for (i, axis) in ["x", "y"].into_iter().enumerate() {
                let delivered = |k: usize| if seat == "still" { 0.0 } else { onset[k][i] };
                let e_demand: Vec<f64> = keep
                    .iter()
                    .map(|&k| delivered(k) - rows[k].demand[i])
                    .collect();
                let e_unscaled: Vec<f64> = keep
                    .iter()
                    .map(|&k| delivered(k) - rows[k].unscaled[i])
                    .collect();
                let (want_d, want_u) = (root_mean_square(&e_demand), root_mean_square(&e_unscaled));
                let got_d = m["onset_rms_error_demand_mps2"][axis].as_f64().unwrap();
                let got_u = m["onset_rms_error_unscaled_mps2"][axis].as_f64().unwrap();
                assert!(
                    close(got_d, want_d),
                    "{name} {seat} {axis}: report.json demand error {got_d}, recomputed {want_d}"
                );
                assert!(
                    close(got_u, want_u),
                    "{name} {seat} {axis}: report.json unscaled error {got_u}, recomputed {want_u}"
                );
                checked += 2;
                with_onset += usize::from(seat != "still" && want_d > 1e-3);
            }
        }
    }
    // Whole flight plus segments, three seats, two axes, two references.
    assert!(checked >= 2 * 12, "only {checked} figures checked");
    assert!(
        with_onset > 0,
        "no seat delivered any onset: the check compared zeros"
    );
}
