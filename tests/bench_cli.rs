//! `bench scaling --quick` (the table's shape, never its timings), `bench env`'s reference
//! line when no gymnasium can be run, and the shape of `bench loss-kernels`' on/off pairs.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_polebench"))
}

/// The Markdown tables in `md`, each as its rows of cells (header and separator dropped).
fn tables(md: &str) -> Vec<Vec<Vec<String>>> {
    let mut out: Vec<Vec<Vec<String>>> = Vec::new();
    let mut cur: Vec<Vec<String>> = Vec::new();
    for line in md.lines().chain([""]) {
        if line.starts_with('|') {
            cur.push(line.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect());
        } else if !cur.is_empty() {
            out.push(cur.drain(2..).collect());
            cur.clear();
        }
    }
    out
}

#[test]
fn scaling_quick_prints_and_writes_every_row() {
    let dir = std::env::temp_dir().join(format!("polebench-bench-scaling-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let file = dir.join("scaling.md");
    let st = bin().args(["bench", "scaling", "--quick", "--out"]).arg(&file).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let stdout = String::from_utf8_lossy(&st.stdout).to_string();
    assert_eq!(std::fs::read_to_string(&file).unwrap(), stdout, "the file is what was printed");
    // Machine, load and date are in the table's heading paragraph.
    let cpu = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("model name"))
            .map(|l| l.split(':').nth(1).unwrap().trim().to_string())
    });
    if let Some(cpu) = cpu {
        assert!(stdout.contains(&cpu), "{stdout}");
    }
    // The time it ran, as ISO 8601 in coordinated universal time (`YYYY-MM-DDTHH:MMZ`).
    let stamped = stdout.split([' ', ';']).any(|w| {
        let b = w.as_bytes();
        b.len() == 17 && b[4] == b'-' && b[7] == b'-' && b[10] == b'T' && b[13] == b':' && b[16] == b'Z'
    });
    assert!(stdout.contains("load average") && stamped && stdout.contains("--quick"), "{stdout}");
    let t = tables(&stdout);
    let shape: Vec<(usize, usize)> = t.iter().map(|rows| (rows.len(), rows[0].len())).collect();
    // runs: 4 budgets + 3 widths; study: --jobs 1 and 2; compare: 3 grids + 1 more checkpoint
    // count; environments: 1, 8, 256.
    assert_eq!(shape, [(7, 5), (2, 5), (4, 4), (3, 2)], "{stdout}");
    for (rows, want) in [(&t[0][4..], ["hidden 32×2", "hidden 64×2", "hidden 128×2"].as_slice())] {
        for (r, w) in rows.iter().zip(want) {
            assert!(r[0].ends_with(w), "{r:?}");
        }
    }
    assert!(t[1][0][0].ends_with("--jobs 1") && t[1][1][0].ends_with("--jobs 2"), "{:?}", t[1]);
    assert!(t[2][3][0].contains("16 checkpoints"), "{:?}", t[2]);
    let envs: Vec<&str> = t[3].iter().map(|r| r[0].as_str()).collect();
    assert_eq!(envs, ["1", "8", "256"]);
    // Every timing cell is a positive number.
    for rows in &t {
        for r in rows {
            let x: f64 = r[1].trim_end_matches('×').parse().unwrap_or_else(|_| panic!("{r:?}"));
            assert!(x > 0.0, "{r:?}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
    // A directory is not a file name: a usage error, nothing measured.
    let st = bin().args(["bench", "scaling", "--quick", "--out"]).arg(std::env::temp_dir()).output().unwrap();
    assert_eq!(st.status.code(), Some(2));
}

#[test]
fn env_reference_says_where_it_is_from_when_gymnasium_cannot_run() {
    let st = bin()
        .args(["bench", "env", "--seconds", "0.05"])
        .env("PATH", "")
        .env("POLEBENCH_PYTHON", "/nonexistent/python-for-polebench")
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let out = String::from_utf8_lossy(&st.stdout);
    let line = out.lines().find(|l| l.trim_start().starts_with("reference:")).expect("a reference line");
    assert!(line.contains("gymnasium 1.4") && line.contains("not on this machine now"), "{line}");
    assert!(line.contains("/nonexistent/python-for-polebench: cannot run"), "{line}");
    assert!(out.contains("at 150000 steps/s"), "{out}");
}

#[test]
fn loss_kernels_times_each_side_once_per_pair_and_prints_the_load() {
    let st = bin()
        .args(["bench", "loss-kernels", "--pairs", "2", "--family", "continuous", "--ignore-load", "--json"])
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    let figures = v.as_array().expect("one entry per figure");
    assert_eq!(figures.len(), 1, "{v}");
    let p = &figures[0]["pairs"];
    assert_eq!(p["piece"], "loss-kernels");
    assert_eq!(p["pairs"], 2);
    for side in ["on", "off"] {
        assert_eq!(p[side]["wall_s"].as_array().unwrap().len(), 2, "{p}");
    }
    assert!(p["wall_ratio"].as_f64().is_some_and(|r| r > 0.0), "{p}");
    assert!(p.get("loadavg_before").is_some() && p.get("loadavg_after").is_some(), "{p}");
    // A flag no bench has is a usage error, nothing measured.
    let st = bin().args(["bench", "screen", "--no-screen"]).output().unwrap();
    assert_eq!(st.status.code(), Some(2));
}
