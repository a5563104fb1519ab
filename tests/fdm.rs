//! JSBSim through the safe wrapper: scripted flights, determinism across
//! threads, and the errors bad input gets.

mod common;

use bridge::fdm::{Fdm, FdmError, FdmOptions, VehicleSample};
use bridge::flight::{fly, load, FlyOptions};
use std::path::Path;

fn fly_all(script: &str) -> Vec<VehicleSample> {
    let opts = FlyOptions::new(common::script(script), "unused");
    let (mut fdm, _) = load(&opts).expect("script loads");
    let mut v = Vec::new();
    while let Some(s) = fdm.step().expect("step") {
        v.push(s);
    }
    v
}

#[test]
fn takeoff_rests_on_the_runway_then_climbs() {
    let samples = fly_all("c172x_takeoff_climb.xml");
    let last = samples.last().unwrap();
    assert!(
        (last.t_s - 90.0).abs() < 0.02,
        "ran to its end: {}",
        last.t_s
    );
    // Held on the brakes from 2 s to 6 s: the seat of the pants feels 1 g.
    let at_rest: Vec<_> = samples
        .iter()
        .filter(|s| s.t_s > 2.0 && s.t_s < 6.0)
        .collect();
    assert!(at_rest.len() > 400);
    for s in &at_rest {
        assert!(s.weight_on_wheels);
        let f = s.specific_force_body;
        let mag = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        assert!((mag - 9.81).abs() < 0.1, "|f| = {mag} at {} s", s.t_s);
        assert!(f[2] < -9.7, "specific force points up the body z: {}", f[2]);
    }
    let max_h = samples.iter().map(|s| s.h_agl_m).fold(f64::MIN, f64::max);
    assert!(max_h > 150.0, "climbed above 150 m AGL: {max_h}");
    assert!(!last.weight_on_wheels);
}

#[test]
fn turns_change_heading_and_stay_airborne() {
    let samples = fly_all("c172x_turns.xml");
    assert!((samples.last().unwrap().t_s - 120.0).abs() < 0.02);
    assert!(samples
        .iter()
        .all(|s| s.h_agl_m > 800.0 && !s.weight_on_wheels));
    let deg = |s: &VehicleSample| s.euler[2].to_degrees();
    let at = |t: f64| samples.iter().find(|s| s.t_s >= t).unwrap();
    assert!(
        (deg(at(48.0)) - 90.0).abs() < 5.0,
        "heading 090 after the right turn: {}",
        deg(at(48.0))
    );
    assert!(
        (deg(at(115.0)) - 330.0).abs() < 5.0,
        "heading 330 at the end: {}",
        deg(at(115.0))
    );
    let max_bank = samples.iter().map(|s| s.euler[0].abs()).fold(0.0, f64::max);
    assert!(
        max_bank.to_degrees() > 20.0,
        "banked into the turns: {}",
        max_bank.to_degrees()
    );
}

#[test]
fn two_threads_give_bit_identical_samples() {
    let alone = fly_all("c172x_turns.xml");
    let handles: Vec<_> = (0..2)
        .map(|_| std::thread::spawn(|| fly_all("c172x_turns.xml")))
        .collect();
    for h in handles {
        let other = h.join().expect("thread ran");
        assert_eq!(other.len(), alone.len());
        for (a, b) in alone.iter().zip(&other) {
            // Bit-identical, not approximately equal.
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
        }
    }
}

#[test]
fn properties_read_write_and_reject_unknown_names() {
    let opts = FlyOptions::new(common::script("c172x_turns.xml"), "unused");
    let (mut fdm, _) = load(&opts).unwrap();
    let alt = fdm.get("position/h-agl-ft").unwrap();
    assert!((alt - 3000.0).abs() < 1.0, "{alt}");
    let h = fdm.property("position/h-agl-ft").unwrap();
    assert_eq!(h.get(), alt);
    fdm.set("fcs/throttle-cmd-norm", 0.5).unwrap();
    assert_eq!(fdm.get("fcs/throttle-cmd-norm").unwrap(), 0.5);

    let e = fdm.get("no/such/thing").unwrap_err();
    assert!(matches!(e, FdmError::NoSuchProperty(_)));
    assert!(e.to_string().contains("no/such/thing"), "{e}");
    let e = fdm.set("no/such/thing", 1.0).unwrap_err();
    assert!(e.to_string().contains("no/such/thing"), "{e}");
    // Writing did not create it.
    assert!(!fdm.has_property("no/such/thing"));
    let e = fdm.property("still/not/here").unwrap_err();
    assert!(e.to_string().contains("still/not/here"), "{e}");
}

#[test]
fn missing_script_names_the_path() {
    let mut fdm = Fdm::new(&FdmOptions::default()).unwrap();
    let e = fdm
        .load_script(Path::new("/nowhere/flight.xml"), None, None)
        .unwrap_err();
    assert!(e.to_string().contains("/nowhere/flight.xml"), "{e}");
    assert!(matches!(fdm.step(), Err(FdmError::NotLoaded)));
}

#[test]
fn missing_aircraft_names_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("ghost.xml");
    std::fs::write(
        &script,
        r#"<?xml version="1.0"?>
<runscript name="ghost">
  <use aircraft="no_such_plane" initialize="reset00"/>
  <run start="0" end="1" dt="0.01"/>
</runscript>"#,
    )
    .unwrap();
    let mut fdm = Fdm::new(&FdmOptions::default()).unwrap();
    let e = fdm.load_script(&script, None, None).unwrap_err();
    let text = e.to_string();
    assert!(text.contains("no_such_plane"), "{text}");
    assert!(
        text.contains("aircraft/no_such_plane/no_such_plane.xml"),
        "{text}"
    );

    let e = fdm.load_model("no_such_plane", &script, 0.01).unwrap_err();
    assert!(
        e.to_string()
            .contains("aircraft/no_such_plane/no_such_plane.xml"),
        "{e}"
    );
}

#[test]
fn missing_initial_conditions_name_the_path() {
    let mut fdm = Fdm::new(&FdmOptions::default()).unwrap();
    let e = fdm
        .load_model("c172x", Path::new("/nowhere/ic.xml"), 1.0 / 120.0)
        .unwrap_err();
    assert!(e.to_string().contains("/nowhere/ic.xml"), "{e}");
    let e = fdm
        .load_script(
            &common::script("c172x_turns.xml"),
            None,
            Some(Path::new("/nowhere/ic2.xml")),
        )
        .unwrap_err();
    assert!(e.to_string().contains("/nowhere/ic2.xml"), "{e}");
}

#[test]
fn bad_jsbsim_xml_is_an_error_not_an_abort() {
    // A script whose aircraft exists but whose initial conditions file is
    // not XML: JSBSim fails inside, and the error comes back as a value.
    let dir = tempfile::tempdir().unwrap();
    let ic = dir.path().join("broken_ic.xml");
    std::fs::write(&ic, "this is not xml <<<").unwrap();
    let mut fdm = Fdm::new(&FdmOptions::default()).unwrap();
    let e = fdm.load_model("c172x", &ic, 1.0 / 120.0).unwrap_err();
    assert!(matches!(e, FdmError::Jsbsim(_)), "{e:?}");
    assert!(e.to_string().contains("broken_ic.xml"), "{e}");
}

#[test]
fn missing_data_root_is_named() {
    let e = Fdm::new(&FdmOptions {
        root: "/no/jsbsim/root".into(),
        output_dir: None,
    })
    .unwrap_err();
    assert!(e.to_string().contains("/no/jsbsim/root"), "{e}");
}

#[test]
fn declared_outputs_are_redirected_on_request() {
    let dir = tempfile::tempdir().unwrap();
    let mut opts = FlyOptions::new(common::script("c172x_turns.xml"), dir.path().join("out"));
    opts.jsbsim_outputs = true;
    let summary = fly(&opts, |_| {}).unwrap();
    assert!(summary.steps > 10_000);
    // c172x.xml declares JSBout172B.csv: it lands in OUT/jsbsim/.
    let declared = dir.path().join("out/jsbsim/JSBout172B.csv");
    let text = std::fs::read_to_string(&declared).expect("redirected output exists");
    assert!(text.lines().count() > 100, "JSBSim wrote its rows");
}
