//! ONNX policies: import any framework's exported network, run by tract (a pure-Rust runtime),
//! and export polebench checkpoints ([`export`]) in the same convention.
//!
//! ## The convention
//!
//! - **Input**: one float32 tensor `[batch, 4]`, the observation `[x, ẋ, θ, θ̇]` in CartPole-v1's
//!   order: the float64 plant state cast to f32. The batch dimension is dynamic: the runtime
//!   model is optimised once for a symbolic batch, and [`OnnxPolicy::outputs`] runs a whole
//!   batch of states in one call. Batches of at most [`SMALL`] states run on plans typed for
//!   that exact batch (built on first use; one state is padded to two), which cost tract about
//!   1–1.5 µs less per call; the basin's late steps are mostly such batches. Every plan gives a
//!   row the same bits whatever else is in its batch (tested).
//! - **Output**: exactly one float tensor, read as (see [`Readout`]):
//!   - `[batch, 2]`: action logits or Q-values; action = argmax, a tie going to the lower index
//!     (action 0, push −x), as polebench's categorical head decides;
//!   - `[batch, 1]`: a continuous command a; force = 10·clip(a, −1, 1) N, or 10·tanh(a) N when
//!     the file says its output is the pre-squash mean of a tanh-squashed Gaussian.
//! - **Greedy batches of plain MLPs**: a graph that is `Gemm` (or `MatMul` + `Add`) layers with
//!   `Tanh` between them, read as logits or Q-values, acts in batches through the argmax screen
//!   ([`chain`]): a fused native forward decides the rows it can prove tract's argmax for, tract
//!   runs the rest. The actions are tract's either way; [`OnnxPolicy::outputs`] is always tract.
//! - **Detection**: the output's width comes from the graph, typed with the symbolic batch.
//!   The metadata property `polebench.output` = `logits` | `q_values` | `action` | `tanh_mean`,
//!   when present, names the output and must agree with the width; `polebench.action_squash` =
//!   `clip` | `tanh` is the zoo's way of saying the same for `action`. Without metadata, two
//!   columns are read as logits (Q-values give the same action) and one as a clipped action.
//!   [`OnnxPolicy::describe`] says which rule applies and where it came from.
//! - **Observation normalisation** (Stable-Baselines3 `VecNormalize`): metadata properties
//!   `obs_mean` and `obs_var` (JSON arrays of four numbers), `clip_obs` and `epsilon` (JSON
//!   numbers), all four or none. The network then sees
//!   `obs' = clip((obs − obs_mean) / sqrt(obs_var + epsilon), −clip_obs, clip_obs)`, computed in
//!   float64 on the float32 observation and cast to float32: what SB3's
//!   `VecNormalize.normalize_obs` does (`np.clip((obs - obs_rms.mean) / np.sqrt(obs_rms.var +
//!   self.epsilon), -self.clip_obs, self.clip_obs)` on float64 statistics, then `astype(float32)`).
//!
//! ## Bad files
//!
//! Every problem is a [`polebench_core::Error::Corrupt`] naming the file, with one line saying what was
//! expected: not ONNX, no or several inputs or outputs, an input not `[batch, 4]` float32, an
//! operator tract-onnx does not implement or a non-standard domain, weights in external files,
//! an output neither `[batch, 2]` nor `[batch, 1]`, metadata that is malformed, non-finite or
//! contradicts the graph, a parameter or constant that is not finite (`finite`), a tensor
//! above [`MAX_ELEMENTS`] elements (`sizes`; a batch above [`MAX_BATCH`] states runs in
//! pieces), a graph whose output for one state depends on the other states of its batch
//! (`rows`), and — at run time — a non-finite output on some state (the error gives the
//! state). tract is called inside `catch_unwind`: a graph that makes it panic is an
//! error too, reported as one line (the panic hook is silent for those panics).

pub mod chain;
mod convention;
pub mod export;
mod finite;
mod graph;
mod rows;
mod sizes;

pub use convention::{ObsNorm, NORM_KEYS, OUTPUT_KEY, SQUASH_KEY};
pub use graph::Signature;
pub use sizes::{MAX_BATCH, MAX_ELEMENTS};

use super::{Outputs, Readout};
use polebench_core::{Error, Result};
use polebench_plants::cartpole::State;
use prost::Message;
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use tract_onnx::pb;
use tract_onnx::prelude::*;
use tract_onnx::tract_hir::internal::{bail, DimLike};

type Plan = Arc<TypedRunnableModel>;
type PlanState = TypedSimpleState;

/// The largest batch run on a plan typed for its exact size.
pub const SMALL: usize = 4;

/// A runnable plan and the run states kept between its calls, so that a call does not rebuild
/// the plan's buffers.
struct Pool {
    plan: Plan,
    states: Mutex<Vec<PlanState>>,
}

impl Pool {
    fn new(plan: Plan) -> Pool {
        Pool { plan, states: Mutex::new(Vec::new()) }
    }

    /// One runtime call on the `[rows, 4]` observations `obs`; the first `keep` rows' outputs.
    fn run(&self, obs: &[f32], keep: usize) -> TractResult<Vec<f32>> {
        let pooled = self.states.lock().unwrap_or_else(|e| e.into_inner()).pop();
        let mut state = match pooled {
            Some(s) => s,
            None => self.plan.spawn()?,
        };
        let input = Tensor::from_shape(&[obs.len() / 4, 4], obs)?;
        let out = state.run(tvec!(input.into_tvalue()))?;
        let all = out[0].try_as_plain_ram()?.as_slice::<f32>()?;
        let values = all[..all.len() / (obs.len() / 4) * keep].to_vec();
        drop(out);
        self.states.lock().unwrap_or_else(|e| e.into_inner()).push(state);
        clear_upper_vector_state();
        Ok(values)
    }
}

/// An ONNX policy, optimised for a dynamic batch and ready to run.
pub struct OnnxPolicy {
    path: PathBuf,
    /// The plan for any batch (symbolic batch dimension).
    any: Pool,
    /// `small[n - 2]`: the plan for exactly `n` states, 2 ≤ n ≤ [`SMALL`], once first needed
    /// (`None` if the graph did not type for that size: `any` then runs such batches too).
    small: [OnceLock<Option<Pool>>; SMALL - 1],
    /// The graph, kept to build the small plans.
    model: pb::ModelProto,
    signature: Signature,
    readout: Readout,
    /// `true` when `polebench.output` (or `polebench.action_squash`) named the readout.
    declared: bool,
    norm: Option<ObsNorm>,
    metadata: BTreeMap<String, String>,
    producer: String,
}

impl OnnxPolicy {
    /// Read and prepare an ONNX file.
    pub fn load(path: &Path) -> Result<OnnxPolicy> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        OnnxPolicy::from_bytes(&bytes, path)
    }

    /// Prepare an ONNX model held in memory (`path` names it in messages).
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<OnnxPolicy> {
        let corrupt = |detail: String| Error::Corrupt { path: path.into(), detail };
        let model = pb::ModelProto::decode(bytes)
            .map_err(|e| corrupt(format!("not an ONNX model (protobuf decoding failed: {e})")))?;
        let onnx = tract_onnx::onnx();
        let signature = graph::check(&model, &|op| onnx.op_register.0.contains_key(op)).map_err(corrupt)?;
        let metadata: BTreeMap<String, String> =
            model.metadata_props.iter().map(|e| (e.key.clone(), e.value.clone())).collect();
        let declared = convention::declared(&metadata).map_err(corrupt)?;
        let (plan, width) = guarded(|| optimise(&onnx, &model, None))
            .map_err(|e| corrupt(format!("the graph does not run on float32 [batch, 4]: {e}")))?;
        let readout = convention::readout(width, declared.readout).map_err(corrupt)?;
        let producer =
            [model.producer_name.as_str(), model.producer_version.as_str()].join(" ").trim().to_string();
        let policy = OnnxPolicy {
            path: path.into(),
            any: Pool::new(plan),
            small: Default::default(),
            model,
            signature,
            readout,
            declared: declared.readout.is_some(),
            norm: declared.norm,
            metadata,
            producer,
        };
        rows::check(&|obs, n| guarded(|| policy.run(obs, n)), policy.readout.width()).map_err(corrupt)?;
        Ok(policy)
    }

    /// The argmax screen of a graph that is a plain MLP read as logits or Q-values, whose
    /// decisions are this runtime's argmax ([`chain::screen_of`]; ReLU networks only with
    /// `relu_too`); `None` for any other graph.
    pub fn argmax_screen(&self, relu_too: bool) -> Option<crate::nn::screen::Argmax2> {
        match self.readout {
            Readout::Logits | Readout::QValues => chain::screen_of(&self.model, relu_too),
            Readout::Action(_) => None,
        }
    }

    /// How the output is read.
    pub fn readout(&self) -> Readout {
        self.readout
    }
    /// The graph's input and output names and opset.
    pub fn signature(&self) -> &Signature {
        &self.signature
    }
    /// The `VecNormalize` statistics, if the file carries them.
    pub fn normalisation(&self) -> Option<&ObsNorm> {
        self.norm.as_ref()
    }
    /// Every metadata property of the file.
    pub fn metadata(&self) -> &BTreeMap<String, String> {
        &self.metadata
    }

    /// One line: the file, its producer, its interface, how it is read and why.
    pub fn describe(&self) -> String {
        let s = &self.signature;
        let producer =
            if self.producer.is_empty() { "unknown producer".into() } else { self.producer.clone() };
        let source = if self.declared {
            format!("declared by metadata {OUTPUT_KEY}")
        } else {
            let same = if self.readout.width() == 2 { "; Q-values would give the same actions" } else { "" };
            format!("from the output shape, no {OUTPUT_KEY} metadata{same}")
        };
        let norm = match &self.norm {
            Some(n) => format!(
                "; observation normalised with VecNormalize statistics (clip_obs {}, epsilon {:e})",
                polebench_core::fmt::num(n.clip_obs),
                n.epsilon
            ),
            None => "; observation = state as f32, not normalised".into(),
        };
        format!(
            "{}: ONNX graph ({producer}, opset {}), input '{}' float32 [batch, 4], output '{}': {} ({source}){norm}",
            self.path.display(),
            s.opset,
            s.input,
            s.output,
            self.readout.describe()
        )
    }

    /// The observations the network sees for `states` (cast, then normalised if the file says).
    pub fn observations(&self, states: &[State]) -> Vec<f32> {
        let mut obs = Vec::with_capacity(4 * states.len());
        self.observations_into(states, &mut obs);
        obs
    }

    /// [`OnnxPolicy::observations`] appended to `obs`: the screened batches keep one buffer
    /// between calls.
    pub fn observations_into(&self, states: &[State], obs: &mut Vec<f32>) {
        let start = obs.len();
        obs.extend(states.iter().flat_map(|s| s.map(|v| v as f32)));
        if let Some(n) = &self.norm {
            obs[start..].chunks_exact_mut(4).for_each(|o| n.apply(o));
        }
    }

    /// The raw outputs for every state in one runtime call; a non-finite output is an error
    /// naming the file and the first state it happened on.
    pub fn outputs(&self, states: &[State]) -> Result<Outputs> {
        let width = self.readout.width();
        if states.is_empty() {
            return Ok(Outputs { width, values: Vec::new() });
        }
        let corrupt = |detail: String| Error::Corrupt { path: self.path.clone(), detail };
        let obs = self.observations(states);
        let values = guarded(|| self.run(&obs, states.len()))
            .map_err(|e| corrupt(format!("running the graph: {e}")))?;
        if values.len() != states.len() * width {
            return Err(corrupt(format!(
                "the graph returned {} values for {} states, expected [batch, {width}]",
                values.len(),
                states.len()
            )));
        }
        if let Some(bad) = values.iter().position(|v| !v.is_finite()) {
            let i = bad / width;
            return Err(corrupt(format!(
                "output {} on state {:?} (observation {:?}), expected finite {}",
                values[bad],
                states[i],
                &obs[4 * i..4 * i + 4],
                self.readout.as_str()
            )));
        }
        Ok(Outputs { width, values })
    }

    /// One runtime call on `n` observations: on the exact-size plan when `n` ≤ [`SMALL`] (one
    /// observation repeated to make two: tract's one-row plan sums in another order), else on
    /// the plan for any batch.
    fn run(&self, obs: &[f32], n: usize) -> TractResult<Vec<f32>> {
        if n > MAX_BATCH {
            let mut values = Vec::new();
            for piece in obs.chunks(4 * MAX_BATCH) {
                values.extend(self.run(piece, piece.len() / 4)?);
            }
            return Ok(values);
        }
        if n > SMALL {
            return self.any.run(obs, n);
        }
        let rows = n.max(2);
        let built = self.small[rows - 2].get_or_init(|| {
            let width = self.readout.width();
            match guarded(|| optimise(&tract_onnx::onnx(), &self.model, Some(rows))) {
                Ok((plan, w)) if w == width => Some(Pool::new(plan)),
                _ => None,
            }
        });
        let Some(pool) = built else { return self.any.run(obs, n) };
        if n == 1 {
            let twice: Vec<f32> = obs.iter().chain(obs).copied().collect();
            return pool.run(&twice, 1);
        }
        pool.run(obs, n)
    }
}

/// tract-linalg 0.23's AVX/AVX-512 assembly kernels (matrix products, tanh) return without
/// `vzeroupper`, leaving the upper halves of the vector registers dirty. Until something clears
/// them, every legacy-SSE instruction — all of polebench's scalar f64 code: the plant, the RNG,
/// libm's callers — pays a false dependency on those upper bits: measured on this machine
/// (`examples`-style loop, 16-state batches), 200 scalar `ln`/`cos`/`sin` rounds took 5.6 µs after
/// a tract call followed by `vzeroupper` and 98–103 µs without it, and the robustness profile
/// spent most of its ONNX-side excess there. One `vzeroupper` per runtime call removes it.
fn clear_upper_vector_state() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX (checked above), the only requirement of `vzeroupper`.
        unsafe { zero_upper() }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn zero_upper() {
    std::arch::x86_64::_mm256_zeroupper();
}

/// Type the graph for float32 `[batch, 4]`, with `batch` exactly `rows` states or (`None`)
/// symbolic, optimise it, and return the runnable plan with its output width.
fn optimise(
    onnx: &tract_onnx::Onnx,
    model: &pb::ModelProto,
    rows: Option<usize>,
) -> TractResult<(Plan, usize)> {
    let mut inference = onnx.model_for_proto_model(model)?;
    let batch = match rows {
        Some(n) => n.to_dim(),
        None => inference.sym("batch").to_dim(),
    };
    let fact = InferenceFact::dt_shape(f32::datum_type(), [batch.clone(), 4.to_dim()]);
    inference = inference.with_input_fact(0, fact)?;
    let typed = inference.into_typed()?;
    sizes::check_typed(&typed, &batch)?;
    let typed = typed.into_optimized()?;
    let out = typed.output_fact(0)?;
    if out.datum_type != f32::datum_type() {
        bail!("output element type {:?}, expected float32", out.datum_type);
    }
    let dims: Vec<TDim> = out.shape.iter().cloned().collect();
    let width = match dims.as_slice() {
        [b, w] if *b == batch => w.to_usize().ok(),
        _ => None,
    };
    let Some(width) = width else {
        let shown: Vec<String> = dims.iter().map(|d| d.to_string()).collect();
        bail!("output shape [{}] for input [batch, 4], expected [batch, 2] or [batch, 1]", shown.join(", "))
    };
    Ok((typed.into_runnable()?, width))
}

/// Run `f`, turning a panic inside the runtime into an error. The panic hook stays silent for
/// panics on this thread while `f` runs: the caller reports the panic as its one-line error,
/// and the default hook's text and backtrace would come before it.
fn guarded<T>(f: impl FnOnce() -> TractResult<T>) -> std::result::Result<T, String> {
    let outer = QUIET.with(|q| q.replace(true));
    quiet_hook();
    let result = catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(outer));
    match result {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(one_line(&format!("{e:#}"))),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(format!("the ONNX runtime stopped on an internal error (a panic): {}", one_line(&msg)))
        }
    }
}

thread_local! {
    /// Whether a panic on this thread is one [`guarded`] catches and reports itself.
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Install (once) a panic hook that passes every panic to the hook it replaces, except those
/// raised inside [`guarded`] on the panicking thread.
fn quiet_hook() {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    INSTALL.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(|q| q.get()) {
                previous(info)
            }
        }));
    });
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A panic inside a guarded call is an error of one line; the calls around it are not
    /// silenced afterwards.
    #[test]
    fn a_panic_inside_the_runtime_is_one_line() {
        let e = guarded::<()>(|| panic!("boom\nsecond line")).unwrap_err();
        assert_eq!(e, "the ONNX runtime stopped on an internal error (a panic): boom second line");
        assert!(!QUIET.with(|q| q.get()));
        assert_eq!(guarded(|| Ok(3)), Ok(3));
    }
}
