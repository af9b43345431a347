//! The core of `polebench.profile`: a Python callable as a polebench [`Controller`] whose
//! batched call hands it every live episode's observations as one `(k, 4)` array — so the
//! episodes, bisections, perturbed plants and the whole robustness profile run in Rust
//! (`polebench::basin`, `polebench::profile`) with the GIL released, and the callable is called
//! exactly once per time step, never once per episode step. Also the measurement protocol the
//! CLI's `compare` uses (bracket, iterations, widths, grid), read from the crate so that the
//! Python side does not restate it.

use crate::errors::{guarded, invalid};
use crate::vec_env::{actions_u8, array1};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use polebench::basin::{self, EpisodeSpec, Runner};
use polebench::cartpole::State;
use polebench::control::{Action, Controller};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;

/// A Python policy seen as a controller. The first Python exception it raised is kept so that
/// it reaches the caller as itself, not as a polebench message about it.
struct PyController {
    policy: Py<PyAny>,
    float64_obs: bool,
    error: Mutex<Option<PyErr>>,
}

impl PyController {
    fn new(policy: &Bound<'_, PyAny>, float64_obs: bool) -> Self {
        PyController { policy: policy.clone().unbind(), float64_obs, error: Mutex::new(None) }
    }

    /// The policy's actions for `states`: integers are CartPole-v1's actions (0/1), floats are
    /// forces in newtons (finite).
    fn call(&self, py: Python<'_>, states: &[State], out: &mut [Action]) -> PyResult<()> {
        let k = states.len();
        let flat: Vec<f64> = states.iter().flatten().copied().collect();
        let obs = if self.float64_obs {
            PyArray1::from_vec(py, flat).reshape([k, 4])?.into_any()
        } else {
            let f32s: Vec<f32> = flat.iter().map(|&v| v as f32).collect();
            PyArray1::from_vec(py, f32s).reshape([k, 4])?.into_any()
        };
        let answer = self.policy.bind(py).call1((obs,))?;
        let (a, kind) = array1(py, &answer, k, "policy output")?;
        if kind != 'f' {
            for (o, u) in out.iter_mut().zip(actions_u8(py, &a, k)?) {
                *o = Action::Discrete(u);
            }
            return Ok(());
        }
        let f: Vec<f64> = a.call_method1("astype", ("float64",))?.extract()?;
        if let Some(i) = f.iter().position(|v| !v.is_finite()) {
            return Err(invalid(
                "policy output",
                format!("force {} for observation {i} (must be finite)", f[i]),
            ));
        }
        for (o, v) in out.iter_mut().zip(f) {
            *o = Action::Force(v);
        }
        Ok(())
    }

    /// The kept exception, if the policy raised one.
    fn take_error(&self) -> Option<PyErr> {
        self.error.lock().unwrap_or_else(|e| e.into_inner()).take()
    }
}

impl Controller for PyController {
    fn name(&self) -> String {
        Python::attach(|py| {
            self.policy.bind(py).repr().map(|r| r.to_string()).unwrap_or_else(|_| "python policy".into())
        })
    }
    fn act(&self, s: &State) -> Action {
        let mut a = [Action::Discrete(0)];
        // Single-state calls are never made by the batched runner; a failure is kept anyway.
        let _ = self.act_batch(std::slice::from_ref(s), &mut a);
        a[0]
    }
    fn act_batch(&self, states: &[State], out: &mut [Action]) -> polebench::Result<()> {
        Python::attach(|py| match self.call(py, states, out) {
            Ok(()) => Ok(()),
            Err(e) => {
                let msg = e.to_string();
                self.error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
                Err(polebench::Error::invalid("policy", msg))
            }
        })
    }
}

/// Run `f` on `policy` as a controller with the GIL released; the policy's own exception comes
/// back as itself.
fn with_policy<T: Send>(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    float64_obs: bool,
    f: impl FnOnce(&PyController) -> polebench::Result<T> + Send,
) -> PyResult<T> {
    let c = PyController::new(policy, float64_obs);
    let r = guarded(py, || f(&c));
    match c.take_error() {
        Some(e) => Err(e),
        None => r,
    }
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
/// Returns `(survived, steps)`.
#[pyfunction]
#[pyo3(signature = (policy, starts, max_steps = 500, float64_obs = false))]
pub fn episodes<'py>(
    py: Python<'py>,
    policy: &Bound<'py, PyAny>,
    starts: PyReadonlyArray2<'py, f64>,
    max_steps: u32,
    float64_obs: bool,
) -> PyResult<Outcomes<'py>> {
    if starts.shape()[1] != 4 {
        return Err(invalid("starts", format!("shape {:?} (expected (m, 4))", starts.shape())));
    }
    let specs: Vec<EpisodeSpec> = starts
        .as_array()
        .rows()
        .into_iter()
        .map(|r| EpisodeSpec::nominal([r[0], r[1], r[2], r[3]]))
        .collect();
    let out = with_policy(py, policy, float64_obs, |c| runner(max_steps).run(c, &specs))?;
    let survived = out.iter().map(|o| o.survived).collect();
    let steps = out.iter().map(|o| o.steps).collect();
    Ok((PyArray1::from_vec(py, survived), PyArray1::from_vec(py, steps)))
}

/// `polebench::profile::measure` of `policy` (every axis of the robustness profile, searched in
/// lockstep in Rust), as the profile's JSON (format `polebench-profile-1`). `roa_surviving_points`
/// reuses a region of attraction already measured on the default grid.
#[pyfunction]
#[pyo3(signature = (policy, float64_obs = false, noisy_episodes = 200, noisy_iterations = 12, seed = 0, roa_surviving_points = None))]
pub fn robustness(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    float64_obs: bool,
    noisy_episodes: u32,
    noisy_iterations: u32,
    seed: u64,
    roa_surviving_points: Option<u32>,
) -> PyResult<String> {
    if noisy_episodes == 0 {
        return Err(invalid("noisy_episodes", "0 (need at least 1)"));
    }
    let opts = polebench::profile::Options {
        noisy_episodes,
        noisy_iterations,
        seed,
        chunk: None,
        ..Default::default()
    };
    let known = polebench::profile::Known { roa_surviving_points };
    let p = with_policy(py, policy, float64_obs, |c| polebench::profile::measure_with(c, &opts, known))?;
    serde_json::to_string(&p).map_err(|e| invalid("profile", e.to_string()))
}

/// `basin::widened_states(width, n, seed)`: the start states `compare`'s widened sweep gives
/// every controller (common random numbers), `(n, 4)`.
#[pyfunction]
pub fn widened_states(py: Python<'_>, width: f64, n: usize, seed: u64) -> PyResult<Bound<'_, PyArray2<f64>>> {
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
