//! What a front end asks for when it trains one run, as one struct the command line parses
//! into (`polebench train`'s flags are its fields): a family, an optional TOML file over that
//! family's defaults, the switches, the Gaussian head's initial log σ, an engine and a budget.
//! [`Request::config`] turns it into a validated [`Config`].

use super::config::{Config, Engine, Family, HeadConfig, Switches};
use polebench_core::{Error, Result};
use polebench_plants::PlantId;
use std::path::PathBuf;

/// One training run's configuration as a front end states it.
#[derive(Clone, Debug, clap::Args)]
pub struct Request {
    /// The action space: the study's steps 1–5 (discrete) or step 6 (continuous). Default:
    /// discrete, or the plant's own (continuous for pendulum).
    #[arg(long, value_enum)]
    pub family: Option<Family>,
    /// Simulator for the continuous family: the Rust semi-implicit plant or MuJoCo's mj_step.
    #[arg(long, value_enum)]
    pub engine: Option<Engine>,
    #[command(flatten)]
    pub switches: Switches,
    /// Continuous family: initial log σ (default −1).
    #[arg(long, allow_negative_numbers = true)]
    pub init_log_std: Option<f64>,
    /// TOML file overriding any config key (unknown keys are an error; every size and count has
    /// a bound, tabled in src/ppo/config.rs); a continuous run's file is applied over the
    /// continuous defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override the environment-step budget (one batch to 2^30 steps, at most 2^20 updates).
    #[arg(long)]
    pub budget: Option<u64>,
}

impl Request {
    /// The family's defaults, the file over them, then the flags; validated.
    pub fn config(&self) -> Result<Config> {
        let family = self.family.unwrap_or(Family::Discrete);
        let continuous = family == Family::Continuous;
        if !continuous && (self.engine.is_some() || self.switches.tanh_squash || self.init_log_std.is_some())
        {
            return Err(Error::invalid(
                "flags",
                "--engine, --tanh-squash and --init-log-std need --family continuous",
            ));
        }
        let mut cfg = match (&self.config, continuous) {
            (None, _) => Config::of_family(family),
            // over the discrete defaults, so an error quotes the file's own line
            (Some(p), false) => Config::from_toml_file(p)?,
            (Some(p), true) => {
                let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
                Config::from_toml_over(&Config::continuous(), &text, &p.display().to_string())?
            }
        };
        if continuous {
            let HeadConfig::Gaussian { init_log_std, tanh_squash, .. } = &mut cfg.head else {
                return Err(Error::invalid("--config", "--family continuous needs a gaussian head"));
            };
            *tanh_squash |= self.switches.tanh_squash;
            if let Some(l) = self.init_log_std {
                *init_log_std = l;
            }
            match self.engine {
                Some(Engine::Mujoco) if !super::engine::MUJOCO_AVAILABLE => {
                    return Err(super::engine::unavailable())
                }
                Some(e) => cfg.engine = e,
                None => {}
            }
        }
        cfg.ablations = cfg.ablations.union(self.switches.ablations);
        if let Some(b) = self.budget {
            cfg.budget = b;
        }
        cfg.validate()?;
        Ok(cfg)
    }

    /// [`Request::config`] for a run on `plant`: the cart-pole's is exactly that; another
    /// plant's starts from [`super::plant::defaults`] for its family (the plant's own unless
    /// `--family` says otherwise), the file over them, then the flags. A file naming another
    /// plant than `plant` is refused naming both.
    pub fn config_for(&self, plant: PlantId) -> Result<Config> {
        let cfg = if plant == PlantId::CartPole { self.config()? } else { self.other_plant(plant)? };
        if cfg.plant != plant {
            let file = self.config.as_deref().map(|p| p.display().to_string()).unwrap_or_default();
            return Err(Error::invalid(
                "--config",
                format!("{file} is a configuration for {}, but --plant is {plant}", cfg.plant),
            ));
        }
        Ok(cfg)
    }

    fn other_plant(&self, plant: PlantId) -> Result<Config> {
        if self.engine.is_some() {
            return Err(Error::invalid(
                "--engine",
                format!("chooses the cart-pole's simulator; {plant} has one"),
            ));
        }
        let family = self.family.unwrap_or(super::plant::default_family(plant));
        let base = super::plant::defaults(plant, family)?;
        let mut cfg = match &self.config {
            None => base,
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
                Config::from_toml_over(&base, &text, &p.display().to_string())?
            }
        };
        match &mut cfg.head {
            HeadConfig::Gaussian { init_log_std, tanh_squash, .. } => {
                *tanh_squash |= self.switches.tanh_squash;
                if let Some(l) = self.init_log_std {
                    *init_log_std = l;
                }
            }
            HeadConfig::Categorical { .. } if self.switches.tanh_squash || self.init_log_std.is_some() => {
                return Err(Error::invalid(
                    "flags",
                    format!(
                        "--tanh-squash and --init-log-std need a gaussian head ({plant}'s is categorical)"
                    ),
                ));
            }
            HeadConfig::Categorical { .. } => {}
        }
        cfg.ablations = cfg.ablations.union(self.switches.ablations);
        if let Some(b) = self.budget {
            cfg.budget = b;
        }
        cfg.validate()?;
        Ok(cfg)
    }
}
