"""PD swing tracking: a non-predictive classical reference (not in the thesis; docs/RESULTS-MED.md).

Design. The reference is the model's own *uncontrolled* swing, scaled so that it lands at z_ref:

* at the first step the nominal CGB is simulated once with u = 0 from the measured state to its
  heel strike θ1 = θ1_hs,0; this gives the natural path θ2,nat as a function of the stance
  angle θ1 (θ1 rises monotonically in a swing, so it is a phase variable, and the reference does
  not depend on time: a slower swing is not punished);
* the target landing has θ1 = −θ2 = θ* with 2L sin θ* = z_ref;
* phase p = (θ1 − θ1,0)/(θ* − θ1,0); reference θ2,ref(p) = θ2,0 + k (θ2,nat(p) − θ2,0) with
  k = (−θ* − θ2,0)/(−θ1_hs,0 − θ2,0), so that θ2,ref(1) = −θ*; for p > 1 it stays at −θ*;
* u = Kp (θ2 − θ2,ref) + Kd (θ̇2 − θ̇2,ref), clipped to the torque limits (u > 0 drives θ2
  down, i.e. the foot forward; the MED cannot brake with the default limits [0, 5] N·m).

Gains: the swing leg's inertia about the hip is I = m b² (0.95 kg·m² for Table II);
Kp = I ω², Kd = 2 ζ ω I with ω = 10 rad/s and ζ = 1 by default (the best of
ω ∈ {10, 15, 25, 40, 60} at z_ref = 0.7 m; the reference is followed only late in the swing, so
the baseline undershoots). The model is used once, for the reference; in the loop the controller
is a PD on the measured state.
"""

from __future__ import annotations

import math

import numpy as np

from exo_env.med import cgb as K
from exo_env.med.controller import MedController

H_REF = 1e-3  # s, step of the reference simulation


class PdSwing(MedController):
    name = "pd-swing"

    def __init__(self, omega_rad_s: float = 10.0, zeta: float = 1.0) -> None:
        if not (0.1 <= omega_rad_s <= 200.0):
            raise ValueError(f"omega_rad_s must lie in [0.1, 200] rad/s, got {omega_rad_s!r}")
        if not (0.0 <= zeta <= 10.0):
            raise ValueError(f"zeta must lie in [0, 10], got {zeta!r}")
        self.omega, self.zeta = omega_rad_s, zeta

    def reset(self, seed, description) -> None:
        super().reset(seed, description)
        inertia = description.cgb.leg_mass_kg * description.cgb.b_m**2
        self.kp = inertia * self.omega**2
        self.kd = 2.0 * self.zeta * self.omega * inertia
        self._ref = None

    def _build_reference(self, x: np.ndarray, z_ref: float) -> None:
        xs = np.array(x, dtype=np.float64)
        A = K.new_inputs()
        A[K.A_SNEG] = float(bool(self.s_negative))
        out = np.zeros(K.O_SIZE)
        t1s, t2s = [xs[0]], [xs[1]]
        for _ in range(3000):
            status = K.advance(xs, self.P, A, H_REF, H_REF, out)
            t1s.append(xs[0])
            t2s.append(xs[1])
            if status != K.RUNNING:
                break
        t1s, t2s = np.array(t1s), np.array(t2s)
        keep = np.concatenate(([True], np.diff(t1s) > 0))  # θ1 strictly increasing for interpolation
        t1s, t2s = t1s[keep], t2s[keep]
        th_star = math.asin(min(0.999, z_ref / (2.0 * self.L)))
        t1_0, t2_0, t1_hs = t1s[0], t2s[0], t1s[-1]
        p_nat = (t1s - t1_0) / (t1_hs - t1_0)
        k = (-th_star - t2_0) / (-t1_hs - t2_0)
        self._ref = (p_nat, t2_0 + k * (t2s - t2_0), t1_0, th_star)

    def reference(self, theta1: float) -> tuple[float, float]:
        """θ2,ref (rad) and dθ2,ref/dθ1 at the stance angle θ1."""
        p_nat, t2_ref, t1_0, th_star = self._ref
        span = th_star - t1_0
        p = (theta1 - t1_0) / span
        if p >= 1.0:
            return -th_star, 0.0
        p = max(p, 0.0)
        j = min(max(int(np.searchsorted(p_nat, p)), 1), len(p_nat) - 1)
        w = (p - p_nat[j - 1]) / (p_nat[j] - p_nat[j - 1])
        slope = (t2_ref[j] - t2_ref[j - 1]) / (p_nat[j] - p_nat[j - 1]) / span
        return t2_ref[j - 1] + w * (t2_ref[j] - t2_ref[j - 1]), slope

    def torque(self, x: np.ndarray, obs: np.ndarray) -> float:
        if self._ref is None:
            self._build_reference(x, self.z_ref(obs))
        ref, slope = self.reference(x[0])
        return self.kp * (x[1] - ref) + self.kd * (x[3] - slope * x[2])
