//! The equations of motion of the double cart-pole, as derived in
//! `docs/plants/double_cartpole.md`: the mass matrix `D(q)` and right-hand side `r(q, q̇, F)` of
//! `D q̈ = r`, solved in closed form by the adjugate of the symmetric 3×3 `D`, and one control
//! step of classical RK4 over them.
//!
//! With `q = (x, θ₁, θ₂)`, `δ = θ₁ − θ₂`, half-lengths `l₁, l₂`, and
//! `a = (m₁ + 2m₂) l₁`, `b = m₂ l₂`, `k = 2 m₂ l₁ l₂`, `J₁ = (4/3 m₁ + 4 m₂) l₁²`, `J₂ = 4/3 m₂ l₂²`:
//!
//! ```text
//! D = | M+m₁+m₂   a cos θ₁   b cos θ₂ |      r = | F + a sin θ₁ θ̇₁² + b sin θ₂ θ̇₂² |
//!     | a cos θ₁  J₁         k cos δ  |          | a g sin θ₁ − k sin δ θ̇₂²        |
//!     | b cos θ₂  k cos δ    J₂       |          | b g sin θ₂ + k sin δ θ̇₁²        |
//! ```

use super::{trig, Params, State};

/// The sines and cosines of both angles: everything transcendental a derivative needs
/// (`sin δ` and `cos δ` follow from them by the angle-difference identities).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trig {
    pub sin1: f64,
    pub cos1: f64,
    pub sin2: f64,
    pub cos2: f64,
}

impl Trig {
    /// The sines and cosines of `s`'s two angles ([`trig::sin_cos`]).
    #[inline]
    pub fn of(s: &State) -> Self {
        Trig::with(s, trig::sin_cos)
    }

    /// The sines and cosines of `s`'s two angles by `sin_cos`.
    #[inline(always)]
    pub fn with(s: &State, sin_cos: impl Fn(f64) -> (f64, f64)) -> Self {
        let (sin1, cos1) = sin_cos(s[2]);
        let (sin2, cos2) = sin_cos(s[4]);
        Trig { sin1, cos1, sin2, cos2 }
    }
}

/// A symmetric 3×3 matrix by its upper triangle: `[d11, d12, d13, d22, d23, d33]`.
pub type Sym3 = [f64; 6];

/// The constant products of the mass matrix (`a`, `b`, `k`, `J₁`, `J₂` of the module's
/// equations), taken once per step rather than once per stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Inertia {
    a: f64,
    b: f64,
    k: f64,
    j1: f64,
    j2: f64,
}

impl Inertia {
    #[inline(always)]
    pub(crate) fn of(p: &Params) -> Self {
        let (m1, m2, l1, l2) = (p.masspole1, p.masspole2, p.half_length1, p.half_length2);
        Inertia {
            a: (m1 + 2.0 * m2) * l1,
            b: m2 * l2,
            k: 2.0 * m2 * l1 * l2,
            j1: (4.0 / 3.0 * m1 + 4.0 * m2) * l1 * l1,
            j2: 4.0 / 3.0 * m2 * l2 * l2,
        }
    }
}

/// The mass matrix `D(q)` and right-hand side `r` of `D q̈ = r` at `s` under `force`, given the
/// trigonometry of `s`. Kept apart from the solve so that the checks' tests can build a
/// deliberately wrong plant from the same pieces.
#[inline(always)]
pub(crate) fn system(p: &Params, s: &State, force: f64, t: Trig) -> (Sym3, [f64; 3]) {
    system_with(p, &Inertia::of(p), s, force, t)
}

/// [`system`] given the constant products.
#[inline(always)]
fn system_with(p: &Params, i: &Inertia, s: &State, force: f64, t: Trig) -> (Sym3, [f64; 3]) {
    let Inertia { a, b, k, j1, j2 } = *i;
    let sin_d = t.sin1 * t.cos2 - t.cos1 * t.sin2;
    let cos_d = t.cos1 * t.cos2 + t.sin1 * t.sin2;
    let (w1, w2) = (s[3] * s[3], s[5] * s[5]);
    let d = [p.masscart + p.masspole1 + p.masspole2, a * t.cos1, b * t.cos2, j1, k * cos_d, j2];
    let r = [
        force + a * t.sin1 * w1 + b * t.sin2 * w2,
        a * p.gravity * t.sin1 - k * sin_d * w2,
        b * p.gravity * t.sin2 + k * sin_d * w1,
    ];
    (d, r)
}

/// `D⁻¹ r` for a symmetric `D`, by its adjugate (the cofactors `Cᵢⱼ`) over its determinant:
/// `q̈ᵢ = Σⱼ Cᵢⱼ rⱼ / det D`, `det D = d11 C11 + d12 C12 + d13 C13`.
#[inline(always)]
pub(crate) fn solve_sym3(d: &Sym3, r: &[f64; 3]) -> [f64; 3] {
    let [d11, d12, d13, d22, d23, d33] = *d;
    let c11 = d22 * d33 - d23 * d23;
    let c12 = d13 * d23 - d12 * d33;
    let c13 = d12 * d23 - d13 * d22;
    let c22 = d11 * d33 - d13 * d13;
    let c23 = d12 * d13 - d11 * d23;
    let c33 = d11 * d22 - d12 * d12;
    let inv_det = 1.0 / (d11 * c11 + d12 * c12 + d13 * c13);
    [
        (c11 * r[0] + c12 * r[1] + c13 * r[2]) * inv_det,
        (c12 * r[0] + c22 * r[1] + c23 * r[2]) * inv_det,
        (c13 * r[0] + c23 * r[1] + c33 * r[2]) * inv_det,
    ]
}

/// `(ẍ, θ̈₁, θ̈₂)` at `s` under `force` (the closed form).
#[inline]
pub fn accelerations(p: &Params, s: &State, force: f64) -> [f64; 3] {
    accelerations_at(p, s, force, Trig::of(s))
}

/// [`accelerations`] given the trigonometry of `s`.
#[inline(always)]
pub fn accelerations_at(p: &Params, s: &State, force: f64, t: Trig) -> [f64; 3] {
    let (d, r) = system(p, s, force, t);
    solve_sym3(&d, &r)
}

/// `ṡ = f(s, F)` of the continuous system, from accelerations `acc` at `s`.
#[inline(always)]
fn rate(s: &State, acc: [f64; 3]) -> State {
    [s[1], acc[0], s[3], acc[1], s[5], acc[2]]
}

/// The time derivative `ṡ = f(s, F)`.
#[inline]
pub fn derivative(p: &Params, s: &State, force: f64) -> State {
    rate(s, accelerations(p, s, force))
}

/// One classical RK4 step of `h` of `ṡ = f(s)` (any dimension).
#[inline]
pub fn rk4<const N: usize>(f: impl Fn(&[f64; N]) -> [f64; N], s: &[f64; N], h: f64) -> [f64; N] {
    rk4_from(&f, s, h, f(s))
}

/// [`rk4`] with the first stage `k1 = f(s)` already taken.
#[inline(always)]
fn rk4_from<const N: usize>(
    f: &impl Fn(&[f64; N]) -> [f64; N],
    s: &[f64; N],
    h: f64,
    k1: [f64; N],
) -> [f64; N] {
    let along = |k: &[f64; N], c: f64| std::array::from_fn(|i| s[i] + c * k[i]);
    let k2 = f(&along(&k1, 0.5 * h));
    let k3 = f(&along(&k2, 0.5 * h));
    let k4 = f(&along(&k3, h));
    std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// One control step: RK4 over the period `τ` under the force `force` held constant, no
/// sub-steps (the input is not saturated here; [`super::DoubleCartPole`] does that).
#[inline]
pub fn rk4_step(p: &Params, s: &State, force: f64) -> State {
    rk4_step_at(p, s, force, Trig::of(s))
}

/// [`rk4_step`] given the trigonometry of `s` (the first stage's).
#[inline]
pub fn rk4_step_at(p: &Params, s: &State, force: f64, t: Trig) -> State {
    rk4_step_with(p, s, force, t, trig::sin_cos)
}

/// [`rk4_step_at`] with the later stages' sines and cosines by `sin_cos` (the benchmark's
/// libm side).
#[inline(always)]
pub fn rk4_step_with(
    p: &Params,
    s: &State,
    force: f64,
    t: Trig,
    sin_cos: impl Fn(f64) -> (f64, f64) + Copy,
) -> State {
    let inertia = Inertia::of(p);
    let acc = |s: &State, t: Trig| {
        let (d, r) = system_with(p, &inertia, s, force, t);
        rate(s, solve_sym3(&d, &r))
    };
    rk4_from(&|s: &State| acc(s, Trig::with(s, sin_cos)), s, p.tau, acc(s, t))
}

/// Total mechanical energy, from the centres' velocities (not from the mass matrix, so the
/// energy check does not lean on the formula it checks): the cart's and each rod's kinetic
/// energy, translation of its centre plus rotation about it (`Iᵢ = mᵢlᵢ²/3`, a uniform rod of
/// length `2lᵢ`), and each rod's potential energy with height measured from the cart's hinge.
pub fn energy(p: &Params, s: &State) -> f64 {
    let (m1, m2, l1, l2) = (p.masspole1, p.masspole2, p.half_length1, p.half_length2);
    let (x_dot, th1, w1, th2, w2) = (s[1], s[2], s[3], s[4], s[5]);
    let (sin1, cos1) = th1.sin_cos();
    let (sin2, cos2) = th2.sin_cos();
    // Centre 1 at (x + l₁ sin θ₁, l₁ cos θ₁); centre 2 at (x + 2l₁ sin θ₁ + l₂ sin θ₂, 2l₁ cos θ₁ + l₂ cos θ₂).
    let (v1x, v1y) = (x_dot + l1 * cos1 * w1, -l1 * sin1 * w1);
    let (v2x, v2y) = (x_dot + 2.0 * l1 * cos1 * w1 + l2 * cos2 * w2, -2.0 * l1 * sin1 * w1 - l2 * sin2 * w2);
    let kinetic = 0.5 * p.masscart * x_dot * x_dot
        + 0.5 * m1 * (v1x * v1x + v1y * v1y)
        + 0.5 * (m1 * l1 * l1 / 3.0) * w1 * w1
        + 0.5 * m2 * (v2x * v2x + v2y * v2y)
        + 0.5 * (m2 * l2 * l2 / 3.0) * w2 * w2;
    let potential = p.gravity * (m1 * l1 * cos1 + m2 * (2.0 * l1 * cos1 + l2 * cos2));
    kinetic + potential
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The adjugate solve inverts `D`: `D · solve(D, r) = r` on matrices of every scale the
    /// plant meets, down to a second pole of 1e−9 kg.
    #[test]
    fn the_adjugate_solve_inverts_the_mass_matrix() {
        let s: State = [0.3, -1.0, 0.7, 2.0, -1.9, 4.0];
        for m2 in [0.1, 1e-3, 1e-9] {
            let p = Params { masspole2: m2, ..Params::default() };
            let (d, r) = system(&p, &s, 3.0, Trig::of(&s));
            let q = solve_sym3(&d, &r);
            let [d11, d12, d13, d22, d23, d33] = d;
            let back = [
                d11 * q[0] + d12 * q[1] + d13 * q[2],
                d12 * q[0] + d22 * q[1] + d23 * q[2],
                d13 * q[0] + d23 * q[1] + d33 * q[2],
            ];
            for i in 0..3 {
                assert!((back[i] - r[i]).abs() <= 1e-12 * (1.0 + r[i].abs()), "m2 {m2}: {back:?} vs {r:?}");
            }
        }
    }

    /// At rest at the upright nothing moves without a force; a force accelerates the cart
    /// toward it and tips pole 1 the other way.
    #[test]
    fn upright_is_an_equilibrium_and_a_push_tips_pole_one_back() {
        let p = Params::default();
        assert_eq!(accelerations(&p, &[0.0; 6], 0.0), [0.0; 3]);
        let [xa, a1, _] = accelerations(&p, &[0.0; 6], 10.0);
        assert!(xa > 0.0 && a1 < 0.0, "{xa} {a1}");
    }

    /// RK4 integrates `ẏ = y` to e within its fourth-order error, and the plant's step is RK4
    /// over one period of the derivative.
    #[test]
    fn rk4_is_fourth_order_and_the_step_is_rk4_over_tau() {
        let err = |n: usize| {
            let mut y = [1.0];
            for _ in 0..n {
                y = rk4(|y: &[f64; 1]| *y, &y, 1.0 / n as f64);
            }
            (y[0] - std::f64::consts::E).abs()
        };
        let ratio = err(10) / err(20);
        assert!((14.0..18.0).contains(&ratio), "error ratio {ratio}");
        let p = Params::default();
        let s: State = [0.1, 0.2, 0.05, -0.3, -0.04, 0.5];
        assert_eq!(rk4_step(&p, &s, 7.0), rk4(|s: &State| derivative(&p, s, 7.0), &s, p.tau));
    }

    /// Why the step is RK4 and not explicit Euler (the doc's claim): over one 500-step episode
    /// without force, from the poles swinging across the bottom, RK4 at τ holds the energy to
    /// within 1e−3 of the swing's energy while explicit Euler at τ pumps in more than a tenth.
    #[test]
    fn rk4_at_tau_holds_the_energy_that_explicit_euler_pumps_in() {
        let p = Params::default();
        let pi = std::f64::consts::PI;
        let s0: State = [0.0, 0.0, pi - 0.3, 0.0, pi + 0.3, 0.0];
        let bottom = energy(&p, &[0.0, 0.0, pi, 0.0, pi, 0.0]);
        let swing = energy(&p, &s0) - bottom;
        let drift = |step: &dyn Fn(&State) -> State| {
            let mut s = s0;
            let mut worst: f64 = 0.0;
            for _ in 0..500 {
                s = step(&s);
                worst = worst.max((energy(&p, &s) - bottom - swing).abs() / swing);
            }
            worst
        };
        let rk = drift(&|s| rk4_step(&p, s, 0.0));
        let euler = drift(&|s| {
            let d = derivative(&p, s, 0.0);
            std::array::from_fn(|i| s[i] + p.tau * d[i])
        });
        assert!(rk < 1e-3 && euler > 0.1, "RK4 {rk:e}, explicit Euler {euler:e}");
    }

    /// The doc's linearisation: about the upright, ∂q̈/∂q (central differences of the closed
    /// form) has a zero column for x, so its other eigenvalues are those of its (θ₁, θ₂) block;
    /// their square roots are the divergence rates 2.85 and 7.29 s⁻¹, and hanging, the same
    /// numbers are the two modes' frequencies (the eigenvalues are their negatives). At the
    /// faster one explicit Euler grows an undamped mode by 1.0106 a step and RK4 shrinks it by
    /// 7e−8.
    #[test]
    fn the_linearised_rates_are_the_docs() {
        let p = Params::default();
        let h = 1e-6;
        let pi = std::f64::consts::PI;
        let mut rates = [0.0; 2];
        for (base, sign) in [([0.0; 6], 1.0), ([0.0, 0.0, pi, 0.0, pi, 0.0], -1.0)] {
            let column = |i: usize| {
                let (mut up, mut down) = (base, base);
                up[i] += h;
                down[i] -= h;
                let (a, b) = (accelerations(&p, &up, 0.0), accelerations(&p, &down, 0.0));
                [(a[0] - b[0]) / (2.0 * h), (a[1] - b[1]) / (2.0 * h), (a[2] - b[2]) / (2.0 * h)]
            };
            assert!(column(0).iter().all(|v| v.abs() < 1e-6));
            let (c1, c2) = (column(2), column(4));
            let (tr, det) = (sign * (c1[1] + c2[2]), c1[1] * c2[2] - c2[1] * c1[2]);
            let disc = (tr * tr / 4.0 - det).sqrt();
            rates = [(tr / 2.0 - disc).sqrt(), (tr / 2.0 + disc).sqrt()];
            assert!((rates[0] - 2.8525).abs() < 1e-3 && (rates[1] - 7.2879).abs() < 1e-3, "{rates:?}");
        }
        let y = rates[1] * p.tau;
        let euler = (1.0 + y * y).sqrt();
        let (re, im) = (1.0 - y * y / 2.0 + y.powi(4) / 24.0, y - y.powi(3) / 6.0);
        let rk4_loss = 1.0 - (re * re + im * im).sqrt();
        assert!((y - 0.146).abs() < 5e-4 && (euler - 1.0106).abs() < 5e-5, "{y} {euler}");
        assert!((6e-8..8e-8).contains(&rk4_loss), "{rk4_loss:e}");
    }
}
