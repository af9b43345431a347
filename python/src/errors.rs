//! The boundary: every polebench error becomes a Python exception carrying the Rust message
//! (`FileNotFoundError` for a missing file, `ValueError` for bad input or a file that is not what
//! polebench wrote), and no panic reaches Python as a panic — [`guarded`] runs Rust work with the
//! GIL released inside `catch_unwind` and reports a panic as a `RuntimeError` naming it a bug.

use polebench::Error;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The Python exception for a polebench error, with the error's own one-line message.
pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        Error::Io { .. } => PyOSError::new_err(msg),
        Error::InvalidInput { .. } | Error::Corrupt { .. } | Error::EpisodeFinished => {
            PyValueError::new_err(msg)
        }
        _ => PyRuntimeError::new_err(msg),
    }
}

/// A `ValueError` built from `what` and `detail` the way the crate words invalid input.
pub fn invalid(what: &str, detail: impl Into<String>) -> PyErr {
    to_py(Error::invalid(what, detail))
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// A caught panic as the `RuntimeError` that names it a bug.
fn reported<T>(r: std::thread::Result<polebench::Result<T>>) -> PyResult<T> {
    match r {
        Ok(r) => r.map_err(to_py),
        Err(p) => Err(PyRuntimeError::new_err(format!(
            "polebench internal error (a bug; please report it): {}",
            panic_message(&*p)
        ))),
    }
}

/// Run `f` with the GIL released; a polebench error becomes its exception, a panic a
/// `RuntimeError`.
pub fn guarded<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> polebench::Result<T> + Send,
{
    reported(py.detach(|| catch_unwind(AssertUnwindSafe(f))))
}

/// [`guarded`] with the GIL kept, for work too short to repay releasing and retaking it.
pub fn guarded_attached<T, F>(f: F) -> PyResult<T>
where
    F: FnOnce() -> polebench::Result<T>,
{
    reported(catch_unwind(AssertUnwindSafe(f)))
}
