//! The figure kinds, each one file holding its data and its drawing: [`lines`] (series of
//! points), [`dots`] (one dot per seed with median and IQR), [`survival`] (Kaplan–Meier
//! curves), [`grid`] (a region of attraction, cell by cell), [`spread`] (per-seed values beside
//! a reference) and [`animation`] (a recorded episode, cleaned by [`svg_clean`]). Each implements [`crate::Plot`], so
//! a result puts one in its document and the HTML renderer draws it; adding a kind is adding a
//! file here. None reads files or knows a run directory.
//!
//! Every kind draws with [`crate::palette`], writes no text smaller than
//! [`palette::MIN_TEXT_PX`] on screen, and has one size ([`WIDE`] for charts, [`grid::SIZE`]
//! for maps).

pub mod animation;
pub mod dots;
pub mod grid;
pub mod legend;
pub mod lines;
pub mod ratios;
pub mod spread;
pub mod survival;
pub mod svg_clean;
pub mod svg_read;

use crate::palette::{self, Rgb};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::RGBColor;

/// The chart type every line/dot figure draws on.
pub type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A figure's SVG text, or why it could not be drawn.
pub type Drawn = Result<String, String>;

/// The drawing area a figure draws on.
pub type Root<'b> = DrawingArea<SVGBackend<'b>, plotters::coord::Shift>;

/// One SVG document of `size` px: `draw` fills it, and any error is the figure's message.
pub fn svg_of(size: (u32, u32), title: &str, draw: impl FnOnce(&Root<'_>) -> Result<(), String>) -> Drawn {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(err(title))?;
    }
    Ok(buf)
}

/// One SVG document of `size` px with the legend band for `keys` under the drawing: `draw`
/// fills the area above the band (see [`legend`]).
pub fn svg_with_legend(
    size: (u32, u32),
    title: &str,
    keys: &[legend::Key],
    draw: impl FnOnce(&Root<'_>) -> Result<(), String>,
) -> Drawn {
    let svg = svg_of(size, title, |root| {
        root.fill(&WHITE).map_err(err(title))?;
        draw(&legend::plot_area(root, keys))
    })?;
    Ok(legend::insert(svg, keys, size))
}

/// The margin around every chart's and map's plotting area and its labels, px.
pub const MARGIN: u32 = 12;

/// The size of every chart (lines, dots, survival, spread), px.
pub const WIDE: (u32, u32) = (640, 400);

/// A palette colour as plotters wants it.
pub fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// The colour of series `i`.
pub fn colour(i: usize) -> RGBColor {
    rgb(palette::series(i))
}

/// A sans-serif font that shows `px` pixels high: plotters' SVG backend writes `font-size` as
/// the style's size / 1.24, so ask for that much more.
pub fn font(px: u32) -> TextStyle<'static> {
    ("sans-serif", (px as f64 * 1.24).ceil()).into_font().color(&rgb(palette::INK))
}

/// Tick labels, axis descriptions, legends and in-plot labels, and the title, px.
pub const TICK_PX: u32 = palette::MIN_TEXT_PX;
pub const DESC_PX: u32 = 14;
pub const LEGEND_PX: u32 = 13;
pub const TITLE_PX: u32 = 16;

/// The frame every chart shares: a white background, the title as caption, and axes over
/// `x` × `y` with label areas `label_areas` = (x, y) px.
pub fn frame<'a, 'b>(
    root: &'a Root<'b>,
    title: &str,
    label_areas: (u32, u32),
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> Result<Chart<'a, 'b>, String> {
    let e = err(title);
    root.fill(&WHITE).map_err(&e)?;
    ChartBuilder::on(root)
        .caption(title, font(TITLE_PX))
        .margin(MARGIN)
        .x_label_area_size(label_areas.0)
        .y_label_area_size(label_areas.1)
        .build_cartesian_2d(x, y)
        .map_err(&e)
}

/// The axes every chart shares, its styles applied: tick labels and descriptions at their sizes.
pub type Mesh<'a, 'c, 'b> =
    plotters::chart::MeshStyle<'a, 'c, RangedCoordf64, RangedCoordf64, SVGBackend<'b>>;

/// `chart`'s mesh with the shared text styles and the axis descriptions; the caller adds what is
/// particular to its kind and draws it.
pub fn mesh<'a, 'b: 'a, 'c>(chart: &'c mut Chart<'a, 'b>, x_desc: &str, y_desc: &str) -> Mesh<'a, 'c, 'b> {
    let mut m = chart.configure_mesh();
    m.label_style(font(TICK_PX)).axis_desc_style(font(DESC_PX)).x_desc(x_desc).y_desc(y_desc);
    m
}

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
