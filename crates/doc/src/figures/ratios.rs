//! Per-axis dot plot of ratios to a reference (the leaderboard's figure): one row per axis, the
//! ratio on a log scale with the reference at 1 (a dashed vertical line), and for each family a
//! dot at its median with a line over its range. Families are offset within a row so that
//! equal medians stay visible. A ratio of 0 (a family that fails at the axis's nominal end)
//! sits at the left edge, drawn hollow; an infinite one at the right edge, hollow too.

use super::legend::{self, text_width, Mark};
use super::{colour, err, font, rgb, Drawn, TICK_PX};
use crate::palette;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The size of this kind: 16 axis rows and a legend of one family per row (names are long) need
/// more height than [`super::WIDE`].
pub const SIZE: (u32, u32) = (640, 840);

/// One family's medians and ranges, one per axis (`None`: no ratio on that axis).
pub struct Series {
    pub name: String,
    pub ratios: Vec<Option<(f64, f64, f64)>>,
}

/// The plot: axis names (rows, top to bottom) and the families.
pub struct Ratios {
    pub title: String,
    pub reference: String,
    pub axes: Vec<String>,
    pub series: Vec<Series>,
}

/// log10 bounds of the plot: every finite positive ratio, and 1, with a margin.
fn bounds(series: &[Series]) -> (f64, f64) {
    let logs = series
        .iter()
        .flat_map(|s| s.ratios.iter().flatten())
        .flat_map(|(m, a, b)| [*m, *a, *b])
        .filter(|v| v.is_finite() && *v > 0.0)
        .map(f64::log10);
    let (lo, hi) = logs.fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    (lo.floor().min(-1.0) - 0.15, hi.ceil().max(1.0) + 0.15)
}

/// Whether family `i` reuses a colour of an earlier one (the palette has eight): it is then drawn
/// with squares instead of dots, so that no two families look alike.
fn second_round(i: usize) -> bool {
    i >= palette::SERIES.len()
}

impl crate::Plot for Ratios {
    fn kind(&self) -> &'static str {
        "ratios"
    }

    fn svg(&self) -> Drawn {
        let title = self.title.as_str();
        if self.axes.is_empty() || self.series.is_empty() {
            return Err(format!("{title}: nothing to plot"));
        }
        let (x0, x1) = bounds(&self.series);
        let n = self.axes.len() as f64;
        let clamp = |v: f64| {
            if v <= 0.0 {
                x0
            } else if !v.is_finite() {
                x1
            } else {
                v.log10().clamp(x0, x1)
            }
        };
        let mark = |i| if second_round(i) { Mark::Square } else { Mark::Dot };
        let keys = legend::keys(self.series.iter().map(|s| s.name.as_str()), mark);
        // The axis names are the y labels: the label area is as wide as the longest, plus the tick.
        let longest = self.axes.iter().map(|a| text_width(a, TICK_PX)).fold(0.0, f64::max);
        let label_area = (longest + 14.0).ceil() as u32;
        super::svg_with_legend(SIZE, title, &keys, |root| {
            let e = err(title);
            let mut chart = super::frame(root, title, (44, label_area), x0..x1, -0.5..(n - 0.5))?;
            let names = self.axes.clone();
            let row = |y: &f64| {
                let i = (n - 1.0 - y.round()) as usize;
                ((y - y.round()).abs() < 1e-6).then(|| names.get(i).cloned()).flatten().unwrap_or_default()
            };
            let ratio = |x: &f64| crate::fmt::sig(10f64.powf(*x), 2);
            let mut m = super::mesh(
                &mut chart,
                &format!("ratio to {} (log scale; > 1 more robust)", self.reference),
                "",
            );
            m.disable_y_mesh()
                .y_labels(self.axes.len())
                .y_label_formatter(&row)
                .x_label_formatter(&ratio)
                .draw()
                .map_err(&e)?;
            let line = vec![(0.0, -0.5), (0.0, n - 0.5)];
            let style = rgb(palette::REFERENCE).stroke_width(1);
            chart
                .draw_series(std::iter::once(plotters::element::DashedPathElement::new(line, 6, 4, style)))
                .map_err(&e)?;
            let k = self.series.len() as f64;
            for (si, s) in self.series.iter().enumerate() {
                let c = colour(si);
                let dy = if k > 1.0 { 0.35 - 0.7 * si as f64 / (k - 1.0) } else { 0.0 };
                for (ai, r) in s.ratios.iter().enumerate() {
                    let Some((med, lo, hi)) = r else { continue };
                    let y = n - 1.0 - ai as f64 + dy;
                    let seg = vec![(clamp(*lo), y), (clamp(*hi), y)];
                    chart
                        .draw_series(std::iter::once(PathElement::new(seg, c.stroke_width(1))))
                        .map_err(&e)?;
                    let edge = *med <= 0.0 || !med.is_finite();
                    let dot = if edge { c.stroke_width(2) } else { c.filled() };
                    let at = (clamp(*med), y);
                    if second_round(si) {
                        let square = EmptyElement::at(at) + Rectangle::new([(-3, -3), (3, 3)], dot);
                        chart.draw_series(std::iter::once(square)).map_err(&e)?;
                    } else {
                        chart.draw_series(std::iter::once(Circle::new(at, 3, dot))).map_err(&e)?;
                    }
                }
            }
            let (px, py) = chart.backend_coord(&(0.0, n - 0.5));
            let style = font(TICK_PX).pos(Pos::new(HPos::Left, VPos::Bottom));
            root.draw(&Text::new(format!("{} = 1", self.reference), (px + 4, py - 2), style)).map_err(&e)?;
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::svg_read::*;
    use super::*;
    use crate::Plot;

    #[test]
    fn one_dot_per_family_and_axis_with_a_reference_line() {
        let r = Ratios {
            title: "leaderboard".into(),
            reference: "LQR".into(),
            axes: vec!["θ̇₀".into(), "delay".into(), "area".into()],
            series: vec![
                Series { name: "A".into(), ratios: vec![Some((0.3, 0.1, 0.5)), Some((2.0, 1.0, 4.0)), None] },
                Series {
                    name: "B".into(),
                    ratios: vec![Some((0.0, 0.0, 0.2)), Some((1.0, 1.0, 1.0)), Some((0.05, 0.01, 0.1))],
                },
            ],
        };
        let svg = r.svg().unwrap();
        // 5 dots drawn + 2 legend markers.
        assert_eq!(count(&svg, "<circle"), 7);
        assert!(svg.contains("θ̇₀") && svg.contains("delay") && svg.contains("LQR = 1"));
        assert_legible(&svg);
        assert_palette(&svg);
        // A ninth family takes the first colour again, drawn as squares (and keyed so).
        let nine = Ratios {
            series: (0..9)
                .map(|i| Series { name: format!("F{i}"), ratios: vec![Some((0.5, 0.4, 0.6))] })
                .collect(),
            axes: vec!["θ̇₀".into()],
            ..r
        };
        let svg = nine.svg().unwrap();
        assert_eq!(count(&svg, "<circle"), 8 + 8);
        let squares = rects(&svg).into_iter().filter(|r| r.2 <= 8.0 && r.3 <= 8.0).count();
        assert_eq!(squares, 2, "one drawn, one in the legend");
        assert!(Ratios { title: "e".into(), reference: "LQR".into(), axes: vec![], series: vec![] }
            .svg()
            .is_err());
    }
}
