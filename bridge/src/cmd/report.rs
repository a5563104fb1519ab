//! Writing the report of a run: report.json, report.md, plots/*.svg, and the
//! summary table on the terminal.

use bridge::config::CabinetConfig;
use bridge::pipeline::PipelineResult;
use std::path::Path;

/// Writes the report files of a run into `out` and prints the summary.
pub fn finish(result: &PipelineResult, cabinet: &CabinetConfig, out: &Path) -> anyhow::Result<()> {
    let report = bridge::report::build(result, cabinet);
    let files = bridge::report::write(&report, out)?;
    print!("{}", bridge::report::summary_table(&report));
    println!(
        "report: {} and {} ({} files)",
        out.join("report.md").display(),
        out.join("report.json").display(),
        files.len()
    );
    Ok(())
}
