//! Line charts with points: failures against disturbance width (LQR against PPO) and energy
//! drift against time (two integrators). One helper, two labelled uses.

use super::{colour, err, span, Figure, SIZE};
use plotters::prelude::*;

/// A named series of `(x, y)` points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Draw each series as a line with its points marked.
pub fn chart(title: &str, x_desc: &str, y_desc: &str, series: &[Series]) -> Figure {
    if series.iter().all(|s| s.points.is_empty()) {
        return Err(format!("{title}: no points to plot"));
    }
    let (x0, x1) = span(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let (y0, y1) = span(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let mut buf = String::new();
    {
        let e = err(title);
        let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
        let mut chart = super::frame(&root, title, (40, 60), x0..x1, y0..y1)?;
        chart.configure_mesh().x_desc(x_desc).y_desc(y_desc).draw().map_err(&e)?;
        for (i, s) in series.iter().enumerate() {
            let c = colour(i);
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))
                .map_err(&e)?
                .label(s.name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
            // Few points (a width sweep) get markers; dense series (a time trace) do not.
            if s.points.len() <= 40 {
                chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, c.filled()))).map_err(&e)?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(&e)?;
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

/// Failures out of N episodes against the half-width of the widened initial velocities.
pub fn failures_vs_width(series: &[Series], episodes: Option<u64>) -> Figure {
    let y = match episodes {
        Some(n) => format!("failures out of {n} episodes"),
        None => "failures".to_string(),
    };
    chart("Failures as initial velocities widen", "half-width w of U(−w, w), rad/s and m/s", &y, series)
}

/// Relative energy drift (%) against step, zero control.
pub fn energy_drift(series: &[Series]) -> Figure {
    chart("Energy drift with no control", "step", "energy drift, % of initial", series)
}

#[cfg(test)]
mod tests {
    use super::super::testutil::count;
    use super::*;

    #[test]
    fn failures_chart_has_a_line_and_markers_per_series() {
        let w = [0.5, 1.0, 1.5, 2.0, 2.5];
        let s = vec![
            Series {
                name: "LQR".into(),
                points: w.iter().zip([0.0, 0.0, 6.0, 28.0, 61.0]).map(|(a, b)| (*a, b)).collect(),
            },
            Series {
                name: "PPO median".into(),
                points: w.iter().zip([12.0, 48.0, 88.0, 116.0, 140.0]).map(|(a, b)| (*a, b)).collect(),
            },
        ];
        let svg = failures_vs_width(&s, Some(200)).unwrap();
        assert!(svg.contains("LQR") && svg.contains("PPO median") && svg.contains("out of 200"));
        assert_eq!(count(&svg, "<circle"), 10);
        assert!(count(&svg, "<polyline") >= 4);
        assert!(failures_vs_width(&[], None).is_err());
    }

    #[test]
    fn energy_chart_draws_dense_series_without_markers() {
        let s = vec![Series {
            name: "explicit".into(),
            points: (0..500).map(|t| (t as f64, 0.3 * t as f64)).collect(),
        }];
        let svg = energy_drift(&s).unwrap();
        assert_eq!(count(&svg, "<circle"), 0);
        assert!(svg.contains("explicit"));
    }
}
