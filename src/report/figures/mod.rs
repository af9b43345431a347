//! Figure helpers: each takes plain numbers and returns one SVG document drawn with `plotters`'
//! SVG backend, or an error message the report prints in the figure's place. None of them reads
//! files or knows a run directory's layout; the sections do that.

pub mod dots;
pub mod heatmap;
pub mod lines;
pub mod spread;
pub mod survival;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::RGBColor;

/// The chart type every line/dot figure draws on.
pub type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The frame the line and dot figures share: a white background, the title as caption, and
/// axes over `x` × `y` with label areas `label_areas` = (x, y) px.
pub fn frame<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
    label_areas: (u32, u32),
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> Result<Chart<'a, 'b>, String> {
    let e = err(title);
    root.fill(&WHITE).map_err(&e)?;
    ChartBuilder::on(root)
        .caption(title, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(label_areas.0)
        .y_label_area_size(label_areas.1)
        .build_cartesian_2d(x, y)
        .map_err(&e)
}

/// A figure's SVG text, or why it could not be drawn.
pub type Figure = Result<String, String>;

/// Series colours, in order (the eight colour-blind-safe Okabe–Ito hues; the search has eight
/// configurations).
pub const SERIES: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(90, 90, 90),
    RGBColor(0, 0, 0),
];

/// The colour of series `i`.
pub fn colour(i: usize) -> RGBColor {
    SERIES[i % SERIES.len()]
}

/// Default figure size, px.
pub const SIZE: (u32, u32) = (640, 360);

/// Map any plotters error to the message shown instead of the figure.
pub fn err<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> String + '_ {
    move |e| format!("{what}: could not draw ({e:?})")
}

/// `(lo, hi)` spanning `values` with 5 % headroom, never empty.
pub fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
    (lo - pad, hi + pad)
}

#[cfg(test)]
pub(crate) mod testutil {
    /// Count occurrences of an SVG element, e.g. `"<circle"`.
    pub fn count(svg: &str, tag: &str) -> usize {
        svg.matches(tag).count()
    }
}
