//! The engine under [`super::lockstep::bisect`]: every search of one controller advances on its
//! own clock inside one batch. All live episodes of all searches go to the controller in one
//! `act_batch` call per step; when a search's test is decided its next test's episodes join the
//! batch at the next step, without waiting for the other searches' 500-step rounds. Five things
//! cut the work without touching a figure:
//!
//! - **Shared episodes.** The opening tests of many searches are the same episode (every scale
//!   factor at 1, the full force, no delay, σ = 0, a push of 0: the nominal plant from the
//!   same start, no random draw). Identical episodes started together run once and count for
//!   every test that asked for them.
//! - **Settled failures.** A bisection's midpoint test that has already lost more than
//!   `episodes − need` episodes has failed whatever the rest do; its remaining episodes are
//!   dropped. (Only midpoints: the end tests' survivor counts are part of the record, and a
//!   surviving midpoint's count is the figure's `survivors`.)
//! - **No rounds.** A search no longer waits for the slowest search of its round, so the
//!   batches are larger and fewer (what an ONNX runtime's per-call cost asks for).
//! - **Speculative midpoints**, for controllers whose call costs more than a state
//!   ([`Controller::call_overhead_states`]: tract's ONNX graphs). A bisection's tests run one
//!   after another, so the 60-halving single-episode searches of the profile's initial-state
//!   axes keep one to three states alive for thousands of steps after everything else is done,
//!   one call each. While the batch stays within that overhead, a search also runs the
//!   midpoints that follow each outcome of the one in flight, up to [`MAX_LEVELS`] levels; when
//!   a test is decided the branch it rules out is cancelled (never counted) and the other one
//!   is already under way. The tests whose outcomes are applied are exactly the sequential
//!   bisection's, in its order, so every record is the same; only the calls are fewer.
//! - **Repeated values**, with speculation: a bisection whose ends have met in floating point
//!   tests the same value again; that test's survivors are already known. (Without a budget
//!   every test runs, so a native controller's batches and recorded costs are as they were.)
//!
//! Each episode is the one [`EpisodeSpec`] describes, stepped exactly as [`Runner`] steps it, so
//! whenever the controller's batched actions equal its single-state ones row for row (the
//! LQR laws, polebench checkpoints, the zoo's ONNX graphs; tested) every test's survivor count,
//! and so every figure, is the round-by-round bisection's to the bit.

use super::batch::{EpisodeSpec, Runner};
use super::lockstep::{Found, Search, Verdict};
use crate::control::{Action, Controller};
use crate::plant::PerturbedPlant;
use crate::Result;
use std::collections::HashMap;

/// Which test of its search a test is.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    Easy,
    Hard,
    /// A bisection midpoint at this value.
    Mid(f64),
}

impl Role {
    /// The knob's value this test of search `s` runs at.
    fn value(self, s: &Search) -> f64 {
        match self {
            Role::Easy => s.bracket.0,
            Role::Hard => s.bracket.1,
            Role::Mid(m) => m,
        }
    }
}

/// One test in flight.
struct Test {
    search: usize,
    role: Role,
    /// Episodes not yet counted.
    pending: u32,
    survived: u32,
    failed: u32,
    settled: bool,
    /// A speculative test whose outcome turned out not to be needed: never counted.
    cancelled: bool,
}

/// A midpoint test in flight and, when speculating, the tests that follow it on each outcome:
/// `next[0]` if it survives, `next[1]` if it fails.
struct Node {
    test: usize,
    next: [Option<Box<Node>>; 2],
}

/// One episode in the batch, the tests it counts for (several when shared) and the plain
/// episodes (outside any search) whose outcome it is.
struct Episode {
    plant: PerturbedPlant,
    t: u32,
    tests: Vec<usize>,
    plain: Vec<usize>,
}

/// An episode's identity for sharing: its start, its perturbation and — only when it draws
/// noise or a push — its stream (bit patterns, so −0.0 and 0.0 are not merged).
fn key(e: &EpisodeSpec) -> Vec<u64> {
    let p = &e.perturbation;
    let random = p.noise_sigma != 0.0 || p.push != 0.0;
    let mut k: Vec<u64> = e.s0.iter().map(|v| v.to_bits()).collect();
    k.extend([p.length, p.masspole, p.masscart, p.gravity, p.force, p.noise_sigma, p.push].map(f64::to_bits));
    k.push(p.delay as u64);
    k.push(if random { e.stream as u64 } else { u64::MAX });
    k
}

/// The deepest speculation: a search keeps at most 2^MAX_LEVELS − 1 midpoints in flight.
const MAX_LEVELS: u32 = 6;

struct Scheduler<'a> {
    runner: &'a Runner,
    searches: &'a [Search],
    found: Vec<Found>,
    /// Survivors at the (easy, hard) ends once counted.
    ends: Vec<(Option<u32>, Option<u32>)>,
    tests: Vec<Test>,
    live: Vec<Episode>,
    /// Tests decided during the current step, resolved after it.
    decided: Vec<usize>,
    /// The episodes queued since the last step, by [`key`], for sharing.
    queued: HashMap<Vec<u64>, usize>,
    /// Whether each plain episode survived.
    plain: Vec<bool>,
    /// Each search's midpoint tests in flight (see [`Node`]).
    trees: Vec<Option<Box<Node>>>,
    /// The controller's [`Controller::call_overhead_states`]: the batch size up to which
    /// speculative midpoints are stepped.
    budget: usize,
    /// Each search's counted tests: survivors by the tested value's bits. Kept only with a
    /// budget (empty otherwise), so that a controller without a per-call cost is scheduled
    /// exactly as before speculation existed, call for call (its recorded costs unchanged).
    known: Vec<HashMap<u64, u32>>,
    /// A speculative test was cancelled since the batch was last pruned.
    pruned: bool,
    /// Whether each live episode's last step ended it (kept between steps).
    terminal: Vec<bool>,
}

impl Scheduler<'_> {
    /// Queue the episodes of test `role` of search `i`, sharing those identical to an episode
    /// queued since the last step (the episodes that start together).
    fn spawn(&mut self, i: usize, role: Role) -> usize {
        let s = &self.searches[i];
        let v = role.value(s);
        let ti = self.tests.len();
        if let Some(&k) = self.known.get(i).and_then(|known| known.get(&v.to_bits())) {
            // This very test was counted before (a bisection whose ends have met in floating
            // point tests the same value again): the same episodes, the same outcome.
            self.tests.push(Test {
                search: i,
                role,
                pending: 0,
                survived: k,
                failed: 0,
                settled: true,
                cancelled: false,
            });
            self.decided.push(ti);
            return ti;
        }
        self.tests.push(Test {
            search: i,
            role,
            pending: s.episodes,
            survived: 0,
            failed: 0,
            settled: false,
            cancelled: false,
        });
        if s.episodes == 0 {
            self.tests[ti].settled = true;
            self.decided.push(ti);
        }
        for e in 0..s.episodes {
            let at = self.queue(&s.knob.episode(v, s.start, e));
            self.live[at].tests.push(ti);
        }
        ti
    }

    /// The index in `live` of an episode `spec` that starts at the next step: a new one, or
    /// one identical to it queued since the last step.
    fn queue(&mut self, spec: &EpisodeSpec) -> usize {
        let k = key(spec);
        if let Some(&at) = self.queued.get(&k) {
            return at;
        }
        let r = self.runner;
        let plant = PerturbedPlant::new(
            &spec.perturbation,
            &r.params,
            r.integrator,
            spec.s0,
            r.seed,
            spec.stream,
            r.max_steps,
        );
        self.queued.insert(k, self.live.len());
        self.live.push(Episode { plant, t: 0, tests: Vec::new(), plain: Vec::new() });
        self.live.len() - 1
    }

    /// Count one episode's outcome in test `ti`.
    fn count(&mut self, ti: usize, survived: bool) {
        let need = self.searches[self.tests[ti].search].need;
        let episodes = self.searches[self.tests[ti].search].episodes;
        let t = &mut self.tests[ti];
        if t.settled {
            return;
        }
        t.pending -= 1;
        if survived {
            t.survived += 1;
        } else {
            t.failed += 1;
        }
        let lost = matches!(t.role, Role::Mid(_)) && t.failed + need > episodes;
        if t.pending == 0 || lost {
            t.settled = true;
            let (i, role, k) = (t.search, t.role, t.survived);
            self.decided.push(ti);
            if let Some(known) = self.known.get_mut(i) {
                known.insert(role.value(&self.searches[i]).to_bits(), k);
            }
        }
    }

    /// Act on the decided tests: record their outcome and start each search's next test.
    fn resolve(&mut self) {
        loop {
            let decided = std::mem::take(&mut self.decided);
            if decided.is_empty() {
                return;
            }
            for ti in decided {
                self.decide(ti);
            }
        }
    }

    /// Record decided test `ti` and keep its search's next tests in flight.
    fn decide(&mut self, ti: usize) {
        if self.tests[ti].cancelled {
            return;
        }
        let (i, role, k) = (self.tests[ti].search, self.tests[ti].role, self.tests[ti].survived);
        let s = self.searches[i];
        if role == Role::Easy || role == Role::Hard {
            let ends = &mut self.ends[i];
            if role == Role::Easy {
                ends.0 = Some(k);
            } else {
                ends.1 = Some(k);
            }
            let (Some(easy), Some(hard)) = *ends else { return };
            let f = &mut self.found[i];
            // The arithmetic of the round-by-round bisection, in the same order.
            f.verdict = match (easy >= s.need, hard >= s.need) {
                (false, _) => Verdict::FailsEasyEnd,
                (true, true) => Verdict::SurvivesBracket,
                (true, false) => Verdict::Found,
            };
            (f.ends_survivors, f.survivors) = ((easy, hard), easy);
        }
        self.advance(i);
        if self.found[i].verdict == Verdict::Found {
            let f = self.found[i];
            let mut root = self.trees[i].take();
            let levels = self.levels(i);
            self.extend(i, &mut root, (f.survived, f.failed, f.iterations), levels);
            self.trees[i] = root;
        }
    }

    /// How many levels of midpoints search `i` keeps in flight: one (the test needed next),
    /// and more while a full tree of them keeps the batch within the controller's per-call
    /// overhead (an extra state costs less than the call it may save).
    fn levels(&self, i: usize) -> u32 {
        let n = self.searches[i].episodes as usize;
        let mut levels = 1;
        while levels < MAX_LEVELS && self.live.len() + n * ((2 << levels) - 1) <= self.budget {
            levels += 1;
        }
        levels
    }

    /// Apply the decided midpoints at the root of search `i`'s tree in bisection order, each as
    /// the round-by-round bisection does, cancelling the branch each outcome rules out.
    fn advance(&mut self, i: usize) {
        while let Some(root) = self.trees[i].take() {
            let t = &self.tests[root.test];
            let Role::Mid(m) = t.role else { unreachable!("a tree holds midpoints only") };
            if !t.settled {
                self.trees[i] = Some(root);
                return;
            }
            let (k, need) = (t.survived, self.searches[i].need);
            let f = &mut self.found[i];
            if k >= need {
                (f.survived, f.survivors) = (m, k);
            } else {
                f.failed = m;
            }
            f.iterations += 1;
            let [on_survive, on_fail] = root.next;
            let (keep, drop) = if k >= need { (on_survive, on_fail) } else { (on_fail, on_survive) };
            if let Some(d) = drop {
                self.cancel(&d);
            }
            self.trees[i] = keep;
        }
    }

    /// Fill `slot`, the midpoint applied to `at` = (survived, failed, halvings), and `levels − 1`
    /// levels of the midpoints that follow it, stopping where the bisection would be done.
    fn extend(&mut self, i: usize, slot: &mut Option<Box<Node>>, at: (f64, f64, u32), levels: u32) {
        let s = self.searches[i];
        if levels == 0 || s.done(at.0, at.1, at.2) {
            return;
        }
        let m = s.mid(at.0, at.1);
        let mut node = match slot.take() {
            Some(n) => n,
            None => Box::new(Node { test: self.spawn(i, Role::Mid(m)), next: [None, None] }),
        };
        let [mut on_survive, mut on_fail] = std::mem::take(&mut node.next);
        self.extend(i, &mut on_survive, (m, at.1, at.2 + 1), levels - 1);
        self.extend(i, &mut on_fail, (at.0, m, at.2 + 1), levels - 1);
        node.next = [on_survive, on_fail];
        *slot = Some(node);
    }

    /// A speculative branch that will not be needed: its tests are never counted.
    fn cancel(&mut self, n: &Node) {
        let t = &mut self.tests[n.test];
        (t.settled, t.cancelled) = (true, true);
        self.pruned = true;
        for next in n.next.iter().flatten() {
            self.cancel(next);
        }
    }

    /// One step of every live episode through one controller call.
    fn step<C: Controller + ?Sized>(
        &mut self,
        c: &C,
        obs: &mut Vec<crate::plant::State>,
        actions: &mut Vec<Action>,
    ) -> Result<()> {
        obs.clear();
        obs.extend(self.live.iter_mut().map(|e| e.plant.observe()));
        actions.resize(obs.len(), Action::Discrete(0));
        c.act_batch(obs, &mut actions[..obs.len()])?;
        let max = self.runner.max_steps;
        let mut live = std::mem::take(&mut self.live);
        // Every plant steps in a loop of its own, apart from the bookkeeping below: a step is a
        // chain of dependent divisions, and a short loop body lets the processor run several
        // episodes' chains at once.
        let mut terminal = std::mem::take(&mut self.terminal);
        terminal.clear();
        terminal.extend(live.iter_mut().zip(actions.iter()).map(|(e, &a)| e.plant.step(a)));
        let mut k = 0;
        live.retain_mut(|e| {
            let terminal = terminal[k];
            k += 1;
            e.t += 1;
            if terminal || e.t >= max {
                for &ti in &e.tests {
                    self.count(ti, !terminal);
                }
                for &p in &e.plain {
                    self.plain[p] = !terminal;
                }
                return false;
            }
            true
        });
        let decided = !self.decided.is_empty();
        self.live = live;
        self.terminal = terminal;
        self.queued.clear();
        self.resolve();
        if decided || self.pruned {
            // Episodes whose every test is decided (a settled failure, a speculative test already
            // counted) or cancelled have nothing left to say.
            let tests = &self.tests;
            self.live.retain(|e| !e.plain.is_empty() || e.tests.iter().any(|&ti| !tests[ti].settled));
            self.queued.clear();
            self.pruned = false;
        }
        Ok(())
    }
}

/// Every search of `searches` on `c` (see the module doc); results in the same order.
pub fn run<C: Controller + ?Sized>(c: &C, runner: &Runner, searches: &[Search]) -> Result<Vec<Found>> {
    Ok(run_with(c, runner, searches, &[])?.0)
}

/// [`run`], with the episodes of `plain` (a grid, say) stepped in the same batch from the first
/// step; also returns whether each of them survived.
pub fn run_with<C: Controller + ?Sized>(
    c: &C,
    runner: &Runner,
    searches: &[Search],
    plain: &[EpisodeSpec],
) -> Result<(Vec<Found>, Vec<bool>)> {
    let found = searches
        .iter()
        .map(|s| Found {
            verdict: Verdict::FailsEasyEnd,
            survived: s.bracket.0,
            failed: s.bracket.1,
            iterations: 0,
            ends_survivors: (0, 0),
            survivors: 0,
        })
        .collect();
    let budget = c.call_overhead_states();
    let mut sch = Scheduler {
        runner,
        searches,
        found,
        ends: vec![(None, None); searches.len()],
        tests: Vec::new(),
        live: Vec::new(),
        decided: Vec::new(),
        queued: HashMap::new(),
        plain: vec![true; plain.len()],
        trees: (0..searches.len()).map(|_| None).collect(),
        pruned: false,
        terminal: Vec::new(),
        budget,
        known: vec![HashMap::new(); if budget > 0 { searches.len() } else { 0 }],
    };
    for (p, spec) in plain.iter().enumerate() {
        let at = sch.queue(spec);
        sch.live[at].plain.push(p);
    }
    for i in 0..searches.len() {
        sch.spawn(i, Role::Easy);
        sch.spawn(i, Role::Hard);
    }
    sch.resolve();
    let (mut obs, mut actions) = (Vec::new(), Vec::new());
    while !sch.live.is_empty() {
        sch.step(c, &mut obs, &mut actions)?;
    }
    Ok((sch.found, sch.plain))
}
