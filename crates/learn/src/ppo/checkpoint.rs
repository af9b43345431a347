//! Checkpoints and run files. A checkpoint is a safetensors file: one f32 tensor per weight and
//! bias (`actor.0.weight` `[out, in]`, …, `critic.…`, `head.params` when the head owns any)
//! and one metadata entry, `polebench`, holding a JSON object with the format name, crate
//! version, seed, full config, layer widths, observation and action specs and an FNV-1a checksum
//! over that JSON and every tensor's bytes. One entry rather than several because safetensors
//! writes its metadata map in hash order, which would make two identical runs' files differ.
//! Loading checks all of it and turns every problem into a [`polebench_core::Error`], never a panic.

use super::agent::Policy;
use super::config::Config;
use super::head;
use super::metrics::to_csv;
use super::plant_io::obs_spec;
use super::train::RunResult;
use crate::nn::Mlp;
use polebench_core::io::fnv1a;
use polebench_core::{Error, Result};
use polebench_plants::PlantId;
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

const FORMAT: &str = "polebench-ppo-checkpoint-1";
const META_KEY: &str = "polebench";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Meta {
    format: String,
    crate_version: String,
    seed: u64,
    config: Config,
    actor_sizes: Vec<usize>,
    critic_sizes: Vec<usize>,
    obs_spec: String,
    action_spec: String,
    /// FNV-1a 64 of this JSON with `checksum` empty, then of each tensor's bytes in name order.
    checksum: String,
}

fn le_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// `(name, shape)` of every tensor of networks with these widths and a head with `head_params`
/// parameters, in the fixed order the checksum uses: what a loader expects before it builds
/// anything.
fn layout(actor_sizes: &[usize], critic_sizes: &[usize], head_params: usize) -> Vec<(String, Vec<usize>)> {
    let mut out = Vec::new();
    for (tag, sizes) in [("actor", actor_sizes), ("critic", critic_sizes)] {
        for (l, w) in sizes.windows(2).enumerate() {
            out.push((format!("{tag}.{l}.weight"), vec![w[1], w[0]]));
            out.push((format!("{tag}.{l}.bias"), vec![w[1]]));
        }
    }
    if head_params > 0 {
        out.push(("head.params".into(), vec![head_params]));
    }
    out
}

/// `(name, shape, values)` for every tensor, in the fixed order the checksum uses.
fn tensors(p: &Policy) -> Vec<(String, Vec<usize>, Vec<f32>)> {
    let values = [&p.actor, &p.critic]
        .into_iter()
        .flat_map(|net| (0..net.n_layers()).flat_map(|l| [net.weight_out_in(l), net.bias(l).to_vec()]))
        .chain((!p.head.params().is_empty()).then(|| p.head.params().to_vec()));
    layout(p.actor.sizes(), p.critic.sizes(), p.head.params().len())
        .into_iter()
        .zip(values)
        .map(|((name, shape), v)| (name, shape, v))
        .collect()
}

fn checksum(meta: &Meta, data: &[(String, Vec<usize>, Vec<f32>)]) -> String {
    let mut m = meta.clone();
    m.checksum.clear();
    let mut h = fnv1a(0xcbf2_9ce4_8422_2325, serde_json::to_string(&m).expect("serialisable").as_bytes());
    for (name, _, v) in data {
        h = fnv1a(h, name.as_bytes());
        h = fnv1a(h, &le_bytes(v));
    }
    format!("{h:016x}")
}

/// The checkpoint bytes for `policy`.
pub fn checkpoint_bytes(policy: &Policy) -> Result<Vec<u8>> {
    let data = tensors(policy);
    let mut meta = Meta {
        format: FORMAT.into(),
        crate_version: env!("CARGO_PKG_VERSION").into(),
        seed: policy.seed,
        config: policy.config.clone(),
        actor_sizes: policy.actor.sizes().to_vec(),
        critic_sizes: policy.critic.sizes().to_vec(),
        obs_spec: obs_spec(policy.config.plant).into(),
        action_spec: policy.head.spec(),
        checksum: String::new(),
    };
    meta.checksum = checksum(&meta, &data);
    let bytes: Vec<Vec<u8>> = data.iter().map(|(_, _, v)| le_bytes(v)).collect();
    let views = data
        .iter()
        .zip(&bytes)
        .map(|((name, shape, _), b)| TensorView::new(Dtype::F32, shape.clone(), b).map(|v| (name.clone(), v)))
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| Error::Numerical(format!("cannot build checkpoint tensor: {e}")))?;
    let json = serde_json::to_string(&meta).expect("serialisable");
    let info: HashMap<String, String> = [(META_KEY.to_string(), json)].into_iter().collect();
    safetensors::tensor::serialize(views, Some(info))
        .map_err(|e| Error::Numerical(format!("cannot serialise checkpoint: {e}")))
}

/// Parse and check the bytes of a cart-pole checkpoint (`path` is only for messages): a
/// checkpoint trained on another plant is refused ([`policy_for`]).
pub fn policy_from_bytes(bytes: &[u8], path: &Path) -> Result<Policy> {
    policy_for(bytes, path, PlantId::CartPole)
}

/// Parse and check the bytes of a checkpoint for `plant`: one trained on another plant is
/// refused naming both, since its networks read another observation and drive another actuator.
pub fn policy_for(bytes: &[u8], path: &Path, plant: PlantId) -> Result<Policy> {
    let policy = any_policy_from_bytes(bytes, path)?;
    if policy.config.plant != plant {
        return Err(wrong_plant(path, policy.config.plant, plant));
    }
    Ok(policy)
}

/// The refusal of a checkpoint trained on `trained` where one for `wanted` is needed.
pub fn wrong_plant(path: &Path, trained: PlantId, wanted: PlantId) -> Error {
    Error::Corrupt {
        path: path.into(),
        detail: format!(
            "a checkpoint trained on {trained}, but this runs on {wanted} (a policy runs on the plant it was trained on)"
        ),
    }
}

/// Parse and check checkpoint bytes of any plant (`path` is only for messages).
pub fn any_policy_from_bytes(bytes: &[u8], path: &Path) -> Result<Policy> {
    let corrupt = |detail: String| Error::Corrupt { path: path.into(), detail };
    let st =
        SafeTensors::deserialize(bytes).map_err(|e| corrupt(format!("not a valid safetensors file: {e}")))?;
    let (_, header) = SafeTensors::read_metadata(bytes)
        .map_err(|e| corrupt(format!("unreadable safetensors header: {e}")))?;
    let json = header
        .metadata()
        .as_ref()
        .and_then(|m| m.get(META_KEY))
        .ok_or_else(|| corrupt(format!("no '{META_KEY}' metadata: not a polebench checkpoint")))?;
    let meta: Meta =
        serde_json::from_str(json).map_err(|e| corrupt(format!("bad checkpoint metadata: {e}")))?;
    if meta.format != FORMAT {
        return Err(corrupt(format!("format '{}', expected '{FORMAT}'", meta.format)));
    }
    if meta.crate_version != env!("CARGO_PKG_VERSION") {
        return Err(corrupt(format!(
            "written by polebench {}, this is {} (checkpoints are read by the version that wrote them)",
            meta.crate_version,
            env!("CARGO_PKG_VERSION")
        )));
    }
    meta.config.validate().map_err(|e| corrupt(format!("checkpoint config: {e}")))?;
    let want_obs = obs_spec(meta.config.plant);
    if meta.obs_spec != want_obs {
        return Err(corrupt(format!("observation spec '{}', expected '{want_obs}'", meta.obs_spec)));
    }
    // The shapes the config declares, and the file's tensors checked against them, before any
    // network is built: a small file declaring huge layers is refused without allocating them.
    let head = head::of(&meta.config);
    if meta.action_spec != head.spec() {
        return Err(corrupt(format!("action spec '{}' but config says '{}'", meta.action_spec, head.spec())));
    }
    let (actor_sizes, critic_sizes) = Policy::layer_sizes(&meta.config);
    for (what, got, want) in
        [("actor", &meta.actor_sizes, &actor_sizes), ("critic", &meta.critic_sizes, &critic_sizes)]
    {
        if got != want {
            return Err(corrupt(format!(
                "{what} layer widths {} do not match the config's {want:?}",
                short(got)
            )));
        }
    }
    let expected = layout(&actor_sizes, &critic_sizes, head.params().len());
    if st.names().len() != expected.len() {
        return Err(corrupt(format!("{} tensors, expected {}", st.names().len(), expected.len())));
    }
    let mut loaded = Vec::with_capacity(expected.len());
    for (name, shape) in expected {
        let t = st.tensor(&name).map_err(|_| corrupt(format!("tensor '{name}' missing")))?;
        if t.dtype() != Dtype::F32 || t.shape() != shape.as_slice() {
            return Err(corrupt(format!(
                "tensor '{name}' is {:?}{}, expected F32{shape:?}",
                t.dtype(),
                short(t.shape())
            )));
        }
        let v: Vec<f32> =
            t.data().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        if let Some(bad) = v.iter().position(|x| !x.is_finite()) {
            return Err(corrupt(format!("tensor '{name}' element {bad} is not finite")));
        }
        loaded.push((name, shape, v));
    }
    if checksum(&meta, &loaded) != meta.checksum {
        return Err(corrupt("checksum mismatch: the file was altered or damaged".into()));
    }
    let mut policy = Policy::zeros(&meta.config, meta.seed);
    let mut it = loaded.into_iter().map(|(_, _, v)| v);
    fill(&mut policy.actor, &mut it);
    fill(&mut policy.critic, &mut it);
    if let Some(v) = it.next() {
        policy.head.params_mut().copy_from_slice(&v);
    }
    Ok(policy)
}

/// A list of widths for a message, shortened when a hostile file makes it long.
fn short(v: &[usize]) -> String {
    if v.len() <= 10 {
        format!("{v:?}")
    } else {
        format!("{:?}… ({} entries)", &v[..10], v.len())
    }
}

fn fill(net: &mut Mlp<f32>, it: &mut impl Iterator<Item = Vec<f32>>) {
    for l in 0..net.n_layers() {
        net.set_weight_out_in(l, &it.next().expect("checked count"));
        net.bias_mut(l).copy_from_slice(&it.next().expect("checked count"));
    }
}

/// Read a cart-pole checkpoint file (one trained on another plant is refused).
pub fn load_checkpoint(path: &Path) -> Result<Policy> {
    load_checkpoint_for(path, PlantId::CartPole)
}

/// Read a checkpoint file for `plant` (one trained on another plant is refused).
pub fn load_checkpoint_for(path: &Path, plant: PlantId) -> Result<Policy> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    policy_for(&bytes, path, plant)
}

/// The three files [`write_run`] writes.
#[derive(Clone, Debug, Serialize)]
pub struct RunPaths {
    pub json: PathBuf,
    pub checkpoint: PathBuf,
    pub csv: PathBuf,
}

impl RunPaths {
    /// `seed<N>.json`, `seed<N>.safetensors` and `seed<N>.csv` in `dir`.
    pub fn of(dir: &Path, seed: u64) -> RunPaths {
        use polebench_core::rundir::{seed_file, RunFile};
        RunPaths {
            json: dir.join(seed_file(seed, RunFile::Record)),
            checkpoint: dir.join(seed_file(seed, RunFile::Checkpoint)),
            csv: dir.join(seed_file(seed, RunFile::Metrics)),
        }
    }
}

/// Write `seed<N>.json`, `seed<N>.safetensors` and `seed<N>.csv` into `dir`, each atomically.
pub fn write_run(dir: &Path, run: &RunResult) -> Result<RunPaths> {
    write_run_as(dir, run, run)
}

/// [`write_run`] with `json` as the run file's contents: a caller that adds to a run (robust
/// training adds its trace) writes its own record beside the same checkpoint and metrics.
pub fn write_run_as(dir: &Path, run: &RunResult, json: &impl Serialize) -> Result<RunPaths> {
    let policy = run
        .policy
        .as_ref()
        .ok_or_else(|| Error::invalid("run result", "has no policy (was it read back from JSON?)"))?;
    let paths = RunPaths::of(dir, run.seed);
    let checkpoint = checkpoint_bytes(policy)?;
    // An old run file goes first, so that an interrupted overwrite never leaves it beside the
    // new checkpoint: the run is then simply not there.
    match std::fs::remove_file(&paths.json) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(Error::io(&paths.json, e)),
        _ => {}
    }
    polebench_core::io::write_atomic(&paths.checkpoint, &checkpoint)?;
    polebench_core::io::write_atomic(&paths.csv, to_csv(&run.metrics).as_bytes())?;
    polebench_core::io::write_json(&paths.json, json)?;
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_control::Controller;

    fn small_policy() -> Policy {
        let cfg = Config { hidden: vec![16, 8], ..Config::default() };
        let mut p = Policy::init(&cfg, 9);
        // Distinct, non-trivial values in every tensor.
        for (i, v) in p.actor.params_mut().iter_mut().chain(p.critic.params_mut()).enumerate() {
            *v += (i as f32 * 0.37).sin() * 0.1;
        }
        p
    }

    #[test]
    fn round_trip_is_exact_and_acts_the_same() {
        let p = small_policy();
        let bytes = checkpoint_bytes(&p).unwrap();
        assert_eq!(bytes, checkpoint_bytes(&p).unwrap(), "serialisation must be byte-stable");
        let q = policy_from_bytes(&bytes, Path::new("mem")).unwrap();
        assert_eq!(p.actor, q.actor);
        assert_eq!(p.critic, q.critic);
        assert_eq!((q.seed, &q.config), (p.seed, &p.config));
        for s in [[0.0, 0.0, 0.05, 0.0], [0.1, -0.3, -0.02, 0.4], [1.0, 1.0, 0.1, -1.0]] {
            assert_eq!(p.act(&s), q.act(&s));
        }
    }

    #[test]
    fn every_damaged_file_is_an_error_not_a_panic() {
        let p = small_policy();
        let bytes = checkpoint_bytes(&p).unwrap();
        let at = Path::new("ckpt");
        // Truncations at many lengths, including inside the 8-byte length prefix and header.
        for cut in (0..bytes.len()).step_by(37).chain([1, 7, 8, 9, bytes.len() - 1]) {
            assert!(policy_from_bytes(&bytes[..cut], at).is_err(), "truncated to {cut} accepted");
        }
        // One flipped bit anywhere (header, metadata JSON, tensor data).
        let mut flips = 0;
        for pos in (0..bytes.len()).step_by(13) {
            let mut b = bytes.clone();
            b[pos] ^= 0x10;
            let r = policy_from_bytes(&b, at);
            assert!(r.is_err(), "bit flip at byte {pos} of {} accepted", bytes.len());
            flips += 1;
        }
        assert!(flips > 100);
        assert!(policy_from_bytes(b"not a checkpoint at all, just text", at).is_err());
        assert!(matches!(policy_from_bytes(&[], at), Err(Error::Corrupt { .. })));
    }

    /// Re-sign a tampered metadata block so only the check under test can object.
    fn with_meta(p: &Policy, edit: impl Fn(&mut Meta)) -> Vec<u8> {
        let data = tensors(p);
        let mut meta = Meta {
            format: FORMAT.into(),
            crate_version: env!("CARGO_PKG_VERSION").into(),
            seed: p.seed,
            config: p.config.clone(),
            actor_sizes: p.actor.sizes().to_vec(),
            critic_sizes: p.critic.sizes().to_vec(),
            obs_spec: obs_spec(p.config.plant).into(),
            action_spec: p.head.spec(),
            checksum: String::new(),
        };
        edit(&mut meta);
        meta.checksum = checksum(&meta, &data);
        let bytes: Vec<Vec<u8>> = data.iter().map(|(_, _, v)| le_bytes(v)).collect();
        let views: Vec<_> = data
            .iter()
            .zip(&bytes)
            .map(|((n, s, _), b)| (n.clone(), TensorView::new(Dtype::F32, s.clone(), b).unwrap()))
            .collect();
        let info: HashMap<String, String> =
            [(META_KEY.to_string(), serde_json::to_string(&meta).unwrap())].into();
        safetensors::tensor::serialize(views, Some(info)).unwrap()
    }

    /// Issue 15: a 1 KB file declaring `hidden = [4096, 4096]` with no such tensors kept
    /// `render` busy building (orthogonally initialising) the declared networks. Now the shapes
    /// are checked first; each crafted file must be refused well within the hang limit.
    #[test]
    fn declared_shapes_are_checked_before_any_network_is_built() {
        let p = small_policy();
        let declare = |hidden: Vec<usize>| {
            move |m: &mut Meta| {
                m.actor_sizes = [&[4][..], &hidden, &[2]].concat();
                m.critic_sizes = [&[4][..], &hidden, &[1]].concat();
                m.config.hidden = hidden.clone();
            }
        };
        let no_tensors = |edit: &dyn Fn(&mut Meta)| {
            let real = with_meta(&p, |_| {});
            let (_, header) = SafeTensors::read_metadata(&real).unwrap();
            let mut meta: Meta =
                serde_json::from_str(&header.metadata().as_ref().unwrap()[META_KEY]).unwrap();
            edit(&mut meta);
            let info: HashMap<String, String> =
                [(META_KEY.to_string(), serde_json::to_string(&meta).unwrap())].into();
            safetensors::tensor::serialize(Vec::<(String, TensorView)>::new(), Some(info)).unwrap()
        };
        let cases = [
            (no_tensors(&declare(vec![4096, 4096])), "hidden"),
            (no_tensors(&declare(vec![1024, 1024])), "0 tensors"),
            (with_meta(&p, declare(vec![1024, 1024])), "actor.0.weight"),
            (with_meta(&p, declare(vec![1024; 8])), "tensors"),
        ];
        assert!(cases[0].0.len() < 2048, "the crafted file is small: {} bytes", cases[0].0.len());
        for (bytes, needle) in cases {
            let (tx, rx) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                let _ = tx.send(
                    policy_from_bytes(&bytes, Path::new("crafted")).map(|_| ()).map_err(|e| e.to_string()),
                );
            });
            let r = rx.recv_timeout(std::time::Duration::from_secs(30)).expect("still loading after 30 s");
            let e = r.expect_err("a crafted checkpoint was accepted");
            assert!(e.contains(needle) && e.len() < 300, "expected '{needle}' in: {e}");
        }
    }

    #[test]
    fn mismatched_metadata_is_named_in_the_error() {
        let p = small_policy();
        type Edit = Box<dyn Fn(&mut Meta)>;
        let cases: Vec<(Edit, &str)> = vec![
            (Box::new(|m| m.crate_version = "0.0.1".into()), "written by polebench 0.0.1"),
            (Box::new(|m| m.format = "other".into()), "format"),
            (Box::new(|m| m.config.hidden = vec![16, 9]), "layer widths"),
            (Box::new(|m| m.actor_sizes = vec![4, 16, 2]), "layer widths"),
            (Box::new(|m| m.obs_spec = "f64[4]".into()), "observation spec"),
            (Box::new(|m| m.action_spec = "gaussian(1)".into()), "action spec"),
            (Box::new(|m| m.config.lr = -1.0), "lr"),
        ];
        for (edit, needle) in cases {
            let e = policy_from_bytes(&with_meta(&p, edit), Path::new("x")).unwrap_err().to_string();
            assert!(e.contains(needle), "expected '{needle}' in: {e}");
        }
        // A file that is valid safetensors but not ours.
        let b = safetensors::tensor::serialize(
            vec![("w".to_string(), TensorView::new(Dtype::F32, vec![1], &[0, 0, 0, 0]).unwrap())],
            None,
        )
        .unwrap();
        assert!(policy_from_bytes(&b, Path::new("x"))
            .unwrap_err()
            .to_string()
            .contains("not a polebench checkpoint"));
        // Non-finite weights are refused even with a valid checksum.
        let mut q = p.clone();
        q.actor.params_mut()[3] = f32::NAN;
        let e = policy_from_bytes(&checkpoint_bytes(&q).unwrap(), Path::new("x")).unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
    }
}
