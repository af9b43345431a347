//! What PPO trains: the actor, the critic and the policy head ([`Policy`]), the observation the
//! networks read, and the greedy policy as a [`Controller`].

use super::config::Config;
use super::head::{self, PolicyHead};
use super::plant_io::obs_dim;
use crate::nn::init::orthogonal_mlp;
use crate::nn::Mlp;
use polebench_control::Controller;
use polebench_core::rng::{stream, Stream};
use polebench_core::Result;
use polebench_plants::cartpole::State;
use polebench_plants::{Action, Plant, StateVector};

/// The cart-pole's observation width: the full state `[x, ẋ, θ, θ̇]`, cast to f32.
pub const OBS_DIM: usize = 4;

/// The widest observation a policy reads (its single-state forward works on the stack).
pub const MAX_OBS_DIM: usize = 16;

/// Cast a state to the network's input: the observation of every plant whose observation is
/// its state (the default [`polebench_plants::Plant::observe`]).
#[inline]
pub fn to_obs(s: &[f64], out: &mut [f32]) {
    for (o, v) in out.iter_mut().zip(s) {
        *o = *v as f32;
    }
}

/// A trained (or loaded) policy: actor, critic and head. Acts greedily as a [`Controller`].
pub struct Policy {
    pub actor: Mlp<f32>,
    pub critic: Mlp<f32>,
    pub head: Box<dyn PolicyHead<f32>>,
    pub config: Config,
    pub seed: u64,
}

impl Clone for Policy {
    fn clone(&self) -> Self {
        let mut head = head::of(&self.config);
        head.params_mut().copy_from_slice(self.head.params());
        Policy {
            actor: self.actor.clone(),
            critic: self.critic.clone(),
            head,
            config: self.config.clone(),
            seed: self.seed,
        }
    }
}

impl std::fmt::Debug for Policy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Policy {{ seed: {}, actor: {:?}, head: {} }}",
            self.seed,
            self.actor.sizes(),
            self.head.spec()
        )
    }
}

impl Policy {
    /// Freshly initialised networks for `config` under `seed` on the observation of the plant it
    /// names ([`Policy::init_for`]).
    pub fn init(config: &Config, seed: u64) -> Self {
        Policy::init_for(config, seed, obs_dim(config.plant))
    }

    /// Freshly initialised networks for `config` under `seed` reading `obs_dim` inputs
    /// (orthogonal, from `Stream::Init`): actor first (gain √2, head 0.01), then critic (gain √2,
    /// head 1.0).
    pub fn init_for(config: &Config, seed: u64, obs_dim: usize) -> Self {
        let head = head::of(config);
        let mut rng = stream(seed, Stream::Init);
        let (actor_sizes, critic_sizes) = Policy::layer_sizes_for(config, obs_dim);
        let g = std::f64::consts::SQRT_2;
        let actor = orthogonal_mlp(&actor_sizes, g, 0.01, &mut rng);
        let critic = orthogonal_mlp(&critic_sizes, g, 1.0, &mut rng);
        Policy { actor, critic, head, config: config.clone(), seed }
    }

    /// All-zero networks of the widths `config` declares (a loader fills them in), built
    /// without drawing an initialisation.
    pub fn zeros(config: &Config, seed: u64) -> Self {
        let (actor_sizes, critic_sizes) = Policy::layer_sizes(config);
        Policy {
            actor: Mlp::zeros(&actor_sizes),
            critic: Mlp::zeros(&critic_sizes),
            head: head::of(config),
            config: config.clone(),
            seed,
        }
    }

    /// The layer widths `config` declares on the observation of the plant it names, input
    /// first: (actor, critic).
    pub fn layer_sizes(config: &Config) -> (Vec<usize>, Vec<usize>) {
        Policy::layer_sizes_for(config, obs_dim(config.plant))
    }

    /// The layer widths `config` declares on `obs_dim` inputs, input first: (actor, critic).
    pub fn layer_sizes_for(config: &Config, obs_dim: usize) -> (Vec<usize>, Vec<usize>) {
        let outputs = head::of(config).n_outputs();
        let mut sizes = vec![obs_dim];
        sizes.extend(&config.hidden);
        let mut actor_sizes = sizes.clone();
        actor_sizes.push(outputs);
        sizes.push(1);
        (actor_sizes, sizes)
    }

    /// The width of the observation the networks read.
    pub fn obs_dim(&self) -> usize {
        self.actor.sizes()[0]
    }

    /// The greedy action for a state, stored-action form.
    pub fn greedy(&self, s: &[f64], action: &mut [f32]) {
        let mut obs = [0.0f32; MAX_OBS_DIM];
        let obs = &mut obs[..self.obs_dim()];
        to_obs(s, obs);
        let mut out = [0.0f32; 64];
        self.actor.forward_one(obs, &mut out);
        self.head.greedy(&out[..self.head.n_outputs()], action);
    }

    /// The critic's value of a state.
    pub fn value(&self, s: &[f64]) -> f32 {
        let mut obs = [0.0f32; MAX_OBS_DIM];
        let obs = &mut obs[..self.obs_dim()];
        to_obs(s, obs);
        let mut v = [0.0f32];
        self.critic.forward_one(obs, &mut v);
        v[0]
    }

    /// The greedy action for a state, as a controller's action.
    fn act_on(&self, s: &[f64]) -> Action {
        let mut obs = [0.0f32; MAX_OBS_DIM];
        let obs = &mut obs[..self.obs_dim()];
        to_obs(s, obs);
        self.act_obs(obs)
    }

    /// The greedy action for an observation, as a controller's action.
    fn act_obs(&self, obs: &[f32]) -> Action {
        let mut out = [0.0f32; 64];
        self.actor.forward_one(obs, &mut out);
        let mut a = [0.0f32; 8];
        let ad = self.head.action_dim();
        self.head.greedy(&out[..self.head.n_outputs()], &mut a[..ad]);
        self.head.to_control(&a[..ad])
    }

    /// Every state of a batch through one batched forward ([`Mlp::forward_rows`], bit-identical
    /// per row to the `forward_one` that [`Policy::act_on`] uses), then the same greedy readout.
    fn act_batch_on<S: StateVector>(&self, states: &[S], out: &mut [Action]) {
        let d = self.obs_dim();
        let mut obs = vec![0.0f32; states.len() * d];
        for (s, o) in states.iter().zip(obs.chunks_exact_mut(d)) {
            to_obs(s.as_ref(), o);
        }
        self.act_obs_batch(&obs, out);
    }

    /// [`Policy::act_obs`] for `out.len()` observations laid end to end, in one batched forward.
    fn act_obs_batch(&self, obs: &[f32], out: &mut [Action]) {
        let (w, ad) = (self.head.n_outputs(), self.head.action_dim());
        self.actor.forward_rows_pooled(obs, out.len(), |y| {
            let mut a = [0.0f32; 8];
            for (row, act) in y.chunks_exact(w).zip(out.iter_mut()) {
                self.head.greedy(row, &mut a[..ad]);
                *act = self.head.to_control(&a[..ad]);
            }
        });
    }
}

impl Controller for Policy {
    fn name(&self) -> String {
        format!("PPO seed {}", self.seed)
    }
    fn act(&self, s: &State) -> Action {
        self.act_on(s)
    }
    fn act_batch(&self, states: &[State], out: &mut [Action]) -> Result<()> {
        self.act_batch_on(states, out);
        Ok(())
    }
}

/// A policy acting greedily on the state of any plant whose observation is its state (the
/// default [`polebench_plants::Plant::observe`]): what measures a policy trained on such a plant.
/// A plant that observes something else (Pendulum-v1, Acrobot-v1) needs [`Observing`].
pub struct Greedy<'a>(pub &'a Policy);

impl<S: StateVector> Controller<S> for Greedy<'_> {
    fn name(&self) -> String {
        format!("PPO seed {}", self.0.seed)
    }
    fn act(&self, s: &S) -> Action {
        self.0.act_on(s.as_ref())
    }
    fn act_batch(&self, states: &[S], out: &mut [Action]) -> Result<()> {
        self.0.act_batch_on(states, out);
        Ok(())
    }
}

/// A policy acting greedily on what `plant` observes of each state ([`Plant::observe`]): what
/// measures a policy trained on a plant whose observation is not its state (Pendulum-v1's
/// [cos θ, sin θ, θ̇], Acrobot-v1's six components).
pub struct Observing<'a, P: Plant> {
    pub policy: &'a Policy,
    pub plant: &'a P,
}

impl<P: Plant> Controller<P::State> for Observing<'_, P> {
    fn name(&self) -> String {
        format!("PPO seed {}", self.policy.seed)
    }
    fn act(&self, s: &P::State) -> Action {
        let mut obs = [0.0f32; MAX_OBS_DIM];
        let obs = &mut obs[..self.policy.obs_dim()];
        self.plant.observe(s, obs);
        self.policy.act_obs(obs)
    }
    fn act_batch(&self, states: &[P::State], out: &mut [Action]) -> Result<()> {
        let d = self.policy.obs_dim();
        let mut obs = vec![0.0f32; states.len() * d];
        for (s, o) in states.iter().zip(obs.chunks_exact_mut(d)) {
            self.plant.observe(s, o);
        }
        self.policy.act_obs_batch(&obs, out);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ppo::plant::defaults;
    use crate::ppo::Family;
    use polebench_plants::pendulum::Pendulum;
    use polebench_plants::PlantId;

    /// The pendulum's policy reads [cos θ, sin θ, θ̇], not the state [θ, θ̇] cast.
    #[test]
    fn observing_acts_on_the_plant_observation_one_by_one_and_batched() {
        let mut p = Policy::init(&defaults(PlantId::Pendulum, Family::Continuous).unwrap(), 5);
        // A mean that is not near zero everywhere, so different inputs give different actions.
        for (i, v) in p.actor.params_mut().iter_mut().enumerate() {
            *v += (i as f32 * 0.71).sin() * 0.3;
        }
        let plant = Pendulum::default();
        let c = Observing { policy: &p, plant: &plant };
        let states = [[3.0, 0.5], [-3.0, -0.5], [0.1, 7.0], [-1.2, 0.0]];
        let mut batch = vec![Action::Discrete(0); states.len()];
        c.act_batch(&states, &mut batch).unwrap();
        for (s, b) in states.iter().zip(&batch) {
            let obs = [s[0].cos() as f32, s[0].sin() as f32, s[1] as f32];
            let mut out = [0.0f32; 1];
            p.actor.forward_one(&obs, &mut out);
            let want = Action::Force(2.0 * (out[0] as f64).clamp(-1.0, 1.0));
            assert_eq!(c.act(s), want, "{s:?}");
            assert_eq!(*b, want, "{s:?}");
        }
        // θ = ±3 are 0.28 rad apart through the wrap: the observation sees it, the cast state not.
        assert_ne!(Greedy(&p).act(&states[0]), c.act(&states[0]));
    }
}
