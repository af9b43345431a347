//! Many observations through one network with exactly the arithmetic of [`Mlp::forward_one`]:
//! every output element is its bias plus the products `x[k]·W[k][o]` added in the order
//! `k = 0, 1, …` with no fused multiply-add, then the same tanh. Only the loop order across rows
//! changes (four rows share each weight row while it is in registers), so a batched evaluation
//! gives, row for row, the bits one-state-at-a-time evaluation gives — which is what lets the
//! basin's batched episodes reproduce every sequential figure exactly. With AVX-512 an `f32`
//! network's layers take [`super::rows_avx512`]'s kernel instead of this module's loops (the
//! same operations sixteen lanes at a time, more of them in flight; see [`Real::rows_layer_exact`]).

use super::{Aligned, Mlp, Real, CACHE_LINE};

/// Rows processed together: four rows share each weight vector while it is in registers.
const BLOCK: usize = 4;

/// Reusable activation buffers for [`Mlp::forward_rows`], cache-line aligned as the network's
/// parameters are (see [`Aligned`]).
#[derive(Clone, Debug)]
pub struct RowScratch<T> {
    a: Aligned<T>,
    b: Aligned<T>,
}

impl<T> Default for RowScratch<T> {
    fn default() -> Self {
        RowScratch { a: Aligned::new(CACHE_LINE), b: Aligned::new(CACHE_LINE) }
    }
}

impl<T: Real> Mlp<T> {
    /// Forward `n` rows of `x` (`n × sizes[0]`, row-major) and return the `n × out` outputs,
    /// each row bit-identical to [`Mlp::forward_one`] on that row.
    pub fn forward_rows<'s>(&self, x: &[T], n: usize, scratch: &'s mut RowScratch<T>) -> &'s [T] {
        #[cfg(target_arch = "x86_64")]
        if super::isa::avx512_available() {
            // SAFETY: the CPU has AVX-512F (checked above).
            return unsafe { self.forward_rows_avx512(x, n, scratch) };
        }
        self.forward_rows_loop(x, n, scratch)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn forward_rows_avx512<'s>(&self, x: &[T], n: usize, scratch: &'s mut RowScratch<T>) -> &'s [T] {
        self.forward_rows_loop(x, n, scratch)
    }

    #[inline(always)]
    fn forward_rows_loop<'s>(&self, x: &[T], n: usize, scratch: &'s mut RowScratch<T>) -> &'s [T] {
        let sizes = self.sizes();
        let n_in0 = sizes[0];
        let RowScratch { a, b } = scratch;
        a.clear();
        a.extend_from_slice(&x[..n * n_in0]);
        let (mut cur, mut next) = (a, b);
        let layers = sizes.len() - 1;
        for l in 0..layers {
            let (n_in, n_out) = (sizes[l], sizes[l + 1]);
            // Every element is written below: the buffer only grows, never is cleared.
            if next.len() < n * n_out {
                next.resize(n * n_out, T::ZERO);
            }
            let (x, y) = (&cur[..n * n_in], &mut next[..n * n_out]);
            let at = Layer { wt: self.weight_t(l), bias: self.bias(l), n_in, n_out, tanh: l + 1 < layers };
            if !T::rows_layer_exact(&at, n, x, y) {
                layer(at.wt, at.bias, n_in, n_out, x, y);
                if at.tanh {
                    // Element by element, as `forward_one` does: the slice version's AVX-512
                    // kernel rounds differently (FMA, rcp14).
                    for v in y.iter_mut() {
                        *v = v.act_tanh();
                    }
                }
            }
            std::mem::swap(&mut cur, &mut next);
        }
        &cur[..n * sizes[layers]]
    }
}

impl Mlp<f32> {
    /// [`Mlp::forward_rows`] with this thread's own buffers, kept between calls (an evaluation
    /// makes one call per plant step, and allocating and zeroing two buffers each time was a
    /// measurable part of it); `read` gets the `n × out` outputs.
    pub fn forward_rows_pooled<R>(&self, x: &[f32], n: usize, read: impl FnOnce(&[f32]) -> R) -> R {
        thread_local! {
            static SCRATCH: std::cell::RefCell<RowScratch<f32>> = std::cell::RefCell::default();
        }
        SCRATCH.with(|s| match s.try_borrow_mut() {
            Ok(mut scratch) => read(self.forward_rows(x, n, &mut scratch)),
            // Called again from inside `read`: that call gets buffers of its own.
            Err(_) => read(self.forward_rows(x, n, &mut RowScratch::default())),
        })
    }
}

/// One layer as [`Mlp::forward_rows`] runs it: `y = x·wt + bias`, then tanh if `tanh`.
#[derive(Clone, Copy, Debug)]
pub struct Layer<'a, T> {
    /// `n_in × n_out`, row-major.
    pub wt: &'a [T],
    pub bias: &'a [T],
    pub n_in: usize,
    pub n_out: usize,
    /// A hidden layer: [`Real::act_tanh`] on every output.
    pub tanh: bool,
}

/// Output lanes accumulated in registers at once (one AVX-512 vector of f32).
const LANES: usize = 16;

/// `y[r][o] = b[o] + Σ_k x[r][k]·wt[k][o]`, the sum taken in order of `k`; `wt` is `n_in × n_out`.
/// Blocks of [`BLOCK`] rows × [`LANES`] outputs are accumulated in local arrays (registers), so
/// each weight vector is loaded once per block of rows; the remainders take the plain loop.
#[inline(always)]
fn layer<T: Real>(wt: &[T], bias: &[T], n_in: usize, n_out: usize, x: &[T], y: &mut [T]) {
    if n_out < LANES {
        return narrow(wt, bias, n_in, n_out, x, y);
    }
    let full = n_out - n_out % LANES;
    let mut xs = x.chunks_exact(BLOCK * n_in);
    let mut ys = y.chunks_exact_mut(BLOCK * n_out);
    for (xb, yb) in (&mut xs).zip(&mut ys) {
        for o0 in (0..full).step_by(LANES) {
            let mut acc = [[T::ZERO; LANES]; BLOCK];
            for a in acc.iter_mut() {
                a.copy_from_slice(&bias[o0..o0 + LANES]);
            }
            for k in 0..n_in {
                let w: &[T; LANES] = wt[k * n_out + o0..k * n_out + o0 + LANES].try_into().expect("lanes");
                for (r, a) in acc.iter_mut().enumerate() {
                    let xr = xb[r * n_in + k];
                    for l in 0..LANES {
                        a[l] += xr * w[l];
                    }
                }
            }
            for (r, a) in acc.iter().enumerate() {
                yb[r * n_out + o0..r * n_out + o0 + LANES].copy_from_slice(a);
            }
        }
        for r in 0..BLOCK {
            plain(
                wt,
                bias,
                n_in,
                n_out,
                full,
                &xb[r * n_in..(r + 1) * n_in],
                &mut yb[r * n_out..(r + 1) * n_out],
            );
        }
    }
    for (xr, yr) in xs.remainder().chunks_exact(n_in).zip(ys.into_remainder().chunks_exact_mut(n_out)) {
        plain(wt, bias, n_in, n_out, 0, xr, yr);
    }
}

/// A layer narrower than [`LANES`] (the two logits): [`LANES`] rows at a time with the rows in
/// the lanes — the block's inputs transposed once, then each output of all rows accumulated
/// together, still in order of `k`.
#[inline(always)]
fn narrow<T: Real>(wt: &[T], bias: &[T], n_in: usize, n_out: usize, x: &[T], y: &mut [T]) {
    let mut xt = vec![T::ZERO; n_in * LANES];
    let mut xs = x.chunks_exact(LANES * n_in);
    let mut ys = y.chunks_exact_mut(LANES * n_out);
    for (xb, yb) in (&mut xs).zip(&mut ys) {
        for (r, row) in xb.chunks_exact(n_in).enumerate() {
            for (k, &v) in row.iter().enumerate() {
                xt[k * LANES + r] = v;
            }
        }
        for o in 0..n_out {
            let mut acc = [bias[o]; LANES];
            for k in 0..n_in {
                let w = wt[k * n_out + o];
                let col: &[T; LANES] = xt[k * LANES..(k + 1) * LANES].try_into().expect("lanes");
                for l in 0..LANES {
                    acc[l] += col[l] * w;
                }
            }
            for (r, v) in acc.iter().enumerate() {
                yb[r * n_out + o] = *v;
            }
        }
    }
    for (xr, yr) in xs.remainder().chunks_exact(n_in).zip(ys.into_remainder().chunks_exact_mut(n_out)) {
        plain(wt, bias, n_in, n_out, 0, xr, yr);
    }
}

/// Outputs `from..n_out` of one row, [`Mlp::forward_one`]'s loop.
#[inline(always)]
fn plain<T: Real>(wt: &[T], bias: &[T], n_in: usize, n_out: usize, from: usize, x: &[T], y: &mut [T]) {
    let y = &mut y[from..];
    y.copy_from_slice(&bias[from..]);
    for (k, &xk) in x[..n_in].iter().enumerate() {
        for (yo, &w) in y.iter_mut().zip(&wt[k * n_out + from..(k + 1) * n_out]) {
            *yo += xk * w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Batch sizes on and around every block size: the portable loop's 4 rows and 16-row narrow
    /// blocks, and the AVX-512 kernel's 4-row blocks and 16-row narrow blocks.
    const BATCHES: [usize; 22] =
        [0, 1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 32, 33, 47, 48, 63, 64, 65, 67, 100];

    /// Networks whose layers take every code path: 64 wide (one group of four output vectors),
    /// widths off the 16-lane vector (masked last vector), wider than four vectors (a group and a
    /// remainder), output layers 1–4 wide (rows in the lanes) and 5–6 wide (the general block).
    fn shapes() -> Vec<Vec<usize>> {
        vec![
            vec![4, 64, 64, 2],
            vec![4, 7, 19, 1],
            vec![4, 64, 64, 1],
            vec![4, 33, 80, 3],
            vec![4, 128, 96, 4],
            vec![4, 16, 5],
            vec![4, 17, 4, 6],
        ]
    }

    /// Deterministic inputs with some far outside tanh's clamp (|x| > 9 after the first layer).
    fn inputs<T: Real>(n: usize, width: usize) -> Vec<T> {
        (0..n * width)
            .map(|i| T::from_f64(((i as f64) * 0.731).sin() * 2.5 + if i % 37 == 0 { 30.0 } else { 0.0 }))
            .collect()
    }

    fn network(sizes: &[usize], seed: u32) -> Mlp<f32> {
        let mut rng = polebench_core::rng::stream(5, polebench_core::rng::Stream::Checks(40 + seed));
        let mut net: Mlp<f32> = crate::nn::init::orthogonal_mlp(sizes, 1.4, 1.0, &mut rng);
        // Non-zero biases (initialisation leaves them at zero), so every term is exercised.
        for l in 0..net.n_layers() {
            for (i, b) in net.bias_mut(l).iter_mut().enumerate() {
                *b = 0.05 * ((i % 7) as f32 - 3.0);
            }
        }
        net
    }

    fn same_bits<T: Real>(a: &[T], b: &[T]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_f64().to_bits() == y.to_f64().to_bits())
    }

    /// Every row of a batched forward equals `forward_one` on that row, bit for bit, for batch
    /// sizes on and off every block and for f32 and f64 networks. Under `POLEBENCH_NO_AVX512=1`
    /// both sides take the portable loops; otherwise f32 takes the AVX-512 kernel.
    #[test]
    fn rows_match_forward_one_bit_for_bit() {
        fn check<T: Real>(net: &Mlp<T>) {
            let mut scratch = RowScratch::default();
            let (w_in, w) = (net.sizes()[0], *net.sizes().last().unwrap());
            // Largest batch first: the scratch buffers are reused longer than needed afterwards.
            for &n in BATCHES.iter().rev() {
                let x: Vec<T> = inputs(n, w_in);
                let out = net.forward_rows(&x, n, &mut scratch).to_vec();
                assert_eq!(out.len(), n * w);
                for r in 0..n {
                    let mut one = vec![T::ZERO; w];
                    net.forward_one(&x[r * w_in..(r + 1) * w_in], &mut one);
                    let got = &out[r * w..(r + 1) * w];
                    assert!(same_bits(&one, got), "{:?} row {r} of {n}: {one:?} vs {got:?}", net.sizes());
                }
            }
        }
        for (i, sizes) in shapes().iter().enumerate() {
            let net = network(sizes, i as u32);
            check(&net);
            check(&net.cast::<f64>());
        }
    }

    /// The AVX-512 kernel called directly wherever the CPU has it (so the `POLEBENCH_NO_AVX512`
    /// pass checks it too) against the portable layer and its tanh, layer by layer, with and
    /// without the tanh; and its sixteen-lane tanh against `fast_tanh` on inputs spread over
    /// every exponent (bit patterns), infinities and NaN.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn avx512_kernel_matches_the_portable_loop() {
        if !super::super::isa::avx512_detected() {
            println!("rows AVX-512 kernel: not run (no AVX-512F on this CPU)");
            return;
        }
        let mut checked = 0usize;
        for (i, sizes) in shapes().iter().enumerate() {
            let net = network(sizes, i as u32);
            for l in 0..net.n_layers() {
                let (n_in, n_out) = (sizes[l], sizes[l + 1]);
                for tanh in [false, true] {
                    let at = Layer { wt: net.weight_t(l), bias: net.bias(l), n_in, n_out, tanh };
                    for n in BATCHES {
                        let x: Vec<f32> = inputs(n, n_in);
                        let mut want = vec![0.0f32; n * n_out];
                        layer(at.wt, at.bias, n_in, n_out, &x, &mut want);
                        if tanh {
                            want.iter_mut().for_each(|v| *v = super::super::tanh::fast_tanh(*v));
                        }
                        let mut got = vec![f32::NAN; n * n_out];
                        // SAFETY: the CPU has AVX-512F (checked above).
                        unsafe { super::super::rows_avx512::layer(&at, n, &x, &mut got) };
                        assert!(same_bits(&want, &got), "{sizes:?} layer {l} tanh {tanh} n {n}");
                        checked += n * n_out;
                    }
                }
            }
        }
        let mut xs: Vec<f32> = (0..1u32 << 20).map(|i| f32::from_bits(i.wrapping_mul(4093))).collect();
        xs.extend([0.0, -0.0, 9.0, -9.0, 8.999_999, f32::INFINITY, f32::NEG_INFINITY, f32::NAN]);
        let mut bad = 0;
        for c in xs.chunks(16) {
            let mut v = [0.0f32; 16];
            v[..c.len()].copy_from_slice(c);
            let mut out = [0.0f32; 16];
            // SAFETY: the CPU has AVX-512F (checked above); both arrays hold 16 lanes.
            unsafe {
                use std::arch::x86_64::{_mm512_loadu_ps, _mm512_storeu_ps};
                let t = super::super::rows_avx512::fast_tanh16(_mm512_loadu_ps(v.as_ptr()));
                _mm512_storeu_ps(out.as_mut_ptr(), t);
            }
            for (&x, &y) in v.iter().zip(&out) {
                let want = super::super::tanh::fast_tanh(x);
                bad += (want.to_bits() != y.to_bits() && !(want.is_nan() && y.is_nan())) as usize;
            }
        }
        println!("rows AVX-512 kernel: {checked} layer outputs and {} tanh inputs, all bit-identical to the portable loop and fast_tanh", xs.len());
        assert_eq!(bad, 0, "fast_tanh16 differs from fast_tanh on {bad} inputs");
    }
}
