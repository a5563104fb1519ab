//! `bridge cue --cueing all` on a short trace: every algorithm runs, the
//! report has the MPC seats, and the causal algorithms' ticks are the same
//! as when they run without the oracle's lookahead.

use std::path::Path;
use std::process::Command;

fn bridge() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bridge"))
}

/// 1.5 s at 120 Hz: rest, then a forward push and a roll rate (body axes:
/// z down, so gravity reads −9.81).
fn write_trace(path: &Path) {
    let mut s = String::from("t_s,fx_mps2,fy_mps2,fz_mps2,p_radps,q_radps,r_radps,segment\n");
    for j in 0..=180 {
        let t = j as f64 / 120.0;
        let on = t >= 0.4;
        let fx = if on { 1.2 } else { 0.0 };
        let p = if (0.6..1.0).contains(&t) { 0.15 } else { 0.0 };
        s.push_str(&format!("{t},{fx},0,-9.81,{p},0,0,{}\n", u8::from(on)));
    }
    std::fs::write(path, s).unwrap();
}

fn cue(dir: &Path, choice: &str, out: &str) -> std::process::Output {
    bridge()
        .current_dir(dir)
        .args(["cue", "--input", "t.csv", "--out", out, "--cueing", choice])
        .output()
        .unwrap()
}

/// The rows of `ticks.csv` whose algorithm column is `alg`.
fn rows(path: &Path, alg: &str) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| l.split(',').nth(3) == Some(alg))
        .map(str::to_owned)
        .collect()
}

#[test]
fn cue_all_runs_every_algorithm_and_reports_the_mpc_seats() {
    let cwd = tempfile::tempdir().unwrap();
    write_trace(&cwd.path().join("t.csv"));
    let all = cue(cwd.path(), "all", "all");
    assert!(
        all.status.success(),
        "{}",
        String::from_utf8_lossy(&all.stderr)
    );
    let both = cue(cwd.path(), "both", "both");
    assert!(
        both.status.success(),
        "{}",
        String::from_utf8_lossy(&both.stderr)
    );

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cwd.path().join("all/report.json")).unwrap())
            .unwrap();
    let seats: Vec<&str> = json["whole_flight"]["seats"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["seat"].as_str().unwrap())
        .collect();
    for want in ["roma", "clwf", "mpc", "mpc-oracle"] {
        assert!(seats.contains(&want), "{want} missing from {seats:?}");
    }

    // Every tick of the trace, once per algorithm, the oracle's last ones
    // included; the causal algorithms' rows byte-identical to the run
    // without the lookahead.
    let ticks_all = cwd.path().join("all/ticks.csv");
    let ticks_both = cwd.path().join("both/ticks.csv");
    let n = rows(&ticks_both, "roma").len();
    assert_eq!(n, 151, "1.5 s at 10 ms");
    for alg in ["roma", "clwf"] {
        assert_eq!(rows(&ticks_all, alg), rows(&ticks_both, alg), "{alg}");
    }
    for alg in ["mpc", "mpc-oracle"] {
        let r = rows(&ticks_all, alg);
        assert_eq!(r.len(), n, "{alg}");
        assert!(r.iter().all(|l| !l.contains("NaN")), "{alg}");
    }

    // Deterministic: the same run again writes the same file.
    let again = cue(cwd.path(), "all", "again");
    assert!(again.status.success());
    assert_eq!(
        std::fs::read(&ticks_all).unwrap(),
        std::fs::read(cwd.path().join("again/ticks.csv")).unwrap()
    );
}
