//! Kaplan–Meier curves of steps-to-threshold: for each configuration, the fraction of seeds
//! that have not yet reached threshold after t environment steps, as a step function. Runs that
//! never reached it are censored at the budget, so a curve that stays above zero at the budget
//! says how many runs failed.

use super::{colour, err, Figure, SIZE};
use plotters::prelude::*;

/// The Kaplan–Meier estimate as step vertices `(t, S(t))`, starting at `(0, 1)`.
/// `runs[i]` is `Some(t)` for a run that reached threshold at `t`, `None` for one censored at
/// `budget`.
pub fn kaplan_meier(runs: &[Option<f64>], budget: f64) -> Vec<(f64, f64)> {
    let mut events: Vec<(f64, bool)> =
        runs.iter().map(|r| r.map_or((budget, false), |t| (t, true))).collect();
    // At tied times events come before censorings, the usual convention.
    events.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    let mut at_risk = events.len() as f64;
    let mut s = 1.0;
    let mut pts = vec![(0.0, 1.0)];
    let mut i = 0;
    while i < events.len() {
        let t = events[i].0;
        let (mut d, mut c) = (0.0, 0.0);
        while i < events.len() && events[i].0 == t {
            if events[i].1 {
                d += 1.0;
            } else {
                c += 1.0;
            }
            i += 1;
        }
        if d > 0.0 {
            pts.push((t, s));
            s *= 1.0 - d / at_risk;
            pts.push((t, s));
        }
        at_risk -= d + c;
    }
    pts.push((budget, s));
    pts
}

/// Draw one curve per `(name, runs)`.
pub fn curves(title: &str, groups: &[(String, Vec<Option<f64>>)], budget: f64) -> Figure {
    if groups.is_empty() {
        return Err(format!("{title}: no runs to plot"));
    }
    let mut buf = String::new();
    {
        let e = err(title);
        let root = SVGBackend::with_string(&mut buf, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(0f64..budget * 1.02, 0f64..1.05)
            .map_err(&e)?;
        chart
            .configure_mesh()
            .x_desc("environment steps")
            .y_desc("fraction not yet at threshold")
            .x_label_formatter(&|v| format!("{:.0}k", v / 1000.0))
            .draw()
            .map_err(&e)?;
        for (i, (name, runs)) in groups.iter().enumerate() {
            let c = colour(i);
            chart
                .draw_series(LineSeries::new(kaplan_meier(runs, budget), c.stroke_width(2)))
                .map_err(&e)?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(&e)?;
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::super::testutil::count;
    use super::*;

    #[test]
    fn kaplan_meier_drops_by_the_fraction_at_risk_and_stays_up_for_censored_runs() {
        let km = kaplan_meier(&[Some(10.0), Some(20.0), None, Some(20.0)], 100.0);
        assert_eq!(
            km,
            vec![(0.0, 1.0), (10.0, 1.0), (10.0, 0.75), (20.0, 0.75), (20.0, 0.25), (100.0, 0.25)]
        );
        // All solved: ends at zero.
        assert_eq!(kaplan_meier(&[Some(5.0)], 9.0).last(), Some(&(9.0, 0.0)));
    }

    #[test]
    fn one_line_and_one_legend_entry_per_group() {
        let groups = vec![
            ("baseline".to_string(), vec![Some(60e3), Some(62e3), Some(65e3)]),
            ("no_clip".to_string(), vec![Some(120e3), None, None]),
        ];
        let svg = curves("km", &groups, 150e3).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("baseline") && svg.contains("no_clip"));
        // Two curves and two legend swatches.
        assert!(count(&svg, "<polyline") >= 4);
    }
}
