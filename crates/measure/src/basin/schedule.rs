//! The engine under `lockstep::bisect`: every search of one controller advances on its
//! own clock inside one batch. All live episodes of all searches go to the controller in one
//! `act_batch` call per step; when a search's test is decided its next test's episodes join the
//! batch at the next step, without waiting for the other searches' 500-step rounds. Four things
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
//! - **Pushed episodes resumed at their push.** Until its push lands, a pushed episode without
//!   noise is its unpushed twin step for step (the push time, 1 to 250, and sign are drawn when
//!   it is made; nothing else is), so the profile's push axis — 200 episodes at each tested size,
//!   every one the nominal plant from the reset corner until its push — stepped the same prefix
//!   thousands of times. The twin now runs once, in the batch, and records its plant after each
//!   step up to the last a push can land on ([`Prefix`]); a pushed episode starts from the
//!   record at the step before its push, or waits for the twin to get there. Its states, its
//!   actions and its outcome are the ones it had when it stepped the prefix itself, whenever the
//!   controller's actions do not depend on the rest of the batch (the condition below); only
//!   the states stepped, and so a profile's recorded `steps`, are fewer.
//!
//! Each episode is the one [`EpisodeSpec`] describes, stepped exactly as [`Runner`] steps it, so
//! whenever the controller's batched actions equal its single-state ones row for row (the
//! LQR laws, polebench checkpoints, the zoo's ONNX graphs; tested) every test's survivor count,
//! and so every figure, is the round-by-round bisection's to the bit.

use super::batch::{EpisodeSpec, Runner};
use super::search::{Found, Search, Verdict};
use polebench_control::Controller;
use polebench_core::Result;
use polebench_plants::perturbed::last_push_step;
use polebench_plants::{Action, Perturbation, PerturbedPlant, Plant, StateVector};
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
    fn value<S>(self, s: &Search<S>) -> f64 {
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
}

/// One episode in the batch, the tests it counts for (several when shared) and the plain
/// episodes (outside any search) whose outcome it is.
struct Episode<P: Plant> {
    plant: PerturbedPlant<P>,
    t: u32,
    tests: Vec<usize>,
    plain: Vec<usize>,
    /// The [`Prefix`] this episode is recording, while it is.
    records: Option<usize>,
}

/// An unpushed, noise-free episode's plant after each of its first steps, recorded as it runs,
/// for the pushed episodes that are its twins until their pushes land (see the module doc).
struct Prefix<P: Plant> {
    /// The plant after 0, 1, 2, … steps, each before that step's observation: up to the step
    /// before the last a push can land on, or the last before the episode ended.
    after: Vec<PerturbedPlant<P>>,
    /// Nothing more will be recorded.
    ended: bool,
}

/// A pushed episode waiting for its [`Prefix`] to reach step `from`, the one before its push.
struct Waiting<P: Plant> {
    prefix: usize,
    from: u32,
    episode: Episode<P>,
}

/// Where a queued episode is: in the batch, or waiting for its prefix.
#[derive(Clone, Copy)]
enum Slot {
    Live(usize),
    Waiting(usize),
}

/// An episode's identity for sharing: its start, its perturbation and — only when it draws
/// noise or a push — its stream (bit patterns, so −0.0 and 0.0 are not merged).
fn key<S: StateVector>(e: &EpisodeSpec<S>) -> Vec<u64> {
    let p = &e.perturbation;
    let random = p.noise_sigma != 0.0 || p.push != 0.0;
    let mut k: Vec<u64> = e.s0.as_ref().iter().map(|v| v.to_bits()).collect();
    k.extend([p.length, p.masspole, p.masscart, p.gravity, p.force, p.noise_sigma, p.push].map(f64::to_bits));
    k.push(p.delay as u64);
    k.push(if random { e.stream as u64 } else { u64::MAX });
    k
}

struct Scheduler<'a, P: Plant> {
    runner: &'a Runner<P>,
    searches: &'a [Search<P::State>],
    found: Vec<Found>,
    /// Survivors at the (easy, hard) ends once counted.
    ends: Vec<(Option<u32>, Option<u32>)>,
    tests: Vec<Test>,
    live: Vec<Episode<P>>,
    /// Tests decided during the current step, resolved after it.
    decided: Vec<usize>,
    /// The episodes queued since the last step, by [`key`], for sharing.
    queued: HashMap<Vec<u64>, Slot>,
    /// The recorded prefixes, and each one's index by its episode's [`key`].
    prefixes: Vec<Prefix<P>>,
    prefix_of: HashMap<Vec<u64>, usize>,
    /// Pushed episodes waiting for their prefixes.
    waiting: Vec<Waiting<P>>,
    /// Whether each plain episode survived.
    plain: Vec<bool>,
    /// Each search's midpoint test in flight.
    mids: Vec<Option<usize>>,
    /// Whether each live episode's last step ended it (kept between steps).
    terminal: Vec<bool>,
    /// [`PerturbedPlant::step_all`]'s inputs and prepared parts (kept between steps).
    prepared: Vec<(f64, P::Prepared)>,
}

impl<P: Plant> Scheduler<'_, P> {
    /// Queue the episodes of test `role` of search `i`, sharing those identical to an episode
    /// queued since the last step (the episodes that start together).
    fn spawn(&mut self, i: usize, role: Role) -> usize {
        let s = &self.searches[i];
        let v = role.value(s);
        let ti = self.tests.len();
        self.tests.push(Test {
            search: i,
            role,
            pending: s.episodes,
            survived: 0,
            failed: 0,
            settled: false,
        });
        if s.episodes == 0 {
            self.tests[ti].settled = true;
            self.decided.push(ti);
        }
        for e in 0..s.episodes {
            let at = self.queue(&s.knob.episode(v, s.start, e, &self.runner.plant));
            self.episode_mut(at).tests.push(ti);
        }
        ti
    }

    fn episode_mut(&mut self, at: Slot) -> &mut Episode<P> {
        match at {
            Slot::Live(i) => &mut self.live[i],
            Slot::Waiting(i) => &mut self.waiting[i].episode,
        }
    }

    /// Where an episode `spec` that starts at the next step is: a new one, or one identical to
    /// it queued since the last step. A pushed, noise-free one starts from its twin's
    /// [`Prefix`] at the step before its push, or waits for the twin to reach it.
    fn queue(&mut self, spec: &EpisodeSpec<P::State>) -> Slot {
        let k = key(spec);
        if let Some(&at) = self.queued.get(&k) {
            return at;
        }
        let r = self.runner;
        let plant =
            PerturbedPlant::new(&spec.perturbation, &r.plant, spec.s0, r.seed, spec.stream, r.max_steps);
        let mut episode = Episode { plant, t: 0, tests: Vec::new(), plain: Vec::new(), records: None };
        let at = match self.prefix_for(spec, &episode.plant) {
            Some((prefix, from)) if !self.reached(prefix, from) => {
                self.waiting.push(Waiting { prefix, from, episode });
                Slot::Waiting(self.waiting.len() - 1)
            }
            Some((prefix, from)) => {
                self.resume(&mut episode, prefix, from);
                self.live.push(episode);
                Slot::Live(self.live.len() - 1)
            }
            None => {
                self.live.push(episode);
                Slot::Live(self.live.len() - 1)
            }
        };
        self.queued.insert(k, at);
        at
    }

    /// For a pushed episode without noise whose push lands after its first step: the prefix of
    /// its unpushed twin (recorded from the next step on if it is new) and the step before its
    /// push. `None` for every other episode.
    fn prefix_for(
        &mut self,
        spec: &EpisodeSpec<P::State>,
        plant: &PerturbedPlant<P>,
    ) -> Option<(usize, u32)> {
        let at = plant.push_step().filter(|&at| at >= 2 && spec.perturbation.noise_sigma == 0.0)?;
        let twin = EpisodeSpec { perturbation: Perturbation { push: 0.0, ..spec.perturbation }, ..*spec };
        let k = key(&twin);
        if let Some(&prefix) = self.prefix_of.get(&k) {
            return Some((prefix, at - 1));
        }
        let Slot::Live(recorder) = self.queue(&twin) else { unreachable!("an unpushed episode never waits") };
        let prefix = self.prefixes.len();
        self.prefixes.push(Prefix { after: Vec::new(), ended: false });
        self.prefix_of.insert(k, prefix);
        // Queued since the last step, the twin has not stepped yet: its plant is the start.
        self.record(prefix, Some(self.live[recorder].plant.clone()));
        self.live[recorder].records = (!self.prefixes[prefix].ended).then_some(prefix);
        Some((prefix, at - 1))
    }

    /// Add `after` (the recorder's plant after one more step; `None`: the episode ended) to
    /// `prefix`, which ends once it holds every step a push can start from.
    fn record(&mut self, prefix: usize, after: Option<PerturbedPlant<P>>) {
        // A push landing on step `at` resumes from the plant after `at − 1` steps.
        let last_from = last_push_step(self.runner.max_steps) - 1;
        let p = &mut self.prefixes[prefix];
        match after {
            Some(plant) => p.after.push(plant),
            None => p.ended = true,
        }
        p.ended |= p.after.len() > last_from as usize;
    }

    /// Whether `prefix` can resume an episode at step `from`.
    fn reached(&self, prefix: usize, from: u32) -> bool {
        let p = &self.prefixes[prefix];
        p.ended || p.after.len() > from as usize
    }

    /// `e` carried on from its twin's prefix at step `from` — or, where the twin ended before it,
    /// at the twin's last step, from which `e`, still its twin there, ends at the same step.
    fn resume(&self, e: &mut Episode<P>, prefix: usize, from: u32) {
        let after = &self.prefixes[prefix].after;
        let step = (from as usize).min(after.len() - 1);
        e.plant = e.plant.resumed_from(&after[step]);
        e.t = step as u32;
    }

    /// The waiting episodes whose prefixes have reached their step join the batch there.
    fn wake(&mut self) {
        for mut w in std::mem::take(&mut self.waiting) {
            if self.reached(w.prefix, w.from) {
                self.resume(&mut w.episode, w.prefix, w.from);
                self.live.push(w.episode);
            } else {
                self.waiting.push(w);
            }
        }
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
            self.decided.push(ti);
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

    /// Record decided test `ti`, as the round-by-round bisection records it, and start its
    /// search's next midpoint.
    fn decide(&mut self, ti: usize) {
        let (i, role, k) = (self.tests[ti].search, self.tests[ti].role, self.tests[ti].survived);
        let s = self.searches[i];
        match role {
            Role::Easy | Role::Hard => {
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
            Role::Mid(m) => {
                let f = &mut self.found[i];
                if k >= s.need {
                    (f.survived, f.survivors) = (m, k);
                } else {
                    f.failed = m;
                }
                f.iterations += 1;
                self.mids[i] = None;
            }
        }
        let f = self.found[i];
        if f.verdict == Verdict::Found
            && self.mids[i].is_none()
            && !s.done(f.survived, f.failed, f.iterations)
        {
            self.mids[i] = Some(self.spawn(i, Role::Mid(s.mid(f.survived, f.failed))));
        }
    }

    /// One step of every live episode through one controller call.
    fn step<C: Controller<P::State> + ?Sized>(
        &mut self,
        c: &C,
        obs: &mut Vec<P::State>,
        actions: &mut Vec<Action>,
    ) -> Result<()> {
        obs.clear();
        obs.extend(self.live.iter_mut().map(|e| e.plant.observe()));
        actions.resize(obs.len(), Action::Discrete(0));
        c.act_batch(obs, &mut actions[..obs.len()])?;
        let max = self.runner.max_steps;
        let mut live = std::mem::take(&mut self.live);
        // Every plant steps apart from the bookkeeping below, in `step_all`'s two passes: a step
        // is a chain of dependent divisions, and a loop body without a call lets the processor
        // run several episodes' chains at once.
        let mut terminal = std::mem::take(&mut self.terminal);
        terminal.clear();
        PerturbedPlant::step_all(&mut live, |e| &mut e.plant, actions, &mut terminal, &mut self.prepared);
        let mut k = 0;
        live.retain_mut(|e| {
            let terminal = terminal[k];
            k += 1;
            e.t += 1;
            let ended = terminal || e.t >= max;
            if let Some(p) = e.records {
                self.record(p, (!ended).then(|| e.plant.clone()));
                if self.prefixes[p].ended {
                    e.records = None;
                }
            }
            if ended {
                let success = e.plant.succeeded();
                for &ti in &e.tests {
                    self.count(ti, success);
                }
                for &p in &e.plain {
                    self.plain[p] = success;
                }
                return false;
            }
            true
        });
        let decided = !self.decided.is_empty();
        self.live = live;
        self.terminal = terminal;
        if !self.waiting.is_empty() {
            self.wake();
        }
        self.queued.clear();
        self.resolve();
        if decided {
            // Episodes whose every test is decided (a settled failure) have nothing left to say,
            // but for a prefix still recording.
            let tests = &self.tests;
            let open = |e: &Episode<P>| !e.plain.is_empty() || e.tests.iter().any(|&ti| !tests[ti].settled);
            self.live.retain(|e| e.records.is_some() || open(e));
            self.waiting.retain(|w| open(&w.episode));
            self.queued.clear();
        }
        Ok(())
    }
}

/// Every search of `searches` on `c` (see the module doc); results in the same order.
pub fn run<P: Plant, C: Controller<P::State> + ?Sized>(
    c: &C,
    runner: &Runner<P>,
    searches: &[Search<P::State>],
) -> Result<Vec<Found>> {
    Ok(run_with(c, runner, searches, &[])?.0)
}

/// [`run`], with the episodes of `plain` (a grid, say) stepped in the same batch from the first
/// step; also returns whether each of them survived.
pub fn run_with<P: Plant, C: Controller<P::State> + ?Sized>(
    c: &C,
    runner: &Runner<P>,
    searches: &[Search<P::State>],
    plain: &[EpisodeSpec<P::State>],
) -> Result<(Vec<Found>, Vec<bool>)> {
    for s in searches {
        s.check(&runner.plant)?;
    }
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
    let mut sch = Scheduler {
        runner,
        searches,
        found,
        ends: vec![(None, None); searches.len()],
        tests: Vec::new(),
        live: Vec::new(),
        decided: Vec::new(),
        queued: HashMap::new(),
        prefixes: Vec::new(),
        prefix_of: HashMap::new(),
        waiting: Vec::new(),
        plain: vec![true; plain.len()],
        mids: vec![None; searches.len()],
        terminal: Vec::new(),
        prepared: Vec::new(),
    };
    for (p, spec) in plain.iter().enumerate() {
        let at = sch.queue(spec);
        sch.episode_mut(at).plain.push(p);
    }
    for i in 0..searches.len() {
        sch.spawn(i, Role::Easy);
        sch.spawn(i, Role::Hard);
    }
    sch.resolve();
    let (mut obs, mut actions) = (Vec::new(), Vec::new());
    // A waiting episode's prefix is still recording, so its recorder is in the batch.
    while !sch.live.is_empty() {
        sch.step(c, &mut obs, &mut actions)?;
    }
    debug_assert!(sch.waiting.is_empty());
    Ok((sch.found, sch.plain))
}
