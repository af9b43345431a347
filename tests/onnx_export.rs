//! Export round trip: a checkpoint written as ONNX by `polebench export` and read back by the
//! importer acts as the checkpoint does — the same greedy action on a million random states,
//! outputs within 1e-6 on a trained checkpoint and within float32's own rounding (`TOL_F32`)
//! on a wide synthetic one — for the categorical head and both Gaussian heads; and the command
//! line's contract (atomic write, no silent overwrite, one-line errors, nothing written on
//! failure).

#![cfg(feature = "onnx")]

mod common;

use common::polebench;
use polebench::policy::onnx::export::{self, export};
use polebench::policy::onnx::OnnxPolicy;
use polebench::policy::{agreement, probe_states, Agreement, Outputs, PolicyFile, Readout, Squash};
use polebench::ppo::{Config, HeadConfig, Policy};
use std::path::{Path, PathBuf};

/// The bound on the round trip's output difference.
const TOL: f64 = 1e-6;
/// What two correct float32 forwards of a wide 64-64 network can differ by: each is up to
/// ~1e-6 from the float64 value (rounding of pre-activations of size ~10 in the hidden
/// layers, measured and printed by `against_f64`), so their difference reaches 2e-6.
const TOL_F32: f64 = 2e-6;
const STATES: usize = 1_000_000;
/// States per runtime call (the basin's batch of live episodes is of this order or smaller).
const BATCH: usize = 65_536;

/// A default-sized actor (4-64-64-k) whose outputs are of order one: the initial head gain of
/// 0.01 would make every logit pair a near-tie and the test meaningless.
fn policy(head: HeadConfig, seed: u64) -> Policy {
    let mut p = Policy::init(&Config { head, ..Config::default() }, seed);
    let n = p.actor.n_layers();
    let (o, i) = p.actor.layer_shape(n - 1);
    let w: Vec<f32> = p.actor.weight_out_in(n - 1).iter().map(|v| v * 150.0).collect();
    assert_eq!(w.len(), o * i);
    p.actor.set_weight_out_in(n - 1, &w);
    for (k, b) in p.actor.bias_mut(n - 1).iter_mut().enumerate() {
        *b = 0.05 * (k as f32 + 1.0);
    }
    p
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// Export `p`, import the bytes, and compare on `n` probe states in batches of [`BATCH`].
/// How far polebench's f32 forward and tract each are from the same network in float64.
fn against_f64(p: &Policy, states: &[[f64; 4]], (native, tract): &(Vec<f32>, Vec<f32>)) -> String {
    let net = p.actor.cast::<f64>();
    let width = p.head.n_outputs();
    let (mut e_native, mut e_tract): (f64, f64) = (0.0, 0.0);
    let mut out = vec![0.0f64; width];
    for (i, s) in states.iter().enumerate() {
        let obs = s.map(|v| v as f32 as f64);
        net.forward_one(&obs, &mut out);
        for (k, r) in out.iter().enumerate() {
            e_native = e_native.max((native[i * width + k] as f64 - r).abs());
            e_tract = e_tract.max((tract[i * width + k] as f64 - r).abs());
        }
    }
    format!("polebench f32 {e_native:.3e}, tract {e_tract:.3e}")
}

fn round_trip(p: &Policy, n: usize, want: Readout) -> Agreement {
    let exported = export(p, Path::new("mem.safetensors")).unwrap();
    assert_eq!(exported.readout, want);
    let onnx = OnnxPolicy::from_bytes(&exported.bytes, Path::new("mem.onnx")).unwrap();
    assert_eq!(onnx.readout(), want);
    let native = PolicyFile::from_checkpoint(p.clone(), Path::new("mem.safetensors")).unwrap();
    let states = probe_states(n, 1);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for chunk in states.chunks(BATCH) {
        a.extend(native.outputs(chunk).unwrap().values);
        b.extend(onnx.outputs(chunk).unwrap().values);
    }
    let width = want.width();
    let a_b = (a.clone(), b.clone());
    let check = agreement(want, &Outputs { width, values: a }, &Outputs { width, values: b });
    eprintln!(
        "{}: {} states, outputs up to {:.2} in size: max |Δ output| = {:.3e}, max |Δ|/max(1, |output|) = {:.3e}, {} action mismatches, max |Δ force| = {:.3e} N",
        p.head.spec(),
        check.states,
        check.max_abs_output,
        check.max_abs_diff,
        check.max_rel_diff,
        check.action_mismatches,
        check.max_force_diff
    );
    let over = a_b.0.iter().zip(&a_b.1).filter(|(x, y)| (**x as f64 - **y as f64).abs() > TOL).count();
    eprintln!(
        "  outputs more than {TOL:e} apart: {over} of {}; against a float64 forward (libm tanh) on the first 100 000: {}",
        a_b.0.len(),
        against_f64(p, &states[..100_000.min(n)], &a_b)
    );
    check
}

#[test]
fn categorical_round_trip_on_a_million_states() {
    let c = round_trip(&policy(HeadConfig::Categorical { n: 2 }, 3), STATES, Readout::Logits);
    assert_eq!(c.states, STATES);
    assert_eq!(c.action_mismatches, 0, "closest mismatch margin {:?}", c.closest_mismatch_margin);
    assert!(c.max_abs_diff <= TOL_F32, "{}", c.max_abs_diff);
}

#[test]
fn trained_checkpoint_round_trip() {
    let p = polebench::ppo::load_checkpoint(&fixture("robust_run_seed2.safetensors")).unwrap();
    let c = round_trip(&p, 200_000, Readout::Logits);
    assert_eq!(c.action_mismatches, 0);
    assert!(c.max_abs_diff <= TOL, "{}", c.max_abs_diff);
}

#[test]
fn gaussian_round_trips_clipped_and_tanh_squashed() {
    for (tanh_squash, squash) in [(false, Squash::Clip), (true, Squash::Tanh)] {
        let head = HeadConfig::Gaussian { dim: 1, init_log_std: -0.5, tanh_squash };
        let c = round_trip(&policy(head, 5), 200_000, Readout::Action(squash));
        assert!(c.max_abs_diff <= TOL_F32, "{}", c.max_abs_diff);
        assert!(c.max_force_diff <= 10.0 * TOL, "{}", c.max_force_diff);
    }
}

#[test]
fn exported_bytes_depend_on_the_checkpoint_alone() {
    let p = policy(HeadConfig::Categorical { n: 2 }, 3);
    let a = export(&p, Path::new("a")).unwrap().bytes;
    assert_eq!(a, export(&p.clone(), Path::new("b")).unwrap().bytes);
    let onnx = OnnxPolicy::from_bytes(&a, Path::new("a.onnx")).unwrap();
    let m = onnx.metadata();
    assert_eq!(m["polebench.output"], "logits");
    assert_eq!(m["polebench.seed"], "3");
    assert_eq!(m["polebench.crate_version"], env!("CARGO_PKG_VERSION"));
    let cfg: Config = serde_json::from_str(&m["polebench.config"]).unwrap();
    assert_eq!(cfg, p.config);
    assert_eq!(onnx.signature().opset, export::OPSET);
    let t = policy(HeadConfig::Gaussian { dim: 1, init_log_std: 0.0, tanh_squash: true }, 1);
    let onnx =
        OnnxPolicy::from_bytes(&export(&t, Path::new("t")).unwrap().bytes, Path::new("t.onnx")).unwrap();
    assert_eq!(
        (onnx.metadata()["polebench.output"].as_str(), onnx.metadata()["polebench.action_squash"].as_str()),
        ("tanh_mean", "tanh")
    );
}

#[test]
fn a_head_the_plant_cannot_run_is_not_exported() {
    let p = Policy::init(&Config { head: HeadConfig::Categorical { n: 3 }, ..Config::default() }, 0);
    let e = export(&p, Path::new("three.safetensors")).err().expect("refused").to_string();
    assert!(e.contains("three.safetensors") && e.contains("categorical(3)"), "{e}");
}

// ---- the command line ----

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-onnx-export-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_ckpt(d: &Path, name: &str, p: &Policy) -> String {
    let path = d.join(name);
    std::fs::write(&path, polebench::ppo::checkpoint_bytes(p).unwrap()).unwrap();
    path.display().to_string()
}

fn listing(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn export_writes_once_refuses_to_clobber_and_act_agrees() {
    let d = dir("cli");
    let a = write_ckpt(&d, "a.safetensors", &policy(HeadConfig::Categorical { n: 2 }, 3));
    let b = write_ckpt(&d, "b.safetensors", &policy(HeadConfig::Categorical { n: 2 }, 4));
    let out = d.join("a.onnx").display().to_string();
    let (code, stdout, stderr) = polebench(&["export", "--ckpt", &a, "-o", &out]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("wrote") && stdout.contains("0 action mismatches"), "{stdout}");
    let first = std::fs::read(&out).unwrap();
    // The same checkpoint again: identical bytes, nothing to do.
    let (code, stdout, _) = polebench(&["export", "--ckpt", &a, "-o", &out]);
    assert_eq!(code, 0);
    assert!(stdout.contains("unchanged"), "{stdout}");
    // Another checkpoint onto the same file: refused without --force, the file kept.
    let (code, _, stderr) = polebench(&["export", "--ckpt", &b, "-o", &out]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("already exists and differs") && stderr.lines().count() == 1, "{stderr}");
    assert_eq!(std::fs::read(&out).unwrap(), first);
    let (code, _, stderr) = polebench(&["export", "--ckpt", &b, "-o", &out, "--force"]);
    assert_eq!(code, 0, "{stderr}");
    assert_ne!(std::fs::read(&out).unwrap(), first);
    assert_eq!(listing(&d), ["a.onnx", "a.safetensors", "b.safetensors"], "no temporary files left");

    // `act` on the ONNX file and on its checkpoint: the same actions, outputs within 1e-6.
    let states: Vec<[f64; 4]> = probe_states(500, 9);
    let states_path = d.join("states.json");
    std::fs::write(&states_path, serde_json::to_string(&states).unwrap()).unwrap();
    let run = |policy: &str| -> serde_json::Value {
        let (code, stdout, stderr) =
            polebench(&["act", "--policy", policy, "--states", &states_path.display().to_string(), "--json"]);
        assert_eq!(code, 0, "{stderr}");
        serde_json::from_str(&stdout).unwrap()
    };
    let (onnx, native) = (run(&out), run(&b));
    assert_eq!(onnx["actions"], native["actions"]);
    assert_eq!(onnx["actions"].as_array().unwrap().len(), 500);
    let flat = |v: &serde_json::Value| -> Vec<f64> {
        v["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect()
    };
    let diff = flat(&onnx).iter().zip(flat(&native)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(diff <= TOL, "{diff}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_export_and_act_requests_are_one_line_errors_that_write_nothing() {
    let d = dir("bad");
    let a = write_ckpt(&d, "a.safetensors", &policy(HeadConfig::Categorical { n: 2 }, 3));
    std::fs::write(d.join("broken.safetensors"), b"not a checkpoint").unwrap();
    let s = |p: &str| d.join(p).display().to_string();
    let cases: Vec<(Vec<String>, i32, &str)> = vec![
        (vec!["export".into(), "--ckpt".into(), a.clone(), "-o".into(), s("a.txt")], 2, "must end in .onnx"),
        (
            vec!["export".into(), "--ckpt".into(), s("broken.safetensors"), "-o".into(), s("x.onnx")],
            1,
            "broken.safetensors",
        ),
        (
            vec!["export".into(), "--ckpt".into(), s("missing.safetensors"), "-o".into(), s("x.onnx")],
            1,
            "missing.safetensors",
        ),
        (
            vec!["act".into(), "--policy".into(), a.clone(), "--states".into(), s("a.safetensors")],
            2,
            "not JSON",
        ),
        (
            vec!["act".into(), "--policy".into(), s("broken.onnx"), "--states".into(), s("missing.json")],
            1,
            "missing.json",
        ),
    ];
    std::fs::write(d.join("three.json"), "[[0, 0, 0, 0], [1, 2, 3]]").unwrap();
    let mut cases = cases;
    cases.push((
        vec!["act".into(), "--policy".into(), a.clone(), "--states".into(), s("three.json")],
        2,
        "state 1 is [1,2,3], expected four finite numbers",
    ));
    std::fs::write(d.join("broken.onnx"), b"junk").unwrap();
    std::fs::write(d.join("ok.json"), "{\"states\": [[0, 0, 0, 0]]}").unwrap();
    cases.push((
        vec!["act".into(), "--policy".into(), s("broken.onnx"), "--states".into(), s("ok.json")],
        1,
        "broken.onnx: not an ONNX model",
    ));
    let before = listing(&d);
    for (args, want, needle) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, stderr) = polebench(&args);
        assert_eq!(code, *want, "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle) && stderr.starts_with("error: ") && stderr.lines().count() == 1,
            "{args:?}: {stderr}"
        );
    }
    assert_eq!(listing(&d), before, "nothing written");
    // The object form of the states file works.
    let (code, stdout, stderr) = polebench(&["act", "--policy", &a, "--states", &s("ok.json"), "--json"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("\"actions\":["), "{stdout}");
    std::fs::remove_dir_all(&d).unwrap();
}

/// `bench import`'s measurement on the trained fixture, with small profile options: the native
/// and exported profiles agree to within tract's summation order (a bisection that walks to the
/// edge of the survive set may end a few 1e−9 apart; this fixture's θ̇₀ and ẋ₀ do, and the
/// report names them), the export is timed both as the leaderboard
/// judges it and with tract for every action (each ratio is the quotient of its two times), and
/// the ONNX screen's counts are its own: present exactly where the screens exist (AVX-512), with
/// most states decided.
#[test]
fn bench_import_times_the_export_judged_and_through_tract_alone() {
    let p = polebench::ppo::load_checkpoint(&fixture("quick_baseline_seed3.safetensors")).unwrap();
    let mut opts = polebench::profile::Options {
        iterations: 4,
        noisy_episodes: 4,
        noisy_iterations: 2,
        ..Default::default()
    };
    opts.roa.points = 5;
    let c = polebench::leaderboard::bench::imported_vs_native(&p, &opts).unwrap();
    for (id, native, onnx) in &c.differing {
        let (a, b) = (native.unwrap(), onnx.unwrap());
        assert!((a - b).abs() <= 1e-7 * a.abs(), "{id}: native {a}, ONNX {b}");
    }
    for t in [c.native_wall_s, c.onnx_wall_s, c.native_exact_wall_s, c.onnx_tract_wall_s] {
        assert!(t.is_finite() && t > 0.0, "{t}");
    }
    assert_eq!(c.ratio_tract_to_exact, c.onnx_tract_wall_s / c.native_exact_wall_s);
    assert_eq!(c.ratio_to_exact, c.onnx_wall_s / c.native_exact_wall_s);
    let json = serde_json::to_value(&c).unwrap();
    for key in ["onnx_tract_wall_s", "ratio_tract_to_exact", "onnx_screen_decided", "onnx_screen_undecided"] {
        assert!(json.get(key).is_some(), "bench import's JSON has no {key}");
    }
    let screens = polebench::nn::isa::avx512_available();
    assert_eq!(c.onnx_screen_decided.is_some(), screens);
    assert_eq!(c.screen_decided.is_some(), screens);
    if let (Some(d), Some(u)) = (c.onnx_screen_decided, c.onnx_screen_undecided) {
        assert!(d > 10 * u, "the ONNX screen decided {d} states and left {u}");
    }
}
