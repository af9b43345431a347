//! Crafted ONNX graphs and zoo manifests that must be refused at load, through `act`,
//! `compare --policy`, `compare --zoo` and `leaderboard --zoo`: non-finite parameters or
//! constants, tensors too large to run, graphs that mix the rows of a batch, and manifests whose
//! entries collide or contradict their files.

use super::{probe, write, Probe};
use polebench::policy::onnx::export::{batch_value, float_tensor, int_attribute, model_of, node};
use prost::Message;
use std::path::Path;
use tract_onnx::pb;
use tract_onnx::pb::attribute_proto::AttributeType;
use tract_onnx::pb::tensor_proto::DataType;

/// States for `act` (two ordinary ones).
const STATES: &[u8] = b"[[0.01, 0.0, 0.02, 0.0], [-0.03, 0.1, 0.0, -0.2]]";

fn int64_tensor(name: &str, dims: &[usize], values: &[i64]) -> pb::TensorProto {
    pb::TensorProto {
        dims: dims.iter().map(|&d| d as i64).collect(),
        data_type: DataType::Int64 as i32,
        name: name.into(),
        int64_data: values.to_vec(),
        ..Default::default()
    }
}

fn tensor_attribute(name: &str, t: pb::TensorProto) -> pb::AttributeProto {
    pb::AttributeProto {
        name: name.into(),
        r#type: AttributeType::Tensor as i32,
        t: Some(t),
        ..Default::default()
    }
}

fn ints_attribute(name: &str, ints: &[i64]) -> pb::AttributeProto {
    pb::AttributeProto {
        name: name.into(),
        r#type: AttributeType::Ints as i32,
        ints: ints.to_vec(),
        ..Default::default()
    }
}

/// A 4-8-2 Tanh MLP `obs → Gemm → Tanh → Gemm → h` with ordinary weights; `h` is the output
/// unless a test appends nodes after it (then it names its own output `y`).
fn mlp(first_weight: f32, first_bias: f32) -> pb::GraphProto {
    let mut w0: Vec<f32> = (0..32).map(|i| (i as f32 * 0.37).sin()).collect();
    w0[5] = first_weight;
    let mut b0 = vec![0.05; 8];
    b0[3] = first_bias;
    let w1: Vec<f32> = (0..16).map(|i| (i as f32 * 0.91).cos()).collect();
    let mut g0 = node("Gemm", "gemm0", &["obs", "w0", "b0"], "z0");
    g0.attribute.push(int_attribute("transB", 1));
    let mut g1 = node("Gemm", "gemm1", &["a0", "w1", "b1"], "h");
    g1.attribute.push(int_attribute("transB", 1));
    pb::GraphProto {
        node: vec![g0, node("Tanh", "tanh0", &["z0"], "a0"), g1],
        name: "g".into(),
        initializer: vec![
            float_tensor("w0", &[8, 4], &w0),
            float_tensor("b0", &[8], &b0),
            float_tensor("w1", &[2, 8], &w1),
            float_tensor("b1", &[2], &[0.1, -0.1]),
        ],
        input: vec![batch_value("obs", 4)],
        output: vec![batch_value("h", 2)],
        ..Default::default()
    }
}

/// `g` with `nodes` appended after `h`, the last one writing the output `y`.
fn then(mut g: pb::GraphProto, nodes: Vec<pb::NodeProto>) -> pb::GraphProto {
    g.node.extend(nodes);
    g.output = vec![batch_value("y", 2)];
    g
}

fn bytes(g: pb::GraphProto) -> Vec<u8> {
    model_of(g, vec![]).encode_to_vec()
}

/// The example: a NaN weight in the first layer, hidden by the tanh after it.
fn nan_weight() -> Vec<u8> {
    bytes(mlp(f32::NAN, 0.05))
}

/// +inf in the first layer's bias.
fn inf_bias() -> Vec<u8> {
    bytes(mlp(0.3, f32::INFINITY))
}

/// A Constant node holding a NaN, added to the first layer before its tanh.
fn nan_constant() -> Vec<u8> {
    let mut g = mlp(0.3, 0.05);
    let mut c = node("Constant", "c", &[], "c");
    c.attribute.push(tensor_attribute(
        "value",
        float_tensor("cv", &[8], &[0.0, 0.0, f32::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]),
    ));
    g.node[1] = node("Add", "add", &["z0", "c"], "z1");
    g.node.insert(1, c);
    g.node.insert(3, node("Tanh", "tanh0", &["z1"], "a0"));
    bytes(g)
}

/// A Constant node's `value_float` attribute holding −inf, multiplied into the first layer.
fn inf_value_float() -> Vec<u8> {
    let mut g = mlp(0.3, 0.05);
    let mut c = node("Constant", "k", &[], "k");
    c.attribute.push(pb::AttributeProto {
        name: "value_float".into(),
        r#type: AttributeType::Float as i32,
        f: f32::NEG_INFINITY,
        ..Default::default()
    });
    g.node[1] = node("Mul", "mul", &["z0", "k"], "z1");
    g.node.insert(1, c);
    g.node.insert(3, node("Tanh", "tanh0", &["z1"], "a0"));
    bytes(g)
}

/// A float64 initializer holding NaN, cast to float32 and added to the output.
fn nan_double() -> Vec<u8> {
    let d = pb::TensorProto {
        dims: vec![2],
        data_type: DataType::Double as i32,
        name: "d".into(),
        double_data: vec![0.0, f64::NAN],
        ..Default::default()
    };
    let mut cast = node("Cast", "cast", &["d"], "df");
    cast.attribute.push(int_attribute("to", DataType::Float as i64));
    let mut g = then(
        mlp(0.3, 0.05),
        vec![cast, node("Add", "add", &["h", "df"], "t"), node("Tanh", "tanh", &["t"], "y")],
    );
    g.initializer.push(d);
    bytes(g)
}

/// `h` broadcast to `[2·10⁹, batch, 2]` (4·10⁹·batch elements), then averaged back over the
/// first axis: the Expand.
fn huge_expand() -> Vec<u8> {
    let mut mean = node("ReduceMean", "mean", &["e"], "y");
    mean.attribute.extend([ints_attribute("axes", &[0]), int_attribute("keepdims", 0)]);
    let mut g = then(
        mlp(0.3, 0.05),
        vec![node("Unsqueeze", "u", &["h", "ax"], "u"), node("Expand", "expand", &["u", "shape"], "e"), mean],
    );
    g.initializer.push(int64_tensor("ax", &[1], &[0]));
    g.initializer.push(int64_tensor("shape", &[3], &[2_000_000_000, 1, 2]));
    bytes(g)
}

/// `h` tiled to `[batch, 2·10⁹]`, then its first two columns.
fn huge_tile() -> Vec<u8> {
    let mut g = then(
        mlp(0.3, 0.05),
        vec![
            node("Tile", "tile", &["h", "reps"], "t"),
            node("Slice", "slice", &["t", "starts", "ends", "axes"], "y"),
        ],
    );
    g.initializer.extend([
        int64_tensor("reps", &[2], &[1, 1_000_000_000]),
        int64_tensor("starts", &[1], &[0]),
        int64_tensor("ends", &[1], &[2]),
        int64_tensor("axes", &[1], &[1]),
    ]);
    bytes(g)
}

/// A ConstantOfShape of 4·10⁹ zeros, summed and added to `h`.
fn huge_constant_of_shape() -> Vec<u8> {
    let mut g = then(
        mlp(0.3, 0.05),
        vec![
            node("ConstantOfShape", "zeros", &["n"], "z"),
            node("ReduceSum", "sum", &["z"], "s"),
            node("Add", "add", &["h", "s"], "y"),
        ],
    );
    g.initializer.push(int64_tensor("n", &[1], &[4_000_000_000]));
    bytes(g)
}

/// Two constant vectors `[2¹⁷, 1]` and `[1, 2¹⁷]` summed: tract would evaluate the sum of two
/// constants, 2³⁴ elements, while it types the graph.
fn huge_constant_sum() -> Vec<u8> {
    let n = 1usize << 17;
    let mut g = then(
        mlp(0.3, 0.05),
        vec![
            node("Add", "outer", &["p", "q"], "o"),
            node("ReduceSum", "sum", &["o"], "s"),
            node("Add", "add", &["h", "s"], "y"),
        ],
    );
    g.initializer.push(float_tensor("p", &[n, 1], &vec![0.0; n]));
    g.initializer.push(float_tensor("q", &[1, n], &vec![0.0; n]));
    bytes(g)
}

/// The example: each row minus the batch's mean (ReduceMean over axis 0).
fn batch_mean() -> Vec<u8> {
    let mut mean = node("ReduceMean", "mean", &["h"], "m");
    mean.attribute.push(ints_attribute("axes", &[0]));
    bytes(then(mlp(0.3, 0.05), vec![mean, node("Sub", "sub", &["h", "m"], "y")]))
}

/// A softmax over the batch axis.
fn batch_softmax() -> Vec<u8> {
    let mut s = node("Softmax", "softmax", &["h"], "y");
    s.attribute.push(int_attribute("axis", 0));
    bytes(then(mlp(0.3, 0.05), vec![s]))
}

/// `(h hᵀ) h`: every row a mixture of all of them, through a transpose and two MatMuls.
fn batch_gram() -> Vec<u8> {
    bytes(then(
        mlp(0.3, 0.05),
        vec![
            node("Transpose", "t", &["h"], "ht"),
            node("MatMul", "gram", &["h", "ht"], "g"),
            node("MatMul", "mix", &["g", "h"], "y"),
        ],
    ))
}

/// Each row plus the batch's first row.
fn batch_first_row() -> Vec<u8> {
    let mut g = then(
        mlp(0.3, 0.05),
        vec![
            node("Slice", "first", &["h", "starts", "ends", "axes"], "f"),
            node("Add", "add", &["h", "f"], "y"),
        ],
    );
    g.initializer.extend([
        int64_tensor("starts", &[1], &[0]),
        int64_tensor("ends", &[1], &[1]),
        int64_tensor("axes", &[1], &[0]),
    ]);
    bytes(g)
}

/// A force model (`[batch, 1]`) for the zoo's `output` check.
fn force() -> Vec<u8> {
    let mut g = mlp(0.3, 0.05);
    g.initializer[2] = float_tensor("w1", &[1, 8], &[0.1; 8]);
    g.initializer[3] = float_tensor("b1", &[1], &[0.0]);
    g.output = vec![batch_value("h", 1)];
    bytes(g)
}

/// A manifest entry for `file` (its bytes `b`) named `name`, of `family` (`library algorithm`)
/// and `seed`, with `output`.
fn entry(name: &str, file: &str, b: &[u8], library: &str, seed: u64, output: &str) -> serde_json::Value {
    serde_json::json!({
        "name": name, "file": file, "sha256": polebench::io::sha256_hex(b), "bytes": b.len(),
        "algorithm": "ppo", "library": library, "output": output, "seed": seed,
        "greedy_mean_return": 500.0, "greedy_returns": [500.0], "fixed_start_returns": [500.0],
    })
}

/// A zoo at `d/z` of `files` (written under `policies/`) and the manifest's `entries`.
fn zoo(d: &Path, files: &[(&str, &[u8])], entries: Vec<serde_json::Value>) {
    for (f, b) in files {
        write(d, &format!("z/policies/{f}"), b);
    }
    let m = serde_json::json!({
        "format": "polebench-zoo/1",
        "fixed_starts": { "protocol": "crafted", "states": [[0.0, 0.0, 0.01, 0.0]] },
        "policies": entries,
    });
    write(d, "z/manifest.json", serde_json::to_string_pretty(&m).unwrap().as_bytes());
}

/// A zoo of one crafted file named `a`.
fn zoo_of(d: &Path, b: &[u8]) {
    zoo(d, &[("a.onnx", b)], vec![entry("a", "policies/a.onnx", b, "x", 0, "logits")]);
}

/// The zoo's own first policy (a real, valid graph).
fn good() -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("zoo/policies/sb3_ppo_seed0.onnx")).unwrap()
}

/// The same graph with different bytes (a metadata property added).
fn good_renamed() -> Vec<u8> {
    let mut m = pb::ModelProto::decode(good().as_slice()).unwrap();
    m.metadata_props.push(pb::StringStringEntryProto { key: "note".into(), value: "copy".into() });
    m.encode_to_vec()
}

/// `polebench act`, `compare --policy`, `compare --zoo` and `leaderboard --zoo` on the graph
/// `make` writes, each refused with `needle` in its one line.
fn everywhere(out: &mut Vec<Probe>, make: fn(&Path), needle: &'static str) {
    out.push(probe("act --policy {d}/p.onnx --states {d}/s.json", 1, needle, make));
    out.push(probe("compare --runs {d}/r --roa-points 5 --policy {d}/p.onnx", 1, needle, make));
    out.push(probe("compare --runs {d}/r --roa-points 5 --zoo {d}/z", 1, needle, make));
    out.push(probe("leaderboard --runs {d}/r --zoo {d}/z", 1, needle, make));
}

/// Write `b` as `d/p.onnx` and as the only policy of the zoo `d/z`, with `STATES` for `act`.
fn planted(d: &Path, b: &[u8]) {
    write(d, "p.onnx", b);
    write(d, "s.json", STATES);
    zoo_of(d, b);
}

pub fn probes() -> Vec<Probe> {
    let mut all = Vec::new();
    // ---- non-finite parameters and constants, whatever op follows them
    everywhere(&mut all, |d| planted(d, &nan_weight()), "initializer 'w0' holds NaN");
    everywhere(&mut all, |d| planted(d, &inf_bias()), "initializer 'b0' holds inf");
    everywhere(&mut all, |d| planted(d, &nan_constant()), "Constant node 'c' holds NaN");
    all.push(probe("act --policy {d}/p.onnx --states {d}/s.json", 1, "node 'k'", |d| {
        planted(d, &inf_value_float())
    }));
    all.push(probe("act --policy {d}/p.onnx --states {d}/s.json", 1, "initializer 'd' holds NaN", |d| {
        planted(d, &nan_double())
    }));
    // ---- tensors too large to run: refused from their sizes, no runtime panic
    everywhere(&mut all, |d| planted(d, &huge_expand()), "elements");
    all.push(probe("act --policy {d}/p.onnx --states {d}/s.json", 1, "elements", |d| {
        planted(d, &huge_tile())
    }));
    all.push(probe("compare --runs {d}/r --roa-points 5 --policy {d}/p.onnx", 1, "elements", |d| {
        planted(d, &huge_tile())
    }));
    all.push(probe("act --policy {d}/p.onnx --states {d}/s.json", 1, "elements", |d| {
        planted(d, &huge_constant_of_shape())
    }));
    all.push(probe(
        "act --policy {d}/p.onnx --states {d}/s.json",
        1,
        "node 'outer' combines constants",
        |d| planted(d, &huge_constant_sum()),
    ));
    // ---- graphs that mix the rows of a batch
    everywhere(&mut all, |d| planted(d, &batch_mean()), "mixes the states of a batch");
    all.push(probe("act --policy {d}/p.onnx --states {d}/s.json", 1, "mixes the states", |d| {
        planted(d, &batch_softmax())
    }));
    all.push(probe("compare --runs {d}/r --roa-points 5 --policy {d}/p.onnx", 1, "mixes the states", |d| {
        planted(d, &batch_gram())
    }));
    all.push(probe("leaderboard --runs {d}/r --zoo {d}/z", 1, "mixes the states", |d| {
        planted(d, &batch_first_row())
    }));
    all.extend(manifest_probes());
    all
}

/// Zoo manifests whose entries collide or contradict their files, through both commands.
fn manifest_probes() -> Vec<Probe> {
    let mut all = Vec::new();
    let both = |all: &mut Vec<Probe>, make: fn(&Path), needle: &'static str| {
        all.push(probe("compare --runs {d}/r --roa-points 5 --zoo {d}/z", 1, needle, make));
        all.push(probe("leaderboard --runs {d}/r --zoo {d}/z", 1, needle, make));
    };
    both(
        &mut all,
        |d| {
            let (a, b) = (good(), good_renamed());
            zoo(
                d,
                &[("a.onnx", &a), ("b.onnx", &b)],
                vec![
                    entry("a", "policies/a.onnx", &a, "sb3", 0, "logits"),
                    entry("a ", "policies/b.onnx", &b, "sb3", 1, "logits"),
                ],
            )
        },
        "leading or trailing whitespace",
    );
    both(
        &mut all,
        |d| {
            let a = good();
            zoo(d, &[("a.onnx", &a)], vec![entry("", "policies/a.onnx", &a, "sb3", 0, "logits")])
        },
        "empty name",
    );
    both(
        &mut all,
        |d| {
            let (a, b) = (good(), good_renamed());
            zoo(
                d,
                &[("a.onnx", &a), ("b.onnx", &b)],
                vec![
                    entry("a", "policies/a.onnx", &a, " sb3", 0, "logits"),
                    entry("b", "policies/b.onnx", &b, "sb3", 1, "logits"),
                ],
            )
        },
        "leading or trailing whitespace",
    );
    both(
        &mut all,
        |d| {
            let a = good();
            zoo(
                d,
                &[("a.onnx", &a)],
                vec![
                    entry("a", "policies/a.onnx", &a, "sb3", 0, "logits"),
                    entry("b", "policies/a.onnx", &a, "sb3", 1, "logits"),
                ],
            )
        },
        "'a' and 'b' both list policies/a.onnx",
    );
    both(
        &mut all,
        |d| {
            let a = good();
            zoo(
                d,
                &[("a.onnx", &a), ("b.onnx", &a)],
                vec![
                    entry("a", "policies/a.onnx", &a, "sb3", 0, "logits"),
                    entry("b", "policies/b.onnx", &a, "sb3", 1, "logits"),
                ],
            )
        },
        "the same bytes",
    );
    both(
        &mut all,
        |d| {
            let (a, b) = (good(), good_renamed());
            zoo(
                d,
                &[("a.onnx", &a), ("b.onnx", &b)],
                vec![
                    entry("a", "policies/a.onnx", &a, "sb3", 0, "logits"),
                    entry("b", "policies/b.onnx", &b, "sb3", 0, "logits"),
                ],
            )
        },
        "seed 0 twice",
    );
    both(
        &mut all,
        |d| {
            let (a, f) = (good(), force());
            zoo(
                d,
                &[("a.onnx", &a), ("f.onnx", &f)],
                vec![
                    entry("a", "policies/a.onnx", &a, "sb3", 0, "logits"),
                    entry("f", "policies/f.onnx", &f, "sb3", 1, "logits"),
                ],
            )
        },
        "manifest says output logits",
    );
    both(
        &mut all,
        |d| {
            let a = good();
            zoo(d, &[("a.onnx", &a)], vec![entry("a", "policies/a.onnx", &a, "sb3", 0, "action")])
        },
        "manifest says output action",
    );
    all
}
