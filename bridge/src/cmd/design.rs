//! `bridge design` and `bridge workspace` (being written).

use clap::Args;

/// Arguments of `bridge design`.
#[derive(Debug, Args)]
pub struct DesignArgs {}

/// Arguments of `bridge workspace`.
#[derive(Debug, Args)]
pub struct WorkspaceArgs {}

/// Runs `bridge design`.
pub fn run_design(_args: DesignArgs) -> anyhow::Result<()> {
    anyhow::bail!("bridge design is not built yet")
}

/// Runs `bridge workspace`.
pub fn run_workspace(_args: WorkspaceArgs) -> anyhow::Result<()> {
    anyhow::bail!("bridge workspace is not built yet")
}
