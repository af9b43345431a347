//! A second, independent solution of the same DARE: the structured doubling algorithm (SDA) of
//! Chu, Fan & Lin (2005). It shares nothing with the Riccati recursion beyond the problem data:
//! instead of one horizon step per sweep it squares the horizon each iteration,
//!
//! ```text
//! A₀ = A,  G₀ = B R⁻¹ Bᵀ,  H₀ = Q,   W_k = I + G_k H_k
//! A_{k+1} = A_k W_k⁻¹ A_k
//! G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ
//! H_{k+1} = H_k + A_kᵀ H_k W_k⁻¹ A_k
//! ```
//!
//! and `H_k` converges quadratically to the stabilising solution when one exists. polebench uses
//! it only as a cross-check on the recursion (check L8 and the integration tests), never to
//! compute the controller.

use super::mat::{self, Mat, Vecn};

/// Iterations allowed; quadratic convergence needs about log₂(sweeps) ≈ 10–20.
pub const MAX_ITERATIONS: u32 = 64;
/// Stop when `max|H_{k+1} − H_k| / max|H_{k+1}|` falls to this.
pub const TOL: f64 = 1e-15;

/// What the doubling produced.
#[derive(Clone, Debug, PartialEq)]
pub struct DoublingResult<const N: usize = 4> {
    /// The solution `X` (the last `H_k`).
    pub p: Mat<N>,
    pub iterations: u32,
    pub converged: bool,
    /// Relative change of the last iteration.
    pub last_rel_change: f64,
}

/// Solve `X = Q + AᵀXA − AᵀXB (R + BᵀXB)⁻¹ BᵀXA` by structured doubling.
pub fn solve<const N: usize>(a: &Mat<N>, b: &Vecn<N>, q: &Mat<N>, r: f64) -> DoublingResult<N> {
    let mut ak = *a;
    let mut gk = mat::scale(&mat::outer(b, b), 1.0 / r);
    let mut hk = *q;
    let mut last_rel_change = f64::INFINITY;
    for k in 1..=MAX_ITERATIONS {
        let w = mat::add(&mat::identity(), &mat::mul(&gk, &hk));
        let (Some(w_inv_a), Some(w_inv_g)) = (mat::solve(&w, &ak), mat::solve(&w, &gk)) else {
            return DoublingResult { p: hk, iterations: k, converged: false, last_rel_change: f64::NAN };
        };
        let akt = mat::transpose(&ak);
        let a_next = mat::mul(&ak, &w_inv_a);
        let g_next = mat::symmetrise(&mat::add(&gk, &mat::mul(&mat::mul(&ak, &w_inv_g), &akt)));
        let h_next = mat::symmetrise(&mat::add(&hk, &mat::mul(&mat::mul(&akt, &hk), &w_inv_a)));
        let scale = mat::max_abs(&h_next);
        let change = mat::max_abs_diff(&h_next, &hk);
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if !scale.is_finite() || !change.is_finite() {
            return DoublingResult { p: hk, iterations: k, converged: false, last_rel_change: f64::NAN };
        }
        last_rel_change = if change == 0.0 { 0.0 } else { change / scale };
        // Once A_k has collapsed (it shrinks like ρ^(2^k)), further iterations add nothing.
        if last_rel_change <= TOL || mat::max_abs(&ak) < 1e-300 {
            return DoublingResult { p: hk, iterations: k, converged: true, last_rel_change };
        }
    }
    DoublingResult { p: hk, iterations: MAX_ITERATIONS, converged: false, last_rel_change }
}
