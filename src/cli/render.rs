//! `polebench render --controller lqr|ppo|balance [--ckpt F] [--family …] [--zero-init]
//! [--theta-dot0 V] [--x-dot0 V] [--steps N] [--seed S] -o out.gif|out.svg|out.html`:
//! run one episode on the plant and draw it; the format follows the output's extension.

use super::controllers::{self, Family};
use super::{CliError, CliResult};
use polebench::cartpole::{Env, InitDist};
use polebench::render::{self, Format};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// lqr, ppo, or balance (a hand-written law, for trying the renderer).
    #[arg(long)]
    controller: String,
    /// Checkpoint file (ppo).
    #[arg(long)]
    ckpt: Option<PathBuf>,
    /// Action space and plant.
    #[arg(long, value_enum, default_value = "discrete")]
    family: Family,
    /// Start from the exact origin instead of CartPole-v1's U(−0.05, 0.05) draw.
    #[arg(long)]
    zero_init: bool,
    /// Added to the initial θ̇, rad/s (the basin's disturbance).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    theta_dot0: f64,
    /// Added to the initial ẋ, m/s.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    x_dot0: f64,
    /// Episode length cap (1 to 10 000; CartPole-v1's is 500).
    #[arg(long, default_value_t = 500, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    steps: u32,
    /// Seed of the initial-state draw (ignored with --zero-init).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output file: .gif, .svg or .html.
    #[arg(short = 'o', long = "out")]
    out: PathBuf,
}

pub fn run(args: Args) -> CliResult {
    // Check everything the user typed before running anything.
    let format = Format::from_path(&args.out)?;
    for (flag, v) in [("--theta-dot0", args.theta_dot0), ("--x-dot0", args.x_dot0)] {
        if !v.is_finite() {
            return Err(CliError::Usage(format!("{flag} {} is not a finite number", polebench::fmt::num(v))));
        }
    }
    if args.steps == 0 {
        return Err(CliError::Usage("--steps must be at least 1".into()));
    }
    let controller = controllers::build(&args.controller, args.ckpt.as_deref(), args.family)?;

    let mut env = Env::seeded(args.seed).with_integrator(args.family.integrator());
    if args.zero_init {
        env = env.with_init(InitDist::Fixed([0.0; 4]));
    }
    env.max_steps = args.steps;
    let mut s0 = env.reset();
    s0[1] += args.x_dot0;
    s0[3] += args.theta_dot0;
    polebench::cartpole::text::check_state("start (the reset with --x-dot0 and --theta-dot0 added)", &s0)?;
    let traj = render::record(&mut env, controller.as_ref(), s0)?;
    let bytes = render::encode(&traj, format)?;
    polebench::io::write_atomic(&args.out, &bytes)?;
    println!("{}", traj.summary());
    println!("wrote {} ({} bytes, {} steps)", args.out.display(), bytes.len(), traj.steps());
    Ok(())
}
