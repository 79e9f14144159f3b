"""Relations between the CGB's exact and linear outputs (docs/MODEL-MED.md §5)."""

from __future__ import annotations

import math


def z_exact(theta1: float, theta2: float, leg_length_m: float = 1.0) -> float:
    """Ankle-to-ankle distance z = L sin θ1 - L sin θ2, m (Eq. 45, exact by Eqs. 4-5)."""
    return leg_length_m * (math.sin(theta1) - math.sin(theta2))


def z_ref_linear(z_ref_m: float, leg_length_m: float = 1.0) -> float:
    """Reference for the linear output C x̄ = L (θ1 - θ2): at heel strike θ1 = -θ2, so the exact
    z = 2L sin θ corresponds to 2L asin(z / 2L) (thesis code mldController.m; §9 item 16)."""
    return 2.0 * leg_length_m * math.asin(z_ref_m / (2.0 * leg_length_m))
