//! The PPO update: for each epoch a fresh shuffle (from `Stream::Minibatch`), for each
//! minibatch the clipped-surrogate-plus-entropy loss on the actor and ½·MSE on the critic,
//! gradients by the hand-written backward passes, one joint gradient-norm clip over actor,
//! head and critic (as CleanRL clips its single module), then Adam. The two loss functions are
//! generic over the scalar so the gradient check runs this exact code in f64.

use super::config::Config;
use super::head::PolicyHead;
use super::rollout::Buffer;
pub use super::surrogate::{ActorStats, MiniBatch, SurrogateGrads, SurrogateInputs};
use crate::nn::adam::global_norm_scale;
use crate::nn::{aligned_zeros, Adam, Aligned, Mlp, Real, Workspace};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Actor loss `mean(max(−A·r, −A·clip(r, 1±ε))) − c_e·mean(H)` (no max/clip when `clip` is
/// None) and its gradient: network parameters into `grad`, head parameters into `head_grad`.
/// The entropy is computed where `ent_coef` is non-zero or `measure_entropy` asks for it (the
/// metrics); otherwise a head may skip it and [`ActorStats::entropy`] is NaN.
#[allow(clippy::too_many_arguments)]
pub fn actor_loss_grad<T: Real>(
    actor: &Mlp<T>,
    head: &dyn PolicyHead<T>,
    ws: &mut Workspace<T>,
    mb: &MiniBatch<T>,
    clip: Option<f64>,
    ent_coef: f64,
    measure_entropy: bool,
    d_out: &mut [T],
    grad: &mut [T],
    head_grad: &mut [T],
) -> ActorStats {
    let n = mb.n;
    let out = actor.forward(mb.obs, n, ws);
    head_grad.iter_mut().for_each(|g| *g = T::ZERO);
    let inv_n = 1.0 / n as f64;
    let c_ent = T::from_f64(-ent_coef * inv_n);
    let entropy = ent_coef != 0.0 || measure_entropy;
    let mut s = ActorStats::default();
    let x = SurrogateInputs { out, mb, clip, c_ent, entropy };
    let mut g = SurrogateGrads { d_out, d_params: head_grad, s: &mut s };
    if !head.surrogate_batch(&x, &mut g) {
        per_sample_terms(head, &x, &mut g);
    }
    s.policy_loss *= inv_n;
    s.entropy *= inv_n;
    s.approx_kl *= inv_n;
    s.clip_frac *= inv_n;
    s.total = if ent_coef == 0.0 { s.policy_loss } else { s.policy_loss - ent_coef * s.entropy };
    actor.backward(n, d_out, ws, grad);
    s
}

/// The loss terms sample by sample through [`PolicyHead::backward_with`] (log π and its
/// coefficient in f64): ∂loss/∂out into `d_out`, head gradients into `head_grad`, per-sample sums
/// into `s`. What every head without a batch kernel runs, and the reference for those kernels.
fn per_sample_terms<T: Real>(
    head: &dyn PolicyHead<T>,
    x: &SurrogateInputs<'_, T>,
    g: &mut SurrogateGrads<'_, T>,
) {
    let SurrogateInputs { out, mb, clip, c_ent, entropy } = *x;
    let SurrogateGrads { d_out, d_params: head_grad, s } = g;
    let (n_out, ad) = (head.n_outputs(), head.action_dim());
    let inv_n = 1.0 / mb.n as f64;
    for i in 0..mb.n {
        let o = &out[i * n_out..(i + 1) * n_out];
        let a = &mb.act[i * ad..(i + 1) * ad];
        let (logp_old, adv) = (mb.logp_old[i].to_f64(), mb.adv[i].to_f64());
        // log π comes from the head's backward pass, which needs the coefficient it implies.
        let mut c_logp = |logp: T| T::from_f64(surrogate(logp.to_f64(), logp_old, adv, clip, s) * inv_n);
        let d = &mut d_out[i * n_out..(i + 1) * n_out];
        let (_, h) = head.backward_with(o, a, &mut c_logp, c_ent, entropy, d, head_grad);
        s.entropy += h.to_f64();
    }
}

/// One sample's clipped surrogate: adds its loss, KL estimate and clip indicator to `s` and
/// returns ∂(sample loss)/∂log π = ∂loss/∂ratio · ratio.
fn surrogate(logp: f64, logp_old: f64, adv: f64, clip: Option<f64>, s: &mut ActorStats) -> f64 {
    let log_ratio = logp - logp_old;
    let ratio = log_ratio.exp();
    let unclipped = -adv * ratio;
    // ∂(sample loss)/∂ratio; zero where the clipped branch wins (it is flat in the ratio).
    let (loss_i, dl_dratio) = match clip {
        None => (unclipped, -adv),
        Some(eps) => {
            let clipped = -adv * ratio.clamp(1.0 - eps, 1.0 + eps);
            if (ratio - 1.0).abs() > eps {
                s.clip_frac += 1.0;
            }
            if unclipped >= clipped {
                (unclipped, -adv)
            } else {
                (clipped, 0.0)
            }
        }
    };
    s.policy_loss += loss_i;
    s.approx_kl += (ratio - 1.0) - log_ratio;
    dl_dratio * ratio
}

/// Critic loss `vf_coef · ½·mean((V − R)²)` and its gradient into `grad`; returns the
/// unweighted ½·MSE (CleanRL's `v_loss` without value clipping).
#[allow(clippy::too_many_arguments)]
pub fn critic_loss_grad<T: Real>(
    critic: &Mlp<T>,
    ws: &mut Workspace<T>,
    obs: &[T],
    ret: &[T],
    n: usize,
    vf_coef: f64,
    d_out: &mut [T],
    grad: &mut [T],
) -> f64 {
    let v = critic.forward(obs, n, ws);
    let mut loss = 0.0;
    let scale = T::from_f64(vf_coef / n as f64);
    for i in 0..n {
        let e = v[i] - ret[i];
        loss += e.to_f64() * e.to_f64();
        d_out[i] = scale * e;
    }
    critic.backward(n, d_out, ws, grad);
    0.5 * loss / n as f64
}

/// Settings of one update.
#[derive(Clone, Copy, Debug)]
pub struct UpdateSettings {
    pub epochs: usize,
    pub minibatches: usize,
    pub clip: Option<f64>,
    pub adv_norm: bool,
    pub ent_coef: f64,
    pub vf_coef: f64,
    pub max_grad_norm: f64,
    pub lr: f64,
}

impl UpdateSettings {
    /// What `config` (its ablation switches applied) means for an update at learning rate `lr`.
    pub fn new(config: &Config, lr: f64) -> Self {
        let (epochs, minibatches) = config.schedule();
        UpdateSettings {
            epochs,
            minibatches,
            clip: (!config.ablations.no_clip).then_some(config.clip_eps),
            adv_norm: !config.ablations.no_adv_norm,
            ent_coef: config.ent_coef,
            vf_coef: config.vf_coef,
            max_grad_norm: config.max_grad_norm,
            lr,
        }
    }
}

/// Averages over an update's minibatches.
#[derive(Clone, Copy, Debug, Default)]
pub struct UpdateStats {
    pub policy_loss: f64,
    pub value_loss: f64,
    /// With a non-zero entropy coefficient the mean over the minibatches (the entropy the loss
    /// saw); with a zero one, measured once per update: the mean over the first minibatch,
    /// before the update's first step (the squashed head's quadrature is not free).
    pub entropy: f64,
    pub approx_kl: f64,
    pub clip_frac: f64,
    pub grad_norm: f64,
}

/// Optimiser state and every buffer the update needs, allocated once per run.
pub struct Learner {
    actor_ws: Workspace<f32>,
    critic_ws: Workspace<f32>,
    actor_grad: Aligned<f32>,
    critic_grad: Aligned<f32>,
    head_grad: Vec<f32>,
    actor_adam: Adam<f32>,
    critic_adam: Adam<f32>,
    head_adam: Adam<f32>,
    perm: Vec<usize>,
    mb_obs: Aligned<f32>,
    mb_act: Vec<f32>,
    mb_logp: Vec<f32>,
    mb_adv: Vec<f32>,
    mb_ret: Vec<f32>,
    d_actor: Aligned<f32>,
    d_critic: Aligned<f32>,
}

impl Learner {
    pub fn new(
        actor: &Mlp<f32>,
        critic: &Mlp<f32>,
        head: &dyn PolicyHead<f32>,
        batch: usize,
        mb: usize,
        adam_eps: f64,
    ) -> Self {
        let ad = head.action_dim();
        Learner {
            actor_ws: Workspace::new(actor, mb),
            critic_ws: Workspace::new(critic, mb),
            actor_grad: aligned_zeros(actor.n_params()),
            critic_grad: aligned_zeros(critic.n_params()),
            head_grad: vec![0.0; head.params().len()],
            actor_adam: Adam::new(actor.n_params(), adam_eps),
            critic_adam: Adam::new(critic.n_params(), adam_eps),
            head_adam: Adam::new(head.params().len(), adam_eps),
            perm: (0..batch).collect(),
            mb_obs: aligned_zeros(mb * actor.sizes()[0]),
            mb_act: vec![0.0; mb * ad],
            mb_logp: vec![0.0; mb],
            mb_adv: vec![0.0; mb],
            mb_ret: vec![0.0; mb],
            d_actor: aligned_zeros(mb * head.n_outputs()),
            d_critic: aligned_zeros(mb),
        }
    }

    /// Fisher–Yates from the minibatch stream; the permutation restarts from identity each epoch
    /// so it depends only on the draws.
    fn shuffle(&mut self, batch: usize, rng: &mut ChaCha8Rng) {
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        for i in (1..batch).rev() {
            let j = rng.random_range(0..=i);
            self.perm.swap(i, j);
        }
    }

    /// Copy the samples at positions `at` of the permutation into the minibatch buffers.
    fn gather(&mut self, buf: &Buffer, adv: &[f32], ret: &[f32], at: std::ops::Range<usize>, ad: usize) {
        for (r, &i) in self.perm[at].iter().enumerate() {
            // Element and single-float copies inline; a slice copy of run-time length was a
            // `memmove` call per sample.
            let d = buf.obs_dim;
            for (to, from) in self.mb_obs[r * d..][..d].iter_mut().zip(&buf.obs[i * d..][..d]) {
                *to = *from;
            }
            if ad == 1 {
                self.mb_act[r] = buf.act[i];
            } else {
                self.mb_act[r * ad..(r + 1) * ad].copy_from_slice(&buf.act[i * ad..(i + 1) * ad]);
            }
            self.mb_logp[r] = buf.logp[i];
            self.mb_adv[r] = adv[i];
            self.mb_ret[r] = ret[i];
        }
    }

    /// One PPO update on `buf` with advantages `adv` and returns `ret`.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        actor: &mut Mlp<f32>,
        critic: &mut Mlp<f32>,
        head: &mut dyn PolicyHead<f32>,
        buf: &Buffer,
        adv: &[f32],
        ret: &[f32],
        set: &UpdateSettings,
        rng: &mut ChaCha8Rng,
    ) -> UpdateStats {
        let batch = buf.len();
        let mb = batch / set.minibatches;
        let ad = head.action_dim();
        let mut st = UpdateStats::default();
        let mut first_entropy = f64::NAN;
        for epoch in 0..set.epochs {
            self.shuffle(batch, rng);
            for m in 0..set.minibatches {
                let first = epoch == 0 && m == 0;
                self.gather(buf, adv, ret, m * mb..(m + 1) * mb, ad);
                if set.adv_norm {
                    normalise(&mut self.mb_adv[..mb]);
                }
                let batch_view = MiniBatch {
                    n: mb,
                    obs: &self.mb_obs[..mb * buf.obs_dim],
                    act: &self.mb_act[..mb * ad],
                    logp_old: &self.mb_logp[..mb],
                    adv: &self.mb_adv[..mb],
                    ret: &self.mb_ret[..mb],
                };
                let a = actor_loss_grad(
                    actor,
                    &*head,
                    &mut self.actor_ws,
                    &batch_view,
                    set.clip,
                    set.ent_coef,
                    first,
                    &mut self.d_actor,
                    &mut self.actor_grad,
                    &mut self.head_grad,
                );
                let v = critic_loss_grad(
                    critic,
                    &mut self.critic_ws,
                    batch_view.obs,
                    batch_view.ret,
                    mb,
                    set.vf_coef,
                    &mut self.d_critic,
                    &mut self.critic_grad,
                );
                // The clip's scaling happens inside Adam's pass (the same bits as scaling first).
                let grads = [&self.actor_grad[..], &self.head_grad[..], &self.critic_grad[..]];
                let (norm, scale) = global_norm_scale(grads, set.max_grad_norm);
                let scale = scale.unwrap_or(1.0);
                self.actor_adam.step_scaled(actor.params_mut(), &self.actor_grad, scale, set.lr);
                self.critic_adam.step_scaled(critic.params_mut(), &self.critic_grad, scale, set.lr);
                if !self.head_grad.is_empty() {
                    self.head_adam.step_scaled(head.params_mut(), &self.head_grad, scale, set.lr);
                }
                st.policy_loss += a.policy_loss;
                st.entropy += if set.ent_coef != 0.0 { a.entropy } else { 0.0 };
                if first {
                    first_entropy = a.entropy;
                }
                st.approx_kl += a.approx_kl;
                st.clip_frac += a.clip_frac;
                st.value_loss += v;
                st.grad_norm += norm;
            }
        }
        let k = (set.epochs * set.minibatches) as f64;
        st.policy_loss /= k;
        st.value_loss /= k;
        st.entropy = if set.ent_coef != 0.0 { st.entropy / k } else { first_entropy };
        st.approx_kl /= k;
        st.clip_frac /= k;
        st.grad_norm /= k;
        st
    }
}

/// Standardise in place: zero mean, unit (unbiased, as `torch.std`) deviation, +1e−8.
pub fn normalise(x: &mut [f32]) {
    let n = x.len() as f64;
    let mean = x.iter().map(|&v| v as f64).sum::<f64>() / n;
    let var = x.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    let inv = 1.0 / (var.sqrt() + 1e-8);
    for v in x.iter_mut() {
        *v = ((*v as f64 - mean) * inv) as f32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::init::orthogonal_mlp;
    use crate::ppo::head::Categorical;
    use polebench_core::rng::{stream, Stream};

    /// Central differences for every parameter, compared with the analytic gradient. Returns
    /// (max relative error over components with |g| ≥ 1e−3·max|g|, max |analytic − FD| / max|g|):
    /// FD rounding noise is ~1e−10 absolute here, so components far below the gradient's scale
    /// are judged by the second, scale-relative figure.
    fn compare_fd(analytic: &[f64], params: &mut [f64], mut loss: impl FnMut(&[f64]) -> f64) -> (f64, f64) {
        let gmax = analytic.iter().fold(0.0f64, |m, g| m.max(g.abs()));
        let (mut rel, mut scaled) = (0.0f64, 0.0f64);
        for i in 0..params.len() {
            let h = 1e-5;
            let p0 = params[i];
            params[i] = p0 + h;
            let up = loss(params);
            params[i] = p0 - h;
            let dn = loss(params);
            params[i] = p0;
            let fd = (up - dn) / (2.0 * h);
            let err = (fd - analytic[i]).abs();
            scaled = scaled.max(err / gmax);
            if analytic[i].abs() >= 1e-3 * gmax {
                rel = rel.max(err / analytic[i].abs());
            }
        }
        (rel, scaled)
    }

    /// The real actor and critic losses, in f64, on a 4-64-64 network with state-like inputs,
    /// old log-probabilities perturbed so that some ratios fall outside the clip range.
    #[test]
    fn gradient_check_actor_and_critic_losses_f64() {
        let mut rng = stream(11, Stream::Checks(43));
        let n = 24;
        // Larger output gain than training's 0.01 so the logits, ratios and entropy gradient
        // are far from trivially small.
        let mut actor: Mlp<f64> = orthogonal_mlp(&[4, 64, 64, 2], 2f64.sqrt(), 1.0, &mut rng);
        let mut critic: Mlp<f64> = orthogonal_mlp(&[4, 64, 64, 1], 2f64.sqrt(), 1.0, &mut rng);
        for (i, p) in actor.params_mut().iter_mut().chain(critic.params_mut().iter_mut()).enumerate() {
            *p += 0.003 * (((i * 7919) % 13) as f64 - 6.0);
        }
        let head = Categorical { n: 2 };
        let obs: Vec<f64> = (0..n * 4).map(|_| rng.random_range(-0.5..0.5)).collect();
        let act: Vec<f64> = (0..n).map(|_| rng.random_range(0..2) as f64).collect();
        let adv: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let ret: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..50.0)).collect();
        let mut ws = Workspace::new(&actor, n);
        let out = actor.forward(&obs, n, &mut ws).to_vec();
        let logp_old: Vec<f64> = (0..n)
            .map(|i| {
                PolicyHead::<f64>::log_prob(&head, &out[2 * i..2 * i + 2], &act[i..i + 1])
                    + rng.random_range(-0.4..0.4)
            })
            .collect();
        let mut d_out = vec![0.0; n * 2];
        let mut report = Vec::new();
        for clip in [Some(0.2), None] {
            let mut grad = vec![0.0; actor.n_params()];
            let mb = MiniBatch { n, obs: &obs, act: &act, logp_old: &logp_old, adv: &adv, ret: &ret };
            let st = actor_loss_grad(
                &actor,
                &head,
                &mut ws,
                &mb,
                clip,
                0.01,
                true,
                &mut d_out,
                &mut grad,
                &mut [],
            );
            if clip.is_some() {
                assert!(st.clip_frac > 0.1 && st.clip_frac < 0.9, "clip fraction {}", st.clip_frac);
            }
            let sizes = actor.sizes().to_vec();
            let mut params = actor.params().to_vec();
            let (worst, scaled) = compare_fd(&grad, &mut params, |p| {
                let mut net = Mlp::<f64>::zeros(&sizes);
                net.params_mut().copy_from_slice(p);
                let mut ws = Workspace::new(&net, n);
                let mut d = vec![0.0; n * 2];
                let mut g = vec![0.0; net.n_params()];
                actor_loss_grad(&net, &head, &mut ws, &mb, clip, 0.01, true, &mut d, &mut g, &mut []).total
            });
            report.push(format!(
                "actor loss (clip {clip:?}, {} params): max rel err {worst:.2e}, max abs err / max|g| {scaled:.2e}",
                grad.len()
            ));
            assert!(worst < 1e-6 && scaled < 1e-7, "{}", report.last().unwrap());
        }
        let mut cws = Workspace::new(&critic, n);
        let mut grad = vec![0.0; critic.n_params()];
        let mut d = vec![0.0; n];
        critic_loss_grad(&critic, &mut cws, &obs, &ret, n, 0.5, &mut d, &mut grad);
        let sizes = critic.sizes().to_vec();
        let mut params = critic.params().to_vec();
        let (worst, scaled) = compare_fd(&grad, &mut params, |p| {
            let mut net = Mlp::<f64>::zeros(&sizes);
            net.params_mut().copy_from_slice(p);
            let mut ws = Workspace::new(&net, n);
            let mut d = vec![0.0; n];
            let mut g = vec![0.0; net.n_params()];
            0.5 * critic_loss_grad(&net, &mut ws, &obs, &ret, n, 0.5, &mut d, &mut g)
        });
        report.push(format!(
            "critic loss ({} params): max rel err {worst:.2e}, max abs err / max|g| {scaled:.2e}",
            grad.len()
        ));
        println!(
            "gradient check, analytic vs central finite differences (f64, h = 1e-5):\n  {}",
            report.join("\n  ")
        );
        assert!(worst < 1e-6 && scaled < 1e-7, "{}", report.last().unwrap());
    }

    /// The same check for the Gaussian head, clipped and tanh-squashed: the gradient in every
    /// actor parameter and in log σ (the head's own parameter), with a non-zero entropy
    /// coefficient so the entropy's gradient (closed form, and the squashed head's Gauss–Hermite
    /// term) is checked too.
    #[test]
    fn gradient_check_gaussian_head_f64() {
        use crate::ppo::head::Gaussian;
        let mut rng = stream(12, Stream::Checks(44));
        let n = 24;
        let actor: Mlp<f64> = orthogonal_mlp(&[4, 64, 64, 1], 2f64.sqrt(), 1.0, &mut rng);
        let obs: Vec<f64> = (0..n * 4).map(|_| rng.random_range(-0.5..0.5)).collect();
        let adv: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let ret = vec![0.0; n];
        let mut report = Vec::new();
        for squash in [false, true] {
            let head = Gaussian::<f64>::new(1, -0.7, squash);
            let mut ws = Workspace::new(&actor, n);
            let out = actor.forward(&obs, n, &mut ws).to_vec();
            // Draws around the means, some beyond ±1 (clipped at the plant), old log π perturbed
            // so that some ratios leave the clip range.
            let act: Vec<f64> = out.iter().map(|m| m + 0.6 * rng.random_range(-2.0..2.0)).collect();
            let logp_old: Vec<f64> = (0..n)
                .map(|i| head.log_prob(&out[i..i + 1], &act[i..i + 1]) + rng.random_range(-0.4..0.4))
                .collect();
            for clip in [Some(0.2), None] {
                let mb = MiniBatch { n, obs: &obs, act: &act, logp_old: &logp_old, adv: &adv, ret: &ret };
                let loss_grad = |net: &Mlp<f64>, h: &Gaussian<f64>, g: &mut [f64], hg: &mut [f64]| {
                    let mut ws = Workspace::new(net, n);
                    let mut d = vec![0.0; n];
                    actor_loss_grad(net, h, &mut ws, &mb, clip, 0.05, true, &mut d, g, hg)
                };
                let mut grad = vec![0.0; actor.n_params()];
                let mut hgrad = vec![0.0; 1];
                let st = loss_grad(&actor, &head, &mut grad, &mut hgrad);
                if clip.is_some() {
                    assert!(st.clip_frac > 0.1 && st.clip_frac < 0.9, "clip fraction {}", st.clip_frac);
                }
                grad.push(hgrad[0]);
                let sizes = actor.sizes().to_vec();
                let mut params = actor.params().to_vec();
                params.push(head.log_std[0]);
                let (worst, scaled) = compare_fd(&grad, &mut params, |p| {
                    let mut net = Mlp::<f64>::zeros(&sizes);
                    net.params_mut().copy_from_slice(&p[..p.len() - 1]);
                    let mut h = head.clone();
                    h.log_std[0] = p[p.len() - 1];
                    let mut g = vec![0.0; net.n_params()];
                    loss_grad(&net, &h, &mut g, &mut [0.0]).total
                });
                // log σ's own component, judged alone as well.
                let last = grad.len() - 1;
                let mut p = params.clone();
                let h = 1e-5;
                let f = |v: f64, p: &mut Vec<f64>| {
                    p[last] = v;
                    let mut net = Mlp::<f64>::zeros(&sizes);
                    net.params_mut().copy_from_slice(&p[..last]);
                    let mut hd = head.clone();
                    hd.log_std[0] = v;
                    let mut g = vec![0.0; net.n_params()];
                    loss_grad(&net, &hd, &mut g, &mut [0.0]).total
                };
                let fd = (f(head.log_std[0] + h, &mut p) - f(head.log_std[0] - h, &mut p)) / (2.0 * h);
                let rel_sigma = (fd - grad[last]).abs() / grad[last].abs();
                report.push(format!(
                    "gaussian head ({}, clip {clip:?}, {} actor params + log σ): max rel err {worst:.2e}, max abs err / max|g| {scaled:.2e}; ∂/∂log σ {:.6e} vs FD {fd:.6e} (rel {rel_sigma:.1e})",
                    if squash { "tanh-squashed" } else { "clipped" },
                    grad.len() - 1,
                    grad[last]
                ));
                assert!(worst < 1e-6 && scaled < 1e-7 && rel_sigma < 1e-7, "{}", report.last().unwrap());
                assert!(grad[last].abs() > 1e-3, "log σ gradient trivially small: {}", grad[last]);
            }
        }
        println!(
            "gradient check, analytic vs central finite differences (f64, h = 1e-5):\n  {}",
            report.join("\n  ")
        );
    }

    /// One minibatch's loss terms without the network: ∂loss/∂out, the head's gradient, the sums.
    type Terms<T> = (Vec<T>, Vec<T>, ActorStats);

    /// The inputs of one loss-terms comparison, in f32 (the f64 reference widens them).
    struct Case<'a> {
        n_out: usize,
        out: &'a [f32],
        act: &'a [f32],
        logp_old: &'a [f32],
        adv: &'a [f32],
        clip: Option<f64>,
        c_ent: f64,
        entropy: bool,
    }

    impl Case<'_> {
        fn n(&self) -> usize {
            self.adv.len()
        }

        /// The per-sample path in f64 on the same (widened) inputs.
        fn reference(&self, head: &dyn PolicyHead<f64>) -> Terms<f64> {
            let wide = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<f64>>();
            let (out, act, adv, lp) = (wide(self.out), wide(self.act), wide(self.adv), wide(self.logp_old));
            let mb = MiniBatch { n: self.n(), obs: &[], act: &act, logp_old: &lp, adv: &adv, ret: &[] };
            let (mut d, mut hg, mut s) =
                (vec![0.0; out.len()], vec![0.0; head.params().len()], ActorStats::default());
            let x = SurrogateInputs {
                out: &out,
                mb: &mb,
                clip: self.clip,
                c_ent: self.c_ent,
                entropy: self.entropy,
            };
            per_sample_terms(head, &x, &mut SurrogateGrads { d_out: &mut d, d_params: &mut hg, s: &mut s });
            (d, hg, s)
        }

        /// What training runs in f32: the head's batch kernel where it has one, else per sample.
        fn dispatched(&self, head: &dyn PolicyHead<f32>) -> Terms<f32> {
            let mb = MiniBatch {
                n: self.n(),
                obs: &[],
                act: self.act,
                logp_old: self.logp_old,
                adv: self.adv,
                ret: &[],
            };
            let (mut d, mut hg, mut s) =
                (vec![0.0; self.out.len()], vec![0.0; head.params().len()], ActorStats::default());
            let c_ent = self.c_ent as f32;
            let x = SurrogateInputs { out: self.out, mb: &mb, clip: self.clip, c_ent, entropy: self.entropy };
            let mut g = SurrogateGrads { d_out: &mut d, d_params: &mut hg, s: &mut s };
            if !head.surrogate_batch(&x, &mut g) {
                per_sample_terms(head, &x, &mut g);
            }
            (d, hg, s)
        }

        /// `got`'s largest errors against `want`: [∂out as a fraction of max|∂out|, the head's
        /// gradient relative, the loss, KL and entropy sums relative]. The clip counts must agree
        /// exactly, and an entropy is NaN (skipped) in both or in neither.
        fn deviation(&self, got: &Terms<f32>, want: &Terms<f64>) -> [f64; 3] {
            let what = format!(
                "{} outputs, {} samples, clip {:?}, entropy {}",
                self.n_out,
                self.n(),
                self.clip,
                self.entropy
            );
            let (s, w) = (&got.2, &want.2);
            assert_eq!(s.clip_frac, w.clip_frac, "{what}");
            assert_eq!(
                s.entropy.is_nan(),
                w.entropy.is_nan(),
                "{what}: entropy {} vs {}",
                s.entropy,
                w.entropy
            );
            let dmax = want.0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let err_d =
                got.0.iter().zip(&want.0).fold(0.0f64, |m, (&a, &b)| m.max((a as f64 - b).abs())) / dmax;
            let rel = |a: f64, b: f64| if b.is_nan() { 0.0 } else { (a - b).abs() / b.abs().max(1e-3) };
            let err_p = got.1.iter().zip(&want.1).fold(0.0f64, |m, (&a, &b)| m.max(rel(a as f64, b)));
            let err_s = rel(s.policy_loss, w.policy_loss)
                .max(rel(s.entropy, w.entropy))
                .max(rel(s.approx_kl, w.approx_kl));
            [err_d, err_p, err_s]
        }
    }

    /// Elementwise maximum of two error triples.
    fn worse(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0].max(b[0]), a[1].max(b[1]), a[2].max(b[2])]
    }

    #[cfg(target_arch = "x86_64")]
    fn direct_kernel_runs() -> bool {
        crate::nn::isa::avx512_detected()
    }
    #[cfg(not(target_arch = "x86_64"))]
    fn direct_kernel_runs() -> bool {
        false
    }

    /// An error triple for the report, or why there is none.
    fn shown(e: [f64; 3], ran: bool) -> String {
        if ran {
            format!("max |Δd|/max|d| {:.2e}, head gradient rel {:.2e}, sums rel {:.2e}", e[0], e[1], e[2])
        } else {
            "not run (no AVX-512F)".into()
        }
    }

    /// The categorical head's batch kernel (AVX-512, called directly wherever the CPU has it)
    /// and the dispatched f32 path (the kernel, or the per-sample loop with
    /// `POLEBENCH_NO_AVX512=1`) against the per-sample path in f64 on the same f32 logits: 2 and 5
    /// actions, a full minibatch and one with a masked tail, logits up to ±30 apart, ratios on
    /// both sides of the clip range, with and without the clip.
    #[test]
    fn categorical_batch_kernel_matches_the_f64_per_sample_path() {
        let mut rng = stream(14, Stream::Checks(46));
        let direct = direct_kernel_runs();
        let (mut worst, mut worst_direct) = ([0.0f64; 3], [0.0f64; 3]);
        for (k, n, spread) in [(2usize, 256usize, 3.0f32), (2, 37, 30.0), (5, 256, 4.0), (5, 19, 12.0)] {
            let head = Categorical { n: k };
            let out: Vec<f32> = (0..n * k).map(|_| rng.random_range(-spread..spread)).collect();
            let act: Vec<f32> = (0..n).map(|_| rng.random_range(0..k) as f32).collect();
            let adv: Vec<f32> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let logp_old: Vec<f32> = (0..n)
                .map(|i| {
                    let lp = PolicyHead::<f32>::log_prob(&head, &out[i * k..(i + 1) * k], &act[i..i + 1]);
                    lp + rng.random_range(-0.4..0.4)
                })
                .collect();
            for clip in [Some(0.2), None] {
                let case = Case {
                    n_out: k,
                    out: &out,
                    act: &act,
                    logp_old: &logp_old,
                    adv: &adv,
                    clip,
                    c_ent: -0.01 / n as f64,
                    entropy: true,
                };
                let want = case.reference(&head);
                worst = worse(worst, case.deviation(&case.dispatched(&head), &want));
                #[cfg(target_arch = "x86_64")]
                if direct {
                    use crate::ppo::categorical_avx512::{ppo_loss, Batch};
                    let b = Batch {
                        n_act: k,
                        out: &out,
                        act: &act,
                        logp_old: &logp_old,
                        adv: &adv,
                        clip: clip.map(|e| e as f32),
                        inv_n: 1.0 / n as f32,
                        c_ent: case.c_ent as f32,
                    };
                    let mut d = vec![0.0f32; n * k];
                    // SAFETY: the CPU has AVX-512F (checked above).
                    let sums = unsafe { ppo_loss(&b, &mut d) };
                    let s = ActorStats {
                        policy_loss: sums.loss,
                        entropy: sums.entropy,
                        approx_kl: sums.approx_kl,
                        clip_frac: sums.clipped,
                        total: 0.0,
                    };
                    worst_direct = worse(worst_direct, case.deviation(&(d, vec![], s), &want));
                }
            }
        }
        println!(
            "categorical loss terms vs the f64 per-sample path: dispatched f32 {}; AVX-512 kernel direct {}",
            shown(worst, true),
            shown(worst_direct, direct)
        );
        assert!(worst[0] < 3e-6 && worst[2] < 1.5e-5, "dispatched: {worst:?}");
        assert!(worst_direct[0] < 3e-6 && worst_direct[2] < 1.5e-5, "direct: {worst_direct:?}");
    }

    /// The same for the Gaussian head, clipped (with an entropy coefficient) and tanh-squashed
    /// (without one, its entropy measured and skipped): ∂loss/∂μ, ∂loss/∂log σ and the sums,
    /// means spread over ±1.5 and draws up to 3σ and (squashed) |u| up to 4 from them, two σ.
    #[test]
    fn gaussian_batch_kernel_matches_the_f64_per_sample_path() {
        use crate::ppo::head::Gaussian;
        let mut rng = stream(15, Stream::Checks(47));
        let direct = direct_kernel_runs();
        let (mut worst, mut worst_direct) = ([0.0f64; 3], [0.0f64; 3]);
        for (squash, n, log_std) in
            [(false, 256usize, -1.0f32), (false, 37, -0.3), (true, 256, -1.0), (true, 19, -0.3)]
        {
            let mut head = Gaussian::<f32>::new(1, log_std as f64, squash);
            head.log_std[0] = log_std;
            let mut head64 = Gaussian::<f64>::new(1, log_std as f64, squash);
            head64.log_std[0] = log_std as f64;
            let sigma = (log_std as f64).exp() as f32;
            let out: Vec<f32> = (0..n).map(|_| rng.random_range(-1.5..1.5)).collect();
            let act: Vec<f32> = out.iter().map(|m| m + 3.0 * sigma * rng.random_range(-1.0..1.0)).collect();
            let adv: Vec<f32> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let logp_old: Vec<f32> = (0..n)
                .map(|i| head.log_prob(&out[i..i + 1], &act[i..i + 1]) + rng.random_range(-0.4..0.4))
                .collect();
            let settings: &[(f64, bool)] =
                if squash { &[(0.0, true), (0.0, false)] } else { &[(-0.01 / n as f64, true)] };
            for (clip, &(c_ent, entropy)) in
                [Some(0.2), None].into_iter().flat_map(|c| settings.iter().map(move |s| (c, s)))
            {
                let case = Case {
                    n_out: 1,
                    out: &out,
                    act: &act,
                    logp_old: &logp_old,
                    adv: &adv,
                    clip,
                    c_ent,
                    entropy,
                };
                let want = case.reference(&head64);
                worst = worse(worst, case.deviation(&case.dispatched(&head), &want));
                #[cfg(target_arch = "x86_64")]
                if direct {
                    use crate::ppo::gaussian_avx512::{ppo_loss, Batch};
                    let b = Batch {
                        mean: &out,
                        act: &act,
                        logp_old: &logp_old,
                        adv: &adv,
                        log_std,
                        tanh_squash: squash,
                        clip: clip.map(|e| e as f32),
                        inv_n: 1.0 / n as f32,
                        c_ent: c_ent as f32,
                    };
                    let mut d = vec![0.0f32; n];
                    // SAFETY: the CPU has AVX-512F (checked above).
                    let t = unsafe { ppo_loss(&b, &mut d) };
                    let s = ActorStats {
                        policy_loss: t.sums.loss,
                        // The kernel leaves the squashed entropy to the head (NaN here).
                        entropy: if squash && entropy { want.2.entropy } else { t.sums.entropy },
                        approx_kl: t.sums.approx_kl,
                        clip_frac: t.sums.clipped,
                        total: 0.0,
                    };
                    worst_direct =
                        worse(worst_direct, case.deviation(&(d, vec![t.d_log_std as f32], s), &want));
                }
            }
        }
        println!(
            "gaussian loss terms vs the f64 per-sample path: dispatched f32 {}; AVX-512 kernel direct {}",
            shown(worst, true),
            shown(worst_direct, direct)
        );
        // Bounds about 3× what was measured (6.6e−7, 8.7e−7 and 2.6e−6 at worst, the per-sample
        // f32 path included).
        for (e, what) in [(worst, "dispatched"), (worst_direct, "direct")] {
            assert!(e[0] < 2e-6 && e[1] < 2.5e-6 && e[2] < 8e-6, "{what}: {e:?}");
        }
    }

    /// With a zero entropy coefficient the squashed head's quadrature may be skipped: the
    /// gradients are the same bits as when the entropy is measured, the measured entropy is the
    /// head's own `entropy` averaged over the samples, and the skipped one is NaN (not zero).
    #[test]
    fn skipping_the_squashed_entropy_changes_no_gradient_bit() {
        use crate::ppo::head::Gaussian;
        let mut rng = stream(13, Stream::Checks(44));
        let n = 64;
        let actor: Mlp<f32> = orthogonal_mlp(&[4, 64, 64, 1], 2f64.sqrt(), 1.0, &mut rng);
        let head = Gaussian::<f32>::new(1, -0.7, true);
        let obs: Vec<f32> = (0..n * 4).map(|_| rng.random_range(-0.5..0.5)).collect();
        let act: Vec<f32> = (0..n).map(|_| rng.random_range(-1.5..1.5)).collect();
        let adv: Vec<f32> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let logp_old: Vec<f32> = (0..n).map(|_| rng.random_range(-1.5..0.5)).collect();
        let ret = vec![0.0f32; n];
        let mb = MiniBatch { n, obs: &obs, act: &act, logp_old: &logp_old, adv: &adv, ret: &ret };
        let mut ws = Workspace::new(&actor, n);
        let run = |ws: &mut Workspace<f32>, measure: bool| {
            let (mut d, mut g, mut hg) = (vec![0.0f32; n], vec![0.0f32; actor.n_params()], vec![0.0f32; 1]);
            let st =
                actor_loss_grad(&actor, &head, ws, &mb, Some(0.2), 0.0, measure, &mut d, &mut g, &mut hg);
            (st, g, hg)
        };
        let (measured, g1, h1) = run(&mut ws, true);
        let (skipped, g2, h2) = run(&mut ws, false);
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!((bits(&g1), bits(&h1)), (bits(&g2), bits(&h2)));
        assert_eq!(measured.total.to_bits(), skipped.total.to_bits());
        let out = actor.forward(&obs, n, &mut ws).to_vec();
        let direct: f64 =
            out.iter().map(|&mu| PolicyHead::<f32>::entropy(&head, &[mu]) as f64).sum::<f64>() / n as f64;
        println!(
            "squashed entropy measured {:.6} (direct {direct:.6}), skipped {}",
            measured.entropy, skipped.entropy
        );
        assert!((measured.entropy - direct).abs() < 1e-6, "{} vs {direct}", measured.entropy);
        assert!(skipped.entropy.is_nan());
    }
}
