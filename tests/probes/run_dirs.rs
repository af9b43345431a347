//! Probes of issue 32's run-directory classes: a run directory another process holds (every
//! writer is refused, naming the holder's PID), a partial `limit` whose kept parts were computed
//! with other settings, a given state beyond the one bound of every start, an LQR design that
//! does not stabilise, an ẋ₀ search too large for the machine. Beside them, tests of what is not
//! a refusal: `report`'s warnings and error messages that name a path once.

use super::{none, probe, write, Probe};
use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

/// Hold `d/r`'s lock for the rest of this test process, as a writer in another process would:
/// the lock is on the open file, which forgetting the guard keeps open.
fn held(d: &Path) {
    std::mem::forget(polebench::lock::lock(&d.join("r"), "probe holder").unwrap());
}

/// A `limit.json` (θ₀ only) and its witness, computed once by this build.
fn theta_limit() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = Command::new(super::binary())
            .args(["limit", "--axis", "theta", "--runs"])
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        dir
    })
    .path()
}

/// `d/r` holding [`theta_limit`]'s files, its `limit.json` changed by `edit`.
fn planted_limit(d: &Path, edit: fn(&mut serde_json::Value)) {
    let src = theta_limit();
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src.join("limit.json")).unwrap()).unwrap();
    edit(&mut v);
    write(d, "r/limit.json", v.to_string().as_bytes());
    write(d, "r/limit/theta_witness.json", &std::fs::read(src.join("limit/theta_witness.json")).unwrap());
}

fn checkpoint(d: &Path) {
    let cfg = polebench::ppo::Config { hidden: vec![8, 8], ..Default::default() };
    let bytes = polebench::ppo::checkpoint_bytes(&polebench::ppo::Policy::init(&cfg, 0)).unwrap();
    write(d, "p.safetensors", &bytes);
}

pub fn probes() -> Vec<Probe> {
    const HELD: &str = "being written by PID";
    const BOUND: &str = "outside ±1000";
    let mut all = vec![
        // Every writer of a run directory, refused while another process holds it.
        probe("lqr --runs {d}/r", 1, HELD, held),
        probe("limit --axis theta --runs {d}/r", 1, HELD, held),
        probe("train --ignore-load --budget 8192 --out {d}/r", 1, HELD, held),
        probe("report --runs {d}/r", 1, HELD, held),
        probe("leaderboard --runs {d}/r", 1, HELD, held),
        probe("reproduce --quick --ignore-load --runs {d}/r", 1, HELD, held),
        probe("study --ignore-load --mode aa --budget 1024 --out {d}/r", 1, HELD, held),
        // A partial limit whose kept part was computed with other settings.
        probe("limit --axis theta_dot --runs {d}/r", 2, "theta was computed with other settings", |d| {
            planted_limit(d, |v| v["options"]["axis"]["mpc_horizon"] = 5.into())
        }),
        probe("limit --axis theta --runs {d}/r", 2, "roa was computed with other settings", |d| {
            planted_limit(d, |v| {
                v["options"]["roa"] = true.into();
                v["options"]["track"]["theta_cells"] = 17.into();
            })
        }),
        // A given state beyond the one bound.
        probe(
            "render --controller lqr --zero-init --theta-dot0 1.7976931348623157e308 -o {d}/x.svg",
            2,
            BOUND,
            none,
        ),
        probe("render --controller lqr --family continuous --theta-dot0 1e308 -o {d}/x.svg", 2, BOUND, none),
        probe("render --controller lqr --zero-init --x-dot0 -1e300 -o {d}/x.gif", 2, BOUND, none),
        probe("rollout --state 0,0,0,1e7 --actions 0", 2, BOUND, none),
        probe("act --policy {d}/p.safetensors --states {d}/s.json", 2, BOUND, |d| {
            checkpoint(d);
            write(d, "s.json", b"[[0, 0, 0, 0], [0, 0, 1e300, 0]]");
        }),
        // An LQR design that does not stabilise.
        probe(
            "lqr --q 0,0,0,0 --runs {d}/r",
            1,
            "does not stabilise the plant: closed-loop spectral radius ρ = 1.07",
            none,
        ),
        probe("lqr --q 1e-300,1e-300,1e-300,1e-300 --runs {d}/r", 1, "ρ = 1.00000000", none),
        // A huge number a user gave prints in a few characters (the one number formatter).
        probe(
            "render --controller lqr --zero-init --theta-dot0 -1e300 -o {d}/x.svg",
            2,
            "= -1.000e300 is outside",
            none,
        ),
        probe("verify lqr --perturb-force-mag=-1e300", 2, "--perturb-force-mag is -1.000e300 (need", none),
        // An ẋ₀ search beyond the documented maxima.
        probe(
            "limit --axis x_dot --x-dot-depth 400 --x-dot-states 1000000000 --runs {d}/r",
            2,
            "--x-dot-states",
            none,
        ),
    ];
    // Within the maxima, but wider than this machine's memory: refused before any work.
    let opts = polebench::limit::refute::RefuteOptions {
        max_depth: 400,
        max_states: 100_000_000,
        pole_bound: true,
        track_bound: true,
    };
    let need = polebench::limit::refute::peak_bytes(&opts);
    if polebench::guard::available_memory().is_some_and(|m| need > m / 2) {
        all.push(probe(
            "limit --axis x_dot --x-dot-depth 400 --x-dot-states 100000000 --runs {d}/r",
            2,
            "this machine has available",
            none,
        ));
    }
    all
}

fn polebench(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(super::binary()).args(args).output().unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (o.status.code().unwrap_or(-1), text(&o.stdout), text(&o.stderr))
}

#[test]
fn report_warns_on_stderr_for_each_input_it_cannot_use() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path().join("r");
    write(dir.path(), "r/compare.json", b"{not json");
    write(dir.path(), "r/limit.json", br#"{"format": "polebench-limit-0"}"#);
    let (code, _, err) = polebench(&["report", "--runs", r.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: ")).collect();
    assert!(warnings.iter().any(|w| w.contains("compare.json")), "{err}");
    assert!(warnings.iter().any(|w| w.contains("limit.json") && w.contains("polebench-limit-0")), "{err}");
    assert_eq!(warnings.iter().filter(|w| w.contains("compare.json")).count(), 1, "once per input: {err}");
}

#[test]
fn an_unreadable_result_is_named_once_in_its_error() {
    let dir = tempfile::tempdir().unwrap();
    let r = dir.path().join("r");
    let runs = r.to_str().unwrap();
    write(dir.path(), "r/leaderboard.json", b"{not json");
    let (code, _, err) = polebench(&["leaderboard", "--rewrite", "--runs", runs]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.matches("leaderboard.json").count(), 1, "{err}");
    write(dir.path(), "r/compare.json", b"{not json");
    let figures = dir.path().join("fig");
    let (code, _, err) =
        polebench(&["report", "--runs", runs, "--readme-figures", figures.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.matches("compare.json").count(), 1, "{err}");
    write(dir.path(), "r/limit.json", br#"{"format": "polebench-limit-1", "axes": 3}"#);
    let e = polebench::rundir::require::<polebench::limit::LimitReport>(&r.join("limit.json")).unwrap_err();
    assert_eq!(e.to_string().matches("limit.json").count(), 1, "{e}");
}
