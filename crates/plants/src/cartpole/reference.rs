//! What the checks compare the plant against, sharing no algebra with it: the equations of
//! motion assembled from the Lagrangian as a mass matrix and solved numerically, and a
//! classical Runge–Kutta integrator for the conservation checks.

use super::{Params, State};

/// Solve `A·z = b` for a small dense system by Gaussian elimination with partial pivoting.
pub fn solve<const N: usize>(mut a: [[f64; N]; N], mut b: [f64; N]) -> Option<[f64; N]> {
    for col in 0..N {
        let pivot = (col..N).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col] == 0.0 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..N {
            let factor = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (entry, &p) in a[row].iter_mut().zip(&pivot_row).skip(col) {
                *entry -= factor * p;
            }
            b[row] -= factor * b[col];
        }
    }
    let mut z = [0.0; N];
    for row in (0..N).rev() {
        let tail: f64 = (row + 1..N).map(|k| a[row][k] * z[k]).sum();
        z[row] = (b[row] - tail) / a[row][row];
    }
    Some(z)
}

/// `(ẍ, θ̈)` from the Lagrangian of a cart (mass `M`) carrying a uniform rod (mass `m`, centre of
/// mass at distance `l` from the hinge, inertia `m·(2l)²/12` about its centre):
///
/// ```text
/// [ M+m        m·l·cosθ     ] [ẍ]   [ F + m·l·θ̇²·sinθ ]
/// [ m·l·cosθ   m·l² + I_cm  ] [θ̈] = [ m·g·l·sinθ      ]
/// ```
pub fn lagrangian_accelerations(p: &Params, s: &State, force: f64) -> (f64, f64) {
    let (theta, theta_dot) = (s[2], s[3]);
    let m = p.masspole;
    let big_m = p.masscart;
    let l = p.length;
    let rod = 2.0 * l;
    let inertia_cm = m * rod * rod / 12.0;
    let c = theta.cos();
    let sn = theta.sin();
    let mass = [[big_m + m, m * l * c], [m * l * c, m * l * l + inertia_cm]];
    let rhs = [force + m * l * theta_dot * theta_dot * sn, m * p.gravity * l * sn];
    let z = solve(mass, rhs).expect("the cart-pole mass matrix is positive definite");
    (z[0], z[1])
}

/// One classical RK4 step of `ṡ = f(s)` over `dt`.
pub fn rk4_step(f: impl Fn(&State) -> State, s: &State, dt: f64) -> State {
    let add = |a: &State, k: &State, h: f64| -> State {
        [a[0] + h * k[0], a[1] + h * k[1], a[2] + h * k[2], a[3] + h * k[3]]
    };
    let k1 = f(s);
    let k2 = f(&add(s, &k1, dt / 2.0));
    let k3 = f(&add(s, &k2, dt / 2.0));
    let k4 = f(&add(s, &k3, dt));
    let mut out = *s;
    for i in 0..4 {
        out[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}
