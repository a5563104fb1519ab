//! Writing the report of a run: report.json, report.md, plots/*.svg, and the
//! summary table on the terminal.

use bridge::report::Report;
use std::path::Path;

/// Writes the report files of a run into `out` and prints the summary.
pub fn finish(report: &Report, out: &Path) -> anyhow::Result<()> {
    let files = bridge::report::write(report, out)?;
    print!("{}", bridge::report::summary_table(report));
    println!(
        "report: {} and {} ({} files)",
        out.join("report.md").display(),
        out.join("report.json").display(),
        files.len()
    );
    Ok(())
}
