//! Fuzz target: the script-header reader and the vehicle-trace reader on
//! arbitrary bytes. Neither may panic, abort or allocate without bound; a
//! refusal is an error value (naming a line where the input has one).
//!
//! The readers are included by path from the bridge crate (they are pure:
//! std, roxmltree, thiserror, ryu, itoa), so this target builds without
//! JSBSim. Run from the repository root:
//! `cargo +nightly fuzz run script_trace fuzz/corpus/script_trace -- -max_total_time=60`.
#![no_main]

#[allow(dead_code)]
#[path = "../../bridge/src/vehicle.rs"]
mod vehicle;
#[allow(dead_code)]
#[path = "../../bridge/src/script.rs"]
mod script;
/// What `trace.rs` reads from the FDM wrapper: the sample type only.
mod fdm {
    pub use crate::vehicle::VehicleSample;
}
#[allow(dead_code)]
#[path = "../../bridge/src/trace.rs"]
mod trace;

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(info) = script::ScriptInfo::parse(text, Path::new("fuzz.xml")) {
            assert!(info.segments.len() <= script::MAX_SEGMENT as usize + 1);
            assert!(info.end_s.is_finite() && info.start_s <= info.end_s);
        }
    }
    if let Ok(rows) = trace::parse_vehicle_csv(data, Path::new("fuzz.csv")) {
        assert!(rows
            .iter()
            .all(|r| r.is_finite() && r.segment <= script::MAX_SEGMENT));
    }
});
