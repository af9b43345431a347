//! Which controllers the leaderboard measures, found in a run directory and a zoo:
//!
//! - LQR, bang-bang, Q = I, R = 1 (the reference every ratio divides by), and two weightings of
//!   `lqr`'s sensitivity table: pole-weighted diag(1, 1, 10, 10) and cart-weighted
//!   diag(10, 10, 1, 1);
//! - polebench PPO: the discrete study's baseline checkpoints of seeds 0–15 that exist;
//! - the robust study's variant closest to LQR (`robust.json`'s `answer.closest`, its seeds'
//!   checkpoints), when that study has run;
//! - each zoo algorithm over its seeds (`--zoo DIR`, every sha256 checked first).
//!
//! A family that is not there is left out with a note saying why and what fills it.

use super::entry::Entry;
use super::reuse::Prior;
use super::Kind;
use crate::compare::load;
use crate::robust::RobustReport;
use polebench_control::lqr::{design, Weights};
use polebench_control::Controller;
use polebench_core::rundir::{self, seed_file, RunDir, RunFile};
use polebench_core::Result;
use polebench_plants::cartpole::Params;
use std::path::Path;

/// One family's controllers.
pub struct Source {
    pub name: String,
    pub kind: Kind,
    pub members: Vec<Entry>,
}

/// Every family found, the families left out with why, and the profiles the run directory
/// already holds (see [`super::reuse`]).
pub struct Gathered {
    pub sources: Vec<Source>,
    pub notes: Vec<String>,
    pub prior: Prior,
}

/// The seeds of the discrete study whose checkpoints the PPO row takes.
pub const STUDY_SEEDS: std::ops::Range<u64> = 0..16;

/// The LQR weightings: the reference first.
pub fn lqr_weightings() -> Vec<(&'static str, Weights)> {
    vec![
        ("LQR, Q = I, R = 1", Weights::identity()),
        ("LQR, Q = diag(1, 1, 10, 10) pole-weighted", Weights { q: [1.0, 1.0, 10.0, 10.0], r: 1.0 }),
        ("LQR, Q = diag(10, 10, 1, 1) cart-weighted", Weights { q: [10.0, 10.0, 1.0, 1.0], r: 1.0 }),
    ]
}

fn lqr_sources() -> Vec<Source> {
    let p = Params::default();
    lqr_weightings()
        .into_iter()
        .map(|(name, w)| {
            let c: Box<dyn Controller> = Box::new(design(&p, &w).bang_bang());
            Source { name: name.into(), kind: Kind::Lqr, members: vec![Entry::built(name, c)] }
        })
        .collect()
}

fn boxed(files: Vec<(String, polebench_learn::policy::PolicyFile)>) -> Vec<Entry> {
    use crate::compare::Contender;
    files
        .into_iter()
        .map(|(label, f)| Entry {
            label,
            seed: f.seed(),
            sha256: f.sha256().map(String::from),
            controller: Box::new(f),
        })
        .collect()
}

fn ppo_source(rd: &RunDir) -> Result<Option<Source>> {
    let seeds: Vec<u64> = STUDY_SEEDS.collect();
    let files = load::present_checkpoints(&rd.baseline_checkpoints(), &seeds)?;
    Ok((!files.is_empty()).then(|| Source {
        name: format!("polebench PPO ({} seeds)", files.len()),
        kind: Kind::PolebenchPpo,
        members: boxed(files),
    }))
}

/// The robust study's closest variant, or why it is left out.
fn robust_source(rd: &RunDir) -> Result<std::result::Result<Source, String>> {
    let path = rd.file(&rundir::ROBUST);
    let report: RobustReport = match rundir::read(&path) {
        rundir::Read::Found(r) => r,
        _ => {
            return Ok(Err(format!(
                "robust variant left out: no readable {} (run `polebench study --mode robust --runs {}`)",
                path.display(),
                rd.root().display()
            )))
        }
    };
    let variant = report.answer.closest.clone();
    let Some(row) = report.rows.iter().find(|r| r.config == variant) else {
        return Ok(Err(format!("robust variant left out: {} names no row '{variant}'", path.display())));
    };
    let dir = rd.robust_runs().join(&row.config);
    let paths: Vec<_> = row.seeds.iter().map(|s| dir.join(seed_file(s.seed, RunFile::Checkpoint))).collect();
    if let Some(missing) = paths.iter().find(|p| !p.is_file()) {
        // A report whose runs were not kept (or were moved): the row cannot be measured.
        return Ok(Err(format!(
            "robust variant {} left out: {} is missing (rerun `polebench study --mode robust`)",
            row.config,
            missing.display()
        )));
    }
    let mut files = Vec::new();
    for (s, path) in row.seeds.iter().zip(&paths) {
        let label = format!("{} seed {}", row.config, s.seed);
        files.push((label.clone(), polebench_learn::policy::load(path)?.with_label(label)));
    }
    Ok(Ok(Source {
        name: format!("polebench PPO, robust: {} ({} seeds)", row.label, files.len()),
        kind: Kind::Robust,
        members: boxed(files),
    }))
}

fn zoo_sources(dir: &Path) -> Result<Vec<Source>> {
    let (m, files) = load::zoo(dir)?;
    let mut out: Vec<Source> = Vec::new();
    for (entry, file) in m.policies.iter().zip(boxed(files)) {
        let name = entry.family();
        match out.iter_mut().find(|s| s.name == name) {
            Some(s) => s.members.push(file),
            None => out.push(Source { name, kind: Kind::Zoo, members: vec![file] }),
        }
    }
    for s in &mut out {
        s.name = format!("{} ({} seeds)", s.name, s.members.len());
    }
    Ok(out)
}

/// Every family the leaderboard has in `rd` and, if given, the zoo at `zoo`, with the profiles
/// `rd`'s `compare.json` already holds.
pub fn gather(rd: &RunDir, zoo: Option<&Path>) -> Result<Gathered> {
    let mut sources = lqr_sources();
    let mut notes = Vec::new();
    let root = rd.root().display();
    match ppo_source(rd)? {
        Some(s) => sources.push(s),
        None => notes.push(format!(
            "polebench PPO left out: no baseline checkpoints in {} (run `polebench study --runs {root}`)",
            rd.baseline_checkpoints().display()
        )),
    }
    match robust_source(rd)? {
        Ok(s) => sources.push(s),
        Err(note) => notes.push(note),
    }
    match zoo {
        Some(z) => sources.extend(zoo_sources(z)?),
        None => notes.push(
            "zoo rows left out: no zoo given (`--zoo zoo`; reproduce passes it when zoo/ exists)".into(),
        ),
    }
    Ok(Gathered { sources, notes, prior: Prior::of_run(rd) })
}
