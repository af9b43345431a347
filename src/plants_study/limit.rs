//! The physical limits `plants` reports: Pendulum-v1's minimum-time swing-up from hanging at
//! rest, bracketed ([`polebench_measure::limit::swing_up`]), beside the time every measured
//! controller takes from the same start; the double cart-pole's largest θ̇₁₀, a witness from
//! below only ([`polebench_measure::limit::beam`]), beside every controller's figure on that
//! axis. Acrobot-v1 has none ([`no_certificate`] says why).

use polebench_control::lqr::upright::UprightLqr;
use polebench_control::Controller;
use polebench_learn::ppo::agent::Observing;
use polebench_learn::ppo::train::RunResult;
use polebench_measure::basin;
use polebench_measure::limit::beam::{self, BeamOptions, BeamWitness};
use polebench_measure::limit::swing_up::{swing_up_limit, SwingUpLimit, SwingUpOptions};
use polebench_plants::double_cartpole::DoubleCartPole;
use polebench_plants::pendulum::{Pendulum, State};
use polebench_plants::Plant;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Hanging at rest: the swing-up's hardest start, and the one the bracket is for.
pub const START: State = [PI, 0.0];

/// A plant's limit: the swing-up's bracket with each controller's arrival from its start, or
/// the survival witness on one axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantLimit {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swing_up: Option<SwingUpLimit>,
    /// The classical controllers', then each PPO seed's (the swing-up's start).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub arrivals: Vec<Arrival>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub survival: Option<BeamWitness>,
}

/// The double cart-pole's profile axis the witness is on: θ̇₁₀ from the exact upright.
pub const SURVIVAL_AXIS: &str = "theta_dot0";

/// The double cart-pole's witness on θ̇₁₀, bisected over the profile's bracket [0, 4] rad/s.
pub fn survival(plant: &DoubleCartPole, lqr: &UprightLqr<6>, hold: &dyn Controller<[f64; 6]>) -> PlantLimit {
    let axis = polebench_plants::Axis::ThetaDot;
    let start = |v: f64| polebench_plants::start(plant, axis, v);
    let survival = beam::bisect(plant, lqr, hold, axis, start, 0.0, 4.0, BeamOptions::default());
    PlantLimit { swing_up: None, arrivals: Vec::new(), survival }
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
    PlantLimit { swing_up: Some(swing_up), arrivals, survival: None }
}

/// Why a plant other than Pendulum-v1 has no certificate, by its name in `plants.json`.
pub fn no_certificate(plant: &str) -> Option<&'static str> {
    match plant {
        "acrobot" => Some(
            "No certificate of the physical limit for this plant: the minimum time to the goal would need the \
             reachable set of a four-dimensional state, and the bound polebench computes (per angle cell, the \
             hull of reachable speeds) is for a single link.",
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

    /// The swing-up's bracket in words, and each controller's arrival against it.
    pub fn swing_up_doc(&self, s: &SwingUpLimit) -> polebench_doc::Doc {
        use polebench_doc::{fmt::sig, Doc, Table};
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
        let entered = match (s.entered, s.lower) {
            (Some(e), Some(l)) if e == l => format!(
                " The search itself enters the goal at step {e}, so entering takes exactly {e} steps; what the \
                 bracket leaves open is only how soon the pendulum can enter slowly enough to stay."
            ),
            (Some(e), _) => format!(" The search itself first enters the goal at step {e}."),
            (None, _) => String::new(),
        };
        d.para(format!(
            "From hanging at rest ([θ, θ̇] = [π, 0]), no torque sequence within |u| ≤ {} N·m brings the pendulum \
             within {} rad of the top before {lower}: an over-approximation of the reachable set ({} angle cells, \
             the hull of reachable speeds in each, outward rounding) first touches the goal there. {witness}{entered} \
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

    /// The README's clause on the swing-up: the bracket against the classical controller and
    /// the PPO median.
    pub fn swing_up_clause(&self) -> Option<String> {
        let s = self.swing_up.as_ref()?;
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

/// Each controller's largest θ̇₁₀ survived against the witness: `(label, figure)` rows, the PPO
/// seeds' as their median.
pub fn survival_doc(w: &BeamWitness, rows: &[(String, Option<f64>)]) -> polebench_doc::Doc {
    use polebench_doc::{fmt::sig, Doc, Table};
    let mut d = Doc::new();
    d.heading(3, "The physical limit on θ̇₁₀: a witness, no refutation");
    d.para(format!(
        "From the upright with θ̇₁₀ = v and every other component 0, an action sequence found by a beam search \
         ({} states kept per step by LQR's cost-to-go for {} steps, then LQR with the nearest action) lasts all {} \
         steps at v = {} rad/s, replayed on the plant; the search saved nothing at {} rad/s ({} bisections over \
         [0, 4], {:.2} s). The physical limit is therefore at least {} rad/s. Nothing refutes a larger value, so each \
         fraction below is an upper bound on the controller's fraction of the limit.",
        w.options.width,
        w.options.horizon,
        w.replayed_steps,
        sig(w.value, 5),
        sig(w.not_found_at, 5),
        w.options.bisections,
        w.seconds,
        sig(w.value, 5),
    ));
    let mut t =
        Table::new(["controller", "largest θ̇₁₀ survived (rad/s)", "fraction of the witness (at most)"]);
    for (label, v) in rows {
        let fraction = v.map_or("—".into(), |v| format!("{:.1} %", 100.0 * v / w.value));
        t.row([label.clone(), v.map_or("—".into(), |v| sig(v, 4)), fraction]);
    }
    d.table(t);
    d
}

/// The README's clause on the witness: the classical controller's and the PPO median's
/// fractions of it, at most.
pub fn survival_clause(w: &BeamWitness, classical: (&str, Option<f64>), ppo_median: Option<f64>) -> String {
    let pct = |v: Option<f64>| v.map_or("—".into(), |v| format!("{:.0} %", 100.0 * v / w.value));
    format!(
        "on θ̇₁₀ it is at least {} rad/s (a witness; no refutation), so {} holds at most {} of it and the PPO \
         median at most {}",
        polebench_doc::fmt::sig(w.value, 4),
        classical.0,
        pct(classical.1),
        pct(ppo_median),
    )
}
