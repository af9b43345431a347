//! What PPO trains: the actor, the critic and the policy head ([`Policy`]), the observation the
//! networks read, and the greedy policy as a [`Controller`].

use super::config::Config;
use super::head::{self, PolicyHead};
use crate::nn::init::orthogonal_mlp;
use crate::nn::Mlp;
use polebench_control::Controller;
use polebench_core::rng::{stream, Stream};
use polebench_core::Result;
use polebench_plants::cartpole::State;
use polebench_plants::Action;

/// Observation width: the full state `[x, ẋ, θ, θ̇]`, cast to f32.
pub const OBS_DIM: usize = 4;

/// Cast a state to the network's input.
#[inline]
pub fn to_obs(s: &polebench_plants::cartpole::State, out: &mut [f32]) {
    for i in 0..OBS_DIM {
        out[i] = s[i] as f32;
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
        let mut head = head::from_config(&self.config.head);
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
    /// Freshly initialised networks for `config` under `seed` (orthogonal, from `Stream::Init`):
    /// actor first (gain √2, head 0.01), then critic (gain √2, head 1.0).
    pub fn init(config: &Config, seed: u64) -> Self {
        let head = head::from_config(&config.head);
        let mut rng = stream(seed, Stream::Init);
        let (actor_sizes, critic_sizes) = Policy::layer_sizes(config);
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
            head: head::from_config(&config.head),
            config: config.clone(),
            seed,
        }
    }

    /// The layer widths `config` declares, input first: (actor, critic).
    pub fn layer_sizes(config: &Config) -> (Vec<usize>, Vec<usize>) {
        let outputs = head::from_config(&config.head).n_outputs();
        let mut sizes = vec![OBS_DIM];
        sizes.extend(&config.hidden);
        let mut actor_sizes = sizes.clone();
        actor_sizes.push(outputs);
        sizes.push(1);
        (actor_sizes, sizes)
    }

    /// The greedy action for a state, stored-action form.
    pub fn greedy(&self, s: &State, action: &mut [f32]) {
        let mut obs = [0.0f32; OBS_DIM];
        to_obs(s, &mut obs);
        let mut out = [0.0f32; 64];
        self.actor.forward_one(&obs, &mut out);
        self.head.greedy(&out[..self.head.n_outputs()], action);
    }

    /// The critic's value of a state.
    pub fn value(&self, s: &State) -> f32 {
        let mut obs = [0.0f32; OBS_DIM];
        to_obs(s, &mut obs);
        let mut v = [0.0f32];
        self.critic.forward_one(&obs, &mut v);
        v[0]
    }
}

impl Controller for Policy {
    fn name(&self) -> String {
        format!("PPO seed {}", self.seed)
    }
    fn act(&self, s: &State) -> Action {
        let mut a = [0.0f32; 8];
        let ad = self.head.action_dim();
        self.greedy(s, &mut a[..ad]);
        self.head.to_control(&a[..ad])
    }
    /// All states through one batched forward ([`Mlp::forward_rows`], bit-identical per row to
    /// the `forward_one` that [`Policy::act`] uses), then the same greedy readout.
    fn act_batch(&self, states: &[State], out: &mut [Action]) -> Result<()> {
        let mut obs = Vec::with_capacity(states.len() * OBS_DIM);
        for s in states {
            let mut o = [0.0f32; OBS_DIM];
            to_obs(s, &mut o);
            obs.extend_from_slice(&o);
        }
        let (w, ad) = (self.head.n_outputs(), self.head.action_dim());
        self.actor.forward_rows_pooled(&obs, states.len(), |y| {
            let mut a = [0.0f32; 8];
            for (row, act) in y.chunks_exact(w).zip(out.iter_mut()) {
                self.head.greedy(row, &mut a[..ad]);
                *act = self.head.to_control(&a[..ad]);
            }
        });
        Ok(())
    }
}
