//! `bridge config`: show or check a cabinet configuration.

use bridge::config::CabinetConfig;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `bridge config`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Print the built-in default configuration as TOML.
    #[arg(long, conflicts_with = "check")]
    pub print_default: bool,

    /// Check a configuration file and print it with every default filled in.
    #[arg(long)]
    pub check: Option<PathBuf>,
}

/// Runs `bridge config`.
pub fn run_config(args: ConfigArgs) -> anyhow::Result<()> {
    if let Some(path) = args.check {
        let (c, servo) = CabinetConfig::from_file_with_servo(&path)?;
        // The [controls] table's own checks (devices and properties are
        // checked when `bridge run` opens them).
        bridge::controls::config::ControlsConfig::from_file(&path)?;
        let ride = bridge::ride::RideConfig::from_file(&path)?;
        print!("{}", c.to_toml_with_servo(&servo));
        print!("{}", ride_table(&ride));
        eprintln!("{}: valid", path.display());
        return Ok(());
    }
    if args.print_default {
        print!("{}", CabinetConfig::default_toml());
        print!("{}", ride_table(&bridge::ride::RideConfig::default()));
        return Ok(());
    }
    anyhow::bail!("say what to do: --print-default or --check FILE")
}

/// The `[ride]` table as TOML (printed after the cabinet's tables: it is
/// read by the ride, `bridge::ride::RideConfig`).
fn ride_table(ride: &bridge::ride::RideConfig) -> String {
    let mut t = toml::Table::new();
    t.insert(
        "ride".into(),
        toml::Value::try_from(ride).expect("a ride table serialises"),
    );
    format!(
        "\n{}",
        toml::to_string_pretty(&t).expect("a ride table serialises")
    )
}
