//! The discrete algebraic Riccati equation solved the way the study solves it: by iterating the
//! Riccati recursion by hand,
//!
//! ```text
//! P_{k+1} = Q + AᵀP_kA − AᵀP_kB (R + BᵀP_kB)⁻¹ BᵀP_kA,   P₀ = Q
//! ```
//!
//! which is value iteration for a quadratic value function: `P_k` is the cost-to-go with `k`
//! steps of horizon left. Two details decide whether it works. `P` is symmetrised after every
//! sweep, because rounding asymmetry otherwise grows by about 1.08× per sweep and ruins the gain
//! within a few hundred sweeps. And the stopping rule is *relative* (`max|ΔP| / max|P|`): `P`
//! has entries in the thousands, so an absolute tolerance near machine epsilon can sit below
//! the resolution of `P` itself and never be met. A sweep cap turns a recursion that does not
//! converge into a reported failure instead of an endless loop.

use super::mat::{self, Mat4, Vec4};

/// The study's stopping tolerance on `max|P_{k+1} − P_k| / max|P_{k+1}|`.
pub const DEFAULT_TOL: f64 = 1e-13;
/// Sweeps allowed before the recursion is declared non-convergent. Generous: a sweep costs
/// nanoseconds, and slow-but-convergent weightings (ρ close to 1) need tens of thousands.
pub const DEFAULT_MAX_SWEEPS: u32 = 2_000_000;

/// How the recursion is run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiccatiOptions {
    pub tol: f64,
    pub max_sweeps: u32,
    /// Symmetrise `P` after every sweep (always on in polebench; off only to demonstrate why).
    pub symmetrise: bool,
}

impl Default for RiccatiOptions {
    fn default() -> Self {
        RiccatiOptions { tol: DEFAULT_TOL, max_sweeps: DEFAULT_MAX_SWEEPS, symmetrise: true }
    }
}

/// What the recursion produced.
#[derive(Clone, Debug, PartialEq)]
pub struct RiccatiResult {
    /// The last iterate.
    pub p: Mat4,
    /// Sweeps performed (updates of `P`).
    pub sweeps: u32,
    /// The relative change of the last sweep reached the tolerance.
    pub converged: bool,
    /// `max|P_{k+1} − P_k| / max|P_{k+1}|` of the last sweep.
    pub last_rel_change: f64,
}

/// One Riccati sweep: `Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA` (not symmetrised).
pub fn sweep(a: &Mat4, b: &Vec4, q: &Mat4, r: f64, p: &Mat4) -> Mat4 {
    let at = mat::transpose(a);
    let pa = mat::mul(p, a);
    let atpa = mat::mul(&at, &pa);
    let pb = mat::mul_vec(p, b);
    let atpb = mat::mul_vec(&at, &pb); // AᵀPB, a column
    let btpa = mat::vec_mul(b, &pa); // BᵀPA, a row
    let s = r + mat::dot(b, &pb);
    let correction = mat::scale(&mat::outer(&atpb, &btpa), 1.0 / s);
    mat::sub(&mat::add(q, &atpa), &correction)
}

/// Iterate the recursion from `P₀ = Q` until the relative change drops below `opts.tol`, the
/// iterate stops being finite, or `opts.max_sweeps` is reached.
pub fn iterate(a: &Mat4, b: &Vec4, q: &Mat4, r: f64, opts: &RiccatiOptions) -> RiccatiResult {
    let mut p = *q;
    let mut last_rel_change = f64::INFINITY;
    for k in 1..=opts.max_sweeps {
        let mut next = sweep(a, b, q, r, &p);
        if opts.symmetrise {
            next = mat::symmetrise(&next);
        }
        let scale = mat::max_abs(&next);
        let change = mat::max_abs_diff(&next, &p);
        p = next;
        if !scale.is_finite() || !change.is_finite() {
            return RiccatiResult { p, sweeps: k, converged: false, last_rel_change: f64::NAN };
        }
        // A zero P (Q = 0) is its own fixed point: zero change counts as converged.
        last_rel_change = if change == 0.0 { 0.0 } else { change / scale };
        if last_rel_change < opts.tol {
            return RiccatiResult { p, sweeps: k, converged: true, last_rel_change };
        }
    }
    RiccatiResult { p, sweeps: opts.max_sweeps, converged: false, last_rel_change }
}

/// The gain `K = (R + BᵀPB)⁻¹ BᵀPA` for `u = −K·x`.
pub fn gain(a: &Mat4, b: &Vec4, r: f64, p: &Mat4) -> Vec4 {
    let pb = mat::mul_vec(p, b);
    let s = r + mat::dot(b, &pb);
    let btpa = mat::vec_mul(b, &mat::mul(p, a));
    btpa.map(|v| v / s)
}

/// The DARE residual `Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA − P`, its largest absolute entry.
pub fn residual(a: &Mat4, b: &Vec4, q: &Mat4, r: f64, p: &Mat4) -> f64 {
    mat::max_abs_diff(&sweep(a, b, q, r, p), p)
}

/// Sweeps the recursion should need if its error shrinks by `ρ²` per sweep, where `ρ` is the
/// closed-loop spectral radius: `ln(tol) / ln(ρ²)`. `None` when `ρ ≥ 1` (no contraction).
pub fn predicted_sweeps(rho: f64, tol: f64) -> Option<f64> {
    if rho < 1.0 && rho > 0.0 {
        Some(tol.ln() / (rho * rho).ln())
    } else {
        None
    }
}
