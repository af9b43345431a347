//! Each controller's basin figures as fractions of the physical limit ([`polebench_measure::limit`]): the
//! column "fraction of the physical limit" beside every basin figure `compare` shows. A figure
//! `c` against a limit bracketed `[lower, upper]` is the fraction `[c / upper, c / lower]`; the
//! region of attraction against the achievable region's area bracketed by its undecided points
//! likewise. [`of_compare`] fills this from a [`LimitReport`], and [`attach`] from `limit.json`;
//! how the limit was computed is `polebench_measure::limit`'s.

use super::CompareReport;
use polebench_core::rundir::{self, Read, RunDir};
use polebench_core::{Error, Result};
use polebench_doc::Table;
use polebench_measure::basin::Axis;
pub use polebench_measure::limit::fraction::{interval, of, pct, Bracket};
use polebench_measure::limit::layout::Compared;
use polebench_measure::limit::{LimitReport, RoaLimit};
use polebench_measure::roa::Map;
use serde::{Deserialize, Serialize};

/// What `compare`'s result adds to the limit's section: the PPO median's critical θ̇₀ and ẋ₀ as
/// rows of the limits table, and LQR's and the median-area seed's maps over the achievable region.
pub fn compared(c: &CompareReport) -> Compared<'_> {
    let label = format!("PPO, median of {} seeds (compare.json)", c.nominal.ppo.len());
    Compared {
        rows: vec![
            ("theta_dot", label.clone(), c.critical.theta_dot.ppo_median),
            ("x_dot", label, c.critical.x_dot.ppo_median),
        ],
        xs: &c.roa.xs,
        ys: &c.roa.ys,
        maps: c
            .roa
            .picks()
            .into_iter()
            .filter(|(role, _)| *role == "LQR" || *role == "median-area seed")
            .collect(),
    }
}

/// One controller's figures as fractions of the limit (`null` where the figure does not exist).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fractions {
    pub label: String,
    pub theta_dot: Option<Bracket>,
    pub x_dot: Option<Bracket>,
    pub roa: Option<Bracket>,
}

/// The limit the fractions are of, and every controller's (`compare.json`'s `limit` key).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OfLimit {
    /// Where the limit was read from (`limit.json`, its format and crate version).
    pub source: String,
    /// `[lower, upper]` of the critical θ̇₀ (rad/s) and ẋ₀ (m/s), `null` if not computed.
    pub theta_dot: Option<[f64; 2]>,
    pub x_dot: Option<[f64; 2]>,
    /// The achievable area on the same grid, `[witnessed, witnessed + undecided] · cell area`.
    pub roa_area: Option<[f64; 2]>,
    pub lqr: Fractions,
    pub ppo: Vec<Fractions>,
    /// The PPO median's critical values and area as fractions (the median's, not a median of
    /// fractions, so that the column reads against the median shown beside it).
    pub ppo_median: Fractions,
}

/// The limit's grid, if it is `compare`'s (the same values exactly).
fn same_grid<'a>(l: &'a LimitReport, c: &CompareReport) -> Option<&'a RoaLimit> {
    l.roa.as_ref().filter(|r| r.xs == c.roa.xs && r.ys == c.roa.ys)
}

fn roa(g: Option<&RoaLimit>, m: &Map) -> Result<Option<[f64; 2]>> {
    g.map(|g| g.fraction(&m.survive).map(|(lo, hi)| [lo, hi])).transpose()
}

/// Every controller's figures in `c` as fractions of the limit in `l`. An error if a
/// controller survives a start the limit refutes (one of the two is wrong).
pub fn of_compare(l: &LimitReport, c: &CompareReport, source: &str) -> Result<OfLimit> {
    let (td, xd) = (l.bracket(Axis::ThetaDot), l.bracket(Axis::XDot));
    let grid = same_grid(l, c);
    let (crit_td, crit_xd) = (&c.critical.theta_dot, &c.critical.x_dot);
    let lqr = Fractions {
        label: crit_td.lqr.label.clone(),
        theta_dot: of(crit_td.lqr.critical, td),
        x_dot: of(crit_xd.lqr.critical, xd),
        roa: roa(grid, &c.roa.lqr)?,
    };
    let ppo = c
        .nominal
        .ppo
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let map =
                c.roa.ppo.get(i).ok_or_else(|| Error::invalid("compare.json", "a policy without a map"))?;
            Ok(Fractions {
                label: p.label.clone(),
                theta_dot: of(crit_td.ppo.get(i).and_then(|x| x.critical), td),
                x_dot: of(crit_xd.ppo.get(i).and_then(|x| x.critical), xd),
                roa: roa(grid, map)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let areas: Vec<f64> = c.roa.ppo.iter().map(|m| m.area).collect();
    let area_of = |a: f64| grid.and_then(|g| of(Some(a), Some([g.area_low, g.area_high])));
    let ppo_median = Fractions {
        label: "PPO median".into(),
        theta_dot: of(Some(crit_td.ppo_median), td),
        x_dot: of(Some(crit_xd.ppo_median), xd),
        roa: area_of(polebench_stats::median(&areas)),
    };
    Ok(OfLimit {
        source: format!("{source} ({}, polebench {})", l.format, l.crate_version),
        theta_dot: td,
        x_dot: xd,
        roa_area: grid.map(|g| [g.area_low, g.area_high]),
        lqr,
        ppo,
        ppo_median,
    })
}

/// Fill `c.limit` from `rd`'s `limit.json` when `c` has none and the file is there: `None` when
/// that worked or there was nothing to do, else what went wrong (the caller says it; `c` is left
/// without fractions).
pub fn attach(c: &mut CompareReport, rd: &RunDir) -> Option<String> {
    if c.limit.is_some() {
        return None;
    }
    let path = rd.file(&rundir::LIMIT);
    let l = match rundir::read::<LimitReport>(&path) {
        Read::Found(l) => l,
        Read::Missing => return None,
        Read::Outdated(tag) => {
            return Some(format!("{}: format {tag} is not one this build reads", path.display()))
        }
        Read::Unreadable(e) => return Some(e),
    };
    match of_compare(&l, c, &path.display().to_string()) {
        Ok(f) => {
            c.limit = Some(f);
            None
        }
        Err(e) => Some(e.to_string()),
    }
}

/// Append a column: `head`, then one cell per row (rows past the end of `cells` get none).
fn column(t: &mut Table, head: &str, cells: impl IntoIterator<Item = String>) {
    t.head.push(head.into());
    let mut cells = cells.into_iter();
    for row in &mut t.rows {
        row.push(cells.next().unwrap_or_default().into());
    }
}

impl OfLimit {
    fn both(&self, f: impl Fn(&Fractions) -> Option<Bracket>) -> String {
        format!("LQR {} · PPO median {}", pct(f(&self.lqr)), pct(f(&self.ppo_median)))
    }

    /// The answer's columns: the limit, and LQR's and the PPO median's fraction of it, on the
    /// rows nominal return, θ̇₀, ẋ₀, region of attraction.
    pub fn answer_columns(&self, t: &mut Table) {
        let limits =
            [String::new(), interval(self.theta_dot, 6), interval(self.x_dot, 6), interval(self.roa_area, 2)];
        column(t, "physical limit [witness, refutation]", limits);
        let fractions =
            [String::new(), self.both(|f| f.theta_dot), self.both(|f| f.x_dot), self.both(|f| f.roa)];
        column(t, "fraction of the physical limit", fractions);
    }

    /// The critical-value table's column, on the rows nominal return, θ̇₀, ẋ₀.
    pub fn critical_column(&self, t: &mut Table) {
        let cells = [String::new(), self.both(|f| f.theta_dot), self.both(|f| f.x_dot)];
        column(t, "fraction of the physical limit", cells);
    }

    /// The area table's column, on the rows LQR, then each policy.
    pub fn area_column(&self, t: &mut Table) {
        let cells = std::iter::once(&self.lqr).chain(&self.ppo).map(|f| pct(f.roa));
        column(t, "area / physical limit", cells);
    }

    /// The per-policy table's columns, one row per policy.
    pub fn per_policy_columns(&self, t: &mut Table) {
        column(t, "θ̇₀ / limit", self.ppo.iter().map(|f| pct(f.theta_dot)));
        column(t, "ẋ₀ / limit", self.ppo.iter().map(|f| pct(f.x_dot)));
        column(t, "ROA / limit", self.ppo.iter().map(|f| pct(f.roa)));
    }

    /// Two sentences: LQR's and the PPO median's fractions of the limit, and where it came from.
    pub fn note(&self) -> String {
        let roa = |f: &Fractions| match f.roa {
            Some(_) => format!(" and {} of the achievable region of attraction", pct(f.roa)),
            None => String::new(),
        };
        format!(
            "Against the physical limit — the largest start any sequence of ±10 N actions survives, bracketed by a \
             witness and a refutation — LQR reaches {} of it on θ̇₀, {} on ẋ₀{}; the PPO median {}, {}{}. The limit \
             is from {} (`polebench limit`; the report's limit section shows its certificates).",
            pct(self.lqr.theta_dot),
            pct(self.lqr.x_dot),
            roa(&self.lqr),
            pct(self.ppo_median.theta_dot),
            pct(self.ppo_median.x_dot),
            roa(&self.ppo_median),
            self.source
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fractions_bracket_and_print_as_ranges() {
        assert_eq!(of(Some(2.0), Some([4.0, 5.0])), Some([0.4, 0.5]));
        assert_eq!(of(Some(2.0), None), None);
        assert_eq!(of(None, Some([4.0, 5.0])), None);
        assert_eq!(pct(Some([0.4, 0.5])), "40.0–50.0 %");
        assert_eq!(pct(Some([0.976_31, 0.976_32])), "97.6 %");
        assert_eq!(interval(Some([2.769571, 2.826475]), 4), "[2.7696, 2.8265]");
        assert_eq!(interval(Some([2.2220546, 2.2220546]), 6), "2.222055");
    }
}
