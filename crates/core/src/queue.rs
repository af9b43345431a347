//! One work queue, longest expected first: each worker takes the next job whenever it finishes
//! one. The study's runner trains its runs on it and the leaderboard measures its members on it.
//! A rayon `par_iter` over the jobs instead hands each thread contiguous pieces that it runs to
//! the end unsplit, so the thread that drew the long jobs finishes long after the others (in
//! main's full reproduce one study worker sat idle for the last 29 s of 88 s, and the
//! leaderboard's thread holding the zoo's five 256×256 DQN networks ran 23 s of 54 s alone).
//! The order changes only when each job finishes, never what it returns: results are indexed by
//! job, not by completion.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Indices `0..costs.len()` longest first; equal costs keep their order.
pub fn longest_first(costs: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]));
    order
}

/// When a job ran: seconds from the start of the queue, and its wall time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slot {
    pub start_s: f64,
    pub wall_s: f64,
}

/// Where the rayon work nested in a job runs.
pub enum Nested<'p> {
    /// The workers are threads of this pool, and a job's rayon work may be stolen by any of
    /// them that is idle (the study: a run's own parallel pieces use the whole pool once the
    /// queue is empty).
    Shared(&'p rayon::ThreadPool),
    /// Each worker is a thread with a one-thread pool of its own, so a job's rayon work stays on
    /// its worker (the leaderboard: a member's slot is then its own time, not also that of
    /// pieces of other members its thread stole while waiting).
    Own,
}

/// `work(i)` for every `i` in `order`, by `workers` workers taking the next index from one
/// queue, nested rayon work placed as `nested` says. Once `stop` holds for a result, no worker
/// starts another job (those running finish). Returns each result with its slot, indexed by
/// `i` (not by order); an index in `0..len` that was not run gets `None`.
pub fn run<T: Send>(
    order: &[usize],
    workers: usize,
    len: usize,
    nested: Nested,
    work: impl Fn(usize) -> T + Sync,
    stop: impl Fn(&T) -> bool + Sync,
) -> Vec<Option<(T, Slot)>> {
    let t0 = Instant::now();
    let next = AtomicUsize::new(0);
    let stopped = AtomicBool::new(false);
    let done: Mutex<Vec<Option<(T, Slot)>>> = Mutex::new((0..len).map(|_| None).collect());
    let worker = |own: Option<rayon::ThreadPool>| {
        while !stopped.load(Ordering::SeqCst) {
            let Some(&i) = order.get(next.fetch_add(1, Ordering::Relaxed)) else { return };
            let start = t0.elapsed().as_secs_f64();
            let r = match &own {
                Some(pool) => pool.install(|| work(i)),
                None => work(i),
            };
            let slot = Slot { start_s: start, wall_s: t0.elapsed().as_secs_f64() - start };
            if stop(&r) {
                stopped.store(true, Ordering::SeqCst);
            }
            if let Ok(mut d) = done.lock() {
                d[i] = Some((r, slot));
            }
        }
    };
    match nested {
        Nested::Shared(pool) => pool.scope(|s| {
            for _ in 0..workers.max(1) {
                s.spawn(|_| worker(None));
            }
        }),
        // Without a pool of its own (the OS refused a thread) a job's work runs where it is.
        Nested::Own => std::thread::scope(|s| {
            for _ in 0..workers.max(1) {
                s.spawn(|| worker(rayon::ThreadPoolBuilder::new().num_threads(1).build().ok()));
            }
        }),
    }
    done.into_inner().unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn never<T>(_: &T) -> bool {
        false
    }

    #[test]
    fn longest_first_is_a_stable_descending_order() {
        assert_eq!(longest_first(&[1.0, 3.0, 2.0, 3.0, 0.5]), vec![1, 3, 2, 0, 4]);
        assert_eq!(longest_first(&[]), Vec::<usize>::new());
    }

    #[test]
    fn the_queue_runs_every_listed_index_once_and_returns_results_by_index() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for nested in [Nested::Own, Nested::Shared(&pool)] {
            let calls = AtomicUsize::new(0);
            let work = |i| {
                calls.fetch_add(1, Ordering::Relaxed);
                i * 10
            };
            let out = run(&[2, 0, 3], 2, 5, nested, work, never);
            assert_eq!(calls.load(Ordering::Relaxed), 3);
            let values: Vec<Option<usize>> = out.iter().map(|o| o.as_ref().map(|(v, _)| *v)).collect();
            assert_eq!(values, [Some(0), None, Some(20), Some(30), None]);
        }
    }

    #[test]
    fn the_queue_starts_jobs_in_its_order_on_one_worker() {
        let sleepy = |i| {
            std::thread::sleep(std::time::Duration::from_millis(2));
            i
        };
        let out = run(&[1, 2, 0], 1, 3, Nested::Own, sleepy, never);
        let starts: Vec<f64> = out.iter().map(|o| o.as_ref().unwrap().1.start_s).collect();
        assert!(starts[1] < starts[2] && starts[2] < starts[0], "{starts:?}");
    }

    #[test]
    fn with_two_workers_each_job_is_taken_exactly_once() {
        // Which worker takes a job, and in which order two concurrent takes count, depends on
        // the scheduler (the order itself is tested on one worker above).
        let costs = [5.0, 6.0, 40.0, 7.0, 1.0];
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for nested in [Nested::Own, Nested::Shared(&pool)] {
            let taken = AtomicUsize::new(0);
            let work = |_| taken.fetch_add(1, Ordering::SeqCst);
            let out = run(&longest_first(&costs), 2, costs.len(), nested, work, never);
            let mut ranks: Vec<usize> = out.iter().map(|o| o.as_ref().unwrap().0).collect();
            ranks.sort_unstable();
            assert_eq!(ranks, [0, 1, 2, 3, 4]);
        }
    }

    #[test]
    fn after_a_stopping_result_no_job_starts() {
        // One worker: the jobs before the failing one ran, the failing one is returned, none after.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        for nested in [Nested::Own, Nested::Shared(&pool)] {
            let out =
                run(&[3, 1, 0, 2], 1, 4, nested, |i| if i == 1 { Err(i) } else { Ok(i) }, Result::is_err);
            let got: Vec<Option<Result<usize, usize>>> = out.into_iter().map(|o| o.map(|(r, _)| r)).collect();
            assert_eq!(got, [None, Some(Err(1)), None, Some(Ok(3))]);
        }
    }

    #[test]
    fn nested_rayon_work_runs_where_the_mode_says() {
        // Shared: a job's rayon work runs on the given pool's threads; Own: on a one-thread
        // pool of the worker's, never on the caller's global pool.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let threads = || rayon::current_num_threads();
        let shared = run(&[0, 1], 2, 2, Nested::Shared(&pool), |_| threads(), never);
        assert!(shared.iter().all(|o| o.as_ref().unwrap().0 == 2), "{shared:?}");
        let own = run(&[0, 1], 2, 2, Nested::Own, |_| threads(), never);
        assert!(own.iter().all(|o| o.as_ref().unwrap().0 == 1), "{own:?}");
    }
}
