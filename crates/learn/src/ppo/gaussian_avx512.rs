//! The one-dimensional Gaussian head's part of the PPO actor loss over a whole minibatch in
//! AVX-512, sixteen samples per vector, clipped or tanh-squashed: log π of the stored draw, the
//! clipped surrogate with its ratio, KL estimate and clip indicator ([`super::surrogate_avx512`]),
//! ∂loss/∂μ and ∂loss/∂log σ. The per-sample path (`Gaussian::backward_with` behind a `dyn` call
//! and a closure, libm `expf` for 1/σ per sample, an f64 `exp` for the ratio and, squashed, an
//! f64 `exp` and `ln_1p` for the correction) was ≈ 4 % of a continuous run's time.
//!
//! The squashed head's entropy (Gauss–Hermite, in f64) is not here: a minibatch that needs it
//! takes the per-sample path. Bits differ from the per-sample path (f32 ratio, the vector exp and
//! log); the avx2+fma and portable builds keep that path. The tests in `ppo::update` bound the
//! kernel against the per-sample path in f64.

use super::surrogate_avx512::{block_mask, exp_ps, ln_ps, splat, surrogate16, Accumulator, ClipRange, Sums};
use std::arch::x86_64::*;

/// ½·ln(2π) in f32, as the per-sample path rounds it.
const HALF_LN_2PI: f32 = super::surrogate::HALF_LN_2PI as f32;

/// What the loss needs per sample, and its constants.
pub struct Batch<'a> {
    /// The actor's means μ, `n`.
    pub mean: &'a [f32],
    /// The stored draws u (before clipping or squashing), `n`.
    pub act: &'a [f32],
    pub logp_old: &'a [f32],
    pub adv: &'a [f32],
    /// The head's log σ.
    pub log_std: f32,
    /// Whether log π carries the tanh correction `− log(1 − tanh²u)`.
    pub tanh_squash: bool,
    /// PPO's ε, or none for the plain surrogate.
    pub clip: Option<f32>,
    /// The coefficient of each sample's log π term (1/n).
    pub inv_n: f32,
    /// The coefficient of each sample's entropy (−ent_coef/n).
    pub c_ent: f32,
}

/// The batch's sums and the gradient in the head's own parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terms {
    /// Entropy summed per sample: the Gaussian's closed form, NaN for the squashed head (whose
    /// entropy this kernel does not compute).
    pub sums: Sums,
    /// ∂(Σ loss)/∂log σ.
    pub d_log_std: f64,
}

/// `log(1 − tanh²u)` lane by lane as `2(ln 2 − |u| − ln(1 + e^{−2|u|}))` (no cancellation for
/// large |u|; the f64 scalar form is `head::log_one_minus_tanh2`).
///
/// # Safety
/// The CPU must have AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn log_one_minus_tanh2(u: __m512) -> __m512 {
    let a = _mm512_abs_ps(u);
    let e = exp_ps(_mm512_mul_ps(a, splat(-2.0)));
    let inner =
        _mm512_sub_ps(_mm512_sub_ps(splat(std::f32::consts::LN_2), a), ln_ps(_mm512_add_ps(e, splat(1.0))));
    _mm512_mul_ps(inner, splat(2.0))
}

/// The loss terms of every sample of `b`, ∂(Σ loss)/∂μ into `d_out` (`n`). Per sample, with
/// `z = (u − μ)/σ`, `log π = −z²/2 − log σ − ½ln 2π [− log(1 − tanh²u)]`, `r = π/π_old` and
/// `c = inv_n · ∂loss/∂r · r`: `d_μ = c·z/σ` and `d_logσ = c·(z² − 1) + c_ent`.
///
/// # Safety
/// The CPU must have AVX-512F.
#[target_feature(enable = "avx512f")]
pub unsafe fn ppo_loss(b: &Batch, d_out: &mut [f32]) -> Terms {
    let n = b.logp_old.len();
    assert!(b.mean.len() >= n && b.act.len() >= n && b.adv.len() >= n && d_out.len() >= n);
    // 1/σ and H as the per-sample path forms them (libm's expf, then f32 sums).
    let inv_sigma = splat((-b.log_std).exp());
    let h = if b.tanh_squash { f32::NAN } else { b.log_std + (0.5 + super::surrogate::HALF_LN_2PI) as f32 };
    let lp_const = splat(b.log_std + HALF_LN_2PI);
    let clip = ClipRange::new(b.clip);
    let mut acc = Accumulator::new();
    let mut d_ls = _mm512_setzero_pd();
    for i in (0..n).step_by(16) {
        let m = block_mask(i, n);
        let mu = _mm512_maskz_loadu_ps(m, b.mean.as_ptr().add(i));
        let u = _mm512_maskz_loadu_ps(m, b.act.as_ptr().add(i));
        let z = _mm512_mul_ps(_mm512_sub_ps(u, mu), inv_sigma);
        let z2 = _mm512_mul_ps(z, z);
        let mut lp = _mm512_sub_ps(_mm512_setzero_ps(), _mm512_fmadd_ps(z2, splat(0.5), lp_const));
        if b.tanh_squash {
            lp = _mm512_sub_ps(lp, log_one_minus_tanh2(u));
        }
        let adv = _mm512_maskz_loadu_ps(m, b.adv.as_ptr().add(i));
        let log_ratio = _mm512_sub_ps(lp, _mm512_maskz_loadu_ps(m, b.logp_old.as_ptr().add(i)));
        let s = surrogate16(log_ratio, adv, clip, b.inv_n);
        _mm512_mask_storeu_ps(d_out.as_mut_ptr().add(i), m, _mm512_mul_ps(_mm512_mul_ps(s.c, z), inv_sigma));
        // Masked-off lanes have c = 0 (their advantage loads as 0).
        d_ls = super::surrogate_avx512::add_wide(d_ls, _mm512_mul_ps(s.c, _mm512_sub_ps(z2, splat(1.0))));
        acc.add(m, &s, splat(h));
    }
    Terms { sums: acc.sums(), d_log_std: _mm512_reduce_add_pd(d_ls) + n as f64 * b.c_ent as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vector `log(1 − tanh²u)` against the f64 scalar form, in absolute error (what the
    /// log-ratio sees), from u = 0 to where it saturates, and its symmetry.
    #[test]
    fn vector_tanh_correction_matches_the_f64_form() {
        if !crate::nn::isa::avx512_detected() {
            println!("vector tanh correction: not run (no AVX-512F)");
            return;
        }
        let us: Vec<f32> = (0..160_000).map(|i| (i as f32 - 80_000.0) * 1e-4).collect();
        let mut worst = 0.0f64;
        for chunk in us.chunks(16) {
            let mut res = [0f32; 16];
            // SAFETY: the CPU has AVX-512F (checked above); the chunk holds 16 floats.
            unsafe {
                _mm512_storeu_ps(res.as_mut_ptr(), log_one_minus_tanh2(_mm512_loadu_ps(chunk.as_ptr())))
            };
            for (&u, &g) in chunk.iter().zip(&res) {
                let want = crate::ppo::head::log_one_minus_tanh2(u as f64).0;
                // The error of f32 rounding at the result's magnitude plus a few ulps of 1.
                worst = worst.max((g as f64 - want).abs() / (1.0 + want.abs()));
            }
        }
        println!("vector log(1 − tanh²u) vs f64, |u| ≤ 8: max |Δ|/(1 + |want|) {worst:.2e}");
        assert!(worst < 5e-7, "{worst:e}");
    }
}
