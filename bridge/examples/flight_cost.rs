//! One flight of the pipeline bench's cases, once, for an instruction
//! profiler (`valgrind --tool=callgrind`): the bench's wall-clock medians
//! are noisy on a loaded machine, instruction counts are not.
//!
//! ```text
//! cargo build --release -p bridge --example flight_cost
//! valgrind --tool=callgrind target/release/examples/flight_cost bare SCRIPT OUT
//! valgrind --tool=callgrind target/release/examples/flight_cost fly SCRIPT OUT
//! ```
//!
//! * `bare`: load the script and step JSBSim to the end (the bench's
//!   `flight/bare_jsbsim`);
//! * `fly`: the headless pipeline with ROMA on the default cabinet (the
//!   bench's `flight/bridge_fly_roma`), writing `OUT/vehicle.csv` and
//!   `OUT/ticks.csv`.

use bridge::config::CabinetConfig;
use bridge::flight::{load, step_to_end, FlyOptions};
use bridge::pipeline::{run, PipelineOptions};
use cueing::Algorithm;
use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        eprintln!("usage: flight_cost bare|fly SCRIPT OUT_DIR");
        std::process::exit(2);
    }
    let opts = FlyOptions::new(PathBuf::from(&args[2]), PathBuf::from(&args[3]));
    match args[1].as_str() {
        "bare" => {
            let (mut fdm, _) = load(&opts).expect("load");
            let n = step_to_end(&mut fdm).expect("step");
            println!("bare: {n} steps");
        }
        "fly" => {
            let popts = PipelineOptions {
                fly: opts,
                cabinet: CabinetConfig::default(),
                algorithms: vec![Algorithm::Roma],
            };
            let r = run(&popts, |_| {}).expect("run");
            println!("fly: {} samples, {} ticks", r.samples, r.ticks.len());
        }
        other => {
            eprintln!("unknown case {other} (bare or fly)");
            std::process::exit(2);
        }
    }
}
