//! `polebench train [--family discrete|continuous] [--engine rust|mujoco] [--tanh-squash]
//! [--seed N] [--no-gae] [--no-adv-norm] [--no-clip] [--no-multi-epoch] [--config F.toml]
//! [--budget N] [--out DIR] [--force] [--json]`: one PPO run, its three files written
//! atomically, a summary (or the contract JSON) printed. A continuous run's config file is
//! applied over the continuous defaults.

use super::{CliError, CliResult};
use polebench::ppo::{self, Config};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Categorical over two pushes (the study's steps 1–5) or a Gaussian force (step 6).
    #[arg(long, value_enum, default_value = "discrete")]
    family: FamilyArg,
    /// Simulator for the continuous family: the Rust semi-implicit plant or MuJoCo's mj_step.
    #[arg(long, value_enum)]
    engine: Option<EngineArg>,
    /// Continuous family: squash the Gaussian draw with tanh (change-of-variables log π)
    /// instead of clipping it at the actuator.
    #[arg(long)]
    tanh_squash: bool,
    /// Continuous family: initial log σ (default −1).
    #[arg(long, allow_negative_numbers = true)]
    init_log_std: Option<f64>,
    /// Run seed (networks, resets, actions and shuffles all derive from it).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// λ = 1 (Monte-Carlo advantages).
    #[arg(long)]
    no_gae: bool,
    /// Use raw advantages.
    #[arg(long)]
    no_adv_norm: bool,
    /// Unclipped ratio objective.
    #[arg(long)]
    no_clip: bool,
    /// One epoch over one full-batch minibatch.
    #[arg(long)]
    no_multi_epoch: bool,
    /// TOML file overriding any config key (unknown keys are an error).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override the environment-step budget.
    #[arg(long)]
    budget: Option<u64>,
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

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum FamilyArg {
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum EngineArg {
    Rust,
    Mujoco,
}

fn base_config(args: &Args) -> Result<Config, CliError> {
    let usage = |e: polebench::Error| CliError::Usage(e.to_string());
    let continuous = args.family == FamilyArg::Continuous;
    if !continuous && (args.engine.is_some() || args.tanh_squash || args.init_log_std.is_some()) {
        return Err(CliError::Usage(
            "--engine, --tanh-squash and --init-log-std need --family continuous".into(),
        ));
    }
    let mut cfg = match (&args.config, continuous) {
        (Some(p), false) => Config::from_toml_file(p).map_err(usage)?,
        (Some(p), true) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::Usage(polebench::Error::io(p, e).to_string()))?;
            Config::from_toml_over(&Config::continuous(), &text, &p.display().to_string()).map_err(usage)?
        }
        (None, false) => Config::default(),
        (None, true) => Config::continuous(),
    };
    if continuous {
        if let ppo::HeadConfig::Gaussian { init_log_std, tanh_squash, .. } = &mut cfg.head {
            *tanh_squash |= args.tanh_squash;
            if let Some(l) = args.init_log_std {
                *init_log_std = l;
            }
        } else {
            return Err(CliError::Usage("--family continuous needs a gaussian head in --config".into()));
        }
        match args.engine {
            Some(EngineArg::Mujoco) if !ppo::engine::MUJOCO_AVAILABLE => {
                return Err(CliError::Usage(ppo::engine::unavailable().to_string()))
            }
            Some(EngineArg::Mujoco) => cfg.engine = ppo::Engine::Mujoco,
            Some(EngineArg::Rust) => cfg.engine = ppo::Engine::Rust,
            None => {}
        }
    }
    Ok(cfg)
}

pub fn run(args: Args) -> CliResult {
    let mut cfg = base_config(&args)?;
    cfg.no_gae |= args.no_gae;
    cfg.no_adv_norm |= args.no_adv_norm;
    cfg.no_clip |= args.no_clip;
    cfg.no_multi_epoch |= args.no_multi_epoch;
    if let Some(b) = args.budget {
        cfg.budget = b;
    }
    cfg.validate().map_err(|e| CliError::Usage(e.to_string()))?;
    let json_path =
        args.out.join(polebench::rundir::seed_file(args.seed, polebench::rundir::RunFile::Record));
    if json_path.exists() && !args.force {
        return Err(CliError::Usage(format!(
            "{} already exists (a finished run); pass --force to overwrite it",
            json_path.display()
        )));
    }
    // Like every entry point that trains: refuse on a busy machine unless told otherwise.
    args.load.guard()?;
    let run = ppo::train(&cfg, args.seed)?;
    let paths = ppo::write_run(&args.out, &run)?;
    if run.clip_never_engaged {
        eprintln!(
            "warning: clip fraction was 0.000 on every update: the clip never engaged (this is A2C, not PPO)"
        );
    }
    if args.json {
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
            v["engine"] = cfg.engine.as_str().into();
        }
        println!("{v}");
    } else {
        let stt = run
            .steps_to_threshold
            .map(|s| s.to_string())
            .unwrap_or_else(|| format!("none within {}", cfg.budget));
        println!(
            "PPO seed {}: {} updates, {} env steps, {} episodes",
            run.seed, run.updates, run.env_steps, run.episodes
        );
        println!("  steps to mean-{} return ≥ {}: {stt}", cfg.window, cfg.threshold);
        if let (Some(s), Some(f)) = (run.final_sigma, run.saturation) {
            println!(
                "  {} on the {} engine: final σ {s:.4}, saturation {:.2} % of sampled actions outside [−1, 1]",
                polebench::ppo::head::from_config(&cfg.head).spec(),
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
    Ok(())
}
