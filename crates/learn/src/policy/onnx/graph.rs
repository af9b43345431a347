//! Checks on the decoded ONNX protobuf before tract sees it, so that the common ways a file can
//! be unusable get a message in polebench's terms (which input, which operator, what was
//! expected) instead of a runtime's internal error chain.

use tract_onnx::pb;
use tract_onnx::pb::tensor_proto::{DataLocation, DataType};
use tract_onnx::pb::tensor_shape_proto::dimension::Value as Dim;
use tract_onnx::pb::type_proto::Value as Type;

/// What the structural checks learned about the graph.
#[derive(Clone, Debug, PartialEq)]
pub struct Signature {
    pub input: String,
    pub output: String,
    /// The default-domain opset the file imports (0 when it names none).
    pub opset: i64,
}

/// Check the graph's interface and operators against the convention; `Err` says why not.
pub fn check(model: &pb::ModelProto, known_ops: &dyn Fn(&str) -> bool) -> Result<Signature, String> {
    let graph = model.graph.as_ref().ok_or("not an ONNX model: the protobuf holds no graph")?;
    if graph.node.is_empty() {
        return Err("the graph has no nodes".into());
    }
    if let Some(t) = graph.initializer.iter().find(|t| t.data_location == Some(DataLocation::External as i32))
    {
        return Err(format!(
            "initializer '{}' is stored in an external file; polebench reads self-contained .onnx files",
            t.name
        ));
    }
    super::finite::check(graph)?;
    super::sizes::check_operands(graph)?;
    for node in &graph.node {
        let standard = node.domain.is_empty() || node.domain == "ai.onnx";
        if !standard || !known_ops(&node.op_type) {
            let domain = if standard { String::new() } else { format!(" of domain '{}'", node.domain) };
            return Err(format!(
                "unsupported operator '{}'{domain} (node '{}'): polebench runs the standard ONNX operators tract-onnx implements",
                node.op_type, node.name
            ));
        }
    }
    let input = single_input(graph)?;
    let output = match graph.output.as_slice() {
        [o] => o.name.clone(),
        outs => {
            let names: Vec<&str> = outs.iter().map(|o| o.name.as_str()).collect();
            return Err(format!("the graph has {} outputs {names:?}, expected exactly one", outs.len()));
        }
    };
    let opset = model
        .opset_import
        .iter()
        .find(|i| i.domain.is_empty() || i.domain == "ai.onnx")
        .map_or(0, |i| i.version);
    Ok(Signature { input, output, opset })
}

/// The one real input (initializers listed as inputs by old exporters are not inputs), which
/// must be float32 `[batch, 4]` where the file declares a type and shape.
fn single_input(graph: &pb::GraphProto) -> Result<String, String> {
    let weights: std::collections::HashSet<&str> =
        graph.initializer.iter().map(|t| t.name.as_str()).collect();
    let inputs: Vec<&pb::ValueInfoProto> =
        graph.input.iter().filter(|i| !weights.contains(i.name.as_str())).collect();
    let [input] = inputs.as_slice() else {
        let names: Vec<&str> = inputs.iter().map(|i| i.name.as_str()).collect();
        return Err(format!(
            "the graph has {} inputs {names:?}, expected one, the observation float32 [batch, 4]",
            inputs.len()
        ));
    };
    let Some(Type::TensorType(t)) = input.r#type.as_ref().and_then(|t| t.value.as_ref()) else {
        return Ok(input.name.clone());
    };
    if t.elem_type != DataType::Float as i32 {
        let found =
            DataType::try_from(t.elem_type).map_or_else(|_| t.elem_type.to_string(), |d| format!("{d:?}"));
        return Err(format!("input '{}' has element type {found}, expected float32 [batch, 4]", input.name));
    }
    if let Some(shape) = &t.shape {
        let dims: Vec<String> = shape
            .dim
            .iter()
            .map(|d| match &d.value {
                Some(Dim::DimValue(v)) => v.to_string(),
                Some(Dim::DimParam(p)) => p.clone(),
                None => "?".into(),
            })
            .collect();
        let width_ok = matches!(
            shape.dim.get(1).and_then(|d| d.value.as_ref()),
            Some(Dim::DimValue(4)) | Some(Dim::DimParam(_)) | None
        );
        if dims.len() != 2 || !width_ok {
            return Err(format!(
                "input '{}' has shape [{}], expected [batch, 4] (the observation x, x_dot, theta, theta_dot)",
                input.name,
                dims.join(", ")
            ));
        }
    }
    Ok(input.name.clone())
}
