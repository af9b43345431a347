//! What each further plant is measured with: its PPO settings and their source, its classical
//! controllers, the start its profile runs from and the span of its region-of-attraction grid.

use super::{measure_plant, Options, PlantReport};
use polebench_control::lqr::upright;
use polebench_control::receding::RecedingHorizon;
use polebench_control::swing_up::{acrobot::SpongPumping, pendulum::EnergyShaping};
use polebench_control::Controller;
use polebench_core::{Error, Result};
use polebench_learn::ppo::train::RunResult;
use polebench_learn::ppo::{self, Config};
use polebench_measure::profile;
use polebench_measure::roa::RoaOptions;
use polebench_plants::acrobot::Acrobot;
use polebench_plants::double_cartpole::DoubleCartPole;
use polebench_plants::pendulum::Pendulum;
use polebench_plants::PlantId;
use std::f64::consts::PI;

/// RL Zoo's Pendulum-v1 settings, as `train --config` reads them.
const PENDULUM_PPO: &str = include_str!("../../configs/pendulum_ppo.toml");
/// RL Zoo's Acrobot-v1 settings.
const ACROBOT_PPO: &str = include_str!("../../configs/acrobot_ppo.toml");
/// The double cart-pole's settings, from its own search (`tools/double_cartpole_search.sh`).
const DOUBLE_CARTPOLE_PPO: &str = include_str!("../../configs/double_cartpole_ppo.toml");

/// One plant's plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantPlan {
    pub id: PlantId,
    pub config: Config,
    /// Where `config` comes from, in words.
    pub settings: String,
    pub goal_words: String,
    pub roa: RoaOptions,
    /// The parametric axes' start.
    pub start: Vec<f64>,
}

impl PlantPlan {
    /// The profile's options for this plant.
    pub fn profile_options(&self, opts: &Options) -> profile::Options {
        profile::Options {
            noisy_episodes: opts.noisy_episodes,
            seed: opts.seed,
            start: self.start.clone(),
            roa: self.roa,
            axes: opts.axes.clone(),
            ..profile::Options::default()
        }
    }
}

/// The plan of `id`, one of the further plants.
pub fn plan_for(id: PlantId, opts: &Options) -> Result<PlantPlan> {
    let n = opts.roa_points;
    // A settings file (`configs/`) read over the plant's defaults, as `train --config` reads it.
    let from_file = |file: &str, text: &str| -> Result<Config> {
        let base = ppo::plant::defaults(id, ppo::plant::default_family(id))?;
        Config::from_toml_over(&base, text, file)
    };
    let (config, settings, roa, start) = match id {
        PlantId::Pendulum => (
            from_file("configs/pendulum_ppo.toml", PENDULUM_PPO)?,
            "RL Zoo's Pendulum-v1 entry (configs/pendulum_ppo.toml, 102 400 steps)",
            RoaOptions { extent: PI, points: n, row_extent: Some(8.0) },
            vec![PI, 0.0],
        ),
        PlantId::Acrobot => (
            from_file("configs/acrobot_ppo.toml", ACROBOT_PPO)?,
            "RL Zoo's Acrobot-v1 entry (configs/acrobot_ppo.toml, 1 003 520 steps)",
            RoaOptions::square(PI, n),
            vec![0.0; 4],
        ),
        PlantId::DoubleCartPole => (
            from_file("configs/double_cartpole_ppo.toml", DOUBLE_CARTPOLE_PPO)?,
            "a search of its own on seeds 100–103 (configs/double_cartpole_ppo.toml: the cart-pole's \
             discrete settings, 448 512 steps; RL Zoo has no entry for this plant)",
            RoaOptions::square(DOUBLE_ROA_EXTENT, n),
            vec![RESET_CORNER; 6],
        ),
        PlantId::CartPole => {
            return Err(Error::invalid("--plant", "the cart-pole is measured by `compare`, not `plants`"))
        }
    };
    let goal_words = goal_words(id);
    Ok(PlantPlan { id, config, settings: settings.into(), goal_words, roa, start })
}

/// The double cart-pole's parametric start: every component at the edge of its reset
/// distribution, as the cart-pole's profile starts from CartPole-v1's reset corner (an exact
/// equilibrium would stand still under any actuator, even none).
const RESET_CORNER: f64 = 0.05;

/// The double cart-pole's receding-horizon controller plans this many steps (2⁴ sequences,
/// fewer after pruning, per control step).
const MPC_HORIZON: u32 = 4;

/// The double cart-pole's grid half-span in θ̇₁₀ and θ̇₂₀ (rad/s): wide enough that LQR's
/// basin ends inside it.
const DOUBLE_ROA_EXTENT: f64 = 2.0;

fn goal_words(id: PlantId) -> String {
    match id {
        PlantId::Pendulum => format!(
            "is within |θ| < {} rad of the top (θ wrapped) from some step on until step 200",
            polebench_plants::pendulum::GOAL_ANGLE
        ),
        PlantId::Acrobot => "reaches −cos θ₁ − cos(θ₁ + θ₂) > 1 within 500 steps".into(),
        _ => "lasts 500 steps without terminating".into(),
    }
}

/// Measure the plant `id` with its classical controllers and its PPO seeds.
pub fn measure_named(id: PlantId, opts: &Options) -> Result<(PlantReport, Vec<RunResult>)> {
    let plan = plan_for(id, opts)?;
    match id {
        PlantId::Pendulum => {
            let p = Pendulum::default();
            let shaping = EnergyShaping::nominal(&p)?;
            let lqr = upright::design(&p, [0.0; 2], 0.0, [1.0; 2], 1.0)?.controller(&p);
            let classical: [&dyn Controller<_>; 2] = [&shaping, &lqr];
            let (mut report, runs) = measure_plant(&p, &classical, &plan, opts)?;
            report.limit = Some(super::limit::measure(&p, &shaping, &classical, &runs));
            Ok((report, runs))
        }
        PlantId::Acrobot => {
            let p = Acrobot::default();
            let pumping = SpongPumping::nominal(&p);
            measure_plant(&p, &[&pumping as &dyn Controller<_>], &plan, opts)
        }
        PlantId::DoubleCartPole => {
            let p = DoubleCartPole::default();
            let design = upright::design(&p, [0.0; 6], 0.0, [1.0; 6], 1.0)?;
            let lqr = design.controller(&p);
            let mpc = RecedingHorizon::new(&p, &design, MPC_HORIZON)?;
            let classical: [&dyn Controller<_>; 2] = [&lqr, &mpc];
            let (mut report, runs) = measure_plant(&p, &classical, &plan, opts)?;
            report.limit = Some(super::limit::survival(&p, &design, &lqr));
            Ok((report, runs))
        }
        PlantId::CartPole => Err(Error::invalid("--plant", "the cart-pole is measured by `compare`")),
    }
}

/// The ids of every profile axis plant `id` supports, in table order.
pub fn axis_ids(id: PlantId, opts: &Options) -> Result<Vec<String>> {
    let popts = profile::Options { axes: Vec::new(), ..plan_for(id, opts)?.profile_options(opts) };
    match id {
        PlantId::Pendulum => ids_of(&Pendulum::default(), &popts),
        PlantId::Acrobot => ids_of(&Acrobot::default(), &popts),
        PlantId::DoubleCartPole => ids_of(&DoubleCartPole::default(), &popts),
        PlantId::CartPole => ids_of(&polebench_plants::cartpole::CartPole::default(), &popts),
    }
}

fn ids_of<P: polebench_plants::Plant>(plant: &P, popts: &profile::Options) -> Result<Vec<String>> {
    Ok(profile::axes::all(plant, popts)?.into_iter().map(|d| d.id).collect())
}
