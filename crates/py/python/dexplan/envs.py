"""Gymnasium environments of dexplan (needs ``pip install gymnasium``).

``dexplan/LegoInsert-v0``: the Lego-brick insertion of thesis ch. 10.4 (a
UR5-class arm pushes a 2x2 brick into a socket with 0.1 mm clearance). Actions
are Cartesian tool velocities in [-1, 1]^3 (30 mm/s at 1); observations are the
peg tip relative to the nominal target (mm) and the wrist force/torque (per
10 N and per 0.5 N m), 9 values clamped to [-10, 10]; the reward is the
thesis cost's negative, -(1e-4 ||a|| + ||FK(s) - p_tgt|| in cm); an episode
terminates when the brick is inserted to depth and truncates after 200
control steps (1 s). Pass ``variant=`` to ``gymnasium.make`` for the
adaptability variants (see :mod:`dexplan.assembly`).

>>> import gymnasium, dexplan.envs
>>> env = gymnasium.make("dexplan/LegoInsert-v0")
>>> obs, info = env.reset(seed=0)
>>> obs.shape
(9,)
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError:  # pragma: no cover - exercised only without gymnasium
    raise ImportError("dexplan.envs needs gymnasium: pip install gymnasium") from None

from dexplan._dexplan import InsertionEnv

__all__ = ["LegoInsertEnv", "InsertionEnv"]


class LegoInsertEnv(gymnasium.Env):  # type: ignore[misc]
    """Gymnasium wrapper of :class:`dexplan.envs.InsertionEnv`."""

    metadata = {"render_modes": []}

    def __init__(self, variant: str = "nominal", arm: str = "ur5", task: str = "lego-2x2") -> None:
        self._env = InsertionEnv(task, variant, arm)
        self.observation_space = spaces.Box(-10.0, 10.0, shape=(self._env.obs_dim,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self._env.act_dim,), dtype=np.float32)
        self._seed: Optional[int] = None
        self._episode = 0

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._seed, self._episode = seed, 0
        base = int(self.np_random.integers(0, 2**62)) if self._seed is None else self._seed
        obs = self._env.reset(base + self._episode)
        self._episode += 1
        return obs, {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        obs, reward, terminated, truncated, info = self._env.step(a.tolist())
        return obs, float(reward), bool(terminated), bool(truncated), info


gymnasium.register(id="dexplan/LegoInsert-v0", entry_point="dexplan.envs:LegoInsertEnv")
