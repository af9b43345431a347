//! The batched episode loop behind `polebench.profile`: episodes of a Python policy from exact
//! start states on CartPole-v1, every live episode advanced together so that the policy is
//! called once per time step with all of their observations, never once per episode step. Also
//! the measurement protocol the CLI's `compare` uses (bracket, iterations, widths, grid), read
//! from the crate so that the Python side does not restate it.

use crate::errors::invalid;
use crate::vec_env::{actions_u8, array1};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use polebench::basin;
use polebench::plant::{explicit_euler, Params, State};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The policy's answer for `k` observations as forces: integers are CartPole-v1's actions (0/1),
/// floats are forces in newtons.
fn forces(py: Python<'_>, out: &Bound<'_, PyAny>, k: usize, p: &Params) -> PyResult<Vec<f64>> {
    let (a, kind) = array1(py, out, k, "policy output")?;
    if kind != 'f' {
        return Ok(actions_u8(py, &a, k)?.into_iter().map(|u| p.action_force(u)).collect());
    }
    let f: Vec<f64> = a.call_method1("astype", ("float64",))?.extract()?;
    match f.iter().position(|v| !v.is_finite()) {
        Some(i) => {
            Err(invalid("policy output", format!("force {} for observation {i} (must be finite)", f[i])))
        }
        None => Ok(f),
    }
}

/// `(survived, steps)` per episode.
type Outcomes<'py> = (Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<u32>>);

/// One episode of `policy` from each row of `starts` (float64 `(m, 4)`), at most `max_steps`
/// steps, stopping at CartPole-v1's termination test. `policy` receives the live episodes'
/// observations as one `(k, 4)` array (float32, or float64 states with `float64_obs`).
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
    let p = Params::default();
    let mut states: Vec<State> =
        starts.as_array().rows().into_iter().map(|r| [r[0], r[1], r[2], r[3]]).collect();
    let m = states.len();
    let (mut survived, mut steps) = (vec![true; m], vec![max_steps; m]);
    let mut live: Vec<usize> = (0..m).collect();
    for t in 1..=max_steps {
        if live.is_empty() {
            break;
        }
        let flat: Vec<f64> = live.iter().flat_map(|&i| states[i]).collect();
        let obs = if float64_obs {
            PyArray1::from_vec(py, flat).reshape([live.len(), 4])?.into_any()
        } else {
            let f32s: Vec<f32> = flat.iter().map(|&v| v as f32).collect();
            PyArray1::from_vec(py, f32s).reshape([live.len(), 4])?.into_any()
        };
        let f = forces(py, &policy.call1((obs,))?, live.len(), &p)?;
        let mut k = 0;
        live.retain(|&i| {
            states[i] = explicit_euler(&p, &states[i], f[k]);
            k += 1;
            let fell = p.is_terminal(&states[i]);
            if fell {
                (survived[i], steps[i]) = (false, t);
            }
            !fell
        });
    }
    Ok((PyArray1::from_vec(py, survived), PyArray1::from_vec(py, steps)))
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
    d.set_item("max_steps", polebench::plant::env::MAX_EPISODE_STEPS)?;
    d.set_item("widths", o.widths.clone())?;
    d.set_item("widened_episodes", o.widened_episodes)?;
    d.set_item("state_seed", o.state_seed)?;
    d.set_item("roa_values", o.roa.values())?;
    Ok(d)
}
