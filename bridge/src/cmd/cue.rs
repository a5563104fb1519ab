//! `bridge cue`: the cueing and report of `bridge fly` on a recorded trace.

use super::common::{cabinet, profile_dir, with_profile, CueingArgs};
use anyhow::Context;
use bridge::pipeline::run_trace;
use bridge::script::ScriptInfo;
use bridge::trace::read_vehicle_csv;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `bridge cue`.
#[derive(Debug, Args)]
pub struct CueArgs {
    /// The recorded trace: CSV with the columns t_s, fx_mps2, fy_mps2,
    /// fz_mps2 (specific force at the head, aircraft body axes x fwd, y right,
    /// z down, m/s²), p_radps, q_radps, r_radps (body rates, rad/s), and
    /// optionally segment (whole numbers). `bridge fly` writes this format as
    /// vehicle.csv.
    #[arg(long)]
    pub input: PathBuf,

    /// Directory for ticks.csv and the report; created if missing.
    #[arg(long)]
    pub out: PathBuf,

    #[command(flatten)]
    pub cue: CueingArgs,

    /// The aircraft whose motion profile applies (aircraft/NAME.toml).
    /// Default: the script's aircraft if --script is given, else none.
    #[arg(long)]
    pub aircraft: Option<String>,

    /// The JSBSim script the trace came from, to name its segments.
    #[arg(long)]
    pub script: Option<PathBuf>,
}

/// Runs `bridge cue`.
pub fn run_cue(args: CueArgs) -> anyhow::Result<()> {
    let samples = read_vehicle_csv(&args.input)?;
    let mut info = match &args.script {
        Some(s) => ScriptInfo::read(s)?,
        None => ScriptInfo::for_trace(
            args.input.display().to_string(),
            samples[0].t_s,
            samples.last().map_or(0.0, |s| s.t_s),
        ),
    };
    let base = cabinet(args.cue.config.as_deref())?;
    let aircraft = args
        .aircraft
        .clone()
        .unwrap_or_else(|| info.aircraft.clone());
    let cab = if aircraft.is_empty() {
        base
    } else {
        let dir = profile_dir(args.cue.aircraft_dir.as_deref(), args.script.as_deref());
        with_profile(&base, &dir, &aircraft)?.0
    };
    if !aircraft.is_empty() {
        info.aircraft = aircraft;
    }
    let result = run_trace(
        &samples,
        info,
        &cab,
        &args.cue.cueing.algorithms(),
        &args.out,
    )
    .with_context(|| format!("cueing {}", args.input.display()))?;
    println!(
        "cued {}: {} samples, {} control ticks at {} ms",
        args.input.display(),
        result.samples,
        result.ticks.len() / args.cue.cueing.algorithms().len(),
        cab.cueing.period_s * 1e3
    );
    super::report::finish(&result, &cab, &args.out)?;
    println!("wrote {}", result.ticks_csv.display());
    Ok(())
}
