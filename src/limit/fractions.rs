//! `compare`'s figures as fractions of the limit: [`of_compare`] reads a [`CompareReport`] and
//! a [`LimitReport`] and fills [`crate::compare::of_limit::OfLimit`]. Critical values are
//! divided by the limit's interval; regions of attraction go through [`RoaLimit::fraction`],
//! which also checks that no controller survives a start the limit refutes.

use super::roa::RoaLimit;
use super::LimitReport;
use crate::basin::Axis;
use crate::compare::of_limit::{of, Fractions, OfLimit};
use crate::compare::{CompareReport, Map};
use crate::rundir::{self, Read, RunDir};
use crate::{Error, Result};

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
        roa: area_of(crate::stats::median(&areas)),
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
