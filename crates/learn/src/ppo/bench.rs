//! Speed of PPO, measured (never asserted): one minibatch step of the two 64-64 networks at
//! batch 256 (forward, loss, backward, clip, Adam), the matrix-product kernels on the shapes that
//! step uses, and whole training runs split into acting, GAE and update.

use super::config::{Config, HeadConfig};
use super::head::Categorical;
use super::update::{actor_loss_grad, critic_loss_grad, normalise, MiniBatch};
use crate::nn::init::orthogonal_mlp;
use crate::nn::kernels::{self, Backend};
use crate::nn::{aligned_zeros, clip_global_norm, Adam, Aligned, Mlp, Workspace, CACHE_LINE};
use polebench_core::clock::thread_cpu_seconds;
use polebench_core::rng::{stream, Stream};
use polebench_core::Result;
use rand::Rng;
use serde::Serialize;
use std::time::Instant;

/// Reference figures measured on this machine by other implementations (ms per minibatch step).
pub const CANDLE_MS: f64 = 3.3;
pub const BURN_MS: f64 = 4.6;
pub const HANDWRITTEN_FAST_TANH_MS: f64 = 0.55;

#[derive(Clone, Debug, Serialize)]
pub struct MinibatchBench {
    pub batch: usize,
    pub steps: usize,
    /// Best block, wall clock.
    pub ms_per_step: f64,
    /// Best block, on-CPU time of this thread.
    pub cpu_ms_per_step: Option<f64>,
    /// Multiply-adds per step ×2, divided by the wall time.
    pub gflops: f64,
    pub backend: crate::nn::kernels::Backend,
}

/// Time `steps` full minibatch steps (actor 4-64-64-2, critic 4-64-64-1, batch 256), best of
/// `repeats` blocks.
pub fn minibatch_step(steps: usize, repeats: usize) -> MinibatchBench {
    let batch = 256;
    let mut rng = stream(0, Stream::Checks(60));
    let g = std::f64::consts::SQRT_2;
    let mut actor: Mlp<f32> = orthogonal_mlp(&[4, 64, 64, 2], g, 0.01, &mut rng);
    let mut critic: Mlp<f32> = orthogonal_mlp(&[4, 64, 64, 1], g, 1.0, &mut rng);
    let head = Categorical { n: 2 };
    // Aligned as the learner's minibatch buffers are.
    let obs = Aligned::from_iter(CACHE_LINE, (0..batch * 4).map(|_| rng.random_range(-0.2f32..0.2)));
    let act: Vec<f32> = (0..batch).map(|_| rng.random_range(0..2) as f32).collect();
    let logp: Vec<f32> = (0..batch).map(|_| -(2f32.ln()) + rng.random_range(-0.1..0.1)).collect();
    let mut adv: Vec<f32> = (0..batch).map(|_| rng.random_range(-1.0..1.0)).collect();
    let ret: Vec<f32> = (0..batch).map(|_| rng.random_range(0.0..60.0)).collect();
    let (mut aws, mut cws) = (Workspace::new(&actor, batch), Workspace::new(&critic, batch));
    let (mut ag, mut cg) = (aligned_zeros(actor.n_params()), aligned_zeros(critic.n_params()));
    let (mut aa, mut ca) = (Adam::new(actor.n_params(), 1e-5), Adam::new(critic.n_params(), 1e-5));
    let (mut da, mut dc) = (aligned_zeros(batch * 2), aligned_zeros(batch));
    let (mut best, mut best_cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..repeats {
        let t = Instant::now();
        let c0 = thread_cpu_seconds();
        for _ in 0..steps {
            normalise(&mut adv);
            let mb = MiniBatch { n: batch, obs: &obs, act: &act, logp_old: &logp, adv: &adv, ret: &ret };
            actor_loss_grad(&actor, &head, &mut aws, &mb, Some(0.2), 0.01, false, &mut da, &mut ag, &mut []);
            critic_loss_grad(&critic, &mut cws, &obs, &ret, batch, 0.5, &mut dc, &mut cg);
            clip_global_norm(&mut [&mut ag[..], &mut cg[..]], 0.5);
            aa.step(actor.params_mut(), &ag, 1e-4);
            ca.step(critic.params_mut(), &cg, 1e-4);
        }
        best = best.min(t.elapsed().as_secs_f64() / steps as f64);
        if let (Some(a), Some(b)) = (c0, thread_cpu_seconds()) {
            best_cpu = best_cpu.min((b - a) / steps as f64);
        }
    }
    // Forward: Σ in·out per layer; backward: dW for every layer, dX for all but the first.
    let macs = |s: &[usize]| {
        let f: usize = s.windows(2).map(|w| w[0] * w[1]).sum();
        let dx: usize = s.windows(2).skip(1).map(|w| w[0] * w[1]).sum();
        2 * f + dx
    };
    let flop = 2.0 * batch as f64 * (macs(&[4, 64, 64, 2]) + macs(&[4, 64, 64, 1])) as f64;
    MinibatchBench {
        batch,
        steps,
        ms_per_step: best * 1e3,
        cpu_ms_per_step: best_cpu.is_finite().then_some(best_cpu * 1e3),
        gflops: flop / best / 1e9,
        backend: crate::nn::kernels::backend(),
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct RunBench {
    /// Which run: "discrete", "continuous", "continuous tanh", "continuous mujoco".
    pub what: String,
    pub seed: u64,
    pub env_steps: u64,
    pub wall_s: f64,
    /// On-CPU time of the training thread.
    pub cpu_s: Option<f64>,
    pub steps_per_s: f64,
    pub act_s: f64,
    pub gae_s: f64,
    pub update_s: f64,
    pub eval_s: f64,
    pub steps_to_threshold: Option<u64>,
}

/// Everything `polebench bench ppo` measures.
#[derive(Clone, Debug, Serialize)]
pub struct PpoBench {
    /// The minibatch step on the back end in use.
    pub minibatch: MinibatchBench,
    /// The minibatch step on every back end this machine has.
    pub backends: Vec<MinibatchBench>,
    /// Whole training runs: per seed, the discrete family, then the continuous variants.
    pub runs: Vec<RunBench>,
    /// The step on the back end in use, part by part (None where the thread's CPU clock is
    /// unreadable).
    pub parts: Option<super::step_parts::StepParts>,
}

/// The minibatch step on every back end (each calibrated so its blocks last about
/// `seconds / 5`), then `runs` seeds of whole training runs of the discrete family beside the
/// continuous one (clipped, tanh-squashed and, in a build with it, on MuJoCo), all on the
/// calling thread.
pub fn measure(seconds: f64, runs: u64) -> Result<PpoBench> {
    let chosen = kernels::backend();
    let mut backends = Vec::new();
    for be in [Backend::Portable, Backend::MatrixMultiply, Backend::Avx512] {
        if be == Backend::Avx512 && !crate::nn::isa::avx512_available() {
            continue;
        }
        kernels::set_backend(be);
        let probe = minibatch_step(20, 1);
        let steps = ((seconds / 5.0) / (probe.ms_per_step * 1e-3)).clamp(20.0, 1e6) as usize;
        backends.push(minibatch_step(steps, 5));
    }
    kernels::set_backend(chosen);
    // Blocks of ~40 ms on-CPU per part at today's ~15 µs per product.
    let parts = super::step_parts::measure(((seconds / 2.0).clamp(0.1, 10.0) * 5000.0) as usize);
    let minibatch = backends.iter().find(|m| m.backend == chosen).unwrap_or(&backends[0]).clone();
    let cont = Config::continuous();
    let mut tanh = cont.clone();
    if let HeadConfig::Gaussian { tanh_squash, .. } = &mut tanh.head {
        *tanh_squash = true;
    }
    let mut variants = vec![(cont.clone(), "continuous"), (tanh, "continuous tanh")];
    if super::engine::MUJOCO_AVAILABLE {
        variants.push((Config { engine: super::Engine::Mujoco, ..cont }, "continuous mujoco"));
    }
    let mut rows = Vec::new();
    for seed in 0..runs {
        rows.push(training_run(seed)?);
        for (cfg, what) in &variants {
            rows.push(training_run_with(cfg, seed, what)?);
        }
    }
    Ok(PpoBench { minibatch, backends, runs: rows, parts })
}

/// One full default training run on the calling thread.
pub fn training_run(seed: u64) -> Result<RunBench> {
    training_run_with(&Config::default(), seed, "discrete")
}

/// One full training run of `config` on the calling thread, labelled `what`.
pub fn training_run_with(config: &Config, seed: u64, what: &str) -> Result<RunBench> {
    let c0 = thread_cpu_seconds();
    let r = super::train(config, seed)?;
    let cpu_s = c0.and_then(|a| thread_cpu_seconds().map(|b| b - a));
    Ok(RunBench {
        what: what.into(),
        seed,
        env_steps: r.env_steps,
        wall_s: r.wall_s,
        cpu_s,
        steps_per_s: r.env_steps as f64 / r.wall_s,
        act_s: r.timing.act_s,
        gae_s: r.timing.gae_s,
        update_s: r.timing.update_s,
        eval_s: r.timing.eval_s,
        steps_to_threshold: r.steps_to_threshold,
    })
}
