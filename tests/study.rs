//! The study machinery against a deterministic stand-in trainer (library level): results do not
//! depend on --jobs, shards merged equal one process byte for byte, finished runs are skipped,
//! broken run files are detected and recomputed, an interrupted study loses only what was in
//! flight, and output problems are clear errors.

use polebench::study::plan::{plan, ConfigSpec};
use polebench::study::{
    runner, shard, summary, Family, Mode, Shard, SyntheticTrainer, TrainOutcome, Trainer,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The synthetic trainer, counting calls and optionally failing on one (config, seed).
struct Counting {
    inner: SyntheticTrainer,
    calls: AtomicUsize,
    fail_on: Option<(&'static str, u64)>,
}

impl Counting {
    fn new() -> Self {
        Counting { inner: SyntheticTrainer { budget: 150_000 }, calls: AtomicUsize::new(0), fail_on: None }
    }
}

impl Trainer for Counting {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn budget(&self) -> u64 {
        self.inner.budget()
    }
    fn run(&self, family: Family, spec: &ConfigSpec, seed: u64) -> polebench::Result<TrainOutcome> {
        if self.fail_on == Some((spec.name.as_str(), seed)) {
            return Err(polebench::Error::Numerical("injected failure".into()));
        }
        self.calls.fetch_add(1, Ordering::SeqCst);
        self.inner.run(family, spec, seed)
    }
}

fn fixed_load() -> Option<[f64; 3]> {
    Some([0.5, 0.25, 0.125])
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polebench-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(
    trainer: &dyn Trainer,
    dir: &Path,
    jobs: &[polebench::study::plan::Job],
    threads: usize,
) -> polebench::Result<usize> {
    let prepared = runner::prepare(dir, Family::Discrete, jobs, trainer.name(), false)?;
    let opts = runner::Options { jobs: threads, progress: false, load: &fixed_load };
    runner::execute(trainer, Family::Discrete, dir, &prepared.todo, &opts)
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = shard::run_files(dir, Family::Discrete)
        .unwrap()
        .into_iter()
        .map(|((c, s), (_, b))| (format!("{c}/{s}"), b))
        .collect();
    v.sort();
    v
}

fn summarise(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    let s = summary::summarise(dir, Family::Discrete).unwrap();
    summary::write(dir, &s).unwrap();
    (std::fs::read(dir.join("summary.json")).unwrap(), std::fs::read(dir.join("summary.md")).unwrap())
}

#[test]
fn jobs_and_shards_do_not_change_a_byte() {
    let jobs = plan(Family::Discrete, Mode::All);
    let one = tmp("one");
    let many = tmp("many");
    let t = Counting::new();
    assert_eq!(run(&t, &one, &jobs, 1).unwrap(), 128);
    assert_eq!(run(&t, &many, &jobs, 4).unwrap(), 128);
    assert_eq!(files(&one), files(&many));
    let reference = summarise(&one);
    assert_eq!(reference, summarise(&many));

    // three shards on three threads at once, each in its own directory, then merged
    let shard_dirs: Vec<PathBuf> = (0..3).map(|i| tmp(&format!("shard{i}"))).collect();
    std::thread::scope(|s| {
        for (i, d) in shard_dirs.iter().enumerate() {
            let mine = shard::select(&jobs, Shard { index: i, count: 3 });
            let t = &t;
            s.spawn(move || run(t, d, &mine, 2).unwrap());
        }
    });
    let merged = tmp("merged");
    assert_eq!(shard::merge(&shard_dirs, &merged, Family::Discrete).unwrap(), 128);
    assert_eq!(files(&merged), files(&one));
    assert_eq!(summarise(&merged), reference);
    // merging again, or merging a directory into itself, changes nothing
    assert_eq!(
        shard::merge(&[merged.clone(), shard_dirs[0].clone()], &merged, Family::Discrete).unwrap(),
        128
    );
    assert_eq!(summarise(&merged), reference);

    // the summary is what the write-up's tables need, and the A/A test is not significant
    let s: summary::Summary = serde_json::from_slice(&reference.0).unwrap();
    assert_eq!(s.search.len(), 8);
    assert_eq!(s.search.iter().filter(|r| r.adopted).count(), 1);
    assert_eq!(s.ablations.len(), 5);
    assert!(s.missing.is_empty());
    let aa = s.aa.as_ref().unwrap();
    assert!(!aa.significant, "A/A p = {}", aa.permutation.p);
    let fpr = s.false_positive_rate.as_ref().unwrap();
    assert!(fpr.rate <= 0.05 + 3.0 * fpr.std_error.max(0.005), "{fpr:?}");

    for d in [one, many, merged].iter().chain(&shard_dirs) {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn resume_skips_finished_and_recomputes_broken_files() {
    let jobs = plan(Family::Discrete, Mode::Seeds);
    let dir = tmp("resume");
    let t = Counting::new();
    assert_eq!(run(&t, &dir, &jobs, 2).unwrap(), 16);
    let before = files(&dir);
    // a second run trains nothing
    assert_eq!(run(&t, &dir, &jobs, 2).unwrap(), 0);
    assert_eq!(t.calls.load(Ordering::SeqCst), 16);

    // truncate one, garble one, and put another seed's contents under a third name
    let p = |s: u64| dir.join(format!("baseline/seed{s}.json"));
    let text = std::fs::read_to_string(p(3)).unwrap();
    std::fs::write(p(3), &text[..text.len() / 2]).unwrap();
    std::fs::write(p(4), "\u{0}\u{0}garbage").unwrap();
    std::fs::copy(p(6), p(5)).unwrap();
    let prepared = runner::prepare(&dir, Family::Discrete, &jobs, t.name(), false).unwrap();
    let broken: Vec<String> = prepared
        .corrupt
        .iter()
        .map(|(path, _)| path.file_name().unwrap().to_string_lossy().to_string())
        .collect();
    assert_eq!(broken, ["seed3.json", "seed4.json", "seed5.json"]);
    assert!(prepared.corrupt[2].1.contains("seed 6"), "{}", prepared.corrupt[2].1);
    assert_eq!(prepared.done, 13);
    assert_eq!(run(&t, &dir, &jobs, 2).unwrap(), 3);
    assert_eq!(files(&dir), before);
    // --force recomputes everything, to the same bytes
    let forced = runner::prepare(&dir, Family::Discrete, &jobs, t.name(), true).unwrap();
    assert_eq!(forced.todo.len(), 16);
    // a study never mixes trainers
    let e = runner::prepare(&dir, Family::Discrete, &jobs, "ppo", false).unwrap_err().to_string();
    assert!(e.contains("SYNTHETIC-NOT-PPO") && e.contains("--force"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_study_keeps_what_finished() {
    let jobs = plan(Family::Discrete, Mode::Ablations);
    let dir = tmp("interrupted");
    let mut t = Counting::new();
    t.fail_on = Some(("no_gae", 5));
    let e = run(&t, &dir, &jobs, 1).unwrap_err();
    assert!(e.to_string().contains("injected failure"));
    let written = files(&dir).len();
    // one thread, plan order: everything before the failing run is on disk, nothing after it
    let position = jobs.iter().position(|j| j.config.name == "no_gae" && j.seed == 5).unwrap();
    assert_eq!(written, position);
    // no temporary files left behind
    for entry in walk(&dir) {
        assert!(entry.ends_with(".json"), "{entry}");
    }
    t.fail_on = None;
    let calls_before = t.calls.load(Ordering::SeqCst);
    assert_eq!(run(&t, &dir, &jobs, 2).unwrap(), jobs.len() - written);
    assert_eq!(t.calls.load(Ordering::SeqCst) - calls_before, jobs.len() - written);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn walk(d: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(d).unwrap().flatten() {
        if e.path().is_dir() {
            out.extend(walk(&e.path()));
        } else {
            out.push(e.path().display().to_string());
        }
    }
    out
}

#[test]
fn output_problems_are_clear_errors() {
    let base = tmp("unwritable");
    std::fs::create_dir_all(&base).unwrap();
    let file = base.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let e = runner::check_writable(&file.join("study")).unwrap_err().to_string();
    assert!(e.contains("a-file/study") && e.contains("not writable"), "{e}");

    // two shards disagreeing about the same run
    let (a, b) = (base.join("a"), base.join("b"));
    let jobs: Vec<_> = plan(Family::Discrete, Mode::Seeds).into_iter().take(2).collect();
    let t = Counting::new();
    run(&t, &a, &jobs, 1).unwrap();
    run(&t, &b, &jobs, 1).unwrap();
    let p = b.join("baseline/seed0.json");
    let text = std::fs::read_to_string(&p).unwrap().replace("\"wall_s\": 0.0", "\"wall_s\": 1.0");
    std::fs::write(&p, text).unwrap();
    let e = shard::merge(&[a.clone(), b.clone()], &base.join("m"), Family::Discrete).unwrap_err().to_string();
    assert!(e.contains("different contents"), "{e}");
    // a corrupt file in a shard is named
    std::fs::write(&p, "{").unwrap();
    let e =
        shard::merge(std::slice::from_ref(&b), &base.join("m2"), Family::Discrete).unwrap_err().to_string();
    assert!(e.contains("seed0.json"), "{e}");
    std::fs::remove_dir_all(&base).unwrap();
}
