//! The Rust half of `CartPoleEnv` and `VectorCartPole`: one plant step for the single
//! environment, and `Batch`, the whole vector environment stepped in one call with the GIL
//! released, its outputs written straight into fresh numpy arrays.

use crate::errors::{guarded, invalid};
use crate::np_random::GymStarts;
use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use polebench::cartpole::batch::{Autoreset, Batch, StepOut};
use polebench::cartpole::{explicit_euler, Params, State};
use pyo3::prelude::*;

/// The state (float64), the observation (float32) and the termination flag after a step.
type StepResult<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f32>>, bool);

/// `(state, observation, terminated)` after one CartPole-v1 step from `state` under `action`.
#[pyfunction]
pub fn cartpole_step<'py>(
    py: Python<'py>,
    state: PyArrayLike1<'py, f64, AllowTypeChange>,
    action: u8,
) -> PyResult<StepResult<'py>> {
    let s: State = state.as_slice().ok().and_then(|v| v.try_into().ok()).ok_or_else(|| {
        invalid("state", format!("shape {:?} (expected 4 floats x, x_dot, theta, theta_dot)", state.shape()))
    })?;
    if action > 1 {
        return Err(invalid("action", format!("{action} (expected 0 or 1)")));
    }
    let p = Params::default();
    let next = explicit_euler(&p, &s, p.action_force(action));
    let obs = next.map(|v| v as f32);
    Ok((PyArray1::from_slice(py, &next), PyArray1::from_slice(py, &obs), p.is_terminal(&next)))
}

/// gymnasium's `AutoresetMode` values.
fn autoreset_mode(name: &str) -> PyResult<Autoreset> {
    match name {
        "NextStep" => Ok(Autoreset::NextStep),
        "SameStep" => Ok(Autoreset::SameStep),
        "Disabled" => Ok(Autoreset::Disabled),
        other => {
            Err(invalid("autoreset mode", format!("'{other}' (expected NextStep, SameStep or Disabled)")))
        }
    }
}

/// `obj` as a 1-D numpy array of `n` entries (an int64 array passes as is, anything else goes
/// through `numpy.asarray`), with its dtype kind (`b`, `i`, `u`, `f`, …).
pub fn array1<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    n: usize,
    what: &str,
) -> PyResult<(Bound<'py, PyAny>, char)> {
    if obj.cast::<PyArray1<i64>>().map(|a| a.len() == n).unwrap_or(false) {
        return Ok((obj.clone(), 'i'));
    }
    let a = py.import("numpy")?.call_method1("asarray", (obj,))?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    if shape != [n] {
        return Err(invalid(what, format!("shape {shape:?} for {n} environments (expected ({n},))")));
    }
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    Ok((a, kind.chars().next().unwrap_or('?')))
}

/// CartPole-v1's 0/1 actions from an integer (or boolean) array of `n`.
pub fn actions_u8(py: Python<'_>, obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<u8>> {
    let (a, kind) = array1(py, obj, n, "actions")?;
    if !matches!(kind, 'b' | 'i' | 'u') {
        let dtype = a.getattr("dtype")?.str()?.to_string();
        return Err(invalid("actions", format!("dtype {dtype} (expected integers 0 or 1)")));
    }
    let arr = match a.cast::<PyArray1<i64>>() {
        Ok(arr) => arr.clone(),
        Err(_) => a.call_method1("astype", ("int64",))?.cast_into::<PyArray1<i64>>()?,
    };
    let ro = arr.try_readonly().map_err(|e| invalid("actions", e.to_string()))?;
    ro.as_array()
        .iter()
        .enumerate()
        .map(|(i, &a)| match a {
            0 | 1 => Ok(a as u8),
            _ => Err(invalid("action", format!("{a} for environment {i} (expected 0 or 1)"))),
        })
        .collect()
}

/// What one `step` returns: observations, rewards, terminations, truncations, and (SameStep
/// only) the final observations, NaN in the rows of episodes that did not end.
type StepArrays<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Option<Bound<'py, PyArray2<f32>>>,
);

/// `n` CartPole-v1 environments, environment `i` drawing its resets from its own numpy generator.
#[pyclass(module = "polebench._core", name = "Batch")]
pub struct PyBatch {
    inner: Batch<GymStarts>,
}

#[pymethods]
impl PyBatch {
    /// One environment per entry of `entropy` (a seed's little-endian 32-bit words).
    #[new]
    #[pyo3(signature = (entropy, autoreset = "NextStep", max_steps = 500))]
    fn new(entropy: Vec<Vec<u32>>, autoreset: &str, max_steps: u32) -> PyResult<Self> {
        if entropy.is_empty() {
            return Err(invalid("num_envs", "0 (need at least one environment)"));
        }
        if max_steps == 0 {
            return Err(invalid("max_episode_steps", "0 (need at least one step)"));
        }
        let mut inner = Batch::new(entropy.len(), GymStarts::new(&entropy), autoreset_mode(autoreset)?);
        inner.max_steps = max_steps;
        Ok(PyBatch { inner })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.len()
    }

    /// Reseed environment `env`'s generator with a seed's 32-bit words.
    fn seed(&mut self, env: usize, entropy: Vec<u32>) -> PyResult<()> {
        if env >= self.inner.len() {
            return Err(invalid("environment", format!("{env} (the batch has {})", self.inner.len())));
        }
        self.inner.starts_mut().seed(env, &entropy);
        Ok(())
    }

    /// Start new episodes in the environments `mask` selects (every one without a mask): from
    /// the rows of `states` when given, else from `U(low, high)` on each environment's own
    /// generator. Returns every environment's observation.
    #[pyo3(signature = (mask = None, states = None, low = None, high = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        mask: Option<PyReadonlyArray1<'py, bool>>,
        states: Option<PyReadonlyArray2<'py, f64>>,
        low: Option<[f64; 4]>,
        high: Option<[f64; 4]>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.inner.len();
        let mask: Vec<bool> = match mask {
            Some(m) if m.len() != n => {
                return Err(invalid("reset_mask", format!("{} entries for {n} environments", m.len())))
            }
            Some(m) => m.as_array().to_vec(),
            None => vec![true; n],
        };
        let starts: Option<Vec<State>> = match states {
            Some(s) if s.shape() != [n, 4] => {
                return Err(invalid("state", format!("shape {:?} (expected ({n}, 4))", s.shape())))
            }
            Some(s) => {
                let rows: Vec<State> =
                    s.as_array().rows().into_iter().map(|r| [r[0], r[1], r[2], r[3]]).collect();
                if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| !r.iter().all(|v| v.is_finite()))
                {
                    return Err(invalid(
                        "state",
                        format!("{r:?} for environment {i} (every component must be finite)"),
                    ));
                }
                Some(rows)
            }
            None => None,
        };
        let (low, high) = (low.unwrap_or(crate::np_random::LOW), high.unwrap_or(crate::np_random::HIGH));
        for i in (0..n).filter(|&i| mask[i]) {
            let s = match &starts {
                Some(v) => v[i],
                None => self.inner.starts_mut().draw(i, &low, &high),
            };
            self.inner.reset_to(i, s);
        }
        let obs = PyArray2::<f32>::zeros(py, [n, 4], false);
        // SAFETY: `obs` was just created and is not shared yet.
        self.inner.observe(unsafe { obs.as_slice_mut()? });
        Ok(obs)
    }

    /// Step every environment with `actions` (0 or 1 each) under the batch's autoreset mode.
    fn step<'py>(&mut self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<StepArrays<'py>> {
        let n = self.inner.len();
        let actions = actions_u8(py, actions, n)?;
        // Every element of these four is written by the step (numpy's `empty`).
        let (obs, reward, terminated, truncated) = unsafe {
            (
                PyArray2::<f32>::new(py, [n, 4], false),
                PyArray1::<f64>::new(py, [n], false),
                PyArray1::<bool>::new(py, [n], false),
                PyArray1::<bool>::new(py, [n], false),
            )
        };
        let final_obs = match self.inner.autoreset {
            Autoreset::SameStep => Some(PyArray1::from_vec(py, vec![f32::NAN; 4 * n]).reshape([n, 4])?),
            _ => None,
        };
        // SAFETY: the arrays were just created here and are not shared until returned.
        let out = unsafe {
            StepOut {
                obs: obs.as_slice_mut()?,
                reward: reward.as_slice_mut()?,
                terminated: terminated.as_slice_mut()?,
                truncated: truncated.as_slice_mut()?,
                final_obs: match &final_obs {
                    Some(f) => Some(f.as_slice_mut()?),
                    None => None,
                },
            }
        };
        let batch = &mut self.inner;
        guarded(py, move || batch.step(&actions, out))?;
        Ok((obs, reward, terminated, truncated, final_obs))
    }

    /// Every environment's current float64 state `[x, x_dot, theta, theta_dot]`, `(n, 4)`.
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self.inner.states().iter().flatten().copied().collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.len(), 4])
    }
}
