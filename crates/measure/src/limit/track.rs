//! The track bound: a proof, from one state, that every action sequence runs the cart off the
//! track (or drops the pole) — the refutation on ẋ₀, where the pole bound alone proves nothing.
//!
//! ## The identity it rests on
//! The closed form gives, exactly (real arithmetic), `ẍ·cos θ = g·sin θ − (4l/3)·θ̈`. With the
//! explicit-Euler steps this makes the cart a *function of the pole's path*: put
//! `w = ẋ + (4l/3)·θ̇·sec θ` and `z = x + (4l/3)·gd(θ)` (`gd⁻¹`: `d gd/dθ = sec θ`); then per step
//!
//! ```text
//! w' = w + τ·g·tan θ + d,   d = (4l/3)·τ·θ̇·θ̇'·sec ξ tan ξ        (ξ between θ and θ')
//! z' = z + τ·w + e,         e = ½·(4l/3)·τ²·θ̇²·sec ξ tan ξ
//! ```
//! so `x_k = z₀ + kτ·w₀ + Σ e + τ·Σ (k−1−i)·(τg·tan θᵢ + dᵢ) − (4l/3)·gd(θ_k)`: the force has
//! disappeared, the cart can only slow down as fast as the pole's lean lets it
//! (`g·tan 12° ≈ 2.08 m/s²`), and every term depends on `(θ, θ̇)` alone.
//!
//! ## The bound
//! A dynamic programme over a grid of cells in `(θ, θ̇)` — `|θ| ≤ 12°`, `|θ̇| ≤ B` with `B`
//! chosen so that every state beyond it is pole-doomed ([`super::pole`]) — computes, for each
//! cell, a lower bound on the *time-averaged* position `Σ μ_k x_k` over a window
//! `μ = uniform on steps (R−W, R]`, minimised over all action sequences that keep the pole up
//! and out of pole-doomed cells. The average is a lower bound on the largest `x` of the window,
//! so if it exceeds 2.4 m, every such sequence has left the track by step `R`; the others have
//! fallen. (A single time `k` — `μ` a point — is beaten by sequences that swing the pole
//! forward at the last moment to pull the cart back; averaging over a window closes most of
//! that gap.) Soundness per step:
//! - a cell's image under one action is enclosed by the images of its two corners (the pole map
//!   is monotone, see [`super::pole`]), widened by 1e-12 for the plant's rounding;
//! - `e`, `d` and `tan θ` are bounded over the cell and its image with outward-rounded
//!   [`Interval`]s; `gd(θ)` by its monotonicity;
//! - cells whose every point is pole-doomed, and images outside `|θ| ≤ 12°`, contribute `+∞`;
//! - a state's value is its cell's, so the bound at a state is the cell's minimum.
//!
//! The final comparison keeps [`MARGIN`] = 1e-9 m in hand for the float plant's departure from
//! the real-arithmetic identity (below 1e-10 m over 200 steps: ~1e-14 per step, weighted by at
//! most `k·τ`). The −2.4 m edge is the same bound applied to the mirror-image state.
//!
//! What limits it: the grid. Each step the abstract pole may land anywhere in the cells its
//! image touches, a small free control authority that lets it lean back a little sooner; the
//! bound tightens as the cells shrink (at about the cost of their number), and the window
//! leaves a small gap of its own.

use super::interval::Interval;
use super::pole;
use polebench_core::{Error, Result};
use polebench_plants::cartpole::{explicit_euler, Params, State};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Metres kept in hand in the final comparison against the track's end.
pub const MARGIN: f64 = 1e-9;
/// How far each cell's image is widened for the plant's rounding.
const IMAGE_SLACK: f64 = 1e-12;

/// The grid and the windows of the dynamic programme.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackOptions {
    /// Cells across `θ ∈ [−12°, 12°]`.
    pub theta_cells: u32,
    /// Cells across `θ̇ ∈ [−B, B]`.
    pub rate_cells: u32,
    /// Window widths `W` (steps).
    pub widths: Vec<u32>,
    /// Window ends `R` (steps after the state), `from..=to` by `step`.
    pub remaining_from: u32,
    pub remaining_to: u32,
    pub remaining_step: u32,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            theta_cells: 400,
            rate_cells: 600,
            widths: vec![40],
            remaining_from: 40,
            remaining_to: 140,
            remaining_step: 5,
        }
    }
}

impl TrackOptions {
    fn validate(&self) -> Result<()> {
        let bad = |detail: String| Err(Error::invalid("track bound options", detail));
        if !(4..=4000).contains(&self.theta_cells) || !(4..=8000).contains(&self.rate_cells) {
            return bad(format!("grid {}×{} (need 4..=4000 × 4..=8000)", self.theta_cells, self.rate_cells));
        }
        let max_w = self.widths.iter().copied().max().unwrap_or(0);
        if self.widths.is_empty() || self.widths.contains(&0) {
            return bad("widths must be a non-empty list of positive step counts".into());
        }
        if self.remaining_step == 0
            || self.remaining_from < max_w
            || self.remaining_to < self.remaining_from
            || self.remaining_to > 400
        {
            return bad(format!(
                "window ends {}..={} by {} (need widest window {} ≤ from ≤ to ≤ 400, step > 0)",
                self.remaining_from, self.remaining_to, self.remaining_step, max_w
            ));
        }
        Ok(())
    }
}

/// One axis of the grid: cells `[edge(i), edge(i+1)]`, closed, `i < n`.
#[derive(Clone, Copy, Debug)]
struct Cells {
    base: f64,
    h: f64,
    n: usize,
}

impl Cells {
    fn edge(&self, i: usize) -> f64 {
        if i == self.n {
            // The far edge exactly, not base + n·h rounded.
            -self.base
        } else {
            self.base + i as f64 * self.h
        }
    }

    /// A cell holding `v`, if `v` is on the grid.
    fn locate(&self, v: f64) -> Option<usize> {
        if !(v >= self.edge(0) && v <= self.edge(self.n)) {
            return None;
        }
        let mut i = (((v - self.base) / self.h).floor().max(0.0) as usize).min(self.n - 1);
        while i > 0 && v < self.edge(i) {
            i -= 1;
        }
        while i + 1 < self.n && v > self.edge(i + 1) {
            i += 1;
        }
        Some(i)
    }

    /// The cells meeting `[lo, hi]`, if any.
    fn range(&self, lo: f64, hi: f64) -> Option<(u32, u32)> {
        if hi < self.edge(0) || lo > self.edge(self.n) {
            return None;
        }
        let a = self.locate(lo.max(self.edge(0)))?;
        let b = self.locate(hi.min(self.edge(self.n)))?;
        // A value on a shared edge belongs to both cells: take the wider range.
        let a = if a > 0 && lo <= self.edge(a) { a - 1 } else { a };
        let b = if b + 1 < self.n && hi >= self.edge(b + 1) { b + 1 } else { b };
        Some((a as u32, b as u32))
    }
}

/// One action from one cell: the cells its image meets and the lower bounds of its terms.
#[derive(Clone, Copy, Debug)]
struct Transition {
    theta: (u32, u32),
    rate: (u32, u32),
    /// Lower bound of `e` (the `z` increment beyond `τw`).
    e: f64,
    /// Lower bound of `τg·tan θ + d` (the `w` increment).
    dw: f64,
}

/// The bound's values for one window, one per cell (rounded down to f32), as the programme
/// makes them.
#[derive(Clone, Debug)]
struct Window {
    end: WindowEnd,
    values: Vec<f32>,
}

/// Which window a value is for.
#[derive(Clone, Copy, Debug)]
struct WindowEnd {
    width: u32,
    remaining: u32,
}

/// Which end of the track every sequence runs into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackSide {
    Plus,
    Minus,
}

/// A proof from one state: every sequence has terminated by `remaining` steps.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrackDoom {
    pub side: TrackSide,
    pub remaining: u32,
    pub width: u32,
    /// The lower bound on the window's mean `|x|` (m), above 2.4.
    pub bound: f64,
}

/// A lower bound on the mean `x` over steps `(remaining − width, remaining]` ahead of a state
/// (`+∞`: no sequence keeps the pole up that long).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowBound {
    pub mean_x: f64,
    pub remaining: u32,
    pub width: u32,
}

/// The dynamic programme's tables, built once and queried per state.
pub struct TrackBound {
    params: Params,
    theta: Cells,
    rate: Cells,
    /// States with `|θ̇|` beyond this are pole-doomed.
    pub rate_bound: f64,
    pub options: TrackOptions,
    dead: Vec<bool>,
    windows: Vec<WindowEnd>,
    /// Every window's value of cell `c` at `values[c·windows.len()..][..windows.len()]`: a
    /// query reads all windows of one cell, and with one table per window (each larger than
    /// L2) that was a cache miss per window.
    values: Vec<f32>,
}

/// `4l/3`, the pole's effective length in the identity.
fn l43(p: &Params) -> f64 {
    4.0 * p.length / 3.0
}

/// `gd⁻¹(θ) = ln(sec θ + tan θ)`, the antiderivative of `sec`.
fn inv_gd(theta: f64) -> f64 {
    theta.tan().asinh()
}

fn down32(v: f64) -> f32 {
    let f = v as f32;
    if f as f64 > v {
        f.next_down()
    } else {
        f
    }
}

/// The smallest `B` (in steps of 0.05) beyond which every state with `θ ≥ −12°` is doomed
/// forward, proven at the one corner `(−12°, B)` that bounds them all.
fn doomed_rate_bound(p: &Params) -> Result<f64> {
    (20..=100)
        .map(|i| i as f64 * 0.05)
        .find(|&b| pole::forward(p, &[0.0, 0.0, -p.theta_threshold, b]).is_some())
        .ok_or_else(|| Error::Numerical("track bound: no rate bound proves the pole doomed".into()))
}

impl TrackBound {
    /// Build the tables for CartPole-v1 (a few seconds at the default grid, on all cores).
    pub fn build(opts: &TrackOptions) -> Result<Self> {
        opts.validate()?;
        let p = Params::default();
        let t = p.theta_threshold;
        let b = doomed_rate_bound(&p)?;
        let theta = Cells { base: -t, h: 2.0 * t / opts.theta_cells as f64, n: opts.theta_cells as usize };
        let rate = Cells { base: -b, h: 2.0 * b / opts.rate_cells as f64, n: opts.rate_cells as usize };
        let mut bound = TrackBound {
            params: p,
            theta,
            rate,
            rate_bound: b,
            options: opts.clone(),
            dead: vec![],
            windows: vec![],
            values: vec![],
        };
        let n = theta.n * rate.n;
        let (dead, trans): (Vec<bool>, Vec<[Option<Transition>; 2]>) =
            (0..n).into_par_iter().map(|c| bound.cell(c / rate.n, c % rate.n)).unzip();
        bound.dead = dead;
        let tables: Vec<Window> = opts.widths.iter().flat_map(|&w| bound.programme(&trans, w)).collect();
        bound.windows = tables.iter().map(|t| t.end).collect();
        let mut values = vec![0.0; n * tables.len()];
        values.par_chunks_mut(tables.len().max(1)).enumerate().for_each(|(c, cell)| {
            for (v, t) in cell.iter_mut().zip(&tables) {
                *v = t.values[c];
            }
        });
        bound.values = values;
        Ok(bound)
    }

    /// Cells on the grid, and how many of them are wholly pole-doomed.
    pub fn cells(&self) -> (usize, usize) {
        (self.dead.len(), self.dead.iter().filter(|&&d| d).count())
    }

    /// Whether cell `(i, j)` is wholly doomed, and its two transitions.
    fn cell(&self, i: usize, j: usize) -> (bool, [Option<Transition>; 2]) {
        let p = &self.params;
        let th = Interval::new(self.theta.edge(i), self.theta.edge(i + 1));
        let rt = Interval::new(self.rate.edge(j), self.rate.edge(j + 1));
        // Every point is ≥ the low corner and ≤ the high corner.
        let dead = pole::forward(p, &[0.0, 0.0, th.lo, rt.lo]).is_some()
            || pole::backward(p, &[0.0, 0.0, th.hi, rt.hi]).is_some();
        let trans = [0u8, 1].map(|a| self.transition(th, rt, p.action_force(a)));
        (dead, trans)
    }

    fn transition(&self, th: Interval, rt: Interval, force: f64) -> Option<Transition> {
        let p = &self.params;
        let lo = explicit_euler(p, &[0.0, 0.0, th.lo, rt.lo], force);
        let hi = explicit_euler(p, &[0.0, 0.0, th.hi, rt.hi], force);
        let img_th = Interval::new(lo[2].min(hi[2]) - IMAGE_SLACK, lo[2].max(hi[2]) + IMAGE_SLACK);
        let img_rt = Interval::new(lo[3].min(hi[3]) - IMAGE_SLACK, lo[3].max(hi[3]) + IMAGE_SLACK);
        // Past 12° is terminated, past B is doomed: neither leads anywhere the bound must follow.
        let theta = self.theta.range(img_th.lo, img_th.hi)?;
        let rate = self.rate.range(img_rt.lo, img_rt.hi)?;
        let st = th.hull(img_th).sec_tan();
        let k = l43(p);
        let e = (rt.square().scale(p.tau * p.tau) * st).scale(0.5 * k);
        let d = (rt * img_rt * st).scale(k * p.tau);
        let mut tan_lo = th.lo.tan();
        for _ in 0..2 {
            tan_lo = tan_lo.next_down();
        }
        let gt = (p.tau * p.gravity * tan_lo).next_down().next_down();
        Some(Transition { theta, rate, e: e.lo, dw: (gt + d.lo).next_down() })
    }

    /// The backward recursion for windows of width `w`, keeping the tables of the requested ends.
    fn programme(&self, trans: &[[Option<Transition>; 2]], w: u32) -> Vec<Window> {
        let o = &self.options;
        let r_max = o.remaining_to;
        let k = l43(&self.params);
        let tau = self.params.tau;
        let mu = 1.0 / w as f64;
        let first = r_max + 1 - w; // the window is steps first..=r_max
        let nr = self.rate.n;
        // Lower bound of −(4l/3)·gd⁻¹(θ) on each θ column: gd⁻¹ increases.
        let gd_lo: Vec<f64> = (0..self.theta.n)
            .map(|i| (-k * inv_gd(self.theta.edge(i + 1))).next_down().next_down())
            .collect();
        let init = |c: usize| if self.dead[c] { f64::INFINITY } else { mu * gd_lo[c / nr] };
        let mut v: Vec<f64> = (0..self.dead.len()).map(init).collect();
        let mut next = vec![0.0; v.len()];
        let mut kept = Vec::new();
        for j in (0..r_max).rev() {
            let later = (r_max + 1 - first.max(j + 1)) as f64;
            let m1 = later * mu;
            let m2 = tau * mu * (first.max(j + 2)..=r_max).map(|kk| (kk - 1 - j) as f64).sum::<f64>();
            let mu_j = if j >= first { mu } else { 0.0 };
            next.par_chunks_mut(nr).enumerate().for_each(|(i, row)| {
                for (jj, out) in row.iter_mut().enumerate() {
                    let c = i * nr + jj;
                    *out = if self.dead[c] {
                        f64::INFINITY
                    } else {
                        let best = trans[c]
                            .iter()
                            .flatten()
                            .map(|t| m1 * t.e + m2 * t.dw + self.rect_min(&v, t))
                            .fold(f64::INFINITY, f64::min);
                        best + mu_j * gd_lo[i]
                    };
                }
            });
            std::mem::swap(&mut v, &mut next);
            let remaining = r_max - j;
            if remaining >= o.remaining_from
                && (remaining - o.remaining_from).is_multiple_of(o.remaining_step)
            {
                let end = WindowEnd { width: w, remaining };
                kept.push(Window { end, values: v.iter().map(|&x| down32(x)).collect() });
            }
        }
        kept
    }

    fn rect_min(&self, v: &[f64], t: &Transition) -> f64 {
        let nr = self.rate.n;
        let mut m = f64::INFINITY;
        for i in t.theta.0..=t.theta.1 {
            let row = &v[i as usize * nr..(i as usize + 1) * nr];
            for &x in &row[t.rate.0 as usize..=t.rate.1 as usize] {
                m = m.min(x);
            }
        }
        m
    }

    /// The best lower bound, over the windows, on the mean `x` of a window ahead of `s`
    /// (toward +x), with its window (the last of equal ones); `None` when `s` is off the grid.
    pub fn lower_mean_x(&self, s: &State) -> Option<WindowBound> {
        self.window_bounds(s)?.max_by(|a, b| a.mean_x.total_cmp(&b.mean_x))
    }

    /// The lower bound of every window ahead of `s`, in window order; `None` when `s` is off the
    /// grid. An iterator, not a vector: the searches ask this of every state they reach, twice
    /// (the state and its mirror), and allocating the list each time was a tenth of their time.
    pub fn window_bounds(&self, s: &State) -> Option<impl Iterator<Item = WindowBound> + '_> {
        let c = self.theta.locate(s[2])? * self.rate.n + self.rate.locate(s[3])?;
        let k = l43(&self.params);
        let w_now = s[1] + k * s[3] / s[2].cos();
        let z_now = s[0] + k * inv_gd(s[2]);
        let tau = self.params.tau;
        let values = &self.values[c * self.windows.len()..][..self.windows.len()];
        Some(self.windows.iter().zip(values).map(move |(win, &v)| {
            let v = v as f64;
            let kbar = win.remaining as f64 - (win.width as f64 - 1.0) / 2.0;
            let mean_x = if v.is_infinite() { v } else { z_now + tau * w_now * kbar + v - MARGIN };
            WindowBound { mean_x, remaining: win.remaining, width: win.width }
        }))
    }

    /// A proof that every sequence from `s` leaves the track (or drops the pole), if the
    /// tables give one: toward +x from `s` itself, toward −x from its mirror image.
    pub fn doomed(&self, s: &State) -> Option<TrackDoom> {
        let x_max = self.params.x_threshold;
        let check = |st: &State, side| {
            self.lower_mean_x(st).filter(|b| b.mean_x > x_max).map(|b| TrackDoom {
                side,
                remaining: b.remaining,
                width: b.width,
                bound: if b.mean_x.is_finite() { b.mean_x } else { f64::MAX },
            })
        };
        check(s, TrackSide::Plus).or_else(|| check(&pole::mirror(s), TrackSide::Minus))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_control::Controller;

    fn small() -> TrackBound {
        let opts = TrackOptions {
            theta_cells: 60,
            rate_cells: 90,
            widths: vec![20, 40],
            remaining_from: 40,
            remaining_to: 100,
            remaining_step: 10,
        };
        TrackBound::build(&opts).unwrap()
    }

    /// The bound may never exceed what an actual sequence achieves. The sequences that come
    /// closest are the receding-horizon controller's, braking as hard as it can from a fast
    /// start: from every tenth state of their episodes, every window's bound must stay below the
    /// mean `x` the episode then actually had over that window.
    #[test]
    fn never_exceeds_the_window_mean_of_a_hard_braking_episode() {
        let tb = small();
        let p = Params::default();
        let mpc = super::super::mpc::Mpc::new(6).unwrap();
        let mut checked = 0;
        let mut closest = f64::INFINITY;
        for s0 in [[0.0, 2.5, 0.0, 0.0], [0.0, 2.76, 0.0, 0.0], [0.0, 0.0, 0.0, 2.2], [0.5, -2.0, 0.05, 1.0]]
        {
            let mut s = s0;
            let mut states = vec![s0];
            for _ in 0..200 {
                s = explicit_euler(&p, &s, mpc.act(&s).force(&p));
                states.push(s);
            }
            assert!(states.iter().all(|s| !p.is_terminal(s)), "the episode from {s0:?} must survive");
            for k in (0..100).step_by(10) {
                for b in tb.window_bounds(&states[k]).into_iter().flatten() {
                    let (r, w) = (b.remaining as usize, b.width as usize);
                    let mean = states[k + r + 1 - w..=k + r].iter().map(|s| s[0]).sum::<f64>() / w as f64;
                    assert!(
                        b.mean_x <= mean,
                        "bound {} above the mean {mean} (state {k}, window {r})",
                        b.mean_x
                    );
                    closest = closest.min(mean - b.mean_x);
                    checked += 1;
                }
            }
        }
        assert!(checked > 100, "{checked} windows compared");
        // And it is not vacuous: braking from 2.76 m/s comes within ten centimetres of it, even on this coarse grid.
        assert!(closest < 0.1, "closest measured mean is {closest} m above the bound");
    }

    #[test]
    fn a_cart_far_too_fast_is_doomed_and_the_origin_is_not() {
        let tb = small();
        let d = tb.doomed(&[0.0, 6.0, 0.0, 0.0]).expect("6 m/s from the centre cannot stop in 2.4 m");
        assert_eq!(d.side, TrackSide::Plus);
        assert_eq!(tb.doomed(&[0.0, -6.0, 0.0, 0.0]).map(|d| d.side), Some(TrackSide::Minus));
        assert_eq!(tb.doomed(&[0.0; 4]), None);
    }
}
