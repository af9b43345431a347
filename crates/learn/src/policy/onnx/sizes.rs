//! No tensor a graph makes may exceed [`MAX_ELEMENTS`], checked before anything runs: first on
//! the protobuf, the constant operands that set an output's size (tract evaluates an operator
//! whose inputs are all constant while it types the graph, so a `ConstantOfShape` of 4·10⁹, or
//! the sum of two constant vectors `[n, 1]` and `[1, n]`, would be allocated before its type is
//! known), then on the typed graph, every node's output
//! shape at the largest batch tract is given ([`MAX_BATCH`]; larger batches run in pieces).
//! A refused graph gets a one-line error naming the node, instead of an allocation failure
//! inside the runtime.

use std::collections::HashMap;
use tract_onnx::pb;
use tract_onnx::pb::attribute_proto::AttributeType;
use tract_onnx::pb::tensor_proto::DataType;
use tract_onnx::prelude::*;
use tract_onnx::tract_hir::internal::bail;

/// The most elements any one tensor of a policy graph may hold at [`MAX_BATCH`] states: 2²⁶
/// (256 MiB of float32), 16 384 per state; the zoo's widest layer holds 256 per state.
pub const MAX_ELEMENTS: u128 = 1 << 26;

/// The most states one runtime call is given; a larger batch runs in calls of this many.
pub const MAX_BATCH: usize = 4096;

/// `Err` naming the first node whose constant size operands ask for more than
/// [`MAX_ELEMENTS`] elements: `ConstantOfShape`'s shape, `Expand`'s shape, `Tile`'s repeats,
/// `Resize`'s sizes, `OneHot`'s depth and `Range`'s count (each a lower bound of the output's
/// size).
pub fn check_operands(graph: &pb::GraphProto) -> Result<(), String> {
    let ints = int_constants(graph);
    constant_broadcasts(graph)?;
    for n in &graph.node {
        let operand = |i: usize| n.input.get(i).and_then(|name| ints.get(name.as_str()).map(|v| (name, v)));
        let at_least = match n.op_type.as_str() {
            "ConstantOfShape" => operand(0).map(|(k, v)| (k, product(v))),
            "Expand" | "Tile" | "OneHot" => operand(1).map(|(k, v)| (k, product(v))),
            "Resize" => operand(3).map(|(k, v)| (k, product(v))),
            "Range" => match (operand(0), operand(1), operand(2)) {
                (Some((_, s)), Some((k, l)), Some((_, d)))
                    if s.len() == 1 && l.len() == 1 && d.len() == 1 && d[0] != 0 =>
                {
                    Some((k, ((l[0] as i128 - s[0] as i128) / d[0] as i128).unsigned_abs()))
                }
                _ => None,
            },
            _ => None,
        };
        if let Some((name, elements)) = at_least.filter(|(_, e)| *e > MAX_ELEMENTS) {
            return Err(format!(
                "{} node '{}' asks for a tensor of at least {elements} elements (operand '{name}' = {:?}); polebench allows at most {MAX_ELEMENTS} elements per tensor",
                n.op_type, n.name, ints[name.as_str()]
            ));
        }
    }
    Ok(())
}

/// Element-wise operators, whose output takes the broadcast of their inputs' shapes.
const BROADCASTING: &[&str] = &[
    "Add", "Sub", "Mul", "Div", "Pow", "Max", "Min", "Sum", "Mean", "Where", "Equal", "Less", "Greater",
    "And", "Or",
];

/// `Err` naming the first element-wise node whose inputs are all constants (initializers,
/// `Constant` nodes, or such nodes before it) and whose broadcast output exceeds
/// [`MAX_ELEMENTS`]: tract evaluates it while typing the graph.
fn constant_broadcasts(graph: &pb::GraphProto) -> Result<(), String> {
    let mut dims: HashMap<&str, Vec<u128>> = HashMap::new();
    let of = |t: &pb::TensorProto| t.dims.iter().map(|&d| d.max(0) as u128).collect::<Vec<_>>();
    for t in &graph.initializer {
        dims.insert(t.name.as_str(), of(t));
    }
    for n in &graph.node {
        let value = n.attribute.iter().find_map(|a| a.t.as_ref().filter(|_| n.op_type == "Constant"));
        if let (Some(t), Some(out)) = (value, n.output.first()) {
            dims.insert(out.as_str(), of(t));
            continue;
        }
        if !BROADCASTING.contains(&n.op_type.as_str()) || n.input.is_empty() {
            continue;
        }
        let Some(shapes) = n.input.iter().map(|i| dims.get(i.as_str())).collect::<Option<Vec<_>>>() else {
            continue;
        };
        let rank = shapes.iter().map(|s| s.len()).max().unwrap_or(0);
        let out: Vec<u128> = (0..rank)
            .map(|axis| {
                let at = |s: &Vec<u128>| (axis + s.len()).checked_sub(rank).map_or(1, |i| s[i]);
                shapes.iter().map(|s| at(s)).max().unwrap_or(1)
            })
            .collect();
        let elements = out.iter().fold(1u128, |p, &d| p.saturating_mul(d));
        if elements > MAX_ELEMENTS {
            return Err(format!(
                "{} node '{}' combines constants into a tensor of shape {out:?}, {elements} elements; polebench allows at most {MAX_ELEMENTS} elements per tensor",
                n.op_type, n.name
            ));
        }
        if let Some(o) = n.output.first() {
            dims.insert(o.as_str(), out);
        }
    }
    Ok(())
}

/// The product of the positive entries (a 0 or −1 entry leaves the bound as it is).
fn product(v: &[i64]) -> u128 {
    v.iter().fold(1u128, |p, &d| p.saturating_mul(d.max(1) as u128))
}

/// Every integer constant of the graph (initializers and `Constant` nodes), by name.
fn int_constants(graph: &pb::GraphProto) -> HashMap<&str, Vec<i64>> {
    let mut out: HashMap<&str, Vec<i64>> = HashMap::new();
    for t in &graph.initializer {
        if let Some(v) = ints_of(t) {
            out.insert(t.name.as_str(), v);
        }
    }
    for n in graph.node.iter().filter(|n| n.op_type == "Constant") {
        let Some(name) = n.output.first() else { continue };
        for a in &n.attribute {
            let v = match AttributeType::try_from(a.r#type) {
                Ok(AttributeType::Tensor) => a.t.as_ref().and_then(ints_of),
                Ok(AttributeType::Int) => Some(vec![a.i]),
                Ok(AttributeType::Ints) => Some(a.ints.clone()),
                _ => None,
            };
            if let Some(v) = v {
                out.insert(name.as_str(), v);
            }
        }
    }
    out
}

/// An int64 or int32 tensor's values (typed field or little-endian `raw_data`).
fn ints_of(t: &pb::TensorProto) -> Option<Vec<i64>> {
    let raw = &t.raw_data;
    match DataType::try_from(t.data_type).ok()? {
        DataType::Int64 if raw.is_empty() => Some(t.int64_data.clone()),
        DataType::Int64 => {
            Some(raw.chunks_exact(8).map(|b| i64::from_le_bytes(b.try_into().expect("8 bytes"))).collect())
        }
        DataType::Int32 if raw.is_empty() => Some(t.int32_data.iter().map(|&v| v as i64).collect()),
        DataType::Int32 => {
            Some(raw.chunks_exact(4).map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as i64).collect())
        }
        _ => None,
    }
}

/// `Err` naming the first node of the typed graph with an output of more than
/// [`MAX_ELEMENTS`] elements at `batch` = [`MAX_BATCH`] states (`batch` is the input's first
/// dimension: the batch symbol, or a number), or whose size the batch does not fix.
pub fn check_typed(model: &TypedModel, batch: &TDim) -> TractResult<()> {
    let mut values = SymbolValues::default();
    for s in batch.symbols() {
        values.set(&s, MAX_BATCH as i64);
    }
    for node in model.nodes() {
        for o in &node.outputs {
            let mut elements: u128 = 1;
            for d in o.fact.shape.iter() {
                let Ok(v) = d.eval(&values).to_i64() else {
                    bail!(
                        "node '{}' ({}) makes a tensor of shape {:?}, whose size the batch does not fix; polebench runs graphs whose every size follows from the batch",
                        node.name, node.op.name(), o.fact.shape
                    )
                };
                elements = elements.saturating_mul(v.max(0) as u128);
            }
            if elements > MAX_ELEMENTS {
                bail!(
                    "node '{}' ({}) makes a tensor of shape {:?}: {elements} elements at batch {MAX_BATCH}; polebench allows at most {MAX_ELEMENTS} elements per tensor",
                    node.name, node.op.name(), o.fact.shape
                );
            }
        }
    }
    Ok(())
}
