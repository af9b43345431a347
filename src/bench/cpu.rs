//! The process's CPU clock: user + system seconds from `getrusage`, of this process (all its
//! threads) or of the children it has waited for. `reproduce` reads both around each stage (a
//! stage runs here or as a child); `bench import` reads this process's around each profile.

/// User + system CPU seconds so far of this process, every thread (`RUSAGE_SELF`); `None` where
/// `getrusage` fails.
pub fn process_seconds() -> Option<f64> {
    rusage_seconds(libc::RUSAGE_SELF)
}

/// User + system CPU seconds of every child this process has waited for (`RUSAGE_CHILDREN`).
pub fn children_seconds() -> Option<f64> {
    rusage_seconds(libc::RUSAGE_CHILDREN)
}

fn rusage_seconds(who: libc::c_int) -> Option<f64> {
    // SAFETY: an all-zero rusage is a valid value of this plain C struct.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage writes one rusage into the struct this frame owns.
    (unsafe { libc::getrusage(who, &mut u) } == 0).then(|| {
        let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
        tv(u.ru_utime) + tv(u.ru_stime)
    })
}

#[cfg(test)]
mod tests {
    /// utime + stime of this process from `/proc/self/stat` (clock ticks, 100 per second on
    /// Linux): the kernel's other report of the same accounting, and what `bench import` read
    /// before this clock.
    fn proc_stat_seconds() -> Option<f64> {
        let text = std::fs::read_to_string("/proc/self/stat").ok()?;
        let rest = &text[text.rfind(')')? + 2..];
        let f: Vec<&str> = rest.split_whitespace().collect();
        Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0)
    }

    #[test]
    fn the_process_clock_agrees_with_proc_stat_and_counts_this_threads_work() {
        let thread0 = crate::ppo::bench::thread_cpu_seconds().unwrap();
        let before = super::process_seconds().unwrap();
        // About 50 ms of arithmetic on this thread, so both clocks move by more than a tick.
        let mut x = 1.0f64;
        while crate::ppo::bench::thread_cpu_seconds().unwrap() - thread0 < 0.05 {
            for _ in 0..10_000 {
                x = std::hint::black_box(x * 1.000_000_1 + 1e-9);
            }
        }
        let after = super::process_seconds().unwrap();
        let thread = crate::ppo::bench::thread_cpu_seconds().unwrap() - thread0;
        let stat = proc_stat_seconds().unwrap();
        // The process's clock covers this thread's (and any other thread's) time.
        assert!(after - before >= thread - 0.01, "process {} s < thread {thread} s", after - before);
        // /proc/self/stat truncates the same count to whole ticks (read after `after`).
        assert!((stat - after).abs() <= 0.05, "/proc/self/stat {stat} s, getrusage {after} s");
        assert!(super::children_seconds().is_some_and(|c| c >= 0.0));
    }
}
