//! `polebench._core`, the Rust half of the `polebench` Python package: the CartPole-v1 plant step
//! and the batched vector environment ([`vec_env`]), the further plants' step ([`plants`]) and
//! vector batch ([`plant_batch`]), numpy-compatible reset draws
//! ([`np_random`]), the LQR design ([`lqr`]), checkpoint policies ([`policy`]), the batched
//! episode loop of `profile` ([`profile`]) over a Python policy as a controller of any plant
//! ([`controller`]), the further plants' rows of `profile(policy, plant=…)` ([`plants_profile`]) and the error boundary ([`errors`]). The Python
//! package (`python/polebench/`) builds the gymnasium classes on top; nothing here knows about
//! gymnasium.

mod args;
mod controller;
mod errors;
mod lqr;
mod np_random;
mod plant_batch;
mod plants;
mod plants_profile;
mod policy;
mod profile;
mod vec_env;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<vec_env::PyBatch>()?;
    m.add_class::<policy::PyPolicy>()?;
    m.add_class::<plants::PyPlantModel>()?;
    m.add_class::<plant_batch::PyPlantBatch>()?;
    m.add_function(wrap_pyfunction!(vec_env::cartpole_step, m)?)?;
    m.add_function(wrap_pyfunction!(lqr::lqr, m)?)?;
    m.add_function(wrap_pyfunction!(policy::load_policy, m)?)?;
    m.add_function(wrap_pyfunction!(profile::episodes, m)?)?;
    m.add_function(wrap_pyfunction!(profile::robustness, m)?)?;
    m.add_function(wrap_pyfunction!(profile::widened_states, m)?)?;
    m.add_function(wrap_pyfunction!(profile::protocol, m)?)?;
    m.add_function(wrap_pyfunction!(profile::check_profile_options, m)?)?;
    m.add_function(wrap_pyfunction!(profile::profile_bounds, m)?)?;
    m.add_function(wrap_pyfunction!(plants_profile::plant_profile, m)?)?;
    m.add_function(wrap_pyfunction!(args::check_max_episode_steps, m)?)?;
    m.add_function(wrap_pyfunction!(policy::checked_observations, m)?)?;
    m.add("STATE_BOUND", polebench::cartpole::text::STATE_BOUND)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
