"""Stiff reference solution of the plant equations (validation only, not for the hot loop).

Integrates the continuous-time model of ``kernel.py`` — chamber pressures, shank angle and
rate, and the energy integrals — with SciPy's implicit Radau solver at tight tolerances. Valve
openings are evaluated exactly from the command sequence (dead time, then a linear ramp), and
the integration is split at every point where an opening starts or stops moving, so the solver
never steps across a kink. The ground reaction is taken from the data (``grf="data"``) or
omitted (``"none"``): the contact model's first-contact memory is a discrete event that a
continuous solver cannot represent faithfully.

The model is written out here a second time, from its equations (``docs/MODEL.md``), and shares
no physics function with the kernel: constants come from the parameter dataclasses, not from the
kernel's packed arrays, and each equation takes a different form from the kernel's, so that an
error in either shows as a difference in ``tests/test_integrator.py``:

* orifice flow (Eq. 3.2 with the laminar cubic below p_tr), chamber volumes and the actuator
  force (Eq. 3.8) from their formulas;
* pressures in the form ``dp/dt = β(p)/V (Q - dV/dt)`` (Eq. 3.1) with β(p) in the rational form
  of Eq. 3.3 (the kernel steps ``ln v(p)`` with a tabulated fluid model);
* the transmission from the closed-form integral of the logistic ratio;
* the leg from the Newton–Euler moment balance of foot + shank about the moving knee point
  (the kernel uses the Lagrangian mass matrix of ``leg.py``);
* the gait table by its own periodic linear interpolation.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
from scipy.integrate import solve_ivp

from exo_env.plant import kernel as K
from exo_env.plant.hydraulics import HydraulicParams
from exo_env.plant.leg import LegParams
from exo_env.plant.plant import Plant
from exo_env.plant.transmission import TransmissionParams

_BAR = 1.0e5  # Pa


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


# ---------------------------------------------------------------------------------------------
# The model's equations, one function each (scalar floats, SI units)
# ---------------------------------------------------------------------------------------------
class Hydraulics:
    """Orifices, chambers, fluid and force of ``HydraulicParams``, written from Eq. 3.1–3.3, 3.8."""

    def __init__(self, hp: HydraulicParams) -> None:
        self.rails = np.array(hp.rail_pressures_bar, dtype=float) * _BAR
        self.q_nom = hp.nominal_flow_l_min * 1e-3 / 60.0  # m³/s
        self.p_nom = hp.nominal_pressure_drop_bar * _BAR
        self.p_tr = hp.laminar_transition_bar * _BAR
        self.areas = (hp.area_a_m2, hp.area_b_m2, hp.area_c_m2, hp.area_d_m2)
        self.z1_max, self.z2_max, self.v0 = hp.stroke_ab_m, hp.stroke_cd_m, hp.dead_volume_m3
        self.alpha, self.kappa, self.s_beta = hp.air_content, hp.polytropic_exponent, hp.bulk_modulus_slope
        self.beta0, self.p0 = hp.bulk_modulus_bar * _BAR, hp.reference_pressure_bar * _BAR
        self.p_min = hp.min_pressure_bar * _BAR
        self.t_dead, self.t_ramp = hp.valve_dead_time_s, hp.valve_ramp_time_s

    def flow(self, dp: float, opening: float) -> float:
        """Q [m³/s] into a chamber through one valve for the drop ``dp`` = p_rail - p [Pa]:
        ``y Q_nom sqrt(|Δp|/p_nom) sign(Δp)``, and below p_tr the odd cubic
        ``y Q_nom/sqrt(p_nom) ((5/4) Δp/sqrt(p_tr) - (1/4) Δp³/p_tr^(5/2))``."""
        if opening <= 0.0:
            return 0.0
        if abs(dp) >= self.p_tr:
            return opening * self.q_nom * math.copysign(math.sqrt(abs(dp) / self.p_nom), dp)
        laminar = 1.25 * dp / math.sqrt(self.p_tr) - 0.25 * dp**3 / self.p_tr**2.5
        return opening * self.q_nom / math.sqrt(self.p_nom) * laminar

    def strokes(self, z1: float) -> tuple[float, float, float, float]:
        """(z1, z2) clipped at the cylinder ends [m] and (dz1c/dz1, dz2c/dz1) of the clipped positions."""
        z2 = 0.5 * z1
        in1 = 0.0 <= z1 <= self.z1_max
        in2 = 0.0 <= z2 <= self.z2_max
        return min(max(z1, 0.0), self.z1_max), min(max(z2, 0.0), self.z2_max), float(in1), 0.5 * float(in2)

    def volumes(self, z1: float) -> tuple[list[float], list[float]]:
        """V_A..V_D [m³] and dV_i/dz1 [m²] at piston position z1 (the pistons stop at their ends)."""
        z1c, z2c, g1, g2 = self.strokes(z1)
        a_a, a_b, a_c, a_d = self.areas
        vol = [
            self.v0 + a_a * z1c,
            self.v0 + a_b * (self.z1_max - z1c),
            self.v0 + a_c * z2c,
            self.v0 + a_d * (self.z2_max - z2c),
        ]
        return vol, [a_a * g1, -a_b * g1, a_c * g2, -a_d * g2]

    def bulk_modulus(self, p: float) -> float:
        """β(p) [Pa], Eq. 3.3 (Kim & Murrenhoff) as printed in the specification."""
        a, k, s, b0, p0 = self.alpha, self.kappa, self.s_beta, self.beta0, self.p0
        base = 1.0 + s * (p - p0) / b0
        num = (1.0 - a) * base ** (-1.0 / s) + a * (p0 / p) ** (1.0 / k)
        den = (1.0 - a) / b0 * base ** (-(s + 1.0) / s) + a / (k * p0) * (p0 / p) ** ((k + 1.0) / k)
        return num / den

    def force(self, p: np.ndarray) -> float:
        """F_hyd [N] on the AB piston, Eq. 3.8 (CD acts through the half ratio z2 = z1/2)."""
        a_a, a_b, a_c, a_d = self.areas
        return p[0] * a_a - p[1] * a_b + 0.5 * (p[2] * a_c - p[3] * a_d)


class Transmission:
    """z1(ψ) and dz1/dψ of ``TransmissionParams``: the logistic ratio and its closed-form integral."""

    def __init__(self, tp: TransmissionParams, stroke_ab_m: float) -> None:
        self.r_lo, self.r_hi = tp.ratio_low_m_rad, tp.ratio_high_m_rad
        self.psi_t = math.radians(tp.transition_knee_angle_deg)
        self.w = math.radians(tp.transition_width_deg)
        self.z_c = 0.5 * stroke_ab_m - self._integral(math.radians(tp.mid_stroke_knee_angle_deg))

    def _integral(self, psi: float) -> float:
        """∫ dz1/dψ dψ = r_lo ψ + (r_hi - r_lo) w ln(1 + exp((ψ - ψ_t)/w))."""
        return self.r_lo * psi + (self.r_hi - self.r_lo) * self.w * float(
            np.logaddexp(0.0, (psi - self.psi_t) / self.w)
        )

    def __call__(self, psi: float) -> tuple[float, float]:
        """(z1 [m], dz1/dψ [m/rad]) at knee angle ψ [rad]."""
        x = (psi - self.psi_t) / self.w
        return self.z_c + self._integral(psi), self.r_lo + (self.r_hi - self.r_lo) * 0.5 * (1.0 + math.tanh(0.5 * x))


class Leg:
    """Foot + shank hanging from the prescribed knee point, by the Newton–Euler moment balance.

    With r_i the vector from the knee K to the CM of segment i, the angular-momentum balance of
    foot + shank about the accelerating point K (the knee's reaction force has no moment about
    it; the ankle torque is internal) reads::

        Σ_i [m_i r_i × (K̈ + r̈_i) + J_i φ̈_i] = M_knee + M_GRF - g Σ_i m_i r_i,x

    r_2 = -(l2 - ζ2) e(φ2) + η2 n(φ2) and r_1 = -l2 e(φ2) - (l1 - ζ1) e(φ1) + η1 n(φ1), with
    e(φ) = (cos φ, sin φ), n(φ) = (-sin φ, cos φ). A vector c = α e(φ) + β n(φ) has
    c̈ = φ̈ (α n - β e) - φ̇² (α e + β n); the balance is linear in φ̈2 and solved for it.
    """

    def __init__(self, lp: LegParams) -> None:
        self.m1, self.m2, self.l1, self.l2 = lp.foot_mass_kg, lp.shank_mass_kg, lp.foot_length_m, lp.shank_length_m
        self.j1, self.j2 = lp.foot_inertia_kg_m2, lp.shank_inertia_kg_m2
        self.a1, self.eta1 = lp.foot_length_m - lp.foot_cm_along_m, lp.foot_cm_normal_m
        self.a2, self.eta2 = lp.shank_length_m - lp.shank_cm_along_m, lp.shank_cm_normal_m
        self.friction, self.g = lp.knee_friction_nms, lp.gravity_m_s2

    @staticmethod
    def _terms(phi: float, dphi: float, al: float, be: float) -> tuple[float, float, float, float, float, float]:
        """c = al e + be n: (c_x, c_y), ∂c̈/∂φ̈ (x, y) and the centripetal part of c̈ (x, y)."""
        c, s = math.cos(phi), math.sin(phi)
        ex, ey, nx, ny = c, s, -s, c
        cx, cy = al * ex + be * nx, al * ey + be * ny
        return cx, cy, al * nx - be * ex, al * ny - be * ey, -dphi * dphi * cx, -dphi * dphi * cy

    def shank_acceleration(
        self,
        phi1: float,
        dphi1: float,
        ddphi1: float,
        phi2: float,
        dphi2: float,
        ddxk: float,
        ddyk: float,
        m_knee: float,
        m_grf: float,
    ) -> float:
        """φ̈2 [rad/s²] for the knee torque m_knee (on the shank, + extends) and the GRF moment m_grf [N·m]."""
        # segment 2: r2 = -a2 e2 + eta2 n2; segment 1: r1 = -l2 e2 + (-a1 e1 + eta1 n1)
        r2x, r2y, d2x, d2y, c2x, c2y = self._terms(phi2, dphi2, -self.a2, self.eta2)
        sx, sy, dsx, dsy, csx, csy = self._terms(phi2, dphi2, -self.l2, 0.0)
        fx, fy, dfx, dfy, cfx, cfy = self._terms(phi1, dphi1, -self.a1, self.eta1)
        r1x, r1y = sx + fx, sy + fy
        # r_i × r̈_i split into the part proportional to φ̈2 and the rest (2-D cross a × b = a_x b_y - a_y b_x)
        j_eff = self.j2 + self.m2 * (r2x * d2y - r2y * d2x) + self.m1 * (r1x * dsy - r1y * dsx)
        a2x, a2y = ddxk + c2x, ddyk + c2y
        a1x, a1y = ddxk + csx + cfx + ddphi1 * dfx, ddyk + csy + cfy + ddphi1 * dfy
        rest = self.j1 * ddphi1 + self.m2 * (r2x * a2y - r2y * a2x) + self.m1 * (r1x * a1y - r1y * a1x)
        gravity = -self.g * (self.m1 * r1x + self.m2 * r2x)
        return (m_knee + m_grf + gravity - rest) / j_eff


def gait_row(table: np.ndarray, period_s: float, t: float) -> np.ndarray:
    """The periodic gait table (n samples at t = k period/n) linearly interpolated at t [s]."""
    n = table.shape[0]
    u = (t % period_s) * n / period_s  # position in samples
    k = min(math.floor(u), n - 1)
    w = u - k
    return (1.0 - w) * table[k] + w * table[(k + 1) % n]


# ---------------------------------------------------------------------------------------------
def simulate_reference(
    plant: Plant, S0: np.ndarray, commands: np.ndarray, rtol: float = 1e-8, atol_pa: float = 1.0
) -> ReferenceResult:
    """Integrate ``plant`` from state ``S0`` under the command sequence ``commands`` (n × 4).

    The command before the first one is the command the valves are settled on in ``S0``.
    """
    if plant.grf not in ("data", "none"):
        raise ValueError("the reference solver supports grf='data' or 'none' only")
    commands = np.asarray(commands, dtype=np.int64)
    hyd = Hydraulics(plant.hydraulics)
    trans = Transmission(plant.transmission, plant.hydraulics.stroke_ab_m)
    leg = Leg(plant.leg)
    rails, n_rails = hyd.rails, len(hyd.rails)
    prev = np.argmax(S0[K.S_Y :].reshape(4, n_rails), axis=1)
    t_dead, t_ramp = hyd.t_dead, hyd.t_ramp
    if plant.dt < t_dead + t_ramp:
        raise ValueError("the reference solver assumes dt >= valve dead time + ramp")
    G, period = plant.gait.table, plant.gait.period_s
    with_grf = plant.grf == "data"
    x = np.concatenate([[S0[K.S_PHI2], S0[K.S_DPHI2]], S0[K.S_P : K.S_P + 4], np.zeros(5)])
    t = S0[K.S_T]
    out = {k: [] for k in ("t", "a", "r", "p", "ein", "egr", "eth", "eret", "w")}

    def openings(tt: float, t_k: float, cmd: np.ndarray, prev: np.ndarray) -> np.ndarray:
        """Valve openings (4 × n_rails) at time tt for the command issued at t_k after ``prev``."""
        s = min(max((tt - t_k - t_dead) / t_ramp, 0.0), 1.0)
        y = np.zeros((4, n_rails))
        for i in range(4):
            if cmd[i] == prev[i]:
                y[i, cmd[i]] = 1.0
            else:
                y[i, cmd[i]] = s
                y[i, prev[i]] = 1.0 - s
        return y

    def rhs(tt: float, xs: np.ndarray, t_k: float, cmd: np.ndarray, prev: np.ndarray) -> np.ndarray:
        phi2, dphi2 = xs[0], xs[1]
        p = np.maximum(xs[2:6], hyd.p_min)
        row = gait_row(G, period, tt)
        psi = math.pi + phi2 - row[K.G_PHI3]
        dpsi = dphi2 - row[K.G_DPHI3]
        z1, ratio = trans(psi)
        dz1 = ratio * dpsi
        vol, dvol_dz1 = hyd.volumes(z1)
        f_hyd = hyd.force(p)
        m_knee = f_hyd * ratio - leg.friction * dpsi
        if with_grf:
            m_grf = (row[K.G_COPX] - row[K.G_XK]) * row[K.G_FY] - (row[K.G_COPY] - row[K.G_YK]) * row[K.G_FX]
        else:
            m_grf = 0.0
        ddphi2 = leg.shank_acceleration(
            row[K.G_PHI1], row[K.G_DPHI1], row[K.G_DDPHI1], phi2, dphi2, row[K.G_DDXK], row[K.G_DDYK], m_knee, m_grf
        )
        y = openings(tt, t_k, cmd, prev)
        dx = np.zeros_like(xs)
        dx[0], dx[1] = dphi2, ddphi2
        for i in range(4):
            q = [hyd.flow(rails[j] - p[i], y[i, j]) for j in range(n_rails)]
            dx[2 + i] = hyd.bulk_modulus(p[i]) / vol[i] * (sum(q) - dvol_dz1[i] * dz1)
            if xs[2 + i] <= hyd.p_min and dx[2 + i] < 0.0:
                dx[2 + i] = 0.0  # cavitation floor
            dx[6] += sum(rails[j] * q[j] for j in range(1, n_rails))  # every supply rail above the tank
            dx[7] += sum(max(rails[j] * q[j], 0.0) for j in range(1, n_rails))
            dx[8] += sum((rails[j] - p[i]) * q[j] for j in range(n_rails))
            dx[9] -= rails[0] * q[0]  # delivered into the tank
        # work on the knee: F_hyd dz1 (the piston's own displacement)
        dx[10] = f_hyd * dz1
        return dx

    atol = np.concatenate([[1e-10, 1e-8], np.full(4, atol_pa), np.full(5, 1e-9)])
    for cmd in commands:
        t_k = t
        breaks = [t_k, t_k + t_dead, t_k + t_dead + t_ramp, t_k + plant.dt]
        for a, b in itertools.pairwise(breaks):
            sol = solve_ivp(
                rhs, (a, b), x, method="Radau", rtol=rtol, atol=atol, max_step=2.5e-4, args=(t_k, cmd, prev)
            )
            if not sol.success:
                raise RuntimeError(f"reference solver failed at t = {a:.4f} s: {sol.message}")
            x = sol.y[:, -1]
        t = t_k + plant.dt
        prev = cmd.copy()
        for key, val in zip(out, (t, x[0], x[1], x[2:6].copy(), x[6], x[7], x[8], x[9], x[10])):
            out[key].append(val)
    return ReferenceResult(
        t=np.array(out["t"]),
        shank_angle=np.array(out["a"]),
        shank_rate=np.array(out["r"]),
        pressures=np.array(out["p"]),
        energy_in=np.array(out["ein"]),
        energy_drawn=np.array(out["egr"]),
        energy_throttle=np.array(out["eth"]),
        energy_returned=np.array(out["eret"]),
        work_on_knee=np.array(out["w"]),
    )
