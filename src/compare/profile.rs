//! The robustness profile ([`polebench_measure::profile`]) of LQR and of every policy, as a section of the
//! comparison: each controller's [`Profile`] (measured first: its θ̇₀ and ẋ₀ axes are this
//! comparison's critical bisections and its grid this comparison's region of attraction, which
//! read them from here), and one row per axis with LQR's figure beside the policies' median and
//! range.

use polebench_control::Controller;
use polebench_doc::fmt::{fixed, sig};
use polebench_doc::{Doc, Table};
use polebench_measure::basin::{Axis, Bisection, Verdict};
use polebench_measure::profile::{self, Profile};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One axis over every controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProfileRow {
    pub id: String,
    pub label: String,
    pub direction: profile::Direction,
    #[serde(with = "polebench_core::io::float")]
    pub lqr: Option<f64>,
    pub lqr_verdict: Verdict,
    /// Median, smallest and largest over the policies with a figure.
    #[serde(with = "polebench_core::io::float")]
    pub ppo_median: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub ppo_min: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub ppo_max: Option<f64>,
    /// The PPO median over LQR's figure, raw (> 1 is *worse* on the down axes).
    #[serde(with = "polebench_core::io::float")]
    pub median_ratio_to_lqr: Option<f64>,
    /// The median over the policies of [`profile::oriented_ratio`] (> 1: more robust than LQR
    /// in either direction; a policy without a figure counts as 0) — the leaderboard's
    /// `ratio_median` for the same controllers. Absent in files written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none", with = "polebench_core::io::float")]
    pub oriented_ratio_median: Option<f64>,
    /// Policies whose figure is a bound (the whole bracket survived).
    pub ppo_bounds: u32,
    /// Policies without a figure (the nominal end failed).
    pub ppo_missing: u32,
}

/// The `profile` key of `compare.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProfileSection {
    pub lqr: Profile,
    pub ppo: Vec<Profile>,
    pub rows: Vec<ProfileRow>,
    /// ↔ `ppo`: the SHA-256 (hex) of the file each policy was read from, hashed when this
    /// comparison ran; `None` for a policy not read from a file. The leaderboard reuses a
    /// profile only for a file with the same digest. Empty in files written before it existed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ppo_sha256: Vec<Option<String>>,
    /// The digest of the sources of the build that measured these profiles
    /// ([`SOURCE_DIGEST`]); the leaderboard reuses them only from the same code. Absent in files
    /// written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source_digest: Option<String>,
}

/// This build's source digest (build.rs: FNV-1a over `src/`, `Cargo.toml`, `Cargo.lock`).
pub const SOURCE_DIGEST: &str = env!("POLEBENCH_SOURCE_DIGEST");

/// Every controller's profile, with the grid's outcomes (row-major), LQR first.
pub struct Measured {
    pub lqr: (Profile, Vec<bool>),
    pub ppo: Vec<(Profile, Vec<bool>)>,
}

/// Profile LQR and every policy on the comparison's grid (`opts.roa` is replaced by `grid`).
/// The profiles' θ̇₀ and ẋ₀ axes are the comparison's critical bisections (bracket [0, 4], 60
/// halvings, one greedy episode from the exact origin) and their grid is its region of
/// attraction: the same episodes, so the comparison reads them from here
/// ([`Measured::bisections`], [`Measured::grids`]) instead of running them a second time, and
/// they share the profile's batches (one controller call per step for all of them).
pub fn measure<L: Controller + ?Sized, P: super::Contender>(
    lqr: &L,
    policies: &[(String, P)],
    grid: &super::RoaOptions,
    opts: &profile::Options,
) -> Measured {
    let opts = profile::Options { roa: *grid, ..opts.clone() };
    let (lqr_p, ppo) = rayon::join(
        || profile::measure_or_single(lqr, &opts),
        || {
            policies
                .par_iter()
                .map(|(label, pol)| {
                    let (mut p, g) = profile::measure_or_single(pol, &opts);
                    p.controller = label.clone();
                    (p, g)
                })
                .collect()
        },
    );
    Measured { lqr: lqr_p, ppo }
}

impl Measured {
    /// The profile axis `id`'s bisection along `axis`: LQR's, then each policy's.
    pub fn bisections(&self, id: &str, axis: Axis) -> (Bisection, Vec<Bisection>) {
        let of = |p: &Profile| match p.axis(id) {
            Some(a) => a.bisection(axis),
            None => unreachable!("every profile has the initial-state axes"),
        };
        (of(&self.lqr.0), self.ppo.iter().map(|(p, _)| of(p)).collect())
    }

    /// The grid's outcomes: LQR's, then each policy's.
    pub fn grids(&self) -> (&[bool], Vec<&[bool]>) {
        (&self.lqr.1, self.ppo.iter().map(|(_, g)| g.as_slice()).collect())
    }

    /// The `profile` section, with one row per axis.
    pub fn section<P: super::Contender>(self, policies: &[(String, P)]) -> ProfileSection {
        let lqr_p = self.lqr.0;
        let ppo: Vec<Profile> = self.ppo.into_iter().map(|(p, _)| p).collect();
        let rows = lqr_p.axes.iter().map(|a| row(a, &ppo)).collect();
        let ppo_sha256 = policies.iter().map(|(_, pol)| pol.sha256().map(String::from)).collect();
        ProfileSection { lqr: lqr_p, ppo, rows, ppo_sha256, source_digest: Some(SOURCE_DIGEST.into()) }
    }
}

fn row(a: &profile::AxisFigure, ppo: &[Profile]) -> ProfileRow {
    let figs: Vec<&profile::AxisFigure> = ppo.iter().filter_map(|p| p.axis(&a.id)).collect();
    let values: Vec<f64> = figs.iter().filter_map(|f| f.value).collect();
    let range = polebench_stats::quantile::median_range(&values);
    let median = range.map(|r| r.0);
    ProfileRow {
        id: a.id.clone(),
        label: a.label.clone(),
        direction: a.direction,
        lqr: a.value,
        lqr_verdict: a.verdict,
        ppo_median: median,
        ppo_min: range.map(|r| r.1),
        ppo_max: range.map(|r| r.2),
        median_ratio_to_lqr: match (median, a.value) {
            (Some(m), Some(l)) if l != 0.0 => Some(m / l),
            _ => None,
        },
        oriented_ratio_median: {
            let r: Vec<f64> =
                figs.iter().filter_map(|f| profile::oriented_ratio(f.value, a.value, a.direction)).collect();
            polebench_stats::quantile::median_range(&r).map(|r| r.0)
        },
        ppo_bounds: figs.iter().filter(|f| f.verdict == Verdict::SurvivesBracket).count() as u32,
        ppo_missing: figs.iter().filter(|f| f.value.is_none()).count() as u32,
    }
}

impl ProfileSection {
    /// The section of the comparison's document.
    pub fn doc_part(&self, d: &mut Doc, w: &super::layout::Words) {
        d.heading(2, "Robustness profile");
        d.para(
            "One bisection per axis and controller, survive = 500 steps without termination. The \
             initial-state figures start from the exact origin (the critical values above); every other axis \
             starts from the corner (0.05, 0.05, 0.05, 0.05) of CartPole-v1's reset box. `≥`/`≤`: the whole \
             bracket survived (a bound, not a figure). Each axis's protocol is in LQR's profile below and in \
             `compare.json` (`profile`). \"vs LQR\": the median over the policies of each one's figure against \
             LQR's, oriented so that > 1 is more robust than LQR on every axis (the figure over LQR's where larger \
             is better, LQR's over the figure where smaller is: the scale-down factors and the force fraction; a \
             policy without a figure counts as 0) — the leaderboard's ratio.",
        );
        let (med, range, bounds) = (
            format!("{} median", w.group),
            format!("{} range", w.group),
            format!("{} bounds / missing", w.group),
        );
        let mut t =
            Table::new(["axis", "direction", "LQR", &med, &range, "vs LQR (> 1: more robust)", &bounds]);
        for (r, a) in self.rows.iter().zip(&self.lqr.axes) {
            t.row([
                r.label.clone(),
                format!("{:?}", r.direction).to_lowercase(),
                profile::layout::figure(a),
                fixed(r.ppo_median, 4),
                match (r.ppo_min, r.ppo_max) {
                    (Some(a), Some(b)) => format!("{} – {}", sig(a, 4), sig(b, 4)),
                    _ => "—".into(),
                },
                fixed(r.oriented_ratio_median, 2),
                format!("{} / {}", r.ppo_bounds, r.ppo_missing),
            ]);
        }
        let areas: Vec<f64> = self.ppo.iter().map(|p| p.roa.area).collect();
        t.row([
            "region of attraction area".to_string(),
            String::new(),
            sig(self.lqr.roa.area, 4),
            format!("{:.4}", polebench_stats::median(&areas)),
            String::new(),
            String::new(),
            String::new(),
        ]);
        d.table(t);
        let steps: u64 = self.ppo.iter().map(|p| p.cost.steps).sum::<u64>() + self.lqr.cost.steps;
        d.para(format!(
            "Cost: LQR's profile {:.2} s ({} plant steps); one policy's {:.2} s median ({} steps in all profiles).",
            self.lqr.cost.wall_s,
            self.lqr.cost.steps,
            polebench_stats::median(&self.ppo.iter().map(|p| p.cost.wall_s).collect::<Vec<_>>()),
            steps
        ));
        d.append(self.lqr.doc());
    }
}
