"""The MED as a direct torque source or a scissor pair of control-moment gyroscopes (Eqs. 13-19).

Scissor pair (thesis Appendix A): two CMGs with flywheel inertia I_Ws spinning at Ω, gimballed
in opposite senses by γ, give a free moment along the sagittal axis

    T_sci = 2 I_Ws Ω cos(γ) γ̇,   γ̇ = u_cmg                                    (14, 15)
    H_max = 2 I_Ws Ω,   H_rem = 2 I_Ws Ω (1 - sin γ)                              (17, 18)

so the torque vanishes at the singularity γ = ±π/2, and ∫T dt from γ = 0 equals H_max sin γ:
the momentum budget. Gyroscopic terms from the leg's own rotation are neglected (Ω ≫ leg rates).
Inside the plant's integration the gimbal rate is held over each control period and each
substep applies the exact mean torque H_max (sin γ_end - sin γ_start) / h, so the budget holds
to rounding (test A6). All CMG numbers are assumptions (``configs/med/actuator/cmg_default.yaml``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from exo_env.med.params import ActuatorParams


def scissor_torque(gamma_rad: float, gamma_rate_rad_s: float, h_max: float) -> float:
    """T_sci = H_max cos γ γ̇, N·m (Eq. 14, H_max = 2 I_Ws Ω in N·m·s)."""
    return h_max * math.cos(gamma_rad) * gamma_rate_rad_s


def momentum_remaining(gamma_rad: float, h_max: float) -> float:
    """H_rem = H_max (1 - sin γ), N·m·s (Eq. 18)."""
    return h_max * (1.0 - math.sin(gamma_rad))


def available_torque(gamma_rad: float, p: ActuatorParams) -> float:
    """Largest torque magnitude the pair can give now, H_max |cos γ| γ̇_max, N·m (0 at γ = ±π/2)."""
    return p.h_max * abs(math.cos(gamma_rad)) * p.gimbal_rate_max_rad_s


def gimbal_rate_for_torque(torque_nm: float, gamma_rad: float, p: ActuatorParams) -> float:
    """The gimbal rate that gives ``torque_nm`` at γ, clipped to the rate limit, rad/s.

    At the singularity (cos γ = 0) no rate gives torque; the limit in the requested direction is
    returned, which moves γ through the singularity (the torque then reverses)."""
    c = p.h_max * math.cos(gamma_rad)
    lim = p.gimbal_rate_max_rad_s
    if c == 0.0:
        return math.copysign(lim, torque_nm) if torque_nm else 0.0
    return min(lim, max(-lim, torque_nm / c))


def budget_feasible(torques_nm: Sequence[float], dt_s: float, gamma_rad: float, p: ActuatorParams) -> bool:
    """Eq. 19 with the sum over the N inputs k = 0..N-1 (docs/MODEL-MED.md §8 item 21):
    Σ T(k) dt ≤ H_rem(γ)."""
    return float(np.sum(np.asarray(torques_nm, dtype=np.float64)) * dt_s) <= momentum_remaining(gamma_rad, p.h_max)
