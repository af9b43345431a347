//! Per-seed spread of a few measured figures beside one reference: for each column (e.g.
//! critical θ̇₀, critical ẋ₀) one dot per policy and a dashed line at the reference controller's
//! value (LQR's), so a reader sees how many seeds fall short of it and by how much.

use super::{colour, err, font, rgb, span, Drawn, TICK_PX, WIDE};
use crate::palette;
use plotters::prelude::*;

/// One column: its name, the reference value and one value per policy.
pub struct Column {
    pub name: String,
    pub reference: f64,
    pub values: Vec<f64>,
}

/// The columns side by side; `reference` names the line (in the plot, at its right end, where
/// no legend box can cover a dot or the line).
pub struct Spread {
    pub title: String,
    pub y_desc: String,
    pub reference: String,
    pub cols: Vec<Column>,
}

impl crate::Plot for Spread {
    fn kind(&self) -> &'static str {
        "spread"
    }

    fn svg(&self) -> Drawn {
        let (title, cols) = (self.title.as_str(), &self.cols);
        if cols.iter().all(|c| c.values.is_empty()) {
            return Err(format!("{title}: no values to plot"));
        }
        let (y0, y1) = span(cols.iter().flat_map(|c| c.values.iter().copied().chain([c.reference, 0.0])));
        let n = cols.len();
        super::svg_of(WIDE, title, |root| {
            let e = err(title);
            let mut chart = super::frame(root, title, (44, 64), -0.5f64..(n as f64 - 0.5), y0..y1)?;
            let names: Vec<String> = cols.iter().map(|c| c.name.clone()).collect();
            let column = |x: &f64| {
                let i = x.round();
                let on_column = (x - i).abs() < 1e-6 && i >= 0.0;
                on_column.then(|| names.get(i as usize).cloned()).flatten().unwrap_or_default()
            };
            let mut m = super::mesh(&mut chart, "", &self.y_desc);
            m.disable_x_mesh().x_labels(n).x_label_formatter(&column).draw().map_err(&e)?;
            let line = rgb(palette::REFERENCE);
            for (i, c) in cols.iter().enumerate() {
                let x = i as f64;
                let seg = vec![(x - 0.4, c.reference), (x + 0.4, c.reference)];
                chart
                    .draw_series(std::iter::once(plotters::element::DashedPathElement::new(
                        seg,
                        8,
                        4,
                        line.stroke_width(2),
                    )))
                    .map_err(&e)?;
                let (px, py) = chart.backend_coord(&(x + 0.4, c.reference));
                let label = format!("{} {:.3}", self.reference, c.reference);
                root.draw(&Text::new(label, (px - 70, py - 18), font(TICK_PX))).map_err(&e)?;
                let k = c.values.len().max(1) as f64;
                let col = colour(i);
                let dots = c.values.iter().enumerate().map(|(j, v)| {
                    // Spread sideways by policy order so equal values stay visible.
                    let dx = if k > 1.0 { -0.3 + 0.6 * j as f64 / (k - 1.0) } else { 0.0 };
                    Circle::new((x + dx, *v), 4, col.filled())
                });
                chart.draw_series(dots).map_err(&e)?;
            }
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
    fn one_dot_per_value_and_one_reference_line_per_column() {
        let cols = vec![
            Column { name: "critical θ̇₀".into(), reference: 2.17, values: vec![0.5, 1.0, 1.85] },
            Column { name: "critical ẋ₀".into(), reference: 2.44, values: vec![0.35, 0.85] },
        ];
        let s =
            Spread { title: "spread".into(), y_desc: "rad/s or m/s".into(), reference: "LQR".into(), cols };
        let svg = s.svg().unwrap();
        assert_eq!(count(&svg, "<circle"), 5);
        assert!(svg.contains("critical θ̇₀") && svg.contains("LQR 2.170") && svg.contains("LQR 2.440"));
        assert_legible(&svg);
        assert_palette(&svg);
        let empty =
            Spread { title: "empty".into(), y_desc: String::new(), reference: "LQR".into(), cols: vec![] };
        assert!(empty.svg().is_err());
    }
}
