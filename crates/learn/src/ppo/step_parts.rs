//! Where a minibatch step's time goes, measured part by part (never asserted), so `bench ppo`
//! can say what limits the update: each part of the step run alone on the training shapes
//! (batch 256, 64-wide tanh layers, 2- and 1-wide outputs), timed in on-CPU time of this
//! thread, with the 64×64 products' GFLOP/s beside one core's FMA peak measured here with
//! independent FMA chains.

use crate::nn::init::orthogonal_mlp;
use crate::nn::kernels::{backend, backprop_tanh_f32, dense_f32, rows_with};
use crate::nn::{aligned_zeros, clip_global_norm, tanh, Adam, Aligned, Mlp, Workspace, CACHE_LINE};
use polebench_core::clock::thread_cpu_seconds;
use serde::Serialize;

/// One part of the step and its cost.
#[derive(Clone, Debug, Serialize)]
pub struct Part {
    pub what: &'static str,
    /// Best of 5 blocks, on-CPU microseconds per call.
    pub us: f64,
    /// Calls of this part in one minibatch step (actor and critic together).
    pub per_step: usize,
    /// Arithmetic rate where the part is a matrix product (2 flops per multiply-add).
    pub gflops: Option<f64>,
}

/// Every part, and the FMA peak the products are read against.
#[derive(Clone, Debug, Serialize)]
pub struct StepParts {
    pub parts: Vec<Part>,
    /// One core's f32 FMA peak, GFLOP/s (independent chains in the widest vectors in use).
    pub fma_peak_gflops: Option<f64>,
}

/// Best-of-5 on-CPU seconds per call of `f`, `reps` calls per block (blocks of a few
/// milliseconds at least, so the clock's own cost stays negligible).
fn cpu_time<F: FnMut()>(reps: usize, mut f: F) -> Option<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = thread_cpu_seconds()?;
        for _ in 0..reps {
            f();
        }
        best = best.min((thread_cpu_seconds()? - t) / reps as f64);
    }
    Some(best)
}

/// Deterministic values in ±`scale` (no RNG needed: only the timing is of interest), aligned
/// as the training buffers are.
fn fill(n: usize, scale: f32) -> Aligned<f32> {
    Aligned::from_iter(CACHE_LINE, (0..n).map(|i| ((i * 37 % 101) as f32 / 101.0 - 0.5) * 2.0 * scale))
}

/// Measure the parts with `reps` calls per block (at least a few thousand for stable figures).
pub fn measure(reps: usize) -> Option<StepParts> {
    let n = 256;
    let mut rng = polebench_core::rng::stream(0, polebench_core::rng::Stream::Checks(60));
    let g = std::f64::consts::SQRT_2;
    let mut actor: Mlp<f32> = orthogonal_mlp(&[4, 64, 64, 2], g, 0.01, &mut rng);
    let mut critic: Mlp<f32> = orthogonal_mlp(&[4, 64, 64, 1], g, 1.0, &mut rng);
    let (x, h, w, b) = (fill(n * 4, 0.2), fill(n * 64, 0.9), fill(64 * 64, 0.15), fill(64, 0.01));
    let mut out = aligned_zeros::<f32>(n * 64);
    let (mut aws, mut cws) = (Workspace::new(&actor, n), Workspace::new(&critic, n));
    let (d2, d1) = (fill(n * 2, 1e-3), fill(n, 1e-3));
    let (mut ag, mut cg) = (aligned_zeros(actor.n_params()), aligned_zeros(critic.n_params()));
    let (mut aa, mut ca) = (Adam::new(actor.n_params(), 1e-5), Adam::new(critic.n_params(), 1e-5));
    let product = 2.0 * (n * 64 * 64) as f64;
    let mut parts = Vec::new();
    let mut add = |what, per_step, flop: Option<f64>, s: Option<f64>| -> Option<()> {
        let s = s?;
        parts.push(Part { what, us: s * 1e6, per_step, gflops: flop.map(|f| f / s / 1e9) });
        Some(())
    };
    let (hp, wp, bp, op) = (h.as_ptr(), w.as_ptr(), b.as_ptr(), out.as_mut_ptr());
    // SAFETY (all three products): every buffer has the shape the call names.
    let t = cpu_time(reps, || unsafe { dense_f32(n, 64, 64, hp, wp, bp, op, false) });
    add("64×64 product, forward (no tanh)", 0, Some(product), t)?;
    let t = cpu_time(reps, || unsafe { dense_f32(n, 64, 64, hp, wp, bp, op, true) });
    add("64×64 product + bias + tanh, forward", 2, Some(product), t)?;
    let t = cpu_time(reps, || unsafe { rows_with(backend(), 64, n, 64, hp, 1, 64, hp, 64, op, 64, false) });
    add("64×64 weight gradient Xᵀ·Δ", 2, Some(product), t)?;
    let t = cpu_time(reps, || unsafe { backprop_tanh_f32(n, 64, 64, hp, wp, hp, op) });
    add("64×64 input gradient Δ·W ⊙ (1 − a²)", 2, Some(product), t)?;
    add("tanh over 256×64 alone", 0, None, cpu_time(reps, || tanh::tanh_in_place(&mut out)))?;
    add(
        "actor forward (4-64-64-2)",
        1,
        None,
        cpu_time(reps, || {
            std::hint::black_box(actor.forward(&x, n, &mut aws));
        }),
    )?;
    add("actor backward", 1, None, cpu_time(reps, || actor.backward(n, &d2, &mut aws, &mut ag)))?;
    add(
        "critic forward (4-64-64-1)",
        1,
        None,
        cpu_time(reps, || {
            std::hint::black_box(critic.forward(&x, n, &mut cws));
        }),
    )?;
    add("critic backward", 1, None, cpu_time(reps, || critic.backward(n, &d1, &mut cws, &mut cg)))?;
    let t = cpu_time(reps, || {
        // The gradients pass through `black_box` so the pure sum is not hoisted out of the loop.
        let (ag, cg) = (std::hint::black_box(&mut ag), std::hint::black_box(&mut cg));
        std::hint::black_box(clip_global_norm(&mut [&mut ag[..], &mut cg[..]], f64::MAX));
    });
    add("global gradient-norm clip", 1, None, t)?;
    let t = cpu_time(reps, || {
        aa.step(actor.params_mut(), &ag, 0.0);
        ca.step(critic.params_mut(), &cg, 0.0);
    });
    add("Adam, actor and critic", 1, None, t)?;
    Some(StepParts { parts, fma_peak_gflops: fma_peak_gflops() })
}

/// One core's f32 FMA rate with 12 independent accumulator chains (enough to cover the FMA
/// latency on two ports), in the widest vectors the kernels use: AVX-512 where it is in use,
/// else none measured (the fallback back ends are not hand-vectorised).
pub fn fma_peak_gflops() -> Option<f64> {
    #[cfg(target_arch = "x86_64")]
    if crate::nn::isa::avx512_available() {
        let iters = 1_000_000;
        // SAFETY: the CPU has AVX-512F (checked above).
        let s = cpu_time(20, || {
            // `black_box` on the argument: the chains are a pure function of it, and a
            // constant argument let the compiler hoist the call out of the timing loop.
            std::hint::black_box(unsafe { fma_chains(std::hint::black_box(iters)) });
        })?;
        let gflops = (iters * 12 * 16 * 2) as f64 / s / 1e9;
        // A CPU clock that did not advance gives no figure rather than an infinite one.
        return gflops.is_finite().then_some(gflops);
    }
    None
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn fma_chains(iters: usize) -> f32 {
    use std::arch::x86_64::*;
    let mut acc = [_mm512_set1_ps(0.0); 12];
    let (m, a) = (_mm512_set1_ps(0.999_999), _mm512_set1_ps(1e-7));
    for _ in 0..iters {
        for v in acc.iter_mut() {
            *v = _mm512_fmadd_ps(*v, m, a);
        }
    }
    acc.iter().map(|v| _mm512_reduce_add_ps(*v)).sum()
}
