//! Steps-to-threshold per configuration: one dot per seed, the median as a bar and the
//! interquartile range as a whisker. Runs that never reached threshold are drawn as hollow
//! dots at budget + 1 and enter the median and IQR there (censored, as the study counts them);
//! the quantiles are `crate::stats`' (numpy's linear definition), the same as the study's tables.

use super::{colour, err, span, Figure, SIZE};
use crate::stats::quantile::quantile_sorted as quantile;
use plotters::prelude::*;

/// One configuration: its name and one entry per seed (`None` = never reached threshold).
pub struct Group {
    pub name: String,
    pub runs: Vec<Option<f64>>,
}

/// Draw the dot plot. `budget` is the training budget (censored runs sit at budget + 1).
pub fn steps_to_threshold(title: &str, groups: &[Group], budget: f64) -> Figure {
    if groups.is_empty() || groups.iter().all(|g| g.runs.is_empty()) {
        return Err(format!("{title}: no runs to plot"));
    }
    let censored = budget + 1.0;
    let value = |r: &Option<f64>| r.unwrap_or(censored);
    let (y0, y1) = span(groups.iter().flat_map(|g| g.runs.iter().map(value)));
    let n = groups.len();
    let mut buf = String::new();
    {
        let e = err(title);
        let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
        let mut chart = super::frame(&root, title, (60, 70), -0.5f64..(n as f64 - 0.5), y0..y1)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("environment steps to threshold")
            .y_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(&e)?;
        if budget >= y0 && budget <= y1 {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(-0.5, budget), (n as f64 - 0.5, budget)],
                    RGBColor(200, 40, 40).stroke_width(1),
                )))
                .map_err(&e)?;
        }
        for (i, g) in groups.iter().enumerate() {
            let c = colour(i);
            let x = i as f64;
            let k = g.runs.len().max(1) as f64;
            // Spread the dots sideways by seed index so equal values stay visible.
            let dots = g.runs.iter().enumerate().map(|(j, r)| {
                let dx = if k > 1.0 { -0.25 + 0.5 * j as f64 / (k - 1.0) } else { 0.0 };
                let style = if r.is_some() { c.filled() } else { c.stroke_width(2) };
                Circle::new((x + dx, value(r)), 4, style)
            });
            chart.draw_series(dots).map_err(&e)?;
            let mut v: Vec<f64> = g.runs.iter().map(value).collect();
            v.sort_by(f64::total_cmp);
            if v.is_empty() {
                continue;
            }
            let (q1, med, q3) = (quantile(&v, 0.25), quantile(&v, 0.5), quantile(&v, 0.75));
            let bars = [
                vec![(x - 0.35, med), (x + 0.35, med)],
                vec![(x, q1), (x, q3)],
                vec![(x - 0.1, q1), (x + 0.1, q1)],
                vec![(x - 0.1, q3), (x + 0.1, q3)],
            ];
            chart
                .draw_series(bars.into_iter().map(|p| PathElement::new(p, BLACK.stroke_width(2))))
                .map_err(&e)?;
            let solved = g.runs.iter().filter(|r| r.is_some()).count();
            let (px, py) = chart.backend_coord(&(x, y0));
            let label = format!("{} ({solved}/{})", g.name, g.runs.len());
            let style =
                ("sans-serif", 12).into_font().color(&BLACK).pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Top,
                ));
            // Many configurations: stagger the labels on two rows so neighbours do not overlap.
            let dy = if n > 4 && i % 2 == 1 { 24 } else { 8 };
            root.draw(&Text::new(label, (px, py + dy), style)).map_err(&e)?;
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
    fn one_dot_per_run_and_a_median_and_iqr_per_group() {
        let groups = vec![
            Group {
                name: "baseline".into(),
                runs: (0..16).map(|i| Some(60_000.0 + 300.0 * i as f64)).collect(),
            },
            Group {
                name: "no_clip".into(),
                runs: (0..16).map(|i| (i % 2 == 0).then_some(140_000.0)).collect(),
            },
        ];
        let svg = steps_to_threshold("seeds", &groups, 150_000.0).unwrap();
        assert!(svg.starts_with("<svg"));
        assert_eq!(count(&svg, "<circle"), 32);
        assert!(svg.contains("baseline (16/16)") && svg.contains("no_clip (8/16)"));
        // Hollow dots for the 8 censored runs.
        assert_eq!(count(&svg, "fill=\"none\""), 8 + count(&svg, "<polyline"));
        // 4 bars per group + the budget line.
        assert!(count(&svg, "<polyline") >= 9);
        assert!(steps_to_threshold("empty", &[], 1.0).is_err());
    }
}
