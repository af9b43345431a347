//! Every parameter and constant of a graph is finite: each initializer (dense or sparse), each
//! tensor or float held in a node's attributes (a `Constant`'s value, `ConstantOfShape`'s fill,
//! a `Gemm`'s `alpha`, …), in the graph and in every subgraph, of every floating-point type.
//!
//! Why at load and not from the outputs: an activation can hide a non-finite weight from every
//! output (tract's `tanh` maps NaN to ±1), so a NaN parameter would act as a finite policy
//! with no warning. No trained network needs one.

use tract_onnx::pb;
use tract_onnx::pb::attribute_proto::AttributeType;
use tract_onnx::pb::tensor_proto::DataType;

/// `Err` naming the first non-finite parameter or constant of `graph` (or its subgraphs).
pub fn check(graph: &pb::GraphProto) -> Result<(), String> {
    for t in &graph.initializer {
        tensor(t).map_err(|bad| format!("initializer '{}' holds {bad}{}", t.name, REFUSED))?;
    }
    for s in &graph.sparse_initializer {
        if let Some(t) = &s.values {
            tensor(t).map_err(|bad| format!("sparse initializer '{}' holds {bad}{}", t.name, REFUSED))?;
        }
    }
    graph.node.iter().try_for_each(node)
}

const REFUSED: &str = ": every parameter and constant of a policy graph must be finite";

fn node(n: &pb::NodeProto) -> Result<(), String> {
    let id = if n.name.is_empty() {
        format!("{} node (output '{}')", n.op_type, n.output.first().map_or("", String::as_str))
    } else {
        format!("{} node '{}'", n.op_type, n.name)
    };
    for a in &n.attribute {
        let bad = |what: String| format!("{id} holds {what} (attribute '{}'){REFUSED}", a.name);
        match AttributeType::try_from(a.r#type) {
            Ok(AttributeType::Float) => float(a.f as f64).map_err(|v| bad(v.to_string()))?,
            Ok(AttributeType::Floats) => {
                first_bad(a.floats.iter().map(|&v| v as f64), a.floats.len()).map_err(bad)?
            }
            Ok(AttributeType::Tensor) => a.t.iter().try_for_each(tensor).map_err(bad)?,
            Ok(AttributeType::Tensors) => a.tensors.iter().try_for_each(tensor).map_err(bad)?,
            Ok(AttributeType::SparseTensor) => {
                a.sparse_tensor.iter().filter_map(|s| s.values.as_ref()).try_for_each(tensor).map_err(bad)?
            }
            Ok(AttributeType::SparseTensors) => {
                a.sparse_tensors.iter().filter_map(|s| s.values.as_ref()).try_for_each(tensor).map_err(bad)?
            }
            Ok(AttributeType::Graph) => a.g.iter().try_for_each(check)?,
            Ok(AttributeType::Graphs) => a.graphs.iter().try_for_each(check)?,
            _ => {}
        }
    }
    Ok(())
}

/// A float that is not finite, as the message shows it.
fn float(v: f64) -> Result<(), &'static str> {
    match v {
        _ if v.is_nan() => Err("NaN"),
        _ if v == f64::INFINITY => Err("inf"),
        _ if v == f64::NEG_INFINITY => Err("-inf"),
        _ => Ok(()),
    }
}

/// The first non-finite value of `values` (of `n`), as "NaN (element i of n)".
fn first_bad(values: impl Iterator<Item = f64>, n: usize) -> Result<(), String> {
    for (i, v) in values.enumerate() {
        float(v).map_err(|what| format!("{what} (element {i} of {n})"))?;
    }
    Ok(())
}

/// A tensor of a floating-point type whose values are not all finite: `Err` says which value
/// and where. Values come from the typed field ONNX uses for the type, or from `raw_data`
/// (little-endian), whichever holds them; other element types pass.
fn tensor(t: &pb::TensorProto) -> Result<(), String> {
    let raw = &t.raw_data;
    let Ok(dt) = DataType::try_from(t.data_type) else { return Ok(()) };
    let widened: Vec<f64> = match dt {
        DataType::Float | DataType::Complex64 if raw.is_empty() => {
            t.float_data.iter().map(|&v| v as f64).collect()
        }
        DataType::Float | DataType::Complex64 => {
            raw.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64).collect()
        }
        DataType::Double | DataType::Complex128 if raw.is_empty() => t.double_data.clone(),
        DataType::Double | DataType::Complex128 => {
            raw.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect()
        }
        DataType::Float16 | DataType::Bfloat16 => {
            let bits: Vec<u16> = if raw.is_empty() {
                t.int32_data.iter().map(|&v| v as u16).collect()
            } else {
                raw.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]])).collect()
            };
            // All-ones exponent: infinity or NaN (the mantissa says which).
            let mask = if dt == DataType::Float16 { 0x7c00 } else { 0x7f80 };
            let wide = |b: u16| {
                if b & mask != mask {
                    0.0
                } else if b & !(mask | 0x8000) != 0 {
                    f64::NAN
                } else if b & 0x8000 != 0 {
                    f64::NEG_INFINITY
                } else {
                    f64::INFINITY
                }
            };
            bits.into_iter().map(wide).collect()
        }
        DataType::Float8e4m3fn
        | DataType::Float8e4m3fnuz
        | DataType::Float8e5m2
        | DataType::Float8e5m2fnuz => {
            let bytes: Vec<u8> =
                if raw.is_empty() { t.int32_data.iter().map(|&v| v as u8).collect() } else { raw.clone() };
            bytes.into_iter().map(|b| float8(dt, b)).collect()
        }
        _ => return Ok(()),
    };
    let n = widened.len();
    first_bad(widened.into_iter(), n)
}

/// An 8-bit float's class, as 0, ±inf or NaN (only whether it is finite matters here): E4M3FN
/// has NaN at `S.1111.111`, E5M2 the IEEE all-ones exponent, and the FNUZ variants NaN at
/// `0x80` (ONNX's `FLOAT8E*` types).
fn float8(dt: DataType, b: u8) -> f64 {
    let nan = match dt {
        DataType::Float8e4m3fn => b & 0x7f == 0x7f,
        DataType::Float8e5m2 => b & 0x7c == 0x7c,
        _ => b == 0x80,
    };
    match (nan, dt) {
        (true, DataType::Float8e5m2) if b & 0x03 == 0 => f64::INFINITY,
        (true, _) => f64::NAN,
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(dt: DataType, bytes: Vec<u8>) -> pb::TensorProto {
        pb::TensorProto {
            name: "t".into(),
            data_type: dt as i32,
            dims: vec![bytes.len() as i64],
            raw_data: bytes,
            ..Default::default()
        }
    }

    #[test]
    fn every_float_type_and_storage_is_read() {
        let f32s = |v: &[f32]| pb::TensorProto {
            data_type: DataType::Float as i32,
            float_data: v.to_vec(),
            dims: vec![v.len() as i64],
            ..Default::default()
        };
        assert!(tensor(&f32s(&[1.0, -2.0, f32::MAX])).is_ok());
        assert_eq!(tensor(&f32s(&[1.0, f32::NAN])).unwrap_err(), "NaN (element 1 of 2)");
        let le32: Vec<u8> = [0.5f32, f32::INFINITY].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(tensor(&raw(DataType::Float, le32)).unwrap_err(), "inf (element 1 of 2)");
        let le64: Vec<u8> = [f64::NEG_INFINITY].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert!(tensor(&raw(DataType::Double, le64)).unwrap_err().starts_with("-inf"));
        // f16: 0x3c00 is 1.0, 0x7c00 +inf, 0xfe00 NaN; bf16: 0x3f80 is 1.0, 0xff80 −inf.
        assert!(tensor(&raw(DataType::Float16, vec![0x00, 0x3c])).is_ok());
        assert!(tensor(&raw(DataType::Float16, vec![0x00, 0x7c])).unwrap_err().starts_with("inf"));
        assert!(tensor(&raw(DataType::Float16, vec![0x00, 0xfe])).unwrap_err().starts_with("NaN"));
        let h = pb::TensorProto {
            data_type: DataType::Float16 as i32,
            int32_data: vec![0x3c00, 0x7e00],
            ..Default::default()
        };
        assert!(tensor(&h).unwrap_err().starts_with("NaN (element 1"));
        assert!(tensor(&raw(DataType::Bfloat16, vec![0x80, 0x3f])).is_ok());
        assert!(tensor(&raw(DataType::Bfloat16, vec![0x80, 0xff])).unwrap_err().starts_with("-inf"));
        assert!(tensor(&raw(DataType::Float8e4m3fn, vec![0x7e, 0x7f]))
            .unwrap_err()
            .starts_with("NaN (element 1"));
        assert!(tensor(&raw(DataType::Float8e5m2, vec![0x7c])).unwrap_err().starts_with("inf"));
        assert!(tensor(&raw(DataType::Float8e4m3fnuz, vec![0x7f, 0x80]))
            .unwrap_err()
            .starts_with("NaN (element 1"));
        let ints = pb::TensorProto {
            data_type: DataType::Int64 as i32,
            int64_data: vec![i64::MAX],
            ..Default::default()
        };
        assert!(tensor(&ints).is_ok(), "integers are always finite");
    }

    #[test]
    fn attributes_and_subgraphs_are_checked() {
        let attr = |name: &str, f: f32| pb::AttributeProto {
            name: name.into(),
            r#type: AttributeType::Float as i32,
            f,
            ..Default::default()
        };
        let gemm = pb::NodeProto {
            op_type: "Gemm".into(),
            name: "g".into(),
            attribute: vec![attr("alpha", f32::NAN)],
            ..Default::default()
        };
        let e = node(&gemm).unwrap_err();
        assert!(e.starts_with("Gemm node 'g' holds NaN (attribute 'alpha')"), "{e}");
        let inner = pb::GraphProto { node: vec![gemm], ..Default::default() };
        let branch = pb::AttributeProto {
            name: "then_branch".into(),
            r#type: AttributeType::Graph as i32,
            g: Some(inner),
            ..Default::default()
        };
        let outer = pb::NodeProto { op_type: "If".into(), attribute: vec![branch], ..Default::default() };
        let g = pb::GraphProto { node: vec![outer], ..Default::default() };
        assert!(check(&g).unwrap_err().contains("'alpha'"));
    }
}
