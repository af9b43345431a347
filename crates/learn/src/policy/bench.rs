//! What a forward pass costs per state: an exported ONNX graph run by tract against the same
//! network's native forward (the one `ppo::Policy` acts with), at several batch sizes. The basin
//! will batch every live episode of a sweep into one call per time step, so this is the figure
//! that says how large those batches must be for an imported policy to cost about what a native
//! checkpoint does.

use super::onnx::{export, OnnxPolicy};
use super::{probe_states, PolicyFile};
use crate::ppo::Policy;
use polebench_core::clock::thread_cpu_seconds;
use polebench_core::Result;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Per-state cost of one batch size, best of [`BLOCKS`] timed blocks.
#[derive(Clone, Debug, Serialize)]
pub struct BatchCost {
    pub batch: usize,
    pub native_ns_per_state: f64,
    pub onnx_ns_per_state: f64,
    /// On-CPU time of this thread, when the system reports it (the machine may be shared).
    pub native_cpu_ns_per_state: Option<f64>,
    pub onnx_cpu_ns_per_state: Option<f64>,
    /// ONNX / native, wall clock.
    pub ratio: f64,
    /// The greedy actions of the native policy ([`PolicyFile`]'s `act_batch`), from the exact
    /// forward alone.
    pub greedy_exact_ns_per_state: f64,
    /// The same actions through the argmax screen ([`crate::nn::screen`]); `None` where it
    /// cannot be built (no AVX-512).
    pub greedy_screened_ns_per_state: Option<f64>,
    /// The fraction of these states the screen decided without the exact forward.
    pub screen_decided: Option<f64>,
}

/// Timed blocks per figure; the best is kept.
pub const BLOCKS: usize = 5;

/// Time `policy`'s native forward and its exported graph at each batch size, each figure
/// taking about `seconds / (2·batches)`.
pub fn measure(policy: &Policy, batches: &[usize], seconds: f64) -> Result<Vec<BatchCost>> {
    let name = Path::new("(bench policy)");
    let native = PolicyFile::from_checkpoint(policy.clone(), name)?;
    let exact = PolicyFile::from_checkpoint(policy.clone(), name)?.screened(false);
    let onnx = OnnxPolicy::from_bytes(&export::export(policy, name)?.bytes, name)?;
    let per_figure = seconds / (2 * batches.len().max(1)) as f64;
    batches
        .iter()
        .map(|&batch| {
            let states = probe_states(batch, 0);
            let (native_ns, native_cpu) = time(per_figure, batch, || native.outputs(&states).map(|_| ()))?;
            let (onnx_ns, onnx_cpu) = time(per_figure, batch, || onnx.outputs(&states).map(|_| ()))?;
            let mut actions = Vec::new();
            let (exact_ns, _) = time(per_figure / 2.0, batch, || exact.act_batch(&states, &mut actions))?;
            let before = native.screen_counts();
            let (screened_ns, _) = time(per_figure / 2.0, batch, || native.act_batch(&states, &mut actions))?;
            let decided = match (before, native.screen_counts()) {
                (Some((_, d0, u0)), Some((_, d1, u1))) => {
                    Some((d1 - d0) as f64 / ((d1 - d0) + (u1 - u0)).max(1) as f64)
                }
                _ => None,
            };
            Ok(BatchCost {
                batch,
                native_ns_per_state: native_ns,
                onnx_ns_per_state: onnx_ns,
                native_cpu_ns_per_state: native_cpu,
                onnx_cpu_ns_per_state: onnx_cpu,
                ratio: onnx_ns / native_ns,
                greedy_exact_ns_per_state: exact_ns,
                greedy_screened_ns_per_state: decided.map(|_| screened_ns),
                screen_decided: decided,
            })
        })
        .collect()
}

/// Best-of-[`BLOCKS`] nanoseconds per state (wall, on-CPU) of `f` over `batch` states.
fn time(seconds: f64, batch: usize, mut f: impl FnMut() -> Result<()>) -> Result<(f64, Option<f64>)> {
    f()?; // warm: the first ONNX call builds its run state
    let (mut best, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..BLOCKS {
        let (t, c0) = (Instant::now(), thread_cpu_seconds());
        let mut calls = 0u64;
        while calls == 0 || t.elapsed().as_secs_f64() < seconds / BLOCKS as f64 {
            f()?;
            calls += 1;
        }
        let states = (calls * batch as u64) as f64;
        best = best.min(t.elapsed().as_secs_f64() / states);
        if let (Some(a), Some(b)) = (c0, thread_cpu_seconds()) {
            best_cpu = best_cpu.min((b - a) / states);
        }
    }
    Ok((best * 1e9, best_cpu.is_finite().then_some(best_cpu * 1e9)))
}
