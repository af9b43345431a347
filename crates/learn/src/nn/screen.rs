//! The greedy action of a two-output network (the argmax of two logits or Q-values) at the cost
//! of a fused-multiply-add forward, with the exact answer guaranteed.
//!
//! The exact forward ([`Mlp::forward_one`], and [`Mlp::forward_rows`] row for row) rounds every
//! product and every sum separately, so that batched and single-state evaluations agree to the
//! bit. That is two vector operations per multiply-add where a fused multiply-add is one, and it
//! was three quarters of `compare`. But a greedy episode reads only *which* output is larger, and
//! that rarely depends on the last bits. So [`Argmax2::decide`] computes the first layer's sums
//! as the exact forward does (its inputs are not bounded, so fused sums' error could not be),
//! the other hidden layers' with fused multiply-adds, every activation with a cheaper tanh, and
//! the difference of the two outputs `d′ = out′[1] − out′[0]` directly (one output column, taken
//! from the registers the last hidden layer is in), and compares it with a bound `B` on
//! `|d′ − (out[1] − out[0])|`, where `out` is the exact forward's output:
//!
//! - `d′ > B` proves `out[1] > out[0]` (action 1), `d′ < −B` proves `out[1] < out[0]` (action 0);
//! - otherwise the row is left undecided and the caller runs the exact forward on it.
//!
//! `B` depends only on the weights, from standard floating-point error analysis (Higham,
//! *Accuracy and Stability of Numerical Algorithms*, §3.1: a recursive sum of `n` rounded
//! products is within `γ_{n+1} Σ|terms|` of the real sum, `γ_m = m·u/(1 − m·u)`, `u = 2⁻²⁴`), the
//! hidden activations being bounded, tanh being 1-Lipschitz, and the largest errors of the three
//! tanh approximations involved over every f32 ([`FAST_TANH_ERROR`], [`TANH16_ERROR`],
//! [`TANH16_ROUGH_ERROR`], each checked over all 2^32 inputs by a test). It is derived step by
//! step in [`error_bound`]. NaN anywhere makes
//! `d′` NaN, which neither comparison passes, so such rows go to the exact path (and its
//! checks) too.
//!
//! [`Argmax2::against_any_f32`] builds the same screen against another runtime's forward of the
//! network (tract's, for ONNX policies that are plain MLPs), tanh or ReLU: its first layer's sums
//! are then not the reference's, so the bound is per row, `B = β₀ + ⟨τ_x, |x|⟩ + Σ_l ⟨τ_l, a_l⟩`
//! (the ReLU activations `a_l` being the screen's own), derived in
//! [`super::screen_reference::RowBound::of`].

pub use super::rounding::Activation;
use super::rounding::{gamma, output_difference, TANH16_ERROR, TANH16_ROUGH_ERROR};
#[cfg(target_arch = "x86_64")]
use super::rows::Layer;
#[cfg(target_arch = "x86_64")]
use super::rows_avx512::{hidden_difference, layer_as, EXACT_SUMS, FUSED};
use super::screen_reference::RowBound;
use super::{Aligned, Mlp, CACHE_LINE};
use std::sync::atomic::{AtomicU64, Ordering};

/// An upper bound on `|fast_tanh(x) − tanh(x)|` over every f32 `x` (infinities included): the
/// exact forward's activation. `tanh_errors_are_below_their_bounds_everywhere` checks every
/// input against f64 `tanh`. The bound's other terms are hundreds of times larger for the
/// networks polebench trains, so a loose figure costs nothing.
pub const FAST_TANH_ERROR: f64 = 1e-6;

/// Half the smallest positive subnormal f32, 2⁻¹⁵⁰: the absolute error a product or fused
/// multiply-add whose result underflows may add beyond the relative model.
const UNDERFLOW: f64 = 1.0 / (1u128 << 100) as f64 / (1u64 << 50) as f64;

/// `B`, the largest `|d′ − (out[1] − out[0])|` [`Argmax2::decide`] can see for any input whose
/// first hidden layer is finite, or `None` where no useful bound exists (not a network with at
/// least one hidden layer and two outputs, or weights so large that a sum could overflow).
///
/// Layer by layer, `δ` bounds how far the screen's hidden activations `a′` are from the exact
/// forward's `a`:
/// - the first hidden layer's sums are computed exactly, and its activations with `tanh16`
///   where the exact forward has `fast_tanh`: `δ = ε₁₆ + ε` (each is within its bound of tanh);
/// - a later hidden unit `i` with `n` inputs: the exact sum is within `γ_{n+1}(|b_i| + Σ_k
///   |w_ki|)` of the real sum `z*(a)` (`fast_tanh`'s outputs are in [−1, 1]), the fused one
///   within `γ_n(|b_i| + m·Σ_k |w_ki|)` of `z*(a′)`, where `m = 1 + ε′` bounds the screen's
///   previous activations (`tanh16` after the first layer, `tanh16_rough` after later ones: they
///   may round a little past ±1, by at most their error bound ε′); `|z*(a′) − z*(a)| ≤
///   Σ_k |w_ki|·δ_k`; each of the `3n` operations may add [`UNDERFLOW`]; tanh is 1-Lipschitz, and
///   `tanh16_rough` at the one point and `fast_tanh` at the other are within
///   [`TANH16_ROUGH_ERROR`] and [`FAST_TANH_ERROR`] of it; and no two activations differ by more
///   than `2 + ε′`;
/// - the output difference, `d′ = c + Σ_k u_k·a′_k` with `c` and `u_k` the f32-rounded `b₁ − b₀`
///   and `v₁ₖ − v₀ₖ`, `m` bounding the last hidden activations: within `γ_{n+10}(|c| + m·Σ|u_k|)` of its real value (no term passes more
///   than `n + 10` roundings, see [`super::rows_avx512::hidden_difference`]), which is within
///   `|c − (b₁ − b₀)| + m·Σ|u_k − (v₁ₖ − v₀ₖ)|` (the differences computed exactly in f64) of the
///   real difference at `a′`, which is within `Σ|v₁ₖ − v₀ₖ|·δ_k` of the one at `a`; each exact
///   output is within `γ_{n+1}(|b_o| + Σ|v_ok|)` of its real value at `a`.
///
/// The sum is taken in f64 over at most a few thousand positive terms (relative error below
/// 1e−12), and enlarged by one part in 10⁹ to cover that.
pub fn error_bound(net: &Mlp<f32>) -> Option<f64> {
    let layers = net.n_layers();
    if layers < 2 || net.sizes()[layers] != 2 {
        return None;
    }
    let abs = |v: f32| (v as f64).abs();
    // The largest magnitude of the screen's activations so far, and how far each may be from
    // the exact forward's.
    let mut m = 1.0 + TANH16_ERROR;
    let mut delta = vec![TANH16_ERROR + FAST_TANH_ERROR; net.sizes()[1]];
    for l in 1..layers - 1 {
        let (n_in, n_out) = (net.sizes()[l], net.sizes()[l + 1]);
        let (wt, bias) = (net.weight_t(l), net.bias(l));
        let mut next = Vec::with_capacity(n_out);
        for (i, &b) in bias.iter().enumerate() {
            let column = (0..n_in).map(|k| abs(wt[k * n_out + i]));
            let s = column.clone().sum::<f64>();
            let carried: f64 = column.zip(&delta).map(|(w, d)| w * d).sum();
            let magnitude = abs(b) + s;
            if magnitude.is_nan() || magnitude >= 1e30 {
                return None;
            }
            let rounding = gamma(n_in + 1) * (abs(b) + s) + gamma(n_in) * (abs(b) + m * s);
            let z = rounding + carried + (3 * n_in) as f64 * UNDERFLOW;
            next.push((z + TANH16_ROUGH_ERROR + FAST_TANH_ERROR).min(2.0 + TANH16_ROUGH_ERROR));
        }
        delta = next;
        m = 1.0 + TANH16_ROUGH_ERROR;
    }
    let n = net.sizes()[layers - 1];
    let (wt, bias) = (net.weight_t(layers - 1), net.bias(layers - 1));
    let (c, u) = output_difference(net);
    let exact_diff = |k: usize| wt[2 * k + 1] as f64 - wt[2 * k] as f64;
    let (mut sum_u, mut representation, mut carried) = (0.0, 0.0, 0.0);
    let mut outputs = abs(bias[0]) + abs(bias[1]);
    for k in 0..n {
        sum_u += abs(u[k]);
        representation += (u[k] as f64 - exact_diff(k)).abs();
        carried += exact_diff(k).abs() * delta[k];
        outputs += abs(wt[2 * k]) + abs(wt[2 * k + 1]);
    }
    if outputs.is_nan() || outputs >= 1e30 {
        return None;
    }
    let bias_rounding = (c[0] as f64 - (bias[1] as f64 - bias[0] as f64)).abs();
    let bound = gamma(n + 10) * (abs(c[0]) + m * sum_u)
        + bias_rounding
        + m * representation
        + carried
        + gamma(n + 1) * outputs
        + (3 * n) as f64 * UNDERFLOW * 2.0;
    bound.is_finite().then_some(bound * (1.0 + 1e-9))
}

/// What the screen's answer must equal, and so what its bound covers.
#[derive(Debug)]
enum Reference {
    /// polebench's exact forward ([`Mlp::forward_one`]): one bound for every row
    /// ([`error_bound`]).
    Exact(f64),
    /// Another f32 implementation of the network (any summation order, with or without fused
    /// multiply-adds): a bound per row, linear in that row's magnitudes
    /// ([`super::screen_reference::RowBound::of`]).
    Any(RowBound),
}

/// A network's argmax screen: its weights, the output difference column and the bound.
#[derive(Debug)]
pub struct Argmax2 {
    net: Mlp<f32>,
    activation: Activation,
    diff_bias: [f32; 1],
    diff_wt: Aligned<f32>,
    reference: Reference,
    decided: AtomicU64,
    undecided: AtomicU64,
}

impl Argmax2 {
    /// The screen of `net`, or `None` where it cannot help: no AVX-512 (the fused kernels are
    /// AVX-512 code; elsewhere the exact forward is used as before), or no [`error_bound`].
    pub fn new(net: &Mlp<f32>) -> Option<Argmax2> {
        let bound = error_bound(net)?;
        Argmax2::with(net, Activation::Tanh, Reference::Exact(bound))
    }

    /// The screen of `net` (its hidden layers' activation `activation`) against any other f32
    /// forward of it whose tanh is within `reference_tanh_error` of tanh (e.g. tract's): its
    /// decisions are that forward's `out[1] > out[0]`. `None` as for [`Argmax2::new`], or where
    /// [`RowBound::of`] finds no bound.
    pub fn against_any_f32(
        net: &Mlp<f32>,
        activation: Activation,
        reference_tanh_error: f64,
    ) -> Option<Argmax2> {
        let bound = RowBound::of(net, activation, reference_tanh_error)?;
        Argmax2::with(net, activation, Reference::Any(bound))
    }

    fn with(net: &Mlp<f32>, activation: Activation, reference: Reference) -> Option<Argmax2> {
        if !super::isa::avx512_available() {
            return None;
        }
        let (diff_bias, diff_wt) = output_difference(net);
        Some(Argmax2 {
            net: net.clone(),
            activation,
            diff_bias,
            diff_wt,
            reference,
            decided: AtomicU64::new(0),
            undecided: AtomicU64::new(0),
        })
    }

    /// `B`: a row is decided when `|d′| > B`. For a screen against any f32 forward, whose bound
    /// grows with each row's magnitudes, the part every row has (a row of zeros').
    pub fn bound(&self) -> f64 {
        match &self.reference {
            Reference::Exact(b) => *b,
            Reference::Any(b) => b.constant,
        }
    }

    /// Rows decided and left undecided so far, over every call.
    pub fn counts(&self) -> (u64, u64) {
        (self.decided.load(Ordering::Relaxed), self.undecided.load(Ordering::Relaxed))
    }

    /// For each of the `n` rows of `x` (`n × inputs`): `Some(out[1] > out[0])` of the reference
    /// forward where the screen proves it, `None` where the caller must run that forward.
    pub fn decide(&self, x: &[f32], n: usize, verdicts: &mut Vec<Option<bool>>) {
        verdicts.clear();
        self.rows(x, n, |d, bound| {
            verdicts.extend((0..n).map(|r| {
                let (d, b) = (d[r] as f64, bound(r));
                if d > b {
                    Some(true)
                } else if d < -b {
                    Some(false)
                } else {
                    None
                }
            }));
        });
        let undecided = verdicts.iter().filter(|v| v.is_none()).count() as u64;
        self.undecided.fetch_add(undecided, Ordering::Relaxed);
        self.decided.fetch_add(n as u64 - undecided, Ordering::Relaxed);
    }

    /// `d′` and the bound of every row (NaN where the row is beyond what the bound covers): what
    /// [`Argmax2::decide`] compares, for tests.
    #[cfg(test)]
    pub(crate) fn differences_and_bounds(&self, x: &[f32], n: usize) -> (Vec<f32>, Vec<f64>) {
        self.rows(x, n, |d, bound| (d.to_vec(), (0..n).map(bound).collect()))
    }

    /// `read(d′, bound)` for the `n` rows of `x`, from this thread's buffers (kept between calls,
    /// as [`Mlp::forward_rows_pooled`] keeps its own).
    fn rows<R>(&self, x: &[f32], n: usize, read: impl FnOnce(&[f32], &dyn Fn(usize) -> f64) -> R) -> R {
        thread_local! {
            static SCRATCH: std::cell::RefCell<([Aligned<f32>; 3], Vec<f64>)> = std::cell::RefCell::new((scratch(), Vec::new()));
        }
        let inputs = self.net.sizes()[0];
        SCRATCH.with(|s| {
            let mut guard = s.try_borrow_mut();
            let mut own = (scratch(), Vec::new());
            let bufs = match guard.as_deref_mut() {
                Ok(b) => b,
                Err(_) => &mut own,
            };
            let ([a, b, d], dots) = bufs;
            let d = self.differences_into(x, n, [a, b, d], dots);
            match &self.reference {
                Reference::Exact(bound) => read(d, &|_| *bound),
                Reference::Any(bound) => {
                    read(d, &|r| bound.of_row(&x[r * inputs..(r + 1) * inputs], |l| dots[l * n + r]))
                }
            }
        })
    }

    #[cfg(not(target_arch = "x86_64"))]
    fn differences_into<'b>(
        &self,
        _: &[f32],
        _: usize,
        _: [&'b mut Aligned<f32>; 3],
        _: &mut Vec<f64>,
    ) -> &'b [f32] {
        unreachable!("Argmax2::new returns None without AVX-512")
    }

    /// `d′` for every row; with ReLU, also `dots[l·n + r]`, hidden layer `l`'s activations of row
    /// `r` weighed by the per-row bound's coefficients ([`RowBound::layer_dot`]).
    #[cfg(target_arch = "x86_64")]
    fn differences_into<'b>(
        &self,
        x: &[f32],
        n: usize,
        [a, b, d]: [&'b mut Aligned<f32>; 3],
        dots: &mut Vec<f64>,
    ) -> &'b [f32] {
        use super::rows_avx512::{EXACT_SUMS_RELU, FUSED_RELU};
        let sizes = self.net.sizes();
        assert!(x.len() >= n * sizes[0], "{} inputs for {n} rows of {}", x.len(), sizes[0]);
        let widest = sizes.iter().max().copied().unwrap_or(1);
        for buf in [&mut *a, &mut *b, &mut *d] {
            // Every element read is written first: the buffers only grow.
            if buf.len() < n * widest {
                buf.resize(n * widest, 0.0);
            }
        }
        let d = &mut d[..n];
        d.fill(self.diff_bias[0]);
        let hidden = self.net.n_layers() - 1;
        let relu = self.activation == Activation::Relu;
        dots.clear();
        let (mut cur, mut next): (&mut Aligned<f32>, &mut Aligned<f32>) = (a, b);
        cur[..n * sizes[0]].copy_from_slice(&x[..n * sizes[0]]);
        for l in 0..hidden {
            let (n_in, n_out) = (sizes[l], sizes[l + 1]);
            let at = Layer { wt: self.net.weight_t(l), bias: self.net.bias(l), n_in, n_out, tanh: true };
            let (x, y) = (&cur[..n * n_in], &mut next[..n * n_out]);
            // SAFETY: an `Argmax2` exists only where AVX-512F is available (checked in `with`).
            unsafe {
                // The first layer's inputs are not bounded, so fused sums' error could not be: the
                // exact forward's sums (and `tanh16`).
                match (l, relu) {
                    (0, false) => layer_as::<EXACT_SUMS>(&at, n, x, y),
                    (0, true) => layer_as::<EXACT_SUMS_RELU>(&at, n, x, y),
                    (_, true) => layer_as::<FUSED_RELU>(&at, n, x, y),
                    _ if l + 1 < hidden => layer_as::<FUSED>(&at, n, x, y),
                    _ => {
                        hidden_difference(&at, &self.diff_wt, n, x, d);
                        return d;
                    }
                }
            }
            if let (true, Reference::Any(bound)) = (relu, &self.reference) {
                dots.extend(y.chunks_exact(n_out).map(|row| bound.layer_dot(l, row)));
            }
            std::mem::swap(&mut cur, &mut next);
        }
        // One tanh hidden layer, or ReLU (whose dots needed the activations stored): the
        // difference column as a one-output fused layer.
        let n_in = sizes[hidden];
        let at = Layer { wt: &self.diff_wt, bias: &self.diff_bias, n_in, n_out: 1, tanh: false };
        // SAFETY: as above.
        unsafe { layer_as::<FUSED>(&at, n, &cur[..n * n_in], d) };
        d
    }
}

/// Empty buffers for [`Argmax2::rows`], cache-line aligned like the weights they meet.
fn scratch() -> [Aligned<f32>; 3] {
    [Aligned::new(CACHE_LINE), Aligned::new(CACHE_LINE), Aligned::new(CACHE_LINE)]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rayon::prelude::*;

    /// Bit patterns per work item of the exhaustive check.
    pub(crate) const ITEM: u32 = 1 << 12;
    /// Where f64 `tanh` moves by at most this across a range of consecutive inputs, every
    /// `tanh(x)` inside lies between its values at the ends (tanh is increasing), so the error
    /// of every output in the range is bounded by its distance to the farther end: the figure
    /// reported is an upper estimate, at most this much above the true largest error.
    const BRACKET: f64 = 1e-8;
    /// glibc's f64 `tanh` is within an ulp (2.2e−16 near 1): far below this.
    pub(crate) const REFERENCE_ERROR: f64 = 1e-15;

    /// Largest error so far and an input where it is (a NaN error is the largest).
    #[derive(Clone, Copy, Debug, Default)]
    pub(crate) struct Worst(pub(crate) f64, pub(crate) f32);

    impl Worst {
        fn with(self, e: f64, x: f32) -> Worst {
            if e > self.0 || e.is_nan() {
                Worst(e, x)
            } else {
                self
            }
        }
        pub(crate) fn merge(self, o: Worst) -> Worst {
            self.with(o.0, o.1)
        }
    }

    /// The smallest and largest of `ys`, and whether any is NaN: sixteen lanes at a time (with
    /// AVX-512 where the CPU has it).
    fn min_max(ys: &[f32]) -> (f32, f32, bool) {
        #[inline(always)]
        fn run(ys: &[f32]) -> (f32, f32, bool) {
            let (mut lo, mut hi, mut nan) = ([f32::INFINITY; 16], [f32::NEG_INFINITY; 16], [false; 16]);
            let mut chunks = ys.chunks_exact(16);
            for c in &mut chunks {
                for l in 0..16 {
                    lo[l] = if c[l] < lo[l] { c[l] } else { lo[l] };
                    hi[l] = if c[l] > hi[l] { c[l] } else { hi[l] };
                    nan[l] |= c[l].is_nan();
                }
            }
            for &y in chunks.remainder() {
                lo[0] = lo[0].min(y);
                hi[0] = hi[0].max(y);
                nan[0] |= y.is_nan();
            }
            let fold = |v: [f32; 16], f: fn(f32, f32) -> f32| v.into_iter().reduce(f).unwrap_or(f32::NAN);
            (fold(lo, f32::min), fold(hi, f32::max), nan.contains(&true))
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f")]
        unsafe fn run_avx512(ys: &[f32]) -> (f32, f32, bool) {
            run(ys)
        }
        #[cfg(target_arch = "x86_64")]
        if super::super::isa::avx512_detected() {
            // SAFETY: the CPU has AVX-512F (checked above).
            return unsafe { run_avx512(ys) };
        }
        run(ys)
    }

    /// The worst error of `ys[lo..=hi]` (the outputs for `xs[lo..=hi]`) against tanh, given
    /// `t_lo = tanh(xs[lo])` and `t_hi = tanh(xs[hi])`: bracketed where tanh moves little over
    /// the range, halved (sharing the midpoint) where it moves more. An output outside
    /// [−1 − `slack`, 1 + `slack`], or NaN, counts as an infinite error.
    pub(crate) fn bracketed(
        xs: &[f32],
        ys: &[f32],
        (lo, hi): (usize, usize),
        (t_lo, t_hi): (f64, f64),
        slack: f64,
    ) -> Worst {
        if (t_hi - t_lo).abs() <= BRACKET || hi - lo <= 1 {
            let (a, b) = (t_lo.min(t_hi), t_lo.max(t_hi));
            let (y_min, y_max, nan) = min_max(&ys[lo..=hi]);
            let (y_min, y_max) = (y_min as f64, y_max as f64);
            // Each output's own tanh lies in [a, b], so it is within max(b − y_min, y_max − a)
            // of it; at one or two points the ends are the exact values.
            let e = if hi - lo <= 1 {
                (y_max - b).abs().max((y_min - a).abs())
            } else {
                (b - y_min).max(y_max - a)
            };
            let outside = nan || y_min < -1.0 - slack || y_max > 1.0 + slack;
            return Worst(if outside { f64::INFINITY } else { e }, xs[lo]);
        }
        let mid = (lo + hi) / 2;
        let t_mid = (xs[mid] as f64).tanh();
        bracketed(xs, ys, (lo, mid), (t_lo, t_mid), slack).merge(bracketed(
            xs,
            ys,
            (mid, hi),
            (t_mid, t_hi),
            slack,
        ))
    }

    /// `fast_tanh` on every input, in a loop the compiler vectorises (with AVX-512 where the CPU
    /// has it: the same operations, so the same bits).
    fn scalar_outputs(xs: &[f32], ys: &mut [f32]) {
        #[inline(always)]
        fn run(xs: &[f32], ys: &mut [f32]) {
            for (y, &x) in ys.iter_mut().zip(xs) {
                *y = super::super::tanh::fast_tanh(x);
            }
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f")]
        unsafe fn run_avx512(xs: &[f32], ys: &mut [f32]) {
            run(xs, ys)
        }
        #[cfg(target_arch = "x86_64")]
        if super::super::isa::avx512_detected() {
            // SAFETY: the CPU has AVX-512F (checked above).
            return unsafe { run_avx512(xs, ys) };
        }
        run(xs, ys)
    }

    /// `tanh16`, or `tanh16_rough` if `rough`, on every input (a multiple of 16 of them).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn vector_outputs(xs: &[f32], ys: &mut [f32], rough: bool) {
        use super::super::tanh::{tanh16, tanh16_rough};
        use std::arch::x86_64::{_mm512_loadu_ps, _mm512_storeu_ps};
        for (x, y) in xs.chunks_exact(16).zip(ys.chunks_exact_mut(16)) {
            let v = _mm512_loadu_ps(x.as_ptr());
            _mm512_storeu_ps(y.as_mut_ptr(), if rough { tanh16_rough(v) } else { tanh16(v) });
        }
    }

    /// Patterns `start..start + ITEM`: the worst errors of `fast_tanh`, `tanh16` and
    /// `tanh16_rough` (the last two where `vector`, i.e. the CPU has AVX-512F; otherwise zero).
    /// An item whose exponent bits are all ones holds an infinity at most (its first pattern) and
    /// NaNs, which are skipped.
    fn item(start: u32, vector: bool) -> [Worst; 3] {
        let mut xs: Vec<f32> = (start..=start + (ITEM - 1)).map(f32::from_bits).collect();
        if xs[0].is_infinite() || xs[0].is_nan() {
            xs.truncate(usize::from(xs[0].is_infinite()));
        }
        if xs.is_empty() {
            return Default::default();
        }
        let ends = (0, xs.len() - 1);
        let t = ((xs[0] as f64).tanh(), (xs[ends.1] as f64).tanh());
        let mut ys = vec![0.0f32; xs.len()];
        scalar_outputs(&xs, &mut ys);
        let scalar = bracketed(&xs, &ys, ends, t, 0.0);
        if !vector || !xs.len().is_multiple_of(16) {
            // Only the lone infinity is not a multiple of 16: the vector functions clamp it like
            // every input beyond ±9, which the neighbouring items cover.
            return [scalar, Worst::default(), Worst::default()];
        }
        // The vector functions may round a little past ±1; their error bounds limit how far (the
        // screen's bound takes 1 + ε′ as the largest magnitude of its activations).
        let mut vector_worst = [(TANH16_ERROR, false), (TANH16_ROUGH_ERROR, true)]
            .map(|(slack, rough)| {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: `vector` is set only where the CPU has AVX-512F.
                unsafe {
                    vector_outputs(&xs, &mut ys, rough)
                };
                bracketed(&xs, &ys, ends, t, slack)
            })
            .into_iter();
        [scalar, vector_worst.next().unwrap_or_default(), vector_worst.next().unwrap_or_default()]
    }

    /// Every f32 input (both signs, subnormals, the clamped range, infinities): `fast_tanh`, the
    /// exact forward's activation, and `tanh16` and `tanh16_rough`, the screen's, are within
    /// [`FAST_TANH_ERROR`], [`TANH16_ERROR`] and [`TANH16_ROUGH_ERROR`] of f64 `tanh` — the
    /// constants [`error_bound`] relies on — and `fast_tanh` never leaves [−1, 1]. The other two
    /// are AVX-512 code, checked where the CPU has it (the screen exists only there).
    #[test]
    fn tanh_errors_are_below_their_bounds_everywhere() {
        #[cfg(target_arch = "x86_64")]
        let vector = super::super::isa::avx512_detected();
        #[cfg(not(target_arch = "x86_64"))]
        let vector = false;
        let items = ((1u64 << 32) / ITEM as u64) as u32;
        let worst = (0..items)
            .into_par_iter()
            .map(|i| item(i * ITEM, vector))
            .reduce(Default::default, |a, b| [0, 1, 2].map(|k| a[k].merge(b[k])));
        let checks =
            [("fast_tanh", FAST_TANH_ERROR), ("tanh16", TANH16_ERROR), ("tanh16_rough", TANH16_ROUGH_ERROR)];
        for (k, (name, bound)) in checks.into_iter().enumerate() {
            if k > 0 && !vector {
                println!("{name}: not checked (no AVX-512F on this CPU)");
                continue;
            }
            let (e, at) = (worst[k].0 + REFERENCE_ERROR, worst[k].1);
            println!("{name}: largest |error| against f64 tanh over all 2^32 f32 inputs ≤ {e:.3e} (near {at}); bound {bound:e}");
            assert!(e <= bound, "{name} error {e:e} near {at} (infinite: an output beyond ±(1 + its bound))");
        }
    }

    /// Networks whose screens take every path: one hidden layer (the difference as a one-output
    /// layer), two and three (the fused middle layer), widths off the sixteen-lane vector and
    /// wider than four vectors; ordinary and large gains; and the trained fixture checkpoint.
    fn networks() -> Vec<(String, Mlp<f32>)> {
        let mut nets = Vec::new();
        let shapes: [&[usize]; 5] =
            [&[4, 64, 64, 2], &[4, 32, 2], &[4, 17, 33, 2], &[4, 64, 64, 64, 2], &[4, 128, 96, 2]];
        for (i, sizes) in shapes.iter().enumerate() {
            for gain in [1.4, 4.0] {
                let mut rng =
                    polebench_core::rng::stream(9, polebench_core::rng::Stream::Checks(60 + i as u32));
                let mut net: Mlp<f32> = super::super::init::orthogonal_mlp(sizes, gain, gain, &mut rng);
                for l in 0..net.n_layers() {
                    for (j, b) in net.bias_mut(l).iter_mut().enumerate() {
                        *b = 0.07 * ((j % 5) as f32 - 2.0);
                    }
                }
                nets.push((format!("{sizes:?} gain {gain}"), net));
            }
        }
        let fixture = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/fixtures/quick_baseline_seed3.safetensors");
        nets.push(("trained fixture".into(), crate::ppo::load_checkpoint(&fixture).expect("fixture").actor));
        nets
    }

    /// The per-row claim of a screen against a reference forward, tallied over a test's rows.
    #[derive(Default)]
    pub(crate) struct RowCheck {
        worst: f64,
        decided: usize,
        rows: usize,
    }

    impl RowCheck {
        /// One row: `d′` within `bound` of the reference's `out[1] − out[0]`, and a decided row
        /// with the reference's action.
        pub(crate) fn row(&mut self, at: &str, d: f32, out: [f32; 2], bound: f64, verdict: Option<bool>) {
            let gap = (d as f64 - (out[1] as f64 - out[0] as f64)).abs();
            assert!(gap <= bound, "{at}: |d′ − d_ref| = {gap:e} > B = {bound:e}");
            self.worst = self.worst.max(gap / bound);
            if let Some(one) = verdict {
                assert_eq!(one, out[1] > out[0], "{at}");
                self.decided += 1;
            }
            self.rows += 1;
        }

        /// Print the worst gap and the rows decided; most rows must be decided.
        pub(crate) fn report(&self, name: &str, bound: &str) {
            let (worst, decided, rows) = (self.worst, self.decided, self.rows);
            println!("{name}: {bound}, worst |d′ − d_ref| = {worst:.2e}·B, {decided} of {rows} rows decided");
            assert!(decided * 2 > rows, "{name}: the screen decided only {decided} of {rows} rows");
        }
    }

    /// Observations over and beyond CartPole's: uniform in the box the study's states fill, every
    /// 13th row scaled by 40 (first-layer sums far into tanh's clamp).
    fn observations(n: usize) -> Vec<f32> {
        let states = crate::policy::probe_states(n, 4);
        let mut x = Vec::with_capacity(4 * n);
        for (r, s) in states.iter().enumerate() {
            let scale = if r % 13 == 0 { 40.0 } else { 1.0 };
            x.extend(s.map(|v| (v * scale) as f32));
        }
        x
    }

    /// On every row of every network, at batch sizes on and off each block: the screen's `d′` is
    /// within `B` of the exact forward's `out[1] − out[0]` (the bound's whole claim), and every
    /// row it decides gets the exact forward's action. The worst `|d′ − d| / B` is printed: how
    /// much room the worst-case analysis leaves.
    #[test]
    fn the_bound_holds_on_every_row() {
        if !super::super::isa::avx512_available() {
            println!("argmax screen: not run (no AVX-512F, or POLEBENCH_NO_AVX512 set)");
            return;
        }
        for (name, net) in networks() {
            let screen = Argmax2::new(&net).expect("a screen for a finite two-output network");
            let mut check = RowCheck::default();
            for n in [1, 3, 4, 5, 16, 17, 67, 1000] {
                let x = observations(n);
                let (d, _) = screen.differences_and_bounds(&x, n);
                let mut verdicts = Vec::new();
                screen.decide(&x, n, &mut verdicts);
                for r in 0..n {
                    let mut out = [0.0f32; 2];
                    net.forward_one(&x[4 * r..4 * r + 4], &mut out);
                    check.row(&format!("{name}, row {r} of {n}"), d[r], out, screen.bound(), verdicts[r]);
                }
            }
            check.report(&name, &format!("B = {:.3e}", screen.bound()));
        }
    }

    /// Two outputs that differ by far less than `B`: a row is decided only when `d′` clears the
    /// bound, and then with the exact forward's action; most are left to it. Rows whose input
    /// is NaN or infinite are never decided.
    #[test]
    fn near_ties_and_non_finite_inputs_go_to_the_exact_forward() {
        if !super::super::isa::avx512_available() {
            println!("argmax screen: not run (no AVX-512F, or POLEBENCH_NO_AVX512 set)");
            return;
        }
        let (_, mut net) = networks().swap_remove(0);
        let last = net.n_layers() - 1;
        let mut w = net.weight_out_in(last);
        let half = w.len() / 2;
        let (first, second) = w.split_at_mut(half);
        for (b, a) in second.iter_mut().zip(first.iter()) {
            *b = a * (1.0 + 1e-6);
        }
        net.set_weight_out_in(last, &w);
        let bias = net.bias_mut(last);
        bias[1] = bias[0];
        let screen = Argmax2::new(&net).unwrap();
        let n = 500;
        let mut x = observations(n);
        x[0] = f32::NAN;
        x[5] = f32::INFINITY;
        let mut verdicts = Vec::new();
        screen.decide(&x, n, &mut verdicts);
        assert_eq!((verdicts[0], verdicts[1]), (None, None), "NaN and infinite inputs");
        let mut decided = 0;
        for (r, v) in verdicts.iter().enumerate() {
            let mut out = [0.0f32; 2];
            net.forward_one(&x[4 * r..4 * r + 4], &mut out);
            if let Some(one) = *v {
                assert_eq!(one, out[1] > out[0], "row {r}");
                decided += 1;
            }
        }
        println!("near-tie network: B = {:.3e}, {decided} of {n} rows decided", screen.bound());
        assert!(decided * 10 < n, "{decided} of {n} near-ties decided");
    }

    /// No screen for what the bound does not cover: more or fewer than two outputs, no hidden
    /// layer, a non-finite weight after the first layer.
    #[test]
    fn no_bound_where_it_would_not_hold() {
        let mut rng = polebench_core::rng::stream(9, polebench_core::rng::Stream::Checks(70));
        for sizes in [&[4, 64, 3][..], &[4, 64, 1], &[4, 2]] {
            let net: Mlp<f32> = super::super::init::orthogonal_mlp(sizes, 1.4, 1.0, &mut rng);
            assert!(error_bound(&net).is_none(), "{sizes:?}");
        }
        let mut net: Mlp<f32> = super::super::init::orthogonal_mlp(&[4, 64, 64, 2], 1.4, 1.0, &mut rng);
        assert!(error_bound(&net).is_some());
        net.bias_mut(1)[3] = f32::INFINITY;
        assert!(error_bound(&net).is_none(), "an infinite bias in the fused layer");
    }
}
