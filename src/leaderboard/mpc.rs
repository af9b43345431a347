//! The receding-horizon controller as a leaderboard family like any other: its model inside is
//! CartPole-v1's nominal one, while the profile's `PerturbedPlant` outside is scaled, delayed,
//! weakened, noised or pushed — so each axis of the profile measures how much of its
//! exact-model advantage survives the mismatch.
//!
//! The leaderboard profiles it at [`HORIZON`] (4), not the limit command's 7: both reach the θ̇₀
//! limit from the origin, and a horizon-4 search costs roughly a tenth as much per step, which
//! keeps the leaderboard stage of `reproduce` within its time goal. [`cost`] measures, from
//! the profiles of the same run, its time per plant step against LQR's and a policy network's.

use super::{Entry, Family, Kind, Source};
use polebench_control::Controller;
use polebench_core::Result;
use polebench_measure::limit::Mpc;
use serde::{Deserialize, Serialize};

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

/// The MPC family's profile time per plant step against the reference LQR's and polebench
/// PPO's (median over seeds), measured by the profiles of one leaderboard run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    pub family: String,
    /// µs of profile wall time per plant step (controller, plant and bisection together).
    pub us_per_step: f64,
    /// The other families' figure, same definition: `(what, µs)`.
    pub against: Vec<(String, f64)>,
    pub loadavg: Option<[f64; 3]>,
}

/// The MPC family's cost beside the others' in `families`; `None` without an MPC family.
pub fn cost(families: &[Family], loadavg: Option<[f64; 3]>) -> Option<Cost> {
    let mpc = families.iter().find(|f| f.kind == Kind::Mpc)?;
    let mpc_us = us_per_step(mpc)?;
    let of = |kind: Kind, what: &str| {
        families.iter().find(|f| f.kind == kind).and_then(us_per_step).map(|us| (what.to_string(), us))
    };
    let against = [of(Kind::Lqr, "LQR"), of(Kind::PolebenchPpo, "polebench PPO (median over seeds)")]
        .into_iter()
        .flatten()
        .collect();
    Some(Cost { family: mpc.name.clone(), us_per_step: mpc_us, against, loadavg })
}

impl Cost {
    /// The cost in one short sentence: MPC's time per plant step and its multiple of LQR's.
    pub fn sentence(&self) -> String {
        let lqr = self.against.iter().find(|(what, _)| what == "LQR");
        let times =
            lqr.map_or(String::new(), |(_, us)| format!(", ×{:.0} LQR's {us:.3} µs", self.us_per_step / us));
        format!("{}: {:.2} µs of profile wall time per plant step{times}.", self.family, self.us_per_step)
    }

    /// The cost as a table: one row per controller, its time and MPC's multiple of it.
    pub fn doc(&self) -> polebench_doc::Doc {
        let mut d = polebench_doc::Doc::new();
        let load = polebench_doc::fmt::loadavg(self.loadavg);
        d.para(format!(
            "Profile wall time per plant step (controller, plant and bisection together), from this run's \
             profiles at load average {load}:"
        ));
        let mut t = polebench_doc::Table::new(["controller", "µs per plant step", "MPC's time over it"]);
        t.row([self.family.clone(), format!("{:.2}", self.us_per_step), "×1".into()]);
        for (what, us) in &self.against {
            t.row([what.clone(), format!("{us:.3}"), format!("×{:.0}", self.us_per_step / us)]);
        }
        d.table(t);
        d
    }
}
