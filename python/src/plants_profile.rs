//! The core of `polebench.profile(policy, plant=…)` on the further plants: a checkpoint or a
//! Python callable measured as `polebench plants` measures each of its controllers
//! (`polebench::plants_study`: nominal return and time to the goal, the region of attraction
//! with its mirror check, the robustness profile), returned as that row's JSON. The settings are
//! checked against the command line's bounds and the plant's axes before anything runs.

use crate::args::{bounded, repr};
use crate::controller::{with_controller, Answers, PyController};
use crate::errors::{guarded, invalid, to_py};
use crate::policy::PyPolicy;
use crate::vec_env::Choices;
use polebench::plants::acrobot::Acrobot;
use polebench::plants::double_cartpole::DoubleCartPole;
use polebench::plants::pendulum::Pendulum;
use polebench::plants::{Plant, PlantId};
use polebench::plants_study::{self, bounds, Options, Row};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString, PyTuple};
use std::path::PathBuf;

/// The further plant `name` names; the cart-pole and unknown names are refused with the
/// allowed values.
fn further_plant(name: &str) -> PyResult<PlantId> {
    match name.parse().map_err(to_py)? {
        PlantId::CartPole => Err(invalid(
            "plant",
            "'cartpole' is not a further plant (expected pendulum, acrobot or double-cartpole)",
        )),
        id => Ok(id),
    }
}

/// `axes` as a list of axis ids (`None` keeps every axis).
fn axis_list(axes: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(axes) = axes else { return Ok(Vec::new()) };
    let wrong = || {
        PyTypeError::new_err(format!(
            "invalid axes: {} (expected a list of axis ids, e.g. ['delay'])",
            repr(axes)
        ))
    };
    if !axes.is_instance_of::<PyList>() && !axes.is_instance_of::<PyTuple>() {
        return Err(wrong());
    }
    let ids: Vec<String> = axes
        .try_iter()?
        .map(|a| a.and_then(|a| a.cast_into::<PyString>().map_err(|_| wrong())).map(|s| s.to_string()))
        .collect::<PyResult<_>>()?;
    if ids.is_empty() {
        return Err(invalid("axes", "[] (name at least one axis, or leave axes=None for every axis)"));
    }
    Ok(ids)
}

/// The settings from Python's keyword arguments (`None` keeps `plants`' default), each checked
/// against the bounds `polebench plants` checks, and the axes against the plant's.
fn options(
    id: PlantId,
    episodes: Option<&Bound<'_, PyAny>>,
    roa_points: Option<&Bound<'_, PyAny>>,
    noisy_episodes: Option<&Bound<'_, PyAny>>,
    axes: Option<&Bound<'_, PyAny>>,
) -> PyResult<Options> {
    let d = Options::default();
    let read = |o: Option<&Bound<'_, PyAny>>, b, default| o.map_or(Ok(default), |o| bounded(o, b));
    let opts = Options {
        episodes: read(episodes, &bounds::EPISODES, d.episodes)?,
        roa_points: read(roa_points, &bounds::ROA_POINTS, d.roa_points)?,
        noisy_episodes: read(noisy_episodes, &bounds::NOISY_EPISODES, d.noisy_episodes)?,
        axes: axis_list(axes)?,
        ..d
    };
    opts.validate().map_err(to_py)?;
    if let Some(detail) = plants_study::unknown_axis(id, &opts).map_err(to_py)? {
        return Err(invalid("axes", detail));
    }
    Ok(opts)
}

/// What a Python policy of plant `id` answers: `forces` (`None` for the plant's own action)
/// asks for float inputs, which Pendulum-v1 always takes and Acrobot-v1 never does.
fn answers(id: PlantId, forces: Option<bool>) -> PyResult<Answers> {
    let refuse = |v: bool, why: &str| {
        invalid("forces", format!("{} for {id} ({why})", if v { "True" } else { "False" }))
    };
    Ok(match (id, forces) {
        (PlantId::Pendulum, Some(false)) => {
            return Err(refuse(false, "Pendulum-v1's action is a float torque"))
        }
        (PlantId::Pendulum, _) => Answers::Inputs {
            what: "Pendulum-v1's policy returns float torques in N·m (e.g. np.zeros(n, np.float32))",
        },
        (PlantId::Acrobot, Some(true)) => {
            return Err(refuse(true, "Acrobot-v1's actions are the integers 0, 1 or 2"))
        }
        (PlantId::Acrobot, _) => {
            Answers::Discrete { choices: Choices { count: 3, plant: "Acrobot-v1" }, hint: "" }
        }
        (_, Some(true)) => Answers::Inputs {
            what: "with forces=True the policy returns float forces in newtons (without it, \
                   integers 0 or 1 are the double cart-pole's actions)",
        },
        (_, _) => Answers::Discrete {
            choices: Choices { count: 2, plant: "the double cart-pole" },
            hint: "; for forces in newtons, call profile(policy, plant='double-cartpole', forces=True)",
        },
    })
}

/// A Python callable's row on `plant`, every round one batch on this thread.
fn callable_row<P: Plant>(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    plant: P,
    id: PlantId,
    opts: &Options,
    (float64_obs, answers): (bool, Answers),
) -> PyResult<Row> {
    let c = PyController::new(policy, plant.clone(), float64_obs, answers);
    with_controller(py, c, |c| plants_study::measure_row_one_batch(c, None, &plant, id, opts))
}

/// Whether `policy` names a checkpoint: a path, or a loaded `Policy`.
fn is_checkpoint(py: Python<'_>, policy: &Bound<'_, PyAny>) -> PyResult<bool> {
    Ok(policy.is_instance_of::<PyPolicy>()
        || policy.is_instance_of::<PyString>()
        || policy.is_instance(&py.import("os")?.getattr("PathLike")?)?)
}

/// A checkpoint's row: a path is loaded for plant `id` (another plant's checkpoint is refused
/// naming both); a `Policy` object (a cart-pole checkpoint) is refused the same way.
fn checkpoint_row(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    id: PlantId,
    opts: &Options,
) -> PyResult<Option<Row>> {
    if let Ok(p) = policy.cast::<PyPolicy>() {
        let p = p.get();
        return Err(to_py(polebench::ppo::checkpoint::wrong_plant(p.file(), p.plant(), id)));
    }
    if !is_checkpoint(py, policy)? {
        return Ok(None);
    }
    let path: PathBuf = policy.extract()?;
    let opts = opts.clone();
    guarded(py, move || {
        let loaded = polebench::ppo::load_checkpoint_for(&path, id)?;
        plants_study::measure_policy(id, &loaded, &opts)
    })
    .map(Some)
}

/// `polebench plants`' row of `policy` (a checkpoint path, or a callable from float32
/// observations `(n, obs_dim)` to actions `(n,)`) on the further plant `plant`, as JSON with
/// `plants.json`'s keys: `label`, `seed`, `nominal`, `map`, `profile`.
#[pyfunction]
#[pyo3(signature = (policy, plant, episodes = None, roa_points = None, noisy_episodes = None, axes = None, forces = None, float64_obs = false))]
#[allow(clippy::too_many_arguments)]
pub fn plant_profile(
    py: Python<'_>,
    policy: &Bound<'_, PyAny>,
    plant: &str,
    episodes: Option<&Bound<'_, PyAny>>,
    roa_points: Option<&Bound<'_, PyAny>>,
    noisy_episodes: Option<&Bound<'_, PyAny>>,
    axes: Option<&Bound<'_, PyAny>>,
    forces: Option<bool>,
    float64_obs: bool,
) -> PyResult<String> {
    let id = further_plant(plant)?;
    let opts = options(id, episodes, roa_points, noisy_episodes, axes)?;
    if is_checkpoint(py, policy)? {
        let given = match forces {
            _ if float64_obs => Some(("float64_obs", true)),
            Some(v) => Some(("forces", v)),
            None => None,
        };
        if let Some((key, v)) = given {
            return Err(invalid(
                key,
                format!(
                    "{} for a checkpoint (its head says what it answers, and it reads the plant's \
                     float32 observation; the setting is a callable's)",
                    if v { "True" } else { "False" }
                ),
            ));
        }
    }
    let answers = answers(id, forces)?;
    let row = match checkpoint_row(py, policy, id, &opts)? {
        Some(row) => row,
        None if !policy.is_callable() => {
            return Err(invalid(
                "policy",
                format!("{} (expected a callable or a checkpoint path)", repr(policy)),
            ))
        }
        None => {
            let how = (float64_obs, answers.clone());
            match (id, &answers) {
                (PlantId::Pendulum, _) => callable_row(py, policy, Pendulum::default(), id, &opts, how)?,
                (PlantId::Acrobot, _) => callable_row(py, policy, Acrobot::default(), id, &opts, how)?,
                // Float forces drive the continuous plant, as a Gaussian checkpoint does.
                (_, Answers::Inputs { .. }) => {
                    callable_row(py, policy, DoubleCartPole::continuous(), id, &opts, how)?
                }
                _ => callable_row(py, policy, DoubleCartPole::default(), id, &opts, how)?,
            }
        }
    };
    serde_json::to_string(&row).map_err(|e| invalid("profile", e.to_string()))
}
