//! The leaderboard: one row per controller family — LQR under three weightings, polebench's own
//! PPO over the study's seeds, the robust study's closest variant, and each zoo algorithm over
//! its seeds — and, for every axis of the robustness profile ([`crate::profile`]) plus the
//! region-of-attraction area, the median and range over the family's members of the figure as a
//! ratio to LQR (Q = I, R = 1, bang-bang). [`gather`] finds the controllers in a run directory
//! and a zoo; [`build`] measures each one's profile and summarises; [`layout`] writes the
//! document, the README block and the answer sentences.
//!
//! **Ratios are oriented so that > 1 means more robust than LQR**: value / LQR's on axes where
//! a larger value is better (initial velocities, delay, noise, push, scale-up factors), LQR's /
//! value where a smaller one is (scale-down factors, force fraction). A member whose nominal end
//! already fails (no value) counts as ratio 0; an axis where LQR itself has no positive value
//! has no ratio.
//!
//! ## `RUNS/leaderboard.json` (format `polebench-leaderboard-1`)
//! ```text
//! format, crate_version, reference (the LQR the ratios divide by), options: profile::Options,
//! axes: [{ id, label, unit, direction ("up"|"down"), protocol }],     // the profile's, then roa_area
//! rows: [{ family, kind ("lqr"|"polebench_ppo"|"robust"|"zoo"|"mpc"), members: [label...],
//!          cells: [{ median, min, max, ratio_median, ratio_min, ratio_max, with_ratio }] }]  // ↔ axes
//! families: [{ name, kind, members: [{ label, seed|null, profile: profile::Profile }] }]
//! notes: [text...]                       // rows left out and why
//! timing: { wall_s, loadavg|null, threads }
//! ```

#[cfg(feature = "onnx")]
pub mod bench;
pub mod gather;
pub mod layout;

use crate::control::Controller;
use crate::profile::{self, Direction, Profile};
use crate::stats::quantile::median_range;
use crate::Result;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

pub use crate::profile::oriented_ratio;
pub use gather::{gather, Gathered, Source};

/// The JSON's `format` value.
pub const FORMAT: &str = crate::rundir::LEADERBOARD.format;

/// The id of the region-of-attraction column (the profile's axes keep their own ids).
pub const ROA_AREA: &str = "roa_area";

/// What kind of controller a family is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    Lqr,
    PolebenchPpo,
    Robust,
    Zoo,
    /// The receding-horizon controller ([`crate::limit::board`]): solved for, not learned.
    Mpc,
}

impl Kind {
    /// Trained rather than solved for: the families the answer sentences are about.
    pub fn learned(self) -> bool {
        matches!(self, Kind::PolebenchPpo | Kind::Robust | Kind::Zoo)
    }
}

/// One column: a profile axis, or the region-of-attraction area.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisInfo {
    pub id: String,
    pub label: String,
    pub unit: String,
    pub direction: Direction,
    pub protocol: String,
}

/// One family's summary on one axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Median, smallest and largest figure over the members (a missing figure counts as 0).
    #[serde(with = "crate::io::float")]
    pub median: f64,
    #[serde(with = "crate::io::float")]
    pub min: f64,
    #[serde(with = "crate::io::float")]
    pub max: f64,
    /// The same for the oriented ratio to LQR (see the module doc); `null` without one.
    #[serde(with = "crate::io::float")]
    pub ratio_median: Option<f64>,
    #[serde(with = "crate::io::float")]
    pub ratio_min: Option<f64>,
    #[serde(with = "crate::io::float")]
    pub ratio_max: Option<f64>,
    pub with_ratio: u32,
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub family: String,
    pub kind: Kind,
    pub members: Vec<String>,
    pub cells: Vec<Cell>,
}

/// One measured controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Member {
    pub label: String,
    pub seed: Option<u64>,
    pub profile: Profile,
}

/// One family with every member's profile.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Family {
    pub name: String,
    pub kind: Kind,
    pub members: Vec<Member>,
}

/// Wall time and load of the whole measurement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    #[serde(with = "crate::io::float")]
    pub wall_s: f64,
    #[serde(with = "crate::io::float")]
    pub loadavg: Option<[f64; 3]>,
    pub threads: usize,
}

/// Everything `polebench leaderboard` reports (`leaderboard.json`; see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Leaderboard {
    pub format: String,
    pub crate_version: String,
    pub reference: String,
    pub options: profile::Options,
    pub axes: Vec<AxisInfo>,
    pub rows: Vec<Row>,
    pub families: Vec<Family>,
    pub notes: Vec<String>,
    pub timing: Timing,
}

impl crate::rundir::Tagged for Leaderboard {
    const SPEC: crate::rundir::Spec = crate::rundir::LEADERBOARD;
    fn format_mut(&mut self) -> &mut String {
        &mut self.format
    }
}

/// A member's figure on axis `id` (`None`: it fails at the axis's nominal end).
pub fn figure(p: &Profile, id: &str) -> Option<f64> {
    if id == ROA_AREA {
        Some(p.roa.area)
    } else {
        p.value(id)
    }
}

/// The columns of a leaderboard measured with `opts`.
pub fn axes(opts: &profile::Options) -> Vec<AxisInfo> {
    let mut out: Vec<AxisInfo> = profile::axes::all(opts)
        .iter()
        .map(|d| AxisInfo {
            id: d.id.into(),
            // Scale factors come in both directions under one label; say which.
            label: match (d.id.ends_with("_up"), d.id.ends_with("_down")) {
                (true, _) => format!("{} (up)", d.label),
                (_, true) => format!("{} (down)", d.label),
                _ => d.label.into(),
            },
            unit: d.unit.into(),
            direction: d.direction,
            protocol: d.protocol(),
        })
        .collect();
    let r = &opts.roa;
    out.push(AxisInfo {
        id: ROA_AREA.into(),
        label: "region-of-attraction area".into(),
        unit: "(rad/s)·(m/s)".into(),
        direction: Direction::Up,
        protocol: format!(
            "surviving points × cell area on a {0}×{0} grid of (θ̇₀, ẋ₀) over [−{1}, {1}]² from the otherwise exact origin, 500 steps",
            r.points, r.extent
        ),
    });
    out
}

/// One family's cell on `axis`, against the reference profile `lqr`.
fn cell(f: &Family, axis: &AxisInfo, lqr: &Profile) -> Cell {
    let l = figure(lqr, &axis.id);
    let raw: Vec<f64> = f.members.iter().map(|m| figure(&m.profile, &axis.id).unwrap_or(0.0)).collect();
    let ratios: Vec<f64> = f
        .members
        .iter()
        .filter_map(|m| oriented_ratio(figure(&m.profile, &axis.id), l, axis.direction))
        .collect();
    // `rows` keeps only families with members, and every member has a (possibly 0) figure.
    let (median, min, max) = median_range(&raw).expect("a family has members");
    let r = median_range(&ratios);
    Cell {
        median,
        min,
        max,
        ratio_median: r.map(|r| r.0),
        ratio_min: r.map(|r| r.1),
        ratio_max: r.map(|r| r.2),
        with_ratio: ratios.len() as u32,
    }
}

/// The rows of `families` against `lqr` on `axes`.
pub fn rows(families: &[Family], axes: &[AxisInfo], lqr: &Profile) -> Vec<Row> {
    families
        .iter()
        .filter(|f| !f.members.is_empty())
        .map(|f| Row {
            family: f.name.clone(),
            kind: f.kind,
            members: f.members.iter().map(|m| m.label.clone()).collect(),
            cells: axes.iter().map(|a| cell(f, a, lqr)).collect(),
        })
        .collect()
}

/// Measure every gathered controller's profile with `opts` and summarise; `say` hears one line
/// per family. The first family must be the reference LQR (as [`gather`] returns it).
pub fn build(g: &Gathered, opts: &profile::Options, say: &dyn Fn(&str)) -> Result<Leaderboard> {
    let start = Instant::now();
    let loadavg = crate::bench::load_average();
    // Every member of every family in parallel (each profile is deterministic on its own, and
    // the results are collected in list order), then summarised family by family.
    let jobs: Vec<(usize, &gather::Entry)> =
        g.sources.iter().enumerate().flat_map(|(i, s)| s.members.iter().map(move |m| (i, m))).collect();
    let measured = jobs
        .par_iter()
        .map(|&(i, (label, seed, c))| {
            let profile = profile::measure(c.as_ref() as &dyn Controller, opts)?;
            Ok((i, Member { label: label.clone(), seed: *seed, profile }))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut families: Vec<Family> = g
        .sources
        .iter()
        .map(|s| Family { name: s.name.clone(), kind: s.kind, members: Vec::new() })
        .collect();
    for (i, m) in measured {
        families[i].members.push(m);
    }
    for f in &families {
        let cpu: f64 = f.members.iter().map(|m| m.profile.cost.wall_s).sum();
        say(&format!("{}: {} profiled ({cpu:.1} s of profile time, in parallel)", f.name, f.members.len()));
    }
    let lqr = families
        .first()
        .filter(|f| f.kind == Kind::Lqr)
        .and_then(|f| f.members.first())
        .map(|m| m.profile.clone())
        .ok_or_else(|| crate::Error::invalid("leaderboard", "the first family must be the reference LQR"))?;
    let axes = axes(opts);
    Ok(Leaderboard {
        format: FORMAT.into(),
        crate_version: env!("CARGO_PKG_VERSION").into(),
        reference: lqr.controller.clone(),
        options: opts.clone(),
        rows: rows(&families, &axes, &lqr),
        axes,
        families,
        notes: g.notes.clone(),
        timing: Timing {
            wall_s: start.elapsed().as_secs_f64(),
            loadavg,
            threads: rayon::current_num_threads(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_say_more_robust_above_one_in_both_directions() {
        assert_eq!(oriented_ratio(Some(1.0), Some(2.0), Direction::Up), Some(0.5));
        assert_eq!(oriented_ratio(Some(0.25), Some(0.5), Direction::Down), Some(2.0));
        assert_eq!(oriented_ratio(None, Some(2.0), Direction::Up), Some(0.0));
        assert_eq!(oriented_ratio(Some(1.0), Some(0.0), Direction::Up), None);
        assert_eq!(oriented_ratio(Some(1.0), None, Direction::Down), None);
    }
}
