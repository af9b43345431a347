//! The floating-point facts both argmax screens' bounds are built from ([`super::screen`]
//! against polebench's exact forward, [`super::screen_reference`] against any f32 forward): f32's
//! unit roundoff and Higham's γ, the error bounds of the screen's tanh kernels, the hidden
//! activations a screen runs, and the output layer as one difference column.

use super::{Aligned, Mlp, CACHE_LINE};

/// The same for [`super::tanh::tanh16`] (an FMA polynomial and `rcp14` plus a Newton step, no
/// division), the screen's first-layer activation: cheaper than the exact forward's, and the
/// difference between the two is part of the bound (multiplied by the later weights, so it must
/// be small).
pub const TANH16_ERROR: f64 = 1e-6;

/// The same for [`super::tanh::tanh16_rough`], the screen's activation after the first layer,
/// four operations cheaper than `tanh16` (the largest measured is below 8e−5). Its difference
/// from the exact forward's reaches `d` through the output difference's weights alone.
pub const TANH16_ROUGH_ERROR: f64 = 1e-4;

/// The unit roundoff of f32 (round to nearest).
pub(super) const U: f64 = 1.0 / (1u64 << 24) as f64;

/// Higham's `γ_m = m·u / (1 − m·u)`: a bound on `|∏(1 + δᵢ) − 1|` over `m` roundings.
pub(super) fn gamma(m: usize) -> f64 {
    let mu = m as f64 * U;
    mu / (1.0 - mu)
}

/// The output layer as one column `out[1] − out[0]`: weights `u_k = v₁ₖ − v₀ₖ` and bias
/// `c = b₁ − b₀`, each rounded to f32 (the rounding is part of each screen's bound).
pub(super) fn output_difference(net: &Mlp<f32>) -> ([f32; 1], Aligned<f32>) {
    let last = net.n_layers() - 1;
    let (wt, bias) = (net.weight_t(last), net.bias(last));
    let u = Aligned::from_iter(CACHE_LINE, wt.chunks_exact(2).map(|v| v[1] - v[0]));
    ([bias[1] - bias[0]], u)
}

/// The hidden activation of a network a screen runs: tanh (polebench's own networks, and most
/// exported policies) or ReLU (e.g. Stable-Baselines3's DQN).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activation {
    Tanh,
    Relu,
}
