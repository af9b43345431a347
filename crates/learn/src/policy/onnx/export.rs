//! polebench checkpoints as ONNX, in the convention [`super`] imports: the actor network only
//! (Gemm → Tanh → … → Gemm, weights in PyTorch's `[out, in]` layout with `transB = 1`), input
//! `obs` float32 `[batch, 4]` with a symbolic batch, output `logits` `[batch, 2]` (categorical
//! head) or `mean` `[batch, 1]` (Gaussian head: the greedy action), opset 17. Metadata:
//! `polebench.output` (`logits`, `action` for the clipped head, `tanh_mean` for the
//! tanh-squashed one), `polebench.action_squash` for a Gaussian head, and the checkpoint's
//! seed, crate version, action and observation specs and full config as JSON. The protobuf is
//! built from tract-onnx's own message types and encoded by prost, so the bytes depend only on
//! the checkpoint.

use super::{OnnxPolicy, OUTPUT_KEY, SQUASH_KEY};
use crate::policy::{agreement, probe_states, Agreement, PolicyFile, Readout, Squash};
use crate::ppo::Policy;
use polebench_core::{Error, Result};
use prost::Message;
use std::path::Path;
use tract_onnx::pb;
use tract_onnx::pb::attribute_proto::AttributeType;
use tract_onnx::pb::tensor_proto::DataType;
use tract_onnx::pb::tensor_shape_proto::{dimension::Value as Dim, Dimension};

/// The default-domain operator set the exported graph declares.
pub const OPSET: i64 = 17;
/// ONNX IR version 8 (ONNX 1.10+), the one that goes with opset 17.
const IR_VERSION: i64 = 8;
/// States on which [`export`] checks the written graph against the checkpoint.
pub const CHECK_STATES: usize = 10_000;
/// The largest output difference [`export`] accepts between the graph and the checkpoint: far
/// above two f32 forwards' rounding (≈1e-7), far below a wrong weight or layout.
pub const CHECK_TOLERANCE: f64 = 1e-4;

/// An exported policy: the file's bytes and how the graph, re-imported by tract from those
/// bytes, agrees with the checkpoint's own forward on [`CHECK_STATES`] probe states.
pub struct Exported {
    pub bytes: Vec<u8>,
    pub readout: Readout,
    pub check: Agreement,
}

/// The ONNX bytes for `policy`, checked by importing them back (see [`Exported`]).
pub fn export(policy: &Policy, ckpt: &Path) -> Result<Exported> {
    let readout =
        Readout::of_checkpoint(policy).map_err(|detail| Error::Corrupt { path: ckpt.into(), detail })?;
    let bytes = model(policy, readout).encode_to_vec();
    let back = OnnxPolicy::from_bytes(&bytes, Path::new("(exported graph)"))?;
    if back.readout() != readout {
        return Err(Error::Numerical(format!(
            "exported graph reads back as {}, expected {}",
            back.readout().as_str(),
            readout.as_str()
        )));
    }
    let states = probe_states(CHECK_STATES, 0);
    let native = PolicyFile::from_checkpoint(policy.clone(), ckpt)?;
    let check = agreement(readout, &native.outputs(&states)?, &back.outputs(&states)?);
    // Written so that a NaN difference is refused too.
    if check.max_abs_diff.partial_cmp(&CHECK_TOLERANCE) != Some(std::cmp::Ordering::Less) {
        return Err(Error::Numerical(format!(
            "{}: the exported graph's outputs differ from the checkpoint's by {:e} (> {CHECK_TOLERANCE:e}); nothing written",
            ckpt.display(),
            check.max_abs_diff
        )));
    }
    Ok(Exported { bytes, readout, check })
}

/// The ONNX model for `policy` read with `readout`.
pub fn model(policy: &Policy, readout: Readout) -> pb::ModelProto {
    let net = &policy.actor;
    let mut initializer = Vec::new();
    let mut nodes = Vec::new();
    let mut x = "obs".to_string();
    let output = if readout.width() == 2 { "logits" } else { "mean" };
    for l in 0..net.n_layers() {
        let (o, i) = net.layer_shape(l);
        let (w, b) = (format!("actor.{l}.weight"), format!("actor.{l}.bias"));
        initializer.push(float_tensor(&w, &[o, i], &net.weight_out_in(l)));
        initializer.push(float_tensor(&b, &[o], net.bias(l)));
        let last = l + 1 == net.n_layers();
        let y = if last { output.to_string() } else { format!("actor.{l}.linear") };
        let mut gemm = node("Gemm", &format!("actor.{l}.gemm"), &[&x, &w, &b], &y);
        gemm.attribute.push(int_attribute("transB", 1));
        nodes.push(gemm);
        x = y;
        if !last {
            let a = format!("actor.{l}.tanh");
            nodes.push(node("Tanh", &a, &[&x], &a));
            x = a;
        }
    }
    let graph = pb::GraphProto {
        node: nodes,
        name: "polebench_actor".into(),
        initializer,
        input: vec![batch_value("obs", 4)],
        output: vec![batch_value(output, readout.width())],
        ..Default::default()
    };
    let mut m = model_of(graph, metadata(policy, readout));
    m.doc_string =
        format!("polebench PPO actor (seed {}), greedy policy; {}", policy.seed, readout.describe());
    m
}

/// A model around `graph`: IR 8, opset 17, producer polebench, `metadata` as properties.
pub fn model_of(graph: pb::GraphProto, metadata: Vec<(String, String)>) -> pb::ModelProto {
    pb::ModelProto {
        ir_version: IR_VERSION,
        opset_import: vec![pb::OperatorSetIdProto { domain: String::new(), version: OPSET }],
        producer_name: "polebench".into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        graph: Some(graph),
        metadata_props: metadata
            .into_iter()
            .map(|(key, value)| pb::StringStringEntryProto { key, value })
            .collect(),
        ..Default::default()
    }
}

fn metadata(policy: &Policy, readout: Readout) -> Vec<(String, String)> {
    let config = serde_json::to_string(&policy.config).expect("a config serialises");
    let mut props = vec![(OUTPUT_KEY, readout.as_str().to_string())];
    if let Readout::Action(squash) = readout {
        props.push((SQUASH_KEY, if squash == Squash::Tanh { "tanh" } else { "clip" }.into()));
    }
    props.extend([
        ("polebench.seed", policy.seed.to_string()),
        ("polebench.crate_version", env!("CARGO_PKG_VERSION").to_string()),
        ("polebench.action_spec", policy.head.spec()),
        (
            "polebench.obs_spec",
            "float32 [batch, 4] = [x, x_dot, theta, theta_dot], the state cast to f32".into(),
        ),
        ("polebench.config", config),
    ]);
    props.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

/// A float32 initializer of shape `dims`, little-endian in `raw_data` as PyTorch writes them.
pub fn float_tensor(name: &str, dims: &[usize], values: &[f32]) -> pb::TensorProto {
    pb::TensorProto {
        dims: dims.iter().map(|&d| d as i64).collect(),
        data_type: DataType::Float as i32,
        name: name.into(),
        raw_data: values.iter().flat_map(|v| v.to_le_bytes()).collect(),
        ..Default::default()
    }
}

/// A default-domain node `op_type` named `name`.
pub fn node(op_type: &str, name: &str, inputs: &[&str], output: &str) -> pb::NodeProto {
    pb::NodeProto {
        input: inputs.iter().map(|s| s.to_string()).collect(),
        output: vec![output.into()],
        name: name.into(),
        op_type: op_type.into(),
        ..Default::default()
    }
}

/// An integer attribute.
pub fn int_attribute(name: &str, i: i64) -> pb::AttributeProto {
    pb::AttributeProto { name: name.into(), r#type: AttributeType::Int as i32, i, ..Default::default() }
}

/// A float32 `[batch, width]` value with a symbolic batch named `batch`.
pub fn batch_value(name: &str, width: usize) -> pb::ValueInfoProto {
    let dim = |v: Dim| Dimension { value: Some(v), ..Default::default() };
    let shape = pb::TensorShapeProto {
        dim: vec![dim(Dim::DimParam("batch".into())), dim(Dim::DimValue(width as i64))],
    };
    pb::ValueInfoProto {
        name: name.into(),
        r#type: Some(pb::TypeProto {
            value: Some(pb::type_proto::Value::TensorType(pb::type_proto::Tensor {
                elem_type: DataType::Float as i32,
                shape: Some(shape),
            })),
            ..Default::default()
        }),
        ..Default::default()
    }
}
