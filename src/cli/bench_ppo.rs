//! `polebench bench ppo`: the minibatch step on every matrix-product back end, against the
//! figures measured for autograd frameworks and a hand-written reference, then whole training
//! runs with their time split. Wall and on-CPU time are both printed: the machine is shared.

use super::CliResult;
use polebench::ppo::bench;

pub fn run(seconds: f64, runs: u64, json: bool, load: Option<[f64; 3]>) -> CliResult {
    let bench::PpoBench { minibatch: mb, backends: all, runs: rows } = bench::measure(seconds, runs)?;
    let chosen = mb.backend;
    let load_after = polebench::bench::load_average();
    if json {
        println!(
            "{}",
            serde_json::json!({"minibatch": mb, "backends": all, "runs": rows, "loadavg": load, "loadavg_after": load_after})
        );
        return Ok(());
    }
    println!("bench ppo: one thread; the machine is shared, so read the load average with the figures");
    println!("  minibatch step (batch 256, actor 4-64-64-2 + critic 4-64-64-1, forward+backward+clip+Adam), best of 5 blocks:");
    for m in &all {
        println!(
            "    {:<15} {:.3} ms wall{}, {:.1} GFLOP/s{}",
            format!("{:?}", m.backend),
            m.ms_per_step,
            m.cpu_ms_per_step.map(|c| format!(", {c:.3} ms on-CPU")).unwrap_or_default(),
            m.gflops,
            if m.backend == chosen { "   <- used" } else { "" }
        );
    }
    println!(
        "    used back end vs candle {:.1} ms ({:.1}×), burn {:.1} ms ({:.1}×), hand-written with fast tanh {:.2} ms ({:.1}×)",
        bench::CANDLE_MS,
        bench::CANDLE_MS / mb.ms_per_step,
        bench::BURN_MS,
        bench::BURN_MS / mb.ms_per_step,
        bench::HANDWRITTEN_FAST_TANH_MS,
        bench::HANDWRITTEN_FAST_TANH_MS / mb.ms_per_step
    );
    for r in &rows {
        println!(
            "  training run {:<17} seed {}: {} env steps in {:.3} s wall{} = {:.0} steps/s; acting {:.3} s, GAE {:.4} s, update {:.3} s, eval {:.3} s",
            r.what,
            r.seed,
            r.env_steps,
            r.wall_s,
            r.cpu_s.map(|c| format!(" ({c:.3} s on-CPU)")).unwrap_or_default(),
            r.steps_per_s,
            r.act_s,
            r.gae_s,
            r.update_s,
            r.eval_s
        );
    }
    for (what, l) in [("start", load), ("end", load_after)] {
        if let Some(l) = l {
            println!("  load average at {what}: {:.2} {:.2} {:.2}", l[0], l[1], l[2]);
        }
    }
    Ok(())
}
