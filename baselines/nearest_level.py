"""Feed-forward + PD with the nearest force level: the simplest sensible valve controller.

Torque demand = inverse-dynamics reference torque (from the observation) + knee-friction
compensation + PD on the measured shank-angle error; divided by the measured dz1/dψ it becomes
a force demand, and the valve command is the force level nearest to it (FSA1 with W = 0).
"""

from __future__ import annotations

import numpy as np

from exo_env.env import EnvDescription


class NearestLevelController:
    """``act(obs)`` -> valve command (4 rail indices)."""

    name = "nearest-level"

    def __init__(self, kp_nm_rad: float = 106.2, kd_nms_rad: float = 29.5) -> None:
        self.kp = kp_nm_rad
        self.kd = kd_nms_rad
        self.desc: EnvDescription | None = None

    def reset(self, seed: int | None, description: EnvDescription) -> None:
        self.desc = description
        names = description.observation_names
        self._i = {n: names.index(n) for n in names}
        self._forces = description.force_levels.forces_n
        self._commands = description.force_levels.commands
        self._beta = description.leg.knee_friction_nms

    def act(self, obs: np.ndarray) -> np.ndarray:
        i = self._i
        e = obs[i["shank_angle_ref"]] - obs[i["shank_angle"]]
        de = obs[i["shank_rate_ref"]] - obs[i["shank_rate"]]
        # +M acts in +ψ and hence +φ2: a positive angle error asks for more torque
        torque = obs[i["knee_torque_ref"]] + self.kp * e + self.kd * de
        torque += self._beta * obs[i["knee_rate_ref"]]  # compensate the knee friction -β_eq ψ̇
        force = torque / max(float(obs[i["transmission_ratio"]]), 1e-6)
        return self._commands[int(np.argmin(np.abs(self._forces - force)))].copy()
