//! The AVX-512 layer of [`super::Mlp::forward_rows`] for `f32`, with exactly the arithmetic of
//! [`super::Mlp::forward_one`]: each output is its bias plus `x[k]·w[k][o]` added in order of `k`
//! (a multiply then an add, never a fused multiply-add), then [`super::tanh::fast_tanh`]'s
//! operations sixteen lanes at a time ([`fast_tanh16`]). Every lane does what the scalar code
//! does to one element, so the bits are the portable loop's (tested in `rows`).
//!
//! Why this is faster than the portable loop the compiler vectorises: [`ROWS`] rows × [`VECS`]
//! output vectors are sixteen independent accumulator chains held in registers (the portable
//! loop keeps four, so every add waits for the previous one), the tanh runs on the accumulators
//! before they are stored, and the narrow output layer puts sixteen rows in the lanes.

use super::rows::Layer;
use super::tanh::CLAMP;
use std::arch::x86_64::*;

/// f32 lanes of one AVX-512 vector.
const LANES: usize = 16;
/// Rows accumulated together: each weight vector loaded serves this many rows.
const ROWS: usize = 4;
/// Output vectors accumulated together per row (64 outputs: a 4-64-64 network's hidden width).
const VECS: usize = 4;
/// Output layers at most this wide take [`narrow`] (sixteen rows in the lanes).
const NARROW: usize = 4;

/// `y = x·wt + bias` for the `n` rows of `x` (`n × n_in`), then [`fast_tanh16`] if the layer
/// says so; `wt` is `n_in × n_out`, `y` is `n × n_out`, all row-major.
///
/// # Safety
/// The CPU has AVX-512F.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn layer(layer: &Layer<'_, f32>, n: usize, x: &[f32], y: &mut [f32]) {
    layer_as::<EXACT>(layer, n, x, y)
}

/// How a kernel computes `acc + x·w` and the hidden tanh: [`EXACT`] is `forward_one`'s
/// arithmetic; the other two are for [`super::screen`], which bounds how far they can move the
/// outputs.
pub(super) type Arith = u8;
/// A multiply then an add, and [`fast_tanh16`]: the bits of the portable loop.
pub(super) const EXACT: Arith = 0;
/// A multiply then an add, and [`super::tanh::tanh16`] (FMA polynomial, no division; within
/// [`super::screen::TANH16_ERROR`] of tanh).
pub(super) const EXACT_SUMS: Arith = 1;
/// One fused multiply-add (one rounding instead of two), and [`super::tanh::tanh16_rough`]
/// (within [`super::screen::TANH16_ROUGH_ERROR`] of tanh).
pub(super) const FUSED: Arith = 2;
/// [`EXACT_SUMS`]' sums and ReLU, `max(0, v)` (exact; NaN passes), for [`super::chain`].
pub(super) const EXACT_SUMS_RELU: Arith = 3;
/// [`FUSED`]'s sums and ReLU.
pub(super) const FUSED_RELU: Arith = 4;

/// [`layer`] with the arithmetic `A` (see [`Arith`]).
///
/// # Safety
/// The CPU has AVX-512F.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn layer_as<const A: Arith>(layer: &Layer<'_, f32>, n: usize, x: &[f32], y: &mut [f32]) {
    let Layer { wt, bias, n_in, n_out, tanh } = *layer;
    assert!(wt.len() >= n_in * n_out && bias.len() >= n_out && x.len() >= n * n_in && y.len() >= n * n_out);
    let (x, y) = (x.as_ptr(), y.as_mut_ptr());
    if (1..=NARROW).contains(&n_out) && n_in > 0 && n_in * LANES <= i32::MAX as usize {
        return narrow::<A>(wt, bias, n_in, n_out, n, x, y, tanh);
    }
    rows_of::<A>(layer, n, x, |r| Out::Store(y.add(r * n_out)), tanh);
}

/// `acc + x·w` as the arithmetic `A` computes it.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn mul_add<const A: Arith>(acc: __m512, x: __m512, w: __m512) -> __m512 {
    if A == FUSED || A == FUSED_RELU {
        _mm512_fmadd_ps(x, w, acc)
    } else {
        _mm512_add_ps(acc, _mm512_mul_ps(x, w))
    }
}

/// The hidden activation as the arithmetic `A` computes it.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn activation<const A: Arith>(v: __m512) -> __m512 {
    match A {
        EXACT => fast_tanh16(v),
        EXACT_SUMS => super::tanh::tanh16(v),
        // `max` returns its second operand when either is NaN: a NaN sum stays NaN.
        EXACT_SUMS_RELU | FUSED_RELU => _mm512_max_ps(_mm512_setzero_ps(), v),
        _ => super::tanh::tanh16_rough(v),
    }
}

/// A hidden layer and the output difference after it, for [`super::screen`]: `d[r] += Σ_o u[o]
/// · tanh16_rough(y[r][o])` where `y` is the layer's fused sums (`hidden.tanh` must be set), the dot
/// product taken from the registers the sums are in (a multiply, `VECS − 1` fused multiply-adds
/// and a sixteen-lane tree sum per group of [`VECS`] vectors, then one add per group: at most
/// `n_out + 10` roundings per term, however wide). `d` holds the output bias on entry.
///
/// # Safety
/// The CPU has AVX-512F.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn hidden_difference(
    hidden: &Layer<'_, f32>,
    u: &[f32],
    n: usize,
    x: &[f32],
    d: &mut [f32],
) {
    let Layer { wt, bias, n_in, n_out, tanh } = *hidden;
    assert!(tanh && wt.len() >= n_in * n_out && bias.len() >= n_out && u.len() >= n_out);
    assert!(x.len() >= n * n_in && d.len() >= n);
    let (x, u, d) = (x.as_ptr(), u.as_ptr(), d.as_mut_ptr());
    rows_of::<FUSED>(hidden, n, x, |r| Out::Dot { u, d: d.add(r) }, true);
}

/// Every row of a layer, [`ROWS`] at a time, with the outputs across the lanes (any width:
/// [`layer_as`] sends the narrow ones to [`narrow`] first); `out(r)` is where row `r`'s results go.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn rows_of<const A: Arith>(
    layer: &Layer<'_, f32>,
    n: usize,
    x: *const f32,
    out: impl Fn(usize) -> Out,
    tanh: bool,
) {
    let Layer { wt, bias, n_in, n_out, .. } = *layer;
    let at = |r: usize| Rows {
        wt: wt.as_ptr(),
        bias: bias.as_ptr(),
        n_in,
        n_out,
        x: x.add(r * n_in),
        out: out(r),
    };
    let whole = n / ROWS * ROWS;
    let mut r = 0;
    while r < whole {
        wide::<ROWS, A>(at(r), tanh);
        r += ROWS;
    }
    while r < n {
        wide::<1, A>(at(r), tanh);
        r += 1;
    }
}

/// Where a block of rows' results go.
#[derive(Clone, Copy)]
enum Out {
    /// Row `r`'s output `o` to `y[r·n_out + o]`.
    Store(*mut f32),
    /// Row `r`'s outputs dotted with `u` and added to `d[r]`.
    Dot { u: *const f32, d: *mut f32 },
}

impl Out {
    /// The same sink from output column `o0` on.
    unsafe fn at_column(self, o0: usize) -> Out {
        match self {
            Out::Store(y) => Out::Store(y.add(o0)),
            Out::Dot { u, d } => Out::Dot { u: u.add(o0), d },
        }
    }
}

/// A block of rows' operands, their first row already added to `x` and `out`.
#[derive(Clone, Copy)]
struct Rows {
    wt: *const f32,
    bias: *const f32,
    n_in: usize,
    n_out: usize,
    x: *const f32,
    out: Out,
}

/// `R` rows of any width: the outputs in groups of up to [`VECS`] vectors, the last vector
/// masked when `n_out` is not a multiple of [`LANES`].
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn wide<const R: usize, const A: Arith>(rows: Rows, tanh: bool) {
    let Rows { wt, bias, n_in, n_out, x, out } = rows;
    let vectors = n_out.div_ceil(LANES);
    let mut v0 = 0;
    while v0 < vectors {
        let g = (vectors - v0).min(VECS);
        let o0 = v0 * LANES;
        let tail = n_out - (o0 + (g - 1) * LANES);
        let last: __mmask16 = if tail >= LANES { !0 } else { ((1u32 << tail) - 1) as __mmask16 };
        let at = Block { wt: wt.add(o0), bias: bias.add(o0), n_in, n_out, x, out: out.at_column(o0), last };
        match g {
            1 => block::<R, 1, A>(at, tanh),
            2 => block::<R, 2, A>(at, tanh),
            3 => block::<R, 3, A>(at, tanh),
            _ => block::<R, VECS, A>(at, tanh),
        }
        v0 += g;
    }
}

/// Where one block's operands are: its first output column already added to `wt`, `bias`, `out`.
#[derive(Clone, Copy)]
struct Block {
    wt: *const f32,
    bias: *const f32,
    n_in: usize,
    n_out: usize,
    x: *const f32,
    out: Out,
    /// Lanes of the block's last vector that are outputs.
    last: __mmask16,
}

/// `R` rows × `G` output vectors, `R·G` accumulators in registers, each summed in order of `k`.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn block<const R: usize, const G: usize, const A: Arith>(b: Block, tanh: bool) {
    let mask = |g: usize| if g + 1 == G { b.last } else { !0 };
    let mut acc = [[_mm512_setzero_ps(); G]; R];
    for g in 0..G {
        let v = _mm512_maskz_loadu_ps(mask(g), b.bias.add(g * LANES));
        for a in acc.iter_mut() {
            a[g] = v;
        }
    }
    for k in 0..b.n_in {
        let mut w = [_mm512_setzero_ps(); G];
        for (g, wg) in w.iter_mut().enumerate() {
            *wg = _mm512_maskz_loadu_ps(mask(g), b.wt.add(k * b.n_out + g * LANES));
        }
        for (r, a) in acc.iter_mut().enumerate() {
            let xr = _mm512_set1_ps(*b.x.add(r * b.n_in + k));
            for g in 0..G {
                a[g] = mul_add::<A>(a[g], xr, w[g]);
            }
        }
    }
    if tanh {
        for a in acc.iter_mut() {
            for v in a.iter_mut() {
                *v = activation::<A>(*v);
            }
        }
    }
    match b.out {
        Out::Store(y) => {
            for (r, a) in acc.iter().enumerate() {
                for (g, &v) in a.iter().enumerate() {
                    _mm512_mask_storeu_ps(y.add(r * b.n_out + g * LANES), mask(g), v);
                }
            }
        }
        Out::Dot { u, d } => {
            // Masked lanes are zero in `acc` (zero bias and weights, tanh(0) = 0) and in `u`.
            let u: [__m512; G] = std::array::from_fn(|g| _mm512_maskz_loadu_ps(mask(g), u.add(g * LANES)));
            for (r, a) in acc.iter().enumerate() {
                let mut t = _mm512_mul_ps(a[0], u[0]);
                for g in 1..G {
                    t = _mm512_fmadd_ps(a[g], u[g], t);
                }
                *d.add(r) += _mm512_reduce_add_ps(t);
            }
        }
    }
}

/// A layer at most [`NARROW`] wide: sixteen rows in the lanes (the last block masked), each input
/// column gathered once and used for every output.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn narrow<const A: Arith>(
    wt: &[f32],
    bias: &[f32],
    n_in: usize,
    n_out: usize,
    n: usize,
    x: *const f32,
    y: *mut f32,
    tanh: bool,
) {
    let mut r = 0;
    while r < n {
        let (xb, yb, rows) = (x.add(r * n_in), y.add(r * n_out), (n - r).min(LANES));
        match n_out {
            1 => narrow_block::<1, A>(wt, bias, n_in, xb, yb, rows, tanh),
            2 => narrow_block::<2, A>(wt, bias, n_in, xb, yb, rows, tanh),
            3 => narrow_block::<3, A>(wt, bias, n_in, xb, yb, rows, tanh),
            _ => narrow_block::<NARROW, A>(wt, bias, n_in, xb, yb, rows, tanh), // n_out = 4
        }
        r += LANES;
    }
}

/// `rows` ≤ 16 rows of an `O`-wide layer, output `o` of row `l` in lane `l` of accumulator `o`
/// (lanes past `rows` neither read nor written).
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn narrow_block<const O: usize, const A: Arith>(
    wt: &[f32],
    bias: &[f32],
    n_in: usize,
    x: *const f32,
    y: *mut f32,
    rows: usize,
    tanh: bool,
) {
    let offsets = _mm512_mullo_epi32(
        _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
        _mm512_set1_epi32(n_in as i32),
    );
    let live: __mmask16 = if rows >= LANES { !0 } else { ((1u32 << rows) - 1) as __mmask16 };
    let mut acc: [__m512; O] = std::array::from_fn(|o| _mm512_set1_ps(bias[o]));
    for k in 0..n_in {
        let col = _mm512_mask_i32gather_ps::<4>(_mm512_setzero_ps(), live, offsets, x.add(k));
        for (o, a) in acc.iter_mut().enumerate() {
            *a = mul_add::<A>(*a, col, _mm512_set1_ps(*wt.get_unchecked(k * O + o)));
        }
    }
    let mut lanes = [[0.0f32; LANES]; O];
    for (o, a) in acc.iter().enumerate() {
        let v = if tanh { activation::<A>(*a) } else { *a };
        _mm512_storeu_ps(lanes[o].as_mut_ptr(), v);
    }
    for l in 0..rows {
        for (o, lane) in lanes.iter().enumerate() {
            *y.add(l * O + o) = lane[l];
        }
    }
}

/// [`super::tanh::fast_tanh`] on sixteen lanes: the same operations in the same order (separate
/// multiplies and adds, a true division), so every lane has the scalar function's bits — checked
/// for every one of the 2^32 f32 inputs by `fast_tanh16_is_fast_tanh_everywhere` below. Unlike
/// [`super::tanh::tanh16`], which trades exactness for speed.
///
/// The division stays `vdivps`. A correctly rounded quotient without it exists — `rcp14`, two
/// Newton steps to the correctly rounded reciprocal (with one more ulp where `den`'s mantissa is
/// all ones, Markstein's exception, which this domain reaches at `den = 2 − 2⁻²³`) and
/// Markstein's correction `q₀ + (num − q₀·den)·y`: exact on all 2^32 inputs — but it is twelve
/// vector operations against `vdivps`'s three (the divider works beside the FP ports), and a
/// 4-64-64-2 forward at batch 64 measured 5–10 % slower with it (even a one-Newton-step
/// version, which is not exact, was slower).
#[target_feature(enable = "avx512f")]
#[inline]
pub(super) unsafe fn fast_tanh16(x: __m512) -> __m512 {
    let s = _mm512_set1_ps;
    // `f32::clamp`: NaN passes (max/min return their second operand when either is NaN).
    let x = _mm512_min_ps(s(CLAMP), _mm512_max_ps(s(-CLAMP), x));
    let t = _mm512_mul_ps(x, s(2.885_39));
    // The nearest integer, ties to even, as the scalar path's `(t + 1.5·2²³) − 1.5·2²³` rounds
    // it (|t| < 27; 0x08 = nearest, no precision exception): one instruction instead of two.
    let n = _mm512_roundscale_ps::<0x08>(t);
    let g = _mm512_mul_ps(_mm512_sub_ps(t, n), s(std::f32::consts::LN_2));
    // fast_tanh's Horner form from the innermost term out: q ← c + g·q.
    let mut q = s(1.0 / 5040.0);
    for c in [1.0 / 720.0, 1.0 / 120.0, 1.0 / 24.0, 1.0 / 6.0, 0.5, 1.0, 1.0] {
        q = _mm512_add_ps(s(c), _mm512_mul_ps(g, q));
    }
    // q·2ⁿ: a product by a power of two whose result is normal (|n| ≤ 26, q ∈ [0.7, 1.5]) is
    // exact, so `scalef` gives the bits of the scalar path's multiply by 2ⁿ built from exponent
    // bits, in one instruction instead of four.
    let e = _mm512_scalef_ps(q, n);
    _mm512_div_ps(_mm512_sub_ps(e, s(1.0)), _mm512_add_ps(e, s(1.0)))
}

#[cfg(test)]
mod tests {
    use super::super::tanh::fast_tanh;
    use super::*;
    use rayon::prelude::*;

    /// Inputs per work item of the exhaustive check (on the stack, three times, in L1).
    const CHUNK: u32 = 1 << 10;

    /// Inputs of `start..start + CHUNK` (bit patterns) on which [`fast_tanh16`] and the scalar
    /// [`fast_tanh`] differ (NaN counts as equal to NaN), and the first such input.
    ///
    /// # Safety
    /// The CPU has AVX-512F.
    #[target_feature(enable = "avx512f")]
    unsafe fn mismatches(start: u32) -> (u64, Option<u32>) {
        let mut xs = [0.0f32; CHUNK as usize];
        for (i, x) in xs.iter_mut().enumerate() {
            *x = f32::from_bits(start + i as u32);
        }
        // A plain loop the compiler vectorises: IEEE operations one for one (no FMA is formed),
        // so every element is `fast_tanh`'s, as in the portable forward.
        let mut want = [0.0f32; CHUNK as usize];
        for (w, &x) in want.iter_mut().zip(&xs) {
            *w = fast_tanh(x);
        }
        let mut got = [0.0f32; CHUNK as usize];
        for (x, y) in xs.chunks_exact(LANES).zip(got.chunks_exact_mut(LANES)) {
            _mm512_storeu_ps(y.as_mut_ptr(), fast_tanh16(_mm512_loadu_ps(x.as_ptr())));
        }
        let mut bad = (0, None);
        for ((&x, &w), &g) in xs.iter().zip(&want).zip(&got) {
            if w.to_bits() != g.to_bits() && !(w.is_nan() && g.is_nan()) {
                bad.0 += 1;
                bad.1 = bad.1.or(Some(x.to_bits()));
            }
        }
        bad
    }

    /// Every one of the 2^32 f32 bit patterns (both signs, subnormals, the clamped range,
    /// infinities, every NaN): the sixteen-lane tanh, whose rounding to an integer and scaling
    /// by 2ⁿ are other instructions than the scalar code's, has the bits of the scalar
    /// `fast_tanh`. Without AVX-512F there is nothing to check, and CI's `POLEBENCH_NO_AVX512`
    /// pass skips it too (10 s of CPU to check the same kernel on the same CPU again).
    #[test]
    fn fast_tanh16_is_fast_tanh_everywhere() {
        if !super::super::isa::avx512_available() {
            println!("fast_tanh16: not run (no AVX-512F on this CPU, or POLEBENCH_NO_AVX512 set)");
            return;
        }
        let chunks = (1u64 << 32) / CHUNK as u64;
        let (bad, first) = (0..chunks as u32)
            .into_par_iter()
            // SAFETY: the CPU has AVX-512F (checked above).
            .map(|c| unsafe { mismatches(c * CHUNK) })
            .reduce(|| (0, None), |a, b| (a.0 + b.0, a.1.or(b.1)));
        println!("fast_tanh16: all 2^32 f32 inputs checked against fast_tanh, {bad} differ");
        assert_eq!(bad, 0, "first differing input: {:?}", first.map(|b| (b, f32::from_bits(b))));
    }
}
