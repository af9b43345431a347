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
    assert!(String::from_utf8_lossy(&o.stdout).contains("13 sections with no data yet"));
    // The real file is read.
    let lqr =
        Command::new(env!("CARGO_BIN_EXE_polebench")).args(["lqr", "--runs"]).arg(&runs).output().unwrap();
    assert!(lqr.status.success(), "{}", String::from_utf8_lossy(&lqr.stderr));
    let o = report(&["--runs", runs.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(runs.join("report.html")).unwrap();
    assert!(page.contains("-30.59456"));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("12 sections with no data yet"), "{stdout}");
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
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: --runs") && err.contains("not a directory"), "{err}");
    std::fs::remove_file(&f).unwrap();
}

/// Issue 15: `report --runs /typo` created the directory and wrote an empty report, exit 0.
#[test]
fn a_run_directory_that_does_not_exist_is_a_usage_error_and_is_not_created() {
    let typo = std::env::temp_dir().join(format!("polebench-report-cli-typo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&typo);
    let o = report(&["--runs", typo.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: --runs") && err.contains("no such directory") && err.lines().count() == 1,
        "{err}"
    );
    assert!(!typo.exists(), "the typo directory was created");
}

/// Issue 15: the report copied `demo/*.svg` in as-is, so a script, a handler or an external
/// link in a demo file ended up in a page docs/report.md calls script-free and offline, and the
/// SVG's title went into the caption unescaped. A real `render` output still shows whole.
#[test]
fn demo_files_are_cleaned_before_they_are_inlined() {
    let dir = std::env::temp_dir().join(format!("polebench-report-cli-demo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let demo = dir.join("runs/demo");
    std::fs::create_dir_all(&demo).unwrap();
    let r = Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["render", "--controller", "lqr", "-o"])
        .arg(demo.join("lqr.svg"))
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let hostile = r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" onload="alert(1)"><title>&lt;img src=x onerror=alert(2)&gt; falls</title><script>alert(3)</script><a href="https://evil.test/"><rect width="5" height="5"/></a><image xlink:href="https://evil.test/i.png"/><rect fill="url(https://evil.test/p)"/></svg>"#;
    std::fs::write(demo.join("seed9.svg"), hostile).unwrap();
    let o = report(&["--runs", dir.join("runs").to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(dir.join("runs/report.html")).unwrap();
    for bad in ["<script", "onload=\"", "alert(1)", "evil.test", "<img", "<image", "href=\"http"] {
        assert!(!page.contains(bad), "{bad} reached the report");
    }
    assert!(page.contains("&lt;img src=x onerror=alert(2)&gt; falls"), "the title is shown as text");
    assert!(page.contains("removed from the file, not shown: onload=, &lt;script&gt;"));
    // The real drawing is inlined with its animation.
    let lqr = page.split("data-figure=\"demo-lqr\"").nth(1).expect("the LQR demo is shown");
    assert!(lqr.split("</figure>").next().unwrap().contains("<animateTransform"));
    std::fs::remove_dir_all(&dir).unwrap();
}
