//! Input validation as a user meets it (`docs/design.md §11`): the built
//! binary refuses a bad configuration, script or trace with a non-zero exit,
//! a message naming the field or line and its limit, and nothing written or
//! moved; plus the script and trace readers on random and mutated bytes.

mod common;

// The script and trace readers, included by path exactly as the fuzz target
// `fuzz/fuzz_targets/script_trace.rs` includes them: they build on std,
// roxmltree, thiserror, ryu and itoa alone, without JSBSim.
#[allow(dead_code)]
#[path = "../bridge/src/script.rs"]
mod script;
#[allow(dead_code)]
#[path = "../bridge/src/vehicle.rs"]
mod vehicle;
/// What `trace.rs` reads from the FDM wrapper: the sample type only.
mod fdm {
    pub use crate::vehicle::VehicleSample;
}
#[allow(dead_code)]
#[path = "../bridge/src/trace.rs"]
mod trace;

use proptest::prelude::*;
use script::{ScriptError, ScriptInfo, MAX_SEGMENT};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use trace::{parse_vehicle_csv, TraceError};

fn bridge(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bridge"))
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("the bridge binary runs")
}

/// Asserts a refusal: exit code 2 (an error, not a panic's 101 or an
/// abort's signal), every `needles` in stderr, and the directory `cwd`
/// still holding exactly the files `before`.
fn assert_refused(out: &Output, needles: &[&str], cwd: &Path, before: &[PathBuf]) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "exit {:?}: {err}", out.status);
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
    assert_eq!(files(cwd), before, "nothing written: {err}");
    err
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = walk(dir);
    v.sort();
    v
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        }
        v.push(p);
    }
    v
}

/// A temporary working directory with `name` holding `text`.
fn with_file(name: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join(name);
    std::fs::write(&p, text).unwrap();
    (d, p)
}

/// `scripts/c172x_turns.xml` with `from` replaced by `to` (once).
fn turns_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(common::script("c172x_turns.xml")).unwrap();
    assert!(text.contains(from), "{from:?} is in the script");
    text.replacen(from, to, 1)
}

const TURNS_RUN: &str = r#"<run start="0.0" end="120.0" dt="0.00833333333">"#;

// --- Item 1: time, rate and count fields ---------------------------------

#[test]
fn a_huge_io_timeout_is_refused_by_check_and_run_alike() {
    let (d, cfg) = with_file("cab.toml", "[servo]\nio_timeout_s = 1e30\n");
    let before = files(d.path());
    let check = bridge(d.path(), &["config", "--check", "cab.toml"]);
    let e = assert_refused(
        &check,
        &[
            "`servo.io_timeout_s` = 1e30",
            "must lie in [0.00001, 0.005] s",
        ],
        d.path(),
        &before,
    );
    assert!(!e.contains("panicked"), "{e}");
    let script = common::script("c172x_turns.xml");
    let run = bridge(
        d.path(),
        &[
            "run",
            "--config",
            cfg.to_str().unwrap(),
            "--port",
            "/nonexistent/tty",
            "--out",
            "out",
            script.to_str().unwrap(),
        ],
    );
    // The same validation, the same words; no run.log, no port opened.
    assert_refused(
        &run,
        &["`servo.io_timeout_s` = 1e30", "[0.00001, 0.005]"],
        d.path(),
        &before,
    );
}

#[test]
fn a_nanosecond_control_period_is_refused() {
    let (d, _) = with_file("cab.toml", "[cueing]\nperiod_s = 1e-9\n");
    let before = files(d.path());
    let out = bridge(d.path(), &["config", "--check", "cab.toml"]);
    assert_refused(
        &out,
        &["`cueing.period_s` = 1e-9", "[0.001, 0.02]"],
        d.path(),
        &before,
    );
    let run = bridge(
        d.path(),
        &[
            "run",
            "--config",
            "cab.toml",
            "--port",
            "/nonexistent/tty",
            "--aircraft",
            "c172x",
            "--out",
            "out",
        ],
    );
    assert_refused(&run, &["`cueing.period_s` = 1e-9"], d.path(), &before);
}

#[test]
fn a_watchdog_shorter_than_three_periods_is_refused() {
    let (d, _) = with_file(
        "cab.toml",
        "[cueing]\nperiod_s = 0.02\n[servo]\ncontroller_watchdog_s = 0.05\n",
    );
    let before = files(d.path());
    let out = bridge(d.path(), &["config", "--check", "cab.toml"]);
    assert_refused(
        &out,
        &["`servo.controller_watchdog_s` = 0.05", "3 control periods"],
        d.path(),
        &before,
    );
}

// --- Item 2: scripts and traces --------------------------------------------

#[test]
fn a_script_step_of_a_second_or_more_is_refused_with_its_line() {
    for dt in ["10", "1", "-0.01", "0", "nan"] {
        let text = turns_with(
            TURNS_RUN,
            &format!(r#"<run start="0.0" end="120.0" dt="{dt}">"#),
        );
        let (d, _) = with_file("s.xml", &text);
        let before = files(d.path());
        let out = bridge(d.path(), &["fly", "--quiet", "--out", "out", "s.xml"]);
        assert_refused(&out, &["s.xml", "line 10"], d.path(), &before);
    }
}

#[test]
fn a_zero_step_is_refused_by_run_too() {
    let text = turns_with(TURNS_RUN, r#"<run start="0.0" end="120.0" dt="0">"#);
    let (d, _) = with_file("s.xml", &text);
    let before = files(d.path());
    let out = bridge(
        d.path(),
        &["run", "--port", "/nonexistent/tty", "--out", "out", "s.xml"],
    );
    assert_refused(&out, &["s.xml", "line 10", "dt = 0 s"], d.path(), &before);
}

#[test]
fn fly_dt_outside_the_band_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let before = files(d.path());
    let script = common::script("c172x_turns.xml");
    for dt in ["10", "0", "-1"] {
        let out = bridge(
            d.path(),
            &[
                "fly",
                "--quiet",
                "--out",
                "out",
                &format!("--dt={dt}"),
                script.to_str().unwrap(),
            ],
        );
        assert_refused(&out, &["--dt", "[0.0001, 1)"], d.path(), &before);
    }
}

#[test]
fn an_endless_script_is_refused() {
    let text = turns_with(
        TURNS_RUN,
        r#"<run start="0.0" end="1e9" dt="0.00833333333">"#,
    );
    let (d, _) = with_file("s.xml", &text);
    let before = files(d.path());
    let out = bridge(d.path(), &["fly", "--quiet", "--out", "out", "s.xml"]);
    assert_refused(&out, &["line 10", "1000000000", "36000"], d.path(), &before);
}

#[test]
fn a_huge_segment_number_in_a_script_is_refused_with_its_line() {
    let text = turns_with(
        r#"<set name="bridge/segment" value="1"/>"#,
        r#"<set name="bridge/segment" value="4000000000"/>"#,
    );
    let (d, _) = with_file("s.xml", &text);
    let before = files(d.path());
    let out = bridge(d.path(), &["fly", "--quiet", "--out", "out", "s.xml"]);
    assert_refused(
        &out,
        &[
            "s.xml",
            "line 17",
            "4000000000",
            &format!("0..={MAX_SEGMENT}"),
        ],
        d.path(),
        &before,
    );
}

#[test]
fn a_huge_segment_number_in_a_trace_is_refused_with_its_line() {
    let trace = "t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps,r_radps,segment\n\
                 0,0,0,-9.8,0,0,0,0\n0.01,0,0,-9.8,0,0,0,4000000000\n";
    let (d, _) = with_file("trace.csv", trace);
    let before = files(d.path());
    let out = bridge(d.path(), &["cue", "--input", "trace.csv", "--out", "out"]);
    assert_refused(
        &out,
        &["trace.csv", "line 3", "segment", "4000000000"],
        d.path(),
        &before,
    );
}

// --- Item 3: messages -------------------------------------------------------

#[test]
fn a_stroke_narrower_than_home_names_the_fields() {
    let (d, _) = with_file("cab.toml", "[platform]\np_max_m = 0.21\n");
    let before = files(d.path());
    let out = bridge(d.path(), &["config", "--check", "cab.toml"]);
    let e = assert_refused(
        &out,
        &[
            "`platform.p_max_m` = 0.21",
            "`platform.p_min_m` = 0.203",
            "home slider position",
        ],
        d.path(),
        &before,
    );
    assert!(!e.contains("NaN"), "{e}");
}

/// A turntable stop on one side only is refused with both fields named
/// (the supervisor's goals unwrap only a turntable without stops,
/// docs/design.md §4); stops on both sides, or none, load.
#[test]
fn a_turntable_stop_on_one_side_only_is_refused() {
    for (text, needles) in [
        (
            "[platform]\nturntable_min_deg = -300.0\n",
            [
                "`platform.turntable_max_deg` = inf",
                "the turntable needs stops on both sides or none (platform.turntable_min_deg = -300)",
            ],
        ),
        (
            "[platform]\nturntable_max_deg = 300.0\n",
            [
                "`platform.turntable_min_deg` = -inf",
                "the turntable needs stops on both sides or none (platform.turntable_max_deg = 300)",
            ],
        ),
    ] {
        let (d, _) = with_file("cab.toml", text);
        let before = files(d.path());
        let out = bridge(d.path(), &["config", "--check", "cab.toml"]);
        assert_refused(&out, &needles, d.path(), &before);
    }
    for text in [
        "[platform]\nturntable_min_deg = -300.0\nturntable_max_deg = 300.0\n",
        "[platform]\nturntable_min_deg = -inf\nturntable_max_deg = inf\n",
    ] {
        let (d, _) = with_file("cab.toml", text);
        let out = bridge(d.path(), &["config", "--check", "cab.toml"]);
        assert!(
            out.status.success(),
            "{text:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn a_missing_file_is_named_once() {
    let d = tempfile::tempdir().unwrap();
    let before = files(d.path());
    for args in [
        &["config", "--check", "nope.toml"][..],
        &["cue", "--input", "nope.csv", "--out", "out"][..],
        &[
            "fly",
            "--quiet",
            "--config",
            "nope.toml",
            "--out",
            "out",
            "x.xml",
        ][..],
    ] {
        let out = bridge(d.path(), args);
        let e = String::from_utf8_lossy(&out.stderr).into_owned();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains("nope.") || e.contains("x.xml"), "{args:?}: {e}");
        // Every phrase at most once: no "No such file…: No such file…".
        for part in e.trim().split(": ").skip(1) {
            assert_eq!(e.matches(part).count(), 1, "{part:?} repeats in {e}");
        }
        assert_eq!(files(d.path()), before);
    }
}

#[test]
fn an_unknown_table_lists_every_table() {
    let (d, _) = with_file(
        "cab.toml",
        "[limits]\nslider_speed_mps = 0.2\n[servos]\nport = \"x\"\n",
    );
    let before = files(d.path());
    let out = bridge(d.path(), &["config", "--check", "cab.toml"]);
    assert_refused(
        &out,
        &[
            "line 3",
            "`servos`",
            "`platform`, `limits`, `axes`, `cueing`, `servo`",
        ],
        d.path(),
        &before,
    );
}

// --- Item 4: import circles -----------------------------------------------

/// The source text of `rel` (from the workspace root) without comments.
fn code(rel: &str) -> String {
    std::fs::read_to_string(common::workspace_root().join(rel))
        .unwrap()
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_three_import_circles_stay_broken() {
    // config ↔ servo: the servo layer reads the config, never the reverse.
    assert!(!code("bridge/src/config.rs").contains("crate::servo"));
    assert!(code("bridge/src/servo/mod.rs").contains("crate::config"));
    // fdm ↔ script: the script convention (and its segment property) knows
    // nothing of JSBSim; the FDM wrapper reads scripts.
    let script = code("bridge/src/script.rs");
    assert!(!script.contains("crate::fdm") && !script.contains("jsbsim"));
    assert!(script.contains("pub const SEGMENT_PROPERTY"));
    assert!(!code("bridge/src/fdm.rs").contains("const SEGMENT_PROPERTY"));
    // design indices ↔ weights.
    assert!(!code("cueing/src/design/indices.rs").contains("weights"));
    assert!(code("cueing/src/design/weights.rs").contains("super::indices"));
}

#[test]
fn one_count_conversion_serves_config_and_link() {
    let axes = bridge::config::AxesConfig::default();
    let p = [0.25, 0.21, 1.0];
    let c = axes.to_counts(p);
    // The controller's counts are these (widened), the link's are these.
    assert_eq!(c, [94_000, 14_000, 79_577]);
    let back = axes.to_si(c);
    for i in 0..3 {
        assert!((back[i] - p[i]).abs() < 1e-4, "{back:?}");
    }
}

// --- Item 5: the readers on arbitrary bytes --------------------------------

/// A line number an error names, if any.
fn script_error_has_a_place(e: &ScriptError) -> bool {
    match e {
        ScriptError::Invalid { line, .. } => *line >= 1,
        // roxmltree's message carries `row:column` where the text has one
        // (an empty document has none).
        ScriptError::Xml { path, .. }
        | ScriptError::NotAScript { path, .. }
        | ScriptError::Refused { path, .. } => path == Path::new("fuzz.xml"),
        ScriptError::Io { .. } => false,
    }
}

fn corpus(dir: &str) -> Vec<Vec<u8>> {
    let d = common::workspace_root().join("fuzz/corpus").join(dir);
    let mut v: Vec<Vec<u8>> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| std::fs::read(e.unwrap().path()).unwrap())
        .collect();
    v.sort();
    v
}

/// Runs both readers on `bytes` the way the fuzz target does; panics (the
/// failure) only on a panic inside a reader or an error without a place.
fn read_both(bytes: &[u8]) {
    if let Ok(text) = std::str::from_utf8(bytes) {
        match ScriptInfo::parse(text, Path::new("fuzz.xml")) {
            Ok(info) => {
                assert!(info.segments.len() <= MAX_SEGMENT as usize + 1);
                assert!(info.end_s.is_finite() && info.start_s <= info.end_s);
            }
            Err(e) => assert!(script_error_has_a_place(&e), "{e}"),
        }
    }
    match parse_vehicle_csv(bytes, Path::new("fuzz.csv")) {
        Ok(rows) => {
            assert!(!rows.is_empty());
            assert!(rows
                .iter()
                .all(|r| r.is_finite() && r.segment <= MAX_SEGMENT));
        }
        Err(TraceError::BadRow { line, .. }) => assert!(line >= 1),
        Err(TraceError::MissingColumn { .. } | TraceError::Empty { .. }) => {}
        Err(e @ TraceError::Io { .. }) => panic!("a byte slice never fails to read: {e}"),
    }
}

#[test]
fn the_corpus_reads_without_panics_and_its_scripts_parse() {
    let scripts = corpus("script_trace");
    assert!(scripts.len() >= 4, "the corpus is kept");
    for bytes in &scripts {
        read_both(bytes);
    }
    // Each of our scripted flights is accepted.
    for name in [
        "c172x_turns.xml",
        "c172x_takeoff_climb.xml",
        "f16_aerobatics.xml",
    ] {
        let text = std::fs::read_to_string(common::script(name)).unwrap();
        ScriptInfo::parse(&text, Path::new(name)).unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_bytes_never_panic_a_reader(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        read_both(&bytes);
    }

    #[test]
    fn mutated_corpus_files_never_panic_a_reader(
        pick in any::<prop::sample::Index>(),
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..8),
    ) {
        let files = corpus("script_trace");
        let mut bytes = files[pick.index(files.len())].clone();
        for (at, byte, op) in edits {
            let i = at.index(bytes.len() + 1);
            match op {
                0 if i < bytes.len() => bytes[i] = byte,
                1 => bytes.insert(i, byte),
                _ if i < bytes.len() => { bytes.remove(i); }
                _ => bytes.push(byte),
            }
        }
        read_both(&bytes);
    }

    #[test]
    fn any_segment_number_in_a_script_is_named_or_refused(
        k in prop_oneof![0u64..=2 * MAX_SEGMENT as u64, any::<u64>()],
    ) {
        let text = format!(
            r#"<runscript name="s"><use aircraft="c172x" initialize="ic"/>
<run start="0" end="10" dt="0.01"><event name="seg">
<set name="bridge/segment" value="{k}"/></event></run></runscript>"#
        );
        match ScriptInfo::parse(&text, Path::new("s.xml")) {
            Ok(info) => {
                prop_assert!(k <= MAX_SEGMENT as u64);
                prop_assert_eq!(info.segments.len(), k as usize + 1);
                prop_assert_eq!(&info.segments[k as usize], "seg");
            }
            Err(e) => {
                prop_assert!(k > MAX_SEGMENT as u64);
                prop_assert!(e.to_string().contains("line 3"), "{}", e);
            }
        }
    }
}
