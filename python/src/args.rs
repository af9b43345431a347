//! Checks of the arguments Python passes in, so that a wrong one is a `TypeError` or
//! `ValueError` naming the argument and what it may be, never an `OverflowError` or a
//! conversion message that names nothing. Integer arguments are ints (or numpy integers) but
//! not bools; a value out of range is shown as the caller wrote it.

use crate::errors::invalid;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt};

/// The allowed range of an integer argument, as the messages show it.
fn range(min: i128, max: Option<i128>) -> String {
    match max {
        Some(max) => format!("{min}..={max}"),
        None => format!(">= {min}"),
    }
}

/// `obj` as an integer in `min..=max` (no upper end for `None`): a `TypeError` for anything
/// that is not an integer, a `ValueError` for one out of range.
pub fn integer(obj: &Bound<'_, PyAny>, name: &str, min: i128, max: Option<i128>) -> PyResult<i128> {
    let not_int = || {
        let type_name = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
        PyTypeError::new_err(format!(
            "invalid {name}: {} is a {type_name} (need an int, {})",
            repr(obj),
            range(min, max)
        ))
    };
    if obj.is_instance_of::<PyBool>() {
        return Err(not_int());
    }
    // `operator.index` is what makes a numpy integer an int and refuses a float.
    let index = obj.py().import("operator")?.call_method1("index", (obj,)).map_err(|_| not_int())?;
    let int = index.cast::<PyInt>().map_err(|_| not_int())?;
    let out_of_range = || invalid(name, format!("{} (need {})", repr(obj), range(min, max)));
    // An int wider than 128 bits is out of every range here.
    let v: i128 = int.extract().map_err(|_| out_of_range())?;
    if v < min || max.is_some_and(|m| v > m) {
        return Err(out_of_range());
    }
    Ok(v)
}

/// `obj` as a setting bounded by the library's declaration (`polebench::profile::bounds`).
pub fn bounded(obj: &Bound<'_, PyAny>, b: &polebench::profile::Bound) -> PyResult<u32> {
    let v = integer(obj, b.key, b.min.into(), Some(b.max.into()))?;
    // In range, so it fits.
    Ok(v as u32)
}

/// `repr(obj)`, or a placeholder when its `__repr__` fails.
pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "<unprintable>".into())
}

/// The episode limit both environment classes take: at least one step, and no more than the
/// plant's step counter holds.
const MAX_EPISODE_STEPS: (i128, i128) = (1, u32::MAX as i128);

/// `obj` as `max_episode_steps`, checked against [`MAX_EPISODE_STEPS`].
pub fn max_episode_steps(obj: &Bound<'_, PyAny>) -> PyResult<u32> {
    let (min, max) = MAX_EPISODE_STEPS;
    // In range, so it fits.
    Ok(integer(obj, "max_episode_steps", min, Some(max))? as u32)
}

/// `CartPoleEnv`'s check of `max_episode_steps`, the same as `VectorCartPole`'s.
#[pyfunction]
pub fn check_max_episode_steps(obj: &Bound<'_, PyAny>) -> PyResult<u32> {
    max_episode_steps(obj)
}
