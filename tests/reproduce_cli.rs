//! `polebench reproduce` from the command line, with the study's synthetic stand-in trainer so
//! no PPO is trained: every stage runs or says why it is skipped, in order, the report path is
//! the last line, a second run resumes (the study trains nothing new) and bad flags are usage
//! errors.

use std::process::{Command, Output};

fn reproduce(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_polebench")).arg("reproduce").args(args).output().unwrap()
}

#[test]
fn stages_run_in_order_end_with_the_report_and_resume() {
    let dir = std::env::temp_dir().join(format!("polebench-reproduce-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let runs = dir.join("quick");
    let args = ["--quick", "--runs", runs.to_str().unwrap(), "--ignore-load", "--synthetic-trainer-not-ppo"];
    let o = reproduce(&args);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    let stages = [
        "verify",
        "lqr",
        "discrete study",
        "compare",
        "continuous study",
        "demo renders",
        "leaderboard",
        "report",
    ];
    let mut at = 0;
    for (i, s) in stages.iter().enumerate() {
        let tag = format!("[{}/8] {s}:", i + 1);
        let pos = out.find(&tag).unwrap_or_else(|| panic!("no line for {s} in\n{out}"));
        assert!(pos >= at, "{s} out of order in\n{out}");
        at = pos;
    }
    assert!(out.contains("[4/8] compare: skipped, needs trained checkpoints"), "{out}");
    assert!(!out.contains("[5/8] continuous study: skipped"), "{out}");
    // No checkpoints from the stand-in trainer: the LQR demo is drawn and the PPO pair says why not.
    assert!(out.contains("PPO demos skipped"), "{out}");
    assert!(runs.join("demo/lqr.svg").exists());
    let last = out.lines().last().unwrap();
    assert!(last.ends_with(&format!("report: {}", runs.join("report.html").display())), "{last}");
    for f in
        ["checks.json", "lqr_baseline.json", "study/discrete/summary.json", "leaderboard.json", "report.html"]
    {
        assert!(runs.join(f).exists(), "{f} missing");
    }
    let page = std::fs::read_to_string(runs.join("report.html")).unwrap();
    assert!(page.contains("data-figure=\"seeds-dots\"") && page.contains("data-figure=\"demo-lqr\""));
    // The leaderboard stage ran on LQR alone (no checkpoints, no zoo in a stand-in run) and said so.
    assert!(page.contains("data-figure=\"leaderboard\"") && page.contains("zoo rows left out"), "{out}");

    // Resume: the study finds all 16 seed-study runs done and trains none.
    let o = reproduce(&args);
    assert!(o.status.success());
    let log = std::fs::read_to_string(runs.join("logs/discrete_study.log")).unwrap();
    assert!(log.contains("16 already done, 0 to train"), "{log}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_flags_are_usage_errors() {
    let f = std::env::temp_dir().join(format!("polebench-reproduce-file-{}", std::process::id()));
    std::fs::write(&f, "x").unwrap();
    for (args, msg) in
        [(vec!["--jobs", "0"], "--jobs"), (vec!["--runs", f.to_str().unwrap()], "not a directory")]
    {
        let o = reproduce(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.starts_with("error: ") && err.contains(msg) && err.lines().count() == 1, "{err}");
    }
    std::fs::remove_file(&f).unwrap();
}
