"""Write greedy policies as small ONNX files that a pure-Rust runtime can run.

The convention (read by polebench's importer, see zoo/README.md):
  input  `obs`  float32 [batch, 4]  (CartPole observation, dynamic batch)
  output one float32 tensor [batch, 2] (`logits` or `q_values`; greedy = argmax)
         or [batch, 1] (`action`, a continuous force command)
  metadata_props (all strings):
    polebench.output  logits | q_values | action
    algorithm         e.g. ppo, a2c, dqn
    obs_mean, obs_var JSON arrays of 4 numbers   } only when the policy was trained
    clip_obs, epsilon JSON numbers               } behind SB3's VecNormalize
"""

import hashlib
import json

import numpy as np
import onnx
import onnx.numpy_helper
import onnxruntime as ort
import torch

OPSET = 17
# Operators a pure-Rust runtime (tract-onnx) certainly runs; anything else is a bug here.
ALLOWED_OPS = {"Gemm", "MatMul", "Add", "Tanh", "Relu"}


def export(module: torch.nn.Module, path: str, output_name: str, metadata: dict) -> None:
    """Export `module` (obs [batch,4] -> [batch,k]) and attach string metadata."""
    module.eval()
    example = torch.zeros((1, 4), dtype=torch.float32)
    torch.onnx.export(
        module,
        (example,),
        path,
        input_names=["obs"],
        output_names=[output_name],
        dynamic_axes={"obs": {0: "batch"}, output_name: {0: "batch"}},
        opset_version=OPSET,
        do_constant_folding=True,
        dynamo=False,
    )
    model = onnx.load(path)
    for key, value in metadata.items():
        entry = model.metadata_props.add()
        entry.key = key
        entry.value = value if isinstance(value, str) else json.dumps(value)
    onnx.checker.check_model(model)
    check_portable(model, path)
    onnx.save(model, path)


def check_portable(model: onnx.ModelProto, path: str) -> None:
    """Refuse a graph that uses an operator or opset outside what the importer supports."""
    ops = {node.op_type for node in model.graph.node}
    extra = ops - ALLOWED_OPS
    if extra:
        raise RuntimeError(f"{path}: unsupported operators {sorted(extra)}")
    for imp in model.opset_import:
        if imp.domain in ("", "ai.onnx") and imp.version > OPSET:
            raise RuntimeError(f"{path}: opset {imp.version} > {OPSET}")


def vecnormalize_metadata(obs_mean, obs_var, clip_obs: float, epsilon: float) -> dict:
    """SB3 VecNormalize statistics as metadata strings: obs' = clip((obs-mean)/sqrt(var+eps))."""
    return {
        "obs_mean": json.dumps([float(v) for v in obs_mean]),
        "obs_var": json.dumps([float(v) for v in obs_var]),
        "clip_obs": json.dumps(float(clip_obs)),
        "epsilon": json.dumps(float(epsilon)),
    }


def session(path: str) -> ort.InferenceSession:
    """A single-threaded, deterministic onnxruntime session on the CPU."""
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    return ort.InferenceSession(path, sess_options=opts, providers=["CPUExecutionProvider"])


def run(sess: ort.InferenceSession, obs: np.ndarray) -> np.ndarray:
    return sess.run(None, {"obs": np.asarray(obs, dtype=np.float32)})[0]


def sha256(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def random_states(n: int, seed: int) -> np.ndarray:
    """States spread over (and a little past) CartPole-v1's non-terminal region, float32."""
    rng = np.random.default_rng(seed)
    high = np.array([2.4, 3.0, 0.21, 3.5])
    return rng.uniform(-high, high, size=(n, 4)).astype(np.float32)


def numpy_forward(path: str, obs: np.ndarray) -> np.ndarray:
    """A second runtime: evaluate the graph's Gemm/MatMul/Add/Tanh/Relu nodes in float64 numpy."""
    model = onnx.load(path)
    values = {t.name: onnx.numpy_helper.to_array(t).astype(np.float64)
              for t in model.graph.initializer}
    values[model.graph.input[0].name] = np.asarray(obs, dtype=np.float64)
    for node in model.graph.node:
        args = [values[name] for name in node.input]
        attrs = {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}
        if node.op_type == "Gemm":
            a = args[0].T if attrs.get("transA", 0) else args[0]
            b = args[1].T if attrs.get("transB", 0) else args[1]
            out = attrs.get("alpha", 1.0) * (a @ b)
            if len(args) > 2:
                out = out + attrs.get("beta", 1.0) * args[2]
        elif node.op_type == "MatMul":
            out = args[0] @ args[1]
        elif node.op_type == "Add":
            out = args[0] + args[1]
        elif node.op_type == "Tanh":
            out = np.tanh(args[0])
        elif node.op_type == "Relu":
            out = np.maximum(args[0], 0.0)
        else:
            raise RuntimeError(f"{path}: numpy_forward has no {node.op_type}")
        values[node.output[0]] = out
    return values[model.graph.output[0].name]
