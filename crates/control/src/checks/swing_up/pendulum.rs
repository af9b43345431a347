//! Pendulum-v1's swing-up checks P-SU1 to P-SU4 (see [`super`]).

use super::{episode, Outcome};
use crate::swing_up::pendulum::{wrapped, EnergyShaping};
use crate::Controller;
use polebench_core::rng::{stream, Stream};
use polebench_plants::checks::Check;
use polebench_plants::pendulum::{angle_normalize, Pendulum, State};
use polebench_plants::Plant;
use std::f64::consts::PI;

/// The target: the angle, wrapped, within 0.1 rad of the upright.
pub const TARGET: f64 = 0.1;

/// The grid of P-SU2: this many points a side over `θ ∈ [−π, π]`, `θ̇ ∈ [−8, 8]`.
pub const GRID: usize = 21;

/// The points P-SU3 takes on the switching region's boundary, and the side of the grid over
/// its bounding box whose inside points it takes too.
pub const BOUNDARY_POINTS: usize = 360;
pub const INSIDE_GRID: usize = 41;

/// Whether `s` is on target.
pub fn on_target(s: &State) -> bool {
    angle_normalize(s[0]).abs() < TARGET
}

/// One episode of `c` from `s0`, with [`on_target`] the target.
pub fn run<C: Controller<State>>(plant: &Pendulum, c: &C, s0: State) -> Outcome {
    episode(plant, c, s0, on_target)
}

/// How many starts P-SU4 draws from the reset distribution, on which stream of seed 31.
pub const STARTS: u32 = 100;
const STREAM: Stream = Stream::Checks(3112);

/// P-SU1 to P-SU4 for `c` on `plant`, with `region` the controller whose switching region and
/// LQR P-SU3 measures.
pub fn checks<C: Controller<State>>(plant: &Pendulum, c: &C, region: &EnergyShaping) -> Vec<Check> {
    vec![from_rest(plant, c), grid(plant, c), region_held(plant, region), nominal_return(plant, c)]
}

/// The starts of P-SU4: [`STARTS`] draws from the plant's reset distribution on a fixed stream.
pub fn reset_starts(plant: &Pendulum) -> Vec<State> {
    let mut rng = stream(31, STREAM);
    let dist = plant.reset_distribution();
    (0..STARTS).map(|_| dist.sample(&mut rng)).collect()
}

/// P-SU4: the mean return from [`reset_starts`], beside the −200 the issue sets as Pendulum-v1's
/// learning threshold (gymnasium gives Pendulum-v1 no `reward_threshold`), and how many starts
/// end on target for good (a measurement).
pub fn nominal_return<C: Controller<State>>(plant: &Pendulum, c: &C) -> Check {
    let outcomes: Vec<Outcome> = reset_starts(plant).into_iter().map(|s| run(plant, c, s)).collect();
    let held = outcomes.iter().filter(|o| o.arrival.is_some()).count();
    let mean = outcomes.iter().map(|o| o.ret).sum::<f64>() / outcomes.len() as f64;
    let what = format!(
        "{} from {STARTS} starts of the reset distribution U([−π, −1], [π, 1]) (polebench stream Checks(3112), seed 31): the mean return (polebench's learning threshold is −200) and the starts on target for good at step 200",
        c.name()
    );
    Check::measurement("P-SU4", &what, format!("{mean:.2}, {held} of {} on target", outcomes.len()), mean)
}

/// P-SU1: from rest at the bottom.
pub fn from_rest<C: Controller<State>>(plant: &Pendulum, c: &C) -> Check {
    let o = run(plant, c, [PI, 0.0]);
    let what = format!(
        "{} from rest at the bottom (θ = π, θ̇ = 0): the step from which |θ| < {TARGET} until step {}, and the episode's return",
        c.name(),
        plant.max_steps()
    );
    let measured = match o.arrival {
        Some(n) => format!("step {n}, return {:.2}", o.ret),
        None => format!("never, return {:.2}", o.ret),
    };
    let check = Check::new("P-SU1", &what, measured, "arrives and stays", o.arrival.is_some());
    match o.arrival {
        Some(n) => check.with_value(f64::from(n)),
        None => check,
    }
}

/// The starts of P-SU2, row by row.
pub fn grid_starts() -> Vec<State> {
    let at = |i: usize, lo: f64, hi: f64| lo + (hi - lo) * i as f64 / (GRID - 1) as f64;
    (0..GRID).flat_map(|j| (0..GRID).map(move |i| [at(i, -PI, PI), at(j, -8.0, 8.0)])).collect()
}

/// P-SU2: the fraction of the grid's starts brought on target for good, and the largest arrival
/// step among them (a measurement).
pub fn grid<C: Controller<State>>(plant: &Pendulum, c: &C) -> Check {
    let outcomes: Vec<Outcome> = grid_starts().into_iter().map(|s| run(plant, c, s)).collect();
    let arrivals: Vec<u32> = outcomes.iter().filter_map(|o| o.arrival).collect();
    let fraction = arrivals.len() as f64 / outcomes.len() as f64;
    let mean_ret = outcomes.iter().map(|o| o.ret).sum::<f64>() / outcomes.len() as f64;
    let what = format!(
        "{} from a {GRID} × {GRID} grid over θ ∈ [−π, π], θ̇ ∈ [−8, 8]: the fraction brought to |θ| < {TARGET} for good, the latest arrival, the mean return",
        c.name()
    );
    let latest = arrivals.iter().max().map_or("none".to_string(), |n| format!("step {n}"));
    let measured = format!(
        "{} of {} ({fraction:.3}), latest {latest}, mean return {mean_ret:.1}",
        arrivals.len(),
        outcomes.len()
    );
    Check::measurement("P-SU2", &what, measured, fraction)
}

/// The starts of P-SU3: [`BOUNDARY_POINTS`] on the ellipse `x̃ᵀ·P·x̃ = c`, and the points of an
/// [`INSIDE_GRID`]-a-side grid over its bounding box that are inside it.
pub fn region_starts(region: &EnergyShaping) -> Vec<State> {
    let p = region.lqr().p;
    let c = region.switch_level();
    // The ellipse's half-widths along θ and θ̇: √(c·(P⁻¹)ᵢᵢ).
    let det = p[0][0] * p[1][1] - p[0][1] * p[1][0];
    let half = [(c * p[1][1] / det).sqrt(), (c * p[0][0] / det).sqrt()];
    let mut out: Vec<State> = (0..BOUNDARY_POINTS)
        .map(|i| {
            let phi = 2.0 * PI * i as f64 / BOUNDARY_POINTS as f64;
            let d = [phi.cos(), phi.sin()];
            let q = d[0] * (p[0][0] * d[0] + p[0][1] * d[1]) + d[1] * (p[1][0] * d[0] + p[1][1] * d[1]);
            let r = (c / q).sqrt();
            [r * d[0], r * d[1]]
        })
        .collect();
    let at = |i: usize, h: f64| -h + 2.0 * h * i as f64 / (INSIDE_GRID - 1) as f64;
    for j in 0..INSIDE_GRID {
        for i in 0..INSIDE_GRID {
            let s = [at(i, half[0]), at(j, half[1])];
            if region.cost_to_go(&s) <= c {
                out.push(s);
            }
        }
    }
    out
}

/// P-SU3: the clipped LQR alone from every start of [`region_starts`]: each must reach
/// `|θ| < 0.1` and stay until step 200.
pub fn region_held(plant: &Pendulum, region: &EnergyShaping) -> Check {
    let lqr = region.lqr().controller(plant);
    let starts = region_starts(region);
    let missed: Vec<State> =
        starts.iter().copied().filter(|&s| run(plant, &lqr, s).arrival.is_none()).collect();
    let what = format!(
        "the switching region x̃ᵀPx̃ ≤ {} is inside the clipped LQR's basin: {} alone from {BOUNDARY_POINTS} boundary points and the inside points of a {INSIDE_GRID}² grid, each reaching |θ| < {TARGET} and staying until step 200",
        region.switch_level(),
        lqr.name()
    );
    let measured = match missed.first() {
        None => format!("{} of {} held", starts.len(), starts.len()),
        Some(s) => {
            format!("{} of {} held; first missed {:?}", starts.len() - missed.len(), starts.len(), wrapped(s))
        }
    };
    Check::new("P-SU3", &what, measured, "every one held", missed.is_empty()).with_value(missed.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::super::Constant;
    use super::*;
    use polebench_plants::Action;

    fn nominal() -> (Pendulum, EnergyShaping) {
        let plant = Pendulum::default();
        let c = EnergyShaping::nominal(&plant).unwrap();
        (plant, c)
    }

    /// The swing-up passes P-SU1 and P-SU3 and brings nearly all of the grid up; its return
    /// from the bottom is what an episode of it earns.
    #[test]
    fn the_swing_up_arrives_from_the_bottom_and_switches_inside_the_basin() {
        let (plant, c) = nominal();
        let all = checks(&plant, &c, &c);
        assert!(all[0].pass, "{:?}", all[0]);
        assert!(all[2].pass, "{:?}", all[2]);
        let o = run(&plant, &c, [PI, 0.0]);
        let arrival = o.arrival.unwrap();
        assert!(arrival > 20 && arrival < 200, "{arrival}");
        assert!(o.ret < 0.0 && o.ret > -16.3 * 200.0, "{}", o.ret);
        let fraction = all[1].value.unwrap();
        assert!(fraction >= 0.95, "{:?}", all[1]);
        // From the reset distribution it does better than the learning threshold.
        assert!(all[3].value.unwrap() > -200.0, "{:?}", all[3]);
    }

    /// Doing nothing leaves the pendulum hanging: P-SU1 fails, and the grid's fraction is only
    /// the starts that happen to be at the upright's doorstep.
    #[test]
    fn a_controller_that_does_nothing_fails() {
        let (plant, c) = nominal();
        let idle = Constant(Action::Force(0.0));
        let all = checks(&plant, &idle, &c);
        assert!(!all[0].pass, "{:?}", all[0]);
        assert!(all[1].value.unwrap() < 0.05, "{:?}", all[1]);
        assert!(all[3].value.unwrap() < -500.0, "{:?}", all[3]);
    }

    /// P-SU3 can fail: a switching level far beyond the measured basin (whose ellipse reaches
    /// angles the 2 N·m torque cannot hold against gravity) is refused.
    #[test]
    fn a_switching_region_beyond_the_basin_fails() {
        let plant = Pendulum::default();
        let wide = EnergyShaping::new(&plant, 2.0, 300.0).unwrap();
        let c = region_held(&plant, &wide);
        assert!(!c.pass && c.value.unwrap() > 0.0, "{c:?}");
    }

    /// The region's starts lie on or inside the ellipse, the boundary ones on it.
    #[test]
    fn the_region_starts_are_the_ellipse_and_its_inside() {
        let (_, c) = nominal();
        let starts = region_starts(&c);
        for s in &starts[..BOUNDARY_POINTS] {
            assert!((c.cost_to_go(s) / c.switch_level() - 1.0).abs() < 1e-12, "{s:?}");
        }
        assert!(starts.iter().all(|s| c.cost_to_go(s) <= c.switch_level() * (1.0 + 1e-12)));
        assert!(starts.len() > BOUNDARY_POINTS + 100);
        assert_eq!(grid_starts().len(), GRID * GRID);
    }

    /// An arrival is for good: a pendulum released near the top with no torque passes through
    /// the target and falls, so it never arrives; one at rest exactly upright arrives at 0.
    #[test]
    fn an_arrival_must_last_to_the_end() {
        let plant = Pendulum::default();
        let idle = Constant(Action::Force(0.0));
        assert_eq!(run(&plant, &idle, [0.05, 0.0]).arrival, None);
        assert_eq!(run(&plant, &idle, [0.0, 0.0]).arrival, Some(0));
        assert_eq!(run(&plant, &idle, [2.0 * PI, 0.0]).arrival, Some(0));
    }
}
