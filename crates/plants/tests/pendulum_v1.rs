//! Pendulum-v1 against gymnasium 1.4.0, bit for bit: every recorded case replayed through the
//! plant (state, float32 observation, reward) and through `Env` (state, reward, truncation), the
//! fixture's coverage, gymnasium's `angle_normalize` table, and the replay's power to notice a
//! one-ulp change and the two modelling choices bit-exactness rests on.

use polebench_core::rng::{stream, Stream};
use polebench_plants::checks::pendulum_reference::{
    angle_mismatches, first_mismatch, reference, Case, Mismatch, Replay,
};
use polebench_plants::pendulum::{angle_normalize, square, square_f32, Params, Pendulum, State};
use polebench_plants::{Action, Env, Perturbation, PerturbedPlant, Plant};

fn cases() -> Vec<Case> {
    reference().unwrap().cases
}

#[test]
fn every_case_is_bit_exact() {
    let plant = Pendulum::default();
    let replay = Replay::of(&plant);
    let cases = cases();
    assert!(cases.len() >= 20, "{} cases", cases.len());
    let failures: Vec<String> =
        cases.iter().filter_map(|c| first_mismatch(&replay, c)).map(|m| m.to_string()).collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The same cases through the episode runner: its states and rewards, and gymnasium's
/// TimeLimit flag on exactly the 200th step.
#[test]
fn env_reproduces_states_rewards_and_truncation() {
    for c in &cases() {
        let mut env = Env::of(Pendulum::default(), stream(0, Stream::Checks(31)));
        env.reset_to(c.init);
        for (t, &a) in c.actions.iter().enumerate() {
            let step = env.step_action(Action::Force(f64::from(a))).unwrap();
            assert_eq!(step.obs.map(f64::to_bits), c.states[t].map(f64::to_bits), "{} step {t}", c.name);
            assert_eq!(step.reward.to_bits(), c.rewards[t].to_bits(), "{} step {t}", c.name);
            assert_eq!(step.truncated, c.truncated[t], "{} step {t}", c.name);
            assert!(!step.terminated);
        }
    }
}

/// The nominal perturbed plant (every factor 1, a seed given but nothing to draw) is the plant:
/// every recorded state again, through the seam the profile measures with.
#[test]
fn nominal_perturbed_plant_reproduces_every_state() {
    for c in &cases() {
        let base = Pendulum::default();
        let mut plant = PerturbedPlant::new(&Perturbation::default(), &base, c.init, 7, 0, base.max_steps());
        for (t, &a) in c.actions.iter().enumerate() {
            plant.observe();
            assert!(!plant.step(Action::Force(f64::from(a))));
            assert_eq!(plant.state().map(f64::to_bits), c.states[t].map(f64::to_bits), "{} step {t}", c.name);
        }
    }
}

/// The fixture holds what the issue asks of it: starts at ±8, at exactly ±π and either side of
/// both, actions outside [−2, 2] (±3, ±1e6), 200-step runs, and starts from `reset(seed)`.
#[test]
fn the_fixture_covers_the_edges() {
    let cases = cases();
    let pi = std::f64::consts::PI;
    let starts = |f: &dyn Fn(&State) -> bool| cases.iter().filter(|c| f(&c.init)).count();
    assert!(starts(&|s| s[1] == 8.0) >= 1 && starts(&|s| s[1] == -8.0) >= 1);
    assert!(starts(&|s| s[0] == pi) == 1 && starts(&|s| s[0] == -pi) == 1);
    for c in [pi, -pi] {
        assert!(starts(&|s| s[0] == c.next_up()) == 1 && starts(&|s| s[0] == c.next_down()) == 1, "{c}");
    }
    let acts: Vec<f32> = cases.iter().flat_map(|c| c.actions.iter().copied()).collect();
    for a in [3.0f32, -3.0, 1e6, -1e6] {
        assert!(acts.contains(&a), "{a}");
    }
    assert!(cases.iter().filter(|c| c.actions.len() == 200).count() >= 3);
    let seeded: Vec<&Case> = cases.iter().filter(|c| c.reset_seed.is_some()).collect();
    assert!(seeded.len() >= 4 && seeded.iter().all(|c| c.reset_obs.is_some()));
    assert!(seeded.iter().all(|c| c.init[0].abs() <= pi && c.init[1].abs() <= 1.0));
}

#[test]
fn angle_normalize_is_gymnasiums() {
    let r = reference().unwrap();
    assert!(r.angle_normalize.iter().any(|&(x, _)| x < -10.0));
    assert_eq!(angle_mismatches(&r), []);
}

/// `at` step of case `name` replayed with one of the three parts changed by one ulp there.
fn off_by_one_ulp(name: &str, at: usize, part: &str) -> Option<Mismatch> {
    let plant = Pendulum::default();
    let mut replay = Replay::of(&plant);
    let p = &plant;
    let nudge = move |t: usize, v: f64| if t == at { v.next_up() } else { v };
    match part {
        "state" => replay.step = Box::new(move |t, s, u| p.step(s, u).map(|v| nudge(t, v))),
        "observation" => {
            replay.observe = Box::new(move |t, s| {
                let mut o = [0f32; 3];
                p.observe(s, &mut o);
                if t == at {
                    o[1] = o[1].next_up();
                }
                o
            })
        }
        _ => replay.reward = Box::new(move |t, prev, next, u| nudge(t, p.reward(prev, next, u, false))),
    }
    let c = cases().into_iter().find(|c| c.name == name).unwrap();
    first_mismatch(&replay, &c)
}

/// A one-ulp change in any step's state, observation or reward fails the replay, which
/// names the case, the step and the part.
#[test]
fn a_one_ulp_change_is_reported_at_its_step() {
    for (name, at) in [("random/uniform_2.5_long", 137), ("wrap/exactly_minus_pi", 0), ("spin/+8_long", 199)]
    {
        for part in ["state", "observation", "reward"] {
            let m = off_by_one_ulp(name, at, part).unwrap_or_else(|| panic!("{name} {part}: not noticed"));
            assert_eq!((m.case.as_str(), m.step, m.what), (name, Some(at), part), "{m}");
        }
    }
}

/// A constant one ulp off (dt, g, the speed limit) leaves the reference on some case.
#[test]
fn a_constant_one_ulp_off_is_noticed() {
    let cases = cases();
    let nominal = Params::default();
    for p in [
        Params { dt: nominal.dt.next_up(), ..nominal },
        Params { g: nominal.g.next_down(), ..nominal },
        Params { max_speed: nominal.max_speed.next_down(), ..nominal },
    ] {
        let plant = Pendulum::new(p);
        let replay = Replay::of(&plant);
        assert!(cases.iter().any(|c| first_mismatch(&replay, c).is_some()), "{p:?}");
    }
}

/// The modelling choices the fixture tells apart from their plausible alternatives: the torque
/// terms in float64 instead of float32, and each of the cost's three squares as `x·x` instead of
/// the library's `pow` (`powf` for the float32 torque). Each alternative leaves the reference,
/// and a square's alternative first in the case recorded to tell that square apart.
#[test]
fn float32_torque_and_library_pow_are_needed() {
    let plant = Pendulum::default();
    let cases = cases();
    let mut f64_torque = Replay::of(&plant);
    f64_torque.step = Box::new(|_, s: &State, u: f64| {
        let thdot = (s[1] + (15.0 * s[0].sin() + 3.0 * u.clamp(-2.0, 2.0)) * 0.05).clamp(-8.0, 8.0);
        [s[0] + thdot * 0.05, thdot]
    });
    assert!(cases.iter().any(|c| first_mismatch(&f64_torque, c).is_some()));
    for (which, case) in [
        (0, "squares/theta_pow_not_product"),
        (1, "squares/theta_dot_pow_not_product"),
        (2, "squares/torque_powf_not_product"),
    ] {
        let mut products = Replay::of(&plant);
        products.reward = Box::new(move |_, s: &State, _, u: f64| {
            let u = (u as f32).clamp(-2.0, 2.0);
            let th = angle_normalize(s[0]);
            let sq = |x: f64, i: usize| if i == which { x * x } else { square(x) };
            let u2 = if which == 2 { u * u } else { square_f32(u) };
            -(sq(th, 0) + 0.1 * sq(s[1], 1) + f64::from(0.001f64 as f32 * u2))
        });
        let first = cases.iter().find_map(|c| first_mismatch(&products, c));
        let m = first.unwrap_or_else(|| panic!("square {which} as x·x matched every reward"));
        assert_eq!((m.what, m.step), ("reward", Some(0)), "{m}");
        assert!(cases.iter().filter_map(|c| first_mismatch(&products, c)).any(|m| m.case == case));
    }
}
