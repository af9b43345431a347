//! How large a disturbance a controller recovers from — the measurement that tells controllers
//! apart once nominal return has saturated at 500.
//!
//! Everything here takes any [`Controller`] (LQR laws and trained policies alike, as `&dyn
//! Controller` or a concrete type) of any [`Plant`] (the cart-pole, on either integrator, is
//! the one measured today), and runs on the real nonlinear plant with its own termination test:
//!
//! - [`episode`]: one episode from an exact initial state, with its outcome.
//! - [`bisect`]: the critical value along one [`Axis`] (θ̇₀, ẋ₀ or θ₀ of the cart-pole) perturbed
//!   from the exact origin; survive = no termination within `max_steps`. The survive set is *not monotone* near
//!   the edge, so a bisection's answer depends on its bracket: report the bracket with it.
//! - [`grid_scan`]: the same axis on a fine grid, reporting the smallest failing value and how
//!   many times the outcome flips between survive and fail.
//! - [`widened_sweep`]: `n` initial states with widened velocities, the *same* states for every
//!   controller (common random numbers from [`widened_states`]), and the failure count (the
//!   cart-pole's).
//! - [`nominal_return`]: return over the plant's own reset distribution.
//!
//! Scans run episodes in parallel with rayon and collect in index order, so every figure is
//! identical whatever the thread count.

pub mod batch;
pub mod lockstep;
pub mod schedule;
pub mod search;

pub use batch::{EpisodeSpec, Runner};
pub use polebench_plants::Axis;
pub use search::{Found, Knob, Search, Verdict};

use polebench_control::Controller;
use polebench_core::rng::{stream, Stream};
use polebench_plants::cartpole::{CartPole, InitDist, State};
use polebench_plants::{start, GoalTracker, Plant};
use serde::{Deserialize, Serialize};

/// What happened in one episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EpisodeOutcome {
    /// The episode met its plant's goal ([`polebench_plants::Goal`]): for the cart-pole, no
    /// termination within `max_steps`.
    pub survived: bool,
    /// Steps taken (the terminal step included).
    pub steps: u32,
    /// Largest `|θ|` seen, the initial state included.
    pub peak_abs_theta: f64,
    /// Largest `|x|` seen, the initial state included.
    pub max_abs_x: f64,
    /// The plant's return (CartPole-v1's: 1 per step, the terminal step included).
    #[serde(rename = "return")]
    pub ret: f64,
    /// For a goal that is reached (a swing-up's), the step it was reached on
    /// ([`polebench_plants::GoalTracker::arrived`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reached: Option<u32>,
}

/// Run one episode of `controller` on the nonlinear plant from exactly `s0`.
pub fn episode<P: Plant, C: Controller<P::State> + ?Sized>(
    controller: &C,
    plant: &P,
    s0: P::State,
    max_steps: u32,
) -> EpisodeOutcome {
    let mut s = s0;
    let [mut peak_abs_theta, mut max_abs_x] = plant.peaks(&s);
    let (mut goal, mut ret) = (GoalTracker::default(), 0.0);
    let mut steps = max_steps;
    let mut terminated = false;
    for t in 1..=max_steps {
        let input = plant.input(controller.act(&s));
        let next = plant.step(&s, input);
        // Env's test, applied after the step, exactly as the reference applies it.
        terminated = plant.terminated(&next);
        ret += plant.reward(&s, &next, input, terminated);
        s = next;
        let [angle, position] = plant.peaks(&s);
        peak_abs_theta = peak_abs_theta.max(angle);
        max_abs_x = max_abs_x.max(position);
        if goal.after_step(plant, &s, t, terminated) {
            steps = t;
            break;
        }
    }
    let survived = goal.succeeded(plant.goal(), terminated);
    EpisodeOutcome { survived, steps, peak_abs_theta, max_abs_x, ret, reached: goal.arrived() }
}

/// The bracket and iteration count the study bisects with.
pub const STUDY_BRACKET: (f64, f64) = (0.0, 4.0);
pub const STUDY_ITERATIONS: u32 = 60;

/// A bisection for the critical disturbance along one axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bisection {
    pub axis: Axis,
    #[serde(with = "polebench_core::io::float")]
    pub bracket: (f64, f64),
    pub iterations: u32,
    /// The largest value found to survive (the lower end of the final interval); `None` when
    /// the bracket was not valid (its low end fails or its high end survives).
    #[serde(with = "polebench_core::io::float")]
    pub critical: Option<f64>,
    /// The final interval `[survives, fails]`.
    #[serde(with = "polebench_core::io::float")]
    pub lo: f64,
    #[serde(with = "polebench_core::io::float")]
    pub hi: f64,
}

/// Bisect along `axis` inside `bracket` for `iterations` halvings; survive = no termination in
/// `max_steps` steps. A plant without that axis gives an invalid bracket.
pub fn bisect<P: Plant, C: Controller<P::State> + ?Sized>(
    controller: &C,
    plant: &P,
    axis: Axis,
    bracket: (f64, f64),
    iterations: u32,
    max_steps: u32,
) -> Bisection {
    let survives =
        |v: f64| start(plant, axis, v).is_some_and(|s0| episode(controller, plant, s0, max_steps).survived);
    bisect_with(axis, bracket, iterations, survives)
}

/// The bisection itself, on any survive test along `axis` (a greedy episode for [`bisect`]; a
/// survival-probability estimate for a stochastic policy in `compare`), so that every critical
/// value in the crate comes from this one loop ([`bisect_side_by_side`]'s, one axis at a time).
pub fn bisect_with(
    axis: Axis,
    bracket: (f64, f64),
    iterations: u32,
    survives: impl Fn(f64) -> bool,
) -> Bisection {
    let one = bisect_side_by_side(&[(axis, bracket)], iterations, |tests| {
        tests.iter().map(|&(_, v)| survives(v)).collect()
    });
    one[0]
}

/// Several bisections advanced together, one halving per round: `survive_all` gets each round's
/// tests at once (both ends of every bracket first, then the midpoint of every valid bisection),
/// as `(axis, value)` in search order, and answers them in the same order — so one batch of
/// episodes can serve every axis. A bracket is valid when its low end survives and its high end
/// fails; then `mid = 0.5·(lo + hi)` keeps the half whose end survives, `iterations` times.
pub fn bisect_side_by_side(
    searches: &[(Axis, (f64, f64))],
    iterations: u32,
    mut survive_all: impl FnMut(&[(Axis, f64)]) -> Vec<bool>,
) -> Vec<Bisection> {
    let ends: Vec<(Axis, f64)> = searches.iter().flat_map(|&(a, (lo, hi))| [(a, lo), (a, hi)]).collect();
    let ok = survive_all(&ends);
    let mut open: Vec<Option<(f64, f64)>> =
        searches.iter().enumerate().map(|(i, &(_, b))| (ok[2 * i] && !ok[2 * i + 1]).then_some(b)).collect();
    for _ in 0..iterations {
        let live: Vec<(usize, (Axis, f64))> = open
            .iter()
            .enumerate()
            .filter_map(|(i, o)| o.map(|(lo, hi)| (i, (searches[i].0, 0.5 * (lo + hi)))))
            .collect();
        if live.is_empty() {
            break;
        }
        let mids: Vec<(Axis, f64)> = live.iter().map(|l| l.1).collect();
        for (&(i, (_, mid)), ok) in live.iter().zip(survive_all(&mids)) {
            if let Some((lo, hi)) = &mut open[i] {
                *(if ok { lo } else { hi }) = mid;
            }
        }
    }
    searches
        .iter()
        .zip(open)
        .map(|(&(axis, bracket), o)| match o {
            Some((lo, hi)) => Bisection { axis, bracket, iterations, critical: Some(lo), lo, hi },
            None => Bisection { axis, bracket, iterations: 0, critical: None, lo: bracket.0, hi: bracket.1 },
        })
        .collect()
}

/// The study's bisection: bracket [0, 4], 60 iterations, the plant's episode length.
pub fn bisect_study<P: Plant, C: Controller<P::State> + ?Sized>(
    controller: &C,
    plant: &P,
    axis: Axis,
) -> Bisection {
    bisect(controller, plant, axis, STUDY_BRACKET, STUDY_ITERATIONS, plant.max_steps())
}

/// A fine grid along one axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridScan {
    pub axis: Axis,
    #[serde(with = "polebench_core::io::float")]
    pub from: f64,
    #[serde(with = "polebench_core::io::float")]
    pub to: f64,
    /// Grid points, `from` and `to` included.
    pub points: u32,
    #[serde(with = "polebench_core::io::float")]
    pub spacing: f64,
    /// The smallest grid value whose episode terminates.
    #[serde(with = "polebench_core::io::float")]
    pub smallest_failing: Option<f64>,
    /// The largest grid value whose episode survives.
    #[serde(with = "polebench_core::io::float")]
    pub largest_surviving: Option<f64>,
    /// Adjacent grid points with different outcomes.
    pub flips: u32,
    /// Where flipping starts and ends: the grid values either side of the first and last flip.
    #[serde(with = "polebench_core::io::float")]
    pub flip_range: Option<(f64, f64)>,
}

/// The outcome at each of `points` evenly spaced values from `from` to `to` (inclusive); a
/// plant without `axis` gives no outcomes.
pub fn grid_outcomes<P: Plant, C: Controller<P::State> + ?Sized>(
    controller: &C,
    plant: &P,
    axis: Axis,
    (from, to): (f64, f64),
    points: u32,
    max_steps: u32,
) -> Vec<(f64, bool)> {
    let n = points.max(2);
    let vals: Vec<f64> = (0..n).map(|i| from + (to - from) * (i as f64 / (n - 1) as f64)).collect();
    let Some(specs) =
        vals.iter().map(|&v| start(plant, axis, v).map(EpisodeSpec::nominal)).collect::<Option<Vec<_>>>()
    else {
        return Vec::new();
    };
    let out = Runner::on(plant.clone(), max_steps).run_or_single(controller, &specs);
    vals.into_iter().zip(out).map(|(v, o)| (v, o.survived)).collect()
}

/// Scan `axis` on a grid and summarise where it fails and how often the outcome flips.
pub fn grid_scan<P: Plant, C: Controller<P::State> + ?Sized>(
    controller: &C,
    plant: &P,
    axis: Axis,
    (from, to): (f64, f64),
    points: u32,
    max_steps: u32,
) -> GridScan {
    let out = grid_outcomes(controller, plant, axis, (from, to), points, max_steps);
    let smallest_failing = out.iter().find(|(_, ok)| !ok).map(|(v, _)| *v);
    let largest_surviving = out.iter().rev().find(|(_, ok)| *ok).map(|(v, _)| *v);
    let flip_at: Vec<usize> = (1..out.len()).filter(|&i| out[i].1 != out[i - 1].1).collect();
    let flip_range = match (flip_at.first(), flip_at.last()) {
        (Some(&a), Some(&b)) => Some((out[a - 1].0, out[b].0)),
        _ => None,
    };
    GridScan {
        axis,
        from,
        to,
        points: out.len() as u32,
        spacing: (to - from) / (out.len() - 1) as f64,
        smallest_failing,
        largest_surviving,
        flips: flip_at.len() as u32,
        flip_range,
    }
}

/// `n` initial states with positions from U(−0.05, 0.05) and both velocities from U(−w, w),
/// drawn from the `EnvReset(0)` stream of `seed`. The draws are the same uniforms for every
/// `w`, only rescaled, so sweeps at different widths also share their random numbers.
pub fn widened_states(w: f64, n: usize, seed: u64) -> Vec<State> {
    let dist = InitDist::widened_velocities(w);
    let mut rng = stream(seed, Stream::EnvReset(0));
    (0..n).map(|_| dist.sample(&mut rng)).collect()
}

/// A widened-initial-condition sweep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WidenedSweep {
    /// Velocities drawn from U(−w, w).
    #[serde(with = "polebench_core::io::float")]
    pub w: f64,
    pub episodes: u32,
    pub failures: u32,
    pub seed: u64,
}

/// Run `controller` from the [`widened_states`] of `(w, n, seed)` for 500 steps each and count
/// terminations. Every controller given the same `(w, n, seed)` faces the same states.
pub fn widened_sweep<C: Controller + ?Sized>(
    controller: &C,
    plant: &CartPole,
    w: f64,
    n: usize,
    seed: u64,
) -> WidenedSweep {
    let specs: Vec<EpisodeSpec> = widened_states(w, n, seed).into_iter().map(EpisodeSpec::nominal).collect();
    let out = Runner::on(*plant, plant.max_steps()).run_or_single(controller, &specs);
    let failures = out.iter().filter(|o| !o.survived).count();
    WidenedSweep { w, episodes: n as u32, failures: failures as u32, seed }
}

/// Return over episodes started from the plant's reset distribution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReturnStats {
    #[serde(with = "polebench_core::io::float")]
    pub mean: f64,
    #[serde(with = "polebench_core::io::float")]
    pub min: f64,
    #[serde(with = "polebench_core::io::float")]
    pub max: f64,
    pub episodes: u32,
    /// Episodes that missed the plant's goal (the cart-pole's: terminated before step 500).
    pub failures: u32,
    /// Largest `|x|` reached in any episode.
    #[serde(with = "polebench_core::io::float")]
    pub max_abs_x: f64,
    /// Median over episodes of each episode's largest `|x|`.
    #[serde(with = "polebench_core::io::float")]
    pub median_max_abs_x: f64,
}

/// The starts of `episodes` nominal episodes from the plant's reset distribution, drawn in
/// order from the `EnvReset(0)` stream of `seed`.
pub fn reset_specs<P: Plant>(plant: &P, episodes: usize, seed: u64) -> Vec<EpisodeSpec<P::State>> {
    let dist = plant.reset_distribution();
    let mut rng = stream(seed, Stream::EnvReset(0));
    (0..episodes).map(|_| EpisodeSpec::nominal(dist.sample(&mut rng))).collect()
}

/// `episodes` episodes from the plant's reset distribution (the cart-pole's U(−0.05, 0.05)⁴),
/// the states drawn in order from the `EnvReset(0)` stream of `seed` — the same states an
/// [`polebench_plants::Env`] seeded with `seed` would reset to.
pub fn nominal_return<P: Plant, C: Controller<P::State> + ?Sized>(
    controller: &C,
    plant: &P,
    episodes: usize,
    seed: u64,
) -> ReturnStats {
    let specs = reset_specs(plant, episodes, seed);
    return_stats(&Runner::on(plant.clone(), plant.max_steps()).run_or_single(controller, &specs))
}

/// The return figures of `outcomes`, episodes of the plant's reset distribution.
pub fn return_stats(outcomes: &[EpisodeOutcome]) -> ReturnStats {
    let n = outcomes.len().max(1) as f64;
    let mut peaks: Vec<f64> = outcomes.iter().map(|o| o.max_abs_x).collect();
    peaks.sort_by(f64::total_cmp);
    let median_max_abs_x = match peaks.len() {
        0 => f64::NAN,
        m if m % 2 == 1 => peaks[m / 2],
        m => 0.5 * (peaks[m / 2 - 1] + peaks[m / 2]),
    };
    ReturnStats {
        mean: outcomes.iter().map(|o| o.ret).sum::<f64>() / n,
        min: outcomes.iter().map(|o| o.ret).fold(f64::INFINITY, f64::min),
        max: outcomes.iter().map(|o| o.ret).fold(f64::NEG_INFINITY, f64::max),
        episodes: outcomes.len() as u32,
        failures: outcomes.iter().filter(|o| !o.survived).count() as u32,
        max_abs_x: outcomes.iter().map(|o| o.max_abs_x).fold(0.0, f64::max),
        median_max_abs_x,
    }
}
