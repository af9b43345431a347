//! The simulators a run steps its environments with. `Engine::Rust` needs nothing: the
//! environments' own integrator is used (the path every discrete run takes, untouched).
//! `Engine::Mujoco` loads the built-in cart-pole model once per run and gives every environment
//! its own `mjData` behind [`Dynamics`], so training and evaluation call
//! [`polebench_plants::cartpole::Env::step_force_with`] with it. A build without the `mujoco` feature refuses
//! the engine with an error rather than quietly training on the Rust plant.

use super::config::Engine;
use polebench_core::{Error, Result};
use polebench_plants::cartpole::engine::Dynamics;
use polebench_plants::cartpole::State;

/// What a run needs to build its engines: the loaded model, when there is one.
pub struct EngineSet {
    #[cfg(feature = "mujoco")]
    model: Option<polebench_plants::mujoco::Model>,
}

impl EngineSet {
    /// Load whatever `engine` needs (nothing for the Rust plant).
    pub fn new(engine: Engine) -> Result<Self> {
        match engine {
            Engine::Rust => Ok(EngineSet {
                #[cfg(feature = "mujoco")]
                model: None,
            }),
            #[cfg(feature = "mujoco")]
            Engine::Mujoco => {
                let model = polebench_plants::mujoco::Model::cartpole()?;
                let tau = polebench_plants::cartpole::Params::default().tau;
                if model.timestep() != tau {
                    return Err(Error::invalid(
                        "MuJoCo model",
                        format!("timestep {} s differs from the plant's τ = {tau} s", model.timestep()),
                    ));
                }
                Ok(EngineSet { model: Some(model) })
            }
            #[cfg(not(feature = "mujoco"))]
            Engine::Mujoco => Err(unavailable()),
        }
    }

    /// `n` independent engines, or none when the environments integrate themselves.
    pub fn make(&self, n: usize) -> Result<Vec<Box<dyn Dynamics<State> + '_>>> {
        #[cfg(feature = "mujoco")]
        if let Some(model) = &self.model {
            return (0..n)
                .map(|_| {
                    polebench_plants::mujoco::cartpole::MjCartPole::new(model)
                        .map(|e| Box::new(e) as Box<dyn Dynamics<State>>)
                })
                .collect();
        }
        let _ = n;
        Ok(Vec::new())
    }
}

/// The error for `--engine mujoco` in a build without MuJoCo.
pub fn unavailable() -> Error {
    Error::invalid(
        "engine 'mujoco'",
        "this polebench was built without the `mujoco` feature (rebuild with --features mujoco; needs libmujoco-dev)",
    )
}

/// Whether this build can step MuJoCo.
pub const MUJOCO_AVAILABLE: bool = cfg!(feature = "mujoco");
