//! The engine under [`super::lockstep::bisect`]: every search of one controller advances on its
//! own clock inside one batch. All live episodes of all searches go to the controller in one
//! `act_batch` call per step; when a search's test is decided its next test's episodes join the
//! batch at the next step, without waiting for the other searches' 500-step rounds. Three things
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
}

impl Scheduler<'_> {
    /// Queue the episodes of test `role` of search `i`, sharing those identical to an episode
    /// queued since the last step (the episodes that start together).
    fn spawn(&mut self, i: usize, role: Role) {
        let s = &self.searches[i];
        let v = match role {
            Role::Easy => s.bracket.0,
            Role::Hard => s.bracket.1,
            Role::Mid(m) => m,
        };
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
            let at = self.queue(&s.knob.episode(v, s.start, e));
            self.live[at].tests.push(ti);
        }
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

    /// Record decided test `ti` and start its search's next test, if there is one.
    fn decide(&mut self, ti: usize) {
        let (i, role, k) = (self.tests[ti].search, self.tests[ti].role, self.tests[ti].survived);
        let s = self.searches[i];
        let f = &mut self.found[i];
        match role {
            Role::Easy | Role::Hard => {
                let ends = &mut self.ends[i];
                if role == Role::Easy {
                    ends.0 = Some(k);
                } else {
                    ends.1 = Some(k);
                }
                let (Some(easy), Some(hard)) = *ends else { return };
                // The arithmetic of the round-by-round bisection, in the same order.
                f.verdict = match (easy >= s.need, hard >= s.need) {
                    (false, _) => Verdict::FailsEasyEnd,
                    (true, true) => Verdict::SurvivesBracket,
                    (true, false) => Verdict::Found,
                };
                (f.ends_survivors, f.survivors) = ((easy, hard), easy);
            }
            Role::Mid(m) => {
                if k >= s.need {
                    (f.survived, f.survivors) = (m, k);
                } else {
                    f.failed = m;
                }
                f.iterations += 1;
            }
        }
        if f.verdict == Verdict::Found && !s.done(f.survived, f.failed, f.iterations) {
            let m = s.mid(f.survived, f.failed);
            self.spawn(i, Role::Mid(m));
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
        let mut k = 0;
        live.retain_mut(|e| {
            let terminal = e.plant.step(actions[k]);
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
        if !self.decided.is_empty() {
            // Episodes whose every test is decided (a settled failure) have nothing left to say.
            live.retain(|e| !e.plain.is_empty() || e.tests.iter().any(|&ti| !self.tests[ti].settled));
        }
        self.live = live;
        self.queued.clear();
        self.resolve();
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
