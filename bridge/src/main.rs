//! `bridge`: the command-line front end of the motion-seat bridge.
//!
//! Subcommands fly JSBSim scripts headless through the whole chain (`fly`,
//! and `cue` on a recorded trace), check configurations (`config`), tune
//! motion profiles (`tune`), design the platform (`design`, `workspace`),
//! drive the cabinet in real time over a serial port (`run`), stand in for
//! the servo controller (`servo-sim`) and measure the runtime (`bench`).
//! Each lives in `cmd/`. Only this binary uses `anyhow`; the library returns
//! typed errors.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Flight-simulator bridge for rotation-only motion seats.
#[derive(Debug, Parser)]
#[command(name = "bridge", version, about, long_about = None)]
struct Cli {
    /// Log level for the bridge and JSBSim's own messages
    /// (error, warn, info, debug, trace). `RUST_LOG` overrides it.
    #[arg(long, global = true, default_value = "warn")]
    log_level: String,

    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Fly a JSBSim script headless: trace, control ticks, motor commands, report.
    Fly(cmd::fly::FlyArgs),
    /// Run the cueing and the report on a recorded trace (CSV).
    Cue(cmd::cue::CueArgs),
    /// Print or check a cabinet configuration.
    Config(cmd::config::ConfigArgs),
    /// Tune an aircraft's motion profile with the GA on the training flights, scored on the held-out ones.
    Tune(cmd::tune::TuneArgs),
    /// The cabinet runtime: fly in real time and drive the seat over a serial port.
    Run(cmd::run::RunArgs),
    /// Optimise the platform geometry (spread angle and more) with the GA.
    Design(cmd::design::DesignArgs),
    /// Workspace figures at a spread angle, and the inverse kinematics of a pose.
    Workspace(cmd::workspace::WorkspaceArgs),
    /// A virtual servo controller (xmotion protocol) on a pseudo-terminal, with fault injection.
    ServoSim(cmd::servo_sim::ServoSimArgs),
    /// Real-time benchmarks of the cabinet runtime against servo-sim.
    Bench(cmd::bench::BenchArgs),
    /// The pilot's input devices: list them, or watch live values for calibration.
    Controls(cmd::controls::ControlsArgs),
    /// Record another simulator's motion (FlightGear, X-Plane over UDP) as a vehicle.csv trace.
    Record(cmd::record::RecordArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    bridge::logging::init(&cli.log_level);
    let result = match cli.command {
        Command::Fly(args) => cmd::fly::run_fly(args),
        Command::Cue(args) => cmd::cue::run_cue(args),
        Command::Config(args) => cmd::config::run_config(args),
        Command::Tune(args) => cmd::tune::run_tune(args),
        Command::Run(args) => cmd::run::run_cabinet(args),
        Command::Design(args) => cmd::design::run_design(args),
        Command::Workspace(args) => cmd::workspace::run_workspace(args),
        Command::ServoSim(args) => cmd::servo_sim::run_servo_sim(args),
        Command::Bench(args) => cmd::bench::run_bench(args),
        Command::Controls(args) => cmd::controls::run_controls(args),
        Command::Record(args) => cmd::record::run_record(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", error_chain(&err));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes joined by ": ", leaving out a cause whose text
/// the message before it already ends with (an error that prints its
/// source, as `cannot read PATH: No such file…`, would otherwise print it
/// twice).
fn error_chain(err: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if out.ends_with(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}
