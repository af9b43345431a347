//! The categorical head's part of the PPO actor loss over a whole minibatch in AVX-512, sixteen
//! samples per vector: log-softmax, probabilities, entropy, the clipped surrogate with its ratio,
//! KL estimate and clip indicator, and ∂loss/∂logits. The per-sample path (`Categorical::
//! backward_with` behind a `dyn` call and a closure, two 256-byte zeroed arrays, libm `expf` and
//! `logf` per action and an f64 `exp` for the ratio) was ≈ 9 % of a discrete run's time.
//!
//! The arithmetic is f32 throughout with [`super::surrogate_avx512`]'s exp and log: bits differ
//! from the per-sample path, which the avx2+fma and portable builds keep. The tests in
//! `ppo::update` bound the kernel against the per-sample path in f64.

use super::surrogate_avx512::{block_mask, exp_ps, ln_ps, splat, surrogate16, Accumulator, ClipRange, Sums};
use std::arch::x86_64::*;

/// What the loss needs besides the logits, per sample, and its constants.
pub struct Batch<'a> {
    /// Actions per sample (2 ..= 64).
    pub n_act: usize,
    /// Logits, `n × n_act` row-major.
    pub out: &'a [f32],
    /// Action indices as floats, `n`.
    pub act: &'a [f32],
    pub logp_old: &'a [f32],
    pub adv: &'a [f32],
    /// PPO's ε, or none for the plain surrogate.
    pub clip: Option<f32>,
    /// The coefficient of each sample's log π term (1/n).
    pub inv_n: f32,
    /// The coefficient of each sample's entropy (−ent_coef/n).
    pub c_ent: f32,
}

/// The loss terms of every sample of `b`: ∂(Σ loss)/∂logits into `d_out` (`n × n_act`), and the
/// sums of the surrogate losses, KL estimates `(r − 1) − log r`, clip indicators and entropies.
/// Per sample, with `p = softmax(l)`, `H = −Σ p log p`, `r = π(a)/π_old(a)`:
/// `d_j = c·([j = a] − p_j) − c_ent·p_j·(log p_j + H)`, `c = inv_n · ∂loss/∂r · r`.
///
/// # Safety
/// The CPU must have AVX-512F.
#[target_feature(enable = "avx512f")]
pub unsafe fn ppo_loss(b: &Batch, d_out: &mut [f32]) -> Sums {
    let (n, k) = (b.logp_old.len(), b.n_act);
    assert!((1..=64).contains(&k) && b.out.len() >= n * k && d_out.len() >= n * k);
    assert!(b.act.len() >= n && b.adv.len() >= n && n * k < 1 << 28);
    let zero = _mm512_setzero_ps();
    let stride = _mm512_mullo_epi32(
        _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
        _mm512_set1_epi32(k as i32),
    );
    // Log-probabilities and probabilities of the current 16 samples, action by action.
    let (mut lp, mut p) = ([zero; 64], [zero; 64]);
    let mut acc = Accumulator::new();
    let clip = ClipRange::new(b.clip);
    for i in (0..n).step_by(16) {
        let m = block_mask(i, n);
        let base = b.out.as_ptr().add(i * k);
        let mut max = _mm512_set1_ps(f32::NEG_INFINITY);
        for (j, l) in lp[..k].iter_mut().enumerate() {
            *l = _mm512_mask_i32gather_ps::<4>(zero, m, stride, base.add(j));
            max = _mm512_max_ps(max, *l);
        }
        let mut sum = zero;
        for (e, &l) in p[..k].iter_mut().zip(&lp[..k]) {
            *e = exp_ps(_mm512_sub_ps(l, max));
            sum = _mm512_add_ps(sum, *e);
        }
        let lse = _mm512_add_ps(max, ln_ps(sum));
        let inv = _mm512_div_ps(splat(1.0), sum);
        let mut h = zero;
        for (e, l) in p[..k].iter_mut().zip(&mut lp[..k]) {
            *e = _mm512_mul_ps(*e, inv);
            *l = _mm512_sub_ps(*l, lse);
            h = _mm512_fnmadd_ps(*e, *l, h);
        }
        // The action index as the scalar path reads it: truncated, clamped to 0 ..= k − 1
        // (`max(x, 0)` maps NaN to 0).
        let a_f = _mm512_maskz_loadu_ps(m, b.act.as_ptr().add(i));
        let a = _mm512_cvttps_epi32(_mm512_min_ps(splat((k - 1) as f32), _mm512_max_ps(a_f, zero)));
        let mut lp_a = zero;
        for (j, &l) in lp[..k].iter().enumerate() {
            let is_a = _mm512_cmpeq_epi32_mask(a, _mm512_set1_epi32(j as i32));
            lp_a = _mm512_mask_mov_ps(lp_a, is_a, l);
        }
        let adv = _mm512_maskz_loadu_ps(m, b.adv.as_ptr().add(i));
        let log_ratio = _mm512_sub_ps(lp_a, _mm512_maskz_loadu_ps(m, b.logp_old.as_ptr().add(i)));
        let s = surrogate16(log_ratio, adv, clip, b.inv_n);
        let dbase = d_out.as_mut_ptr().add(i * k);
        let c_ent = splat(b.c_ent);
        for (j, (&pj, &lj)) in p[..k].iter().zip(&lp[..k]).enumerate() {
            let is_a = _mm512_cmpeq_epi32_mask(a, _mm512_set1_epi32(j as i32));
            let ind_minus_p = _mm512_sub_ps(_mm512_maskz_mov_ps(is_a, splat(1.0)), pj);
            let ent = _mm512_mul_ps(_mm512_mul_ps(c_ent, pj), _mm512_add_ps(lj, h));
            let d = _mm512_fmsub_ps(s.c, ind_minus_p, ent);
            _mm512_mask_i32scatter_ps::<4>(dbase.add(j), m, stride, d);
        }
        acc.add(m, &s, h);
    }
    acc.sums()
}
