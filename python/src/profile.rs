//! The core of `polebench.profile` on the cart-pole: a Python callable as a polebench
//! controller ([`PyController`]) whose batched call hands it every live episode's observations
//! as one `(k, 4)` array — so the
//! episodes, bisections, perturbed plants and the whole robustness profile run in Rust
//! (`polebench::basin`, `polebench::profile`) with the GIL released, and the callable is called
//! exactly once per time step, never once per episode step. Also the measurement protocol the
//! CLI's `compare` uses (bracket, iterations, widths, grid), read from the crate so that the
//! Python side does not restate it.

use crate::args::{bounded, integer, max_episode_steps};
use crate::controller::{with_controller, Answers, PyController};
use crate::errors::invalid;
use crate::vec_env::CARTPOLE;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use polebench::basin::{self, EpisodeSpec, Runner};
use polebench::cartpole::CartPole;
use polebench::profile::{bounds, Options};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// CartPole-v1's actions 0/1, or with `forces` float forces in newtons.
fn cartpole_answers(forces: bool) -> Answers {
    if forces {
        Answers::Inputs {
            what: "with forces=True the policy returns float forces in newtons (without it, \
                   integers 0 or 1 are CartPole-v1's actions)",
        }
    } else {
        Answers::Discrete {
            choices: CARTPOLE,
            hint: "; for forces in newtons, call profile(policy, forces=True)",
        }
    }
}

/// Run `f` on `policy` as a controller of the cart-pole with the GIL released; the policy's own
/// exception comes back as itself.
fn with_policy<T: Send>(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    (float64_obs, forces): (bool, bool),
    f: impl FnOnce(&PyController<CartPole>) -> polebench::Result<T> + Send,
) -> PyResult<T> {
    let c = PyController::new(policy, CartPole::default(), float64_obs, cartpole_answers(forces));
    with_controller(py, c, f)
}

/// One batch on one thread: one policy call per time step with every live episode.
fn runner(max_steps: u32) -> Runner {
    Runner { chunk: None, max_steps, ..Runner::cartpole_v1() }
}

/// `(survived, steps)` per episode.
type Outcomes<'py> = (Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<u32>>);

/// One episode of `policy` from each row of `starts` (float64 `(m, 4)`), at most `max_steps`
/// steps, stopping at CartPole-v1's termination test: `polebench::basin::Runner` with every
/// episode in one batch, so `policy` receives the live episodes' observations as one `(k, 4)`
/// array per time step (float32, or float64 states with `float64_obs`).
/// `forces`: the policy answers float forces in newtons instead of integer actions 0/1.
/// Returns `(survived, steps)`.
#[pyfunction]
#[pyo3(signature = (policy, starts, max_steps = None, float64_obs = false, forces = false))]
pub fn episodes<'py>(
    py: Python<'py>,
    policy: &Bound<'py, PyAny>,
    starts: PyReadonlyArray2<'py, f64>,
    max_steps: Option<&Bound<'py, PyAny>>,
    float64_obs: bool,
    forces: bool,
) -> PyResult<Outcomes<'py>> {
    let max_steps = max_steps.map_or(Ok(polebench::cartpole::env::MAX_EPISODE_STEPS), max_episode_steps)?;
    if starts.shape()[1] != 4 {
        return Err(invalid("starts", format!("shape {:?} (expected (m, 4))", starts.shape())));
    }
    let specs: Vec<EpisodeSpec> = starts
        .as_array()
        .rows()
        .into_iter()
        .map(|r| EpisodeSpec::nominal([r[0], r[1], r[2], r[3]]))
        .collect();
    let out = with_policy(py, policy, (float64_obs, forces), |c| runner(max_steps).run(c, &specs))?;
    let survived = out.iter().map(|o| o.survived).collect();
    let steps = out.iter().map(|o| o.steps).collect();
    Ok((PyArray1::from_vec(py, survived), PyArray1::from_vec(py, steps)))
}

/// The profile's options from Python's keyword arguments (`None` keeps the default), each
/// checked against the bounds the command line uses (`polebench::profile::bounds`): a
/// `TypeError` for a non-integer, a `ValueError` naming the key and its range otherwise.
fn options(
    noisy_episodes: Option<&Bound<'_, PyAny>>,
    noisy_iterations: Option<&Bound<'_, PyAny>>,
    seed: u64,
) -> PyResult<Options> {
    let d = Options::default();
    let read = |o: Option<&Bound<'_, PyAny>>, b, default| o.map_or(Ok(default), |o| bounded(o, b));
    let opts = Options {
        noisy_episodes: read(noisy_episodes, &bounds::NOISY_EPISODES, d.noisy_episodes)?,
        noisy_iterations: read(noisy_iterations, &bounds::NOISY_ITERATIONS, d.noisy_iterations)?,
        seed,
        chunk: None,
        ..d
    };
    opts.validate().map_err(crate::errors::to_py)?;
    Ok(opts)
}

/// Check `profile`'s settings before any episode runs, so that a bad one costs nothing.
#[pyfunction]
#[pyo3(signature = (noisy_episodes = None, noisy_iterations = None))]
pub fn check_profile_options(
    noisy_episodes: Option<&Bound<'_, PyAny>>,
    noisy_iterations: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    options(noisy_episodes, noisy_iterations, 0).map(|_| ())
}

/// The bounds of `profile`'s settings, `{key: (min, max)}`, from the library's declaration.
#[pyfunction]
pub fn profile_bounds(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for b in bounds::ALL {
        d.set_item(b.key, (b.min, b.max))?;
    }
    Ok(d)
}

/// `polebench::profile::measure` of `policy` (every axis of the robustness profile, searched in
/// lockstep in Rust), as the profile's JSON (format `polebench-profile-1`). `roa_surviving_points`
/// reuses a region of attraction already measured on the default grid.
#[pyfunction]
#[pyo3(signature = (policy, float64_obs = false, noisy_episodes = None, noisy_iterations = None, seed = 0, roa_surviving_points = None, forces = false))]
#[allow(clippy::too_many_arguments)]
pub fn robustness(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    float64_obs: bool,
    noisy_episodes: Option<&Bound<'_, PyAny>>,
    noisy_iterations: Option<&Bound<'_, PyAny>>,
    seed: u64,
    roa_surviving_points: Option<u32>,
    forces: bool,
) -> PyResult<String> {
    let opts = options(noisy_episodes, noisy_iterations, seed)?;
    let known = polebench::profile::Known { roa_surviving_points };
    let p = with_policy(py, policy, (float64_obs, forces), |c| {
        polebench::profile::measure_with(c, &opts, known)
    })?;
    serde_json::to_string(&p).map_err(|e| invalid("profile", e.to_string()))
}

/// `basin::widened_states(width, n, seed)`: the start states `compare`'s widened sweep gives
/// every controller (common random numbers), `(n, 4)`.
#[pyfunction]
pub fn widened_states<'py>(
    py: Python<'py>,
    width: f64,
    n: &Bound<'py, PyAny>,
    seed: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if !width.is_finite() || width < 0.0 {
        return Err(invalid("width", format!("{} (need a finite width >= 0)", polebench::fmt::num(width))));
    }
    let n = integer(n, "n", 0, Some(crate::vec_env::MAX_ENVS))? as usize;
    let seed = integer(seed, "seed", 0, Some(u64::MAX.into()))? as u64;
    let flat: Vec<f64> = basin::widened_states(width, n, seed).into_iter().flatten().collect();
    PyArray1::from_vec(py, flat).reshape([n, 4])
}

/// The protocol of `polebench compare`, from the crate: bisection bracket and iterations,
/// episode length, widened widths, episodes and seed, and the region-of-attraction grid.
#[pyfunction]
pub fn protocol(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let o = polebench::compare::Options::default();
    let d = PyDict::new(py);
    d.set_item("bracket", basin::STUDY_BRACKET)?;
    d.set_item("iterations", basin::STUDY_ITERATIONS)?;
    d.set_item("max_steps", polebench::cartpole::env::MAX_EPISODE_STEPS)?;
    d.set_item("widths", o.widths.clone())?;
    d.set_item("widened_episodes", o.widened_episodes)?;
    d.set_item("state_seed", o.state_seed)?;
    d.set_item("roa_values", o.roa.values())?;
    Ok(d)
}
