//! The basin of the *stochastic* policy — the one training actually ran — beside the greedy one
//! every other figure uses. [`Sampled`] draws each action from the policy head's distribution
//! (the head's own `sample`, as in training rollouts) with a ChaCha8 stream of its own.
//!
//! Definition. A disturbance `v` along an axis is *survived* by the stochastic policy when at
//! least half of `episodes` sampled episodes from that exact state last 500 steps (estimated
//! survival probability ≥ 0.5). The critical value is [`basin::bisect_with`] on that test,
//! bracket [0, 4]. Episode `k` draws its actions from `Stream::BasinSampling(k)` of the
//! policy's seed, the same stream at every `v` and on both axes: common random numbers, so the
//! estimated probability is a deterministic function of `v` that does not jitter from point to
//! point with fresh noise, and the bisection sees only the policy's own non-monotonicity.
//! Fewer halvings than the greedy 60: an estimate from a handful of episodes does not deserve
//! 1e-17 resolution.

use super::CriticalTable;
use polebench_control::Controller;
use polebench_core::rng::{stream, Stream};
use polebench_learn::ppo::agent::{to_obs, OBS_DIM};
use polebench_learn::ppo::Policy;
use polebench_measure::basin::{self, Axis, Bisection};
use polebench_plants::cartpole::env::MAX_EPISODE_STEPS;
use polebench_plants::cartpole::CartPole;
use polebench_plants::cartpole::{step, Integrator, Params, State};
use polebench_plants::Action;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Mutex;

/// How the stochastic basin is estimated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StochasticOptions {
    /// Sampled episodes per disturbance.
    pub episodes: u32,
    /// Bisection halvings on [0, 4].
    pub iterations: u32,
}

impl Default for StochasticOptions {
    fn default() -> Self {
        StochasticOptions { episodes: 8, iterations: 10 }
    }
}

/// A policy that samples its actions. One per episode: its generator is that episode's.
/// The mutex only makes the generator `Sync` for [`Controller`]; an episode runs on one thread.
pub struct Sampled<'a> {
    pub policy: &'a Policy,
    rng: Mutex<ChaCha8Rng>,
}

impl<'a> Sampled<'a> {
    /// Episode `k`'s sampler for `policy`.
    pub fn new(policy: &'a Policy, k: u32) -> Self {
        Sampled { policy, rng: Mutex::new(stream(policy.seed, Stream::BasinSampling(k))) }
    }
}

impl Controller for Sampled<'_> {
    fn name(&self) -> String {
        format!("{} (sampling)", self.policy.name())
    }
    fn act(&self, s: &State) -> Action {
        let mut obs = [0.0f32; OBS_DIM];
        to_obs(s, &mut obs);
        let head = &self.policy.head;
        let mut out = [0.0f32; 64];
        self.policy.actor.forward_one(&obs, &mut out[..head.n_outputs()]);
        let mut a = [0.0f32; 8];
        let ad = head.action_dim();
        let mut rng = self.rng.lock().unwrap_or_else(|e| e.into_inner());
        head.sample(&out[..head.n_outputs()], &mut rng, &mut a[..ad]);
        head.to_control(&a[..ad])
    }
}

/// Sampled episodes from `s0` that last 500 steps, out of `episodes`.
pub fn survivors(policy: &Policy, p: &Params, integ: Integrator, s0: State, episodes: u32) -> u32 {
    (0..episodes)
        .into_par_iter()
        .filter(|&k| {
            basin::episode(&Sampled::new(policy, k), &CartPole::new(*p, integ), s0, MAX_EPISODE_STEPS)
                .survived
        })
        .count() as u32
}

/// One axis, greedy beside stochastic.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StochAxis {
    #[serde(with = "polebench_core::io::float")]
    pub greedy: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub stochastic: Option<f64>,
    pub bisection: Bisection,
    /// Fraction of sampled episodes surviving at the greedy critical value.
    #[serde(with = "polebench_core::io::float")]
    pub p_survive_at_greedy_critical: Option<f64>,
}

/// One policy, both axes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StochPolicy {
    pub label: String,
    pub seed: u64,
    pub theta_dot: StochAxis,
    pub x_dot: StochAxis,
}

/// Every policy's stochastic basin with the medians.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stochastic {
    pub definition: String,
    pub episodes: u32,
    pub iterations: u32,
    pub ppo: Vec<StochPolicy>,
    #[serde(with = "polebench_core::io::float")]
    pub theta_dot_median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub x_dot_median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub theta_dot_greedy_median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub x_dot_greedy_median: f64,
}

/// Sampled episodes from every start of `starts`, `episodes` of each — episode `k` of every start
/// on stream `BasinSampling(k)` of the policy's seed, as [`Sampled`] — stepped together: one
/// batched forward per step for every live episode ([`polebench_learn::nn::Mlp::forward_rows_pooled`],
/// each row the bits of the `forward_one` that [`Sampled::act`] uses), each episode sampling from
/// its own generator. Returns the survivors of each start: [`survivors`]'s counts (tested).
pub fn survivors_each(
    policy: &Policy,
    p: &Params,
    integ: Integrator,
    starts: &[State],
    episodes: u32,
) -> Vec<u32> {
    struct Live {
        start: usize,
        s: State,
        rng: ChaCha8Rng,
    }
    let mut live: Vec<Live> = starts
        .iter()
        .enumerate()
        .flat_map(|(start, &s)| {
            (0..episodes).map(move |k| Live { start, s, rng: stream(policy.seed, Stream::BasinSampling(k)) })
        })
        .collect();
    let mut survived = vec![episodes; starts.len()];
    let head = &policy.head;
    let (w, ad) = (head.n_outputs(), head.action_dim());
    let mut obs = Vec::with_capacity(live.len() * OBS_DIM);
    for _ in 0..MAX_EPISODE_STEPS {
        if live.is_empty() {
            break;
        }
        obs.clear();
        for e in &live {
            let mut o = [0.0f32; OBS_DIM];
            to_obs(&e.s, &mut o);
            obs.extend_from_slice(&o);
        }
        policy.actor.forward_rows_pooled(&obs, live.len(), |y| {
            let mut a = [0.0f32; 8];
            for (e, row) in live.iter_mut().zip(y.chunks_exact(w)) {
                head.sample(row, &mut e.rng, &mut a[..ad]);
                e.s = step(p, integ, &e.s, head.to_control(&a[..ad]).force(p));
            }
        });
        // CartPole-v1's test after each step, as `basin::episode` applies it.
        live.retain(|e| {
            let fell = p.is_terminal(&e.s);
            if fell {
                survived[e.start] -= 1;
            }
            !fell
        });
    }
    survived
}

/// Both axes of one policy, bisected side by side so that each round's episodes (both axes'
/// tests, and in the first round the tests at the greedy critical values too) are one batch.
fn axes(
    policy: &Policy,
    greedy: [Option<f64>; 2],
    p: &Params,
    integ: Integrator,
    o: &StochasticOptions,
) -> [StochAxis; 2] {
    let need = o.episodes.div_ceil(2);
    let at_greedy: Vec<State> = AXES
        .iter()
        .zip(greedy)
        .filter_map(|(&ax, g)| Some(polebench_plants::cartpole::start(ax, g?)))
        .collect();
    // The first round (the brackets' ends) also runs the tests at the greedy critical values.
    let mut p_at: Option<Vec<u32>> = None;
    let searches = AXES.map(|ax| (ax, basin::STUDY_BRACKET));
    let bisections = basin::bisect_side_by_side(&searches, o.iterations, |tests| {
        let mut starts: Vec<State> =
            tests.iter().map(|&(ax, v)| polebench_plants::cartpole::start(ax, v)).collect();
        let first = p_at.is_none();
        if first {
            starts.extend(&at_greedy);
        }
        let mut counts = survivors_each(policy, p, integ, &starts, o.episodes);
        if first {
            p_at = Some(counts.split_off(tests.len()));
        }
        counts.into_iter().map(|k| k >= need).collect()
    });
    let mut p_at = p_at.unwrap_or_default().into_iter().map(|k| k as f64 / o.episodes as f64);
    std::array::from_fn(|i| StochAxis {
        greedy: greedy[i],
        stochastic: bisections[i].critical,
        bisection: bisections[i],
        p_survive_at_greedy_critical: greedy[i].and_then(|_| p_at.next()),
    })
}

/// The two axes of the stochastic basin, in the JSON's order.
const AXES: [Axis; 2] = [Axis::ThetaDot, Axis::XDot];

/// The stochastic basin of every policy that can sample (a polebench checkpoint; an imported
/// file is greedy only and left out) on both axes; `greedy` supplies the greedy figures.
pub fn run<P: super::Contender>(
    policies: &[(String, P)],
    greedy: &CriticalTable,
    p: &Params,
    integ: Integrator,
    o: &StochasticOptions,
) -> Stochastic {
    let ppo: Vec<StochPolicy> = policies
        .par_iter()
        .enumerate()
        .filter_map(|(i, (label, c))| {
            let pol = c.sampler()?;
            let [theta_dot, x_dot] =
                axes(pol, [greedy.theta_dot.ppo[i].critical, greedy.x_dot.ppo[i].critical], p, integ, o);
            Some(StochPolicy { label: label.clone(), seed: pol.seed, theta_dot, x_dot })
        })
        .collect();
    let med = |f: &dyn Fn(&StochPolicy) -> Option<f64>| {
        polebench_stats::median(&ppo.iter().map(|s| f(s).unwrap_or(0.0)).collect::<Vec<_>>())
    };
    Stochastic {
        definition: format!(
            "v survives when at least {} of {} sampled episodes from the exact state last 500 steps \
             (estimated survival probability >= 0.5); bisection on [0, 4], {} halvings; episode k samples \
             from stream BasinSampling(k) of the policy's seed, the same at every v",
            o.episodes.div_ceil(2),
            o.episodes,
            o.iterations
        ),
        episodes: o.episodes,
        iterations: o.iterations,
        theta_dot_median: med(&|s| s.theta_dot.stochastic),
        x_dot_median: med(&|s| s.x_dot.stochastic),
        theta_dot_greedy_median: med(&|s| s.theta_dot.greedy),
        x_dot_greedy_median: med(&|s| s.x_dot.greedy),
        ppo,
    }
}
