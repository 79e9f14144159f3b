"""The prescribed motion the plant runs on: a gait cycle turned into the kernel's table.

The thigh (φ3), the knee point (x_K, y_K), the hip x and the foot angle φ1 are prescribed by the
gait data; the shank angle φ2 is simulated and its data value is the reference φ2*. The table
also carries the inverse-dynamics reference knee torque (Eq. 3.59 re-derived, measured GRF) and
the GRF knee moment of the data, so the environment can report both beside the simulation.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from exo_env.gait import GaitCycle
from exo_env.plant import kernel as K
from exo_env.plant.leg import LegParams, inverse_dynamics, knee_moment_of_grf


@dataclasses.dataclass(frozen=True)
class GaitTable:
    """The kernel's view of one gait cycle (``table`` columns: ``kernel.G_*``)."""

    table: np.ndarray
    period_s: float
    belt_speed_m_s: float
    name: str

    def sample(self, t: float | np.ndarray) -> np.ndarray:
        """Rows of the table linearly interpolated at time(s) t [s] (periodic)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((len(t), K.G_SIZE))
        for i, ti in enumerate(t):
            K.gait_sample(self.table, float(ti), self.period_s, out[i])
        return out


def build_gait_table(gait: GaitCycle, leg: LegParams, time_scale: float = 1.0) -> GaitTable:
    """Build the kernel table of ``gait`` for the leg ``leg``.

    ``time_scale`` > 1 slows the cycle down (cadence / time_scale): positions are unchanged,
    rates divide by the scale and accelerations by its square; the reference torque is
    recomputed for the new accelerations.
    """
    if not np.isfinite(time_scale) or time_scale <= 0:
        raise ValueError(f"time_scale must be a positive number, got {time_scale!r}")
    ang = gait.segment_angles()

    def d(x: np.ndarray, order: int) -> np.ndarray:
        return gait.derivative(x, order) / time_scale**order

    phi1, phi2, phi3 = ang["phi1"], ang["phi2"], ang["phi3"]
    knee = gait.knee
    G = np.zeros((gait.n_samples, K.G_SIZE))
    G[:, K.G_PHI1], G[:, K.G_DPHI1], G[:, K.G_DDPHI1] = phi1, d(phi1, 1), d(phi1, 2)
    G[:, K.G_PHI2], G[:, K.G_DPHI2], G[:, K.G_DDPHI2] = phi2, d(phi2, 1), d(phi2, 2)
    G[:, K.G_PHI3], G[:, K.G_DPHI3] = phi3, d(phi3, 1)
    G[:, K.G_XK], G[:, K.G_YK] = knee[:, 0], knee[:, 1]
    G[:, K.G_DXK], G[:, K.G_DYK] = d(knee[:, 0], 1), d(knee[:, 1], 1)
    G[:, K.G_DDXK], G[:, K.G_DDYK] = d(knee[:, 0], 2), d(knee[:, 1], 2)
    G[:, K.G_XH] = gait.hip[:, 0]
    G[:, K.G_FX], G[:, K.G_FY] = gait.grf[:, 0], gait.grf[:, 1]
    G[:, K.G_COPX], G[:, K.G_COPY] = gait.cop[:, 0], gait.cop[:, 1]
    m_grf = knee_moment_of_grf(gait.cop[:, 0], gait.cop[:, 1], knee[:, 0], knee[:, 1], gait.grf[:, 0], gait.grf[:, 1])
    G[:, K.G_MGRF] = m_grf
    G[:, K.G_MKNEE] = inverse_dynamics(
        phi1,
        G[:, K.G_DPHI1],
        G[:, K.G_DDPHI1],
        phi2,
        G[:, K.G_DPHI2],
        G[:, K.G_DDPHI2],
        G[:, K.G_DDXK],
        G[:, K.G_DDYK],
        m_grf,
        leg.to_array(),
    )
    if not np.all(np.isfinite(G)):
        raise ValueError(f"gait '{gait.name}': the derived table contains non-finite values")
    # The stance foot moves with the belt, so a slower cycle implies a slower belt.
    return GaitTable(
        table=G, period_s=gait.period_s * time_scale, belt_speed_m_s=gait.belt_speed_m_s / time_scale, name=gait.name
    )
