//! The headless pipeline end to end: determinism, limits of what is sent in
//! every scripted flight, and `bridge cue` reproducing a flight's ticks.

mod common;

use bridge::config::CabinetConfig;
use bridge::pipeline::{run_trace, PipelineResult};
use bridge::script::ScriptInfo;
use bridge::trace::read_vehicle_csv;
use cueing::Algorithm;
use std::path::Path;

const SCRIPTS: [&str; 7] = [
    "c172x_takeoff_climb.xml",
    "c172x_turns.xml",
    "c172x_doublets.xml",
    "c172x_pullup_pushover.xml",
    "c172x_rudder_kicks.xml",
    "c172x_approach_landing.xml",
    "f16_aerobatics.xml",
];

fn cabinet_for(script: &str) -> CabinetConfig {
    let info = ScriptInfo::read(&common::script(script)).unwrap();
    common::cabinet_of(&info.aircraft)
}

fn fly(script: &str, out: &Path) -> PipelineResult {
    common::fly_pipeline(script, out).0
}

#[test]
fn same_flight_twice_gives_byte_identical_ticks() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let ra = fly("c172x_doublets.xml", a.path());
    let rb = fly("c172x_doublets.xml", b.path());
    assert!(ra.ticks.len() > 10_000);
    let ta = std::fs::read(&ra.ticks_csv).unwrap();
    let tb = std::fs::read(&rb.ticks_csv).unwrap();
    assert!(
        ta == tb,
        "ticks.csv differs between two runs of the same flight"
    );
    assert_eq!(
        std::fs::read(&ra.vehicle_csv).unwrap(),
        std::fs::read(&rb.vehicle_csv).unwrap()
    );
}

#[test]
fn nothing_sent_is_out_of_bounds_in_any_flight() {
    for script in SCRIPTS {
        let dir = tempfile::tempdir().unwrap();
        let r = fly(script, dir.path());
        let cab = cabinet_for(script);
        let lims = cab.axis_limits();
        let t = cab.cueing.period_s;
        for alg in [Algorithm::Roma, Algorithm::Clwf] {
            let cmds: Vec<[f64; 3]> = r
                .ticks
                .iter()
                .filter(|x| x.algorithm == alg)
                .map(|x| [x.out.cmd.p1, x.out.cmd.p2, x.out.cmd.turntable])
                .collect();
            assert!(cmds.len() > 5000, "{script}: {} ticks", cmds.len());
            let mut v_prev = [0.0; 3];
            for (k, c) in cmds.iter().enumerate() {
                for ax in 0..3 {
                    let l = &lims[ax];
                    assert!(
                        c[ax] >= l.min && c[ax] <= l.max,
                        "{script} {alg:?} tick {k} axis {ax}: {} outside",
                        c[ax]
                    );
                    if k > 0 {
                        let v = (c[ax] - cmds[k - 1][ax]) / t;
                        assert!(
                            v.abs() <= l.v_max * (1.0 + 1e-9),
                            "{script} {alg:?} tick {k} axis {ax}: speed {v}"
                        );
                        let a = (v - v_prev[ax]) / t;
                        assert!(
                            a.abs() <= l.a_max * (1.0 + 1e-6) + 1e-9,
                            "{script} {alg:?} tick {k} axis {ax}: accel {a}"
                        );
                        v_prev[ax] = v;
                    }
                }
            }
            // The head-acceleration bound holds for what was sent, on every
            // tick (docs/design.md §9), and the last stage never had to hand
            // a tick to the motors alone.
            let l = &cab.cueing;
            let bound = [
                l.head_height_pitch_m * l.limits.pitch_roll_accel_rad_s2,
                l.head_height_roll_m * l.limits.pitch_roll_accel_rad_s2,
            ];
            let mine = || r.ticks.iter().filter(move |x| x.algorithm == alg);
            for x in mine() {
                for (ax, b) in bound.iter().enumerate() {
                    assert!(
                        x.out.onset_sent[ax].abs() <= b * (1.0 + 1e-9),
                        "{script} {alg:?} tick {}: head onset {} above {b}",
                        x.out.k,
                        x.out.onset_sent[ax]
                    );
                }
                assert_ne!(x.out.fallback, cueing::pose_limiter::Fallback::Motors);
            }
            // In the c172x flights ROMA plans inside the limits, so the last
            // stage never changes its pose; CLWF's take-off and the f16's loop
            // graze a corner of the workspace and are slowed there on a few
            // ticks (44 of 9000 and 18 of 10000 when this was written).
            let limited = mine().filter(|x| x.out.limited).count();
            if script.starts_with("c172x") && alg == Algorithm::Roma {
                assert_eq!(limited, 0, "{script} {alg:?}: the last stage acted");
            } else {
                assert!(
                    limited * 100 < cmds.len(),
                    "{script} {alg:?}: {limited} limited ticks"
                );
            }
        }
    }
}

#[test]
fn cue_on_a_flights_trace_reproduces_its_ticks() {
    let dir = tempfile::tempdir().unwrap();
    let flown = fly("c172x_rudder_kicks.xml", &dir.path().join("fly"));
    let samples = read_vehicle_csv(&flown.vehicle_csv).unwrap();
    assert_eq!(samples.len() as u64, flown.samples);
    let cued = run_trace(
        &samples,
        flown.script.clone(),
        &cabinet_for("c172x_rudder_kicks.xml"),
        &[Algorithm::Roma, Algorithm::Clwf],
        &dir.path().join("cue"),
    )
    .unwrap();
    assert_eq!(cued.ticks.len(), flown.ticks.len());
    let a = std::fs::read(&flown.ticks_csv).unwrap();
    let b = std::fs::read(&cued.ticks_csv).unwrap();
    assert!(a == b, "bridge cue's ticks.csv differs from bridge fly's");
}

#[test]
fn segments_follow_the_script() {
    let dir = tempfile::tempdir().unwrap();
    let r = fly("c172x_turns.xml", dir.path());
    assert_eq!(r.script.segments.len(), 6, "{:?}", r.script.segments);
    assert_eq!(r.script.segments[2], "right turn to 090");
    let seg_at = |t: f64| r.ticks.iter().find(|x| x.out.t_s >= t).unwrap().segment;
    assert_eq!(seg_at(10.0), 1);
    assert_eq!(seg_at(30.0), 2);
    assert_eq!(seg_at(116.0), 5);
}
