//! The `Controller` trait shared by every controller polebench compares: the LQR laws, the
//! trained policies and the imported ones. A controller maps the full state of a plant (`S`,
//! the cart-pole's unless said otherwise) to an action and nothing else.
//!
//! Two entry points: [`Controller::act`], one state at a time (infallible, for code that steps
//! one episode), and [`Controller::act_batch`], every live episode of a batched evaluation in one
//! call (fallible: an imported network can fail or return NaN, and that must reach the caller as
//! an error naming the file, not as a panic or a silently wrong action). The default
//! `act_batch` loops over `act`; policies with a real batched forward override it, and every
//! override gives, row for row, the bits `act` gives on that state.

pub mod checks;
pub mod lqr;
pub mod receding;
pub mod swing_up;

use polebench_core::Result;
use polebench_plants::cartpole::State;
pub use polebench_plants::Action;

/// A state-feedback controller of a plant whose state is `S`. `Sync` so that basin scans can run
/// controllers on many threads.
pub trait Controller<S = State>: Sync {
    /// A short human name for tables ("LQR bang-bang", "PPO seed 3").
    fn name(&self) -> String;
    /// The action for state `s`.
    fn act(&self, s: &S) -> Action;
    /// The action for every state of a batch: `out[i]` for `states[i]` (`out` is as long as
    /// `states`). The default calls [`Controller::act`] row by row and never fails.
    fn act_batch(&self, states: &[S], out: &mut [Action]) -> Result<()> {
        for (s, a) in states.iter().zip(out.iter_mut()) {
            *a = self.act(s);
        }
        Ok(())
    }
}
