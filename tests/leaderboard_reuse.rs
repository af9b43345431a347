//! The leaderboard reuses `compare`'s profile of a baseline checkpoint only when it is the same
//! measurement — the same file bytes (SHA-256), options and crate version — and measures it
//! again otherwise. Untrained policies (they fall in a few steps) keep it cheap; the LQR rows
//! are measured every time, the receding-horizon row is left out.

use polebench::compare::load;
use polebench::leaderboard::{Kind, Leaderboard, Member};
use polebench::ppo::{checkpoint_bytes, Config, Policy};
use polebench::rundir::{self, RunDir};
use std::path::Path;
use std::process::Command;

fn polebench(args: &[&str], runs: &Path) {
    let o =
        Command::new(env!("CARGO_BIN_EXE_polebench")).args(args).arg("--runs").arg(runs).output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

const COMPARE: [&str; 5] = ["compare", "--seeds", "0,1", "--roa-points", "5"];
const BOARD: [&str; 5] = ["leaderboard", "--roa-points", "5", "--mpc-horizon", "0"];

fn board(runs: &Path, extra: &[&str]) -> Leaderboard {
    polebench(&[&BOARD[..], extra].concat(), runs);
    rundir::require(&RunDir::new(runs).file(&rundir::LEADERBOARD)).unwrap()
}

fn ppo(b: &Leaderboard) -> Vec<Member> {
    b.families.iter().find(|f| f.kind == Kind::PolebenchPpo).expect("a PPO row").members.clone()
}

fn reused(b: &Leaderboard) -> Vec<bool> {
    ppo(b).iter().map(|m| m.reused.is_some()).collect()
}

/// A member's profile without its cost (a reused profile keeps the cost of where it was measured).
fn figures(m: &Member) -> polebench::profile::Profile {
    polebench::profile::Profile { cost: Default::default(), ..m.profile.clone() }
}

/// Write seed `seed`'s checkpoint (an untrained policy of `config`); returns its bytes.
fn write_seed(runs: &Path, seed: u64, config: &Config) -> Vec<u8> {
    let dir = load::baseline_dir(runs);
    std::fs::create_dir_all(&dir).unwrap();
    let bytes = checkpoint_bytes(&Policy::init(config, seed)).unwrap();
    std::fs::write(load::checkpoint_path(&dir, seed), &bytes).unwrap();
    bytes
}

#[test]
fn compares_profiles_are_reused_only_for_the_same_bytes_options_and_version() {
    let tmp = tempfile::tempdir().unwrap();
    let runs = tmp.path().join("runs");
    write_seed(&runs, 0, &Config::default());
    let before = write_seed(&runs, 1, &Config::default());
    // Nothing to reuse before `compare` ran: both measured here.
    let fresh = board(&runs, &[]);
    assert_eq!(reused(&fresh), [false, false]);
    assert!(ppo(&fresh).iter().all(|m| m.measured.is_some()));
    polebench(&COMPARE, &runs);
    let again = board(&runs, &[]);
    assert_eq!(reused(&again), [true, true]);
    assert_eq!(again.timing.reused, 2);
    // The reused profiles hold exactly the figures a fresh measurement gave, and so do the rows.
    for (a, b) in ppo(&fresh).iter().zip(&ppo(&again)) {
        assert_eq!(figures(a), figures(b), "{}", a.label);
        assert!(b.measured.is_none());
        let r = b.reused.as_ref().unwrap();
        assert!(r.file.ends_with("compare.json") && r.key.starts_with("profile.ppo["), "{r:?}");
    }
    assert_eq!(fresh.rows, again.rows);
    // Another option: measured again.
    assert_eq!(reused(&board(&runs, &["--noisy-episodes", "4"])), [false, false]);
    // Seed 1's file replaced by other bytes (another training configuration recorded in it):
    // that one is measured again, seed 0 still reused.
    let after = write_seed(&runs, 1, &Config { lr: 1e-3, budget: 12_345, ..Config::default() });
    assert_ne!(before, after);
    let changed = board(&runs, &[]);
    assert_eq!(reused(&changed), [true, false]);
    // Another crate version, other sources, or a compare.json without the digests (an older
    // build's): nothing reused.
    let path = RunDir::new(&runs).file(&rundir::COMPARE);
    let original: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut v = original.clone();
    v["crate_version"] = "0.0.0-other".into();
    std::fs::write(&path, serde_json::to_vec(&v).unwrap()).unwrap();
    assert_eq!(reused(&board(&runs, &[])), [false, false]);
    let mut v = original.clone();
    v["profile"]["source_digest"] = "0000000000000000".into();
    std::fs::write(&path, serde_json::to_vec(&v).unwrap()).unwrap();
    assert_eq!(reused(&board(&runs, &[])), [false, false]);
    let mut v = original;
    v["profile"].as_object_mut().unwrap().remove("ppo_sha256");
    std::fs::write(&path, serde_json::to_vec(&v).unwrap()).unwrap();
    assert_eq!(reused(&board(&runs, &[])), [false, false]);
}
