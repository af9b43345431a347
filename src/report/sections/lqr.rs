//! The LQR section: gain, Riccati convergence, Q and R sweeps and basin numbers as tables, and
//! any region-of-attraction grid as a map.

use super::{grids, html, shapes};
use crate::report::sources::LQR;
use serde_json::Value;

pub fn render(doc: Option<Value>) -> String {
    let Some(doc) = doc else { return html::no_data(LQR.command) };
    format!("{}{}", html::value(&shapes::pruned(&doc)), grids(&doc, "lqr"))
}
