//! `verify` and `bench` from the command line (issue 18: neither had a CLI test). `verify`
//! exits 1 and names the check when one fails — seen for real by running the LQR checks on a
//! plant whose push is too weak for the bang-bang law to hold — and 0 when all pass; `bench
//! ppo` trains whole runs, so it refuses on a busy machine like every command that trains.

use std::process::Command;

fn polebench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_polebench")).args(args).output().unwrap()
}

#[test]
fn verify_exits_one_naming_the_check_that_failed() {
    let o = polebench(&["verify", "lqr", "--perturb-force-mag", "0.5"]);
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert_eq!(o.status.code(), Some(1), "{out}\n{err}");
    assert!(
        err.starts_with("error: checks failed: ") && err.contains("L7") && err.lines().count() == 1,
        "{err}"
    );
    assert!(out.contains("L7"), "{out}");
    let o = polebench(&["verify", "lqr", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.to_string().contains("L7"));
    let o = polebench(&["verify", "lqr", "--perturb-force-mag", "-1"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn bench_ppo_refuses_on_a_busy_machine_and_bench_env_says_what_it_measured() {
    let loadavg = std::env::temp_dir().join(format!("polebench-bench-loadavg-{}", std::process::id()));
    std::fs::write(&loadavg, "99.00 50.00 20.00 3/512 999\n").unwrap();
    let t0 = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_polebench"))
        .args(["bench", "ppo", "--seconds", "0.1"])
        .env("POLEBENCH_LOADAVG_FILE", &loadavg)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("load average 99.00 is above the limit") && err.lines().count() == 1, "{err}");
    assert!(t0.elapsed().as_secs() < 30, "it trained before refusing");
    std::fs::remove_file(&loadavg).unwrap();
    // bench env does not train (no guard) and claims nothing about this machine it did not measure.
    let o = polebench(&["bench", "env", "--seconds", "0.05"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("steps/s") && out.contains("load average at start"), "{out}");
    assert!(
        !out.contains("steps/s on this machine")
            && (out.contains("measured now") || out.contains("not on this machine now")),
        "{out}"
    );
}

/// Each further plant's group runs and passes in JSON, with its bit-exactness check measured on
/// its recorded steps, and `bench env --plant` measures each plant and says what its ratio is
/// against (gymnasium now, or why there is none).
#[test]
fn every_plant_verifies_and_benches() {
    for (group, exact) in [("pendulum", "P1"), ("acrobot", "A1"), ("double-cartpole", "D2")] {
        let o = polebench(&["verify", group, "--json"]);
        assert!(o.status.success(), "{group}: {}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let checks = v[group].as_array().unwrap_or_else(|| panic!("{group}: {v}"));
        let check = checks.iter().find(|c| c["id"] == exact).unwrap();
        assert_eq!(check["pass"], true, "{check}");
        assert!(checks.iter().any(|c| c["id"].as_str().unwrap().ends_with("LQR1") && c["pass"] == true));
    }
    for plant in ["pendulum", "acrobot", "double-cartpole"] {
        let o = polebench(&["bench", "env", "--plant", plant, "--seconds", "0.05", "--json"]);
        assert!(o.status.success(), "{plant}: {}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["plant"], plant);
        assert!(v["env"]["steps_per_s"].as_f64().unwrap() > 0.0);
        // Either a reference measured now, or the reason there is none.
        assert!(v["reference"]["measured_now"] == true || v["no_reference"].is_string(), "{v}");
    }
}

/// The swing-ups' checks run in their plants' groups and pass: Pendulum-v1's energy shaping from
/// the bottom and its switch inside LQR's measured basin, Acrobot-v1's energy pumping from rest
/// and against gymnasium's reward threshold; the grid and the reset starts are measurements.
#[test]
fn the_swing_ups_are_checked_in_their_plants_groups() {
    let groups: [(&str, &[&str], &[&str]); 2] = [
        ("pendulum", &["P-SU1", "P-SU3"], &["P-SU2", "P-SU4"]),
        ("acrobot", &["A-SU1", "A-SU3"], &["A-SU2"]),
    ];
    for (group, checks, measured) in groups {
        let o = polebench(&["verify", group, "--json"]);
        assert!(o.status.success(), "{group}: {}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let all = v[group].as_array().unwrap();
        let find = |id: &str| all.iter().find(|c| c["id"] == id).unwrap_or_else(|| panic!("{id}: {v}"));
        for id in checks {
            assert_eq!(find(id)["pass"], true, "{}", find(id));
        }
        for id in measured {
            assert_eq!(find(id)["bound"], "none (a measurement)");
            assert!(find(id)["value"].as_f64().unwrap().is_finite(), "{}", find(id));
        }
        // docs/plants.md quotes each of these figures; it must be the one measured now.
        let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/plants.md")).unwrap();
        for &id in checks.iter().chain(measured) {
            let row =
                doc.lines().find(|l| l.starts_with(&format!("| {id} |"))).unwrap_or_else(|| panic!("{id}"));
            let quoted = row.trim_end_matches('|').rsplit('|').next().unwrap().trim();
            let now = find(id)["measured"].as_str().unwrap().replace('-', "−");
            assert_eq!(quoted, now, "docs/plants.md's {id}");
        }
    }
}
