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
        "limit",
        "discrete study",
        "compare",
        "continuous study",
        "robust study",
        "plants",
        "demo renders",
        "leaderboard",
        "report",
    ];
    let mut at = 0;
    for (i, s) in stages.iter().enumerate() {
        let tag = format!("[{}/11] {s}:", i + 1);
        let pos = out.find(&tag).unwrap_or_else(|| panic!("no line for {s} in\n{out}"));
        assert!(pos >= at, "{s} out of order in\n{out}");
        at = pos;
    }
    assert!(out.contains("[5/11] compare: skipped, needs trained checkpoints"), "{out}");
    assert!(!out.contains("[6/11] continuous study: skipped"), "{out}");
    assert!(out.contains("[7/11] robust study: skipped, needs PPO training"), "{out}");
    // No checkpoints and no search in a quick stand-in run: the report stage names the sections
    // left without data.
    assert!(out.contains("[8/11] plants: skipped, needs PPO training"), "{out}");
    let empty = "6 sections with no data (of 13): The answer, PPO search, LQR against PPO, Robustness, \
                 Further plants, Three controllers, one disturbance.";
    assert!(out.contains(empty), "{out}");
    // The limit wrote its result and witnesses through the run directory, and the report drew it.
    let limit: polebench::limit::LimitReport =
        polebench::rundir::require(&runs.join("limit.json")).expect("limit.json reads back");
    assert_eq!(limit.axes.len(), 3);
    assert!(limit.roa.is_some() && runs.join("limit/theta_dot_witness.json").exists());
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
    assert!(
        page.contains("data-figure=\"limit-roa\"") && page.contains("data-figure=\"limit-witness-x_dot\"")
    );
    // The leaderboard stage ran on LQR alone (no checkpoints, no zoo in a stand-in run) and said so.
    assert!(page.contains("data-figure=\"leaderboard\"") && page.contains("zoo rows left out"), "{out}");

    // Resume: the study finds all 16 seed-study runs done and trains none.
    let o = reproduce(&args);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("[3/11] limit: done") && out.contains("already done"), "{out}");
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

/// The children of `pid` whose command line contains `word`.
fn children_running(pid: u32, word: &str) -> Vec<u32> {
    let Ok(entries) = std::fs::read_dir("/proc") else { return Vec::new() };
    entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|p| {
            let stat = std::fs::read_to_string(format!("/proc/{p}/stat")).unwrap_or_default();
            let ppid =
                stat.rsplit_once(')').and_then(|(_, r)| r.split_whitespace().nth(1)?.parse::<u32>().ok());
            // An argument after the program's path: the path itself may contain the word (a
            // checkout under a directory named `study`).
            let cmd = std::fs::read(format!("/proc/{p}/cmdline")).unwrap_or_default();
            let mut args = cmd.split(|&b| b == 0).skip(1);
            ppid == Some(pid) && args.any(|a| a == word.as_bytes())
        })
        .collect()
}

fn listing(d: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![d.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.display().to_string(), std::fs::read(&p).unwrap_or_default()));
            }
        }
    }
    out.sort();
    out
}

/// Issue 15: SIGTERM to `reproduce` left its running stage going; it finished later and wrote
/// into the run directory after `reproduce` had exited. Now the stage is stopped with the same
/// signal and waited for, nothing half written is left, and nothing changes afterwards.
#[test]
fn sigterm_stops_the_running_stage_and_leaves_nothing_behind() {
    let dir = std::env::temp_dir().join(format!("polebench-reproduce-sig-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let runs = dir.join("quick");
    // The real trainer: its study stage runs for minutes, long enough to be caught mid-way.
    let mut child = Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["reproduce", "--quick", "--jobs", "1", "--ignore-load", "--runs"])
        .arg(&runs)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    let stage = loop {
        if let Some(&p) = children_running(child.id(), "study").first() {
            break p;
        }
        assert!(child.try_wait().unwrap().is_none(), "reproduce ended before its study stage");
        assert!(t0.elapsed().as_secs() < 600, "no study stage started");
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    std::thread::sleep(std::time::Duration::from_millis(300));
    // SAFETY: kill(2) on our own child's PID.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("interrupted by SIGTERM during stage discrete study"), "{stdout}");
    assert!(
        !std::path::Path::new(&format!("/proc/{stage}")).exists(),
        "the study stage (pid {stage}) still runs"
    );
    let after = listing(&runs);
    let temporaries: Vec<&String> = after.iter().map(|(p, _)| p).filter(|p| p.ends_with(".tmp")).collect();
    assert!(temporaries.is_empty(), "left behind: {temporaries:?}");
    std::thread::sleep(std::time::Duration::from_secs(2));
    assert!(listing(&runs) == after, "the run directory changed after reproduce exited");
    std::fs::remove_dir_all(&dir).unwrap();
}
