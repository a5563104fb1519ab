//! `bridge fly`: fly a JSBSim script headless through the whole chain and
//! write its trace, ticks and report.

use super::common::{advance, cabinet, profile_dir, progress_bar, with_profile, CueingArgs};
use anyhow::Context;
use bridge::controls::config::ControlsConfig;
use bridge::controls::{PilotOptions, PilotPlan, SourceSpec};
use bridge::fdm::default_root;
use bridge::flight::{resolve_script, FlyOptions};
use bridge::pipeline::{run_streaming_with_pilot, PipelineOptions};
use bridge::script::ScriptInfo;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `bridge fly`.
#[derive(Debug, Args)]
pub struct FlyArgs {
    /// The JSBSim script to fly (e.g. scripts/c172x_takeoff_climb.xml), or
    /// `jsbsim:PATH` for a script of JSBSim's data set
    /// (e.g. jsbsim:scripts/c172_elevator_doublet.xml).
    pub script: PathBuf,

    /// Directory for the outputs (vehicle.csv, ticks.csv, report); created
    /// if missing.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,

    #[command(flatten)]
    pub cue: CueingArgs,

    /// JSBSim data root (aircraft/, engine/, systems/). Default: the data
    /// set built with jsbsim-sys, or $JSBSIM_ROOT.
    #[arg(long, env = "JSBSIM_ROOT")]
    pub jsbsim_root: Option<PathBuf>,

    /// JSBSim integration step in seconds (default: the script's).
    #[arg(long)]
    pub dt: Option<f64>,

    /// Keep the file outputs that the aircraft or script declare, redirected
    /// into OUT/jsbsim/ (by default they are disabled).
    #[arg(long)]
    pub jsbsim_outputs: bool,

    /// No progress bar, even on a terminal.
    #[arg(long)]
    pub quiet: bool,

    /// Pilot controls applied before every JSBSim step, over the script's
    /// own settings: `replay:FILE`, a CSV over sim time (t_s, elevator,
    /// aileron, rudder, throttle[, brake][, flaps]).
    #[arg(long, value_name = "SOURCE")]
    pub controls: Option<String>,

    /// Write the controls flown to FILE in the replay format.
    #[arg(long, value_name = "FILE", requires = "controls")]
    pub record_controls: Option<PathBuf>,
}

/// The pilot of `--controls` (replay only: this flight is not paced to the
/// wall clock), its properties checked once JSBSim is loaded.
fn pilot(args: &FlyArgs) -> anyhow::Result<Option<PilotPlan>> {
    let Some(s) = &args.controls else {
        return Ok(None);
    };
    let spec: SourceSpec = s.parse()?;
    if !matches!(spec, SourceSpec::Replay(_)) {
        anyhow::bail!(
            "--controls {s}: bridge fly runs as fast as the machine allows, so it takes \
             replay:FILE only (joystick and keyboard are for bridge run)"
        );
    }
    let config = match &args.cue.config {
        Some(p) => ControlsConfig::from_file(p)?,
        None => ControlsConfig::default(),
    };
    let options = PilotOptions {
        record: args.record_controls.clone(),
        ..PilotOptions::default()
    };
    Ok(Some(PilotPlan::open(&spec, &config, options)?))
}

/// Runs `bridge fly`.
pub fn run_fly(args: FlyArgs) -> anyhow::Result<()> {
    let root = args.jsbsim_root.clone().unwrap_or_else(default_root);
    let (script, in_data_root) = resolve_script(&args.script, &root);
    let mut fly = FlyOptions::new(&script, &args.out);
    fly.root = root;
    fly.dt_s = args.dt;
    fly.jsbsim_outputs = args.jsbsim_outputs;
    if !script.is_file() {
        anyhow::bail!("script not found: {}", script.display());
    }
    let info = ScriptInfo::read(&script)?;
    let base = cabinet(args.cue.config.as_deref())?;
    let pilot = pilot(&args)?;
    // A script of JSBSim's data set takes its profile from --aircraft-dir or ./aircraft.
    let beside = (!in_data_root).then_some(script.as_path());
    let dir = profile_dir(args.cue.aircraft_dir.as_deref(), beside);
    let (cab, profile) = with_profile(&base, &dir, &info.aircraft)?;
    let opts = PipelineOptions {
        fly,
        cabinet: cab,
        algorithms: args.cue.cueing.algorithms(),
    };
    let bar = progress_bar(args.quiet, info.end_s);
    // The report is built tick by tick: no record of the flight is kept.
    let mut builder = bridge::report::ReportBuilder::new(&cab);
    let result = run_streaming_with_pilot(&opts, pilot, |t| advance(&bar, t), |r| builder.push(r))
        .with_context(|| format!("flying {}", args.script.display()))?;
    let report = builder.finish(&result.script);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    println!(
        "flew {} ({} on {}): {} samples, {:.1} s simulated in {:.2} s ({:.0}x real time), {} control ticks at {} ms",
        args.script.display(),
        result.script.name,
        result.script.aircraft,
        result.samples,
        result.sim_time_s,
        result.wall_s,
        result.sim_time_s / result.wall_s.max(1e-9),
        report.whole_flight.ticks,
        cab.cueing.period_s * 1e3,
    );
    if let Some(p) = profile {
        println!("motion profile: {}", p.display());
    }
    super::report::finish(&report, &args.out)?;
    println!(
        "wrote {} and {}",
        result.vehicle_csv.display(),
        result.ticks_csv.display()
    );
    Ok(())
}
