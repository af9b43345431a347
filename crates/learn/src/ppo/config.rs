//! Every PPO hyperparameter and switch, as one serde struct. The defaults are the study's
//! adopted configuration; a TOML file may override any subset, unknown keys are rejected and
//! [`Config::validate`] refuses NaN and out-of-range values with a message naming the key.
//!
//! Every size and count has a bound, checked by [`Config::validate`] before anything is
//! allocated or trained (the constants are in [`bounds`]): a config file cannot make a run
//! allocate without limit or run for ever.
//!
//! | key | bound |
//! |---|---|
//! | `num_envs` | 1 ..= 4096 |
//! | `num_steps` | 1 ..= 65 536 |
//! | `num_envs × num_steps` (the batch) | ≤ 262 144 transitions |
//! | `budget` | one batch ..= 2³⁰ steps, and `budget / batch` ≤ 2²⁰ updates |
//! | `window` | 1 ..= 100 000 episodes |
//! | `eval_episodes` | 1 ..= 10 000 |
//! | `max_episode_steps` | 1 ..= 100 000, and `eval_episodes × max_episode_steps` ≤ 10⁷ |
//! | `epochs` | 1 ..= 100 |
//! | `minibatches` | 1 ..= batch, dividing it |
//! | `hidden` | 1 ..= 8 layers of widths 1 ..= 1024, and max(batch, eval_episodes) × Σ widths ≤ 2²⁵ activations |
//! | `head` | categorical n 2 ..= 64; gaussian dim 1, `init_log_std` in [−20, 2] |
//! | `init` | finite, each component within ±1000 |
//! | `curriculum.min_episodes`, `curriculum.window` | 1 ..= 100 000 |
//! | `nominal_check.episodes` | 1 ..= 4096 |
//!
//! Each knob is declared once, here: the ablation switches in [`Ablations`] (which the config
//! file, `polebench train`'s flags and the study plan all embed), what a front end may switch in
//! [`Switches`], and the choice types [`Family`] and [`Engine`], which are also the command
//! line's values.

use super::bounds;
use polebench_core::{Error, Result};
use polebench_plants::cartpole::{InitDist, Integrator};
use polebench_plants::PlantId;
use serde::{Deserialize, Serialize};

/// Which policy head turns actor outputs into actions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum HeadConfig {
    /// Softmax over `n` discrete actions (CartPole: 2, push −x / push +x).
    Categorical { n: usize },
    /// Normal(μ(s), σ) per action dimension, μ from the actor and log σ a free, state-independent
    /// parameter starting at `init_log_std`. The draw u acts as `force_mag · clip(u, −1, 1)`
    /// (the study's head), or as `force_mag · tanh(u)` with the change-of-variables correction in
    /// log π when `tanh_squash` is set.
    Gaussian {
        dim: usize,
        init_log_std: f64,
        #[serde(default)]
        tanh_squash: bool,
    },
}

/// Which simulator advances the plant during training and evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// polebench's own plant with the configuration's integrator.
    #[default]
    Rust,
    /// MuJoCo's `mj_step` on the built-in cart-pole model (cargo feature `mujoco`; semi-implicit).
    Mujoco,
}

/// The study's two families: which action space PPO trains (and a controller is run) on, and
/// on which plant.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum Family {
    /// Two actions of ±10 N (a categorical head) on CartPole-v1's explicit-Euler plant.
    Discrete,
    /// A force in [−10, 10] N (a Gaussian head) on the semi-implicit Euler plant MuJoCo steps.
    Continuous,
}

impl Family {
    pub fn as_str(self) -> &'static str {
        match self {
            Family::Discrete => polebench_core::rundir::DISCRETE,
            Family::Continuous => polebench_core::rundir::CONTINUOUS,
        }
    }

    /// The integrator of this family's plant.
    pub fn integrator(self) -> polebench_plants::cartpole::Integrator {
        Config::of_family(self).integrator
    }
}

/// The switches that turn off one of PPO's four ingredients each: the study's ablations. The
/// field names are the config file's keys, the study plan's columns and (as `--no-gae`, …)
/// `polebench train`'s flags; the doc comments are the flags' help.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::Args)]
#[serde(default)]
pub struct Ablations {
    /// No GAE: λ = 1 (Monte-Carlo advantages).
    #[arg(long)]
    pub no_gae: bool,
    /// No advantage normalisation: raw advantages in the loss.
    #[arg(long)]
    pub no_adv_norm: bool,
    /// No ratio clipping: the unclipped surrogate objective.
    #[arg(long)]
    pub no_clip: bool,
    /// No multi-epoch minibatching: one epoch over one full-batch minibatch.
    #[arg(long)]
    pub no_multi_epoch: bool,
    /// No truncation bootstrap: a step cut by the time limit earns its reward only, as if the
    /// episode had failed there (the same as `truncation_bootstrap = false`).
    // Left out of the serialised form when off, so configurations, checkpoints and run files
    // written before the switch existed are byte-for-byte unchanged.
    #[arg(long)]
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub no_bootstrap: bool,
}

impl Ablations {
    /// Every switch that is on in either.
    pub fn union(self, other: Ablations) -> Ablations {
        Ablations {
            no_gae: self.no_gae || other.no_gae,
            no_adv_norm: self.no_adv_norm || other.no_adv_norm,
            no_clip: self.no_clip || other.no_clip,
            no_multi_epoch: self.no_multi_epoch || other.no_multi_epoch,
            no_bootstrap: self.no_bootstrap || other.no_bootstrap,
        }
    }
}

/// What a front end or a study configuration switches on top of a family's defaults: the
/// ablations and the Gaussian head's tanh squashing. Embedded in `polebench train`'s flags and
/// in the study plan's configurations (serialised flat, `tanh_squash` only when set).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::Args)]
pub struct Switches {
    #[serde(flatten)]
    #[command(flatten)]
    pub ablations: Ablations,
    /// Continuous family: squash the Gaussian draw with tanh (change-of-variables log π)
    /// instead of clipping it at the actuator.
    #[arg(long)]
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub tanh_squash: bool,
}

impl Engine {
    pub fn is_rust(&self) -> bool {
        *self == Engine::Rust
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Engine::Rust => "rust",
            Engine::Mujoco => "mujoco",
        }
    }
}

impl Default for HeadConfig {
    fn default() -> Self {
        HeadConfig::Categorical { n: 2 }
    }
}

/// A PPO run's configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Parallel environments per rollout.
    pub num_envs: usize,
    /// Steps per environment per rollout (batch = `num_envs · num_steps`).
    pub num_steps: usize,
    /// Environment-step budget; the run does `budget / batch` updates.
    pub budget: u64,
    /// Mean return over the last `window` finished episodes that counts as solved.
    pub threshold: f64,
    /// Episodes in the moving window for the threshold.
    pub window: usize,
    /// Stop as soon as the threshold is reached (default: train to the budget, as the study).
    pub stop_at_threshold: bool,
    /// Greedy evaluation episodes after training.
    pub eval_episodes: usize,
    pub gamma: f64,
    pub gae_lambda: f64,
    pub lr: f64,
    pub anneal_lr: bool,
    pub epochs: usize,
    pub minibatches: usize,
    pub clip_eps: f64,
    pub ent_coef: f64,
    pub vf_coef: f64,
    pub max_grad_norm: f64,
    pub adam_eps: f64,
    /// Hidden widths of both the actor and the critic.
    pub hidden: Vec<usize>,
    pub head: HeadConfig,
    /// The ablation switches (serialised flat: `no_gae`, `no_adv_norm`, …).
    #[serde(flatten)]
    pub ablations: Ablations,
    /// Fold γ·V(s_final) into the reward of a truncated step (off only to show the bug).
    pub truncation_bootstrap: bool,
    /// Where training episodes start.
    pub init: InitDist,
    pub integrator: Integrator,
    pub max_episode_steps: u32,
    /// Left out of the serialised form when it is the Rust plant, so configurations (and the
    /// checkpoints and run files holding them) written before engines existed are unchanged.
    #[serde(skip_serializing_if = "Engine::is_rust")]
    pub engine: Engine,
    /// The training distribution beyond `init` (curriculum, pushes, nominal check), serialised
    /// flat and only when set; implemented outside `ppo` (see [`super::episodes`]).
    #[serde(flatten)]
    pub episodes: super::settings::Settings,
    /// The plant the run trains on (`plant = "pendulum"`); left out of the serialised form when
    /// it is the cart-pole (see [`super::plant_io::serde_name::is_cartpole`]).
    #[serde(
        with = "super::plant_io::serde_name",
        skip_serializing_if = "super::plant_io::serde_name::is_cartpole"
    )]
    pub plant: PlantId,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            num_envs: 8,
            num_steps: 128,
            budget: 150_000,
            threshold: 475.0,
            window: 100,
            stop_at_threshold: false,
            eval_episodes: 100,
            gamma: 0.99,
            gae_lambda: 0.95,
            lr: 2e-3,
            anneal_lr: true,
            epochs: 10,
            minibatches: 4,
            clip_eps: 0.2,
            ent_coef: 0.01,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            adam_eps: 1e-5,
            hidden: vec![64, 64],
            head: HeadConfig::default(),
            ablations: Ablations::default(),
            truncation_bootstrap: true,
            init: InitDist::default(),
            integrator: Integrator::Explicit,
            max_episode_steps: polebench_plants::cartpole::env::MAX_EPISODE_STEPS,
            engine: Engine::Rust,
            episodes: super::settings::Settings::default(),
            plant: PlantId::CartPole,
        }
    }
}

impl Config {
    /// The continuous family (the write-up's step 6): the Gaussian head with log σ from −1,
    /// MuJoCo's semi-implicit Euler, and no entropy bonus (Gaussian differential entropy is
    /// unbounded below, so a bonus pushes σ up without a floor). Everything else as the
    /// discrete study.
    pub fn continuous() -> Config {
        Config::continuous_from(&Config::default())
    }

    /// The defaults of `family`.
    pub fn of_family(family: Family) -> Config {
        match family {
            Family::Discrete => Config::default(),
            Family::Continuous => Config::continuous(),
        }
    }

    /// `base` with the three continuous-family changes applied (budget, widths, … kept).
    pub fn continuous_from(base: &Config) -> Config {
        Config {
            head: HeadConfig::Gaussian { dim: 1, init_log_std: -1.0, tanh_squash: false },
            integrator: Integrator::SemiImplicit,
            ent_coef: 0.0,
            ..base.clone()
        }
    }

    /// Parse TOML over `base` rather than over the discrete defaults: keys the file sets replace
    /// the base's, the rest stay (unknown keys are still an error).
    pub fn from_toml_over(base: &Config, text: &str, origin: &str) -> Result<Config> {
        let over: toml::Table = toml::from_str(text)
            .map_err(|e| Error::invalid(format!("config {origin}"), e.message().replace('\n', " ")))?;
        let mut merged = toml::Table::try_from(base)
            .map_err(|e| Error::invalid(format!("config {origin}"), format!("cannot merge: {e}")))?;
        for (k, v) in over {
            merged.insert(k, v);
        }
        Config::from_toml(&toml::to_string(&merged).expect("a table serialises"), origin)
    }
}

fn bad(key: &str, detail: String) -> Error {
    Error::invalid(format!("config key '{key}'"), detail)
}

fn in_range(key: &str, v: f64, lo: f64, hi: f64, lo_open: bool) -> Result<()> {
    let ok = v.is_finite() && v <= hi && if lo_open { v > lo } else { v >= lo };
    if ok {
        Ok(())
    } else {
        let l = if lo_open { "(" } else { "[" };
        let n = polebench_core::fmt::num;
        Err(bad(key, format!("{} is outside {l}{}, {}]", n(v), n(lo), n(hi))))
    }
}

impl Config {
    /// Parse a TOML file's text (unknown keys are an error), then validate.
    pub fn from_toml(text: &str, origin: &str) -> Result<Config> {
        let cfg: Config = toml::from_str(text).map_err(|e| {
            let msg = e.message().replace('\n', " ");
            // Quote the offending line so the key is named even when the message does not. An
            // unknown key is reported after the flattened sections had their say, without a
            // span: the message names it, and there is no line to quote.
            let place = e
                .span()
                .filter(|sp| !sp.is_empty())
                .map(|sp| {
                    let line_no = text[..sp.start.min(text.len())].matches('\n').count() + 1;
                    let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
                    format!(" at line {line_no} `{line}`")
                })
                .unwrap_or_default();
            Error::invalid(format!("config {origin}{place}"), msg)
        })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Read and parse a TOML config file.
    pub fn from_toml_file(path: &std::path::Path) -> Result<Config> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Config::from_toml(&text, &path.display().to_string())
    }

    /// An environment on this configuration's plant, with its starts and time limit, drawing
    /// its resets from `rng`.
    pub fn env(&self, rng: rand_chacha::ChaCha8Rng) -> polebench_plants::cartpole::Env {
        let mut e = polebench_plants::cartpole::Env::new(rng)
            .with_integrator(self.integrator)
            .with_init(self.init.clone());
        e.max_steps = self.max_episode_steps;
        e
    }

    /// Transitions per update.
    pub fn batch_size(&self) -> usize {
        self.num_envs * self.num_steps
    }
    /// Number of updates the budget allows (CleanRL's `total_timesteps // batch_size`).
    pub fn num_updates(&self) -> usize {
        (self.budget / self.batch_size() as u64) as usize
    }
    /// Whether a truncated step gets γ·V(s_final) added to its reward: `truncation_bootstrap`,
    /// unless the `no_bootstrap` ablation is on.
    pub fn bootstraps_truncation(&self) -> bool {
        self.truncation_bootstrap && !self.ablations.no_bootstrap
    }
    /// λ actually used (`no_gae` makes it 1: GAE(γ, 1) is the Monte-Carlo advantage).
    pub fn lambda(&self) -> f64 {
        if self.ablations.no_gae {
            1.0
        } else {
            self.gae_lambda
        }
    }
    /// `(epochs, minibatches)` actually used.
    pub fn schedule(&self) -> (usize, usize) {
        if self.ablations.no_multi_epoch {
            (1, 1)
        } else {
            (self.epochs, self.minibatches)
        }
    }

    /// Check every value; the error names the key and the allowed range ([`bounds`]).
    pub fn validate(&self) -> Result<()> {
        self.validate_sizes()?;
        self.validate_network()?;
        in_range("threshold", self.threshold, f64::MIN, f64::MAX, false)?;
        in_range("gamma", self.gamma, 0.0, 1.0, true)?;
        in_range("gae_lambda", self.gae_lambda, 0.0, 1.0, false)?;
        in_range("lr", self.lr, 0.0, 1.0, true)?;
        in_range("clip_eps", self.clip_eps, 0.0, 1.0, true)?;
        in_range("ent_coef", self.ent_coef, 0.0, 10.0, false)?;
        in_range("vf_coef", self.vf_coef, 0.0, 100.0, false)?;
        in_range("max_grad_norm", self.max_grad_norm, 0.0, 1e9, true)?;
        in_range("adam_eps", self.adam_eps, 0.0, 1.0, true)?;
        if self.engine == Engine::Mujoco && self.integrator != Integrator::SemiImplicit {
            return Err(bad(
                "engine",
                "mujoco steps with semi-implicit Euler; set integrator = \"semi-implicit\"".into(),
            ));
        }
        self.validate_init()?;
        self.episodes.validate()
    }

    /// The counts that size buffers and loops: each within its bound, and the products that
    /// decide an allocation or a run's length too. Checked in `u128`, so no product overflows.
    fn validate_sizes(&self) -> Result<()> {
        use bounds::*;
        within("num_envs", self.num_envs as u128, 1, NUM_ENVS as u128)?;
        within("num_steps", self.num_steps as u128, 1, NUM_STEPS as u128)?;
        within("window", self.window as u128, 1, WINDOW as u128)?;
        within("eval_episodes", self.eval_episodes as u128, 1, EVAL_EPISODES as u128)?;
        within("max_episode_steps", self.max_episode_steps as u128, 1, MAX_EPISODE_STEPS as u128)?;
        within("epochs", self.epochs as u128, 1, EPOCHS as u128)?;
        let batch = self.num_envs as u128 * self.num_steps as u128;
        if batch > BATCH as u128 {
            return Err(bad(
                "num_envs",
                format!("num_envs × num_steps = {batch} transitions per batch (at most {BATCH})"),
            ));
        }
        within("minibatches", self.minibatches as u128, 1, batch)?;
        if !batch.is_multiple_of(self.minibatches as u128) {
            return Err(bad(
                "minibatches",
                format!("{} does not divide the batch of {batch}", self.minibatches),
            ));
        }
        if (self.budget as u128) < batch {
            return Err(bad("budget", format!("{} is less than one batch ({batch})", self.budget)));
        }
        within("budget", self.budget as u128, batch, BUDGET as u128)?;
        if self.budget as u128 / batch > UPDATES as u128 {
            return Err(bad(
                "budget",
                format!("{} / batch {batch} is more than {UPDATES} updates", self.budget),
            ));
        }
        let eval_steps = self.eval_episodes as u128 * self.max_episode_steps as u128;
        if eval_steps > EVAL_STEPS as u128 {
            return Err(bad(
                "eval_episodes",
                format!("eval_episodes × max_episode_steps = {eval_steps} steps (at most {EVAL_STEPS})"),
            ));
        }
        Ok(())
    }

    /// The hidden widths and the head: the layer count, each width, and the activations a
    /// network holds for its widest batch (a full-batch minibatch, or every evaluation episode
    /// at once).
    fn validate_network(&self) -> Result<()> {
        use bounds::*;
        if self.hidden.is_empty()
            || self.hidden.len() > LAYERS
            || self.hidden.iter().any(|&w| w == 0 || w > WIDTH)
        {
            return Err(bad(
                "hidden",
                format!("{}: need 1..={LAYERS} layers of widths 1..={WIDTH}", short_list(&self.hidden)),
            ));
        }
        let rows = self.batch_size().max(self.eval_episodes) as u128;
        let activations = rows * self.hidden.iter().map(|&w| w as u128).sum::<u128>();
        if activations > ACTIVATIONS as u128 {
            return Err(bad(
                "hidden",
                format!(
                    "{rows} rows × total width {} = {activations} activations per network (at most {ACTIVATIONS}); use a smaller batch or narrower layers",
                    self.hidden.iter().sum::<usize>()
                ),
            ));
        }
        match self.head {
            HeadConfig::Categorical { n } if !(2..=64).contains(&n) => {
                Err(bad("head", format!("categorical n = {n} (expected 2..=64)")))
            }
            HeadConfig::Gaussian { dim, .. } if dim != 1 => {
                Err(bad("head", format!("gaussian dim = {dim} (the cart-pole has one actuator: 1)")))
            }
            HeadConfig::Gaussian { init_log_std, .. } => {
                in_range("init_log_std", init_log_std, -20.0, 2.0, false)
            }
            _ => Ok(()),
        }
    }

    /// The start distribution: finite, each component within ±[`bounds::INIT_ABS`].
    fn validate_init(&self) -> Result<()> {
        let ok = |v: f64| v.is_finite() && v.abs() <= bounds::INIT_ABS;
        match &self.init {
            InitDist::Uniform { low, high } => {
                for i in 0..4 {
                    if !(ok(low[i]) && ok(high[i]) && low[i] <= high[i]) {
                        return Err(bad(
                            "init",
                            format!(
                                "component {i}: need finite low ≤ high within ±{}, got {} .. {}",
                                bounds::INIT_ABS,
                                polebench_core::fmt::num(low[i]),
                                polebench_core::fmt::num(high[i])
                            ),
                        ));
                    }
                }
            }
            InitDist::Fixed(s) if !s.iter().all(|&v| ok(v)) => {
                return Err(bad(
                    "init",
                    format!(
                        "fixed state [{}]: need finite values within ±{}",
                        s.map(polebench_core::fmt::num).join(", "),
                        bounds::INIT_ABS
                    ),
                ))
            }
            _ => {}
        }
        Ok(())
    }
}

/// `v` in `lo..=hi`, or an error naming the key and the range.
fn within(key: &str, v: u128, lo: u128, hi: u128) -> Result<()> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(bad(key, format!("{v} is outside {lo}..={hi}")))
    }
}

/// A list for a message, shortened when long (a hostile file may hold millions of entries).
fn short_list(v: &[usize]) -> String {
    if v.len() <= 8 {
        format!("{v:?}")
    } else {
        format!("{:?}… ({} entries)", &v[..8], v.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_study_configuration_and_valid() {
        let c = Config::default();
        c.validate().unwrap();
        assert_eq!(c.batch_size(), 1024);
        assert_eq!(c.num_updates(), 146);
        assert_eq!(Config::from_toml("", "empty").unwrap(), c);
    }

    #[test]
    fn toml_overrides_and_rejections() {
        let c = Config::from_toml("lr = 1e-3\nno_clip = true\n[init.uniform]\nlow = [-0.05, -1.0, -0.05, -1.0]\nhigh = [0.05, 1.0, 0.05, 1.0]\n", "t").unwrap();
        assert_eq!(c.lr, 1e-3);
        assert!(c.ablations.no_clip);
        assert_eq!(c.init, InitDist::widened_velocities(1.0));
        let c = Config::from_toml("integrator = \"semi-implicit\"", "t").unwrap();
        assert_eq!(c.integrator, Integrator::SemiImplicit);
        for (text, needle) in [
            ("lrr = 1e-3", "lrr"),
            ("lr = nan", "lr"),
            ("gamma = 1.5", "gamma"),
            ("minibatches = 3", "minibatches"),
            ("hidden = []", "hidden"),
            ("budget = 10", "budget"),
            ("clip_eps = -0.2", "clip_eps"),
            ("lr = \"fast\"", "lr"),
        ] {
            let e = Config::from_toml(text, "t").unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
            assert!(!e.contains('\n'), "{text}: multi-line error {e}");
        }
    }

    /// Issue 15: every size and count a file can set is bounded before anything is allocated
    /// (before the fix, `window` near u64::MAX panicked with "capacity overflow", a batch of
    /// 4096 × 65536 passed and failed to allocate, a huge `eval_episodes` ran the whole training
    /// first).
    #[test]
    fn every_size_and_count_is_bounded() {
        for (text, needle) in [
            ("window = 18446744073709551615", "window"),
            ("window = 100000000000", "window"),
            ("eval_episodes = 100000000", "eval_episodes"),
            ("eval_episodes = 0", "eval_episodes"),
            ("num_envs = 4096\nnum_steps = 65536", "num_envs"),
            ("num_envs = 100000", "num_envs"),
            ("num_steps = 0", "num_steps"),
            ("hidden = [4096, 4096]", "hidden"),
            ("hidden = [1, 1, 1, 1, 1, 1, 1, 1, 1]", "hidden"),
            ("num_envs = 256\nnum_steps = 1024\nbudget = 262144\nhidden = [1024, 1024]", "hidden"),
            ("max_episode_steps = 4294967295", "max_episode_steps"),
            ("eval_episodes = 10000\nmax_episode_steps = 100000", "eval_episodes"),
            ("epochs = 1000000", "epochs"),
            ("budget = 1099511627776", "budget"),
            ("num_envs = 1\nnum_steps = 1\nminibatches = 1\nbudget = 10000000", "budget"),
            ("minibatches = 4096", "minibatches"),
            ("[init]\nfixed = [0.0, 1e300, 0.0, 0.0]", "init"),
            ("[curriculum]\nstart = 0.05\nstep = 0.25\ncap = 2.0\nthreshold = 475.0\nmin_episodes = 16\nwindow = 1000000000000", "curriculum.window"),
        ] {
            let e = Config::from_toml(text, "t").unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
            assert!(!e.contains('\n') && e.len() < 300, "{text}: {e}");
        }
        // the bounds admit the study's settings and a little room around them
        for ok in [
            "",
            "num_envs = 64\nnum_steps = 4096\nbudget = 262144",
            "hidden = [256, 256, 256]",
            "eval_episodes = 10000",
        ] {
            Config::from_toml(ok, "t").unwrap_or_else(|e| panic!("{ok}: {e}"));
        }
    }
}
