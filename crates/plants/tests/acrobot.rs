//! Acrobot-v1 replayed against the trajectories recorded from gymnasium 1.4.0
//! (`tools/record_acrobot_reference.py`): every bit of the state, the observation, the reward
//! and both flags after every step.

use polebench_plants::acrobot::reference::{parse, reference_cases, replay, REFERENCE_JSON};
use polebench_plants::acrobot::{Acrobot, MAX_EPISODE_STEPS};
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
