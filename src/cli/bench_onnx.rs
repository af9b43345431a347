//! `polebench bench onnx`: per-state cost of the default 4-64-64-2 actor exported to ONNX and
//! run by tract, against the native forward it was exported from, at batch sizes 1 to 4096.

use super::CliResult;

/// The batch sizes measured: one state (a single `Controller::act`) up to a whole sweep.
#[cfg(feature = "onnx")]
const BATCHES: [usize; 6] = [1, 8, 64, 256, 1024, 4096];

#[cfg(not(feature = "onnx"))]
pub fn run(_seconds: f64, _json: bool, _load: Option<[f64; 3]>) -> CliResult {
    Err(super::CliError::Usage("bench onnx: this polebench was built without the `onnx` feature".into()))
}

#[cfg(feature = "onnx")]
pub fn run(seconds: f64, json: bool, load: Option<[f64; 3]>) -> CliResult {
    let policy = polebench::ppo::Policy::init(&polebench::ppo::Config::default(), 0);
    let rows = polebench::policy::bench::measure(&policy, &BATCHES, seconds)?;
    let load_after = polebench::clock::load_average();
    if json {
        println!("{}", serde_json::json!({"onnx": rows, "loadavg": load, "loadavg_after": load_after}));
        return Ok(());
    }
    println!(
        "bench onnx: actor 4-64-64-2, one thread, best of {} blocks per figure",
        polebench::policy::bench::BLOCKS
    );
    println!("| batch | native ns/state | ONNX (tract) ns/state | ONNX / native | greedy actions ns/state: exact, screened (decided) |");
    println!("|---:|---:|---:|---:|---:|");
    for r in &rows {
        let cpu = |c: Option<f64>| c.map(|c| format!(" ({c:.0} on-CPU)")).unwrap_or_default();
        let screened = match (r.greedy_screened_ns_per_state, r.screen_decided) {
            (Some(ns), Some(f)) => format!("{ns:.0} ({:.1} %)", 100.0 * f),
            _ => "no screen (no AVX-512)".into(),
        };
        println!(
            "| {} | {:.0}{} | {:.0}{} | {:.2} | {:.0}, {screened} |",
            r.batch,
            r.native_ns_per_state,
            cpu(r.native_cpu_ns_per_state),
            r.onnx_ns_per_state,
            cpu(r.onnx_cpu_ns_per_state),
            r.ratio,
            r.greedy_exact_ns_per_state,
        );
    }
    for (when, l) in [("start", load), ("end", load_after)] {
        if let Some(l) = l {
            println!("load average at {when}: {:.2} {:.2} {:.2} (machine shared)", l[0], l[1], l[2]);
        }
    }
    Ok(())
}
