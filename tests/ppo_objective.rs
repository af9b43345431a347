//! PPO's objective on hand-computed cases, not only its gradients: the clip branch and the
//! ratio's direction, advantage normalisation over the minibatch, Adam's bias correction, the
//! learning-rate anneal, the truncation bootstrap and GAE, and what each ablation switch does.
//! The networks are single linear layers with zero weights, so their outputs are their biases
//! exactly (logits 0 and ln 3: π = ¼, ¾) and every expected figure below is arithmetic by hand.

use polebench::cartpole::{InitDist, Integrator};
use polebench::nn::{linear_anneal, Adam, Mlp, Workspace};
use polebench::ppo::gae;
use polebench::ppo::head::{Categorical, PolicyHead};
use polebench::ppo::metrics::EpisodeLog;
use polebench::ppo::rollout::{Buffer, Collector};
use polebench::ppo::update::{actor_loss_grad, normalise, Learner, MiniBatch, UpdateSettings};
use polebench::ppo::{self, Config};
use polebench::rng::{stream, Stream};

const HEAD: Categorical = Categorical { n: 2 };

/// A 4→`outs` linear layer with zero weights and the given biases.
fn constant_net<T: polebench::nn::Real>(biases: &[f64]) -> Mlp<T> {
    let mut net = Mlp::<T>::zeros(&[4, biases.len()]);
    for (b, &v) in net.bias_mut(0).iter_mut().zip(biases) {
        *b = T::from_f64(v);
    }
    net
}

/// The actor with π(0) = ¼, π(1) = ¾; every test takes action 1, so ∂log π(1)/∂logits = (−¼, ¼).
fn quarter_actor<T: polebench::nn::Real>() -> Mlp<T> {
    constant_net(&[0.0, 3f64.ln()])
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// One sample with action 1 at ratio `r` = π_new/π_old and advantage `a`: its loss, ∂loss/∂bias,
/// clip fraction and approx KL, with or without the clip (ε = 0.2, no entropy bonus).
fn one_sample(r: f64, a: f64, clip: Option<f64>) -> (f64, [f64; 2], f64, f64) {
    let actor = quarter_actor::<f64>();
    let logp_old = [0.75f64.ln() - r.ln()];
    let mb = MiniBatch { n: 1, obs: &[0.0; 4], act: &[1.0], logp_old: &logp_old, adv: &[a], ret: &[0.0] };
    let mut ws = Workspace::new(&actor, 1);
    let (mut d_out, mut grad) = ([0.0; 2], vec![0.0; actor.n_params()]);
    let st = actor_loss_grad(&actor, &HEAD, &mut ws, &mb, clip, 0.0, true, &mut d_out, &mut grad, &mut []);
    // The layout is [Wᵀ (4×2), b (2)]; with zero inputs the weight gradient is zero.
    assert!(grad[..8].iter().all(|&g| g == 0.0));
    (st.policy_loss, [grad[8], grad[9]], st.clip_frac, st.approx_kl)
}

/// The clipped surrogate `max(−A·r, −A·clip(r, 0.8, 1.2))` per branch: above 1 + ε with A > 0
/// and below 1 − ε with A < 0 the clipped value wins and the gradient is zero; the other way
/// round, and inside the range, the unclipped one wins with gradient −A·r·∂log π. Without the
/// clip every case is −A·r. The ratio is new over old: r = 1.1 gives −1.1, not −1/1.1.
#[test]
fn clipped_surrogate_branches_and_ratio_direction_by_hand() {
    // (r, A, clipped loss, clipped ∂/∂logit₀, counted as clipped)
    let cases = [
        (1.1, 1.0, -1.1, 0.275, 0.0),  // inside: −A·r, gradient −A·r·(−¼)
        (0.9, -1.0, 0.9, -0.225, 0.0), // inside, negative advantage
        (1.5, 1.0, -1.2, 0.0, 1.0),    // above 1 + ε, A > 0: clipped wins, flat
        (0.5, -1.0, 0.8, 0.0, 1.0),    // below 1 − ε, A < 0: clipped wins, flat
        (1.5, -1.0, 1.5, -0.375, 1.0), // above 1 + ε, A < 0: unclipped is larger
        (0.5, 1.0, -0.5, 0.125, 1.0),  // below 1 − ε, A > 0: unclipped is larger
    ];
    for &(r, a, want_loss, want_g0, want_frac) in &cases {
        let (loss, g, frac, kl) = one_sample(r, a, Some(0.2));
        let tag = format!("r = {r}, A = {a}");
        assert!(close(loss, want_loss, 1e-12), "{tag}: loss {loss} vs {want_loss}");
        assert!(close(g[0], want_g0, 1e-12) && close(g[1], -want_g0, 1e-12), "{tag}: gradient {g:?}");
        assert_eq!(frac, want_frac, "{tag}: clip fraction");
        assert!(close(kl, (r - 1.0) - r.ln(), 1e-12), "{tag}: approx KL {kl}");
        // Without the clip: −A·r and its gradient, never counted as clipped.
        let (loss, g, frac, _) = one_sample(r, a, None);
        assert!(close(loss, -a * r, 1e-12), "{tag}, no clip: loss {loss}");
        assert!(close(g[0], 0.25 * a * r, 1e-12), "{tag}, no clip: gradient {g:?}");
        assert_eq!(frac, 0.0);
    }
    // All six in one minibatch: the mean loss and gradient, 4 of 6 clipped, and the entropy
    // −(¼ ln ¼ + ¾ ln ¾) entering the total with its coefficient.
    let actor = quarter_actor::<f64>();
    let logp_old: Vec<f64> = cases.iter().map(|c| 0.75f64.ln() - c.0.ln()).collect();
    let adv: Vec<f64> = cases.iter().map(|c| c.1).collect();
    let obs = [0.0; 24];
    let mb = MiniBatch { n: 6, obs: &obs, act: &[1.0; 6], logp_old: &logp_old, adv: &adv, ret: &[0.0; 6] };
    let mut ws = Workspace::new(&actor, 6);
    let (mut d_out, mut grad) = ([0.0; 12], vec![0.0; actor.n_params()]);
    let st =
        actor_loss_grad(&actor, &HEAD, &mut ws, &mb, Some(0.2), 0.1, true, &mut d_out, &mut grad, &mut []);
    let mean = |f: fn(&(f64, f64, f64, f64, f64)) -> f64| cases.iter().map(f).sum::<f64>() / 6.0;
    let entropy = -(0.25 * 0.25f64.ln() + 0.75 * 0.75f64.ln());
    assert!(close(st.policy_loss, mean(|c| c.2), 1e-12), "{st:?}");
    assert!(close(st.clip_frac, 4.0 / 6.0, 1e-15) && close(st.entropy, entropy, 1e-12), "{st:?}");
    assert!(close(st.total, st.policy_loss - 0.1 * entropy, 1e-12), "{st:?}");
    // ∂H/∂l₀ = −p₀(ln p₀ + H); the bonus enters as −0.1·H.
    let dh0 = -0.25 * (0.25f64.ln() + entropy);
    assert!(close(grad[8], mean(|c| c.3) - 0.1 * dh0, 1e-12), "{} vs {}", grad[8], mean(|c| c.3) - 0.1 * dh0);
}

/// Standardisation as `torch.std` does it: unbiased (n − 1), +1e−8 on the deviation.
#[test]
fn normalise_is_unbiased_standardisation() {
    let mut x = [1.0f32, 2.0, 3.0, 4.0];
    normalise(&mut x);
    // mean 2.5, variance (2.25 + 0.25 + 0.25 + 2.25)/3 = 5/3
    let sd = (5.0f64 / 3.0).sqrt() + 1e-8;
    for (got, d) in x.iter().zip([-1.5, -0.5, 0.5, 1.5]) {
        assert!(close(*got as f64, d / sd, 1e-7), "{x:?}");
    }
}

/// A batch of four transitions, all action 1 at ratio 1 (lr 0, so nothing moves), with a critic
/// already exact (V = R = 0): the update's mean policy loss and pre-clip gradient norm.
fn update_stats(adv: &[f32; 4], minibatches: usize, adv_norm: bool) -> (f64, f64) {
    let (mut actor, mut critic) = (quarter_actor::<f32>(), constant_net::<f32>(&[0.0]));
    let mut head = HEAD;
    let mut buf = Buffer::new(1, 4, 4, 1);
    buf.act.fill(1.0);
    let logp = PolicyHead::<f32>::log_prob(&head, actor.bias(0), &[1.0]);
    buf.logp.fill(logp);
    let mut learner = Learner::new(&actor, &critic, &head, 4, 4 / minibatches, 1e-5);
    let set = UpdateSettings {
        epochs: 1,
        minibatches,
        clip: Some(0.2),
        adv_norm,
        ent_coef: 0.0,
        vf_coef: 0.5,
        max_grad_norm: 0.5,
        lr: 0.0,
    };
    let mut rng = stream(0, Stream::Minibatch);
    let st = learner.update(&mut actor, &mut critic, &mut head, &buf, adv, &[0.0; 4], &set, &mut rng);
    (st.policy_loss, st.grad_norm)
}

/// Advantages are standardised within each minibatch, after the split. Two distinct values
/// standardise to ±1/√2 whichever two they are, so with minibatches of two and every action the
/// same, each minibatch's surrogate and gradient are exactly zero — whatever the shuffle. Over
/// the whole batch (the wrong axis) the pairs of [1, 2, 3, 10] would not cancel, and raw
/// advantages give −mean(A) = −4 and ‖∂‖ = 4·‖(−¼, ¼)‖ = √2 for any pairing.
#[test]
fn advantages_are_normalised_per_minibatch_and_raw_when_switched_off() {
    let adv = [1.0, 2.0, 3.0, 10.0];
    let (loss, norm) = update_stats(&adv, 2, true);
    assert!(loss.abs() < 1e-7 && norm < 1e-7, "normalised per minibatch: loss {loss}, ‖g‖ {norm}");
    // Whole-batch standardisation, done here beforehand, leaves non-cancelling pairs.
    let mut whole = adv;
    normalise(&mut whole);
    let (_, norm_whole) = update_stats(&whole, 2, false);
    assert!(norm_whole > 0.05, "whole-batch standardised pairs cancel? ‖g‖ {norm_whole}");
    for minibatches in [1, 2] {
        let (loss, norm) = update_stats(&adv, minibatches, false);
        let tag = format!("raw advantages, {minibatches} minibatch(es)");
        assert!(close(loss, -4.0, 1e-6) && close(norm, 2f64.sqrt(), 1e-6), "{tag}: loss {loss}, ‖g‖ {norm}");
    }
    // One minibatch of all four, standardised: Σ Â = 0, so zero again.
    let (loss, norm) = update_stats(&adv, 1, true);
    assert!(loss.abs() < 1e-7 && norm < 1e-6, "one minibatch: loss {loss}, ‖g‖ {norm}");
}

/// Adam's first three steps by hand (β = 0.9, 0.999): gradients 1, −1, 2 from p = 1 with lr 0.1.
/// Step 1: m̂ = g, v̂ = g², a move of lr. Step 2: m = 0.09 − 0.1 = −0.01, m̂ = −0.01/0.19;
/// v = 0.000999 + 0.001 = 0.001999 = 1 − 0.999², so v̂ = 1. Step 3: m = 0.191, m̂ = 0.191/0.271;
/// v = 0.005997001, v̂ = 0.005997001/0.002997001. Without bias correction step 1 alone would
/// move by 0.1·0.1/√0.001 ≈ 0.316.
#[test]
fn adam_bias_correction_over_the_first_steps() {
    let eps = 1e-8;
    let mut want = [1.0f64];
    let mut moves = Vec::new();
    for (m_hat, v_hat) in [(1.0, 1.0), (-0.01 / 0.19, 1.0), (0.191 / 0.271, 0.005997001 / 0.002997001f64)] {
        let d = 0.1 * m_hat / (v_hat.sqrt() + eps);
        want[0] -= d;
        moves.push(want[0]);
    }
    let grads = [1.0, -1.0, 2.0];
    let mut p64 = [1.0f64, 5.0];
    let mut a64 = Adam::<f64>::new(2, eps);
    let mut p32 = [1.0f32, 5.0];
    let mut a32 = Adam::<f32>::new(2, eps);
    for (k, &g) in grads.iter().enumerate() {
        a64.step(&mut p64, &[g, 0.0], 0.1);
        a32.step(&mut p32, &[g as f32, 0.0], 0.1);
        assert!(close(p64[0], moves[k], 1e-12), "f64 step {}: {} vs {}", k + 1, p64[0], moves[k]);
        assert!(close(p32[0] as f64, moves[k], 1e-6), "f32 step {}: {} vs {}", k + 1, p32[0], moves[k]);
        // a parameter whose gradient is always zero never moves
        assert_eq!((p64[1], p32[1]), (5.0, 5.0));
    }
}

/// The anneal, CleanRL's: update k of K (0-based) runs at lr·(1 − k/K), so the first update at
/// the full rate and the last at lr/K (never 0), through `train` as well as the function.
#[test]
fn learning_rate_anneal_first_and_last_update() {
    assert_eq!(linear_anneal(2e-3, 0, 4), 2e-3);
    assert!(close(linear_anneal(2e-3, 3, 4), 5e-4, 1e-18));
    let cfg = Config { budget: 4 * 1024, eval_episodes: 1, ..Config::default() };
    let r = ppo::train(&cfg, 1).unwrap();
    let lrs: Vec<f64> = r.metrics.iter().map(|m| m.learning_rate).collect();
    assert_eq!(lrs.len(), 4);
    for (got, want) in lrs.iter().zip([2e-3, 1.5e-3, 1e-3, 5e-4]) {
        assert!(close(*got, want, 1e-18), "{lrs:?}");
    }
    let flat = ppo::train(&Config { anneal_lr: false, ..cfg }, 1).unwrap();
    assert!(flat.metrics.iter().all(|m| m.learning_rate == 2e-3));
}

/// One environment stepped for 7 steps by a uniform policy under a critic that says V = 2
/// everywhere: rewards, done flags and finished episodes.
fn rollout(init: [f64; 4], max_steps: u32, bootstrap: bool) -> (Buffer, u64) {
    rollout_with(init, max_steps, bootstrap, ppo::Ablations::default())
}

fn rollout_with(init: [f64; 4], max_steps: u32, bootstrap: bool, ablations: ppo::Ablations) -> (Buffer, u64) {
    let cfg = Config {
        ablations,
        num_envs: 1,
        init: InitDist::Fixed(init),
        integrator: Integrator::Explicit,
        max_episode_steps: max_steps,
        gamma: 0.9,
        truncation_bootstrap: bootstrap,
        ..Config::default()
    };
    let mut policy = ppo::Policy::init(&cfg, 0);
    policy.actor = constant_net::<f32>(&[0.0, 0.0]);
    policy.critic = constant_net::<f32>(&[2.0]);
    let mut episodes = ppo::episodes::CartPoleV1;
    let mut c = Collector::new(&cfg, 0, &policy, &mut episodes, &|rng| cfg.env(rng));
    let engine_set = ppo::engine::EngineSet::new(cfg.engine).unwrap();
    let mut engines = engine_set.make(1).unwrap();
    let mut buf = Buffer::new(1, 7, 4, 1);
    let mut log = EpisodeLog::new(100, 475.0);
    c.collect(&policy, &mut buf, &mut log, &mut engines, &mut episodes).unwrap();
    (buf, log.episodes)
}

/// A step cut by the clock (3 steps from the upright origin: too short to fall) gets γ·V(s_final)
/// = 0.9·2 added to its reward and ends the GAE recursion; a step that falls does not get it.
/// Then GAE(γ 0.9, λ 0.5) on that rollout by hand: δ = 1 + 0.9·2 − 2 = 0.8 on every step (the
/// truncated ones 2.8 − 2), so Â = 0.8, 0.8 + 0.45·0.8 = 1.16, 0.8 + 0.45·1.16 = 1.322 counting
/// back from each cut.
#[test]
fn truncation_bootstrap_and_gae_on_a_rollout_by_hand() {
    let (buf, episodes) = rollout([0.0; 4], 3, true);
    assert_eq!(episodes, 2);
    assert_eq!(buf.done, [false, false, true, false, false, true, false]);
    let r = (1.0 + 0.9 * 2.0f64) as f32; // added in f64, stored as f32
    assert_eq!(buf.rew, [1.0, 1.0, r, 1.0, 1.0, r, 1.0]);
    assert!(buf.val.iter().chain(&buf.last_val).all(|&v| v == 2.0));
    let (mut adv, mut ret) = ([0.0f32; 7], [0.0f32; 7]);
    gae::compute(&buf, 0.9, 0.5, &mut adv, &mut ret);
    for (t, want) in [1.322, 1.16, 0.8, 1.322, 1.16, 0.8, 0.8].into_iter().enumerate() {
        assert!(
            close(adv[t] as f64, want, 1e-6) && close(ret[t] as f64, want + 2.0, 1e-6),
            "t = {t}: {adv:?}"
        );
    }
    // Without the bootstrap (the bug the switch exists to show) the cut steps earn only 1.
    let (plain, _) = rollout([0.0; 4], 3, false);
    assert_eq!(plain.rew, [1.0; 7]);
    // Falling (θ = 0.2 rad, θ̇ = 2 rad/s: past 12° after one step) is terminal, never bootstrapped.
    let (fell, episodes) = rollout([0.0, 0.0, 0.2, 2.0], 500, true);
    assert_eq!(episodes, 7);
    assert_eq!(fell.done, [true; 7]);
    assert_eq!(fell.rew, [1.0; 7]);
}

/// The `no_bootstrap` ablation is exactly `truncation_bootstrap = false`: on the by-hand rollout
/// above the cut steps earn 1 instead of 1 + 0.9·2, the fall is untouched; and it is left out of
/// a configuration's serialised form when off, so files written before it are unchanged.
#[test]
fn no_bootstrap_ablation_switches_the_truncation_bootstrap_off() {
    let on = ppo::Ablations { no_bootstrap: true, ..Default::default() };
    let (cut, episodes) = rollout_with([0.0; 4], 3, true, on);
    assert_eq!(episodes, 2);
    assert_eq!(cut.done, [false, false, true, false, false, true, false]);
    assert_eq!(cut.rew, [1.0; 7]);
    let (with, _) = rollout([0.0; 4], 3, true);
    assert_ne!(with.rew, cut.rew);
    let plain = serde_json::to_string(&Config::default()).unwrap();
    assert!(!plain.contains("no_bootstrap"), "{plain}");
    let cfg = Config { ablations: on, ..Config::default() };
    let text = serde_json::to_string(&cfg).unwrap();
    assert!(text.contains("\"no_bootstrap\":true"));
    let back: Config = serde_json::from_str(&text).unwrap();
    assert!(back.ablations.no_bootstrap && !back.bootstraps_truncation() && cfg.truncation_bootstrap);
}

/// GAE on a two-environment buffer (indexed [t·2 + k]) by hand, γ 0.9, λ 0.5. Environment 0:
/// r (1, 2, 3), V (0.5, 1, 1.5), an episode end at t = 1, V(last) = 2: Â₂ = 3 + 1.8 − 1.5 = 3.3,
/// Â₁ = 2 − 1 = 1 (cut), Â₀ = 1 + 0.9 − 0.5 + 0.45·1 = 1.85. Environment 1: r (0, 1, 0), V = 1,
/// no end, V(last) = 0: Â₂ = −1, Â₁ = 0.9 − 0.45 = 0.45, Â₀ = −0.1 + 0.45·0.45 = 0.1025.
#[test]
fn gae_on_two_interleaved_environments_by_hand() {
    let mut b = Buffer::new(2, 3, 4, 1);
    b.rew.copy_from_slice(&[1.0, 0.0, 2.0, 1.0, 3.0, 0.0]);
    b.val.copy_from_slice(&[0.5, 1.0, 1.0, 1.0, 1.5, 1.0]);
    b.done.copy_from_slice(&[false, false, true, false, false, false]);
    b.last_val.copy_from_slice(&[2.0, 0.0]);
    let (mut adv, mut ret) = ([0.0f32; 6], [0.0f32; 6]);
    gae::compute(&b, 0.9, 0.5, &mut adv, &mut ret);
    let want = [1.85, 0.1025, 1.0, 0.45, 3.3, -1.0];
    for i in 0..6 {
        assert!(close(adv[i] as f64, want[i], 1e-6), "{adv:?}");
        assert!(close(ret[i] as f64, want[i] + b.val[i] as f64, 1e-6), "{ret:?}");
    }
}

fn small(cfg: Config) -> Config {
    Config { budget: 2 * 1024, eval_episodes: 1, ..cfg }
}

fn params(r: &ppo::RunResult) -> Vec<f32> {
    let p = r.policy.as_ref().unwrap();
    p.actor.params().iter().chain(p.critic.params()).copied().collect()
}

/// `no_clip`: the same first batch (same seed, same rollout) gives a different update, and the
/// clip fraction is 0 on every update while the clipped run's first update does clip.
#[test]
fn no_clip_changes_the_update_and_never_clips() {
    let (clipped, free) = (
        ppo::train(&small(Config::default()), 2).unwrap(),
        ppo::train(
            &small(Config {
                ablations: ppo::Ablations { no_clip: true, ..Default::default() },
                ..Config::default()
            }),
            2,
        )
        .unwrap(),
    );
    let (c0, f0) = (&clipped.metrics[0], &free.metrics[0]);
    assert_eq!((c0.episodes, c0.mean_return), (f0.episodes, f0.mean_return), "the first rollout differs");
    assert!(c0.clip_frac > 0.0, "the clipped run's first update did not clip: {c0:?}");
    assert!(free.metrics.iter().all(|m| m.clip_frac == 0.0));
    assert_ne!(c0.approx_kl, f0.approx_kl);
    assert_ne!(params(&clipped), params(&free));
}

/// `no_multi_epoch`: one epoch of one minibatch, so every update's only gradient step is taken
/// at ratio 1 — approx KL 0 (to rounding), clip fraction exactly 0, the surrogate −mean(Â) = 0 to rounding
/// (standardised over that one minibatch) — where ten epochs of four move the ratio at once.
#[test]
fn no_multi_epoch_runs_one_epoch_of_one_minibatch() {
    let one = Config {
        ablations: ppo::Ablations { no_multi_epoch: true, ..Default::default() },
        ..Config::default()
    };
    assert_eq!(one.schedule(), (1, 1));
    let r = ppo::train(&small(one), 4).unwrap();
    for m in &r.metrics {
        assert!(m.approx_kl.abs() < 1e-9 && m.clip_frac == 0.0 && m.policy_loss.abs() < 1e-6, "{m:?}");
    }
    let multi = ppo::train(&small(Config::default()), 4).unwrap();
    assert!(multi.metrics[0].approx_kl > 1e-6, "{:?}", multi.metrics[0]);
}

/// `no_gae` is GAE with λ = 1: bit for bit the run with `gae_lambda = 1`.
#[test]
fn no_gae_equals_lambda_one() {
    let a = ppo::train(
        &small(Config {
            ablations: ppo::Ablations { no_gae: true, ..Default::default() },
            ..Config::default()
        }),
        5,
    )
    .unwrap();
    let b = ppo::train(&small(Config { gae_lambda: 1.0, ..Config::default() }), 5).unwrap();
    let c = ppo::train(&small(Config::default()), 5).unwrap();
    assert_eq!(params(&a), params(&b));
    // every metric but steps/s, the one wall-clock column
    let log = |r: &ppo::RunResult| {
        let mut m = r.metrics.clone();
        m.iter_mut().for_each(|u| u.steps_per_s = 0.0);
        serde_json::to_string(&m).unwrap()
    };
    assert_eq!(log(&a), log(&b));
    assert_ne!(params(&a), params(&c), "λ = 0.95 and λ = 1 should differ");
}

/// `no_adv_norm` feeds raw advantages: with one minibatch at ratio 1 the surrogate is −mean(A),
/// which is far from 0 at the start (returns of ~20 against a critic near 0), where the
/// standardised run's is 0 to rounding.
#[test]
fn no_adv_norm_uses_raw_advantages() {
    let one = Config {
        ablations: ppo::Ablations { no_multi_epoch: true, ..Default::default() },
        ..Config::default()
    };
    let raw = ppo::train(
        &small(Config { ablations: ppo::Ablations { no_adv_norm: true, ..one.ablations }, ..one.clone() }),
        6,
    )
    .unwrap();
    let std = ppo::train(&small(one), 6).unwrap();
    let (r0, s0) = (&raw.metrics[0], &std.metrics[0]);
    assert!(s0.policy_loss.abs() < 1e-6, "{s0:?}");
    assert!(r0.policy_loss < -1.0, "raw advantages should give −mean(A) ≪ 0: {r0:?}");
}
