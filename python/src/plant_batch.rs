//! `PlantBatch`, the Rust half of the further plants' vector environments: `n` environments of
//! one plant stepped in one call under gymnasium's NEXT_STEP or SAME_STEP autoreset, each
//! drawing its resets
//! from its own numpy generator as `SyncVectorEnv`'s sub-environments do, the outputs written
//! straight into fresh numpy arrays.

use crate::args::{integer, max_episode_steps};
use crate::errors::invalid;
use crate::np_random::{add_words, generators_from_entropy, next_double, pcg64};
use crate::plants::{each_plant, AnyPlant};
use crate::vec_env::{
    autoreset_mode, batch_step, parse_seeds, read_actions, Choices, Seeds, StepArrays, MAX_ENVS,
};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use polebench::cartpole::batch::{Autoreset, StepOut};
use polebench::plants::acrobot::Acrobot;
use polebench::plants::double_cartpole::DoubleCartPole;
use polebench::plants::pendulum::Pendulum;
use polebench::plants::{Action, ActionSpace, InitDist, Plant, StateVector};
use polebench::{Error, Result};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use rand_pcg::Lcg128Xsl64;

/// Where an environment is in its episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Never reset: stepping it is an error, as stepping gymnasium's before `reset()` is.
    Fresh,
    Running,
    /// The episode ended on the last step: the next step resets it (NEXT_STEP only).
    Ended,
}

/// `n` environments of plant `P`.
pub struct PlantBatch<P: Plant> {
    plant: P,
    max_steps: u32,
    /// SAME_STEP (reset on the ending step) rather than NEXT_STEP (on the step after).
    same_step: bool,
    /// The reset distribution's corners, as gymnasium's `uniform` draws them.
    low: P::State,
    high: P::State,
    /// Whether a drawn start is rounded to float32 (Acrobot-v1's `.astype(np.float32)`).
    round_f32: bool,
    rngs: Vec<Lcg128Xsl64>,
    states: Vec<P::State>,
    steps: Vec<u32>,
    phase: Vec<Phase>,
}

impl<P: Plant> PlantBatch<P> {
    /// One environment per generator, none reset yet.
    pub fn new(plant: P, rngs: Vec<Lcg128Xsl64>, max_steps: u32, same_step: bool, round_f32: bool) -> Self {
        let (low, high) = match plant.reset_distribution() {
            InitDist::Uniform { low, high } => (low, high),
            InitDist::Fixed(s) => (s, s),
        };
        let n = rngs.len();
        PlantBatch {
            plant,
            max_steps,
            same_step,
            low,
            high,
            round_f32,
            rngs,
            states: vec![P::State::zero(); n],
            steps: vec![0; n],
            phase: vec![Phase::Fresh; n],
        }
    }

    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// The states of environments `index`, flattened, and their width.
    fn rows(&self, index: &[usize]) -> (Vec<f64>, usize) {
        (index.iter().flat_map(|&i| self.states[i].as_ref().to_vec()).collect(), P::State::DIM)
    }

    /// Environment `i`'s start from `U(low, high)` on its own generator, component by component
    /// as numpy's `Generator.uniform` computes `low + (high − low)·u`.
    fn draw(&mut self, i: usize, low: &P::State, high: &P::State) -> P::State {
        let mut s = P::State::zero();
        for k in 0..P::State::DIM {
            let v = low[k] + (high[k] - low[k]) * next_double(&mut self.rngs[i]);
            s[k] = if self.round_f32 { f64::from(v as f32) } else { v };
        }
        s
    }

    /// Reset the environments `mask` selects: reseeded from `seeds` first, then started from
    /// `U(low, high)` (the plant's own bounds where not given).
    fn reset(&mut self, mask: &[bool], seeds: &Seeds, bounds: Option<(P::State, P::State)>) {
        let (low, high) = bounds.unwrap_or((self.low, self.high));
        for i in (0..self.len()).filter(|&i| mask[i]) {
            match seeds {
                Seeds::Keep => {}
                Seeds::From(base) => self.rngs[i] = pcg64(&add_words(base, i as u64)),
                Seeds::Each(each) => {
                    if let Some(w) = &each[i] {
                        self.rngs[i] = pcg64(w)
                    }
                }
            }
            let s = self.draw(i, &low, &high);
            self.start(i, s);
        }
    }

    fn start(&mut self, i: usize, s: P::State) {
        self.states[i] = s;
        self.steps[i] = 0;
        self.phase[i] = Phase::Running;
    }

    /// Every environment's observation, `n × obs_dim`.
    fn observe(&self, obs: &mut [f32]) {
        let d = self.plant.observation_dim();
        for (s, row) in self.states.iter().zip(obs.chunks_exact_mut(d)) {
            self.plant.observe(s, row);
        }
    }

    /// One step of every environment under `inputs` (one per environment). Under NEXT_STEP an
    /// ended episode resets instead, ignoring its input, with reward 0 and both flags false;
    /// under SAME_STEP the ending step resets at once, its last observation in `final_obs`.
    /// Checks that every environment has been reset before changing anything.
    pub fn step(&mut self, inputs: &[f64], out: StepOut<'_>) -> Result<()> {
        if let Some(i) = self.phase.iter().position(|&p| p == Phase::Fresh) {
            return Err(Error::invalid(
                "step",
                format!("environment {i} has not been reset; call reset() first"),
            ));
        }
        let d = self.plant.observation_dim();
        let (low, high) = (self.low, self.high);
        let StepOut { obs, reward, terminated, truncated, mut final_obs } = out;
        for (i, row) in obs.chunks_exact_mut(d).enumerate() {
            if self.phase[i] == Phase::Ended {
                let s = self.draw(i, &low, &high);
                self.start(i, s);
                self.plant.observe(&s, row);
                (reward[i], terminated[i], truncated[i]) = (0.0, false, false);
                continue;
            }
            let prev = self.states[i];
            let next = self.plant.step(&prev, inputs[i]);
            self.states[i] = next;
            self.steps[i] += 1;
            let term = self.plant.terminated(&next);
            let trunc = self.steps[i] >= self.max_steps;
            reward[i] = self.plant.reward(&prev, &next, inputs[i], term);
            (terminated[i], truncated[i]) = (term, trunc);
            self.phase[i] = if term || trunc { Phase::Ended } else { Phase::Running };
            match final_obs.as_deref_mut() {
                Some(f) if self.same_step && (term || trunc) => {
                    self.plant.observe(&next, &mut f[d * i..d * (i + 1)]);
                    let s = self.draw(i, &low, &high);
                    self.start(i, s);
                    self.plant.observe(&s, row);
                }
                _ => self.plant.observe(&next, row),
            }
        }
        Ok(())
    }
}

/// A batch of whichever plant.
enum AnyBatch {
    Pendulum(PlantBatch<Pendulum>),
    Acrobot(PlantBatch<Acrobot>),
    DoubleCartPole(PlantBatch<DoubleCartPole>),
}

macro_rules! each_batch {
    ($value:expr, $b:ident => $body:expr) => {
        match $value {
            AnyBatch::Pendulum($b) => $body,
            AnyBatch::Acrobot($b) => $body,
            AnyBatch::DoubleCartPole($b) => $body,
        }
    };
}

/// `n` environments of one of the further plants; the Python vector environments wrap it.
#[pyclass(module = "polebench._core", name = "PlantBatch")]
pub struct PyPlantBatch {
    inner: AnyBatch,
    plant: AnyPlant,
    /// The last step's discrete actions, kept so that a step allocates no action buffer.
    actions: Vec<u8>,
    /// The last step's inputs.
    inputs: Vec<f64>,
}

/// `(low, high)` given for a reset, each of the plant's width.
fn bounds<S: StateVector>(low: Option<Vec<f64>>, high: Option<Vec<f64>>) -> PyResult<Option<(S, S)>> {
    match (low, high) {
        (None, None) => Ok(None),
        (Some(l), Some(h)) => {
            let (lo, hi) = (S::from_slice(&l), S::from_slice(&h));
            match (lo, hi) {
                (Some(lo), Some(hi)) if (0..S::DIM).all(|k| (hi[k] - lo[k]).is_finite()) => {
                    Ok(Some((lo, hi)))
                }
                (Some(_), Some(_)) => Err(pyo3::exceptions::PyOverflowError::new_err(format!(
                    "high - low range exceeds valid bounds (options low {l:?}, high {h:?})"
                ))),
                _ => Err(invalid(
                    "reset bounds",
                    format!("{} and {} values (expected {} each)", l.len(), h.len(), S::DIM),
                )),
            }
        }
        _ => Err(invalid("reset bounds", "only one of low and high (expected both or neither)")),
    }
}

/// The reset mask: every environment without one.
fn mask_of(mask: Option<PyReadonlyArray1<'_, bool>>, n: usize) -> PyResult<Vec<bool>> {
    match mask {
        Some(m) if m.len() != n => {
            Err(invalid("reset_mask", format!("{} entries for {n} environments", m.len())))
        }
        Some(m) => Ok(m.as_array().to_vec()),
        None => Ok(vec![true; n]),
    }
}

impl PyPlantBatch {
    /// Every environment's input from `actions`: discrete actions read as the cart-pole batch
    /// reads them, continuous ones a float64 array of `n`, none NaN.
    fn read_inputs(&mut self, py: Python<'_>, actions: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = self.len();
        match self.plant.action_space() {
            ActionSpace::Discrete(count) => {
                let plant = self.plant_name();
                read_actions(py, actions, n, "actions", Choices { count, plant }, &mut self.actions)?;
                let plant = &self.plant;
                self.inputs.clear();
                self.inputs.extend(
                    self.actions.iter().map(|&a| each_plant!(plant, p => p.input(Action::Discrete(a)))),
                );
            }
            ActionSpace::Box { low, high } => {
                let a: PyReadonlyArray1<'_, f64> = actions.extract().map_err(|_| {
                    invalid("actions", format!("expected a float64 array of {n} inputs in [{low}, {high}]"))
                })?;
                if a.len() != n {
                    return Err(invalid("actions", format!("{} values for {n} environments", a.len())));
                }
                let view = a.as_array();
                if let Some(i) = view.iter().position(|u| u.is_nan()) {
                    return Err(invalid(
                        "actions",
                        format!("nan for environment {i} (expected a float in [{low}, {high}])"),
                    ));
                }
                self.inputs.clear();
                self.inputs.extend(view.iter());
            }
        }
        Ok(())
    }

    fn len(&self) -> usize {
        each_batch!(&self.inner, b => b.len())
    }

    fn plant_name(&self) -> &'static str {
        match self.plant {
            AnyPlant::Pendulum(_) => "Pendulum-v1",
            AnyPlant::Acrobot(_) => "Acrobot-v1",
            AnyPlant::DoubleCartPole(_) => "DoubleCartPole-v0",
        }
    }

    fn obs_dim(&self) -> usize {
        each_plant!(&self.plant, p => p.observation_dim())
    }
}

#[pymethods]
impl PyPlantBatch {
    /// `num_envs` environments of `plant`, each generator seeded from fresh operating-system
    /// entropy, under gymnasium's `autoreset` mode `NextStep` or `SameStep` (`g`: Pendulum-v1's
    /// gravity, as [`AnyPlant::named`] takes it).
    #[new]
    #[pyo3(signature = (plant, num_envs, continuous = false, max_steps = None, autoreset = "NextStep", g = None))]
    fn new(
        py: Python<'_>,
        plant: &str,
        num_envs: &Bound<'_, PyAny>,
        continuous: bool,
        max_steps: Option<&Bound<'_, PyAny>>,
        autoreset: &str,
        g: Option<f64>,
    ) -> PyResult<Self> {
        let chosen = AnyPlant::named(plant, continuous, g)?;
        let same_step = match autoreset_mode(autoreset)? {
            Autoreset::NextStep => false,
            Autoreset::SameStep => true,
            Autoreset::Disabled => {
                return Err(invalid(
                    "autoreset mode",
                    "'Disabled' (the further plants' vector environments take NextStep or SameStep)",
                ))
            }
        };
        let n = integer(num_envs, "num_envs", 1, Some(MAX_ENVS))? as usize;
        let max_steps = match max_steps {
            Some(m) => Some(max_episode_steps(m)?),
            None => None,
        };
        let entropy = py.import("os")?.call_method1("urandom", (16 * n,))?;
        let rngs = generators_from_entropy(entropy.cast::<PyBytes>()?.as_bytes());
        let steps = |default: u32| max_steps.unwrap_or(default);
        let inner = match chosen {
            AnyPlant::Pendulum(p) => {
                AnyBatch::Pendulum(PlantBatch::new(p, rngs, steps(p.max_steps()), same_step, false))
            }
            // Acrobot-v1's starts are float32 (`.astype(np.float32)`).
            AnyPlant::Acrobot(p) => {
                AnyBatch::Acrobot(PlantBatch::new(p, rngs, steps(p.max_steps()), same_step, true))
            }
            AnyPlant::DoubleCartPole(p) => {
                AnyBatch::DoubleCartPole(PlantBatch::new(p, rngs, steps(p.max_steps()), same_step, false))
            }
        };
        Ok(PyPlantBatch {
            inner,
            plant: chosen,
            actions: Vec::with_capacity(n),
            inputs: Vec::with_capacity(n),
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.len()
    }

    /// The width of one observation.
    #[getter]
    fn observation_dim(&self) -> usize {
        self.obs_dim()
    }

    /// Start new episodes in the environments `mask` selects (every one without a mask), after
    /// reseeding them with `seed` (gymnasium's vector `seed`), from `U(low, high)` (the plant's
    /// own bounds when not given). Every argument is checked before anything changes. Returns
    /// every environment's observation.
    #[pyo3(signature = (mask = None, low = None, high = None, seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        mask: Option<PyReadonlyArray1<'py, bool>>,
        low: Option<Vec<f64>>,
        high: Option<Vec<f64>>,
        seed: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.len();
        let mask = mask_of(mask, n)?;
        each_batch!(&mut self.inner, b => {
            let given = bounds(low, high)?;
            let seeds = parse_seeds(seed, n)?;
            b.reset(&mask, &seeds, given);
        });
        let obs = PyArray2::<f32>::zeros(py, [n, self.obs_dim()], false);
        // SAFETY: `obs` was just created and is not shared yet.
        each_batch!(&self.inner, b => b.observe(unsafe { obs.as_slice_mut()? }));
        Ok(obs)
    }

    /// Step every environment with `actions` (ints for a discrete plant, float64 inputs for a
    /// continuous one) under the batch's autoreset mode.
    fn step<'py>(&mut self, py: Python<'py>, actions: &Bound<'py, PyAny>) -> PyResult<StepArrays<'py>> {
        let n = self.len();
        self.read_inputs(py, actions)?;
        let (same_step, width) = (each_batch!(&self.inner, b => b.same_step), self.obs_dim());
        let (inner, inputs) = (&mut self.inner, &self.inputs);
        batch_step(py, n, width, same_step, move |out| each_batch!(inner, b => b.step(inputs, out)))
    }

    /// The float64 states of the environments `index` lists (every one without it), one row each.
    #[pyo3(signature = (index = None))]
    fn states<'py>(&self, py: Python<'py>, index: Option<Vec<usize>>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.len();
        let index = index.unwrap_or_else(|| (0..n).collect());
        if let Some(&i) = index.iter().find(|&&i| i >= n) {
            return Err(invalid("index", format!("{i} for {n} environments")));
        }
        let (flat, dim) = each_batch!(&self.inner, b => b.rows(&index));
        PyArray1::from_vec(py, flat).reshape([index.len(), dim])
    }
}
