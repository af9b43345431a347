//! The leaderboard as a document (what `polebench leaderboard` prints, `leaderboard.md` holds
//! and the report's section shows), its figure, and the README block with the answer to "is the
//! basin deficit PPO's, or common to deep RL?" — every sentence computed from the figures.

use super::{Kind, Leaderboard, Row, ROA_AREA};
use polebench_doc::figures::ratios::{Ratios, Series};
use polebench_doc::fmt::{loadavg, sig};
use polebench_doc::{Doc, Figure, Table};
use polebench_measure::basin::Axis;
use polebench_measure::limit::fraction::{of, pct};
use polebench_measure::limit::LimitReport;
use serde::{Deserialize, Serialize};

/// The README markers between which [`Leaderboard::readme_block`] goes.
pub const BEGIN: &str =
    "<!-- leaderboard: written by `polebench leaderboard --readme README.md`; do not edit -->";
pub const END: &str = "<!-- /leaderboard -->";

fn ratio_text(median: Option<f64>, lo: Option<f64>, hi: Option<f64>) -> String {
    match (median, lo, hi) {
        (Some(m), Some(a), Some(b)) if a == b => sig(m, 2),
        (Some(m), Some(a), Some(b)) => format!("{} [{}–{}]", sig(m, 2), sig(a, 2), sig(b, 2)),
        _ => "—".into(),
    }
}

fn axis_name(label: &str, unit: &str) -> String {
    if unit.is_empty() {
        label.to_string()
    } else {
        format!("{label} ({unit})")
    }
}

impl Leaderboard {
    fn reference_row(&self) -> Option<&Row> {
        self.rows.first().filter(|r| r.kind == Kind::Lqr)
    }

    fn axis_index(&self, id: &str) -> Option<usize> {
        self.axes.iter().position(|a| a.id == id)
    }

    /// The table: one line per axis, LQR's figure, then each family's ratio median [range].
    pub fn table(&self) -> Table {
        // The direction of every ratio, named where the ratios are read (profile::oriented_ratio).
        let mut head = vec![
            "axis (families: ratio to LQR, > 1 more robust)".to_string(),
            format!("{} (figure)", self.reference),
        ];
        head.extend(self.rows.iter().skip(1).map(|r| r.family.clone()));
        let mut t = Table::new(head);
        let Some(reference) = self.reference_row() else { return t };
        for (i, a) in self.axes.iter().enumerate() {
            let mut cells = vec![axis_name(&a.label, &a.unit), sig(reference.cells[i].median, 4)];
            cells.extend(self.rows.iter().skip(1).map(|r| {
                let c = &r.cells[i];
                ratio_text(c.ratio_median, c.ratio_min, c.ratio_max)
            }));
            t.row(cells);
        }
        t
    }

    /// The answer sentences, computed from the rows.
    pub fn answer(&self) -> Vec<String> {
        let mut out = Vec::new();
        let Some(roa) = self.axis_index(ROA_AREA) else { return out };
        let deep: Vec<&Row> = self.rows.iter().filter(|r| r.kind.learned()).collect();
        if deep.is_empty() {
            out.push(
                "No learned policy was measured: the question needs the study's checkpoints or the zoo."
                    .into(),
            );
            return out;
        }
        let below: Vec<&&Row> =
            deep.iter().filter(|r| r.cells[roa].ratio_median.is_some_and(|m| m < 1.0)).collect();
        let each = deep
            .iter()
            .map(|r| format!("{} {}", r.family, r.cells[roa].ratio_median.map_or("—".into(), |m| sig(m, 2))))
            .collect::<Vec<_>>()
            .join(", ");
        let zoo = deep.iter().filter(|r| r.kind == Kind::Zoo).count();
        out.push(if below.len() == deep.len() && zoo > 0 {
            format!(
                "The basin deficit is not PPO's alone: all {} learned families here, polebench's own and the {zoo} zoo \
                 algorithms, have a median region-of-attraction area below LQR's (median ratio to LQR: {each}).",
                deep.len()
            )
        } else if zoo == 0 {
            format!("No zoo was measured, so the question stays open here (median area ratio to LQR: {each}).")
        } else {
            format!(
                "{} of {} learned families have a median region-of-attraction area below LQR's (median ratio to LQR: {each}).",
                below.len(),
                deep.len()
            )
        });
        out.extend(self.lqr_fragile());
        out
    }

    /// Where some learned family's median beats LQR's (ratio > 1): LQR's own weak axes.
    fn lqr_fragile(&self) -> Option<String> {
        let reference = self.reference_row()?;
        let mut items = Vec::new();
        for (i, a) in self.axes.iter().enumerate() {
            let better: Vec<String> = self
                .rows
                .iter()
                .filter(|r| r.kind.learned() && r.cells[i].ratio_median.is_some_and(|m| m > 1.0))
                .map(|r| format!("{} ×{}", r.family, above_one(r.cells[i].ratio_median.unwrap_or(f64::NAN))))
                .collect();
            if !better.is_empty() {
                let lqr = sig(reference.cells[i].median, 3);
                items.push(format!("{} (LQR {lqr}; {})", axis_name(&a.label, &a.unit), better.join(", ")));
            }
        }
        Some(if items.is_empty() {
            "No learned family's median beats LQR on any axis.".into()
        } else {
            format!(
                "Where LQR is the fragile one (a learned family's median beats it): {}.",
                items.join("; ")
            )
        })
    }

    /// The per-axis dot plot, LQR = 1.
    pub fn figure(&self) -> Figure {
        let series = self
            .rows
            .iter()
            .skip(1)
            .map(|r| Series {
                name: r.family.clone(),
                ratios: r.cells.iter().map(|c| Some((c.ratio_median?, c.ratio_min?, c.ratio_max?))).collect(),
            })
            .collect();
        let plot = Ratios {
            title: "Robustness per axis, ratio to LQR".into(),
            reference: "LQR".into(),
            axes: self.axes.iter().map(|a| a.label.clone()).collect(),
            series,
        };
        Figure::new(
            "leaderboard",
            format!("Each family's median (dot) and range over seeds (line) of the ratio to {}; > 1 is more robust.", self.reference),
            plot,
        )
    }

    /// The whole leaderboard.
    pub fn doc(&self) -> Doc {
        let mut d = Doc::new();
        d.heading(1, "Leaderboard: every controller family against LQR, axis by axis");
        d.para(format!(
            "Ratios to {} oriented so that > 1 is more robust: figure / LQR's where larger is better, LQR's / figure \
             where smaller is (the scale-down factors and the force fraction); a member failing at an axis's nominal \
             end counts as 0. Each cell: median [min–max] over the family's seeds.",
            self.reference
        ));
        d.table(self.table());
        d.list(self.answer());
        d.figure(self.figure());
        for n in &self.notes {
            d.note(polebench_doc::Tone::Plain, n.clone());
        }
        if let Some(c) = &self.mpc_cost {
            d.heading(2, "The receding horizon's cost");
            d.append(c.doc());
        }
        if let Some(l) = &self.limit_fractions {
            d.append(self.limit_doc(l));
        }
        d.heading(2, "Families");
        let mut t = Table::new(["family", "members", "profile wall time (s)"]);
        for f in &self.families {
            let wall: f64 = f.members.iter().map(|m| m.profile.cost.wall_s).sum();
            // A reused profile's time was spent by the stage that measured it; say which.
            let reused: Vec<&str> =
                f.members.iter().filter_map(|m| m.reused.as_ref()).map(|r| r.file.as_str()).collect();
            let wall = match reused.first() {
                Some(file) => format!(
                    "{wall:.1} ({} of {} measured by the stage that wrote {file})",
                    reused.len(),
                    f.members.len()
                ),
                None => format!("{wall:.1}"),
            };
            t.row([
                f.name.clone(),
                polebench_doc::group::list(&f.members.iter().map(|m| m.label.as_str()).collect::<Vec<_>>()),
                wall,
            ]);
        }
        d.table(t);
        d.heading(2, "Protocols");
        d.list(self.axes.iter().map(|a| format!("**{}**: {}", axis_name(&a.label, &a.unit), a.protocol)));
        d.para(format!(
            "Measured in {:.1} s on {} threads, load average {} (polebench {}).",
            self.timing.wall_s,
            self.timing.threads,
            loadavg(self.timing.loadavg),
            self.crate_version
        ));
        d
    }

    /// The README's block: the table, the answer, and how it was made (the same bytes for the
    /// same leaderboard, so a test can check the README against a kept `leaderboard.json`).
    pub fn readme_block(&self) -> String {
        let mut d = Doc::new();
        d.table(self.table());
        d.list(self.answer());
        let mut notes =
            if self.notes.is_empty() { String::new() } else { format!(" {}.", self.notes.join("; ")) };
        if let Some(c) = &self.mpc_cost {
            notes.push_str(&format!(" {}", c.sentence()));
        }
        d.para(format!(
            "Written by `polebench leaderboard --readme README.md` (polebench {}; {} controllers profiled in {:.0} s on {} threads, load average {}).{notes}",
            self.crate_version,
            self.families.iter().map(|f| f.members.len()).sum::<usize>(),
            self.timing.wall_s,
            self.timing.threads,
            loadavg(self.timing.loadavg)
        ));
        polebench_doc::markdown::render(&d)
    }
}

/// A ratio above 1 with as many significant digits as it takes to print above 1 (at most 7):
/// a win of 0.03 % must not read "×1.00".
fn above_one(ratio: f64) -> String {
    (3..=7)
        .map(|d| sig(ratio, d))
        .find(|s| s.parse::<f64>().is_ok_and(|v| v > 1.0))
        .unwrap_or_else(|| sig(ratio, 7))
}

/// The physical limit's bracket `[witness, refutation]` on each of the leaderboard's basin
/// axes (`None`: not in the limit file, or on another grid), and the file it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimitBrackets {
    pub source: String,
    pub axes: Vec<AxisBracket>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisBracket {
    /// The leaderboard axis id.
    pub axis: String,
    pub name: String,
    pub bracket: Option<[f64; 2]>,
}

/// The limit's brackets on the basin axes the board has: θ̇₀, ẋ₀ and the ROA area.
pub fn limit_brackets(board: &super::Leaderboard, limit: &LimitReport, source: &str) -> LimitBrackets {
    let columns = [
        ("theta_dot0", "θ̇₀", limit.bracket(Axis::ThetaDot)),
        ("x_dot0", "ẋ₀", limit.bracket(Axis::XDot)),
        (super::ROA_AREA, "ROA area", limit.area_on(&board.options.roa)),
    ];
    let axes = columns
        .into_iter()
        .filter(|(id, _, _)| board.axis_index(id).is_some())
        .map(|(id, name, bracket)| AxisBracket { axis: id.into(), name: name.into(), bracket })
        .collect();
    LimitBrackets { source: source.into(), axes }
}

impl Leaderboard {
    /// Each family's median on the basin axes as a fraction of the limit: a table, one row per
    /// family, and a line for any axis the limit file has no bracket for.
    fn limit_doc(&self, l: &LimitBrackets) -> Doc {
        let mut d = Doc::new();
        d.heading(2, "Fraction of the physical limit");
        d.para(format!(
            "Each family's median over the limit's [witness, refutation], from `{}`; a range where the two differ.",
            l.source
        ));
        let known: Vec<(&AxisBracket, usize, [f64; 2])> =
            l.axes.iter().filter_map(|a| Some((a, self.axis_index(&a.axis)?, a.bracket?))).collect();
        let mut t = Table::new(
            std::iter::once("family".to_string())
                .chain(known.iter().map(|(a, _, b)| format!("{} of [{:.6}, {:.6}]", a.name, b[0], b[1]))),
        );
        for r in &self.rows {
            let cells = known.iter().map(|(_, i, b)| pct(of(Some(r.cells[*i].median), Some(*b))));
            t.row(std::iter::once(r.family.clone()).chain(cells));
        }
        d.table(t);
        let missing: Vec<&str> =
            l.axes.iter().filter(|a| a.bracket.is_none()).map(|a| a.name.as_str()).collect();
        if !missing.is_empty() {
            d.para(format!("{}: not in the limit file (or on another grid).", missing.join(", ")));
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::above_one;

    #[test]
    fn a_marginal_win_prints_above_one() {
        assert_eq!(above_one(1.07), "1.07");
        assert_eq!(above_one(1.0003), "1.0003");
        assert_eq!(above_one(1.004), "1.004");
    }
}
