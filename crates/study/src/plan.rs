//! The study plan: which configurations run on which seeds. A configuration is identified by
//! its directory name and means the same thing wherever it appears, so the adopted search
//! configuration, the seed study's baseline and the A/A runs are all `baseline`, on disjoint
//! seed ranges (search 100–103, study 0–15, A/A 16–31). A summary section is a (configuration,
//! seed range) pair; a run is a (configuration, seed) pair and is computed once even when two
//! sections use it.
//!
//! Discrete search table (the write-up's section 06): lr × epochs × minibatches, 4 minibatches
//! unless stated, the write-up's only other value being 8. The continuous family has no
//! hyperparameter table in the write-up beyond the initial log σ (0 against the adopted −1), so
//! its search is those two settings; its ablations are the write-up's three (no multi-epoch was
//! not run there).

use polebench_learn::ppo::robust::Variant;
pub use polebench_learn::ppo::{Ablations, Family, Switches};
use serde::{Deserialize, Serialize};

/// What `polebench study --mode` runs (the doc comments are the flag's help).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// The hyperparameter search (seeds 100–103).
    Search,
    /// The seed study: the baseline and the head variants on seeds 0–15.
    Seeds,
    /// One switch of PPO off at a time, against the baseline on seeds 0–15.
    Ablations,
    /// A/A: the baseline on seeds 16–31 against seeds 0–15.
    Aa,
    /// Search, seeds, ablations and A/A.
    All,
    /// Robust-training variants on seeds 0–15 (plus their searches), compared with LQR.
    // `polebench::robust::run`: the ordinary plan has none of its runs.
    Robust,
}

/// Everything the study varies about a training run. The trainer maps it onto its own config.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConfigSpec {
    /// Directory name, unique within a family.
    pub name: String,
    /// What the write-up calls it.
    pub label: String,
    pub lr: f64,
    pub epochs: u32,
    pub minibatches: u32,
    /// Gaussian head only: initial log σ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_log_std: Option<f64>,
    /// The ablation switches and (Gaussian head only) tanh squashing, serialised flat; the
    /// squashing only when set, so older run files still match their plan entry.
    #[serde(flatten)]
    pub switches: Switches,
    /// Robust-training variant (`polebench study --mode robust` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<Variant>,
}

/// Seed ranges, disjoint by construction.
pub const SEARCH_SEEDS: std::ops::Range<u64> = 100..104;
pub const STUDY_SEEDS: std::ops::Range<u64> = 0..16;
pub const AA_SEEDS: std::ops::Range<u64> = 16..32;

/// The configuration the search adopted and every comparison is against.
pub const BASELINE: &str = "baseline";

fn spec(name: &str, label: &str, lr: f64, epochs: u32, minibatches: u32) -> ConfigSpec {
    ConfigSpec {
        name: name.into(),
        label: label.into(),
        lr,
        epochs,
        minibatches,
        init_log_std: None,
        switches: Switches::default(),
        robust: None,
    }
}

/// The baseline (adopted) configuration of a family.
pub fn baseline(family: Family) -> ConfigSpec {
    let mut b = spec(BASELINE, "lr 2e-3, 10 epochs", 2e-3, 10, 4);
    if family == Family::Continuous {
        b.init_log_std = Some(-1.0);
        b.label = "init log σ −1, lr 2e-3, 10 epochs".into();
    }
    b
}

/// The search configurations in the write-up's table order (the adopted one first).
pub fn search_configs(family: Family) -> Vec<ConfigSpec> {
    let mut v = vec![baseline(family)];
    match family {
        Family::Discrete => {
            v.push(spec("lr1e-3_ep8_mb8", "lr 1e-3, 8 epochs, 8 minibatches", 1e-3, 8, 8));
            v.push(spec("lr1.5e-3_ep10", "lr 1.5e-3, 10 epochs", 1.5e-3, 10, 4));
            v.push(spec("lr1e-3_ep10", "lr 1e-3, 10 epochs", 1e-3, 10, 4));
            v.push(spec("lr2.5e-3_ep4", "lr 2.5e-3, 4 epochs", 2.5e-3, 4, 4));
            v.push(spec("lr3e-4_ep10", "lr 3e-4, 10 epochs", 3e-4, 10, 4));
            v.push(spec("lr1e-3_ep4", "lr 1e-3, 4 epochs", 1e-3, 4, 4));
            v.push(spec("lr3e-4_ep4", "lr 3e-4, 4 epochs (first attempt)", 3e-4, 4, 4));
        }
        Family::Continuous => {
            let mut s = baseline(family);
            s.name = "init_log_std0".into();
            s.label = "init log σ 0, lr 2e-3, 10 epochs".into();
            s.init_log_std = Some(0.0);
            v.push(s);
        }
    }
    v
}

/// The one-switch-off ablations of a family, in the write-up's order.
pub fn ablation_configs(family: Family) -> Vec<ConfigSpec> {
    let b = baseline(family);
    let with = |name: &str, label: &str, f: fn(&mut Ablations)| {
        let mut c = b.clone();
        c.name = name.into();
        c.label = label.into();
        f(&mut c.switches.ablations);
        c
    };
    let mut v = vec![
        with("no_adv_norm", "no advantage normalisation", |a| a.no_adv_norm = true),
        with("no_gae", "no GAE (λ = 1)", |a| a.no_gae = true),
        with("no_clip", "no ratio clipping", |a| a.no_clip = true),
    ];
    if family == Family::Discrete {
        v.push(with("no_multi_epoch", "no multi-epoch (1 epoch)", |a| a.no_multi_epoch = true));
        // the write-up's "no combined done" decision, measured: the time-limit cut treated as a fall
        v.push(with("no_bootstrap", "no truncation bootstrap", |a| a.no_bootstrap = true));
    }
    v
}

/// Alternatives to the baseline that are not one switch off (a different head), run on the
/// study's seeds and compared with the baseline like an ablation. The continuous family's is the
/// tanh-squashed Gaussian the write-up names as the honest alternative and did not build, with
/// its own no-clip run to see whether the clip's failure mode survives squashing.
pub fn variant_configs(family: Family) -> Vec<ConfigSpec> {
    match family {
        Family::Discrete => Vec::new(),
        Family::Continuous => {
            let mut t = baseline(family);
            t.name = "tanh_squash".into();
            t.label = "tanh-squashed Gaussian".into();
            t.switches.tanh_squash = true;
            let mut tc = t.clone();
            tc.name = "tanh_squash_no_clip".into();
            tc.label = "tanh-squashed, no ratio clipping".into();
            tc.switches.ablations.no_clip = true;
            vec![t, tc]
        }
    }
}

/// Every configuration a family knows, baseline first, each once.
pub fn all_configs(family: Family) -> Vec<ConfigSpec> {
    let mut v = search_configs(family);
    v.extend(ablation_configs(family));
    v.extend(variant_configs(family));
    v
}

/// One training run of the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    pub config: ConfigSpec,
    pub seed: u64,
}

impl Job {
    /// `<config>/seed<k>.json` relative to the family directory.
    pub fn rel_path(&self) -> std::path::PathBuf {
        run_path(&self.config.name, self.seed)
    }
}

/// `<config>/seed<k>.json`.
pub fn run_path(config: &str, seed: u64) -> std::path::PathBuf {
    std::path::Path::new(config)
        .join(polebench_core::rundir::seed_file(seed, polebench_core::rundir::RunFile::Record))
}

/// The runs of `mode`, in a fixed order: configurations in table order, seeds ascending,
/// duplicates removed. Shards slice this order.
pub fn plan(family: Family, mode: Mode) -> Vec<Job> {
    let mut jobs = Vec::new();
    let mut add = |configs: Vec<ConfigSpec>, seeds: std::ops::Range<u64>| {
        for c in configs {
            for seed in seeds.clone() {
                let job = Job { config: c.clone(), seed };
                if !jobs.contains(&job) {
                    jobs.push(job);
                }
            }
        }
    };
    let search = matches!(mode, Mode::Search | Mode::All);
    let seeds = matches!(mode, Mode::Seeds | Mode::Ablations | Mode::Aa | Mode::All);
    if search {
        add(search_configs(family), SEARCH_SEEDS);
    }
    if seeds {
        // ablations and A/A are compared against the seed study's baseline runs, so they need them
        add(vec![baseline(family)], STUDY_SEEDS);
    }
    if matches!(mode, Mode::Seeds | Mode::All) {
        add(variant_configs(family), STUDY_SEEDS);
    }
    if matches!(mode, Mode::Ablations | Mode::All) {
        add(ablation_configs(family), STUDY_SEEDS);
    }
    if matches!(mode, Mode::Aa | Mode::All) {
        add(vec![baseline(family)], AA_SEEDS);
    }
    jobs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_sizes_and_disjoint_seeds() {
        let d = Family::Discrete;
        assert_eq!(plan(d, Mode::Search).len(), 32);
        assert_eq!(plan(d, Mode::Seeds).len(), 16);
        assert_eq!(plan(d, Mode::Ablations).len(), 16 + 80);
        assert_eq!(plan(d, Mode::Aa).len(), 32);
        assert_eq!(plan(d, Mode::All).len(), 144);
        assert_eq!(plan(Family::Continuous, Mode::All).len(), 8 + 16 + 32 + 48 + 16);
        assert_eq!(plan(Family::Continuous, Mode::Seeds).len(), 16 + 32);
        let t = &variant_configs(Family::Continuous)[0];
        assert!(t.switches.tanh_squash && t.name == "tanh_squash" && t.init_log_std == Some(-1.0));
        const { assert!(SEARCH_SEEDS.start >= AA_SEEDS.end && AA_SEEDS.start >= STUDY_SEEDS.end) };
        let names: Vec<String> = all_configs(d).into_iter().map(|c| c.name).collect();
        let mut dedup = names.clone();
        dedup.sort();
        dedup.dedup();
        assert_eq!(names.len(), dedup.len());
        // each ablation differs from the baseline in exactly its one switch
        for c in ablation_configs(d) {
            let (a, b) = (c.switches.ablations, baseline(d).switches.ablations);
            let diffs = [
                a.no_gae != b.no_gae,
                a.no_adv_norm != b.no_adv_norm,
                a.no_clip != b.no_clip,
                a.no_multi_epoch != b.no_multi_epoch,
                a.no_bootstrap != b.no_bootstrap,
            ];
            assert_eq!(diffs.iter().filter(|&&x| x).count(), 1, "{}", c.name);
            let b = baseline(d);
            assert_eq!((c.lr, c.epochs, c.minibatches), (b.lr, b.epochs, b.minibatches));
        }
    }
}
