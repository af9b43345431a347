//! Fuzzing on stable Rust with `proptest`: the four loaders of what a user types or a file
//! holds — the TOML config, the checkpoint, the run file (`seed<k>.json`) and the `rollout`
//! arguments — fed mutated and generated inputs. Each must return `Ok` or `Err`, never panic,
//! and answer every case within [`SLOWEST`].
//!
//! `cargo test --release --test fuzz` runs a few thousand cases per loader. The long run sets
//! `POLEBENCH_FUZZ_CASES` (e.g. 1000000) and prints, per harness, the count, the time and the
//! slowest case: `POLEBENCH_FUZZ_CASES=1000000 cargo test --release --test fuzz -- --nocapture`.

use polebench::ppo::{checkpoint, Config, Policy};
use polebench::study::plan::{plan, Mode};
use polebench::study::{Family, RunRecord, SyntheticTrainer, Trainer};
use proptest::prelude::*;
use proptest::test_runner::{Config as RunnerConfig, TestCaseError, TestRunner};
use std::path::Path;
use std::time::{Duration, Instant};

/// No single input may take longer than this.
const SLOWEST: Duration = Duration::from_secs(1);

/// Cases per harness: `POLEBENCH_FUZZ_CASES`, or `default`.
fn cases(default: u32) -> u32 {
    std::env::var("POLEBENCH_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Run `check` on `cases` inputs of `strategy`; fail on a panic, an `Err` from `check` (a
/// property broken) or a case slower than [`SLOWEST`]. Prints the count, total and worst time.
fn fuzz<S: Strategy>(name: &str, n: u32, strategy: S, check: impl Fn(S::Value) -> Result<(), String>)
where
    S::Value: std::fmt::Debug,
{
    let config = RunnerConfig {
        cases: n,
        failure_persistence: None,
        max_shrink_iters: 200,
        ..RunnerConfig::default()
    };
    let mut runner = TestRunner::new(config);
    let worst = std::cell::Cell::new(Duration::ZERO);
    let t0 = Instant::now();
    let result = runner.run(&strategy, |input| {
        let t = Instant::now();
        let r = check(input);
        let dt = t.elapsed();
        worst.set(worst.get().max(dt));
        r.map_err(TestCaseError::fail)?;
        if dt > SLOWEST {
            return Err(TestCaseError::fail(format!("took {dt:?}")));
        }
        Ok(())
    });
    println!(
        "fuzz {name}: {n} cases in {:.2} s, slowest {:.3} ms",
        t0.elapsed().as_secs_f64(),
        worst.get().as_secs_f64() * 1e3
    );
    if let Err(e) = result {
        panic!("fuzz {name}: {e}");
    }
}

/// Byte edits: (position, kind, byte) with kinds replace, insert, delete, flip a bit.
fn edits() -> impl Strategy<Value = Vec<(usize, u8, u8)>> {
    prop::collection::vec((any::<usize>(), 0u8..4, any::<u8>()), 1..8)
}

fn mutate(seed: &[u8], edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for &(pos, kind, byte) in edits {
        let i = if b.is_empty() { 0 } else { pos % b.len() };
        match kind {
            0 if !b.is_empty() => b[i] = byte,
            1 => b.insert(i.min(b.len()), byte),
            2 if !b.is_empty() => {
                b.remove(i);
            }
            _ if !b.is_empty() => b[i] ^= 1 << (byte % 8),
            _ => {}
        }
    }
    b
}

/// Values that break parsers and allocators: huge, negative, non-finite, wrong types.
const NASTY: &[&str] = &[
    "0",
    "1",
    "-1",
    "2",
    "4096",
    "65536",
    "18446744073709551615",
    "9223372036854775807",
    "-9223372036854775808",
    "100000000000",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "[]",
    "[0]",
    "[4096, 4096]",
    "[1, 1, 1, 1, 1, 1, 1, 1, 1, 1]",
    "\"x\"",
    "true",
    "{}",
    "{ fixed = [0.0, 0.0, 0.0, 1e300] }",
    "{ uniform = { low = [-1e308, 0, 0, 0], high = [1e308, 0, 0, 0] } }",
];

const CONFIG_KEYS: &[&str] = &[
    "num_envs",
    "num_steps",
    "budget",
    "threshold",
    "window",
    "stop_at_threshold",
    "eval_episodes",
    "gamma",
    "gae_lambda",
    "lr",
    "anneal_lr",
    "epochs",
    "minibatches",
    "clip_eps",
    "ent_coef",
    "vf_coef",
    "max_grad_norm",
    "adam_eps",
    "hidden",
    "head",
    "no_gae",
    "no_clip",
    "truncation_bootstrap",
    "init",
    "integrator",
    "max_episode_steps",
    "engine",
    "curriculum",
    "push",
    "nominal_check",
    "unknown_key",
];

/// A valid config file with every section, as the mutation seed.
fn config_seed() -> String {
    let mut c = Config::default();
    c.episodes.curriculum = Some(Default::default());
    c.episodes.nominal_check = Some(Default::default());
    toml::to_string(&c).unwrap()
}

fn config_check(text: &str) -> Result<(), String> {
    if let Ok(c) = Config::from_toml(text, "fuzz") {
        // what a run computes and allocates first from a valid config must neither overflow
        // nor abort (before the bounds, `window` near u64::MAX panicked right here)
        let _ = (c.batch_size(), c.num_updates(), Policy::layer_sizes(&c));
        let _ = polebench::ppo::metrics::EpisodeLog::new(c.window, c.threshold);
        let _: Vec<f32> = Vec::with_capacity(c.batch_size() * 4);
        c.validate().map_err(|e| format!("accepted, then invalid: {e}"))?;
    }
    Ok(())
}

#[test]
fn config_parser() {
    let seed = config_seed();
    let generated =
        prop::collection::vec((prop::sample::select(CONFIG_KEYS), prop::sample::select(NASTY)), 0..6);
    fuzz("config (key = value)", cases(1500), generated, |kv| {
        let text: String = kv.iter().map(|(k, v)| format!("{k} = {v}\n")).collect();
        config_check(&text)
    });
    fuzz("config (mutated file)", cases(1500), edits(), |e| {
        config_check(&String::from_utf8_lossy(&mutate(seed.as_bytes(), &e)))
    });
}

fn small_policy() -> Policy {
    Policy::init(&Config { hidden: vec![8, 8], ..Config::default() }, 3)
}

/// The checkpoint with its metadata's `config.hidden` and layer sizes replaced, and the tensors
/// kept, dropped, or given other shapes.
fn checkpoint_with(hidden: &[usize], consistent: bool, tensors: u8) -> Vec<u8> {
    use safetensors::tensor::{Dtype, SafeTensors, TensorView};
    let real = checkpoint::checkpoint_bytes(&small_policy()).unwrap();
    let (_, header) = SafeTensors::read_metadata(&real).unwrap();
    let mut meta: serde_json::Value =
        serde_json::from_str(&header.metadata().as_ref().unwrap()["polebench"]).unwrap();
    meta["config"]["hidden"] = serde_json::json!(hidden);
    if consistent {
        let sizes: Vec<usize> = [&[4][..], hidden].concat();
        meta["actor_sizes"] = serde_json::json!([&sizes[..], &[2]].concat());
        meta["critic_sizes"] = serde_json::json!([&sizes[..], &[1]].concat());
    }
    let info: std::collections::HashMap<String, String> = [("polebench".into(), meta.to_string())].into();
    let st = SafeTensors::deserialize(&real).unwrap();
    let zeros = vec![0u8; 4 * 64];
    let views: Vec<(String, TensorView)> = match tensors {
        0 => Vec::new(),
        1 => st
            .tensors()
            .into_iter()
            .map(|(n, t)| (n, TensorView::new(t.dtype(), t.shape().to_vec(), t.data()).unwrap()))
            .collect(),
        _ => st
            .names()
            .into_iter()
            .map(|n| (n.to_string(), TensorView::new(Dtype::F32, vec![8, 8], &zeros[..]).unwrap()))
            .collect(),
    };
    safetensors::tensor::serialize(views, Some(info)).unwrap()
}

#[test]
fn checkpoint_loader() {
    let seed = checkpoint::checkpoint_bytes(&small_policy()).unwrap();
    let at = Path::new("fuzz.safetensors");
    assert!(checkpoint::policy_from_bytes(&seed, at).is_ok());
    fuzz("checkpoint (mutated bytes)", cases(1500), edits(), |e| {
        let _ = checkpoint::policy_from_bytes(&mutate(&seed, &e), at);
        Ok(())
    });
    let width = prop::sample::select(vec![0usize, 1, 3, 8, 64, 1024, 1025, 4096, 1 << 20, usize::MAX]);
    let declared = (prop::collection::vec(width, 0..10), any::<bool>(), 0u8..3);
    fuzz("checkpoint (declared shapes)", cases(500), declared, |(hidden, consistent, tensors)| {
        let bytes = checkpoint_with(&hidden, consistent, tensors);
        match checkpoint::policy_from_bytes(&bytes, at) {
            Ok(_) if hidden != [8, 8] => Err(format!("accepted hidden {hidden:?}")),
            _ => Ok(()),
        }
    });
}

/// A valid run file and the plan entry it must match.
fn run_file_seed() -> (Vec<u8>, polebench::study::plan::ConfigSpec) {
    let job = plan(Family::Discrete, Mode::Seeds).remove(0);
    let t = SyntheticTrainer { budget: 150_000 };
    let out = t.run(Family::Discrete, &job.config, job.seed).unwrap();
    let record = RunRecord {
        format: polebench::study::trainer::RUN_FORMAT,
        trainer: t.name().into(),
        family: Family::Discrete,
        config: job.config.name.clone(),
        seed: job.seed,
        budget: t.budget(),
        steps_to_threshold: out.steps_to_threshold,
        solved: out.solved,
        greedy_eval_mean: out.greedy_eval_mean,
        env_steps: out.env_steps,
        wall_s: out.wall_s,
        loadavg: Some([0.5, 0.25, 0.125]),
        spec: job.config.clone(),
        extra: out.extra,
        artifacts: Default::default(),
        checksum: None,
    }
    .sealed();
    (serde_json::to_vec_pretty(&record).unwrap(), job.config)
}

/// Replace the `n`-th leaf of a JSON value (depth first) with `v`.
fn replace_leaf(value: &mut serde_json::Value, n: &mut usize, v: &serde_json::Value) -> bool {
    match value {
        serde_json::Value::Object(m) => m.values_mut().any(|x| replace_leaf(x, n, v)),
        serde_json::Value::Array(a) => a.iter_mut().any(|x| replace_leaf(x, n, v)),
        leaf => {
            if *n == 0 {
                *leaf = v.clone();
                true
            } else {
                *n -= 1;
                false
            }
        }
    }
}

#[test]
fn run_file_loader() {
    let (seed, spec) = run_file_seed();
    let load = |bytes: &[u8]| {
        if let Ok(r) = RunRecord::parse(bytes) {
            let _ = r.check(Family::Discrete, &spec, 0);
        }
    };
    load(&seed);
    assert!(RunRecord::parse(&seed).is_ok(), "the sealed seed record is read");
    fuzz("run file (mutated bytes)", cases(1500), edits(), |e| {
        load(&mutate(&seed, &e));
        Ok(())
    });
    let base: serde_json::Value = serde_json::from_slice(&seed).unwrap();
    let nasty: Vec<serde_json::Value> = NASTY
        .iter()
        .filter_map(|s| serde_json::from_str(s).ok())
        .chain([
            serde_json::Value::Null,
            serde_json::json!(u64::MAX),
            serde_json::json!(-1e308),
            serde_json::json!(""),
        ])
        .collect();
    fuzz("run file (values replaced)", cases(1500), (0usize..64, prop::sample::select(nasty)), |(n, v)| {
        let mut doc = base.clone();
        replace_leaf(&mut doc, &mut n.clone(), &v);
        load(doc.to_string().as_bytes());
        Ok(())
    });
}

#[test]
fn rollout_arguments() {
    use polebench::cartpole::{rollout, text, Integrator, Params};
    let token = prop::sample::select(vec![
        "0",
        "1",
        "2",
        "-0",
        "0.05",
        "-1e308",
        "1e308",
        "1e999",
        "nan",
        "inf",
        "",
        " ",
        "x",
        "1,",
        ",",
        "0x10",
        "+1",
        "1e-400",
        "4.9e-324",
        "\u{feff}1",
        "١",
    ]);
    let list = prop::collection::vec(token, 0..12);
    let integrator = prop::sample::select(vec!["explicit", "semi-implicit", "", "EXPLICIT", "rk4"]);
    fuzz("rollout arguments", cases(3000), (list.clone(), list, integrator), |(state, actions, integ)| {
        let (state, actions) = (state.join(","), actions.join(","));
        if let (Ok(s0), Ok(a), Ok(i)) =
            (text::parse_state(&state), text::parse_actions(&actions), integ.parse::<Integrator>())
        {
            let steps = rollout(&Params::default(), i, s0, &a);
            if steps.len() != a.len() {
                return Err(format!("{} steps for {} actions", steps.len(), a.len()));
            }
        }
        Ok(())
    });
}
