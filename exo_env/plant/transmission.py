"""Guide-groove transmission from the knee angle ψ to the piston positions z1, z2 (docs/MODEL.md §3).

The thesis (§1.5, Fig. 1.7) gives only the shape of the curve: the ratio dz1/dψ is high where
the knee is nearly straight (ψ ∈ [155°, 180°], where the stance torque peaks; 0.09 m/rad at the
design point, Eq. 4.5) and low in deep flexion. Decision: a logistic step between two ratios,

    dz1/dψ(ψ) = r_lo + (r_hi - r_lo) σ((ψ - ψ_t)/w),         σ(x) = 1/(1 + e^-x),

whose integral is closed-form (a softplus), so z1(ψ) is exact and monotone:

    z1(ψ) = z1,max/2 + G(ψ) - G(ψ_c),   G(ψ) = r_lo ψ + (r_hi - r_lo) w ln(1 + e^((ψ-ψ_t)/w)).

ψ_c is the knee angle at mid-stroke. ``z2 = z1/2`` (Eq. 3.6: dz1/dψ = 2 dz2/dψ) and
z2,max = z1,max/2, so both pistons reach their ends together. The defaults keep the embedded
gait (ψ ≈ 108°–186°) inside the stroke with a few millimetres to spare at each end.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from exo_env.params import ParamGroup, config_path, param
from exo_env.plant.jit import hot_njit


@dataclasses.dataclass(frozen=True)
class TransmissionParams(ParamGroup):
    """Shape of the guide-groove transmission curve dz1/dψ(ψ)."""

    ratio_low_m_rad: float = param(
        0.04, unit="m/rad", doc="r_lo: dz1/dψ in deep flexion", low=0.0, low_open=True, high=0.5
    )
    ratio_high_m_rad: float = param(
        0.09, unit="m/rad", doc="r_hi: dz1/dψ near full extension", low=0.0, low_open=True, high=0.5
    )
    transition_knee_angle_deg: float = param(
        155.0, unit="deg", doc="ψ_t: knee angle at the middle of the ratio step", low=60.0, high=200.0
    )
    transition_width_deg: float = param(3.0, unit="deg", doc="w: width of the ratio step", low=0.1, high=60.0)
    mid_stroke_knee_angle_deg: float = param(
        160.0, unit="deg", doc="ψ_c: knee angle at which z1 = z1,max/2", low=60.0, high=200.0
    )

    @classmethod
    def load(cls, name_or_path: str = "default") -> TransmissionParams:
        """Load ``configs/transmission/NAME.yaml`` or a path to such a file."""
        return cls.from_yaml(config_path("transmission", name_or_path, "transmission"))

    def to_array(self, stroke_ab_m: float) -> np.ndarray:
        """[r_lo, r_hi, ψ_t, w, z1 offset] for the compiled kernel (angles in rad)."""
        r_lo, r_hi = self.ratio_low_m_rad, self.ratio_high_m_rad
        psi_t = math.radians(self.transition_knee_angle_deg)
        w = math.radians(self.transition_width_deg)
        psi_c = math.radians(self.mid_stroke_knee_angle_deg)
        offset = 0.5 * stroke_ab_m - _softplus_integral(psi_c, r_lo, r_hi, psi_t, w)
        return np.array([r_lo, r_hi, psi_t, w, offset])


@hot_njit
def _softplus_integral(psi: float, r_lo: float, r_hi: float, psi_t: float, w: float) -> float:
    x = (psi - psi_t) / w
    softplus = x + math.log1p(math.exp(-x)) if x > 0.0 else math.log1p(math.exp(x))
    return r_lo * psi + (r_hi - r_lo) * w * softplus


@hot_njit
def transmission(psi: float, T: np.ndarray) -> tuple[float, float]:
    """(z1 [m], dz1/dψ [m/rad]) at knee angle ψ [rad]."""
    r_lo, r_hi, psi_t, w, offset = T[0], T[1], T[2], T[3], T[4]
    x = (psi - psi_t) / w
    sig = 1.0 / (1.0 + math.exp(-x)) if x > -50.0 else 0.0
    return offset + _softplus_integral(psi, r_lo, r_hi, psi_t, w), r_lo + (r_hi - r_lo) * sig


def transmission_np(psi: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised (z1, dz1/dψ) over an array of knee angles [rad]."""
    psi = np.asarray(psi, dtype=float)
    z = np.empty_like(psi)
    r = np.empty_like(psi)
    for i, v in np.ndenumerate(psi):
        z[i], r[i] = transmission(float(v), T)
    return z, r
