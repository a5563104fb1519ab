//! `bridge fly`: fly a JSBSim script headless and write its trace.

use anyhow::Context;
use bridge::flight::{fly, FlyOptions};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `bridge fly`.
#[derive(Debug, Args)]
pub struct FlyArgs {
    /// The JSBSim script to fly (e.g. scripts/c172x_takeoff_climb.xml).
    pub script: PathBuf,

    /// Directory for the outputs (vehicle.csv); created if missing.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,

    /// JSBSim data root (aircraft/, engine/, systems/). Default: the data
    /// set built with jsbsim-sys, or $JSBSIM_ROOT.
    #[arg(long, env = "JSBSIM_ROOT")]
    pub jsbsim_root: Option<PathBuf>,

    /// Integration step in seconds (default: the script's).
    #[arg(long)]
    pub dt: Option<f64>,

    /// Keep the file outputs that the aircraft or script declare, redirected
    /// into OUT/jsbsim/ (by default they are disabled).
    #[arg(long)]
    pub jsbsim_outputs: bool,

    /// No progress bar, even on a terminal.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `bridge fly`.
pub fn run(args: FlyArgs) -> anyhow::Result<()> {
    let mut opts = FlyOptions::new(&args.script, &args.out);
    if let Some(root) = args.jsbsim_root {
        opts.root = root;
    }
    opts.dt_s = args.dt;
    opts.jsbsim_outputs = args.jsbsim_outputs;

    let bar = if !args.quiet && std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(1000);
        bar.set_style(
            ProgressStyle::with_template("{spinner} sim {msg} [{bar:40}] {percent}%")
                .expect("static template"),
        );
        Some(bar)
    } else {
        None
    };
    let end = bridge::script::ScriptInfo::read(&args.script)
        .map(|s| s.end_s)
        .unwrap_or(f64::INFINITY);
    let summary = fly(&opts, |t| {
        if let Some(bar) = &bar {
            bar.set_position(((t / end).clamp(0.0, 1.0) * 1000.0) as u64);
            bar.set_message(format!("{t:7.1} s"));
        }
    })
    .with_context(|| format!("flying {}", args.script.display()))?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    println!(
        "flew {} ({} on {}): {} steps, {:.1} s simulated in {:.2} s ({:.0}x real time), max height {:.0} m AGL",
        args.script.display(),
        summary.script.name,
        summary.script.aircraft,
        summary.steps,
        summary.sim_time_s,
        summary.wall_s,
        summary.sim_time_s / summary.wall_s.max(1e-9),
        summary.max_h_agl_m,
    );
    println!("wrote {}", summary.vehicle_csv.display());
    Ok(())
}
