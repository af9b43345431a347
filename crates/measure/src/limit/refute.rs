//! Refutations: a proof that *every* action sequence from a start terminates.
//!
//! [`refute`] enumerates the tree of action sequences breadth first on the exact plant. A
//! branch closes when its state terminates (CartPole-v1's test), or when a sound bound proves
//! that every continuation terminates: the pole bound ([`super::pole`]) or the track bound
//! ([`super::track`]). The only merging is of *bit-identical* states at the same depth, which
//! have identical futures; nothing is merged by nearness or dominance, so a refutation is
//! exactly as strong as the bounds it used. [`Refutation`] records what closed each branch.
//!
//! [`survivors`] is the same question without any pruning: it counts, by brute force over all
//! `2^k` sequences, those that survive `k` steps — the independent check the tests hold the
//! search against.

use super::pole;
use super::track::{TrackBound, TrackSide};
use crate::basin::Axis;
use polebench_plants::cartpole::{explicit_euler, Params, State};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How far the search may go, and which bounds it may use.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RefuteOptions {
    /// Depth `K` beyond which an open branch makes the search give up.
    pub max_depth: u32,
    /// States the search may expand before it gives up.
    pub max_states: u64,
    pub pole_bound: bool,
    pub track_bound: bool,
}

impl Default for RefuteOptions {
    fn default() -> Self {
        RefuteOptions { max_depth: 40, max_states: 20_000_000, pole_bound: true, track_bound: true }
    }
}

/// The outcome of one search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Refutation {
    /// Every branch closed.
    pub refuted: bool,
    /// The depth at which the last branch closed (or the search stopped).
    pub depth: u32,
    /// When refuted: every sequence has terminated by this step (≥ `depth` when a bound closed
    /// a branch, since a bound proves termination some steps ahead).
    pub horizon: u32,
    /// States expanded (each tries both actions).
    pub states_explored: u64,
    /// Branches closed by CartPole-v1's termination test.
    pub terminated: u64,
    /// Branches closed by the pole bound.
    pub pole_pruned: u64,
    /// Branches closed by the track bound.
    pub track_pruned: u64,
    /// Bit-identical states at the same depth merged into one.
    pub duplicates_merged: u64,
    /// Branches still open when the search stopped (0 when refuted).
    pub open: u64,
    /// Refuted, and every branch closed for a reason that also closes it from any larger start
    /// value on the axis searched — so every larger value is refuted too.
    pub covers_larger: bool,
    /// Open states after each step, from depth 1.
    pub open_per_depth: Vec<u64>,
}

/// A closed branch, with whether its reason also closes it from every start further along
/// the axis (see [`Refutation::covers_larger`]).
enum Child {
    Terminated(bool),
    Pole(u32, bool),
    Track(u32, bool),
    Open(State),
}

/// Whether a closure of this kind carries over to every larger start value on `axis`.
///
/// - ẋ₀: the pole's path does not depend on ẋ₀ at all (bit for bit), and `x`, `ẋ` grow with
///   it (float addition is monotone); so every pole closure carries over, and so does every
///   +x closure, but not a −x one.
/// - θ̇₀ and θ₀: a larger start is componentwise larger in `(θ, θ̇)`, the pole map is monotone,
///   so passing +12° and the forward pole bound carry over; nothing else does.
fn upward(axis: Option<Axis>, theta_plus: bool, theta_minus: bool, x_plus: bool, kind: Closure) -> bool {
    match (axis, kind) {
        (None, _) => false,
        (Some(Axis::XDot), Closure::Terminal) => theta_plus || theta_minus || x_plus,
        (Some(Axis::XDot), Closure::Pole(_)) => true,
        (Some(Axis::XDot), Closure::Track(side)) => side == TrackSide::Plus,
        (Some(_), Closure::Terminal) => theta_plus,
        (Some(_), Closure::Pole(side)) => side == pole::Side::Forward,
        (Some(_), Closure::Track(_)) => false,
    }
}

#[derive(Clone, Copy)]
enum Closure {
    Terminal,
    Pole(pole::Side),
    Track(TrackSide),
}

fn classify(
    p: &Params,
    s: State,
    opts: &RefuteOptions,
    track: Option<&TrackBound>,
    axis: Option<Axis>,
) -> Child {
    let t = p.theta_threshold;
    let up = |kind| upward(axis, s[2] > t, s[2] < -t, s[0] > p.x_threshold, kind);
    if p.is_terminal(&s) {
        return Child::Terminated(up(Closure::Terminal));
    }
    if opts.pole_bound {
        if let Some(d) = pole::doomed(p, &s) {
            return Child::Pole(d.within, up(Closure::Pole(d.side)));
        }
    }
    if let Some(tb) = track.filter(|_| opts.track_bound) {
        if let Some(d) = tb.doomed(&s) {
            return Child::Track(d.remaining, up(Closure::Track(d.side)));
        }
    }
    Child::Open(s)
}

impl Refutation {
    /// Count a closed branch at `depth` (returning `None`), or hand back an open state.
    fn tally(&mut self, c: Child, depth: u32) -> Option<State> {
        let (count, ahead, up) = match c {
            Child::Open(s) => return Some(s),
            Child::Terminated(up) => (&mut self.terminated, 0, up),
            Child::Pole(k, up) => (&mut self.pole_pruned, k, up),
            Child::Track(k, up) => (&mut self.track_pruned, k, up),
        };
        *count += 1;
        self.covers_larger &= up;
        self.horizon = self.horizon.max(depth + ahead);
        None
    }
}

/// Search every action sequence from `s0` for one that stays open past `opts.max_depth`;
/// refuted when none does. `axis`, when `s0` is the origin perturbed along it, lets the search
/// say whether the refutation also covers every larger value.
pub fn refute(s0: State, opts: &RefuteOptions, track: Option<&TrackBound>, axis: Option<Axis>) -> Refutation {
    let p = Params::default();
    let mut r = Refutation {
        refuted: false,
        depth: 0,
        horizon: 0,
        states_explored: 0,
        terminated: 0,
        pole_pruned: 0,
        track_pruned: 0,
        duplicates_merged: 0,
        open: 1,
        covers_larger: true,
        open_per_depth: vec![],
    };
    // The start itself may already be bound to fail (CartPole-v1 never tests the start state
    // itself, so only the bounds may close it).
    let root = match classify(&p, s0, opts, track, axis) {
        Child::Terminated(_) => Child::Open(s0),
        c => c,
    };
    let mut layer = match r.tally(root, 0) {
        Some(s) => vec![s],
        None => {
            r.refuted = true;
            r.open = 0;
            return r;
        }
    };
    for depth in 1..=opts.max_depth {
        if r.states_explored + layer.len() as u64 > opts.max_states {
            break;
        }
        r.states_explored += layer.len() as u64;
        let children: Vec<Child> = layer
            .par_iter()
            .flat_map_iter(|s| {
                [0u8, 1].map(|a| classify(&p, explicit_euler(&p, s, p.action_force(a)), opts, track, axis))
            })
            .collect();
        let mut next: Vec<State> = children.into_iter().filter_map(|c| r.tally(c, depth)).collect();
        let before = next.len();
        next.sort_unstable_by_key(|s| s.map(f64::to_bits));
        next.dedup_by_key(|s| s.map(f64::to_bits));
        r.duplicates_merged += (before - next.len()) as u64;
        r.depth = depth;
        r.open_per_depth.push(next.len() as u64);
        layer = next;
        if layer.is_empty() {
            r.refuted = true;
            break;
        }
    }
    r.open = layer.len() as u64;
    if !r.refuted {
        r.horizon = 0;
        r.covers_larger = false;
    }
    r
}

/// The most memory one search with `opts` can hold, in bytes: its widest layer is at most
/// `min(max_states, 2^max_depth)` states, held as the layer, its two children each and the
/// next layer before duplicates merge.
pub fn peak_bytes(opts: &RefuteOptions) -> u64 {
    let per_state = std::mem::size_of::<State>() * 3 + std::mem::size_of::<Child>() * 2;
    let widest =
        if opts.max_depth >= 63 { opts.max_states } else { opts.max_states.min(1u64 << opts.max_depth) };
    widest.saturating_mul(per_state as u64)
}

/// By brute force over all `2^k` sequences, no pruning: how many survive `k` steps from `s0`.
pub fn survivors(s0: State, k: u32) -> u64 {
    fn go(p: &Params, s: &State, left: u32) -> u64 {
        if left == 0 {
            return 1;
        }
        [0u8, 1]
            .iter()
            .map(|&a| {
                let n = explicit_euler(p, s, p.action_force(a));
                if p.is_terminal(&n) {
                    0
                } else {
                    go(p, &n, left - 1)
                }
            })
            .sum()
    }
    go(&Params::default(), &s0, k)
}
