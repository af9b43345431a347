//! `polebench verify [env|lqr|mujoco|all] [--json]`.

use super::{CliError, CliResult};
use polebench::checks::{self, Check};

#[derive(clap::Args)]
pub struct Args {
    /// Which group of checks.
    #[arg(value_enum, default_value = "all")]
    group: Group,
    /// Print the checks as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Group {
    Env,
    /// The LQR baseline's eight checks L1–L8.
    Lqr,
    /// The MuJoCo plant vs the closed form, energy drift, integrator gap, mj_step throughput.
    Mujoco,
    All,
}

pub fn run(args: Args) -> CliResult {
    let mut groups: Vec<(&str, Vec<Check>)> = Vec::new();
    if matches!(args.group, Group::Env | Group::All) {
        groups.push(("env", checks::env::run_all()));
    }
    if matches!(args.group, Group::Lqr | Group::All) {
        groups.push(("lqr", checks::lqr::run_all()));
    }
    if matches!(args.group, Group::Mujoco | Group::All) {
        groups.push(("mujoco", checks::mujoco::run_all(1.0)));
    }
    if args.json {
        let map: serde_json::Map<String, serde_json::Value> = groups
            .iter()
            .map(|(name, cs)| (name.to_string(), serde_json::to_value(cs).expect("checks serialise")))
            .collect();
        println!("{}", serde_json::Value::Object(map));
    } else {
        for (name, cs) in &groups {
            println!("{}", checks::table(&format!("verify {name}"), cs));
        }
    }
    let failed: Vec<String> = groups
        .iter()
        .flat_map(|(name, cs)| cs.iter().filter(|c| c.failed()).map(move |c| format!("{name}/{}", c.id)))
        .collect();
    if failed.is_empty() {
        Ok(())
    } else {
        Err(CliError::Failed(format!("checks failed: {}", failed.join(", "))))
    }
}
