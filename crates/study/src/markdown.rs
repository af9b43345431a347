//! `summary.md`: the summary's own document ([`Summary::doc`]) as Markdown. Kept as the
//! function the study's CLI prints with; the layout is the summary's.

use super::summary::Summary;

/// Render the whole summary.
pub fn render(s: &Summary) -> String {
    polebench_doc::markdown::render(&s.doc())
}
