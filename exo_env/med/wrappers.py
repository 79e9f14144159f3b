"""Action wrappers for MedSwing-v0."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from exo_env.med import cgb as K
from exo_env.med.actuator import gimbal_rate_for_torque


class NormalizedAction(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """The action in [-1, 1] mapped linearly onto the environment's bounds (the normalised Box
    that Gymnasium's and SB3's checkers recommend for learning algorithms)."""

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.ActionWrapper.__init__(self, env)
        box = env.action_space
        self._low = box.low.astype(np.float64)
        self._half = 0.5 * (box.high.astype(np.float64) - self._low)
        self.action_space = spaces.Box(
            -np.ones(box.shape, np.float32), np.ones(box.shape, np.float32), dtype=np.float32
        )

    def action(self, action):
        a = np.asarray(action, dtype=np.float64)
        return (self._low + (a + 1.0) * self._half).astype(np.float32)


class CmgTorqueCommand(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """Torque-level control of the CMG actuator (docs/MODEL-MED.md §6): a torque request T in the
    actuator's torque limits becomes the gimbal rate γ̇ = T / (2 I_Ws Ω cos γ) at the current
    gimbal angle, clipped to the rate limit, so torque-level controllers run unchanged. Near the
    singularity the torque delivered falls short of the request (``info["torque"]``)."""

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.ActionWrapper.__init__(self, env)
        base = env.unwrapped
        if not getattr(base, "is_cmg", False):
            raise ValueError("CmgTorqueCommand needs MedSwing-v0 with actuator='cmg'")
        lo, hi = base.torque_limits
        self.action_space = spaces.Box(np.float32([lo]), np.float32([hi]), dtype=np.float32)

    def action(self, action):
        base = self.env.unwrapped
        t = float(np.clip(np.asarray(action, dtype=np.float64).reshape(-1)[0], *base.torque_limits))
        rate = gimbal_rate_for_torque(t, float(base._A[K.A_GAMMA]), base.actuator)
        return np.array([rate], dtype=np.float32)


class DiscreteTorque(gym.ActionWrapper, gym.utils.RecordConstructorArgs):
    """``Discrete(levels)`` actions: torque (or gimbal-rate) levels equally spaced over the
    environment's action bounds, level 0 the lower bound, for algorithms that need a finite set."""

    def __init__(self, env: gym.Env, levels: int = 11) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, levels=levels)
        gym.ActionWrapper.__init__(self, env)
        if not isinstance(levels, int) or not 2 <= levels <= 1001:
            raise ValueError(f"levels must be an integer in [2, 1001], got {levels!r}")
        box = env.action_space
        self.values = np.linspace(float(box.low[0]), float(box.high[0]), levels).astype(np.float32)
        self.action_space = spaces.Discrete(levels)

    def action(self, action):
        return self.values[int(action)].reshape(1)
