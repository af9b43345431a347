//! Eigenvalues of a 4×4 real matrix, by hand: the characteristic polynomial from the
//! Faddeev–LeVerrier recursion, its four roots by the Aberth–Ehrlich simultaneous iteration in
//! complex arithmetic, each polished by Newton steps. Plenty for a 4×4 closed loop whose
//! spectral radius is reported to six digits; a repeated root (the uncontrolled cart of the
//! pole-only weighting) is found to about √ε, which is why ρ there is printed as 1.0000.

// Index loops are kept on purpose: they read like the subscripts of the elimination.
#![allow(clippy::needless_range_loop)]

use super::mat::{self, Mat4};

/// A complex number, just enough of one for polynomial roots.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Complex {
    pub re: f64,
    pub im: f64,
}

impl Complex {
    pub const fn new(re: f64, im: f64) -> Self {
        Complex { re, im }
    }
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Complex) -> Complex {
        Complex::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    fn div(self, o: Complex) -> Complex {
        let d = o.re * o.re + o.im * o.im;
        Complex::new((self.re * o.re + self.im * o.im) / d, (self.im * o.re - self.re * o.im) / d)
    }
    fn recip(self) -> Complex {
        Complex::new(1.0, 0.0).div(self)
    }
}

/// Coefficients `[c0, c1, c2, c3]` of `det(λI − A) = λ⁴ + c3·λ³ + c2·λ² + c1·λ + c0`.
pub fn char_poly(a: &Mat4) -> [f64; 4] {
    // Faddeev–LeVerrier: M₁ = I, c_{n−k} = −tr(A·M_k)/k, M_{k+1} = A·M_k + c_{n−k}·I.
    let mut c = [0.0; 4];
    let mut m = mat::identity();
    for k in 1..=4 {
        let am = mat::mul(a, &m);
        let ck = -mat::trace(&am) / k as f64;
        c[4 - k] = ck;
        m = mat::add(&am, &mat::scale(&mat::identity(), ck));
    }
    c
}

/// `p(z)` and `p'(z)` for the monic quartic with coefficients `c`.
fn eval(c: &[f64; 4], z: Complex) -> (Complex, Complex) {
    let mut p = Complex::new(1.0, 0.0);
    let mut dp = Complex::new(0.0, 0.0);
    for &ci in c.iter().rev() {
        dp = dp.mul(z).add(p);
        p = p.mul(z).add(Complex::new(ci, 0.0));
    }
    (p, dp)
}

/// `tr((A − λI)⁻¹)` by complex Gaussian elimination with partial pivoting; `None` when
/// `A − λI` is numerically singular (λ already an eigenvalue to working precision).
fn resolvent_trace(a: &Mat4, lambda: Complex) -> Option<Complex> {
    let zero = Complex::new(0.0, 0.0);
    let mut m: [[Complex; 4]; 4] = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let v = Complex::new(a[i][j], 0.0);
            if i == j {
                v.sub(lambda)
            } else {
                v
            }
        })
    });
    let mut x: [[Complex; 4]; 4] =
        std::array::from_fn(|i| std::array::from_fn(|j| if i == j { Complex::new(1.0, 0.0) } else { zero }));
    for col in 0..4 {
        let piv = (col..4).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[piv][col].abs() == 0.0 {
            return None;
        }
        m.swap(col, piv);
        x.swap(col, piv);
        for row in (col + 1)..4 {
            let f = m[row][col].div(m[col][col]);
            for k in col..4 {
                m[row][k] = m[row][k].sub(f.mul(m[col][k]));
            }
            for k in 0..4 {
                x[row][k] = x[row][k].sub(f.mul(x[col][k]));
            }
        }
    }
    let mut tr = zero;
    // Back substitution, column by column; only the diagonal of the inverse is summed.
    for k in 0..4 {
        let mut sol = [zero; 4];
        for row in (0..4).rev() {
            let mut s = x[row][k];
            for j in (row + 1)..4 {
                s = s.sub(m[row][j].mul(sol[j]));
            }
            sol[row] = s.div(m[row][row]);
        }
        tr = tr.add(sol[k]);
    }
    Some(tr)
}

/// The four eigenvalues of `a`, sorted by decreasing modulus (then by imaginary part).
pub fn eigenvalues(a: &Mat4) -> [Complex; 4] {
    let c = char_poly(a);
    // Start on a circle of the Cauchy bound's radius, at angles that break conjugate symmetry.
    let radius = 1.0 + c.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut z: [Complex; 4] = std::array::from_fn(|i| {
        let ang = 0.4 + std::f64::consts::TAU * i as f64 / 4.0;
        Complex::new(radius * ang.cos(), radius * ang.sin())
    });
    for _ in 0..500 {
        let mut moved = 0.0_f64;
        for i in 0..4 {
            let (p, dp) = eval(&c, z[i]);
            if p.abs() == 0.0 {
                continue;
            }
            let ratio = p.div(dp);
            let mut repulsion = Complex::new(0.0, 0.0);
            for (j, zj) in z.iter().enumerate() {
                if j != i {
                    repulsion = repulsion.add(z[i].sub(*zj).recip());
                }
            }
            let denom = Complex::new(1.0, 0.0).sub(ratio.mul(repulsion));
            let step = ratio.div(denom);
            if step.re.is_finite() && step.im.is_finite() {
                z[i] = z[i].sub(step);
                moved = moved.max(step.abs() / z[i].abs().max(1e-300));
            }
        }
        if moved < 1e-16 {
            break;
        }
    }
    // Polish on the matrix itself rather than on the rounded polynomial coefficients: Newton on
    // f(λ) = det(A − λI), whose step is λ ← λ + 1/tr((A − λI)⁻¹). The clustered pair near 0.98
    // is only good to ~1e-12 from the coefficients; this brings it to rounding level.
    for zi in z.iter_mut() {
        for _ in 0..4 {
            let Some(t) = resolvent_trace(a, *zi) else { break };
            let step = t.recip();
            if !(step.re.is_finite() && step.im.is_finite()) || step.abs() > 1e-6 * zi.abs().max(1.0) {
                break;
            }
            *zi = zi.add(step);
            if step.abs() <= 1e-16 * zi.abs().max(1.0) {
                break;
            }
        }
    }
    // Real-input roots come in conjugate pairs; snap rounding-level imaginary parts to zero.
    for zi in z.iter_mut() {
        if zi.im.abs() <= 1e-12 * zi.abs().max(1.0) {
            zi.im = 0.0;
        }
    }
    z.sort_by(|a, b| b.abs().total_cmp(&a.abs()).then(b.im.total_cmp(&a.im)));
    z
}

/// The spectral radius: the largest eigenvalue modulus.
pub fn spectral_radius(a: &Mat4) -> f64 {
    eigenvalues(a)[0].abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_a_known_matrix() {
        // Block diagonal: a rotation-scaling block with eigenvalues 0.9 ± 0.1i, and 0.5, −0.2.
        let a = [[0.9, -0.1, 0.0, 0.0], [0.1, 0.9, 0.0, 0.0], [0.0, 0.0, 0.5, 0.0], [0.0, 0.0, 0.3, -0.2]];
        let e = eigenvalues(&a);
        let want = [
            Complex::new(0.9, 0.1),
            Complex::new(0.9, -0.1),
            Complex::new(0.5, 0.0),
            Complex::new(-0.2, 0.0),
        ];
        for (g, w) in e.iter().zip(&want) {
            assert!(g.sub(*w).abs() < 1e-13, "{g:?} vs {w:?}");
        }
        // A double root (Jordan block at 1) still comes out at 1 to about √ε.
        let j = [[1.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.3, 0.0], [0.0, 0.0, 0.0, 0.1]];
        assert!((spectral_radius(&j) - 1.0).abs() < 1e-7);
    }
}
