//! Special functions for p-values: ln Γ, the regularised incomplete gamma functions P and Q,
//! erfc, and the chi-square survival function built on them; the regularised incomplete beta
//! function and Student's t distribution on it.
//!
//! ln Γ uses the Stirling series after shifting the argument above 15 with the recurrence
//! Γ(x+1) = xΓ(x) (series truncated after the x⁻⁹ term: error below 1e-16 relative there).
//! P(a, x) is summed from its power series when x < a + 1 and Q(a, x) from its continued
//! fraction (evaluated by the modified Lentz method) otherwise, each converging fast in its
//! region; the other follows as 1 minus it.

/// ln Γ(x) for x > 0.
pub fn ln_gamma(x: f64) -> f64 {
    let mut shift = 0.0;
    let mut z = x;
    while z < 15.0 {
        shift += z.ln();
        z += 1.0;
    }
    let inv = 1.0 / z;
    let inv2 = inv * inv;
    // Bernoulli-number coefficients B_2k / (2k(2k-1)): 1/12, -1/360, 1/1260, -1/1680, 1/1188
    let series = inv
        * (1.0 / 12.0
            + inv2 * (-1.0 / 360.0 + inv2 * (1.0 / 1260.0 + inv2 * (-1.0 / 1680.0 + inv2 / 1188.0))));
    (z - 0.5) * z.ln() - z + 0.5 * (2.0 * std::f64::consts::PI).ln() + series - shift
}

const EPS: f64 = 1e-16;
const MAX_ITER: usize = 10_000;

/// Lower regularised incomplete gamma P(a, x) = γ(a, x)/Γ(a), a > 0, x ≥ 0.
pub fn gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x < a + 1.0 {
        gamma_p_series(a, x)
    } else {
        1.0 - gamma_q_fraction(a, x)
    }
}

/// Upper regularised incomplete gamma Q(a, x) = 1 − P(a, x), computed directly in the tail so
/// small p-values keep their relative precision.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    if x < a + 1.0 {
        1.0 - gamma_p_series(a, x)
    } else {
        gamma_q_fraction(a, x)
    }
}

/// P(a,x) = x^a e^{-x} / Γ(a+1) · Σ_n x^n / ((a+1)…(a+n)).
fn gamma_p_series(a: f64, x: f64) -> f64 {
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut denom = a;
    for _ in 0..MAX_ITER {
        denom += 1.0;
        term *= x / denom;
        sum += term;
        if term.abs() < sum.abs() * EPS {
            break;
        }
    }
    (a * x.ln() - x - ln_gamma(a + 1.0)).exp() * sum
}

/// Q(a,x) = e^{-x} x^a / Γ(a) · 1/(x+1−a− 1·(1−a)/(x+3−a− 2·(2−a)/(x+5−a− …))).
fn gamma_q_fraction(a: f64, x: f64) -> f64 {
    let tiny = 1e-300;
    let mut b = x + 1.0 - a;
    let mut c = 1.0 / tiny;
    let mut d = 1.0 / b;
    let mut f = d;
    for i in 1..MAX_ITER {
        let an = -(i as f64) * (i as f64 - a);
        b += 2.0;
        d = an * d + b;
        if d.abs() < tiny {
            d = tiny;
        }
        c = b + an / c;
        if c.abs() < tiny {
            c = tiny;
        }
        d = 1.0 / d;
        let delta = d * c;
        f *= delta;
        if (delta - 1.0).abs() < EPS {
            break;
        }
    }
    (a * x.ln() - x - ln_gamma(a)).exp() * f
}

/// The complementary error function, erfc(z) = Q(1/2, z²) for z ≥ 0 and 2 − erfc(−z) below.
pub fn erfc(z: f64) -> f64 {
    if z < 0.0 {
        2.0 - erfc(-z)
    } else {
        gamma_q(0.5, z * z)
    }
}

/// P(χ²_k > x): the chi-square survival function with `k` degrees of freedom.
pub fn chi2_sf(x: f64, k: f64) -> f64 {
    gamma_q(0.5 * k, 0.5 * x)
}

/// The regularised incomplete beta function I_x(a, b), a, b > 0, 0 ≤ x ≤ 1, from its continued
/// fraction I_x(a, b) = x^a (1 − x)^b / (a B(a, b)) · 1/(1 + d₁/(1 + d₂/(1 + …))) with
/// d₂ₘ₊₁ = −(a + m)(a + b + m)x / ((a + 2m)(a + 2m + 1)) and d₂ₘ = m(b − m)x / ((a + 2m − 1)(a + 2m)),
/// evaluated by the modified Lentz method where it converges fast (x < (a + 1)/(a + b + 2)) and
/// through I_x(a, b) = 1 − I₁₋ₓ(b, a) elsewhere.
pub fn beta_inc(a: f64, b: f64, x: f64) -> f64 {
    if !(a > 0.0 && b > 0.0) || x.is_nan() {
        return f64::NAN;
    }
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - beta_inc(b, a, 1.0 - x);
    }
    let ln_front = a * x.ln() + b * (1.0 - x).ln() - (ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b)) - a.ln();
    ln_front.exp() * beta_fraction(a, b, x)
}

/// 1/(1 + d₁/(1 + d₂/(1 + …))) of [`beta_inc`], modified Lentz.
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    let tiny = 1e-300;
    let clamp = |v: f64| if v.abs() < tiny { tiny.copysign(v) } else { v };
    // the leading 1 + d₁ term, then pairs (d₂ₘ, d₂ₘ₊₁)
    let mut c = 1.0;
    let mut d = 1.0 / clamp(1.0 - (a + b) * x / (a + 1.0));
    let mut f = d;
    for m in 1..MAX_ITER {
        let m = m as f64;
        let even = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
        let odd = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
        let mut last = 1.0;
        for coef in [even, odd] {
            d = 1.0 / clamp(1.0 + coef * d);
            c = clamp(1.0 + coef / c);
            last = c * d;
            f *= last;
        }
        if (last - 1.0).abs() < EPS {
            break;
        }
    }
    f
}

/// Student's t CDF with `df` (> 0, not necessarily whole) degrees of freedom:
/// P(T ≤ t) = 1 − I_{df/(df + t²)}(df/2, 1/2)/2 for t ≥ 0, and its mirror below 0.
pub fn t_cdf(t: f64, df: f64) -> f64 {
    if t.is_nan() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    if t.is_infinite() {
        return if t > 0.0 { 1.0 } else { 0.0 };
    }
    let tail = 0.5 * beta_inc(0.5 * df, 0.5, df / (df + t * t));
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The t quantile: the t with [`t_cdf`]`(t, df) = p`, 0 < p < 1 (NaN outside), by bisection
/// (called once per interval; as accurate as `t_cdf` with nothing to tune).
pub fn t_quantile(p: f64, df: f64) -> f64 {
    let valid = p > 0.0 && p < 1.0 && df > 0.0;
    if !valid {
        return f64::NAN;
    }
    let (mut lo, mut hi) = (-1e6_f64, 1e6_f64);
    for _ in 0..300 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The standard normal CDF Φ(x) = erfc(−x/√2)/2.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// The standard normal quantile Φ⁻¹(p) for 0 < p < 1 (NaN outside), by bisection on
/// [`normal_cdf`]: slow next to a rational approximation, but it is called once per figure and
/// is as accurate as `erfc` (≈1e-13 relative) with nothing to tune.
pub fn normal_quantile(p: f64) -> f64 {
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    let (mut lo, mut hi) = (-40.0_f64, 40.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if normal_cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Against scipy 1.17.1 (`scipy.stats.t.cdf`, `scipy.special.betainc`), non-integer degrees
    /// of freedom and a far tail included.
    #[test]
    fn t_and_incomplete_beta_match_scipy() {
        let t = [
            (2.0, 10.0, 0.963_305_982_614_629_9),
            (-1.3, 3.7, 0.134_333_362_086_313_75),
            (0.4, 25.2, 0.653_736_476_355_374_1),
            (4.0, 30.0, 0.999_809_077_181_958_1),
            (-6.5, 14.3, 6.325_245_554_603_14e-6),
        ];
        for (x, df, want) in t {
            assert!(rel(t_cdf(x, df), want) < 1e-12, "t_cdf({x}, {df}) = {}", t_cdf(x, df));
            let q = t_quantile(want, df);
            assert!((q - x).abs() < 1e-8 * x.abs().max(1.0), "t_quantile({want}, {df}) = {q}");
        }
        let b = [
            (2.5, 0.5, 0.3, 0.018_927_124_071_945_658),
            (8.0, 0.5, 0.99, 0.692_992_149_705_812_2),
            (0.7, 3.1, 0.2, 0.639_272_323_471_660_7),
        ];
        for (a, bb, x, want) in b {
            assert!(rel(beta_inc(a, bb, x), want) < 1e-12, "I({x}; {a}, {bb}) = {}", beta_inc(a, bb, x));
        }
        assert_eq!((t_cdf(0.0, 5.0), beta_inc(2.0, 3.0, 0.0), beta_inc(2.0, 3.0, 1.0)), (0.5, 0.0, 1.0));
    }

    #[test]
    fn ln_gamma_against_factorials_and_sqrt_pi() {
        // Γ(n) = (n-1)! exactly representable for small n; Γ(1/2) = √π; Γ(3/2) = √π/2
        let mut fact = 1.0_f64;
        for n in 1..25 {
            assert!((ln_gamma(n as f64) - fact.ln()).abs() < 1e-13, "n={n}");
            fact *= n as f64;
        }
        let sqrt_pi = std::f64::consts::PI.sqrt();
        assert!((ln_gamma(0.5) - sqrt_pi.ln()).abs() < 1e-14);
        assert!((ln_gamma(1.5) - (sqrt_pi / 2.0).ln()).abs() < 1e-14);
    }

    // Reference values of erfc: published tables (Abramowitz & Stegun 7.1, to the digits
    // given there) and the values of the C library's erfc printed to 17 digits.
    #[test]
    fn erfc_against_known_values() {
        let known = [
            (0.0, 1.0),
            (0.5, 0.479_500_122_186_953_5),
            (1.0, 0.157_299_207_050_285_13),
            (2.0, 0.004_677_734_981_047_266),
            (3.0, 2.209_049_699_858_544e-5),
            (5.0, 1.537_459_794_428_035e-12),
            (-1.0, 1.842_700_792_949_715),
        ];
        for (z, want) in known {
            assert!(rel(erfc(z), want) < 1e-13, "erfc({z}) = {} want {want}", erfc(z));
        }
    }

    #[test]
    fn chi2_against_critical_values_and_closed_forms() {
        // Tabulated 1-df critical values: P(χ² > 3.841458820694124) = 0.05 and
        // P(χ² > 6.634896601021214) = 0.01, 10.827566170662733 -> 0.001.
        assert!(rel(chi2_sf(3.841_458_820_694_124, 1.0), 0.05) < 1e-12);
        assert!(rel(chi2_sf(6.634_896_601_021_214, 1.0), 0.01) < 1e-12);
        assert!(rel(chi2_sf(10.827_566_170_662_733, 1.0), 0.001) < 1e-12);
        // Even degrees of freedom have closed forms sharing no code with the gamma routines:
        // sf(x; 2) = e^{-x/2}, sf(x; 4) = e^{-x/2}(1 + x/2).
        for x in [0.1, 1.0, 2.5, 7.0, 30.0, 80.0] {
            assert!(rel(chi2_sf(x, 2.0), (-x / 2.0).exp()) < 1e-13, "x={x}");
            assert!(rel(chi2_sf(x, 4.0), (-x / 2.0).exp() * (1.0 + x / 2.0)) < 1e-13, "x={x}");
        }
        // P + Q = 1 in both branches
        for (a, x) in [(0.5, 0.2), (0.5, 4.0), (3.0, 1.0), (3.0, 9.0)] {
            assert!((gamma_p(a, x) + gamma_q(a, x) - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn normal_quantile_inverts_the_cdf() {
        // Φ⁻¹(0.975) = 1.959963984540054 (the 95 % two-sided z of every textbook table).
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-12);
        assert!((normal_quantile(0.5)).abs() < 1e-15);
        for p in [1e-6, 0.01, 0.2, 0.8, 0.995] {
            assert!((normal_cdf(normal_quantile(p)) - p).abs() < 1e-13 * p.max(1e-3), "p={p}");
            assert!((normal_quantile(p) + normal_quantile(1.0 - p)).abs() < 1e-9, "symmetry at {p}");
        }
        assert!(normal_quantile(0.0).is_nan() && normal_quantile(1.0).is_nan());
    }
}
