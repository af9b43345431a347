//! ONNX graphs that are plain MLPs — `Gemm` (or `MatMul` then `Add`) layers with `Tanh` or
//! `Relu` between them and two outputs — read into a [`Mlp`], so that their greedy actions can
//! go through the argmax screen ([`crate::nn::screen::Argmax2::against_any_f32`]) with tract as
//! the reference: every action the screen decides is tract's argmax.
//!
//! Why tract's arithmetic is covered (read in tract 0.23.10's source): an f32 `Gemm` becomes an
//! einsum whose only acceptable accumulator is f32 (`EinSum::acceptable_accumulators`), run by
//! f32 FMA matrix kernels (`avx512_mmm_f32_*` here) — one order of sums or another, which
//! Higham's bound does not care about. The one lossy f32 kernel, AMX bf16, is opt-in through
//! `TRACT_AMX_BF16`; with it on, no screen is built. Its `Tanh` on f32 is the element-wise
//! routine the host resolves (`avx512_tanh_f32` on AVX-512 machines: a rational approximation
//! clamped to ±7.5), whose error [`TRACT_TANH_ERROR`] bounds; on a host resolving another
//! kernel no tanh network is screened. ReLU is `max(x, 0)`, exact.

use crate::nn::screen::{Activation, Argmax2};
use crate::nn::{Mlp, Real};
use std::collections::HashMap;
use tract_onnx::pb;
use tract_onnx::pb::tensor_proto::DataType;
use tract_onnx::prelude::tract_linalg;

/// An upper bound on `|tract_tanh(x) − tanh(x)|` over every f32 `x`, for the kernel named
/// [`TRACT_TANH_KERNEL`]. Measured over all 2^32 f32 inputs through a one-node tract graph
/// against f64 `tanh` by the ignored test `tract_tanh_error_over_every_f32` (its doc says how to
/// run it): largest ≤ 5.960e−7, beyond the kernel's clamp at ±7.5 (`1 − tanh(7.5)` is 6.1e−7).
/// `tract_tanh_stays_within_its_bound` checks a dense sample on every test run.
pub const TRACT_TANH_ERROR: f64 = 1e-6;

/// The tract f32 tanh kernel [`TRACT_TANH_ERROR`] was measured for.
pub const TRACT_TANH_KERNEL: &str = "avx512_tanh_f32";

/// The kernel this host's tract runs for f32 tanh.
pub fn tract_tanh_kernel() -> Option<&'static str> {
    use tract_linalg::routines::{best_for, Func};
    best_for(Func::Tanh, tract_onnx::prelude::DatumType::F32, &tract_linalg::isa::native()).map(|r| r.name())
}

/// The screen for `model` read with a two-output argmax readout, or `None`: not a plain MLP
/// ([`mlp_of`]), a ReLU network unless `relu_too`, a tanh network on a host whose tract tanh is
/// not the kernel measured, tract's lossy bf16 matrix kernel enabled, or no screen for the
/// network ([`Argmax2::against_any_f32`]).
///
/// Why ReLU networks are screened only on request (tests): the zoo's are DQN's 4-256-256-2, and
/// there the screen does not pay. Its fused 256 × 256 layer costs about what tract's does, and
/// its bound, scaling with the activations, decides 78 % of a profile's states, so tract still
/// runs nearly every step: `sb3_dqn_seed0`'s profile took about 1.7 times as long screened as
/// through tract alone, while `sb3_ppo_seed0`'s (tanh) took half as long screened (`polebench
/// bench import`; the dated figures are in `docs/performance.md`).
pub fn screen_of(model: &pb::ModelProto, relu_too: bool) -> Option<Argmax2> {
    let (net, activation) = mlp_of(model)?;
    if tract_linalg::knobs::TRACT_AMX_BF16.get() || (activation == Activation::Relu && !relu_too) {
        return None;
    }
    if activation == Activation::Tanh && tract_tanh_kernel() != Some(TRACT_TANH_KERNEL) {
        return None;
    }
    Argmax2::against_any_f32(&net, activation, TRACT_TANH_ERROR)
}

/// The network of a graph that is exactly `layer (act layer)*` from its one input to its one
/// output, each layer `Gemm(x, W, b)` (`transA` 0, `alpha` = `beta` = 1, `W` and `b`
/// initializers, `b` of shape `[out]` or `[1, out]` or absent) or `MatMul(x, W)` then
/// `Add(·, b)`, every `act` the same `Tanh` or `Relu`, two outputs. `None` for anything else.
pub fn mlp_of(model: &pb::ModelProto) -> Option<(Mlp<f32>, Activation)> {
    let graph = model.graph.as_ref()?;
    let init: HashMap<&str, &pb::TensorProto> =
        graph.initializer.iter().map(|t| (t.name.as_str(), t)).collect();
    let [output] = graph.output.as_slice() else { return None };
    let mut x = graph.input.iter().find(|i| !init.contains_key(i.name.as_str()))?.name.as_str();
    let (mut layers, mut activation, mut activations) = (Vec::new(), None, 0);
    let mut nodes = graph.node.iter().peekable();
    while let Some(node) = nodes.next() {
        if node.input.first().map(String::as_str) != Some(x) || node.output.len() != 1 {
            return None;
        }
        // Layers and activations alternate, starting and ending with a layer.
        let expect_layer = activations == layers.len();
        let act = match node.op_type.as_str() {
            "Tanh" => Activation::Tanh,
            "Relu" => Activation::Relu,
            _ if expect_layer => {
                let add = nodes.next_if(|n| n.op_type == "Add" && node.op_type == "MatMul");
                layers.push(layer_of(node, add, &init)?);
                x = add.unwrap_or(node).output[0].as_str();
                continue;
            }
            _ => return None,
        };
        if expect_layer || activation.is_some_and(|a| a != act) || node.input.len() != 1 {
            return None;
        }
        activation = Some(act);
        activations += 1;
        x = node.output[0].as_str();
    }
    let sizes: Vec<usize> = match layers.first() {
        Some((w, _, n_out)) => std::iter::once(w.len() / n_out).chain(layers.iter().map(|l| l.2)).collect(),
        None => return None,
    };
    if x != output.name || activations + 1 != layers.len() || layers.len() < 2 || sizes.last() != Some(&2) {
        return None;
    }
    let mut net = Mlp::zeros(&sizes);
    for (l, (w_out_in, bias, _)) in layers.iter().enumerate() {
        let (o, i) = net.layer_shape(l);
        if bias.len() != o || w_out_in.len() != o * i {
            return None;
        }
        net.set_weight_out_in(l, w_out_in);
        net.bias_mut(l).copy_from_slice(bias);
    }
    Some((net, activation?))
}

/// One layer's weights (`out × in`, row-major), bias and width, from a `Gemm` or a `MatMul`
/// and its `Add`; `None` for attributes or operands outside the plain form.
fn layer_of(
    node: &pb::NodeProto,
    add: Option<&pb::NodeProto>,
    init: &HashMap<&str, &pb::TensorProto>,
) -> Option<(Vec<f32>, Vec<f32>, usize)> {
    let attribute = |name: &str| node.attribute.iter().find(|a| a.name == name);
    let int = |name: &str, default: i64| attribute(name).map_or(default, |a| a.i);
    let float = |name: &str| attribute(name).map_or(1.0, |a| a.f);
    let (w_name, b_name, trans_b) = match (node.op_type.as_str(), add) {
        ("Gemm", None) => {
            let plain = int("transA", 0) == 0 && float("alpha") == 1.0 && float("beta") == 1.0;
            if !plain
                || node.input.len() > 3
                || node
                    .attribute
                    .iter()
                    .any(|a| !["transA", "transB", "alpha", "beta"].contains(&a.name.as_str()))
            {
                return None;
            }
            (node.input.get(1)?, node.input.get(2), int("transB", 0) == 1)
        }
        ("MatMul", Some(add)) => {
            if node.input.len() != 2 || add.input.len() != 2 || add.input[0] != node.output[0] {
                return None;
            }
            (&node.input[1], Some(&add.input[1]), false)
        }
        _ => return None,
    };
    let (w, dims) = floats(init.get(w_name.as_str())?)?;
    let [rows, cols] = dims[..] else { return None };
    let (n_out, n_in) = if trans_b { (rows, cols) } else { (cols, rows) };
    let w_out_in = if trans_b {
        w
    } else {
        let mut t = vec![0.0; w.len()];
        <f32 as Real>::transpose(&w, n_in, n_out, &mut t);
        t
    };
    let bias = match b_name.filter(|n| !n.is_empty()) {
        None => vec![0.0; n_out],
        Some(name) => {
            let (b, dims) = floats(init.get(name.as_str())?)?;
            if !(dims == [n_out] || dims == [1, n_out]) {
                return None;
            }
            b
        }
    };
    Some((w_out_in, bias, n_out))
}

/// A float32 initializer's values and dimensions (`float_data` or little-endian `raw_data`).
fn floats(t: &pb::TensorProto) -> Option<(Vec<f32>, Vec<usize>)> {
    if t.data_type != DataType::Float as i32 {
        return None;
    }
    let dims: Vec<usize> = t.dims.iter().map(|&d| usize::try_from(d).ok()).collect::<Option<_>>()?;
    let values: Vec<f32> = if t.raw_data.is_empty() {
        t.float_data.clone()
    } else {
        t.raw_data.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
    };
    (values.len() == dims.iter().product::<usize>()).then_some((values, dims))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::screen::tests::{bracketed, RowCheck, Worst, ITEM, REFERENCE_ERROR};
    use crate::policy::onnx::{export, OnnxPolicy};
    use polebench_plants::cartpole::State;
    use rayon::prelude::*;
    use std::path::Path;
    use tract_onnx::prelude::*;

    /// A runnable one-node graph `Tanh` on float32 `[ITEM / 64, 64]`: tract's tanh as the
    /// policies' graphs run it (an element-wise op on a hidden layer's `[batch, 64]` sums).
    fn tract_tanh() -> TypedSimpleState {
        let shape = [(ITEM / 64) as usize, 64];
        let value = |name: &str| {
            let mut v = export::batch_value(name, 64);
            if let Some(pb::type_proto::Value::TensorType(t)) =
                v.r#type.as_mut().and_then(|t| t.value.as_mut())
            {
                t.shape = None;
            }
            v
        };
        let graph = pb::GraphProto {
            node: vec![export::node("Tanh", "tanh", &["x"], "y")],
            input: vec![value("x")],
            output: vec![value("y")],
            ..Default::default()
        };
        let model = export::model_of(graph, Vec::new());
        let fact = InferenceFact::dt_shape(f32::datum_type(), shape);
        let typed =
            tract_onnx::onnx().model_for_proto_model(&model).unwrap().with_input_fact(0, fact).unwrap();
        typed.into_optimized().unwrap().into_runnable().unwrap().spawn().unwrap()
    }

    /// tract's tanh on `xs` (at most [`ITEM`] of them; the rest of the call is padded).
    fn run_tanh(plan: &mut TypedSimpleState, xs: &[f32], ys: &mut [f32]) {
        let mut input = vec![0.0f32; ITEM as usize];
        input[..xs.len()].copy_from_slice(xs);
        let t = Tensor::from_shape(&[(ITEM / 64) as usize, 64], &input).unwrap();
        let out = plan.run(tvec!(t.into_tvalue())).unwrap();
        ys.copy_from_slice(&out[0].try_as_plain_ram().unwrap().as_slice::<f32>().unwrap()[..xs.len()]);
    }

    /// The worst error of tract's tanh over bit patterns `start..start + ITEM` (NaNs skipped,
    /// an infinity kept), bracketed against f64 tanh as the screen's own tanh checks are.
    fn tract_item(plan: &mut TypedSimpleState, start: u32) -> Worst {
        let mut xs: Vec<f32> = (start..=start + (ITEM - 1)).map(f32::from_bits).collect();
        if xs[0].is_infinite() || xs[0].is_nan() {
            xs.truncate(usize::from(xs[0].is_infinite()));
        }
        if xs.is_empty() {
            return Worst::default();
        }
        let mut ys = vec![0.0f32; xs.len()];
        run_tanh(plan, &xs, &mut ys);
        let ends = (0, xs.len() - 1);
        let t = ((xs[0] as f64).tanh(), (xs[ends.1] as f64).tanh());
        bracketed(&xs, &ys, ends, t, TRACT_TANH_ERROR)
    }

    /// Every f32 input through tract's tanh: the largest error against f64 tanh is below
    /// [`TRACT_TANH_ERROR`], the constant the screen's bound relies on. Ignored (a minute or two
    /// of CPU): `cargo test --release --lib tract_tanh_error_over_every_f32 -- --ignored
    /// --nocapture`.
    #[test]
    #[ignore]
    fn tract_tanh_error_over_every_f32() {
        assert_eq!(tract_tanh_kernel(), Some(TRACT_TANH_KERNEL), "the kernel the constant is for");
        let items = ((1u64 << 32) / ITEM as u64) as u32;
        let worst = (0..items)
            .into_par_iter()
            .map_init(tract_tanh, |plan, i| tract_item(plan, i * ITEM))
            .reduce(Worst::default, Worst::merge);
        let e = worst.0 + REFERENCE_ERROR;
        println!("tract {}: largest |error| against f64 tanh over all 2^32 f32 inputs ≤ {e:.3e} (near {}); bound {TRACT_TANH_ERROR:e}", TRACT_TANH_KERNEL, worst.1);
        assert!(e <= TRACT_TANH_ERROR, "error {e:e} near {} (infinite: NaN or beyond ±(1 + bound))", worst.1);
    }

    /// A dense deterministic sample (every 521st item of bit patterns, both signs, all
    /// exponents) through tract's tanh stays within [`TRACT_TANH_ERROR`] of f64 tanh: a
    /// tract upgrade that changed its tanh fails here before the screen relies on it.
    #[test]
    fn tract_tanh_stays_within_its_bound() {
        if tract_tanh_kernel() != Some(TRACT_TANH_KERNEL) {
            println!(
                "tract's tanh here is {:?}, not the kernel measured: no tanh screen, nothing to check",
                tract_tanh_kernel()
            );
            return;
        }
        let items = ((1u64 << 32) / ITEM as u64) as u32;
        let worst = (0..items)
            .step_by(521)
            .collect::<Vec<_>>()
            .into_par_iter()
            .map_init(tract_tanh, |plan, i| tract_item(plan, i * ITEM))
            .reduce(Worst::default, Worst::merge);
        println!("tract tanh, sampled: largest |error| {:.3e} near {}", worst.0, worst.1);
        assert!(worst.0 + REFERENCE_ERROR <= TRACT_TANH_ERROR, "error {:e} near {}", worst.0, worst.1);
    }

    /// Networks shaped like the zoo's, as ONNX graphs: 4-64-64-2 tanh (PPO, A2C) and
    /// 4-256-256-2 ReLU (DQN) at several gains, and a zoo member of each kind.
    fn graphs() -> Vec<(String, Vec<u8>)> {
        use prost::Message;
        let mut graphs = Vec::new();
        for (i, (sizes, op)) in
            [(&[4, 64, 64, 2], "Tanh"), (&[4, 256, 256, 2], "Relu")].into_iter().enumerate()
        {
            for gain in [1.0, 1.4, 4.0] {
                let mut rng =
                    polebench_core::rng::stream(5, polebench_core::rng::Stream::Checks(80 + i as u32));
                let mut policy = crate::ppo::Policy::init(&crate::ppo::Config::default(), 1);
                policy.actor = crate::nn::init::orthogonal_mlp(sizes, gain, gain, &mut rng);
                for l in 0..policy.actor.n_layers() {
                    for (j, b) in policy.actor.bias_mut(l).iter_mut().enumerate() {
                        *b = 0.05 * ((j % 7) as f32 - 3.0);
                    }
                }
                let mut model = export::model(&policy, crate::policy::Readout::Logits);
                let graph = model.graph.as_mut().expect("a graph");
                graph.node.iter_mut().filter(|n| n.op_type == "Tanh").for_each(|n| n.op_type = op.into());
                graphs.push((format!("{sizes:?} {op} gain {gain}"), model.encode_to_vec()));
            }
        }
        for member in ["sb3_ppo_seed0", "sb3_dqn_seed0"] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../..")
                .join(format!("zoo/policies/{member}.onnx"));
            graphs.push((
                member.into(),
                std::fs::read(path).expect("the zoo's policies are in the repository"),
            ));
        }
        graphs
    }

    /// `n` states over and beyond CartPole's: uniform in the box the study's states fill, every
    /// 13th scaled by 40.
    fn states(n: usize) -> Vec<State> {
        let states = crate::policy::probe_states(n, 6);
        states.iter().enumerate().map(|(r, s)| s.map(|v| if r % 13 == 0 { v * 40.0 } else { v })).collect()
    }

    /// On every row of every graph, at batch sizes on and off tract's small plans and the
    /// screen's blocks: the screen's `d′` is within its row's bound of tract's `out[1] −
    /// out[0]` (the bound's whole claim), and every row it decides gets tract's action. The
    /// worst `|d′ − d_tract| / B` and the rows decided are printed.
    #[test]
    fn the_bound_holds_against_tract_on_every_row() {
        if !crate::nn::isa::avx512_available() {
            println!("argmax screen: not run (no AVX-512F, or POLEBENCH_NO_AVX512 set)");
            return;
        }
        for (name, bytes) in graphs() {
            let p = OnnxPolicy::from_bytes(&bytes, Path::new(&name)).unwrap();
            let screen = p.argmax_screen(true).expect("a screen for a plain two-output MLP");
            let mut check = RowCheck::default();
            for n in [1, 3, 4, 5, 16, 17, 67, 1000] {
                let states = states(n);
                let obs = p.observations(&states);
                let (d, bounds) = screen.differences_and_bounds(&obs, n);
                let mut verdicts = Vec::new();
                screen.decide(&obs, n, &mut verdicts);
                let out = p.outputs(&states).unwrap();
                for r in 0..n {
                    let t = [out.row(r)[0], out.row(r)[1]];
                    check.row(&format!("{name}, row {r} of {n} (tract)"), d[r], t, bounds[r], verdicts[r]);
                }
            }
            check.report(&name, &format!("B ≥ {:.3e}", screen.bound()));
        }
    }

    /// The fixture's network with every weight stored `in × out` instead, written as a `Gemm`
    /// with `transB` 0 and as a `MatMul` and an `Add`: tract reads each as the same network (the
    /// same outputs as the original within float32 rounding), and so does [`mlp_of`] (the same
    /// weights to the bit).
    #[test]
    fn gemm_in_either_layout_and_matmul_add_are_read_as_one_network() {
        use prost::Message;
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join("tests/fixtures/onnx_torch_policy.onnx");
        let plain = pb::ModelProto::decode(std::fs::read(path).unwrap().as_slice()).unwrap();
        let want = mlp_of(&plain).expect("the fixture is a plain MLP");
        let rewritten = |matmul: bool| {
            let mut m = plain.clone();
            let g = m.graph.as_mut().unwrap();
            let mut nodes = Vec::new();
            for node in std::mem::take(&mut g.node) {
                if node.op_type != "Gemm" {
                    nodes.push(node);
                    continue;
                }
                assert!(node.attribute.iter().any(|a| a.name == "transB" && a.i == 1), "{}", node.name);
                let t = g.initializer.iter_mut().find(|t| t.name == node.input[1]).unwrap();
                let (w, dims) = floats(t).unwrap();
                let (o, i) = (dims[0], dims[1]);
                // W[k][j] (in × out) = W_torch[j][k], written out by index.
                let w_in_out: Vec<f32> = (0..i * o).map(|at| w[(at % o) * i + at / o]).collect();
                t.raw_data = w_in_out.iter().flat_map(|v| v.to_le_bytes()).collect();
                t.float_data.clear();
                t.dims = vec![i as i64, o as i64];
                if matmul {
                    let mid = format!("{}.matmul", node.output[0]);
                    let (x, w, b) = (node.input[0].clone(), node.input[1].clone(), node.input[2].clone());
                    let op = |op: &str, input: Vec<String>, output: String| pb::NodeProto {
                        op_type: op.into(),
                        name: format!("{output}.{op}"),
                        input,
                        output: vec![output],
                        ..Default::default()
                    };
                    nodes.push(op("MatMul", vec![x, w], mid.clone()));
                    nodes.push(op("Add", vec![mid, b], node.output[0].clone()));
                } else {
                    let mut gemm = node.clone();
                    gemm.attribute.retain(|a| a.name != "transB");
                    nodes.push(gemm);
                }
            }
            g.node = nodes;
            m
        };
        let states = states(200);
        let outputs = |m: &pb::ModelProto| {
            OnnxPolicy::from_bytes(&m.encode_to_vec(), Path::new("x.onnx")).unwrap().outputs(&states).unwrap()
        };
        let reference = outputs(&plain);
        for matmul in [false, true] {
            let m = rewritten(matmul);
            let got = outputs(&m);
            for r in 0..states.len() {
                for (a, b) in got.row(r).iter().zip(reference.row(r)) {
                    assert!(
                        (a - b).abs() <= 1e-5 * (1.0 + b.abs()),
                        "matmul {matmul}, row {r}: {a} against {b}"
                    );
                }
            }
            assert_eq!(mlp_of(&m), Some(want.clone()), "matmul {matmul}");
        }
    }

    /// Only plain two-output MLPs get a screen: the fixtures' continuous policy (one output) and
    /// graphs changed off the plain form (a Gemm with `alpha` ≠ 1, two layers with no activation
    /// between them, a Sigmoid) get none; the VecNormalize fixture gets one, and its screened
    /// batch acts as tract does on the normalised observations.
    #[test]
    fn only_plain_mlps_get_a_screen() {
        use prost::Message;
        let fixture = |name: &str| {
            std::fs::read(
                Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join("tests/fixtures").join(name),
            )
            .unwrap()
        };
        let screen =
            |bytes: &[u8]| OnnxPolicy::from_bytes(bytes, Path::new("x.onnx")).unwrap().argmax_screen(true);
        assert!(screen(&fixture("onnx_torch_continuous.onnx")).is_none(), "one output");
        let plain = pb::ModelProto::decode(fixture("onnx_torch_policy.onnx").as_slice()).unwrap();
        assert!(mlp_of(&plain).is_some());
        let changed = |f: &dyn Fn(&mut Vec<pb::NodeProto>)| {
            let mut m = plain.clone();
            f(&mut m.graph.as_mut().unwrap().node);
            mlp_of(&m).is_none()
        };
        assert!(changed(&|nodes| nodes[2]
            .attribute
            .iter_mut()
            .filter(|a| a.name == "alpha")
            .for_each(|a| a.f = 0.5)));
        assert!(changed(&|nodes| {
            let tanh = nodes.remove(1);
            nodes[1].input[0] = tanh.input[0].clone();
        }));
        assert!(changed(&|nodes| nodes[1].op_type = "Sigmoid".into()));
        let bytes = fixture("onnx_torch_vecnormalize.onnx");
        let file = crate::policy::from_file_bytes(&bytes, Path::new("v.onnx")).unwrap();
        if file.screen_counts().is_none() {
            println!("no screen on this CPU (no AVX-512F, or POLEBENCH_NO_AVX512 set)");
            return;
        }
        let exact = crate::policy::from_file_bytes(&bytes, Path::new("v.onnx")).unwrap().screened(false);
        let states = states(500);
        let (mut a, mut b) = (Vec::new(), Vec::new());
        file.act_batch(&states, &mut a).unwrap();
        exact.act_batch(&states, &mut b).unwrap();
        assert_eq!(a, b);
        let (_, decided, undecided) = file.screen_counts().unwrap();
        println!("VecNormalize fixture: {decided} of 500 decided, {undecided} left to tract");
        assert!(decided > 400, "{decided} decided");
    }
}
