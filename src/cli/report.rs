//! `polebench report [--runs DIR] [-o FILE] [--readme-figures DIR [--readme FILE]]`: build the
//! self-contained HTML report from a run directory and write it atomically; with
//! `--readme-figures`, also write the README's answer (table and region-of-attraction figure)
//! from the run directory's `compare.json`.

use super::{CliError, CliResult};
use polebench::rundir::RunDir;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The run directory to read.
    #[arg(long, default_value = "runs")]
    runs: PathBuf,
    /// Where to write the report (default: RUNS/report.html).
    #[arg(short = 'o', long = "out")]
    out: Option<PathBuf>,
    /// Also write the README's answer table (`answer.md`) and figure (`roa.svg`) into DIR.
    #[arg(long, value_name = "DIR")]
    readme_figures: Option<PathBuf>,
    /// With --readme-figures: put the table into this README's answer block too.
    #[arg(long, value_name = "FILE", requires = "readme_figures")]
    readme: Option<PathBuf>,
}

pub fn run(args: Args) -> CliResult {
    // A report of a directory that is not there is a typo, not an empty study: say so rather
    // than create it and write a page of empty sections.
    if !args.runs.exists() {
        return Err(CliError::Usage(format!(
            "--runs {}: no such directory (give the run directory a command wrote, e.g. `polebench reproduce`'s runs)",
            args.runs.display()
        )));
    }
    if !args.runs.is_dir() {
        return Err(CliError::Usage(format!("--runs {}: not a directory", args.runs.display())));
    }
    // Under the lock when the page goes into the run directory: what it reads is then one
    // writer's whole result, never a pair being replaced.
    let inside = args.out.as_ref().is_none_or(|o| writes_into(&args.runs, o));
    let _lock = if inside { Some(super::lock_runs(&args.runs)?) } else { None };
    if let Some(dir) = &args.readme_figures {
        if dir.exists() && !dir.is_dir() {
            return Err(CliError::Usage(format!("--readme-figures {}: not a directory", dir.display())));
        }
        let written = polebench::report::readme::write(&args.runs, dir, args.readme.as_deref())?;
        let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        println!("wrote {}", names.join(", "));
    }
    let out = args.out.unwrap_or_else(|| RunDir::new(&args.runs).report());
    let page = polebench::report::build_page(&args.runs);
    for p in &page.problems {
        eprintln!("warning: {p}");
    }
    polebench::io::write_atomic(&out, page.html.as_bytes())?;
    let tables = page.html.matches("<table").count();
    println!(
        "wrote {} ({} bytes, {} figures, {tables} tables, {} sections with no data yet)",
        out.display(),
        page.html.len(),
        page.figures(),
        page.empty_sections.len()
    );
    Ok(())
}

/// Whether `out` is a file inside run directory `runs` (its writers then hold the lock).
fn writes_into(runs: &std::path::Path, out: &std::path::Path) -> bool {
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    };
    match (std::fs::canonicalize(runs), std::fs::canonicalize(parent)) {
        (Ok(r), Ok(p)) => p.starts_with(r),
        _ => false,
    }
}
