"""Action-space wrappers for KneeExo-v0."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class ForceLevelActions(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """``Discrete(n_rails**4)`` actions: the index of a force level, sorted by steady-state
    force (0 = lowest), instead of the four valve commands.

    ``env.unwrapped.plant.levels`` holds the forces and the valve command of every level.
    """

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.ActionWrapper.__init__(self, env)
        levels = env.unwrapped.plant.levels
        self._commands = levels.commands.astype(np.int64)
        self.forces_n = levels.forces_n.copy()
        self.action_space = spaces.Discrete(levels.n_levels)

    def action(self, action: int) -> np.ndarray:
        a = np.asarray(action)
        if a.ndim != 0 or not (np.issubdtype(a.dtype, np.integer) or float(a) == int(a)):
            raise ValueError(f"force level must be one integer, got {action!r}")
        k = int(a)
        if not 0 <= k < len(self._commands):
            raise ValueError(f"force level must lie in [0, {len(self._commands) - 1}], got {action!r}")
        return self._commands[k]
