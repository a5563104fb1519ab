//! `bridge fly` (being written).

use clap::Args;

/// Arguments of `bridge fly`.
#[derive(Debug, Args)]
pub struct FlyArgs {}

/// Runs `bridge fly`.
pub fn run(_args: FlyArgs) -> anyhow::Result<()> {
    anyhow::bail!("bridge fly is not built yet")
}
