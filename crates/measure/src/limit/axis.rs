//! The limit along one axis: the largest `v` for which the origin perturbed to `v` (θ̇₀, ẋ₀ or
//! θ₀) is survivable, bracketed `[lower, upper]`.
//!
//! 1. Seeds: LQR's and the receding-horizon controller's critical values by `basin`'s
//!    bisection; each controller's surviving episode is a witness.
//! 2. `upper`: bisection on `refuted(v)` between the best seed and the bracket's end, where
//!    `refuted` is [`refute`] with every bound, accepted only when its closures carry over to
//!    every larger `v` ([`Refutation::covers_larger`]) — so `upper` bounds the *supremum*, not
//!    one point. The certificate is the search at `upper`; when its horizon is short, every
//!    `2^horizon` sequence is also replayed by brute force, with no bound, as a cross-check.
//! 3. `lower`: bisection on "the beam search finds a witness" between the best seed and
//!    `upper`; the witness is replayed on the exact plant before it counts.

use super::fraction::fraction_of_limit;
use super::mpc::Mpc;
use super::refute::{refute, survivors, Refutation, RefuteOptions};
use super::track::TrackBound;
use super::witness::{axis_name, beam, controller_actions, lqr_law, BeamOptions, Witness};
use crate::basin::{bisect, Axis, STUDY_BRACKET, STUDY_ITERATIONS};
use polebench_control::Controller;
use polebench_core::Result;
use polebench_plants::cartpole::env::MAX_EPISODE_STEPS;
use polebench_plants::cartpole::CartPole;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Budgets of one axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisOptions {
    /// Horizon of the receding-horizon controller used as a seed.
    pub mpc_horizon: u32,
    /// Halvings of each controller's bisection.
    pub controller_iterations: u32,
    pub beam: BeamOptions,
    /// Halvings of the witness bisection.
    pub witness_iterations: u32,
    pub refute: RefuteOptions,
    /// Halvings of the refutation bisection.
    pub refute_iterations: u32,
    /// Brute-force cross-check of the refutation when its horizon is at most this.
    pub brute_force_max_steps: u32,
    /// The ẋ₀ axis's own search, deeper than `refute`: there the track's end binds late, and
    /// every step the exact search resolves before the track bound takes over tightens the
    /// bound (measured: depth 40 → 2.8265, 60 → 2.8163, 80 → 2.7939 m/s). `None` (files
    /// written before it existed): `refute`.
    #[serde(default)]
    pub x_dot_refute: Option<RefuteOptions>,
}

impl Default for AxisOptions {
    fn default() -> Self {
        AxisOptions {
            mpc_horizon: 7,
            controller_iterations: STUDY_ITERATIONS,
            beam: BeamOptions { handoffs: 4, ..BeamOptions::default() },
            witness_iterations: 24,
            refute: RefuteOptions {
                max_depth: 40,
                max_states: 4_000_000,
                pole_bound: true,
                track_bound: true,
            },
            refute_iterations: 48,
            brute_force_max_steps: 16,
            // Depth 60 costs about what depth 40 did (the open branches close by then); depth
            // 80 is `polebench limit --axis x_dot --x-dot-depth 80` (minutes, not seconds).
            x_dot_refute: Some(RefuteOptions {
                max_depth: 60,
                max_states: 4_000_000,
                pole_bound: true,
                track_bound: true,
            }),
        }
    }
}

impl AxisOptions {
    /// The refutation search used on `axis`.
    pub fn refute_options(&self, axis: Axis) -> &RefuteOptions {
        match (axis, &self.x_dot_refute) {
            (Axis::XDot, Some(r)) => r,
            _ => &self.refute,
        }
    }
}

/// Where the search looks along each axis: `[0, end]` (the cart-pole's limit has no second link,
/// so its speeds and angles share the first link's brackets).
pub fn bracket_end(axis: Axis) -> f64 {
    match axis {
        Axis::ThetaDot | Axis::ThetaDot2 | Axis::XDot => 5.0,
        // Past 12° every sequence terminates at step 1, and past the track's end at step 1 too.
        Axis::Theta | Axis::Theta2 => 0.5,
        Axis::X => 2.5,
    }
}

/// One controller's critical value on the axis, and what fraction of the limit it is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerPoint {
    pub label: String,
    /// The bisection's surviving end (`null` when the bracket was invalid).
    pub critical: Option<f64>,
    /// `critical / upper` and `critical / lower`: the fraction of the limit, bracketed.
    pub fraction_low: Option<f64>,
    pub fraction_high: Option<f64>,
}

/// The bound-free cross-check of a short refutation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BruteForce {
    pub steps: u32,
    pub sequences: u64,
    /// Sequences that survive all `steps` steps (0 confirms the refutation).
    pub survivors: u64,
}

/// The upper end's certificate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UpperCertificate {
    pub value: f64,
    /// Which bounds closed branches, in words.
    pub method: String,
    pub search: Refutation,
    pub brute_force: Option<BruteForce>,
}

/// The lower end's certificate (the file holds the actions and states).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LowerCertificate {
    pub value: f64,
    pub found_by: String,
    pub max_abs_x: f64,
    pub max_abs_theta: f64,
    /// The witness file, relative to the run directory.
    pub file: String,
}

/// The limit along one axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisLimit {
    /// `theta_dot`, `x_dot` or `theta`.
    pub axis: String,
    pub lower: f64,
    pub upper: f64,
    /// `upper − lower`.
    pub gap: f64,
    pub witness: LowerCertificate,
    pub refutation: UpperCertificate,
    /// LQR and the receding-horizon controller on the same axis.
    pub controllers: Vec<ControllerPoint>,
    pub wall_s: f64,
}

fn method(r: &Refutation) -> String {
    let mut used = vec!["termination test"];
    if r.pole_pruned > 0 {
        used.push("pole bound");
    }
    if r.track_pruned > 0 {
        used.push("track bound");
    }
    if r.depth == 0 {
        let bound = if r.pole_pruned > 0 { "pole" } else { "track" };
        return format!("the {bound} bound at the start itself");
    }
    format!(
        "exhaustive search to depth {}, branches closed by the {}; only bit-identical states merged",
        r.depth,
        used.join(", ")
    )
}

/// A controller's bisection on `axis`, and its surviving episode as a witness.
fn seed<C: Controller>(c: &C, axis: Axis, iterations: u32) -> (Option<f64>, Option<Witness>) {
    // The study's bracket, so that LQR's figure is the one `polebench lqr` reports.
    let b = bisect(c, &CartPole::default(), axis, STUDY_BRACKET, iterations, 500);
    let witness = b.critical.and_then(|v| {
        let actions = controller_actions(c, polebench_plants::cartpole::start(axis, v), MAX_EPISODE_STEPS)?;
        Witness::new(axis_name(axis), v, polebench_plants::cartpole::start(axis, v), actions, c.name()).ok()
    });
    (b.critical, witness)
}

/// Halve `[lo, hi]` up to `iterations` times (or to a relative 1e-12) on `test`, whose
/// certificate, when it gives one, moves the end named by `found_moves_hi`; returns the final
/// interval and the last certificate found.
fn bisect_certified<T>(
    (mut lo, mut hi): (f64, f64),
    iterations: u32,
    found_moves_hi: bool,
    test: impl Fn(f64) -> Option<T>,
) -> (f64, f64, Option<T>) {
    let mut last = None;
    for _ in 0..iterations {
        if hi - lo <= 1e-12 * hi {
            break;
        }
        let mid = 0.5 * (lo + hi);
        match (test(mid), found_moves_hi) {
            (Some(c), true) => (hi, last) = (mid, Some(c)),
            (Some(c), false) => (lo, last) = (mid, Some(c)),
            (None, true) => lo = mid,
            (None, false) => hi = mid,
        }
    }
    (lo, hi, last)
}

/// The smallest value whose refutation covers everything above it, between `from` and the
/// bracket's end, with its certificate.
fn upper_bound(
    axis: Axis,
    opts: &AxisOptions,
    track: Option<&TrackBound>,
    from: f64,
) -> Result<(f64, Refutation)> {
    let search = opts.refute_options(axis);
    let refuted = |v: f64| {
        let r = refute(polebench_plants::cartpole::start(axis, v), search, track, Some(axis));
        (r.refuted && r.covers_larger).then_some(r)
    };
    let end = bracket_end(axis);
    let at_end = refuted(end).ok_or_else(|| {
        let name = axis_name(axis);
        polebench_core::Error::Numerical(format!(
            "limit on {name}: the search cannot refute the bracket's end {end}"
        ))
    })?;
    let (_, hi, cert) = bisect_certified((from, end), opts.refute_iterations, true, refuted);
    Ok((hi, cert.unwrap_or(at_end)))
}

/// The largest value below `upper` at which the beam finds a witness, if above `from`.
fn lower_bound(
    axis: Axis,
    opts: &AxisOptions,
    track: Option<&TrackBound>,
    mpc: &Mpc,
    from: f64,
    upper: f64,
) -> Option<Witness> {
    let how = format!(
        "beam search (width {}, quantum {}, ranked by LQR cost-to-go) handing over to {}",
        opts.beam.width,
        opts.beam.quantum,
        mpc.name()
    );
    let found = |v: f64| {
        let actions = beam(polebench_plants::cartpole::start(axis, v), &opts.beam, track, mpc)?;
        Witness::new(axis_name(axis), v, polebench_plants::cartpole::start(axis, v), actions, how.clone())
            .ok()
    };
    bisect_certified((from, upper), opts.witness_iterations, false, found).2
}

/// Bracket the limit on `axis`. Returns the summary and the witness to write out.
pub fn axis_limit(
    axis: Axis,
    opts: &AxisOptions,
    track: Option<&TrackBound>,
) -> Result<(AxisLimit, Witness)> {
    let t0 = Instant::now();
    let name = axis_name(axis);
    let (lqr, _) = lqr_law();
    let mpc = Mpc::new(opts.mpc_horizon)?;
    let it = opts.controller_iterations;
    let seeds: [_; 2] = rayon::join(|| seed(&lqr, axis, it), || seed(&mpc, axis, it)).into();
    let mut best: Witness = seeds
        .iter()
        .filter_map(|s| s.1.clone())
        .max_by(|a, b| a.value.total_cmp(&b.value))
        .ok_or_else(|| {
            polebench_core::Error::Numerical(format!("limit on {name}: no controller survives the origin"))
        })?;

    let (upper, cert) = upper_bound(axis, opts, track, best.value)?;
    if let Some(w) = lower_bound(axis, opts, track, &mpc, best.value, upper) {
        best = w;
    }

    let brute_force = (cert.horizon <= opts.brute_force_max_steps).then(|| BruteForce {
        steps: cert.horizon,
        sequences: 1u64 << cert.horizon,
        survivors: survivors(polebench_plants::cartpole::start(axis, upper), cert.horizon),
    });
    let lower = best.value;
    let controllers = [lqr.name(), mpc.name()]
        .into_iter()
        .zip(&seeds)
        .map(|(label, (critical, _))| {
            let f = critical.map(|c| fraction_of_limit(c, lower, upper));
            ControllerPoint {
                label,
                critical: *critical,
                fraction_low: f.map(|f| f.0),
                fraction_high: f.map(|f| f.1),
            }
        })
        .collect();
    let limit = AxisLimit {
        axis: name.into(),
        lower,
        upper,
        gap: upper - lower,
        witness: LowerCertificate {
            value: lower,
            found_by: best.found_by.clone(),
            max_abs_x: best.max_abs_x,
            max_abs_theta: best.max_abs_theta,
            file: super::files::witness(axis),
        },
        refutation: UpperCertificate { value: upper, method: method(&cert), search: cert, brute_force },
        controllers,
        wall_s: t0.elapsed().as_secs_f64(),
    };
    Ok((limit, best))
}
