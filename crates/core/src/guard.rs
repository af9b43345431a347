//! The load guard: training refuses to start when the machine is already busy, because a study
//! run on a loaded machine measures the other jobs as much as itself (wall-clock figures) and
//! slows everyone. The limit is on the 1-minute load average, by default half the cores
//! (`std::thread::available_parallelism`); the refusal names the load and the busiest process.
//!
//! The busiest process is found by sampling: /proc/<pid>/stat is read twice, 200 ms apart, and
//! the process whose utime + stime grew most is named with its share of one core over that
//! window. (Cumulative CPU time would name whatever has run longest, e.g. an idle daemon started
//! days ago, rather than what is loading the machine now.)

use crate::{Error, Result};
use std::collections::BTreeMap;
use std::time::Duration;

/// Bytes of memory the kernel says are available to a new allocation without swapping
/// (`MemAvailable` in /proc/meminfo), if it says.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// How the load limit was chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    pub max_load: f64,
    /// true when the limit is the default (half the cores), for the message.
    pub default: bool,
}

impl Limit {
    /// `--max-load` if given, else half the available cores.
    pub fn new(max_load: Option<f64>) -> Result<Self> {
        match max_load {
            Some(l) if l.is_finite() && l > 0.0 => Ok(Limit { max_load: l, default: false }),
            Some(l) => Err(Error::invalid(
                "--max-load",
                format!("must be a positive number, got {}", crate::fmt::num(l)),
            )),
            None => Ok(Limit { max_load: default_limit(), default: true }),
        }
    }
}

/// Half the cores this process may use.
pub fn default_limit() -> f64 {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1) as f64 / 2.0
}

/// The process that used the most CPU over the sampling window.
#[derive(Clone, Debug, PartialEq)]
pub struct Busiest {
    pub pid: u32,
    pub name: String,
    /// Share of one core over the window (1.0 = one core fully busy).
    pub cores: f64,
}

/// Refuse (an `InvalidInput` error naming load, limit and busiest process) if `load1` exceeds
/// the limit. `busiest` is only called on refusal, since sampling takes 200 ms.
pub fn check(load1: f64, limit: Limit, busiest: impl FnOnce() -> Option<Busiest>) -> Result<()> {
    if load1 <= limit.max_load {
        return Ok(());
    }
    let who = match busiest() {
        Some(b) => {
            format!("busiest process: pid {} ({}) using {:.0}% of a core", b.pid, b.name, 100.0 * b.cores)
        }
        None => "busiest process: unknown (could not read /proc)".to_string(),
    };
    let how = if limit.default { " (default: half the cores)" } else { "" };
    Err(Error::invalid(
        "--max-load",
        format!(
            "1-minute load average {load1:.2} is above the limit {:.2}{how}; {who}; wait, or pass --max-load L or --ignore-load",
            limit.max_load
        ),
    ))
}

/// The guard as the commands use it: read /proc/loadavg and check it (no-op if `ignore`).
/// Returns the load average read (None if /proc/loadavg is unreadable, which does not refuse).
pub fn guard(limit: Limit, ignore: bool) -> Result<Option<[f64; 3]>> {
    let load = crate::clock::load_average();
    if !ignore {
        if let Some(l) = load {
            check(l[0], limit, || busiest_process(Duration::from_millis(200)))?;
        }
    }
    Ok(load)
}

/// The guard for a pipeline whose own stages are the load it will create (`reproduce`): the
/// machine is checked once, before anything trains. A build that has just finished keeps the
/// 1-minute average above the limit for about a minute after it ends, so this waits up to
/// `max_wait` for the average to fall to the limit (calling `waiting` once with the load it
/// saw), then refuses exactly as [`guard`] does.
pub fn wait_then_guard(
    limit: Limit,
    ignore: bool,
    max_wait: Duration,
    mut waiting: impl FnMut(f64),
) -> Result<Option<[f64; 3]>> {
    let start = std::time::Instant::now();
    let mut told = false;
    loop {
        match crate::clock::load_average() {
            Some(l) if !ignore && l[0] > limit.max_load && start.elapsed() < max_wait => {
                if !told {
                    waiting(l[0]);
                    told = true;
                }
                std::thread::sleep(Duration::from_secs(5));
            }
            _ => return guard(limit, ignore),
        }
    }
}

/// utime + stime (clock ticks) and name of every process in /proc.
fn cpu_ticks() -> BTreeMap<u32, (String, u64)> {
    let mut out = BTreeMap::new();
    let Ok(dir) = std::fs::read_dir("/proc") else { return out };
    for entry in dir.flatten() {
        let Some(pid) = entry.file_name().to_str().and_then(|s| s.parse::<u32>().ok()) else { continue };
        let Ok(text) = std::fs::read_to_string(entry.path().join("stat")) else { continue };
        if let Some(parsed) = parse_stat(&text) {
            out.insert(pid, parsed);
        }
    }
    out
}

/// (comm, utime + stime) from one /proc/<pid>/stat line. The name is in parentheses and may
/// itself contain spaces and parentheses, so the fields are counted from the last ')'.
pub fn parse_stat(text: &str) -> Option<(String, u64)> {
    let open = text.find('(')?;
    let close = text.rfind(')')?;
    let name = text.get(open + 1..close)?.to_string();
    // after ')': field 3 (state) is index 0; utime is field 14, stime field 15
    let rest: Vec<&str> = text.get(close + 1..)?.split_whitespace().collect();
    let utime: u64 = rest.get(11)?.parse().ok()?;
    let stime: u64 = rest.get(12)?.parse().ok()?;
    Some((name, utime + stime))
}

/// Sample CPU use over `window` and return the process that used most.
pub fn busiest_process(window: Duration) -> Option<Busiest> {
    let before = cpu_ticks();
    std::thread::sleep(window);
    let after = cpu_ticks();
    // Linux reports in USER_HZ, which is 100 on every mainstream configuration.
    let hz = 100.0;
    after
        .iter()
        .filter_map(|(pid, (name, t1))| {
            let (_, t0) = before.get(pid)?;
            Some((*pid, name.clone(), t1.saturating_sub(*t0)))
        })
        .max_by_key(|&(pid, _, d)| (d, std::cmp::Reverse(pid)))
        .map(|(pid, name, d)| Busiest { pid, name, cores: d as f64 / hz / window.as_secs_f64() })
}

#[cfg(test)]
mod tests {

    #[test]
    fn waiting_guard_passes_at_once_below_the_limit_and_honours_ignore() {
        let roomy = Limit { max_load: 1e9, default: false };
        let mut waited = false;
        assert!(wait_then_guard(roomy, false, Duration::from_secs(60), |_| waited = true).is_ok());
        assert!(!waited, "a load below the limit must not wait");
        let tight = Limit { max_load: 1e-12, default: false };
        assert!(wait_then_guard(tight, true, Duration::from_secs(60), |_| waited = true).is_ok());
        assert!(!waited, "--ignore-load must not wait");
    }

    use super::*;

    #[test]
    fn refuses_above_limit_with_load_and_process() {
        let limit = Limit { max_load: 1.0, default: true };
        let fake = || Some(Busiest { pid: 42, name: "hog (x)".into(), cores: 0.97 });
        let e = check(3.25, limit, fake).unwrap_err().to_string();
        assert!(
            e.contains("3.25") && e.contains("1.00") && e.contains("pid 42 (hog (x))") && e.contains("97%"),
            "{e}"
        );
        assert!(e.contains("--ignore-load"));
        // at or below the limit it starts, and never samples processes
        assert!(check(1.0, limit, || panic!("sampled")).is_ok());
        assert!(check(0.2, limit, || panic!("sampled")).is_ok());
    }

    #[test]
    fn limit_flags() {
        assert_eq!(Limit::new(Some(2.5)).unwrap(), Limit { max_load: 2.5, default: false });
        assert!(Limit::new(Some(-1.0)).is_err());
        assert!(Limit::new(Some(f64::NAN)).is_err());
        assert!(Limit::new(None).unwrap().max_load >= 0.5);
    }

    #[test]
    fn parses_stat_lines_with_awkward_names() {
        let line = "1234 (a (b) c) R 1 1234 1234 0 -1 4194560 100 0 0 0 250 17 0 0 20 0 1 0 100 0 0";
        assert_eq!(parse_stat(line), Some(("a (b) c".to_string(), 267)));
        assert_eq!(parse_stat("garbage"), None);
        // this process exists and is readable
        let own = std::fs::read_to_string("/proc/self/stat").unwrap();
        assert!(parse_stat(&own).is_some());
    }
}
