"""Force-level actions for a vectorised KneeExo-v0 (the ``ForceLevelActions`` mapping as a VecEnv wrapper)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnvWrapper


def force_level_commands(venv: Any) -> np.ndarray:
    """The valve command of every force level (n_levels, 4), sorted by steady-state force,
    read from sub-environment 0 of a ``KneeExoVecEnv`` (all sub-environments share it)."""
    env = venv.envs[0]
    return env.unwrapped.plant.levels.commands.astype(np.int64).copy()


class VecForceLevelActions(VecEnvWrapper):
    """``Discrete(n_levels)`` actions (level index, 0 = lowest force) for a ``KneeExoVecEnv``;
    each index is mapped to its 4 rail indices before the step."""

    def __init__(self, venv: Any) -> None:
        self.commands = force_level_commands(venv)
        super().__init__(venv, action_space=spaces.Discrete(len(self.commands)))

    def step_async(self, actions: np.ndarray) -> None:
        a = np.asarray(actions).reshape(-1)
        if a.shape[0] != self.num_envs or not np.issubdtype(a.dtype, np.integer) and not np.all(a == np.round(a)):
            raise ValueError(f"expected {self.num_envs} integer force levels, got {actions!r}")
        k = a.astype(np.int64)
        if k.min() < 0 or k.max() >= len(self.commands):
            raise ValueError(f"force levels must lie in [0, {len(self.commands) - 1}], got {actions!r}")
        self.venv.step_async(self.commands[k])

    def reset(self) -> np.ndarray:
        return self.venv.reset()

    def step_wait(self):
        return self.venv.step_wait()
