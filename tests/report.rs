//! The report of a scripted flight: every seat of every segment and of the
//! whole flight carries the perception-grade score and the head metrics.

mod common;

use bridge::config::{CabinetConfig, MotionProfile};
use bridge::flight::FlyOptions;
use bridge::pipeline::{run, PipelineOptions};
use bridge::script::ScriptInfo;
use cueing::Algorithm;

#[test]
fn every_seat_of_every_segment_has_a_perceived_score() {
    let script = common::script("c172x_rudder_kicks.xml");
    let info = ScriptInfo::read(&script).unwrap();
    let dir = common::workspace_root().join("aircraft");
    let cabinet = match MotionProfile::find(&dir, &info.aircraft).unwrap() {
        Some((p, path)) => p.apply(&CabinetConfig::default(), &path).unwrap(),
        None => CabinetConfig::default(),
    };
    let out = tempfile::tempdir().unwrap();
    let opts = PipelineOptions {
        fly: FlyOptions::new(script, out.path()),
        cabinet,
        algorithms: vec![Algorithm::Roma, Algorithm::Clwf],
    };
    let result = run(&opts, |_| {}).unwrap();
    let report = bridge::report::build(&result, &cabinet);
    bridge::report::write(&report, out.path()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("report.json")).unwrap())
            .unwrap();
    let segments = json["segments"].as_array().unwrap();
    assert!(segments.len() >= 3, "{}", segments.len());
    for seg in segments.iter().chain([&json["whole_flight"]]) {
        let seats: Vec<&str> = seg["seats"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["seat"].as_str().unwrap())
            .collect();
        assert_eq!(seats, ["roma", "clwf", "still"]);
        for seat in seg["seats"].as_array().unwrap() {
            let p = &seat["perceived"];
            let score = p["score"].as_f64().unwrap();
            assert!(score.is_finite() && score >= 0.0, "{seat}");
            for c in ["x", "y", "z", "roll", "pitch", "yaw"] {
                assert!(p["rms_error"][c].as_f64().unwrap() >= 0.0, "{c}");
                assert!(p["false_cues"]["fraction"][c].as_f64().unwrap() <= 1.0);
            }
            assert!(seat["head"]["onset_max_mps2"]["x"].is_f64());
            // The onset metric stays beside it.
            assert!(seat["onset_rms_error_demand_mps2"]["x"].is_f64());
        }
    }
    // The tuner's score is the report's.
    let s = bridge::report::flight_score(&report, "roma").unwrap();
    assert_eq!(
        s.perceived_score,
        json["whole_flight"]["seats"][0]["perceived"]["score"]
            .as_f64()
            .unwrap()
    );
    assert_eq!(s.segment_scores.len(), segments.len());
    let md = std::fs::read_to_string(out.path().join("report.md")).unwrap();
    assert!(md.contains("## Perceived and head onset, per segment"));
    assert!(out.path().join("plots/perceived_score.svg").exists());
}
