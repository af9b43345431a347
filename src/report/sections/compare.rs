//! LQR against PPO (basin table, widened sweeps) and the robustness section: tables as written,
//! failures-vs-width charts and region-of-attraction maps wherever their shapes appear.

use super::{grids, html, shapes, width_sweeps};
use serde_json::Value;

/// Either section: `id` names the figures, `command` is what fills it.
pub fn render(doc: Option<Value>, id: &str, command: &str) -> String {
    let Some(doc) = doc else { return html::no_data(command) };
    format!("{}{}{}", width_sweeps(&doc, id), grids(&doc, id), html::value(&shapes::pruned(&doc)))
}
