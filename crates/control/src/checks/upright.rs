//! The LQR at each further plant's upright ([`crate::lqr::upright`]): the recursion against the
//! doubling algorithm, the closed loop's spectral radius, and the law holding the plant from a
//! small push for a whole episode.

use crate::lqr::upright::{self, UprightLqr};
use crate::Controller;
use polebench_plants::checks::Check;
use polebench_plants::{Env, Plant};

/// The checks of one plant's LQR design, their ids prefixed with `prefix`: the design, or the
/// reason it failed as one failed check.
pub fn checks<const N: usize, P: Plant<State = [f64; N]>>(
    prefix: &str,
    plant: &P,
    eq: [f64; N],
    q: [f64; N],
    push: [f64; N],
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
        holds(prefix, plant, &lqr, push),
    ]
}

/// The law from the upright plus `push` for a whole episode: it must not end early, and must end
/// within 1e-3 of the upright in every component.
fn holds<const N: usize, P: Plant<State = [f64; N]>>(
    prefix: &str,
    plant: &P,
    lqr: &UprightLqr<N>,
    push: [f64; N],
) -> Check {
    let c = lqr.controller(plant);
    let mut env =
        Env::of(plant.clone(), polebench_core::rng::stream(0, polebench_core::rng::Stream::Checks(310)));
    let start: [f64; N] = std::array::from_fn(|i| lqr.eq[i] + push[i]);
    env.reset_to(start);
    let mut steps = 0;
    let mut last = start;
    while let Ok(st) = env.step_action(c.act(&env.state())) {
        steps += 1;
        last = st.obs;
        if st.episode_over() {
            break;
        }
    }
    let off = (0..N).map(|i| (last[i] - lqr.eq[i]).abs()).fold(0.0, f64::max);
    let full = steps == plant.max_steps();
    Check::new(
        &format!("{prefix}3"),
        &format!("{} from the upright pushed by {push:?}: steps held, then the largest |s − s*|", c.name()),
        format!("{steps} steps, {off:.2e}"),
        &format!("{} steps, ≤ 1e-3", plant.max_steps()),
        full && off <= 1e-3,
    )
    .with_value(off)
}
