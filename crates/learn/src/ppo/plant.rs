//! A run on each named plant ([`PlantId`]): the defaults it starts from and the training itself
//! (what its networks read and drive is [`super::plant_io`]'s).

use super::config::{Config, Family, HeadConfig};
use super::train::{train, train_on, RunResult};
use polebench_core::{Error, Result};
use polebench_plants::acrobot::Acrobot;
use polebench_plants::double_cartpole::{ActionKind, DoubleCartPole};
use polebench_plants::pendulum::Pendulum;
use polebench_plants::{ActionSpace, Plant, PlantId};

/// The defaults of a run on `plant` with `family`'s head: the discrete or continuous family's
/// settings, with the head sized to the plant's actions, the plant's own episode length and the
/// issue's threshold for it. The cart-pole's are [`Config::of_family`] unchanged. A family the
/// plant has no actions for is refused naming both.
pub fn defaults(plant: PlantId, family: Family) -> Result<Config> {
    let base = Config::of_family(family);
    if plant == PlantId::CartPole {
        return Ok(base);
    }
    let (space, steps, threshold) = match plant {
        PlantId::Pendulum => (Pendulum::default().action_space(), Pendulum::default().max_steps(), -200.0),
        PlantId::Acrobot => (Acrobot::default().action_space(), Acrobot::default().max_steps(), -100.0),
        // One reward per step over 500 steps, as the cart-pole's: the same 95 % of a full
        // episode counts as solved.
        PlantId::DoubleCartPole => {
            let p = DoubleCartPole { actions: action_kind(family), ..DoubleCartPole::default() };
            (p.action_space(), p.max_steps(), 475.0)
        }
        PlantId::CartPole => unreachable!("returned above"),
    };
    let head = match (space, &base.head) {
        (ActionSpace::Discrete(n), HeadConfig::Categorical { .. }) => {
            HeadConfig::Categorical { n: n as usize }
        }
        (ActionSpace::Box { .. }, h @ HeadConfig::Gaussian { .. }) => h.clone(),
        _ => {
            return Err(Error::invalid(
                "--family",
                format!("{} is not a family {plant} has actions for ({space:?})", family.as_str()),
            ))
        }
    };
    // The plant steps itself: the cart-pole's integrator (semi-implicit in the continuous
    // family) stays at the default, which `train_on` requires.
    let integrator = Config::default().integrator;
    Ok(Config { plant, head, max_episode_steps: steps, threshold, integrator, ..base })
}

/// The family a plant trains by default: the one its actions are (the double cart-pole's
/// default plant is discrete).
pub fn default_family(plant: PlantId) -> Family {
    match plant {
        PlantId::Pendulum => Family::Continuous,
        _ => Family::Discrete,
    }
}

fn action_kind(family: Family) -> ActionKind {
    match family {
        Family::Discrete => ActionKind::Discrete,
        Family::Continuous => ActionKind::Continuous,
    }
}

/// One training run on the plant `config` names: the cart-pole's through [`train`] (its starts,
/// integrator and engine), every other plant's through [`train_on`] on the plant itself (the
/// double cart-pole's action space is the head's).
pub fn train_plant(config: &Config, seed: u64) -> Result<RunResult> {
    let gaussian = matches!(config.head, HeadConfig::Gaussian { .. });
    match config.plant {
        PlantId::CartPole => train(config, seed),
        PlantId::Pendulum => train_on(&Pendulum::default(), config, seed),
        PlantId::Acrobot => train_on(&Acrobot::default(), config, seed),
        PlantId::DoubleCartPole => {
            let family = if gaussian { Family::Continuous } else { Family::Discrete };
            let p = DoubleCartPole { actions: action_kind(family), ..DoubleCartPole::default() };
            train_on(&p, config, seed)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ppo::plant_io::{force_scale, obs_dim, obs_spec};

    #[test]
    fn each_plant_gets_the_head_its_actions_need() {
        let acro = defaults(PlantId::Acrobot, Family::Discrete).unwrap();
        assert_eq!(acro.head, HeadConfig::Categorical { n: 3 });
        assert_eq!((acro.max_episode_steps, acro.threshold), (500, -100.0));
        let pend = defaults(PlantId::Pendulum, Family::Continuous).unwrap();
        assert!(matches!(pend.head, HeadConfig::Gaussian { dim: 1, .. }));
        assert_eq!((pend.max_episode_steps, pend.threshold), (200, -200.0));
        assert_eq!(force_scale(PlantId::Pendulum), 2.0);
        assert_eq!(defaults(PlantId::CartPole, Family::Discrete).unwrap(), Config::default());
        let e = defaults(PlantId::Pendulum, Family::Discrete).unwrap_err().to_string();
        assert!(e.contains("pendulum") && e.contains("discrete"), "{e}");
        assert!(defaults(PlantId::Acrobot, Family::Continuous).is_err());
        for p in PlantId::ALL {
            assert_eq!(obs_dim(p), obs_spec(p)[4..5].parse::<usize>().unwrap(), "{p}");
            assert!(defaults(p, default_family(p)).unwrap().validate().is_ok());
        }
    }
}
