//! The LQR at each further plant's upright ([`crate::lqr::upright`]): the recursion against the
//! doubling algorithm, the closed loop's spectral radius, and the law holding the plant from a
//! small push for a whole episode.

use crate::lqr::upright::{self, UprightLqr};
use crate::Controller;
use polebench_plants::checks::Check;
use polebench_plants::Plant;

/// Whether the law is expected to hold the upright on the plant's own actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Hold {
    /// Holding it is a check that must pass.
    Expected,
    /// The actuator is known to be too coarse (Acrobot-v1's three torques at 5 Hz): how long it
    /// holds is reported as a measurement, with this reason.
    Measured(&'static str),
}

/// The checks of one plant's LQR design, their ids prefixed with `prefix`: the design, or the
/// reason it failed as one failed check.
pub fn checks<const N: usize, P: Plant<State = [f64; N]>>(
    prefix: &str,
    plant: &P,
    eq: [f64; N],
    q: [f64; N],
    push: [f64; N],
    hold: Hold,
) -> Vec<Check> {
    let lqr = match upright::design(plant, eq, 0.0, q, 1.0) {
        Ok(l) => l,
        Err(e) => {
            return vec![Check::new(
                &format!("{prefix}1"),
                "LQR at the upright",
                e.to_string(),
                "a design",
                false,
            )]
        }
    };
    vec![
        Check::at_most(
            &format!("{prefix}1"),
            "LQR at the upright, Q = I, R = 1: Riccati recursion vs structured doubling, max|ΔP| / max|P|",
            lqr.doubling_rel_diff,
            1e-8,
        ),
        Check::new(
            &format!("{prefix}2"),
            "closed loop A − BK (A, B by central differences of the plant's step): spectral radius ρ (Gelfand, ‖(A − BK)^m‖^(1/m), m = 2³⁰)",
            format!("{:.6}", lqr.rho),
            "< 1",
            lqr.rho < 1.0,
        )
        .with_value(lqr.rho),
        holds(prefix, plant, &lqr, push, hold),
    ]
}

/// The law from the upright plus `push` for the plant's episode length, stepped by the plant
/// itself (an episode would end at Acrobot-v1's goal, which the upright satisfies): every state
/// must stay finite and within 1 of the upright in every component (angles compared the short way
/// round), and the last within 1e-3.
fn holds<const N: usize, P: Plant<State = [f64; N]>>(
    prefix: &str,
    plant: &P,
    lqr: &UprightLqr<N>,
    push: [f64; N],
    hold: Hold,
) -> Check {
    let c = lqr.controller(plant);
    // `f64::max` would drop a NaN component; the largest deviation of a broken state is NaN.
    let off = |s: &[f64; N]| {
        let d = lqr.deviation(s).into_iter().map(f64::abs);
        d.fold(0.0, |m: f64, v| if v.is_nan() || m.is_nan() { f64::NAN } else { m.max(v) })
    };
    let mut s: [f64; N] = std::array::from_fn(|i| lqr.eq[i] + push[i]);
    let mut steps = 0;
    while steps < plant.max_steps() {
        s = plant.step(&s, plant.input(c.act(&s)));
        let d = off(&s);
        if d.is_nan() || d > 1.0 {
            break;
        }
        steps += 1;
    }
    let last = off(&s);
    let id = format!("{prefix}3");
    let what = format!(
        "{} from the upright pushed by {push:?}: steps within 1 of the upright, then the last largest |s − s*|",
        c.name()
    );
    let measured = format!("{steps} steps, {last:.2e}");
    match hold {
        Hold::Expected => Check::new(
            &id,
            &what,
            measured,
            &format!("{} steps, ≤ 1e-3", plant.max_steps()),
            steps == plant.max_steps() && last <= 1e-3,
        )
        .with_value(last),
        Hold::Measured(why) => {
            Check::measurement(&id, &format!("{what} ({why})"), measured, f64::from(steps))
        }
    }
}
