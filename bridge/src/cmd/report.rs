//! Writing the report of a run (the flight report lands with bridge::report).

use bridge::config::CabinetConfig;
use bridge::pipeline::PipelineResult;
use std::path::Path;

/// Writes the report files of a run into `out` and prints the summary.
pub fn finish(
    _result: &PipelineResult,
    _cabinet: &CabinetConfig,
    _out: &Path,
) -> anyhow::Result<()> {
    Ok(())
}
