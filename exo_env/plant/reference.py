"""Stiff reference solution of the plant equations (validation only, not for the hot loop).

Integrates the same continuous-time model as ``kernel.py`` — chamber pressures, shank angle and
rate, and the energy integrals — with SciPy's implicit Radau solver at tight tolerances. Valve
openings are evaluated exactly from the command sequence (dead time, then a linear ramp), and
the integration is split at every point where an opening starts or stops moving, so the solver
never steps across a kink. The ground reaction is taken from the data (``grf="data"``) or
omitted (``"none"``): the contact model's first-contact memory is a discrete event that a
continuous solver cannot represent faithfully.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.integrate import solve_ivp

from exo_env.plant import kernel as K
from exo_env.plant.hydraulics import (
    HYD_AREAS,
    HYD_PMIN,
    HYD_TDEAD,
    HYD_TRAMP,
    HYD_Z1MAX,
    chamber_volumes,
    hydraulic_force,
    log_specific_volume,
    orifice_flow,
)
from exo_env.plant.leg import friction_torque, shank_dynamics
from exo_env.plant.plant import Plant
from exo_env.plant.transmission import transmission

# signs of dV_i/dz1 for chambers A..D (z2 = z1/2)
_DV_SIGN = np.array([1.0, -1.0, 0.5, -0.5])


@dataclasses.dataclass
class ReferenceResult:
    """Samples at the end of every control period (row k = after command k)."""

    t: np.ndarray  # s
    shank_angle: np.ndarray  # rad
    shank_rate: np.ndarray  # rad/s
    pressures: np.ndarray  # Pa, (n, 4)
    energy_in: np.ndarray  # J, net from the supply rails (all above the tank)
    energy_drawn: np.ndarray  # J, outflow of the supply rails only
    energy_throttle: np.ndarray  # J
    energy_returned: np.ndarray  # J, into the tank (the lowest rail)
    work_on_knee: np.ndarray  # J


def simulate_reference(
    plant: Plant, S0: np.ndarray, commands: np.ndarray, rtol: float = 1e-8, atol_pa: float = 1.0
) -> ReferenceResult:
    """Integrate ``plant`` from state ``S0`` under the command sequence ``commands`` (n × 4).

    The command before the first one is the command the valves are settled on in ``S0``.
    """
    if plant.grf not in ("data", "none"):
        raise ValueError("the reference solver supports grf='data' or 'none' only")
    commands = np.asarray(commands, dtype=np.int64)
    H, rails, n_rails = plant.H, plant.rails, plant.n_rails
    y0 = S0[K.S_Y :].reshape(4, n_rails)
    prev = np.argmax(y0, axis=1)
    t_dead, t_ramp = H[HYD_TDEAD], H[HYD_TRAMP]
    if plant.dt < t_dead + t_ramp:
        raise ValueError("the reference solver assumes dt >= valve dead time + ramp")
    G, period = plant.gait.table, plant.gait.period_s
    row = np.empty(G.shape[1])
    vol = np.empty(4)
    x = np.concatenate([[S0[K.S_PHI2], S0[K.S_DPHI2]], S0[K.S_P : K.S_P + 4], np.zeros(5)])
    t = S0[K.S_T]
    out = {k: [] for k in ("t", "a", "r", "p", "ein", "egr", "eth", "eret", "w")}

    for cmd in commands:
        t_k = t

        def openings(tt: float) -> np.ndarray:
            s = min(max((tt - t_k - t_dead) / t_ramp, 0.0), 1.0)
            y = np.zeros((4, n_rails))
            for i in range(4):
                if cmd[i] == prev[i]:
                    y[i, cmd[i]] = 1.0
                else:
                    y[i, cmd[i]] = s
                    y[i, prev[i]] = 1.0 - s
            return y

        def rhs(tt: float, xs: np.ndarray) -> np.ndarray:
            phi2, dphi2 = xs[0], xs[1]
            p = np.maximum(xs[2:6], H[HYD_PMIN])
            K.gait_sample(G, tt, period, row)
            psi = math.pi + phi2 - row[K.G_PHI3]
            z1, ratio = transmission(psi, plant.T)
            # past the stroke ends the (clipped) volumes stop changing, as in the kernel
            dz1 = ratio * (dphi2 - row[K.G_DPHI3]) if 0.0 <= z1 <= H[HYD_Z1MAX] else 0.0
            chamber_volumes(z1, H, vol)
            j_eff, m_passive = shank_dynamics(
                row[K.G_PHI1], row[K.G_DPHI1], row[K.G_DDPHI1], phi2, dphi2, row[K.G_DDXK], row[K.G_DDYK], plant.L
            )
            if plant.grf == "data":
                m_grf = (row[K.G_COPX] - row[K.G_XK]) * row[K.G_FY] - (row[K.G_COPY] - row[K.G_YK]) * row[K.G_FX]
            else:
                m_grf = 0.0
            f_hyd = hydraulic_force(p, H)
            m_hyd = f_hyd * ratio
            ddphi2 = (m_hyd + friction_torque(dphi2, row[K.G_DPHI3], plant.L) + m_grf + m_passive) / j_eff
            y = openings(tt)
            dx = np.zeros_like(xs)
            dx[0], dx[1] = dphi2, ddphi2
            for i in range(4):
                q = np.array([orifice_flow(rails[j] - p[i], y[i, j], H)[0] for j in range(n_rails)])
                dvol = _DV_SIGN[i] * H[HYD_AREAS + i] * dz1
                inv_beta = log_specific_volume(p[i], H)[1]
                dx[2 + i] = (q.sum() - dvol) / (vol[i] * inv_beta)
                if xs[2 + i] <= H[HYD_PMIN] and dx[2 + i] < 0.0:
                    dx[2 + i] = 0.0  # cavitation floor, as in the kernel
                dx[6] += float(np.sum(rails[1:] * q[1:]))  # every supply rail (all above the tank)
                dx[7] += float(np.sum(np.maximum(rails[1:] * q[1:], 0.0)))
                dx[8] += float(np.sum((rails - p[i]) * q))
                dx[9] -= rails[0] * q[0]  # into the tank
            dx[10] = f_hyd * dz1
            return dx

        breaks = [t_k, t_k + t_dead, t_k + t_dead + t_ramp, t_k + plant.dt]
        for a, b in zip(breaks[:-1], breaks[1:]):
            atol = np.concatenate([[1e-10, 1e-8], np.full(4, atol_pa), np.full(5, 1e-9)])
            sol = solve_ivp(rhs, (a, b), x, method="Radau", rtol=rtol, atol=atol, max_step=2.5e-4)
            if not sol.success:
                raise RuntimeError(f"reference solver failed at t = {a:.4f} s: {sol.message}")
            x = sol.y[:, -1]
        t = t_k + plant.dt
        prev = cmd.copy()
        for key, val in zip(out, (t, x[0], x[1], x[2:6].copy(), x[6], x[7], x[8], x[9], x[10])):
            out[key].append(val)
    return ReferenceResult(
        t=np.array(out["t"]), shank_angle=np.array(out["a"]), shank_rate=np.array(out["r"]),
        pressures=np.array(out["p"]), energy_in=np.array(out["ein"]), energy_drawn=np.array(out["egr"]),
        energy_throttle=np.array(out["eth"]), energy_returned=np.array(out["eret"]), work_on_knee=np.array(out["w"]),
    )
