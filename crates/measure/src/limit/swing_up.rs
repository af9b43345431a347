//! Pendulum-v1's physical limit: the fewest steps in which *any* controller with
//! `|u| ≤ max_torque` brings the pendulum from hanging at rest to within [`GOAL_ANGLE`] of the
//! top and keeps it there, bracketed between two certificates anyone can check.
//!
//! - **lower**: an over-approximation of the set reachable in `t` steps under every torque
//!   sequence, propagated with outward rounding ([`reachable_lower_bound`]). Per cell of angle
//!   (wrapped, `angle_cells` across [−π, π)) it keeps the hull of the speeds reachable there;
//!   a step maps each cell's box through Pendulum-v1's update with `sin θ` bounded over the cell
//!   and the torque over its whole interval, and the image's speeds are split by the angle cell
//!   they land in. No state of the over-approximation is within the goal angle before step
//!   `lower`, so no torque sequence reaches the goal sooner.
//! - **upper**: a witness — torques that arrive at step `upper` and stay to the episode's end,
//!   replayed on the exact plant ([`witness`]). They come from a search over full-torque
//!   sequences (±max_torque each step, one representative state kept per cell of a grid over
//!   the wrapped angle and the speed); from each state that arrives, the energy-shaping
//!   controller (its LQR, near the top) holds on, and the first arrival it keeps in the goal to
//!   the end is the witness.
//!
//! The goal is "within the angle from that step to the last one"; the lower bound asks only for
//! entering it, which every arrival must do first, so it is a bound for the stricter goal too.

use super::interval::Interval;
use super::search_tree;
use polebench_control::Controller;
use polebench_plants::pendulum::{Pendulum, State, GOAL_ANGLE};
use polebench_plants::{GoalTracker, Plant};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::time::Instant;

/// How fine the two grids are.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwingUpOptions {
    /// Angle cells of the reachable-set over-approximation, across [−π, π).
    pub angle_cells: u32,
    /// Cells per axis (wrapped angle, speed) of the witness search's representatives.
    pub search_cells: u32,
}

impl Default for SwingUpOptions {
    fn default() -> Self {
        SwingUpOptions { angle_cells: 8192, search_cells: 512 }
    }
}

/// The bracket and its certificates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwingUpLimit {
    /// The start, `[θ, θ̇]` (hanging at rest: θ = π).
    pub start: State,
    pub goal_angle: f64,
    pub max_torque: f64,
    pub options: SwingUpOptions,
    /// No torque sequence brings the pendulum within the goal angle before this step.
    pub lower: Option<u32>,
    /// The witness's arrival step, and its torques (one per step to the episode's end).
    pub witness: Option<SwingUpWitness>,
    /// The search's earliest entry into the goal, held or not: where it equals `lower`, the
    /// fewest steps to *enter* the goal is exactly that.
    #[serde(default)]
    pub entered: Option<u32>,
    pub seconds: f64,
}

/// Torques that swing the pendulum up, and what replaying them on the plant gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwingUpWitness {
    /// The step the search's state entered the goal, from which the holding controller kept it.
    pub arrival: u32,
    /// One torque per step, N·m (the search's ±max_torque, then the holding controller's).
    pub torques: Vec<f64>,
    /// The arrival step the replay's goal tracker reported (equal to `arrival`, or the witness
    /// is refused).
    pub replayed_arrival: u32,
}

/// Bracket the minimum-time swing-up of `plant` from `start`, the witness held by `hold`.
pub fn swing_up_limit<C: Controller<State> + ?Sized>(
    plant: &Pendulum,
    start: State,
    hold: &C,
    opts: SwingUpOptions,
) -> SwingUpLimit {
    let t0 = Instant::now();
    let lower = reachable_lower_bound(plant, start, opts.angle_cells as usize);
    let (witness, entered) = witness(plant, start, hold, opts.search_cells as usize);
    SwingUpLimit {
        start,
        goal_angle: GOAL_ANGLE,
        max_torque: plant.params().max_torque,
        options: opts,
        lower,
        witness,
        entered,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// The slack every bound and cell boundary gets on top of outward rounding: far above the
/// rounding of `angle_normalize` and of wrapping an angle of up to a few hundred radians.
const SLACK: f64 = 1e-9;

/// `[min, max]` of `sin` over `[a, b]`, enclosing libm's values too: the end points' sines
/// widened by two ulps (libm errs by under one), and ±1 wherever a crest or trough may lie inside.
fn sin_range(a: f64, b: f64) -> Interval {
    if b - a >= 2.0 * PI - SLACK {
        return Interval::new(-1.0, 1.0);
    }
    let widen = |v: f64, up: bool| if up { v.next_up().next_up() } else { v.next_down().next_down() };
    let (sa, sb) = (a.sin(), b.sin());
    let mut lo = widen(sa.min(sb), false);
    let mut hi = widen(sa.max(sb), true);
    // A crest at π/2 + 2kπ or a trough at −π/2 + 2kπ inside [a, b] (with slack).
    let contains = |centre: f64| {
        let k = ((a - SLACK - centre) / (2.0 * PI)).ceil();
        centre + 2.0 * PI * k <= b + SLACK
    };
    if contains(PI / 2.0) {
        hi = 1.0;
    }
    if contains(-PI / 2.0) {
        lo = -1.0;
    }
    Interval::new(lo.max(-1.0), hi.min(1.0))
}

/// Each angle cell's hull of reachable speeds, `None` where nothing is reachable.
type Speeds = Vec<Option<(f64, f64)>>;

/// The angle cell of a wrapped-or-not `θ` (cells of width `2π/n` from −π).
fn cell_of(theta: f64, n: usize) -> usize {
    let w = (theta + PI).rem_euclid(2.0 * PI);
    ((w / (2.0 * PI) * n as f64).floor() as usize).min(n - 1)
}

/// The first step at which the over-approximation holds a state within the goal angle, or
/// `None` if none does within the episode.
pub fn reachable_lower_bound(plant: &Pendulum, start: State, n: usize) -> Option<u32> {
    let width = 2.0 * PI / n as f64;
    let mut first = None;
    propagate(plant, start, n, |t, speeds| {
        if touches_goal(speeds, width) {
            first = Some(t);
        }
        first.is_none()
    });
    first
}

/// Run the over-approximation from `start` with `n` angle cells, showing `visit` each step's
/// sets (`t` from 1) until it returns `false` or the episode ends.
fn propagate(plant: &Pendulum, start: State, n: usize, mut visit: impl FnMut(u32, &Speeds) -> bool) {
    let width = 2.0 * PI / n as f64;
    let mut speeds: Speeds = vec![None; n];
    speeds[cell_of(start[0], n)] = Some((start[1], start[1]));
    for t in 1..=plant.max_steps() {
        speeds = step_speeds(plant, &speeds, width);
        if !visit(t, &speeds) {
            return;
        }
    }
}

/// Whether some reachable cell overlaps the goal angle.
fn touches_goal(speeds: &Speeds, width: f64) -> bool {
    speeds.iter().enumerate().any(|(i, v)| {
        let a = -PI + i as f64 * width;
        v.is_some() && a - SLACK < GOAL_ANGLE && a + width + SLACK > -GOAL_ANGLE
    })
}

/// One step of the over-approximation: every cell's box through the update, under every torque.
fn step_speeds(plant: &Pendulum, speeds: &Speeds, width: f64) -> Speeds {
    let p = plant.params();
    let n = speeds.len();
    let dt = Interval::point(p.dt);
    let (gravity, torque) = (plant.gravity_coef(), plant.torque_term_bound());
    let mut next: Speeds = vec![None; n];
    for (i, v) in speeds.iter().enumerate() {
        let Some((c, d)) = *v else { continue };
        let (a, b) = (-PI + i as f64 * width - SLACK, -PI + (i + 1) as f64 * width + SLACK);
        let accel = sin_range(a, b).scale(gravity) + Interval::new(-torque, torque);
        let dv = accel * dt;
        let lo = (Interval::point(c) + dv).lo.clamp(-p.max_speed, p.max_speed);
        let hi = (Interval::point(d) + dv).hi.clamp(-p.max_speed, p.max_speed);
        let theta_lo = (Interval::point(a) + Interval::point(lo) * dt).lo - SLACK;
        let theta_hi = (Interval::point(b) + Interval::point(hi) * dt).hi + SLACK;
        spread(&mut next, (a, b), (lo, hi), (theta_lo, theta_hi), p.dt, width);
    }
    next
}

/// Add to each angle cell the speeds of `(lo, hi)` that land in it: from an angle in `(a, b)`,
/// `θ' = θ + v'·dt` is in the cell `[t₀, t₁]` only if `v' ∈ [(t₀ − b)/dt, (t₁ − a)/dt]`.
fn spread(
    next: &mut Speeds,
    (a, b): (f64, f64),
    (lo, hi): (f64, f64),
    theta: (f64, f64),
    dt: f64,
    width: f64,
) {
    let n = next.len();
    // Target cells in the unwrapped frame of θ': index k covers [−π + k·w, −π + (k+1)·w].
    let first = ((theta.0 + PI) / width).floor() as i64;
    let last = ((theta.1 + PI) / width).floor() as i64;
    for k in first..=last {
        let t0 = -PI + k as f64 * width;
        let t1 = t0 + width;
        let vlo = ((t0 - b) / dt - SLACK).max(lo);
        let vhi = ((t1 - a) / dt + SLACK).min(hi);
        if vlo > vhi {
            continue;
        }
        let j = k.rem_euclid(n as i64) as usize;
        next[j] = Some(match next[j] {
            None => (vlo, vhi),
            Some((x, y)) => (x.min(vlo), y.max(vhi)),
        });
    }
}

/// The search's node: a state, the node it came from and the torque that brought it.
type Node = search_tree::Node<State, f64>;

/// Full-torque sequences from `start`, one representative per cell of an `n × n` grid over
/// the wrapped angle and the speed, until a state that arrives is held in the goal to the end;
/// with the step the first state entered the goal, held or not.
pub fn witness<C: Controller<State> + ?Sized>(
    plant: &Pendulum,
    start: State,
    hold: &C,
    n: usize,
) -> (Option<SwingUpWitness>, Option<u32>) {
    let mut entered = None;
    let p = *plant.params();
    let mut layers: Vec<Vec<Node>> = vec![vec![Node { state: start, parent: 0, choice: 0.0 }]];
    for t in 1..=plant.max_steps() {
        let mut owner = vec![u32::MAX; n * n];
        let mut layer = Vec::new();
        for (k, node) in layers[t as usize - 1].iter().enumerate() {
            for torque in [p.max_torque, -p.max_torque] {
                let s = plant.step(&node.state, torque);
                let speed = ((s[1] + p.max_speed) / (2.0 * p.max_speed) * n as f64).floor() as usize;
                let cell = cell_of(s[0], n) * n + speed.min(n - 1);
                if owner[cell] == u32::MAX {
                    owner[cell] = layer.len() as u32;
                    layer.push(Node { state: s, parent: k as u32, choice: torque });
                }
            }
        }
        let mut arrivals: Vec<usize> = (0..layer.len()).filter(|&k| plant.at_goal(&layer[k].state)).collect();
        arrivals
            .sort_by(|&x, &y| layer[x].state[1].abs().total_cmp(&layer[y].state[1].abs()).then(x.cmp(&y)));
        layers.push(layer);
        if !arrivals.is_empty() {
            entered = entered.or(Some(t));
        }
        for k in arrivals {
            if let Some(w) = held(plant, &layers, t, k, hold) {
                return (Some(w), entered);
            }
        }
    }
    (None, entered)
}

/// The torques to node `k` of step `t`, then `hold`'s to the end, if they keep the pendulum in
/// the goal from step `t` on when replayed from the start.
fn held<C: Controller<State> + ?Sized>(
    plant: &Pendulum,
    layers: &[Vec<Node>],
    t: u32,
    k: usize,
    hold: &C,
) -> Option<SwingUpWitness> {
    let mut torques = search_tree::path(layers, t as usize, k);
    let mut s = layers[t as usize][k].state;
    for _ in t..plant.max_steps() {
        let u = plant.input(hold.act(&s));
        torques.push(u);
        s = plant.step(&s, u);
        if !plant.at_goal(&s) {
            return None;
        }
    }
    let replayed = replay(plant, layers[0][0].state, &torques)?;
    (replayed == t).then_some(SwingUpWitness { arrival: t, torques, replayed_arrival: replayed })
}

/// Replay `torques` on the plant from `start`: the step the goal's last stay began, if the
/// episode ends in the goal (the tracker forgets a stay the pendulum leaves).
pub fn replay(plant: &Pendulum, start: State, torques: &[f64]) -> Option<u32> {
    let mut goal = GoalTracker::default();
    let mut s = start;
    for (t, &u) in torques.iter().enumerate() {
        s = plant.step(&s, u);
        goal.after_step(plant, &s, t as u32 + 1, false);
    }
    goal.arrived()
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_control::swing_up::pendulum::EnergyShaping;

    /// The sine's enclosure holds the sine at many points of random intervals, crests and
    /// troughs included.
    #[test]
    fn sin_range_encloses_the_sine() {
        for i in 0..2000 {
            let a = -10.0 + i as f64 * 0.0101;
            let b = a + 0.003 * (1 + i % 7) as f64;
            let r = sin_range(a, b);
            for j in 0..=20 {
                let x = a + (b - a) * j as f64 / 20.0;
                assert!(r.lo <= x.sin() && x.sin() <= r.hi, "[{a}, {b}] at {x}");
            }
        }
        assert_eq!(sin_range(1.5, 1.6).hi, 1.0);
        assert_eq!(sin_range(-1.6 - 2.0 * PI, -1.5 - 2.0 * PI).lo, -1.0);
    }

    /// On a coarse grid the bracket closes in order and the witness replays to its own
    /// arrival; the over-approximation holds every state of 2000 random torque sequences
    /// (uniform in [−2, 2], and ±2 switched at random) at every step, so none of them reaches
    /// the goal before the lower bound.
    #[test]
    fn the_bracket_is_ordered_and_the_sets_hold_random_trajectories() {
        use rand::Rng;
        let plant = Pendulum::default();
        let hold = EnergyShaping::nominal(&plant).unwrap();
        let opts = SwingUpOptions { angle_cells: 1024, search_cells: 128 };
        let lim = swing_up_limit(&plant, [PI, 0.0], &hold, opts);
        let (lower, w) = (lim.lower.unwrap(), lim.witness.unwrap());
        assert!(lower <= w.arrival, "{lower} > {}", w.arrival);
        assert!(lim.entered.is_some_and(|e| lower <= e && e <= w.arrival), "{:?}", lim.entered);
        assert_eq!(replay(&plant, [PI, 0.0], &w.torques), Some(w.arrival));
        let mut rng = polebench_core::rng::stream(5, polebench_core::rng::Stream::Checks(0));
        let mut runs: Vec<Vec<State>> = (0..2000)
            .map(|i| {
                let mut s = [PI, 0.0];
                let mut sign = 2.0;
                (0..plant.max_steps())
                    .map(|_| {
                        let u = if i % 2 == 0 {
                            rng.random_range(-2.0..=2.0)
                        } else {
                            if rng.random::<f64>() < 0.1 {
                                sign = -sign;
                            }
                            sign
                        };
                        s = plant.step(&s, u);
                        s
                    })
                    .collect()
            })
            .collect();
        runs.push(
            w.torques
                .iter()
                .scan([PI, 0.0], |s, &u| {
                    *s = plant.step(s, u);
                    Some(*s)
                })
                .collect(),
        );
        let n = opts.angle_cells as usize;
        propagate(&plant, [PI, 0.0], n, |t, speeds| {
            for run in &runs {
                let s = run[t as usize - 1];
                let (lo, hi) = speeds[cell_of(s[0], n)].expect("a reachable state's cell is reachable");
                assert!(lo <= s[1] && s[1] <= hi, "step {t}: {s:?} outside [{lo}, {hi}]");
                assert!(t >= lower || !plant.at_goal(&s), "step {t}: {s:?} in the goal");
            }
            true
        });
    }
}
