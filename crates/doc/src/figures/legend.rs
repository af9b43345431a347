//! The legend every multi-series figure draws: a band under the plot, outside the plotting area,
//! so that no legend box can cover a point, a line or a bar. Entries flow left to right in
//! columns as wide as the longest name, as many columns as fit the figure's width, and the band
//! takes as many rows as that needs; the figure keeps its size and the plot above gives up the
//! band's height. The band is a `<g class="legend">`, so a reader of the SVG (the browser test)
//! knows where it is.
//!
//! Text widths are estimated, not measured: [`text_width`] uses per-character advances of the
//! widest common sans-serif (DejaVu Sans), so a browser with a narrower font only leaves more room.

use super::{Root, LEGEND_PX};
use crate::html::esc;
use crate::palette::{self, Rgb};
use std::fmt::Write;

/// How a series is drawn, and so its key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A line (a curve or a trace).
    Line,
    /// A filled dot (a point per seed, a median).
    Dot,
    /// A filled square (a dot's stand-in once the palette's colours come round again).
    Square,
}

/// One entry of a legend.
#[derive(Clone, Debug)]
pub struct Key {
    pub name: String,
    pub colour: Rgb,
    pub mark: Mark,
}

/// One key per series name, series `i` in the palette's colour `i`, drawn as `mark(i)`.
pub fn keys<'a>(names: impl IntoIterator<Item = &'a str>, mark: impl Fn(usize) -> Mark) -> Vec<Key> {
    names
        .into_iter()
        .enumerate()
        .map(|(i, name)| Key { name: name.to_string(), colour: palette::series(i), mark: mark(i) })
        .collect()
}

/// Height of one row of entries, px.
const ROW: u32 = 20;
/// Room for the key before the name, and between columns, px.
const KEY: f64 = 26.0;
const GAP: f64 = 18.0;
/// The band's inset from the figure's left and right edges, px.
const INSET: f64 = 16.0;

/// The advance of `c` in em of DejaVu Sans, rounded up per class of character.
fn advance(c: char) -> f64 {
    match c {
        '\u{0300}'..='\u{036f}' => 0.0,
        'i' | 'j' | 'l' | '.' | ',' | ':' | ';' | '\'' | '|' | '!' | 'I' => 0.32,
        'f' | 't' | 'r' | ' ' | '(' | ')' | '[' | ']' | '-' => 0.42,
        'm' | 'w' | 'M' | 'W' | '%' => 1.0,
        'A'..='Z' => 0.78,
        '0'..='9' => 0.64,
        'a'..='z' => 0.64,
        _ => 0.7,
    }
}

/// The width of `text` at `px` pixels, estimated from above.
pub fn text_width(text: &str, px: u32) -> f64 {
    text.chars().map(advance).sum::<f64>() * px as f64
}

/// The column width, the number of columns and the number of rows of `keys` in a figure `width`
/// px wide; entry `i` goes to column `i % columns`, row `i / columns`.
fn layout(keys: &[Key], width: u32) -> (f64, usize, usize) {
    let widest = keys.iter().map(|k| text_width(&k.name, LEGEND_PX)).fold(0.0, f64::max);
    let column = KEY + widest + GAP;
    let columns =
        (((width as f64 - 2.0 * INSET + GAP) / column).floor() as usize).clamp(1, keys.len().max(1));
    (column, columns, keys.len().div_ceil(columns))
}

/// The band's height for `keys` in a figure `width` px wide (0 with no keys).
pub fn band_height(keys: &[Key], width: u32) -> u32 {
    if keys.is_empty() {
        return 0;
    }
    let (_, _, rows) = layout(keys, width);
    rows as u32 * ROW + 8
}

/// The area of `root` above the band for `keys`: the plot draws there.
pub fn plot_area<'b>(root: &Root<'b>, keys: &[Key]) -> Root<'b> {
    let (w, h) = root.dim_in_pixel();
    let band = band_height(keys, w);
    if band == 0 {
        return root.clone();
    }
    root.split_vertically(h.saturating_sub(band)).0
}

/// The band as SVG for a figure of `size`, to insert before the figure's closing tag.
pub fn svg(keys: &[Key], size: (u32, u32)) -> String {
    if keys.is_empty() {
        return String::new();
    }
    let (column, columns, _) = layout(keys, size.0);
    let top = (size.1 - band_height(keys, size.0)) as f64 + 4.0;
    let ink = palette::hex(palette::INK);
    let mut out = String::from("<g class=\"legend\">");
    for (i, k) in keys.iter().enumerate() {
        let x = INSET + (i % columns) as f64 * column;
        let y = top + (i / columns) as f64 * ROW as f64 + ROW as f64 / 2.0;
        let c = palette::hex(k.colour);
        match k.mark {
            Mark::Line => write!(
                out,
                "<line x1=\"{x}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"{c}\" stroke-width=\"2\"/>",
                x + 18.0
            ),
            Mark::Dot => write!(out, "<circle cx=\"{}\" cy=\"{y}\" r=\"4\" fill=\"{c}\"/>", x + 9.0),
            Mark::Square => write!(
                out,
                "<rect x=\"{}\" y=\"{}\" width=\"8\" height=\"8\" fill=\"{c}\"/>",
                x + 5.0,
                y - 4.0
            ),
        }
        .expect("writing to a String");
        write!(
            out,
            "<text x=\"{}\" y=\"{y}\" dominant-baseline=\"central\" font-family=\"sans-serif\" \
             font-size=\"{LEGEND_PX}\" fill=\"{ink}\">{}</text>",
            x + KEY,
            esc(&k.name)
        )
        .expect("writing to a String");
    }
    out.push_str("</g>");
    out
}

/// `svg`, a whole figure, with the band for `keys` inserted before its closing tag.
pub fn insert(mut svg: String, keys: &[Key], size: (u32, u32)) -> String {
    let band = self::svg(keys, size);
    match svg.rfind("</svg>") {
        Some(at) => svg.insert_str(at, &band),
        None => svg.push_str(&band),
    }
    svg
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(names: &[&str]) -> Vec<Key> {
        names.iter().map(|n| Key { name: n.to_string(), colour: palette::BLUE, mark: Mark::Line }).collect()
    }

    #[test]
    fn entries_flow_into_columns_and_rows_that_fit_the_width() {
        // Short names: all on one row of a 640 px figure.
        assert_eq!(band_height(&keys(&["LQR", "PPO median", "PPO worst"]), 640), ROW + 8);
        // A long name: one column, one row per entry.
        let long = keys(&["polebench PPO, robust: pushes p 0.02, |Δθ̇|, |Δẋ| ≤ 1.0 (16 seeds)", "LQR", "MPC"]);
        assert_eq!(band_height(&long, 640), 3 * ROW + 8);
        assert_eq!(band_height(&[], 640), 0);
        let svg = svg(&long, (640, 400));
        assert!(svg.starts_with("<g class=\"legend\">") && svg.ends_with("</g>"));
        assert_eq!(svg.matches("<text").count(), 3);
        assert!(svg.contains("|Δθ̇|, |Δẋ| ≤ 1.0"));
    }

    #[test]
    fn widths_are_estimated_from_above_and_combining_marks_take_none() {
        assert_eq!(text_width("θ̇", 10), text_width("θ", 10));
        assert!(text_width("mmm", 12) > text_width("iii", 12));
        // DejaVu Sans's average lowercase advance is about 0.6 em: the estimate is not below it.
        assert!(text_width("abcdefghijklmnopqrstuvwxyz", 10) >= 0.6 * 26.0 * 10.0 * 0.9);
    }
}
