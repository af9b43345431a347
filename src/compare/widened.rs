//! The widened-initial-condition sweep: at each width `w`, the same `n` initial states (both
//! velocities from U(−w, w), positions from U(−0.05, 0.05), drawn by
//! [`basin::widened_states`] from one seed) for LQR and for every policy — common random
//! numbers, so a difference in failure counts is a difference between controllers and not
//! between samples. The states' FNV-1a fingerprint is recorded so a reader can check it.

use super::{spread, Contender, Options, Pick};
use polebench_control::Controller;
use polebench_measure::basin;
use polebench_plants::cartpole::CartPole;
use polebench_plants::cartpole::{Integrator, Params, State};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One width of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WidenedRow {
    /// Velocities from U(−width, width).
    #[serde(with = "polebench_core::io::float")]
    pub width: f64,
    pub episodes: u32,
    pub seed: u64,
    /// FNV-1a 64 over the little-endian bytes of every initial state, in order.
    pub states_fnv: String,
    /// Failures out of `episodes`.
    pub lqr: u32,
    pub ppo: Vec<u32>,
    #[serde(with = "polebench_core::io::float")]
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
    // Every (width, controller) sweep in one parallel pass, LQR as controller 0: one pass per
    // width left LQR's sweep alone on one thread and each width's last sweeps waiting for their
    // slowest, five times. Each sweep is deterministic, so the counts are the same either way.
    let per_width = policies.len() + 1;
    let failures: Vec<u32> = (0..opts.widths.len() * per_width)
        .into_par_iter()
        .map(|k| {
            let w = opts.widths[k / per_width];
            match k % per_width {
                0 => basin::widened_sweep(lqr, &CartPole::new(*p, integ), w, n, seed).failures,
                i => basin::widened_sweep(&policies[i - 1].1, &CartPole::new(*p, integ), w, n, seed).failures,
            }
        })
        .collect();
    opts.widths
        .iter()
        .zip(failures.chunks_exact(per_width))
        .map(|(&w, counts)| {
            // Every sweep above regenerated exactly these states from (w, n, seed).
            let states = basin::widened_states(w, n, seed);
            let ppo = counts[1..].to_vec();
            let as_f: Vec<f64> = ppo.iter().map(|&f| f as f64).collect();
            let (ppo_median, ppo_best, ppo_worst) = spread(&as_f, policies, false);
            WidenedRow {
                width: w,
                episodes: n as u32,
                seed,
                states_fnv: states_fnv(&states),
                lqr: counts[0],
                ppo,
                ppo_median,
                ppo_best,
                ppo_worst,
            }
        })
        .collect()
}
