//! The Rust half of `CartPoleEnv` and `VectorCartPole`: one plant step for the single
//! environment, and `Batch`, the whole vector environment stepped in one call with the GIL
//! released, its outputs written straight into fresh numpy arrays.

use crate::args::{integer, max_episode_steps, repr};
use crate::errors::{guarded, guarded_attached, invalid};
use crate::np_random::{add_words, GymStarts};
use numpy::{
    AllowTypeChange, Element, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayLike1, PyArrayMethods,
    PyReadonlyArray1, PyReadonlyArray2, PyUntypedArray, PyUntypedArrayMethods,
};
use polebench::cartpole::batch::{Autoreset, Batch, StepOut};
use polebench::cartpole::{explicit_euler, Params, State};
use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyInt, PySequence, PyString};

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
pub(crate) fn autoreset_mode(name: &str) -> PyResult<Autoreset> {
    match name {
        "NextStep" => Ok(Autoreset::NextStep),
        "SameStep" => Ok(Autoreset::SameStep),
        "Disabled" => Ok(Autoreset::Disabled),
        other => {
            Err(invalid("autoreset mode", format!("'{other}' (expected NextStep, SameStep or Disabled)")))
        }
    }
}

/// `obj` as a 1-D numpy array of `n` entries: an ndarray as it is, anything else through
/// `numpy.asarray`.
pub fn array1<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    n: usize,
    what: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let a = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let converted = py.import("numpy")?.call_method1("asarray", (obj,)).map_err(|e| {
                PyTypeError::new_err(format!(
                    "invalid {what}: {} is not an array of numbers ({e})",
                    repr(obj)
                ))
            })?;
            converted.cast_into::<PyUntypedArray>()?
        }
    };
    if a.shape() != [n] {
        return Err(invalid(what, format!("shape {:?} for {n} environments (expected ({n},))", a.shape())));
    }
    Ok(a)
}

/// A discrete action space as the action readers check it: `0..count`, and the plant's name
/// for the messages.
#[derive(Clone, Copy, Debug)]
pub struct Choices {
    pub count: u8,
    pub plant: &'static str,
}

/// CartPole-v1's two actions.
pub const CARTPOLE: Choices = Choices { count: 2, plant: "CartPole-v1" };

impl Choices {
    /// The allowed values in words: "0 or 1", "0, 1 or 2".
    pub fn words(self) -> String {
        let all: Vec<String> = (0..self.count).map(|v| v.to_string()).collect();
        match all.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
            _ => all.join(""),
        }
    }
}

/// Copy `arr`'s values into `out`; the index and value (as given) of the first outside
/// `0..count`.
fn ints_to_u8<T>(arr: &Bound<'_, PyArray1<T>>, count: u8, out: &mut Vec<u8>) -> Result<(), (usize, i128)>
where
    T: Element + Copy + Into<i128>,
{
    out.clear();
    // SAFETY: the GIL is held and nothing runs Python code while the view is read, so no one
    // writes the array meanwhile.
    let view = unsafe { arr.as_array() };
    for (i, &a) in view.iter().enumerate() {
        match a.into() {
            v if (0..i128::from(count)).contains(&v) => out.push(v as u8),
            v => return Err((i, v)),
        }
    }
    Ok(())
}

/// Whether `obj` is a sequence of Python bools: gymnasium's `Discrete` takes `True` as the int
/// it is, and refuses a numpy bool.
fn python_bools(obj: &Bound<'_, PyAny>) -> bool {
    !obj.is_instance_of::<PyUntypedArray>()
        && obj
            .try_iter()
            .is_ok_and(|it| it.into_iter().all(|x| x.is_ok_and(|x| x.is_exact_instance_of::<PyBool>())))
}

/// The dtype of `a` as numpy names it.
fn dtype_name(a: &Bound<'_, PyUntypedArray>) -> String {
    a.dtype().str().map(|s| s.to_string()).unwrap_or_else(|_| "?".into())
}

/// The discrete actions (`0..choices.count`) for `n` environments from `obj` (an integer array
/// or sequence), written into `out`. Bool arrays and floats are refused as gymnasium's action
/// space refuses them; a value outside the space is reported as given.
pub fn read_actions(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    n: usize,
    what: &str,
    choices: Choices,
    out: &mut Vec<u8>,
) -> PyResult<()> {
    let a = array1(py, obj, n, what)?;
    let c = choices.count;
    let r = if let Ok(x) = a.cast::<PyArray1<i64>>() {
        ints_to_u8(x, c, out)
    } else if let Ok(x) = a.cast::<PyArray1<i32>>() {
        ints_to_u8(x, c, out)
    } else if let Ok(x) = a.cast::<PyArray1<u8>>() {
        ints_to_u8(x, c, out)
    } else if let Ok(x) = a.cast::<PyArray1<u64>>() {
        ints_to_u8(x, c, out)
    } else if let Ok(x) = a.cast::<PyArray1<i8>>() {
        ints_to_u8(x, c, out)
    } else if let Ok(x) = a.cast::<PyArray1<i16>>() {
        ints_to_u8(x, c, out)
    } else if let Ok(x) = a.cast::<PyArray1<u16>>() {
        ints_to_u8(x, c, out)
    } else if let Ok(x) = a.cast::<PyArray1<u32>>() {
        ints_to_u8(x, c, out)
    } else {
        return read_other(py, obj, &a, n, what, choices, out);
    };
    r.map_err(|(i, v)| invalid("action", format!("{v} for environment {i} (expected {})", choices.words())))
}

/// [`read_actions`] for what is not a native-order integer array: Python bools, integers in
/// the other byte order, and the refusals.
fn read_other(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    a: &Bound<'_, PyUntypedArray>,
    n: usize,
    what: &str,
    choices: Choices,
    out: &mut Vec<u8>,
) -> PyResult<()> {
    let dtype = a.dtype();
    let words = choices.words();
    match dtype.kind() {
        b'b' if python_bools(obj) => {
            read_actions(py, &a.call_method1("astype", ("int64",))?, n, what, choices, out)
        }
        b'b' => Err(invalid(
            what,
            format!(
                "dtype bool (expected integers {words}: {}'s action space refuses numpy bools, \
                 as SyncVectorEnv does; convert them with .astype(np.int64))",
                choices.plant
            ),
        )),
        b'i' | b'u' if !dtype.is_native_byteorder().unwrap_or(true) => {
            let native = a.call_method1("astype", (dtype.call_method1("newbyteorder", ("=",))?,))?;
            read_actions(py, &native, n, what, choices, out)
        }
        _ => Err(invalid(what, format!("dtype {} (expected integers {words})", dtype_name(a)))),
    }
}

/// What one `step` returns: observations, rewards, terminations, truncations, and (SameStep
/// only) the final observations, NaN in the rows of episodes that did not end.
pub type StepArrays<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Option<Bound<'py, PyArray2<f32>>>,
);

/// The most environments one batch holds: about 70 bytes of state each, and 25 bytes of
/// outputs per step, so the largest batch stays well inside the memory of a small machine.
pub const MAX_ENVS: i128 = 1 << 24;

/// Batches at least this large step with the GIL released; below it, releasing and taking the
/// GIL back costs a noticeable share of the step.
const DETACH_MIN_ENVS: usize = 1024;

/// One batch step of `n` environments whose observations are `width` floats: the arrays it
/// returns (SameStep's final observations NaN-filled), written by `step`, which runs with the GIL
/// released from [`DETACH_MIN_ENVS`] environments up. Every vector environment steps through it.
pub fn batch_step<'py, F>(
    py: Python<'py>,
    n: usize,
    width: usize,
    same_step: bool,
    step: F,
) -> PyResult<StepArrays<'py>>
where
    F: for<'a> FnOnce(StepOut<'a>) -> polebench::Result<()> + Send,
{
    // SAFETY: every element of these four is written by the step (numpy's `empty`).
    let (obs, reward, terminated, truncated) = unsafe {
        (
            PyArray2::<f32>::new(py, [n, width], false),
            PyArray1::<f64>::new(py, [n], false),
            PyArray1::<bool>::new(py, [n], false),
            PyArray1::<bool>::new(py, [n], false),
        )
    };
    let final_obs = if same_step {
        // SAFETY: filled right here, before anything else sees it.
        let f = unsafe { PyArray2::<f32>::new(py, [n, width], false) };
        unsafe { f.as_slice_mut()? }.fill(f32::NAN);
        Some(f)
    } else {
        None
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
    let run = move || step(out);
    if n >= DETACH_MIN_ENVS {
        guarded(py, run)?;
    } else {
        guarded_attached(run)?;
    }
    Ok((obs, reward, terminated, truncated, final_obs))
}

/// `n` CartPole-v1 environments, environment `i` drawing its resets from its own numpy generator.
#[pyclass(module = "polebench._core", name = "Batch")]
pub struct PyBatch {
    inner: Batch<GymStarts>,
    /// The last step's actions as 0/1, kept so that a step allocates no action buffer.
    actions: Vec<u8>,
}

/// The seeds one `reset` applies: none, `base + i` for environment `i`, or one per environment.
pub(crate) enum Seeds {
    Keep,
    From(Vec<u32>),
    Each(Vec<Option<Vec<u32>>>),
}

/// `obj`'s little-endian 32-bit words as numpy's `SeedSequence` reads a seed: a Python int
/// (gymnasium's seeds are Python ints, bools included) that is not negative.
fn seed_words(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<u32>> {
    let int = obj.cast::<PyInt>().map_err(|_| {
        let type_name = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
        PyTypeError::new_err(format!(
            "invalid {what}: {} is a {type_name} (expected a Python int >= 0)",
            repr(obj)
        ))
    })?;
    if let Ok(v) = int.extract::<u64>() {
        return Ok(add_words(&[v as u32, (v >> 32) as u32], 0));
    }
    if int.lt(0)? {
        return Err(invalid(what, format!("{} (expected a Python int >= 0)", repr(obj))));
    }
    let bits: usize = int.call_method0("bit_length")?.extract()?;
    let bytes = int.call_method1("to_bytes", (bits.div_ceil(32) * 4, "little"))?;
    let bytes = bytes.cast::<PyBytes>()?.as_bytes();
    let words: Vec<u32> =
        bytes.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect();
    Ok(add_words(&words, 0))
}

/// gymnasium's `seed` argument of a vector reset: `None`, an int `s` (environment `i` gets
/// `s + i`) or one seed (an int or `None`) per environment.
pub(crate) fn parse_seeds(obj: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Seeds> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(Seeds::Keep) };
    if obj.is_instance_of::<PyInt>() {
        return Ok(Seeds::From(seed_words(obj, "seed")?));
    }
    let list = match obj.cast::<PySequence>() {
        Ok(seq) if !obj.is_instance_of::<PyString>() && !obj.is_instance_of::<PyBytes>() => seq.to_list()?,
        _ => {
            let type_name = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
            return Err(PyTypeError::new_err(format!(
                "invalid seed: {} is a {type_name} (expected None, a Python int >= 0, or one seed per environment)",
                repr(obj)
            )));
        }
    };
    if list.len() != n {
        return Err(invalid("seed", format!("{} seeds for {n} environments", list.len())));
    }
    let each = list
        .iter()
        .enumerate()
        .map(|(i, s)| if s.is_none() { Ok(None) } else { seed_words(&s, &format!("seed {i}")).map(Some) })
        .collect::<PyResult<_>>()?;
    Ok(Seeds::Each(each))
}

/// The rows of `states` (float64 `(n, 4)`), every component finite.
fn start_states(states: &PyReadonlyArray2<'_, f64>, n: usize) -> PyResult<Vec<State>> {
    if states.shape() != [n, 4] {
        return Err(invalid("state", format!("shape {:?} (expected ({n}, 4))", states.shape())));
    }
    let rows: Vec<State> = states.as_array().rows().into_iter().map(|r| [r[0], r[1], r[2], r[3]]).collect();
    for (i, r) in rows.iter().enumerate() {
        polebench::cartpole::text::check_state(&format!("options['state'] for environment {i}"), r)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    }
    Ok(rows)
}

#[pymethods]
impl PyBatch {
    /// `num_envs` environments, each generator seeded from fresh operating-system entropy.
    #[new]
    #[pyo3(signature = (num_envs, autoreset = "NextStep", max_steps = None))]
    fn new(
        py: Python<'_>,
        num_envs: &Bound<'_, PyAny>,
        autoreset: &str,
        max_steps: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let n = integer(num_envs, "num_envs", 1, Some(MAX_ENVS))? as usize;
        let max_steps = match max_steps {
            Some(m) => max_episode_steps(m)?,
            None => polebench::cartpole::env::MAX_EPISODE_STEPS,
        };
        let mode = autoreset_mode(autoreset)?;
        // One read of the operating system's entropy for every environment: `os.urandom`, as
        // numpy's `SeedSequence()` reads it.
        let entropy = py.import("os")?.call_method1("urandom", (16 * n,))?;
        let starts = GymStarts::from_entropy(entropy.cast::<PyBytes>()?.as_bytes());
        let mut inner = Batch::new(n, starts, mode);
        inner.max_steps = max_steps;
        Ok(PyBatch { inner, actions: Vec::with_capacity(n) })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.len()
    }

    /// Start new episodes in the environments `mask` selects (every one without a mask), after
    /// reseeding them with `seed` (gymnasium's vector `seed`): from the rows of `states` when
    /// given, else from `U(low, high)` on each environment's own generator. Every argument is
    /// checked before anything changes. Returns every environment's observation.
    #[pyo3(signature = (mask = None, states = None, low = None, high = None, seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        mask: Option<PyReadonlyArray1<'py, bool>>,
        states: Option<PyReadonlyArray2<'py, f64>>,
        low: Option<f64>,
        high: Option<f64>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.inner.len();
        let mask: Vec<bool> = match mask {
            Some(m) if m.len() != n => {
                return Err(invalid("reset_mask", format!("{} entries for {n} environments", m.len())))
            }
            Some(m) => m.as_array().to_vec(),
            None => vec![true; n],
        };
        let starts = states.map(|s| start_states(&s, n)).transpose()?;
        let (low, high) =
            (low.unwrap_or(crate::np_random::LOW[0]), high.unwrap_or(crate::np_random::HIGH[0]));
        if !(high - low).is_finite() {
            // numpy's `Generator.uniform` refuses these bounds with this error and message.
            return Err(PyOverflowError::new_err(format!(
                "high - low range exceeds valid bounds (options low {low}, high {high})"
            )));
        }
        let seeds = parse_seeds(seed, n)?;
        let g = self.inner.starts_mut();
        for i in (0..n).filter(|&i| mask[i]) {
            match &seeds {
                Seeds::Keep => {}
                Seeds::From(base) => g.seed(i, &add_words(base, i as u64)),
                Seeds::Each(each) => {
                    if let Some(w) = &each[i] {
                        g.seed(i, w)
                    }
                }
            }
        }
        let (low, high) = ([low; 4], [high; 4]);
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
        read_actions(py, actions, n, "actions", CARTPOLE, &mut self.actions)?;
        let same_step = matches!(self.inner.autoreset, Autoreset::SameStep);
        let (batch, actions) = (&mut self.inner, &self.actions);
        batch_step(py, n, 4, same_step, move |out| batch.step(actions, out))
    }

    /// Every environment's current float64 state `[x, x_dot, theta, theta_dot]`, `(n, 4)`.
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self.inner.states().iter().flatten().copied().collect();
        PyArray1::from_vec(py, flat).reshape([self.inner.len(), 4])
    }
}
