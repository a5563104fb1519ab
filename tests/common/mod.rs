//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod proc;
pub mod pty;
pub mod servo_sim;
pub mod wire;

use std::path::{Path, PathBuf};

/// The workspace root (the folder holding `scripts/` and `aircraft/`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("bridge/ has a parent")
        .to_path_buf()
}

/// A scripted flight of ours, by file name.
pub fn script(name: &str) -> PathBuf {
    workspace_root().join("scripts").join(name)
}

/// The whole number after `key ` in `text` (e.g. a count in a run's
/// closing lines); panics when `key` is not there.
pub fn number_after(text: &str, key: &str) -> u64 {
    let tail = text
        .split(&format!("{key} "))
        .nth(1)
        .unwrap_or_else(|| panic!("no `{key}` in {text}"));
    tail.chars()
        .take_while(|c| c.is_ascii_digit())
        .collect::<String>()
        .parse()
        .unwrap()
}

/// A UDP port on loopback that was free a moment ago.
pub fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Compares a run's figures with a golden file's, recursively: numbers within
/// `tol` = (absolute, relative), everything else equal; each difference is
/// pushed to `errors` with its JSON path.
pub fn compare_golden(
    path: &str,
    got: &serde_json::Value,
    want: &serde_json::Value,
    tol: (f64, f64),
    errors: &mut Vec<String>,
) {
    use serde_json::Value;
    let (abs_tol, rel_tol) = tol;
    match (got, want) {
        (Value::Number(g), Value::Number(w)) => {
            let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
            if (g - w).abs() > abs_tol + rel_tol * w.abs() {
                errors.push(format!("{path}: {g} (golden {w})"));
            }
        }
        (Value::Array(g), Value::Array(w)) if g.len() == w.len() => {
            for (i, (a, b)) in g.iter().zip(w).enumerate() {
                compare_golden(&format!("{path}[{i}]"), a, b, tol, errors);
            }
        }
        (Value::Object(g), Value::Object(w)) if g.len() == w.len() => {
            for (k, b) in w {
                match g.get(k) {
                    Some(a) => compare_golden(&format!("{path}.{k}"), a, b, tol, errors),
                    None => errors.push(format!("{path}.{k}: missing")),
                }
            }
        }
        (g, w) if g == w => {}
        (g, w) => errors.push(format!("{path}: {g} (golden {w})")),
    }
}

/// The built-in cabinet with the motion profile of `aircraft` from the
/// repository's `aircraft/` folder applied (the built-in cabinet alone when
/// the aircraft has none).
pub fn cabinet_of(aircraft: &str) -> bridge::config::CabinetConfig {
    use bridge::config::{CabinetConfig, MotionProfile};
    let dir = workspace_root().join("aircraft");
    match MotionProfile::find(&dir, aircraft).unwrap() {
        Some((p, f)) => p.apply(&CabinetConfig::default(), &f).unwrap(),
        None => CabinetConfig::default(),
    }
}

/// The pipeline (ROMA and CLWF) on our scripted flight `file` with its
/// aircraft's cabinet ([`cabinet_of`]), writing into `out`: the result and
/// that cabinet.
pub fn fly_pipeline(
    file: &str,
    out: &Path,
) -> (
    bridge::pipeline::PipelineResult,
    bridge::config::CabinetConfig,
) {
    use bridge::pipeline::{run, PipelineOptions};
    let path = script(file);
    let info = bridge::script::ScriptInfo::read(&path).unwrap();
    let cabinet = cabinet_of(&info.aircraft);
    let opts = PipelineOptions {
        fly: bridge::flight::FlyOptions::new(&path, out),
        cabinet,
        algorithms: vec![cueing::Algorithm::Roma, cueing::Algorithm::Clwf],
    };
    (run(&opts, |_| {}).unwrap(), cabinet)
}
