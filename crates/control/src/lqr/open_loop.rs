//! The uncontrolled plant about upright: its one unstable mode against the closed form. The
//! linearised pole equation with F = 0 is θ̈ = (g/D)·θ, so the free cart-pole diverges at
//! √(g/D) s⁻¹ (the write-up: 3.9719), the positive eigenvalue of the continuous linearisation
//! `Ac` (the others are −√(g/D) and a double 0 for the cart). One explicit-Euler step
//! `Ad = I + τ·Ac` has the eigenvalue 1 + τ·√(g/D), i.e. the per-step growth whose continuous
//! rate is ln(1 + τ√(g/D))/τ, slower than √(g/D) by the discretisation. Both eigenvalues are
//! computed here by [`super::eigen`] (numerically, from the matrices), not from the formula.

use super::{eigen, linearise};
use polebench_plants::cartpole::Params;

/// The write-up's figure for √(g/D).
pub const WRITE_UP_RATE: f64 = 3.9719;

/// The free cart-pole's divergence rate, closed form against the two linearisations.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OpenLoop {
    /// √(g/D) from the parameters.
    #[serde(with = "polebench_core::io::float")]
    pub closed_form: f64,
    /// The largest real part among the eigenvalues of `Ac`, and its difference from the closed form.
    #[serde(with = "polebench_core::io::float")]
    pub continuous_eigenvalue: f64,
    #[serde(with = "polebench_core::io::float")]
    pub continuous_diff: f64,
    /// The largest-modulus eigenvalue of `Ad` (per step), `(λ − 1)/τ` and its difference from
    /// the closed form, and the continuous rate `ln λ / τ` the step actually grows at.
    #[serde(with = "polebench_core::io::float")]
    pub discrete_eigenvalue: f64,
    #[serde(with = "polebench_core::io::float")]
    pub discrete_rate: f64,
    #[serde(with = "polebench_core::io::float")]
    pub discrete_diff: f64,
    #[serde(with = "polebench_core::io::float")]
    pub discrete_log_rate: f64,
}

/// Measure the open loop of `p`.
pub fn open_loop(p: &Params) -> OpenLoop {
    let closed_form = (p.gravity / linearise::effective_length(p)).sqrt();
    let (ac, _) = linearise::continuous(p);
    let (ad, _) = linearise::discrete(p);
    let continuous_eigenvalue =
        eigen::eigenvalues(&ac).iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let discrete_eigenvalue = eigen::eigenvalues(&ad)[0].re;
    let discrete_rate = (discrete_eigenvalue - 1.0) / p.tau;
    OpenLoop {
        closed_form,
        continuous_eigenvalue,
        continuous_diff: continuous_eigenvalue - closed_form,
        discrete_eigenvalue,
        discrete_rate,
        discrete_diff: discrete_rate - closed_form,
        discrete_log_rate: discrete_eigenvalue.ln() / p.tau,
    }
}

impl OpenLoop {
    /// One line for the design table.
    pub fn describe(&self) -> String {
        format!(
            "√(g/D) = {:.6} s⁻¹ (write-up {WRITE_UP_RATE}, difference {:+.1e}); largest eigenvalue of Ac {:.6} \
             (closed form − eigenvalue {:+.1e}); of Ad = I + τAc {:.8} per step, (λ − 1)/τ = {:.6} \
             (difference {:+.1e}), growth ln λ/τ = {:.6} s⁻¹",
            self.closed_form,
            self.closed_form - WRITE_UP_RATE,
            self.continuous_eigenvalue,
            -self.continuous_diff + 0.0,
            self.discrete_eigenvalue,
            self.discrete_rate,
            -self.discrete_diff + 0.0,
            self.discrete_log_rate
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the closed form worked by hand from CartPole-v1's constants: D = 0.5·(4/3 −
    /// 0.1/1.1) = 0.621212…, g/D = 15.7756…; the eigenvalues of the simple roots to 1e-9.
    #[test]
    fn divergence_rate_is_the_eigenvalue_of_the_linearisation() {
        let o = open_loop(&Params::default());
        let d = 0.5 * (4.0 / 3.0 - 0.1 / 1.1);
        let rate = (9.8f64 / d).sqrt();
        assert!((o.closed_form - rate).abs() < 1e-14, "{o:?}");
        assert!((o.closed_form - WRITE_UP_RATE).abs() < 5e-5, "the write-up's 4 decimals: {o:?}");
        assert!(o.continuous_diff.abs() < 1e-9 && o.discrete_diff.abs() < 1e-9, "{o:?}");
        assert!((o.discrete_eigenvalue - (1.0 + 0.02 * rate)).abs() < 1e-11, "{o:?}");
        assert!(o.discrete_log_rate < o.closed_form && o.discrete_log_rate > 0.95 * o.closed_form);
        assert!(o.describe().contains("3.971"), "{}", o.describe());
    }
}
