//! `polebench verify [env|lqr|mujoco|pendulum|acrobot|double-cartpole|all] [--json]`: run the checks and print
//! their document (Markdown tables), or the `Checks` result as JSON (what `RUNS/checks.json`
//! holds). `env`, `lqr` and `mujoco` are the cart-pole's groups; each further plant has one group
//! by its `--plant` name.

use super::{CliError, CliResult};
use polebench::checks::upright::Hold::{Expected, Measured};
use polebench::checks::{self, Checks};
use std::collections::BTreeMap;

#[derive(clap::Args)]
pub struct Args {
    /// Which group of checks.
    #[arg(value_enum, default_value = "all")]
    group: Group,
    /// Print the checks as JSON.
    #[arg(long)]
    json: bool,
    /// Run the LQR checks on a plant whose push is this many newtons instead of 10 (for the
    /// tests: a plant the bang-bang law cannot hold makes L7 fail, and the command with it).
    #[arg(long, hide = true)]
    perturb_force_mag: Option<f64>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Group {
    Env,
    /// The LQR baseline's eight checks L1–L8.
    Lqr,
    /// The MuJoCo plant vs the closed form, energy drift, integrator gap, mj_step throughput.
    Mujoco,
    /// Pendulum-v1: bit-exactness against gymnasium, the linearisation, the free swing's energy,
    /// the clips, and its LQR at the upright.
    Pendulum,
    /// Acrobot-v1: bit-exactness against gymnasium, energy under small-step RK4, the mass
    /// matrix, Euler–Lagrange by finite differences, and its LQR at the upright.
    Acrobot,
    /// The double cart-pole: energy under RK4, Newton–Euler, the single cart-pole as m₂ → 0,
    /// and its LQR at the upright.
    DoubleCartpole,
    All,
}

/// Pendulum-v1's swing-up checks, or the reason its controller could not be built as one failed
/// check.
fn pendulum_swing_up(plant: &polebench::plants::pendulum::Pendulum) -> Vec<polebench::checks::Check> {
    match polebench::swing_up::pendulum::EnergyShaping::nominal(plant) {
        Ok(c) => checks::swing_up::pendulum::checks(plant, &c, &c),
        Err(e) => vec![polebench::checks::Check::new(
            "P-SU1",
            "the energy-shaping swing-up",
            e.to_string(),
            "a design",
            false,
        )],
    }
}

pub fn run(args: Args) -> CliResult {
    let mut groups = BTreeMap::new();
    if matches!(args.group, Group::Env | Group::All) {
        groups.insert("env".to_string(), checks::env::run_all());
    }
    if matches!(args.group, Group::Lqr | Group::All) {
        let checks = match args.perturb_force_mag {
            Some(f) if f.is_finite() && f > 0.0 => {
                checks::lqr::run_all_on(&polebench::cartpole::Params { force_mag: f, ..Default::default() })
            }
            Some(f) => {
                let f = polebench::fmt::num(f);
                return Err(CliError::Usage(format!("--perturb-force-mag is {f} (need a force > 0)")));
            }
            None => checks::lqr::run_all(),
        };
        groups.insert("lqr".to_string(), checks);
    }
    if matches!(args.group, Group::Mujoco | Group::All) {
        groups.insert("mujoco".to_string(), checks::mujoco::run_all(1.0));
    }
    if matches!(args.group, Group::Pendulum | Group::All) {
        let plant = polebench::plants::pendulum::Pendulum::default();
        let mut group = checks::pendulum::run_all();
        group.extend(checks::upright::checks("P-LQR", &plant, [0.0; 2], [1.0; 2], [0.05, 0.0], Expected));
        group.extend(pendulum_swing_up(&plant));
        groups.insert("pendulum".to_string(), group);
    }
    if matches!(args.group, Group::Acrobot | Group::All) {
        let plant = polebench::plants::acrobot::Acrobot::default();
        let mut group = checks::acrobot::run_all();
        let upright = [std::f64::consts::PI, 0.0, 0.0, 0.0];
        let coarse =
            Measured("the nearest of −1, 0, +1 N·m at 5 Hz: a torque this coarse is not expected to hold it");
        group.extend(checks::upright::checks(
            "A-LQR",
            &plant,
            upright,
            [1.0; 4],
            [0.0, 0.0, 0.01, 0.0],
            coarse,
        ));
        let pumping = polebench::swing_up::acrobot::SpongPumping::nominal(&plant);
        group.extend(checks::swing_up::acrobot::checks(&plant, &pumping));
        groups.insert("acrobot".to_string(), group);
    }
    if matches!(args.group, Group::DoubleCartpole | Group::All) {
        let plant = polebench::plants::double_cartpole::DoubleCartPole::continuous();
        let mut group = checks::double_cartpole::run_all();
        group.extend(checks::upright::checks(
            "D-LQR",
            &plant,
            [0.0; 6],
            [1.0; 6],
            [0.0, 0.0, 0.0, 0.05, 0.0, 0.0],
            Expected,
        ));
        groups.insert("double-cartpole".to_string(), group);
    }
    let checks = Checks::new(groups);
    if args.json {
        println!("{}", serde_json::to_string(&checks).map_err(|e| CliError::Failed(e.to_string()))?);
    } else {
        print!("{}", polebench::doc::markdown::render(&checks.doc()));
    }
    let failed = checks.failed();
    if failed.is_empty() {
        Ok(())
    } else {
        Err(CliError::Failed(format!("checks failed: {}", failed.join(", "))))
    }
}
