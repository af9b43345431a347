//! `polebench.load_policy`: a polebench `.safetensors` checkpoint as a Python callable that maps a
//! batch of float32 observations to greedy actions, computed the way every polebench measurement
//! computes them (`Controller::act`, one `forward_one` per row), so the actions are the CLI's bits.

use crate::errors::{guarded, invalid};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike2, PyUntypedArrayMethods};
use polebench::cartpole::State;
use polebench::control::{Action, Controller};
use polebench::ppo::{load_checkpoint, Policy};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A loaded checkpoint's greedy policy.
#[pyclass(module = "polebench._core", name = "Policy", frozen)]
pub struct PyPolicy {
    policy: Policy,
    path: PathBuf,
}

/// Load a polebench checkpoint (`FileNotFoundError` if absent, `ValueError` if it is not one).
#[pyfunction]
pub fn load_policy(py: Python<'_>, path: PathBuf) -> PyResult<PyPolicy> {
    let p = path.clone();
    let policy = guarded(py, move || load_checkpoint(&p))?;
    Ok(PyPolicy { policy, path })
}

#[pymethods]
impl PyPolicy {
    /// Greedy actions for `obs` `(n, 4)`: int64 0/1 for a discrete policy, float64 forces in
    /// newtons for a continuous one.
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        obs: PyArrayLike2<'py, f32, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let shape = obs.shape().to_vec();
        if shape.len() != 2 || shape[1] != 4 {
            return Err(invalid("observations", format!("shape {shape:?} (expected (n, 4))")));
        }
        // The policy sees f32 observations; widening them to f64 states and back is exact.
        let states: Vec<State> =
            obs.as_array().rows().into_iter().map(|r| [r[0], r[1], r[2], r[3]].map(f64::from)).collect();
        let policy = &self.policy;
        let actions = guarded(py, move || Ok(states.iter().map(|s| policy.act(s)).collect::<Vec<_>>()))?;
        if self.discrete() {
            let a: Vec<i64> = actions
                .iter()
                .map(|a| if let Action::Discrete(k) = a { i64::from(*k) } else { -1 })
                .collect();
            Ok(PyArray1::from_vec(py, a).into_any())
        } else {
            let p = polebench::cartpole::Params::default();
            let f: Vec<f64> = actions.iter().map(|a| a.force(&p)).collect();
            Ok(PyArray1::from_vec(py, f).into_any())
        }
    }

    /// Whether the policy picks CartPole-v1's actions 0/1 (else it applies forces).
    #[getter]
    fn discrete(&self) -> bool {
        self.policy.head.action_dim() == 1 && self.policy.head.spec().starts_with("categorical")
    }

    /// The checkpoint's action specification, e.g. `categorical(2)`.
    #[getter]
    fn action_spec(&self) -> String {
        self.policy.head.spec()
    }

    /// The training seed stored in the checkpoint.
    #[getter]
    fn seed(&self) -> u64 {
        self.policy.seed
    }

    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    fn __repr__(&self) -> String {
        format!("polebench.Policy({:?}, {}, seed {})", self.path, self.policy.head.spec(), self.policy.seed)
    }
}
