//! The multilayer perceptron: linear layers with tanh between them and a linear output. All
//! parameters live in one flat vector (`[W₀ᵀ, b₀, W₁ᵀ, b₁, …]`) so Adam, clipping and checkpoints
//! treat them as one array. Each weight is stored transposed, `in×out` row-major, because every
//! hot product then runs along contiguous output rows: forward is `Y = X·Wᵀ`, the weight
//! gradient `dWᵀ = Xᵀ·Δ`; only `dX = Δ·W` needs `W` itself, transposed into the workspace
//! once per backward pass. Checkpoints store PyTorch's `out×in` ([`Mlp::weight_out_in`]).
//! Forward keeps every layer's output in a [`Workspace`]; backward reads them to produce the
//! gradient of any loss whose derivative with respect to the outputs the caller supplies.

use super::{aligned_zeros, Aligned, Real, CACHE_LINE};

/// Where one layer's weights and bias sit in the flat parameter vector.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Span {
    w: usize,
    b: usize,
    n_in: usize,
    n_out: usize,
}

/// Output layers narrower than this use the dot-product kernel in forward.
const NARROW: usize = 16;

/// A tanh MLP with layer widths `sizes` (input first, output last).
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp<T> {
    sizes: Vec<usize>,
    spans: Vec<Span>,
    params: Aligned<T>,
}

/// Buffers for one forward/backward pass over up to `capacity` samples.
#[derive(Clone, Debug)]
pub struct Workspace<T> {
    capacity: usize,
    /// `acts[0]` is the input, `acts[l + 1]` the output of layer `l` (after tanh if hidden).
    acts: Vec<Aligned<T>>,
    delta: Aligned<T>,
    delta_prev: Aligned<T>,
    /// A weight in `out×in` form, or a narrow layer's gradient before transposition.
    scratch: Aligned<T>,
}

impl<T: Real> Workspace<T> {
    /// Buffers for `net` and batches of at most `capacity` samples.
    pub fn new(net: &Mlp<T>, capacity: usize) -> Self {
        let widest = *net.sizes.iter().max().unwrap_or(&1);
        let largest = net.spans.iter().map(|s| s.n_in * s.n_out).max().unwrap_or(1);
        Workspace {
            capacity,
            acts: net.sizes.iter().map(|&w| aligned_zeros(w * capacity)).collect(),
            delta: aligned_zeros(widest * capacity),
            delta_prev: aligned_zeros(widest * capacity),
            scratch: aligned_zeros(largest),
        }
    }

    /// The output rows of the last forward pass.
    pub fn output(&self, n: usize) -> &[T] {
        let last = self.acts.last().expect("at least one layer");
        &last[..n * (last.len() / self.capacity)]
    }
}

/// `dst (cols×rows) = srcᵀ` for a row-major `rows×cols` `src` ([`Real::transpose`]: gathers
/// sixteen at a time with AVX-512; exact either way).
fn transpose<T: Real>(src: &[T], rows: usize, cols: usize, dst: &mut [T]) {
    T::transpose(src, rows, cols, dst)
}

impl<T: Real> Mlp<T> {
    /// All-zero parameters with the given widths (`sizes.len() ≥ 2`, all widths ≥ 1).
    pub fn zeros(sizes: &[usize]) -> Self {
        assert!(sizes.len() >= 2 && sizes.iter().all(|&w| w > 0), "bad MLP widths {sizes:?}");
        let mut spans = Vec::new();
        let mut at = 0;
        for pair in sizes.windows(2) {
            let (n_in, n_out) = (pair[0], pair[1]);
            spans.push(Span { w: at, b: at + n_in * n_out, n_in, n_out });
            at += n_in * n_out + n_out;
        }
        Mlp { sizes: sizes.to_vec(), spans, params: aligned_zeros(at) }
    }

    /// Layer widths, input first.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }
    /// Number of linear layers.
    pub fn n_layers(&self) -> usize {
        self.spans.len()
    }
    pub fn n_params(&self) -> usize {
        self.params.len()
    }
    pub fn params(&self) -> &[T] {
        &self.params
    }
    pub fn params_mut(&mut self) -> &mut [T] {
        &mut self.params
    }
    /// Layer `l`'s weights as stored: `Wᵀ`, row-major `in×out`.
    pub fn weight_t(&self, l: usize) -> &[T] {
        let s = self.spans[l];
        &self.params[s.w..s.b]
    }
    /// Layer `l`'s weights in PyTorch's layout, row-major `out×in`.
    pub fn weight_out_in(&self, l: usize) -> Vec<T> {
        let s = self.spans[l];
        let mut w = vec![T::ZERO; s.n_in * s.n_out];
        transpose(self.weight_t(l), s.n_in, s.n_out, &mut w);
        w
    }
    /// Set layer `l`'s weights from a row-major `out×in` matrix.
    pub fn set_weight_out_in(&mut self, l: usize, w: &[T]) {
        let s = self.spans[l];
        assert_eq!(w.len(), s.n_in * s.n_out);
        transpose(w, s.n_out, s.n_in, &mut self.params[s.w..s.b]);
    }
    /// Layer `l`'s bias.
    pub fn bias(&self, l: usize) -> &[T] {
        let s = self.spans[l];
        &self.params[s.b..s.b + s.n_out]
    }
    pub fn bias_mut(&mut self, l: usize) -> &mut [T] {
        let s = self.spans[l];
        &mut self.params[s.b..s.b + s.n_out]
    }
    /// `(out, in)` of layer `l`.
    pub fn layer_shape(&self, l: usize) -> (usize, usize) {
        (self.spans[l].n_out, self.spans[l].n_in)
    }

    /// The same network in another scalar type.
    pub fn cast<U: Real>(&self) -> Mlp<U> {
        Mlp {
            sizes: self.sizes.clone(),
            spans: self.spans.clone(),
            params: Aligned::from_iter(CACHE_LINE, self.params.iter().map(|p| U::from_f64(p.to_f64()))),
        }
    }

    /// Forward `n` samples (`x` is `n × sizes[0]`, row-major); returns the `n × out` outputs.
    pub fn forward<'w>(&self, x: &[T], n: usize, ws: &'w mut Workspace<T>) -> &'w [T] {
        assert!(n <= ws.capacity, "batch {n} exceeds workspace capacity {}", ws.capacity);
        let n_in = self.sizes[0];
        ws.acts[0][..n * n_in].copy_from_slice(&x[..n * n_in]);
        let last = self.spans.len() - 1;
        for (l, s) in self.spans.iter().enumerate() {
            let (head, tail) = ws.acts.split_at_mut(l + 1);
            let input = &head[l][..n * s.n_in];
            let out = &mut tail[0][..n * s.n_out];
            let bias = &self.params[s.b..s.b + s.n_out];
            let wt = &self.params[s.w..s.b];
            if s.n_out < NARROW {
                // out[r][o] = b[o] + Σ_k x[r][k]·W[o][k], with W (out×in) rows contiguous.
                for row in out.chunks_exact_mut(s.n_out) {
                    row.copy_from_slice(bias);
                }
                let w = &mut ws.scratch[..s.n_in * s.n_out];
                transpose(wt, s.n_in, s.n_out, w);
                unsafe {
                    T::dot(
                        n,
                        s.n_out,
                        s.n_in,
                        input.as_ptr(),
                        s.n_in,
                        w.as_ptr(),
                        s.n_in,
                        out.as_mut_ptr(),
                        s.n_out,
                        true,
                    )
                };
                if l < last {
                    T::act_tanh_slice(out);
                }
            } else {
                // out (n×o) = x (n×i) · Wᵀ (i×o) + b, tanh on hidden layers.
                unsafe {
                    T::dense(
                        n,
                        s.n_in,
                        s.n_out,
                        input.as_ptr(),
                        wt.as_ptr(),
                        bias.as_ptr(),
                        out.as_mut_ptr(),
                        l < last,
                    )
                };
            }
        }
        ws.output(n)
    }

    /// Backward pass for the last [`forward`](Self::forward) of `n` samples. `d_out` is
    /// ∂loss/∂output (`n × out`); the parameter gradient is written (not added) into `grad`.
    pub fn backward(&self, n: usize, d_out: &[T], ws: &mut Workspace<T>, grad: &mut [T]) {
        assert_eq!(grad.len(), self.params.len());
        let n_out = *self.sizes.last().expect("layers");
        ws.delta[..n * n_out].copy_from_slice(&d_out[..n * n_out]);
        for l in (0..self.spans.len()).rev() {
            let s = self.spans[l];
            let delta = &ws.delta[..n * s.n_out];
            let input = &ws.acts[l][..n * s.n_in];
            if s.n_out < NARROW {
                // dW (o×i) = Δᵀ·X along contiguous input rows, then transposed into place.
                let dw = &mut ws.scratch[..s.n_in * s.n_out];
                unsafe {
                    T::rows(
                        s.n_out,
                        n,
                        s.n_in,
                        delta.as_ptr(),
                        1,
                        s.n_out,
                        input.as_ptr(),
                        s.n_in,
                        dw.as_mut_ptr(),
                        s.n_in,
                        false,
                    )
                };
                transpose(dw, s.n_out, s.n_in, &mut grad[s.w..s.b]);
                T::col_sums(delta, s.n_out, &mut grad[s.b..s.b + s.n_out]);
            } else {
                // dWᵀ (i×o) = Xᵀ (i×n) · Δ (n×o), and the bias gradient Σ_r Δ[r] beside it.
                let (dwt, db) = grad[s.w..s.b + s.n_out].split_at_mut(s.n_in * s.n_out);
                T::weight_bias_grad(n, s.n_in, s.n_out, input, delta, dwt, db);
            }
            if l == 0 {
                break;
            }
            // dX (n×i) = Δ (n×o) · W (o×i), then through tanh: × (1 − a²).
            let w = &mut ws.scratch[..s.n_in * s.n_out];
            transpose(&self.params[s.w..s.b], s.n_in, s.n_out, w);
            let dprev = &mut ws.delta_prev[..n * s.n_in];
            unsafe {
                T::backprop_tanh(
                    n,
                    s.n_out,
                    s.n_in,
                    delta.as_ptr(),
                    w.as_ptr(),
                    input.as_ptr(),
                    dprev.as_mut_ptr(),
                )
            };
            std::mem::swap(&mut ws.delta, &mut ws.delta_prev);
        }
    }

    /// Forward one sample without a workspace (for `Controller::act`, which takes `&self`).
    /// Uses stack buffers for widths up to 256 and the heap beyond. The loop is compiled a
    /// second time for AVX-512 and chosen at run time (basin scans call this once per control
    /// step); it forms no FMA, so both versions give the same bits (tested below).
    pub fn forward_one(&self, x: &[T], out: &mut [T]) {
        #[cfg(target_arch = "x86_64")]
        if super::isa::avx512_available() {
            // SAFETY: the CPU has AVX-512F (checked above).
            unsafe { self.forward_one_avx512(x, out) };
            return;
        }
        self.forward_one_loop(x, out);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn forward_one_avx512(&self, x: &[T], out: &mut [T]) {
        self.forward_one_loop(x, out);
    }

    #[inline(always)]
    fn forward_one_loop(&self, x: &[T], out: &mut [T]) {
        const STACK: usize = 256;
        let widest = *self.sizes.iter().max().expect("layers");
        let mut heap;
        let mut stack = [T::ZERO; 2 * STACK];
        let buf: &mut [T] = if widest <= STACK {
            &mut stack
        } else {
            heap = vec![T::ZERO; 2 * widest];
            &mut heap
        };
        let half = buf.len() / 2;
        let (a, b) = buf.split_at_mut(half);
        a[..self.sizes[0]].copy_from_slice(&x[..self.sizes[0]]);
        let (mut cur, mut next) = (a, b);
        let last = self.spans.len() - 1;
        for (l, s) in self.spans.iter().enumerate() {
            let y = &mut next[..s.n_out];
            y.copy_from_slice(&self.params[s.b..s.b + s.n_out]);
            for (k, &xk) in cur[..s.n_in].iter().enumerate() {
                let row = &self.params[s.w + k * s.n_out..s.w + (k + 1) * s.n_out];
                for (yo, &w) in y.iter_mut().zip(row) {
                    *yo += xk * w;
                }
            }
            if l < last {
                for v in y.iter_mut() {
                    *v = v.act_tanh();
                }
            }
            std::mem::swap(&mut cur, &mut next);
        }
        let n_out = *self.sizes.last().expect("layers");
        out[..n_out].copy_from_slice(&cur[..n_out]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `forward_one` on every CPU: the AVX-512 build against the portable loop bit for bit
    /// wherever the CPU has AVX-512F (called directly, so `POLEBENCH_NO_AVX512` does not hide
    /// it), the dispatched call against the loop bit for bit, and both against the same network
    /// in f64 through the batched `forward` (libm tanh, other code) to f32 precision, which holds
    /// whichever path the dispatch took.
    #[test]
    fn forward_one_dispatch_is_bit_identical() {
        let mut rng = polebench_core::rng::stream(9, polebench_core::rng::Stream::Checks(41));
        let mut net: Mlp<f32> = super::super::init::orthogonal_mlp(&[4, 64, 64, 2], 1.4, 0.5, &mut rng);
        // Non-zero biases (initialisation leaves them at zero), so every term is exercised.
        for l in 0..net.n_layers() {
            for (i, b) in net.bias_mut(l).iter_mut().enumerate() {
                *b = 0.05 * ((i % 7) as f32 - 3.0);
            }
        }
        let net64: Mlp<f64> = net.cast();
        let mut ws64 = Workspace::new(&net64, 1);
        let (mut bad, mut bad_avx512, mut worst) = (0u32, 0u32, 0.0f64);
        let differ = |a: &[f32; 2], b: &[f32; 2]| {
            (a[0].to_bits() != b[0].to_bits() || a[1].to_bits() != b[1].to_bits()) as u32
        };
        for i in 0..2000 {
            let x: Vec<f32> = (0..4).map(|k| ((i * 7 + k * 13) % 101) as f32 / 10.0 - 5.0).collect();
            let (mut dispatched, mut looped, mut wide) = ([0f32; 2], [0f32; 2], [0f64; 2]);
            net.forward_one(&x, &mut dispatched);
            net.forward_one_loop(&x, &mut looped);
            bad += differ(&dispatched, &looped);
            #[cfg(target_arch = "x86_64")]
            if super::super::isa::avx512_detected() {
                let mut v = [0f32; 2];
                // SAFETY: the CPU has AVX-512F (checked above).
                unsafe { net.forward_one_avx512(&x, &mut v) };
                bad_avx512 += differ(&v, &looped);
            }
            let x64: Vec<f64> = x.iter().map(|&v| v as f64).collect();
            // the batched forward in f64: other code than forward_one's loop
            wide.copy_from_slice(net64.forward(&x64, 1, &mut ws64));
            for k in 0..2 {
                worst = worst.max((dispatched[k] as f64 - wide[k]).abs() / (1.0 + wide[k].abs()));
            }
        }
        println!(
            "forward_one: dispatched vs loop {bad} differ, AVX-512 build vs loop {bad_avx512} differ (run: {}), vs f64 {worst:.2e}",
            super::super::isa::avx512_detected()
        );
        assert_eq!((bad, bad_avx512), (0, 0));
        assert!(worst < 1e-5, "forward_one vs f64: {worst:e}");
    }

    /// Backward against central differences of a fixed linear functional of the outputs, f64.
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn backward_matches_finite_differences() {
        let mut rng = polebench_core::rng::stream(5, polebench_core::rng::Stream::Checks(40));
        let mut net: Mlp<f64> = super::super::init::orthogonal_mlp(&[3, 7, 5, 2], 1.4, 0.7, &mut rng);
        // Non-zero biases so their gradients are exercised away from a symmetric point.
        for (i, p) in net.params_mut().iter_mut().enumerate() {
            *p += 0.01 * ((i % 7) as f64 - 3.0);
        }
        let n = 6;
        let x: Vec<f64> = (0..n * 3).map(|i| ((i * 37 % 11) as f64 - 5.0) / 4.0).collect();
        let c: Vec<f64> = (0..n * 2).map(|i| ((i * 13 % 7) as f64 - 3.0) / 3.0).collect();
        let mut ws = Workspace::new(&net, n);
        let f = |net: &Mlp<f64>, ws: &mut Workspace<f64>| -> f64 {
            net.forward(&x, n, ws).iter().zip(&c).map(|(y, c)| y * c).sum()
        };
        f(&net, &mut ws);
        let mut grad = vec![0.0; net.n_params()];
        net.backward(n, &c, &mut ws, &mut grad);
        let mut worst: f64 = 0.0;
        for i in 0..net.n_params() {
            let h = 1e-6;
            let p0 = net.params()[i];
            net.params_mut()[i] = p0 + h;
            let up = f(&net, &mut ws);
            net.params_mut()[i] = p0 - h;
            let dn = f(&net, &mut ws);
            net.params_mut()[i] = p0;
            let fd = (up - dn) / (2.0 * h);
            worst = worst.max((fd - grad[i]).abs() / (fd.abs() + grad[i].abs()).max(1e-6));
        }
        assert!(worst < 1e-6, "max relative error {worst:e}");
        // forward_one agrees with the batched forward.
        let mut one = [0.0; 2];
        net.forward_one(&x[3..6], &mut one);
        let batched = net.forward(&x, n, &mut ws);
        assert!((one[0] - batched[2]).abs() < 1e-12 && (one[1] - batched[3]).abs() < 1e-12);
    }

    /// The f32 path (fast tanh, the run-time-chosen kernels) against the same network in f64
    /// (libm tanh, portable loops) on the training shapes: agreement to f32 precision.
    #[test]
    fn f32_fast_path_matches_f64_reference() {
        let mut rng = polebench_core::rng::stream(8, polebench_core::rng::Stream::Checks(45));
        for sizes in [[4usize, 64, 64, 2], [4, 64, 64, 1], [4, 48, 32, 3]] {
            let net64: Mlp<f64> = super::super::init::orthogonal_mlp(&sizes, 2f64.sqrt(), 1.0, &mut rng);
            let net32: Mlp<f32> = net64.cast();
            let n = 37;
            let x64: Vec<f64> = (0..n * 4).map(|i| ((i * 29 % 17) as f64 - 8.0) / 10.0).collect();
            let x32: Vec<f32> = x64.iter().map(|&v| v as f32).collect();
            let out = sizes[3];
            let d64: Vec<f64> = (0..n * out).map(|i| ((i * 11 % 5) as f64 - 2.0) / 7.0).collect();
            let d32: Vec<f32> = d64.iter().map(|&v| v as f32).collect();
            let (mut w64, mut w32) = (Workspace::new(&net64, n), Workspace::new(&net32, n));
            let y64 = net64.forward(&x64, n, &mut w64).to_vec();
            let y32 = net32.forward(&x32, n, &mut w32).to_vec();
            let (mut g64, mut g32) = (vec![0.0; net64.n_params()], vec![0.0f32; net32.n_params()]);
            net64.backward(n, &d64, &mut w64, &mut g64);
            net32.backward(n, &d32, &mut w32, &mut g32);
            let scale = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let err = |a: &[f32], b: &[f64]| {
                a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((*x as f64 - y).abs())) / scale(b)
            };
            let (ey, eg) = (err(&y32, &y64), err(&g32, &g64));
            assert!(ey < 1e-5 && eg < 1e-5, "{sizes:?}: outputs {ey:e}, gradients {eg:e}");
        }
    }
}
