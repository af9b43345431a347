//! `polebench bench scaling`: how each stage's cost grows with its work — one training run
//! against its budget and its network width, the study against its worker count, `compare`
//! against its region-of-attraction grid and its number of checkpoints, and the plant against
//! the number of environments stepped together. Every figure is measured in the run that
//! prints it, with the machine, the load average before and after, and the date beside it.
//! `--quick` runs the same table on tiny work (a test checks its shape, never its timings).

use crate::compare::{self, Options, StochasticOptions};
use polebench_core::clock::load_average;
use polebench_core::clock::thread_cpu_seconds;
use polebench_core::rng::{stream, Stream};
use polebench_core::Result;
use polebench_doc::{fmt, Doc, Table};
use polebench_learn::policy::PolicyFile;
use polebench_learn::ppo::{train, Config, Policy};
use polebench_measure::roa::RoaOptions;
use polebench_plants::cartpole::batch::{Autoreset, Batch, ChaChaStarts, StepOut};
use rand::RngCore;
use serde::Serialize;
use std::time::Instant;

/// The work each row does.
#[derive(Clone, Debug, Serialize)]
pub struct Plan {
    pub quick: bool,
    /// One discrete run per budget (env steps).
    pub budgets: Vec<u64>,
    /// One discrete run per hidden width (two layers of it), at `width_budget` steps.
    pub widths: Vec<usize>,
    pub width_budget: u64,
    /// The study rows: `study_runs` runs of `study_budget` steps on 1 and on 2 worker threads.
    pub study_runs: u64,
    pub study_budget: u64,
    /// compare: ROA points per axis, each with `checkpoints[0]` policies, then each checkpoint
    /// count at `grids[1]`.
    pub grids: Vec<u32>,
    pub checkpoints: Vec<usize>,
    /// The policy compare evaluates (copied per checkpoint) is trained for this many steps.
    pub compare_budget: u64,
    /// Environments stepped together, each for about `env_seconds`.
    pub envs: Vec<usize>,
    pub env_seconds: f64,
}

impl Plan {
    /// The table: budgets 37.5k–300k, widths 32–128, grids 26²–101², 4 and 16 checkpoints.
    pub fn full() -> Plan {
        Plan {
            quick: false,
            budgets: vec![37_500, 75_000, 150_000, 300_000],
            widths: vec![32, 64, 128],
            width_budget: 150_000,
            study_runs: 4,
            study_budget: 150_000,
            grids: vec![26, 51, 101],
            checkpoints: vec![4, 16],
            compare_budget: 150_000,
            envs: vec![1, 8, 256],
            env_seconds: 1.0,
        }
    }

    /// The same rows on tiny work: seconds in all, for a test of the table's shape.
    pub fn quick() -> Plan {
        Plan {
            quick: true,
            budgets: vec![1024, 2048, 3072, 4096],
            width_budget: 1024,
            study_runs: 2,
            study_budget: 1024,
            grids: vec![3, 4, 5],
            compare_budget: 1024,
            env_seconds: 0.01,
            ..Plan::full()
        }
    }
}

/// The machine the figures were taken on.
#[derive(Clone, Debug, Serialize)]
pub struct Machine {
    /// `model name` from /proc/cpuinfo.
    pub cpu: String,
    /// The instruction set the f32 arithmetic runs on ([`polebench_learn::nn::isa::isa`]).
    pub isa: &'static str,
    pub cores: usize,
    /// When the benchmark ran, in coordinated universal time (ISO 8601, `YYYY-MM-DDTHH:MMZ`).
    pub date: String,
}

impl Machine {
    pub fn this() -> Machine {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|t| {
                t.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split_once(':'))
                    .map(|(_, v)| v.trim().to_string())
            })
            .unwrap_or_else(|| "unknown CPU".into());
        Machine {
            cpu,
            isa: polebench_learn::nn::isa::isa(),
            cores: polebench_study::sequence::default_jobs(),
            date: utc_now(),
        }
    }
}

/// One training run's time.
#[derive(Clone, Debug, Serialize)]
pub struct RunTime {
    pub budget: u64,
    pub width: usize,
    pub wall_s: f64,
    /// On-CPU time of the training thread (differs from wall on a shared machine).
    pub cpu_s: Option<f64>,
    pub update_s: f64,
}

/// The study rows: `runs` runs on `jobs` worker threads.
#[derive(Clone, Debug, Serialize)]
pub struct StudyTime {
    pub jobs: usize,
    pub runs: u64,
    pub wall_s: f64,
    /// Mean wall time of one run while `jobs` runs share the machine.
    pub per_run_wall_s: f64,
    /// Mean on-CPU time of one run.
    pub per_run_cpu_s: Option<f64>,
}

/// One `compare` of `checkpoints` policies on a `grid`² ROA grid.
#[derive(Clone, Debug, Serialize)]
pub struct CompareTime {
    pub grid: u32,
    pub checkpoints: usize,
    pub wall_s: f64,
    /// The region-of-attraction phase: only the maps' assembly since the grid's episodes run in
    /// the profiles' batches (`profile_s`).
    pub roa_s: f64,
    /// The robustness profiles, the grid's episodes and the critical bisections with them.
    pub profile_s: f64,
    pub threads: usize,
}

/// `envs` environments stepped together by one [`Batch`] on one thread.
#[derive(Clone, Debug, Serialize)]
pub struct EnvRate {
    pub envs: usize,
    pub steps_per_s: f64,
}

/// Everything `bench scaling` measured.
#[derive(Clone, Debug, Serialize)]
pub struct Scaling {
    pub plan: Plan,
    pub machine: Machine,
    pub loadavg_start: Option<[f64; 3]>,
    pub loadavg_end: Option<[f64; 3]>,
    pub by_budget: Vec<RunTime>,
    pub by_width: Vec<RunTime>,
    pub study: Vec<StudyTime>,
    /// Why the study's speed-up at 2 jobs is not 2, from the figures above it.
    pub study_note: String,
    pub compare: Vec<CompareTime>,
    pub env: Vec<EnvRate>,
}

/// Measure every row of `plan`, in order, on this machine.
pub fn measure(plan: Plan) -> Result<Scaling> {
    let loadavg_start = load_average();
    let machine = Machine::this();
    let by_budget = plan.budgets.iter().map(|&b| run_time(b, 64)).collect::<Result<Vec<_>>>()?;
    let by_width = plan.widths.iter().map(|&w| run_time(plan.width_budget, w)).collect::<Result<Vec<_>>>()?;
    let study = [1, 2]
        .iter()
        .map(|&j| study_time(j, plan.study_runs, plan.study_budget))
        .collect::<Result<Vec<_>>>()?;
    let study_note = study_note(&study);
    let compare = compare_times(&plan)?;
    let env = plan.envs.iter().map(|&n| env_rate(n, plan.env_seconds)).collect::<Result<Vec<_>>>()?;
    Ok(Scaling {
        plan,
        machine,
        loadavg_start,
        loadavg_end: load_average(),
        by_budget,
        by_width,
        study,
        study_note,
        compare,
        env,
    })
}

/// The discrete defaults at `budget` steps and hidden width `width`, never stopping early.
fn config(budget: u64, width: usize) -> Config {
    Config { budget, hidden: vec![width, width], stop_at_threshold: false, ..Config::default() }
}

fn run_time(budget: u64, width: usize) -> Result<RunTime> {
    let c0 = thread_cpu_seconds();
    let r = train(&config(budget, width), 0)?;
    let cpu_s = c0.and_then(|a| thread_cpu_seconds().map(|b| b - a));
    Ok(RunTime { budget, width, wall_s: r.wall_s, cpu_s, update_s: r.timing.update_s })
}

/// One run's (wall, on-CPU) seconds.
type RunSample = (f64, Option<f64>);

/// `runs` seeds trained by `jobs` threads taking the next seed as they finish (as a study's
/// worker pool does).
fn study_time(jobs: usize, runs: u64, budget: u64) -> Result<StudyTime> {
    let next = std::sync::atomic::AtomicU64::new(0);
    let cfg = config(budget, 64);
    let start = Instant::now();
    let per_thread: Vec<Result<Vec<RunSample>>> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..jobs)
            .map(|_| {
                s.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let seed = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if seed >= runs {
                            return Ok(done);
                        }
                        let c0 = thread_cpu_seconds();
                        let r = train(&cfg, seed)?;
                        done.push((r.wall_s, c0.and_then(|a| thread_cpu_seconds().map(|b| b - a))));
                    }
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().expect("a training thread panicked")).collect()
    });
    let wall_s = start.elapsed().as_secs_f64();
    let all: Vec<RunSample> = per_thread.into_iter().collect::<Result<Vec<_>>>()?.concat();
    let n = all.len().max(1) as f64;
    let cpu: Option<f64> = all.iter().map(|r| r.1).sum();
    Ok(StudyTime {
        jobs,
        runs,
        wall_s,
        per_run_wall_s: all.iter().map(|r| r.0).sum::<f64>() / n,
        per_run_cpu_s: cpu.map(|c| c / n),
    })
}

/// Why 2 jobs are not twice as fast, read off the two study rows: runs waiting for a CPU
/// (wall above on-CPU time: other processes, or more threads than free cores), runs slower on
/// the CPU when two share the machine, or an odd run count. The cause of an on-CPU slow-down is
/// not measurable on a VM without hardware counters (this one's `perf stat` has none), so the
/// note states the figure and no cause.
pub fn study_note(rows: &[StudyTime]) -> String {
    let (Some(one), Some(two)) = (rows.iter().find(|r| r.jobs == 1), rows.iter().find(|r| r.jobs == 2))
    else {
        return String::new();
    };
    let speedup = one.wall_s / two.wall_s;
    let mut why = Vec::new();
    if let (Some(c1), Some(c2)) = (one.per_run_cpu_s, two.per_run_cpu_s) {
        let waited = 1.0 - c2 / two.per_run_wall_s;
        if waited > 0.05 {
            why.push(format!(
                "runs waited for a CPU {:.0} % of their wall time at 2 jobs (other processes on the cores)",
                100.0 * waited
            ));
        }
        let slower = c2 / c1 - 1.0;
        if slower > 0.05 {
            why.push(format!(
                "a run needed {:.0} % more on-CPU time beside a second one (cause not measured: the host's other tenants, shared cache or clock)",
                100.0 * slower
            ));
        }
    }
    if two.runs % 2 == 1 {
        why.push("an odd number of runs leaves one thread idle at the end".into());
    }
    if speedup >= 1.9 {
        format!("speed-up {speedup:.2}× at 2 jobs")
    } else if why.is_empty() {
        format!("speed-up {speedup:.2}× at 2 jobs; none of the measured causes (waiting, on-CPU slow-down) exceeds 5 %")
    } else {
        format!("speed-up {speedup:.2}× at 2 jobs: {}", why.join("; "))
    }
}

/// Options for `compare` on a `points`² grid: the defaults, or a few episodes each for `quick`.
fn compare_options(points: u32, quick: bool) -> Options {
    let mut o = Options { roa: RoaOptions::square(5.0, points), ..Options::default() };
    if quick {
        o.nominal_episodes = 2;
        o.widened_episodes = 2;
        o.widths.truncate(1);
        o.stochastic = StochasticOptions { episodes: 2, iterations: 2 };
    }
    o
}

/// compare on every grid with the first checkpoint count, then every further count on the
/// middle grid; the checkpoints are copies of one trained policy (each costs the same), as
/// policy files like those `compare` reads.
fn compare_times(plan: &Plan) -> Result<Vec<CompareTime>> {
    let trained = train(&config(plan.compare_budget, 64), 0)?.policy.expect("a trained policy");
    let lqr = polebench_control::lqr::reference_bang_bang();
    let mut cases: Vec<(u32, usize)> = plan.grids.iter().map(|&g| (g, plan.checkpoints[0])).collect();
    let mid = plan.grids[plan.grids.len() / 2];
    cases.extend(plan.checkpoints.iter().skip(1).map(|&k| (mid, k)));
    let mut out = Vec::new();
    for (grid, k) in cases {
        // As `compare` loads the study's checkpoints: policy files, whose greedy actions go
        // through the argmax screen where the CPU has AVX-512.
        let policies = (0..k)
            .map(|i| {
                let label = format!("copy {i}");
                let file = PolicyFile::from_checkpoint(
                    Policy { seed: i as u64, ..trained.clone() },
                    label.as_ref(),
                )?;
                Ok((label, file))
            })
            .collect::<Result<Vec<_>>>()?;
        let r = compare::run(&lqr, &policies, &compare_options(grid, plan.quick));
        out.push(CompareTime {
            grid,
            checkpoints: k,
            wall_s: r.timing.wall_s,
            roa_s: r.timing.phases.roa_s,
            profile_s: r.timing.phases.profile_s,
            threads: r.timing.threads,
        });
    }
    Ok(out)
}

/// `n` environments stepped together with random actions (resets by the batch, gymnasium's
/// next-step mode) for at least `seconds`, on this thread.
fn env_rate(n: usize, seconds: f64) -> Result<EnvRate> {
    let mut batch = Batch::new(n, ChaChaStarts::new(n, 0), Autoreset::NextStep);
    for i in 0..n {
        batch.reset(i);
    }
    let (mut obs, mut rew) = (vec![0.0f32; 4 * n], vec![0.0; n]);
    let (mut term, mut trunc) = (vec![false; n], vec![false; n]);
    let mut acts = vec![0u8; n];
    let mut rng = stream(0, Stream::Actions);
    let per_check = (65_536 / n).max(1);
    let (start, mut steps) = (Instant::now(), 0u64);
    loop {
        for _ in 0..per_check {
            let bits = rng.next_u64();
            for (k, a) in acts.iter_mut().enumerate() {
                *a = ((bits >> (k % 64)) & 1) as u8;
            }
            let out = StepOut {
                obs: &mut obs,
                reward: &mut rew,
                terminated: &mut term,
                truncated: &mut trunc,
                final_obs: None,
            };
            batch.step(&acts, out)?;
        }
        steps += (per_check * n) as u64;
        let el = start.elapsed().as_secs_f64();
        if el >= seconds {
            return Ok(EnvRate { envs: n, steps_per_s: steps as f64 / el });
        }
    }
}

impl Scaling {
    /// The Markdown the README's scaling table is pasted from.
    pub fn doc(&self) -> Doc {
        let m = &self.machine;
        let mut d = Doc::new();
        d.heading(3, "How cost grows (`polebench bench scaling`)");
        d.para(format!(
            "{}, {} core(s), f32 on {}; {}; load average {} at start, {} at end{}.",
            m.cpu,
            m.cores,
            m.isa,
            m.date,
            fmt::loadavg(self.loadavg_start),
            fmt::loadavg(self.loadavg_end),
            if self.plan.quick { "; **--quick: tiny work, the timings mean nothing**" } else { "" }
        ));
        let mut t = Table::new(["one discrete run", "wall s", "on-CPU s", "update s", "µs per env step"]);
        for r in self.by_budget.iter().chain(&self.by_width) {
            t.row([
                format!("{} steps, hidden {}×2", r.budget, r.width),
                format!("{:.3}", r.wall_s),
                fmt::fixed(r.cpu_s, 3),
                format!("{:.3}", r.update_s),
                format!("{:.2}", 1e6 * r.wall_s / r.budget as f64),
            ]);
        }
        d.table(t);
        let mut t = Table::new(["study", "wall s", "speed-up", "per-run wall s", "per-run on-CPU s"]);
        let base = self.study.first().map_or(f64::NAN, |s| s.wall_s);
        for s in &self.study {
            t.row([
                format!("{} runs × {} steps, --jobs {}", s.runs, self.plan.study_budget, s.jobs),
                format!("{:.3}", s.wall_s),
                format!("{:.2}×", base / s.wall_s),
                format!("{:.3}", s.per_run_wall_s),
                fmt::fixed(s.per_run_cpu_s, 3),
            ]);
        }
        d.table(t);
        d.para(self.study_note.clone());
        let mut t = Table::new(["compare", "wall s", "profiles + ROA grid s", "threads"]);
        for c in &self.compare {
            t.row([
                format!("{}² grid, {} checkpoints", c.grid, c.checkpoints),
                format!("{:.3}", c.wall_s),
                format!("{:.3}", c.profile_s + c.roa_s),
                c.threads.to_string(),
            ]);
        }
        d.table(t);
        let mut t = Table::new(["environments stepped together", "steps/s (one thread)"]);
        for e in &self.env {
            t.row([e.envs.to_string(), format!("{:.0}", e.steps_per_s)]);
        }
        d.table(t);
        d.para("compare's checkpoints are copies of one policy trained at the default budget (seed 0), so each costs the same; study rows train seeds 0, 1, … on worker threads that take the next seed as they finish.");
        d
    }
}

/// The current time in coordinated universal time, ISO 8601 to the minute
/// (`YYYY-MM-DDTHH:MMZ`; the civil date from the days since 1970).
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    let (y, mo, d) = civil_from_days(days);
    format!("{y:04}-{mo:02}-{d:02}T{:02}:{:02}Z", rem / 3600, rem % 3600 / 60)
}

/// Days since the first of January 1970 to (year, month, day), proleptic Gregorian (Howard
/// Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates_match_known_days() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_803), (2026, 12, 16));
    }

    #[test]
    fn the_study_note_names_what_was_measured() {
        let row = |jobs, wall_s, per_run_wall_s, cpu| StudyTime {
            jobs,
            runs: 4,
            wall_s,
            per_run_wall_s,
            per_run_cpu_s: Some(cpu),
        };
        let note = study_note(&[row(1, 4.0, 1.0, 1.0), row(2, 3.0, 1.5, 1.2)]);
        assert!(note.starts_with("speed-up 1.33× at 2 jobs:"), "{note}");
        assert!(note.contains("waited for a CPU 20 %") && note.contains("20 % more on-CPU time"), "{note}");
        let note = study_note(&[row(1, 4.0, 1.0, 1.0), row(2, 2.0, 1.0, 1.0)]);
        assert_eq!(note, "speed-up 2.00× at 2 jobs");
    }
}
