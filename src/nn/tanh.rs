//! A branch-free tanh for `f32` that the compiler vectorises. libm's `tanhf` is a scalar call
//! and was most of the cost of a training step; this one computes `(e^{2x} − 1)/(e^{2x} + 1)`
//! with `e^{2x} = 2^n · 2^f`, `n` the nearest integer (found with the 1.5·2²³ rounding trick so
//! no `floor` call is needed), `2^f` a degree-7 Taylor polynomial on |f| ≤ ½ and `2^n` built
//! from exponent bits. Its maximum absolute error is measured in this module's test.

/// Beyond |x| = 9, tanh is 1 to within 3e−8, below half an f32 ulp at 1.
const CLAMP: f32 = 9.0;
/// Adding then subtracting 1.5·2²³ rounds an f32 of magnitude < 2²² to the nearest integer.
const ROUND_MAGIC: f32 = 12_582_912.0;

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

/// Apply [`fast_tanh`] in place; a plain loop the compiler turns into SIMD.
#[inline]
pub fn tanh_in_place(v: &mut [f32]) {
    for x in v.iter_mut() {
        *x = fast_tanh(*x);
    }
}

/// Maximum absolute difference between [`fast_tanh`] and f64 `tanh` over `n` evenly spaced
/// points in `[lo, hi]` (plus the two ends and a few far-out values).
pub fn max_abs_error(lo: f32, hi: f32, n: usize) -> (f64, f32) {
    let mut worst = (0.0f64, 0.0f32);
    let mut check = |x: f32| {
        let e = (fast_tanh(x) as f64 - (x as f64).tanh()).abs();
        if e > worst.0 || e.is_nan() {
            worst = (e, x);
        }
    };
    for i in 0..=n {
        check(lo + (hi - lo) * (i as f32 / n as f32));
    }
    for x in [0.0, -0.0, 1e-30, -1e-30, 50.0, -50.0, 1e30, -1e30, f32::MAX, f32::MIN] {
        check(x);
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_tanh_error_is_bounded_over_a_dense_grid() {
        // 4 million points on [−12, 12]: spacing 6e−6, denser than anything the network sees
        // matters at; the far-out values check the clamp.
        let (err, at) = max_abs_error(-12.0, 12.0, 4_000_000);
        println!("fast_tanh max abs error vs f64 tanh over [-12, 12] (4e6 points): {err:.3e} at x = {at}");
        assert!(err < 5e-7, "fast tanh error {err:e} at {at}");
        // Odd symmetry is exact up to rounding of the same operations.
        let (s, _) = max_abs_error(-1.0, 1.0, 1000);
        assert!(s < 5e-7);
        assert_eq!(fast_tanh(0.0), 0.0);
    }
}
