//! Policies read from files, behind one batched interface: polebench's own checkpoints
//! (`.safetensors`, [`crate::ppo::load_checkpoint`]) and ONNX graphs exported by any framework
//! (`.onnx`, [`onnx`], cargo feature `onnx`, on by default). Whatever the file, a policy maps a
//! batch of plant states to a batch of raw network outputs ([`Outputs`]) in one call, and a
//! [`Readout`] turns each row into a plant [`Action`]; a [`PolicyFile`] is also a [`Controller`]
//! for code that steps one state at a time.
//!
//! The observation is always the float64 state cast to f32 in CartPole-v1's order
//! `[x, ẋ, θ, θ̇]` (an ONNX file may add SB3 `VecNormalize` statistics, see [`onnx`]).

#[cfg(feature = "onnx")]
pub mod bench;
#[cfg(feature = "onnx")]
pub mod onnx;
mod readout;

pub use readout::{Readout, Squash};

use crate::nn::screen::Argmax2;
use crate::ppo::Policy;
use polebench_control::Controller;
use polebench_core::{Error, Result};
use polebench_plants::cartpole::State;
use polebench_plants::Action;
use std::path::{Path, PathBuf};
#[cfg(feature = "onnx")]
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// Raw network outputs for a batch: `rows × width` f32, row-major, one row per state.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    pub width: usize,
    pub values: Vec<f32>,
}

impl Outputs {
    /// Row `i` (the outputs for state `i`).
    pub fn row(&self, i: usize) -> &[f32] {
        &self.values[i * self.width..(i + 1) * self.width]
    }
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.values.len().checked_div(self.width).unwrap_or(0)
    }
}

/// [`PolicyFile::normalisation`] of a file without `VecNormalize` statistics.
pub const NO_NORMALISATION: &str = "none (observation = state as f32)";

/// What a policy file holds.
enum Kind {
    Checkpoint(Box<Policy>),
    #[cfg(feature = "onnx")]
    Onnx(Box<onnx::OnnxPolicy>),
}

/// A policy loaded from a file: a name for tables, a batched forward, the action rule.
pub struct PolicyFile {
    path: PathBuf,
    label: String,
    kind: Kind,
    readout: Readout,
    /// The SHA-256 of the bytes it was read from (`None` for a policy built in memory): what
    /// identifies the input of its measurements without reading the file again.
    sha256: Option<String>,
    /// The first failure of a single-state [`Controller::act`] (which cannot return one).
    fault: Mutex<Option<String>>,
    /// The argmax screen: batched greedy actions from a fused forward where its error bound
    /// decides them, the exact forward (a checkpoint's, or tract's for an ONNX MLP) elsewhere —
    /// the same actions either way.
    screen: Option<Argmax2>,
}

/// Load a policy: `.onnx` as an ONNX graph, anything else as a polebench checkpoint. The label
/// defaults to the file's stem; the file is read once, and the SHA-256 of what was read is
/// recorded ([`PolicyFile::sha256`]).
pub fn load(path: &Path) -> Result<PolicyFile> {
    // A build without ONNX support says so before it reads anything.
    #[cfg(not(feature = "onnx"))]
    if is_onnx(path) {
        return from_onnx(&[], path);
    }
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    from_file_bytes(&bytes, path)
}

/// A policy from the bytes of the file at `path` (read by the caller, e.g. to check a
/// manifest's digest first), as [`load`] makes it.
pub fn from_file_bytes(bytes: &[u8], path: &Path) -> Result<PolicyFile> {
    let mut p = if is_onnx(path) {
        from_onnx(bytes, path)?
    } else {
        PolicyFile::from_checkpoint(crate::ppo::checkpoint::policy_from_bytes(bytes, path)?, path)?
    };
    p.sha256 = Some(polebench_core::io::sha256_hex(bytes));
    Ok(p)
}

fn is_onnx(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("onnx"))
}

#[cfg(feature = "onnx")]
fn from_onnx(bytes: &[u8], path: &Path) -> Result<PolicyFile> {
    PolicyFile::from_onnx_bytes(bytes, path)
}

#[cfg(not(feature = "onnx"))]
fn from_onnx(_: &[u8], path: &Path) -> Result<PolicyFile> {
    Err(Error::invalid(
        "policy file",
        format!(
            "{}: this polebench was built without the `onnx` feature (rebuild with default features to read ONNX policies)",
            path.display()
        ),
    ))
}

impl PolicyFile {
    fn new(path: &Path, kind: Kind, readout: Readout) -> PolicyFile {
        let label = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        PolicyFile {
            path: path.to_path_buf(),
            label,
            kind,
            readout,
            sha256: None,
            fault: Mutex::new(None),
            screen: None,
        }
    }

    /// A checkpoint already in memory (`path` names it). `Err` for a head the plant cannot run.
    pub fn from_checkpoint(policy: Policy, path: &Path) -> Result<PolicyFile> {
        let readout =
            Readout::of_checkpoint(&policy).map_err(|detail| Error::Corrupt { path: path.into(), detail })?;
        Ok(PolicyFile::new(path, Kind::Checkpoint(Box::new(policy)), readout).screened(true))
    }

    /// The same policy with its batched greedy actions always from the exact forward (`false`),
    /// or screened where a screen can be built (`true`, how it is loaded): the actions are the
    /// same; tests and `bench onnx` compare the two.
    pub fn screened(self, on: bool) -> Self {
        self.with_screen(on, false)
    }

    /// [`PolicyFile::screened`]`(true)`, also where the screen is proved but measured slower than
    /// the exact forward (an ONNX ReLU network, see [`onnx::chain::screen_of`]): for tests.
    pub fn screened_everywhere(self) -> Self {
        self.with_screen(true, true)
    }

    #[cfg_attr(not(feature = "onnx"), allow(unused_variables))]
    fn with_screen(mut self, on: bool, even_slower: bool) -> Self {
        self.screen = match (&self.kind, on, self.readout) {
            (Kind::Checkpoint(p), true, Readout::Logits) => Argmax2::new(&p.actor),
            #[cfg(feature = "onnx")]
            (Kind::Onnx(p), true, _) => p.argmax_screen(even_slower),
            _ => None,
        };
        self
    }

    /// The argmax screen's bound `B` and its rows decided and left to the exact forward so far
    /// (`None` without a screen).
    pub fn screen_counts(&self) -> Option<(f64, u64, u64)> {
        self.screen.as_ref().map(|s| {
            let (decided, undecided) = s.counts();
            (s.bound(), decided, undecided)
        })
    }

    /// An ONNX model held in memory (`path` names it in messages), e.g. a checkpoint just exported.
    #[cfg(feature = "onnx")]
    pub fn from_onnx_bytes(bytes: &[u8], path: &Path) -> Result<PolicyFile> {
        let p = onnx::OnnxPolicy::from_bytes(bytes, path)?;
        let readout = p.readout();
        Ok(PolicyFile::new(path, Kind::Onnx(Box::new(p)), readout).screened(true))
    }

    /// The file it was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }
    /// The SHA-256 (lower-case hex) of the bytes it was loaded from; `None` when it was built
    /// from a policy or model already in memory.
    pub fn sha256(&self) -> Option<&str> {
        self.sha256.as_deref()
    }
    /// The name tables use (the file stem unless [`PolicyFile::with_label`] changed it).
    pub fn label(&self) -> &str {
        &self.label
    }
    /// The same policy under another name.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }
    /// How outputs become actions.
    pub fn readout(&self) -> Readout {
        self.readout
    }
    /// The plant it drives: two discrete actions, or a force.
    pub fn family(&self) -> crate::ppo::Family {
        match self.readout {
            Readout::Action(_) => crate::ppo::Family::Continuous,
            Readout::Logits | Readout::QValues => crate::ppo::Family::Discrete,
        }
    }

    /// The checkpoint's policy, when the file is a polebench checkpoint.
    pub fn checkpoint(&self) -> Option<&Policy> {
        match &self.kind {
            Kind::Checkpoint(p) => Some(p),
            #[cfg(feature = "onnx")]
            Kind::Onnx(_) => None,
        }
    }

    /// How observations are prepared before the network sees them, in words: the state cast to
    /// f32, or that followed by the file's `VecNormalize` statistics.
    pub fn normalisation(&self) -> String {
        match &self.kind {
            Kind::Checkpoint(_) => NO_NORMALISATION.into(),
            #[cfg(feature = "onnx")]
            Kind::Onnx(p) => match p.normalisation() {
                None => NO_NORMALISATION.into(),
                Some(n) => format!(
                    "VecNormalize: clip((obs − mean) / √(var + ε), ±{}), mean {:?}, var {:?}, ε {:e}",
                    n.clip_obs, n.mean, n.var, n.epsilon
                ),
            },
        }
    }

    /// One line saying what the file is and how its outputs are read.
    pub fn describe(&self) -> String {
        match &self.kind {
            Kind::Checkpoint(p) => format!(
                "{}: polebench checkpoint (seed {}, actor {:?}, {}); {}",
                self.path.display(),
                p.seed,
                p.actor.sizes(),
                p.head.spec(),
                self.readout.describe()
            ),
            #[cfg(feature = "onnx")]
            Kind::Onnx(p) => p.describe(),
        }
    }

    /// The raw outputs for every state, in one runtime call (ONNX) or one pass (checkpoint).
    /// A non-finite output is an error naming the file and the state.
    pub fn outputs(&self, states: &[State]) -> Result<Outputs> {
        let out = match &self.kind {
            Kind::Checkpoint(p) => checkpoint_outputs(p, states),
            #[cfg(feature = "onnx")]
            Kind::Onnx(p) => return p.outputs(states),
        };
        Ok(out)
    }

    /// The action for every state (cleared and refilled), from one [`PolicyFile::outputs`] call.
    pub fn act_batch(&self, states: &[State], actions: &mut Vec<Action>) -> Result<()> {
        actions.clear();
        actions.resize(states.len(), self.readout.fallback());
        Controller::act_batch(self, states, actions)
    }

    /// `Err` if a single-state [`Controller::act`] call failed since loading: callers that step
    /// one state at a time check this after their episodes (the failed call acted with
    /// [`Readout::fallback`] so the episode could finish, and its result must not be used).
    pub fn check(&self) -> Result<()> {
        match self.fault.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
            None => Ok(()),
            Some(detail) => Err(Error::Corrupt { path: self.path.clone(), detail: detail.clone() }),
        }
    }
}

/// Whether ONNX MLPs' batched greedy actions go through their argmax screen where they have one
/// (the default), or come from tract for every state ([`set_onnx_screen`]).
#[cfg(feature = "onnx")]
static ONNX_SCREEN: AtomicBool = AtomicBool::new(true);

/// Whether ONNX policies' argmax screen is on ([`set_onnx_screen`]).
#[cfg(feature = "onnx")]
pub fn onnx_screen() -> bool {
    ONNX_SCREEN.load(Ordering::Relaxed)
}

/// Let ONNX policies' batched greedy actions go through the argmax screen proved against
/// tract's arithmetic (`true`, the default) or not (`false`: tract runs every state, as
/// [`PolicyFile::screened`]`(false)` does for one policy). Checked at every batched call, so it
/// applies to policies already loaded. For benchmarks (`polebench bench screen`); the actions
/// are the same either way.
#[cfg(feature = "onnx")]
pub fn set_onnx_screen(on: bool) {
    ONNX_SCREEN.store(on, Ordering::Relaxed);
}

/// The actor's outputs in one batched forward, bit-identical per row to the `forward_one`
/// that [`Policy`]'s `Controller::act` uses, so a checkpoint's batched outputs and its
/// single-state actions agree to the bit.
fn checkpoint_outputs(p: &Policy, states: &[State]) -> Outputs {
    let width = p.head.n_outputs();
    let mut obs = Vec::with_capacity(states.len() * 4);
    checkpoint_observations(states, &mut obs);
    let values = p.actor.forward_rows_pooled(&obs, states.len(), <[f32]>::to_vec);
    Outputs { width, values }
}

/// What a checkpoint's actor sees: each state cast to f32, appended to `obs` row by row.
fn checkpoint_observations(states: &[State], obs: &mut Vec<f32>) {
    for s in states {
        obs.extend(s.map(|v| v as f32));
    }
}

impl PolicyFile {
    /// What the network sees for `states`, appended to `obs`: the states cast to f32, and for an
    /// ONNX file normalised as it says — the observations its runtime is given.
    fn observations_into(&self, states: &[State], obs: &mut Vec<f32>) {
        match &self.kind {
            Kind::Checkpoint(_) => checkpoint_observations(states, obs),
            #[cfg(feature = "onnx")]
            Kind::Onnx(p) => p.observations_into(states, obs),
        }
    }

    /// Whether this policy's screen is used: always for a checkpoint, for an ONNX graph unless
    /// [`set_onnx_screen`] turned it off.
    fn screen_on(&self) -> bool {
        match &self.kind {
            Kind::Checkpoint(_) => true,
            #[cfg(feature = "onnx")]
            Kind::Onnx(_) => onnx_screen(),
        }
    }

    /// [`Controller::act_batch`] from the exact outputs: a non-finite output is an error naming
    /// the file and the state.
    fn act_exact(&self, states: &[State], out: &mut [Action]) -> Result<()> {
        let y = self.outputs(states)?;
        if let Some(bad) = y.values.iter().position(|v| !v.is_finite()) {
            let i = bad / y.width.max(1);
            return Err(Error::Corrupt {
                path: self.path.clone(),
                detail: format!(
                    "output {} on state {:?}, expected finite {}",
                    y.values[bad],
                    states[i],
                    self.readout.as_str()
                ),
            });
        }
        for (i, a) in out.iter_mut().enumerate().take(states.len()) {
            *a = self.readout.action(y.row(i));
        }
        Ok(())
    }

    /// [`Controller::act_batch`] through the argmax screen: the rows it decides take its action,
    /// the others (near-ties, and any row whose forward is not finite) the exact path's, with
    /// that path's checks. Where the screen decides, the exact outputs are finite (its hidden
    /// activations are, and its weights are bounded), so no error is hidden.
    fn act_screened(&self, screen: &Argmax2, states: &[State], out: &mut [Action]) -> Result<()> {
        thread_local! {
            // A profile makes one call per plant step: its buffers are kept between calls.
            static BUFFERS: std::cell::RefCell<(Vec<f32>, Vec<Option<bool>>)> = std::cell::RefCell::default();
        }
        let rest = BUFFERS.with(|b| {
            let mut guard = b.try_borrow_mut();
            let mut own = Default::default();
            let (obs, verdicts) = match guard.as_deref_mut() {
                Ok(pair) => pair,
                Err(_) => &mut own,
            };
            obs.clear();
            self.observations_into(states, obs);
            screen.decide(obs, states.len(), verdicts);
            let mut rest = Vec::new();
            for (i, (a, v)) in out.iter_mut().zip(verdicts.iter()).enumerate() {
                match *v {
                    Some(one) => *a = Action::Discrete(u8::from(one)),
                    None => rest.push(i),
                }
            }
            rest
        });
        if !rest.is_empty() {
            let rest_states: Vec<State> = rest.iter().map(|&i| states[i]).collect();
            let mut rest_actions = vec![self.readout.fallback(); rest.len()];
            self.act_exact(&rest_states, &mut rest_actions)?;
            for (&i, a) in rest.iter().zip(rest_actions) {
                out[i] = a;
            }
        }
        Ok(())
    }
}

impl Controller for PolicyFile {
    fn name(&self) -> String {
        self.label.clone()
    }
    /// One [`PolicyFile::outputs`] call for the whole batch (one ONNX inference); a non-finite
    /// output is an error naming the file and the state, for checkpoints as for ONNX graphs.
    fn act_batch(&self, states: &[State], out: &mut [Action]) -> Result<()> {
        match &self.screen {
            Some(screen) if self.screen_on() => self.act_screened(screen, states, out),
            _ => self.act_exact(states, out),
        }
    }
    fn act(&self, s: &State) -> Action {
        match &self.kind {
            Kind::Checkpoint(p) => p.act(s),
            #[cfg(feature = "onnx")]
            Kind::Onnx(p) => match p.outputs(std::slice::from_ref(s)) {
                Ok(out) => self.readout.action(out.row(0)),
                Err(e) => {
                    let mut fault = self.fault.lock().unwrap_or_else(|e| e.into_inner());
                    fault.get_or_insert_with(|| match e {
                        Error::Corrupt { detail, .. } => detail,
                        other => other.to_string(),
                    });
                    self.readout.fallback()
                }
            },
        }
    }
}

/// `n` states drawn uniformly from the box |x| ≤ 2.4, |ẋ| ≤ 3, |θ| ≤ 0.21, |θ̇| ≤ 3.5 (CartPole-v1's
/// non-terminal region and the velocities its episodes reach), from `Stream::Checks(13)` under
/// `seed`: what exports and cross-checks compare policies on.
pub fn probe_states(n: usize, seed: u64) -> Vec<State> {
    use rand::Rng;
    const HALF_WIDTH: State = [2.4, 3.0, 0.21, 3.5];
    let mut rng = polebench_core::rng::stream(seed, polebench_core::rng::Stream::Checks(13));
    (0..n).map(|_| HALF_WIDTH.map(|h| rng.random_range(-h..h))).collect()
}

/// How two policies' outputs on the same states agree.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Agreement {
    pub states: usize,
    /// Largest |a − b| over every output of every state.
    pub max_abs_diff: f64,
    /// Largest |a − b| / max(1, |a|): the difference relative to the output's size (f32 has
    /// about 7 significant digits, so two correct f32 forwards differ by ~1e-7 relative).
    pub max_rel_diff: f64,
    /// Largest |a| (the scale the differences are to be read against).
    pub max_abs_output: f64,
    /// Discrete readouts: states on which the two argmax actions differ (0 for a force).
    pub action_mismatches: usize,
    /// Discrete readouts: the smallest |logit₁ − logit₀| of `a` among the states whose actions
    /// differ (how near a tie they were); `None` when none differ.
    pub closest_mismatch_margin: Option<f64>,
    /// Continuous readouts: largest difference of the two forces, newtons (0 for discrete).
    pub max_force_diff: f64,
}

/// Compare outputs `a` and `b` (same states, both read with `readout`).
pub fn agreement(readout: Readout, a: &Outputs, b: &Outputs) -> Agreement {
    let n = a.rows().min(b.rows());
    let diffs = || a.values.iter().zip(&b.values).map(|(x, y)| (*x as f64, (*x as f64 - *y as f64).abs()));
    let mut out = Agreement {
        states: n,
        max_abs_diff: diffs().map(|(_, d)| d).fold(0.0, f64::max),
        max_rel_diff: diffs().map(|(x, d)| d / x.abs().max(1.0)).fold(0.0, f64::max),
        max_abs_output: a.values.iter().map(|x| (*x as f64).abs()).fold(0.0, f64::max),
        action_mismatches: 0,
        closest_mismatch_margin: None,
        max_force_diff: 0.0,
    };
    for i in 0..n {
        match (readout.action(a.row(i)), readout.action(b.row(i))) {
            (Action::Force(fa), Action::Force(fb)) => {
                out.max_force_diff = out.max_force_diff.max((fa - fb).abs())
            }
            (x, y) if x != y => {
                out.action_mismatches += 1;
                let margin = (a.row(i)[1] as f64 - a.row(i)[0] as f64).abs();
                out.closest_mismatch_margin =
                    Some(out.closest_mismatch_margin.map_or(margin, |c| c.min(margin)));
            }
            _ => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// coreutils' `sha256sum` of `path`: a digest computed outside this crate.
    fn sha256sum(path: &Path) -> String {
        let out = std::process::Command::new("sha256sum").arg(path).output().expect("sha256sum runs");
        String::from_utf8(out.stdout).unwrap().split_whitespace().next().unwrap().to_string()
    }

    #[test]
    fn a_loaded_file_records_the_sha256_of_the_bytes_it_read() {
        let dir = tempfile::tempdir().unwrap();
        let policy = Policy::init(&crate::ppo::Config::default(), 3);
        let ckpt = dir.path().join("p.safetensors");
        std::fs::write(&ckpt, crate::ppo::checkpoint_bytes(&policy).unwrap()).unwrap();
        let mut files = vec![(ckpt.clone(), sha256sum(&ckpt))];
        #[cfg(feature = "onnx")]
        {
            let onnx = dir.path().join("p.onnx");
            std::fs::write(&onnx, onnx::export::export(&policy, &ckpt).unwrap().bytes).unwrap();
            files.push((onnx.clone(), sha256sum(&onnx)));
        }
        for (path, expected) in files {
            let loaded = load(&path).unwrap();
            // Changed after loading: the digest still names the bytes that were loaded.
            std::fs::write(&path, b"other bytes").unwrap();
            assert_eq!(loaded.sha256(), Some(expected.as_str()), "{}", path.display());
        }
        // Built in memory: no file bytes, no digest.
        assert_eq!(PolicyFile::from_checkpoint(policy, &ckpt).unwrap().sha256(), None);
    }

    #[cfg(not(feature = "onnx"))]
    #[test]
    fn onnx_files_need_the_feature() {
        let e = load(Path::new("policy.onnx")).err().expect("refused");
        assert!(matches!(e, Error::InvalidInput { .. }), "{e}");
        assert!(e.to_string().contains("without the `onnx` feature"), "{e}");
    }

    #[test]
    fn checkpoint_batches_act_as_the_checkpoint_does() {
        let mut p = Policy::init(&crate::ppo::Config::default(), 2);
        for (i, v) in p.actor.params_mut().iter_mut().enumerate() {
            *v += (i as f32 * 0.43).sin() * 0.2;
        }
        let native = p.clone();
        let file = PolicyFile::from_checkpoint(p, Path::new("x.safetensors")).unwrap();
        let states = probe_states(300, 4);
        let mut actions = Vec::new();
        file.act_batch(&states, &mut actions).unwrap();
        for (s, a) in states.iter().zip(&actions) {
            assert_eq!(*a, native.act(s));
            assert_eq!(file.act(s), native.act(s));
        }
        assert!(actions.contains(&Action::Discrete(0)) && actions.contains(&Action::Discrete(1)));
        file.check().unwrap();
        assert!(file.describe().contains("polebench checkpoint (seed 2"), "{}", file.describe());
    }

    #[test]
    fn agreement_counts_argmax_flips_and_force_gaps() {
        let a = Outputs { width: 2, values: vec![0.0, 1.0, 2.0, 1.0, 0.5, 0.5] };
        let b = Outputs { width: 2, values: vec![0.0, 1.0, 0.5, 1.0, 0.5, 0.5000001] };
        let g = agreement(Readout::Logits, &a, &b);
        assert_eq!((g.states, g.action_mismatches), (3, 2));
        assert_eq!(g.max_abs_diff, 1.5);
        assert_eq!(g.closest_mismatch_margin, Some(0.0));
        let f = agreement(
            Readout::Action(Squash::Clip),
            &Outputs { width: 1, values: vec![0.2, 3.0] },
            &Outputs { width: 1, values: vec![0.25, 2.0] },
        );
        assert_eq!(f.action_mismatches, 0);
        assert!((f.max_force_diff - 0.5).abs() < 1e-6, "{}", f.max_force_diff);
    }
}
