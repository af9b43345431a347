//! Line charts with points: failures against disturbance width (LQR against PPO, the robust
//! variants) and energy drift against time (two integrators). Sparse series (a sweep) get a
//! marker at every point; dense ones (a time trace) are lines only.

use super::legend::{self, Mark};
use super::{colour, err, span, Drawn, WIDE};
use plotters::prelude::*;

/// A named series of `(x, y)` points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Series on shared axes.
pub struct Lines {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub series: Vec<Series>,
}

impl Lines {
    /// Failures out of `episodes` against the half-width of the widened initial velocities.
    pub fn failures_vs_width(series: Vec<Series>, episodes: Option<u32>) -> Self {
        Lines {
            title: "Failures as initial velocities widen".into(),
            x_desc: "half-width w of U(−w, w), rad/s and m/s".into(),
            y_desc: episodes.map_or("failures".into(), |n| format!("failures out of {n} episodes")),
            series,
        }
    }

    /// Relative energy drift (%) against step, zero control.
    pub fn energy_drift(series: Vec<Series>) -> Self {
        Lines {
            title: "Energy drift with no control".into(),
            x_desc: "step".into(),
            y_desc: "energy drift, % of initial".into(),
            series,
        }
    }
}

impl crate::Plot for Lines {
    fn kind(&self) -> &'static str {
        "lines"
    }

    fn svg(&self) -> Drawn {
        let title = self.title.as_str();
        if self.series.iter().all(|s| s.points.is_empty()) {
            return Err(format!("{title}: no points to plot"));
        }
        let (x0, x1) = span(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
        let (y0, y1) = span(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
        let keys = legend::keys(self.series.iter().map(|s| s.name.as_str()), |_| Mark::Line);
        super::svg_with_legend(WIDE, title, &keys, |root| {
            let e = err(title);
            let mut chart = super::frame(root, title, (44, 64), x0..x1, y0..y1)?;
            super::mesh(&mut chart, &self.x_desc, &self.y_desc).draw().map_err(&e)?;
            for (i, s) in self.series.iter().enumerate() {
                let c = colour(i);
                chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))
                    .map_err(&e)?;
                if s.points.len() <= 40 {
                    chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, c.filled()))).map_err(&e)?;
                }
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
        let svg = Lines::failures_vs_width(s, Some(200)).svg().unwrap();
        assert!(svg.contains("LQR") && svg.contains("PPO median") && svg.contains("out of 200"));
        assert_eq!(count(&svg, "<circle"), 10);
        assert!(count(&svg, "<polyline") >= 4);
        assert_legible(&svg);
        assert_palette(&svg);
        assert!(Lines::failures_vs_width(vec![], None).svg().is_err());
    }

    #[test]
    fn a_series_increasing_in_data_is_drawn_increasing_at_its_coordinates() {
        // Convex in one series and concave in the other, so that swapping the axes (which
        // keeps a rising line rising) still breaks the straight-line map from data to screen.
        let convex: Vec<(f64, f64)> = (1..=6).map(|k| (k as f64, (k * k) as f64)).collect();
        let concave: Vec<(f64, f64)> = (1..=6).map(|k| (k as f64, 10.0 * (k as f64).sqrt())).collect();
        let s = vec![
            Series { name: "convex".into(), points: convex.clone() },
            Series { name: "concave".into(), points: concave.clone() },
        ];
        let svg = Lines::failures_vs_width(s, None).svg().unwrap();
        let lines = polylines(&svg);
        let circles = circles(&svg);
        for (i, data) in [convex, concave].iter().enumerate() {
            let c = crate::palette::hex(crate::palette::series(i));
            let line =
                lines.iter().find(|(s, p)| *s == c && p.len() == data.len()).expect("the series' line");
            assert_drawn_as(data, &line.1, 1.5);
            let marks: Vec<(f64, f64)> = circles.iter().filter(|m| m.2 == c).map(|m| (m.0, m.1)).collect();
            assert_drawn_as(data, &marks, 1.5);
        }
        // Both series share the axes: the convex one ends higher on screen (smaller y).
        let end = |i: usize| {
            lines
                .iter()
                .filter(|(s, p)| *s == crate::palette::hex(crate::palette::series(i)) && p.len() == 6)
                .map(|l| l.1[5].1)
                .next()
                .unwrap()
        };
        assert!(end(0) < end(1));
    }

    #[test]
    fn energy_chart_draws_dense_series_without_markers() {
        let s = vec![Series {
            name: "explicit".into(),
            points: (0..500).map(|t| (t as f64, 0.3 * t as f64)).collect(),
        }];
        let svg = Lines::energy_drift(s).svg().unwrap();
        assert_eq!(count(&svg, "<circle"), 0);
        assert!(svg.contains("explicit"));
    }
}
