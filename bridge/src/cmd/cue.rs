//! `bridge cue`: the cueing and report of `bridge fly` on a recorded trace.

use super::common::{cabinet, profile_dir, with_profile, CueingArgs};
use anyhow::Context;
use bridge::pipeline::run_trace_streaming;
use bridge::script::ScriptInfo;
use bridge::trace::VehicleCsvReader;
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
    // The trace is read row by row and the report built tick by tick, so
    // memory does not grow with the trace; the first row is read here.
    let mut reader = VehicleCsvReader::open(&args.input)?;
    let first = match reader.next() {
        Some(r) => r?,
        None => unreachable!("a trace reader yields a row or an error first"),
    };
    let mut info = match &args.script {
        Some(s) => ScriptInfo::read(s)?,
        // The end is set from the last row once the stream has run.
        None => ScriptInfo::for_trace(args.input.display().to_string(), first.t_s, first.t_s),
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
    let mut bad_row = None;
    let samples = std::iter::once(first).chain(std::iter::from_fn(|| match reader.next() {
        Some(Ok(s)) => Some(s),
        Some(Err(e)) => {
            bad_row = Some(e);
            None
        }
        None => None,
    }));
    let mut builder = bridge::report::ReportBuilder::new(&cab);
    let algorithms = args.cue.cueing.algorithms();
    let result = run_trace_streaming(samples, info, &cab, &algorithms, &args.out, |r| {
        builder.push(r)
    })
    .with_context(|| format!("cueing {}", args.input.display()))?;
    if let Some(e) = bad_row {
        return Err(e.into());
    }
    let mut script = result.script.clone();
    script.end_s = result.sim_time_s;
    let report = builder.finish(&script);
    println!(
        "cued {}: {} samples, {} control ticks at {} ms",
        args.input.display(),
        result.samples,
        report.whole_flight.ticks,
        cab.cueing.period_s * 1e3
    );
    super::report::finish(&report, &args.out)?;
    println!("wrote {}", result.ticks_csv.display());
    Ok(())
}
