//! Policy heads: what turns the actor network's outputs into a distribution over actions. The
//! rest of PPO sees only this trait — log-probabilities, entropy, sampling, the greedy action,
//! the gradients of `c_logp·log π(a) + c_ent·H` with respect to the network outputs and to any
//! parameters the head owns (a Gaussian's state-independent log σ), and how an action becomes a
//! plant force. Actions are stored as `action_dim()` floats (a categorical index is one float),
//! so buffers and checkpoints do not depend on the head.

use super::config::{Config, HeadConfig};
use super::surrogate::{ActorStats, MiniBatch, SurrogateGrads, SurrogateInputs, HALF_LN_2PI};
use crate::nn::Real;
use polebench_plants::Action;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::{AtomicBool, Ordering};

/// A distribution over actions parameterised by the actor's outputs (and its own parameters).
pub trait PolicyHead<T: Real>: Send + Sync {
    /// Actor outputs per sample.
    fn n_outputs(&self) -> usize;
    /// Floats per stored action.
    fn action_dim(&self) -> usize;
    /// Parameters owned by the head (trained with the actor; empty for a categorical).
    fn params(&self) -> &[T];
    fn params_mut(&mut self) -> &mut [T];
    /// Draw an action into `action`; return its log-probability.
    fn sample(&self, out: &[T], rng: &mut ChaCha8Rng, action: &mut [T]) -> T;
    /// The most probable action (what an evaluated or deployed policy does).
    fn greedy(&self, out: &[T], action: &mut [T]);
    fn log_prob(&self, out: &[T], action: &[T]) -> T;
    fn entropy(&self, out: &[T]) -> T;
    /// For `f = c_logp·log π(action | out) + c_ent·H(out)`: write ∂f/∂out into `d_out` and add
    /// ∂f/∂(head params) into `d_params`. Returns `(log π, H)` so callers need not recompute.
    fn backward(
        &self,
        out: &[T],
        action: &[T],
        c_logp: T,
        c_ent: T,
        d_out: &mut [T],
        d_params: &mut [T],
    ) -> (T, T) {
        self.backward_with(out, action, &mut |_| c_logp, c_ent, true, d_out, d_params)
    }
    /// [`PolicyHead::backward`] for a loss whose coefficient of log π depends on log π itself
    /// (PPO's ratio): `c_logp` is called once with log π(action | out), which is computed once
    /// for both (the same bits as [`PolicyHead::log_prob`]). With `entropy` false a head may skip
    /// H and its gradient where they cost (the squashed Gaussian's quadrature; H then comes back
    /// NaN): pass false only with `c_ent` zero.
    #[allow(clippy::too_many_arguments)]
    fn backward_with(
        &self,
        out: &[T],
        action: &[T],
        c_logp: &mut dyn FnMut(T) -> T,
        c_ent: T,
        entropy: bool,
        d_out: &mut [T],
        d_params: &mut [T],
    ) -> (T, T);
    /// The per-sample loop of [`super::update::actor_loss_grad`] over a whole minibatch in one
    /// call, where this head has a vector kernel for this scalar on this CPU: ∂loss/∂out into
    /// `d_out` and ∂loss/∂(head params) added into `d_params` (`c_ent` and `entropy` as in
    /// [`PolicyHead::backward_with`], each log π term weighted 1/n) and each sample's surrogate
    /// loss, KL estimate, clip indicator and entropy added into `s` (sums, not yet means).
    /// Returns false, having written nothing, where there is none; the per-sample loop then runs.
    fn surrogate_batch(&self, _x: &SurrogateInputs<'_, T>, _g: &mut SurrogateGrads<'_, T>) -> bool {
        false
    }
    /// The plant-facing action.
    fn to_control(&self, action: &[T]) -> Action;
    /// A description of the action space, stored in and checked against checkpoints.
    fn spec(&self) -> String;
}

/// Softmax over `n` logits; action `i` is stored as the float `i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Categorical {
    pub n: usize,
}

impl Categorical {
    /// Log-softmax of the logits into `lp` (at most 64 actions; see config validation).
    #[inline]
    fn log_softmax<T: Real>(&self, out: &[T], lp: &mut [T; 64]) {
        let mut e = [T::ZERO; 64];
        let lse = self.exp_shifted(out, &mut e).1;
        for i in 0..self.n {
            lp[i] = out[i] - lse;
        }
    }

    /// `e_i = exp(l_i − max)` into `e`; returns `(Σ e_i, log-sum-exp)`.
    #[inline]
    fn exp_shifted<T: Real>(&self, out: &[T], e: &mut [T; 64]) -> (T, T) {
        let mut max = out[0];
        for &l in &out[1..self.n] {
            if l > max {
                max = l;
            }
        }
        let mut sum = T::ZERO;
        for (ei, &l) in e.iter_mut().zip(&out[..self.n]) {
            *ei = (l - max).exp();
            sum += *ei;
        }
        (sum, max + sum.ln())
    }

    /// Log-softmax into `lp` and the probabilities into `p`, the latter as `e_i / Σ e` from the
    /// exponentials the log-sum-exp already took: the training loss's backward pass needs both,
    /// and `exp(lp_i)` cost a second libm call per action per sample (a few % of a step).
    #[inline]
    fn softmax_both<T: Real>(&self, out: &[T], lp: &mut [T; 64], p: &mut [T; 64]) {
        let (sum, lse) = self.exp_shifted(out, p);
        let inv = T::ONE / sum;
        for i in 0..self.n {
            lp[i] = out[i] - lse;
            p[i] *= inv;
        }
    }
}

/// Whether the heads' AVX-512 loss kernels may run (the default), or every minibatch's loss
/// goes through the per-sample loop ([`set_loss_kernels`]).
static LOSS_KERNELS: AtomicBool = AtomicBool::new(true);

/// Let the categorical and Gaussian heads use their AVX-512 loss kernels where the CPU has them
/// (`true`, the default), or not (`false`: the per-sample loop, as on a CPU without AVX-512,
/// while the matrix kernels stay as they are). For benchmarks (`polebench bench loss-kernels`);
/// training results depend on it through rounding.
pub fn set_loss_kernels(on: bool) {
    LOSS_KERNELS.store(on, Ordering::Relaxed);
}

/// Whether the AVX-512 loss kernels are used: allowed ([`set_loss_kernels`]) and the CPU has
/// AVX-512F ([`crate::nn::isa::avx512_available`]).
pub fn loss_kernels() -> bool {
    LOSS_KERNELS.load(Ordering::Relaxed) && crate::nn::isa::avx512_available()
}

/// `s` as f32 values when `T` is f32: the vector kernels are f32 only, while the heads are
/// generic so that the gradient check can run them in f64.
#[cfg(target_arch = "x86_64")]
fn as_f32<T: 'static>(s: &[T]) -> Option<&[f32]> {
    // SAFETY: T is f32 (same type id), so the slice's memory holds s.len() f32 values.
    (std::any::TypeId::of::<T>() == std::any::TypeId::of::<f32>())
        .then(|| unsafe { std::slice::from_raw_parts(s.as_ptr().cast(), s.len()) })
}

/// [`as_f32`] for a mutable slice.
#[cfg(target_arch = "x86_64")]
fn as_f32_mut<T: 'static>(s: &mut [T]) -> Option<&mut [f32]> {
    // SAFETY: as in `as_f32`; the borrow of `s` is moved into the result.
    (std::any::TypeId::of::<T>() == std::any::TypeId::of::<f32>())
        .then(|| unsafe { std::slice::from_raw_parts_mut(s.as_mut_ptr().cast(), s.len()) })
}

/// A minibatch's per-sample inputs to a vector loss kernel, as f32.
#[cfg(target_arch = "x86_64")]
struct F32Batch<'a> {
    out: &'a [f32],
    act: &'a [f32],
    logp_old: &'a [f32],
    adv: &'a [f32],
    d_out: &'a mut [f32],
}

/// The first `mb.n` samples' outputs (`n_out` each), actions, old log π and advantages, and
/// `d_out` for them, as f32 slices when `T` is f32.
#[cfg(target_arch = "x86_64")]
fn f32_batch<'a, T: Real>(
    out: &'a [T],
    mb: &'a MiniBatch<T>,
    n_out: usize,
    d_out: &'a mut [T],
) -> Option<F32Batch<'a>> {
    let n = mb.n;
    Some(F32Batch {
        out: as_f32(&out[..n * n_out])?,
        act: as_f32(&mb.act[..n])?,
        logp_old: as_f32(&mb.logp_old[..n])?,
        adv: as_f32(&mb.adv[..n])?,
        d_out: as_f32_mut(&mut d_out[..n * n_out])?,
    })
}

/// Add a vector kernel's per-sample sums into `s`.
#[cfg(target_arch = "x86_64")]
fn add_sums(s: &mut ActorStats, sums: super::surrogate_avx512::Sums) {
    s.policy_loss += sums.loss;
    s.approx_kl += sums.approx_kl;
    s.clip_frac += sums.clipped;
    s.entropy += sums.entropy;
}

fn action_index<T: Real>(action: &[T], n: usize) -> usize {
    let a = action[0].to_f64();
    (if a > 0.0 { a as usize } else { 0 }).min(n - 1)
}

impl<T: Real> PolicyHead<T> for Categorical {
    fn n_outputs(&self) -> usize {
        self.n
    }
    fn action_dim(&self) -> usize {
        1
    }
    fn params(&self) -> &[T] {
        &[]
    }
    fn params_mut(&mut self) -> &mut [T] {
        &mut []
    }

    fn sample(&self, out: &[T], rng: &mut ChaCha8Rng, action: &mut [T]) -> T {
        let mut lp = [T::ZERO; 64];
        self.log_softmax(out, &mut lp);
        // Inverse-CDF draw with one uniform per action, compared in f64.
        let u: f64 = rng.random();
        let mut acc = 0.0;
        let mut pick = self.n - 1;
        for (i, l) in lp[..self.n].iter().enumerate() {
            acc += l.to_f64().exp();
            if u < acc {
                pick = i;
                break;
            }
        }
        action[0] = T::from_f64(pick as f64);
        lp[pick]
    }

    fn greedy(&self, out: &[T], action: &mut [T]) {
        let mut best = 0;
        for i in 1..self.n {
            if out[i] > out[best] {
                best = i;
            }
        }
        action[0] = T::from_f64(best as f64);
    }

    fn log_prob(&self, out: &[T], action: &[T]) -> T {
        let mut lp = [T::ZERO; 64];
        self.log_softmax(out, &mut lp);
        lp[action_index(action, self.n)]
    }

    fn entropy(&self, out: &[T]) -> T {
        let mut lp = [T::ZERO; 64];
        self.log_softmax(out, &mut lp);
        let mut h = T::ZERO;
        for &l in &lp[..self.n] {
            h -= l.exp() * l;
        }
        h
    }

    /// H is cheap here and always computed (`entropy` is ignored).
    fn backward_with(
        &self,
        out: &[T],
        action: &[T],
        c_logp: &mut dyn FnMut(T) -> T,
        c_ent: T,
        _entropy: bool,
        d_out: &mut [T],
        _d: &mut [T],
    ) -> (T, T) {
        let (mut lp, mut p) = ([T::ZERO; 64], [T::ZERO; 64]);
        self.softmax_both(out, &mut lp, &mut p);
        let a = action_index(action, self.n);
        let c_logp = c_logp(lp[a]);
        let mut h = T::ZERO;
        for j in 0..self.n {
            h -= p[j] * lp[j];
        }
        // ∂logπ_a/∂l_j = [j = a] − p_j ;  ∂H/∂l_j = −p_j (log p_j + H).
        for j in 0..self.n {
            let ind = if j == a { T::ONE } else { T::ZERO };
            d_out[j] = c_logp * (ind - p[j]) - c_ent * p[j] * (lp[j] + h);
        }
        (lp[a], h)
    }

    /// With AVX-512, sixteen samples per vector ([`super::categorical_avx512`]).
    fn surrogate_batch(&self, x: &SurrogateInputs<'_, T>, g: &mut SurrogateGrads<'_, T>) -> bool {
        let SurrogateInputs { out, mb, clip, c_ent, .. } = *x;
        #[cfg(target_arch = "x86_64")]
        if loss_kernels() {
            if let Some(f) = f32_batch(out, mb, self.n, g.d_out) {
                let b = super::categorical_avx512::Batch {
                    n_act: self.n,
                    out: f.out,
                    act: f.act,
                    logp_old: f.logp_old,
                    adv: f.adv,
                    clip: clip.map(|e| e as f32),
                    inv_n: (1.0 / mb.n as f64) as f32,
                    c_ent: c_ent.to_f64() as f32,
                };
                // SAFETY: the CPU has AVX-512F (checked by `loss_kernels`).
                add_sums(g.s, unsafe { super::categorical_avx512::ppo_loss(&b, f.d_out) });
                return true;
            }
        }
        let _ = (out, mb, clip, c_ent, g);
        false
    }

    fn to_control(&self, action: &[T]) -> Action {
        Action::Discrete(action_index(action, self.n) as u8)
    }

    fn spec(&self) -> String {
        format!("categorical({})", self.n)
    }
}

/// A diagonal Gaussian over `dim` pre-squash values u: mean from the actor, log σ the head's own
/// state-independent parameters (trained with the actor's optimiser), log-probability summed over
/// dimensions. The stored action is the draw u itself, never the executed value, so the ratio is
/// always taken on the density the draw came from.
///
/// *Clipped* (the study's head): the plant gets `force_scale · clip(u, −1, 1)` while log π is
/// the Gaussian density of the unclipped u, so a draw beyond ±1 is credited with a density it did
/// not act under (the bias the write-up reports as the saturation fraction).
///
/// *Tanh-squashed*: the plant gets `force_scale · tanh(u)` and log π is the density of
/// a = tanh(u), `log N(u) − Σ log(1 − tanh²u)`. Given the stored u the correction does not depend
/// on the network, so PPO's ratio and its gradient are the same as the clipped head's; what changes
/// is the executed action (every draw is inside the actuator range and different draws are
/// different forces) and the entropy, which is the squashed distribution's, by Gauss–Hermite.
#[derive(Clone, Debug, PartialEq)]
pub struct Gaussian<T> {
    pub dim: usize,
    pub log_std: Vec<T>,
    pub tanh_squash: bool,
    /// Newtons per unit action (CartPole's 10 N).
    pub force_scale: f64,
}

/// `log(1 − tanh²u)` and `d/du` of it (= −2·tanh u), without cancellation for large |u|:
/// `1 − tanh²u = 4e^{−2|u|}/(1 + e^{−2|u|})²`, so the log is `2(ln 2 − |u| − ln(1 + e^{−2|u|}))`.
#[inline]
pub fn log_one_minus_tanh2(u: f64) -> (f64, f64) {
    let a = u.abs();
    let e = (-2.0 * a).exp();
    let val = 2.0 * (std::f64::consts::LN_2 - a - e.ln_1p());
    let th = (1.0 - e) / (1.0 + e);
    (val, -2.0 * th.copysign(u))
}

/// Gauss–Hermite rule for E[f(X)], X ~ N(0, 1): nodes and weights, computed once.
fn hermite_rule() -> &'static [(f64, f64)] {
    static RULE: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    RULE.get_or_init(|| hermite_nodes(GH_NODES))
}

/// Nodes of the squashed entropy's quadrature: enough for the smooth `log(1 − tanh²)` at the
/// σ this head reaches (checked against a fine trapezoid rule in the tests).
pub const GH_NODES: usize = 12;

/// Probabilists' Hermite polynomial He_n and He_{n−1} at x (He_{k+1} = x·He_k − k·He_{k−1}).
fn hermite(n: usize, x: f64) -> (f64, f64) {
    let (mut prev, mut cur) = (1.0, x);
    for k in 1..n {
        let next = x * cur - k as f64 * prev;
        prev = cur;
        cur = next;
    }
    (cur, prev)
}

/// The n-point rule for the standard normal: roots of He_n bracketed on a fine grid and
/// bisected to the last bit; weights n!/(n·He_{n−1}(x))² (they sum to 1).
pub fn hermite_nodes(n: usize) -> Vec<(f64, f64)> {
    let r = 2.0 * (n as f64).sqrt() + 2.0;
    let steps = 20_000;
    let mut out = Vec::with_capacity(n);
    let mut fact = 1.0;
    for k in 1..=n {
        fact *= k as f64;
    }
    let mut a = -r;
    let mut fa = hermite(n, a).0;
    for i in 1..=steps {
        let b = -r + 2.0 * r * i as f64 / steps as f64;
        let fb = hermite(n, b).0;
        if fa == 0.0 || fa.signum() != fb.signum() {
            let (mut lo, mut hi, mut flo) = (a, b, fa);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                let fm = hermite(n, mid).0;
                if fm.signum() == flo.signum() && fm != 0.0 {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
            }
            let x = 0.5 * (lo + hi);
            let d = hermite(n, x).1;
            out.push((x, fact / (n as f64 * n as f64 * d * d)));
        }
        a = b;
        fa = fb;
    }
    out
}

impl<T: Real> Gaussian<T> {
    /// A head for `dim` actions with every log σ at `init_log_std`.
    pub fn new(dim: usize, init_log_std: f64, tanh_squash: bool) -> Self {
        Gaussian {
            dim,
            log_std: vec![T::from_f64(init_log_std); dim],
            tanh_squash,
            force_scale: polebench_plants::cartpole::Params::default().force_mag,
        }
    }

    /// σ of each dimension.
    pub fn sigma(&self) -> Vec<f64> {
        self.log_std.iter().map(|l| l.to_f64().exp()).collect()
    }

    /// The executed action in [−1, 1] for a draw u.
    #[inline]
    pub fn squash(&self, u: f64) -> f64 {
        if self.tanh_squash {
            u.tanh()
        } else {
            u.clamp(-1.0, 1.0)
        }
    }

    /// E[log(1 − tanh²U)] and its derivatives in μ and in log σ, U ~ N(μ, σ²).
    fn squash_entropy_term(mu: f64, sigma: f64) -> (f64, f64, f64) {
        let (mut v, mut dmu, mut dls) = (0.0, 0.0, 0.0);
        for &(x, w) in hermite_rule() {
            let (g, dg) = log_one_minus_tanh2(mu + sigma * x);
            v += w * g;
            dmu += w * dg;
            dls += w * dg * sigma * x;
        }
        (v, dmu, dls)
    }
}

use polebench_core::rng::standard_normal;

impl<T: Real> PolicyHead<T> for Gaussian<T> {
    fn n_outputs(&self) -> usize {
        self.dim
    }
    fn action_dim(&self) -> usize {
        self.dim
    }
    fn params(&self) -> &[T] {
        &self.log_std
    }
    fn params_mut(&mut self) -> &mut [T] {
        &mut self.log_std
    }

    fn sample(&self, out: &[T], rng: &mut ChaCha8Rng, action: &mut [T]) -> T {
        for d in 0..self.dim {
            let z = standard_normal(rng);
            action[d] = out[d] + T::from_f64(z) * self.log_std[d].exp();
        }
        // Recomputed from the stored value so the first epoch's ratio is exactly 1.
        self.log_prob(out, action)
    }

    fn greedy(&self, out: &[T], action: &mut [T]) {
        action[..self.dim].copy_from_slice(&out[..self.dim]);
    }

    fn log_prob(&self, out: &[T], action: &[T]) -> T {
        let mut lp = T::ZERO;
        for d in 0..self.dim {
            let z = (action[d] - out[d]) * (-self.log_std[d]).exp();
            lp -= T::from_f64(0.5) * z * z + self.log_std[d] + T::from_f64(HALF_LN_2PI);
            if self.tanh_squash {
                lp -= T::from_f64(log_one_minus_tanh2(action[d].to_f64()).0);
            }
        }
        lp
    }

    fn entropy(&self, out: &[T]) -> T {
        let mut h = T::ZERO;
        for (&mu, &ls) in out[..self.dim].iter().zip(&self.log_std) {
            h += ls + T::from_f64(0.5 + HALF_LN_2PI);
            if self.tanh_squash {
                h += T::from_f64(Self::squash_entropy_term(mu.to_f64(), ls.to_f64().exp()).0);
            }
        }
        h
    }

    /// The squashed head's quadrature runs only with `entropy` (with `c_ent` zero its terms are
    /// zeros added to sums that start at +0, so skipping them changes no bit).
    fn backward_with(
        &self,
        out: &[T],
        action: &[T],
        c_logp: &mut dyn FnMut(T) -> T,
        c_ent: T,
        entropy: bool,
        d_out: &mut [T],
        d_params: &mut [T],
    ) -> (T, T) {
        let lp = self.log_prob(out, action);
        let c_logp = c_logp(lp);
        let mut h = T::ZERO;
        for d in 0..self.dim {
            let inv_sigma = (-self.log_std[d]).exp();
            let z = (action[d] - out[d]) * inv_sigma;
            h += self.log_std[d] + T::from_f64(0.5 + HALF_LN_2PI);
            // ∂logN/∂μ = z/σ, ∂logN/∂logσ = z² − 1, ∂H/∂logσ = 1 (the correction is constant).
            d_out[d] = c_logp * z * inv_sigma;
            d_params[d] += c_logp * (z * z - T::ONE) + c_ent;
            if self.tanh_squash && entropy {
                let sigma = self.log_std[d].to_f64().exp();
                let (e, de_dmu, de_dls) = Self::squash_entropy_term(out[d].to_f64(), sigma);
                h += T::from_f64(e);
                d_out[d] += c_ent * T::from_f64(de_dmu);
                d_params[d] += c_ent * T::from_f64(de_dls);
            }
        }
        if self.tanh_squash && !entropy {
            h = T::from_f64(f64::NAN);
        }
        (lp, h)
    }

    /// With AVX-512, sixteen samples per vector ([`super::gaussian_avx512`]), for one dimension
    /// and where the squashed head's entropy has no gradient (`c_ent` zero; otherwise the
    /// minibatch runs per sample). Where that entropy is measured all the same (the metrics) it is
    /// [`PolicyHead::entropy`] per sample beside the kernel, so that measuring it changes no bit
    /// of the gradients, as on the per-sample path.
    fn surrogate_batch(&self, x: &SurrogateInputs<'_, T>, g: &mut SurrogateGrads<'_, T>) -> bool {
        let SurrogateInputs { out, mb, clip, c_ent, entropy } = *x;
        #[cfg(target_arch = "x86_64")]
        if loss_kernels() && self.dim == 1 && !(self.tanh_squash && c_ent != T::ZERO) {
            if let Some(f) = f32_batch(out, mb, 1, g.d_out) {
                let b = super::gaussian_avx512::Batch {
                    mean: f.out,
                    act: f.act,
                    logp_old: f.logp_old,
                    adv: f.adv,
                    log_std: self.log_std[0].to_f64() as f32,
                    tanh_squash: self.tanh_squash,
                    clip: clip.map(|e| e as f32),
                    inv_n: (1.0 / mb.n as f64) as f32,
                    c_ent: c_ent.to_f64() as f32,
                };
                // SAFETY: the CPU has AVX-512F (checked by `loss_kernels`).
                let mut t = unsafe { super::gaussian_avx512::ppo_loss(&b, f.d_out) };
                if self.tanh_squash && entropy {
                    t.sums.entropy =
                        out[..mb.n].iter().map(|mu| self.entropy(std::slice::from_ref(mu)).to_f64()).sum();
                }
                add_sums(g.s, t.sums);
                g.d_params[0] += T::from_f64(t.d_log_std);
                return true;
            }
        }
        let _ = (out, mb, clip, c_ent, entropy, g);
        false
    }

    fn to_control(&self, action: &[T]) -> Action {
        Action::Force(self.force_scale * self.squash(action[0].to_f64()))
    }

    fn spec(&self) -> String {
        let map = if self.tanh_squash { "tanh" } else { "clip" };
        format!("gaussian({}, {map} to [-1, 1], x{} N)", self.dim, self.force_scale)
    }
}

/// The head `config` asks for, a Gaussian one scaled to the actuator of the plant it names: what
/// training and checkpoints build.
pub fn of(config: &Config) -> Box<dyn PolicyHead<f32>> {
    match &config.head {
        HeadConfig::Gaussian { dim, init_log_std, tanh_squash } => {
            let mut g = Gaussian::<f32>::new(*dim, *init_log_std, *tanh_squash);
            g.force_scale = super::plant_io::force_scale(config.plant);
            Box::new(g)
        }
        h => from_config(h),
    }
}

/// The head a head configuration asks for, a Gaussian one scaled to the cart-pole's actuator.
pub fn from_config(h: &HeadConfig) -> Box<dyn PolicyHead<f32>> {
    match h {
        HeadConfig::Categorical { n } => Box::new(Categorical { n: *n }),
        HeadConfig::Gaussian { dim, init_log_std, tanh_squash } => {
            Box::new(Gaussian::<f32>::new(*dim, *init_log_std, *tanh_squash))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn categorical_gradients_match_finite_differences() {
        let head = Categorical { n: 3 };
        let out = [0.3f64, -1.2, 0.7];
        let (c_lp, c_ent) = (0.8, -0.3);
        let f = |o: &[f64]| c_lp * head.log_prob(o, &[2.0]) + c_ent * PolicyHead::<f64>::entropy(&head, o);
        let mut d = [0.0; 3];
        head.backward(&out, &[2.0], c_lp, c_ent, &mut d, &mut []);
        for j in 0..3 {
            let (mut up, mut dn) = (out, out);
            up[j] += 1e-6;
            dn[j] -= 1e-6;
            let fd = (f(&up) - f(&dn)) / 2e-6;
            assert!((fd - d[j]).abs() < 1e-8, "{j}: {fd} vs {}", d[j]);
        }
        // Sampling frequencies follow the softmax.
        let mut rng = polebench_core::rng::stream(3, polebench_core::rng::Stream::Checks(42));
        let mut counts = [0usize; 3];
        let mut a = [0.0f64];
        for _ in 0..30_000 {
            head.sample(&out, &mut rng, &mut a);
            counts[a[0] as usize] += 1;
        }
        let p2 = head.log_prob(&out, &[2.0]).exp();
        assert!((counts[2] as f64 / 30_000.0 - p2).abs() < 0.015);
        let mut g = [0.0f64];
        head.greedy(&out, &mut g);
        assert_eq!(g[0], 2.0);
        assert_eq!(PolicyHead::<f64>::to_control(&head, &[1.0]), Action::Discrete(1));
    }

    #[test]
    fn gauss_hermite_rule_integrates_the_normal_moments() {
        let r = hermite_nodes(GH_NODES);
        assert_eq!(r.len(), GH_NODES);
        let m = |k: i32| r.iter().map(|&(x, w)| w * x.powi(k)).sum::<f64>();
        // E[X^2k] = (2k − 1)!!, exact for polynomials of degree < 2n.
        for (k, want) in [(0, 1.0), (1, 0.0), (2, 1.0), (4, 3.0), (6, 15.0), (8, 105.0), (3, 0.0)] {
            assert!((m(k) - want).abs() < 1e-11 * want.max(1.0), "E[X^{k}] = {} vs {want}", m(k));
        }
    }

    #[test]
    fn log_one_minus_tanh2_is_stable_and_right() {
        for u in [-3.0f64, -0.7, 0.0, 0.2, 1.5, 4.0] {
            let naive = (1.0 - u.tanh().powi(2)).ln();
            let (v, dv) = log_one_minus_tanh2(u);
            assert!((v - naive).abs() < 1e-13, "{u}: {v} vs {naive}");
            assert!((dv + 2.0 * u.tanh()).abs() < 1e-15);
        }
        // Where 1 − tanh²u underflows to 0 the naive form is −∞; this one is ≈ 2 ln 2 − 2|u|.
        let (v, _) = log_one_minus_tanh2(400.0);
        assert!((v - (2.0 * std::f64::consts::LN_2 - 800.0)).abs() < 1e-9, "{v}");
    }

    /// Densities that integrate to one (trapezoid on a fine grid), sampling that matches them,
    /// and the squashed entropy's quadrature against direct integration of −p log p.
    #[test]
    fn gaussian_density_sampling_and_entropy() {
        for squash in [false, true] {
            let head = Gaussian::<f64>::new(1, -0.6, squash);
            let mu = [0.4f64];
            let sigma = (-0.6f64).exp();
            // Integrate over the executed variable: u for the clipped head, a = tanh u squashed.
            let (lo, hi) = if squash { (-1.0 + 1e-12, 1.0 - 1e-12) } else { (-8.0, 8.0) };
            let n = 400_000;
            let (mut mass, mut ent) = (0.0, 0.0);
            for i in 0..=n {
                let a: f64 = lo + (hi - lo) * i as f64 / n as f64;
                let u = if squash { a.atanh() } else { a };
                let lp = head.log_prob(&mu, &[u]);
                let w = if i == 0 || i == n { 0.5 } else { 1.0 } * (hi - lo) / n as f64;
                mass += w * lp.exp();
                ent -= w * lp.exp() * lp;
            }
            let h = PolicyHead::<f64>::entropy(&head, &mu);
            assert!((mass - 1.0).abs() < 1e-6, "squash {squash}: mass {mass}");
            assert!((ent - h).abs() < 1e-5, "squash {squash}: entropy {h} vs integral {ent}");
            let mut rng = polebench_core::rng::stream(5, polebench_core::rng::Stream::Checks(45));
            let (mut s1, mut s2, mut out) = (0.0, 0.0, 0usize);
            let k = 40_000;
            let mut a = [0.0f64];
            for _ in 0..k {
                let lp = head.sample(&mu, &mut rng, &mut a);
                assert_eq!(lp, head.log_prob(&mu, &a));
                s1 += a[0];
                s2 += a[0] * a[0];
                out += (a[0].abs() > 1.0) as usize;
            }
            let (m, sd) = (s1 / k as f64, (s2 / k as f64 - (s1 / k as f64).powi(2)).sqrt());
            assert!((m - mu[0]).abs() < 4.0 * sigma / (k as f64).sqrt(), "mean {m}");
            assert!((sd - sigma).abs() < 0.01 * sigma, "sd {sd} vs {sigma}");
            // P(|U| > 1) for U ~ N(0.4, σ²), by the error function.
            let phi = |x: f64| 0.5 * polebench_stats::special::erfc(-x / std::f64::consts::SQRT_2);
            let p_out = 1.0 - phi((1.0 - mu[0]) / sigma) + phi((-1.0 - mu[0]) / sigma);
            let se = (p_out * (1.0 - p_out) / k as f64).sqrt();
            assert!((out as f64 / k as f64 - p_out).abs() < 4.0 * se, "{out} vs {p_out}");
            // Greedy is the mean; the plant sees it clipped or squashed, times 10 N.
            let mut g = [0.0f64];
            head.greedy(&[1.7], &mut g);
            assert_eq!(g[0], 1.7);
            let want = if squash { 10.0 * 1.7f64.tanh() } else { 10.0 };
            assert_eq!(PolicyHead::<f64>::to_control(&head, &g), Action::Force(want));
            assert_eq!(
                PolicyHead::<f64>::to_control(&head, &[-0.25]),
                Action::Force(10.0 * head.squash(-0.25))
            );
        }
    }
}
