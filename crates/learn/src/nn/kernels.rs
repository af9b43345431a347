//! The two matrix-product shapes the MLP needs, with B and C row-contiguous:
//! `rows`: C = [C +] A·B (A with arbitrary strides; covers forward, dX and dW), and
//! `dot`: C[r][o] = [C +] Σ_j A[r][j]·Bt[o][j] (forward of a narrow output layer).
//! Three back ends: portable loops (any scalar, any shape), `matrixmultiply`, and AVX-512
//! register-blocked kernels (f32, widths a multiple of 16, picked at run time when the CPU has
//! AVX-512F). `polebench bench ppo` times all three on the minibatch step; the fastest is the
//! default. Each back end is deterministic; they differ from each other in rounding (FMA), so
//! results are reproducible per instruction set ([`super::isa::isa`]), not across CPUs with different ones.
//!
//! **`POLEBENCH_NO_AVX512=1`** makes this process run as it would on a CPU without AVX-512F
//! (an AVX2-only AMD EPYC, say): [`super::isa::avx512_available`] then answers false, read once, and every
//! run-time choice below it — the back end, the AVX-512 builds of tanh, column sums, Adam and
//! `forward_one` — takes its non-AVX-512 branch. Only the detection result changes; the dispatch
//! is the same code. `matrixmultiply` is built without its own AVX-512 kernels (Cargo.toml) so
//! that it, too, runs the FMA kernel an AVX2 CPU gets. `.ci/run` runs the kernel-dependent tests
//! a second time this way, and the bit-for-bit pins in the tests are recorded per [`super::isa::isa`].

use super::Real;
use std::sync::atomic::{AtomicU8, Ordering};

/// Which implementation the f32 products use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Backend {
    /// Plain loops the compiler vectorises for the build target.
    Portable,
    /// The `matrixmultiply` crate's packed GEMM (runtime-selected AVX/FMA kernels).
    MatrixMultiply,
    /// Hand-blocked AVX-512F kernels (falls back to portable where shapes do not fit).
    Avx512,
}

static BACKEND: AtomicU8 = AtomicU8::new(0); // 0 = not chosen yet

fn code(b: Backend) -> u8 {
    match b {
        Backend::Portable => 1,
        Backend::MatrixMultiply => 2,
        Backend::Avx512 => 3,
    }
}

use super::isa::avx512_available;

/// The back end in use: AVX-512 where available, else matrixmultiply (the benchmark's ranking).
pub fn backend() -> Backend {
    match BACKEND.load(Ordering::Relaxed) {
        1 => Backend::Portable,
        2 => Backend::MatrixMultiply,
        3 => Backend::Avx512,
        _ => {
            let b = if avx512_available() { Backend::Avx512 } else { Backend::MatrixMultiply };
            BACKEND.store(code(b), Ordering::Relaxed);
            b
        }
    }
}

/// Choose the back end (for benchmarks; training results depend on it through rounding).
pub fn set_backend(b: Backend) {
    let b = if b == Backend::Avx512 && !avx512_available() { Backend::MatrixMultiply } else { b };
    BACKEND.store(code(b), Ordering::Relaxed);
}

/// Portable `rows` product.
///
/// # Safety
/// `a` must cover `rows×inner` under strides (`rsa`, `csa`), `b` `inner` rows of `m` with row
/// stride `ldb`, `c` `rows` rows of `m` with row stride `ldc`, and `c` must not alias `a`/`b`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn rows_portable<T: Real>(
    rows: usize,
    inner: usize,
    m: usize,
    a: *const T,
    rsa: usize,
    csa: usize,
    b: *const T,
    ldb: usize,
    c: *mut T,
    ldc: usize,
    accumulate: bool,
) {
    for r in 0..rows {
        let crow = std::slice::from_raw_parts_mut(c.add(r * ldc), m);
        if !accumulate {
            crow.fill(T::ZERO);
        }
        for j in 0..inner {
            let x = *a.add(r * rsa + j * csa);
            let brow = std::slice::from_raw_parts(b.add(j * ldb), m);
            for (cv, &bv) in crow.iter_mut().zip(brow) {
                *cv += x * bv;
            }
        }
    }
}

/// Portable `dot` product.
///
/// # Safety
/// As [`rows_portable`], with `a` `rows×inner` (row stride `lda`) and `bt` `m×inner` (`ldbt`).
#[allow(clippy::too_many_arguments)]
pub unsafe fn dot_portable<T: Real>(
    rows: usize,
    m: usize,
    inner: usize,
    a: *const T,
    lda: usize,
    bt: *const T,
    ldbt: usize,
    c: *mut T,
    ldc: usize,
    accumulate: bool,
) {
    for r in 0..rows {
        let arow = std::slice::from_raw_parts(a.add(r * lda), inner);
        for o in 0..m {
            let brow = std::slice::from_raw_parts(bt.add(o * ldbt), inner);
            let mut s = T::ZERO;
            for (x, y) in arow.iter().zip(brow) {
                s += *x * *y;
            }
            let cp = c.add(r * ldc + o);
            *cp = if accumulate { *cp + s } else { s };
        }
    }
}

/// `rows` product for f32 through back end `be`: [`backend`] in the network, each in turn in the
/// tests. AVX-512 falls back to portable loops where `m` is not a multiple of 16.
///
/// # Safety
/// As [`rows_portable`]; `Backend::Avx512` only on a CPU with AVX-512F ([`avx512_detected`]).
#[allow(clippy::too_many_arguments)]
pub unsafe fn rows_with(
    be: Backend,
    rows: usize,
    inner: usize,
    m: usize,
    a: *const f32,
    rsa: usize,
    csa: usize,
    b: *const f32,
    ldb: usize,
    c: *mut f32,
    ldc: usize,
    accumulate: bool,
) {
    match be {
        #[cfg(target_arch = "x86_64")]
        Backend::Avx512 if m.is_multiple_of(16) => {
            avx512::rows(rows, inner, m, a, rsa, csa, b, ldb, c, ldc, accumulate, avx512::Epilogue::NONE)
        }
        Backend::MatrixMultiply => matrixmultiply::sgemm(
            rows,
            inner,
            m,
            1.0,
            a,
            rsa as isize,
            csa as isize,
            b,
            ldb as isize,
            1,
            if accumulate { 1.0 } else { 0.0 },
            c,
            ldc as isize,
            1,
        ),
        _ => rows_portable(rows, inner, m, a, rsa, csa, b, ldb, c, ldc, accumulate),
    }
}

/// `dot` product for f32 through back end `be`, as [`rows_with`]. AVX-512 falls back to portable
/// loops where `inner` is not a multiple of 16.
///
/// # Safety
/// As [`dot_portable`]; `Backend::Avx512` only on a CPU with AVX-512F ([`avx512_detected`]).
#[allow(clippy::too_many_arguments)]
pub unsafe fn dot_with(
    be: Backend,
    rows: usize,
    m: usize,
    inner: usize,
    a: *const f32,
    lda: usize,
    bt: *const f32,
    ldbt: usize,
    c: *mut f32,
    ldc: usize,
    accumulate: bool,
) {
    match be {
        #[cfg(target_arch = "x86_64")]
        Backend::Avx512 if inner.is_multiple_of(16) => {
            avx512::dot(rows, m, inner, a, lda, bt, ldbt, c, ldc, accumulate)
        }
        Backend::MatrixMultiply => matrixmultiply::sgemm(
            rows,
            inner,
            m,
            1.0,
            a,
            lda as isize,
            1,
            bt,
            1,
            ldbt as isize,
            if accumulate { 1.0 } else { 0.0 },
            c,
            ldc as isize,
            1,
        ),
        _ => dot_portable(rows, m, inner, a, lda, bt, ldbt, c, ldc, accumulate),
    }
}

/// A dense layer for f32: `out = x·Wᵀ + b`, then tanh if `tanh` (`wt` is `in×out`). With
/// AVX-512 and `n_out` a multiple of 16, bias and tanh are applied in registers by the product
/// kernel; otherwise bias copy, product and tanh are separate passes.
///
/// # Safety
/// `x` is `n×n_in`, `wt` `n_in×n_out`, `bias` `n_out`, `out` `n×n_out`, all row-contiguous.
#[allow(clippy::too_many_arguments)]
pub unsafe fn dense_f32(
    n: usize,
    n_in: usize,
    n_out: usize,
    x: *const f32,
    wt: *const f32,
    bias: *const f32,
    out: *mut f32,
    tanh: bool,
) {
    #[cfg(target_arch = "x86_64")]
    if backend() == Backend::Avx512 && n_out.is_multiple_of(16) {
        let ep = avx512::Epilogue { bias, tanh, ..avx512::Epilogue::NONE };
        avx512::rows(n, n_in, n_out, x, n_in, 1, wt, n_out, out, n_out, false, ep);
        return;
    }
    let o = std::slice::from_raw_parts_mut(out, n * n_out);
    let b = std::slice::from_raw_parts(bias, n_out);
    for row in o.chunks_exact_mut(n_out) {
        row.copy_from_slice(b);
    }
    rows_with(backend(), n, n_in, n_out, x, n_in, 1, wt, n_out, out, n_out, true);
    if tanh {
        super::tanh::tanh_in_place(o);
    }
}

/// Backpropagation to a tanh layer's input: `dprev = (Δ·W) ⊙ (1 − a²)` with `Δ` `n×n_out`,
/// `w` `n_out×n_in` and `a` (the tanh outputs) `n×n_in`; fused into the product with AVX-512.
///
/// # Safety
/// All row-contiguous with the shapes above; `dprev` aliases none of the inputs.
pub unsafe fn backprop_tanh_f32(
    n: usize,
    n_out: usize,
    n_in: usize,
    delta: *const f32,
    w: *const f32,
    a: *const f32,
    dprev: *mut f32,
) {
    #[cfg(target_arch = "x86_64")]
    if backend() == Backend::Avx512 && n_in.is_multiple_of(16) {
        let ep = avx512::Epilogue { dtanh: a, ..avx512::Epilogue::NONE };
        avx512::rows(n, n_out, n_in, delta, n_out, 1, w, n_in, dprev, n_in, false, ep);
        return;
    }
    rows_with(backend(), n, n_out, n_in, delta, n_out, 1, w, n_in, dprev, n_in, false);
    super::tanh::tanh_backward_in_place(
        std::slice::from_raw_parts_mut(dprev, n * n_in),
        std::slice::from_raw_parts(a, n * n_in),
    );
}

/// A wide layer's weight and bias gradients: `dwt (n_in×n_out) = Xᵀ·Δ` and `db = Σ_r Δ[r]`
/// (X `n×n_in`, Δ `n×n_out`). With AVX-512 and `n_out` a multiple of 16 the bias gradient is
/// summed inside the product from the Δ rows it loads, in the same order as
/// [`Real::col_sums`](super::Real::col_sums), so the same bits without a second pass over Δ.
///
/// # Safety
/// All row-contiguous with the shapes above; `dwt` and `db` alias nothing.
pub unsafe fn weight_bias_grad_f32(
    n: usize,
    n_in: usize,
    n_out: usize,
    x: *const f32,
    delta: *const f32,
    dwt: *mut f32,
    db: *mut f32,
) {
    #[cfg(target_arch = "x86_64")]
    if backend() == Backend::Avx512 && n_out.is_multiple_of(16) {
        let ep = avx512::Epilogue { colsum: db, ..avx512::Epilogue::NONE };
        avx512::rows(n_in, n, n_out, x, 1, n_in, delta, n_out, dwt, n_out, false, ep);
        return;
    }
    rows_with(backend(), n_in, n, n_out, x, 1, n_in, delta, n_out, dwt, n_out, false);
    <f32 as super::Real>::col_sums(
        std::slice::from_raw_parts(delta, n * n_out),
        n_out,
        std::slice::from_raw_parts_mut(db, n_out),
    );
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;

    /// Runs `$body` once for each accumulator `(r, v)` of an `R × NV` block (R ≤ 6, NV ≤ 4)
    /// with `r` and `v` literal constants. Every index into the accumulator array is then known
    /// at compile time, so the array lives in registers; a loop over it whose body is long (the
    /// tanh) is not unrolled by the compiler and kept the whole block in a stack array, stored
    /// and reloaded around every prologue and epilogue (measured: 46 % of the 4→64 forward
    /// product without tanh, 35 % of the 2→64 backward product).
    macro_rules! each_acc {
        ($R:ident, $NV:ident, |$r:ident, $v:ident| $body:expr) => {
            each_acc!(@rows $R, $NV, $r, $v, $body; 0 1 2 3 4 5)
        };
        (@rows $R:ident, $NV:ident, $r:ident, $v:ident, $body:expr; $($ri:tt)*) => {{
            $( if $ri < $R { each_acc!(@vecs $NV, $ri, $r, $v, $body; 0 1 2 3); } )*
        }};
        (@vecs $NV:ident, $ri:tt, $r:ident, $v:ident, $body:expr; $($vi:tt)*) => {
            $( if $vi < $NV { let ($r, $v): (usize, usize) = ($ri, $vi); $body; } )*
        };
    }

    /// One register block: `R` rows × `NV`·16 columns of C, accumulated over all of `inner`.
    /// Each element of C receives its FMAs in `inner` order whatever the block shape, so the
    /// shape changes speed, never bits.
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn block<const R: usize, const NV: usize, const BSUM: bool>(
        inner: usize,
        a: *const f32,
        rsa: usize,
        csa: usize,
        b: *const f32,
        ldb: usize,
        c: *mut f32,
        ldc: usize,
        accumulate: bool,
        ep: Epilogue,
    ) {
        const { assert!(R <= MAX_ROWS && NV <= 4, "each_acc! covers 6 rows × 4 vectors") };
        let mut acc = [[_mm512_setzero_ps(); NV]; R];
        if !ep.bias.is_null() {
            each_acc!(R, NV, |r, v| acc[r][v] = _mm512_loadu_ps(ep.bias.add(16 * v)));
        } else if accumulate {
            each_acc!(R, NV, |r, v| acc[r][v] = _mm512_loadu_ps(c.add(r * ldc + 16 * v)));
        }
        // B's column sums (BSUM): added in `inner` order, as `col_sums` adds rows, so the same bits.
        let mut bsum = [_mm512_setzero_ps(); NV];
        if BSUM && ep.colsum_acc {
            for (v, x) in bsum.iter_mut().enumerate() {
                *x = _mm512_loadu_ps(ep.colsum.add(16 * v));
            }
        }
        for j in 0..inner {
            let brow = b.add(j * ldb);
            let mut bv = [_mm512_setzero_ps(); NV];
            for (v, x) in bv.iter_mut().enumerate() {
                *x = _mm512_loadu_ps(brow.add(16 * v));
            }
            if BSUM {
                for (x, y) in bsum.iter_mut().zip(&bv) {
                    *x = _mm512_add_ps(*x, *y);
                }
            }
            for (r, row) in acc.iter_mut().enumerate() {
                let x = _mm512_set1_ps(*a.add(r * rsa + j * csa));
                for (v, y) in row.iter_mut().enumerate() {
                    *y = _mm512_fmadd_ps(x, bv[v], *y);
                }
            }
        }
        // Each accumulator is finished and stored in turn, so it leaves its register at once: the
        // tanh needs temporaries of its own beside the block's accumulators.
        let at = |r: usize, v: usize| c.add(r * ldc + 16 * v);
        match (ep.tanh, ep.dtanh.is_null()) {
            (false, true) => each_acc!(R, NV, |r, v| _mm512_storeu_ps(at(r, v), acc[r][v])),
            (true, true) => {
                each_acc!(R, NV, |r, v| _mm512_storeu_ps(at(r, v), crate::nn::tanh::tanh16(acc[r][v])))
            }
            (tanh, false) => each_acc!(R, NV, |r, v| {
                let y = if tanh { crate::nn::tanh::tanh16(acc[r][v]) } else { acc[r][v] };
                // y · (1 − a²), with 1 − a² as one FMA (the portable loop's 1 − a·a rounds twice).
                let a = _mm512_loadu_ps(ep.dtanh.add(r * ldc + 16 * v));
                _mm512_storeu_ps(at(r, v), _mm512_mul_ps(y, _mm512_fnmadd_ps(a, a, _mm512_set1_ps(1.0))))
            }),
        }
        if BSUM {
            for (v, x) in bsum.iter().enumerate() {
                _mm512_storeu_ps(ep.colsum.add(16 * v), *x);
            }
        }
    }

    /// What happens to a block before it is stored: start from a bias row instead of zero or C
    /// (`bias` non-null, already offset to the block's columns), then optionally tanh, then
    /// optionally the tanh derivative factor.
    #[derive(Clone, Copy)]
    pub struct Epilogue {
        pub bias: *const f32,
        pub tanh: bool,
        /// Tanh outputs laid out like C: multiply the result by `1 − a²` (backprop through tanh).
        pub dtanh: *const f32,
        /// Also write B's column sums over the contraction here (`m` values): a weight
        /// gradient's bias gradient, summed from the Δ rows the product loads anyway.
        pub colsum: *mut f32,
        /// Add to what `colsum` holds instead of starting from zero (later contraction chunks).
        pub colsum_acc: bool,
    }

    impl Epilogue {
        pub const NONE: Epilogue = Epilogue {
            bias: std::ptr::null(),
            tanh: false,
            dtanh: std::ptr::null(),
            colsum: std::ptr::null_mut(),
            colsum_acc: false,
        };
    }

    macro_rules! dispatch {
        ($rr:expr, $nv:expr, $($args:expr),*) => {
            match ($rr, $nv) {
                (6, 4) => block::<6, 4, false>($($args),*),
                (6, 3) => block::<6, 3, false>($($args),*),
                (6, 2) => block::<6, 2, false>($($args),*),
                (6, 1) => block::<6, 1, false>($($args),*),
                (5, 4) => block::<5, 4, false>($($args),*),
                (5, 3) => block::<5, 3, false>($($args),*),
                (5, 2) => block::<5, 2, false>($($args),*),
                (5, 1) => block::<5, 1, false>($($args),*),
                (4, 4) => block::<4, 4, false>($($args),*),
                (4, 3) => block::<4, 3, false>($($args),*),
                (4, 2) => block::<4, 2, false>($($args),*),
                (4, 1) => block::<4, 1, false>($($args),*),
                (3, 4) => block::<3, 4, false>($($args),*),
                (3, 3) => block::<3, 3, false>($($args),*),
                (3, 2) => block::<3, 2, false>($($args),*),
                (3, 1) => block::<3, 1, false>($($args),*),
                (2, 4) => block::<2, 4, false>($($args),*),
                (2, 3) => block::<2, 3, false>($($args),*),
                (2, 2) => block::<2, 2, false>($($args),*),
                (2, 1) => block::<2, 1, false>($($args),*),
                (1, 4) => block::<1, 4, false>($($args),*),
                (1, 3) => block::<1, 3, false>($($args),*),
                (1, 2) => block::<1, 2, false>($($args),*),
                _ => block::<1, 1, false>($($args),*),
            }
        };
    }

    /// The first row block of a product that also sums B's columns: at most 4 rows, so the
    /// column sums' accumulators still fit in registers beside the block's.
    macro_rules! dispatch_bsum {
        ($rr:expr, $nv:expr, $($args:expr),*) => {
            match ($rr, $nv) {
                (4, 4) => block::<4, 4, true>($($args),*),
                (4, 3) => block::<4, 3, true>($($args),*),
                (4, 2) => block::<4, 2, true>($($args),*),
                (4, 1) => block::<4, 1, true>($($args),*),
                (3, 4) => block::<3, 4, true>($($args),*),
                (3, 3) => block::<3, 3, true>($($args),*),
                (3, 2) => block::<3, 2, true>($($args),*),
                (3, 1) => block::<3, 1, true>($($args),*),
                (2, 4) => block::<2, 4, true>($($args),*),
                (2, 3) => block::<2, 3, true>($($args),*),
                (2, 2) => block::<2, 2, true>($($args),*),
                (2, 1) => block::<2, 1, true>($($args),*),
                (1, 4) => block::<1, 4, true>($($args),*),
                (1, 3) => block::<1, 3, true>($($args),*),
                (1, 2) => block::<1, 2, true>($($args),*),
                _ => block::<1, 1, true>($($args),*),
            }
        };
    }

    /// Rows of C per register block: 6 × 4 accumulators plus 4 rows of B and a broadcast fill
    /// 29 of the 32 vector registers, and each B row loaded is used by 6 FMAs.
    const MAX_ROWS: usize = 6;

    /// Contraction length per pass (see [`rows`]).
    const INNER_CHUNK: usize = 64;

    /// `m` must be a multiple of 16.
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn rows(
        rows: usize,
        inner: usize,
        m: usize,
        a: *const f32,
        rsa: usize,
        csa: usize,
        b: *const f32,
        ldb: usize,
        c: *mut f32,
        ldc: usize,
        accumulate: bool,
        ep: Epilogue,
    ) {
        // The contraction runs in chunks of INNER_CHUNK so the slices of A and B a chunk reads
        // stay in L1 (the weight-gradient products contract over 256 samples). Each C element
        // still receives the same FMAs in the same order, stored and reloaded between chunks
        // (exact), so chunking changes no bits.
        let mut j0 = 0;
        while j0 < inner {
            let kc = (inner - j0).min(INNER_CHUNK);
            let (first, last) = (j0 == 0, j0 + kc == inner);
            let (a_j, b_j) = (a.add(j0 * csa), b.add(j0 * ldb));
            let mut c0 = 0;
            while c0 < m {
                let nv = ((m - c0) / 16).min(4);
                let mut r = 0;
                while r < rows {
                    // The column sums ride along with the first row block only.
                    let bsum = r == 0 && !ep.colsum.is_null();
                    let rr = (rows - r).min(if bsum { 4 } else { MAX_ROWS });
                    let e = Epilogue {
                        bias: if ep.bias.is_null() || !first { std::ptr::null() } else { ep.bias.add(c0) },
                        tanh: ep.tanh && last,
                        dtanh: if ep.dtanh.is_null() || !last {
                            std::ptr::null()
                        } else {
                            ep.dtanh.add(r * ldc + c0)
                        },
                        colsum: if bsum { ep.colsum.add(c0) } else { std::ptr::null_mut() },
                        colsum_acc: !first,
                    };
                    let acc = if first { accumulate } else { true };
                    let (a_r, b_c, c_rc) = (a_j.add(r * rsa), b_j.add(c0), c.add(r * ldc + c0));
                    if bsum {
                        dispatch_bsum!(rr, nv, kc, a_r, rsa, csa, b_c, ldb, c_rc, ldc, acc, e);
                    } else {
                        dispatch!(rr, nv, kc, a_r, rsa, csa, b_c, ldb, c_rc, ldc, acc, e);
                    }
                    r += rr;
                }
                c0 += 16 * nv;
            }
            j0 += kc;
        }
    }

    /// Lane `i` of the result is the sum of the 16 lanes of `v[i]`: four levels of pairwise
    /// adds over interleaved halves (45 operations for 16 sums, against 16 × 8 for one
    /// horizontal reduction each).
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn sums16(v: &[__m512; 16]) -> __m512 {
        // Level 1: per 128-bit lane, [v₂ᵢ, v₂ᵢ₊₁, v₂ᵢ, v₂ᵢ₊₁] partial sums.
        let mut t = [_mm512_setzero_ps(); 8];
        for (i, x) in t.iter_mut().enumerate() {
            let (a, b) = (v[2 * i], v[2 * i + 1]);
            *x = _mm512_add_ps(_mm512_unpacklo_ps(a, b), _mm512_unpackhi_ps(a, b));
        }
        // Level 2: per 128-bit lane, [v₄ⱼ, v₄ⱼ₊₁, v₄ⱼ₊₂, v₄ⱼ₊₃], each that lane's sum.
        let mut u = [_mm512_setzero_ps(); 4];
        for (j, x) in u.iter_mut().enumerate() {
            let (p, q) = (_mm512_castps_pd(t[2 * j]), _mm512_castps_pd(t[2 * j + 1]));
            let lo = _mm512_castpd_ps(_mm512_unpacklo_pd(p, q));
            let hi = _mm512_castpd_ps(_mm512_unpackhi_pd(p, q));
            *x = _mm512_add_ps(lo, hi);
        }
        // Levels 3 and 4: add 128-bit lanes (0 + 1, 2 + 3), then once more across the halves.
        let half = |x: __m512, y: __m512| {
            _mm512_add_ps(_mm512_shuffle_f32x4::<0x88>(x, y), _mm512_shuffle_f32x4::<0xDD>(x, y))
        };
        let w0 = half(u[0], u[1]);
        let w1 = half(u[2], u[3]);
        half(w0, w1)
    }

    /// `inner` must be a multiple of 16. Sixteen rows of C per pass: each row's products fold
    /// into one vector of partial sums per output, and [`sums16`] finishes the sixteen rows of
    /// an output together. Up to four outputs share one pass over the A rows ([`dot_rows`]).
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn dot(
        rows: usize,
        m: usize,
        inner: usize,
        a: *const f32,
        lda: usize,
        bt: *const f32,
        ldbt: usize,
        c: *mut f32,
        ldc: usize,
        accumulate: bool,
    ) {
        let mut r0 = 0;
        while r0 < rows {
            let rr = (rows - r0).min(16);
            let mut o = 0;
            while o < m {
                let (a_r, bt_o, c_ro) = (a.add(r0 * lda), bt.add(o * ldbt), c.add(r0 * ldc + o));
                let args = (rr, inner, a_r, lda, bt_o, ldbt, c_ro, ldc, accumulate);
                match m - o {
                    1 => dot_rows::<1>(args),
                    2 => dot_rows::<2>(args),
                    3 => dot_rows::<3>(args),
                    _ => dot_rows::<4>(args),
                }
                o += (m - o).min(4);
            }
            r0 += rr;
        }
    }

    /// `dot_rows`' operands: rows (≤ 16), inner, A, lda, Bt, ldbt, C, ldc, accumulate.
    type DotArgs = (usize, usize, *const f32, usize, *const f32, usize, *mut f32, usize, bool);

    /// `O` outputs of up to 16 rows, each A row's vectors loaded once for all `O` outputs
    /// (the narrow actor layer has two). Every output's partial sums receive the same FMAs in
    /// the same order as with one output per pass, so the grouping changes speed, never bits.
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn dot_rows<const O: usize>((rr, inner, a, lda, bt, ldbt, c, ldc, accumulate): DotArgs) {
        let mut v = [[_mm512_setzero_ps(); 16]; O];
        for i in 0..rr {
            let arow = a.add(i * lda);
            let mut x = [_mm512_setzero_ps(); O];
            let mut j = 0;
            while j < inner {
                let av = _mm512_loadu_ps(arow.add(j));
                for (o, xo) in x.iter_mut().enumerate() {
                    *xo = _mm512_fmadd_ps(av, _mm512_loadu_ps(bt.add(o * ldbt + j)), *xo);
                }
                j += 16;
            }
            for (vo, xo) in v.iter_mut().zip(x) {
                vo[i] = xo;
            }
        }
        for (o, vo) in v.iter().enumerate() {
            let mut s = [0f32; 16];
            _mm512_storeu_ps(s.as_mut_ptr(), sums16(vo));
            for (i, &si) in s.iter().enumerate().take(rr) {
                let cp = c.add(i * ldc + o);
                *cp = if accumulate { *cp + si } else { si };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::isa::{avx512_detected, isa, NO_AVX512_VAR};
    use rand::Rng;

    /// Whether this CPU can run `be` on a product whose vector dimension is `width` without the
    /// AVX-512 kernels falling back to portable loops (a fallback would compare portable twice).
    fn runs(be: Backend, width: usize) -> bool {
        be != Backend::Avx512 || (avx512_detected() && width.is_multiple_of(16))
    }

    /// `rows` through one named back end (not the dispatch), or false when it cannot run here.
    fn rows_on(
        be: Backend,
        (rows, inner, m): (usize, usize, usize),
        a: &[f32],
        (rsa, csa): (usize, usize),
        b: &[f32],
        c: &mut [f32],
        acc: bool,
    ) -> bool {
        let (a, b, c) = (a.as_ptr(), b.as_ptr(), c.as_mut_ptr());
        // SAFETY: shapes as allocated by the caller; AVX-512 only where detected (`runs`).
        runs(be, m) && {
            unsafe { rows_with(be, rows, inner, m, a, rsa, csa, b, m, c, m, acc) };
            true
        }
    }

    /// `dot` (C = A·Btᵀ, A `rows×inner`, Bt `m×inner`) through one named back end, as [`rows_on`].
    fn dot_on(
        be: Backend,
        (rows, m, inner): (usize, usize, usize),
        a: &[f32],
        bt: &[f32],
        c: &mut [f32],
    ) -> bool {
        let (a, bt, c) = (a.as_ptr(), bt.as_ptr(), c.as_mut_ptr());
        // SAFETY: as in `rows_on`.
        runs(be, inner) && {
            unsafe { dot_with(be, rows, m, inner, a, inner, bt, inner, c, m, false) };
            true
        }
    }

    /// max |got − want| / (1 + |want|), infinite where `got` is NaN (an element never written:
    /// the outputs start as NaN), which `f64::max` alone would skip.
    fn rel_err(got: &[f32], want: &[f64]) -> f64 {
        assert_eq!(got.len(), want.len());
        let err =
            |g: f32, w: f64| if g.is_nan() { f64::INFINITY } else { (g as f64 - w).abs() / (1.0 + w.abs()) };
        got.iter().zip(want).fold(0.0f64, |m, (g, w)| m.max(err(*g, *w)))
    }

    const SHAPES: [(usize, usize, usize); 9] = [
        (256, 64, 64),
        (37, 64, 16),
        (64, 256, 64),
        (4, 256, 64),
        (256, 4, 64),
        (2, 256, 64),
        (7, 33, 48),
        (5, 3, 16),
        (3, 5, 80),
    ];

    /// Every back end this CPU can run, each called directly, against f64 portable loops, on
    /// the MLP's shapes and awkward ones. Portable and matrixmultiply run everywhere; AVX-512
    /// wherever the CPU has it (even with `POLEBENCH_NO_AVX512` set, which only changes the
    /// dispatch). A back end that was skipped is named in the output, never compared.
    #[test]
    fn backends_agree_with_f64_loops() {
        let mut rng = polebench_core::rng::stream(2, polebench_core::rng::Stream::Checks(44));
        let all = [Backend::Portable, Backend::MatrixMultiply, Backend::Avx512];
        let (mut worst, mut compared) = ([0.0f64; 3], [0usize; 3]);
        for &(rows, inner, m) in &SHAPES {
            let mut draw = |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-1.0..1.0)).collect() };
            let (a, b, c0) = (draw(rows * inner), draw(inner * m), draw(rows * m));
            let wide = |v: &[f32]| -> Vec<f64> { v.iter().map(|&x| x as f64).collect() };
            let (a64, b64) = (wide(&a), wide(&b));
            for &(transposed, acc) in &[(false, false), (true, true), (false, true)] {
                // A as stored (rows×inner) or read transposed from an inner×rows array.
                let st = if transposed { (1, rows) } else { (inner, 1) };
                let mut want = wide(&c0);
                unsafe {
                    let (ap, bp, wp) = (a64.as_ptr(), b64.as_ptr(), want.as_mut_ptr());
                    rows_portable(rows, inner, m, ap, st.0, st.1, bp, m, wp, m, acc)
                };
                for (k, &be) in all.iter().enumerate() {
                    let mut got = c0.clone();
                    if rows_on(be, (rows, inner, m), &a, st, &b, &mut got, acc) {
                        worst[k] = worst[k].max(rel_err(&got, &want));
                        compared[k] += 1;
                    }
                }
            }
            // dot: Bt is m×inner; reuse `b` reshaped.
            let mut want = vec![0.0f64; rows * m];
            unsafe {
                let (ap, bp, wp) = (a64.as_ptr(), b64.as_ptr(), want.as_mut_ptr());
                dot_portable(rows, m, inner, ap, inner, bp, inner, wp, m, false)
            };
            for (k, &be) in all.iter().enumerate() {
                let mut got = vec![f32::NAN; rows * m];
                if dot_on(be, (rows, m, inner), &a, &b[..m * inner], &mut got) {
                    worst[k] = worst[k].max(rel_err(&got, &want));
                    compared[k] += 1;
                }
            }
        }
        let line: Vec<String> = all
            .iter()
            .enumerate()
            .map(|(k, be)| match compared[k] {
                0 => format!("{be:?}: not run (no AVX-512F on this CPU)"),
                n => format!("{be:?}: {:.2e} over {n} products", worst[k]),
            })
            .collect();
        println!("f32 back ends vs f64 loops, max |diff| / (1 + |ref|): {}", line.join("; "));
        // Portable and matrixmultiply run on every CPU; AVX-512 on every shape that fits it.
        assert_eq!(&compared[..2], &[4 * SHAPES.len(); 2]);
        let fits = 3 * SHAPES.len() + SHAPES.iter().filter(|s| s.1.is_multiple_of(16)).count();
        assert_eq!(compared[2], if avx512_detected() { fits } else { 0 }, "{line:?}");
        assert!(worst.iter().all(|w| *w < 1e-5), "{line:?}");
    }

    /// The fused weight-and-bias gradient (AVX-512: column sums inside the product) against
    /// f64 sums, and bit for bit against the same back end's product plus `col_sums` run
    /// separately: shapes with one and several contraction chunks, row counts off the block
    /// height and widths with 1–4 vectors per column block.
    #[test]
    fn weight_bias_grad_matches_separate_passes_and_f64() {
        let mut rng = polebench_core::rng::stream(4, polebench_core::rng::Stream::Checks(44));
        for &(n, n_in, n_out) in &[(256, 64, 64), (256, 4, 64), (37, 5, 48), (300, 3, 80), (9, 1, 16)] {
            let mut draw = |k: usize| -> Vec<f32> { (0..k).map(|_| rng.random_range(-1.0..1.0)).collect() };
            let (x, delta) = (draw(n * n_in), draw(n * n_out));
            let (mut dwt, mut db) = (vec![f32::NAN; n_in * n_out], vec![f32::NAN; n_out]);
            <f32 as super::super::Real>::weight_bias_grad(n, n_in, n_out, &x, &delta, &mut dwt, &mut db);
            let (mut sep_w, mut sep_b) = (vec![f32::NAN; n_in * n_out], vec![f32::NAN; n_out]);
            unsafe {
                let (xp, dp) = (x.as_ptr(), delta.as_ptr());
                rows_with(backend(), n_in, n, n_out, xp, 1, n_in, dp, n_out, sep_w.as_mut_ptr(), n_out, false)
            };
            <f32 as super::super::Real>::col_sums(&delta, n_out, &mut sep_b);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&dwt), bits(&sep_w), "dW {n}×{n_in}→{n_out}");
            assert_eq!(bits(&db), bits(&sep_b), "db {n}×{n_in}→{n_out}");
            let mut want_w = vec![0.0f64; n_in * n_out];
            let mut want_b = vec![0.0f64; n_out];
            for r in 0..n {
                for o in 0..n_out {
                    let d = delta[r * n_out + o] as f64;
                    want_b[o] += d;
                    for k in 0..n_in {
                        want_w[k * n_out + o] += x[r * n_in + k] as f64 * d;
                    }
                }
            }
            let (ew, eb) = (rel_err(&dwt, &want_w), rel_err(&db, &want_b));
            println!("weight_bias_grad ({:?}) {n}×{n_in}→{n_out}: vs f64 dW {ew:.2e}, db {eb:.2e}; separate passes: same bits", backend());
            assert!(ew < 1e-5 && eb < 1e-5, "{n}×{n_in}→{n_out}: {ew:e} {eb:e}");
        }
    }

    /// One product `C = A·B` (A `rows×inner`, B `inner×m`) and every epilogue the kernels fuse
    /// into it, in f64: `(plain, + bias then tanh, ⊙ (1 − a²), accumulated onto c0, B's column sums)`.
    #[allow(clippy::type_complexity)]
    fn epilogues_f64(
        (rows, inner, m): (usize, usize, usize),
        a: &[f32],
        b: &[f32],
        bias: &[f32],
        t: &[f32],
        c0: &[f32],
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut plain = vec![0.0f64; rows * m];
        for r in 0..rows {
            for j in 0..inner {
                for o in 0..m {
                    plain[r * m + o] += a[r * inner + j] as f64 * b[j * m + o] as f64;
                }
            }
        }
        let tanh = (0..rows * m).map(|i| (plain[i] + bias[i % m] as f64).tanh()).collect();
        let dtanh = (0..rows * m).map(|i| plain[i] * (1.0 - (t[i] as f64).powi(2))).collect();
        let acc = (0..rows * m).map(|i| plain[i] + c0[i] as f64).collect();
        let colsum = (0..m).map(|o| (0..inner).map(|j| b[j * m + o] as f64).sum()).collect();
        (plain, tanh, dtanh, acc, colsum)
    }

    /// The AVX-512 `rows` kernel called directly (wherever the CPU has AVX-512F, so under
    /// `POLEBENCH_NO_AVX512=1` too) with each of its epilogues — plain, bias + tanh, the tanh
    /// derivative factor, accumulation, B's column sums — against f64, on every register-block
    /// shape: row counts 1–13 (every block height 1–6 as a remainder, the 4-row column-sum
    /// block), widths of 1–8 vectors (1–4 per column block, several column blocks) and
    /// contractions of 1–130 (several 64-long chunks, ragged last chunk). A as stored and read
    /// transposed. Bounds (measured: 3.4e−6 and 2.3e−6): 1e−5 relative for the products and
    /// column sums, 5e−6 after the tanh.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn avx512_rows_epilogues_match_f64_on_every_block_shape() {
        if !avx512_detected() {
            println!("AVX-512 rows epilogues: not run (no AVX-512F on this CPU)");
            return;
        }
        let mut rng = polebench_core::rng::stream(6, polebench_core::rng::Stream::Checks(44));
        let (mut worst, mut worst_tanh, mut products) = (0.0f64, 0.0f64, 0usize);
        for rows in 1..=13 {
            for &m in &[16, 32, 48, 64, 80, 128] {
                for &inner in &[1, 2, 4, 17, 64, 65, 130] {
                    let mut draw =
                        |k: usize| -> Vec<f32> { (0..k).map(|_| rng.random_range(-1.0..1.0)).collect() };
                    let (a, b, bias, t, c0) =
                        (draw(rows * inner), draw(inner * m), draw(m), draw(rows * m), draw(rows * m));
                    let mut at = vec![0.0f32; rows * inner]; // A transposed: inner×rows
                    for r in 0..rows {
                        for j in 0..inner {
                            at[j * rows + r] = a[r * inner + j];
                        }
                    }
                    let (plain, tanh, dtanh, acc, colsum) =
                        epilogues_f64((rows, inner, m), &a, &b, &bias, &t, &c0);
                    let none = avx512::Epilogue::NONE;
                    let run = |(rsa, csa): (usize, usize),
                               src: &[f32],
                               init: &[f32],
                               accumulate: bool,
                               ep: avx512::Epilogue| {
                        let mut c = init.to_vec();
                        // SAFETY: the CPU has AVX-512F (checked above); every buffer has the named shape.
                        unsafe {
                            avx512::rows(
                                rows,
                                inner,
                                m,
                                src.as_ptr(),
                                rsa,
                                csa,
                                b.as_ptr(),
                                m,
                                c.as_mut_ptr(),
                                m,
                                accumulate,
                                ep,
                            )
                        };
                        c
                    };
                    let nan = vec![f32::NAN; rows * m];
                    for (strides, src) in [((inner, 1), &a), ((1, rows), &at)] {
                        let mut db = vec![f32::NAN; m];
                        let got = run(
                            strides,
                            src,
                            &nan,
                            false,
                            avx512::Epilogue { colsum: db.as_mut_ptr(), ..none },
                        );
                        worst = worst.max(rel_err(&got, &plain)).max(rel_err(&db, &colsum));
                        worst = worst.max(rel_err(&run(strides, src, &c0, true, none), &acc));
                        let ep = avx512::Epilogue { dtanh: t.as_ptr(), ..none };
                        worst = worst.max(rel_err(&run(strides, src, &nan, false, ep), &dtanh));
                        let ep = avx512::Epilogue { bias: bias.as_ptr(), tanh: true, ..none };
                        worst_tanh = worst_tanh.max(rel_err(&run(strides, src, &nan, false, ep), &tanh));
                        products += 4;
                    }
                }
            }
        }
        println!("AVX-512 rows epilogues vs f64 over {products} products: products and column sums {worst:.2e} relative, after bias + tanh {worst_tanh:.2e}");
        assert!(worst < 1e-5 && worst_tanh < 5e-6, "{worst:e} {worst_tanh:e}");
    }

    /// The AVX-512 `dot` kernel called directly against f64 for 1–6 outputs (one to four per
    /// pass over A, and a remainder pass), row counts on and off its 16-row groups and
    /// contractions of 1–5 vectors, overwriting and accumulating. Bound: 2e−6 relative.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn avx512_dot_matches_f64_for_every_output_grouping() {
        if !avx512_detected() {
            println!("AVX-512 dot: not run (no AVX-512F on this CPU)");
            return;
        }
        let mut rng = polebench_core::rng::stream(7, polebench_core::rng::Stream::Checks(44));
        let (mut worst, mut products) = (0.0f64, 0usize);
        for &rows in &[1, 2, 15, 16, 17, 33, 256] {
            for m in 1..=6 {
                for &inner in &[16, 32, 64, 80] {
                    let mut draw =
                        |k: usize| -> Vec<f32> { (0..k).map(|_| rng.random_range(-1.0..1.0)).collect() };
                    let (a, bt, c0) = (draw(rows * inner), draw(m * inner), draw(rows * m));
                    for accumulate in [false, true] {
                        let mut want: Vec<f64> =
                            c0.iter().map(|&x| if accumulate { x as f64 } else { 0.0 }).collect();
                        for r in 0..rows {
                            for o in 0..m {
                                want[r * m + o] += (0..inner)
                                    .map(|j| a[r * inner + j] as f64 * bt[o * inner + j] as f64)
                                    .sum::<f64>();
                            }
                        }
                        let mut got = if accumulate { c0.clone() } else { vec![f32::NAN; rows * m] };
                        // SAFETY: the CPU has AVX-512F (checked above); every buffer has the named shape.
                        unsafe {
                            avx512::dot(
                                rows,
                                m,
                                inner,
                                a.as_ptr(),
                                inner,
                                bt.as_ptr(),
                                inner,
                                got.as_mut_ptr(),
                                m,
                                accumulate,
                            )
                        };
                        worst = worst.max(rel_err(&got, &want));
                        products += 1;
                    }
                }
            }
        }
        println!("AVX-512 dot vs f64 over {products} products: {worst:.2e} relative");
        assert!(worst < 2e-6, "{worst:e}");
    }

    /// `POLEBENCH_NO_AVX512=1` hides AVX-512 (CI's second pass relies on it); unset, the
    /// detection stands. Meaningful in both passes: each checks its own half.
    #[test]
    fn no_avx512_variable_hides_avx512() {
        let hidden = std::env::var(NO_AVX512_VAR).as_deref() == Ok("1");
        println!(
            "{NO_AVX512_VAR} = 1: {hidden}; detected {}, used {}, isa {}",
            avx512_detected(),
            avx512_available(),
            isa()
        );
        if hidden {
            assert!(!avx512_available() && isa() != "avx512f" && backend() != Backend::Avx512);
        } else if std::env::var_os(NO_AVX512_VAR).is_none() {
            assert_eq!(avx512_available(), avx512_detected());
        }
    }

    /// The dispatched entry points the MLP calls (whatever back end is in force in this
    /// process: AVX-512, or matrixmultiply with `POLEBENCH_NO_AVX512=1` or on a CPU without it),
    /// with their fused bias/tanh epilogues, against f64: a dense tanh layer forward and the
    /// backward product through it.
    #[test]
    fn dispatched_dense_and_backprop_match_f64() {
        let mut rng = polebench_core::rng::stream(3, polebench_core::rng::Stream::Checks(44));
        for &(n, n_in, n_out) in &[(256, 64, 64), (37, 4, 64), (5, 64, 2), (9, 48, 32)] {
            let mut draw = |k: usize| -> Vec<f32> { (0..k).map(|_| rng.random_range(-1.0..1.0)).collect() };
            let (x, wt, bias) = (draw(n * n_in), draw(n_in * n_out), draw(n_out));
            let mut out = vec![f32::NAN; n * n_out];
            unsafe {
                dense_f32(n, n_in, n_out, x.as_ptr(), wt.as_ptr(), bias.as_ptr(), out.as_mut_ptr(), true)
            };
            let mut want = vec![0.0f64; n * n_out];
            for r in 0..n {
                for o in 0..n_out {
                    let s: f64 = (0..n_in).map(|k| x[r * n_in + k] as f64 * wt[k * n_out + o] as f64).sum();
                    want[r * n_out + o] = (s + bias[o] as f64).tanh();
                }
            }
            let e_fwd = rel_err(&out, &want);
            // Backward into this layer's input: dprev = (Δ·W) ⊙ (1 − a²), W = wtᵀ (n_out×n_in).
            let (delta, a) = (draw(n * n_out), draw(n * n_in));
            let mut w = vec![0.0f32; n_out * n_in];
            for k in 0..n_in {
                for o in 0..n_out {
                    w[o * n_in + k] = wt[k * n_out + o];
                }
            }
            let mut dprev = vec![f32::NAN; n * n_in];
            unsafe {
                backprop_tanh_f32(n, n_out, n_in, delta.as_ptr(), w.as_ptr(), a.as_ptr(), dprev.as_mut_ptr())
            };
            let mut want = vec![0.0f64; n * n_in];
            for r in 0..n {
                for k in 0..n_in {
                    let s: f64 =
                        (0..n_out).map(|o| delta[r * n_out + o] as f64 * w[o * n_in + k] as f64).sum();
                    let ak = a[r * n_in + k] as f64;
                    want[r * n_in + k] = s * (1.0 - ak * ak);
                }
            }
            let e_bwd = rel_err(&dprev, &want);
            println!(
                "dispatched ({:?}, isa {}) {n}×{n_in}→{n_out}: dense+tanh {e_fwd:.2e}, backprop {e_bwd:.2e}",
                backend(),
                isa()
            );
            assert!(e_fwd < 1e-5 && e_bwd < 1e-5, "{n}×{n_in}→{n_out}: {e_fwd:e} {e_bwd:e}");
        }
        assert_eq!(backend() == Backend::Avx512, avx512_available());
    }
}
