//! The double cart-pole's sines and cosines: polynomials of its own for the angles an episode
//! meets, libm's beyond them.
//!
//! A step takes both angles' sine and cosine at each of RK4's four stages, and through libm's
//! `sincos` that is most of the step's time (`polebench bench env --plant double-cartpole`
//! prints the ratio). The angles stay small: the episode ends past 12° (0.21 rad), and a stage
//! moves an angle by at most the period (0.02 s) times its speed, so at any speed below 14 rad/s
//! every stage of every step before the end sits inside [`NEAR`]. There the
//! truncated Taylor series below is accurate to within about one unit in the last place (a test
//! measures it against libm), costs a few multiplications in registers, and — being plain
//! arithmetic in a fixed order, without fused multiply-adds — gives the same bits on every CPU and
//! C library.
//!
//! With `z = x²`, the series is evaluated in `z` by Estrin's scheme (pairs first, so the two
//! polynomials' terms overlap instead of waiting on one long chain):
//! `sin x = x + x·z·S(z)`, `S(z) = −1/3! + z/5! − z²/7! + … − z⁶/15!`, and
//! `cos x = 1 − z/2 + z²·C(z)`, `C(z) = 1/4! − z/6! + … + z⁶/16!`.
//! For `|x| ≤ 0.5` the first term left out is below `x·0.25⁸/17! ≈ 4·10⁻²⁰·x` for the sine and
//! `0.25⁹/18! ≈ 6·10⁻²²` for the cosine, far under half a unit in the last place.

/// The half-width of the interval the polynomials serve, rad.
pub const NEAR: f64 = 0.5;

/// `1/n!` as a correctly rounded constant (the division is done once, at compile time).
const fn inv_factorial(n: u32) -> f64 {
    let mut f = 1.0;
    let mut k = 2;
    while k <= n {
        f *= k as f64;
        k += 1;
    }
    1.0 / f
}

/// `S(z)`'s coefficients, `(−1)ᵏ⁺¹/(2k+3)!` for `k = 0 … 6`.
const S: [f64; 7] = [
    -inv_factorial(3),
    inv_factorial(5),
    -inv_factorial(7),
    inv_factorial(9),
    -inv_factorial(11),
    inv_factorial(13),
    -inv_factorial(15),
];

/// `C(z)`'s coefficients, `(−1)ᵏ/(2k+4)!` for `k = 0 … 6`.
const C: [f64; 7] = [
    inv_factorial(4),
    -inv_factorial(6),
    inv_factorial(8),
    -inv_factorial(10),
    inv_factorial(12),
    -inv_factorial(14),
    inv_factorial(16),
];

/// A degree-6 polynomial in `z` by Estrin's scheme, given `z²` and `z⁴`.
#[inline(always)]
fn estrin(c: &[f64; 7], z: f64, z2: f64, z4: f64) -> f64 {
    let low = (c[0] + z * c[1]) + z2 * (c[2] + z * c[3]);
    let high = (c[4] + z * c[5]) + z2 * c[6];
    low + z4 * high
}

/// `(sin x, cos x)` by the polynomials, for `|x| ≤ NEAR`.
#[inline(always)]
fn near(x: f64) -> (f64, f64) {
    let z = x * x;
    let z2 = z * z;
    let z4 = z2 * z2;
    (x + x * z * estrin(&S, z, z2, z4), (1.0 - 0.5 * z) + z2 * estrin(&C, z, z2, z4))
}

/// `(sin x, cos x)`: the polynomials for `|x| ≤ NEAR`, libm's `sin_cos` elsewhere (and for NaN).
/// Out of line: inlined into the RK4 stage it measures slower (the stage's values no longer fit
/// in registers), and so does a version taking both angles at once.
#[inline(never)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= NEAR {
        near(x)
    } else {
        libm_sin_cos(x)
    }
}

/// libm's `sin_cos`, the fallback and the benchmark's other side.
#[inline]
pub fn libm_sin_cos(x: f64) -> (f64, f64) {
    x.sin_cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Units in the last place between `a` and `b` (same sign, finite).
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0; // and +0 against −0
        }
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Across the interval (random points, both ends, zero, tiny values) the polynomials are
    /// within one unit in the last place of libm's (itself within one of the true value), and
    /// mostly identical to it; outside they are libm's exactly.
    #[test]
    fn the_polynomials_are_within_one_ulp_of_libm_and_libm_beyond_them() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut worst, mut same, mut n) = (0u64, 0u64, 0u64);
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (ls, lc) = libm_sin_cos(x);
            let d = ulps(s, ls).max(ulps(c, lc));
            worst = worst.max(d);
            same += u64::from(d == 0);
            n += 1;
        };
        for _ in 0..1_000_000 {
            check(rng.random_range(-NEAR..=NEAR));
        }
        for _ in 0..100_000 {
            check(rng.random_range(-0.25..0.25f64) * 10f64.powi(-rng.random_range(0..200)));
        }
        for x in [0.0, -0.0, NEAR, -NEAR, 0.21, f64::MIN_POSITIVE, 1e-300] {
            check(x);
        }
        assert!(worst <= 1, "{worst} ulps");
        // About three in four are libm's bits exactly.
        assert!(same as f64 > 0.7 * n as f64, "{same} of {n} identical");
        for x in [0.5000001, -0.7, 3.0, 1e6, f64::INFINITY] {
            let (s, c) = sin_cos(x);
            let (ls, lc) = libm_sin_cos(x);
            assert_eq!((s.to_bits(), c.to_bits()), (ls.to_bits(), lc.to_bits()), "x = {x}");
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
    }
}
