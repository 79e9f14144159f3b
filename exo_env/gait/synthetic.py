"""An analytic, exactly periodic gait-like cycle with known segment angles.

Useful to test code that consumes :class:`GaitCycle` (all derivatives are known in closed
form) and as a template for the file format. It is not measured data.
"""

from __future__ import annotations

import numpy as np

from exo_env.gait.cycle import GaitCycle

THIGH_M = 0.45
SHANK_M = 0.42
FOOT_M = 0.14
STANCE_FRACTION = 0.6


def synthetic_angles(t: np.ndarray, period_s: float) -> dict[str, np.ndarray]:
    """phi1, phi2, phi3, psi (rad) of the synthetic cycle at times ``t`` (s)."""
    w = 2 * np.pi / period_s
    phi3 = np.pi / 2 + 0.3 * np.sin(w * t)  # thigh
    psi = np.pi - 0.3 * (1 - np.cos(w * t + 1.0))  # knee, pi = extended
    phi2 = psi - np.pi + phi3  # shank
    phi1 = 2.7 + 0.2 * np.sin(w * t)  # foot
    return {"phi1": phi1, "phi2": phi2, "phi3": phi3, "psi": psi}


def synthetic_points(t: np.ndarray, period_s: float) -> dict[str, np.ndarray]:
    """hip, knee, ankle, toe (n, 2), m, of the synthetic cycle at times ``t`` (s)."""
    w = 2 * np.pi / period_s
    a = synthetic_angles(t, period_s)

    def unit(angle: np.ndarray) -> np.ndarray:
        return np.column_stack([np.cos(angle), np.sin(angle)])

    hip = np.column_stack([0.02 * np.sin(w * t), 0.92 + 0.02 * np.cos(2 * w * t)])
    knee = hip - THIGH_M * unit(a["phi3"])
    ankle = knee - SHANK_M * unit(a["phi2"])
    toe = ankle - FOOT_M * unit(a["phi1"])
    return {"hip": hip, "knee": knee, "ankle": ankle, "toe": toe}


def synthetic_cycle(
    n: int = 200, period_s: float = 1.0, mass_kg: float = 70.0, belt_speed_m_s: float = 1.0, name: str = "synthetic"
) -> GaitCycle:
    """The synthetic cycle on ``n`` uniform samples over ``period_s``: stance (a half-sine
    vertical force peaking at 1.1 body weights, braking then propulsion) over the first 60 %."""
    t = np.arange(n) * (period_s / n)
    points = synthetic_points(t, period_s)
    stance_s = STANCE_FRACTION * period_s
    s = np.clip(t / stance_s, 0.0, 1.0)
    in_stance = t < stance_s
    fy = np.where(in_stance, 1.1 * mass_kg * 9.80665 * np.sin(np.pi * s), 0.0)
    fx = np.where(in_stance, -0.15 * fy * np.cos(np.pi * s), 0.0)
    swing = (t - stance_s) / (period_s - stance_s)
    cop_x = np.where(in_stance, 0.1 - 0.3 * s, -0.2 + 0.3 * swing)
    return GaitCycle(
        name=name,
        t=t,
        **points,
        grf=np.column_stack([fx, fy]),
        cop=np.column_stack([cop_x, np.zeros(n)]),
        belt_speed_m_s=belt_speed_m_s,
        subject_mass_kg=mass_kg,
        source="synthetic analytic cycle (exo_env.gait.synthetic)",
        license="CC0-1.0",
        meta={"description": "analytic test cycle, not measured data"},
    )
