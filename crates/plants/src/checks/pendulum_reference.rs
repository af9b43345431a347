//! gymnasium's Pendulum-v1 trajectories (recorded by `tools/record_pendulum_reference.py` into
//! `tests/fixtures/pendulum_v1_trajectories.json`), parsed exactly, and their replay: the first
//! step where a step, an observation or a reward differs from the reference in any bit.

use super::reference_traj::parse_hex_float;
use crate::pendulum::{angle_normalize, Pendulum, State};
use crate::plant::Plant;
use polebench_core::{Error, Result};
use serde::Deserialize;

/// The fixture, compiled in so that the checks need nothing at run time.
pub const PENDULUM_JSON: &str = include_str!("../../../../tests/fixtures/pendulum_v1_trajectories.json");

const PATH: &str = "tests/fixtures/pendulum_v1_trajectories.json";

#[derive(Deserialize)]
struct Float {
    hex: String,
    repr: String,
}

#[derive(Deserialize)]
struct RawCase {
    name: String,
    #[serde(default)]
    reset_seed: Option<u64>,
    #[serde(default)]
    reset_obs_float32: Option<Vec<String>>,
    init_state: Vec<Float>,
    actions_float32: Vec<String>,
    states_after_step: Vec<Vec<Float>>,
    obs_float32: Vec<Vec<String>>,
    rewards: Vec<Float>,
    truncated: Vec<bool>,
}

#[derive(Deserialize)]
struct RawPair {
    x: Float,
    y: Float,
}

#[derive(Deserialize)]
struct RawFile {
    angle_normalize: Vec<RawPair>,
    cases: Vec<RawCase>,
}

/// One recorded trajectory.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    /// The seed of the `reset` the case starts from (its start is then gymnasium's draw).
    pub reset_seed: Option<u64>,
    /// The observation `reset` returned, for the cases that start from a reset.
    pub reset_obs: Option<[f32; 3]>,
    pub init: State,
    /// The float32 torques, in order.
    pub actions: Vec<f32>,
    /// `states[t]` is the state after `actions[t]`.
    pub states: Vec<State>,
    pub obs: Vec<[f32; 3]>,
    pub rewards: Vec<f64>,
    /// gymnasium's TimeLimit flag after each step.
    pub truncated: Vec<bool>,
}

/// The fixture: gymnasium's `angle_normalize` on a table of inputs, and the trajectories.
#[derive(Clone, Debug)]
pub struct Reference {
    pub angle_normalize: Vec<(f64, f64)>,
    pub cases: Vec<Case>,
}

fn corrupt(detail: String) -> Error {
    Error::Corrupt { path: PATH.into(), detail }
}

fn exact(v: &Float, at: &str) -> Result<f64> {
    let hex = parse_hex_float(&v.hex).ok_or_else(|| corrupt(format!("{at}: bad hex float {}", v.hex)))?;
    let repr: f64 = v.repr.parse().map_err(|_| corrupt(format!("{at}: bad float {}", v.repr)))?;
    if hex.to_bits() != repr.to_bits() {
        return Err(corrupt(format!("{at}: repr {} and hex {} disagree", v.repr, v.hex)));
    }
    Ok(hex)
}

fn state(v: &[Float], at: &str) -> Result<State> {
    match v {
        [a, b] => Ok([exact(a, at)?, exact(b, at)?]),
        _ => Err(corrupt(format!("{at}: a state with {} components", v.len()))),
    }
}

fn float32(text: &str, at: &str) -> Result<f32> {
    text.parse().map_err(|_| corrupt(format!("{at}: bad float32 {text}")))
}

fn obs(v: &[String], at: &str) -> Result<[f32; 3]> {
    match v {
        [a, b, c] => Ok([float32(a, at)?, float32(b, at)?, float32(c, at)?]),
        _ => Err(corrupt(format!("{at}: an observation with {} components", v.len()))),
    }
}

fn case(c: RawCase) -> Result<Case> {
    let at = format!("case {}", c.name);
    let n = c.actions_float32.len();
    let lengths = [c.states_after_step.len(), c.obs_float32.len(), c.rewards.len(), c.truncated.len()];
    if lengths.iter().any(|&k| k != n) {
        return Err(corrupt(format!("{at}: {n} actions but {lengths:?} states, obs, rewards, flags")));
    }
    Ok(Case {
        reset_seed: c.reset_seed,
        reset_obs: c.reset_obs_float32.as_deref().map(|o| obs(o, &at)).transpose()?,
        init: state(&c.init_state, &at)?,
        actions: c.actions_float32.iter().map(|a| float32(a, &at)).collect::<Result<_>>()?,
        states: c.states_after_step.iter().map(|s| state(s, &at)).collect::<Result<_>>()?,
        obs: c.obs_float32.iter().map(|o| obs(o, &at)).collect::<Result<_>>()?,
        rewards: c.rewards.iter().map(|r| exact(r, &at)).collect::<Result<_>>()?,
        truncated: c.truncated,
        name: c.name,
    })
}

/// The compiled-in fixture, parsed exactly (each float's hex and repr must agree).
pub fn reference() -> Result<Reference> {
    let file: RawFile = serde_json::from_str(PENDULUM_JSON).map_err(|e| corrupt(e.to_string()))?;
    let angle_normalize = file
        .angle_normalize
        .iter()
        .map(|p| Ok((exact(&p.x, "angle_normalize")?, exact(&p.y, "angle_normalize")?)))
        .collect::<Result<_>>()?;
    let cases = file.cases.into_iter().map(case).collect::<Result<_>>()?;
    Ok(Reference { angle_normalize, cases })
}

/// What a replay runs for each step: by default the plant's own step, observation and reward
/// ([`Replay::of`]); a test swaps one of them to show a replay notices a one-ulp change.
pub struct Replay<'a> {
    pub step: StepFn<'a>,
    pub observe: ObserveFn<'a>,
    pub reward: RewardFn<'a>,
}

/// Step `t`'s state from a state and a torque.
pub type StepFn<'a> = Box<dyn Fn(usize, &State, f64) -> State + 'a>;
/// Step `t`'s observation of the state it reached.
pub type ObserveFn<'a> = Box<dyn Fn(usize, &State) -> [f32; 3] + 'a>;
/// Step `t`'s reward from the state it started from, the state it reached and the torque.
pub type RewardFn<'a> = Box<dyn Fn(usize, &State, &State, f64) -> f64 + 'a>;

impl<'a> Replay<'a> {
    /// `plant`'s own step, observation and reward (the step index is unused).
    pub fn of(plant: &'a Pendulum) -> Self {
        Replay {
            step: Box::new(move |_, s, u| plant.step(s, u)),
            observe: Box::new(move |_, s| {
                let mut o = [0f32; 3];
                plant.observe(s, &mut o);
                o
            }),
            reward: Box::new(move |_, prev, next, u| plant.reward(prev, next, u, false)),
        }
    }
}

/// Where a replay first left the reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Mismatch {
    pub case: String,
    /// The step (0-based) whose result differs; `None` for the reset observation.
    pub step: Option<usize>,
    /// `"state"`, `"observation"` or `"reward"`.
    pub what: &'static str,
    pub got: String,
    pub want: String,
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let at = self.step.map_or("reset".to_string(), |t| format!("step {t}"));
        write!(f, "{} {at}: {} {} (gymnasium {})", self.case, self.what, self.got, self.want)
    }
}

fn bits64(s: &[f64]) -> Vec<u64> {
    s.iter().map(|v| v.to_bits()).collect()
}

fn bits32(s: &[f32]) -> Vec<u32> {
    s.iter().map(|v| v.to_bits()).collect()
}

/// Step `replay` from the case's start through its actions, each from the replay's own state
/// (so a difference carries on and shows where it began), and return the first step whose
/// state, observation or reward differs from gymnasium's in any bit.
pub fn first_mismatch(replay: &Replay, c: &Case) -> Option<Mismatch> {
    let miss = |step, what, got: String, want: String| {
        Some(Mismatch { case: c.name.clone(), step, what, got, want })
    };
    if let Some(want) = c.reset_obs {
        let got = (replay.observe)(0, &c.init);
        if bits32(&got) != bits32(&want) {
            return miss(None, "observation", format!("{got:?}"), format!("{want:?}"));
        }
    }
    let mut s = c.init;
    for (t, &a) in c.actions.iter().enumerate() {
        let u = f64::from(a);
        let next = (replay.step)(t, &s, u);
        if bits64(&next) != bits64(&c.states[t]) {
            return miss(Some(t), "state", format!("{next:?}"), format!("{:?}", c.states[t]));
        }
        let o = (replay.observe)(t, &next);
        if bits32(&o) != bits32(&c.obs[t]) {
            return miss(Some(t), "observation", format!("{o:?}"), format!("{:?}", c.obs[t]));
        }
        let r = (replay.reward)(t, &s, &next, u);
        if r.to_bits() != c.rewards[t].to_bits() {
            return miss(Some(t), "reward", format!("{r:?}"), format!("{:?}", c.rewards[t]));
        }
        s = next;
    }
    None
}

/// The inputs of gymnasium's `angle_normalize` table whose result differs in any bit.
pub fn angle_mismatches(r: &Reference) -> Vec<(f64, f64, f64)> {
    let each = r.angle_normalize.iter().map(|&(x, y)| (x, angle_normalize(x), y));
    each.filter(|(_, got, want)| got.to_bits() != want.to_bits()).collect()
}
