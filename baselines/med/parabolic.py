"""Constant-torque shooting with parabolic interpolation (thesis Algorithm 2, §IV-D), applied to
the internal CGB model and re-solved every control period.

One decision variable, a constant torque u_con for the rest of the swing. The model is simulated
from the measured state to its (event-located) heel strike, and

    J2(u_con) = (ẑ(x, u_con) − z_ref)²                                             (12)

is minimised by successive parabolic interpolation: evaluate J2 at three inputs; then fit a
parabola through the last three points, evaluate J2 at its vertex (clipped to the torque
bounds), and stop when J2 < 10⁻⁸ m² (0.1 mm; the thesis says "1 mm", docs/MODEL-MED.md §8 item 9).
"""

from __future__ import annotations

import math

import numpy as np

from exo_env.med import cgb as K
from exo_env.med.controller import MedController

J2_TOL = 1e-8  # m², stop criterion of Algorithm 2
MAX_EVALUATIONS = 15  # hard stop (check B5 of docs/RESULTS-MED.md)
H_MODEL = 1e-3  # s, the model's RK4 step: the plant's substep, so that plant = model is exact


def landing_distance(x: np.ndarray, P: np.ndarray, u: float, s_negative: bool, t_max: float = 2.0) -> float:
    """z at the model's heel strike under a constant torque u (N·m) from state x, m; a fall or a
    swing without heel strike counts as z = 0 (as the environment charges it)."""
    status, xe, _ = K.swing(x, P, u, t_max=t_max, h=H_MODEL, s_negative=s_negative)
    if status != K.HEEL_STRIKE:
        return 0.0
    return P[4] * (math.sin(xe[0]) - math.sin(xe[1]))


def parabolic_search(
    j2,
    u_lo: float,
    u_hi: float,
    start: tuple[float, float, float] | None = None,
    tol: float = J2_TOL,
    max_evaluations: int = MAX_EVALUATIONS,
    points: str = "best",
) -> tuple[float, float, int]:
    """Algorithm 2 on a scalar cost ``j2(u)`` over [u_lo, u_hi]: returns (u, J2(u), evaluations).

    ``start``: the three first inputs (default: both bounds and the midpoint). A concave or
    degenerate parabola, or a vertex clipped onto a bound already evaluated, stops the search at
    the best point so far (then J2 stays above ``tol``: the target is unreachable). A vertex on an
    interior input already evaluated is moved off it by 0.1 % of the range.

    ``points``: ``"last"`` fits the last three evaluations (the thesis's wording), ``"best"``
    the three with the lowest J2 (a standard safeguard: near the torque bounds, where z(u) bends
    most, it saves up to 4 evaluations; measured in docs/RESULTS-MED.md)."""
    if points not in ("last", "best"):
        raise ValueError(f"points must be 'last' or 'best', got {points!r}")
    us = list(start) if start is not None else [u_lo, 0.5 * (u_lo + u_hi), u_hi]
    js = []
    for u in us:
        js.append(j2(u))
        if js[-1] < tol:
            return u, js[-1], len(js)
    while len(js) < max_evaluations:
        pick = sorted(range(len(js)), key=js.__getitem__)[:3] if points == "best" else range(len(js) - 3, len(js))
        su, sj = [us[i] for i in pick], [js[i] for i in pick]
        (u1, u2, u3), (j1, j2_, j3) = su, sj
        # vertex of the parabola through three points (Brent's formula)
        num = (u2 - u1) ** 2 * (j2_ - j3) - (u2 - u3) ** 2 * (j2_ - j1)
        den = (u2 - u1) * (j2_ - j3) - (u2 - u3) * (j2_ - j1)
        curvature = (
            ((j3 - j2_) / (u3 - u2) - (j2_ - j1) / (u2 - u1)) / (u3 - u1) if u3 != u1 and u3 != u2 and u2 != u1 else 0.0
        )
        if den == 0.0 or curvature <= 0.0:
            break
        u = min(u_hi, max(u_lo, u2 - 0.5 * num / den))
        near = [v for v in su if abs(u - v) < 1e-9 * (u_hi - u_lo)]
        if near:
            # the vertex repeats an input whose J2 is not small (a symmetric fit around a
            # non-quadratic J2): step off it towards the lower of the outer points
            v = near[0]
            outer = [(jj, uu) for uu, jj in zip(su, sj) if uu != v]
            side = math.copysign(1.0, min(outer)[1] - v)
            u = min(u_hi, max(u_lo, v + side * 1e-3 * (u_hi - u_lo)))
            if any(abs(u - w) < 1e-12 for w in su):
                break
        us.append(u)
        js.append(j2(u))
        if js[-1] < tol:
            break
    k = int(np.argmin(js))
    return us[k], js[k], len(js)


class Parabolic(MedController):
    """Algorithm 2 on the nominal CGB, re-solved every step; warm-started around the previous
    solution after the first step (the first call starts from the bounds and the midpoint)."""

    name = "parabolic"

    def __init__(self, warm_start: bool = True, tol: float = 1e-10) -> None:
        # closed loop: 10⁻¹⁰ m² (0.01 mm) rather than the thesis's 10⁻⁸, because a re-solve that
        # stops at the first input below the tolerance lets the landing drift within it
        if not (0.0 < tol <= 1e-4):
            raise ValueError(f"tol must lie in (0, 1e-4] m², got {tol!r}")
        self.warm_start, self.tol = warm_start, tol

    def reset(self, seed, description) -> None:
        super().reset(seed, description)
        self.u_prev: float | None = None
        self.evaluations: list[int] = []

    def torque(self, x: np.ndarray, obs: np.ndarray) -> float:
        z_ref = self.z_ref(obs)
        s_neg = bool(self.s_negative)

        def j2(u: float) -> float:
            return (landing_distance(x, self.P, u, s_neg) - z_ref) ** 2

        start = None
        if self.warm_start and self.u_prev is not None:
            d = 0.05 * (self.u_max - self.u_min)
            c = min(self.u_max - d, max(self.u_min + d, self.u_prev))
            start = (c, c - d, c + d)
        u, _, n = parabolic_search(j2, self.u_min, self.u_max, start, tol=self.tol)
        self.evaluations.append(n)
        self.u_prev = u
        return u
