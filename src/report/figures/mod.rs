//! Figure helpers: each takes plain numbers and returns one SVG document drawn with `plotters`'
//! SVG backend, or an error message the report prints in the figure's place. None of them reads
//! files or knows a run directory's layout; the sections do that.

pub mod dots;
pub mod heatmap;
pub mod lines;
pub mod survival;

use plotters::style::RGBColor;

/// A figure's SVG text, or why it could not be drawn.
pub type Figure = Result<String, String>;

/// Series colours, in order (colour-blind-safe Okabe–Ito hues).
pub const SERIES: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(90, 90, 90),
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

/// Linear-interpolation quantile of sorted data (numpy's default), `q` in [0, 1].
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_numpy_linear() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert_eq!(quantile(&v, 0.25), 1.75);
        assert_eq!(quantile(&v, 0.75), 3.25);
        assert_eq!(quantile(&[7.0], 0.3), 7.0);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
