"""What every MedSwing-v0 controller shares: the nominal model from the description, the
observation layout, the heel-strike bookkeeping and the torque → action conversion (the
environment's controller interface: the baselines and the trained agents both build on it).

Controllers compute a MED *torque* (N·m, thesis sign: u > 0 lengthens the step). With the CMG
actuator the action is a gimbal rate; :meth:`MedController.action` converts, so every
controller runs on either actuator (action-agnostic).
"""

from __future__ import annotations

import math

import numpy as np

from exo_env.med.actuator import gimbal_rate_for_torque
from exo_env.med.env import MedEnvDescription
from exo_env.med.params import cgb_array


class MedController:
    """Base class: ``reset(seed, description)`` once per episode, ``act(obs)`` every step.

    Subclasses implement :meth:`torque` (N·m) from the measured CGB state x = [θ1, θ2, θ̇1, θ̇2]
    and the observation. ``self.s_negative`` says whether s = θ1 + θ2 has been seen negative in
    this swing: the plant's heel strike is the first upward crossing of s after that
    (docs/MODEL-MED.md §3), so a model prediction started now must know it.
    """

    name = "med"

    def reset(self, seed: int | None, description: MedEnvDescription) -> None:
        self.description = description
        self.P = cgb_array(description.cgb)
        self.L = description.cgb.leg_length_m
        self.dt = description.dt
        self.u_min, self.u_max = (float(v) for v in description.torque_limits)
        names = description.observation_names
        self._i = {n: names.index(n) for n in names}
        self.is_cmg = description.actuator.kind == "cmg"
        self.s_negative: bool | None = None
        self.steps = 0

    def torque(self, x: np.ndarray, obs: np.ndarray) -> float:  # pragma: no cover - interface
        raise NotImplementedError

    def act(self, obs: np.ndarray) -> np.ndarray:
        o = np.asarray(obs, dtype=np.float64)
        i = self._i
        x = np.array([o[i["theta1"]], o[i["theta2"]], o[i["theta1_rate"]], o[i["theta2_rate"]]])
        s = x[0] + x[1]
        self.s_negative = bool(s < 0.0) or bool(self.s_negative)
        if o[i["prosthetic_swing"]] < 0.5:
            u = 0.0
        else:
            u = min(self.u_max, max(self.u_min, float(self.torque(x, o))))
        self.steps += 1
        return self.action(u, o)

    def action(self, torque_nm: float, obs: np.ndarray) -> np.ndarray:
        """The env action for a torque: the torque itself, or the CMG gimbal rate that gives it."""
        if self.is_cmg:
            gamma = float(obs[self._i["gimbal_angle"]])
            return np.array([gimbal_rate_for_torque(torque_nm, gamma, self.description.actuator)], np.float32)
        return np.array([torque_nm], np.float32)

    def z_ref(self, obs: np.ndarray) -> float:
        return float(obs[self._i["z_ref"]])


def z_of(x: np.ndarray, L: float) -> float:
    """Ankle-to-ankle distance L (sin θ1 − sin θ2), m (Eq. 45, exact)."""
    return L * (math.sin(x[0]) - math.sin(x[1]))
