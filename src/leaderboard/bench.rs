//! What judging an imported policy costs: one checkpoint's whole robustness profile measured
//! natively and through its own ONNX export as the leaderboard judges it (tract behind the
//! argmax screen proved against tract's arithmetic, [`polebench_learn::nn::screen_reference`]), with the
//! wall and process CPU time of each, and where the two profiles differ; and once more each way
//! with every action from the forward alone (no screen: the native exact forward, and tract for
//! every state), the like-for-like comparison of the two forwards. The export is the same
//! network on the same plant, but tract sums in another order than the native f32 forward, so an output may differ
//! in its last bits; a 60-halving bisection walks right up to the edge of the survive set,
//! where such a bit can flip one argmax and move the figure. The differences are reported with
//! both values, not hidden. The target is ONNX ≤ 2× native.

use polebench_core::Result;
use polebench_learn::policy::PolicyFile;
use polebench_learn::ppo::Policy;
use polebench_measure::profile::{self, Profile};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Native and ONNX profiles are timed this many times each, alternating, and the fastest of
/// each kept: one profile lasts a few tenths of a second, where a shared VM's scheduling noise
/// moved a single native/ONNX pair's ratio by ±25 % between back-to-back runs.
pub const REPEATS: usize = 5;

/// The two timings and their agreement.
#[derive(Clone, Debug, Serialize)]
pub struct ImportCost {
    /// The fastest of [`REPEATS`] native profiles, wall clock.
    pub native_wall_s: f64,
    /// The fastest of [`REPEATS`] ONNX profiles, wall clock.
    pub onnx_wall_s: f64,
    /// How many times each was timed, and every wall time, in the order measured.
    pub repeats: usize,
    pub native_wall_s_all: Vec<f64>,
    pub onnx_wall_s_all: Vec<f64>,
    /// Process CPU time (all threads) of the fastest repeat ([`polebench_core::clock`]); `None`
    /// where it cannot be read.
    pub native_cpu_s: Option<f64>,
    pub onnx_cpu_s: Option<f64>,
    /// ONNX / native, the fastest wall clock of each.
    pub ratio: f64,
    /// The fastest of [`REPEATS`] native profiles with every action from the exact forward (no
    /// argmax screen, [`PolicyFile::screened`]): the like-for-like comparison of tract with the
    /// native forward it runs the same network as.
    pub native_exact_wall_s: f64,
    /// ONNX / that native profile.
    pub ratio_to_exact: f64,
    /// The fastest of [`REPEATS`] ONNX profiles with every action from tract (no screen), and
    /// its ratio to the native exact forward's: the two forwards alone.
    pub onnx_tract_wall_s: f64,
    pub ratio_tract_to_exact: f64,
    /// The screened ONNX profiles' screen over all [`REPEATS`]: states it decided and left to
    /// tract (`None` without a screen).
    pub onnx_screen_decided: Option<u64>,
    pub onnx_screen_undecided: Option<u64>,
    /// The screened native profiles' argmax screen over all [`REPEATS`]: its bound `B` and the
    /// states it decided and left to the exact forward (`None` without a screen: no AVX-512).
    pub screen_bound: Option<f64>,
    pub screen_decided: Option<u64>,
    pub screen_undecided: Option<u64>,
    /// The ONNX profile's states and calls, and the native profile's.
    pub steps: u64,
    pub batch_calls: u64,
    pub native_steps: u64,
    pub native_batch_calls: u64,
    /// Axes (and `roa_area`) whose figure differs: (id, native, ONNX).
    pub differing: Vec<(String, Option<f64>, Option<f64>)>,
}

fn timed(p: &PolicyFile, opts: &profile::Options) -> Result<(Profile, f64, Option<f64>)> {
    let (t, c) = (Instant::now(), polebench_core::clock::process_seconds());
    let prof = profile::measure(p, opts)?;
    let cpu = c.zip(polebench_core::clock::process_seconds()).map(|(a, b)| b - a);
    Ok((prof, t.elapsed().as_secs_f64(), cpu))
}

/// Profile `policy` natively and through its ONNX export with `opts`.
pub fn imported_vs_native(policy: &Policy, opts: &profile::Options) -> Result<ImportCost> {
    let name = Path::new("(bench checkpoint)");
    let native = PolicyFile::from_checkpoint(policy.clone(), name)?;
    let exact = PolicyFile::from_checkpoint(policy.clone(), name)?.screened(false);
    let bytes = polebench_learn::policy::onnx::export::export(policy, name)?.bytes;
    let onnx = PolicyFile::from_onnx_bytes(&bytes, Path::new("(its ONNX export)"))?;
    let tract = PolicyFile::from_onnx_bytes(&bytes, Path::new("(its ONNX export)"))?.screened(false);
    let (mut native_runs, mut onnx_runs) = (Vec::new(), Vec::new());
    let (mut exact_wall_s, mut tract_wall_s) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..REPEATS {
        native_runs.push(timed(&native, opts)?);
        onnx_runs.push(timed(&onnx, opts)?);
        exact_wall_s = exact_wall_s.min(timed(&exact, opts)?.1);
        tract_wall_s = tract_wall_s.min(timed(&tract, opts)?.1);
    }
    let walls = |runs: &[(Profile, f64, Option<f64>)]| runs.iter().map(|r| r.1).collect::<Vec<_>>();
    let (native_wall_s_all, onnx_wall_s_all) = (walls(&native_runs), walls(&onnx_runs));
    let fastest = |runs: Vec<(Profile, f64, Option<f64>)>| {
        runs.into_iter().min_by(|x, y| x.1.total_cmp(&y.1)).expect("REPEATS > 0")
    };
    let (a, native_wall_s, native_cpu_s) = fastest(native_runs);
    let (b, onnx_wall_s, onnx_cpu_s) = fastest(onnx_runs);
    let mut differing: Vec<_> = a
        .axes
        .iter()
        .zip(&b.axes)
        .filter(|(x, y)| x.value != y.value)
        .map(|(x, y)| (x.id.clone(), x.value, y.value))
        .collect();
    if a.roa.area != b.roa.area {
        differing.push((super::ROA_AREA.into(), Some(a.roa.area), Some(b.roa.area)));
    }
    let (screen, onnx_screen) = (native.screen_counts(), onnx.screen_counts());
    Ok(ImportCost {
        native_wall_s,
        onnx_wall_s,
        repeats: REPEATS,
        native_wall_s_all,
        onnx_wall_s_all,
        native_cpu_s,
        onnx_cpu_s,
        ratio: onnx_wall_s / native_wall_s,
        native_exact_wall_s: exact_wall_s,
        ratio_to_exact: onnx_wall_s / exact_wall_s,
        onnx_tract_wall_s: tract_wall_s,
        ratio_tract_to_exact: tract_wall_s / exact_wall_s,
        onnx_screen_decided: onnx_screen.map(|c| c.1),
        onnx_screen_undecided: onnx_screen.map(|c| c.2),
        screen_bound: screen.map(|c| c.0),
        screen_decided: screen.map(|c| c.1),
        screen_undecided: screen.map(|c| c.2),
        steps: b.cost.steps,
        batch_calls: b.cost.batch_calls,
        native_steps: a.cost.steps,
        native_batch_calls: a.cost.batch_calls,
        differing,
    })
}
