//! The robust study as a document: `robust.md`, what `study --mode robust` prints, and the
//! report's robustness section. The answer in the study's own words; one row per training
//! variant with median and 95 % bootstrap interval of nominal steps-to-threshold, critical θ̇₀
//! and ẋ₀ (and as multiples of LQR's), ROA area ratio and failures at the headline width, each
//! with its verdict against LQR and its p against the default variant; LQR's own figures last;
//! failures at every width with a chart; the training side; the search. Read off a
//! [`RobustReport`]; nothing here computes a statistic.

use super::table::{headline_index, Measure, Row, Verdict, HEADLINE_WIDTH};
use super::RobustReport;
use polebench_doc::figures::lines::{Lines, Series};
use polebench_doc::fmt::{loadavg, p_bounded};
use polebench_doc::{Cell, Doc, Figure, Table, Tone};
use polebench_measure::basin::Axis;
use polebench_measure::limit::fraction::{interval, of, pct};
use polebench_measure::limit::LimitReport;

fn ci(m: &Measure, digits: usize) -> String {
    format!("{:.d$} [{:.d$}, {:.d$}]", m.ci.median, m.ci.low, m.ci.high, d = digits)
}

fn vs_lqr(m: &Measure) -> String {
    m.vs_lqr.map(|[r, lo, hi]| format!("{r:.2}× [{lo:.2}, {hi:.2}]")).unwrap_or_default()
}

fn p(m: &Measure) -> String {
    m.vs_default.as_ref().map(|v| p_bounded(&v.permutation.p_bounded())).unwrap_or_else(|| "—".into())
}

fn verdict(m: &Measure) -> Cell {
    match m.verdict {
        Some(Verdict::Short) => Cell::toned("short", Tone::Fail),
        Some(Verdict::Matches) => Cell::toned("matches", Tone::Pass),
        Some(Verdict::Exceeds) => Cell::toned("exceeds", Tone::Pass),
        None => "—".into(),
    }
}

fn label(r: &Row) -> String {
    match &r.searched {
        Some(s) => format!("{} (adopted by the {s} search)", r.label),
        None => r.label.clone(),
    }
}

impl RobustReport {
    pub fn doc(&self) -> Doc {
        let mut d = Doc::new();
        let l = &self.lqr;
        d.heading(1, "Robust policies");
        d.para(format!(
            "Can a learned policy earn LQR's basin, and what does it cost? Same PPO, same {}-step budget, each variant \
             trained on seeds 0–15; every checkpoint measured by `compare` against bang-bang LQR (critical θ̇₀ {:.4} rad/s, \
             ẋ₀ {:.4} m/s, {} ROA grid points survive, widened failures {}).",
            self.budget,
            l.theta_dot,
            l.x_dot,
            l.roa_points,
            l.failures.iter().map(|f| f.to_string()).collect::<Vec<_>>().join("/")
        ));
        d.para(format!("**Answer.** {}", self.answer.statement));
        d.table(self.headline_table());
        d.para(
            "Intervals: 95 % percentile bootstrap of the median over seeds; verdicts compare that interval with LQR's \
             value (short = entirely on the worse side); p: permutation test against the default variant.",
        );
        self.widened_part(&mut d);
        self.training_part(&mut d);
        self.search_part(&mut d);
        d.heading(2, "Definitions");
        d.list(self.definitions.iter().cloned());
        d.para(format!(
            "Evaluation: {:.0} s wall on {} threads, load average at start {}.",
            self.evaluation_wall_s,
            self.threads,
            loadavg(self.loadavg)
        ));
        d
    }

    fn headline_table(&self) -> Table {
        let l = &self.lqr;
        let h = headline_index(&l.widths);
        let mut t = Table::new([
            "variant".to_string(),
            "solved (nominal)".into(),
            "nominal steps-to-threshold, median [95% CI]".into(),
            "p vs default".into(),
            "critical θ̇₀ (rad/s)".into(),
            "vs LQR".into(),
            "verdict".into(),
            "p".into(),
            "critical ẋ₀ (m/s)".into(),
            "vs LQR".into(),
            "verdict".into(),
            "p".into(),
            "ROA area ratio to LQR".into(),
            "verdict".into(),
            "p".into(),
            format!("failures at w = {HEADLINE_WIDTH:.1} (of {})", l.episodes),
            "verdict".into(),
            "p".into(),
            "reaches LQR's basin".into(),
        ]);
        for r in &self.rows {
            let s = &r.nominal_steps;
            let mut cells: Vec<Cell> = vec![
                label(r).into(),
                format!("{}/{}", s.solved, s.runs).into(),
                format!("{} [{:.0}, {:.0}]", s.median_display, s.measure.ci.low, s.measure.ci.high).into(),
                p(&s.measure).into(),
            ];
            for m in [&r.theta_dot, &r.x_dot] {
                cells.extend([ci(m, 3).into(), vs_lqr(m).into(), verdict(m), p(m).into()]);
            }
            cells.extend([ci(&r.roa_ratio, 2).into(), verdict(&r.roa_ratio), p(&r.roa_ratio).into()]);
            match h {
                Some(j) => cells.extend([
                    ci(&r.failures[j], 1).into(),
                    verdict(&r.failures[j]),
                    p(&r.failures[j]).into(),
                ]),
                None => cells.extend(["—".into(), "—".into(), "—".into()]),
            }
            cells.push(if r.reaches_lqr {
                Cell::toned("yes", Tone::Pass)
            } else {
                Cell::toned("no", Tone::Fail)
            });
            t.rows.push(cells);
        }
        let fail = h.map(|j| l.failures[j].to_string()).unwrap_or_default();
        let mut lqr: Vec<Cell> = vec!["**LQR (bang-bang)**".into(), "—".into(), "0".into(), "".into()];
        for v in [l.theta_dot, l.x_dot] {
            lqr.extend([format!("{v:.3}").into(), "1.00×".into(), "".into(), "".into()]);
        }
        lqr.extend(["1.00".into(), "".into(), "".into(), fail.into(), "".into(), "".into(), "".into()]);
        t.rows.push(lqr);
        t
    }

    fn widened_part(&self, d: &mut Doc) {
        let l = &self.lqr;
        d.heading(2, format!("Failures out of {} episodes, initial velocities widened", l.episodes));
        d.para("Median over seeds [95% CI]; the same initial states for every controller at each width.");
        let head = std::iter::once("variant".to_string())
            .chain(l.widths.iter().map(|x| format!("U(−{x:.1}, {x:.1})")));
        let mut t = Table::new(head);
        for r in &self.rows {
            t.row(std::iter::once(r.config.clone()).chain(r.failures.iter().map(|f| ci(f, 1))));
        }
        t.row(std::iter::once("LQR".to_string()).chain(l.failures.iter().map(|f| f.to_string())));
        d.table(t);
        let mut series: Vec<Series> = self
            .rows
            .iter()
            .map(|r| Series {
                name: r.config.clone(),
                points: l.widths.iter().zip(&r.failures).map(|(w, m)| (*w, m.ci.median)).collect(),
            })
            .collect();
        series.push(Series {
            name: "LQR".into(),
            points: l.widths.iter().zip(&l.failures).map(|(w, f)| (*w, *f as f64)).collect(),
        });
        d.figure(Figure::new(
            "robust-widened",
            "Median failures over seeds for each training variant, and LQR's, as the initial velocities widen.",
            Lines::failures_vs_width(series, Some(l.episodes)),
        ));
    }

    fn training_part(&self, d: &mut Doc) {
        d.heading(2, "Training side");
        d.para(
            "Medians over seeds: training-distribution steps-to-threshold (the study's training-window figure, which for \
             widened or pushed training measures the harder training task, not the nominal one), greedy nominal return, \
             final curriculum width, pushes applied, and the environment steps the nominal checks cost on top of the budget.",
        );
        let head = [
            "variant",
            "training-window steps-to-threshold",
            "solved",
            "greedy nominal return",
            "final width",
            "pushes",
            "nominal-check env steps",
        ];
        let mut t = Table::new(head);
        for r in &self.rows {
            t.row([
                r.config.clone(),
                r.train_steps.median_display.clone(),
                format!("{}/{}", r.train_steps.solved, r.train_steps.runs),
                format!("{:.1}", r.nominal_return_median),
                r.final_width_median.map(|x| format!("{x:.2}")).unwrap_or_else(|| "—".into()),
                format!("{:.0}", r.pushes_median),
                format!("{:.0}", r.nominal_check_env_steps_median),
            ]);
        }
        d.table(t);
    }

    fn search_part(&self, d: &mut Doc) {
        if self.search.is_empty() {
            return;
        }
        d.heading(2, "Search (seeds 100–103)");
        d.para("Adopted: the largest median ROA ratio among candidates nominally solving at least 3 of the 4 seeds.");
        let mut t = Table::new([
            "candidate",
            "nominal solved",
            "ROA ratio median",
            "critical θ̇₀ median",
            "critical ẋ₀ median",
            "",
        ]);
        for c in &self.search {
            t.row([
                c.label.clone(),
                format!("{}/{}", c.nominal_solved, c.seeds),
                format!("{:.2}", c.roa_ratio_median),
                format!("{:.3}", c.theta_dot_median),
                format!("{:.3}", c.x_dot_median),
                if c.adopted { "**adopted**".into() } else { String::new() },
            ]);
        }
        d.table(t);
    }
}

/// The robust study's basin figures — each variant's median critical θ̇₀ and ẋ₀ and its
/// median area (ROA ratio × LQR's area) — as fractions of the limit, LQR's last; or a note
/// saying why there is no limit to divide by.
pub fn of_limit_doc(
    r: &super::RobustReport,
    limit: std::result::Result<&LimitReport, &str>,
) -> polebench_doc::Doc {
    let mut d = Doc::new();
    d.heading(2, "Fraction of the physical limit");
    let l = match limit {
        Ok(l) => l,
        Err(why) => {
            d.note(Tone::Plain, why.to_string());
            return d;
        }
    };
    let (td, xd) = (l.bracket(Axis::ThetaDot), l.bracket(Axis::XDot));
    let grid = polebench_measure::roa::RoaOptions { points: r.lqr.roa_points, ..Default::default() };
    let area = l.area_on(&grid);
    let mut t = Table::new(["variant", "critical θ̇₀ / limit", "critical ẋ₀ / limit", "ROA area / limit"]);
    for row in &r.rows {
        let a = row.roa_ratio.ci.median * r.lqr.roa_area;
        t.row([
            row.label.clone(),
            pct(of(Some(row.theta_dot.ci.median), td)),
            pct(of(Some(row.x_dot.ci.median), xd)),
            pct(of(Some(a), area)),
        ]);
    }
    t.row([
        "LQR (bang-bang)".to_string(),
        pct(of(Some(r.lqr.theta_dot), td)),
        pct(of(Some(r.lqr.x_dot), xd)),
        pct(of(Some(r.lqr.roa_area), area)),
    ]);
    d.para(format!(
        "Each median (over seeds) divided by the physical limit's [witness, refutation] interval from `limit.json` \
         (θ̇₀ {}, ẋ₀ {}, area {}): the fraction is bracketed because the limit is. — means the limit file has no figure \
         for that column (or its grid is not the study's).",
        interval(td, 6),
        interval(xd, 6),
        interval(area, 2),
    ));
    d.table(t);
    d
}

#[cfg(test)]
mod tests {
    //! On what `study --mode robust` really wrote on the full study (commit 45fa963,
    //! `tests/fixtures/legacy/robust.json`), not on a hand-made report.
    use super::*;
    use polebench_doc::figures::svg_read::{assert_drawn_as, polylines};

    fn written() -> RobustReport {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/legacy/robust.json");
        polebench_core::rundir::require(&path).unwrap()
    }

    #[test]
    fn the_headline_table_shows_each_variants_own_figures_in_their_columns() {
        let r = written();
        let d = r.doc();
        let t = d.tables().next().unwrap();
        let col = |name: &str| t.head.iter().position(|h| h == name).unwrap();
        let (td, xd) = (col("critical θ̇₀ (rad/s)"), col("critical ẋ₀ (m/s)"));
        let roa = col("ROA area ratio to LQR");
        assert_eq!(t.rows.len(), r.rows.len() + 1, "one row per variant and LQR's");
        for (row, v) in t.rows.iter().zip(&r.rows) {
            assert!(row[0].text.starts_with(&v.label), "{} in the row of {}", row[0].text, v.label);
            for (c, m, digits) in [(td, &v.theta_dot, 3), (xd, &v.x_dot, 3), (roa, &v.roa_ratio, 2)] {
                let want = format!("{:.d$} [{:.d$}, {:.d$}]", m.ci.median, m.ci.low, m.ci.high, d = digits);
                assert_eq!(row[c].text, want, "{}: column {}", v.label, t.head[c]);
            }
        }
        let lqr = t.rows.last().unwrap();
        assert_eq!(lqr[td].text, format!("{:.3}", r.lqr.theta_dot));
        assert_eq!(lqr[xd].text, format!("{:.3}", r.lqr.x_dot));
        // The variants differ, so a column filled from the wrong figure cannot pass.
        assert_ne!(r.rows[0].theta_dot.ci.median, r.rows[0].x_dot.ci.median);
    }

    #[test]
    fn the_widened_chart_draws_every_variants_medians_at_their_coordinates() {
        let r = written();
        let d = r.doc();
        let fig = d.figure_list().find(|f| f.id == "robust-widened").expect("the widened figure");
        let svg = fig.plot.svg().unwrap();
        let lines = polylines(&svg);
        let widths = &r.lqr.widths;
        let mut data: Vec<(f64, f64)> = r
            .rows
            .iter()
            .flat_map(|v| widths.iter().zip(&v.failures).map(|(w, m)| (*w, m.ci.median)))
            .collect();
        data.extend(widths.iter().zip(&r.lqr.failures).map(|(w, f)| (*w, *f as f64)));
        // Series i is drawn in colour i; all of them on one pair of axes, so fit one map to all.
        let mut screen = Vec::new();
        for i in 0..=r.rows.len() {
            let c = polebench_doc::palette::hex(polebench_doc::palette::series(i));
            let line =
                lines.iter().find(|(s, p)| *s == c && p.len() == widths.len()).expect("a series' line");
            screen.extend(line.1.iter().copied());
        }
        assert_drawn_as(&data, &screen, 1.5);
    }
}
