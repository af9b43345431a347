//! A second solution of the DARE for plants where the structured doubling loses precision (the
//! double cart-pole's marginal cart modes beside entries of P near 10⁵): Hewer's policy
//! iteration (1971). From a stabilising gain `K_j` it solves the closed loop's Lyapunov
//! equation exactly,
//!
//! ```text
//! P_j = Q + r·K_jᵀK_j + (A − BK_j)ᵀ P_j (A − BK_j),    K_{j+1} = (r + BᵀP_jB)⁻¹ BᵀP_jA,
//! ```
//!
//! by one linear solve of its N² unknowns, and converges quadratically to the stabilising
//! solution. It shares with the Riccati recursion only the problem data and the start gain.

use super::mat::{self, Mat, Vecn};
use super::riccati;

/// Policy steps allowed; quadratic convergence needs a handful.
pub const MAX_ITERATIONS: u32 = 60;
/// Stop when `max|P_{j+1} − P_j| / max|P_{j+1}|` falls to this.
pub const TOL: f64 = 1e-14;

/// What the policy iteration produced.
#[derive(Clone, Debug, PartialEq)]
pub struct HewerResult<const N: usize> {
    pub p: Mat<N>,
    pub iterations: u32,
    pub converged: bool,
}

/// `P` with `P = m + acᵀ·P·ac`, by Gaussian elimination with partial pivoting on the N² × N²
/// system `(I − acᵀ ⊗ acᵀ) vec P = vec m`; `None` when it is singular.
pub fn lyapunov<const N: usize>(ac: &Mat<N>, m: &Mat<N>) -> Option<Mat<N>> {
    let n = N * N;
    let mut l = vec![0.0; n * (n + 1)];
    for i in 0..N {
        for j in 0..N {
            let row = &mut l[(i * N + j) * (n + 1)..][..n + 1];
            for k in 0..N {
                for c in 0..N {
                    row[k * N + c] = -ac[k][i] * ac[c][j];
                }
            }
            row[i * N + j] += 1.0;
            row[n] = m[i][j];
        }
    }
    let x = eliminate(&mut l, n)?;
    Some(std::array::from_fn(|i| std::array::from_fn(|j| x[i * N + j])))
}

/// Solve the augmented `n × (n + 1)` system in place.
fn eliminate(l: &mut [f64], n: usize) -> Option<Vec<f64>> {
    let w = n + 1;
    for col in 0..n {
        let pivot = (col..n).max_by(|&a, &b| l[a * w + col].abs().total_cmp(&l[b * w + col].abs()))?;
        if l[pivot * w + col] == 0.0 || !l[pivot * w + col].is_finite() {
            return None;
        }
        for k in 0..w {
            l.swap(col * w + k, pivot * w + k);
        }
        for row in (col + 1)..n {
            let f = l[row * w + col] / l[col * w + col];
            for k in col..w {
                l[row * w + k] -= f * l[col * w + k];
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = ((row + 1)..n).map(|k| l[row * w + k] * x[k]).sum();
        x[row] = (l[row * w + n] - s) / l[row * w + row];
    }
    Some(x)
}

/// Policy iteration from the stabilising gain `k0`.
pub fn solve<const N: usize>(a: &Mat<N>, b: &Vecn<N>, q: &Mat<N>, r: f64, k0: &Vecn<N>) -> HewerResult<N> {
    let mut k = *k0;
    let mut p = *q;
    for j in 1..=MAX_ITERATIONS {
        let ac = mat::sub(a, &mat::outer(b, &k));
        let m = mat::add(q, &mat::scale(&mat::outer(&k, &k), r));
        let Some(next) = lyapunov(&ac, &m).map(|x| mat::symmetrise(&x)) else {
            return HewerResult { p, iterations: j, converged: false };
        };
        let change = mat::max_abs_diff(&next, &p) / mat::max_abs(&next);
        p = next;
        k = riccati::gain(a, b, r, &p);
        if !change.is_finite() {
            return HewerResult { p, iterations: j, converged: false };
        }
        if change <= TOL {
            return HewerResult { p, iterations: j, converged: true };
        }
    }
    HewerResult { p, iterations: MAX_ITERATIONS, converged: false }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lyapunov_solution_satisfies_its_equation() {
        let ac = [[0.5, 0.2, 0.0], [-0.1, 0.3, 0.4], [0.0, 0.1, -0.6]];
        let m = [[2.0, 0.5, 0.0], [0.5, 1.0, 0.2], [0.0, 0.2, 3.0]];
        let p = lyapunov(&ac, &m).unwrap();
        let back = mat::add(&m, &mat::mul(&mat::transpose(&ac), &mat::mul(&p, &ac)));
        assert!(mat::max_abs_diff(&back, &p) < 1e-13, "{}", mat::max_abs_diff(&back, &p));
    }

    #[test]
    fn the_cart_poles_policy_iteration_meets_its_recursion() {
        let l = super::super::design(&Default::default(), &super::super::Weights::identity());
        let start = l.k.map(|v| 0.9 * v);
        let h = solve(&l.ad, &l.bd, &l.weights.q_matrix(), l.weights.r, &start);
        assert!(h.converged);
        let rel = mat::max_abs_diff(&h.p, &l.p) / mat::max_abs(&l.p);
        assert!(rel < 1e-9, "{rel:e}");
    }
}
