//! The receding-horizon controller as a leaderboard family like any other: its model inside is
//! CartPole-v1's nominal one, while the profile's `PerturbedPlant` outside is scaled, delayed,
//! weakened, noised or pushed — so each axis of the profile measures how much of its
//! exact-model advantage survives the mismatch.
//!
//! The leaderboard profiles it at [`HORIZON`] (4), not the limit command's 7: both reach the θ̇₀
//! limit from the origin, and a horizon-4 search costs roughly a tenth as much per step, which
//! keeps the leaderboard stage of `reproduce` within its time goal. [`cost_note`] states, from
//! the profiles of the same run, its time per plant step against LQR's and a policy network's.

use super::{Entry, Family, Kind, Source};
use polebench_control::Controller;
use polebench_core::Result;
use polebench_measure::limit::Mpc;

/// The horizon the leaderboard profiles (`polebench leaderboard --mpc-horizon`).
pub const HORIZON: u32 = 4;

/// The family: one member, the controller at horizon `h`.
pub fn source(h: u32) -> Result<Source> {
    let m = Mpc::new(h)?;
    let label = m.name();
    Ok(Source {
        name: format!("MPC, horizon {h} (nominal model inside)"),
        kind: Kind::Mpc,
        members: vec![Entry::built(label, Box::new(m) as Box<dyn Controller>)],
    })
}

/// Profile wall time per plant step (µs) of each member of `f` measured in this run, their
/// median (a reused profile's time was spent by another stage, under its load).
fn us_per_step(f: &Family) -> Option<f64> {
    let per: Vec<f64> = f
        .members
        .iter()
        .filter(|m| m.profile.cost.steps > 0 && m.reused.is_none())
        .map(|m| m.profile.cost.wall_s * 1e6 / m.profile.cost.steps as f64)
        .collect();
    (!per.is_empty()).then(|| polebench_stats::median(&per))
}

/// One sentence: the MPC family's profile time per plant step against the reference LQR's and
/// polebench PPO's (median over seeds), measured by the profiles of this leaderboard run;
/// `None` without an MPC family.
pub fn cost_note(families: &[Family], loadavg: Option<[f64; 3]>) -> Option<String> {
    let mpc = families.iter().find(|f| f.kind == Kind::Mpc)?;
    let mpc_us = us_per_step(mpc)?;
    let of = |kind: Kind, what: &str| {
        families
            .iter()
            .find(|f| f.kind == kind)
            .and_then(us_per_step)
            .map(|us| format!("{what} {us:.3} µs (MPC ×{:.0})", mpc_us / us))
    };
    let others: Vec<String> =
        [of(Kind::Lqr, "LQR"), of(Kind::PolebenchPpo, "polebench PPO (median over seeds)")]
            .into_iter()
            .flatten()
            .collect();
    let load = loadavg.map_or("unknown".into(), |l| format!("{:.2} {:.2} {:.2}", l[0], l[1], l[2]));
    Some(format!(
        "{}: {mpc_us:.2} µs of profile wall time per plant step (controller, plant and bisection together; this \
         run's profiles, load average {load} at the start){}",
        mpc.name,
        if others.is_empty() { String::new() } else { format!(", against {}", others.join(", ")) }
    ))
}
