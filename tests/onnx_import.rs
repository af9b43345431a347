//! ONNX import against an independent runtime and against bad files.
//!
//! The fixtures `tests/fixtures/onnx_torch_*.onnx` were exported by PyTorch (`torch.onnx`) and
//! run by onnxruntime on 1 000 states (`zoo/make_fixtures.py`); their `_expected.json` files hold
//! those states and onnxruntime's outputs. polebench's import (tract) must give the same actions
//! on every state and outputs within [`TOL`]. Every bad file is crafted here with tract-onnx's
//! own protobuf types and must be refused with one line naming the file.

#![cfg(feature = "onnx")]

use polebench::cartpole::State;
use polebench::control::{Action, Controller};
use polebench::policy::onnx::export::{batch_value, model_of};
use polebench::policy::onnx::OnnxPolicy;
use polebench::policy::{self, Readout, Squash};
use polebench::Error;
use prost::Message;
use std::path::{Path, PathBuf};
use tract_onnx::pb;

#[path = "common/onnx_craft.rs"]
mod onnx_craft;
use onnx_craft::mlp_graph;

/// Two f32 runtimes, different summation orders and tanh implementations: a few 1e-7 apart is
/// expected (onnxruntime itself is 1.7e-6 from a float64 evaluation on these files).
const TOL: f64 = 1e-5;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

fn expected(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(fixture(&format!("{name}_expected.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn rows(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect()
}

fn states_of(doc: &serde_json::Value) -> Vec<State> {
    rows(&doc["states"]).into_iter().map(|r| [r[0], r[1], r[2], r[3]]).collect()
}

/// Largest |polebench − onnxruntime| over all outputs.
fn max_diff(ours: &policy::Outputs, theirs: &[Vec<f64>]) -> f64 {
    let mut m: f64 = 0.0;
    for (i, want) in theirs.iter().enumerate() {
        for (a, b) in ours.row(i).iter().zip(want) {
            m = m.max((*a as f64 - b).abs());
        }
    }
    m
}

fn check_discrete_fixture(name: &str) -> (policy::PolicyFile, Vec<State>) {
    let doc = expected(name);
    let p = policy::load(&fixture(&format!("{name}.onnx"))).unwrap();
    assert_eq!(p.readout(), Readout::Logits, "{}", p.describe());
    let states = states_of(&doc);
    let out = p.outputs(&states).unwrap();
    let diff = max_diff(&out, &rows(&doc["logits"]));
    let want: Vec<u64> = doc["actions"].as_array().unwrap().iter().map(|a| a.as_u64().unwrap()).collect();
    let mut actions = Vec::new();
    p.act_batch(&states, &mut actions).unwrap();
    let mismatches = actions.iter().zip(&want).filter(|(a, w)| **a != Action::Discrete(**w as u8)).count();
    eprintln!("{name}: {} states, max |tract − onnxruntime| = {diff:.3e} (tolerance {TOL:e}), {mismatches} action mismatches", states.len());
    assert_eq!(mismatches, 0);
    assert!(diff <= TOL, "{name}: {diff}");
    (p, states)
}

#[test]
fn torch_policy_gives_onnxruntimes_logits_and_actions() {
    let (p, states) = check_discrete_fixture("onnx_torch_policy");
    assert!(p.describe().contains("declared by metadata polebench.output"), "{}", p.describe());
    // The single-state controller agrees with the batch.
    let mut batch = Vec::new();
    p.act_batch(&states, &mut batch).unwrap();
    for (s, a) in states.iter().zip(&batch).take(200) {
        assert_eq!(p.act(s), *a);
    }
    p.check().unwrap();
}

#[test]
fn vecnormalize_fixture_normalises_as_sb3_does() {
    let name = "onnx_torch_vecnormalize";
    let doc = expected(name);
    let onnx = OnnxPolicy::load(&fixture(&format!("{name}.onnx"))).unwrap();
    let norm = onnx.normalisation().expect("the file carries VecNormalize statistics");
    assert_eq!((norm.clip_obs, norm.epsilon), (10.0, 1e-8));
    // SB3's own VecNormalize.normalize_obs produced these (make_fixtures.py): bit for bit.
    let want: Vec<f32> = rows(&doc["normalised_states"]).concat().iter().map(|&v| v as f32).collect();
    let got = onnx.observations(&states_of(&doc));
    let differ = got.iter().zip(&want).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
    assert_eq!(differ, 0, "{differ} normalised components differ from SB3's");
    assert!(doc["clipped_components"].as_u64().unwrap() > 0, "the fixture exercises clip_obs");
    check_discrete_fixture(name);
}

#[test]
fn torch_continuous_action_is_clipped_to_ten_newtons() {
    let name = "onnx_torch_continuous";
    let doc = expected(name);
    let p = policy::load(&fixture(&format!("{name}.onnx"))).unwrap();
    assert_eq!(p.readout(), Readout::Action(Squash::Clip));
    let states = states_of(&doc);
    let out = p.outputs(&states).unwrap();
    let diff = max_diff(&out, &rows(&doc["action"]));
    let mut actions = Vec::new();
    p.act_batch(&states, &mut actions).unwrap();
    let forces = rows(&doc["force"]);
    let force_diff = actions
        .iter()
        .zip(&forces)
        .map(|(a, f)| match a {
            Action::Force(x) => (x - f[0]).abs(),
            Action::Discrete(_) => f64::INFINITY,
        })
        .fold(0.0, f64::max);
    eprintln!("{name}: max |tract − onnxruntime| = {diff:.3e}, max |Δ force| = {force_diff:.3e} N");
    assert!(diff <= TOL && force_diff <= 10.0 * TOL, "{diff} {force_diff}");
    assert!(doc["outside_unit_interval"].as_u64().unwrap() > 0, "the fixture exercises the clip");
}

/// A state's output must not depend on which other states share its batch (the basin will
/// batch all live episodes together): batches of 1 to 5 (the exact-size plans up to
/// `onnx::SMALL`, one state padded to two, and the first batch past them), 7 and 64 give the
/// bits of one call on all 1 000 states, for the PyTorch file and for a polebench export.
#[test]
fn outputs_do_not_depend_on_the_batch() {
    let torch = policy::load(&fixture("onnx_torch_policy.onnx")).unwrap();
    let states = states_of(&expected("onnx_torch_policy"));
    same_bits_in_every_batch(&torch, &states);
    let ours = polebench::ppo::Policy::init(&polebench::ppo::Config::default(), 3);
    let name = Path::new("(exported)");
    let bytes = polebench::policy::onnx::export::export(&ours, name).unwrap().bytes;
    let exported = policy::PolicyFile::from_onnx_bytes(&bytes, name).unwrap();
    same_bits_in_every_batch(&exported, &polebench::policy::probe_states(1000, 5));
}

fn same_bits_in_every_batch(p: &policy::PolicyFile, states: &[State]) {
    const _: () = assert!(polebench::policy::onnx::SMALL < 5);
    let whole = p.outputs(states).unwrap();
    for chunk in [1, 2, 3, 4, 5, 7, 64] {
        let mut pieces = Vec::new();
        for c in states.chunks(chunk) {
            pieces.extend(p.outputs(c).unwrap().values);
        }
        let differ = pieces.iter().zip(&whole.values).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
        assert_eq!(
            differ,
            0,
            "batch {chunk}: {differ} outputs differ in their bits from batch {}",
            states.len()
        );
    }
}

// ---- bad files ----

/// One directory per test thread: tests run in parallel, and `refused` checks that loading wrote
/// nothing into the directory, which a neighbour test writing its own models would break.
fn dir() -> PathBuf {
    let thread = std::thread::current();
    let name = thread.name().unwrap_or("main").replace(':', "_");
    let d = std::env::temp_dir().join(format!("polebench-onnx-import-{}/{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// obs [batch, width] → Gemm(W [out, width], transB) → `op` (if any) → output [batch, out].
fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir().join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn write_model(name: &str, graph: pb::GraphProto, meta: &[(&str, &str)]) -> PathBuf {
    let meta = meta.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    write(name, &model_of(graph, meta).encode_to_vec())
}

/// Loading `path` fails with a one-line `Corrupt` error naming the file and saying `needle`.
fn refused(path: &Path, needle: &str) {
    let before: Vec<_> = std::fs::read_dir(dir()).unwrap().map(|e| e.unwrap().path()).collect();
    let e = match policy::load(path) {
        Ok(p) => panic!("{} accepted: {}", path.display(), p.describe()),
        Err(e) => e,
    };
    let msg = e.to_string();
    assert!(matches!(e, Error::Corrupt { .. }), "{msg}");
    assert!(msg.contains(&path.display().to_string()), "names the file: {msg}");
    assert!(msg.contains(needle), "expected '{needle}' in: {msg}");
    assert!(!msg.contains('\n'), "one line: {msg}");
    eprintln!("refused: {msg}");
    let after: Vec<_> = std::fs::read_dir(dir()).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(before, after, "loading wrote nothing");
}

#[test]
fn a_file_that_is_not_onnx_is_refused() {
    refused(&write("text.onnx", b"this is not an ONNX file, just text\n"), "not an ONNX model");
    refused(&write("empty.onnx", b""), "not an ONNX model");
    let ckpt = std::fs::read(fixture("robust_run_seed2.safetensors")).unwrap();
    refused(&write("checkpoint.onnx", &ckpt), "not an ONNX model");
}

#[test]
fn the_wrong_input_width_is_refused() {
    refused(&write_model("width6.onnx", mlp_graph(6, 2, None), &[]), "expected [batch, 4]");
    // Declared [batch, 4] but the weights need 6 columns: tract's typing catches it.
    let mut g = mlp_graph(6, 2, None);
    g.input = vec![batch_value("obs", 4)];
    refused(&write_model("lying_width.onnx", g, &[]), "Gemm");
    let mut g = mlp_graph(4, 2, None);
    g.input.push(batch_value("extra", 4));
    refused(&write_model("two_inputs.onnx", g, &[]), "2 inputs");
    let mut g = mlp_graph(4, 2, None);
    if let Some(pb::type_proto::Value::TensorType(t)) =
        g.input[0].r#type.as_mut().and_then(|t| t.value.as_mut())
    {
        t.elem_type = pb::tensor_proto::DataType::Int64 as i32;
    }
    refused(&write_model("int_input.onnx", g, &[]), "element type Int64");
}

#[test]
fn an_unsupported_operator_is_refused() {
    refused(
        &write_model("frobnicate.onnx", mlp_graph(4, 2, Some("Frobnicate")), &[]),
        "unsupported operator 'Frobnicate'",
    );
    let mut g = mlp_graph(4, 2, Some("FusedTanh"));
    g.node[1].domain = "com.microsoft".into();
    refused(&write_model("custom_domain.onnx", g, &[]), "of domain 'com.microsoft'");
}

#[test]
fn an_output_that_is_not_two_scores_or_one_action_is_refused() {
    refused(&write_model("width3.onnx", mlp_graph(4, 3, None), &[]), "expected [batch, 2]");
    refused(
        &write_model("declared_q.onnx", mlp_graph(4, 1, None), &[("polebench.output", "q_values")]),
        "needs an output [batch, 2]",
    );
    let mut g = mlp_graph(4, 2, None);
    g.output.push(batch_value("h", 2));
    refused(&write_model("two_outputs.onnx", g, &[]), "2 outputs");
}

/// A huge metadata value prints in a few characters, in a description and in a refusal alike.
#[test]
fn huge_metadata_values_print_short() {
    let norm = |clip: &'static str, var: &'static str| {
        [("obs_mean", "[0, 0, 0, 0]"), ("obs_var", var), ("clip_obs", clip), ("epsilon", "1e-8")]
    };
    let p =
        policy::load(&write_model("clip_huge.onnx", mlp_graph(4, 2, None), &norm("1e300", "[1, 1, 1, 1]")))
            .unwrap();
    assert!(
        p.describe().contains("clip_obs 1.000e300,") && !p.describe().contains("0000000000"),
        "{}",
        p.describe()
    );
    let huge_negative = norm("-1e300", "[1, 1, 1, 1]");
    refused(
        &write_model("clip_negative.onnx", mlp_graph(4, 2, None), &huge_negative),
        "clip_obs = -1.000e300,",
    );
    let var = norm("10.0", "[1, -1e300, 1, 1]");
    refused(&write_model("var_negative.onnx", mlp_graph(4, 2, None), &var), "obs_var has -1.000e300,");
}

#[test]
fn malformed_or_non_finite_metadata_is_refused() {
    let norm = [
        ("obs_mean", "[0, 0, 0, 0]"),
        ("obs_var", "[1, 1, 1, 1]"),
        ("clip_obs", "10.0"),
        ("epsilon", "1e-8"),
    ];
    for (key, value, needle) in [
        ("obs_mean", "[0, 0, 0]", "obs_mean = '[0, 0, 0]', expected a JSON array of 4 finite numbers"),
        ("obs_var", "[1, NaN, 1, 1]", "obs_var"),
        ("clip_obs", "Infinity", "clip_obs = 'Infinity', expected a finite JSON number"),
        ("epsilon", "1e999", "epsilon"),
    ] {
        let meta: Vec<(&str, &str)> =
            norm.iter().map(|&(k, v)| if k == key { (k, value) } else { (k, v) }).collect();
        refused(&write_model(&format!("bad_{key}.onnx"), mlp_graph(4, 2, None), &meta), needle);
    }
    refused(&write_model("half_norm.onnx", mlp_graph(4, 2, None), &norm[..2]), "clip_obs is missing");
    refused(
        &write_model("probs.onnx", mlp_graph(4, 2, None), &[("polebench.output", "probabilities")]),
        "expected logits, q_values, action or tanh_mean",
    );
}

#[test]
fn weights_in_external_files_are_refused() {
    let mut g = mlp_graph(4, 2, None);
    g.initializer[0].data_location = Some(pb::tensor_proto::DataLocation::External as i32);
    g.initializer[0].raw_data.clear();
    g.initializer[0].external_data =
        vec![pb::StringStringEntryProto { key: "location".into(), value: "../../etc/passwd".into() }];
    refused(&write_model("external.onnx", g, &[]), "external file");
}

#[test]
fn a_nan_output_names_the_state_and_the_controller_reports_it() {
    // sqrt of a linear function: NaN wherever it is negative.
    let path = write_model("sqrt.onnx", mlp_graph(4, 2, Some("Sqrt")), &[]);
    let p = policy::load(&path).unwrap();
    let fine: State = [0.0; 4];
    p.outputs(&[fine]).unwrap();
    let bad: State = [-2.0, -2.0, -0.2, -3.0];
    let e = p.outputs(&[fine, bad]).unwrap_err().to_string();
    assert!(
        e.contains(&path.display().to_string()) && e.contains("NaN on state [-2.0, -2.0, -0.2, -3.0]"),
        "{e}"
    );
    assert!(e.contains("expected finite logits"), "{e}");
    // One state at a time: the controller acts the fallback, and check() reports the fault.
    p.check().unwrap();
    assert_eq!(p.act(&bad), Action::Discrete(0));
    let e = p.check().unwrap_err().to_string();
    assert!(e.contains("NaN on state"), "{e}");
}

#[test]
fn without_metadata_the_output_width_decides() {
    let two = policy::load(&write_model("plain2.onnx", mlp_graph(4, 2, Some("Tanh")), &[])).unwrap();
    assert_eq!(two.readout(), Readout::Logits);
    assert!(two.describe().contains("from the output shape"), "{}", two.describe());
    let one = policy::load(&write_model("plain1.onnx", mlp_graph(4, 1, None), &[])).unwrap();
    assert_eq!(one.readout(), Readout::Action(Squash::Clip));
    // obs·w + 0.1 with w = sin(0.7 i): a large state saturates the clip at ±10 N.
    let mut actions = Vec::new();
    one.act_batch(&[[0.0; 4], [2.0, 3.0, 0.2, 3.0], [-2.0, -3.0, -0.2, -3.0]], &mut actions).unwrap();
    let w: Vec<f64> = (0..4).map(|i| (i as f32 * 0.7).sin() as f64).collect();
    assert_eq!(actions[0], Action::Force(10.0 * 0.1f32 as f64));
    let u = 2.0 * w[0] + 3.0 * w[1] + 0.2 * w[2] + 3.0 * w[3] + 0.1;
    assert_eq!(actions[1], Action::Force(10.0 * u.signum()), "u = {u}");
    let tanh = write_model("tanh1.onnx", mlp_graph(4, 1, None), &[("polebench.output", "tanh_mean")]);
    let t = policy::load(&tanh).unwrap();
    assert_eq!(t.readout(), Readout::Action(Squash::Tanh));
    let out = t.outputs(&[[0.0; 4]]).unwrap();
    t.act_batch(&[[0.0; 4]], &mut actions).unwrap();
    assert_eq!(actions[0], Action::Force(10.0 * (out.row(0)[0] as f64).tanh()));
}

/// A batch larger than one runtime call takes ([`polebench::policy::onnx::MAX_BATCH`] states)
/// runs in pieces, with the same bits as calls of a few states.
#[test]
fn a_batch_above_the_call_limit_gives_the_same_bits() {
    let torch = policy::load(&fixture("onnx_torch_policy.onnx")).unwrap();
    let states = polebench::policy::probe_states(2 * polebench::policy::onnx::MAX_BATCH + 3, 9);
    let whole = torch.outputs(&states).unwrap();
    let pieces: Vec<f32> = states.chunks(64).flat_map(|c| torch.outputs(c).unwrap().values).collect();
    assert!(whole.values.iter().zip(&pieces).all(|(a, b)| a.to_bits() == b.to_bits()));
    assert_eq!(whole.values.len(), pieces.len());
}

/// A tensor that grows with the batch beyond the element limit is refused from its typed size
/// before anything runs: here `[batch, 2]` broadcast against a constant `[1, 1, 2¹⁶]`, which
/// holds 2²⁹ elements at the largest call.
#[test]
fn a_tensor_beyond_the_element_limit_is_refused_from_its_size() {
    use polebench::policy::onnx::export::{float_tensor, node};
    let mut g = mlp_graph(4, 2, Some("Tanh"));
    g.output[0].name = "y".into();
    let mut mean = node("ReduceMean", "mean", &["wide"], "y");
    mean.attribute.push(pb::AttributeProto {
        name: "axes".into(),
        r#type: pb::attribute_proto::AttributeType::Ints as i32,
        ints: vec![2],
        ..Default::default()
    });
    mean.attribute.push(polebench::policy::onnx::export::int_attribute("keepdims", 0));
    g.node[1].output[0] = "t".into();
    g.node.extend([
        node("Unsqueeze", "u", &["t", "ax"], "u"),
        node("Mul", "broadcast", &["u", "c"], "wide"),
        mean,
    ]);
    g.initializer.push(pb::TensorProto {
        dims: vec![1],
        data_type: pb::tensor_proto::DataType::Int64 as i32,
        name: "ax".into(),
        int64_data: vec![2],
        ..Default::default()
    });
    g.initializer.push(float_tensor("c", &[1, 1, 1 << 16], &vec![0.5; 1 << 16]));
    refused(&write_model("wide.onnx", g, &[]), "node 'broadcast'");
}
