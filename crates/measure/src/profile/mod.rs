//! The robustness profile of one controller: one bisection per axis a control engineer asks
//! about, every figure the largest perturbation the controller survives (a whole episode without
//! termination on the exact plant) with the protocol stated beside it. The axes are the plant's
//! ([`axes::all`]); on the cart-pole:
//!
//! - the initial θ̇₀, ẋ₀ and θ₀ from the exact origin (`compare`'s bisection: [0, 4], 60
//!   halvings) and the area of the 2-D region of attraction on `compare`'s grid;
//! - model mismatch: pole length, pole mass, cart mass and gravity scaled up and down;
//! - actuation: the smallest fraction of the 10 N force and the largest action delay survived;
//! - sensor noise σ and the size of a random θ̇ push at which half of 200 episodes survive.
//!
//! [`measure`] is the cart-pole's entry point and [`measure_plant`] any plant's; every axis of
//! one controller is searched in one batch ([`crate::basin::schedule`]), one controller call per
//! time step for all of its live episodes. The disturbances are [`polebench_plants::perturbed`]'s.
//! The document is [`layout`]'s.
//!
//! The file's layout, key by key, is in `docs/file-formats.md`.

pub mod axes;
pub mod layout;

use crate::basin::{self, Axis, Bisection, Found, Knob, Runner, Search, Verdict};
use crate::roa::RoaOptions;
use polebench_control::Controller;
use polebench_core::Result;
use polebench_plants::cartpole::CartPole;
use polebench_plants::{Action, Plant};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

pub use axes::{AxisDef, Direction};

/// The JSON's `format` value.
pub const FORMAT: &str = "polebench-profile-1";

/// The parametric axes start from the corner `(0.05, 0.05, 0.05, 0.05)` of CartPole-v1's
/// reset box, not the exact origin: from the origin the linearised loop under a bang-bang law
/// only chatters, with an amplitude proportional to the force, so a weaker actuator, a heavier
/// cart or less gravity is survived down to nothing (measured: LQR survives force fraction 0
/// and every mass factor in [0.05, 20] from the origin), which says nothing about recovery.
pub const RESET_CORNER: f64 = 0.05;

/// How finely and how widely to measure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// Halvings of the single-episode parametric axes.
    pub iterations: u32,
    /// Episodes per test of the noise and push axes (the 200).
    pub noisy_episodes: u32,
    /// Halvings of the noise and push axes.
    pub noisy_iterations: u32,
    /// Seed of the noise and push streams.
    pub seed: u64,
    /// Start of every axis other than the initial-state ones (as many components as the
    /// plant's state has).
    #[serde(with = "polebench_core::io::float")]
    pub start: Vec<f64>,
    /// Scale factors are searched over [1, max_factor] and [1/max_factor, 1].
    #[serde(with = "polebench_core::io::float")]
    pub max_factor: f64,
    pub max_delay: u32,
    #[serde(with = "polebench_core::io::float")]
    pub max_noise: f64,
    #[serde(with = "polebench_core::io::float")]
    pub max_push: f64,
    /// The region-of-attraction grid (`compare`'s).
    pub roa: RoaOptions,
    /// Episodes per parallel batch; `None` runs each round as one batch on one thread (one
    /// controller call per time step — what a Python policy is promised).
    pub chunk: Option<usize>,
    /// The axes to measure, by id (`theta_dot0`, `length_up`, …); every axis the plant supports
    /// when empty. An id the plant has no axis for is refused, naming the plant and its axes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<String>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            iterations: 30,
            noisy_episodes: 200,
            noisy_iterations: 12,
            seed: 0,
            start: vec![RESET_CORNER; 4],
            max_factor: 20.0,
            max_delay: 50,
            max_noise: 1.0,
            max_push: 4.0,
            roa: RoaOptions::default(),
            chunk: Some(256),
            axes: Vec::new(),
        }
    }
}

/// A bounded integer setting of [`Options`]: its key (the field's name) and the inclusive range
/// a caller may ask for. The range keeps a measurement meaningful (a search needs at least one
/// halving and one episode per test; the grid needs three points per axis to have a cell) and
/// bounded in time. The command line's flags and the Python module's keyword arguments are
/// checked against these same values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bound {
    pub key: &'static str,
    pub min: u32,
    pub max: u32,
}

impl Bound {
    /// Whether `v` is in `min..=max` (any integer, so that a caller can test a value before
    /// narrowing it to the field's type).
    pub fn contains(&self, v: i128) -> bool {
        (i128::from(self.min)..=i128::from(self.max)).contains(&v)
    }

    /// What is wrong with `v`, shown as the caller wrote it: `"{v} (need {min}..={max})"`.
    pub fn detail(&self, v: impl std::fmt::Display) -> String {
        format!("{v} (need {}..={})", self.min, self.max)
    }

    /// `v` if it is in range, else the invalid-input error naming the key and the range.
    pub fn check(&self, v: u32) -> Result<u32> {
        if self.contains(i128::from(v)) {
            Ok(v)
        } else {
            Err(polebench_core::Error::invalid(self.key, self.detail(v)))
        }
    }

    /// The command-line flag of this setting: the key with dashes, `--noisy-episodes`.
    pub fn flag(&self) -> String {
        format!("--{}", self.key.replace('_', "-"))
    }

    /// `v` if it is in range, else the command line's usage message for the flag,
    /// `"--noisy-episodes is 0 (need 1..=2000)"`.
    pub fn check_flag(&self, v: u32) -> std::result::Result<u32, String> {
        if self.contains(i128::from(v)) {
            Ok(v)
        } else {
            Err(format!("{} is {}", self.flag(), self.detail(v)))
        }
    }
}

/// The bounds of [`Options`]'s integer settings, one declaration for every entry point.
pub mod bounds {
    use super::Bound;

    /// Halvings of the single-episode axes (an f64 interval stops shrinking before 60).
    pub const ITERATIONS: Bound = Bound { key: "iterations", min: 1, max: 60 };
    /// Episodes per test of the noise and push axes.
    pub const NOISY_EPISODES: Bound = Bound { key: "noisy_episodes", min: 1, max: 2000 };
    /// Halvings of the noise and push axes.
    pub const NOISY_ITERATIONS: Bound = Bound { key: "noisy_iterations", min: 1, max: 60 };
    /// Points per axis of the region-of-attraction grid.
    pub const ROA_POINTS: Bound = Bound { key: "roa_points", min: 3, max: 401 };
    /// Every bound, in [`Options`]'s field order.
    pub const ALL: [Bound; 4] = [ITERATIONS, NOISY_EPISODES, NOISY_ITERATIONS, ROA_POINTS];
}

impl Options {
    /// Every bounded setting checked against [`bounds`]; the first out of range is the error,
    /// naming its key and range.
    pub fn validate(&self) -> Result<()> {
        bounds::ITERATIONS.check(self.iterations)?;
        bounds::NOISY_EPISODES.check(self.noisy_episodes)?;
        bounds::NOISY_ITERATIONS.check(self.noisy_iterations)?;
        bounds::ROA_POINTS.check(self.roa.points)?;
        Ok(())
    }

    /// The batch runner these options describe, on CartPole-v1.
    pub fn runner(&self) -> Runner {
        self.runner_on(CartPole::default())
    }

    /// The batch runner these options describe, on `plant`.
    pub fn runner_on<P: Plant>(&self, plant: P) -> Runner<P> {
        Runner { seed: self.seed, chunk: self.chunk, ..Runner::on(plant.clone(), plant.max_steps()) }
    }
}

/// One axis's figure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisFigure {
    pub id: String,
    pub label: String,
    pub unit: String,
    pub direction: Direction,
    pub protocol: String,
    pub knob: Knob,
    #[serde(with = "polebench_core::io::float")]
    pub bracket: (f64, f64),
    pub iterations: u32,
    pub episodes: u32,
    pub need: u32,
    pub verdict: Verdict,
    /// The figure (see the module doc).
    #[serde(with = "polebench_core::io::float")]
    pub value: Option<f64>,
    #[serde(with = "polebench_core::io::float")]
    pub survived: f64,
    #[serde(with = "polebench_core::io::float")]
    pub failed: f64,
    pub halvings: u32,
    pub ends_survivors: (u32, u32),
    pub survivors: u32,
}

impl AxisFigure {
    /// This axis's search result as the study's [`Bisection`] record along `axis`: for the
    /// initial-state axes from the origin, the record `basin::bisect_study` gives (the same
    /// tests, the same arithmetic).
    pub fn bisection(&self, axis: Axis) -> Bisection {
        let f = Found {
            verdict: self.verdict,
            survived: self.survived,
            failed: self.failed,
            iterations: self.halvings,
            ends_survivors: self.ends_survivors,
            survivors: self.survivors,
        };
        f.bisection(axis, self.bracket)
    }

    fn new<S: polebench_plants::StateVector>(def: &AxisDef<S>, f: &Found) -> Self {
        let s = &def.search;
        AxisFigure {
            id: def.id.clone(),
            label: def.label.clone(),
            unit: def.unit.clone(),
            direction: def.direction,
            protocol: def.protocol(),
            knob: s.knob,
            bracket: s.bracket,
            iterations: s.iterations,
            episodes: s.episodes,
            need: s.need,
            verdict: f.verdict,
            value: match f.verdict {
                Verdict::Found => Some(f.survived),
                Verdict::SurvivesBracket => Some(s.bracket.1),
                Verdict::FailsEasyEnd => None,
            },
            survived: f.survived,
            failed: f.failed,
            halvings: f.iterations,
            ends_survivors: f.ends_survivors,
            survivors: f.survivors,
        }
    }
}

/// The region of attraction's size on the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RoaArea {
    #[serde(with = "polebench_core::io::float")]
    pub extent: f64,
    /// The rows' half-span where it differs from the columns' ([`RoaOptions::row_extent`]).
    #[serde(default, skip_serializing_if = "Option::is_none", with = "polebench_core::io::float")]
    pub row_extent: Option<f64>,
    pub points: u32,
    pub surviving_points: u32,
    #[serde(with = "polebench_core::io::float")]
    pub cell_area: f64,
    #[serde(with = "polebench_core::io::float")]
    pub area: f64,
}

/// What one profile cost.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    /// Controller calls (`act_batch`) and the states they were given (= plant steps; the
    /// prefix pushed episodes share with their unpushed twin is stepped once, see
    /// [`crate::basin::schedule`]; profiles measured before commit 0ffad0a count it for every
    /// pushed episode, so more states for the same figures).
    pub batch_calls: u64,
    pub steps: u64,
    #[serde(with = "polebench_core::io::float")]
    pub wall_s: f64,
}

/// A controller's robustness profile.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    pub format: String,
    pub controller: String,
    pub options: Options,
    pub axes: Vec<AxisFigure>,
    pub roa: RoaArea,
    pub cost: Cost,
}

impl Profile {
    /// The figure of axis `id`, if that axis is in the profile and has one.
    pub fn value(&self, id: &str) -> Option<f64> {
        self.axes.iter().find(|a| a.id == id).and_then(|a| a.value)
    }
    /// The axis `id`.
    pub fn axis(&self, id: &str) -> Option<&AxisFigure> {
        self.axes.iter().find(|a| a.id == id)
    }
}

/// `v` against LQR's `l` on an axis pushed in `dir`, oriented so that > 1 is more robust than
/// LQR: `v / l` where a larger value is better, `l / v` where a smaller one is (scale-down
/// factors, the force fraction). A controller without a figure (its nominal end fails) counts
/// as 0; without a positive LQR figure there is no ratio. The leaderboard's cells and
/// `compare`'s profile table both read their ratios from here.
pub fn oriented_ratio(v: Option<f64>, l: Option<f64>, dir: Direction) -> Option<f64> {
    let l = l.filter(|l| *l > 0.0)?;
    Some(match (v, dir) {
        (None, _) => 0.0,
        (Some(v), Direction::Up) => v / l,
        (Some(v), Direction::Down) => l / v,
    })
}

/// Counts the controller calls and states of a measurement.
struct Counting<'a, C: ?Sized> {
    inner: &'a C,
    calls: AtomicU64,
    steps: AtomicU64,
}

impl<S, C: Controller<S> + ?Sized> Controller<S> for Counting<'_, C> {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn act(&self, s: &S) -> Action {
        self.inner.act(s)
    }
    fn act_batch(&self, states: &[S], out: &mut [Action]) -> Result<()> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        self.steps.fetch_add(states.len() as u64, Ordering::Relaxed);
        self.inner.act_batch(states, out)
    }
}

/// [`measure`] for the infallible callers (`compare`), with the grid's outcomes (row-major, as
/// [`crate::roa::starts`] orders them): if the controller's batched call fails, the
/// profile is measured through its single-state `act` (a file policy records the failure for its
/// `check()`).
pub fn measure_or_single<C: Controller + ?Sized>(c: &C, opts: &Options) -> (Profile, Vec<bool>) {
    match measure_with_grid(c, opts) {
        Ok(p) => p,
        Err(_) => match measure_with_grid(&basin::batch::Single(c), opts) {
            Ok(p) => p,
            Err(_) => unreachable!("the default act_batch never fails"),
        },
    }
}

/// The robustness profile of `c`: every axis of [`axes::all`] and the region of attraction.
pub fn measure<C: Controller + ?Sized>(c: &C, opts: &Options) -> Result<Profile> {
    Ok(measure_with_grid(c, opts)?.0)
}

/// What a caller has already measured with the same options, so that it is not measured again.
#[derive(Clone, Copy, Debug, Default)]
pub struct Known {
    /// Surviving points on `Options::roa`'s grid (the Python module's `roa_surviving_points`).
    pub roa_surviving_points: Option<u32>,
}

/// [`measure`], and whether each point of the grid survived (row-major).
pub fn measure_with_grid<C: Controller + ?Sized>(c: &C, opts: &Options) -> Result<(Profile, Vec<bool>)> {
    measure_known(c, opts, Known::default())
}

/// [`measure`] with what `known` already holds taken from it instead of measured.
pub fn measure_with<C: Controller + ?Sized>(c: &C, opts: &Options, known: Known) -> Result<Profile> {
    Ok(measure_known(c, opts, known)?.0)
}

/// [`measure_with`], and the grid's outcomes where the grid was measured here (empty where
/// `known` gave its count).
fn measure_known<C: Controller + ?Sized>(
    c: &C,
    opts: &Options,
    known: Known,
) -> Result<(Profile, Vec<bool>)> {
    measure_plant(c, &CartPole::default(), opts, known)
}

/// The robustness profile of `c` on any `plant`: every axis the plant supports
/// ([`axes::all`]) and the region of attraction on its [`Plant::roa_axes`], with what `known`
/// already holds taken from it; and the grid's outcomes where the grid was measured here.
pub fn measure_plant<P: Plant, C: Controller<P::State> + ?Sized>(
    c: &C,
    plant: &P,
    opts: &Options,
    known: Known,
) -> Result<(Profile, Vec<bool>)> {
    let start = Instant::now();
    let counted = Counting { inner: c, calls: AtomicU64::new(0), steps: AtomicU64::new(0) };
    let defs = axes::selected(plant, opts)?;
    let searches: Vec<Search<P::State>> = defs.iter().map(|d| d.search).collect();
    // The grid's episodes join the searches' batch when they are to be measured here.
    let vals = opts.roa.values();
    let grid = match known.roa_surviving_points {
        Some(_) => Vec::new(),
        None => crate::roa::starts_on(plant, &opts.roa)?,
    };
    let (found, grid_survived) =
        basin::schedule::run_with(&counted, &opts.runner_on(plant.clone()), &searches, &grid)?;
    let axes = defs.iter().zip(&found).map(|(d, f)| AxisFigure::new(d, f)).collect();
    let cell_area = opts.roa.cell_area();
    let surviving_points =
        known.roa_surviving_points.unwrap_or_else(|| grid_survived.iter().filter(|&&b| b).count() as u32);
    let roa = RoaArea {
        extent: opts.roa.extent,
        row_extent: opts.roa.row_extent,
        points: vals.len() as u32,
        surviving_points,
        cell_area,
        area: surviving_points as f64 * cell_area,
    };
    let profile = Profile {
        format: FORMAT.into(),
        controller: c.name(),
        options: opts.clone(),
        axes,
        roa,
        cost: Cost {
            batch_calls: counted.calls.load(Ordering::Relaxed),
            steps: counted.steps.load(Ordering::Relaxed),
            wall_s: start.elapsed().as_secs_f64(),
        },
    };
    Ok((profile, grid_survived))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_within_the_bounds_and_each_bound_names_its_key_and_range() {
        Options::default().validate().unwrap();
        let e = Options { noisy_iterations: 0, ..Options::default() }.validate().unwrap_err();
        assert_eq!(e.to_string(), "invalid noisy_iterations: 0 (need 1..=60)");
        let mut o = Options { noisy_episodes: 2001, ..Options::default() };
        assert_eq!(o.validate().unwrap_err().to_string(), "invalid noisy_episodes: 2001 (need 1..=2000)");
        o.noisy_episodes = 2000;
        o.roa.points = 2;
        assert_eq!(o.validate().unwrap_err().to_string(), "invalid roa_points: 2 (need 3..=401)");
        assert_eq!(bounds::ITERATIONS.check_flag(61).unwrap_err(), "--iterations is 61 (need 1..=60)");
        assert_eq!(
            bounds::NOISY_EPISODES.check_flag(0).unwrap_err(),
            "--noisy-episodes is 0 (need 1..=2000)"
        );
        for b in bounds::ALL {
            assert!(b.contains(b.min.into()) && b.contains(b.max.into()));
            assert!(!b.contains(i128::from(b.min) - 1) && !b.contains(i128::from(b.max) + 1));
        }
    }
}
