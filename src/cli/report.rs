//! `polebench report [--runs DIR] [-o FILE]`: build the self-contained HTML report from a run
//! directory and write it atomically.

use super::{CliError, CliResult};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The run directory to read.
    #[arg(long, default_value = "runs")]
    runs: PathBuf,
    /// Where to write the report (default: RUNS/report.html).
    #[arg(short = 'o', long = "out")]
    out: Option<PathBuf>,
}

pub fn run(args: Args) -> CliResult {
    if args.runs.exists() && !args.runs.is_dir() {
        return Err(CliError::Usage(format!("--runs {}: not a directory", args.runs.display())));
    }
    let out = args.out.unwrap_or_else(|| args.runs.join("report.html"));
    let page = polebench::report::build(&args.runs);
    polebench::io::write_atomic(&out, page.as_bytes())?;
    let empty = page.matches("class=\"nodata\"").count();
    let figures = page.matches("data-figure=").count();
    println!(
        "wrote {} ({} bytes, {figures} figures, {empty} sections with no data yet)",
        out.display(),
        page.len()
    );
    Ok(())
}
