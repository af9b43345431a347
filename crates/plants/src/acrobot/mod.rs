//! Acrobot-v1: two links hanging from a fixed pivot, torque on the joint between them, written
//! the way gymnasium 1.4.0 writes it (`gymnasium/envs/classic_control/acrobot.py`, itself RLPy's
//! `Acrobot.py`): the same constants, the same operations in the same order, libm `sin`, `cos`
//! and `pow`, no fused multiply-add. That is what makes [`step`] match the reference bit for bit.
//!
//! The equations are the "book" dynamics gymnasium uses by default (`book_or_nips = "book"`):
//! Sutton & Barto, *Reinforcement Learning: An Introduction* (1998, §11.3; the acrobot of
//! Sutton 1996, *Generalization in Reinforcement Learning: Successful Examples Using Sparse
//! Coarse Coding*, with the term `m₂ l₁ l_c2 θ̇₁² sin θ₂` the NIPS paper's equation lacks). With
//! `d₁ = m₁ l_c1² + m₂ (l₁² + l_c2² + 2 l₁ l_c2 cos θ₂) + I₁ + I₂`, `d₂ = m₂ (l_c2² + l₁ l_c2 cos θ₂) + I₂`,
//! `φ₂ = m₂ l_c2 g cos(θ₁ + θ₂ − π/2)` and
//! `φ₁ = −m₂ l₁ l_c2 θ̇₂² sin θ₂ − 2 m₂ l₁ l_c2 θ̇₂ θ̇₁ sin θ₂ + (m₁ l_c1 + m₂ l₁) g cos(θ₁ − π/2) + φ₂`:
//!
//! `θ̈₂ = (τ + d₂/d₁ φ₁ − m₂ l₁ l_c2 θ̇₁² sin θ₂ − φ₂) / (m₂ l_c2² + I₂ − d₂²/d₁)`,
//! `θ̈₁ = −(d₂ θ̈₂ + φ₁) / d₁`.
//!
//! State is `[θ₁, θ₂, θ̇₁, θ̇₂]` in float64: θ₁ the first link's angle from hanging straight down,
//! θ₂ the second link's angle relative to the first. One control step is gymnasium's `rk4` over
//! `t = [0, dt]` on the state augmented with the torque ([`rk4`]), then both angles wrapped into
//! `[−π, π]` ([`wrap`]) and the speeds bounded at ±4π and ±9π ([`bound`]). The goal (termination)
//! is the free end above one link length over the pivot: `−cos θ₁ − cos(θ₂ + θ₁) > 1`.
//!
//! Two of numpy's operations are not what they look like, and the step follows numpy:
//! - `x**2` on a float64 scalar is libm's `pow(x, 2.0)`, which is not always `x·x` (glibc's
//!   `pow` is not correctly rounded; about one square in 1300 differs in the last bit), so
//!   [`sq`] is `pow`'s result: `x·x` where that provably is the same, `pow` itself elsewhere.
//! - A float64 `cos`/`sin` on a numpy scalar is libm's (float32 ones are numpy's own, which is
//!   why gymnasium's reset observation, taken of a float32 state, is not [`crate::Plant::observe`]'s
//!   in the last bit for every start; see the recording script `tools/record_acrobot_reference.py`).
//!
//! [`plant::Acrobot`] is this plant behind the [`crate::Plant`] trait.

pub mod plant;

pub use plant::Acrobot;

use std::f64::consts::PI;

/// `[θ₁, θ₂, θ̇₁, θ̇₂]`.
pub type State = [f64; 4];

/// Steps before truncation (Acrobot-v1's `max_episode_steps`).
pub const MAX_EPISODE_STEPS: u32 = 500;

/// The torque of each discrete action (gymnasium's `AVAIL_TORQUE`), in units of the actuator.
pub const AVAIL_TORQUE: [f64; 3] = [-1.0, 0.0, 1.0];

/// The plant's constants, all in one place. [`Params::default`] is Acrobot-v1 exactly
/// (gymnasium's class attributes of `AcrobotEnv`, and `g = 9.8` from `_dsdt`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Params {
    /// `LINK_LENGTH_1`, m.
    pub link_length_1: f64,
    /// `LINK_LENGTH_2`, m: the dynamics never read it (only the drawing and the goal's "one
    /// link length" do, and the goal is written for equal links).
    pub link_length_2: f64,
    /// `LINK_MASS_1`, kg.
    pub link_mass_1: f64,
    /// `LINK_MASS_2`, kg.
    pub link_mass_2: f64,
    /// `LINK_COM_POS_1`: pivot to the first link's centre of mass, m.
    pub link_com_pos_1: f64,
    /// `LINK_COM_POS_2`: joint to the second link's centre of mass, m.
    pub link_com_pos_2: f64,
    /// `LINK_MOI` of the first link about its centre of mass, kg·m².
    pub link_moi_1: f64,
    /// `LINK_MOI` of the second link about its centre of mass, kg·m².
    pub link_moi_2: f64,
    /// `g` in `_dsdt`, m/s².
    pub gravity: f64,
    /// `MAX_VEL_1 = 4π`, rad/s: the bound on θ̇₁ after each step.
    pub max_vel_1: f64,
    /// `MAX_VEL_2 = 9π`, rad/s: the bound on θ̇₂ after each step.
    pub max_vel_2: f64,
    /// The torque of actions 0 and 2, N·m (gymnasium's `AVAIL_TORQUE` is ±1).
    pub torque: f64,
    /// The control period and `rk4`'s one step, s.
    pub dt: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            link_length_1: 1.0,
            link_length_2: 1.0,
            link_mass_1: 1.0,
            link_mass_2: 1.0,
            link_com_pos_1: 0.5,
            link_com_pos_2: 0.5,
            link_moi_1: 1.0,
            link_moi_2: 1.0,
            gravity: 9.8,
            max_vel_1: 4.0 * PI,
            max_vel_2: 9.0 * PI,
            torque: 1.0,
            dt: 0.2,
        }
    }
}

/// `x**2` as numpy computes it on a float64 scalar: libm's `pow(x, 2.0)`, taken as `x·x` where
/// that is provably the same number and from `pow` itself elsewhere.
///
/// `x·x` is the square correctly rounded; `pow` is not always. glibc's `pow`
/// (`sysdeps/ieee754/dbl-64/e_pow.c`, from Arm's optimized-routines) states its error as
/// `ulperr_exp + |y·ln x|·relerr_log·2⁵³`, with `ulperr_exp` 0.511 ULP and `relerr_log`
/// 1.5·2⁻⁶⁸ at worst (without fused multiply-adds; less with them), which is its "worst-case
/// 0.54 ULP" at the largest `|y·ln x|`. When the rounding error of `x·x` (exact by Dekker's
/// product) is under `1 − bound` ULP, every other float64 is further than `bound` from the
/// square, so `pow` too returns `x·x`. For squares within 2⁻²⁰…2²¹ (`|2 ln x| ≤ 14.6`) the bound
/// is under 0.512 ULP and `x·x` is taken when its error is under 0.485 ULP; elsewhere in the
/// range admitted, under 0.54 ULP and 0.45. Otherwise — within that margin of a halfway point,
/// at a power of two (where the ULP below is half the ULP above), for a square too large or too
/// small for the product to be exact, or on a C library with no such bound — it calls `pow`, with
/// the exponent through [`std::hint::black_box`] so that the compiler keeps the call (it folds
/// `pow(x, 2)` into `x·x`).
#[inline]
pub fn sq(x: f64) -> f64 {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    const MANTISSA: u64 = 0x000f_ffff_ffff_ffff;
    let p = x * x;
    let bits = p.to_bits();
    let e = bits & EXPONENT;
    if POW_WITHIN_0_54_ULP && e > (100 << 52) && e < (1900 << 52) && bits & MANTISSA != 0 {
        let ulp = f64::from_bits(e - (52 << 52));
        let near_one = (e >> 52).abs_diff(1023) <= 20;
        let margin = if near_one { 0.485 } else { 0.45 };
        if square_error(x, p).abs() < margin * ulp {
            return p;
        }
    }
    pow_2(x)
}

/// Whether the C library's `pow` is glibc's, the one whose error bound [`sq`] relies on.
const POW_WITHIN_0_54_ULP: bool = cfg!(all(target_os = "linux", target_env = "gnu"));

/// libm's `pow(x, 2.0)` itself (the call [`sq`] falls back on).
#[inline(never)]
pub fn pow_2(x: f64) -> f64 {
    x.powf(std::hint::black_box(2.0))
}

/// `x² − p` exactly, for `p = x·x` in the range [`sq`] admits (Dekker's product with Veltkamp's
/// split into two 26-bit halves, whose products are exact).
#[inline]
fn square_error(x: f64, p: f64) -> f64 {
    let c = 134_217_729.0 * x; // 2^27 + 1
    let hi = c - (c - x);
    let lo = x - hi;
    ((hi * hi - p) + 2.0 * hi * lo) + lo * lo
}

/// The constant products of `_dsdt`, each grouped as Python groups it (left to right), taken
/// once per plant rather than once per derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// `m1 * lc1**2`.
    d1_link1: f64,
    /// `l1**2 + lc2**2`.
    d1_sum: f64,
    /// `2 * l1 * lc2`.
    d1_cos: f64,
    /// `lc2**2`.
    d2_sq: f64,
    /// `l1 * lc2`.
    d2_cos: f64,
    /// `m2 * lc2 * g`.
    phi2: f64,
    /// `-m2 * l1 * lc2`.
    phi1_a: f64,
    /// `2 * m2 * l1 * lc2`.
    phi1_b: f64,
    /// `(m1 * lc1 + m2 * l1) * g`.
    phi1_c: f64,
    /// `m2 * l1 * lc2`.
    centrifugal: f64,
    /// `m2 * lc2**2 + I2`.
    denominator: f64,
}

impl Coefficients {
    /// The products for constants `p`.
    pub fn of(p: &Params) -> Self {
        let (m1, m2) = (p.link_mass_1, p.link_mass_2);
        let (l1, lc1, lc2) = (p.link_length_1, p.link_com_pos_1, p.link_com_pos_2);
        let g = p.gravity;
        Coefficients {
            d1_link1: m1 * sq(lc1),
            d1_sum: sq(l1) + sq(lc2),
            d1_cos: 2.0 * l1 * lc2,
            d2_sq: sq(lc2),
            d2_cos: l1 * lc2,
            phi2: m2 * lc2 * g,
            phi1_a: -m2 * l1 * lc2,
            phi1_b: 2.0 * m2 * l1 * lc2,
            phi1_c: (m1 * lc1 + m2 * l1) * g,
            centrifugal: m2 * l1 * lc2,
            denominator: m2 * sq(lc2) + p.link_moi_2,
        }
    }
}

/// `(d₁, d₂)` of `_dsdt` at `cos θ₂`: the first row of the mass matrix `[[d₁, d₂], [d₂, m₂ l_c2² + I₂]]`.
#[inline]
pub fn d1_d2(p: &Params, k: &Coefficients, cos_theta2: f64) -> (f64, f64) {
    let m2 = p.link_mass_2;
    let d1 = k.d1_link1 + m2 * (k.d1_sum + k.d1_cos * cos_theta2) + p.link_moi_1 + p.link_moi_2;
    let d2 = m2 * (k.d2_sq + k.d2_cos * cos_theta2) + p.link_moi_2;
    (d1, d2)
}

/// The mass matrix's `(d₁, d₂, m₂ l_c2² + I₂)` at `θ₂`, as `_dsdt` computes its entries.
pub fn mass_matrix(p: &Params, k: &Coefficients, theta2: f64) -> (f64, f64, f64) {
    let (d1, d2) = d1_d2(p, k, theta2.cos());
    (d1, d2, k.denominator)
}

/// `_dsdt`'s book dynamics: `(θ̇₁, θ̇₂, θ̈₁, θ̈₂)` at `s` under torque `a`, operation for
/// operation (the augmented state's fifth derivative, 0, is left out: the torque never changes
/// within a step).
#[inline]
pub fn dsdt(p: &Params, k: &Coefficients, s: &State, a: f64) -> State {
    let [theta1, theta2, dtheta1, dtheta2] = *s;
    let cos2 = theta2.cos();
    let sin2 = theta2.sin();
    let (d1, d2) = d1_d2(p, k, cos2);
    let phi2 = k.phi2 * (theta1 + theta2 - PI / 2.0).cos();
    let phi1 = k.phi1_a * sq(dtheta2) * sin2 - k.phi1_b * dtheta2 * dtheta1 * sin2
        + k.phi1_c * (theta1 - PI / 2.0).cos()
        + phi2;
    let ddtheta2 =
        (a + d2 / d1 * phi1 - k.centrifugal * sq(dtheta1) * sin2 - phi2) / (k.denominator - sq(d2) / d1);
    let ddtheta1 = -(d2 * ddtheta2 + phi1) / d1;
    [dtheta1, dtheta2, ddtheta1, ddtheta2]
}

/// `y + h·k`, componentwise, as numpy's `y0 + dt2 * k1`.
#[inline]
fn axpy(y: &State, h: f64, k: &State) -> State {
    [y[0] + h * k[0], y[1] + h * k[1], y[2] + h * k[2], y[3] + h * k[3]]
}

/// gymnasium's `rk4(derivs, y0, [0, dt])`: one classical Runge–Kutta step of length `dt`, the
/// torque held, the final combination `y0 + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)` summed left
/// to right. The torque's own slot of the augmented state stays `a + h·0 = a` in every stage, so
/// it is carried as `a`.
#[inline]
pub fn rk4(p: &Params, k: &Coefficients, y0: &State, a: f64) -> State {
    // `t = [0, self.dt]`: `dt = t[1] - t[0]` is `self.dt - 0`, `self.dt` itself.
    let dt = p.dt;
    let dt2 = dt / 2.0;
    let k1 = dsdt(p, k, y0, a);
    let k2 = dsdt(p, k, &axpy(y0, dt2, &k1), a);
    let k3 = dsdt(p, k, &axpy(y0, dt2, &k2), a);
    let k4 = dsdt(p, k, &axpy(y0, dt, &k3), a);
    let c = dt / 6.0;
    let mut out = [0.0; 4];
    for i in 0..4 {
        out[i] = y0[i] + c * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// gymnasium's `wrap(x, m, M)`: whole turns `M − m` taken off or added until `m ≤ x ≤ M` (both
/// ends kept: π stays π).
#[inline]
pub fn wrap(mut x: f64, m: f64, big_m: f64) -> f64 {
    let diff = big_m - m;
    while x > big_m {
        x -= diff;
    }
    while x < m {
        x += diff;
    }
    x
}

/// gymnasium's `bound(x, m, M)`, `min(max(x, m), M)` with Python's `max` and `min` (each keeps
/// its first argument unless the second is strictly beyond it).
#[inline]
pub fn bound(x: f64, m: f64, big_m: f64) -> f64 {
    let lo = if m > x { m } else { x };
    if big_m < lo {
        big_m
    } else {
        lo
    }
}

/// One Acrobot-v1 step from `s` under torque `a`: [`rk4`], then [`wrap`] and [`bound`].
#[inline]
pub fn step(p: &Params, k: &Coefficients, s: &State, a: f64) -> State {
    let ns = rk4(p, k, s, a);
    [
        wrap(ns[0], -PI, PI),
        wrap(ns[1], -PI, PI),
        bound(ns[2], -p.max_vel_1, p.max_vel_1),
        bound(ns[3], -p.max_vel_2, p.max_vel_2),
    ]
}

/// `-cos(s[0]) - cos(s[1] + s[0]) > 1.0`: the free end more than one link length above the
/// pivot (in link lengths, so scaling both links alike leaves the test as it is).
#[inline]
pub fn is_terminal(s: &State) -> bool {
    -s[0].cos() - (s[1] + s[0]).cos() > 1.0
}

/// The centres of mass `(x₁, y₁, x₂, y₂)` at `s`, y up, pivot at the origin, θ = 0 hanging down.
fn centres(p: &Params, s: &State) -> [f64; 4] {
    let (t1, t12) = (s[0], s[0] + s[1]);
    let (l1, lc1, lc2) = (p.link_length_1, p.link_com_pos_1, p.link_com_pos_2);
    [lc1 * t1.sin(), -lc1 * t1.cos(), l1 * t1.sin() + lc2 * t12.sin(), -l1 * t1.cos() - lc2 * t12.cos()]
}

/// Kinetic energy, from the links' geometry rather than from `_dsdt`: each link's centre of mass
/// moving (the time derivative of its position, pivot at the origin, θ = 0 hanging down) plus its
/// spin about that centre,
/// `T = ½ m₁ |v₁|² + ½ I₁ θ̇₁² + ½ m₂ |v₂|² + ½ I₂ (θ̇₁ + θ̇₂)²`, with
/// `v₁ = l_c1 θ̇₁ (cos θ₁, sin θ₁)` and
/// `v₂ = l₁ θ̇₁ (cos θ₁, sin θ₁) + l_c2 (θ̇₁ + θ̇₂) (cos(θ₁ + θ₂), sin(θ₁ + θ₂))`.
pub fn kinetic_energy(p: &Params, s: &State) -> f64 {
    let (t1, t12) = (s[0], s[0] + s[1]);
    let (w1, w12) = (s[2], s[2] + s[3]);
    let (l1, lc1, lc2) = (p.link_length_1, p.link_com_pos_1, p.link_com_pos_2);
    let v1 = [lc1 * w1 * t1.cos(), lc1 * w1 * t1.sin()];
    let v2 = [l1 * w1 * t1.cos() + lc2 * w12 * t12.cos(), l1 * w1 * t1.sin() + lc2 * w12 * t12.sin()];
    0.5 * p.link_mass_1 * (v1[0] * v1[0] + v1[1] * v1[1])
        + 0.5 * p.link_moi_1 * w1 * w1
        + 0.5 * p.link_mass_2 * (v2[0] * v2[0] + v2[1] * v2[1])
        + 0.5 * p.link_moi_2 * w12 * w12
}

/// Potential energy `V = g (m₁ y₁ + m₂ y₂)` of the two centres of mass, zero at the pivot's
/// height (so the hanging rest state has `V = −(m₁ l_c1 + m₂ (l₁ + l_c2)) g`).
pub fn potential_energy(p: &Params, s: &State) -> f64 {
    let c = centres(p, s);
    p.gravity * (p.link_mass_1 * c[1] + p.link_mass_2 * c[3])
}

/// Total mechanical energy `T + V` ([`kinetic_energy`], [`potential_energy`]).
pub fn energy(p: &Params, s: &State) -> f64 {
    kinetic_energy(p, s) + potential_energy(p, s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// `sq` is `pow(x, 2.0)` bit for bit: at random magnitudes, and at squares on or near a
    /// halfway point (`(1 + k·2⁻²⁷)²` lands on one), where `x·x` and `pow` part.
    #[test]
    fn sq_is_pow_bit_for_bit_and_x_times_x_is_not() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut differs_from_product = 0;
        let mut check = |x: f64| {
            assert_eq!(sq(x).to_bits(), pow_2(x).to_bits(), "x = {x:e}");
            differs_from_product += usize::from(pow_2(x) != x * x);
        };
        for _ in 0..2_000_000 {
            let x = rng.random_range(-30.0..30.0) * 10f64.powi(rng.random_range(-200..200));
            check(x);
        }
        // The binades of the tighter margin, where the plant's squares are.
        for _ in 0..2_000_000 {
            check(rng.random_range(-1.0..1.0) * 2f64.powi(rng.random_range(-11..12)));
        }
        for k in 1..20_000u32 {
            for scale in [1.0, 3.0, 0.7, 9.0 * PI] {
                let x = scale * (1.0 + f64::from(k) * 2f64.powi(-27));
                check(x);
                check(f64::from_bits(x.to_bits() + 1));
                check(f64::from_bits(x.to_bits() - 1));
            }
        }
        for x in [0.0, -0.0, 1.0, 2.0, 0.5, 1e-170, 1e170, f64::MIN_POSITIVE, f64::INFINITY, f64::NAN] {
            let (a, b) = (sq(x), pow_2(x));
            assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "x = {x:e}");
        }
        // The reason `sq` exists: some squares are not `pow`'s.
        assert!(differs_from_product > 100, "{differs_from_product}");
    }

    /// `sin_cos`, which the compiler may turn into one call of glibc's `sincos`, gives what
    /// separate `sin` and `cos` calls give (the observation relies on it for bit-exactness),
    /// over the angles the plant meets and beyond.
    #[test]
    fn sin_cos_is_sin_and_cos_bit_for_bit() {
        use std::hint::black_box;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        for i in 0..2_000_000 {
            let x: f64 = if i % 2 == 0 { rng.random_range(-4.0..4.0) } else { rng.random_range(-1e6..1e6) };
            let (s, c) = x.sin_cos();
            assert_eq!(s.to_bits(), black_box(black_box(x).sin()).to_bits(), "sin {x:e}");
            assert_eq!(c.to_bits(), black_box(black_box(x).cos()).to_bits(), "cos {x:e}");
        }
    }
}
