//! Steps-to-threshold per configuration: one dot per seed, the median as a bar and the
//! interquartile range as a whisker. Runs that never reached threshold are drawn as hollow
//! dots at budget + 1 and enter the median and IQR there (censored, as the study counts them);
//! the quantiles are `polebench_stats`' (numpy's linear definition), the same as the study's tables.
//! The budget is a dashed reference line.

use super::{colour, err, font, legend, rgb, span, Chart, Drawn, TICK_PX, WIDE};
use crate::palette;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use polebench_stats::quantile::quantile_sorted as quantile;

/// One configuration: its name and one entry per seed (`None` = never reached threshold).
pub struct Group {
    pub name: String,
    pub runs: Vec<Option<f64>>,
}

/// The dot plot of `groups`, with `budget` the training budget (censored runs sit at budget + 1).
pub struct Dots {
    pub title: String,
    pub groups: Vec<Group>,
    pub budget: f64,
}

/// Median bar and IQR whisker of one group at `x`.
fn bars(chart: &mut Chart<'_, '_>, x: f64, v: &[f64], title: &str) -> Result<(), String> {
    let (q1, med, q3) = (quantile(v, 0.25), quantile(v, 0.5), quantile(v, 0.75));
    let lines = [
        vec![(x - 0.35, med), (x + 0.35, med)],
        vec![(x, q1), (x, q3)],
        vec![(x - 0.1, q1), (x + 0.1, q1)],
        vec![(x - 0.1, q3), (x + 0.1, q3)],
    ];
    chart
        .draw_series(lines.into_iter().map(|p| PathElement::new(p, rgb(palette::REFERENCE).stroke_width(2))))
        .map_err(err(title))?;
    Ok(())
}

/// The y label area, and the rows of group labels under the plot, px.
const Y_LABELS: u32 = 76;
const LABEL_TOP: u32 = 12;
const LABEL_ROW: u32 = 18;

/// Where each group's label goes under a figure `width` px wide: its centre (under its group,
/// moved inward where it would cross the figure's edge) and its row, the first row in which it
/// clears the label before it by a gap.
fn label_rows(labels: &[String], width: f64) -> Vec<(f64, usize)> {
    let margin = f64::from(super::MARGIN);
    let (left, right) = (margin + f64::from(Y_LABELS), width - margin);
    let step = (right - left) / labels.len().max(1) as f64;
    let mut ends: Vec<f64> = Vec::new();
    labels
        .iter()
        .enumerate()
        .map(|(i, label)| {
            let half = legend::text_width(label, TICK_PX) / 2.0;
            let centre = (left + (i as f64 + 0.5) * step).clamp(half + 2.0, width - half - 2.0);
            let row = ends.iter().position(|&end| end + 8.0 <= centre - half).unwrap_or(ends.len());
            if row == ends.len() {
                ends.push(0.0);
            }
            ends[row] = centre + half;
            (centre, row)
        })
        .collect()
}

impl crate::Plot for Dots {
    fn kind(&self) -> &'static str {
        "dots"
    }

    fn svg(&self) -> Drawn {
        let title = self.title.as_str();
        if self.groups.iter().all(|g| g.runs.is_empty()) {
            return Err(format!("{title}: no runs to plot"));
        }
        let censored = self.budget + 1.0;
        let value = |r: &Option<f64>| r.unwrap_or(censored);
        let (y0, y1) = span(self.groups.iter().flat_map(|g| g.runs.iter().map(value)));
        let n = self.groups.len();
        let labels: Vec<String> = self
            .groups
            .iter()
            .map(|g| {
                format!("{} ({}/{})", g.name, g.runs.iter().filter(|r| r.is_some()).count(), g.runs.len())
            })
            .collect();
        let placed = label_rows(&labels, WIDE.0 as f64);
        let rows = placed.iter().map(|p| p.1 + 1).max().unwrap_or(1) as u32;
        super::svg_of(WIDE, title, |root| {
            let e = err(title);
            let area = (LABEL_TOP + rows * LABEL_ROW, Y_LABELS);
            let mut chart = super::frame(root, title, area, -0.5f64..(n as f64 - 0.5), y0..y1)?;
            let whole = |v: &f64| format!("{v:.0}");
            let mut m = super::mesh(&mut chart, "", "environment steps to threshold");
            m.disable_x_mesh().x_labels(0).y_label_formatter(&whole).draw().map_err(&e)?;
            if self.budget >= y0 && self.budget <= y1 {
                let line = vec![(-0.5, self.budget), (n as f64 - 0.5, self.budget)];
                let style = rgb(palette::REFERENCE).stroke_width(1);
                chart
                    .draw_series(std::iter::once(plotters::element::DashedPathElement::new(
                        line, 6, 4, style,
                    )))
                    .map_err(&e)?;
            }
            for (i, g) in self.groups.iter().enumerate() {
                let (c, x) = (colour(i), i as f64);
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
                if !v.is_empty() {
                    bars(&mut chart, x, &v, title)?;
                }
                let (_, py) = chart.backend_coord(&(x, y0));
                let (px, row) = placed[i];
                let style = font(TICK_PX).pos(Pos::new(HPos::Center, VPos::Top));
                let at = (px.round() as i32, py + (LABEL_TOP + row as u32 * LABEL_ROW) as i32 - 4);
                root.draw(&Text::new(labels[i].as_str(), at, style)).map_err(&e)?;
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
        let svg = Dots { title: "seeds".into(), groups, budget: 150_000.0 }.svg().unwrap();
        assert!(svg.starts_with("<svg"));
        assert_eq!(count(&svg, "<circle"), 32);
        assert!(svg.contains("baseline (16/16)") && svg.contains("no_clip (8/16)"));
        // Hollow dots for the 8 censored runs.
        let hollow =
            svg.split("<circle").skip(1).filter(|c| c.split('>').next().unwrap().contains("fill=\"none\""));
        assert_eq!(hollow.count(), 8);
        // 4 bars per group + the dashed budget line.
        assert!(count(&svg, "<polyline") >= 9);
        assert_legible(&svg);
        assert_palette(&svg);
        assert!(Dots { title: "empty".into(), groups: vec![], budget: 1.0 }.svg().is_err());
    }
}
