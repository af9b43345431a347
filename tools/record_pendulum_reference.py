#!/usr/bin/env python3
"""Record gymnasium's Pendulum-v1 trajectories into tests/fixtures/pendulum_v1_trajectories.json.

The Rust plant (crates/plants/src/pendulum/) replays every case and must reproduce every state,
observation and reward bit for bit; the test needs no Python. Rerun this only to change the
cases, with a Python that has gymnasium 1.4.0 and numpy 2.x:

    /work/tools/gym-venv/bin/python tools/record_pendulum_reference.py

Each case drives `gym.make("Pendulum-v1")` (its TimeLimit wrapper included) with float32 action
arrays, as gymnasium's float32 Box action space has them. A case either starts from
`reset(seed=...)` (the reset state is recorded, for a Python env that must draw the same
starts) or sets `env.unwrapped.state` after a reset. Floats are written as C99 hex (exact) and
repr (for a person); float32 observations as their shortest repr, which parses back exactly.
"""
import json
import math
import os
import platform
import sys

import gymnasium as gym
import numpy as np
from gymnasium.envs.classic_control.pendulum import angle_normalize

OUT = os.path.join(os.path.dirname(__file__), "..", "tests", "fixtures", "pendulum_v1_trajectories.json")
PI = math.pi


def f64(x):
    x = float(x)
    return {"hex": x.hex(), "repr": repr(x)}


def f32(x):
    return str(np.float32(x))


def random_actions(seed, n, low=-2.5, high=2.5):
    """Uniform float32 torques, some outside [-2, 2] so the clip is exercised."""
    rng = np.random.default_rng(seed)
    return [np.float32(a) for a in rng.uniform(low, high, n)]


def run(name, actions, start=None, seed=0):
    """One case: reset(seed), then (if `start` is given) the state set to exactly `start`."""
    env = gym.make("Pendulum-v1")
    obs, _ = env.reset(seed=seed)
    reset_state = env.unwrapped.state.copy()
    case = {"name": name}
    if start is None:
        case["reset_seed"] = seed
        case["reset_obs_float32"] = [f32(v) for v in obs]
    else:
        env.unwrapped.state = np.array(start, dtype=np.float64)
    init = env.unwrapped.state.copy()
    case["init_state"] = [f64(v) for v in init]
    if start is None:
        assert np.array_equal(init, reset_state)
    states, obs_out, rewards, truncated = [], [], [], []
    for a in actions:
        obs, r, term, trunc, _ = env.step(np.array([a], dtype=np.float32))
        assert not term
        assert type(r) is np.float64 or isinstance(r, float)
        states.append([f64(v) for v in env.unwrapped.state])
        obs_out.append([f32(v) for v in obs])
        rewards.append(f64(r))
        truncated.append(bool(trunc))
    case["actions_float32"] = [f32(a) for a in actions]
    case["states_after_step"] = states
    case["obs_float32"] = obs_out
    case["rewards"] = rewards
    case["truncated"] = truncated
    env.close()
    return case


def cases():
    up = np.nextafter
    out = [
        run("speed_limit/+8_push_up", [np.float32(2.0)] * 40, [0.3, 8.0]),
        run("speed_limit/-8_push_down", [np.float32(-3.0)] * 40, [-1.0, -8.0]),
        run("speed_limit/+8_brake", [np.float32(-2.0)] * 40, [2.5, 8.0]),
        run("wrap/exactly_pi", random_actions(1, 40), [PI, 0.0]),
        run("wrap/exactly_minus_pi", random_actions(2, 40), [-PI, 0.0]),
        run("wrap/pi_from_below", [np.float32(0.5)] * 30, [up(PI, 0.0), 0.3]),
        run("wrap/pi_from_above", [np.float32(-0.5)] * 30, [up(PI, 4.0), -0.3]),
        run("wrap/minus_pi_from_above", [np.float32(-0.5)] * 30, [up(-PI, 0.0), -0.3]),
        run("wrap/minus_pi_from_below", [np.float32(0.5)] * 30, [up(-PI, -4.0), 0.3]),
        run("wrap/large_negative_angles", random_actions(3, 30), [-20.0, -7.5]),
        run(
            "actions/outside_range",
            [np.float32(v) for v in [3.0, -3.0, 1e6, -1e6, 2.0000002, -2.0000002, 1e38, -1e38] * 5],
            [0.7, -0.4],
        ),
        run(
            "actions/tiny_and_signed_zero",
            [np.float32(v) for v in [0.0, -0.0, 1e-45, -1e-45, 1e-38, 0.1, -0.1, 1.9999999] * 4],
            [-0.2, 0.1],
        ),
        run("random/uniform_2.5_long", random_actions(4, 200), [1.0, -0.5]),
        run("free_swing/long", [np.float32(0.0)] * 200, [0.5, 0.0]),
        run("spin/+8_long", [np.float32(2.0)] * 200, [0.0, 8.0]),
    ]
    # Starts whose first reward tells the C library's pow (numpy's `x**2`) from x*x, one for
    # each square in the cost (found by searching random states with both formulas).
    pow_cases = [
        ("squares/theta_pow_not_product", [-2.895900084703265, 1.7286096918594787], 0.9908246397972107),
        ("squares/theta_dot_pow_not_product", [0.1556631685504657, 2.122947362124922], -1.9133937358856201),
        ("squares/torque_powf_not_product", [1.710007560461471, -7.263712636586796], -1.3325318098068237),
    ]
    for k, (name, start, u) in enumerate(pow_cases):
        out.append(run(name, [np.float32(u)] + random_actions(200 + k, 9, -2.0, 2.0), start))
    for seed in [0, 1, 42, 123]:
        out.append(run(f"reset/seed_{seed}", random_actions(100 + seed, 25, -2.0, 2.0), seed=seed))
    out.append(run("reset/seed_2024_long", random_actions(7, 200, -2.0, 2.0), seed=2024))
    return out


def angle_table():
    """gymnasium's angle_normalize on float64 inputs either side of every wrap, negative ones included."""
    xs = [0.0, -0.0, 1e-300, -1e-300, PI, -PI, 2 * PI, -2 * PI, 3 * PI, -3 * PI, 1.0, -1.0, 7.0, -7.0,
          -20.0, 100.5, -100.5, 1e10, -1e10, 80.0, -80.0]
    for c in [PI, -PI, 3 * PI, -3 * PI]:
        xs += [np.nextafter(c, 10.0 * c), np.nextafter(c, 0.0)]
    return [{"x": f64(x), "y": f64(angle_normalize(np.float64(x)))} for x in xs]


def trig_agrees(data):
    """numpy's float64 sin/cos against libm's (math) on every recorded angle: the Rust plant calls libm."""
    angles = [float.fromhex(s[0]["hex"]) for c in data for s in c["states_after_step"]]
    return sum(np.sin(np.float64(a)) != math.sin(a) or np.cos(np.float64(a)) != math.cos(a) for a in angles)


def main():
    data = cases()
    meta = {
        "generator": "tools/record_pendulum_reference.py",
        "gymnasium": gym.__version__,
        "numpy": np.__version__,
        "python": sys.version.split()[0],
        "machine": platform.machine(),
        "libc": " ".join(platform.libc_ver()),
        "env_id": "Pendulum-v1",
        "constants": {"g": 10.0, "m": 1.0, "l": 1.0, "dt": 0.05, "max_speed": 8, "max_torque": 2.0},
        "actions": "np.array([a], dtype=np.float32) for each a in actions_float32",
        "note": "states_after_step[t] = env.unwrapped.state after env.step(actions[t]); rewards[t] is that "
        "step's reward (its cost is of the state the step starts from).",
        "numpy_vs_libm_trig_mismatches": int(trig_agrees(data)),
    }
    text = json.dumps({"meta": meta, "angle_normalize": angle_table(), "cases": data}, separators=(",", ":"))
    with open(OUT, "w") as f:
        f.write(text + "\n")
    steps = sum(len(c["actions_float32"]) for c in data)
    print(f"{len(data)} cases, {steps} steps, {len(text)} bytes -> {os.path.normpath(OUT)}")


if __name__ == "__main__":
    main()
