//! Small fixed-size linear algebra for the four-state, one-input cart-pole: 4×4 matrices and
//! 4-vectors as plain arrays, the handful of products the Riccati recursion and the doubling
//! algorithm need, and a Gaussian-elimination solve. Written out because the whole point of the
//! LQR module is that every step of the computation is visible; nothing here is clever.

// Index loops are kept on purpose: they read like the subscripts of the formulas.
#![allow(clippy::needless_range_loop)]

/// A 4×4 matrix, row-major: `m[i][j]` is row `i`, column `j`.
pub type Mat4 = [[f64; 4]; 4];
/// A 4-vector (a state, the input matrix `B`, a gain row `K`).
pub type Vec4 = [f64; 4];

/// The identity.
pub fn identity() -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

/// A diagonal matrix.
pub fn diag(d: &Vec4) -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for i in 0..4 {
        m[i][i] = d[i];
    }
    m
}

/// `aᵀ`.
pub fn transpose(a: &Mat4) -> Mat4 {
    let mut t = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            t[i][j] = a[j][i];
        }
    }
    t
}

/// `a·b`.
pub fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            let mut s = 0.0;
            for k in 0..4 {
                s += a[i][k] * b[k][j];
            }
            c[i][j] = s;
        }
    }
    c
}

/// `a·v`.
pub fn mul_vec(a: &Mat4, v: &Vec4) -> Vec4 {
    let mut out = [0.0; 4];
    for i in 0..4 {
        let mut s = 0.0;
        for k in 0..4 {
            s += a[i][k] * v[k];
        }
        out[i] = s;
    }
    out
}

/// `vᵀ·a` (a row vector times a matrix).
pub fn vec_mul(v: &Vec4, a: &Mat4) -> Vec4 {
    let mut out = [0.0; 4];
    for j in 0..4 {
        let mut s = 0.0;
        for k in 0..4 {
            s += v[k] * a[k][j];
        }
        out[j] = s;
    }
    out
}

/// `u·v`.
pub fn dot(u: &Vec4, v: &Vec4) -> f64 {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2] + u[3] * v[3]
}

/// `u·vᵀ` (outer product).
pub fn outer(u: &Vec4, v: &Vec4) -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            m[i][j] = u[i] * v[j];
        }
    }
    m
}

/// `a + b`.
pub fn add(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut c = *a;
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] += b[i][j];
        }
    }
    c
}

/// `a − b`.
pub fn sub(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut c = *a;
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] -= b[i][j];
        }
    }
    c
}

/// `s·a`.
pub fn scale(a: &Mat4, s: f64) -> Mat4 {
    let mut c = *a;
    for row in c.iter_mut() {
        for x in row.iter_mut() {
            *x *= s;
        }
    }
    c
}

/// `(a + aᵀ)/2`.
pub fn symmetrise(a: &Mat4) -> Mat4 {
    let mut s = *a;
    for i in 0..4 {
        for j in (i + 1)..4 {
            let m = 0.5 * (a[i][j] + a[j][i]);
            s[i][j] = m;
            s[j][i] = m;
        }
    }
    s
}

/// Largest absolute entry.
pub fn max_abs(a: &Mat4) -> f64 {
    a.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Largest absolute entry of a vector.
pub fn max_abs_vec(v: &Vec4) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Largest absolute entry of `a − b`.
pub fn max_abs_diff(a: &Mat4, b: &Mat4) -> f64 {
    max_abs(&sub(a, b))
}

/// `xᵀ·a·x`.
pub fn quad(a: &Mat4, x: &Vec4) -> f64 {
    dot(x, &mul_vec(a, x))
}

/// The trace.
pub fn trace(a: &Mat4) -> f64 {
    a[0][0] + a[1][1] + a[2][2] + a[3][3]
}

/// Solve `a·X = b` for `X` by Gaussian elimination with partial pivoting. `None` when a pivot
/// is zero or not finite (a singular `a`).
pub fn solve(a: &Mat4, b: &Mat4) -> Option<Mat4> {
    let mut m = *a;
    let mut x = *b;
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[pivot][col] == 0.0 || !m[pivot][col].is_finite() {
            return None;
        }
        m.swap(col, pivot);
        x.swap(col, pivot);
        for row in (col + 1)..4 {
            let f = m[row][col] / m[col][col];
            for k in col..4 {
                m[row][k] -= f * m[col][k];
            }
            for k in 0..4 {
                x[row][k] -= f * x[col][k];
            }
        }
    }
    for col in (0..4).rev() {
        for k in 0..4 {
            let mut s = x[col][k];
            for j in (col + 1)..4 {
                s -= m[col][j] * x[j][k];
            }
            x[col][k] = s / m[col][col];
        }
    }
    Some(x)
}

/// The determinant, by the same elimination (product of pivots with the permutation's sign).
pub fn det(a: &Mat4) -> f64 {
    let mut m = *a;
    let mut sign = 1.0;
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs())).unwrap_or(col);
        if m[pivot][col] == 0.0 {
            return 0.0;
        }
        if pivot != col {
            m.swap(col, pivot);
            sign = -sign;
        }
        for row in (col + 1)..4 {
            let f = m[row][col] / m[col][col];
            for k in col..4 {
                m[row][k] -= f * m[col][k];
            }
        }
    }
    sign * m[0][0] * m[1][1] * m[2][2] * m[3][3]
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
}
