//! The order the leaderboard measures its members in: one queue, longest expected first, each
//! worker taking the next member whenever it finishes one (as the study's runner does for
//! runs). A rayon `par_iter` over the members in family order instead split them into two
//! contiguous halves, so the thread holding the zoo's five 256×256 DQN networks (23 s of the
//! 54 s of profile time in main's full reproduce) finished long after the other. The order
//! changes only when each profile is measured, never what it holds: every profile is
//! deterministic on its own, and results are returned in the members' order.

use crate::control::{Action, Controller};
use crate::plant::State;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// A profile's controller calls and states, roughly (a full default profile of a discrete
/// policy: 18 524 calls carrying about 1.5 M states). Only the ratio matters: it weighs a
/// controller's per-call overhead against its per-state cost.
const CALLS: f64 = 18_500.0;
const STATES: f64 = 1.5e6;
/// States per call of the probe's batched calls (the profile's lockstep batches are of this order).
const BATCH: usize = 256;

/// The fastest of `reps` calls of `c` on `states` (seconds).
fn fastest_call(c: &dyn Controller, states: &[State], reps: usize) -> f64 {
    let mut out = vec![Action::Discrete(0); states.len()];
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            // A failing controller fails in its profile, where the error is reported.
            let _ = c.act_batch(states, &mut out);
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The expected wall time of `c`'s profile, from a probe of a few milliseconds: its fastest
/// single-state call and its fastest batched call, weighted by a profile's calls and states.
/// An estimate for ordering only; nothing it returns is reported as a measurement.
pub fn expected_cost(c: &dyn Controller, start: &State) -> f64 {
    let batch: Vec<State> = (0..BATCH)
        .map(|i| {
            let f = i as f64 / BATCH as f64;
            [start[0] * f, start[1] * (1.0 - f), start[2] * f, start[3]]
        })
        .collect();
    let one = fastest_call(c, &batch[..1], 5);
    let many = fastest_call(c, &batch, 3);
    CALLS * one + STATES * many / BATCH as f64
}

/// Indices `0..costs.len()` longest first; equal costs keep their order.
pub fn longest_first(costs: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]));
    order
}

/// When a member ran: seconds from the start of the queue, and its wall time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slot {
    pub start_s: f64,
    pub wall_s: f64,
}

/// `work(i)` for every `i` in `order`, by `workers` workers taking the next index from one
/// queue. Each worker runs its members in a one-thread rayon pool of its own, so the rayon work
/// nested in `work` (a profile's batches) stays on that worker: a member's slot is then its own
/// time, not also that of pieces of other members its thread stole while waiting, and the
/// queue's order is the order the cores work in. Returns each result with its slot, indexed by
/// `i` (not by order); an index not in `order` gets `None`.
pub fn run<T: Send>(
    order: &[usize],
    workers: usize,
    len: usize,
    work: impl Fn(usize) -> T + Sync,
) -> Vec<Option<(T, Slot)>> {
    let t0 = Instant::now();
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<Option<(T, Slot)>>> = Mutex::new((0..len).map(|_| None).collect());
    let worker = || {
        let own = rayon::ThreadPoolBuilder::new().num_threads(1).build().ok();
        while let Some(&i) = order.get(next.fetch_add(1, Ordering::Relaxed)) {
            let start = t0.elapsed().as_secs_f64();
            // Without a pool of its own (the OS refused a thread) the work runs where it is.
            let r = match &own {
                Some(pool) => pool.install(|| work(i)),
                None => work(i),
            };
            let slot = Slot { start_s: start, wall_s: t0.elapsed().as_secs_f64() - start };
            if let Ok(mut d) = done.lock() {
                d[i] = Some((r, slot));
            }
        }
    };
    std::thread::scope(|s| {
        for _ in 0..workers.max(1) {
            s.spawn(worker);
        }
    });
    done.into_inner().unwrap_or_else(|e| e.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn longest_first_is_a_stable_descending_order() {
        assert_eq!(longest_first(&[1.0, 3.0, 2.0, 3.0, 0.5]), vec![1, 3, 2, 0, 4]);
        assert_eq!(longest_first(&[]), Vec::<usize>::new());
    }

    #[test]
    fn the_queue_runs_every_listed_index_once_and_returns_results_by_index() {
        let calls = AtomicUsize::new(0);
        let out = run(&[2, 0, 3], 2, 5, |i| {
            calls.fetch_add(1, Ordering::Relaxed);
            i * 10
        });
        assert_eq!(calls.load(Ordering::Relaxed), 3);
        let values: Vec<Option<usize>> = out.iter().map(|o| o.as_ref().map(|(v, _)| *v)).collect();
        assert_eq!(values, [Some(0), None, Some(20), Some(30), None]);
    }

    #[test]
    fn the_queue_starts_members_in_its_order_on_one_worker() {
        let out = run(&[1, 2, 0], 1, 3, |i| {
            std::thread::sleep(std::time::Duration::from_millis(2));
            i
        });
        let starts: Vec<f64> = out.iter().map(|o| o.as_ref().unwrap().1.start_s).collect();
        assert!(starts[1] < starts[2] && starts[2] < starts[0], "{starts:?}");
    }

    #[test]
    fn with_two_workers_each_job_is_taken_exactly_once() {
        // Which worker takes a job, and in which order two concurrent takes count, depends on
        // the scheduler (the order itself is tested on one worker above).
        let costs = [5.0, 6.0, 40.0, 7.0, 1.0];
        let taken = AtomicUsize::new(0);
        let out = run(&longest_first(&costs), 2, costs.len(), |_| taken.fetch_add(1, Ordering::SeqCst));
        let mut ranks: Vec<usize> = out.iter().map(|o| o.as_ref().unwrap().0).collect();
        ranks.sort_unstable();
        assert_eq!(ranks, [0, 1, 2, 3, 4]);
    }
}
