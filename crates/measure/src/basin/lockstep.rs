//! Bisections run side by side: every search of one controller (several axes, both ends of
//! every bracket) contributes its episodes to one batch per round, so a round costs one
//! [`Runner::run`] however many axes are searched. Each search follows exactly the arithmetic of
//! [`super::bisect_with`] — test both ends, then `mid = 0.5·(lo + hi)` and keep the half whose
//! end survives — so a lockstep bisection gives the sequential figures to the bit (tested).
//! The one difference is that both ends are always run (sequentially, a failing low end skips
//! the high end); the verdict is the same.
//!
//! What a search is lives in [`super::search`]. [`bisect`] runs them through
//! [`super::schedule`]; [`bisect_rounds`] is the reference it is tested against.

use super::batch::Runner;
use super::search::{Found, Search, Verdict};
use polebench_control::Controller;
use polebench_core::Result;
use polebench_plants::Plant;

/// Run every search of `searches` on `c`, each on its own clock, all of them in one batch: one
/// controller call per step for every live episode of every search ([`super::schedule`]; the
/// runner's `chunk` does not split it — callers with many controllers run those in parallel,
/// and an ONNX runtime's cost is per call). The figures are [`bisect_rounds`]'s (tested).
pub fn bisect<P: Plant, C: Controller<P::State> + ?Sized>(
    c: &C,
    runner: &Runner<P>,
    searches: &[Search<P::State>],
) -> Result<Vec<Found>> {
    super::schedule::run(c, runner, searches)
}

/// The reference: every search advanced one halving per round, each round's episodes as one
/// [`Runner::run`] batch (both ends first, then one midpoint per live search per round).
pub fn bisect_rounds<P: Plant, C: Controller<P::State> + ?Sized>(
    c: &C,
    runner: &Runner<P>,
    searches: &[Search<P::State>],
) -> Result<Vec<Found>> {
    for s in searches {
        s.check(&runner.plant)?;
    }
    let mut specs = Vec::new();
    for s in searches {
        s.specs(s.bracket.0, &runner.plant, &mut specs);
        s.specs(s.bracket.1, &runner.plant, &mut specs);
    }
    let ok = runner.survives(c, &specs)?;
    let mut at = 0;
    let mut count = |n: u32| {
        let k = ok[at..at + n as usize].iter().filter(|&&b| b).count() as u32;
        at += n as usize;
        k
    };
    let mut found: Vec<Found> = searches
        .iter()
        .map(|s| {
            let (easy, hard) = (count(s.episodes), count(s.episodes));
            let verdict = match (easy >= s.need, hard >= s.need) {
                (false, _) => Verdict::FailsEasyEnd,
                (true, true) => Verdict::SurvivesBracket,
                (true, false) => Verdict::Found,
            };
            Found {
                verdict,
                survived: s.bracket.0,
                failed: s.bracket.1,
                iterations: 0,
                ends_survivors: (easy, hard),
                survivors: easy,
            }
        })
        .collect();
    let mut round = 0;
    loop {
        let live: Vec<usize> = (0..searches.len())
            .filter(|&i| {
                found[i].verdict == Verdict::Found
                    && !searches[i].done(found[i].survived, found[i].failed, round)
            })
            .collect();
        if live.is_empty() {
            return Ok(found);
        }
        specs.clear();
        let mids: Vec<f64> =
            live.iter().map(|&i| searches[i].mid(found[i].survived, found[i].failed)).collect();
        for (&i, &m) in live.iter().zip(&mids) {
            searches[i].specs(m, &runner.plant, &mut specs);
        }
        let ok = runner.survives(c, &specs)?;
        let mut at = 0;
        for (&i, &m) in live.iter().zip(&mids) {
            let n = searches[i].episodes as usize;
            let k = ok[at..at + n].iter().filter(|&&b| b).count() as u32;
            at += n;
            let f = &mut found[i];
            if k >= searches[i].need {
                (f.survived, f.survivors) = (m, k);
            } else {
                f.failed = m;
            }
            f.iterations += 1;
        }
        round += 1;
    }
}
