//! `polebench bench import [--ckpt F]`: one checkpoint's robustness profile measured natively
//! and through its own ONNX export (tract behind the argmax screen, and tract alone), the times,
//! their ratios (target ≤ 2×) and the load average, and every figure on which the two profiles
//! differ (both values).

use super::{CliError, CliResult};
use std::path::{Path, PathBuf};

/// The checkpoint timed when `--ckpt` is not given.
pub fn default_ckpt() -> PathBuf {
    polebench::rundir::RunDir::new("runs").baseline_checkpoints().join("seed0.safetensors")
}

/// The profile timed: the quick reproduce's, every axis with smaller searches.
#[cfg(feature = "onnx")]
pub fn profile_options() -> polebench::profile::Options {
    let mut opts = polebench::profile::Options { iterations: 12, noisy_episodes: 40, ..Default::default() };
    opts.roa.points = 21;
    opts
}

#[cfg(not(feature = "onnx"))]
pub fn run(_ckpt: &Path, _json: bool, _load: Option<[f64; 3]>) -> CliResult {
    Err(CliError::Usage("bench import: this polebench was built without the `onnx` feature".into()))
}

#[cfg(feature = "onnx")]
pub fn run(ckpt: &Path, json: bool, load: Option<[f64; 3]>) -> CliResult {
    let policy = polebench::ppo::load_checkpoint(ckpt)?;
    if policy.config.head != (polebench::ppo::HeadConfig::Categorical { n: 2 }) {
        return Err(CliError::Usage(format!("{}: bench import times a discrete checkpoint", ckpt.display())));
    }
    let opts = profile_options();
    let c = polebench::leaderboard::bench::imported_vs_native(&policy, &opts)?;
    let after = polebench::clock::load_average();
    if json {
        let v = serde_json::json!({"import": c, "options": opts, "loadavg": load, "loadavg_after": after});
        println!("{v}");
    } else {
        let cpu = |s: Option<f64>| s.map(|s| format!(", {s:.2} s CPU")).unwrap_or_default();
        println!(
            "bench import: {}'s robustness profile (iterations 12, 40 noisy episodes, ROA 21×21; native {} states \
             in {} batched calls, ONNX {} states in {} calls)",
            ckpt.display(),
            c.native_steps,
            c.native_batch_calls,
            c.steps,
            c.batch_calls
        );
        let all = |v: &[f64]| v.iter().map(|s| format!("{s:.3}")).collect::<Vec<_>>().join(", ");
        println!("  each profiled {} times, alternating; the fastest of each is kept", c.repeats);
        println!(
            "  native checkpoint: {:.3} s wall{} (all: {})",
            c.native_wall_s,
            cpu(c.native_cpu_s),
            all(&c.native_wall_s_all)
        );
        println!(
            "  its ONNX export (tract behind the argmax screen, as the leaderboard judges it): {:.3} s wall{} (all: {})",
            c.onnx_wall_s,
            cpu(c.onnx_cpu_s),
            all(&c.onnx_wall_s_all)
        );
        println!(
            "  native checkpoint, every action from the exact forward (no argmax screen): {:.3} s wall",
            c.native_exact_wall_s
        );
        println!("  its ONNX export, every action from tract (no screen): {:.3} s wall", c.onnx_tract_wall_s);
        println!(
            "  ONNX / native: {:.2}× of the fastest (target ≤ 2×); ONNX / native exact forward: {:.2}×; \
             tract alone / native exact forward alone: {:.2}×",
            c.ratio, c.ratio_to_exact, c.ratio_tract_to_exact
        );
        if let (Some(b), Some(d), Some(u)) = (c.screen_bound, c.screen_decided, c.screen_undecided) {
            println!(
                "  argmax screen (native): B = {b:.3e}; {d} states decided, {u} ({:.2} %) left to the exact forward",
                100.0 * u as f64 / (d + u).max(1) as f64
            );
        }
        if let (Some(d), Some(u)) = (c.onnx_screen_decided, c.onnx_screen_undecided) {
            println!(
                "  argmax screen (ONNX, proved against tract's arithmetic): {d} states decided, {u} ({:.2} %) left to tract",
                100.0 * u as f64 / (d + u).max(1) as f64
            );
        }
        if c.differing.is_empty() {
            println!("  the two profiles agree on every figure");
        }
        for (id, a, b) in &c.differing {
            let v = |x: &Option<f64>| x.map_or("none".to_string(), |x| format!("{x:.17}"));
            println!("  {id} differs: native {}, ONNX {} (see `leaderboard::bench`)", v(a), v(b));
        }
        for (when, l) in [("start", load), ("end", after)] {
            if let Some(l) = l {
                println!("  load average at {when}: {:.2} {:.2} {:.2} (machine shared)", l[0], l[1], l[2]);
            }
        }
    }
    Ok(())
}
