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
    let prepared = runner::prepare(dir, Family::Discrete, jobs, trainer, false)?;
    let opts = runner::Options { jobs: threads, progress: false, load: &fixed_load };
    runner::execute(trainer, Family::Discrete, dir, &prepared.todo, &opts)
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = polebench::study::run_files::run_files(dir, Family::Discrete)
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
    assert_eq!(run(&t, &one, &jobs, 1).unwrap(), 144);
    assert_eq!(run(&t, &many, &jobs, 4).unwrap(), 144);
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
    assert_eq!(shard::merge(&shard_dirs, &merged, Family::Discrete, false).unwrap(), 144);
    assert_eq!(files(&merged), files(&one));
    assert_eq!(summarise(&merged), reference);
    // merging again, or merging a directory into itself, changes nothing
    assert_eq!(
        shard::merge(&[merged.clone(), shard_dirs[0].clone()], &merged, Family::Discrete, false).unwrap(),
        144
    );
    assert_eq!(summarise(&merged), reference);

    // the summary is what the write-up's tables need, with the synthetic trainer's known answers
    let s: summary::Summary = serde_json::from_slice(&reference.0).unwrap();
    assert_eq!(s.search.len(), 8);
    assert_eq!(s.search.iter().filter(|r| r.adopted).count(), 1);
    assert_eq!(s.ablations.len(), 6);
    assert!(s.missing.is_empty());
    known_answers::check(&s, &one);
    // summary.md prints censored figures as the bound at the steps run, never the budget, and
    // declares its primary test and Holm family
    let md = String::from_utf8(reference.1.clone()).unwrap();
    assert!(md.contains("> 149504") && !md.contains(">150000") && !md.contains("150001"), "{md}");
    assert!(md.contains("Primary test: the two-sided permutation test") && md.contains("family of 10 tests"));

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
    let prepared = runner::prepare(&dir, Family::Discrete, &jobs, &t, false).unwrap();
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
    let forced = runner::prepare(&dir, Family::Discrete, &jobs, &t, true).unwrap();
    assert_eq!(forced.todo.len(), 16);
    // a study never mixes trainers
    let e = runner::prepare(&dir, Family::Discrete, &jobs, &Named("ppo", 150_000), false)
        .unwrap_err()
        .to_string();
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
    // one thread, the runner's order: everything before the failing run is on disk, nothing after it
    let order = runner::longest_first(&jobs);
    let position = order.iter().position(|j| j.config.name == "no_gae" && j.seed == 5).unwrap();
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
    let e = polebench_core::io::check_writable(&file.join("study")).unwrap_err().to_string();
    assert!(e.contains("a-file/study") && e.contains("not writable"), "{e}");

    // two shards disagreeing about the same run
    let (a, b) = (base.join("a"), base.join("b"));
    let jobs: Vec<_> = plan(Family::Discrete, Mode::Seeds).into_iter().take(2).collect();
    let t = Counting::new();
    run(&t, &a, &jobs, 1).unwrap();
    run(&t, &b, &jobs, 1).unwrap();
    let p = b.join("baseline/seed0.json");
    let text = std::fs::read_to_string(&p).unwrap().replace("\"wall_s\": 0.0", "\"wall_s\": 1.0");
    std::fs::write(&p, &text).unwrap();
    // edited by hand: the checksum says so
    let e = shard::merge(&[a.clone(), b.clone()], &base.join("m"), Family::Discrete, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("seed0.json") && e.contains("checksum"), "{e}");
    // a different run written as the program writes it: the two shards disagree
    let r = polebench::study::RunRecord::parse(&std::fs::read(&p).unwrap()).unwrap_err();
    assert!(r.contains("checksum"));
    let mut record: polebench::study::RunRecord = serde_json::from_str(&text).unwrap();
    record.wall_s = 1.0;
    std::fs::write(&p, serde_json::to_vec_pretty(&record.sealed()).unwrap()).unwrap();
    let e = shard::merge(&[a.clone(), b.clone()], &base.join("m"), Family::Discrete, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("different contents"), "{e}");
    // a corrupt file in a shard is named
    std::fs::write(&p, "{").unwrap();
    let e = shard::merge(std::slice::from_ref(&b), &base.join("m2"), Family::Discrete, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("seed0.json"), "{e}");
    std::fs::remove_dir_all(&base).unwrap();
}

/// The synthetic trainer under another name and budget, writing a checkpoint and metrics beside
/// each run file (bytes derived from the run), as PPO does.
struct Named(&'static str, u64);

impl Trainer for Named {
    fn name(&self) -> &str {
        self.0
    }
    fn budget(&self) -> u64 {
        self.1
    }
    fn run(&self, family: Family, spec: &ConfigSpec, seed: u64) -> polebench::Result<TrainOutcome> {
        let mut out = SyntheticTrainer { budget: self.1 }.run(family, spec, seed)?;
        let tag = format!("{} {} {} {seed}", self.0, self.1, spec.name);
        out.artifacts = vec![
            ("safetensors".into(), format!("checkpoint of {tag}").into_bytes()),
            ("csv".into(), format!("update,metrics of {tag}\n").into_bytes()),
        ];
        Ok(out)
    }
}

/// The synthetic trainer with one search candidate three times faster than the rest.
struct Favouring(&'static str);

impl Trainer for Favouring {
    fn name(&self) -> &str {
        polebench::study::trainer::SYNTHETIC_NAME
    }
    fn budget(&self) -> u64 {
        150_000
    }
    fn run(&self, family: Family, spec: &ConfigSpec, seed: u64) -> polebench::Result<TrainOutcome> {
        let mut out = SyntheticTrainer { budget: 150_000 }.run(family, spec, seed)?;
        if spec.name == self.0 {
            out.steps_to_threshold = Some(out.steps_to_threshold.unwrap_or(60_000) / 3);
            out.solved = true;
            out.env_steps = out.steps_to_threshold.unwrap();
        }
        Ok(out)
    }
}

/// The search table's `adopted` key follows the data, not the name "baseline": with
/// `lr2.5e-3_ep4` made the fastest candidate, it is the data's pick, and the summary says plainly
/// that the study does not adopt it and why (the plan fixes the baseline before the search).
#[test]
fn the_search_adopts_the_fastest_candidate_by_the_data() {
    let dir = tmp("adopt");
    let fast = "lr2.5e-3_ep4";
    run(&Favouring(fast), &dir, &plan(Family::Discrete, Mode::Search), 2).unwrap();
    let s = summary::summarise(&dir, Family::Discrete).unwrap();
    let adopted: Vec<&str> = s.search.iter().filter(|r| r.adopted).map(|r| r.config.as_str()).collect();
    assert_eq!(adopted, vec![fast]);
    let md = polebench::doc::markdown::render(&s.doc());
    assert!(md.contains(&format!("the search's lowest median is `{fast}`'s")), "{md}");
    assert!(md.contains("the study does not adopt it: the plan fixes `baseline`"), "{md}");
    assert!(md.contains("lowest median (not adopted, see below)") && md.contains("**used by the study**"));
    assert!(!md.contains("**adopted**"), "{md}");
    assert!(s.search.iter().all(|r| r.used_by_study == (r.config == "baseline")));
    // the plain synthetic trainer's known best is the baseline (factor 1, every other above)
    let plain = tmp("adopt-plain");
    run(&Counting::new(), &plain, &plan(Family::Discrete, Mode::Search), 2).unwrap();
    let s = summary::summarise(&plain, Family::Discrete).unwrap();
    let adopted: Vec<&str> = s.search.iter().filter(|r| r.adopted).map(|r| r.config.as_str()).collect();
    assert_eq!(adopted, vec!["baseline"]);
    for d in [dir, plain] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// The synthetic trainer whose first run waits until every other run has finished (or gives
/// up after a minute): it passes only when a worker that finishes never waits behind another's
/// queue, which is what keeps both cores busy to the end of a study.
struct FirstWaitsForTheRest {
    inner: SyntheticTrainer,
    others: usize,
    finished: AtomicUsize,
}

impl Trainer for FirstWaitsForTheRest {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn budget(&self) -> u64 {
        self.inner.budget()
    }
    fn run(&self, family: Family, spec: &ConfigSpec, seed: u64) -> polebench::Result<TrainOutcome> {
        if seed == 0 {
            let start = std::time::Instant::now();
            while self.finished.load(Ordering::SeqCst) < self.others {
                if start.elapsed() > std::time::Duration::from_secs(60) {
                    return Err(polebench::Error::Numerical(format!(
                        "{} of {} other runs finished while the first one ran",
                        self.finished.load(Ordering::SeqCst),
                        self.others
                    )));
                }
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
        }
        let out = self.inner.run(family, spec, seed);
        self.finished.fetch_add(1, Ordering::SeqCst);
        out
    }
}

#[test]
fn a_free_worker_takes_the_next_run_while_another_is_busy() {
    let jobs = seeds_jobs(12);
    assert_eq!(jobs[0].seed, 0);
    let dir = tmp("free-worker");
    let t = FirstWaitsForTheRest {
        inner: SyntheticTrainer { budget: 150_000 },
        others: jobs.len() - 1,
        finished: AtomicUsize::new(0),
    };
    assert_eq!(run(&t, &dir, &jobs, 2).unwrap(), jobs.len());
    assert_eq!(files(&dir).len(), jobs.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn runs_start_longest_first_and_each_once() {
    let jobs = plan(Family::Discrete, Mode::All);
    let order = runner::longest_first(&jobs);
    let passes = |j: &polebench::study::plan::Job| {
        if j.config.switches.ablations.no_multi_epoch {
            1
        } else {
            j.config.epochs
        }
    };
    assert_eq!(order.len(), jobs.len());
    assert!(order.windows(2).all(|w| passes(w[0]) >= passes(w[1])), "not longest first");
    assert_eq!(passes(order[0]), 10);
    assert!(order.last().unwrap().config.switches.ablations.no_multi_epoch);
    // each job once, and equal costs in the plan's order
    for (i, j) in order.iter().enumerate() {
        assert_eq!(order.iter().filter(|k| **k == *j).count(), 1);
        if let Some(k) = order.get(i + 1).filter(|k| passes(k) == passes(j)) {
            let at = |x: &polebench::study::plan::Job| jobs.iter().position(|y| y == x).unwrap();
            assert!(at(j) < at(k), "equal costs out of plan order");
        }
    }
    let tanh = plan(Family::Continuous, Mode::All);
    let first = runner::longest_first(&tanh)[0];
    assert!(first.config.switches.tanh_squash, "the continuous study starts with a tanh-squashed run");
}

fn seeds_jobs(n: usize) -> Vec<polebench::study::plan::Job> {
    plan(Family::Discrete, Mode::Seeds).into_iter().take(n).collect()
}

fn walk_bytes(d: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> =
        walk(d).into_iter().map(|p| (p.clone(), std::fs::read(&p).unwrap())).collect();
    v.sort();
    v
}

/// Issue 15: `study merge` copied only `seed<k>.json`, so `compare` on a merged directory found
/// no checkpoint; it overwrote different runs in `--out` without `--force`, other trainers'
/// included.
#[test]
fn merge_copies_every_file_of_a_run_and_never_overwrites_a_different_one() {
    let base = tmp("merge-files");
    let jobs = seeds_jobs(4);
    let ppo = Named("ppo", 61_440);
    let (a, b) = (base.join("a"), base.join("b"));
    run(&ppo, &a, &jobs[..2], 1).unwrap();
    run(&ppo, &b, &jobs[2..], 1).unwrap();
    let out = base.join("out");
    assert_eq!(shard::merge(&[a.clone(), b.clone()], &out, Family::Discrete, false).unwrap(), 4);
    for seed in 0..4 {
        let src = if seed < 2 { &a } else { &b };
        for ext in ["json", "safetensors", "csv"] {
            let name = format!("baseline/seed{seed}.{ext}");
            let (got, want) = (std::fs::read(out.join(&name)).ok(), std::fs::read(src.join(&name)).ok());
            assert!(want.is_some() && got == want, "{name} not copied");
        }
    }
    // a different run of the same seed (another budget) in a shard: refused, nothing changed
    let other = base.join("other");
    run(&Named("ppo", 30_720), &other, &jobs[..1], 1).unwrap();
    let before = walk_bytes(&out);
    let e =
        shard::merge(std::slice::from_ref(&other), &out, Family::Discrete, false).unwrap_err().to_string();
    assert!(e.contains("seed0.json") && e.contains("--force"), "{e}");
    assert_eq!(walk_bytes(&out), before, "a refused merge changed --out");
    // with --force it would leave three runs of the old budget beside it: refused too
    let e = shard::merge(std::slice::from_ref(&other), &out, Family::Discrete, true).unwrap_err().to_string();
    assert!(e.contains("never mixes"), "{e}");
    assert_eq!(walk_bytes(&out), before);
    // another trainer's run beside ours (another seed): refused even with --force
    let mixed = base.join("mixed");
    run(&Named("SYNTHETIC-NOT-PPO", 61_440), &mixed, &jobs[..1], 1).unwrap();
    let e = shard::merge(std::slice::from_ref(&b), &mixed, Family::Discrete, true).unwrap_err().to_string();
    assert!(e.contains("never mixes") && e.contains("SYNTHETIC-NOT-PPO"), "{e}");
    // with --force a different run is replaced whole: run file, checkpoint and metrics agree
    let one = base.join("one");
    run(&Named("ppo", 30_720), &one, &jobs[..1], 1).unwrap();
    let target = base.join("target");
    run(&ppo, &target, &jobs[..1], 1).unwrap();
    shard::merge(std::slice::from_ref(&one), &target, Family::Discrete, true).unwrap();
    assert_eq!(walk_bytes(&target.join("baseline")).len(), 3);
    for ext in ["json", "safetensors", "csv"] {
        let name = format!("baseline/seed0.{ext}");
        assert_eq!(std::fs::read(target.join(&name)).unwrap(), std::fs::read(one.join(&name)).unwrap());
    }
    std::fs::remove_dir_all(&base).unwrap();
}

/// With `--force`, a write interrupted between the checkpoint and the run file never leaves the
/// old run file beside the new checkpoint (before the fix the old one stayed).
#[test]
fn forced_runs_never_leave_a_run_file_beside_another_runs_checkpoint() {
    let base = tmp("unit");
    let jobs = seeds_jobs(1);
    run(&Named("ppo", 61_440), &base, &jobs, 1).unwrap();
    let json = base.join("baseline/seed0.json");
    // the metrics cannot be written (a directory in their place): the checkpoint is new by then
    let csv = base.join("baseline/seed0.csv");
    std::fs::remove_file(&csv).unwrap();
    std::fs::create_dir(&csv).unwrap();
    let t = Named("ppo", 30_720);
    let forced = runner::prepare(&base, Family::Discrete, &jobs, &t, true).unwrap();
    let opts = runner::Options { jobs: 1, progress: false, load: &fixed_load };
    assert!(runner::execute(&t, Family::Discrete, &base, &forced.todo, &opts).is_err());
    let ckpt = std::fs::read_to_string(base.join("baseline/seed0.safetensors")).unwrap();
    assert!(ckpt.contains("30720"), "{ckpt}");
    assert!(!json.exists(), "the old run file stayed beside the new checkpoint");
    std::fs::remove_dir_all(&base).unwrap();
}

/// Issue 15: a run's budget is part of "already done" (before, `--budget 30720` on a 61 440
/// directory reported everything done and summarised the old runs).
#[test]
fn a_run_of_another_budget_is_not_done() {
    let dir = tmp("budget");
    let jobs = seeds_jobs(3);
    run(&Named("ppo", 61_440), &dir, &jobs, 1).unwrap();
    let half = Named("ppo", 30_720);
    let e = runner::prepare(&dir, Family::Discrete, &jobs, &half, false).unwrap_err().to_string();
    assert!(e.contains("budget of 61440") && e.contains("30720") && e.contains("--force"), "{e}");
    // one run missing: still refused, nothing trained at the new budget
    std::fs::remove_file(dir.join("baseline/seed2.json")).unwrap();
    assert!(runner::prepare(&dir, Family::Discrete, &jobs, &half, false).is_err());
    // --force retrains the plan, but runs outside it would stay at the old budget: refused
    let e = runner::prepare(&dir, Family::Discrete, &jobs[..1], &half, true).unwrap_err().to_string();
    assert!(e.contains("seed1.json") && e.contains("budget"), "{e}");
    // --force on the whole plan retrains everything at the new budget
    let forced = runner::prepare(&dir, Family::Discrete, &jobs, &half, true).unwrap();
    assert_eq!(forced.todo.len(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 15: two processes starting on one directory collided on the fixed probe file
/// `.polebench-write-test` (one removed it while the other still wrote it).
#[test]
fn concurrent_writability_probes_do_not_collide() {
    let dir = tmp("probe");
    std::thread::scope(|s| {
        // 8 × 1000: the fixed name failed 35–61 of these 8000 probes here before the fix
        for _ in 0..8 {
            s.spawn(|| {
                for _ in 0..1000 {
                    polebench_core::io::check_writable(&dir).unwrap();
                }
            });
        }
    });
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "a probe was left behind");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 15: a SIGKILL mid-write left `.seed1.safetensors.<pid>.tmp` for ever. The rule: only
/// run-file temporaries, of a dead PID and a minute old, or an hour old whatever the PID.
#[test]
fn stale_temporaries_of_run_files_are_removed_and_nothing_else() {
    let dir = tmp("stale");
    std::fs::create_dir_all(&dir).unwrap();
    let now = std::time::SystemTime::now();
    let old = now - std::time::Duration::from_secs(120);
    let ancient = now - std::time::Duration::from_secs(2 * 3600);
    let dead = 4_000_000; // above Linux's largest pid_max
    let live = std::process::id();
    let files = [
        (format!(".seed1.safetensors.{dead}.tmp"), old, true),
        (format!(".seed1.json.{dead}.tmp"), now, false),
        (format!(".seed2.csv.{live}.tmp"), old, false),
        (format!(".seed3.json.{live}.tmp"), ancient, true),
        (format!(".summary.json.{dead}.tmp"), ancient, false),
        (format!(".seed4.txt.{dead}.tmp"), ancient, false),
        ("seed5.json".to_string(), ancient, false),
        // The names `io::write_atomic` makes now: `.NAME.PID.RANDOM.tmp`.
        (format!(".seed6.json.{dead}.Ab3xYz.tmp"), old, true),
        (format!(".seed7.csv.{live}.Q9wErt.tmp"), old, false),
        (format!("{}Zz0Zz0.tmp", polebench::io::temporary_prefix("seed8.safetensors")), ancient, true),
    ];
    for (name, mtime, _) in &files {
        std::fs::File::create(dir.join(name)).unwrap().set_modified(*mtime).unwrap();
    }
    let mut removed: Vec<String> = runner::remove_stale_temporaries(&dir)
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    removed.sort();
    let mut expected: Vec<String> = files.iter().filter(|f| f.2).map(|f| f.0.clone()).collect();
    expected.sort();
    assert_eq!(removed, expected);
    for (name, _, gone) in &files {
        assert_eq!(dir.join(name).exists(), !gone, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The summary's wiring against what the synthetic trainer is known to do: which groups it
/// compares, in which direction, the effects it must recover, and p-values checked from both
/// sides against an independent Monte-Carlo permutation test written here.
mod known_answers {
    use polebench::study::plan::{AA_SEEDS, BASELINE, SEARCH_SEEDS, STUDY_SEEDS};
    use polebench::study::{summary, Family};
    use rand::{Rng, SeedableRng};
    use std::ops::Range;
    use std::path::Path;

    /// The factors `SyntheticTrainer` multiplies steps-to-threshold by (src/study/trainer.rs).
    const EFFECTS: [(&str, f64); 5] = [
        ("no_adv_norm", 1.04),
        ("no_gae", 1.11),
        ("no_clip", 2.3),
        ("no_multi_epoch", 1.8),
        ("no_bootstrap", 1.2),
    ];

    /// numpy's median, written independently of `stats::median`.
    fn median(v: &[f64]) -> f64 {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        if n % 2 == 1 {
            s[n / 2]
        } else {
            0.5 * (s[n / 2 - 1] + s[n / 2])
        }
    }

    /// Steps-to-threshold of one configuration on a seed range, a censored run at budget + 1.
    fn group(dir: &Path, config: &str, seeds: Range<u64>) -> Vec<f64> {
        let runs = summary::load_runs(dir, Family::Discrete).unwrap();
        let v: Vec<f64> = seeds
            .map(|s| {
                let r = &runs[&(config.to_string(), s)];
                r.steps_to_threshold.unwrap_or(r.budget + 1) as f64
            })
            .collect();
        assert!(!v.is_empty());
        v
    }

    /// Two-sided p of |median(a) − median(b)| by `draws` random relabellings (own generator,
    /// not the summary's stream), with its standard error.
    fn permutation_p(a: &[f64], b: &[f64], draws: usize) -> (f64, f64) {
        let obs = (median(a) - median(b)).abs();
        let mut pooled: Vec<f64> = a.iter().chain(b).copied().collect();
        let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(20_240_518);
        let mut extreme = 0usize;
        for _ in 0..draws {
            for i in (1..pooled.len()).rev() {
                pooled.swap(i, rng.random_range(0..=i));
            }
            let d = (median(&pooled[..a.len()]) - median(&pooled[a.len()..])).abs();
            extreme += (d >= obs * (1.0 - 1e-9)) as usize;
        }
        let p = (extreme + 1) as f64 / (draws + 1) as f64;
        (p, (p * (1.0 - p) / draws as f64).sqrt().max(1.0 / draws as f64))
    }

    /// The summary's p agrees with the independent estimate within Monte-Carlo error.
    fn same_p(what: &str, got: f64, a: &[f64], b: &[f64]) {
        let (p, se) = permutation_p(a, b, 20_000);
        println!("{what}: summary p = {got:.5}, independent p = {p:.5} ± {se:.5}");
        // the summary's own 100 000 draws add at most half this error again
        assert!((got - p).abs() <= 5.0 * se, "{what}: summary p {got} vs independent {p} ± {se}");
    }

    /// Runs as observed: first passage, or censored at the steps the run took.
    fn observed(dir: &Path, config: &str, seeds: Range<u64>) -> Vec<(f64, bool)> {
        let runs = summary::load_runs(dir, Family::Discrete).unwrap();
        seeds
            .map(|s| {
                let r = &runs[&(config.to_string(), s)];
                (r.steps_to_threshold.unwrap_or(r.env_steps) as f64, r.steps_to_threshold.is_some())
            })
            .collect()
    }

    /// The censoring-aware figures against what the synthetic runs are known to be: unsolved
    /// runs stop at 149 504 (146 whole updates), every comparison's tests are Holm-adjusted as
    /// one family, RMST and P(slower) have closed forms when every censoring is at the end, and
    /// n = 16 seeds of 16 always keep the full ranking.
    fn censor_true(s: &summary::Summary, dir: &Path) {
        let ran = 149_504.0;
        let base = observed(dir, BASELINE, STUDY_SEEDS);
        let mut raw = Vec::new();
        for (name, factor) in EFFECTS {
            let row = s.ablations.iter().find(|r| r.config == name).unwrap();
            let g = observed(dir, name, STUDY_SEEDS);
            let f = row.censor_true.as_ref().unwrap();
            let censored = g.iter().filter(|o| !o.1).count();
            assert_eq!(f.censored_at, (censored > 0).then_some(ran), "{name}: censored at the steps run");
            assert_eq!(f.tau, ran, "{name}: τ is the steps the runs took");
            // with 16 runs, Q3 weighs sorted positions 11 and 12: a censored run there marks it
            assert_eq!(f.iqr[1].is_exact(), censored < 4, "{name}: {:?} with {censored} censored", f.iqr[1]);
            assert_eq!(f.median.is_exact(), 2 * censored < g.len(), "{name}: {:?}", f.median);
            // RMST with every censoring at τ (after every event) is the mean of min(T, τ)
            let mean = g.iter().map(|o| o.0.min(ran)).sum::<f64>() / g.len() as f64;
            assert!(
                (f.rmst.estimate - mean).abs() < 1e-9 * mean,
                "{name}: RMST {} vs {mean}",
                f.rmst.estimate
            );
            let e = row.effects.as_ref().unwrap();
            // P(slower): U/(n·m), ties ½, a censored run slower than every solved one
            let score = |a: &(f64, bool), b: &(f64, bool)| match (a.1, b.1) {
                (false, false) => 0.5,
                (false, true) => 1.0,
                (true, false) => 0.0,
                _ => (a.0 > b.0) as u8 as f64 + 0.5 * (a.0 == b.0) as u8 as f64,
            };
            let u: f64 = g.iter().flat_map(|a| base.iter().map(move |b| score(a, b))).sum();
            let want = u / (g.len() * base.len()) as f64;
            assert!((e.improvement.interval.estimate - want).abs() < 1e-12, "{name}: P(slower)");
            // the censor-true ratio interval holds the known factor (an end that censoring only
            // bounds from below holds everything above it)
            let (lo, hi) = (&e.ratio.low, &e.ratio.high);
            println!(
                "{name}: censor-true ratio {:?} [{lo:?}, {hi:?}], RMST ratio {:?}",
                e.ratio.point, e.rmst_ratio
            );
            assert!(lo.value <= factor && (factor <= hi.value || !hi.is_exact()), "{name}: ×{factor}");
            assert!(e.log_rank.p >= e.log_rank.floor, "{name}: p below the permutation floor");
            if factor > 1.5 {
                assert!(
                    lo.value > 1.0 && e.rmst_ratio.low > 1.0 && e.log_rank.p < 0.01,
                    "{name}: clear slow-down"
                );
                assert!(e.improvement.interval.low > 0.75, "{name}: {:?}", e.improvement);
            }
            raw.push((row.permutation.as_ref().unwrap().p, e.log_rank.p, e.holm.clone().unwrap()));
        }
        // Holm over the family of 2 × 5 tests, recomputed here: sorted ascending, (m − i)·p,
        // running maximum, capped at 1
        let testing = s.testing.as_ref().unwrap();
        assert_eq!((testing.tests, testing.family.len()), (10, 5));
        let mut sorted: Vec<f64> = raw.iter().flat_map(|r| [r.0, r.1]).collect();
        sorted.sort_by(f64::total_cmp);
        let mut adjusted = std::collections::HashMap::new();
        let mut running = 0.0_f64;
        for (i, p) in sorted.iter().enumerate() {
            running = running.max(((10 - i) as f64 * p).min(1.0));
            adjusted.entry(p.to_bits()).or_insert(running);
        }
        for (perm, lr, holm) in &raw {
            assert_eq!(holm.median_test, adjusted[&perm.to_bits()]);
            assert_eq!(holm.log_rank, adjusted[&lr.to_bits()]);
            assert!(holm.median_test >= *perm && holm.log_rank >= *lr);
        }
        // the seed count: at n = 16 every ablation's subsample is all its runs, so the ranking
        // is always the full one; the baseline draws 16 of its 32
        let sc = s.seed_count.as_ref().unwrap();
        assert_eq!((sc.baseline_runs, sc.ablations.len()), (32, 5));
        let sixteen = sc.result.rows.iter().find(|r| r.n == 16).unwrap();
        assert_eq!(sixteen.ranking_kept, 1.0);
        let four = sc.result.rows.iter().find(|r| r.n == 4).unwrap();
        assert!(four.ranking_kept < 1.0, "4 seeds must sometimes reorder the two small effects");
        let clip = sc.ablations.iter().position(|a| a == "no_clip").unwrap();
        assert!(sixteen.sign_flipped[clip] < 0.01, "×2.3 never flips at 16 seeds: {sixteen:?}");
    }

    pub fn check(s: &summary::Summary, dir: &Path) {
        // Search: every row is its own configuration on seeds 100–103, and the adopted one is
        // the synthetic trainer's known best (lr 2e-3, 10 epochs: factor 1, every other > 1).
        for row in &s.search {
            assert_eq!(row.median, median(&group(dir, &row.config, SEARCH_SEEDS)), "{}", row.config);
        }
        let best = s.search.iter().min_by(|a, b| a.median.total_cmp(&b.median)).unwrap();
        let adopted = s.search.iter().find(|r| r.adopted).unwrap();
        assert_eq!((adopted.config.as_str(), best.config.as_str()), (BASELINE, BASELINE));

        // Ablations: each config's seeds 0–15 over the baseline's seeds 0–15 (not the A/A or
        // search seeds), the known factor inside the 95 % interval, slower (> 1) for the two
        // large effects, and p from both sides.
        let base = group(dir, BASELINE, STUDY_SEEDS);
        let base_row = &s.ablations[0];
        assert_eq!((base_row.config.as_str(), base_row.ratio), (BASELINE, 1.0));
        assert_eq!(base_row.median, median(&base));
        for (name, factor) in EFFECTS {
            let row =
                s.ablations.iter().find(|r| r.config == name).unwrap_or_else(|| panic!("no row {name}"));
            let g = group(dir, name, STUDY_SEEDS);
            assert_eq!(row.median, median(&g), "{name}: median of the wrong runs");
            assert_eq!(
                row.ratio,
                median(&g) / median(&base),
                "{name}: ratio of the wrong groups or direction"
            );
            let ci = row.ratio_ci.as_ref().unwrap();
            println!("{name}: ratio {:.3} [{:.3}, {:.3}], known ×{factor}", row.ratio, ci.low, ci.high);
            assert!(ci.low <= factor && factor <= ci.high, "{name}: ×{factor} outside {ci:?}");
            let perm = row.permutation.as_ref().unwrap();
            assert_eq!(perm.observed_diff, median(&g) - median(&base), "{name}: sign of the difference");
            same_p(name, perm.p, &g, &base);
            if factor > 1.5 {
                assert!(
                    ci.low > 1.0 && perm.p < 0.01,
                    "{name}: a ×{factor} slow-down must be clear: {ci:?}, p {}",
                    perm.p
                );
            }
        }

        censor_true(s, dir);

        // A/A: baseline seeds 16–31 against 0–15, a true null: p agrees with the independent
        // estimate (so it is neither stuck at 1 nor at 0) and is not significant.
        let aa = s.aa.as_ref().unwrap();
        let twin = group(dir, BASELINE, AA_SEEDS);
        assert_eq!(aa.median, median(&twin));
        assert_eq!(aa.permutation.observed_diff, median(&twin) - median(&base));
        same_p("A/A", aa.permutation.p, &twin, &base);
        assert!(!aa.significant && aa.permutation.p < 1.0, "A/A p = {}", aa.permutation.p);

        // False-positive rate of the permutation test on null data: at α to within four
        // standard errors, from below as well as above (a test whose p were always 1 has rate 0).
        let fpr = s.false_positive_rate.as_ref().unwrap();
        let se = (summary::ALPHA * (1.0 - summary::ALPHA) / fpr.experiments as f64).sqrt();
        println!("false-positive rate {:.4} ± {:.4} at α = {}", fpr.rate, fpr.std_error, fpr.alpha);
        assert_eq!(fpr.alpha, summary::ALPHA, "simulated at the wrong α");
        assert!((fpr.rate - summary::ALPHA).abs() <= 4.0 * se, "{fpr:?}");
    }
}

/// Issue 15 and 18: run files carried no integrity check, so a digit changed in one that kept a
/// valid value went silently into `summary.json`, and resume never looked at the checkpoint.
/// Format 2 run files carry their own checksum and their checkpoint's and metrics'; resume
/// names the damaged file and recomputes the run, the summary refuses it, and a format 1 file
/// (no checksum) is still read.
#[test]
fn damaged_run_files_and_checkpoints_are_found_on_resume_and_named() {
    let jobs = seeds_jobs(4);
    let dir = tmp("checksums");
    let t = Named("ppo", 150_000);
    assert_eq!(run(&t, &dir, &jobs, 1).unwrap(), 4);
    let before = walk_bytes(&dir);
    let p = |s: u64, ext: &str| dir.join(format!("baseline/seed{s}.{ext}"));
    // A changed digit that keeps the file valid JSON and the record consistent.
    let text = std::fs::read_to_string(p(1, "json")).unwrap();
    let at = text.find("\"env_steps\": ").unwrap() + "\"env_steps\": ".len();
    let digit = text.as_bytes()[at];
    assert!(digit.is_ascii_digit());
    let flipped = if digit == b'9' { '8' } else { (digit + 1) as char };
    let changed = format!("{}{flipped}{}", &text[..at], &text[at + 1..]);
    std::fs::write(p(1, "json"), changed).unwrap();
    let e = summary::summarise(&dir, Family::Discrete).unwrap_err().to_string();
    assert!(e.contains("seed1.json") && e.contains("checksum"), "{e}");
    // A damaged checkpoint beside an intact run file.
    let mut ckpt = std::fs::read(p(2, "safetensors")).unwrap();
    ckpt[3] ^= 1;
    std::fs::write(p(2, "safetensors"), ckpt).unwrap();
    let prepared = runner::prepare(&dir, Family::Discrete, &jobs, &t, false).unwrap();
    let broken: Vec<(String, String)> = prepared
        .corrupt
        .iter()
        .map(|(path, why)| (path.file_name().unwrap().to_string_lossy().to_string(), why.clone()))
        .collect();
    assert_eq!(broken.len(), 2, "{broken:?}");
    assert!(broken[0].0 == "seed1.json" && broken[0].1.contains("checksum"), "{broken:?}");
    assert!(
        broken[1].0 == "seed2.json" && broken[1].1.contains("seed2.safetensors does not match"),
        "{broken:?}"
    );
    assert_eq!(run(&t, &dir, &jobs, 1).unwrap(), 2);
    assert_eq!(walk_bytes(&dir), before, "recomputed to the same bytes");
    // A format 1 run file (before checksums) is still read as done.
    let mut old: serde_json::Value = serde_json::from_slice(&std::fs::read(p(3, "json")).unwrap()).unwrap();
    let m = old.as_object_mut().unwrap();
    m.insert("format".into(), 1.into());
    m.remove("checksum");
    m.remove("artifacts");
    std::fs::write(p(3, "json"), serde_json::to_vec_pretty(&old).unwrap()).unwrap();
    let prepared = runner::prepare(&dir, Family::Discrete, &jobs, &t, false).unwrap();
    assert!(prepared.corrupt.is_empty() && prepared.done == 4, "{:?}", prepared.corrupt);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 15: a non-finite number in a run file was written as `null` and could not be read back.
#[test]
fn a_run_file_with_non_finite_numbers_reads_back() {
    let jobs = seeds_jobs(1);
    let t = SyntheticTrainer { budget: 150_000 };
    let out = t.run(Family::Discrete, &jobs[0].config, 0).unwrap();
    let record = polebench::study::RunRecord {
        format: polebench::study::trainer::RUN_FORMAT,
        trainer: t.name().into(),
        family: Family::Discrete,
        config: jobs[0].config.name.clone(),
        seed: 0,
        budget: t.budget(),
        steps_to_threshold: out.steps_to_threshold,
        solved: out.solved,
        greedy_eval_mean: f64::NAN,
        env_steps: out.env_steps,
        wall_s: f64::INFINITY,
        loadavg: Some([f64::NAN, 0.0, 1.0]),
        spec: jobs[0].config.clone(),
        extra: out.extra,
        artifacts: Default::default(),
        checksum: None,
    }
    .sealed();
    let bytes = serde_json::to_vec_pretty(&record).unwrap();
    assert!(String::from_utf8_lossy(&bytes).contains("\"greedy_eval_mean\": \"NaN\""));
    let back = polebench::study::RunRecord::parse(&bytes).unwrap();
    assert!(
        back.greedy_eval_mean.is_nan() && back.wall_s == f64::INFINITY && back.loadavg.unwrap()[0].is_nan()
    );
    back.check(Family::Discrete, &jobs[0].config, 0).unwrap();
}

/// The statistics' wording (issue 32) on a synthetic study of the whole discrete plan, whose
/// no_clip runs are censored and whose other ablations are not: every published figure carries
/// its bound kind, bounds print on their own side, p-values at a floor and their Holm values are
/// "≤", a verdict never claims containment through a bounded end, the claim of no effect is
/// judged by TOST, the seed-count signs say "undetermined" where the interval contains 1, and
/// the write-up's no_bootstrap claim is in the claims table.
#[test]
fn the_statistics_say_only_what_the_bounds_allow() {
    use polebench::stats::BoundKind;
    use polebench::study::summary::claims::{Measure, Verdict};
    let dir = tmp("wording");
    run(&Counting::new(), &dir, &plan(Family::Discrete, Mode::All), 2).unwrap();
    let (json, md) = summarise(&dir);
    let (s, md): (summary::Summary, String) =
        (serde_json::from_slice(&json).unwrap(), String::from_utf8(md).unwrap());
    assert_eq!(s.format, "polebench-summary-3");
    // kinds beside the published figures, as the Markdown marks them
    let mut kinds = std::collections::BTreeSet::new();
    for r in s.ablations.iter().skip(1) {
        let f = r.censor_true.as_ref().unwrap();
        assert_eq!(r.median_kind, Some(f.median.kind), "{}", r.config);
        assert_eq!(r.iqm_kind, Some(f.iqm.point.kind), "{}", r.config);
        assert_eq!(r.median_display.starts_with('>'), f.median.kind == BoundKind::Greater);
        let e = r.effects.as_ref().unwrap();
        let ck = r.ratio_ci_kind.unwrap();
        assert_eq!((ck.ratio, ck.low, ck.high), (e.ratio.point.kind, e.ratio.low.kind, e.ratio.high.kind));
        assert_eq!(r.ratio_kind, Some(e.ratio.point.kind));
        kinds.extend([ck.ratio, ck.low, ck.high].map(|k| format!("{k:?}")));
        // a lower bound prints at or below itself
        if e.ratio.point.kind == BoundKind::Greater {
            let printed: f64 =
                r.ratio_display.trim_start_matches("> ").trim_end_matches('×').parse().unwrap();
            assert!(printed <= e.ratio.point.value, "{} {}", r.ratio_display, e.ratio.point.value);
        }
    }
    assert!(kinds.contains("Exact") && kinds.contains("Greater"), "both kinds occur: {kinds:?}");
    let seeds = s.seeds.as_ref().unwrap();
    assert_eq!(seeds.median_kind, Some(BoundKind::Exact));
    assert!(s.search.iter().all(|r| r.median_kind.is_some() && r.iqr_kind.is_some()));
    // p at the Monte-Carlo floor and its Holm value are bounds, printed "≤"
    let clip = s.ablations.iter().find(|r| r.config == "no_clip").unwrap();
    let e = clip.effects.as_ref().unwrap();
    assert_eq!(e.log_rank.extreme, 0, "the synthetic no_clip is at the floor");
    let h = e.holm.as_ref().unwrap();
    assert_eq!(h.log_rank_kind, BoundKind::AtMost);
    assert!(md.contains(&format!("≤ {}", polebench::doc::fmt::p_value(h.log_rank))), "{md}");
    assert!(!md.contains("≤1"), "one spelling of a bound");
    // the no_clip verdict: "reproduced" only where both ends show containment of 2.34
    let claim = clip.claim.as_ref().unwrap();
    let shows = |b: &polebench::stats::Bounded, below: bool| match b.kind {
        BoundKind::Exact => (b.value <= 2.34) == below,
        BoundKind::Less | BoundKind::AtMost => below && b.value <= 2.34,
        BoundKind::Greater | BoundKind::AtLeast => !below && b.value >= 2.34,
        BoundKind::Undetermined => false,
    };
    let contained = shows(&e.ratio.low, true) && shows(&e.ratio.high, false);
    assert!(claim.verdict != Verdict::Reproduced || contained, "{claim:?} {:?}", e.ratio);
    assert!(matches!(claim.verdict, Verdict::Reproduced | Verdict::EffectOnly), "{claim:?}");
    // the claim of no effect (no_adv_norm, write-up p 0.054) is judged by TOST
    let adv = s.ablations.iter().find(|r| r.config == "no_adv_norm").unwrap().claim.as_ref().unwrap();
    assert!(adv.is_null() && adv.equivalence.is_some());
    let tost = adv.equivalence.as_ref().unwrap();
    assert_eq!(adv.verdict == Verdict::Reproduced, tost.equivalent());
    assert!(md.contains("TOST p"), "{md}");
    // seed count: signs undetermined exactly where the ratio's interval contains 1
    let c = s.seed_count.as_ref().unwrap();
    let determined = c.sign_determined.as_ref().unwrap();
    for (a, &d) in c.ablations.iter().zip(determined) {
        let r = s.ablations.iter().find(|r| &r.config == a).unwrap();
        let ci = &r.effects.as_ref().unwrap().ratio;
        assert_eq!(d, !(ci.low.value <= 1.0 && 1.0 <= ci.high.value), "{a}");
        assert_eq!(md.contains(&format!("{a} undetermined")), !d, "{a}");
    }
    assert!(c.result.rows.iter().all(|r| r.ranking_kept_ties.unwrap() >= r.ranking_kept));
    assert!(md.contains("P(ranking kept, ties allowed)") && md.contains("Tie rule:"));
    // the write-up's no_bootstrap claim, judged on the greedy return
    let nb = s.ablations.iter().find(|r| r.config == "no_bootstrap").unwrap().claim.as_ref().unwrap();
    assert_eq!(nb.measure, Measure::GreedyReturnDiff);
    assert!(nb.study.is_some());
    assert!(md.contains("about 100 points of final performance"), "{md}");
    std::fs::remove_dir_all(dir).unwrap();
}
