"""The thesis's two baselines (§IV-E): no torque, and the maximum torque for the whole swing."""

from __future__ import annotations

import numpy as np

from exo_env.med.controller import MedController


class ZeroTorque(MedController):
    """u ≡ 0 (thesis H5: the uncontrolled swing)."""

    name = "zero"

    def torque(self, x: np.ndarray, obs: np.ndarray) -> float:
        return 0.0


class MaxTorque(MedController):
    """u ≡ upper torque limit, 5 N·m by default (thesis H6)."""

    name = "max"

    def torque(self, x: np.ndarray, obs: np.ndarray) -> float:
        return self.u_max
