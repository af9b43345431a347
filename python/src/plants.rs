//! The further plants from Python (Pendulum-v1, Acrobot-v1, the double cart-pole): which plant a
//! name means, and `PlantModel`, one plant step of the single environments. The Python classes
//! keep the state (as gymnasium's do) and call [`PyPlantModel::step`] once per step.

use crate::args::repr;
use crate::errors::invalid;
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyUntypedArrayMethods};
use polebench::plants::acrobot::Acrobot;
use polebench::plants::double_cartpole::DoubleCartPole;
use polebench::plants::pendulum::Pendulum;
use polebench::plants::{Action, ActionSpace, Plant, PlantId, StateVector};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt};

/// One of the plants these classes step.
#[derive(Clone, Copy, Debug)]
pub enum AnyPlant {
    Pendulum(Pendulum),
    Acrobot(Acrobot),
    DoubleCartPole(DoubleCartPole),
}

/// `$body` with `$p` bound to the plant inside `$value`, whichever it is.
macro_rules! each_plant {
    ($value:expr, $p:ident => $body:expr) => {
        match $value {
            AnyPlant::Pendulum($p) => $body,
            AnyPlant::Acrobot($p) => $body,
            AnyPlant::DoubleCartPole($p) => $body,
        }
    };
}
pub(crate) use each_plant;

impl AnyPlant {
    /// The plant `name` names (`pendulum`, `acrobot`, `double-cartpole`); `continuous` picks the
    /// double cart-pole's force input and `g` Pendulum-v1's gravity (gymnasium's `g` argument),
    /// each refused for the other plants.
    pub fn named(name: &str, continuous: bool, g: Option<f64>) -> PyResult<Self> {
        let id: PlantId = name.parse().map_err(crate::errors::to_py)?;
        if let Some(g) = g {
            if !matches!(id, PlantId::Pendulum) {
                return Err(invalid(
                    "g",
                    format!("{g} for {name} (only pendulum takes g, as Pendulum-v1 does)"),
                ));
            }
            if !g.is_finite() {
                return Err(invalid("g", format!("{g} (expected a finite gravity in m/s²)")));
            }
        }
        let plant = match id {
            PlantId::Pendulum => {
                let defaults = polebench::plants::pendulum::Params::default();
                AnyPlant::Pendulum(Pendulum::new(polebench::plants::pendulum::Params {
                    g: g.unwrap_or(defaults.g),
                    ..defaults
                }))
            }
            PlantId::Acrobot => AnyPlant::Acrobot(Acrobot::default()),
            PlantId::DoubleCartPole if continuous => AnyPlant::DoubleCartPole(DoubleCartPole::continuous()),
            PlantId::DoubleCartPole => AnyPlant::DoubleCartPole(DoubleCartPole::default()),
            PlantId::CartPole => {
                return Err(invalid(
                    "plant",
                    "'cartpole' (its environments are CartPoleEnv and VectorCartPole; \
                     expected pendulum, acrobot or double-cartpole)",
                ))
            }
        };
        if continuous && !matches!(id, PlantId::DoubleCartPole) {
            return Err(invalid(
                "continuous",
                format!("True for {name} (only double-cartpole has both a discrete and a continuous action)"),
            ));
        }
        Ok(plant)
    }

    pub fn action_space(&self) -> ActionSpace {
        each_plant!(self, p => p.action_space())
    }

    /// The plant as tables name it.
    pub fn describe(&self) -> String {
        each_plant!(self, p => p.describe())
    }
}

/// The input `action` applies to `plant`: a discrete action an int in `0..n` (a bool, as
/// gymnasium's `Discrete` takes `True`, is the int it is), a continuous one any number that is
/// not NaN (out-of-range values are the plant's to clip, as gymnasium's Pendulum-v1 clips them).
pub fn input_of(plant: &AnyPlant, action: &Bound<'_, PyAny>) -> PyResult<f64> {
    let type_name = || action.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    match plant.action_space() {
        ActionSpace::Discrete(n) => {
            let v: i64 = if action.is_instance_of::<PyInt>() || action.is_instance_of::<PyBool>() {
                action.extract().unwrap_or(-1)
            } else {
                return Err(PyTypeError::new_err(format!(
                    "invalid action: {} is a {} (expected an int 0..={})",
                    repr(action),
                    type_name(),
                    n - 1
                )));
            };
            if !(0..i64::from(n)).contains(&v) {
                return Err(invalid("action", format!("{} (expected an int 0..={})", repr(action), n - 1)));
            }
            Ok(each_plant!(plant, p => p.input(Action::Discrete(v as u8))))
        }
        ActionSpace::Box { low, high } => {
            if !action.is_instance_of::<PyFloat>() && !action.is_instance_of::<PyInt>() {
                return Err(PyTypeError::new_err(format!(
                    "invalid action: {} is a {} (expected a float in [{low}, {high}])",
                    repr(action),
                    type_name()
                )));
            }
            let u: f64 = action.extract()?;
            if u.is_nan() {
                return Err(invalid("action", format!("nan (expected a float in [{low}, {high}])")));
            }
            Ok(u)
        }
    }
}

/// A state `what` of `plant`'s width from a float64 array.
pub fn state_of<P: Plant>(state: &PyArrayLike1<'_, f64, AllowTypeChange>, what: &str) -> PyResult<P::State> {
    state.as_slice().ok().and_then(P::State::from_slice).ok_or_else(|| {
        invalid(what, format!("shape {:?} (expected ({},) floats)", state.shape(), P::State::DIM))
    })
}

/// What one single-environment step returns: the float64 state, the float32 observation, the
/// reward and the termination flag.
type StepResult<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f32>>, f64, bool);

/// One step of `plant` from `state` under `input`.
fn step_one<'py, P: Plant>(
    py: Python<'py>,
    plant: &P,
    state: &PyArrayLike1<'py, f64, AllowTypeChange>,
    input: f64,
) -> PyResult<StepResult<'py>> {
    let s = state_of::<P>(state, "state")?;
    let next = plant.step(&s, input);
    let terminated = plant.terminated(&next);
    let reward = plant.reward(&s, &next, input, terminated);
    let mut obs = vec![0f32; plant.observation_dim()];
    plant.observe(&next, &mut obs);
    Ok((PyArray1::from_slice(py, next.as_ref()), PyArray1::from_vec(py, obs), reward, terminated))
}

/// The float32 observation of `state` by `plant`.
fn observe_one<'py, P: Plant>(
    py: Python<'py>,
    plant: &P,
    state: &PyArrayLike1<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let s = state_of::<P>(state, "state")?;
    let mut obs = vec![0f32; plant.observation_dim()];
    plant.observe(&s, &mut obs);
    Ok(PyArray1::from_vec(py, obs))
}

/// One of the further plants, stepped one state at a time.
#[pyclass(module = "polebench._core", name = "PlantModel", frozen)]
pub struct PyPlantModel {
    plant: AnyPlant,
}

#[pymethods]
impl PyPlantModel {
    #[new]
    #[pyo3(signature = (plant, continuous = false, g = None))]
    fn new(plant: &str, continuous: bool, g: Option<f64>) -> PyResult<Self> {
        Ok(PyPlantModel { plant: AnyPlant::named(plant, continuous, g)? })
    }

    /// The plant as tables name it ("Pendulum-v1").
    #[getter]
    fn name(&self) -> String {
        self.plant.describe()
    }

    /// `(state', observation', reward, terminated)` after one step from `state` under `action`.
    fn step<'py>(
        &self,
        py: Python<'py>,
        state: PyArrayLike1<'py, f64, AllowTypeChange>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<StepResult<'py>> {
        let input = input_of(&self.plant, action)?;
        each_plant!(&self.plant, p => step_one(py, p, &state, input))
    }

    /// The float32 observation of `state`, as the plant's step returns it.
    fn observe<'py>(
        &self,
        py: Python<'py>,
        state: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        each_plant!(&self.plant, p => observe_one(py, p, &state))
    }
}
