//! A branch-free tanh for `f32` that the compiler vectorises. libm's `tanhf` is a scalar call
//! and was most of the cost of a training step; this one computes `(e^{2x} − 1)/(e^{2x} + 1)`
//! with `e^{2x} = 2^n · 2^f`, `n` the nearest integer (found with the 1.5·2²³ rounding trick so
//! no `floor` call is needed), `2^f` a degree-7 Taylor polynomial on |f| ≤ ½ and `2^n` built
//! from exponent bits. Its maximum absolute error is measured in this module's test.

/// Beyond |x| = 9, tanh is 1 to within 3e−8, below half an f32 ulp at 1.
pub(super) const CLAMP: f32 = 9.0;
/// Adding then subtracting 1.5·2²³ rounds an f32 of magnitude < 2²² to the nearest integer.
pub(super) const ROUND_MAGIC: f32 = 12_582_912.0;

/// tanh(x) to within a few 1e−7 absolute (see the test for the measured bound).
#[inline(always)]
pub fn fast_tanh(x: f32) -> f32 {
    let x = x.clamp(-CLAMP, CLAMP);
    // 2x·log2(e): e^{2x} = 2^t.
    let t = x * 2.885_39;
    let shifted = t + ROUND_MAGIC;
    let n = shifted - ROUND_MAGIC;
    // The integer sits in the low mantissa bits of `shifted`.
    let ni = (shifted.to_bits() as i32).wrapping_sub(ROUND_MAGIC.to_bits() as i32);
    let g = (t - n) * std::f32::consts::LN_2;
    // e^g for |g| ≤ ln2/2, Horner form of the Taylor series to g⁷ (truncation < 6e−9 relative).
    let p = 1.0
        + g * (1.0
            + g * (0.5
                + g * (1.0 / 6.0
                    + g * (1.0 / 24.0 + g * (1.0 / 120.0 + g * (1.0 / 720.0 + g * (1.0 / 5040.0)))))));
    let scale = f32::from_bits(((ni + 127) as u32) << 23);
    let e = p * scale;
    (e - 1.0) / (e + 1.0)
}

/// tanh over a slice, in place. Without AVX-512 this is [`fast_tanh`] element by element (a
/// plain loop the compiler turns into SIMD; no FMA is formed, so it gives `fast_tanh`'s bits on
/// every instruction set). With AVX-512 it is the intrinsics kernel below, which is *not*
/// bit-identical to `fast_tanh`: its polynomial is shorter and runs in FMA, and the division is
/// `rcp14` plus a Newton step. Both errors against f64 `tanh` are measured in this module's test
/// ([`max_abs_error`]); code that must match `forward_one` bit for bit (the batched basin rows)
/// calls `fast_tanh` itself.
#[inline]
pub fn tanh_in_place(v: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if super::isa::avx512_available() {
        // SAFETY: the CPU has AVX-512F (checked above).
        unsafe { tanh_avx512(v) };
        return;
    }
    tanh_loop(v);
}

#[inline(always)]
fn tanh_loop(v: &mut [f32]) {
    for x in v.iter_mut() {
        *x = fast_tanh(*x);
    }
}

/// The same reduction sixteen lanes at a time with AVX-512 intrinsics, the final division
/// replaced by `rcp14` plus one Newton step (the division was most of the cost) and `2^f`
/// evaluated directly as a degree-6 polynomial in FMA (see [`tanh16`]). Its error is measured
/// separately in the test.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn tanh_avx512(v: &mut [f32]) {
    use std::arch::x86_64::*;
    let n = v.len();
    let p = v.as_mut_ptr();
    let mut i = 0;
    while i + 16 <= n {
        _mm512_storeu_ps(p.add(i), tanh16(_mm512_loadu_ps(p.add(i))));
        i += 16;
    }
    if i < n {
        let mask: __mmask16 = (1u32 << (n - i)).wrapping_sub(1) as __mmask16;
        let x = _mm512_maskz_loadu_ps(mask, p.add(i));
        _mm512_mask_storeu_ps(p.add(i), mask, tanh16(x));
    }
}

/// `(ln 2)^k / k!` for k = 0..=6: the Taylor coefficients of `2^f` (rounded to f32).
#[cfg(target_arch = "x86_64")]
const EXP2_TAYLOR: [f32; 7] =
    [1.0, std::f32::consts::LN_2, 0.240_226_5, 0.055_504_11, 0.009_618_129, 0.001_333_355_8, 0.000_154_035_3];

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
pub(crate) unsafe fn tanh16(x: std::arch::x86_64::__m512) -> std::arch::x86_64::__m512 {
    tanh16_with::<6, true>(x)
}

/// A cheaper [`tanh16`] for [`super::screen`]'s later hidden layers, whose error bound can
/// afford about 1e−4: `2^f` to degree 4 (truncation below 4.3e−5 relative) and `rcp14` without
/// the Newton step (2⁻¹⁴ relative), four vector operations fewer. Its error over every f32 is
/// checked in `screen`'s tests against `screen::TANH16_ROUGH_ERROR`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
pub(crate) unsafe fn tanh16_rough(x: std::arch::x86_64::__m512) -> std::arch::x86_64::__m512 {
    tanh16_with::<4, false>(x)
}

/// The sixteen-lane tanh with `2^f` to degree `DEGREE` and, if `NEWTON`, one Newton step on
/// the reciprocal.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn tanh16_with<const DEGREE: usize, const NEWTON: bool>(
    x: std::arch::x86_64::__m512,
) -> std::arch::x86_64::__m512 {
    use std::arch::x86_64::*;
    let s = _mm512_set1_ps;
    // NaN stays NaN: max/min return their second operand when either is NaN.
    let x = _mm512_min_ps(s(CLAMP), _mm512_max_ps(s(-CLAMP), x));
    let t = _mm512_mul_ps(x, s(2.885_39));
    // n = t rounded to the nearest integer (ties to even, as the scalar path's magic-number
    // addition; 0x08 = nearest, no precision exception): one instruction instead of two.
    let n = _mm512_roundscale_ps::<0x08>(t);
    // 2^f for |f| ≤ ½ straight from f: the Taylor series of e^{f·ln2} to f⁶ (coefficients
    // (ln2)^k/k!), whose truncation is below 1.2e−7 relative, i.e. 6e−8 in tanh (|∂tanh/∂e·e| ≤ ½).
    // Against the scalar path's degree 7 in g = f·ln2 this drops the multiply by ln2 and one FMA
    // (2 of 24 vector operations; tanh is about a tenth of a minibatch step).
    let f = _mm512_sub_ps(t, n);
    let mut q = s(EXP2_TAYLOR[DEGREE]);
    for &c in EXP2_TAYLOR[..DEGREE].iter().rev() {
        q = _mm512_fmadd_ps(q, f, s(c));
    }
    // e = q·2ⁿ exactly (|n| ≤ 26: no overflow or underflow), one `scalef` where building 2ⁿ
    // from exponent bits took an integer subtract, add, shift and a multiply. The same bits as
    // that construction; tanh was ≈ 12 % of a minibatch step and is bound by the vector ops.
    let e = _mm512_scalef_ps(q, n);
    let num = _mm512_sub_ps(e, s(1.0));
    let den = _mm512_add_ps(e, s(1.0));
    let r = _mm512_rcp14_ps(den);
    let r = if NEWTON { _mm512_mul_ps(r, _mm512_fnmadd_ps(den, r, s(2.0))) } else { r };
    _mm512_mul_ps(num, r)
}

/// `d ← d·(1 − a²)`: the gradient through a tanh whose output was `a`. Multiversioned as
/// [`tanh_in_place`], with the same exactness.
#[inline]
pub fn tanh_backward_in_place(d: &mut [f32], a: &[f32]) {
    #[cfg(target_arch = "x86_64")]
    if super::isa::avx512_available() {
        // SAFETY: the CPU has AVX-512F (checked above).
        unsafe { dtanh_avx512(d, a) };
        return;
    }
    dtanh_loop(d, a);
}

#[inline(always)]
fn dtanh_loop(d: &mut [f32], a: &[f32]) {
    for (x, &y) in d.iter_mut().zip(a) {
        *x *= 1.0 - y * y;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn dtanh_avx512(d: &mut [f32], a: &[f32]) {
    dtanh_loop(d, a);
}

/// Maximum absolute difference from f64 `tanh` over `n + 1` evenly spaced points in `[lo, hi]`
/// plus a few far-out values: `(scalar fast_tanh error, its x, slice path error, its x)`. The
/// slice path is what the network runs ([`tanh_in_place`], AVX-512 where available).
pub fn max_abs_error(lo: f32, hi: f32, n: usize) -> (f64, f32, f64, f32) {
    let mut xs: Vec<f32> = (0..=n).map(|i| lo + (hi - lo) * (i as f32 / n as f32)).collect();
    xs.extend([0.0, -0.0, 1e-30, -1e-30, 50.0, -50.0, 1e30, -1e30, f32::MAX, f32::MIN]);
    let mut ys = xs.clone();
    tanh_in_place(&mut ys);
    let (mut scalar, mut slice) = ((0.0f64, 0.0f32), (0.0f64, 0.0f32));
    for (&x, &y) in xs.iter().zip(&ys) {
        let exact = (x as f64).tanh();
        let e = (fast_tanh(x) as f64 - exact).abs();
        if e > scalar.0 || e.is_nan() {
            scalar = (e, x);
        }
        let e = (y as f64 - exact).abs();
        if e > slice.0 || e.is_nan() {
            slice = (e, x);
        }
    }
    (scalar.0, scalar.1, slice.0, slice.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_tanh_error_is_bounded_over_a_dense_grid() {
        // 4 million points on [−12, 12]: spacing 6e−6, denser than anything the network sees
        // matters at; the far-out values check the clamp.
        let (err, at, serr, sat) = max_abs_error(-12.0, 12.0, 4_000_000);
        println!("fast tanh max abs error vs f64 tanh over [-12, 12] (4e6 points): scalar {err:.3e} at x = {at}, slice path {serr:.3e} at x = {sat} (AVX-512: {})", super::super::isa::avx512_available());
        assert!(err < 5e-7, "fast tanh error {err:e} at {at}");
        assert!(serr < 5e-7, "slice tanh error {serr:e} at {sat}");
        assert_eq!(fast_tanh(0.0), 0.0);
        // NaN is not hidden by the clamp, on either path; odd lengths exercise the masked tail.
        let mut v = [f32::NAN, 0.5, -0.5];
        tanh_in_place(&mut v);
        assert!(v[0].is_nan() && fast_tanh(f32::NAN).is_nan());
        assert!((v[1] + v[2]).abs() < 1e-7 && (v[1] as f64 - 0.5f64.tanh()).abs() < 5e-7);
    }

    /// The AVX-512 kernel called directly wherever the CPU has it (so the `POLEBENCH_NO_AVX512`
    /// pass checks it too), against f64 `tanh` on the same dense grid, with a masked tail.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn avx512_kernel_error_is_bounded() {
        if !super::super::isa::avx512_detected() {
            println!("tanh16: not run (no AVX-512F on this CPU)");
            return;
        }
        let n = 4_000_001;
        let xs: Vec<f32> = (0..n).map(|i| -12.0 + 24.0 * (i as f32 / (n - 1) as f32)).collect();
        let mut ys = xs.clone();
        // SAFETY: the CPU has AVX-512F (checked above).
        unsafe { tanh_avx512(&mut ys) };
        let (worst, at) = xs.iter().zip(&ys).fold((0.0f64, 0.0f32), |w, (&x, &y)| {
            let e = (y as f64 - (x as f64).tanh()).abs();
            if e > w.0 || e.is_nan() {
                (e, x)
            } else {
                w
            }
        });
        println!(
            "tanh16 (AVX-512) max abs error vs f64 tanh over [-12, 12] (4e6 points): {worst:.3e} at x = {at}"
        );
        assert!(worst < 3e-7, "tanh16 error {worst:e} at {at}");
    }
}
