//! `bridge fly` as a user runs it: output files, exit codes, and no stray
//! files in the working directory.

mod common;

use std::process::Command;

fn bridge() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bridge"))
}

#[test]
fn fly_writes_vehicle_csv_and_nothing_else() {
    let cwd = tempfile::tempdir().unwrap();
    let out = bridge()
        .current_dir(cwd.path())
        .args(["fly", "--quiet", "--out", "run1"])
        .arg(common::script("c172x_takeoff_climb.xml"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("run1/vehicle.csv"),
        "says where its output went: {stdout}"
    );
    // JSBSim is silent by default: nothing of its chatter on either stream.
    assert!(
        out.stderr.is_empty(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!stdout.contains("JSBSim Flight Dynamics Model"), "{stdout}");

    // The working directory holds our output folder only (c172x declares
    // JSBout172B.csv, which must not appear).
    let entries: Vec<_> = std::fs::read_dir(cwd.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(entries, vec!["run1".to_string()]);
    let mut files: Vec<_> = std::fs::read_dir(cwd.path().join("run1"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "plots",
            "report.json",
            "report.md",
            "ticks.csv",
            "vehicle.csv"
        ]
    );

    let csv = std::fs::read_to_string(cwd.path().join("run1/vehicle.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("t_s,fx_mps2,fy_mps2,fz_mps2,p_radps"),
        "{header}"
    );
    let rows: Vec<_> = lines.collect();
    // 90 s at 120 Hz, one row per JSBSim step.
    assert_eq!(rows.len(), 10_800);
    assert!(rows
        .iter()
        .all(|r| r.split(',').count() == header.split(',').count()));
}

#[test]
fn a_bad_config_is_refused_before_any_motion() {
    let cwd = tempfile::tempdir().unwrap();
    std::fs::write(
        cwd.path().join("cab.toml"),
        "[limits]\nslider_speed_mps = 0.0\n",
    )
    .unwrap();
    let out = bridge()
        .current_dir(cwd.path())
        .args(["fly", "--config", "cab.toml", "--out", "o"])
        .arg(common::script("c172x_turns.xml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("limits.slider_speed_mps"),
        "names the field: {err}"
    );
    assert!(
        !cwd.path().join("o").exists(),
        "nothing was flown or written"
    );
}

#[test]
fn config_print_default_is_a_valid_config() {
    let cwd = tempfile::tempdir().unwrap();
    let out = bridge()
        .args(["config", "--print-default"])
        .output()
        .unwrap();
    assert!(out.status.success());
    std::fs::write(cwd.path().join("d.toml"), &out.stdout).unwrap();
    let check = bridge()
        .current_dir(cwd.path())
        .args(["config", "--check", "d.toml"])
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let parse =
        |b: &[u8]| -> toml::Value { toml::from_str(std::str::from_utf8(b).unwrap()).unwrap() };
    assert_eq!(
        parse(&check.stdout),
        parse(&out.stdout),
        "the default round-trips"
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("[servo]"));
}

#[test]
fn cue_names_the_bad_line_of_a_trace() {
    let cwd = tempfile::tempdir().unwrap();
    std::fs::write(
        cwd.path().join("t.csv"),
        "t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps,r_radps\n0,0,0,-9.8,0,0,0\n0.01,0,0,-9.8,0,0,0\n0.005,0,0,-9.8,0,0,0\n",
    )
    .unwrap();
    let out = bridge()
        .current_dir(cwd.path())
        .args(["cue", "--input", "t.csv", "--out", "o"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 4") && err.contains("backwards"), "{err}");
}

#[test]
fn missing_script_fails_cleanly_and_names_it() {
    let cwd = tempfile::tempdir().unwrap();
    let out = bridge()
        .current_dir(cwd.path())
        .args(["fly", "--out", "o", "no/such/script.xml"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "a plain error exit, not a signal"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no/such/script.xml"), "{err}");
    assert!(err.contains("not found"), "{err}");
}

#[test]
fn missing_aircraft_fails_cleanly_and_names_the_path() {
    let cwd = tempfile::tempdir().unwrap();
    let script = cwd.path().join("ghost.xml");
    std::fs::write(
        &script,
        r#"<runscript name="g"><use aircraft="ghost_plane" initialize="x"/><run start="0" end="1" dt="0.01"/></runscript>"#,
    )
    .unwrap();
    let out = bridge()
        .current_dir(cwd.path())
        .args(["fly", "--out", "o"])
        .arg(&script)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("aircraft/ghost_plane/ghost_plane.xml"),
        "{err}"
    );
}

#[test]
fn bad_jsbsim_root_is_named() {
    let out = bridge()
        .args(["fly", "--jsbsim-root", "/no/such/root", "--out"])
        .arg(tempfile::tempdir().unwrap().path())
        .arg(common::script("c172x_turns.xml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/no/such/root"));
}
