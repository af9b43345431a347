//! The scalar types the networks run in. `f32` is what training uses (with the fast tanh);
//! `f64` exists so the gradient check can compare against finite differences without rounding
//! noise drowning the comparison. Matrix products go through [`super::kernels`]: portable loops for
//! `f64`, the benchmark-chosen back end for `f32`.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A floating-point scalar the MLP can be built over.
pub trait Real:
    Copy
    + Debug
    + Default
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    const ZERO: Self;
    const ONE: Self;
    fn from_f64(x: f64) -> Self;
    fn to_f64(self) -> f64;
    /// The hidden-layer activation: the fast approximation for `f32`, libm for `f64`.
    fn act_tanh(self) -> Self;
    /// [`Real::act_tanh`] over a slice, in place.
    #[inline]
    fn act_tanh_slice(v: &mut [Self]) {
        for x in v.iter_mut() {
            *x = x.act_tanh();
        }
    }
    /// A dense layer: `out = x·Wᵀ + b` (`wt` is `in×out`), then tanh if `tanh`.
    ///
    /// # Safety
    /// `x` is `n×n_in`, `wt` `n_in×n_out`, `bias` `n_out`, `out` `n×n_out`, row-contiguous.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    unsafe fn dense(
        n: usize,
        n_in: usize,
        n_out: usize,
        x: *const Self,
        wt: *const Self,
        bias: *const Self,
        out: *mut Self,
        tanh: bool,
    ) {
        let o = std::slice::from_raw_parts_mut(out, n * n_out);
        let b = std::slice::from_raw_parts(bias, n_out);
        for row in o.chunks_exact_mut(n_out) {
            row.copy_from_slice(b);
        }
        Self::rows(n, n_in, n_out, x, n_in, 1, wt, n_out, out, n_out, true);
        if tanh {
            Self::act_tanh_slice(o);
        }
    }
    /// One Adam update over a whole parameter vector.
    #[inline]
    fn adam_update(
        params: &mut [Self],
        grad: &[Self],
        m: &mut [Self],
        v: &mut [Self],
        k: &super::adam::AdamConsts<Self>,
    ) {
        super::adam::adam_loop(params, grad, m, v, k)
    }
    /// `dprev = (Δ·W) ⊙ (1 − a²)`: Δ `n×n_out`, `w` `n_out×n_in`, `a` and `dprev` `n×n_in`.
    ///
    /// # Safety
    /// Row-contiguous with those shapes; `dprev` aliases nothing else.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    unsafe fn backprop_tanh(
        n: usize,
        n_out: usize,
        n_in: usize,
        delta: *const Self,
        w: *const Self,
        a: *const Self,
        dprev: *mut Self,
    ) {
        Self::rows(n, n_out, n_in, delta, n_out, 1, w, n_in, dprev, n_in, false);
        Self::tanh_backward_slice(
            std::slice::from_raw_parts_mut(dprev, n * n_in),
            std::slice::from_raw_parts(a, n * n_in),
        );
    }
    /// `out[c] = Σ_r x[r][c]` over the rows of a row-major matrix `m` wide (a bias gradient).
    #[inline]
    fn col_sums(x: &[Self], m: usize, out: &mut [Self]) {
        col_sums_loop(x, m, out)
    }
    /// A wide layer's `dwt (n_in×n_out) = Xᵀ·Δ` and bias gradient `db = Σ_r Δ[r]`.
    #[inline]
    fn weight_bias_grad(
        n: usize,
        n_in: usize,
        n_out: usize,
        x: &[Self],
        delta: &[Self],
        dwt: &mut [Self],
        db: &mut [Self],
    ) {
        assert!(x.len() >= n * n_in && delta.len() >= n * n_out && dwt.len() >= n_in * n_out);
        // SAFETY: the slices hold the shapes asserted above.
        unsafe {
            Self::rows(
                n_in,
                n,
                n_out,
                x.as_ptr(),
                1,
                n_in,
                delta.as_ptr(),
                n_out,
                dwt.as_mut_ptr(),
                n_out,
                false,
            )
        };
        Self::col_sums(&delta[..n * n_out], n_out, &mut db[..n_out]);
    }
    /// `d ← d·(1 − a²)` elementwise.
    #[inline]
    fn tanh_backward_slice(d: &mut [Self], a: &[Self]) {
        for (x, &y) in d.iter_mut().zip(a) {
            *x *= Self::ONE - y * y;
        }
    }
    /// `dst (cols×rows) = srcᵀ` for a row-major `rows×cols` `src`: a copy, so every
    /// implementation gives the same bits.
    #[inline]
    fn transpose(src: &[Self], rows: usize, cols: usize, dst: &mut [Self]) {
        transpose_loop(src, rows, cols, dst)
    }
    /// One layer of [`super::Mlp::forward_rows`] for the `n` rows of `x` into `y`, through a SIMD
    /// kernel that has [`super::Mlp::forward_one`]'s bits, when this type has one for this CPU.
    /// `false` (nothing written) means there is none and the portable loop runs.
    #[inline]
    fn rows_layer_exact(
        _layer: &super::rows::Layer<'_, Self>,
        _n: usize,
        _x: &[Self],
        _y: &mut [Self],
    ) -> bool {
        false
    }
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn sqrt(self) -> Self;
    /// `C = [C +] A·B`, B and C row-contiguous (see [`super::kernels`]).
    ///
    /// # Safety
    /// As [`super::kernels::rows_portable`].
    #[allow(clippy::too_many_arguments)]
    #[inline]
    unsafe fn rows(
        rows: usize,
        inner: usize,
        m: usize,
        a: *const Self,
        rsa: usize,
        csa: usize,
        b: *const Self,
        ldb: usize,
        c: *mut Self,
        ldc: usize,
        accumulate: bool,
    ) {
        super::kernels::rows_portable(rows, inner, m, a, rsa, csa, b, ldb, c, ldc, accumulate)
    }
    /// `C[r][o] = [C +] Σ_j A[r][j]·Bt[o][j]`.
    ///
    /// # Safety
    /// As [`super::kernels::dot_portable`].
    #[allow(clippy::too_many_arguments)]
    #[inline]
    unsafe fn dot(
        rows: usize,
        m: usize,
        inner: usize,
        a: *const Self,
        lda: usize,
        bt: *const Self,
        ldbt: usize,
        c: *mut Self,
        ldc: usize,
        accumulate: bool,
    ) {
        super::kernels::dot_portable(rows, m, inner, a, lda, bt, ldbt, c, ldc, accumulate)
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    #[inline]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline]
    fn act_tanh(self) -> Self {
        super::tanh::fast_tanh(self)
    }
    #[inline]
    fn act_tanh_slice(v: &mut [Self]) {
        super::tanh::tanh_in_place(v)
    }
    #[inline]
    fn tanh_backward_slice(d: &mut [Self], a: &[Self]) {
        super::tanh::tanh_backward_in_place(d, a)
    }
    #[inline]
    unsafe fn backprop_tanh(
        n: usize,
        n_out: usize,
        n_in: usize,
        delta: *const Self,
        w: *const Self,
        a: *const Self,
        dprev: *mut Self,
    ) {
        super::kernels::backprop_tanh_f32(n, n_out, n_in, delta, w, a, dprev)
    }
    #[inline]
    fn col_sums(x: &[Self], m: usize, out: &mut [Self]) {
        #[cfg(target_arch = "x86_64")]
        if super::isa::avx512_available() {
            // SAFETY: the CPU has AVX-512F (checked above).
            unsafe { col_sums_avx512(x, m, out) };
            return;
        }
        col_sums_loop(x, m, out)
    }
    #[inline]
    fn rows_layer_exact(layer: &super::rows::Layer<'_, Self>, n: usize, x: &[Self], y: &mut [Self]) -> bool {
        #[cfg(target_arch = "x86_64")]
        if super::isa::avx512_available() {
            // SAFETY: the CPU has AVX-512F (checked above).
            unsafe { super::rows_avx512::layer(layer, n, x, y) };
            return true;
        }
        let _ = (layer, n, x, y);
        false
    }
    #[inline]
    fn weight_bias_grad(
        n: usize,
        n_in: usize,
        n_out: usize,
        x: &[Self],
        delta: &[Self],
        dwt: &mut [Self],
        db: &mut [Self],
    ) {
        assert!(x.len() >= n * n_in && delta.len() >= n * n_out && dwt.len() >= n_in * n_out);
        assert!(db.len() >= n_out);
        // SAFETY: the slices hold the shapes asserted above.
        unsafe {
            super::kernels::weight_bias_grad_f32(
                n,
                n_in,
                n_out,
                x.as_ptr(),
                delta.as_ptr(),
                dwt.as_mut_ptr(),
                db.as_mut_ptr(),
            )
        }
    }
    #[inline]
    fn transpose(src: &[Self], rows: usize, cols: usize, dst: &mut [Self]) {
        assert!(src.len() >= rows * cols && dst.len() >= rows * cols);
        // Gather offsets are i32 element indices: the whole matrix must be addressable by them.
        #[cfg(target_arch = "x86_64")]
        if super::isa::avx512_available() && rows.is_multiple_of(16) && rows * cols < 1 << 28 {
            // SAFETY: the CPU has AVX-512F (checked above); both slices hold rows×cols values.
            unsafe { transpose_avx512(src, rows, cols, dst) };
            return;
        }
        transpose_loop(src, rows, cols, dst)
    }
    #[inline]
    fn adam_update(
        params: &mut [Self],
        grad: &[Self],
        m: &mut [Self],
        v: &mut [Self],
        k: &super::adam::AdamConsts<Self>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if super::isa::avx512_available() {
            // SAFETY: the CPU has AVX-512F (checked above).
            unsafe { adam_avx512(params, grad, m, v, k) };
            return;
        }
        super::adam::adam_loop(params, grad, m, v, k)
    }
    #[inline]
    unsafe fn dense(
        n: usize,
        n_in: usize,
        n_out: usize,
        x: *const Self,
        wt: *const Self,
        bias: *const Self,
        out: *mut Self,
        tanh: bool,
    ) {
        super::kernels::dense_f32(n, n_in, n_out, x, wt, bias, out, tanh)
    }
    #[inline]
    fn exp(self) -> Self {
        f32::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        f32::ln(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline]
    unsafe fn rows(
        rows: usize,
        inner: usize,
        m: usize,
        a: *const Self,
        rsa: usize,
        csa: usize,
        b: *const Self,
        ldb: usize,
        c: *mut Self,
        ldc: usize,
        accumulate: bool,
    ) {
        use super::kernels::{backend, rows_with};
        rows_with(backend(), rows, inner, m, a, rsa, csa, b, ldb, c, ldc, accumulate)
    }
    #[inline]
    unsafe fn dot(
        rows: usize,
        m: usize,
        inner: usize,
        a: *const Self,
        lda: usize,
        bt: *const Self,
        ldbt: usize,
        c: *mut Self,
        ldc: usize,
        accumulate: bool,
    ) {
        use super::kernels::{backend, dot_with};
        dot_with(backend(), rows, m, inner, a, lda, bt, ldbt, c, ldc, accumulate)
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn act_tanh(self) -> Self {
        f64::tanh(self)
    }
    #[inline]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// Adam's elementwise update in AVX-512 intrinsics: [`super::adam::adam_loop`]'s formula, not
/// its bits (FMA and an approximate reciprocal; tested against f64 Adam in `adam.rs`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn adam_avx512(
    params: &mut [f32],
    grad: &[f32],
    m: &mut [f32],
    v: &mut [f32],
    k: &super::adam::AdamConsts<f32>,
) {
    // The moments in FMA, and the division by `√v̂ + eps` as `rcp14` plus one Newton step
    // (relative error ≈ 2⁻²³): `vdivps` and `vsqrtps` share one unpipelined divider, and the
    // two were most of Adam's cost (≈ 3 % of a minibatch step). The square root likewise, as
    // `v·rsqrt14(v)` with one Newton step (zero where v is). The gradient is first scaled by
    // `grad_scale` (rounded as a stored product would be). The last partial vector runs the
    // same formula under a mask.
    use std::arch::x86_64::*;
    let n = params.len();
    assert!(grad.len() == n && m.len() == n && v.len() == n);
    let s = _mm512_set1_ps;
    let (b1, b2, c1, c2) = (s(k.b1), s(k.b2), s(k.c1), s(k.c2));
    let (step, inv_sqrt_bc2, eps, two) = (s(k.step), s(k.inv_sqrt_bc2), s(k.eps), s(2.0));
    let (grad_scale, half, three_halves) = (s(k.grad_scale), s(0.5), s(1.5));
    let (pp, gp, mp, vp) = (params.as_mut_ptr(), grad.as_ptr(), m.as_mut_ptr(), v.as_mut_ptr());
    let mut i = 0;
    while i < n {
        let mask: __mmask16 = if n - i >= 16 { 0xffff } else { ((1u32 << (n - i)) - 1) as __mmask16 };
        let g = _mm512_mul_ps(_mm512_maskz_loadu_ps(mask, gp.add(i)), grad_scale);
        let mi = _mm512_fmadd_ps(c1, g, _mm512_mul_ps(b1, _mm512_maskz_loadu_ps(mask, mp.add(i))));
        let vi = _mm512_fmadd_ps(
            _mm512_mul_ps(c2, g),
            g,
            _mm512_mul_ps(b2, _mm512_maskz_loadu_ps(mask, vp.add(i))),
        );
        let positive = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(vi, _mm512_setzero_ps());
        let y = _mm512_rsqrt14_ps(vi);
        let y =
            _mm512_mul_ps(y, _mm512_fnmadd_ps(_mm512_mul_ps(half, vi), _mm512_mul_ps(y, y), three_halves));
        let d = _mm512_fmadd_ps(_mm512_maskz_mul_ps(positive, vi, y), inv_sqrt_bc2, eps);
        let r = _mm512_rcp14_ps(d);
        let r = _mm512_mul_ps(r, _mm512_fnmadd_ps(d, r, two));
        let p = _mm512_fnmadd_ps(_mm512_mul_ps(step, mi), r, _mm512_maskz_loadu_ps(mask, pp.add(i)));
        _mm512_mask_storeu_ps(mp.add(i), mask, mi);
        _mm512_mask_storeu_ps(vp.add(i), mask, vi);
        _mm512_mask_storeu_ps(pp.add(i), mask, p);
        i += 16;
    }
}

/// The plain transpose: one element at a time.
#[inline(always)]
fn transpose_loop<T: Copy>(src: &[T], rows: usize, cols: usize, dst: &mut [T]) {
    for r in 0..rows {
        for c in 0..cols {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
}

/// Each output row (one input column) built sixteen source rows at a time by one gather: the
/// scalar loop spent ~2.5 µs per 64×64 weight in every backward pass, ~3 % of a step.
/// `rows` must be a multiple of 16 and `rows × cols` below 2²⁸ (i32 offsets).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn transpose_avx512(src: &[f32], rows: usize, cols: usize, dst: &mut [f32]) {
    use std::arch::x86_64::*;
    let step = cols as i32;
    let idx = _mm512_mullo_epi32(
        _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
        _mm512_set1_epi32(step),
    );
    let (s, d) = (src.as_ptr(), dst.as_mut_ptr());
    for c in 0..cols {
        for r0 in (0..rows).step_by(16) {
            let v = _mm512_i32gather_ps::<4>(idx, s.add(r0 * cols + c));
            _mm512_storeu_ps(d.add(c * rows + r0), v);
        }
    }
}

/// Row-by-row column sums: each column is added in row order from zero, whatever the vector
/// width. Columns are summed `W` at a time in a fixed-size local array, which the compiler keeps
/// in registers (summing into `out` chained every add through a store and a reload).
#[inline(always)]
fn col_sums_loop<T: Real>(x: &[T], m: usize, out: &mut [T]) {
    let mut c0 = 0;
    while c0 < m {
        c0 += match m - c0 {
            64.. => col_block::<T, 64>(x, m, c0, out),
            16.. => col_block::<T, 16>(x, m, c0, out),
            4.. => col_block::<T, 4>(x, m, c0, out),
            _ => col_block::<T, 1>(x, m, c0, out),
        };
    }
}

/// Sums of columns `c0 .. c0 + W` into `out`; returns `W`.
#[inline(always)]
fn col_block<T: Real, const W: usize>(x: &[T], m: usize, c0: usize, out: &mut [T]) -> usize {
    let mut acc = [T::ZERO; W];
    for row in x.chunks_exact(m) {
        let cols: &[T; W] = row[c0..c0 + W].try_into().expect("W columns");
        for (g, &d) in acc.iter_mut().zip(cols) {
            *g += d;
        }
    }
    out[c0..c0 + W].copy_from_slice(&acc);
    W
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn col_sums_avx512(x: &[f32], m: usize, out: &mut [f32]) {
    col_sums_loop(x, m, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The register-blocked column sums give the bits of adding each row into the output in
    /// turn from zero (the order the gradient pins were recorded with), on the MLP's widths and
    /// awkward ones, through the dispatched f32 path (AVX-512 where available).
    /// The dispatched transpose (gathers with AVX-512 where the shape fits) against the plain
    /// loop, bit for bit, on the MLP's weight shapes and awkward ones.
    #[test]
    fn transpose_matches_the_loop() {
        for (rows, cols) in [(64usize, 64usize), (64, 2), (2, 64), (16, 1), (48, 33), (5, 7)] {
            let src: Vec<f32> = (0..rows * cols).map(|i| i as f32 * 0.37 - 11.0).collect();
            let (mut got, mut want) = (vec![f32::NAN; rows * cols], vec![0.0f32; rows * cols]);
            <f32 as Real>::transpose(&src, rows, cols, &mut got);
            transpose_loop(&src, rows, cols, &mut want);
            assert!(got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "{rows}×{cols}");
        }
    }

    #[test]
    fn col_sums_match_row_by_row_addition_bit_for_bit() {
        for m in [1usize, 2, 3, 16, 64, 65, 130] {
            let rows = 257;
            let x: Vec<f32> = (0..rows * m).map(|i| ((i * 7919 % 1009) as f32 - 504.0) * 1.37e-3).collect();
            let mut want = vec![0.0f32; m];
            for row in x.chunks_exact(m) {
                for (w, &v) in want.iter_mut().zip(row) {
                    *w += v;
                }
            }
            let mut got = vec![f32::NAN; m];
            <f32 as Real>::col_sums(&x, m, &mut got);
            let same = got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "m = {m}: {got:?} vs {want:?}");
        }
    }
}
