//! The one place that turns `--controller NAME [--ckpt F] [--family …]` into a controller, so
//! every subcommand that runs a controller (render today) accepts the same names.

use super::CliError;
use polebench::cartpole::State;
use polebench::control::{Action, Controller};

/// Which action space and plant a controller is run on: the library's family.
pub use polebench::ppo::Family;

/// The hand-written law "push +x iff θ + 0.5·θ̇ > 0": not a contender, a known controller that
/// lets the renderer and report be exercised without trained weights.
pub struct BalanceLaw;

impl Controller for BalanceLaw {
    fn name(&self) -> String {
        "balance law (θ + 0.5θ̇ > 0)".into()
    }
    fn act(&self, s: &State) -> Action {
        Action::Discrete(u8::from(s[2] + 0.5 * s[3] > 0.0))
    }
}

/// Build the controller named `name`.
pub fn build(
    name: &str,
    ckpt: Option<&std::path::Path>,
    family: Family,
) -> Result<Box<dyn Controller>, CliError> {
    match name {
        "balance" => {
            if ckpt.is_some() {
                return Err(CliError::Usage("--ckpt is only for --controller ppo".into()));
            }
            if family != Family::Discrete {
                return Err(CliError::Usage("--controller balance is discrete only (drop --family)".into()));
            }
            Ok(Box::new(BalanceLaw))
        }
        "lqr" => {
            if ckpt.is_some() {
                return Err(CliError::Usage("--ckpt is only for --controller ppo".into()));
            }
            // The step-2 design (Q = I, R = 1): bang-bang on the discrete plant, the same gain
            // clipped to ±10 N on the continuous one.
            let lqr = polebench::lqr::design(
                &polebench::cartpole::Params::default(),
                &polebench::lqr::Weights::identity(),
            );
            Ok(match family {
                Family::Discrete => Box::new(lqr.bang_bang()),
                Family::Continuous => Box::new(lqr.clipped()),
            })
        }
        "ppo" => {
            let path = ckpt.ok_or_else(|| CliError::Usage("--controller ppo needs --ckpt FILE".into()))?;
            let policy = polebench::ppo::load_checkpoint(path)?;
            check_family(&policy, path, family)?;
            Ok(Box::new(policy))
        }
        other => Err(CliError::Usage(format!("--controller '{other}' is not one of lqr, ppo, balance"))),
    }
}

/// The family a checkpoint's head belongs to, from the action it produces (a categorical head
/// gives discrete actions, a Gaussian one forces), so any head the checkpoint format learns to
/// hold is routed without this file knowing its name.
pub fn checkpoint_family(policy: &polebench::ppo::Policy) -> Family {
    match policy.act(&[0.0; 4]) {
        Action::Discrete(_) => Family::Discrete,
        Action::Force(_) => Family::Continuous,
    }
}

fn check_family(
    policy: &polebench::ppo::Policy,
    path: &std::path::Path,
    family: Family,
) -> Result<(), CliError> {
    let head = checkpoint_family(policy);
    if head == family {
        return Ok(());
    }
    Err(CliError::Usage(format!(
        "--ckpt {}: the checkpoint's policy is {} but --family is {}; pass --family {}",
        path.display(),
        head.as_str(),
        family.as_str(),
        head.as_str()
    )))
}
