//! The clocks a measurement is read next to: the process's CPU clock (user + system seconds from
//! `getrusage`, of this process and all its threads, or of the children it has waited for), one
//! thread's CPU clock, and the machine's load average. `reproduce` reads the process clocks
//! around each stage (a stage runs here or as a child); `bench import` reads this process's
//! around each profile; every benchmark prints the load average it ran under.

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

/// Where [`load_average`] reads from instead of /proc/loadavg when set: a file in the same format.
/// For tests, which must see a busy (or an idle) machine whatever the real load is.
pub const LOADAVG_FILE_VAR: &str = "POLEBENCH_LOADAVG_FILE";

/// The 1-, 5- and 15-minute load averages, when the system exposes them (from /proc/loadavg, or
/// the file [`LOADAVG_FILE_VAR`] names).
pub fn load_average() -> Option<[f64; 3]> {
    let path = std::env::var_os(LOADAVG_FILE_VAR).unwrap_or_else(|| "/proc/loadavg".into());
    let text = std::fs::read_to_string(path).ok()?;
    let mut it = text.split_whitespace().map(|v| v.parse::<f64>().ok());
    Some([it.next()??, it.next()??, it.next()??])
}

/// Seconds this thread has been on a CPU (`CLOCK_THREAD_CPUTIME_ID`), so that figures taken on
/// a shared machine can be read next to the time the work really had. This clock includes the
/// running time slice; `/proc/thread-self/schedstat` (used before) only advances at scheduler
/// events, so a block of a few milliseconds could read as zero.
pub fn thread_cpu_seconds() -> Option<f64> {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec; the call only writes it.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    (rc == 0).then_some(t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9)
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
        let thread0 = crate::clock::thread_cpu_seconds().unwrap();
        let before = super::process_seconds().unwrap();
        // About 50 ms of arithmetic on this thread, so both clocks move by more than a tick.
        let mut x = 1.0f64;
        while crate::clock::thread_cpu_seconds().unwrap() - thread0 < 0.05 {
            for _ in 0..10_000 {
                x = std::hint::black_box(x * 1.000_000_1 + 1e-9);
            }
        }
        let after = super::process_seconds().unwrap();
        let thread = crate::clock::thread_cpu_seconds().unwrap() - thread0;
        let stat = proc_stat_seconds().unwrap();
        // The process's clock covers this thread's (and any other thread's) time.
        assert!(after - before >= thread - 0.01, "process {} s < thread {thread} s", after - before);
        // /proc/self/stat truncates the same count to whole ticks (read after `after`).
        assert!((stat - after).abs() <= 0.05, "/proc/self/stat {stat} s, getrusage {after} s");
        assert!(super::children_seconds().is_some_and(|c| c >= 0.0));
    }
}
