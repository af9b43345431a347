//! The argmax screen's bound against *any* f32 forward of the network — another runtime's
//! (tract's, for ONNX policies), whose summation order, blocking and use of fused multiply-adds
//! are its own — instead of polebench's exact forward, whose sums the screen's first layer
//! reproduces bit for bit ([`super::screen::error_bound`]).
//!
//! Both forwards are compared with the network in real arithmetic (exact sums, exact tanh or
//! ReLU) on the same f32 input: with `d*` its output difference, `|d′ − d_ref| ≤ |d′ − d*| +
//! |out_ref[1] − out*[1]| + |out_ref[0] − out*[0]|`. Higham's bound for a dot product (*Accuracy
//! and Stability of Numerical Algorithms*, §3.1) holds whatever order the terms are added in and
//! whether or not products are fused, so one analysis covers both forwards: an f32 sum of a bias
//! and `n` products is within `γ_{n+1}·(|b| + Σ|w_k||a_k|)` of the real one. What the two
//! forwards' sums are given differs, so how far each one's activations are from the real ones
//! is carried separately, layer by layer ([`row_bound_coefficients`]).
//!
//! Unlike the exact-forward bound, these terms depend on the row: the first layer's rounding on
//! the input's size (`Σ|w_k||x_k| ≤ ‖x‖∞·Σ|w_k|`), and with ReLU, whose activations are not
//! bounded, every later layer's on the size of the activations before it. Each is bounded by
//! one number per row — `X = ‖x‖∞`, and with ReLU `M_l`, the largest of the screen's own
//! activations of hidden layer `l` — so the bound is `B = β·s` with `s = (1, X, M_1 … M_L)`
//! and `β` a vector computed once from the weights. A product `w·e` of weights and an error
//! form keeps it linear, so every step below is a sum of such forms.

use super::screen::{
    gamma, output_difference, Activation, TANH16_ERROR, TANH16_ROUGH_ERROR,
};
use super::Mlp;

/// The smallest normal f32, 2⁻¹²⁶. A runtime may treat subnormal operands as zero (tract's
/// kernels run with denormals-are-zero) and results may underflow: each operand read and each
/// operation may then be off by this much (times the weight it is multiplied by) beyond the
/// relative model.
const TINY: f64 = f32::MIN_POSITIVE as f64;

/// The largest `|b| + Σ|w|` of any unit for which a bound is given: with every row's `X` and
/// `M_l` at most [`ROW_LIMIT`], no sum of either forward can then exceed about 10³⁰, far from
/// f32's overflow, so the relative model holds.
const WEIGHT_LIMIT: f64 = 1e6;

/// Rows whose `X` or `M_l` exceed this (or are NaN) are left undecided.
const ROW_LIMIT: f64 = 1e24;

/// A linear form over a row's magnitudes `s = (1, X, M_1 … M_L)`.
type Form = Vec<f64>;

/// `β`, the coefficients of the per-row bound `B = β·s` on `|d′ − (out_ref[1] − out_ref[0])|`,
/// where `d′` is [`super::screen::Argmax2`]'s output difference and `out_ref` that of any f32
/// forward of `net` whose tanh is within `reference_tanh_error` of tanh on every f32 (with ReLU
/// the argument is unused: ReLU is exact). `None` where no useful bound exists (no hidden layer,
/// not two outputs, a weight that is not finite or so large that a sum could overflow).
///
/// For hidden layer `l` and unit `i` with `n` inputs, `W_i = Σ_k |w_ki|`, and with `mag` a form
/// bounding the screen's activations of the layer before (`X` for the input, `1 + ε′` after
/// tanh, `M_{l−1}` after ReLU), `eS_k` and `eR_k` forms bounding how far the screen's and the
/// reference's activations of that layer are from the real ones (zero for the input):
/// - the screen's sum is within `γ_{n+1}(|b_i| + mag·W_i)` of the real sum at its own
///   activations, which is within `Σ_k |w_ki|·eS_k` of the real network's `z*`;
/// - the reference's is within `γ_{n+1}(|b_i| + Σ_k |w_ki|·(mag + eS_k + eR_k))` of the real
///   sum at its activations (`|a_ref| ≤ |a*| + eR ≤ |a_screen| + eS + eR`), which is within
///   `Σ_k |w_ki|·eR_k` of `z*`;
/// - each side may add `TINY·(W_i + 3(n + 1))` (subnormals flushed or underflowing);
/// - ReLU is exact and 1-Lipschitz: the activation errors are the sums' errors; tanh is
///   1-Lipschitz and each side's tanh is within its own error of tanh (`tanh16` for the screen's
///   first layer, `tanh16_rough` after it, `reference_tanh_error` for the reference).
///
/// For the outputs, with `c, u_k` the screen's f32-rounded `b₁ − b₀, v₁ₖ − v₀ₖ` and `n` the last
/// hidden width: `|d′ − d*| ≤ γ_{n+10}(|c| + mag·Σ|u_k|) + |c − (b₁ − b₀)| + mag·Σ|u_k −
/// (v₁ₖ − v₀ₖ)| + Σ|v₁ₖ − v₀ₖ|·eS_k` (the screen's difference passes at most `n + 10`
/// roundings, see [`super::rows_avx512::hidden_difference`]; the one-output layer fewer), and
/// each reference output `|out_ref[o] − out*[o]| ≤ γ_{n+1}(|b_o| + Σ|v_ok|(mag + eS_k + eR_k)) +
/// Σ|v_ok|·eR_k`, each with its `TINY` term. The coefficients are sums of at most a few
/// hundred thousand positive f64 terms (relative error below 1e−10) and are enlarged by one
/// part in 10⁹, which also covers the per-row dot product.
pub fn row_bound_coefficients(net: &Mlp<f32>, activation: Activation, reference_tanh_error: f64) -> Option<Vec<f64>> {
    let layers = net.n_layers();
    if layers < 2 || net.sizes()[layers] != 2 {
        return None;
    }
    let hidden = layers - 1;
    let width = 2 + if activation == Activation::Relu { hidden } else { 0 };
    let basis = |j: usize| -> Form { (0..width).map(|i| if i == j { 1.0 } else { 0.0 }).collect() };
    let (mut mag, mut errors) = (basis(1), Errors::zero(net.sizes()[0], width));
    for l in 0..hidden {
        errors = errors.through(net, l, &mag)?;
        let screen_tanh = if l == 0 { TANH16_ERROR } else { TANH16_ROUGH_ERROR };
        match activation {
            Activation::Tanh => {
                errors.add_constant(screen_tanh, reference_tanh_error);
                mag = basis(0).iter().map(|v| v * (1.0 + screen_tanh)).collect();
            }
            Activation::Relu => mag = basis(2 + l),
        }
    }
    let bound = errors.output_bound(net, &mag)?;
    bound.iter().all(|b| b.is_finite()).then(|| bound.iter().map(|b| b * (1.0 + 1e-9)).collect())
}

/// `B = β·s` for one row: its input `x` and, with ReLU, `maxima(l)` the screen's largest
/// activation of hidden layer `l` (`hidden` layers). NaN where the row is beyond what `β`
/// covers (a magnitude above [`ROW_LIMIT`], or NaN): no `d′` passes a NaN bound.
pub fn row_bound(beta: &[f64], x: &[f32], hidden: usize, maxima: impl Fn(usize) -> f32) -> f64 {
    let big = x.iter().fold(0.0f64, |m, &v| if (v as f64).abs() > m || v.is_nan() { (v as f64).abs() } else { m });
    if !(big <= ROW_LIMIT) {
        return f64::NAN;
    }
    let mut b = beta[0] + beta[1] * big;
    if beta.len() > 2 {
        for l in 0..hidden {
            let m = maxima(l) as f64;
            if !(m <= ROW_LIMIT) {
                return f64::NAN;
            }
            b += beta[2 + l] * m;
        }
    }
    b
}

/// How far the screen's (`screen[k]`) and the reference's (`reference[k]`) activations of one
/// layer may be from the real network's, as forms.
struct Errors {
    screen: Vec<Form>,
    reference: Vec<Form>,
}

impl Errors {
    fn zero(units: usize, width: usize) -> Errors {
        Errors { screen: vec![vec![0.0; width]; units], reference: vec![vec![0.0; width]; units] }
    }

    /// The errors of hidden layer `l`'s sums, from this layer's (its inputs'), `mag` bounding
    /// the screen's inputs; `None` where a unit's weights are not finite or too large.
    fn through(&self, net: &Mlp<f32>, l: usize, mag: &Form) -> Option<Errors> {
        let (n_out, n_in) = net.layer_shape(l);
        let (wt, bias) = (net.weight_t(l), net.bias(l));
        let g = gamma(n_in + 1);
        let width = mag.len();
        let mut next = Errors::zero(n_out, width);
        for i in 0..n_out {
            let w = |k: usize| (wt[k * n_out + i] as f64).abs();
            let w_sum: f64 = (0..n_in).map(w).sum();
            let b = (bias[i] as f64).abs();
            if !(b + w_sum <= WEIGHT_LIMIT) {
                return None;
            }
            let (es, er) = (&mut next.screen[i], &mut next.reference[i]);
            for j in 0..width {
                es[j] = g * mag[j] * w_sum;
            }
            es[0] += g * b + TINY * (w_sum + 3.0 * (n_in + 1) as f64);
            er.copy_from_slice(es);
            for k in 0..n_in {
                let (ws, wr) = (&self.screen[k], &self.reference[k]);
                for j in 0..width {
                    es[j] += w(k) * ws[j];
                    er[j] += w(k) * ((1.0 + g) * wr[j] + g * ws[j]);
                }
            }
        }
        Some(next)
    }

    /// Each side's activation error added to every unit.
    fn add_constant(&mut self, screen: f64, reference: f64) {
        self.screen.iter_mut().for_each(|e| e[0] += screen);
        self.reference.iter_mut().for_each(|e| e[0] += reference);
    }

    /// `β` from the last hidden layer's errors (this), `mag` bounding its screen activations.
    fn output_bound(&self, net: &Mlp<f32>, mag: &Form) -> Option<Form> {
        let last = net.n_layers() - 1;
        let (_, n) = net.layer_shape(last);
        let (wt, bias) = (net.weight_t(last), net.bias(last));
        let (c, u) = output_difference(net);
        let abs = |v: f32| (v as f64).abs();
        let exact_u = |k: usize| wt[2 * k + 1] as f64 - wt[2 * k] as f64;
        let width = mag.len();
        let mut beta = vec![0.0; width];
        let sum_u: f64 = u.iter().map(|&v| abs(v)).sum();
        let representation: f64 = (0..n).map(|k| (u[k] as f64 - exact_u(k)).abs()).sum();
        let c_exact = bias[1] as f64 - bias[0] as f64;
        let g_diff = gamma(n + 10);
        for j in 0..width {
            beta[j] = (g_diff * sum_u + representation) * mag[j];
        }
        beta[0] += g_diff * abs(c[0]) + (c[0] as f64 - c_exact).abs() + TINY * (sum_u + 3.0 * (n + 1) as f64);
        let g = gamma(n + 1);
        for o in 0..2 {
            let v = |k: usize| abs(wt[2 * k + o]);
            let v_sum: f64 = (0..n).map(v).sum();
            if !(abs(bias[o]) + v_sum <= WEIGHT_LIMIT) {
                return None;
            }
            beta[0] += g * abs(bias[o]) + TINY * (v_sum + 3.0 * (n + 1) as f64);
            for j in 0..width {
                beta[j] += g * v_sum * mag[j];
            }
        }
        for k in 0..n {
            let (es, er) = (&self.screen[k], &self.reference[k]);
            let (v_abs, u_exact) = (abs(wt[2 * k]) + abs(wt[2 * k + 1]), exact_u(k).abs());
            for j in 0..width {
                beta[j] += u_exact * es[j] + v_abs * ((1.0 + g) * er[j] + g * es[j]);
            }
        }
        Some(beta)
    }
}
