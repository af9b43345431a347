//! Checkpoints and run files. A checkpoint is a safetensors file: one f32 tensor per weight and
//! bias (`actor.0.weight` `[out, in]`, …, `critic.…`, `head.params` when the head owns any)
//! and one metadata entry, `polebench`, holding a JSON object with the format name, crate
//! version, seed, full config, layer widths, observation and action specs and an FNV-1a checksum
//! over that JSON and every tensor's bytes. One entry rather than several because safetensors
//! writes its metadata map in hash order, which would make two identical runs' files differ.
//! Loading checks all of it and turns every problem into a [`crate::Error`], never a panic.

use super::config::Config;
use super::head;
use super::metrics::to_csv;
use super::rollout::OBS_DIM;
use super::train::{Policy, RunResult};
use crate::nn::Mlp;
use crate::{Error, Result};
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

const FORMAT: &str = "polebench-ppo-checkpoint-1";
const META_KEY: &str = "polebench";
const OBS_SPEC: &str = "f32[4] = [x, x_dot, theta, theta_dot] (state cast to f32, no normalisation)";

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

fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn le_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// `(name, shape, values)` for every tensor, in the fixed order the checksum uses.
fn tensors(p: &Policy) -> Vec<(String, Vec<usize>, Vec<f32>)> {
    let mut out = Vec::new();
    for (tag, net) in [("actor", &p.actor), ("critic", &p.critic)] {
        for l in 0..net.n_layers() {
            let (o, i) = net.layer_shape(l);
            out.push((format!("{tag}.{l}.weight"), vec![o, i], net.weight(l).to_vec()));
            out.push((format!("{tag}.{l}.bias"), vec![o], net.bias(l).to_vec()));
        }
    }
    if !p.head.params().is_empty() {
        out.push(("head.params".into(), vec![p.head.params().len()], p.head.params().to_vec()));
    }
    out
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
        obs_spec: OBS_SPEC.into(),
        action_spec: policy.head.spec(),
        checksum: String::new(),
    };
    meta.checksum = checksum(&meta, &data);
    let bytes: Vec<Vec<u8>> = data.iter().map(|(_, _, v)| le_bytes(v)).collect();
    let views = data
        .iter()
        .zip(&bytes)
        .map(|((name, shape, _), b)| {
            TensorView::new(Dtype::F32, shape.clone(), b).map(|v| (name.clone(), v))
        })
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| Error::Numerical(format!("cannot build checkpoint tensor: {e}")))?;
    let json = serde_json::to_string(&meta).expect("serialisable");
    let info: HashMap<String, String> = [(META_KEY.to_string(), json)].into_iter().collect();
    safetensors::tensor::serialize(views, Some(info))
        .map_err(|e| Error::Numerical(format!("cannot serialise checkpoint: {e}")))
}

/// Parse and check checkpoint bytes (`path` is only for messages).
pub fn policy_from_bytes(bytes: &[u8], path: &Path) -> Result<Policy> {
    let corrupt = |detail: String| Error::Corrupt { path: path.into(), detail };
    let st = SafeTensors::deserialize(bytes).map_err(|e| corrupt(format!("not a valid safetensors file: {e}")))?;
    let (_, header) =
        SafeTensors::read_metadata(bytes).map_err(|e| corrupt(format!("unreadable safetensors header: {e}")))?;
    let json = header
        .metadata()
        .as_ref()
        .and_then(|m| m.get(META_KEY))
        .ok_or_else(|| corrupt(format!("no '{META_KEY}' metadata: not a polebench checkpoint")))?;
    let meta: Meta = serde_json::from_str(json).map_err(|e| corrupt(format!("bad checkpoint metadata: {e}")))?;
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
    if meta.obs_spec != OBS_SPEC {
        return Err(corrupt(format!("observation spec '{}', expected '{OBS_SPEC}'", meta.obs_spec)));
    }
    // Rebuild the expected shapes from the config, and demand the file agrees.
    let mut policy = Policy::init(&meta.config, meta.seed);
    let head = head::from_config(&meta.config.head);
    if meta.action_spec != head.spec() {
        return Err(corrupt(format!("action spec '{}' but config says '{}'", meta.action_spec, head.spec())));
    }
    for (what, got, want) in [
        ("actor", &meta.actor_sizes, policy.actor.sizes()),
        ("critic", &meta.critic_sizes, policy.critic.sizes()),
    ] {
        if got.as_slice() != want {
            return Err(corrupt(format!("{what} layer widths {got:?} do not match the config's {want:?}")));
        }
    }
    let expected = tensors(&policy);
    if st.names().len() != expected.len() {
        return Err(corrupt(format!("{} tensors, expected {}", st.names().len(), expected.len())));
    }
    let mut loaded = Vec::with_capacity(expected.len());
    for (name, shape, _) in &expected {
        let t = st.tensor(name).map_err(|_| corrupt(format!("tensor '{name}' missing")))?;
        if t.dtype() != Dtype::F32 || t.shape() != shape.as_slice() {
            return Err(corrupt(format!(
                "tensor '{name}' is {:?}{:?}, expected F32{shape:?}",
                t.dtype(),
                t.shape()
            )));
        }
        let v: Vec<f32> = t.data().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        if let Some(bad) = v.iter().position(|x| !x.is_finite()) {
            return Err(corrupt(format!("tensor '{name}' element {bad} is not finite")));
        }
        loaded.push((name.clone(), shape.clone(), v));
    }
    if checksum(&meta, &loaded) != meta.checksum {
        return Err(corrupt("checksum mismatch: the file was altered or damaged".into()));
    }
    let mut it = loaded.into_iter().map(|(_, _, v)| v);
    fill(&mut policy.actor, &mut it);
    fill(&mut policy.critic, &mut it);
    if let Some(v) = it.next() {
        policy.head.params_mut().copy_from_slice(&v);
    }
    Ok(policy)
}

fn fill(net: &mut Mlp<f32>, it: &mut impl Iterator<Item = Vec<f32>>) {
    for l in 0..net.n_layers() {
        net.weight_mut(l).copy_from_slice(&it.next().expect("checked count"));
        net.bias_mut(l).copy_from_slice(&it.next().expect("checked count"));
    }
}

/// Read a checkpoint file.
pub fn load_checkpoint(path: &Path) -> Result<Policy> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    policy_from_bytes(&bytes, path)
}

/// The three files [`write_run`] writes.
#[derive(Clone, Debug, Serialize)]
pub struct RunPaths {
    pub json: PathBuf,
    pub checkpoint: PathBuf,
    pub csv: PathBuf,
}

/// Write `seed<N>.json`, `seed<N>.safetensors` and `seed<N>.csv` into `dir`, each atomically.
pub fn write_run(dir: &Path, run: &RunResult) -> Result<RunPaths> {
    let policy = run
        .policy
        .as_ref()
        .ok_or_else(|| Error::invalid("run result", "has no policy (was it read back from JSON?)"))?;
    let stem = format!("seed{}", run.seed);
    let paths = RunPaths {
        json: dir.join(format!("{stem}.json")),
        checkpoint: dir.join(format!("{stem}.safetensors")),
        csv: dir.join(format!("{stem}.csv")),
    };
    crate::io::write_atomic(&paths.checkpoint, &checkpoint_bytes(policy)?)?;
    crate::io::write_atomic(&paths.csv, to_csv(&run.metrics).as_bytes())?;
    crate::io::write_json(&paths.json, run)?;
    Ok(paths)
}

/// A checkpoint's observation width, for callers that want to check before acting.
pub const OBSERVATION_WIDTH: usize = OBS_DIM;
