//! Pendulum-v1's physical limit in `plants`: the minimum-time swing-up from hanging at rest,
//! bracketed ([`polebench_measure::limit::swing_up`]), beside the time every measured controller
//! takes from the same start. The other plants have no certificate yet (`docs/plants.md` says
//! why).

use polebench_control::Controller;
use polebench_learn::ppo::agent::Observing;
use polebench_learn::ppo::train::RunResult;
use polebench_measure::basin;
use polebench_measure::limit::swing_up::{swing_up_limit, SwingUpLimit, SwingUpOptions};
use polebench_plants::pendulum::{Pendulum, State};
use polebench_plants::Plant;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Hanging at rest: the swing-up's hardest start, and the one the bracket is for.
pub const START: State = [PI, 0.0];

/// The bracket, and each controller's arrival from its start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantLimit {
    pub swing_up: SwingUpLimit,
    /// The classical controllers', then each PPO seed's.
    pub arrivals: Vec<Arrival>,
}

/// One controller's episode from the bracket's start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Arrival {
    pub label: String,
    pub seed: Option<u64>,
    /// The step its stay in the goal began, if it ended the episode in the goal.
    pub arrival: Option<u32>,
}

fn arrival_of<C: Controller<State> + ?Sized>(c: &C, plant: &Pendulum, seed: Option<u64>) -> Arrival {
    let out = basin::episode(c, plant, START, plant.max_steps());
    Arrival { label: c.name(), seed, arrival: if out.survived { out.reached } else { None } }
}

/// The bracket with `hold` holding the witness at the top, and every controller's arrival.
pub fn measure(
    plant: &Pendulum,
    hold: &dyn Controller<State>,
    classical: &[&dyn Controller<State>],
    runs: &[RunResult],
) -> PlantLimit {
    let swing_up = swing_up_limit(plant, START, hold, SwingUpOptions::default());
    let mut arrivals: Vec<Arrival> = classical.iter().map(|c| arrival_of(*c, plant, None)).collect();
    let ppo: Vec<Arrival> = runs
        .par_iter()
        .filter_map(|r| {
            r.policy.as_ref().map(|policy| arrival_of(&Observing { policy, plant }, plant, Some(r.seed)))
        })
        .collect();
    arrivals.extend(ppo);
    PlantLimit { swing_up, arrivals }
}

/// Why a plant other than Pendulum-v1 has no certificate, by its name in `plants.json`.
pub fn no_certificate(plant: &str) -> Option<&'static str> {
    match plant {
        "acrobot" => Some(
            "No certificate of the physical limit for this plant: the minimum time to the goal would need the \
             reachable set of a four-dimensional state, and the bound polebench computes (per angle cell, the \
             hull of reachable speeds) is for a single link.",
        ),
        "double-cartpole" => Some(
            "No certificate of the physical limit for this plant: the largest θ̇₁₀ any controller survives \
             under ±10 N would need a refutation over a six-dimensional state, and the cart-pole's rests on \
             pole and track bounds that have no counterpart here; the receding-horizon row is the strongest \
             controller measured.",
        ),
        _ => None,
    }
}

impl PlantLimit {
    /// The PPO seeds' arrivals: the median of those that arrive, how many do, and how many ran.
    pub fn ppo_arrivals(&self) -> (Option<f64>, usize, usize) {
        let seeds: Vec<&Arrival> = self.arrivals.iter().filter(|a| a.seed.is_some()).collect();
        let steps: Vec<f64> = seeds.iter().filter_map(|a| a.arrival.map(f64::from)).collect();
        let median = (!steps.is_empty()).then(|| polebench_stats::median(&steps));
        (median, steps.len(), seeds.len())
    }

    /// The bracket in words, and each controller's arrival against it.
    pub fn doc(&self) -> polebench_doc::Doc {
        use polebench_doc::{fmt::sig, Doc, Table};
        let s = &self.swing_up;
        let mut d = Doc::new();
        d.heading(3, "The physical limit: the minimum-time swing-up");
        let lower = s.lower.map_or("no step of the episode".into(), |l| format!("step {l}"));
        let witness = match &s.witness {
            Some(w) => format!(
                "A witness arrives at step {} and stays to the end: full torque (±{} N·m) each step until then, \
                 found by a search keeping one state per cell of a {n} × {n} grid over the wrapped angle and the \
                 speed, then energy shaping + LQR; replayed on the plant, its stay begins at step {}.",
                w.arrival,
                sig(s.max_torque, 3),
                w.replayed_arrival,
                n = s.options.search_cells,
            ),
            None => "The search found no witness within the episode.".into(),
        };
        d.para(format!(
            "From hanging at rest ([θ, θ̇] = [π, 0]), no torque sequence within |u| ≤ {} N·m brings the pendulum \
             within {} rad of the top before {lower}: an over-approximation of the reachable set ({} angle cells, \
             the hull of reachable speeds in each, outward rounding) first touches the goal there. {witness} \
             Computed in {:.2} s.",
            sig(s.max_torque, 3),
            sig(s.goal_angle, 3),
            s.options.angle_cells,
            s.seconds,
        ));
        let mut t =
            Table::new(["controller", "arrival from hanging at rest (steps)", "steps over the witness"]);
        let over =
            |a: f64| s.witness.as_ref().map_or("—".into(), |w| format!("{:+.0}", a - f64::from(w.arrival)));
        for a in self.arrivals.iter().filter(|a| a.seed.is_none()) {
            let steps = a.arrival.map(f64::from);
            t.row([
                a.label.clone(),
                steps.map_or("never".into(), |v| format!("{v:.0}")),
                steps.map_or("—".into(), over),
            ]);
        }
        let (median, arrived, seeds) = self.ppo_arrivals();
        t.row([
            format!("PPO seeds (median of the {arrived} of {seeds} that arrive)"),
            median.map_or("never".into(), |v| format!("{v:.1}")),
            median.map_or("—".into(), over),
        ]);
        d.table(t);
        d
    }

    /// The README's clause: the bracket against the classical controller and the PPO median.
    pub fn clause(&self) -> Option<String> {
        let s = &self.swing_up;
        let (lower, w) = (s.lower?, s.witness.as_ref()?);
        let classical = self.arrivals.iter().find(|a| a.seed.is_none())?;
        let (median, arrived, seeds) = self.ppo_arrivals();
        Some(format!(
            "from hanging at rest no controller can arrive before step {lower} (a witness arrives at {}), \
             {} at {} and the PPO median at {} ({arrived} of {seeds} seeds arrive)",
            w.arrival,
            classical.label,
            classical.arrival.map_or("never".into(), |v| v.to_string()),
            median.map_or("never".into(), |v| format!("{v:.1}")),
        ))
    }
}
