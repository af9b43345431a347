//! `polebench study --mode robust`: progress lines and the table printed at the end. The work
//! is `polebench::robust::run`; the load guard comes from the study command.

use super::{CliError, CliResult};
use polebench::robust;
use polebench::rundir::{self, RunDir};
use polebench::study::{Family, PpoTrainer};
use std::io::IsTerminal;

pub fn run(
    runs: &RunDir,
    family: Family,
    jobs: usize,
    force: bool,
    guard: &(dyn Fn() -> polebench::Result<()> + Sync),
    ppo: &PpoTrainer,
) -> CliResult {
    if family != Family::Discrete {
        return Err(CliError::Usage("--mode robust runs the discrete family only (drop --family)".into()));
    }
    let say = |s: &str| println!("{s}");
    let opts = robust::Options {
        runs: runs.clone(),
        jobs,
        force,
        progress: std::io::stderr().is_terminal(),
        load: &polebench::clock::load_average,
        before_training: guard,
        say: &say,
        compare: robust::compare_options(),
    };
    let rep = robust::run(ppo, &opts)?;
    print!("\n{}", polebench::doc::markdown::render(&rep.doc()));
    println!(
        "\nwrote {} and {}",
        runs.file(&rundir::ROBUST).display(),
        runs.markdown_of(&rundir::ROBUST).display()
    );
    Ok(())
}
