//! The Acrobot-v1 trajectories recorded from gymnasium 1.4.0 by
//! `tools/record_acrobot_reference.py` (in `tests/fixtures/`), parsed for bit-exact comparison,
//! and their replay through [`crate::acrobot::Acrobot`].

use super::reference_traj::parse_hex_float;
use crate::acrobot::{Acrobot, State};
use crate::plant::Plant;
use crate::Action;
use polebench_core::{Error, Result};
use serde::Deserialize;

/// The fixture's path in the repository (for messages).
pub const FIXTURE: &str = "tests/fixtures/acrobot_v1_trajectories.json";

/// The reference file, compiled in so that `verify` needs nothing at run time.
pub const REFERENCE_JSON: &str = include_str!("../../../../tests/fixtures/acrobot_v1_trajectories.json");

#[derive(Deserialize)]
struct RefFloat {
    repr: String,
    hex: String,
}

#[derive(Deserialize)]
struct RefReset {
    seed: u64,
    obs_float32_repr: Vec<String>,
}

#[derive(Deserialize)]
struct RefCase {
    name: String,
    #[serde(default)]
    reset: Option<RefReset>,
    init_state: Vec<RefFloat>,
    actions: Vec<u8>,
    states_after_step: Vec<Vec<RefFloat>>,
    obs_float32_repr: Vec<Vec<String>>,
    rewards: Vec<f64>,
    terminated_flag: Vec<bool>,
    truncated_flag: Vec<bool>,
}

#[derive(Deserialize)]
struct RefFile {
    cases: Vec<RefCase>,
}

/// What `reset(seed)` returned, where a case starts from one.
#[derive(Clone, Debug, PartialEq)]
pub struct ResetRecord {
    pub seed: u64,
    /// The float32 observation of the (float32) reset state, with numpy's float32 `cos`/`sin`.
    pub obs_f32: [f32; 6],
}

/// One recorded trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceCase {
    pub name: String,
    pub reset: Option<ResetRecord>,
    /// The state before the first step (a reset state is float32, held here exactly in float64).
    pub init: State,
    pub actions: Vec<u8>,
    /// `states[t]` is the state after `actions[t]`.
    pub states: Vec<State>,
    /// The float32 observation after each step.
    pub obs_f32: Vec<[f32; 6]>,
    pub rewards: Vec<f64>,
    pub terminated: Vec<bool>,
    /// What gymnasium's `TimeLimit` reported after each step.
    pub truncated: Vec<bool>,
}

fn corrupt(case: &str, detail: String) -> Error {
    Error::Corrupt { path: FIXTURE.into(), detail: format!("case {case}: {detail}") }
}

fn exact(v: &RefFloat, case: &str) -> Result<f64> {
    let from_hex =
        parse_hex_float(&v.hex).ok_or_else(|| corrupt(case, format!("bad hex float {}", v.hex)))?;
    let from_repr: f64 = v.repr.parse().map_err(|_| corrupt(case, format!("bad float {}", v.repr)))?;
    if from_hex.to_bits() != from_repr.to_bits() {
        return Err(corrupt(case, format!("repr {} and hex {} disagree", v.repr, v.hex)));
    }
    Ok(from_hex)
}

fn state(v: &[RefFloat], case: &str) -> Result<State> {
    let mut s = [0.0; 4];
    if v.len() != s.len() {
        return Err(corrupt(case, format!("a state with {} components", v.len())));
    }
    for (slot, x) in s.iter_mut().zip(v) {
        *slot = exact(x, case)?;
    }
    Ok(s)
}

fn obs(v: &[String], case: &str) -> Result<[f32; 6]> {
    let mut o = [0f32; 6];
    if v.len() != o.len() {
        return Err(corrupt(case, format!("an observation with {} components", v.len())));
    }
    for (slot, text) in o.iter_mut().zip(v) {
        *slot = text.parse().map_err(|_| corrupt(case, format!("bad float32 {text}")))?;
    }
    Ok(o)
}

fn parse_case(c: RefCase) -> Result<ReferenceCase> {
    let n = c.actions.len();
    let lengths = [
        c.states_after_step.len(),
        c.obs_float32_repr.len(),
        c.rewards.len(),
        c.terminated_flag.len(),
        c.truncated_flag.len(),
    ];
    if lengths.iter().any(|&l| l != n) {
        return Err(corrupt(&c.name, format!("{n} actions but per-step lists of lengths {lengths:?}")));
    }
    if let Some(a) = c.actions.iter().find(|&&a| a > 2) {
        return Err(corrupt(&c.name, format!("action {a} (expected 0, 1 or 2)")));
    }
    let reset = match &c.reset {
        Some(r) => Some(ResetRecord { seed: r.seed, obs_f32: obs(&r.obs_float32_repr, &c.name)? }),
        None => None,
    };
    Ok(ReferenceCase {
        reset,
        init: state(&c.init_state, &c.name)?,
        states: c.states_after_step.iter().map(|s| state(s, &c.name)).collect::<Result<_>>()?,
        obs_f32: c.obs_float32_repr.iter().map(|o| obs(o, &c.name)).collect::<Result<_>>()?,
        actions: c.actions,
        rewards: c.rewards,
        terminated: c.terminated_flag,
        truncated: c.truncated_flag,
        name: c.name,
    })
}

/// Every trajectory in `json` (the fixture's layout).
pub fn parse(json: &str) -> Result<Vec<ReferenceCase>> {
    let file: RefFile = serde_json::from_str(json)
        .map_err(|e| Error::Corrupt { path: FIXTURE.into(), detail: e.to_string() })?;
    file.cases.into_iter().map(parse_case).collect()
}

/// Every trajectory in the compiled-in fixture.
pub fn reference_cases() -> Result<Vec<ReferenceCase>> {
    parse(REFERENCE_JSON)
}

/// The first disagreement of a replay with its recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Mismatch {
    /// The step (0-based: after `actions[step]`).
    pub step: usize,
    /// What differed, with both values' bits.
    pub what: String,
}

/// Replay `case` through `plant` from its initial state, comparing every bit of the state, the
/// observation, the reward and the terminated flag after each step (and the truncation at the
/// plant's step limit). `None` when everything agrees.
pub fn replay(plant: &Acrobot, case: &ReferenceCase) -> Option<Mismatch> {
    let mut s = case.init;
    for (t, &a) in case.actions.iter().enumerate() {
        let input = plant.input(Action::Discrete(a));
        let next = plant.step(&s, input);
        let mut o = [0f32; 6];
        plant.observe(&next, &mut o);
        let term = plant.terminated(&next);
        let reward = plant.reward(&s, &next, input, term);
        let trunc = t as u32 + 1 >= plant.max_steps();
        let fail = |what: String| Some(Mismatch { step: t, what });
        let want = case.states[t];
        if next.map(f64::to_bits) != want.map(f64::to_bits) {
            return fail(format!(
                "state {next:?} (bits {:x?}), recorded {want:?} (bits {:x?})",
                next.map(f64::to_bits),
                want.map(f64::to_bits)
            ));
        }
        if o.map(f32::to_bits) != case.obs_f32[t].map(f32::to_bits) {
            return fail(format!("observation {o:?}, recorded {:?}", case.obs_f32[t]));
        }
        if reward.to_bits() != case.rewards[t].to_bits() {
            return fail(format!("reward {reward}, recorded {}", case.rewards[t]));
        }
        if term != case.terminated[t] || trunc != case.truncated[t] {
            return fail(format!(
                "terminated/truncated {term}/{trunc}, recorded {}/{}",
                case.terminated[t], case.truncated[t]
            ));
        }
        s = next;
    }
    None
}
