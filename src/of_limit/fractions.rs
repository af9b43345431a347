//! `compare`'s figures as fractions of the limit: [`of_compare`] reads a [`CompareReport`] and
//! a [`LimitReport`] and fills [`crate::of_limit::OfLimit`]. Critical values are
//! divided by the limit's interval; regions of attraction go through [`RoaLimit::fraction`],
//! which also checks that no controller survives a start the limit refutes.

use crate::compare::CompareReport;
use crate::of_limit::{of, Fractions, OfLimit};
use polebench_core::rundir::{self, Read, RunDir};
use polebench_core::{Error, Result};
use polebench_measure::basin::Axis;
use polebench_measure::limit::LimitReport;
use polebench_measure::limit::RoaLimit;
use polebench_measure::roa::Map;

fn interval(l: &LimitReport, axis: Axis) -> Option<[f64; 2]> {
    l.axis(axis).map(|a| [a.lower, a.upper])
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
    let (td, xd) = (interval(l, Axis::ThetaDot), interval(l, Axis::XDot));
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

/// `rd`'s `limit.json`, or a sentence saying why there is none to divide by.
pub fn read_limit(rd: &RunDir) -> std::result::Result<LimitReport, String> {
    let path = rd.file(&rundir::LIMIT);
    match rundir::read::<LimitReport>(&path) {
        Read::Found(l) => Ok(l),
        Read::Missing => Err(format!(
            "no fraction of the physical limit: no {} (run `polebench limit --runs {}`)",
            path.display(),
            rd.root().display()
        )),
        Read::Outdated(tag) => Err(format!(
            "no fraction of the physical limit: {} has format {tag}, not one this build reads",
            path.display()
        )),
        Read::Unreadable(e) => Err(format!("no fraction of the physical limit: {e}")),
    }
}

/// The limit's achievable area, if its grid is the one of `roa` (same points and extent).
fn area_on(l: &LimitReport, roa: &polebench_measure::roa::RoaOptions) -> Option<[f64; 2]> {
    let g = l.roa.as_ref()?;
    let same = g.xs.len() == roa.points as usize && g.xs.first() == Some(&-roa.extent);
    same.then_some([g.area_low, g.area_high])
}

/// The leaderboard's basin figures — each family's median θ̇₀, ẋ₀ and region-of-attraction
/// area — as fractions of the limit: one sentence for the leaderboard's notes.
pub fn leaderboard_note(
    board: &crate::leaderboard::Leaderboard,
    limit: &LimitReport,
    source: &str,
) -> String {
    use crate::of_limit::pct;
    let area = area_on(limit, &board.options.roa);
    let columns = [
        ("theta_dot0", "θ̇₀", interval(limit, Axis::ThetaDot)),
        ("x_dot0", "ẋ₀", interval(limit, Axis::XDot)),
        (crate::leaderboard::ROA_AREA, "ROA area", area),
    ];
    let mut parts = Vec::new();
    for (id, name, bracket) in columns {
        let Some(i) = board.axes.iter().position(|a| a.id == id) else { continue };
        let Some(b) = bracket else {
            parts.push(format!("{name}: not in the limit file (or on another grid)"));
            continue;
        };
        let each: Vec<String> = board
            .rows
            .iter()
            .map(|r| format!("{} {}", r.family, pct(of(Some(r.cells[i].median), Some(b)))))
            .collect();
        parts.push(format!("{name} [{:.6}, {:.6}]: {}", b[0], b[1], each.join(", ")));
    }
    format!(
        "Fraction of the physical limit (each family's median over the limit's [witness, refutation], from {source}): {}",
        parts.join("; ")
    )
}

/// The robust study's basin figures — each variant's median critical θ̇₀ and ẋ₀ and its
/// median area (ROA ratio × LQR's area) — as fractions of the limit, LQR's last; or a note
/// saying why there is no limit to divide by.
pub fn robust_doc(
    r: &crate::robust::RobustReport,
    limit: std::result::Result<&LimitReport, &str>,
) -> polebench_doc::Doc {
    use crate::of_limit::pct;
    use polebench_doc::{Doc, Table, Tone};
    let mut d = Doc::new();
    d.heading(2, "Fraction of the physical limit");
    let l = match limit {
        Ok(l) => l,
        Err(why) => {
            d.note(Tone::Warn, why.to_string());
            return d;
        }
    };
    let (td, xd) = (interval(l, Axis::ThetaDot), interval(l, Axis::XDot));
    let grid = polebench_measure::roa::RoaOptions { points: r.lqr.roa_points, ..Default::default() };
    let area = area_on(l, &grid);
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
        crate::of_limit::interval(td, 6),
        crate::of_limit::interval(xd, 6),
        crate::of_limit::interval(area, 2),
    ));
    d.table(t);
    d
}
