//! The flight manifest (`scripts/flights.toml`) and the held-out flights.
//!
//! The manifest lists every scripted flight with its aircraft and set
//! (`train` for `bridge tune`, `heldout` for scoring only). The held-out set
//! holds our newer flights and some of JSBSim's own example scripts, which
//! the repository never copies: `jsbsim:scripts/NAME.xml` names them inside
//! the data set the build unpacked.
//!
//! Every held-out flight is flown as a user flies it, through `bridge fly`
//! from the repository root (so the aircraft's motion profile comes from
//! `aircraft/`), and must hold what the cabinet needs: the report scores
//! every seat in every segment, nothing sent broke a limit, and every slider
//! and turntable command in `ticks.csv` stays inside its stroke, speed and
//! acceleration limits. JSBSim's examples also keep a golden of their
//! per-segment onset errors (one whole-flight segment when a script sets no
//! segment numbers), `tests/golden/jsbsim_<name>.json`, in the format and
//! with the tolerances of `tests/golden.rs`; our own new flights have theirs
//! in `tests/golden.rs`. Regenerate on purpose only, with
//!
//! ```sh
//! XMOTION_UPDATE_GOLDEN=1 cargo test -p bridge --no-fail-fast --test golden --test heldout
//! ```

mod common;

use bridge::config::{CabinetConfig, MotionProfile};
use bridge::flight::{fly, resolve_script, FlyOptions, JSBSIM_SCRIPT_PREFIX};
use bridge::script::ScriptInfo;
use serde::Deserialize;
use serde_json::{json, Value};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Relative tolerance on each golden figure (as in tests/golden.rs).
const REL_TOL: f64 = 0.02;
/// Absolute tolerance on each golden figure, m/s² (as in tests/golden.rs).
const ABS_TOL: f64 = 1e-3;

/// `scripts/flights.toml`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    /// The flights, in file order.
    flight: Vec<Flight>,
}

/// One entry of the manifest.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Flight {
    /// A path from the repository root, or `jsbsim:PATH`.
    script: String,
    /// The aircraft the script flies.
    aircraft: String,
    /// `train` or `heldout`.
    set: String,
}

fn manifest() -> Manifest {
    let path = common::workspace_root().join("scripts/flights.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The file a manifest entry names.
fn resolved(f: &Flight) -> PathBuf {
    let (path, in_root) = resolve_script(Path::new(&f.script), &bridge::fdm::default_root());
    if in_root {
        path
    } else {
        common::workspace_root().join(path)
    }
}

#[test]
fn resolve_script_reads_the_jsbsim_prefix_only() {
    let root = Path::new("/data/jsbsim");
    assert_eq!(
        resolve_script(Path::new("jsbsim:scripts/c1723.xml"), root),
        (root.join("scripts/c1723.xml"), true)
    );
    assert_eq!(
        resolve_script(Path::new("scripts/c172x_turns.xml"), root),
        (PathBuf::from("scripts/c172x_turns.xml"), false)
    );
    // A file whose name merely contains the prefix is a file.
    assert_eq!(
        resolve_script(Path::new("out/jsbsim:x.xml"), root),
        (PathBuf::from("out/jsbsim:x.xml"), false)
    );
}

#[test]
fn manifest_lists_every_flight_once_with_its_aircraft_and_a_known_set() {
    let m = manifest();
    let mut seen = BTreeSet::new();
    let mut sets: BTreeMap<(String, String), usize> = BTreeMap::new();
    for f in &m.flight {
        assert!(
            f.set == "train" || f.set == "heldout",
            "{}: set {:?} is neither train nor heldout",
            f.script,
            f.set
        );
        assert!(seen.insert(f.script.clone()), "{} listed twice", f.script);
        let path = resolved(f);
        assert!(
            path.is_file(),
            "{} does not resolve to a file ({})",
            f.script,
            path.display()
        );
        let info = ScriptInfo::read(&path).unwrap();
        assert_eq!(info.aircraft, f.aircraft, "{}: aircraft", f.script);
        *sets.entry((f.aircraft.clone(), f.set.clone())).or_default() += 1;
    }
    // Every flight of ours is listed (initial conditions are not flights).
    let dir = common::workspace_root().join("scripts");
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        if name.ends_with(".xml") && !name.starts_with("ic_") {
            let key = format!("scripts/{name}");
            assert!(seen.contains(&key), "{key} is not in scripts/flights.toml");
        }
    }
    // Each aircraft is tuned on some flights and scored on others.
    for aircraft in ["c172x", "f16"] {
        for set in ["train", "heldout"] {
            assert!(
                sets.contains_key(&(aircraft.to_string(), set.to_string())),
                "no {set} flight for {aircraft}: {sets:?}"
            );
        }
    }
    let outside = m
        .flight
        .iter()
        .filter(|f| f.set == "heldout" && f.script.starts_with(JSBSIM_SCRIPT_PREFIX))
        .count();
    assert!(outside >= 2, "{outside} of JSBSim's own scripts held out");
}

/// The cabinet `bridge fly` flies for `aircraft`: the built-in one with the
/// aircraft's profile applied.
fn cabinet(aircraft: &str) -> CabinetConfig {
    let dir = common::workspace_root().join("aircraft");
    let (p, f) = MotionProfile::find(&dir, aircraft)
        .unwrap()
        .unwrap_or_else(|| panic!("no motion profile for {aircraft}"));
    p.apply(&CabinetConfig::default(), &f).unwrap()
}

/// Flies `f` through `bridge fly` from the repository root into `out`;
/// returns its stdout.
fn bridge_fly(f: &Flight, out: &Path) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_bridge"))
        .current_dir(common::workspace_root())
        .args(["fly", "--quiet", "--out"])
        .arg(out)
        .arg(&f.script)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "bridge fly {}: {}",
        f.script,
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// Checks one axis' commands, one per control tick: inside `[lo, hi]`, and
/// its tick-to-tick speed and acceleration within the limits.
fn check_axis(
    what: &str,
    p: &[f64],
    period_s: f64,
    (lo, hi): (f64, f64),
    speed: f64,
    accel: f64,
    errors: &mut Vec<String>,
) {
    let slack = |limit: f64| limit * (1.0 + 1e-9) + 1e-9;
    for (k, x) in p.iter().enumerate() {
        if !(x.is_finite() && *x >= lo && *x <= hi) {
            errors.push(format!("{what} tick {k}: {x} outside [{lo}, {hi}]"));
            return;
        }
    }
    let v: Vec<f64> = p.windows(2).map(|w| (w[1] - w[0]) / period_s).collect();
    if let Some((k, x)) = v.iter().enumerate().find(|(_, x)| x.abs() > slack(speed)) {
        errors.push(format!("{what} tick {}: speed {x} above {speed}", k + 1));
    }
    let a = v.windows(2).map(|w| (w[1] - w[0]) / period_s);
    if let Some((k, x)) = a.enumerate().find(|(_, x)| x.abs() > slack(accel)) {
        errors.push(format!(
            "{what} tick {}: acceleration {x} above {accel}",
            k + 2
        ));
    }
}

/// Reads `ticks.csv` and checks every algorithm's slider and turntable
/// commands against the cabinet's limits.
fn check_ticks(
    script: &str,
    ticks: &Path,
    cab: &CabinetConfig,
    period_s: f64,
    errors: &mut Vec<String>,
) {
    let text = std::fs::read_to_string(ticks).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("ticks.csv has no {name} column"))
    };
    let (alg, p1, p2, tt) = (
        col("algorithm"),
        col("p1_m"),
        col("p2_m"),
        col("turntable_rad"),
    );
    let mut axes: BTreeMap<String, [Vec<f64>; 3]> = BTreeMap::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let e = axes.entry(f[alg].to_string()).or_default();
        for (i, c) in [p1, p2, tt].into_iter().enumerate() {
            e[i].push(f[c].parse().unwrap());
        }
    }
    assert!(!axes.is_empty(), "{script}: ticks.csv is empty");
    let (pl, l) = (&cab.platform, &cab.limits);
    let slider = (pl.p_min_m, pl.p_max_m);
    let turntable = (
        pl.turntable_min_deg.to_radians(),
        pl.turntable_max_deg.to_radians(),
    );
    for (name, [s1, s2, t]) in &axes {
        for (axis, p) in [("slider 1", s1), ("slider 2", s2)] {
            check_axis(
                &format!("{script}, {name}, {axis}"),
                p,
                period_s,
                slider,
                l.slider_speed_mps,
                l.slider_accel_mps2,
                errors,
            );
        }
        check_axis(
            &format!("{script}, {name}, turntable"),
            t,
            period_s,
            turntable,
            l.turntable_speed_dps.to_radians(),
            l.turntable_accel_dps2.to_radians(),
            errors,
        );
    }
}

/// The golden figures of a report: per segment (the whole flight first)
/// and seat, the onset RMS errors against the scaled demand and the
/// unscaled high-passed specific force, x and y (tests/golden.rs's shape).
fn figures(r: &Value) -> Value {
    let xy = |v: &Value| json!([v["x"], v["y"]]);
    let seg = |s: &Value| {
        let seats: serde_json::Map<String, Value> = s["seats"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                (
                    m["seat"].as_str().unwrap().to_string(),
                    json!({
                        "demand_mps2": xy(&m["onset_rms_error_demand_mps2"]),
                        "unscaled_mps2": xy(&m["onset_rms_error_unscaled_mps2"]),
                    }),
                )
            })
            .collect();
        json!({ "segment": s["segment"], "name": s["name"], "seats": seats })
    };
    let mut segs = vec![seg(&r["whole_flight"])];
    segs.extend(r["segments"].as_array().unwrap().iter().map(seg));
    json!({ "script": r["script"], "segments": segs })
}

/// The golden file of one of JSBSim's example scripts.
fn golden_file(script: &str) -> PathBuf {
    let stem = Path::new(script).file_stem().unwrap().to_str().unwrap();
    common::workspace_root().join(format!("tests/golden/jsbsim_{stem}.json"))
}

#[test]
fn heldout_flights_keep_the_seat_inside_its_limits_and_match_their_goldens() {
    let update = std::env::var_os("XMOTION_UPDATE_GOLDEN").is_some();
    let heldout: Vec<Flight> = manifest()
        .flight
        .into_iter()
        .filter(|f| f.set == "heldout")
        .collect();
    assert!(!heldout.is_empty());
    let mut errors = Vec::new();
    for f in &heldout {
        let out = tempfile::tempdir().unwrap();
        let stdout = bridge_fly(f, out.path());
        let profile = format!("aircraft/{}.toml", f.aircraft);
        assert!(
            stdout.contains(&format!("motion profile: {profile}")),
            "{}: flown without {profile}: {stdout}",
            f.script
        );
        let info = ScriptInfo::read(&resolved(f)).unwrap();
        let report: Value =
            serde_json::from_str(&std::fs::read_to_string(out.path().join("report.json")).unwrap())
                .unwrap();

        // Every seat is scored in every segment, and every named segment is there.
        let mut want: BTreeSet<String> = report["algorithms"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a.as_str().unwrap().to_string())
            .collect();
        want.insert("still".into());
        assert!(want.len() >= 3, "{}: seats {want:?}", f.script);
        let segments = report["segments"].as_array().unwrap();
        for s in std::iter::once(&report["whole_flight"]).chain(segments) {
            let got: BTreeSet<String> = s["seats"]
                .as_array()
                .unwrap()
                .iter()
                .map(|m| m["seat"].as_str().unwrap().to_string())
                .collect();
            assert_eq!(got, want, "{}, segment {}", f.script, s["name"]);
            for m in s["seats"].as_array().unwrap() {
                assert_eq!(
                    m["violations"]["ticks"], 0,
                    "{}, segment {}, {}: violations {}",
                    f.script, s["name"], m["seat"], m["violations"]
                );
            }
        }
        let numbers: Vec<u64> = segments
            .iter()
            .map(|s| s["segment"].as_u64().unwrap())
            .collect();
        let named: Vec<u64> = if info.segments.len() > 1 {
            (1..info.segments.len() as u64).collect()
        } else {
            vec![0] // no segment numbers: the whole flight is segment 0
        };
        assert_eq!(numbers, named, "{}: segments in the report", f.script);
        assert_eq!(report["violations_total"], 0, "{}", f.script);

        // Every command sent stays inside the cabinet's limits.
        let period_s = report["period_s"].as_f64().unwrap();
        let cab = cabinet(&f.aircraft);
        assert_eq!(period_s, cab.cueing.period_s);
        check_ticks(
            &f.script,
            &out.path().join("ticks.csv"),
            &cab,
            period_s,
            &mut errors,
        );

        // JSBSim's examples: their onset errors against the golden values.
        if f.script.starts_with(JSBSIM_SCRIPT_PREFIX) {
            let got = figures(&report);
            let file = golden_file(&f.script);
            if update {
                std::fs::write(&file, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
                continue;
            }
            let text = std::fs::read_to_string(&file).unwrap_or_else(|e| {
                panic!(
                    "{}: {e} (create it with XMOTION_UPDATE_GOLDEN=1)",
                    file.display()
                )
            });
            let want: Value = serde_json::from_str(&text).unwrap();
            common::compare_golden(&f.script, &got, &want, (ABS_TOL, REL_TOL), &mut errors);
        }
    }
    assert!(errors.is_empty(), "{}", errors.join("\n"));
}

/// The gusty approach's turbulence is random but seeded
/// (`atmosphere/randomseed`): two flights of the script write the same
/// bytes, and the same script with another seed flies differently (so the
/// turbulence is on, and the seed is what fixes it).
#[test]
fn the_gusty_approach_is_the_same_on_every_run() {
    let script = common::script("c172x_gusty_approach.xml");
    let vehicle = |script: &Path| {
        let out = tempfile::tempdir().unwrap();
        let s = fly(&FlyOptions::new(script, out.path()), |_| {}).unwrap();
        std::fs::read(s.vehicle_csv).unwrap()
    };
    let (a, b) = (vehicle(&script), vehicle(&script));
    assert!(a == b, "two runs of the same script differ");

    let text = std::fs::read_to_string(&script).unwrap();
    let seed = r#"<set name="atmosphere/randomseed" value="28"/>"#;
    assert!(text.contains(seed), "the script seeds its turbulence");
    let dir = tempfile::tempdir().unwrap();
    let other = dir.path().join("c172x_gusty_approach.xml");
    std::fs::write(
        &other,
        text.replace(seed, r#"<set name="atmosphere/randomseed" value="29"/>"#),
    )
    .unwrap();
    std::fs::copy(
        common::script("ic_c172x_approach.xml"),
        dir.path().join("ic_c172x_approach.xml"),
    )
    .unwrap();
    assert!(vehicle(&other) != a, "another seed flies the same gusts");
}

/// The limit check itself flags a command outside the stroke, too fast, or
/// accelerating too hard (and passes one at its limits).
#[test]
fn the_limit_check_catches_each_kind_of_violation() {
    let check = |p: &[f64]| {
        let mut e = Vec::new();
        check_axis("axis", p, 0.1, (0.0, 1.0), 1.0, 10.0, &mut e);
        e
    };
    // At its limits: speed 1 (0.1 per tick), acceleration 10 (from rest).
    assert!(check(&[0.5, 0.5, 0.6, 0.7, 0.8]).is_empty());
    assert!(check(&[0.5, 1.01])[0].contains("outside"));
    assert!(check(&[0.5, f64::NAN])[0].contains("outside"));
    assert!(check(&[0.5, 0.62])[0].contains("speed"));
    // Speed -0.9 then +0.9 within one tick: 18 against 10.
    assert!(check(&[0.5, 0.41, 0.5])[0].contains("acceleration"));
}
