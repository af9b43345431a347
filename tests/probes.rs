//! The probe suite: bad inputs through the real binary, as a hostile new user types them. Each
//! probe runs in a fresh directory (its working directory too, so a default output path would
//! land there) holding only the files the probe plants, and must end with the exit code it
//! names (2 for usage, 1 otherwise), one line `error: …` that contains what is wrong, no panic,
//! within the hang limit, and that directory byte-for-byte as it was.
//!
//! Commands covered here: train, study, study merge, rollout, render, bench, verify, report,
//! lqr, compare, reproduce, act, leaderboard, serve.

use polebench::study::plan::{plan, Mode};
use polebench::study::{runner, Family, SyntheticTrainer};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[cfg(feature = "onnx")]
#[path = "common/onnx_craft.rs"]
mod onnx_craft;

#[path = "probes/run_dirs.rs"]
mod run_dirs;

#[path = "probes/plants.rs"]
mod plants;

#[path = "probes/plant_checkpoints.rs"]
mod plant_checkpoints;

#[cfg(feature = "onnx")]
#[path = "probes/onnx_graphs.rs"]
mod onnx_graphs;

/// A probe that has not exited by then is a hang (a probe's refusal takes milliseconds).
const HANG: Duration = Duration::from_secs(60);

struct Probe {
    args: Vec<String>,
    code: i32,
    /// Must appear in the one-line message.
    needle: &'static str,
    setup: fn(&Path),
}

/// `args` with `{d}` standing for the probe's directory.
fn probe(args: &str, code: i32, needle: &'static str, setup: fn(&Path)) -> Probe {
    Probe { args: args.split(' ').filter(|a| !a.is_empty()).map(String::from).collect(), code, needle, setup }
}

fn none(_: &Path) {}

/// A file committed under tests/fixtures.
fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(rel)
}

fn write(d: &Path, name: &str, bytes: &[u8]) {
    let p = d.join(name);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(p, bytes).unwrap();
}

/// Synthetic runs of the A/A plan at `budget` under `root` (a study root).
fn synthetic_study(root: &Path, budget: u64, seeds: usize) {
    let dir = root.join("discrete");
    let jobs: Vec<_> = plan(Family::Discrete, Mode::Aa).into_iter().take(seeds).collect();
    let t = SyntheticTrainer { budget };
    let prepared = runner::prepare(&dir, Family::Discrete, &jobs, &t, false).unwrap();
    let opts = runner::Options { jobs: 1, progress: false, load: &|| None };
    runner::execute(&t, Family::Discrete, &dir, &prepared.todo, &opts).unwrap();
}

/// A checkpoint whose metadata declares `hidden` (layer sizes to match) and that holds the
/// tensors of a small network, or none at all.
fn crafted_checkpoint(hidden: &[usize], with_tensors: bool) -> Vec<u8> {
    use safetensors::tensor::{SafeTensors, TensorView};
    let cfg = polebench::ppo::Config { hidden: vec![8, 8], ..Default::default() };
    let real = polebench::ppo::checkpoint_bytes(&polebench::ppo::Policy::init(&cfg, 0)).unwrap();
    let (_, header) = SafeTensors::read_metadata(&real).unwrap();
    let mut meta: serde_json::Value =
        serde_json::from_str(&header.metadata().as_ref().unwrap()["polebench"]).unwrap();
    meta["config"]["hidden"] = serde_json::json!(hidden);
    let mut sizes = vec![4];
    sizes.extend(hidden);
    meta["actor_sizes"] = serde_json::json!([sizes.clone(), vec![2]].concat());
    meta["critic_sizes"] = serde_json::json!([sizes, vec![1]].concat());
    let info: std::collections::HashMap<String, String> =
        [("polebench".to_string(), meta.to_string())].into();
    let st = SafeTensors::deserialize(&real).unwrap();
    let views: Vec<(String, TensorView)> = if with_tensors {
        st.tensors()
            .into_iter()
            .map(|(n, t)| (n, TensorView::new(t.dtype(), t.shape().to_vec(), t.data()).unwrap()))
            .collect()
    } else {
        Vec::new()
    };
    safetensors::tensor::serialize(views, Some(info)).unwrap()
}

fn probes() -> Vec<Probe> {
    let mut all = general_probes();
    all.extend(run_dirs::probes());
    all.extend(plants::probes());
    all.extend(plant_checkpoints::probes());
    #[cfg(feature = "onnx")]
    all.extend(compare_probes());
    #[cfg(feature = "onnx")]
    all.extend(onnx_graphs::probes());
    all
}

/// A zoo policy file, for probes that need a valid ONNX graph.
#[cfg(feature = "onnx")]
fn zoo_file(d: &Path, name: &str) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("zoo/policies/sb3_ppo_seed0.onnx");
    write(d, name, &std::fs::read(src).unwrap());
}

#[cfg(feature = "onnx")]
fn crafted_onnx(d: &Path, name: &str, width: usize, out: usize, tail: Option<&str>) {
    use prost::Message;
    let model = polebench::policy::onnx::export::model_of(onnx_craft::mlp_graph(width, out, tail), vec![]);
    write(d, name, &model.encode_to_vec());
}

/// The committed zoo copied into `d/z`, then `edit` applied to the copy's manifest text.
#[cfg(feature = "onnx")]
fn zoo_copy(d: &Path, edit: fn(String) -> String) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("zoo");
    let text = std::fs::read_to_string(src.join("manifest.json")).unwrap();
    let m: serde_json::Value = serde_json::from_str(&text).unwrap();
    for p in m["policies"].as_array().unwrap() {
        let f = p["file"].as_str().unwrap();
        write(d, &format!("z/{f}"), &std::fs::read(src.join(f)).unwrap());
    }
    write(d, "z/manifest.json", edit(text).as_bytes());
}

/// `compare` with bad policy files and zoos: each refused before anything runs or is written.
#[cfg(feature = "onnx")]
fn compare_probes() -> Vec<Probe> {
    const R: &str = "compare --runs {d}/r --roa-points 5";
    let p = |rest: &str, code, needle, setup| probe(&format!("{R} {rest}"), code, needle, setup);
    vec![
        p("--policy {d}/text.onnx", 1, "text.onnx: not an ONNX model", |d| {
            write(d, "text.onnx", b"not onnx\n")
        }),
        p("--policy {d}/missing.onnx", 1, "missing.onnx", none),
        p("--policy {d}/w6.onnx", 1, "expected [batch, 4]", |d| crafted_onnx(d, "w6.onnx", 6, 2, None)),
        p("--policy {d}/op.onnx", 1, "Frobnicate", |d| crafted_onnx(d, "op.onnx", 4, 2, Some("Frobnicate"))),
        p("--policy {d}/sqrt.onnx", 1, "sqrt.onnx: output NaN on state", |d| {
            crafted_onnx(d, "sqrt.onnx", 4, 2, Some("Sqrt"))
        }),
        p("--policy {d}/force.onnx", 2, "two discrete actions", |d| {
            crafted_onnx(d, "force.onnx", 4, 1, None)
        }),
        p("--policy {d}/a.onnx --label x --label y", 2, "--label", |d| zoo_file(d, "a.onnx")),
        p("--policy {d}/a.onnx --policy {d}/a.onnx", 2, "names two policies", |d| zoo_file(d, "a.onnx")),
        p("--policy {d}/a.onnx --seeds 0-3", 1, "4 of 4 checkpoints missing", |d| zoo_file(d, "a.onnx")),
        p("--zoo {d}/nothing", 1, "manifest.json", none),
        p("--zoo {d}/z", 1, "sha256 mismatch: manifest expects", |d| {
            zoo_copy(d, |t| t.replacen("\"sha256\": \"a", "\"sha256\": \"b", 1))
        }),
        p("--zoo {d}/z", 1, "not a plain path", |d| {
            zoo_copy(d, |t| t.replacen("\"file\": \"policies/", "\"file\": \"../", 1))
        }),
        p("--zoo {d}/z", 1, "polebench-zoo/1", |d| {
            zoo_copy(d, |t| t.replacen("polebench-zoo/1", "zoo/9", 1))
        }),
        // ---- leaderboard: the zoo and the README are checked before anything is measured
        probe("leaderboard --runs {d}/r --zoo {d}/z", 1, "sha256 mismatch", |d| {
            zoo_copy(d, |t| t.replacen("\"sha256\": \"a", "\"sha256\": \"b", 1))
        }),
        probe("leaderboard --runs {d}/r --zoo {d}/nothing", 1, "manifest.json", none),
        probe("leaderboard --runs {d}/r --readme {d}/README.md", 2, "block to fill", |d| {
            write(d, "README.md", b"# no markers\n")
        }),
        probe("leaderboard --runs {d}/r --readme {d}/missing.md", 1, "missing.md", none),
        probe("leaderboard --runs {d}/r --iterations 0", 2, "--iterations", none),
        probe("leaderboard --runs {d}/r --roa-points 1000", 2, "--roa-points", none),
        probe("leaderboard --runs {d}/r --mpc-horizon 9", 2, "--mpc-horizon", none),
        probe("leaderboard --runs {d}/afile", 2, "not a directory", |d| write(d, "afile", b"x")),
    ]
}

fn general_probes() -> Vec<Probe> {
    vec![
        // ---- train: every bound of the config file, the flags, the output directory
        probe("train --config {d}/c.toml", 2, "'window'", |d| {
            write(d, "c.toml", b"window = 18446744073709551615\n")
        }),
        probe("train --config {d}/c.toml", 2, "'window'", |d| write(d, "c.toml", b"window = 100000000000\n")),
        probe("train --config {d}/c.toml", 2, "'eval_episodes'", |d| {
            write(d, "c.toml", b"eval_episodes = 100000000\n")
        }),
        probe("train --config {d}/c.toml", 2, "'num_envs'", |d| {
            write(d, "c.toml", b"num_envs = 4096\nnum_steps = 65536\n")
        }),
        probe("train --config {d}/c.toml", 2, "'hidden'", |d| write(d, "c.toml", b"hidden = [4096, 4096]\n")),
        probe("train --config {d}/c.toml", 2, "'max_episode_steps'", |d| {
            write(d, "c.toml", b"max_episode_steps = 4294967295\n")
        }),
        probe("train --config {d}/c.toml", 2, "'epochs'", |d| write(d, "c.toml", b"epochs = 100000000\n")),
        probe("train --config {d}/c.toml", 2, "lrr", |d| write(d, "c.toml", b"lrr = 1e-3\n")),
        probe("train --config {d}/c.toml", 2, "c.toml", |d| write(d, "c.toml", b"lr = \n")),
        probe("train --config {d}/missing.toml", 2, "missing.toml", none),
        probe("train --budget 1099511627776", 2, "'budget'", none),
        probe("train --budget 5", 2, "'budget'", none),
        probe("train --seed x", 2, "--seed", none),
        probe("train --config", 2, "--config", none),
        probe("train --family bogus", 2, "bogus", none),
        probe("train --engine mujoco", 2, "--engine", none),
        probe("train --family continuous --init-log-std nan", 2, "init_log_std", none),
        probe("train --ignore-load --out {d}/afile", 2, "not writable", |d| write(d, "afile", b"x")),
        probe("train --ignore-load --out {d}/o", 2, "already exists", |d| write(d, "o/seed0.json", b"{}")),
        probe("train --ignore-load --max-load -1", 2, "--max-load", none),
        // ---- study
        probe("study --jobs 0", 2, "--jobs", none),
        probe("study --jobs 100000", 2, "--jobs", none),
        probe("study --shard 5/2", 2, "--shard", none),
        probe("study --shard abc", 2, "--shard", none),
        probe("study --budget 5", 2, "'budget'", none),
        probe("study --budget 1099511627776 --synthetic-trainer-not-ppo", 2, "--budget", none),
        probe("study --mode robust --shard 0/2", 2, "robust", none),
        probe("study --family discrete --engine mujoco", 2, "mujoco", none),
        probe("study --mode nonsense", 2, "nonsense", none),
        probe(
            "study --synthetic-trainer-not-ppo --ignore-load --mode aa --out {d}/afile",
            2,
            "not writable",
            |d| write(d, "afile", b"x"),
        ),
        probe(
            "study --synthetic-trainer-not-ppo --ignore-load --mode aa --budget 30720 --out {d}/st",
            2,
            "budget of 61440",
            |d| synthetic_study(&d.join("st"), 61_440, 3),
        ),
        probe("study --ignore-load --mode aa --budget 1024 --out {d}/st", 2, "SYNTHETIC-NOT-PPO", |d| {
            synthetic_study(&d.join("st"), 150_000, 2)
        }),
        // ---- study merge
        probe("study merge", 2, "<DIRS>", none),
        probe("study merge {d}/nonexistent --out {d}/m", 2, "not a directory", none),
        probe("study merge {d}/s --out {d}/m", 1, "seed0.json", |d| {
            synthetic_study(&d.join("s"), 150_000, 1);
            write(d, "s/discrete/baseline/seed0.json", b"{");
        }),
        probe("study merge {d}/a {d}/b --out {d}/m", 2, "different contents", |d| {
            synthetic_study(&d.join("a"), 150_000, 1);
            synthetic_study(&d.join("b"), 150_000, 1);
            // A different run, checksummed as the program would have written it.
            let p = d.join("b/discrete/baseline/seed0.json");
            let mut r = polebench::study::RunRecord::parse(&std::fs::read(&p).unwrap()).unwrap();
            r.wall_s = 2.0;
            std::fs::write(p, serde_json::to_vec_pretty(&r.sealed()).unwrap()).unwrap();
        }),
        probe("study merge {d}/a --out {d}/m", 1, "checksum", |d| {
            synthetic_study(&d.join("a"), 150_000, 1);
            let p = d.join("a/discrete/baseline/seed0.json");
            let text = std::fs::read_to_string(&p).unwrap().replace("\"wall_s\": 0.0", "\"wall_s\": 2.0");
            std::fs::write(p, text).unwrap();
        }),
        probe("study merge {d}/a --out {d}/m", 2, "--force", |d| {
            synthetic_study(&d.join("a"), 150_000, 1);
            synthetic_study(&d.join("m"), 61_440, 1);
        }),
        probe("study merge {d}/a {d}/b --out {d}/m", 2, "budget", |d| {
            synthetic_study(&d.join("a"), 150_000, 1);
            synthetic_study(&d.join("b"), 61_440, 2);
            std::fs::remove_file(d.join("b/discrete/baseline/seed0.json")).unwrap();
        }),
        probe("study merge {d}/a --out {d}/m --family bogus", 2, "bogus", none),
        // ---- rollout
        probe("rollout --state 1,2,3 --actions 0", 2, "--state", none),
        probe("rollout --state a,b,c,d --actions 0", 2, "not a number", none),
        probe("rollout --state nan,0,0,0 --actions 0", 2, "not finite", none),
        probe("rollout --state 0,0,0,1e999 --actions 0", 2, "not finite", none),
        probe("rollout --state 0,0,0,0 --actions 0,2", 2, "--actions", none),
        probe("rollout --state 0,0,0,0 --actions ,", 2, "--actions", none),
        probe("rollout --state 0,0,0,0 --actions 0 --integrator rk9", 2, "rk9", none),
        probe("rollout --state 0,0,0,0", 2, "--actions", none),
        // ---- render
        probe("render --controller lqr --steps 4294967295 -o {d}/x.gif", 2, "--steps", none),
        probe("render --controller lqr --steps 0 -o {d}/x.gif", 2, "--steps", none),
        probe("render --controller nope -o {d}/x.svg", 2, "nope", none),
        probe("render --controller lqr -o {d}/x.bmp", 2, "x.bmp", none),
        probe("render --controller lqr --theta-dot0 nan -o {d}/x.svg", 2, "--theta-dot0", none),
        probe("render --controller lqr", 2, "--out", none),
        probe("render --controller ppo --ckpt {d}/c.safetensors -o {d}/x.svg", 1, "c.safetensors", |d| {
            write(d, "c.safetensors", &crafted_checkpoint(&[4096, 4096], false))
        }),
        probe("render --controller ppo --ckpt {d}/c.safetensors -o {d}/x.svg", 1, "tensors", |d| {
            write(d, "c.safetensors", &crafted_checkpoint(&[1024, 1024], false))
        }),
        probe("render --controller ppo --ckpt {d}/c.safetensors -o {d}/x.svg", 1, "actor.0.weight", |d| {
            write(d, "c.safetensors", &crafted_checkpoint(&[1024, 1024], true))
        }),
        probe(
            "render --controller ppo --ckpt {d}/c.safetensors -o {d}/x.svg",
            1,
            "not a valid safetensors",
            |d| write(d, "c.safetensors", b"\xff\xff\xff\xff\xff\xff\xff\x7fnot a checkpoint"),
        ),
        probe(
            "render --controller ppo --ckpt {d}/missing.safetensors -o {d}/x.svg",
            1,
            "missing.safetensors",
            none,
        ),
        // ---- bench
        probe("bench env --seconds 1e18", 2, "--seconds", none),
        probe("bench env --seconds -1", 2, "--seconds", none),
        probe("bench env --seconds nan", 2, "--seconds", none),
        probe("bench ppo --runs 0", 2, "--runs", none),
        probe("bench ppo --runs 1000000", 2, "--runs", none),
        probe("bench bogus", 2, "bogus", none),
        probe("bench ppo --max-load -1", 2, "--max-load", none),
        // ---- verify
        probe("verify bogus", 2, "bogus", none),
        probe("verify env --nonsense", 2, "--nonsense", none),
        // ---- report
        probe("report --runs {d}/typo", 2, "no such directory", none),
        probe("report --runs {d}/afile", 2, "not a directory", |d| write(d, "afile", b"x")),
        probe("report --runs {d} --readme-figures {d}/docs", 1, "compare.json", none),
        probe("report --runs {d} --readme-figures {d}/docs --readme {d}/R.md", 2, "README", |d| {
            write(d, "compare.json", &std::fs::read(fixture("legacy/compare.json")).unwrap());
            write(d, "R.md", b"# no answer block\n");
        }),
        probe("report --readme {d}/R.md", 2, "--readme-figures", none),
        // ---- lqr
        probe("lqr --q 1,1,1 --runs {d}", 2, "--q", none),
        probe("lqr --q 1,1,1,-1 --runs {d}", 2, "--q", none),
        probe("lqr --q 1,1,1,nan --runs {d}", 2, "--q", none),
        probe("lqr --r 0 --runs {d}", 2, "--r", none),
        probe("lqr --r x --runs {d}", 2, "--r", none),
        probe("lqr --fine-spacing 1 --runs {d}", 2, "--fine-spacing", none),
        probe("lqr --q 1e300,1,1,1 --runs {d}/afile", 2, "not writable", |d| write(d, "afile", b"x")),
        // ---- compare
        probe("compare --runs {d} --seeds 0-9999", 2, "--seeds", none),
        probe("compare --runs {d} --seeds 5-2", 2, "--seeds", none),
        probe("compare --runs {d} --seeds ,", 2, "names no seed", none),
        probe("compare --runs {d} --roa-points 2", 2, "--roa-points", none),
        probe("compare --runs {d} --seeds 0", 1, "1 of 1 checkpoints missing", none),
        probe("compare --runs {d} --seeds 0", 2, "continuous-action", |d| {
            let c = polebench::ppo::Config::continuous();
            let bytes = polebench::ppo::checkpoint_bytes(&polebench::ppo::Policy::init(&c, 0)).unwrap();
            write(d, "study/discrete/baseline/seed0.safetensors", &bytes);
        }),
        probe("compare --runs {d} --seeds 0", 1, "seed0.safetensors", |d| {
            write(d, "study/discrete/baseline/seed0.safetensors", b"not a checkpoint")
        }),
        // ---- reproduce
        probe("reproduce --jobs 0 --runs {d}/r", 2, "--jobs", none),
        probe("reproduce --runs {d}/afile", 2, "not a directory", |d| write(d, "afile", b"x")),
        probe("reproduce --max-load nan --runs {d}/r", 2, "--max-load", none),
        // ---- serve: it refuses before it listens
        probe("serve --runs {d} --port 0", 1, "compare.json", none),
        probe("serve --runs {d} --port 70000", 2, "--port", none),
        probe("serve --runs {d} --bind nowhere", 2, "--bind", none),
        // ---- a missing required argument is named
        probe("rollout --actions 0", 2, "--state", none),
        probe("act", 2, "--policy", none),
    ]
}

/// Every file and directory under `d` with its bytes (None for a directory).
fn snapshot(d: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![d.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                out.insert(p.clone(), None);
                stack.push(p);
            } else {
                out.insert(p.clone(), Some(std::fs::read(&p).unwrap()));
            }
        }
    }
    out
}

/// The binary under test: this build's, or `POLEBENCH_PROBE_BIN` (to run the suite against
/// an older build and see which probes it fails).
fn binary() -> PathBuf {
    std::env::var_os("POLEBENCH_PROBE_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| env!("CARGO_BIN_EXE_polebench").into())
}

/// Run one probe; `Err` says how it failed.
fn run(p: &Probe) -> Result<(), String> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let d = dir.path();
    (p.setup)(d);
    let before = snapshot(d);
    let args: Vec<String> = p.args.iter().map(|a| a.replace("{d}", &d.display().to_string())).collect();
    let mut child = Command::new(binary())
        .args(&args)
        .current_dir(d)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    while child.try_wait().map_err(|e| e.to_string())?.is_none() {
        if t0.elapsed() > HANG {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("still running after {} s (killed)", HANG.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    let err = String::from_utf8_lossy(&out.stderr);
    let code = out.status.code().unwrap_or(-1);
    let mut wrong = Vec::new();
    if err.contains("panicked") || code == 101 {
        wrong.push("panicked".to_string());
    }
    if code != p.code {
        wrong.push(format!("exit {code}, expected {}", p.code));
    }
    if err.lines().count() != 1 || !err.starts_with("error: ") || !err.contains(p.needle) {
        wrong.push(format!("expected one line `error: …{}…`", p.needle));
    }
    let after = snapshot(d);
    if after != before {
        let changed: Vec<String> = before
            .keys()
            .chain(after.keys())
            .filter(|k| before.get(*k) != after.get(*k))
            .map(|k| k.strip_prefix(d).unwrap_or(k).display().to_string())
            .collect();
        wrong.push(format!("changed the directory: {changed:?}"));
    }
    if wrong.is_empty() {
        Ok(())
    } else {
        Err(format!("{}; stderr: {}", wrong.join("; "), err.trim_end()))
    }
}

#[test]
fn bad_inputs_get_one_line_the_right_exit_code_and_change_nothing() {
    let probes = probes();
    assert!(probes.len() >= 80, "{} probes", probes.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(p) = probes.get(i) else { break };
                if let Err(why) = run(p) {
                    failures.lock().unwrap().push(format!("polebench {}: {why}", p.args.join(" ")));
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    println!("{} probes, {} failed", probes.len(), failures.len());
    assert!(
        failures.is_empty(),
        "{} of {} probes failed:\n{}",
        failures.len(),
        probes.len(),
        failures.join("\n")
    );
}
