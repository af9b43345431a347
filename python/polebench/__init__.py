"""polebench from Python: CartPole-v1 stepped by polebench's bit-exact Rust plant.

- ``CartPoleEnv``: a ``gymnasium.Env``, registered as ``polebench/CartPole-v1``.
- ``VectorCartPole``: a ``gymnasium.vector.VectorEnv`` stepping the whole batch in one Rust call
  (NEXT_STEP autoreset, gymnasium 1.x's default); ``gym.make_vec("polebench/CartPole-v1", n,
  vectorization_mode="vector_entry_point")`` builds it too.
- ``lqr(Q, R)``: the LQR baseline from polebench's Riccati recursion.
- ``load_policy(path)``: a polebench ``.safetensors`` checkpoint as a callable on ``(n, 4)`` float32
  observations.
- ``profile(policy)``: critical θ̇₀ / ẋ₀ / θ₀, widened-start failures and the region of attraction
  of any Python policy (or checkpoint), measured as ``polebench compare`` measures them, with
  episodes batched across one policy call per time step; ``profile(policy, plant="pendulum")``
  (or ``"acrobot"``, ``"double-cartpole"``) gives the row ``polebench plants`` writes for it.
- ``PendulumEnv`` / ``VectorPendulum`` (``polebench/Pendulum-v1``), ``AcrobotEnv`` /
  ``VectorAcrobot`` (``polebench/Acrobot-v1``), bit-exact with gymnasium 1.4's, and
  ``DoubleCartPoleEnv`` / ``VectorDoubleCartPole`` (``polebench/DoubleCartPole-v0``, discrete, or
  ``continuous=True``): the further plants, each vector environment one Rust call per step.
- ``polebench.sb3.SB3VecEnv``: the vector environment for Stable-Baselines3.
"""

from gymnasium.envs.registration import register, registry

from ._core import Policy, __version__, load_policy
from .acrobot import AcrobotEnv, VectorAcrobot
from .double_cartpole import DoubleCartPoleEnv, VectorDoubleCartPole
from .env import CartPoleEnv
from .lqr import LqrResult, lqr
from .pendulum import PendulumEnv, VectorPendulum
from .plant_profile import PlantProfile
from .profile import Profile, profile
from .vector import VectorCartPole

__all__ = [
    "CartPoleEnv",
    "VectorCartPole",
    "PendulumEnv",
    "VectorPendulum",
    "AcrobotEnv",
    "VectorAcrobot",
    "DoubleCartPoleEnv",
    "VectorDoubleCartPole",
    "LqrResult",
    "lqr",
    "Policy",
    "load_policy",
    "Profile",
    "PlantProfile",
    "profile",
    "__version__",
]

ENV_ID = "polebench/CartPole-v1"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="polebench.env:registered_env",
        vector_entry_point="polebench.vector:VectorCartPole",
        max_episode_steps=500,
        reward_threshold=475.0,
    )

# The further plants: (id, module, vector class, max_episode_steps, reward_threshold), each with gymnasium's
# own limits where it has a counterpart.
PLANT_IDS = [
    ("polebench/Pendulum-v1", "pendulum", "VectorPendulum", 200, None),
    ("polebench/Acrobot-v1", "acrobot", "VectorAcrobot", 500, -100.0),
    ("polebench/DoubleCartPole-v0", "double_cartpole", "VectorDoubleCartPole", 500, None),
]

for _id, _module, _vector, _steps, _threshold in PLANT_IDS:
    if _id not in registry:
        register(
            id=_id,
            entry_point=f"polebench.{_module}:registered_env",
            vector_entry_point=f"polebench.{_module}:{_vector}",
            max_episode_steps=_steps,
            reward_threshold=_threshold,
        )
