//! `polebench bench [env|mujoco|ppo|onnx|scaling|import|screen|loss-kernels]`:
//! throughput, printed with the load average it was measured under.

use super::{CliError, CliResult};
use polebench::bench;
use polebench::plants::PlantId;

#[derive(clap::Args)]
pub struct Args {
    /// What to measure.
    #[arg(value_enum, default_value = "env")]
    what: What,
    /// `bench env`: the plant to step (cartpole, pendulum, acrobot, double-cartpole).
    #[arg(long, default_value = "cartpole", value_parser = super::plant_parser())]
    plant: PlantId,
    /// Seconds to run each measurement (at most 600).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    seconds: f64,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
    /// `bench ppo`: number of full training runs (seeds 0, 1, …) to time (1 to 100).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=100))]
    runs: u64,
    /// `bench scaling`: the same table on tiny work (checks its shape; the timings mean nothing).
    #[arg(long)]
    quick: bool,
    /// `bench scaling`: also write the table as Markdown to this file (the README's scaling table).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// The load guard (`bench ppo` trains whole runs, so it refuses on a busy machine like
    /// every command that trains).
    #[command(flatten)]
    load: super::LoadArgs,
    /// `bench import`: the discrete checkpoint to profile natively and as ONNX
    /// (default runs/study/discrete/baseline/seed0.safetensors; for `bench screen`, that file of
    /// --run-dir).
    #[arg(long, value_name = "FILE")]
    ckpt: Option<std::path::PathBuf>,
    /// `bench screen|loss-kernels`: how many on/off pairs to time (1 to 100).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=100))]
    pairs: u64,
    /// `bench screen`: the run directory whose leaderboard is timed (read, never written:
    /// profiles are reused from its compare.json as `polebench leaderboard` would).
    #[arg(long, value_name = "DIR", default_value = "runs")]
    run_dir: std::path::PathBuf,
    /// `bench screen`: the zoo of the timed leaderboard.
    #[arg(long, value_name = "DIR", default_value = "zoo")]
    zoo: std::path::PathBuf,
    /// `bench loss-kernels`: the family of the timed training run (default: both, discrete first).
    #[arg(long, value_enum)]
    family: Option<polebench::ppo::Family>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum What {
    Env,
    /// `mj_step` through the safe wrapper beside the Rust semi-implicit plant (feature `mujoco`).
    Mujoco,
    /// PPO: one minibatch step, and whole 150k-step training runs on one thread.
    Ppo,
    /// An exported ONNX policy run by tract against the native forward, per state, by batch size.
    Onnx,
    /// How cost grows: one run vs budget and width, study vs --jobs, compare vs grid and
    /// checkpoints, env steps/s vs environments stepped together.
    Scaling,
    /// One checkpoint's whole robustness profile, native against its ONNX export (target ≤ 2×).
    Import,
    /// The argmax screen of ONNX MLPs on and off, in interleaved pairs: the leaderboard and
    /// `bench import`'s ONNX profile.
    Screen,
    /// The heads' AVX-512 loss kernels on and off, in interleaved pairs: one whole training run
    /// (seed 0) of each family.
    LossKernels,
}

pub fn run(args: Args) -> CliResult {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 600.0) {
        return Err(super::CliError::Usage(format!(
            "--seconds must be in (0, 600], got {}",
            polebench::fmt::num(args.seconds)
        )));
    }
    if args.plant != PlantId::CartPole && !matches!(args.what, What::Env) {
        return Err(CliError::Usage(format!("--plant {} applies to `bench env` only", args.plant)));
    }
    let load = polebench::clock::load_average();
    match args.what {
        What::Env if args.plant == PlantId::CartPole => env(args.seconds, args.json, load)?,
        What::Env => plant_env(args.plant, args.seconds, args.json, load)?,
        What::Mujoco => mujoco(args.seconds, args.json, load)?,
        What::Ppo => {
            let load = args.load.guard()?;
            super::bench_ppo::run(args.seconds, args.runs, args.json, load)?
        }
        What::Onnx => super::bench_onnx::run(args.seconds, args.json, load)?,
        What::Import => {
            let ckpt = args.ckpt.clone().unwrap_or_else(super::bench_import::default_ckpt);
            super::bench_import::run(&ckpt, args.json, load)?
        }
        What::Scaling => super::bench_scaling::run(args.quick, args.out.as_deref(), args.json)?,
        What::Screen => {
            let piece = polebench::bench::fastpath::Piece::Screen;
            let ckpt = args.ckpt.clone().unwrap_or_else(|| {
                polebench::rundir::RunDir::new(&args.run_dir).baseline_checkpoints().join("seed0.safetensors")
            });
            super::bench_fastpath::boards(
                piece,
                args.pairs as usize,
                &args.run_dir,
                &args.zoo,
                &ckpt,
                args.json,
            )?
        }
        What::LossKernels => {
            args.load.guard()?;
            let families = match args.family {
                Some(f) => vec![f],
                None => vec![polebench::ppo::Family::Discrete, polebench::ppo::Family::Continuous],
            };
            super::bench_fastpath::training(args.pairs as usize, &families, args.json)?
        }
    }
    Ok(())
}

/// `bench env --plant P` for a plant other than the cart-pole: its raw step rate, beside
/// gymnasium's own environment measured now where a Python with gymnasium is found (there is
/// no recorded figure to fall back on), or the reason there is no ratio.
fn plant_env(id: PlantId, seconds: f64, json: bool, load: Option<[f64; 3]>) -> CliResult {
    use polebench::plants::throughput::env_throughput;
    use polebench::plants::{
        acrobot::Acrobot, cartpole::CartPole, double_cartpole::DoubleCartPole, pendulum::Pendulum,
    };
    let r = match id {
        PlantId::CartPole => env_throughput(CartPole::default(), seconds)?,
        PlantId::Pendulum => env_throughput(Pendulum::default(), seconds)?,
        PlantId::Acrobot => env_throughput(Acrobot::default(), seconds)?,
        PlantId::DoubleCartPole => env_throughput(DoubleCartPole::default(), seconds)?,
    };
    let reference = match id.gymnasium_id() {
        Some(g) => bench::reference::measure_gymnasium_env(g, seconds),
        None => Err(format!("{} has no gymnasium counterpart", id.registered_id())),
    };
    let ratio = reference.as_ref().ok().map(|g| r.steps_per_s / g.steps_per_s);
    let trig = (id == PlantId::DoubleCartPole)
        .then(|| polebench::plants::double_cartpole::trig_rates::trig_rates(seconds.min(5.0)));
    if json {
        let (reference, why) = match &reference {
            Ok(g) => (Some(g), None),
            Err(e) => (None, Some(e)),
        };
        let out = serde_json::json!({"plant": id.name(), "env": r, "ratio_to_reference": ratio,
            "reference": reference, "no_reference": why, "own_trig": trig, "loadavg": load});
        println!("{out}");
        return Ok(());
    }
    println!("bench env --plant {id}: one environment, random actions, resets included, one thread");
    println!("  {} steps ({} episodes) in {:.3} s", r.steps, r.episodes, r.seconds);
    println!("  {:.0} steps/s", r.steps_per_s);
    match &reference {
        Ok(g) => {
            println!("  {:.0}× gymnasium's at {:.0} steps/s", r.steps_per_s / g.steps_per_s, g.steps_per_s);
            println!("  reference: {}", g.source);
        }
        Err(why) => println!("  no ratio: {why}"),
    }
    if let Some(t) = &trig {
        println!(
            "  its own sin/cos near 0 against libm's: {:.2}× ({:.0} against {:.0} raw RK4 steps/s, {} interleaved rounds)",
            t.ratio, t.polynomial_steps_per_s, t.libm_steps_per_s, t.rounds
        );
    }
    if let Some(l) = load {
        println!("  load average at start: {:.2} {:.2} {:.2}", l[0], l[1], l[2]);
    }
    Ok(())
}

/// `bench env`: the plant's raw step rate against gymnasium's CartPole-v1, measured now where a
/// Python with gymnasium is found, else against the recorded figure, which says where it is from.
fn env(seconds: f64, json: bool, load: Option<[f64; 3]>) -> CliResult {
    let reference = bench::reference::reference(seconds);
    let r = bench::env_throughput_against(seconds, reference.steps_per_s);
    if json {
        println!("{}", serde_json::json!({"env": r, "reference": reference, "loadavg": load}));
        return Ok(());
    }
    println!("bench env: one environment, random actions, resets included, one thread");
    println!("  {} steps ({} episodes) in {:.3} s", r.steps, r.episodes, r.seconds);
    println!("  {:.0} steps/s", r.steps_per_s);
    println!(
        "  {:.0}× the reference CartPole-v1 at {:.0} steps/s",
        r.ratio_to_reference, reference.steps_per_s
    );
    println!("  reference: {}", reference.source);
    if let Some(l) = load {
        println!("  load average at start: {:.2} {:.2} {:.2}", l[0], l[1], l[2]);
    }
    Ok(())
}

/// `bench mujoco`: both engines through `Dynamics::step`, one thread, the same random forces.
fn mujoco(seconds: f64, json: bool, load: Option<[f64; 3]>) -> CliResult {
    #[cfg(feature = "mujoco")]
    {
        use polebench::cartpole::engine::{Dynamics, RustPlant};
        let model = polebench::mujoco::Model::cartpole()?;
        let mut mj = polebench::mujoco::cartpole::MjCartPole::new(&model)?;
        let mj_rate = bench::dynamics_throughput(&mut mj, seconds)?;
        let mut rust = RustPlant::new(polebench::cartpole::Integrator::SemiImplicit);
        let rust_rate = bench::dynamics_throughput(&mut rust, seconds)?;
        if json {
            println!(
                "{}",
                serde_json::json!({"mujoco_steps_per_s": mj_rate, "rust_steps_per_s": rust_rate,
                    "mujoco_version": polebench::mujoco::version_string(), "loadavg": load})
            );
        } else {
            println!("bench mujoco: Dynamics::step with random forces, state written and read every step, one thread");
            println!("  {}: {mj_rate:.0} steps/s ({:.2} µs/step)", mj.name(), 1e6 / mj_rate);
            println!("  {}: {rust_rate:.0} steps/s ({:.3} µs/step)", rust.name(), 1e6 / rust_rate);
            if let Some(l) = load {
                println!("  load average at start: {:.2} {:.2} {:.2} (machine shared)", l[0], l[1], l[2]);
            }
        }
        Ok(())
    }
    #[cfg(not(feature = "mujoco"))]
    {
        let _ = (seconds, json, load);
        Err(super::CliError::Usage("bench mujoco: not built (enable --features mujoco)".into()))
    }
}
