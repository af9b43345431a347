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
//! Unlike the exact-forward bound, these terms depend on the row: a sum's rounding on the size
//! of what it adds, `Σ_k |w_k||a_k|` — the input's for the first layer, and with ReLU, whose
//! activations are not bounded, every later layer's too. Carried forward unit by unit that
//! would cost a second forward pass; but every error term is linear in those magnitudes, with
//! non-negative weights, so their effect on the output can be carried *backward* once, from the
//! weights alone: `B = β₀ + ⟨τ_x, |x|⟩ + Σ_l ⟨τ_l, a_l⟩`, with `a_l` the screen's own ReLU
//! activations of hidden layer `l` (tanh ones are bounded by `1 + ε′`, folded into `β₀`), and
//! `β₀`, `τ` computed at construction ([`RowBound::of`]). A row then costs one dot product per
//! ReLU layer beside the forward pass.

use super::rounding::{gamma, output_difference, Activation, TANH16_ERROR, TANH16_ROUGH_ERROR};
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

/// `v ≤ limit`, false for NaN.
fn within(v: f64, limit: f64) -> bool {
    v <= limit
}

/// The per-row bound `B = β₀ + ⟨τ_x, |x|⟩ + Σ_l ⟨τ_l, a_l⟩` ([`RowBound::of`]).
#[derive(Clone, Debug)]
pub struct RowBound {
    /// `β₀`.
    pub constant: f64,
    /// `τ_x`, one coefficient per input.
    pub input: Vec<f64>,
    /// `τ_l` for each ReLU hidden layer's activations (empty for tanh networks).
    pub hidden: Vec<Vec<f64>>,
}

/// Sensitivities of `B` to the screen's (`screen[i]`) and the reference's (`reference[i]`)
/// activation errors of one layer's units.
struct Sensitivity {
    screen: Vec<f64>,
    reference: Vec<f64>,
}

impl RowBound {
    /// The bound on `|d′ − (out_ref[1] − out_ref[0])|`, where `d′` is
    /// [`super::screen::Argmax2`]'s output difference and `out_ref` that of any f32 forward of
    /// `net` whose tanh is within `reference_tanh_error` of tanh on every f32 (ReLU is exact).
    /// `None` where no useful bound exists (no hidden layer, not two outputs, a weight that is
    /// not finite or so large that a sum could overflow).
    ///
    /// Going forward, for hidden unit `i` with `n` inputs `a_k` (the screen's), and `eS_k`,
    /// `eR_k` bounds on how far the screen's and the reference's inputs are from the real ones
    /// (zero for the observation):
    /// - the screen's sum is within `γ_{n+1}(|b_i| + Σ_k |w_ki||a_k|) + Σ_k |w_ki|·eS_k` of the
    ///   real network's `z*`;
    /// - the reference's within `γ_{n+1}(|b_i| + Σ_k |w_ki|(|a_k| + eS_k + eR_k)) + Σ_k
    ///   |w_ki|·eR_k` (`|a_ref| ≤ |a*| + eR ≤ |a| + eS + eR`);
    /// - each may add `TINY·(W_i + 3(n + 1))`, `W_i = Σ_k |w_ki|` (subnormals flushed or
    ///   underflowing);
    /// - ReLU is exact and 1-Lipschitz, so its errors are its sums'; tanh is 1-Lipschitz and each
    ///   side's is within its own error of it (`tanh16` after the screen's first layer,
    ///   `tanh16_rough` after later ones, `reference_tanh_error` for the reference).
    ///
    /// At the output, with `c, u_k` the screen's f32-rounded `b₁ − b₀, v₁ₖ − v₀ₖ`, `u*_k` the
    /// exact ones: `|d′ − d*| ≤ γ_{n+10}(|c| + Σ|u_k||a_k|) + |c − c*| + Σ|u_k − u*_k||a_k| +
    /// Σ|u*_k|·eS_k` (at most `n + 10` roundings a term, see
    /// [`super::rows_avx512::hidden_difference`]), and each reference output is within
    /// `γ_{n+1}(|b_o| + Σ|v_ok|(|a_k| + eS_k + eR_k)) + Σ|v_ok|·eR_k` of its real value.
    ///
    /// Each step is linear in the errors with non-negative coefficients, so `B` is `Σ` over
    /// layers of each unit's local terms times its sensitivity, carried back from the output
    /// (`σS, σR` for the two sides' errors; through a layer `σS_k ← Σ_i |w_ki|(σS_i +
    /// γσR_i)`, `σR_k ← (1 + γ)Σ_i |w_ki|σR_i`). The coefficients are sums of positive f64
    /// terms (relative error below 1e−10) and are enlarged by one part in 10⁹, which also covers
    /// the per-row dot products.
    pub fn of(net: &Mlp<f32>, activation: Activation, reference_tanh_error: f64) -> Option<RowBound> {
        let layers = net.n_layers();
        if layers < 2 || net.sizes()[layers] != 2 {
            return None;
        }
        let hidden = layers - 1;
        let (mut bound, mut sens, last_tau) = RowBound::output(net)?;
        let relu = activation == Activation::Relu;
        let mut taus = vec![last_tau];
        for h in (0..hidden).rev() {
            let screen_tanh = if h == 0 { TANH16_ERROR } else { TANH16_ROUGH_ERROR };
            if !relu {
                let (s, r): (f64, f64) = (sens.screen.iter().sum(), sens.reference.iter().sum());
                bound += s * screen_tanh + r * reference_tanh_error;
            }
            let (tau, local, back) = RowBound::through(net, h, &sens)?;
            bound += local;
            taus.push(tau);
            sens = back;
        }
        taus.reverse();
        // `taus[h]` weighs layer h's inputs: the observation, then hidden layer h − 1's
        // activations, the last one weighing the last hidden layer's (for the output).
        let input = taus.remove(0);
        if !relu {
            for (h, tau) in taus.drain(..).enumerate() {
                let screen_tanh = if h == 0 { TANH16_ERROR } else { TANH16_ROUGH_ERROR };
                bound += (1.0 + screen_tanh) * tau.iter().sum::<f64>();
            }
        }
        let enlarge = |v: f64| v * (1.0 + 1e-9);
        let all_finite =
            bound.is_finite() && input.iter().chain(taus.iter().flatten()).all(|v| v.is_finite());
        all_finite.then(|| RowBound {
            constant: enlarge(bound),
            input: input.into_iter().map(enlarge).collect(),
            hidden: taus.into_iter().map(|t| t.into_iter().map(enlarge).collect()).collect(),
        })
    }

    /// The output terms: their part of `β₀`, the sensitivities of `B` to the last hidden
    /// layer's errors, and the coefficients of its activations.
    fn output(net: &Mlp<f32>) -> Option<(f64, Sensitivity, Vec<f64>)> {
        let last = net.n_layers() - 1;
        let (_, n) = net.layer_shape(last);
        let (wt, bias) = (net.weight_t(last), net.bias(last));
        let (c, u) = output_difference(net);
        let abs = |v: f32| (v as f64).abs();
        let (g_diff, g) = (gamma(n + 10), gamma(n + 1));
        let v_abs = |k: usize| abs(wt[2 * k]) + abs(wt[2 * k + 1]);
        let v_sum: f64 = (0..n).map(v_abs).sum();
        if !within(abs(bias[0]).max(abs(bias[1])) + v_sum, WEIGHT_LIMIT) {
            return None;
        }
        let sum_u: f64 = u.iter().map(|&v| abs(v)).sum();
        let c_exact = bias[1] as f64 - bias[0] as f64;
        let constant = g_diff * abs(c[0])
            + (c[0] as f64 - c_exact).abs()
            + g * (abs(bias[0]) + abs(bias[1]))
            + TINY * (sum_u + v_sum + 9.0 * (n + 1) as f64);
        let mut sens = Sensitivity { screen: Vec::with_capacity(n), reference: Vec::with_capacity(n) };
        let mut tau = Vec::with_capacity(n);
        for k in 0..n {
            let u_exact = wt[2 * k + 1] as f64 - wt[2 * k] as f64;
            sens.screen.push(u_exact.abs() + g * v_abs(k));
            sens.reference.push((1.0 + g) * v_abs(k));
            tau.push(g_diff * abs(u[k]) + (u[k] as f64 - u_exact).abs() + g * v_abs(k));
        }
        Some((constant, sens, tau))
    }

    /// Hidden layer `h`'s terms given the sensitivities `sens` of `B` to its units' errors: the
    /// coefficients of its inputs' magnitudes, its part of `β₀`, and the sensitivities to its
    /// inputs' errors.
    fn through(net: &Mlp<f32>, h: usize, sens: &Sensitivity) -> Option<(Vec<f64>, f64, Sensitivity)> {
        let (n_out, n_in) = net.layer_shape(h);
        let (wt, bias) = (net.weight_t(h), net.bias(h));
        let g = gamma(n_in + 1);
        let mut local = 0.0;
        let mut w_sums = vec![0.0; n_out];
        let mut tau = vec![0.0; n_in];
        let mut back = Sensitivity { screen: vec![0.0; n_in], reference: vec![0.0; n_in] };
        for k in 0..n_in {
            for i in 0..n_out {
                let w = (wt[k * n_out + i] as f64).abs();
                let (s, r) = (sens.screen[i], sens.reference[i]);
                w_sums[i] += w;
                tau[k] += g * w * (s + r);
                back.screen[k] += w * (s + g * r);
                back.reference[k] += (1.0 + g) * w * r;
            }
        }
        for (i, &w_sum) in w_sums.iter().enumerate() {
            let b = (bias[i] as f64).abs();
            if !within(b + w_sum, WEIGHT_LIMIT) {
                return None;
            }
            let both = sens.screen[i] + sens.reference[i];
            local += both * (g * b + TINY * (w_sum + 3.0 * (n_in + 1) as f64));
        }
        Some((tau, local, back))
    }

    /// `B` for one row: its input `x` and, with ReLU, `dots[l] = ⟨τ_l, a_l⟩` from the screen's
    /// activations (NaN where a layer's largest activation exceeds [`ROW_LIMIT`]). NaN where the
    /// row is beyond what the bound covers (an input above [`ROW_LIMIT`], or NaN): no `d′` passes
    /// a NaN bound.
    pub fn of_row(&self, x: &[f32], dots: impl Fn(usize) -> f64) -> f64 {
        let mut b = self.constant;
        for (&t, &v) in self.input.iter().zip(x) {
            let v = (v as f64).abs();
            if !within(v, ROW_LIMIT) {
                return f64::NAN;
            }
            b += t * v;
        }
        (0..self.hidden.len()).fold(b, |b, l| b + dots(l))
    }

    /// `⟨τ_l, a⟩` for one row's activations `a` of ReLU hidden layer `l` (NaN past
    /// [`ROW_LIMIT`]).
    pub fn layer_dot(&self, l: usize, a: &[f32]) -> f64 {
        let (mut dot, mut big) = (0.0f64, 0.0f32);
        for (&t, &v) in self.hidden[l].iter().zip(a) {
            dot += t * v as f64;
            big = if v > big || v.is_nan() { v } else { big };
        }
        if (big as f64) <= ROW_LIMIT {
            dot
        } else {
            f64::NAN
        }
    }
}
