//! `polebench.load_policy`: a polebench `.safetensors` checkpoint as a Python callable that maps a
//! batch of float32 observations to greedy actions, computed the way every polebench measurement
//! computes them (`Controller::act`, one `forward_one` per row), so the actions are the CLI's bits.

use crate::args::repr;
use crate::errors::{guarded, invalid};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use polebench::cartpole::State;
use polebench::control::{Action, Controller};
use polebench::ppo::{load_checkpoint, Policy};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyString;
use std::path::PathBuf;

/// A loaded checkpoint's greedy policy.
#[pyclass(module = "polebench._core", name = "Policy", frozen)]
pub struct PyPolicy {
    policy: Policy,
    path: PathBuf,
}

impl PyPolicy {
    /// The file it was loaded from.
    pub fn file(&self) -> &std::path::Path {
        &self.path
    }

    /// The plant it was trained on.
    pub fn plant(&self) -> polebench::plants::PlantId {
        self.policy.config.plant
    }
}

/// Load a polebench checkpoint (`FileNotFoundError` if absent, `ValueError` if it is not one).
#[pyfunction]
pub fn load_policy(py: Python<'_>, path: PathBuf) -> PyResult<PyPolicy> {
    let p = path.clone();
    let policy = guarded(py, move || load_checkpoint(&p))?;
    Ok(PyPolicy { policy, path })
}

/// The rows of `obs` as states: a 2-D array (or nested sequence) of numbers with 4 columns,
/// every entry finite and within float32's range (the policy reads float32 observations), as
/// the CLI's `act` refuses a non-finite state too.
fn observations(py: Python<'_>, obs: &Bound<'_, PyAny>, float32: bool) -> PyResult<Vec<State>> {
    let expected = "(expected (n, 4): one row of 4 finite floats per observation)";
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obs, "float64"))
        .map_err(|e| PyTypeError::new_err(format!("invalid observations: {} {expected}: {e}", repr(obs))))?;
    let arr = arr.cast_into::<PyArray2<f64>>().map_err(|_| {
        let shape = np.call_method1("shape", (obs,)).map(|s| repr(&s)).unwrap_or_else(|_| "?".into());
        invalid("observations", format!("shape {shape} {expected}; for one observation pass obs[None]"))
    })?;
    let ro = arr.readonly();
    let view = ro.as_array();
    if view.ncols() != 4 {
        return Err(invalid("observations", format!("shape {:?} {expected}", view.shape())));
    }
    let mut states = Vec::with_capacity(view.nrows());
    for (i, r) in view.rows().into_iter().enumerate() {
        let row = [r[0], r[1], r[2], r[3]];
        // The policy sees f32 observations; widening them back to f64 states is exact.
        let seen = if float32 { row.map(|v| f64::from(v as f32)) } else { row };
        if let Some(j) = seen.iter().position(|v| !v.is_finite()) {
            let why = if row[j].is_finite() {
                "beyond float32's range, which the policy reads"
            } else {
                "not finite"
            };
            return Err(invalid(
                "observations",
                format!("row {i}, column {j} is {} ({why}; every observation must be finite)", row[j]),
            ));
        }
        states.push(seen);
    }
    Ok(states)
}

#[pymethods]
impl PyPolicy {
    /// `Policy(path)` is `load_policy(path)`.
    #[new]
    fn new(py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let is_path =
            path.is_instance_of::<PyString>() || path.is_instance(&py.import("os")?.getattr("PathLike")?)?;
        if !is_path {
            let type_name = path.get_type().name().map(|n| n.to_string()).unwrap_or_default();
            return Err(PyTypeError::new_err(format!(
                "invalid path: {} is a {type_name} (expected a checkpoint's path, str or os.PathLike; \
                 polebench.load_policy(path) loads one)",
                repr(path)
            )));
        }
        load_policy(py, path.extract()?)
    }

    /// Greedy actions for `obs` `(n, 4)`: int64 0/1 for a discrete policy, float64 forces in
    /// newtons for a continuous one.
    fn __call__<'py>(&self, py: Python<'py>, obs: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let states = observations(py, obs, true)?;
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

/// `obs` as a float64 array `(n, 4)`, refused as a checkpoint policy refuses it (any other
/// shape, a non-number, a non-finite entry, named by row and column): the check of every
/// Python-side policy, e.g. `LqrResult.bang_bang`.
#[pyfunction]
pub fn checked_observations<'py>(
    py: Python<'py>,
    obs: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let states = observations(py, obs, false)?;
    let flat: Vec<f64> = states.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([states.len(), 4])
}
