//! `polebench bench ppo`: the minibatch step on every matrix-product back end, against the
//! figures measured for autograd frameworks and a hand-written reference, then whole training
//! runs with their time split. Wall and on-CPU time are both printed: the machine is shared.

use super::CliResult;
use polebench::ppo::bench;

pub fn run(seconds: f64, runs: u64, json: bool, load: Option<[f64; 3]>) -> CliResult {
    let bench::PpoBench { minibatch: mb, backends: all, runs: rows, parts } = bench::measure(seconds, runs)?;
    let chosen = mb.backend;
    let load_after = polebench::clock::load_average();
    if json {
        println!(
            "{}",
            serde_json::json!({"minibatch": mb, "backends": all, "runs": rows, "parts": parts, "loadavg": load, "loadavg_after": load_after})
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
    if let Some(p) = &parts {
        print_parts(p, mb.cpu_ms_per_step);
    }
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

/// The step part by part, each part's share of the step's on-CPU time, and what that says
/// limits the update: the 64×64 products against the measured FMA peak, the rest by size.
fn print_parts(p: &polebench::ppo::step_parts::StepParts, step_cpu_ms: Option<f64>) {
    let peak = p.fma_peak_gflops;
    println!(
        "  the step part by part (on-CPU µs per call, best of 5 blocks; one core's FMA peak {}):",
        peak.map(|g| format!("{g:.0} GFLOP/s, 12 independent AVX-512 FMA chains"))
            .unwrap_or("not measured".into())
    );
    let step_us = step_cpu_ms.map(|m| m * 1e3);
    for part in &p.parts {
        let share = match (step_us, part.per_step) {
            (Some(s), k) if k > 0 => {
                format!(", ×{k} per step = {:.0} % of the step", 100.0 * k as f64 * part.us / s)
            }
            _ => String::new(),
        };
        let rate = part.gflops.map(|g| {
            let of_peak = peak.map(|pk| format!(" = {:.0} % of peak", 100.0 * g / pk)).unwrap_or_default();
            format!(", {g:.0} GFLOP/s{of_peak}")
        });
        println!("    {:<40} {:>7.2} µs{}{share}", part.what, part.us, rate.unwrap_or_default());
    }
    let total = |pred: &dyn Fn(&str) -> bool| -> f64 {
        p.parts.iter().filter(|q| pred(q.what)).map(|q| q.us * q.per_step as f64).sum()
    };
    let products = total(&|w| w.starts_with("64×64"));
    let nets = total(&|w| w.starts_with("actor") || w.starts_with("critic"));
    let tanh_cost =
        p.parts.iter().find(|q| q.what.starts_with("tanh")).map(|q| 4.0 * q.us).unwrap_or(f64::NAN);
    if let Some(s) = step_us {
        println!(
            "    limits: the six 64×64 products {:.0} % of the step, the four tanh layers ≈{:.0} % (inside them), \
             everything else in the networks (narrow output layers, 4-wide input layer, transposes, bias sums) {:.0} %, \
             outside the networks (losses and heads, clip, Adam, minibatch gather) {:.0} %",
            100.0 * products / s,
            100.0 * tanh_cost / s,
            100.0 * (nets - products) / s,
            100.0 * (s - nets) / s
        );
    }
}
