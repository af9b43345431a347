//! Check 9: what explicit Euler (CartPole-v1's ordering, the plant the study uses) costs against
//! semi-implicit Euler, measured. Each integrator runs its own closed loop under check 4e's
//! balancing law (push right when θ + 0.5·θ̇ > 0) from the same CartPole-v1 start, and the gap
//! is |θ_explicit − θ_semi-implicit| after 25 steps, averaged over 1000 starts of the check
//! stream. The write-up gives 7.8e−3 rad (3.7 % of the 12° failure angle) without naming its
//! controller or start, so the figure is a measurement set beside the write-up's, not a check
//! against it.

use super::Check;
use crate::cartpole::{explicit_euler, semi_implicit_euler, InitDist, Params, State};
use polebench_core::rng::{stream, Stream};

/// Control steps before the gap is taken, and starts it is averaged over.
pub const GAP_STEPS: usize = 25;
pub const GAP_STARTS: usize = 1000;
/// The write-up's figures: the gap in rad and as a share of the failure angle.
pub const WRITE_UP_GAP: f64 = 7.8e-3;
pub const WRITE_UP_SHARE_PCT: f64 = 3.7;
/// Check stream of the starts (disjoint from the other checks' `Stream::Checks` ids).
const STARTS_STREAM: u32 = 90;

/// The starts the gap is averaged over: CartPole-v1's reset distribution.
pub fn starts(seed: u64) -> Vec<State> {
    let mut rng = stream(seed, Stream::Checks(STARTS_STREAM));
    (0..GAP_STARTS).map(|_| InitDist::default().sample(&mut rng)).collect()
}

/// θ after `steps` closed-loop steps of `step` under the balancing law from `s`.
fn theta_after(p: &Params, step: fn(&Params, &State, f64) -> State, s: &State, steps: usize) -> f64 {
    let mut s = *s;
    for _ in 0..steps {
        let force = if s[2] + 0.5 * s[3] > 0.0 { p.force_mag } else { -p.force_mag };
        s = step(p, &s, force);
    }
    s[2]
}

/// Mean over `starts` of |θ_explicit − θ_semi-implicit| after `steps` steps.
pub fn mean_gap(p: &Params, starts: &[State], steps: usize) -> f64 {
    let gap = |s: &State| {
        (theta_after(p, explicit_euler, s, steps) - theta_after(p, semi_implicit_euler, s, steps)).abs()
    };
    starts.iter().map(gap).sum::<f64>() / starts.len() as f64
}

/// Check 9, a measurement beside the write-up's figure.
pub fn check(seed: u64) -> Check {
    let p = Params::default();
    let gap = mean_gap(&p, &starts(seed), GAP_STEPS);
    let share = 100.0 * gap / p.theta_threshold;
    Check::measurement(
        "9",
        "explicit vs semi-implicit Euler: mean |Δθ| after 25 steps of check 4e's law, 1000 CartPole-v1 starts",
        format!(
            "{gap:.2e} rad ({share:.2} % of the failure angle); write-up {WRITE_UP_GAP:.1e} rad ({WRITE_UP_SHARE_PCT} %), \
             difference {:+.1e} rad ({:+.2} points)",
            gap - WRITE_UP_GAP,
            share - WRITE_UP_SHARE_PCT
        ),
        gap,
    )
}
