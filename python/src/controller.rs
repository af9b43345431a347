//! A Python policy as a polebench [`Controller`] of any plant: its batched call hands the
//! callable every live episode's observation as one `(k, obs_dim)` array (the plant's own
//! float32 observation, or the float64 states), and reads back the plant's discrete actions or
//! finite float inputs. The episodes run in Rust with the GIL released; the controller takes the
//! GIL only for the call.

use crate::errors::{guarded, invalid};
use crate::vec_env::{array1, read_actions, Choices};
use numpy::{PyArray1, PyArrayDescrMethods, PyArrayMethods, PyUntypedArrayMethods};
use polebench::control::{Action, Controller};
use polebench::plants::{Plant, StateVector};
use pyo3::prelude::*;
use std::sync::Mutex;

/// What a policy answers.
#[derive(Clone, Debug)]
pub enum Answers {
    /// The plant's discrete actions; `hint` ends the refusal of a float answer (how to declare
    /// a policy of float inputs, where the plant takes them).
    Discrete { choices: Choices, hint: &'static str },
    /// Finite float inputs (forces in newtons, torques in N·m); `what` says so in the refusal of
    /// an integer answer.
    Inputs { what: &'static str },
}

/// A Python policy seen as a controller of `P`. The first Python exception it raised is kept so
/// that it reaches the caller as itself, not as a polebench message about it.
pub struct PyController<P: Plant> {
    policy: Py<PyAny>,
    plant: P,
    /// Hand the policy the float64 states rather than the plant's float32 observation.
    float64_obs: bool,
    answers: Answers,
    error: Mutex<Option<PyErr>>,
}

impl<P: Plant> PyController<P> {
    pub fn new(policy: &Bound<'_, PyAny>, plant: P, float64_obs: bool, answers: Answers) -> Self {
        PyController { policy: policy.clone().unbind(), plant, float64_obs, answers, error: Mutex::new(None) }
    }

    /// The observations of `states` as one numpy array, a row per state.
    fn observations<'py>(&self, py: Python<'py>, states: &[P::State]) -> PyResult<Bound<'py, PyAny>> {
        let k = states.len();
        if self.float64_obs {
            let flat: Vec<f64> = states.iter().flat_map(|s| s.as_ref().to_vec()).collect();
            return Ok(PyArray1::from_vec(py, flat).reshape([k, P::State::DIM])?.into_any());
        }
        let d = self.plant.observation_dim();
        let mut obs = vec![0f32; k * d];
        for (s, row) in states.iter().zip(obs.chunks_exact_mut(d.max(1))) {
            self.plant.observe(s, row);
        }
        Ok(PyArray1::from_vec(py, obs).reshape([k, d])?.into_any())
    }

    /// The policy's actions for `states`, checked against what it is declared to answer.
    fn call(&self, py: Python<'_>, states: &[P::State], out: &mut [Action]) -> PyResult<()> {
        let k = states.len();
        let answer = self.policy.bind(py).call1((self.observations(py, states)?,))?;
        let a = array1(py, &answer, k, "policy output")?;
        let float = a.dtype().kind() == b'f';
        match &self.answers {
            Answers::Discrete { choices, hint } => {
                if float {
                    return Err(invalid(
                        "policy output",
                        format!(
                            "dtype {}: profile reads a policy's output as {}'s actions, integers {} \
                             (return e.g. actions.astype(np.int64)){hint}",
                            a.dtype().str()?,
                            choices.plant,
                            choices.words()
                        ),
                    ));
                }
                let mut u = Vec::with_capacity(k);
                read_actions(py, &a, k, "policy output", *choices, &mut u)?;
                for (o, u) in out.iter_mut().zip(u) {
                    *o = Action::Discrete(u);
                }
                Ok(())
            }
            Answers::Inputs { what } => {
                if !float {
                    return Err(invalid("policy output", format!("dtype {}: {what}", a.dtype().str()?)));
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
        }
    }

    /// The kept exception, if the policy raised one.
    fn take_error(&self) -> Option<PyErr> {
        self.error.lock().unwrap_or_else(|e| e.into_inner()).take()
    }
}

impl<P: Plant> Controller<P::State> for PyController<P> {
    fn name(&self) -> String {
        Python::attach(|py| {
            self.policy.bind(py).repr().map(|r| r.to_string()).unwrap_or_else(|_| "python policy".into())
        })
    }
    fn act(&self, s: &P::State) -> Action {
        let mut a = [Action::Discrete(0)];
        // Single-state calls are never made by the batched runner; a failure is kept anyway.
        let _ = self.act_batch(std::slice::from_ref(s), &mut a);
        a[0]
    }
    fn act_batch(&self, states: &[P::State], out: &mut [Action]) -> polebench::Result<()> {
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

/// Run `f` on `c` with the GIL released; the policy's own exception comes back as itself.
pub fn with_controller<P: Plant, T: Send>(
    py: Python<'_>,
    c: PyController<P>,
    f: impl FnOnce(&PyController<P>) -> polebench::Result<T> + Send,
) -> PyResult<T> {
    let r = guarded(py, || f(&c));
    match c.take_error() {
        Some(e) => Err(e),
        None => r,
    }
}
