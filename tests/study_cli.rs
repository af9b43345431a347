//! `polebench study` as a user runs it, with the hidden synthetic trainer: three shard processes
//! running at once, merged, give the same summary bytes as one process; usage errors exit 2;
//! without PPO the command refuses to pretend.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_polebench"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-study-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn study(out: &Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.args([
        "study",
        "--synthetic-trainer-not-ppo",
        "--ignore-load",
        "--mode",
        "ablations",
        "--jobs",
        "2",
        "--out",
    ])
    .arg(out)
    .args(extra);
    c
}

#[test]
fn shard_processes_merged_equal_one_process() {
    let base = tmp("shards");
    let one = base.join("one");
    let st = study(&one, &[]).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(stdout.contains("SYNTHETIC TRAINER — NOT PPO"));

    let shards: Vec<PathBuf> = (0..3).map(|i| base.join(format!("s{i}"))).collect();
    let children: Vec<_> = shards
        .iter()
        .enumerate()
        .map(|(i, d)| study(d, &["--shard", &format!("{i}/3")]).spawn().unwrap())
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    let merged = base.join("merged");
    let mut m = bin();
    m.args(["study", "merge"]).args(&shards).arg("--out").arg(&merged);
    let st = m.output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    for f in ["summary.json", "summary.md"] {
        let a = std::fs::read(one.join("discrete").join(f)).unwrap();
        let b = std::fs::read(merged.join("discrete").join(f)).unwrap();
        assert!(a == b, "{f} differs between one process and merged shards");
    }
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn refusals_and_usage_errors() {
    let base = tmp("errors");
    // bad shard: exit 2, one line
    let st = study(&base, &["--shard", "3/3"]).output().unwrap();
    assert_eq!(st.status.code(), Some(2));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.starts_with("error: ") && err.contains("--shard") && err.lines().count() == 1, "{err}");
    // a load above the limit refuses, naming the load; the load is read from a file the test
    // writes, so the refusal is tested on an idle machine too (where /proc/loadavg says 0.00)
    let loadavg = std::env::temp_dir().join(format!("polebench-study-cli-loadavg-{}", std::process::id()));
    for (load, refused) in [("3.25 2.00 1.00 3/512 999\n", true), ("0.00 0.00 0.00 1/512 999\n", false)] {
        std::fs::write(&loadavg, load).unwrap();
        let st = bin()
            .args(["study", "--synthetic-trainer-not-ppo", "--mode", "seeds", "--max-load", "1.5", "--out"])
            .arg(&base)
            .env("POLEBENCH_LOADAVG_FILE", &loadavg)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        if refused {
            assert_eq!(st.status.code(), Some(2), "{err}");
            assert!(
                err.contains("load average 3.25 is above the limit 1.50") && err.contains("busiest process"),
                "{err}"
            );
            assert!(!base.exists(), "a refused study must not create its output directory");
        } else {
            assert!(st.status.success(), "load 0.00 under --max-load 1.5 must start: {err}");
            assert!(base.join("discrete").join("summary.json").exists());
        }
    }
    std::fs::remove_file(&loadavg).unwrap();
    std::fs::remove_dir_all(&base).unwrap();
    // an output directory that cannot exist
    std::fs::create_dir_all(&base).unwrap();
    std::fs::write(base.join("file"), "x").unwrap();
    let st = study(&base.join("file"), &[]).output().unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("not writable"));
    std::fs::remove_dir_all(&base).unwrap();
}

/// Without `--jobs` a study trains on as many threads as there are cores (as `reproduce`).
#[test]
fn jobs_default_to_the_cores() {
    let out = tmp("jobs-default");
    let st = bin()
        .args(["study", "--synthetic-trainer-not-ppo", "--ignore-load", "--mode", "ablations", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let cores = std::thread::available_parallelism().unwrap().get();
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(stdout.contains(&format!(" to train on {cores} thread(s)")), "{stdout}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// Issue 15: `study merge` left a killed writer's temporaries in the target for ever (a study
/// on the same directory removed them; a merge did not).
#[test]
fn merge_removes_stale_temporaries_in_the_target() {
    let base = tmp("merge-stale");
    let shard = base.join("shard");
    let st = bin()
        .args(["study", "--synthetic-trainer-not-ppo", "--ignore-load", "--mode", "seeds", "--out"])
        .arg(&shard)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let target = base.join("merged");
    let cfg = target.join("discrete/baseline");
    std::fs::create_dir_all(&cfg).unwrap();
    let stale = cfg.join(".seed3.safetensors.4000000.AbCdEf.tmp"); // a PID above Linux's pid_max
    let old = std::time::SystemTime::now() - std::time::Duration::from_secs(600);
    std::fs::File::create(&stale).unwrap().set_modified(old).unwrap();
    let st = bin().args(["study", "merge"]).arg(&shard).arg("--out").arg(&target).output().unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(st.status.success(), "{err}");
    assert!(!stale.exists(), "the stale temporary is still there");
    assert!(err.contains("removed") && err.contains(".seed3.safetensors.4000000.AbCdEf.tmp"), "{err}");
    std::fs::remove_dir_all(&base).unwrap();
}
