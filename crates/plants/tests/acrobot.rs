//! Acrobot-v1 replayed against the trajectories recorded from gymnasium 1.4.0
//! (`tools/record_acrobot_reference.py`): every bit of the state, the observation, the reward
//! and both flags after every step.

use polebench_plants::acrobot::{Acrobot, MAX_EPISODE_STEPS};
use polebench_plants::checks::acrobot_reference::{parse, reference_cases, replay, REFERENCE_JSON};
use polebench_plants::Plant;

#[test]
fn every_recorded_case_replays_bit_for_bit() {
    let plant = Acrobot::default();
    let cases = reference_cases().expect("the fixture parses");
    assert!(cases.len() >= 10, "{} cases", cases.len());
    let mut failures = Vec::new();
    for c in &cases {
        if let Some(m) = replay(&plant, c) {
            failures.push(format!("{}: first difference at step {}: {}", c.name, m.step, m.what));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_fixture_covers_what_it_is_there_for() {
    let cases = reference_cases().unwrap();
    let p = *Acrobot::default().params();
    let all = || cases.iter().flat_map(|c| c.states.iter());
    for (i, bound) in [(2, p.max_vel_1), (3, p.max_vel_2)] {
        assert!(all().any(|s| s[i] == bound) && all().any(|s| s[i] == -bound), "speed {i} at ±{bound}");
    }
    let jumps = |i: usize| {
        cases.iter().any(|c| c.states.windows(2).any(|w| (w[1][i] - w[0][i]).abs() > std::f64::consts::PI))
    };
    assert!(jumps(0) && jumps(1), "both angles wrap somewhere");
    let goal =
        cases.iter().find(|c| c.terminated.last() == Some(&true) && c.reset.is_some()).expect("a goal case");
    assert_eq!(goal.rewards.last(), Some(&0.0));
    assert!(goal.rewards[..goal.rewards.len() - 1].iter().all(|&r| r == -1.0));
    let long = cases.iter().find(|c| c.truncated.last() == Some(&true)).expect("a truncated case");
    assert_eq!(long.actions.len(), MAX_EPISODE_STEPS as usize);
    assert!(cases.iter().filter(|c| c.reset.is_some()).count() >= 5);
}

/// A reset state is float32: its components are float32 values, and the recorded reset
/// observation's speeds are those components. Its cos/sin components are numpy's float32
/// functions of them, which the float64 path matches for these seeds (not for every seed: the
/// recording script counts the exceptions over 10 000 seeds).
#[test]
fn reset_states_are_float32_and_their_observations_match() {
    let plant = Acrobot::default();
    for c in reference_cases().unwrap().iter().filter(|c| c.reset.is_some()) {
        let r = c.reset.as_ref().unwrap();
        assert!(c.init.iter().all(|&x| (x as f32) as f64 == x && x.abs() <= 0.1), "{}: {:?}", c.name, c.init);
        let mut o = [0f32; 6];
        plant.observe(&c.init, &mut o);
        assert_eq!(o.map(f32::to_bits), r.obs_f32.map(f32::to_bits), "{} (seed {})", c.name, r.seed);
    }
}

#[test]
fn a_changed_bit_is_found_at_its_step() {
    let plant = Acrobot::default();
    let mut cases = reference_cases().unwrap();
    let c = &mut cases[0];
    c.states[7][1] = f64::from_bits(c.states[7][1].to_bits() ^ 1);
    let m = replay(&plant, c).expect("a mismatch");
    assert_eq!(m.step, 7, "{}", m.what);
    let c = &mut cases[1];
    c.obs_f32[3][5] = f32::from_bits(c.obs_f32[3][5].to_bits() ^ 1);
    assert_eq!(replay(&plant, c).map(|m| m.step), Some(3));
}

#[test]
fn a_corrupt_fixture_is_refused_with_its_path() {
    let bad = REFERENCE_JSON.replacen("\"hex\":\"", "\"hex\":\"zz", 1);
    let e = parse(&bad).unwrap_err().to_string();
    assert!(e.contains("acrobot_v1_trajectories.json") && e.contains("bad hex float"), "{e}");
    let short = REFERENCE_JSON.replacen("\"rewards\":[-1.0,", "\"rewards\":[", 1);
    assert!(parse(&short).unwrap_err().to_string().contains("per-step lists"));
}

/// The least energy of any state at the goal: the least potential energy over a fine grid of
/// angles where `−cos θ₁ − cos(θ₁ + θ₂) > 1` holds (speeds add kinetic energy).
fn least_goal_energy(plant: &Acrobot) -> f64 {
    let n = 720;
    let mut least = f64::INFINITY;
    for i in 0..n {
        for j in 0..n {
            let a = |k: usize| -std::f64::consts::PI + 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let s = [a(i), a(j), 0.0, 0.0];
            if polebench_plants::acrobot::is_terminal(&s) {
                least = least.min(plant.energy(&s).unwrap());
            }
        }
    }
    least
}

/// With no torque from a reset start, the acrobot holds far too little energy for the goal, so
/// the episode runs to the step limit: 500 steps of −1, truncated on the 500th, refused after.
#[test]
fn an_episode_without_torque_truncates_at_exactly_500_steps() {
    use polebench_plants::{Action, Env};
    use rand::SeedableRng;
    let plant = Acrobot::default();
    let goal = least_goal_energy(&plant);
    for seed in [0u64, 1, 2] {
        let mut env = Env::of(plant, rand_chacha::ChaCha8Rng::seed_from_u64(seed));
        let s0 = env.reset();
        let e0 = plant.energy(&s0).unwrap();
        // Hanging near rest: about −19.6 J, against the goal's least, just above 4.9 J.
        assert!(e0 < goal - 10.0, "seed {seed}: start energy {e0} J, goal needs {goal} J");
        for t in 1..=MAX_EPISODE_STEPS {
            let st = env.step_action(Action::Discrete(1)).unwrap();
            assert!(!st.terminated, "seed {seed}: terminated at step {t}");
            assert_eq!(st.reward, -1.0);
            assert_eq!(st.truncated, t == MAX_EPISODE_STEPS, "seed {seed} step {t}");
        }
        assert_eq!(env.steps(), 500);
        assert!(env.step_action(Action::Discrete(1)).is_err(), "a step after the end is refused");
        assert!(env.step_action(Action::Discrete(3)).is_err());
    }
}

/// The goal case's actions through `Env` end the episode at its recorded step, terminated with
/// reward 0, before the step limit.
#[test]
fn the_recorded_goal_ends_an_env_episode_terminated() {
    use polebench_plants::{Action, Env};
    use rand::SeedableRng;
    let cases = reference_cases().unwrap();
    let goal = cases.iter().find(|c| c.terminated.last() == Some(&true) && c.reset.is_some()).unwrap();
    let mut env = Env::of(Acrobot::default(), rand_chacha::ChaCha8Rng::seed_from_u64(0));
    env.reset_to(goal.init);
    let mut last = None;
    for &a in &goal.actions {
        last = Some(env.step_action(Action::Discrete(a)).unwrap());
    }
    let last = last.unwrap();
    assert!(last.terminated && !last.truncated && last.reward == 0.0);
    assert_eq!(env.steps() as usize, goal.actions.len());
    assert!(env.step_action(Action::Discrete(1)).is_err());
}

/// The nominal perturbation leaves Acrobot-v1 as it is: a `PerturbedPlant` replays every
/// recorded trajectory bit for bit.
#[test]
fn the_nominal_perturbed_plant_replays_the_recordings() {
    use polebench_plants::{Action, Perturbation, PerturbedPlant};
    let plant = Acrobot::default();
    for c in reference_cases().unwrap() {
        let mut p = PerturbedPlant::new(&Perturbation::default(), &plant, c.init, 0, 0, plant.max_steps());
        assert_eq!(*p.plant(), plant);
        for (t, &a) in c.actions.iter().enumerate() {
            p.observe();
            p.step(Action::Discrete(a));
            assert_eq!(p.state().map(f64::to_bits), c.states[t].map(f64::to_bits), "{} step {t}", c.name);
        }
    }
}
