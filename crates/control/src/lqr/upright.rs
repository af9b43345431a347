//! LQR at an equilibrium of any one-input plant of `N` states (the pendulum's, the acrobot's and
//! the double cart-pole's upright): the discrete-time `A`, `B` by central differences of the
//! plant's own step, so the design sees the plant exactly as the episodes run it (integrator,
//! clipping and all), then the same Riccati recursion as the cart-pole's, checked against the
//! structured doubling algorithm as the cart-pole's is, and the closed loop's spectral radius by
//! Gelfand's formula.
//!
//! The cart-pole keeps its analytic linearisation ([`super::linearise`]); the test below designs
//! it both ways, which checks the differences against a closed form.

use super::mat::{self, Mat, Vecn};
use super::{doubling, riccati};
use crate::Controller;
use polebench_core::{Error, Result};
use polebench_plants::{Action, ActionSpace, Axis, Plant};

/// The step of the central differences, a power of two so that `x ± H` and a float32-rounded
/// input `± H` are exact.
pub const H: f64 = 1.0 / (1u64 << 20) as f64;

/// The power of the closed loop whose norm's root estimates its spectral radius: the estimate
/// is ρ·C^(1/m) for a constant C of the matrix, so m = 2³⁰ leaves a relative error near ln C / 10⁹.
const GELFAND_POWER: u32 = 1 << 30;

/// A difference of two angles the short way round, in [−π, π]. A difference already there is
/// returned as it is (a central difference's few ulps must not be rounded against π); one turn
/// or more away is reduced modulo 2π (a pendulum's θ grows by 2π a turn).
pub fn wrapped(d: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if (-PI..=PI).contains(&d) {
        d
    } else if d > PI && d <= 3.0 * PI {
        d - TAU
    } else if (-3.0 * PI..-PI).contains(&d) {
        d + TAU
    } else {
        (d + PI).rem_euclid(TAU) - PI
    }
}

/// Which of the plant's components are angles (its θ and θ₂): the ones whose differences wrap.
pub fn angles<const N: usize, P: Plant<State = [f64; N]>>(plant: &P) -> [bool; N] {
    let mut mask = [false; N];
    for axis in [Axis::Theta, Axis::Theta2] {
        if let Some(i) = plant.component(axis).filter(|&i| i < N) {
            mask[i] = true;
        }
    }
    mask
}

/// `d` wrapped if it is an angle's difference, as it is otherwise.
fn difference(d: f64, angle: bool) -> f64 {
    if angle {
        wrapped(d)
    } else {
        d
    }
}

/// `A = ∂f/∂s`, `B = ∂f/∂u` of the plant's step `f` at state `eq` and input `u0`, by central
/// differences of step `H`.
pub fn linearise<const N: usize, P: Plant<State = [f64; N]>>(
    plant: &P,
    eq: &[f64; N],
    u0: f64,
) -> (Mat<N>, Vecn<N>) {
    let angle = angles(plant);
    let mut a = [[0.0; N]; N];
    for j in 0..N {
        let (mut up, mut down) = (*eq, *eq);
        up[j] += H;
        down[j] -= H;
        let (fu, fd) = (plant.step(&up, u0), plant.step(&down, u0));
        for i in 0..N {
            a[i][j] = difference(fu[i] - fd[i], angle[i]) / (2.0 * H);
        }
    }
    let (fu, fd) = (plant.step(eq, u0 + H), plant.step(eq, u0 - H));
    let b = std::array::from_fn(|i| difference(fu[i] - fd[i], angle[i]) / (2.0 * H));
    (a, b)
}

/// An LQR design at an equilibrium, with what checks it.
#[derive(Clone, Debug, PartialEq)]
pub struct UprightLqr<const N: usize> {
    /// The equilibrium state and input the law regulates to.
    pub eq: [f64; N],
    pub u0: f64,
    /// Which components are angles (their deviations from `eq` wrap).
    pub angles: [bool; N],
    pub a: Mat<N>,
    pub b: Vecn<N>,
    pub q: Vecn<N>,
    pub r: f64,
    /// The recursion's solution and gain (`u = u0 − K·(s − eq)`).
    pub p: Mat<N>,
    pub k: Vecn<N>,
    pub sweeps: u32,
    /// `max|P_recursion − P_doubling| / max|P|`: the second method's agreement.
    pub doubling_rel_diff: f64,
    /// The closed loop `A − B·K`'s spectral radius, `‖(A − BK)^m‖^(1/m)` at m = 2³⁰.
    pub rho: f64,
}

/// Design the LQR of `plant` at `eq` (input `u0`) with `Q = diag(q)` and `R = r`; refused when the
/// recursion does not converge, the doubling disagrees beyond 1e-8, or the loop does not contract.
pub fn design<const N: usize, P: Plant<State = [f64; N]>>(
    plant: &P,
    eq: [f64; N],
    u0: f64,
    q: Vecn<N>,
    r: f64,
) -> Result<UprightLqr<N>> {
    let (a, b) = linearise(plant, &eq, u0);
    let qm = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { q[i] } else { 0.0 }));
    let res = riccati::iterate(&a, &b, &qm, r, &riccati::RiccatiOptions::default());
    let numerical =
        |why: String| Error::Numerical(format!("the LQR of {} at its upright: {why}", plant.describe()));
    if !res.converged {
        return Err(numerical(format!("the Riccati recursion did not converge in {} sweeps", res.sweeps)));
    }
    let k = riccati::gain(&a, &b, r, &res.p);
    let second = doubling::solve(&a, &b, &qm, r);
    let doubling_rel_diff = mat::max_abs_diff(&res.p, &second.p) / mat::max_abs(&res.p);
    if !(second.converged && doubling_rel_diff <= 1e-8) {
        return Err(numerical(format!(
            "the doubling algorithm disagrees by {doubling_rel_diff:.3e} relative"
        )));
    }
    let rho = spectral_radius(&mat::sub(&a, &mat::outer(&b, &k)));
    if rho.is_nan() || rho >= 1.0 {
        return Err(numerical(format!("the closed loop does not contract (ρ = {rho:.10})")));
    }
    Ok(UprightLqr {
        eq,
        u0,
        angles: angles(plant),
        a,
        b,
        q,
        r,
        p: res.p,
        k,
        sweeps: res.sweeps,
        doubling_rel_diff,
        rho,
    })
}

/// `‖Mᵐ‖^(1/m)` at m = [`GELFAND_POWER`], by repeated squaring with the norm divided out at each
/// squaring so that nothing overflows (the scale is kept as a logarithm).
pub fn spectral_radius<const N: usize>(m: &Mat<N>) -> f64 {
    let mut p = *m;
    let mut log_scale = 0.0;
    let mut power = 1u32;
    while power < GELFAND_POWER {
        let norm = mat::max_abs(&p);
        if norm == 0.0 {
            return 0.0;
        }
        p = mat::scale(&p, 1.0 / norm);
        log_scale = 2.0 * (log_scale + norm.ln());
        p = mat::mul(&p, &p);
        power *= 2;
    }
    ((log_scale + mat::max_abs(&p).ln()) / f64::from(power)).exp()
}

impl<const N: usize> UprightLqr<N> {
    /// The deviation `s − eq`, angles the short way round.
    pub fn deviation(&self, s: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| difference(s[i] - self.eq[i], self.angles[i]))
    }

    /// `dᵀ P d` at `s`, `d` its [`UprightLqr::deviation`]: the LQR's cost-to-go.
    pub fn cost_to_go(&self, s: &[f64; N]) -> f64 {
        let d = self.deviation(s);
        let mut c = 0.0;
        for i in 0..N {
            for j in 0..N {
                c += d[i] * self.p[i][j] * d[j];
            }
        }
        c
    }

    /// The input `u0 − K·(s − eq)` at state `s`, with wrapped angle differences.
    pub fn input(&self, s: &[f64; N]) -> f64 {
        let mut u = self.u0;
        for (k, d) in self.k.iter().zip(self.deviation(s)) {
            u -= k * d;
        }
        u
    }

    /// The law as a controller on a plant with `space`: the input clipped to a box, or for
    /// discrete actions the action whose input is nearest (pushes of the plant's own actuator).
    pub fn controller<P: Plant<State = [f64; N]>>(&self, plant: &P) -> UprightController<N, P> {
        UprightController { lqr: self.clone(), plant: plant.clone() }
    }
}

/// [`UprightLqr`] acting on one plant's action space.
#[derive(Clone, Debug)]
pub struct UprightController<const N: usize, P> {
    pub lqr: UprightLqr<N>,
    pub plant: P,
}

impl<const N: usize, P: Plant<State = [f64; N]>> Controller<[f64; N]> for UprightController<N, P> {
    fn name(&self) -> String {
        match self.plant.action_space() {
            ActionSpace::Discrete(_) => "LQR (nearest action)".into(),
            ActionSpace::Box { .. } => "LQR (clipped)".into(),
        }
    }
    fn act(&self, s: &[f64; N]) -> Action {
        let u = self.lqr.input(s);
        match self.plant.action_space() {
            ActionSpace::Box { low, high } => Action::Force(u.clamp(low, high)),
            ActionSpace::Discrete(n) => {
                let gap = |a: u8| (self.plant.input(Action::Discrete(a)) - u).abs();
                Action::Discrete((0..n).min_by(|&x, &y| gap(x).total_cmp(&gap(y))).unwrap_or(0))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_plants::cartpole::{CartPole, Params};

    #[test]
    fn the_cart_poles_differences_agree_with_its_closed_form() {
        let plant = CartPole::default();
        let w = super::super::Weights::identity();
        let analytic = super::super::design(&Params::default(), &w);
        let numeric = design(&plant, [0.0; 4], 0.0, w.q, w.r).unwrap();
        let (a, b) = super::super::linearise::discrete(&Params::default());
        assert!(
            mat::max_abs_diff(&numeric.a, &a) < 1e-9,
            "A differs by {}",
            mat::max_abs_diff(&numeric.a, &a)
        );
        assert!(mat::max_abs_vec(&mat::sub_vec(&numeric.b, &b)) < 1e-9);
        let gap = mat::max_abs_vec(&mat::sub_vec(&numeric.k, &analytic.k)) / mat::max_abs_vec(&analytic.k);
        assert!(gap < 1e-6, "K differs by {gap:e} relative");
        assert!((numeric.rho - analytic.rho).abs() < 1e-6, "ρ {} against {}", numeric.rho, analytic.rho);
        assert!(numeric.doubling_rel_diff < 1e-10);
    }

    #[test]
    fn gelfands_radius_matches_a_known_spectrum() {
        // Upper triangular: the eigenvalues are the diagonal, ρ = 0.9, whatever the coupling.
        let m = [[0.9, 5.0, 0.0], [0.0, -0.5, 3.0], [0.0, 0.0, 0.2]];
        assert!((spectral_radius(&m) - 0.9).abs() < 1e-7, "{}", spectral_radius(&m));
        assert_eq!(spectral_radius(&[[0.0; 2]; 2]), 0.0);
    }

    #[test]
    fn a_wrapped_difference_is_the_short_way_round() {
        assert!((wrapped(2.0 * std::f64::consts::PI - 1e-6) + 1e-6).abs() < 1e-12);
        assert_eq!(wrapped(0.25), 0.25);
        // Several turns away: a pendulum that has spun three times.
        let pi = std::f64::consts::PI;
        assert!(
            (wrapped(6.0 * pi + 0.05) - 0.05).abs() < 1e-12
                && (wrapped(-8.0 * pi - 0.05) + 0.05).abs() < 1e-12
        );
        // A speed is not an angle: its deviation is never wrapped.
        let plant = polebench_plants::pendulum::Pendulum::default();
        assert_eq!(angles(&plant), [true, false]);
        let lqr = design(&plant, [0.0; 2], 0.0, [1.0; 2], 1.0).unwrap();
        assert_eq!(lqr.deviation(&[6.0 * pi, 4.0]), [0.0, 4.0]);
    }

    #[test]
    fn the_discrete_law_takes_the_nearest_action() {
        let plant = CartPole::default();
        let lqr = design(&plant, [0.0; 4], 0.0, [1.0; 4], 1.0).unwrap();
        let c = lqr.controller(&plant);
        // A pole leaning toward +θ needs a push toward +x: action 1.
        assert_eq!(c.act(&[0.0, 0.0, 0.05, 0.0]), Action::Discrete(1));
        assert_eq!(c.act(&[0.0, 0.0, -0.05, 0.0]), Action::Discrete(0));
    }
}
