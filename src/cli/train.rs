//! `polebench train [--plant P] [--family discrete|continuous] [--engine rust|mujoco] [--tanh-squash]
//! [--seed N] [--no-gae] [--no-adv-norm] [--no-clip] [--no-multi-epoch] [--config F.toml]
//! [--budget N] [--out DIR] [--force] [--json]`: one PPO run (a config file's robust-training
//! sections included), its three files written atomically, a summary (or the contract JSON)
//! printed. The flags that make the configuration are `polebench::ppo::Request`'s. A plant other
//! than the cart-pole trains through `polebench::ppo::train_plant`, and its files name it.

use super::{CliError, CliResult};
use polebench::plants::PlantId;
use polebench::ppo::robust::{self as training, Trained};
use polebench::ppo::{self, RunPaths};
use polebench::study;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The plant to train on (cartpole, pendulum, acrobot, double-cartpole).
    #[arg(long, default_value = "cartpole", value_parser = super::plant_parser())]
    plant: PlantId,
    #[command(flatten)]
    request: ppo::Request,
    /// Run seed (networks, resets, actions and shuffles all derive from it).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Directory for seed<N>.json, .safetensors and .csv.
    #[arg(long, default_value = "runs/train")]
    out: PathBuf,
    /// Overwrite a finished run of the same seed in --out.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    load: super::LoadArgs,
    /// Print {"seed","steps_to_threshold","solved","greedy_eval_mean","env_steps","wall_s","checkpoint"}
    /// (continuous runs add "final_sigma" and "saturation").
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> CliResult {
    let cfg = args.request.config_for(args.plant).map_err(|e| CliError::Usage(e.to_string()))?;
    let json_path = RunPaths::of(&args.out, args.seed).json;
    // Held from the check below to the last write, so a second `train` into --out is refused
    // (or finds the finished run) rather than overwriting it. A directory the lock created is
    // removed again if the run fails, so nothing partial is left.
    let _lock = match std::fs::metadata(&args.out) {
        Ok(m) if !m.is_dir() => None,
        _ => Some(super::lock_runs(&args.out)?),
    };
    if json_path.exists() && !args.force {
        return Err(CliError::Usage(format!(
            "{} already exists (a finished run); pass --force to overwrite it",
            json_path.display()
        )));
    }
    // Like every entry point that trains: refuse on a busy machine unless told otherwise.
    let loadavg = args.load.guard()?;
    // Writability before the work.
    polebench::io::check_writable(&args.out)?;
    for p in study::runner::remove_stale_temporaries(&args.out) {
        eprintln!("note: removed {}, left by an interrupted write", p.display());
    }
    let trained = train(&cfg, args.seed).and_then(|mut run| {
        run.run.loadavg = loadavg;
        let paths = run.write(&args.out)?;
        Ok((run, paths))
    });
    let (run, paths) = trained?;
    if run.clip_never_engaged {
        eprintln!(
            "warning: clip fraction was 0.000 on every update: the clip never engaged (this is A2C, not PPO)"
        );
    }
    if args.json {
        print_json(&run, &paths);
    } else {
        print_summary(&run, &paths);
    }
    Ok(())
}

/// The cart-pole's run with its robust-training sections, or a run on another plant.
fn train(cfg: &ppo::Config, seed: u64) -> polebench::Result<Trained> {
    if cfg.plant == PlantId::CartPole {
        training::train(cfg, seed)
    } else {
        ppo::train_plant(cfg, seed).map(|run| Trained { run, robust: None })
    }
}

fn print_json(run: &Trained, paths: &RunPaths) {
    let mut v = serde_json::json!({
        "seed": run.seed,
        "steps_to_threshold": run.steps_to_threshold,
        "solved": run.solved,
        "greedy_eval_mean": run.greedy_eval_mean,
        "env_steps": run.env_steps,
        "wall_s": run.wall_s,
        "checkpoint": paths.checkpoint,
    });
    if let (Some(s), Some(f)) = (run.final_sigma, run.saturation) {
        v["final_sigma"] = s.into();
        v["saturation"] = f.into();
        v["engine"] = run.config.engine.as_str().into();
    }
    if run.config.plant != PlantId::CartPole {
        v["plant"] = run.config.plant.name().into();
    }
    println!("{v}");
}

fn print_summary(run: &Trained, paths: &RunPaths) {
    let cfg = &run.config;
    let stt = run
        .steps_to_threshold
        .map(|s| s.to_string())
        .unwrap_or_else(|| format!("none within {}", cfg.budget));
    let on = if cfg.plant == PlantId::CartPole { String::new() } else { format!(" on {}", cfg.plant) };
    println!(
        "PPO seed {}{on}: {} updates, {} env steps, {} episodes",
        run.seed, run.updates, run.env_steps, run.episodes
    );
    println!("  steps to mean-{} return ≥ {}: {stt}", cfg.window, cfg.threshold);
    if let (Some(s), Some(f)) = (run.final_sigma, run.saturation) {
        println!(
            "  {} on the {} engine: final σ {s:.4}, saturation {:.2} % of sampled actions outside [−1, 1]",
            ppo::head::of(cfg).spec(),
            cfg.engine.as_str(),
            100.0 * f
        );
    }
    println!(
        "  greedy evaluation over {} episodes: mean {:.1}, worst {:.1}",
        run.greedy_eval_returns.len(),
        run.greedy_eval_mean,
        run.greedy_eval_min
    );
    let t = run.timing;
    println!(
        "  wall {:.3} s ({:.0} steps/s): acting {:.3} s, GAE {:.4} s, update {:.3} s, eval {:.3} s",
        run.wall_s,
        run.env_steps as f64 / run.wall_s,
        t.act_s,
        t.gae_s,
        t.update_s,
        t.eval_s
    );
    if let Some(l) = run.loadavg {
        println!("  load average at start: {:.2} {:.2} {:.2}", l[0], l[1], l[2]);
    }
    println!("  wrote {}, {}, {}", paths.json.display(), paths.checkpoint.display(), paths.csv.display());
}
