//! Which robust-training variants run, on which seeds, and how a searched variant's
//! hyperparameter is adopted.
//!
//! Fixed variants (no hyperparameter to choose): `default` (the study's PPO on CartPole-v1's
//! starts), and training starts with both velocities from U(−w, w) for w = 0.5, 1.0, 2.0.
//! Searched variants, each with two candidates run on seeds 100–103 only: a curriculum (step
//! 0.25 or 0.5 rad/s | m/s per raise, from 0.05 up to 2.5) and random pushes (probability 0.02
//! per step, Δθ̇ and Δẋ each from U(−a, a), a = 0.5, 1.0, 1.5 or 2.0). The adopted candidate of each
//! group, and every fixed variant, is then trained on seeds 0–15, which alone are reported.
//!
//! Adoption rule: the candidate with the largest median region-of-attraction area ratio to LQR
//! over seeds 100–103, among candidates whose nominal check solved at least 3 of the 4 seeds;
//! ties (and no candidate qualifying) go to the first listed.

use polebench_learn::ppo::robust::{Curriculum, Push, Variant};
use polebench_study::plan::{baseline, ConfigSpec, Family, Job, SEARCH_SEEDS, STUDY_SEEDS};

/// The name of the variant every other is tested against.
pub const DEFAULT: &str = "default";
/// Points per axis of the robust study's region-of-attraction map (over the comparison's extent).
pub const ROA_POINTS: u32 = 41;
/// Fewest nominally solved search seeds (of 4) for a candidate to be adoptable.
pub const ADOPT_MIN_SOLVED: usize = 3;

fn variant(name: &str, label: &str, v: Variant) -> ConfigSpec {
    let mut s = baseline(Family::Discrete);
    s.name = name.into();
    s.label = label.into();
    s.robust = Some(v);
    s
}

/// The variants with nothing to search, in table order (the default first).
pub fn fixed_variants() -> Vec<ConfigSpec> {
    let mut v = vec![variant(DEFAULT, "default starts U(−0.05, 0.05)", Variant::Default)];
    for (name, w) in [("widened_w0.5", 0.5), ("widened_w1", 1.0), ("widened_w2", 2.0)] {
        v.push(variant(name, &format!("widened velocities U(−{w:.1}, {w:.1})"), Variant::Widened { w }));
    }
    v
}

/// A searched variant: its candidates in order (the first wins ties).
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub name: String,
    pub candidates: Vec<ConfigSpec>,
}

/// The searched variants.
pub fn groups() -> Vec<Group> {
    let cur = |step: f64| Curriculum {
        start: 0.05,
        step,
        cap: 2.5,
        threshold: 475.0,
        min_episodes: 8,
        window: 100,
    };
    let push = |a: f64| Push { prob: 0.02, theta_dot: a, x_dot: a };
    vec![
        Group {
            name: "curriculum".into(),
            candidates: [0.25, 0.5]
                .iter()
                .map(|&s| {
                    variant(
                        &format!("curriculum_step{s}"),
                        &format!("curriculum 0.05 → 2.5, step {s}"),
                        Variant::Curriculum(cur(s)),
                    )
                })
                .collect(),
        },
        Group {
            name: "push".into(),
            candidates: [0.5, 1.0, 1.5, 2.0]
                .iter()
                .map(|&a| {
                    variant(
                        &format!("push_a{a}"),
                        &format!("pushes p 0.02, |Δθ̇|, |Δẋ| ≤ {a:.1}"),
                        Variant::Push(push(a)),
                    )
                })
                .collect(),
        },
    ]
}

fn jobs(specs: &[ConfigSpec], seeds: std::ops::Range<u64>) -> Vec<Job> {
    specs.iter().flat_map(|c| seeds.clone().map(move |seed| Job { config: c.clone(), seed })).collect()
}

/// Every search run: each group's candidates on seeds 100–103.
pub fn search_jobs() -> Vec<Job> {
    let specs: Vec<ConfigSpec> = groups().into_iter().flat_map(|g| g.candidates).collect();
    jobs(&specs, SEARCH_SEEDS)
}

/// The reported runs: fixed variants, then the adopted candidates, on seeds 0–15.
pub fn study_jobs(adopted: &[ConfigSpec]) -> Vec<Job> {
    let mut specs = fixed_variants();
    specs.extend(adopted.iter().cloned());
    jobs(&specs, STUDY_SEEDS)
}

/// A candidate's search figures.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CandidateScore {
    pub config: String,
    pub label: String,
    pub seeds: usize,
    /// Seeds whose nominal check reached the threshold.
    pub nominal_solved: usize,
    /// Median over the search seeds of the ROA area ratio to LQR.
    #[serde(with = "polebench_core::io::float")]
    pub roa_ratio_median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub theta_dot_median: f64,
    #[serde(with = "polebench_core::io::float")]
    pub x_dot_median: f64,
    pub adopted: bool,
}

/// Index of the adopted candidate by the module's rule.
pub fn adopt(scores: &[CandidateScore]) -> usize {
    let mut best: Option<usize> = None;
    for (i, s) in scores.iter().enumerate() {
        if s.nominal_solved < ADOPT_MIN_SOLVED {
            continue;
        }
        if best.is_none_or(|b| s.roa_ratio_median > scores[b].roa_ratio_median) {
            best = Some(i);
        }
    }
    best.unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_is_disjoint_named_once_and_adoption_follows_the_rule() {
        assert_eq!(search_jobs().len(), 24);
        let adopted: Vec<ConfigSpec> = groups().iter().map(|g| g.candidates[1].clone()).collect();
        let s = study_jobs(&adopted);
        assert_eq!(s.len(), 6 * 16);
        assert!(s.iter().all(|j| STUDY_SEEDS.contains(&j.seed)));
        assert!(search_jobs().iter().all(|j| SEARCH_SEEDS.contains(&j.seed)));
        let mut names: Vec<String> = fixed_variants().into_iter().map(|c| c.name).collect();
        names.extend(groups().into_iter().flat_map(|g| g.candidates).map(|c| c.name));
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n);
        // every variant is the study's baseline PPO but for its robust section
        for c in fixed_variants().into_iter().chain(groups().into_iter().flat_map(|g| g.candidates)) {
            let mut b = baseline(Family::Discrete);
            b.name = c.name.clone();
            b.label = c.label.clone();
            b.robust = c.robust.clone();
            assert_eq!(b, c);
        }
        let sc = |solved, r| CandidateScore {
            config: String::new(),
            label: String::new(),
            seeds: 4,
            nominal_solved: solved,
            roa_ratio_median: r,
            theta_dot_median: 0.0,
            x_dot_median: 0.0,
            adopted: false,
        };
        assert_eq!(adopt(&[sc(4, 0.5), sc(4, 0.7)]), 1);
        assert_eq!(adopt(&[sc(4, 0.5), sc(2, 0.9)]), 0, "too few solved");
        assert_eq!(adopt(&[sc(4, 0.5), sc(3, 0.5)]), 0, "tie to the first");
        assert_eq!(adopt(&[sc(1, 0.5), sc(0, 0.9)]), 0, "none qualifies");
    }
}
