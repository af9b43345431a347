//! `polebench.lqr`: the crate's Riccati design for CartPole-v1, returned as plain Python values
//! (the Python side wraps them in `LqrResult`).

use crate::errors::guarded;
use numpy::{PyArray1, PyArray2};
use polebench::cartpole::Params;
use polebench::lqr::{design_stabilising, Weights};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Design the LQR with diagonal state weight `q` and input weight `r` on CartPole-v1's
/// linearisation: the keys of `polebench lqr --json` that describe the design.
#[pyfunction]
pub fn lqr<'py>(py: Python<'py>, q: [f64; 4], r: f64) -> PyResult<Bound<'py, PyDict>> {
    let l = guarded(py, move || Weights::new(q, r).and_then(|w| design_stabilising(&Params::default(), &w)))?;
    let d = PyDict::new(py);
    let mat = |m: &[[f64; 4]; 4]| PyArray2::from_vec2(py, &m.map(|row| row.to_vec())).map(|a| a.into_any());
    d.set_item("K", PyArray1::from_slice(py, &l.k))?;
    d.set_item("P", mat(&l.p)?)?;
    d.set_item("rho", l.rho)?;
    d.set_item("sweeps", l.sweeps)?;
    d.set_item("converged", l.converged)?;
    d.set_item("last_rel_change", l.last_rel_change)?;
    d.set_item("predicted_sweeps", l.predicted_sweeps)?;
    d.set_item("eigenvalues", l.eigenvalues.map(|z| (z.re, z.im)).to_vec())?;
    d.set_item("Ad", mat(&l.ad)?)?;
    d.set_item("Bd", PyArray1::from_slice(py, &l.bd))?;
    d.set_item("closed_loop", mat(&l.closed_loop)?)?;
    Ok(d)
}
