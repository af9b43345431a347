//! The two matrix-product shapes the MLP needs, with B and C row-contiguous:
//! `rows`: C = [C +] A·B (A with arbitrary strides; covers forward, dX and dW), and
//! `dot`: C[r][o] = [C +] Σ_j A[r][j]·Bt[o][j] (forward of a narrow output layer).
//! Three back ends: portable loops (any scalar, any shape), `matrixmultiply`, and AVX-512
//! register-blocked kernels (f32, widths a multiple of 16, picked at run time when the CPU has
//! AVX-512F). `polebench bench ppo` times all three on the minibatch step; the fastest is the
//! default. Each back end is deterministic; they differ from each other in rounding (FMA), so
//! results are reproducible per machine, not across CPUs with different instruction sets.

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

/// Whether this CPU can run the AVX-512 kernels.
pub fn avx512_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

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

/// `rows` product for f32 through the chosen back end.
///
/// # Safety
/// As [`rows_portable`].
#[allow(clippy::too_many_arguments)]
pub unsafe fn rows_f32(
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
    match backend() {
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

/// `dot` product for f32 through the chosen back end.
///
/// # Safety
/// As [`dot_portable`].
#[allow(clippy::too_many_arguments)]
pub unsafe fn dot_f32(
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
    match backend() {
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
        let ep = avx512::Epilogue { bias, tanh, dtanh: std::ptr::null() };
        avx512::rows(n, n_in, n_out, x, n_in, 1, wt, n_out, out, n_out, false, ep);
        return;
    }
    let o = std::slice::from_raw_parts_mut(out, n * n_out);
    let b = std::slice::from_raw_parts(bias, n_out);
    for row in o.chunks_exact_mut(n_out) {
        row.copy_from_slice(b);
    }
    rows_f32(n, n_in, n_out, x, n_in, 1, wt, n_out, out, n_out, true);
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
        let ep = avx512::Epilogue { bias: std::ptr::null(), tanh: false, dtanh: a };
        avx512::rows(n, n_out, n_in, delta, n_out, 1, w, n_in, dprev, n_in, false, ep);
        return;
    }
    rows_f32(n, n_out, n_in, delta, n_out, 1, w, n_in, dprev, n_in, false);
    super::tanh::tanh_backward_in_place(
        std::slice::from_raw_parts_mut(dprev, n * n_in),
        std::slice::from_raw_parts(a, n * n_in),
    );
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;

    /// One register block: `R` rows × `NV`·16 columns of C, accumulated over all of `inner`.
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn block<const R: usize, const NV: usize>(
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
        let mut acc = [[_mm512_setzero_ps(); NV]; R];
        if !ep.bias.is_null() {
            for row in acc.iter_mut() {
                for (v, x) in row.iter_mut().enumerate() {
                    *x = _mm512_loadu_ps(ep.bias.add(16 * v));
                }
            }
        } else if accumulate {
            for (r, row) in acc.iter_mut().enumerate() {
                for (v, x) in row.iter_mut().enumerate() {
                    *x = _mm512_loadu_ps(c.add(r * ldc + 16 * v));
                }
            }
        }
        for j in 0..inner {
            let brow = b.add(j * ldb);
            let mut bv = [_mm512_setzero_ps(); NV];
            for (v, x) in bv.iter_mut().enumerate() {
                *x = _mm512_loadu_ps(brow.add(16 * v));
            }
            for (r, row) in acc.iter_mut().enumerate() {
                let x = _mm512_set1_ps(*a.add(r * rsa + j * csa));
                for (v, y) in row.iter_mut().enumerate() {
                    *y = _mm512_fmadd_ps(x, bv[v], *y);
                }
            }
        }
        for (r, row) in acc.iter().enumerate() {
            for (v, x) in row.iter().enumerate() {
                let mut y = if ep.tanh { crate::nn::tanh::tanh16(*x) } else { *x };
                if !ep.dtanh.is_null() {
                    // y · (1 − a²), the same operations as the portable loop (no FMA).
                    let a = _mm512_loadu_ps(ep.dtanh.add(r * ldc + 16 * v));
                    y = _mm512_mul_ps(y, _mm512_sub_ps(_mm512_set1_ps(1.0), _mm512_mul_ps(a, a)));
                }
                _mm512_storeu_ps(c.add(r * ldc + 16 * v), y);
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
    }

    impl Epilogue {
        pub const NONE: Epilogue = Epilogue { bias: std::ptr::null(), tanh: false, dtanh: std::ptr::null() };
    }

    macro_rules! dispatch {
        ($rr:expr, $nv:expr, $($args:expr),*) => {
            match ($rr, $nv) {
                (4, 4) => block::<4, 4>($($args),*),
                (4, 3) => block::<4, 3>($($args),*),
                (4, 2) => block::<4, 2>($($args),*),
                (4, 1) => block::<4, 1>($($args),*),
                (3, 4) => block::<3, 4>($($args),*),
                (3, 3) => block::<3, 3>($($args),*),
                (3, 2) => block::<3, 2>($($args),*),
                (3, 1) => block::<3, 1>($($args),*),
                (2, 4) => block::<2, 4>($($args),*),
                (2, 3) => block::<2, 3>($($args),*),
                (2, 2) => block::<2, 2>($($args),*),
                (2, 1) => block::<2, 1>($($args),*),
                (1, 4) => block::<1, 4>($($args),*),
                (1, 3) => block::<1, 3>($($args),*),
                (1, 2) => block::<1, 2>($($args),*),
                _ => block::<1, 1>($($args),*),
            }
        };
    }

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
                    let rr = (rows - r).min(4);
                    let e = Epilogue {
                        bias: if ep.bias.is_null() || !first { std::ptr::null() } else { ep.bias.add(c0) },
                        tanh: ep.tanh && last,
                        dtanh: if ep.dtanh.is_null() || !last {
                            std::ptr::null()
                        } else {
                            ep.dtanh.add(r * ldc + c0)
                        },
                    };
                    let acc = if first { accumulate } else { true };
                    dispatch!(
                        rr,
                        nv,
                        kc,
                        a_j.add(r * rsa),
                        rsa,
                        csa,
                        b_j.add(c0),
                        ldb,
                        c.add(r * ldc + c0),
                        ldc,
                        acc,
                        e
                    );
                    r += rr;
                }
                c0 += 16 * nv;
            }
            j0 += kc;
        }
    }

    /// `inner` must be a multiple of 16.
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
        for r in 0..rows {
            let arow = a.add(r * lda);
            for o in 0..m {
                let brow = bt.add(o * ldbt);
                let mut s = _mm512_setzero_ps();
                let mut j = 0;
                while j < inner {
                    s = _mm512_fmadd_ps(_mm512_loadu_ps(arow.add(j)), _mm512_loadu_ps(brow.add(j)), s);
                    j += 16;
                }
                let cp = c.add(r * ldc + o);
                let v = _mm512_reduce_add_ps(s);
                *cp = if accumulate { *cp + v } else { v };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    /// Every back end against f64 portable loops, on the MLP's shapes and awkward ones.
    #[test]
    fn backends_agree_with_f64_loops() {
        let mut rng = crate::rng::stream(2, crate::rng::Stream::Checks(44));
        let mut worst = 0.0f64;
        for &(rows, inner, m) in &[
            (256, 64, 64),
            (64, 256, 64),
            (4, 256, 64),
            (256, 4, 64),
            (2, 256, 64),
            (7, 33, 48),
            (5, 3, 16),
            (3, 5, 80),
        ] {
            let a: Vec<f32> = (0..rows * inner).map(|_| rng.random_range(-1.0..1.0)).collect();
            let b: Vec<f32> = (0..inner * m).map(|_| rng.random_range(-1.0..1.0)).collect();
            let c0: Vec<f32> = (0..rows * m).map(|_| rng.random_range(-1.0..1.0)).collect();
            let (a64, b64): (Vec<f64>, Vec<f64>) =
                (a.iter().map(|&x| x as f64).collect(), b.iter().map(|&x| x as f64).collect());
            for &(transposed, acc) in &[(false, false), (true, true), (false, true)] {
                // A as stored (rows×inner) or read transposed from an inner×rows array.
                let (rsa, csa) = if transposed { (1, rows) } else { (inner, 1) };
                let mut want: Vec<f64> = c0.iter().map(|&x| x as f64).collect();
                unsafe {
                    rows_portable(
                        rows,
                        inner,
                        m,
                        a64.as_ptr(),
                        rsa,
                        csa,
                        b64.as_ptr(),
                        m,
                        want.as_mut_ptr(),
                        m,
                        acc,
                    )
                };
                for be in [Backend::Portable, Backend::MatrixMultiply, Backend::Avx512] {
                    let mut got = c0.clone();
                    let f = |g: &mut Vec<f32>| unsafe {
                        match be {
                            Backend::Portable => rows_portable(
                                rows,
                                inner,
                                m,
                                a.as_ptr(),
                                rsa,
                                csa,
                                b.as_ptr(),
                                m,
                                g.as_mut_ptr(),
                                m,
                                acc,
                            ),
                            Backend::MatrixMultiply => matrixmultiply::sgemm(
                                rows,
                                inner,
                                m,
                                1.0,
                                a.as_ptr(),
                                rsa as isize,
                                csa as isize,
                                b.as_ptr(),
                                m as isize,
                                1,
                                if acc { 1.0 } else { 0.0 },
                                g.as_mut_ptr(),
                                m as isize,
                                1,
                            ),
                            #[cfg(target_arch = "x86_64")]
                            Backend::Avx512 if avx512_available() && m.is_multiple_of(16) => avx512::rows(
                                rows,
                                inner,
                                m,
                                a.as_ptr(),
                                rsa,
                                csa,
                                b.as_ptr(),
                                m,
                                g.as_mut_ptr(),
                                m,
                                acc,
                                avx512::Epilogue::NONE,
                            ),
                            _ => {}
                        }
                    };
                    f(&mut got);
                    for (g, w) in got.iter().zip(&want) {
                        worst = worst.max((*g as f64 - w).abs() / (1.0 + w.abs()));
                    }
                }
            }
            // dot: Bt is m×inner; reuse `b` reshaped.
            let bt = &b[..m * inner];
            let bt64 = &b64[..m * inner];
            let mut want = vec![0.0f64; rows * m];
            unsafe {
                dot_portable(
                    rows,
                    m,
                    inner,
                    a64.as_ptr(),
                    inner,
                    bt64.as_ptr(),
                    inner,
                    want.as_mut_ptr(),
                    m,
                    false,
                )
            };
            #[cfg(target_arch = "x86_64")]
            if avx512_available() && inner.is_multiple_of(16) {
                let mut got = vec![0.0f32; rows * m];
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
                        false,
                    )
                };
                for (g, w) in got.iter().zip(&want) {
                    worst = worst.max((*g as f64 - w).abs() / (1.0 + w.abs()));
                }
            }
        }
        println!(
            "f32 back ends vs f64 loops: max |diff| / (1 + |ref|) = {worst:.2e} (AVX-512 available: {})",
            avx512_available()
        );
        assert!(worst < 1e-5, "{worst:e}");
    }
}
