//! The leaderboard: one row per controller family — LQR under three weightings, polebench's own
//! PPO over the study's seeds, the robust study's closest variant, and each zoo algorithm over
//! its seeds — and, for every axis of the robustness profile ([`polebench_measure::profile`]) plus the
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
//! The file's layout, key by key, is in `docs/file-formats.md`.

#[cfg(feature = "onnx")]
pub mod bench;
pub mod entry;
pub mod gather;
pub mod layout;
pub mod mpc;
pub mod queue;
pub mod reuse;

use polebench_control::Controller;
use polebench_core::queue::Nested;
use polebench_core::Result;
use polebench_measure::profile::{self, Direction, Profile};
use polebench_stats::quantile::median_range;
use serde::{Deserialize, Serialize};
use std::time::Instant;

pub use entry::Entry;
pub use gather::{gather, Gathered, Source};
pub use polebench_measure::profile::oriented_ratio;
use polebench_plants::cartpole::CartPole;

/// The JSON's `format` value.
pub const FORMAT: &str = polebench_core::rundir::LEADERBOARD.format;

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
    /// The receding-horizon controller ([`crate::leaderboard::mpc`]): solved for, not learned.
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
    #[serde(with = "polebench_core::io::float")]
    pub median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub min: f64,
    #[serde(with = "polebench_core::io::float")]
    pub max: f64,
    /// The same for the oriented ratio to LQR (see the module doc); `null` without one.
    #[serde(with = "polebench_core::io::float")]
    pub ratio_median: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub ratio_min: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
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
    /// Where this run took the profile from instead of measuring it ([`reuse`]); absent when
    /// it was measured here.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reused: Option<reuse::Reused>,
    /// When this run measured it; absent when reused (and in files written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured: Option<Measured>,
}

/// A member's place in the measuring queue ([`queue`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Seconds from the start of the queue to this member's start, and its profile's wall time.
    #[serde(with = "polebench_core::io::float")]
    pub start_s: f64,
    #[serde(with = "polebench_core::io::float")]
    pub wall_s: f64,
    /// The probe's estimate that ordered the queue (longest first), seconds.
    #[serde(with = "polebench_core::io::float")]
    pub expected_s: f64,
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
    #[serde(with = "polebench_core::io::float")]
    pub wall_s: f64,
    #[serde(with = "polebench_core::io::float")]
    pub loadavg: Option<[f64; 3]>,
    pub threads: usize,
    /// Members whose profile was reused from another stage of the run ([`reuse`]).
    #[serde(default)]
    pub reused: usize,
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
    /// The MPC family's time per plant step against LQR's and PPO's, measured by this run's
    /// profiles (absent without an MPC family, and in files written before it was kept apart
    /// from `notes`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mpc_cost: Option<mpc::Cost>,
    /// The physical limit's brackets on the basin axes, for each family's fraction of them
    /// (absent without a readable limit file: `notes` then says why).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit_fractions: Option<layout::LimitBrackets>,
}

impl polebench_core::rundir::Tagged for Leaderboard {
    const SPEC: polebench_core::rundir::Spec = polebench_core::rundir::LEADERBOARD;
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
pub fn axes(opts: &profile::Options) -> polebench_core::Result<Vec<AxisInfo>> {
    let mut out: Vec<AxisInfo> = profile::axes::all(&CartPole::default(), opts)?
        .iter()
        .map(|d| AxisInfo {
            id: d.id.clone(),
            // Scale factors come in both directions under one label; say which.
            label: match (d.id.ends_with("_up"), d.id.ends_with("_down")) {
                (true, _) => format!("{} (up)", d.label),
                (_, true) => format!("{} (down)", d.label),
                _ => d.label.clone(),
            },
            unit: d.unit.clone(),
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
    Ok(out)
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

/// Every member's profile: reused from `g.prior` where it holds the same measurement, the
/// rest measured with `opts` on one longest-first queue. Returns them in member order per
/// family and how many were reused.
fn profiles(g: &Gathered, opts: &profile::Options) -> Result<(Vec<Family>, usize)> {
    let entries: Vec<(usize, &entry::Entry)> =
        g.sources.iter().enumerate().flat_map(|(i, s)| s.members.iter().map(move |m| (i, m))).collect();
    let reused: Vec<Option<(Profile, reuse::Reused)>> =
        entries.iter().map(|(_, e)| g.prior.find(e, opts)).collect();
    // A reused profile is not measured, so it needs no probe.
    let expected: Vec<f64> = entries
        .iter()
        .zip(&reused)
        .map(|((_, e), r)| match r {
            Some(_) => 0.0,
            None => queue::expected_cost(e.controller.as_ref(), &opts.start),
        })
        .collect();
    let order: Vec<usize> = polebench_core::queue::longest_first(&expected)
        .into_iter()
        .filter(|&i| reused[i].is_none())
        .collect();
    let measure = |i: usize| profile::measure(entries[i].1.controller.as_ref() as &dyn Controller, opts);
    // Every member is measured even after one fails; the first failure in member order is reported.
    let never = |_: &Result<Profile>| false;
    let measured = polebench_core::queue::run(
        &order,
        rayon::current_num_threads(),
        entries.len(),
        Nested::Own,
        measure,
        never,
    );
    let mut families: Vec<Family> = g
        .sources
        .iter()
        .map(|s| Family { name: s.name.clone(), kind: s.kind, members: Vec::new() })
        .collect();
    let count = reused.iter().filter(|r| r.is_some()).count();
    for (k, ((fam, e), (prior, fresh))) in entries.iter().zip(reused.into_iter().zip(measured)).enumerate() {
        let (profile, reused, measured) = match (prior, fresh) {
            (Some((p, r)), _) => (p, Some(r), None),
            (None, Some((p, slot))) => (
                p?,
                None,
                Some(Measured { start_s: slot.start_s, wall_s: slot.wall_s, expected_s: expected[k] }),
            ),
            (None, None) => {
                return Err(polebench_core::Error::Numerical("leaderboard: a profile went missing".into()))
            }
        };
        families[*fam].members.push(Member {
            label: e.label.clone(),
            seed: e.seed,
            profile,
            reused,
            measured,
        });
    }
    Ok((families, count))
}

/// Measure every gathered controller's profile with `opts` (or reuse one the run directory
/// already holds, see [`reuse`]) and summarise; `say` hears one line per family. The first
/// family must be the reference LQR (as [`gather`] returns it).
pub fn build(g: &Gathered, opts: &profile::Options, say: &dyn Fn(&str)) -> Result<Leaderboard> {
    let start = Instant::now();
    let loadavg = polebench_core::clock::load_average();
    let (families, reused) = profiles(g, opts)?;
    for f in &families {
        say(&family_line(f));
    }
    let lqr = families
        .first()
        .filter(|f| f.kind == Kind::Lqr)
        .and_then(|f| f.members.first())
        .map(|m| m.profile.clone())
        .ok_or_else(|| {
            polebench_core::Error::invalid("leaderboard", "the first family must be the reference LQR")
        })?;
    let axes = axes(opts)?;
    Ok(Leaderboard {
        format: FORMAT.into(),
        crate_version: env!("CARGO_PKG_VERSION").into(),
        reference: lqr.controller.clone(),
        options: opts.clone(),
        rows: rows(&families, &axes, &lqr),
        axes,
        families,
        notes: g.notes.clone(),
        mpc_cost: None,
        limit_fractions: None,
        timing: Timing {
            wall_s: start.elapsed().as_secs_f64(),
            loadavg,
            threads: rayon::current_num_threads(),
            reused,
        },
    })
}

/// What `build` says of one family: how many profiles it measured and in how much profile
/// time, and how many it reused from where.
fn family_line(f: &Family) -> String {
    let (reused, fresh): (Vec<&Member>, Vec<&Member>) = f.members.iter().partition(|m| m.reused.is_some());
    let mut parts = Vec::new();
    if !fresh.is_empty() {
        let cpu: f64 = fresh.iter().map(|m| m.profile.cost.wall_s).sum();
        parts.push(format!("{} profiled ({cpu:.1} s of profile time, on one queue)", fresh.len()));
    }
    if let Some(r) = reused.first().and_then(|m| m.reused.as_ref()) {
        parts.push(format!(
            "{} reused from {} (the same checkpoint bytes by SHA-256, the same options, crate version and sources)",
            reused.len(),
            r.file
        ));
    }
    format!("{}: {}", f.name, parts.join(", "))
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
