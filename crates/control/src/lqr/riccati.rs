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
//! the resolution of `P` itself and never be met. A stop is confirmed by running on as many
//! sweeps again (an oscillating error can pass through zero), and a sweep cap turns a recursion
//! that does not converge into a reported failure instead of an endless loop.

use super::mat::{self, Mat, Vecn};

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
pub struct RiccatiResult<const N: usize = 4> {
    /// The last iterate.
    pub p: Mat<N>,
    /// Sweeps performed (updates of `P`).
    pub sweeps: u32,
    /// The relative change of the last sweep reached the tolerance.
    pub converged: bool,
    /// `max|P_{k+1} − P_k| / max|P_{k+1}|` of the last sweep.
    pub last_rel_change: f64,
}

/// One Riccati sweep: `Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA` (not symmetrised).
pub fn sweep<const N: usize>(a: &Mat<N>, b: &Vecn<N>, q: &Mat<N>, r: f64, p: &Mat<N>) -> Mat<N> {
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

/// One symmetrised (if asked) sweep and its relative change; `None` once the iterate is not
/// finite.
fn step<const N: usize>(
    a: &Mat<N>,
    b: &Vecn<N>,
    q: &Mat<N>,
    r: f64,
    p: &Mat<N>,
    opts: &RiccatiOptions,
) -> Option<(Mat<N>, f64)> {
    let mut next = sweep(a, b, q, r, p);
    if opts.symmetrise {
        next = mat::symmetrise(&next);
    }
    let scale = mat::max_abs(&next);
    let change = mat::max_abs_diff(&next, p);
    if !scale.is_finite() || !change.is_finite() {
        return None;
    }
    // A zero P (Q = 0) is its own fixed point: zero change counts as converged.
    Some((next, if change == 0.0 { 0.0 } else { change / scale }))
}

/// During the confirmation run a change may exceed the tolerance by this factor: rounding-level
/// chatter of an ill-scaled `P` sits near the tolerance, while a false stop at a zero crossing
/// is followed by changes a thousand times larger.
const CONFIRM_FACTOR: f64 = 100.0;

/// Iterate the recursion from `P₀ = Q` until the relative change drops below `opts.tol` and
/// stays there, the iterate stops being finite, or `opts.max_sweeps` is reached.
///
/// "Stays there": when the rule first holds at sweep `n`, the recursion is run on for another
/// `n` sweeps, and the stop is accepted only if none of them changes `P` by more than
/// 100 × `opts.tol` (the recursion must have room for those sweeps under the cap). Without this, weightings whose slowest closed-loop mode is an oscillating pair
/// can meet the rule at a zero crossing of the oscillating error and stop with `K` wrong in the
/// seventh digit. For a monotone decay (all the study's weightings) the confirmation always
/// succeeds, so the reported sweep count is the study's (866 for Q = I₄) and `P` is the
/// iterate at that sweep.
pub fn iterate<const N: usize>(
    a: &Mat<N>,
    b: &Vecn<N>,
    q: &Mat<N>,
    r: f64,
    opts: &RiccatiOptions,
) -> RiccatiResult<N> {
    let mut p = *q;
    let mut last_rel_change = f64::INFINITY;
    let mut k: u32 = 0;
    while k < opts.max_sweeps {
        let Some((next, rel)) = step(a, b, q, r, &p, opts) else {
            return RiccatiResult { p, sweeps: k + 1, converged: false, last_rel_change: f64::NAN };
        };
        p = next;
        k += 1;
        last_rel_change = rel;
        if rel >= opts.tol {
            continue;
        }
        let stop_rel = rel;
        // Confirm on a copy; on failure carry on from where the confirmation got to.
        let span = k.min(opts.max_sweeps - k);
        let mut probe = p;
        let mut confirmed = true;
        for _ in 0..span {
            let Some((next, rel)) = step(a, b, q, r, &probe, opts) else {
                return RiccatiResult {
                    p: probe,
                    sweeps: k + 1,
                    converged: false,
                    last_rel_change: f64::NAN,
                };
            };
            probe = next;
            k += 1;
            last_rel_change = rel;
            if rel >= CONFIRM_FACTOR * opts.tol {
                confirmed = false;
                break;
            }
        }
        if confirmed && span == k - span {
            let sweeps = k - span;
            return RiccatiResult { p, sweeps, converged: true, last_rel_change: stop_rel };
        }
        p = probe;
    }
    RiccatiResult { p, sweeps: opts.max_sweeps, converged: false, last_rel_change }
}

/// The gain `K = (R + BᵀPB)⁻¹ BᵀPA` for `u = −K·x`.
pub fn gain<const N: usize>(a: &Mat<N>, b: &Vecn<N>, r: f64, p: &Mat<N>) -> Vecn<N> {
    let pb = mat::mul_vec(p, b);
    let s = r + mat::dot(b, &pb);
    let btpa = mat::vec_mul(b, &mat::mul(p, a));
    btpa.map(|v| v / s)
}

/// The DARE residual `Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA − P`, its largest absolute entry.
pub fn residual<const N: usize>(a: &Mat<N>, b: &Vecn<N>, q: &Mat<N>, r: f64, p: &Mat<N>) -> f64 {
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
