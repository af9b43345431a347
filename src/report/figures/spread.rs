//! Per-seed spread of a few measured figures beside one reference: for each column (e.g.
//! critical θ̇₀, critical ẋ₀) one dot per policy and a dashed line at the reference controller's
//! value (LQR's), so a reader sees how many seeds fall short of it and by how much.

use super::{colour, err, span, Figure, SIZE};
use plotters::prelude::*;

/// One column: its name, the reference value and one value per policy.
pub struct Column {
    pub name: String,
    pub reference: f64,
    pub values: Vec<f64>,
}

/// Draw the columns side by side; `reference` names the line (in the plot, at its right end,
/// where no legend box can cover a dot or the line).
pub fn columns(title: &str, y_desc: &str, reference: &str, cols: &[Column]) -> Figure {
    if cols.is_empty() || cols.iter().all(|c| c.values.is_empty()) {
        return Err(format!("{title}: no values to plot"));
    }
    let (y0, y1) = span(cols.iter().flat_map(|c| c.values.iter().copied().chain([c.reference, 0.0])));
    let n = cols.len();
    let mut buf = String::new();
    {
        let e = err(title);
        let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
        let mut chart = super::frame(&root, title, (40, 60), -0.5f64..(n as f64 - 0.5), y0..y1)?;
        let names: Vec<String> = cols.iter().map(|c| c.name.clone()).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 {
                    names.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc(y_desc)
            .draw()
            .map_err(&e)?;
        let line = RGBColor(200, 40, 40);
        for (i, c) in cols.iter().enumerate() {
            let x = i as f64;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x - 0.4, c.reference), (x + 0.4, c.reference)],
                    line.stroke_width(2),
                )))
                .map_err(&e)?;
            let (px, py) = chart.backend_coord(&(x + 0.4, c.reference));
            root.draw(&Text::new(
                format!("{reference} {:.3}", c.reference),
                (px - 60, py - 16),
                ("sans-serif", 12).into_font().color(&line),
            ))
            .map_err(&e)?;
            let k = c.values.len().max(1) as f64;
            let col = colour(i);
            let dots = c.values.iter().enumerate().map(|(j, v)| {
                // Spread sideways by policy order so equal values stay visible.
                let dx = if k > 1.0 { -0.3 + 0.6 * j as f64 / (k - 1.0) } else { 0.0 };
                Circle::new((x + dx, *v), 4, col.filled())
            });
            chart.draw_series(dots).map_err(&e)?;
        }
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::super::testutil::count;
    use super::*;

    #[test]
    fn one_dot_per_value_and_one_reference_line_per_column() {
        let cols = vec![
            Column { name: "critical θ̇₀".into(), reference: 2.17, values: vec![0.5, 1.0, 1.85] },
            Column { name: "critical ẋ₀".into(), reference: 2.44, values: vec![0.35, 0.85] },
        ];
        let svg = columns("spread", "rad/s or m/s", "LQR", &cols).unwrap();
        assert_eq!(count(&svg, "<circle"), 5);
        assert!(count(&svg, "stroke=\"#C82828\"") >= 2, "one reference line per column");
        assert!(svg.contains("critical θ̇₀") && svg.contains("LQR 2.170") && svg.contains("LQR 2.440"));
        assert!(columns("empty", "", "LQR", &[]).is_err());
    }
}
