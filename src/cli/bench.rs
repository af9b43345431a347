//! `polebench bench [env]`: throughput, printed with the load average it was measured under.

use super::CliResult;
use polebench::bench;

#[derive(clap::Args)]
pub struct Args {
    /// What to measure.
    #[arg(value_enum, default_value = "env")]
    what: What,
    /// Seconds to run each measurement.
    #[arg(long, default_value_t = 2.0)]
    seconds: f64,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
    /// `bench ppo`: number of full training runs (seeds 0, 1, …) to time.
    #[arg(long, default_value_t = 1)]
    runs: u64,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum What {
    Env,
    /// PPO: one minibatch step, and whole 150k-step training runs on one thread.
    Ppo,
}

pub fn run(args: Args) -> CliResult {
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        return Err(super::CliError::Usage(format!("--seconds must be positive, got {}", args.seconds)));
    }
    let load = bench::load_average();
    match args.what {
        What::Env => {
            let r = bench::env_throughput(args.seconds);
            if args.json {
                println!("{}", serde_json::json!({"env": r, "loadavg": load}));
            } else {
                println!("bench env: one environment, random actions, resets included, one thread");
                println!("  {} steps ({} episodes) in {:.3} s", r.steps, r.episodes, r.seconds);
                println!("  {:.0} steps/s", r.steps_per_s);
                println!(
                    "  {:.0}× the reference CartPole-v1 ({} steps/s on this machine)",
                    r.ratio_to_reference,
                    bench::REFERENCE_ENV_STEPS_PER_S
                );
                if let Some(l) = load {
                    println!("  load average at start: {:.2} {:.2} {:.2}", l[0], l[1], l[2]);
                }
            }
        }
        What::Ppo => super::bench_ppo::run(args.seconds, args.runs, args.json, load)?,
    }
    Ok(())
}
