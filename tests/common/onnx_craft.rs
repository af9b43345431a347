//! Small ONNX graphs crafted with tract-onnx's own protobuf types, for tests that need a file
//! of a given shape (or with a given operator after the layer).

use polebench::policy::onnx::export::{batch_value, float_tensor, int_attribute, node};
use tract_onnx::pb;

/// One Gemm layer `width → out` with fixed weights and bias 0.1, then `tail` (an operator name)
/// if given.
pub fn mlp_graph(width: usize, out: usize, tail: Option<&str>) -> pb::GraphProto {
    let w: Vec<f32> = (0..out * width).map(|i| (i as f32 * 0.7).sin()).collect();
    let mut gemm = node("Gemm", "gemm", &["obs", "w", "b"], if tail.is_some() { "h" } else { "y" });
    gemm.attribute.push(int_attribute("transB", 1));
    let mut nodes = vec![gemm];
    if let Some(op) = tail {
        nodes.push(node(op, "tail", &["h"], "y"));
    }
    pb::GraphProto {
        node: nodes,
        name: "g".into(),
        initializer: vec![float_tensor("w", &[out, width], &w), float_tensor("b", &[out], &vec![0.1; out])],
        input: vec![batch_value("obs", width)],
        output: vec![batch_value("y", out)],
        ..Default::default()
    }
}
