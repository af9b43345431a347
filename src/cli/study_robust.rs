//! `polebench study --mode robust`: progress lines and the table printed at the end. The work
//! is `polebench::robust::run`; the load guard comes from the study command.

use super::{CliError, CliResult};
use polebench::robust;
use polebench::study::{Family, PpoTrainer};
use std::io::IsTerminal;
use std::path::Path;

pub fn run(
    root: &Path,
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
        root: root.to_path_buf(),
        jobs,
        force,
        progress: std::io::stderr().is_terminal(),
        load: &polebench::bench::load_average,
        before_training: guard,
        say: &say,
        compare: robust::compare_options(),
    };
    let rep = robust::run(ppo, &opts)?;
    print!("\n{}", robust::markdown::section(&rep));
    let rd = robust::report_dir(root);
    println!(
        "\nwrote {}, {} and the robust section of {}",
        rd.join("robust.json").display(),
        rd.join("robust.md").display(),
        root.join(family.as_str()).join("summary.md").display()
    );
    Ok(())
}
