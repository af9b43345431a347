//! What the AVX-512 loss kernels of the policy heads share, sixteen samples per vector: an exp
//! and a log of their own (libm's are scalar), PPO's clipped surrogate from the log-ratio — loss,
//! ∂loss/∂log π, clip indicator and KL estimate — and the running sums of those figures in f64.
//! The kernels themselves ([`super::categorical_avx512`], [`super::gaussian_avx512`]) differ only
//! in how a head's outputs become log π and how ∂loss/∂log π flows back to them.
//!
//! The arithmetic is f32 throughout (the per-sample path forms the ratio in f64), so bits differ
//! from the per-sample path, which the avx2+fma and portable builds keep. The tests bound exp and
//! log against libm in f64 (in ulps); each kernel's tests bound it against the per-sample path.

use std::arch::x86_64::*;

/// Largest error of [`exp_ps`] against f64 `exp` rounded to f32, in f32 ulps of the result,
/// over the normal range (checked in the tests).
pub const EXP_MAX_ULP: f64 = 1.5;
/// Largest error of [`ln_ps`] against f64 `ln`, in f32 ulps of the result, over positive
/// normal arguments (checked in the tests).
pub const LN_MAX_ULP: f64 = 1.0;

#[inline]
#[target_feature(enable = "avx512f")]
pub(super) fn splat(x: f32) -> __m512 {
    _mm512_set1_ps(x)
}

/// `exp(x)` lane by lane: `2^k · exp(r)` with `k = round(x·log₂e)` and `r = x − k·ln 2` in two
/// parts (Cody–Waite, so r is exact to f32), `exp(r)` by a degree-7 polynomial on |r| ≤ ½ln 2
/// (the minimax coefficients of Moshier's Cephes `expf`), and the scaling by `vscalefps`, which
/// rounds once into the subnormals and saturates to +∞ and 0. NaN stays NaN.
///
/// # Safety
/// The CPU must have AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn exp_ps(x: __m512) -> __m512 {
    // `min(c, x)`/`max(c, x)` return x when x is NaN, so NaN passes through the clamp.
    let x = _mm512_max_ps(splat(-104.0), _mm512_min_ps(splat(89.0), x));
    let k = _mm512_roundscale_ps::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(_mm512_mul_ps(
        x,
        splat(std::f32::consts::LOG2_E),
    ));
    let r = _mm512_fnmadd_ps(k, splat(0.693_359_4), x);
    let r = _mm512_fnmadd_ps(k, splat(-2.121_944_4e-4), r);
    let mut p = splat(1.987_569_1e-4);
    for c in [1.398_199_9e-3, 8.333_452e-3, 4.166_579_6e-2, 0.166_666_65, 0.5] {
        p = _mm512_fmadd_ps(p, r, splat(c));
    }
    let p = _mm512_fmadd_ps(p, _mm512_mul_ps(r, r), _mm512_add_ps(r, splat(1.0)));
    _mm512_scalef_ps(p, k)
}

/// `ln(x)` lane by lane for positive normal x: `x = m·2^e` with m in [√½, √2) (from
/// `vgetmantps`/`vgetexpps`), `ln m = f − f²/2 + f³·P(f)` with `f = m − 1` and a degree-8 P,
/// and `e·ln 2` added in two parts (the coefficients of Cephes `logf`).
///
/// # Safety
/// The CPU must have AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn ln_ps(x: __m512) -> __m512 {
    let m = _mm512_getmant_ps::<_MM_MANT_NORM_1_2, _MM_MANT_SIGN_SRC>(x);
    let e = _mm512_getexp_ps(x);
    let big = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(m, splat(std::f32::consts::SQRT_2));
    let m = _mm512_mask_mul_ps(m, big, m, splat(0.5));
    let e = _mm512_mask_add_ps(e, big, e, splat(1.0));
    let f = _mm512_sub_ps(m, splat(1.0));
    let z = _mm512_mul_ps(f, f);
    let mut p = splat(7.037_683_6e-2);
    for c in [
        -1.151_461e-1,
        1.167_699_9e-1,
        -1.242_014_1e-1,
        1.424_932_3e-1,
        -1.666_805_8e-1,
        2.000_071_4e-1,
        -2.499_999_4e-1,
        3.333_333e-1,
    ] {
        p = _mm512_fmadd_ps(p, f, splat(c));
    }
    let y = _mm512_mul_ps(_mm512_mul_ps(p, f), z);
    let y = _mm512_fmadd_ps(e, splat(-2.121_944_4e-4), y);
    let y = _mm512_fnmadd_ps(z, splat(0.5), y);
    _mm512_fmadd_ps(e, splat(0.693_359_4), _mm512_add_ps(f, y))
}

/// `(eˣ − 1) − x` given `ratio = eˣ`, without the cancellation of the direct form near x = 0:
/// `x²·(1/2! + x/3! + … + x⁷/9!)` for |x| < ½, the direct form beyond (where it loses under
/// three bits).
#[inline]
#[target_feature(enable = "avx512f")]
fn expm1_minus_x(x: __m512, ratio: __m512) -> __m512 {
    let mut p = splat(1.0 / 362_880.0);
    for c in [1.0 / 40_320.0, 1.0 / 5_040.0, 1.0 / 720.0, 1.0 / 120.0, 1.0 / 24.0, 1.0 / 6.0, 0.5] {
        p = _mm512_fmadd_ps(p, x, splat(c));
    }
    let series = _mm512_mul_ps(_mm512_mul_ps(x, x), p);
    let direct = _mm512_sub_ps(_mm512_sub_ps(ratio, splat(1.0)), x);
    let small = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(_mm512_abs_ps(x), splat(0.5));
    _mm512_mask_blend_ps(small, direct, series)
}

/// Per-sample figures summed over the batch (in f64, from the f32 lanes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sums {
    pub loss: f64,
    pub approx_kl: f64,
    pub clipped: f64,
    pub entropy: f64,
}

/// Add the 16 f32 lanes of `v` into the 8 f64 lanes of `acc`.
#[inline]
#[target_feature(enable = "avx512f")]
pub(super) fn add_wide(acc: __m512d, v: __m512) -> __m512d {
    let lo = _mm512_cvtps_pd(_mm512_castps512_ps256(v));
    let hi = _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(v))));
    _mm512_add_pd(acc, _mm512_add_pd(lo, hi))
}

/// PPO's clip range as the surrogate compares with it: ε and [1 − ε, 1 + ε], or an infinite
/// range (nothing clipped, nothing counted) for the plain surrogate.
#[derive(Clone, Copy, Debug)]
pub struct ClipRange {
    eps: f32,
    lo: f32,
    hi: f32,
}

impl ClipRange {
    pub fn new(clip: Option<f32>) -> Self {
        match clip {
            Some(e) => ClipRange { eps: e, lo: 1.0 - e, hi: 1.0 + e },
            None => ClipRange { eps: f32::INFINITY, lo: f32::NEG_INFINITY, hi: f32::INFINITY },
        }
    }
}

/// Sixteen samples' clipped surrogate.
#[derive(Clone, Copy)]
pub struct Surrogate16 {
    /// `max(−A·r, −A·clip(r, 1 ± ε))`.
    pub loss: __m512,
    /// `inv_n · ∂loss/∂r · r`, the coefficient of ∂log π in ∂(Σ loss)/∂outputs.
    pub c: __m512,
    /// `|r − 1| > ε`.
    pub outside: __mmask16,
    /// `(r − 1) − log r`.
    pub kl: __m512,
}

/// The surrogate of sixteen samples from their `log r = log π − log π_old` and advantages.
///
/// # Safety
/// The CPU must have AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn surrogate16(log_ratio: __m512, adv: __m512, clip: ClipRange, inv_n: f32) -> Surrogate16 {
    let ratio = exp_ps(log_ratio);
    let neg_adv = _mm512_sub_ps(_mm512_setzero_ps(), adv);
    let unclipped = _mm512_mul_ps(neg_adv, ratio);
    let clipped = _mm512_mul_ps(neg_adv, _mm512_min_ps(splat(clip.hi), _mm512_max_ps(splat(clip.lo), ratio)));
    // Where the clipped branch wins the loss is flat in the ratio (NaN takes it, as in the
    // scalar path).
    let take = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(unclipped, clipped);
    Surrogate16 {
        loss: _mm512_mask_blend_ps(take, clipped, unclipped),
        c: _mm512_mul_ps(_mm512_mul_ps(_mm512_maskz_mov_ps(take, neg_adv), ratio), splat(inv_n)),
        outside: _mm512_cmp_ps_mask::<_CMP_GT_OQ>(
            _mm512_abs_ps(_mm512_sub_ps(ratio, splat(1.0))),
            splat(clip.eps),
        ),
        kl: expm1_minus_x(log_ratio, ratio),
    }
}

/// The batch's running [`Sums`], eight f64 lanes per figure.
#[derive(Clone, Copy)]
pub struct Accumulator([__m512d; 4]);

impl Accumulator {
    /// All zeros.
    ///
    /// # Safety
    /// The CPU must have AVX-512F.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub unsafe fn new() -> Self {
        Accumulator([_mm512_setzero_pd(); 4])
    }

    /// Add the lanes of `m` of one block: its surrogate `s` and entropies `h`.
    ///
    /// # Safety
    /// The CPU must have AVX-512F.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub unsafe fn add(&mut self, m: __mmask16, s: &Surrogate16, h: __m512) {
        let a = &mut self.0;
        a[0] = add_wide(a[0], _mm512_maskz_mov_ps(m, s.loss));
        a[1] = add_wide(a[1], _mm512_maskz_mov_ps(m, s.kl));
        a[2] = add_wide(a[2], _mm512_maskz_mov_ps(m & s.outside, splat(1.0)));
        a[3] = add_wide(a[3], _mm512_maskz_mov_ps(m, h));
    }

    /// The four sums.
    ///
    /// # Safety
    /// The CPU must have AVX-512F.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub unsafe fn sums(&self) -> Sums {
        Sums {
            loss: _mm512_reduce_add_pd(self.0[0]),
            approx_kl: _mm512_reduce_add_pd(self.0[1]),
            clipped: _mm512_reduce_add_pd(self.0[2]),
            entropy: _mm512_reduce_add_pd(self.0[3]),
        }
    }
}

/// The lanes of a block of sixteen starting at sample `i` of `n` that hold samples.
#[inline]
pub fn block_mask(i: usize, n: usize) -> __mmask16 {
    if n - i >= 16 {
        0xffff
    } else {
        ((1u32 << (n - i)) - 1) as __mmask16
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Error of `got` against the exact `want` in f32 ulps at `want`'s binade.
    fn ulps(got: f32, want: f64) -> f64 {
        let binade = ((want.abs().to_bits() >> 52) as i64 - 1023) as i32;
        (got as f64 - want).abs() / 2f64.powi(binade - 23)
    }

    /// Apply a vector function to `xs` sixteen at a time.
    fn lanes(xs: &[f32], f: unsafe fn(__m512) -> __m512) -> Vec<f32> {
        let mut out = vec![0f32; xs.len()];
        for (o, x) in out.chunks_mut(16).zip(xs.chunks(16)) {
            let mut buf = [1f32; 16];
            buf[..x.len()].copy_from_slice(x);
            let mut res = [0f32; 16];
            // SAFETY: called only where the CPU has AVX-512F; the buffers hold 16 floats.
            unsafe { _mm512_storeu_ps(res.as_mut_ptr(), f(_mm512_loadu_ps(buf.as_ptr()))) };
            o.copy_from_slice(&res[..x.len()]);
        }
        out
    }

    /// [`exp_ps`] and [`ln_ps`] against f64 libm on dense sweeps: exp over every result in f32's
    /// normal range (x from −87.3 to 88.7), ln over 10⁻³⁷ … 10³⁸ log-spaced and densely over
    /// [1, 64] (the sums of exponentials it takes in training); the special values by hand.
    #[test]
    fn vector_exp_and_ln_match_libm_within_the_stated_ulps() {
        if !crate::nn::isa::avx512_detected() {
            println!("vector exp/ln: not run (no AVX-512F)");
            return;
        }
        let exp_xs: Vec<f32> = (0..2_000_001).map(|i| -87.3 + 176.0 * i as f32 / 2e6).collect();
        let got = lanes(&exp_xs, exp_ps);
        let (mut e_exp, mut at_exp) = (0.0f64, 0.0f32);
        for (&x, &g) in exp_xs.iter().zip(&got) {
            let u = ulps(g, (x as f64).exp());
            if u > e_exp {
                (e_exp, at_exp) = (u, x);
            }
        }
        let mut ln_xs: Vec<f32> = (0..1_000_001).map(|i| 10f32.powf(-37.0 + 75.0 * i as f32 / 1e6)).collect();
        ln_xs.extend((0..1_000_001).map(|i| 1.0 + 63.0 * i as f32 / 1e6));
        let got = lanes(&ln_xs, ln_ps);
        let (mut e_ln, mut at_ln) = (0.0f64, 0.0f32);
        for (&x, &g) in ln_xs.iter().zip(&got) {
            let want = (x as f64).ln();
            // ln 1 = 0 exactly; elsewhere ulps at the result.
            let u = if want == 0.0 { (g != 0.0) as u8 as f64 * f64::INFINITY } else { ulps(g, want) };
            if u > e_ln {
                (e_ln, at_ln) = (u, x);
            }
        }
        println!(
            "vector exp vs f64 exp: max {e_exp:.2} ulp at x = {at_exp} (bound {EXP_MAX_ULP}); vector ln vs f64 ln: max {e_ln:.2} ulp at x = {at_ln} (bound {LN_MAX_ULP})"
        );
        assert!(e_exp <= EXP_MAX_ULP && e_ln <= LN_MAX_ULP, "exp {e_exp} ulp, ln {e_ln} ulp");
        let special = lanes(&[f32::NAN, 100.0, -200.0, 0.0, f32::INFINITY, f32::NEG_INFINITY], exp_ps);
        assert!(special[0].is_nan());
        assert_eq!(&special[1..], &[f32::INFINITY, 0.0, 1.0, f32::INFINITY, 0.0]);
        assert!(lanes(&[f32::NAN], ln_ps)[0].is_nan());
    }

    /// The KL estimate's series against f64 `expm1(x) − x`, relative, on both sides of the switch.
    #[test]
    fn kl_estimate_keeps_its_precision_near_zero() {
        if !crate::nn::isa::avx512_detected() {
            return;
        }
        let xs: Vec<f32> = (1..=4000).map(|i| (i as f32 - 2000.5) * 1e-3).chain([1e-6, -3e-5, 2.0]).collect();
        /// The estimate as training computes it: from the ratio the kernel already has.
        #[target_feature(enable = "avx512f")]
        unsafe fn kl(v: __m512) -> __m512 {
            expm1_minus_x(v, exp_ps(v))
        }
        let mut worst = 0.0f64;
        for (&x, &g) in xs.iter().zip(&lanes(&xs, kl)) {
            let want = (x as f64).exp_m1() - x as f64;
            worst = worst.max((g as f64 - want).abs() / want);
        }
        println!("vector (eˣ − 1) − x vs f64: max relative error {worst:.2e}");
        assert!(worst < 2e-6, "{worst:e}");
    }
}
