//! Kaplan–Meier curves of a time to an event (a seed's steps to threshold, an episode's steps to
//! its goal): for each group, the fraction that has had its event by time t (1 − S(t)), drawn as
//! a step function, with its pointwise 95 % exponential-Greenwood band shaded
//! (`polebench_stats::kaplan_meier_bands`, lifelines' convention). The estimate is
//! `polebench_stats::kaplan_meier`; members without the event are censored at `budget` (the time
//! they ran), so a curve that ends below 1 says how many never had it.

use super::legend::{self, Mark};
use super::{colour, err, Drawn, WIDE};
use plotters::prelude::*;
use polebench_stats::{kaplan_meier, kaplan_meier_bands, Observation};

/// The level of the shaded bands.
pub const BAND_LEVEL: f64 = 0.95;

/// One curve per `(name, runs)`; `runs[i]` is `Some(t)` for a run that reached threshold at
/// `t`, `None` for one censored at `budget`.
pub struct Survival {
    pub title: String,
    pub groups: Vec<(String, Vec<Option<f64>>)>,
    pub budget: f64,
    /// The axes' descriptions.
    pub x_desc: String,
    pub y_desc: String,
    /// Tick labels in thousands ("70k": environment steps) rather than as they are.
    pub thousands: bool,
}

impl Survival {
    /// Steps to threshold of training runs, censored at `budget`: the seed study's curves.
    pub fn of_training(title: String, groups: Vec<(String, Vec<Option<f64>>)>, budget: f64) -> Self {
        Survival {
            title,
            groups,
            budget,
            x_desc: "environment steps".into(),
            y_desc: "fraction of seeds at threshold".into(),
            thousands: true,
        }
    }
}

fn observations(runs: &[Option<f64>], budget: f64) -> Vec<Observation> {
    runs.iter()
        .map(|r| match r {
            Some(t) => Observation { time: *t, event: true },
            None => Observation { time: budget, event: false },
        })
        .collect()
}

/// The vertices of a step function that is 0 from 0 and takes value v from each (t, v) on,
/// drawn to `end`.
fn steps(levels: impl Iterator<Item = (f64, f64)>, end: f64) -> Vec<(f64, f64)> {
    let mut pts = vec![(0.0, 0.0)];
    let mut level = 0.0;
    for (t, v) in levels {
        if v != level {
            pts.push((t, level));
            level = v;
            pts.push((t, level));
        }
    }
    pts.push((end, level));
    pts
}

/// Step-function vertices `(t, fraction solved)` from `(0, 0)` to the budget.
pub fn step_vertices(runs: &[Option<f64>], budget: f64) -> Vec<(f64, f64)> {
    steps(kaplan_meier(&observations(runs, budget)).into_iter().map(|p| (p.time, p.solved_fraction)), budget)
}

/// The outline of the band of the fraction solved, [1 − upper S, 1 − lower S]: its upper edge
/// left to right, then its lower edge back.
pub fn band_outline(runs: &[Option<f64>], budget: f64) -> Vec<(f64, f64)> {
    let curve = kaplan_meier_bands(&observations(runs, budget), BAND_LEVEL);
    let mut outline = steps(curve.iter().map(|p| (p.time, 1.0 - p.lower)), budget);
    let lower = steps(curve.iter().map(|p| (p.time, 1.0 - p.upper)), budget);
    outline.extend(lower.into_iter().rev());
    outline
}

impl crate::Plot for Survival {
    fn kind(&self) -> &'static str {
        "survival"
    }

    fn svg(&self) -> Drawn {
        let (title, budget) = (self.title.as_str(), self.budget);
        if self.groups.is_empty() {
            return Err(format!("{title}: no runs to plot"));
        }
        let keys = legend::keys(self.groups.iter().map(|(name, _)| name.as_str()), |_| Mark::Line);
        super::svg_with_legend(WIDE, title, &keys, |root| {
            let e = err(title);
            let mut chart = super::frame(root, title, (44, 60), 0f64..budget * 1.02, 0f64..1.05)?;
            let thousands = |v: &f64| format!("{:.0}k", v / 1000.0);
            let plain = |v: &f64| format!("{v:.0}");
            let mut m = super::mesh(&mut chart, &self.x_desc, &self.y_desc);
            let ticks: &dyn Fn(&f64) -> String = if self.thousands { &thousands } else { &plain };
            m.x_label_formatter(ticks).draw().map_err(&e)?;
            for (i, (_, runs)) in self.groups.iter().enumerate() {
                let band = Polygon::new(band_outline(runs, budget), colour(i).mix(0.15).filled());
                chart.draw_series(std::iter::once(band)).map_err(&e)?;
            }
            for (i, (_, runs)) in self.groups.iter().enumerate() {
                let line = LineSeries::new(step_vertices(runs, budget), colour(i).stroke_width(2));
                chart.draw_series(line).map_err(&e)?;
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
    fn the_curve_rises_by_the_fraction_at_risk_and_stays_below_one_for_censored_runs() {
        let km = step_vertices(&[Some(10.0), Some(20.0), None, Some(20.0)], 100.0);
        // 1 − S: 1/4 solve at 10 (S = 3/4), 2 of the remaining 3 at 20 (S = 3/4 · 1/3 = 1/4).
        assert_eq!(
            km,
            vec![(0.0, 0.0), (10.0, 0.0), (10.0, 0.25), (20.0, 0.25), (20.0, 0.75), (100.0, 0.75)]
        );
        assert_eq!(step_vertices(&[Some(5.0)], 9.0).last(), Some(&(9.0, 1.0)));
    }

    /// The band is lifelines' at each step and contains the curve: 4 runs, 1 solving at 10
    /// (S = 3/4, Greenwood σ² = 1/(4·3)), then 2 of 3 at 20, one censored at 100.
    #[test]
    fn the_band_is_the_greenwood_band_around_the_curve() {
        let runs = [Some(10.0), Some(20.0), None, Some(20.0)];
        let outline = band_outline(&runs, 100.0);
        let curve = step_vertices(&runs, 100.0);
        let (upper, lower) = outline.split_at(outline.len() / 2);
        assert_eq!(upper.len(), curve.len());
        for ((u, l), c) in upper.iter().zip(lower.iter().rev()).zip(&curve) {
            assert!(u.0 == c.0 && l.0 == c.0 && l.1 <= c.1 && c.1 <= u.1, "{u:?} {l:?} {c:?}");
        }
        // at t = 10: S = 0.75, band exp(−exp(log(−log S) ± z·σ/log S)) on S
        let (s, z, var) = (0.75_f64, 1.959_963_984_540_054_f64, 1.0_f64 / 12.0);
        let w = z * var.sqrt() / s.ln();
        let band = |sign: f64| (-((-s.ln()).ln() + sign * w).exp()).exp();
        let at10 = |edge: &[(f64, f64)]| edge.iter().find(|p| p.0 == 10.0 && p.1 > 0.0).unwrap().1;
        assert!((at10(upper) - (1.0 - band(-1.0))).abs() < 1e-12, "{upper:?}");
        let lower_fwd: Vec<(f64, f64)> = lower.iter().rev().copied().collect();
        assert!((at10(&lower_fwd) - (1.0 - band(1.0))).abs() < 1e-12, "{lower_fwd:?}");
    }

    #[test]
    fn a_rising_curve_is_drawn_rising_at_its_coordinates() {
        // Unequal steps in time and in fraction, so that a swapped or mirrored axis shows.
        let runs = vec![Some(10e3), Some(20e3), Some(20e3), Some(70e3), None];
        let budget = 100e3;
        let data = step_vertices(&runs, budget);
        let svg = Survival::of_training("km".into(), vec![("g".into(), runs)], budget).svg().unwrap();
        let c = crate::palette::hex(crate::palette::series(0));
        let drawn = polylines(&svg).into_iter().find(|(s, p)| *s == c && p.len() == data.len());
        let (_, screen) = drawn.expect("the group's curve");
        // Vertical steps repeat x and horizontal ones repeat y: fit each axis on its own points.
        assert_drawn_as(&data, &screen, 1.5);
    }

    #[test]
    fn one_line_and_one_legend_entry_per_group() {
        let groups = vec![
            ("baseline".to_string(), vec![Some(60e3), Some(62e3), Some(65e3)]),
            ("no_clip".to_string(), vec![Some(120e3), None, None]),
        ];
        let svg = Survival::of_training("km".into(), groups, 150e3).svg().unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("baseline") && svg.contains("no_clip"));
        assert!(count(&svg, "<polyline") >= 4);
        assert_legible(&svg);
        assert_palette(&svg);
    }
}
