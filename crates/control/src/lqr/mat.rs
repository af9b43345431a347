//! Small fixed-size linear algebra for one-input plants of `N` states (the cart-pole's four, the
//! pendulum's two, the double cart-pole's six): `N×N` matrices and `N`-vectors as plain arrays, the handful of products the Riccati recursion and the doubling
//! algorithm need, and a Gaussian-elimination solve. Written out because the whole point of the
//! LQR module is that every step of the computation is visible; nothing here is clever.

// Index loops are kept on purpose: they read like the subscripts of the formulas.
#![allow(clippy::needless_range_loop)]

/// An `N×N` matrix, row-major: `m[i][j]` is row `i`, column `j`.
pub type Mat<const N: usize> = [[f64; N]; N];
/// An `N`-vector (a state, the input matrix `B`, a gain row `K`).
pub type Vecn<const N: usize> = [f64; N];
/// The cart-pole's 4×4 matrix.
pub type Mat4 = Mat<4>;
/// The cart-pole's 4-vector.
pub type Vec4 = Vecn<4>;

/// The identity.
pub fn identity<const N: usize>() -> Mat<N> {
    let mut m = [[0.0; N]; N];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

/// A diagonal matrix.
pub fn diag<const N: usize>(d: &Vecn<N>) -> Mat<N> {
    let mut m = [[0.0; N]; N];
    for i in 0..N {
        m[i][i] = d[i];
    }
    m
}

/// `aᵀ`.
pub fn transpose<const N: usize>(a: &Mat<N>) -> Mat<N> {
    let mut t = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            t[i][j] = a[j][i];
        }
    }
    t
}

/// `a·b`.
pub fn mul<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            let mut s = 0.0;
            for k in 0..N {
                s += a[i][k] * b[k][j];
            }
            c[i][j] = s;
        }
    }
    c
}

/// `a·v`.
pub fn mul_vec<const N: usize>(a: &Mat<N>, v: &Vecn<N>) -> Vecn<N> {
    let mut out = [0.0; N];
    for i in 0..N {
        let mut s = 0.0;
        for k in 0..N {
            s += a[i][k] * v[k];
        }
        out[i] = s;
    }
    out
}

/// `vᵀ·a` (a row vector times a matrix).
pub fn vec_mul<const N: usize>(v: &Vecn<N>, a: &Mat<N>) -> Vecn<N> {
    let mut out = [0.0; N];
    for j in 0..N {
        let mut s = 0.0;
        for k in 0..N {
            s += v[k] * a[k][j];
        }
        out[j] = s;
    }
    out
}

/// `u·v`.
pub fn dot<const N: usize>(u: &Vecn<N>, v: &Vecn<N>) -> f64 {
    // Left to right from the first product, as `u₀v₀ + u₁v₁ + …` is written.
    let mut s = u[0] * v[0];
    for i in 1..N {
        s += u[i] * v[i];
    }
    s
}

/// `u·vᵀ` (outer product).
pub fn outer<const N: usize>(u: &Vecn<N>, v: &Vecn<N>) -> Mat<N> {
    let mut m = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            m[i][j] = u[i] * v[j];
        }
    }
    m
}

/// `a + b`.
pub fn add<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
    let mut c = *a;
    for i in 0..N {
        for j in 0..N {
            c[i][j] += b[i][j];
        }
    }
    c
}

/// `a − b`.
pub fn sub<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
    let mut c = *a;
    for i in 0..N {
        for j in 0..N {
            c[i][j] -= b[i][j];
        }
    }
    c
}

/// `u − v`.
pub fn sub_vec<const N: usize>(u: &Vecn<N>, v: &Vecn<N>) -> Vecn<N> {
    std::array::from_fn(|i| u[i] - v[i])
}

/// `s·a`.
pub fn scale<const N: usize>(a: &Mat<N>, s: f64) -> Mat<N> {
    let mut c = *a;
    for row in c.iter_mut() {
        for x in row.iter_mut() {
            *x *= s;
        }
    }
    c
}

/// `(a + aᵀ)/2`.
pub fn symmetrise<const N: usize>(a: &Mat<N>) -> Mat<N> {
    let mut s = *a;
    for i in 0..N {
        for j in (i + 1)..N {
            let m = 0.5 * (a[i][j] + a[j][i]);
            s[i][j] = m;
            s[j][i] = m;
        }
    }
    s
}

/// Largest absolute entry.
pub fn max_abs<const N: usize>(a: &Mat<N>) -> f64 {
    a.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Largest absolute entry of a vector.
pub fn max_abs_vec<const N: usize>(v: &Vecn<N>) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Largest absolute entry of `a − b`.
pub fn max_abs_diff<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> f64 {
    max_abs(&sub(a, b))
}

/// `xᵀ·a·x`.
pub fn quad<const N: usize>(a: &Mat<N>, x: &Vecn<N>) -> f64 {
    dot(x, &mul_vec(a, x))
}

/// The trace.
pub fn trace<const N: usize>(a: &Mat<N>) -> f64 {
    let mut t = a[0][0];
    for i in 1..N {
        t += a[i][i];
    }
    t
}

/// Solve `a·X = b` for `X` by Gaussian elimination with partial pivoting. `None` when a pivot
/// is zero or not finite (a singular `a`).
pub fn solve<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Option<Mat<N>> {
    let mut m = *a;
    let mut x = *b;
    for col in 0..N {
        let pivot = (col..N).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[pivot][col] == 0.0 || !m[pivot][col].is_finite() {
            return None;
        }
        m.swap(col, pivot);
        x.swap(col, pivot);
        for row in (col + 1)..N {
            let f = m[row][col] / m[col][col];
            for k in col..N {
                m[row][k] -= f * m[col][k];
            }
            for k in 0..N {
                x[row][k] -= f * x[col][k];
            }
        }
    }
    for col in (0..N).rev() {
        for k in 0..N {
            let mut s = x[col][k];
            for j in (col + 1)..N {
                s -= m[col][j] * x[j][k];
            }
            x[col][k] = s / m[col][col];
        }
    }
    Some(x)
}

/// The determinant, by the same elimination (product of pivots with the permutation's sign).
pub fn det<const N: usize>(a: &Mat<N>) -> f64 {
    let mut m = *a;
    let mut sign = 1.0;
    for col in 0..N {
        let pivot = (col..N).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs())).unwrap_or(col);
        if m[pivot][col] == 0.0 {
            return 0.0;
        }
        if pivot != col {
            m.swap(col, pivot);
            sign = -sign;
        }
        for row in (col + 1)..N {
            let f = m[row][col] / m[col][col];
            for k in col..N {
                m[row][k] -= f * m[col][k];
            }
        }
    }
    // `sign · m₀₀ · m₁₁ · …`, left to right.
    let mut d = sign;
    for i in 0..N {
        d *= m[i][i];
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_rebuilds_the_right_hand_side() {
        let a = [[4.0, 1.0, 0.5, 0.0], [1.0, 0.0, 2.0, 1.0], [0.0, 3.0, 1.0, 1.0], [2.0, 0.0, 0.0, 5.0]];
        let b = identity();
        let x = solve(&a, &b).unwrap();
        assert!(max_abs_diff(&mul(&a, &x), &b) < 1e-14);
        // det by elimination against the cofactor-free route det(a)·det(a⁻¹) = 1.
        assert!((det(&a) * det(&x) - 1.0).abs() < 1e-13);
        assert!(solve(&[[0.0; 4]; 4], &b).is_none());
    }

    /// Every size, not only the cart-pole's: a loop bound left at 4 would leave a 6×6 system
    /// half eliminated or a 2×2 one out of bounds.
    #[test]
    fn solve_and_det_hold_at_other_sizes() {
        let a2 = [[3.0, 1.0], [1.0, 2.0]];
        assert!(max_abs_diff(&mul(&a2, &solve(&a2, &identity()).unwrap()), &identity()) < 1e-15);
        assert!((det(&a2) - 5.0).abs() < 1e-15);
        let a6: Mat<6> = std::array::from_fn(|i| {
            std::array::from_fn(|j| 1.0 / (1.0 + i as f64 + j as f64) + f64::from(u8::from(i == j)))
        });
        let x = solve(&a6, &identity()).unwrap();
        assert!(max_abs_diff(&mul(&a6, &x), &identity()) < 1e-13);
        assert!((det(&a6) * det(&x) - 1.0).abs() < 1e-12);
        let s = symmetrise(&[[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]; 6]);
        assert_eq!(s[5][0], s[0][5]);
        assert_eq!(trace(&a6), (0..6).map(|i| a6[i][i]).sum::<f64>());
    }
}
