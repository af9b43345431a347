//! Any [`Plant`] with the disturbances a control engineer asks about, one episode at a time:
//! model mismatch (the plant's parameters scaled by a factor, [`Plant::scaled`]), a weaker
//! actuator (a fraction of its own), a delay of `k` control steps, Gaussian sensor noise on
//! every observation and one impulse on the plant's push axis at a random step.
//!
//! [`Perturbation::default`] is the nominal plant, and then a [`PerturbedPlant`] performs
//! exactly the operations of [`Plant::step`] on the plant it was given — every factor leaves its
//! parameter as it is, no noise is drawn, no action waits, nothing is pushed — so it reproduces
//! the plant bit for bit (tested over CartPole-v1's reference trajectories).
//!
//! ## The protocol of each disturbance
//! - **Scale factors** multiply the plant's parameters ([`Plant::scaled`] says how, and which
//!   derived constants follow; the cart-pole's are [`crate::cartpole`]'s).
//! - **Force fraction** `f`: each discrete action pushes with `f` of the plant's actuator; a
//!   continuous input is multiplied by `f`.
//! - **Delay** `k`: the action applied at step `t` is the one the controller chose at step
//!   `t − k`; for the first `k` steps it is the action chosen for the first observation (the
//!   controller is taken to have been looking at the start state for `k` steps already).
//! - **Sensor noise** σ: the controller sees `s + σ·z`, `z` one independent standard normal per
//!   component drawn fresh each step; the plant and the termination test use the true state.
//! - **Push** of size `a`: at the start of one step `t_push`, drawn uniformly from
//!   `1..=max_steps/2` (so at least half the episode follows the push), the plant's push axis
//!   (the cart-pole's θ̇) jumps by `±a`, the sign drawn with equal probability.
//!
//! Episode `i` draws its noise and its push from `Stream::Perturbed(i)` of one seed, push time
//! and sign first, so the draws are the same at every σ and every `a` (common random numbers:
//! a survival fraction is then a deterministic function of σ or `a`).

use crate::goal::GoalTracker;
use crate::noise::Normals;
use crate::plant::Plant;
use crate::Action;
use polebench_core::rng::{stream, Stream};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// How the plant differs from its nominal self in one episode. The default is the plant itself.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Perturbation {
    /// Factor on the pole's length.
    #[serde(with = "polebench_core::io::float")]
    pub length: f64,
    /// Factor on the pole's mass.
    #[serde(with = "polebench_core::io::float")]
    pub masspole: f64,
    /// Factor on the cart's mass.
    #[serde(with = "polebench_core::io::float")]
    pub masscart: f64,
    /// Factor on gravity.
    #[serde(with = "polebench_core::io::float")]
    pub gravity: f64,
    /// Fraction of its actuator the plant delivers.
    #[serde(with = "polebench_core::io::float")]
    pub force: f64,
    /// Control steps between choosing an action and applying it.
    pub delay: u32,
    /// Standard deviation of the Gaussian noise on every observed state component.
    #[serde(with = "polebench_core::io::float")]
    pub noise_sigma: f64,
    /// Size of the one impulse on the push axis (0: no push).
    #[serde(with = "polebench_core::io::float")]
    pub push: f64,
}

impl Default for Perturbation {
    fn default() -> Self {
        Perturbation {
            length: 1.0,
            masspole: 1.0,
            masscart: 1.0,
            gravity: 1.0,
            force: 1.0,
            delay: 0,
            noise_sigma: 0.0,
            push: 0.0,
        }
    }
}

/// The latest step a push can land on in an episode of `max_steps` steps: push times are drawn
/// from `1..=` it.
pub fn last_push_step(max_steps: u32) -> u32 {
    (max_steps / 2).max(1)
}

/// One episode's plant: the true state, the actions waiting out the delay, the noise draws and
/// the pending push.
#[derive(Clone, Debug)]
pub struct PerturbedPlant<P: Plant> {
    /// The plant with the perturbation's factors and actuator applied.
    plant: P,
    /// Force fraction for continuous actions (discrete ones carry it in the scaled plant).
    force: f64,
    delay: usize,
    queue: VecDeque<Action>,
    noise_sigma: f64,
    /// The stream's normals after the push's draws (read from [`super::noise`]'s shared table:
    /// the numbers drawing them here would give), when σ ≠ 0.
    noise: Option<Normals>,
    /// `(step, signed size)` of the push still to come.
    push: Option<(u32, f64)>,
    /// The component the push adds to.
    push_at: usize,
    state: P::State,
    t: u32,
    /// The episode's progress toward the plant's goal.
    goal: GoalTracker,
    /// The plant's rewards so far.
    ret: f64,
}

impl<P: Plant> PerturbedPlant<P> {
    /// Episode `episode` of plant `base` perturbed by `pert`, from exactly `s0`, drawing from
    /// `Stream::Perturbed(episode)` of `seed` (only when it has noise or a push to draw).
    /// `max_steps` bounds the push time. A push on a plant without a push axis pushes nothing.
    pub fn new(pert: &Perturbation, base: &P, s0: P::State, seed: u64, episode: u32, max_steps: u32) -> Self {
        let random = pert.noise_sigma != 0.0 || pert.push != 0.0;
        let mut rng = random.then(|| stream(seed, Stream::Perturbed(episode)));
        let push = match (&mut rng, pert.push != 0.0) {
            (Some(r), true) => {
                let at = r.random_range(1..=last_push_step(max_steps));
                let sign = if r.random::<bool>() { 1.0 } else { -1.0 };
                Some((at, sign * pert.push))
            }
            _ => None,
        };
        let noise = match &rng {
            Some(r) if pert.noise_sigma != 0.0 => Some(Normals::of(seed, episode, r)),
            _ => None,
        };
        let push_at = base.push_axis().and_then(|a| base.component(a));
        PerturbedPlant {
            plant: base.scaled(pert),
            force: pert.force,
            delay: pert.delay as usize,
            queue: VecDeque::with_capacity(pert.delay as usize + 1),
            noise_sigma: pert.noise_sigma,
            noise,
            push: push.filter(|_| push_at.is_some()),
            push_at: push_at.unwrap_or(0),
            state: s0,
            t: 0,
            goal: GoalTracker::default(),
            ret: 0.0,
        }
    }

    /// The plant, perturbed.
    pub fn plant(&self) -> &P {
        &self.plant
    }
    /// The true state.
    pub fn state(&self) -> &P::State {
        &self.state
    }

    /// The step whose observation this episode's push lands on (counted from 1, as drawn), while
    /// it is still to come.
    pub fn push_step(&self) -> Option<u32> {
        self.push.map(|(at, _)| at)
    }

    /// This episode carried on from `twin`: the same episode without its push (neither draws
    /// noise), some steps in and before this episode's push lands. Until its push lands, an
    /// episode without noise is its unpushed twin step for step — the push is its only
    /// difference, and its draws were taken when it was made — so the result is this episode
    /// at `twin`'s step: `twin`'s state, clock and waiting actions, with this push still to come.
    ///
    /// # Panics
    /// If either draws noise, `twin` has a push, or the push has passed (and, in debug builds,
    /// if their plants differ).
    pub fn resumed_from(&self, twin: &PerturbedPlant<P>) -> PerturbedPlant<P> {
        assert!(self.noise.is_none() && twin.noise.is_none() && twin.push.is_none(), "not noise-free twins");
        // Checked in debug builds only: the scheduler pairs episodes by their perturbations'
        // bits, so their plants agree by construction (and `==` would refuse a NaN factor).
        debug_assert!(
            self.plant == twin.plant && self.force == twin.force && self.delay == twin.delay,
            "not the same plant"
        );
        assert!(self.push.is_none_or(|(at, _)| twin.t < at), "the push has landed by step {}", twin.t);
        PerturbedPlant { push: self.push, ..twin.clone() }
    }

    /// What the controller sees before the next step: the push (if it is due) is applied first,
    /// then the state is returned with fresh sensor noise (σ = 0: the state itself).
    pub fn observe(&mut self) -> P::State {
        if let Some((at, dv)) = self.push {
            if at == self.t + 1 {
                self.state[self.push_at] += dv;
                self.push = None;
            }
        }
        match &mut self.noise {
            Some(z) => {
                let sigma = self.noise_sigma;
                let mut o = self.state;
                for v in o.as_mut().iter_mut() {
                    *v += sigma * z.draw();
                }
                o
            }
            None => self.state,
        }
    }

    /// Apply the controller's choice for the last observation (after the delay) for one step;
    /// `true` when the new state is terminal under the plant's test.
    pub fn step(&mut self, chosen: Action) -> bool {
        let input = self.applied_input(chosen);
        let prepared = self.plant.prepare(&self.state);
        self.step_with(input, prepared)
    }

    /// [`PerturbedPlant::step`] on the plant of every item of `items` (`plant` reaches it) with
    /// the matching action of `actions`, each one's termination appended to `terminal`: the same
    /// operations on each plant, in two passes — every plant's input and [`Plant::prepare`] first
    /// (into `prepared`: the cart-pole's sin θ and cos θ), then the arithmetic. The second pass
    /// has no call in it, so the processor overlaps many plants' chains of dependent divisions;
    /// stepped one at a time, the library's sine and cosine stood between one plant's chain and
    /// the next.
    pub fn step_all<T>(
        items: &mut [T],
        plant: impl Fn(&mut T) -> &mut PerturbedPlant<P>,
        actions: &[Action],
        terminal: &mut Vec<bool>,
        prepared: &mut Vec<(f64, P::Prepared)>,
    ) {
        prepared.clear();
        prepared.extend(items.iter_mut().zip(actions).map(|(item, &a)| {
            let p = plant(item);
            let input = p.applied_input(a);
            (input, p.plant.prepare(&p.state))
        }));
        terminal.extend(
            items
                .iter_mut()
                .zip(prepared.iter())
                .map(|(item, &(input, pre))| plant(item).step_with(input, pre)),
        );
    }

    /// The input of this step: the action chosen `delay` steps ago (see the module doc).
    #[inline(always)]
    fn applied_input(&mut self, chosen: Action) -> f64 {
        let applied = if self.delay == 0 {
            chosen
        } else {
            if self.queue.is_empty() {
                self.queue.extend(std::iter::repeat_n(chosen, self.delay));
            }
            self.queue.push_back(chosen);
            self.queue.pop_front().unwrap_or(chosen)
        };
        match applied {
            Action::Discrete(_) => self.plant.input(applied),
            Action::Force(f) => f * self.force,
        }
    }

    /// Whether the episode, once over (a step ended it, or the step limit did), met the plant's
    /// goal ([`crate::Goal`]); under [`crate::Goal::Survive`], that its last state is not
    /// terminal.
    pub fn succeeded(&self) -> bool {
        self.goal.succeeded(self.plant.goal(), self.plant.terminated(&self.state))
    }
    /// The step the plant's goal was reached on ([`GoalTracker::arrived`]).
    pub fn arrived(&self) -> Option<u32> {
        self.goal.arrived()
    }
    /// The plant's rewards so far, each of the step's true states and applied input.
    pub fn ret(&self) -> f64 {
        self.ret
    }

    /// The step under `input`, given [`Plant::prepare`] of the current state; `true` when the
    /// new state is terminal.
    #[inline(always)]
    fn step_with(&mut self, input: f64, prepared: P::Prepared) -> bool {
        let next = self.plant.step_prepared(&self.state, input, prepared);
        self.t += 1;
        let terminated = self.plant.terminated(&next);
        self.ret += self.plant.reward(&self.state, &next, input, terminated);
        self.state = next;
        self.goal.after_step(&self.plant, &self.state, self.t, terminated)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cartpole::{CartPole, Params, State};
    use crate::checks::reference_traj::reference_cases;

    fn bits(s: &State) -> [u64; 4] {
        s.map(f64::to_bits)
    }

    /// Nominal factors, driven by the recorded actions: every state after every step and every
    /// termination flag equal gymnasium's CartPole-v1 bit for bit, with and without the random
    /// stream being present (a seed is given, but σ = 0 and a = 0 draw nothing).
    #[test]
    fn nominal_is_cartpole_v1_bit_for_bit() {
        let cases = reference_cases().unwrap();
        assert!(cases.len() >= 5);
        for c in &cases {
            let mut plant =
                PerturbedPlant::new(&Perturbation::default(), &CartPole::default(), c.init, 7, 0, 500);
            for (t, &a) in c.actions.iter().enumerate() {
                assert_eq!(bits(&plant.observe()), bits(plant.state()), "{} step {t}", c.name);
                let terminal = plant.step(Action::Discrete(a));
                assert_eq!(bits(plant.state()), bits(&c.states[t]), "{} step {t}", c.name);
                assert_eq!(terminal, c.terminated[t], "{} step {t}", c.name);
            }
        }
    }

    /// A delay of k applies the first choice k + 1 times, then each choice k steps late: the
    /// same states as the nominal plant driven by the shifted action list.
    #[test]
    fn delay_shifts_the_actions() {
        let c = &reference_cases().unwrap()[0];
        for k in [1u32, 3] {
            let pert = Perturbation { delay: k, ..Perturbation::default() };
            let mut late = PerturbedPlant::new(&pert, &CartPole::default(), c.init, 0, 0, 500);
            let mut nominal =
                PerturbedPlant::new(&Perturbation::default(), &CartPole::default(), c.init, 0, 0, 500);
            for t in 0..60 {
                late.observe();
                late.step(Action::Discrete(c.actions[t]));
                let shifted = c.actions[t.saturating_sub(k as usize)];
                nominal.step(Action::Discrete(shifted));
                assert_eq!(bits(late.state()), bits(nominal.state()), "k {k} step {t}");
            }
        }
    }

    /// Factors reach the constants (and 1.0 leaves them as CartPole-v1 writes them); noise is
    /// on the observation only, the same draws at every σ; the push lands once, at the drawn
    /// step, in the first half of the episode.
    #[test]
    fn factors_noise_and_push_do_what_they_say() {
        assert_eq!(Perturbation::default().params(), Params::default());
        let p = Perturbation {
            length: 2.0,
            masspole: 3.0,
            masscart: 0.5,
            gravity: 0.5,
            force: 0.25,
            ..Default::default()
        }
        .params();
        assert_eq!(
            (p.length, p.masspole, p.masscart, p.gravity, p.force_mag),
            (1.0, 0.30000000000000004, 0.5, 4.9, 2.5)
        );
        assert_eq!((p.total_mass, p.polemass_length), (0.30000000000000004 + 0.5, 0.30000000000000004 * 1.0));

        let noisy = |sigma: f64| {
            let pert = Perturbation { noise_sigma: sigma, ..Default::default() };
            let mut plant = PerturbedPlant::new(&pert, &CartPole::default(), [0.0; 4], 3, 5, 500);
            let o = plant.observe();
            (o, *plant.state())
        };
        let (o1, s1) = noisy(0.1);
        let (o2, _) = noisy(0.2);
        assert_eq!(bits(&s1), bits(&[0.0; 4]));
        for i in 0..4 {
            assert!(o1[i] != 0.0 && (o2[i] - 2.0 * o1[i]).abs() < 1e-15, "{o1:?} {o2:?}");
        }

        let pert = Perturbation { push: 0.7, ..Default::default() };
        let mut plant = PerturbedPlant::new(&pert, &CartPole::default(), [0.0; 4], 3, 5, 500);
        let mut jumps = Vec::new();
        for t in 1..=500u32 {
            let before = plant.state()[3];
            let seen = plant.observe()[3];
            if seen != before {
                jumps.push((t, seen - before));
            }
            plant.step(Action::Discrete((t % 2) as u8));
        }
        assert_eq!(jumps.len(), 1, "{jumps:?}");
        assert!(jumps[0].0 <= 250 && (jumps[0].1.abs() - 0.7).abs() < 1e-12, "{jumps:?}");
    }

    /// The observations read from the shared table of normals equal those of drawing each
    /// normal from the episode's own stream (what the plant did before the table), bit for bit,
    /// over a whole 500-step episode (2000 normals, many table blocks), with and without a push
    /// drawn first, for two episodes and two seeds, each plant built twice (the second reads
    /// what the first drew).
    #[test]
    fn noise_is_the_streams_own_draws() {
        for (seed, episode, push) in [(0u64, 0u32, 0.0), (0, 17, 0.4), (11, 3, 0.0), (11, 3, 0.4)] {
            let pert = Perturbation { noise_sigma: 0.05, push, ..Default::default() };
            for _ in 0..2 {
                let mut r = stream(seed, Stream::Perturbed(episode));
                let at = if push != 0.0 {
                    let at: u32 = r.random_range(1..=250);
                    let sign = if r.random::<bool>() { 1.0 } else { -1.0 };
                    Some((at, sign * push))
                } else {
                    None
                };
                let mut plant =
                    PerturbedPlant::new(&pert, &CartPole::default(), [0.01; 4], seed, episode, 500);
                assert_eq!(plant.push, at);
                for t in 0..500u32 {
                    let seen = plant.observe();
                    let s = *plant.state();
                    for i in 0..4 {
                        let want = s[i] + 0.05 * polebench_core::rng::standard_normal(&mut r);
                        assert_eq!(
                            seen[i].to_bits(),
                            want.to_bits(),
                            "seed {seed} episode {episode} step {t}"
                        );
                    }
                    plant.step(Action::Discrete((t % 2) as u8));
                }
            }
        }
    }

    /// A pushed episode resumed from its unpushed twin at any step before its push lands —
    /// with a delay (the waiting actions come from the twin) and without, for pushes early and
    /// late — is, from there to the end, the episode stepped alone from the start: the same
    /// observation and true state at every step, bit for bit, and the same termination.
    /// Resuming once the push has landed is refused.
    #[test]
    fn a_pushed_episode_resumed_from_its_twin_is_the_episode_itself() {
        // Actions from the observation alone (a push-sensitive law), so a wrong state shows.
        let law = |o: &State| Action::Discrete((o[2] + 0.3 * o[3] > 0.0) as u8);
        let base = CartPole::default();
        let mut resumed_steps = 0;
        for (delay, episode) in [(0u32, 0u32), (0, 9), (2, 4), (3, 31)] {
            let pushed = Perturbation { push: 0.9, delay, ..Default::default() };
            let twin_pert = Perturbation { push: 0.0, ..pushed };
            let make = |p: &Perturbation| PerturbedPlant::new(p, &base, [0.02; 4], 5, episode, 500);
            let at = make(&pushed).push_step().unwrap();
            for from in [0, at / 2, at - 1] {
                let (mut alone, mut twin) = (make(&pushed), make(&twin_pert));
                for _ in 0..from {
                    let (a, b) = (law(&alone.observe()), law(&twin.observe()));
                    assert_eq!(alone.step(a), twin.step(b));
                }
                let mut resumed = make(&pushed).resumed_from(&twin);
                for t in from..500 {
                    let (o, r) = (alone.observe(), resumed.observe());
                    assert_eq!(bits(&o), bits(&r), "delay {delay} episode {episode} from {from} step {t}");
                    let (a, b) = (alone.step(law(&o)), resumed.step(law(&r)));
                    assert_eq!(bits(alone.state()), bits(resumed.state()));
                    assert_eq!(a, b);
                    resumed_steps += 1;
                    if a {
                        break;
                    }
                }
            }
            // Past the push, the twin is not this episode any more.
            let mut twin = make(&twin_pert);
            for _ in 0..at {
                let a = law(&twin.observe());
                twin.step(a);
            }
            let late = std::panic::catch_unwind(|| make(&pushed).resumed_from(&twin));
            assert!(late.is_err(), "resumed after the push landed");
        }
        assert!(resumed_steps > 1000, "{resumed_steps} steps compared");
    }
}
