//! `polebench rollout --state x,xd,th,thd --actions 0,1,… [--integrator …] [--json]`.

use super::CliResult;
use polebench::cartpole::{rollout, text, Integrator, Params};

#[derive(clap::Args)]
pub struct Args {
    /// Initial state x,ẋ,θ,θ̇ (four finite numbers).
    #[arg(long, allow_hyphen_values = true)]
    state: String,
    /// Comma-separated actions, each 0 (push −x) or 1 (push +x).
    #[arg(long)]
    actions: String,
    /// explicit (CartPole-v1) or semi-implicit (MuJoCo's ordering).
    #[arg(long, default_value = "explicit")]
    integrator: String,
    /// Print {"states", "terminated", "truncated"} as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> CliResult {
    let s0 = text::parse_state(&args.state)?;
    let actions = text::parse_actions(&args.actions)?;
    let integrator: Integrator = args.integrator.parse()?;
    let steps = rollout(&Params::default(), integrator, s0, &actions);
    if args.json {
        // serde_json prints the shortest representation that parses back to the same f64.
        let out = serde_json::json!({
            "states": steps.iter().map(|s| s.state.to_vec()).collect::<Vec<_>>(),
            "terminated": steps.iter().map(|s| s.terminated).collect::<Vec<_>>(),
            "truncated": steps.iter().map(|s| s.truncated).collect::<Vec<_>>(),
        });
        println!("{out}");
    } else {
        println!("{:>5}  {:>24} {:>24} {:>24} {:>24}  flags", "step", "x", "x_dot", "theta", "theta_dot");
        for (t, s) in steps.iter().enumerate() {
            let flags = match (s.terminated, s.truncated) {
                (true, true) => "terminated truncated",
                (true, false) => "terminated",
                (false, true) => "truncated",
                (false, false) => "",
            };
            println!(
                "{:>5}  {:>24} {:>24} {:>24} {:>24}  {flags}",
                t + 1,
                s.state[0],
                s.state[1],
                s.state[2],
                s.state[3]
            );
        }
    }
    Ok(())
}
