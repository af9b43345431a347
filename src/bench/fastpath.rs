//! Whether a fast path earns its place: one headline figure (a leaderboard, a profile, a training
//! run) timed with the piece on and off in interleaved pairs — on, off, on, off, …, after one
//! untimed run — so that a shared machine's changing load falls on both sides alike. Each run's wall and process CPU time
//! (user + system, every thread: [`polebench_core::clock::process_seconds`]) is kept; the medians
//! of each side, their range and the ratio off / on are reported with the load average before and
//! after. A piece is switched for the whole process ([`Piece::set`]) and left on (its default)
//! afterwards.

use polebench_core::Result;
use polebench_stats::quantile::median_range;
use serde::Serialize;
use std::time::Instant;

/// A fast path that can be switched off for a benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Piece {
    /// The argmax screen of ONNX MLPs, proved against tract's arithmetic
    /// ([`polebench_learn::policy::set_onnx_screen`]).
    Screen,
    /// The categorical and Gaussian heads' AVX-512 loss kernels
    /// ([`polebench_learn::ppo::head::set_loss_kernels`]).
    LossKernels,
}

impl Piece {
    /// What is switched, in words.
    pub fn describe(self) -> &'static str {
        match self {
            Piece::Screen => "the argmax screen of ONNX MLPs (nn::screen_reference)",
            Piece::LossKernels => "the AVX-512 loss kernels of the categorical and Gaussian heads",
        }
    }

    /// Switch the piece on (its default) or off for this process.
    pub fn set(self, on: bool) {
        match self {
            #[cfg(feature = "onnx")]
            Piece::Screen => polebench_learn::policy::set_onnx_screen(on),
            #[cfg(not(feature = "onnx"))]
            Piece::Screen => {}
            Piece::LossKernels => polebench_learn::ppo::head::set_loss_kernels(on),
        }
    }
}

/// The median, smallest and largest of one side's runs.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    fn of(values: &[f64]) -> Option<Spread> {
        median_range(values).map(|(median, min, max)| Spread { median, min, max })
    }
}

/// One side's runs, in the order measured.
#[derive(Clone, Debug, Serialize)]
pub struct Side {
    pub wall_s: Vec<f64>,
    /// Process CPU seconds of each run; empty where the clock cannot be read.
    pub cpu_s: Vec<f64>,
    pub wall: Spread,
    pub cpu: Option<Spread>,
}

impl Side {
    fn of(wall_s: Vec<f64>, cpu_s: Vec<f64>) -> Side {
        let wall = Spread::of(&wall_s).expect("at least one pair");
        let cpu = Spread::of(&cpu_s);
        Side { wall_s, cpu_s, wall, cpu }
    }
}

/// A figure timed with a piece on and off.
#[derive(Clone, Debug, Serialize)]
pub struct Pairs {
    pub piece: Piece,
    /// What was timed.
    pub figure: String,
    pub pairs: usize,
    pub on: Side,
    pub off: Side,
    /// Median off / median on: above 1, the piece saves time.
    pub wall_ratio: f64,
    pub cpu_ratio: Option<f64>,
    /// Off / on within each pair, their median and range: what a change of load between pairs
    /// (which moves both runs of a pair) leaves alone.
    pub wall_pair_ratio: Spread,
    pub cpu_pair_ratio: Option<Spread>,
    pub loadavg_before: Option<[f64; 3]>,
    pub loadavg_after: Option<[f64; 3]>,
}

impl Pairs {
    /// The share of the off side's median wall time the piece saves: 1 − on / off.
    pub fn wall_saving(&self) -> f64 {
        1.0 - self.on.wall.median / self.off.wall.median
    }
    /// The same for process CPU time.
    pub fn cpu_saving(&self) -> Option<f64> {
        Some(1.0 - self.on.cpu?.median / self.off.cpu?.median)
    }
}

/// Run `figure` once untimed, then `pairs` times with `piece` on and each time right after with
/// it off, timing every run; return the timings and each side's results (in order). The piece is
/// on again afterwards.
pub fn pairs<T>(
    piece: Piece,
    figure: &str,
    pairs: usize,
    run: impl FnMut() -> Result<T>,
) -> Result<(Pairs, Vec<T>, Vec<T>)> {
    pairs_switched(piece, &|on| piece.set(on), figure, pairs, run)
}

/// [`pairs`] with `set` as the switch (the tests' own, not the process's).
fn pairs_switched<T>(
    piece: Piece,
    set: &dyn Fn(bool),
    figure: &str,
    pairs: usize,
    mut run: impl FnMut() -> Result<T>,
) -> Result<(Pairs, Vec<T>, Vec<T>)> {
    // One untimed run first, so that neither side pays what a process's first run pays.
    set(true);
    run()?;
    let loadavg_before = polebench_core::clock::load_average();
    let (mut wall, mut cpu) = ([Vec::new(), Vec::new()], [Vec::new(), Vec::new()]);
    let mut results = [Vec::new(), Vec::new()];
    let timed = (0..pairs.max(1)).try_for_each(|_| {
        for (side, on) in [(0, true), (1, false)] {
            set(on);
            let (t, c) = (Instant::now(), polebench_core::clock::process_seconds());
            results[side].push(run()?);
            wall[side].push(t.elapsed().as_secs_f64());
            if let Some(d) = c.zip(polebench_core::clock::process_seconds()).map(|(a, b)| b - a) {
                cpu[side].push(d);
            }
        }
        Ok(())
    });
    set(true);
    timed?;
    let loadavg_after = polebench_core::clock::load_average();
    let [on_wall, off_wall] = wall;
    let [on_cpu, off_cpu] = cpu;
    let per_pair = |on: &[f64], off: &[f64]| -> Vec<f64> { on.iter().zip(off).map(|(a, b)| b / a).collect() };
    let wall_pair_ratio = Spread::of(&per_pair(&on_wall, &off_wall)).expect("at least one pair");
    let cpu_pair_ratio = Spread::of(&per_pair(&on_cpu, &off_cpu));
    let (on, off) = (Side::of(on_wall, on_cpu), Side::of(off_wall, off_cpu));
    let cpu_ratio = on.cpu.zip(off.cpu).map(|(a, b)| b.median / a.median);
    let [on_results, off_results] = results;
    let p = Pairs {
        piece,
        figure: figure.into(),
        pairs: pairs.max(1),
        wall_ratio: off.wall.median / on.wall.median,
        cpu_ratio,
        wall_pair_ratio,
        cpu_pair_ratio,
        on,
        off,
        loadavg_before,
        loadavg_after,
    };
    Ok((p, on_results, off_results))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn pairs_alternate_and_leave_the_piece_on() {
        let state = Cell::new(true);
        let mut seen = Vec::new();
        let (p, on, off) = pairs_switched(Piece::Screen, &|on| state.set(on), "test", 3, || {
            seen.push(state.get());
            Ok(state.get())
        })
        .unwrap();
        assert_eq!(seen, [true, true, false, true, false, true, false]);
        assert_eq!((on, off), (vec![true; 3], vec![false; 3]));
        assert_eq!((p.on.wall_s.len(), p.off.wall_s.len(), p.pairs), (3, 3, 3));
        assert!(state.get());
        assert!(p.wall_ratio.is_finite() && p.on.wall.min <= p.on.wall.median);
        assert!(
            p.wall_pair_ratio.min <= p.wall_pair_ratio.median
                && p.wall_pair_ratio.median <= p.wall_pair_ratio.max
        );
    }

    #[test]
    fn a_failing_run_leaves_the_piece_on() {
        let state = Cell::new(true);
        let r = pairs_switched(Piece::Screen, &|on| state.set(on), "test", 2, || {
            if state.get() {
                Ok(())
            } else {
                Err(polebench_core::Error::Numerical("off".into()))
            }
        });
        assert!(r.is_err());
        assert!(state.get());
    }
}
