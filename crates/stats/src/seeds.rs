//! How many seeds a claim needs. The question a reader of an ablation table should ask: had
//! the study run n seeds instead of all of them, how often would it have told the same story?
//! For each n, [`seed_count`] draws n runs without replacement from the baseline and from each
//! ablation, many times, and estimates
//!
//! * the probability that the ablations' **ranking by median** is the full-sample ranking:
//!   every pair of ablations in the same strict order as with all runs (a tie where the full
//!   samples differ breaks the ranking, and so does an order where they tie), and the same
//!   with ties allowed: no pair in the opposite strict order (a tie on either side breaks
//!   nothing), and
//! * per ablation, the probability that the **sign of its effect** (median of the ablation
//!   against median of the baseline) is the opposite of the full-sample sign, and the
//!   probability that the subsample medians tie.
//!
//! Medians are the censoring-aware [`CensoredSample::median`]; a censored median compares at its
//! bound and above an exact median of the same value. The "full-sample" reference uses all the
//! runs passed (e.g. the 32 baseline runs of seeds 0–31 and the 16 of each ablation).
//!
//! Draws are from `rng::stream(seed, Stream::Stats(k + i))` for the i-th size, so adding a
//! size leaves the others' estimates unchanged; the caller reserves k .. k + sizes.len().
//! Each estimate is a proportion of `draws`, with binomial standard error √(p(1−p)/draws).

use super::bounded::{BoundKind, Bounded};
use super::censor::CensoredSample;
use super::km::Observation;
use polebench_core::rng::{stream, Stream};
use polebench_core::{Error, Result};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::cmp::Ordering;

/// The seed counts of issue 14's table.
pub const SEED_COUNTS: [usize; 5] = [4, 6, 8, 12, 16];
/// Subsamples per seed count in the study (binomial standard error ≤ 0.005).
pub const SEED_COUNT_DRAWS: usize = 10_000;

/// One subsample size of [`seed_count`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeedCountRow {
    /// Runs drawn from each group.
    pub n: usize,
    pub draws: usize,
    /// P(the ablation ranking by median equals the full-sample ranking).
    pub ranking_kept: f64,
    /// P(no pair of ablations in the opposite strict order to the full samples'): ties allowed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranking_kept_ties: Option<f64>,
    /// Per ablation: P(the effect's sign is the opposite of the full-sample sign).
    pub sign_flipped: Vec<f64>,
    /// Per ablation: P(the subsample medians of ablation and baseline tie).
    pub sign_tied: Vec<f64>,
}

/// The result of [`seed_count`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SeedCount {
    /// Per ablation, the full-sample effect sign: 1 slower than the baseline, −1 faster, 0 tie.
    pub full_sign: Vec<i8>,
    pub rows: Vec<SeedCountRow>,
}

/// Order of two medians: by value, a lower bound above an exact figure of the same value.
pub fn order(a: &Bounded, b: &Bounded) -> Ordering {
    let rank = |k: BoundKind| match k {
        BoundKind::Less | BoundKind::AtMost => 0,
        BoundKind::Exact => 1,
        BoundKind::AtLeast => 2,
        BoundKind::Greater | BoundKind::Undetermined => 3,
    };
    a.value.total_cmp(&b.value).then(rank(a.kind).cmp(&rank(b.kind)))
}

fn sign(o: Ordering) -> i8 {
    o as i8
}

/// Every pair of ablations in the same order under `sub` as under `full`.
fn same_ranking(sub: &[Bounded], full: &[Bounded]) -> bool {
    (0..full.len()).all(|i| (i + 1..full.len()).all(|j| order(&sub[i], &sub[j]) == order(&full[i], &full[j])))
}

/// No pair of ablations in the opposite strict order under `sub` to that under `full`.
fn no_pair_reversed(sub: &[Bounded], full: &[Bounded]) -> bool {
    (0..full.len()).all(|i| {
        (i + 1..full.len()).all(|j| {
            let (s, f) = (order(&sub[i], &sub[j]), order(&full[i], &full[j]));
            s == Ordering::Equal || f == Ordering::Equal || s == f
        })
    })
}

/// n of `obs` drawn without replacement (a partial Fisher–Yates shuffle of `perm`, carried
/// over between draws).
fn subsample(obs: &[Observation], n: usize, perm: &mut [usize], rng: &mut ChaCha8Rng) -> CensoredSample {
    for i in 0..n {
        let j = rng.random_range(i..perm.len());
        perm.swap(i, j);
    }
    CensoredSample::from_observations(perm[..n].iter().map(|&i| obs[i]).collect())
}

/// The estimates of the module text for each n in `sizes` (e.g. 4, 6, 8, 12, 16), from
/// `draws` subsamples each. Errors if a size is 0 or exceeds a group's runs.
pub fn seed_count(
    baseline: &CensoredSample,
    ablations: &[CensoredSample],
    sizes: &[usize],
    draws: usize,
    seed: u64,
    k: u32,
) -> Result<SeedCount> {
    let smallest = ablations.iter().chain([baseline]).map(CensoredSample::len).min().unwrap_or(0);
    if let Some(&bad) = sizes.iter().find(|&&n| n == 0 || n > smallest) {
        return Err(Error::invalid(
            "seed-count sizes",
            format!("{bad} runs cannot be drawn without replacement from groups of {smallest}"),
        ));
    }
    let full: Vec<Bounded> = ablations.iter().map(CensoredSample::median).collect();
    let full_base = baseline.median();
    let full_sign: Vec<i8> = full.iter().map(|m| sign(order(m, &full_base))).collect();
    let rows = sizes
        .iter()
        .enumerate()
        .map(|(i, &n)| {
            let mut rng = stream(seed, Stream::Stats(k.wrapping_add(i as u32)));
            let mut perms: Vec<Vec<usize>> =
                [baseline].into_iter().chain(ablations).map(|g| (0..g.len()).collect()).collect();
            let (mut kept, mut kept_ties, mut flipped, mut tied) =
                (0usize, 0usize, vec![0usize; full.len()], vec![0usize; full.len()]);
            for _ in 0..draws {
                let base = subsample(baseline.observations(), n, &mut perms[0], &mut rng).median();
                let sub: Vec<Bounded> = ablations
                    .iter()
                    .zip(&mut perms[1..])
                    .map(|(g, perm)| subsample(g.observations(), n, perm, &mut rng).median())
                    .collect();
                kept += same_ranking(&sub, &full) as usize;
                kept_ties += no_pair_reversed(&sub, &full) as usize;
                for (j, m) in sub.iter().enumerate() {
                    let s = sign(order(m, &base));
                    flipped[j] += (s != 0 && s != full_sign[j]) as usize;
                    tied[j] += (s == 0) as usize;
                }
            }
            let share = |c: usize| c as f64 / draws as f64;
            SeedCountRow {
                n,
                draws,
                ranking_kept: share(kept),
                ranking_kept_ties: Some(share(kept_ties)),
                sign_flipped: flipped.into_iter().map(share).collect(),
                sign_tied: tied.into_iter().map(share).collect(),
            }
        })
        .collect();
    Ok(SeedCount { full_sign, rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn group(values: impl IntoIterator<Item = u64>) -> CensoredSample {
        CensoredSample::from_runs(values.into_iter().map(|v| (Some(v), 149_504)))
    }

    #[test]
    fn well_separated_groups_never_change_their_story() {
        let base = group((0..32).map(|i| 10_000 + i));
        let abl = [group((0..16).map(|i| 40_000 + i)), group((0..16).map(|i| 80_000 + i))];
        let r = seed_count(&base, &abl, &[4, 8, 16], 500, 1, 0).unwrap();
        assert_eq!(r.full_sign, vec![1, 1]);
        for row in &r.rows {
            assert_eq!(row.ranking_kept, 1.0);
            assert_eq!(row.sign_flipped, vec![0.0, 0.0]);
        }
    }

    /// Exact answer by enumeration: with n = 2 of 5 baseline runs and 2 of 4 runs of each of
    /// two ablations, all 10·6·6 = 360 subsample combinations are equally likely. The plain
    /// f64 median (no censoring here) serves as the independent statistic. The ablations' medians
    /// can tie ((25 + 31)/2 = (12 + 44)/2), so the ranking with ties allowed differs from the
    /// strict one.
    #[test]
    fn monte_carlo_matches_exhaustive_enumeration() {
        let (b, a1, a2) = ([10u64, 20, 30, 40, 50], [25u64, 31, 33, 60], [12u64, 36, 44, 80]);
        let pairs = |v: &[u64]| -> Vec<f64> {
            let mut out = Vec::new();
            for i in 0..v.len() {
                for j in i + 1..v.len() {
                    out.push((v[i] + v[j]) as f64 / 2.0);
                }
            }
            out
        };
        let med = |v: &[u64]| crate::median(&v.iter().map(|&x| x as f64).collect::<Vec<_>>());
        let (fb, f1, f2) = (med(&b), med(&a1), med(&a2));
        let (mut kept, mut kept_ties, mut flip1, mut tie2, mut all) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for mb in pairs(&b) {
            for m1 in pairs(&a1) {
                for m2 in pairs(&a2) {
                    all += 1.0;
                    kept += ((m1 < m2) == (f1 < f2) && m1 != m2) as u8 as f64;
                    kept_ties += ((m1 < m2) == (f1 < f2) || m1 == m2) as u8 as f64;
                    flip1 += ((m1 - mb).signum() == -(f1 - fb).signum() && m1 != mb) as u8 as f64;
                    tie2 += (m2 == mb) as u8 as f64;
                }
            }
        }
        let draws = 40_000;
        let r = seed_count(&group(b), &[group(a1), group(a2)], &[2], draws, 7, 3).unwrap();
        let row = &r.rows[0];
        for (mc, exact) in [
            (row.ranking_kept, kept / all),
            (row.ranking_kept_ties.unwrap(), kept_ties / all),
            (row.sign_flipped[0], flip1 / all),
            (row.sign_tied[1], tie2 / all),
        ] {
            let se = (exact * (1.0 - exact) / draws as f64).sqrt();
            assert!((mc - exact).abs() < 4.0 * se, "mc {mc} exact {exact} se {se}");
        }
        assert!(row.ranking_kept > 0.2 && row.ranking_kept < 0.9, "a case that tests something");
        assert!(kept_ties > kept, "ties occur");
        // deterministic for a seed, different for another
        assert_eq!(r, seed_count(&group(b), &[group(a1), group(a2)], &[2], draws, 7, 3).unwrap());
        assert_ne!(r, seed_count(&group(b), &[group(a1), group(a2)], &[2], draws, 8, 3).unwrap());
    }

    #[test]
    fn bad_sizes_are_refused() {
        let base = group(0..8);
        let e = seed_count(&base, &[group(0..4)], &[4, 6], 10, 0, 0).unwrap_err();
        assert!(e.to_string().contains("6 runs"), "{e}");
        assert!(seed_count(&base, &[], &[0], 10, 0, 0).is_err());
    }
}
