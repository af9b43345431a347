//! The plant's fifteen checks: the write-up's thirteen (1, 2a, 2b, 3, 4a–4e, 5a–5b, 6, 7),
//! check 8, bit-for-bit equality with the reference CartPole-v1 trajectories, and measurement 9,
//! the explicit-vs-semi-implicit gap ([`super::integrator_gap`]).

use super::reference_traj::{golden_fixture, reference_cases, GoldenFile};
use super::Check;
use crate::cartpole::reference::{lagrangian_accelerations, rk4_step};
use crate::cartpole::{accelerations, derivative, energy, explicit_euler, horizontal_momentum};
use crate::cartpole::{Env, Params, State};
use polebench_core::rng::{stream, Stream};
use polebench_core::Error;
use rand::Rng;

/// Seed of every check's private random stream, so the checks measure the same thing each run.
const CHECK_SEED: u64 = 1983;

/// Run all fifteen checks.
pub fn run_all() -> Vec<Check> {
    let mut out = vec![check_lagrangian(), check_energy_momentum().0, check_energy_momentum().1];
    out.push(check_divergence_rate());
    out.extend(check_contracts());
    out.push(check_action_sign());
    out.extend(check_determinism());
    out.push(check_random_policy(10_000));
    out.push(check_golden());
    out.push(check_reference());
    out.push(super::integrator_gap::check(CHECK_SEED));
    out
}

/// Check 1: closed-form accelerations against a numerical solve of the Lagrangian mass matrix.
pub fn check_lagrangian() -> Check {
    let p = Params::default();
    let mut rng = stream(CHECK_SEED, Stream::Checks(1));
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        let s: State = [
            rng.random_range(-2.4..2.4),
            rng.random_range(-5.0..5.0),
            rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI),
            rng.random_range(-10.0..10.0),
        ];
        let force = rng.random_range(-10.0..=10.0);
        let (xa, ta) = accelerations(&p, &s, force);
        let (xl, tl) = lagrangian_accelerations(&p, &s, force);
        // Relative to the size of the acceleration vector: a component that happens to be near
        // zero would otherwise turn a rounding difference into an arbitrary ratio.
        let scale = xl.abs().max(tl.abs());
        worst = worst.max((xa - xl).abs().max((ta - tl).abs()) / scale);
    }
    Check::at_most(
        "1",
        "closed form vs Lagrangian mass-matrix solve, 10 000 states, |θ| ≤ π (max rel diff)",
        worst,
        1e-14,
    )
}

/// Checks 2a and 2b: energy and horizontal momentum under RK4, no force, 2 s at dt = 1e−4.
pub fn check_energy_momentum() -> (Check, Check) {
    let p = Params::default();
    let f = |s: &State| derivative(&p, s, 0.0);
    let mut s: State = [0.0, 0.3, 0.5, -0.8];
    let e0 = energy(&p, &s);
    let m0 = horizontal_momentum(&p, &s);
    let (mut de, mut dm): (f64, f64) = (0.0, 0.0);
    for _ in 0..20_000 {
        s = rk4_step(f, &s, 1e-4);
        de = de.max(((energy(&p, &s) - e0) / e0).abs());
        dm = dm.max(((horizontal_momentum(&p, &s) - m0) / m0).abs());
    }
    (
        Check::at_most("2a", "energy drift under RK4, F = 0, 2 s at dt 1e−4 (max rel)", de, 1e-13),
        Check::at_most("2b", "horizontal momentum drift, same run (max rel)", dm, 1e-13),
    )
}

/// Check 3: with the cart pinned (made 1e15 times heavier), a small tilt grows as
/// cosh(λt) with λ = √(3g/4l). λ is measured from the simulated angle, not from the formula.
pub fn check_divergence_rate() -> Check {
    let p = Params::default().with_masscart(1e15);
    let theta0 = 1e-9;
    let dt = 1e-4;
    let steps = 20_000;
    let mut s: State = [0.0, 0.0, theta0, 0.0];
    for _ in 0..steps {
        s = rk4_step(|s| derivative(&p, s, 0.0), &s, dt);
    }
    let t = dt * steps as f64;
    let measured = (s[2] / theta0).acosh() / t;
    let closed = (3.0 * p.gravity / (4.0 * p.length)).sqrt();
    let rel = ((measured - closed) / closed).abs();
    Check::new(
        "3",
        "pinned-cart divergence rate vs √(3g/4l)",
        format!("{measured:.6} vs {closed:.6}, rel err {rel:.2e}"),
        "rel err ≤ 1e-10",
        rel <= 1e-10,
    )
    .with_value(rel)
}

/// θ + 0.5·θ̇ > 0 ⇒ push right: the hand-made balancing law of check 4e.
fn balance_action(s: &State) -> u8 {
    u8::from(s[2] + 0.5 * s[3] > 0.0)
}

/// Checks 4a–4d: the termination and truncation contracts.
pub fn check_contracts() -> Vec<Check> {
    let mut out = check_truncation();
    out.push(check_reward());
    out.push(check_bounds());
    out
}

/// Checks 4a and 4b, on one episode: truncation at step 500, then stepping it is an error.
fn check_truncation() -> Vec<Check> {
    let mut out = Vec::new();

    // 4a: truncation fires at exactly step 500, never before, with terminated false.
    let mut env = Env::seeded(CHECK_SEED);
    let mut s = env.reset();
    let mut first_truncation = None;
    let mut terminated_any = false;
    let mut steps = 0;
    loop {
        let st = env.step(balance_action(&s)).expect("episode is live");
        steps += 1;
        s = st.obs;
        terminated_any |= st.terminated;
        if st.truncated && first_truncation.is_none() {
            first_truncation = Some(steps);
        }
        if st.episode_over() {
            break;
        }
    }
    let ok = first_truncation == Some(500) && !terminated_any;
    out.push(Check::new(
        "4a",
        "truncated fires exactly at step 500, terminated false",
        match first_truncation {
            Some(step) => format!("truncated at step {step}, terminated {terminated_any}"),
            None => format!("never truncated in {steps} steps, terminated {terminated_any}"),
        },
        "step 500, false",
        ok,
    ));

    // 4b: stepping a finished episode is an error, after truncation and after termination.
    let after_truncation = matches!(env.step(0), Err(Error::EpisodeFinished));
    let mut env2 = Env::seeded(CHECK_SEED);
    env2.reset();
    while !env2.step(1).expect("live").episode_over() {}
    let after_termination = matches!(env2.step(1), Err(Error::EpisodeFinished));
    let never_reset = matches!(Env::seeded(0).step(0), Err(Error::EpisodeFinished));
    out.push(Check::new(
        "4b",
        "stepping a finished (or never reset) episode is an error",
        format!(
            "after truncation {after_truncation}, after termination {after_termination}, before reset {never_reset}"
        ),
        "all true",
        after_truncation && after_termination && never_reset,
    ));
    out
}

/// Check 4c: reward 1.0 on every step, the terminal one included, over 200 random episodes.
fn check_reward() -> Check {
    let mut env3 = Env::seeded(CHECK_SEED + 1);
    let mut act = stream(CHECK_SEED, Stream::Checks(4));
    let (mut steps_seen, mut bad_rewards, mut terminal_rewards) = (0u64, 0u64, 0.0);
    for _ in 0..200 {
        env3.reset();
        loop {
            let st = env3.step(act.random_range(0..2)).expect("live");
            steps_seen += 1;
            if st.reward != 1.0 {
                bad_rewards += 1;
            }
            if st.terminated {
                terminal_rewards += st.reward;
            }
            if st.episode_over() {
                break;
            }
        }
    }
    Check::new(
        "4c",
        "reward 1.0 on every step incl. terminal (200 random episodes)",
        format!("{bad_rewards} of {steps_seen} steps ≠ 1.0; terminal rewards sum {terminal_rewards}"),
        "0; = 200",
        bad_rewards == 0 && terminal_rewards == 200.0,
    )
}

/// Check 4d: the bounds are strict and sit exactly at |x| = 2.4 and |θ| = 12·2π/360.
fn check_bounds() -> Check {
    let p = Params::default();
    let xt = p.x_threshold;
    let tt = p.theta_threshold;
    let on_edge = [[xt, 0.0, 0.0, 0.0], [-xt, 0.0, 0.0, 0.0], [0.0, 0.0, tt, 0.0], [0.0, 0.0, -tt, 0.0]];
    let past = [
        [xt.next_up(), 0.0, 0.0, 0.0],
        [(-xt).next_down(), 0.0, 0.0, 0.0],
        [0.0, 0.0, tt.next_up(), 0.0],
        [0.0, 0.0, (-tt).next_down(), 0.0],
    ];
    let edge_ok = on_edge.iter().all(|s| !p.is_terminal(s));
    let past_ok = past.iter().all(|s| p.is_terminal(s));
    let thr_ok = tt == 0.20943951023931953 && xt == 2.4;
    // And in an episode: the step that terminates is the first to leave the box.
    let mut env4 = Env::seeded(CHECK_SEED + 2);
    let mut prev = env4.reset();
    let outside = |s: &State| s[0].abs() > xt || s[2].abs() > tt;
    let episode_ok = loop {
        let st = env4.step(1).expect("live");
        if st.terminated {
            break outside(&st.obs) && !outside(&prev);
        }
        prev = st.obs;
    };
    Check::new(
        "4d",
        "bounds |x| > 2.4, |θ| > 12° (strict; threshold = 0.20943951023931953)",
        format!("on edge live {edge_ok}, one ulp past terminal {past_ok}, constants {thr_ok}, episode {episode_ok}"),
        "all true",
        edge_ok && past_ok && thr_ok && episode_ok,
    )
}

/// Check 4e: action 1 pushes toward +x, so bang-bang on θ + 0.5·θ̇ balances for 500 steps.
pub fn check_action_sign() -> Check {
    let mut env = Env::seeded(CHECK_SEED + 3);
    let mut worst = f64::INFINITY;
    let mut total = 0.0;
    for _ in 0..100 {
        let mut s = env.reset();
        let mut ret = 0.0;
        loop {
            let st = env.step(balance_action(&s)).expect("live");
            ret += st.reward;
            s = st.obs;
            if st.episode_over() {
                break;
            }
        }
        worst = worst.min(ret);
        total += ret;
    }
    Check::new(
        "4e",
        "action sign: bang-bang on θ + 0.5θ̇ balances (100 episodes)",
        format!("mean {:.1}, min {worst:.1} / 500", total / 100.0),
        "min = 500",
        worst == 500.0,
    )
    .with_value(worst)
}

/// A trajectory of `n` episodes' states and flags, for the determinism checks.
fn trajectory(
    env: &mut Env,
    actions: &mut rand_chacha::ChaCha8Rng,
    n: usize,
    mut meddle: impl FnMut(),
) -> Vec<u64> {
    let mut bits = Vec::new();
    for _ in 0..n {
        let s = env.reset();
        bits.extend(s.iter().map(|v| v.to_bits()));
        loop {
            meddle();
            let st = env.step(actions.random_range(0..2)).expect("live");
            bits.extend(st.obs.iter().map(|v| v.to_bits()));
            bits.push(u64::from(st.terminated) | (u64::from(st.truncated) << 1));
            if st.episode_over() {
                break;
            }
        }
    }
    bits
}

/// Checks 5a and 5b: bitwise reproducibility, and isolation from every other generator.
pub fn check_determinism() -> Vec<Check> {
    let run = |meddle: bool| {
        let mut env = Env::seeded(42);
        let mut acts = stream(42, Stream::Actions);
        let mut other = stream(7, Stream::Checks(5));
        let mut other_env = Env::seeded(43);
        other_env.reset();
        trajectory(&mut env, &mut acts, 50, || {
            if meddle {
                // Draw from an unrelated generator and step an unrelated environment.
                let _: u64 = other.random();
                if other_env.step(1).expect("live").episode_over() {
                    other_env.reset();
                }
            }
        })
    };
    let a = run(false);
    let b = run(false);
    let c = run(true);
    let differ =
        |x: &[u64], y: &[u64]| x.len().abs_diff(y.len()) + x.iter().zip(y).filter(|(u, v)| u != v).count();
    let mut other_seed_env = Env::seeded(43);
    let mut acts = stream(42, Stream::Actions);
    let d = trajectory(&mut other_seed_env, &mut acts, 50, || {});
    vec![
        Check::new(
            "5a",
            "same seed twice: bitwise identical (50 episodes)",
            format!("{} of {} words differ", differ(&a, &b), a.len()),
            "0",
            differ(&a, &b) == 0,
        ),
        Check::new(
            "5b",
            "RNG isolation: other generators and envs drawn in between change nothing",
            format!("{} words differ; a different seed differs in {}", differ(&a, &c), differ(&a, &d)),
            "0; > 0",
            differ(&a, &c) == 0 && differ(&a, &d) > 0,
        ),
    ]
}

/// Check 6: the uniformly random policy's mean return against the reference's 22.255 ± 0.006
/// (4 million episodes of CartPole-v1), within four combined standard errors.
pub fn check_random_policy(episodes: usize) -> Check {
    let mut env = Env::seeded(CHECK_SEED + 6);
    let mut acts = stream(CHECK_SEED, Stream::Checks(6));
    let mut sum = 0.0;
    let mut sum_sq = 0.0;
    for _ in 0..episodes {
        env.reset();
        let mut ret = 0.0;
        loop {
            let st = env.step(acts.random_range(0..2)).expect("live");
            ret += st.reward;
            if st.episode_over() {
                break;
            }
        }
        sum += ret;
        sum_sq += ret * ret;
    }
    let n = episodes as f64;
    let mean = sum / n;
    let var = (sum_sq - n * mean * mean) / (n - 1.0);
    let se = (var / n).sqrt();
    let reference = 22.255;
    let combined = (se * se + 0.006f64 * 0.006).sqrt();
    let z = (mean - reference) / combined;
    Check::new(
        "6",
        &format!("random-policy mean return, {episodes} episodes, vs reference 22.255"),
        format!("{mean:.2} ± {se:.2} (z = {z:+.2})"),
        "|z| ≤ 4",
        z.abs() <= 4.0,
    )
    .with_value(mean)
}

/// The golden trajectory: seed 2024's first reset, then 200 actions from that seed's action
/// stream, integrated with the plant's explicit-Euler step straight through any termination.
pub fn golden_states(seed: u64) -> (Vec<u8>, Vec<State>) {
    let mut env = Env::seeded(seed);
    let mut s = env.reset();
    let mut acts = stream(seed, Stream::Actions);
    let p = Params::default();
    let mut actions = Vec::new();
    let mut states = vec![s];
    for _ in 0..200 {
        let a: u8 = acts.random_range(0..2);
        s = explicit_euler(&p, &s, p.action_force(a));
        actions.push(a);
        states.push(s);
    }
    (actions, states)
}

/// The fixture file for [`golden_states`] (written once, committed, and only then compared).
pub fn golden_file(seed: u64) -> GoldenFile {
    let (actions, states) = golden_states(seed);
    GoldenFile {
        description: "polebench golden trajectory: Env::seeded(seed).reset(), then 200 actions from \
                      stream(seed, Actions), explicit Euler through termination; f64 bit patterns"
            .into(),
        seed,
        actions,
        states_bits: states.iter().map(|s| s.map(|v| format!("{:016x}", v.to_bits()))).collect(),
    }
}

/// Check 7: the golden trajectory reproduces bit for bit.
pub fn check_golden() -> Check {
    let what = "golden trajectory, 201 states, bitwise";
    let (file, expected) = match golden_fixture() {
        Ok(x) => x,
        Err(e) => return Check::new("7", what, format!("fixture unreadable: {e}"), "0 mismatches", false),
    };
    let (actions, got) = golden_states(file.seed);
    let mismatches = expected
        .iter()
        .zip(&got)
        .map(|(e, g)| e.iter().zip(g).filter(|(a, b)| a.to_bits() != b.to_bits()).count())
        .sum::<usize>()
        + expected.len().abs_diff(got.len())
        + usize::from(actions != file.actions);
    Check::new(
        "7",
        what,
        format!("{mismatches} mismatches over {} states", expected.len()),
        "0 mismatches, 201 states",
        mismatches == 0 && expected.len() == 201,
    )
    .with_value(mismatches as f64)
}

/// Check 8: bit-for-bit equality with every recorded CartPole-v1 trajectory, states, the
/// terminated flag and the float32 observations.
pub fn check_reference() -> Check {
    let what = "bit-for-bit vs reference CartPole-v1 (states, terminated flag, f32 obs)";
    let cases = match reference_cases() {
        Ok(c) => c,
        Err(e) => return Check::new("8", what, format!("fixture unreadable: {e}"), "0 mismatches", false),
    };
    let p = Params::default();
    let (mut compared, mut mismatched) = (0usize, 0usize);
    for case in &cases {
        let mut s = case.init;
        for (t, &a) in case.actions.iter().enumerate() {
            s = explicit_euler(&p, &s, p.action_force(a));
            compared += 1;
            let same_state =
                case.states.get(t).is_some_and(|r| r.iter().zip(&s).all(|(x, y)| x.to_bits() == y.to_bits()));
            let same_flag = case.terminated.get(t) == Some(&p.is_terminal(&s));
            let same_obs = case
                .obs_f32
                .get(t)
                .is_some_and(|o| o.iter().zip(&s).all(|(x, y)| x.to_bits() == (*y as f32).to_bits()));
            if !(same_state && same_flag && same_obs) {
                mismatched += 1;
            }
        }
    }
    Check::new(
        "8",
        what,
        format!("{mismatched} mismatched steps of {compared} over {} trajectories", cases.len()),
        "0 mismatches",
        mismatched == 0 && compared > 0,
    )
    .with_value(mismatched as f64)
}
