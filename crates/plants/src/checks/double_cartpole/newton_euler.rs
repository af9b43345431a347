//! The double cart-pole's accelerations by a second, independent formulation: Newton–Euler on
//! free bodies. Each body (the cart and each rod) gets its own equations of motion — Newton's
//! law for its centre, Euler's for its rotation about the centre — with the hinge forces as
//! unknowns beside the accelerations, and the resulting 7×7 linear system is solved by Gaussian
//! elimination with partial pivoting. Nothing here comes from the Lagrangian: no mass matrix, no
//! angle-difference identities, no energy; only the rods' geometry, each point's acceleration
//! from the rigid-body kinematics and the forces on each body.
//!
//! Unknowns `u = [ẍ, θ̈₁, θ̈₂, H₁ₓ, H₁ᵧ, H₂ₓ, H₂ᵧ]`, where `H₁` is the force the cart exerts on
//! rod 1 at its hinge and `H₂` the force rod 1 exerts on rod 2 at theirs (each body feels the
//! opposite of the force it exerts). The cart's vertical equation only fixes the track's normal
//! force, an unknown of its own, so both are left out.

use crate::double_cartpole::{Params, State};

const N: usize = 7;
const XACC: usize = 0;
const H1X: usize = 3;
const H1Y: usize = 4;
const H2X: usize = 5;
const H2Y: usize = 6;

/// A vector component that is linear in the unknowns: `Σ coef[j]·u[j] + bias`.
#[derive(Clone, Copy)]
struct Lin {
    coef: [f64; N],
    bias: f64,
}

impl Lin {
    fn zero() -> Self {
        Lin { coef: [0.0; N], bias: 0.0 }
    }
}

/// A point's acceleration `(aₓ, aᵧ)`, linear in the unknowns.
type Accel2 = (Lin, Lin);

/// The acceleration of the point at distance `rho` along rod `i` (unknown `1 + i` is its θ̈)
/// from its base, whose acceleration is `base`: with the rod's direction `e = (sin θ, cos θ)`
/// the point is at `base + ρe`, so its acceleration adds `ρ(ė)' = ρ(cos θ θ̈ − sin θ θ̇²,
/// −sin θ θ̈ − cos θ θ̇²)`.
fn along(base: Accel2, i: usize, theta: f64, omega: f64, rho: f64) -> Accel2 {
    let (s, c) = theta.sin_cos();
    let (mut ax, mut ay) = base;
    ax.coef[1 + i] += rho * c;
    ax.bias -= rho * s * omega * omega;
    ay.coef[1 + i] -= rho * s;
    ay.bias -= rho * c * omega * omega;
    (ax, ay)
}

/// One force on a body: `sign` times the hinge force unknowns `(hx, hy)`, applied at `r` from
/// the body's centre.
struct Force {
    sign: f64,
    hx: usize,
    hy: usize,
    r: (f64, f64),
}

/// The rows of one rod: Newton's law `m a = Σ F + m g` in x and y, and Euler's `I α = Σ r × F`
/// about the centre, where the rod's angular velocity about +z is `−θ̇` (θ grows leaning toward
/// +x, a clockwise turn).
fn rod_rows(
    m: f64,
    inertia: f64,
    i: usize,
    centre: Accel2,
    forces: &[Force],
    g: f64,
) -> [([f64; N], f64); 3] {
    let (ax, ay) = centre;
    let mut fx = [0.0; N];
    let mut fy = [0.0; N];
    let mut rot = [0.0; N];
    for f in forces {
        fx[f.hx] -= f.sign;
        fy[f.hy] -= f.sign;
        // (r × F)_z = rₓ Fᵧ − rᵧ Fₓ, moved to the left-hand side.
        rot[f.hy] -= f.sign * f.r.0;
        rot[f.hx] += f.sign * f.r.1;
    }
    for j in 0..N {
        fx[j] += m * ax.coef[j];
        fy[j] += m * ay.coef[j];
    }
    rot[1 + i] -= inertia;
    [(fx, -m * ax.bias), (fy, -m * ay.bias - m * g), (rot, 0.0)]
}

/// `(ẍ, θ̈₁, θ̈₂)` at `s` under `force`, by Newton–Euler.
pub fn accelerations(p: &Params, s: &State, force: f64) -> [f64; 3] {
    let (m1, m2, l1, l2) = (p.masspole1, p.masspole2, p.half_length1, p.half_length2);
    let (th1, w1, th2, w2) = (s[2], s[3], s[4], s[5]);
    let mut hinge1 = (Lin::zero(), Lin::zero());
    hinge1.0.coef[XACC] = 1.0;
    let centre1 = along(hinge1, 0, th1, w1, l1);
    let hinge2 = along(hinge1, 0, th1, w1, 2.0 * l1);
    let centre2 = along(hinge2, 1, th2, w2, l2);
    let dir = |th: f64, rho: f64| (rho * th.sin(), rho * th.cos());
    let (bottom1, top1, bottom2) = (dir(th1, -l1), dir(th1, l1), dir(th2, -l2));
    let rod1 =
        [Force { sign: 1.0, hx: H1X, hy: H1Y, r: bottom1 }, Force { sign: -1.0, hx: H2X, hy: H2Y, r: top1 }];
    let rod2 = [Force { sign: 1.0, hx: H2X, hy: H2Y, r: bottom2 }];
    let mut a = [[0.0; N]; N];
    let mut b = [0.0; N];
    // The cart: M ẍ = F − H₁ₓ.
    a[0][XACC] = p.masscart;
    a[0][H1X] = 1.0;
    b[0] = force;
    let rows1 = rod_rows(m1, m1 * l1 * l1 / 3.0, 0, centre1, &rod1, p.gravity);
    let rows2 = rod_rows(m2, m2 * l2 * l2 / 3.0, 1, centre2, &rod2, p.gravity);
    for (k, (row, rhs)) in rows1.into_iter().chain(rows2).enumerate() {
        a[1 + k] = row;
        b[1 + k] = rhs;
    }
    let u = gauss(a, b);
    [u[0], u[1], u[2]]
}

/// `A⁻¹ b` by Gaussian elimination with partial pivoting and back substitution.
fn gauss(mut a: [[f64; N]; N], mut b: [f64; N]) -> [f64; N] {
    for col in 0..N {
        let pivot = (col..N).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).unwrap_or(col);
        a.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = a[col];
        for row in col + 1..N {
            let f = a[row][col] / pivot_row[col];
            for (x, y) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * y;
            }
            b[row] -= f * b[col];
        }
    }
    let mut u = [0.0; N];
    for row in (0..N).rev() {
        let tail: f64 = (row + 1..N).map(|k| a[row][k] * u[k]).sum();
        u[row] = (b[row] - tail) / a[row][row];
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_elimination_solves_a_system_that_needs_pivoting() {
        let mut a = [[0.0; N]; N];
        for (i, row) in a.iter_mut().enumerate() {
            row[(i + 1) % N] = 1.0 + i as f64;
            row[i] = 0.0;
        }
        let want: [f64; N] = std::array::from_fn(|i| i as f64 - 2.5);
        let b: [f64; N] = std::array::from_fn(|i| (0..N).map(|j| a[i][j] * want[j]).sum());
        let u = gauss(a, b);
        for i in 0..N {
            assert!((u[i] - want[i]).abs() < 1e-14, "{u:?}");
        }
    }

    /// Hanging straight down at rest, nothing moves; pulled by F alone with the poles at rest
    /// and upright, the whole system's horizontal momentum grows at F (the hinge forces are
    /// internal): M ẍ + m₁ a₁ₓ + m₂ a₂ₓ = F.
    #[test]
    fn internal_forces_cancel_and_hanging_is_an_equilibrium() {
        let p = Params::default();
        let pi = std::f64::consts::PI;
        let down = accelerations(&p, &[0.0, 0.0, pi, 0.0, pi, 0.0], 0.0);
        assert!(down.iter().all(|a| a.abs() < 1e-12), "{down:?}");
        let [xa, t1, t2] = accelerations(&p, &[0.0; 6], 10.0);
        let (l1, l2) = (p.half_length1, p.half_length2);
        let momentum_rate =
            p.masscart * xa + p.masspole1 * (xa + l1 * t1) + p.masspole2 * (xa + 2.0 * l1 * t1 + l2 * t2);
        assert!((momentum_rate - 10.0).abs() < 1e-12, "{momentum_rate}");
    }
}
