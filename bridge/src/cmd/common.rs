//! What several subcommands share: the cabinet configuration, the aircraft
//! motion profile, the algorithm choice and the progress bar.

use anyhow::Context;
use bridge::config::{CabinetConfig, MotionProfile};
use clap::ValueEnum;
use cueing::Algorithm;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// The cabinet, cueing and profile options `bridge fly` and `bridge cue` share.
#[derive(Debug, clap::Args)]
pub struct CueingArgs {
    /// Cabinet configuration (TOML; see `bridge config --print-default`).
    /// Default: the built-in Table 1 X-360 cabinet.
    #[arg(long)]
    pub config: Option<PathBuf>,

    /// Which cueing to run.
    #[arg(long, value_enum, default_value = "both")]
    pub cueing: CueingChoice,

    /// Folder of aircraft motion profiles (NAME.toml). Default: aircraft/
    /// beside the script's folder, else ./aircraft.
    #[arg(long)]
    pub aircraft_dir: Option<PathBuf>,
}

/// Which cueing runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CueingChoice {
    /// The real-time optimal algorithm (the full chain of Fig. 8).
    Roma,
    /// The classical washout alone, limited to the workspace.
    Clwf,
    /// ROMA and CLWF side by side on the same flight.
    Both,
    /// ROMA blended in acceleration space (docs/design.md §5).
    RomaAccel,
    /// Every algorithm side by side: ROMA, CLWF, roma-accel, the MPC and the oracle MPC.
    All,
    /// The causal MPC baseline (the reference held over its horizon).
    Mpc,
    /// The oracle MPC (it sees the recorded reference over its horizon).
    MpcOracle,
}

impl CueingChoice {
    /// The algorithms to run, in report order.
    pub fn algorithms(self) -> Vec<Algorithm> {
        match self {
            Self::Roma => vec![Algorithm::Roma],
            Self::Clwf => vec![Algorithm::Clwf],
            Self::Both => vec![Algorithm::Roma, Algorithm::Clwf],
            Self::RomaAccel => vec![Algorithm::RomaAccel],
            Self::All => vec![
                Algorithm::Roma,
                Algorithm::Clwf,
                Algorithm::RomaAccel,
                Algorithm::Mpc,
                Algorithm::MpcOracle,
            ],
            Self::Mpc => vec![Algorithm::Mpc],
            Self::MpcOracle => vec![Algorithm::MpcOracle],
        }
    }
}

/// The cabinet from `--config`, or the built-in default.
pub fn cabinet(config: Option<&Path>) -> anyhow::Result<CabinetConfig> {
    match config {
        Some(p) => CabinetConfig::from_file(p).context("refusing the cabinet configuration"),
        None => Ok(CabinetConfig::default()),
    }
}

/// Where motion profiles live: `--aircraft-dir`, else `aircraft/` beside
/// the script's folder, else `./aircraft`.
pub fn profile_dir(explicit: Option<&Path>, script: Option<&Path>) -> PathBuf {
    if let Some(d) = explicit {
        return d.to_path_buf();
    }
    if let Some(dir) = script.and_then(|s| s.parent()).and_then(|d| d.parent()) {
        let cand = dir.join("aircraft");
        if cand.is_dir() {
            return cand;
        }
    }
    PathBuf::from("aircraft")
}

/// Applies the aircraft's motion profile, if it has one; returns the
/// cabinet to fly and where its profile came from.
pub fn with_profile(
    cabinet: &CabinetConfig,
    dir: &Path,
    aircraft: &str,
) -> anyhow::Result<(CabinetConfig, Option<PathBuf>)> {
    match MotionProfile::find(dir, aircraft)? {
        Some((profile, path)) => {
            let c = profile
                .apply(cabinet, &path)
                .with_context(|| format!("applying motion profile {}", path.display()))?;
            Ok((c, Some(path)))
        }
        None => {
            tracing::warn!(
                "no motion profile for aircraft {aircraft:?} in {}: using the cabinet's cueing defaults",
                dir.display()
            );
            Ok((*cabinet, None))
        }
    }
}

/// A progress bar over `0..=end` seconds of sim time, shown only on a
/// terminal and when not `quiet`.
pub fn progress_bar(quiet: bool, end_s: f64) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() || !end_s.is_finite() {
        return None;
    }
    let bar = ProgressBar::new((end_s * 10.0).max(1.0) as u64);
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {percent}% ({eta} left)")
            .expect("static template"),
    );
    Some(bar)
}

/// Moves a bar to sim time `t_s`.
pub fn advance(bar: &Option<ProgressBar>, t_s: f64) {
    if let Some(b) = bar {
        b.set_position((t_s * 10.0) as u64);
        b.set_message(format!("sim {t_s:7.1} s"));
    }
}
