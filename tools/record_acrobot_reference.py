"""Record Acrobot-v1 reference trajectories from gymnasium for polebench's bit-exact tests.

Run with the gymnasium venv (gymnasium 1.4.0, numpy 2.4.6):

    /work/tools/gym-venv/bin/python tools/record_acrobot_reference.py \
        > tests/fixtures/acrobot_v1_trajectories.json

Every case runs `gym.make("Acrobot-v1")` (so `TimeLimit` reports the truncation) and records,
after each step, the float64 state (`repr` and C99 hex, exact), the float32 observation
(`repr`, exact for float32), the reward and both flags. A case either starts from
`reset(seed=...)` (the reset's float32 state and observation are recorded too) or from a state
written into `env.unwrapped.state` after a reset. The script checks that each case shows what it
is there for (a speed bound hit, an angle wrapped, the goal reached, the step limit) and fails
otherwise.
"""

import json
import math
import platform
import sys

import gymnasium as gym
import numpy as np

PI = math.pi
MAX_VEL_1 = 4 * PI
MAX_VEL_2 = 9 * PI


def exact(x):
    x = float(x)
    return {"repr": repr(x), "hex": x.hex()}


def obs_repr(o):
    return [repr(float(np.float32(v))) for v in o]


def run(env, name, policy, steps, start=None, seed=None, through=False):
    """Step `env` up to `steps` times under `policy(state, t)`, stopping at termination or
    truncation unless `through` (gymnasium keeps integrating a terminated acrobot); `start`
    overrides the reset state."""
    obs, _ = env.reset(seed=seed)
    case = {"name": name}
    if start is None:
        case["reset"] = {"seed": seed, "obs_float32_repr": obs_repr(obs)}
        assert np.array_equal(env.unwrapped.state, reset_recipe(seed)), name
    else:
        env.unwrapped.state = np.array(start, dtype=np.float64)
    state = np.array(env.unwrapped.state)
    case["init_state"] = [exact(v) for v in state]
    keys = ["actions", "states_after_step", "obs_float32_repr", "rewards", "terminated_flag", "truncated_flag"]
    for k in keys:
        case[k] = []
    for t in range(steps):
        a = int(policy(state, t))
        obs, reward, terminated, truncated, _ = env.step(a)
        state = np.array(env.unwrapped.state)
        assert state.dtype == np.float64
        case["actions"].append(a)
        case["states_after_step"].append([exact(v) for v in state])
        case["obs_float32_repr"].append(obs_repr(obs))
        case["rewards"].append(float(reward))
        case["terminated_flag"].append(bool(terminated))
        case["truncated_flag"].append(bool(truncated))
        if (terminated or truncated) and not through:
            break
    return case


def reset_recipe(seed):
    """What `reset(seed)` draws, spelled out: gymnasium's `np_random(seed)` generator, four
    uniforms in [-0.1, 0.1) in float64, then the state rounded to float32."""
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
    return rng.uniform(low=-0.1, high=0.1, size=(4,)).astype(np.float32)


def states(case):
    return [[float.fromhex(v["hex"]) for v in s] for s in case["states_after_step"]]


def random_policy(seed):
    rng = np.random.default_rng(seed)
    return lambda s, t: rng.integers(3)


def pump(s, t):
    """Energy pumping: torque against θ̇₁ (action 0 for −1 while θ̇₁ > 0, else 2 for +1). The
    joint's torque turns the first link the other way, so this is what feeds it energy; torque
    with θ̇₁'s sign never reaches the goal from these starts."""
    return 0 if s[2] > 0 else 2


def wrapped(xs, i):
    """Whether angle `i` jumps by more than π between consecutive states (a wrap)."""
    return any(abs(b[i] - a[i]) > PI for a, b in zip(xs, xs[1:]))


def reset_obs_mismatch(seeds):
    """How many of the reset observation's float32 cos/sin components differ from the float64
    libm value rounded to float32 (numpy takes float32 cos/sin of the float32 reset state)."""
    env = gym.make("Acrobot-v1")
    diff = 0
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        s = env.unwrapped.state
        f64 = [math.cos(float(s[0])), math.sin(float(s[0])), math.cos(float(s[1])), math.sin(float(s[1]))]
        diff += sum(1 for a, b in zip(obs[:4], f64) if np.float32(a) != np.float32(b))
    return diff


def main():
    env = gym.make("Acrobot-v1")
    cases = []
    for seed in [0, 1, 2, 3, 42]:
        cases.append(run(env, f"reset{seed}/random", random_policy(1000 + seed), 60, seed=seed))

    hi = run(env, "bounds/high", lambda s, t: 2, 40, start=[-0.09, 2.45, 11.74, 10.12], through=True)
    lo = run(env, "bounds/low", lambda s, t: 0, 40, start=[0.15, -2.58, -12.34, -16.16], through=True)
    for case, sign in [(hi, 1.0), (lo, -1.0)]:
        xs = states(case)
        assert any(s[2] == sign * MAX_VEL_1 for s in xs), case["name"] + ": θ̇₁ never at its bound"
        assert any(s[3] == sign * MAX_VEL_2 for s in xs), case["name"] + ": θ̇₂ never at its bound"
    cases += [hi, lo]

    wrap_up = run(env, "wrap/over_pi", lambda s, t: 1, 30, start=[PI - 0.05, -PI + 0.05, 3.0, -5.0], through=True)
    wrap_down = run(env, "wrap/under_minus_pi", lambda s, t: t % 3, 30, start=[-PI + 0.02, PI - 0.01, -6.0, 8.0], through=True)
    for case in [wrap_up, wrap_down]:
        xs = states(case)
        assert wrapped(xs, 0) and wrapped(xs, 1), case["name"] + ": an angle never wrapped"
        assert all(-PI <= s[0] <= PI and -PI <= s[1] <= PI for s in xs)
    cases += [wrap_up, wrap_down]

    goal = run(env, "reset5/pump_to_goal", pump, 500, seed=5)
    assert goal["terminated_flag"][-1] and goal["rewards"][-1] == 0.0, "the pumping rule never reached the goal"
    assert not any(goal["terminated_flag"][:-1])
    cases.append(goal)

    long = run(env, "reset7/random_to_truncation", random_policy(7007), 500, seed=7)
    assert len(long["actions"]) == 500 and long["truncated_flag"][-1] and not any(long["terminated_flag"])
    assert not any(long["truncated_flag"][:-1])
    cases.append(long)

    meta = {
        "generator": "tools/record_acrobot_reference.py",
        "machine": platform.machine(),
        "python": platform.python_version(),
        "gymnasium": gym.__version__,
        "numpy": np.__version__,
        "env": "gym.make('Acrobot-v1'): book dynamics, rk4 over [0, dt], dt = 0.2, torque noise 0",
        "note": "states_after_step[t] is env.unwrapped.state after actions[t]; a case with 'reset' starts "
        "from reset(seed) (its float32 state, exact in float64), the others from init_state written into "
        "env.unwrapped.state after a reset. Random, pumping and truncation cases stop at termination or "
        "truncation; the bound and wrap cases step on through termination.",
        "reset": "reset(seed) is Generator(PCG64(SeedSequence(seed))).uniform(-0.1, 0.1, size=(4,)) in "
        "float64, rounded to float32 (checked for every reset case); its observation takes numpy's "
        "float32 cos/sin of that float32 state, which differ from libm's float64 cos/sin rounded to "
        "float32 in the count below (of 40000 components)",
        "reset_obs_trig_float32_vs_libm_rounded_mismatches_over_seeds_0_to_9999": reset_obs_mismatch(range(10000)),
    }
    json.dump({"meta": meta, "cases": cases}, sys.stdout, separators=(",", ":"))
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
