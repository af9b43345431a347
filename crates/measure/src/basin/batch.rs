//! Many episodes of one controller stepped together: every live episode's observation goes to
//! [`Controller::act_batch`] in one call per time step, and an episode that terminates is
//! compacted out of the batch, so the call shrinks as episodes end. Each episode runs on its own
//! [`PerturbedPlant`] (the nominal one unless its [`EpisodeSpec`] says otherwise), so one batch
//! can hold a whole bisection round across several axes, or a grid, or 200 noisy episodes.
//!
//! The outcome of an episode does not depend on the batch it ran in whenever the controller's
//! batched actions equal its single-state ones row for row (LQR laws and polebench checkpoints;
//! tested): that is what makes batched figures equal the sequential ones to the bit.

use super::EpisodeOutcome;
use polebench_control::Controller;
use polebench_core::Result;
use polebench_plants::cartpole::{CartPole, Integrator, Params, State};
use polebench_plants::{Action, Perturbation, PerturbedPlant, Plant};
use rayon::prelude::*;

/// One episode: where it starts, how its plant differs, and which random stream it draws from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeSpec<S = State> {
    pub s0: S,
    pub perturbation: Perturbation,
    /// Index of its `Stream::Perturbed` stream (used only with noise or a push).
    pub stream: u32,
}

impl<S> EpisodeSpec<S> {
    /// The nominal plant from exactly `s0`.
    pub fn nominal(s0: S) -> Self {
        EpisodeSpec { s0, perturbation: Perturbation::default(), stream: 0 }
    }
}

/// How a batch is run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Runner<P = CartPole> {
    /// The plant every perturbation is applied to.
    pub plant: P,
    pub max_steps: u32,
    /// Seed of every episode's `Stream::Perturbed` stream.
    pub seed: u64,
    /// Episodes per batch. `None`: every episode in one batch, one `act_batch` call per step
    /// (a Python policy's contract). `Some(n)`: fixed groups of `n` in list order, run in
    /// parallel — the groups depend on the list alone, never on the thread count.
    pub chunk: Option<usize>,
}

impl Runner<CartPole> {
    /// CartPole-v1's explicit Euler and 500-step episodes, groups of 256 in parallel.
    pub fn cartpole_v1() -> Self {
        Runner::new(Integrator::Explicit, polebench_plants::cartpole::env::MAX_EPISODE_STEPS)
    }

    /// CartPole-v1 on `integrator`, episodes of `max_steps`, seed 0, groups of 256 in parallel.
    pub fn new(integrator: Integrator, max_steps: u32) -> Self {
        Runner::on(CartPole::with_integrator(integrator), max_steps)
    }

    /// The same runner on the cart-pole with constants `params`.
    pub fn with_params(self, params: &Params) -> Self {
        Runner { plant: CartPole { params: *params, ..self.plant }, ..self }
    }
}

impl<P: Plant> Runner<P> {
    /// `plant`, episodes of `max_steps`, seed 0, groups of 256 in parallel.
    pub fn on(plant: P, max_steps: u32) -> Self {
        Runner { plant, max_steps, seed: 0, chunk: Some(256) }
    }

    /// Every episode of `specs`, outcomes in the same order.
    pub fn run<C: Controller<P::State> + ?Sized>(
        &self,
        c: &C,
        specs: &[EpisodeSpec<P::State>],
    ) -> Result<Vec<EpisodeOutcome>> {
        match self.chunk {
            Some(n) if specs.len() > n => {
                let parts: Vec<Result<Vec<EpisodeOutcome>>> =
                    specs.par_chunks(n.max(1)).map(|part| self.one_batch(c, part)).collect();
                let mut out = Vec::with_capacity(specs.len());
                for p in parts {
                    out.extend(p?);
                }
                Ok(out)
            }
            _ => self.one_batch(c, specs),
        }
    }

    /// Whether each episode of `specs` survives `max_steps` steps.
    pub fn survives<C: Controller<P::State> + ?Sized>(
        &self,
        c: &C,
        specs: &[EpisodeSpec<P::State>],
    ) -> Result<Vec<bool>> {
        Ok(self.run(c, specs)?.iter().map(|o| o.survived).collect())
    }

    /// [`Runner::run`] for the infallible scans: if the controller's batched call fails, the
    /// episodes are run again through its single-state `act` (a file policy records that failure
    /// for its `check()`, which its callers consult), so a scan always has its outcomes.
    pub fn run_or_single<C: Controller<P::State> + ?Sized>(
        &self,
        c: &C,
        specs: &[EpisodeSpec<P::State>],
    ) -> Vec<EpisodeOutcome> {
        match self.run(c, specs) {
            Ok(out) => out,
            Err(_) => match self.run(&Single(c), specs) {
                Ok(out) => out,
                Err(_) => unreachable!("the default act_batch never fails"),
            },
        }
    }

    /// The episodes of `specs` as one batch.
    fn one_batch<C: Controller<P::State> + ?Sized>(
        &self,
        c: &C,
        specs: &[EpisodeSpec<P::State>],
    ) -> Result<Vec<EpisodeOutcome>> {
        let plants: Vec<PerturbedPlant<P>> = specs
            .iter()
            .map(|e| {
                PerturbedPlant::new(&e.perturbation, &self.plant, e.s0, self.seed, e.stream, self.max_steps)
            })
            .collect();
        // The peaks from the start; the rest is written when the episode ends (`finish`).
        let mut out: Vec<EpisodeOutcome> = specs
            .iter()
            .map(|e| {
                let [peak_abs_theta, max_abs_x] = self.plant.peaks(&e.s0);
                EpisodeOutcome {
                    survived: true,
                    steps: 0,
                    peak_abs_theta,
                    max_abs_x,
                    ret: 0.0,
                    reached: None,
                }
            })
            .collect();
        // Each live episode's index in `out` beside its plant, stepped by `step_all`.
        let mut live: Vec<(usize, PerturbedPlant<P>)> = plants.into_iter().enumerate().collect();
        let mut obs: Vec<P::State> = Vec::with_capacity(specs.len());
        let mut actions: Vec<Action> = vec![Action::Discrete(0); specs.len()];
        let (mut terminal, mut prepared) = (Vec::with_capacity(specs.len()), Vec::with_capacity(specs.len()));
        for t in 1..=self.max_steps {
            if live.is_empty() {
                break;
            }
            obs.clear();
            obs.extend(live.iter_mut().map(|(_, p)| p.observe()));
            c.act_batch(&obs, &mut actions[..live.len()])?;
            terminal.clear();
            PerturbedPlant::step_all(&mut live, |(_, p)| p, &actions, &mut terminal, &mut prepared);
            let mut k = 0;
            live.retain(|(i, plant)| {
                let terminal = terminal[k];
                k += 1;
                let [angle, position] = self.plant.peaks(plant.state());
                let o = &mut out[*i];
                o.peak_abs_theta = o.peak_abs_theta.max(angle);
                o.max_abs_x = o.max_abs_x.max(position);
                if terminal || t == self.max_steps {
                    finish(o, plant, t);
                }
                !terminal
            });
        }
        Ok(out)
    }
}

/// Record the end of `o`'s episode on `plant` at step `t`: its success under the plant's goal,
/// its length, its return and when it reached the goal.
fn finish<P: Plant>(o: &mut EpisodeOutcome, plant: &PerturbedPlant<P>, t: u32) {
    (o.survived, o.steps, o.ret, o.reached) = (plant.succeeded(), t, plant.ret(), plant.arrived());
}

/// A controller seen through its single-state `act` only (the default `act_batch`).
pub struct Single<'a, C: ?Sized>(pub &'a C);

impl<S, C: Controller<S> + ?Sized> Controller<S> for Single<'_, C> {
    fn name(&self) -> String {
        self.0.name()
    }
    fn act(&self, s: &S) -> Action {
        self.0.act(s)
    }
}
