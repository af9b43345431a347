//! `polebench study --mode robust`: the load guard before anything trains, progress lines, and
//! the table printed at the end. The work is in `polebench::robust`.

use super::{CliError, CliResult};
use polebench::robust;
use polebench::rundir::{self, RunDir};
use polebench::study::{Family, Trainer};
use std::io::IsTerminal;

pub fn run(
    runs: &RunDir,
    family: Family,
    jobs: usize,
    force: bool,
    ignore_load: bool,
    limit: polebench::guard::Limit,
    trainer: &dyn Trainer,
) -> CliResult {
    if family != Family::Discrete {
        return Err(CliError::Usage("--mode robust runs the discrete family only (drop --family)".into()));
    }
    let guard = || -> polebench::Result<()> {
        if let Some(l) = polebench::guard::guard(limit, ignore_load)? {
            println!(
                "  load average at start: {:.2} {:.2} {:.2} (recorded in every run file)",
                l[0], l[1], l[2]
            );
        }
        Ok(())
    };
    let say = |s: &str| println!("{s}");
    let opts = robust::Options {
        runs: runs.clone(),
        jobs,
        force,
        progress: std::io::stderr().is_terminal(),
        load: &polebench::bench::load_average,
        before_training: &guard,
        say: &say,
        compare: robust::compare_options(),
    };
    // the comparisons run on a pool of the same size as training
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::Usage(format!("cannot start {jobs} threads: {e}")))?;
    let rep = pool.install(|| robust::run(trainer, &opts))?;
    print!("\n{}", polebench::doc::markdown::render(&rep.doc()));
    println!(
        "\nwrote {} and {}",
        runs.file(&rundir::ROBUST).display(),
        runs.markdown_of(&rundir::ROBUST).display()
    );
    Ok(())
}
