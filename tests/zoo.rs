//! The committed zoo (`zoo/`) against gymnasium, through polebench's own episode code.
//!
//! What is compared, exactly (see `zoo/README.md`, "Evaluation protocols", and `zoo/evaluate.py`):
//!
//! - **20 fixed starts, every file.** The manifest holds 20 float64 states
//!   (`numpy.random.default_rng(13).uniform(-0.05, 0.05, (20, 4))`) and, per policy, the return
//!   gymnasium's CartPole-v1 gave from each when the state was written into
//!   `env.unwrapped.state` and the policy (onnxruntime) saw the state cast to f32. polebench runs
//!   the same file (tract) from the same 20 states on its explicit-Euler plant with the same
//!   cast: the 20 returns must be identical, episode by episode, for all 20 files — the only
//!   informative check for the two policies that are not perfect (`sb3_a2c_seed1`,
//!   `sb3_dqn_seed4`), whose returns there are 14–316.
//! - **Nominal mean, 100 episodes.** gymnasium's 100 episodes start from `reset(seed=1000 + i)`
//!   (numpy's PCG64); polebench's nominal return draws its 100 starts from its own ChaCha8
//!   stream (`basin::nominal_return`, state seed 0). The start states differ, so the means are
//!   compared only where they must agree: a policy the manifest scores 500.0 must score 500.0 in
//!   polebench too. For the two imperfect ones both means are printed and not compared.
//! - **A negative control**: on the semi-implicit plant (not CartPole-v1's), the imperfect
//!   policies' fixed-start returns must *differ* from gymnasium's, so the identity above is a
//!   property of the exact plant and not of a comparison that cannot fail.

#![cfg(feature = "onnx")]

use polebench::basin;
use polebench::cartpole::env::MAX_EPISODE_STEPS;
use polebench::cartpole::CartPole;
use polebench::cartpole::{Integrator, Params};
use polebench::compare::load::{self, ZooManifest};
use polebench::policy::PolicyFile;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

fn zoo_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("zoo")
}

fn zoo() -> (ZooManifest, Vec<(String, PolicyFile)>) {
    load::zoo(&zoo_dir()).expect("the committed zoo loads and every sha256 matches")
}

fn fixed_start_returns(m: &ZooManifest, p: &PolicyFile, integ: Integrator) -> Vec<f64> {
    let params = Params::default();
    let r = m
        .fixed_starts
        .states
        .iter()
        .map(|s| basin::episode(p, &CartPole::new(params, integ), *s, MAX_EPISODE_STEPS).ret)
        .collect();
    p.check().expect("every output finite");
    r
}

#[test]
fn every_zoo_file_gives_gymnasiums_returns_from_the_twenty_fixed_starts() {
    let (m, policies) = zoo();
    assert_eq!(m.policies.len(), 20);
    assert_eq!(m.fixed_starts.states.len(), 20);
    let mut imperfect = 0;
    for (entry, (label, p)) in m.policies.iter().zip(&policies) {
        assert_eq!(&entry.name, label);
        // The digest recorded at loading is the manifest's (written by the zoo's Python script).
        assert_eq!(p.sha256(), Some(entry.sha256.to_ascii_lowercase().as_str()), "{label}");
        let ours = fixed_start_returns(&m, p, Integrator::Explicit);
        assert_eq!(ours, entry.fixed_start_returns, "{label}: polebench (left) vs gymnasium (right)");
        if entry.fixed_start_returns.iter().any(|&r| r < 500.0) {
            imperfect += 1;
            println!("{label}: 20 fixed-start returns identical to gymnasium's: {ours:?}");
        }
    }
    assert_eq!(imperfect, 2, "sb3_a2c_seed1 and sb3_dqn_seed4 are the informative ones");
}

#[test]
fn the_identity_depends_on_the_exact_plant() {
    let (m, policies) = zoo();
    for (entry, (label, p)) in m.policies.iter().zip(&policies) {
        if entry.fixed_start_returns.iter().all(|&r| r == 500.0) {
            continue;
        }
        let other = fixed_start_returns(&m, p, Integrator::SemiImplicit);
        let differ = other.iter().zip(&entry.fixed_start_returns).filter(|(a, b)| a != b).count();
        println!("{label}: semi-implicit plant differs from gymnasium on {differ} of 20 starts");
        assert!(differ > 0, "{label}: the semi-implicit plant gave gymnasium's returns too");
    }
}

#[test]
fn polebench_scores_500_wherever_gymnasium_does() {
    let (m, policies) = zoo();
    let params = Params::default();
    let means: Vec<f64> = policies
        .par_iter()
        .map(|(_, p)| basin::nominal_return(p, &CartPole::new(params, Integrator::Explicit), 100, 0).mean)
        .collect();
    let mut perfect = 0;
    for ((entry, (label, p)), ours) in m.policies.iter().zip(&policies).zip(means) {
        p.check().unwrap();
        assert_eq!(entry.greedy_returns.len(), 100);
        if entry.greedy_mean_return == 500.0 {
            perfect += 1;
            assert_eq!(ours, 500.0, "{label}: gymnasium 500.0, polebench {ours}");
        } else {
            // Different start states (see the module doc): printed, not compared.
            println!(
                "{label}: gymnasium mean {} (its seeds), polebench mean {ours} (its seeds)",
                entry.greedy_mean_return
            );
        }
    }
    assert_eq!(perfect, 18);
}

#[test]
fn a_changed_byte_is_a_sha256_mismatch_naming_the_file_and_both_hashes() {
    let tmp = tempfile::tempdir().unwrap();
    let src = zoo_dir();
    std::fs::create_dir_all(tmp.path().join("policies")).unwrap();
    std::fs::copy(src.join("manifest.json"), tmp.path().join("manifest.json")).unwrap();
    let m = load::zoo_manifest(&src).unwrap();
    for p in &m.policies {
        std::fs::copy(src.join(&p.file), tmp.path().join(&p.file)).unwrap();
    }
    load::verify_zoo(tmp.path(), &m).unwrap();
    let victim = tmp.path().join(&m.policies[7].file);
    let mut bytes = std::fs::read(&victim).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 1;
    std::fs::write(&victim, &bytes).unwrap();
    let e = load::zoo(tmp.path()).err().expect("refused").to_string();
    assert!(e.contains(&m.policies[7].file) && e.contains(&m.policies[7].sha256), "{e}");
    assert!(e.contains(&load::sha256_hex(&bytes)) && !e.contains('\n'), "{e}");
}

/// The profile and the leaderboard step every live episode of a controller in one batch whose
/// size changes every step; their zoo figures equal the one-episode-at-a-time ones only if a
/// state's outputs do not depend on which states share its call. For every zoo file, 600 states
/// over the basin's range give the same bits in one call as in calls of 1, 7, 64 and 256.
#[test]
fn zoo_outputs_do_not_depend_on_the_batch() {
    let states: Vec<polebench::cartpole::State> = (0..600)
        .map(|i| {
            let t = i as f64;
            [2.0 * (t * 0.37).sin(), 3.0 * (t * 0.71).cos(), 0.2 * (t * 1.13).sin(), 4.0 * (t * 0.29).sin()]
        })
        .collect();
    let (_, files) = zoo();
    files.par_iter().for_each(|(label, p)| {
        let whole = p.outputs(&states).unwrap().values;
        for chunk in [1, 7, 64, 256] {
            let pieces: Vec<f32> = states.chunks(chunk).flat_map(|c| p.outputs(c).unwrap().values).collect();
            let differ = pieces.iter().zip(&whole).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
            assert_eq!(
                differ, 0,
                "{label}: batch {chunk}: {differ} outputs differ in their bits from one batch of 600"
            );
        }
    });
}
