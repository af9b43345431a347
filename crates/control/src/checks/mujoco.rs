//! The control half of `polebench verify mujoco`: the step-2 LQR gain (designed on the explicit
//! plant, Q = I, R = 1) transferred to the semi-implicit plants, the Rust one (X1, X2) and, with
//! the `mujoco` feature, MuJoCo's (X3, X4), after the plant's own checks.

use polebench_core::rng::{stream, Stream};
use polebench_plants::cartpole::engine::RustPlant;
use polebench_plants::cartpole::{Env, Integrator, Params};
#[cfg(not(feature = "mujoco"))]
use polebench_plants::checks::mujoco::NOT_BUILT;
use polebench_plants::checks::mujoco::{plant_checks, CHECK_SEED};
use polebench_plants::checks::Check;

/// Every check of the group, the plant's first. `seconds` is the time given to each throughput
/// measurement.
pub fn run_all(seconds: f64) -> Vec<Check> {
    let mut out = plant_checks(seconds);
    out.extend(lqr_transfer_rust());
    out.extend(mj::lqr_transfer());
    out
}

/// Episodes each LQR-transfer check runs (the write-up's figure).
const TRANSFER_EPISODES: usize = 100;

/// The step-2 gain (designed on the explicit plant, Q = I, R = 1) on a plant it was not
/// designed for: one check per bridge, mean and min return over [`TRANSFER_EPISODES`] resets.
fn transfer_check(id: &str, bridge: &str, plant: &str, returns: polebench_core::Result<Vec<f64>>) -> Check {
    let what = format!("step-2 LQR gain, {bridge}, on {plant}: return over {TRANSFER_EPISODES} episodes");
    match returns {
        Ok(r) => {
            let mean = r.iter().sum::<f64>() / r.len() as f64;
            let min = r.iter().copied().fold(f64::INFINITY, f64::min);
            Check::new(
                id,
                &what,
                format!("mean {mean:.1}, min {min:.0}"),
                "mean 500.0, min 500",
                min == 500.0,
            )
            .with_value(mean)
        }
        Err(e) => Check::new(id, &what, format!("error: {e}"), "mean 500.0, min 500", false),
    }
}

/// Returns of `controller` over [`TRANSFER_EPISODES`] CartPole-v1 resets, each step taken by
/// `engine` (the same resets for every engine and controller).
fn transfer_returns(
    controller: &dyn crate::Controller,
    engine: &mut dyn polebench_plants::cartpole::engine::Dynamics<polebench_plants::cartpole::State>,
) -> polebench_core::Result<Vec<f64>> {
    let mut env = Env::new(stream(CHECK_SEED, Stream::Checks(105)));
    let p = env.plant.params;
    (0..TRANSFER_EPISODES)
        .map(|_| {
            let mut s = env.reset();
            let mut ret = 0.0;
            loop {
                let st = env.step_force_with(engine, controller.act(&s).force(&p))?;
                ret += st.reward;
                s = st.obs;
                if st.episode_over() {
                    return Ok(ret);
                }
            }
        })
        .collect()
}

/// The step-2 gain on the Rust semi-implicit plant, bang-bang and clipped.
pub fn lqr_transfer_rust() -> Vec<Check> {
    let lqr = crate::lqr::design(&Params::default(), &crate::lqr::Weights::identity());
    let plant = "rust semi-implicit plant";
    let mut engine = RustPlant::new(Integrator::SemiImplicit);
    vec![
        transfer_check("X1", "bang-bang ±10 N", plant, transfer_returns(&lqr.bang_bang(), &mut engine)),
        transfer_check("X2", "clipped ±10 N", plant, transfer_returns(&lqr.clipped(), &mut engine)),
    ]
}

#[cfg(feature = "mujoco")]
mod mj {
    use super::*;
    use polebench_plants::checks::mujoco::mj::model;
    use polebench_plants::mujoco::cartpole::MjCartPole;
    use polebench_plants::mujoco::version_string;

    /// The step-2 gain on MuJoCo's plant, bang-bang and clipped.
    pub fn lqr_transfer() -> Vec<Check> {
        let lqr = crate::lqr::design(&Params::default(), &crate::lqr::Weights::identity());
        let plant = format!("MuJoCo {} mj_step", version_string());
        let run = |c: &dyn crate::Controller| {
            let m = model()?;
            let mut cp = MjCartPole::new(&m)?;
            transfer_returns(c, &mut cp)
        };
        vec![
            transfer_check("X3", "bang-bang ±10 N", &plant, run(&lqr.bang_bang())),
            transfer_check("X4", "clipped ±10 N", &plant, run(&lqr.clipped())),
        ]
    }
}

#[cfg(not(feature = "mujoco"))]
mod mj {
    //! Without the feature: the MuJoCo transfer checks, reported as not built.
    use super::*;

    pub fn lqr_transfer() -> Vec<Check> {
        vec![
            Check::not_run("X3", "step-2 LQR gain, bang-bang, on MuJoCo", NOT_BUILT),
            Check::not_run("X4", "step-2 LQR gain, clipped, on MuJoCo", NOT_BUILT),
        ]
    }
}
