#!/usr/bin/env python3
"""CartPole-v1 steps per second from Python, side by side in one process.

Rows: polebench's ``VectorCartPole`` (the whole batch stepped in one Rust call), envpool
(``num_threads=1``, the same ``num_envs``), gymnasium's ``SyncVectorEnv``, and single-environment
``step`` loops (gymnasium's raw ``CartPoleEnv.step``, and polebench's ``CartPoleEnv.step``).
Every vector step is one call with one action per environment, random 0/1 actions drawn
beforehand; episodes reset as each implementation resets them. Each figure is measured for
``--seconds`` of wall time and given twice: per wall second, and per CPU second of the process
(all threads; on a busy machine the second is the steadier one). The load average is printed
before and after; the figures are only as good as the machine was quiet.

    python bench.py [--seconds 1.0] [--sizes 1,8,256,4096]
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import time
from typing import Callable, Dict, List, Optional, Tuple

import gymnasium as gym
import numpy as np


def _import_polebench():
    """The installed module. Python puts this script's directory (python/) first on the path, and
    python/polebench there is the source package without its compiled `_core` unless
    `maturin develop` built it in place; after `pip install ./python` that copy is the wrong one."""
    try:
        import polebench as module
    except ModuleNotFoundError as e:
        here = os.path.dirname(os.path.abspath(__file__))
        if e.name != "polebench._core" or here not in sys.path:
            raise
        sys.path.remove(here)
        import polebench as module
    return module


polebench = _import_polebench()

TARGET_4096 = 20e6  # steps/s the issue asks for at 4096 environments
TARGET_RATIO = 30.0  # × envpool at every size


def measure(step: Callable[[object], object], actions: List[object], seconds: float) -> Tuple[float, float, int]:
    """(wall s, CPU s, calls) for at least `seconds`, in chunks that grow until one takes 50 ms
    so that reading the clock costs nothing next to the calls."""
    for a in actions[:8]:  # warm-up
        step(a)
    calls, chunk, k = 0, 1, len(actions)
    w0, c0 = time.perf_counter(), time.process_time()
    while True:
        t = time.perf_counter()
        for i in range(chunk):
            step(actions[(calls + i) % k])
        calls += chunk
        now = time.perf_counter()
        if now - w0 >= seconds:
            return now - w0, time.process_time() - c0, calls
        if now - t < 0.05:
            chunk *= 2


def machine() -> str:
    """The CPU model and the instruction-set extensions that decide which kernels run."""
    info: Dict[str, str] = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:  # the first processor's block is enough
                if not line.strip():
                    break
                key, _, value = line.partition(":")
                info[key.strip()] = value.strip()
    except OSError:
        pass
    flags = set(info.get("flags", "").split())
    isa = [name for flag, name in [("avx512f", "AVX-512F"), ("avx2", "AVX2"), ("fma", "FMA")] if flag in flags]
    model = info.get("model name") or platform.processor() or "unknown CPU"
    return f"{model}, {platform.machine()} ({', '.join(isa) or 'no AVX'}), {os.cpu_count()} logical CPUs"


def vector_actions(n: int, dtype=np.int64) -> List[np.ndarray]:
    rng = np.random.default_rng(0)
    return [rng.integers(0, 2, n).astype(dtype) for _ in range(64)]


def polebench_vector(n: int):
    env = polebench.VectorCartPole(n)
    env.reset(seed=0)
    return env.step, vector_actions(n)


def envpool_vector(n: int):
    import envpool

    env = envpool.make("CartPole-v1", env_type="gymnasium", num_envs=n, batch_size=n, num_threads=1, seed=0)
    env.reset()
    return env.step, vector_actions(n, np.int32)


def sync_vector(n: int):
    env = gym.vector.SyncVectorEnv([lambda: gym.make("CartPole-v1") for _ in range(n)])
    env.reset(seed=0)
    return env.step, vector_actions(n)


def single_loop(env: gym.Env):
    """`step`, and `reset` when the episode ends, as a training loop over one env does."""
    env.reset(seed=0)

    def step(a):
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()

    rng = np.random.default_rng(0)
    return step, [int(a) for a in rng.integers(0, 2, 64)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=1.0, help="wall time per figure")
    ap.add_argument("--sizes", default="1,8,256,4096", help="num_envs values")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    try:
        import envpool

        envpool_version: Optional[str] = envpool.__version__
    except ImportError:
        envpool_version = None

    load0 = os.getloadavg()
    print(f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC on {machine()}")
    print(f"polebench {polebench.__version__}, gymnasium {gym.__version__}, numpy {np.__version__}, "
          f"envpool {envpool_version or 'not installed (pip install envpool for its row)'}; "
          f"Python {platform.python_version()}")
    print(f"load average before: {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}\n")

    rows: Dict[str, Dict[int, Tuple[float, float]]] = {}
    makers = [("polebench VectorCartPole", polebench_vector), ("gymnasium SyncVectorEnv", sync_vector)]
    if envpool_version:
        makers.insert(1, ("envpool (1 thread)", envpool_vector))
    for name, make in makers:
        rows[name] = {}
        for n in sizes:
            step, actions = make(n)
            wall, cpu, calls = measure(step, actions, args.seconds)
            rows[name][n] = (calls * n / wall, calls * n / cpu if cpu > 0 else float("nan"))
    singles = {
        "gymnasium CartPoleEnv.step (raw)": gym.make("CartPole-v1").unwrapped,
        "polebench CartPoleEnv.step": polebench.CartPoleEnv(),
    }
    for name, env in singles.items():
        wall, cpu, calls = measure(*single_loop(env), args.seconds)
        rows[name] = {1: (calls / wall, calls / cpu if cpu > 0 else float("nan"))}

    width = max(len(k) for k in rows)
    print(f"{'steps/s (wall | per CPU s)':<{width}}" + "".join(f"{'num_envs ' + str(n):>26}" for n in sizes))
    for name, by_n in rows.items():
        cells = [f"{_si(by_n[n][0]):>12} | {_si(by_n[n][1]):<11}" if n in by_n else f"{'':>26}" for n in sizes]
        print(f"{name:<{width}}" + "".join(f"{c:>26}" for c in cells))

    pb = rows["polebench VectorCartPole"]
    print()
    if envpool_version:
        ep = rows["envpool (1 thread)"]
        ratios = {n: (pb[n][0] / ep[n][0], pb[n][1] / ep[n][1]) for n in sizes}
        print("polebench / envpool:  " + ",  ".join(f"{n}: {w:.0f}× wall, {c:.0f}× CPU" for n, (w, c) in ratios.items()))
        short = [n for n, (w, _) in ratios.items() if w < TARGET_RATIO]
        print(f"target ≥ {TARGET_RATIO:.0f}× envpool at every size (wall): "
              + ("met" if not short else f"missed at num_envs {', '.join(map(str, short))}"))
    sync = rows["gymnasium SyncVectorEnv"]
    print("polebench / SyncVectorEnv:  " + ",  ".join(f"{n}: {pb[n][0] / sync[n][0]:.0f}×" for n in sizes))
    if 4096 in pb:
        w = pb[4096][0]
        print(f"target ≥ 20 M steps/s at 4096 envs (wall): {'met' if w >= TARGET_4096 else 'missed'} ({_si(w)})")
    if 1 in pb:
        print(f"num_envs 1: {1e6 / pb[1][0]:.2f} µs per step call — Python call overhead, not the plant")
    load1 = os.getloadavg()
    print(f"\nload average after: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} "
          f"(above ~0.5 on {os.cpu_count()} cores the wall figures are provisional)")


def _si(v: float) -> str:
    if not np.isfinite(v):
        return "n/a"
    for scale, unit in [(1e9, "G"), (1e6, "M"), (1e3, "k")]:
        if v >= scale:
            return f"{v / scale:.3g} {unit}"
    return f"{v:.3g}"


if __name__ == "__main__":
    main()
