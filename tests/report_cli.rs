//! `polebench report` from the command line: default output path, atomic write, and usage
//! errors for a run directory that is not a directory.

use std::process::Command;

fn report(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_polebench")).arg("report").args(args).output().unwrap()
}

#[test]
fn writes_runs_report_html_by_default_and_says_what_is_missing() {
    let dir = std::env::temp_dir().join(format!("polebench-report-cli-{}", std::process::id()));
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    // A file that is not the LQR baseline's layout is a note saying what to run, not a blank.
    std::fs::write(runs.join("lqr_baseline.json"), r#"{"K": [-0.910126, -2.132488, -30.594563, -7.841506]}"#)
        .unwrap();
    let o = report(&["--runs", runs.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(runs.join("report.html")).unwrap();
    assert!(
        !page.contains("-30.59456")
            && page.contains("could not read")
            && page.contains("polebench lqr --runs")
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("10 sections with no data yet"));
    // The real file is read.
    let lqr =
        Command::new(env!("CARGO_BIN_EXE_polebench")).args(["lqr", "--runs"]).arg(&runs).output().unwrap();
    assert!(lqr.status.success(), "{}", String::from_utf8_lossy(&lqr.stderr));
    let o = report(&["--runs", runs.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(runs.join("report.html")).unwrap();
    assert!(page.contains("-30.59456"));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("9 sections with no data yet"), "{stdout}");
    // Nothing but the report and the input is left in the directory (no temp files).
    let mut names: Vec<_> = std::fs::read_dir(&runs).unwrap().map(|e| e.unwrap().file_name()).collect();
    names.sort();
    assert_eq!(names, ["lqr_baseline.json", "report.html"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_file_given_as_the_run_directory_is_a_usage_error() {
    let f = std::env::temp_dir().join(format!("polebench-report-cli-file-{}", std::process::id()));
    std::fs::write(&f, "x").unwrap();
    let o = report(&["--runs", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).starts_with("error: --runs"));
    std::fs::remove_file(&f).unwrap();
}
