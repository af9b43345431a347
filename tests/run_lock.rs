//! The run directory's lock (issue 32): two writers on one run directory never mix their files,
//! and a second `train` into a directory never overwrites the first's run. The first writer is
//! held between the two files of its pair by the one test hook,
//! `POLEBENCH_TEST_PAUSE_BETWEEN_WRITES_MS`, where a writer without the lock would interleave.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const PAUSE: &str = "POLEBENCH_TEST_PAUSE_BETWEEN_WRITES_MS";
const LOCK: &str = ".polebench.lock";

fn polebench(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_polebench"));
    c.args(args).stdin(Stdio::null()).env_remove(PAUSE).env_remove("POLEBENCH_RUN_LOCK_HELD");
    c
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-run-lock-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A freshly initialised checkpoint (seed `seed`): a policy `compare` runs in seconds.
fn checkpoint(d: &Path, name: &str, seed: u64) -> String {
    let cfg = polebench::ppo::Config { hidden: vec![8, 8], ..Default::default() };
    let bytes = polebench::ppo::checkpoint_bytes(&polebench::ppo::Policy::init(&cfg, seed)).unwrap();
    let p = d.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.display().to_string()
}

/// Wait until `done` holds, failing if `child` exits first or after two minutes.
fn wait_until(child: &mut Child, what: &str, done: impl Fn() -> bool) {
    let t0 = Instant::now();
    while !done() {
        if let Some(st) = child.try_wait().unwrap() {
            panic!("the first writer exited ({st}) before {what}");
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "no {what} within two minutes");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn text(o: &Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn compare_args<'a>(runs: &'a str, policy: &'a str, label: &'a str) -> Vec<&'a str> {
    vec!["compare", "--runs", runs, "--policy", policy, "--label", label, "--roa-points", "5"]
}

#[test]
fn a_second_writer_is_refused_while_the_first_pauses_between_its_two_files() {
    let d = tmp("pair");
    let (a, b) = (checkpoint(&d, "a.safetensors", 0), checkpoint(&d, "b.safetensors", 1));
    let runs = d.join("runs");
    let r = runs.to_str().unwrap();
    let mut first = polebench(&compare_args(r, &a, "alpha_pol"))
        .env(PAUSE, "3000")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // compare.json written, compare.md not yet: the first writer is inside its pause.
    wait_until(&mut first, "compare.json", || runs.join("compare.json").exists());
    assert!(!runs.join("compare.md").exists(), "the pause sits between the pair's two files");
    let second = polebench(&compare_args(r, &b, "beta_pol")).output().unwrap();
    let (_, err) = text(&second);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: ") && err.contains(&format!("PID {}", first.id())), "{err}");
    assert!(err.contains("compare"), "names the holder's command: {err}");
    let out = first.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", text(&out).1);
    let json = std::fs::read_to_string(runs.join("compare.json")).unwrap();
    let md = std::fs::read_to_string(runs.join("compare.md")).unwrap();
    assert!(json.contains("alpha_pol") && md.contains("alpha_pol"), "the first writer's pair");
    assert!(!json.contains("beta_pol") && !md.contains("beta_pol"), "nothing of the refused writer");
    assert!(!runs.join(LOCK).exists(), "the lock file goes with the lock");

    // Once the first is done, the second writes its whole pair: the two files move together.
    let again = polebench(&compare_args(r, &b, "beta_pol")).output().unwrap();
    assert!(again.status.success(), "{}", text(&again).1);
    let json = std::fs::read_to_string(runs.join("compare.json")).unwrap();
    let md = std::fs::read_to_string(runs.join("compare.md")).unwrap();
    assert!(json.contains("beta_pol") && md.contains("beta_pol") && !md.contains("alpha_pol"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_second_train_into_one_directory_is_refused_and_the_first_run_stands() {
    let d = tmp("train");
    let out = d.join("o");
    let o = out.to_str().unwrap();
    let base = ["train", "--seed", "0", "--budget", "8192", "--ignore-load", "--out", o];
    let mut first = polebench(&base).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    let pid = first.id().to_string();
    wait_until(&mut first, "the lock", || {
        std::fs::read_to_string(out.join(LOCK)).is_ok_and(|t| t.starts_with(&format!("{pid} ")))
    });
    let second = polebench(&[&base[..], &["--no-clip"]].concat()).output().unwrap();
    let (_, err) = text(&second);
    let finished = first.wait_with_output().unwrap();
    assert!(finished.status.success(), "{}", text(&finished).1);
    // Refused: by the lock while the first trains, or (had it finished already) as a run that
    // exists, which a sequential second run is told without --force.
    match second.status.code() {
        Some(1) => assert!(err.contains(&format!("PID {pid}")), "{err}"),
        Some(2) => assert!(err.contains("already exists"), "{err}"),
        other => panic!("the second train was not refused ({other:?}): {err}"),
    }
    assert_eq!(err.lines().count(), 1, "{err}");
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("seed0.json")).unwrap()).unwrap();
    assert_eq!(record["config"]["no_clip"], serde_json::json!(false), "the first run's record");
    // Sequentially, the same refusal: the lock changes nothing about that contract.
    let third = polebench(&[&base[..], &["--no-clip"]].concat()).output().unwrap();
    assert_eq!(third.status.code(), Some(2), "{}", text(&third).1);
    assert!(!out.join(LOCK).exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_stage_of_reproduce_writes_under_its_parents_lock_and_no_one_else_does() {
    let d = tmp("inherit");
    let runs = d.join("runs");
    let r = runs.to_str().unwrap().to_string();
    let lqr = ["lqr", "--q", "1,1,1,2", "--runs", &r, "--json"];
    // This test holds the lock, as `reproduce` does around its stages.
    let held = polebench::lock::lock(&runs, "reproduce (this test)").unwrap();
    let o = polebench(&lqr).output().unwrap();
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("PID {}", std::process::id())) && err.contains("reproduce (this test)"),
        "{err}"
    );
    // Handed down by its real parent, the lock lets the stage in.
    let o = polebench(&lqr).env("POLEBENCH_RUN_LOCK_HELD", held.inherit_value().unwrap()).output().unwrap();
    assert!(o.status.success(), "{}", text(&o).1);
    // A hint naming another process as the parent is not a lock.
    let canon = std::fs::canonicalize(&runs).unwrap();
    let o =
        polebench(&lqr).env("POLEBENCH_RUN_LOCK_HELD", format!("1:{}", canon.display())).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o).1);
    drop(held);
    // A stale lock file (its holder gone, so no flock on it) blocks no one.
    std::fs::write(runs.join(LOCK), "999999999 compare --runs gone\n").unwrap();
    let o = polebench(&lqr).output().unwrap();
    assert!(o.status.success(), "{}", text(&o).1);
    assert!(!runs.join(LOCK).exists());
    std::fs::remove_dir_all(&d).unwrap();
}
