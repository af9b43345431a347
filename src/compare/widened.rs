//! The widened-initial-condition sweep: at each width `w`, the same `n` initial states (both
//! velocities from U(−w, w), positions from U(−0.05, 0.05), drawn by
//! [`basin::widened_states`] from one seed) for LQR and for every policy — common random
//! numbers, so a difference in failure counts is a difference between controllers and not
//! between samples. The states' FNV-1a fingerprint is recorded so a reader can check it.

use super::{spread, Contender, Options, Pick};
use crate::basin;
use crate::control::Controller;
use crate::plant::{Integrator, Params, State};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One width of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WidenedRow {
    /// Velocities from U(−width, width).
    #[serde(with = "crate::io::float")]
    pub width: f64,
    pub episodes: u32,
    pub seed: u64,
    /// FNV-1a 64 over the little-endian bytes of every initial state, in order.
    pub states_fnv: String,
    /// Failures out of `episodes`.
    pub lqr: u32,
    pub ppo: Vec<u32>,
    #[serde(with = "crate::io::float")]
    pub ppo_median: f64,
    pub ppo_best: Pick,
    pub ppo_worst: Pick,
}

/// Fingerprint of a list of states.
pub fn states_fnv(states: &[State]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for s in states {
        for v in s {
            for b in v.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    format!("{h:016x}")
}

/// Every width of `opts.widths` for LQR and every policy.
pub fn rows<L: Controller + ?Sized, P: Contender>(
    lqr: &L,
    policies: &[(String, P)],
    p: &Params,
    integ: Integrator,
    opts: &Options,
) -> Vec<WidenedRow> {
    let (n, seed) = (opts.widened_episodes, opts.state_seed);
    opts.widths
        .iter()
        .map(|&w| {
            // Every sweep below regenerates exactly these states from (w, n, seed).
            let states = basin::widened_states(w, n, seed);
            let lqr_f = basin::widened_sweep(lqr, p, integ, w, n, seed).failures;
            let ppo: Vec<u32> = policies
                .par_iter()
                .map(|(_, pol)| basin::widened_sweep(pol, p, integ, w, n, seed).failures)
                .collect();
            let as_f: Vec<f64> = ppo.iter().map(|&f| f as f64).collect();
            let (ppo_median, ppo_best, ppo_worst) = spread(&as_f, policies, false);
            WidenedRow {
                width: w,
                episodes: n as u32,
                seed,
                states_fnv: states_fnv(&states),
                lqr: lqr_f,
                ppo,
                ppo_median,
                ppo_best,
                ppo_worst,
            }
        })
        .collect()
}
