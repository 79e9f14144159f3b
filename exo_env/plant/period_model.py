"""The nominal plant's period model along the known reference: the prediction model of the
long-horizon MPC (``baselines.mpc_long``) and of any controller or estimator that uses the
nominal model (it reads only the environment description, nothing of the true plant).

The gait is periodic and known before the run (``EnvDescription.gait``), so the error
coordinates e = φ2 - φ2*, ė = φ̇2 - φ̇2* have a model whose coefficients are functions of the
time in the cycle only. Along the reference, with the *nominal* leg, contact model and knee
friction of the description and the contact memory of perfect tracking, this module tabulates
on a fine grid (``grid_s``, 1 ms by default):

* M_ext*(t): the external knee torque at perfect tracking (friction + ground reaction +
  passive terms, the quantity the torque sensor measures) [N·m];
* K(t) = -∂M_ext/∂φ2 and D(t) = -∂M_ext/∂φ̇2: the local stiffness [N·m/rad] and damping
  [N·m·s/rad] (central differences of ±0.2° and ±0.05 rad/s; D includes the knee friction;
  K is floored at 0, see ``tabulate_reference``): up to ≈ 50 N·m/deg at loading response,
  15–40 N·m/deg through stance, ≈ 0 in swing on the shipped gait;
* J(t): the reduced shank inertia J_eff [kg·m²]; r(t) = dz1/dψ: the transmission ratio [m/rad];
* M_req(t) = J φ̈2* - M_ext*: the actuator torque that tracks exactly [N·m];
* ż1*(t) = r ψ̇*: the piston rate along the reference [m/s], for the force the valves' pressure
  drops take off each level (``valve_loss_forces``; up to ≈ 150 N at 0.4 m/s, unseen by the
  torque sensor);
* ψ*(t): the knee angle along the reference [rad] (for the chambers' volume changes, i.e. the
  supply energy each level would draw);
* the ground anchors, for the toe and the ankle: whether the point is down along the reference,
  s(t) = ∂M_ext/∂x_anchor [N·m/m] (central differences of ±1 mm of the anchor) and
  c = ∂x_anchor/∂φ2 [m/rad], where a shank held ±0.2° off the reference through the touch-down
  anchors the point (one value per contact). A contact's horizontal spring is anchored where the
  point first touches, so K(t) (at the reference's anchors) is the stiffness for a fixed
  anchor, and a shank error at touch-down adds s c e_td through the stance (the augmented
  filter of ``mpc-long`` estimates the anchors' offsets).

Model (a force F [N] acting through r, a disturbance torque d [N·m])::

    J(t) ë + D(t) ė + K(t) e = r(t) F - M_req(t) + d

Discretisation per control period Ts: the coefficients are held constant over each grid
interval (midpoint values) and the period's transition is the exact product of the intervals'
matrix exponentials of the augmented state (e, ė, F_old, F_new, 1, d) — ω_n Ts reaches ≈ 0.7 in
stance, where an Euler step would be far off. A valve dead time τ (rounded to the grid) is
modelled by the previous level acting for τ and the new one after; optionally the actuator
force follows the commanded one through a first-order lag τ_f after it (``mpc_long_lag``: the
valve ramp and the chambers' compression), an extra state of the continuous model that has
settled by the period's end. The result, per period starting at grid time t_j::

    x(t_j + Ts) = Φ_j x(t_j) + a_j F_old + b_j F_new + c_j + g_j d,    x = (e, ė)

is stored as one row ``[Φ00, Φ01, Φ10, Φ11, a0, a1, b0, b1, c0, c1, g0, g1]`` of
:attr:`PreviewTables.steps`; a decision at a time between grid points interpolates two rows.
"""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np

from exo_env.env import EnvDescription
from exo_env.plant import kernel as K
from exo_env.plant.contact import ContactParams
from exo_env.plant.hydraulics import HYD_AREAS, HYD_GAIN, HYD_PMIN, HYD_PTR, orifice_flow
from exo_env.plant.leg import friction_torque
from exo_env.plant.plant import GRF_MODES
from exo_env.plant.trajectory import build_gait_table
from exo_env.plant.transmission import transmission

# columns of the point table (``PreviewTables.points``)
P_MEXT, P_K, P_D, P_J, P_R, P_MREQ, P_PHI, P_DPHI, P_PSI, P_ZRATE = range(10)
# the contact's anchors (``tabulate_reference``): for the toe (G1) and the ankle (G2), whether the
# point is in contact along the reference [0/1], the sensitivity of M_ext to its anchor's
# position [N·m/m] and that of the anchor to a shank-angle offset held through touch-down [m/rad]
P_IN_T, P_IN_A, P_S_T, P_S_A, P_C_T, P_C_A = range(10, 16)
P_SIZE = 16
FD_ANCHOR_M = 1e-3  # finite-difference step of the anchor sensitivities
# columns of the period table (``PreviewTables.steps``)
T_PHI, T_A, T_B, T_C, T_G = 0, 4, 6, 8, 10
T_SIZE = 12
FD_ANGLE_RAD = math.radians(0.2)  # finite-difference step of K
FD_RATE_RAD_S = 0.05  # finite-difference step of D


@dataclasses.dataclass(frozen=True)
class PreviewTables:
    """The nominal model along the reference on the grid t_j = j·grid_s, j = 0 … n-1.

    ``points[j]`` (``P_*`` columns) are the coefficients at t_j; ``steps[j]`` (``T_*``
    columns) the exact discrete model of the control period starting at t_j. ``period_s`` is
    the gait period; the tables run past it by the horizon so that a prediction never wraps.
    """

    grid_s: float
    dt: float
    steps_per_period: int  # m: grid intervals per control period (dt = m · grid_s)
    dead_steps: int  # grid intervals of the modelled valve dead time
    period_s: float
    points: np.ndarray
    steps: np.ndarray


@numba.njit(cache=True)
def _external_torque(
    S: np.ndarray,
    t: float,
    phi: float,
    dphi: float,
    row: np.ndarray,
    belt: float,
    L: np.ndarray,
    C: np.ndarray,
    grf_mode: int,
    commit: bool,
) -> tuple[float, float]:
    """(M_ext [N·m], J_eff [kg·m²]) of the nominal plant at shank state (φ2, φ̇2) and time t."""
    S[K.S_T], S[K.S_PHI2], S[K.S_DPHI2] = t, phi, dphi
    j_eff, m_passive, m_grf, _, _, _ = K.external_moments(S, row, belt, L, C, grf_mode, commit)
    return friction_torque(dphi, row[K.G_DPHI3], L) + m_grf + m_passive, j_eff


@numba.njit(cache=True)
def orifice_drop(q: float, H: np.ndarray) -> float:
    """Pressure drop [Pa] that drives the flow q [m³/s] through a fully open valve (the inverse
    of ``hydraulics.orifice_flow``: turbulent, or laminar below the transition pressure)."""
    k, ptr = H[HYD_GAIN], H[HYD_PTR]
    if abs(q) >= k * math.sqrt(ptr):
        return (q / k) ** 2 * (1.0 if q > 0.0 else -1.0)
    dp = q * math.sqrt(ptr) / (1.25 * k)
    for _ in range(30):  # Newton on the laminar branch (monotone there)
        f, df = orifice_flow(dp, 1.0, H)
        dp -= (f - q) / df
    return dp


@numba.njit(cache=True)
def valve_loss_force(z_rate: float, p_lev: np.ndarray, s: int, H: np.ndarray) -> float:
    """The force [N] the valves' pressure drops take off the steady-state force of level s at
    piston rate ż1 [m/s]. Each chamber passes the flow its volume change needs (A: +A_A ż1,
    B: -A_B ż1, C: +A_C ż1/2, D: -A_D ż1/2) through the open valve of its rail
    (``p_lev[s, i]``); a chamber filling from a rail cannot fall below the fluid's minimum
    pressure (which caps the loss of chambers on the tank rail at ≈ 1 bar)."""
    sign = (1.0, -1.0, 0.5, -0.5)
    f = 0.0
    for i in range(4):
        a = H[HYD_AREAS + i]
        q = sign[i] * a * z_rate  # flow into chamber i
        drop = orifice_drop(q, H)  # rail minus chamber pressure
        drop = min(drop, p_lev[s, i] - H[HYD_PMIN])
        f -= sign[i] * a * drop
    return f


@numba.njit(cache=True)
def valve_loss_forces(z_rate: float, p_lev: np.ndarray, H: np.ndarray, out: np.ndarray) -> None:
    """``out[s]`` = ``valve_loss_force`` of every level s at piston rate ż1 [m/s]."""
    for s in range(p_lev.shape[0]):
        out[s] = valve_loss_force(z_rate, p_lev, s, H)


@numba.njit(cache=True)
def _anchor_on_belt(S: np.ndarray, point: int, belt: float) -> float:
    """Where contact point ``point`` (0 toe, 1 ankle) is anchored, as the anchor's position at t = 0
    on the belt (x_C0 + t_C0 v_belt: the spring's rest point moves with the belt) [m]; NaN out
    of contact."""
    t0 = S[K.S_MEM + 2 * point]
    return math.nan if math.isnan(t0) else S[K.S_MEM + 2 * point + 1] + t0 * belt


@numba.njit(cache=True)
def _warm_offset(
    S: np.ndarray, G: np.ndarray, period: float, belt: float, L: np.ndarray, C: np.ndarray, offset: float, n: int
) -> None:
    """The contact memory of ``S`` (at t = 0) after the cycle before along the reference shifted
    by ``offset`` [rad] in φ2 (``kernel.warm_contact_memory`` with the offset)."""
    row = np.empty(G.shape[1])
    for i in range(4):
        S[K.S_MEM + i] = math.nan
    for k in range(n + 1):
        t = -period + period * k / n
        K.gait_sample(G, t, period, row)
        S[K.S_T], S[K.S_PHI2], S[K.S_DPHI2] = t, row[K.G_PHI2] + offset, row[K.G_DPHI2]
        K.external_moments(S, row, belt, L, C, K.GRF_MODEL, True)


@numba.njit(cache=True)
def valve_loss_table(points: np.ndarray, p_lev: np.ndarray, H: np.ndarray) -> np.ndarray:
    """``out[i, s]`` = ``valve_loss_force`` of level s at the reference piston rate of grid point
    i (``P_ZRATE``) [N]: the estimator's force of each level along the reference."""
    out = np.empty((points.shape[0], p_lev.shape[0]))
    for i in range(points.shape[0]):
        for s in range(p_lev.shape[0]):
            out[i, s] = valve_loss_force(points[i, P_ZRATE], p_lev, s, H)
    return out


@numba.njit(cache=True)
def tabulate_reference(
    G: np.ndarray,
    period: float,
    belt: float,
    L: np.ndarray,
    T: np.ndarray,
    C: np.ndarray,
    grf_mode: int,
    state_size: int,
    h: float,
    out: np.ndarray,
) -> None:
    """Fill ``out[i]`` (``P_*`` columns) at t = i·h along perfect tracking, the contact memory
    committed at every sample in time order (warmed over the preceding cycle first).

    The anchor columns: ``P_S_*`` by central differences of M_ext in the anchor's position;
    ``P_C_*`` from two more runs of the contact along the reference shifted by ±0.2° in φ2 (the
    anchors they set, on the belt, against each other), NaN where the point is out of contact
    in either (``fill_anchor_gains`` makes it one value per contact)."""
    S = np.zeros(state_size)
    row = np.empty(G.shape[1])
    K.gait_sample(G, 0.0, period, row)
    S[K.S_T], S[K.S_PHI2], S[K.S_DPHI2] = 0.0, row[K.G_PHI2], row[K.G_DPHI2]
    Sp = np.zeros(state_size)
    Sm = np.zeros(state_size)
    if grf_mode == K.GRF_MODEL:
        K.warm_contact_memory(S, G, period, belt, L, C, 2000)
        _warm_offset(Sp, G, period, belt, L, C, FD_ANGLE_RAD, 2000)
        _warm_offset(Sm, G, period, belt, L, C, -FD_ANGLE_RAD, 2000)
    for i in range(out.shape[0]):
        t = i * h
        K.gait_sample(G, t, period, row)
        phi, dphi = row[K.G_PHI2], row[K.G_DPHI2]
        m0, j0 = _external_torque(S, t, phi, dphi, row, belt, L, C, grf_mode, True)
        mp, _ = _external_torque(S, t, phi + FD_ANGLE_RAD, dphi, row, belt, L, C, grf_mode, False)
        mm, _ = _external_torque(S, t, phi - FD_ANGLE_RAD, dphi, row, belt, L, C, grf_mode, False)
        vp, _ = _external_torque(S, t, phi, dphi + FD_RATE_RAD_S, row, belt, L, C, grf_mode, False)
        vm, _ = _external_torque(S, t, phi, dphi - FD_RATE_RAD_S, row, belt, L, C, grf_mode, False)
        _, ratio = transmission(math.pi + phi - row[K.G_PHI3], T)
        out[i, P_MEXT] = m0
        # where a perturbation lifts a contact point off (toe-off), the central difference sees
        # the force vanish on one side only: a spurious negative stiffness of up to -75 N·m/deg
        # that would make the prediction unstable; the ground never pulls, so K >= 0 there
        out[i, P_K] = max(-(mp - mm) / (2.0 * FD_ANGLE_RAD), 0.0)
        out[i, P_D] = -(vp - vm) / (2.0 * FD_RATE_RAD_S)
        out[i, P_ZRATE] = ratio * (dphi - row[K.G_DPHI3])
        out[i, P_J] = j0
        out[i, P_R] = ratio
        out[i, P_MREQ] = j0 * row[K.G_DDPHI2] - m0
        out[i, P_PHI] = phi
        out[i, P_DPHI] = dphi
        out[i, P_PSI] = math.pi + phi - row[K.G_PHI3]
        for point in range(2):  # 0 toe, 1 ankle
            out[i, P_IN_T + point] = 0.0
            out[i, P_S_T + point] = 0.0
            out[i, P_C_T + point] = math.nan
        if grf_mode != K.GRF_MODEL:
            continue
        for point in range(2):
            a = _anchor_on_belt(S, point, belt)
            if math.isnan(a):
                continue
            out[i, P_IN_T + point] = 1.0
            ix = K.S_MEM + 2 * point + 1
            x0 = S[ix]
            S[ix] = x0 + FD_ANCHOR_M
            sp, _ = _external_torque(S, t, phi, dphi, row, belt, L, C, grf_mode, False)
            S[ix] = x0 - FD_ANCHOR_M
            sm, _ = _external_torque(S, t, phi, dphi, row, belt, L, C, grf_mode, False)
            S[ix] = x0
            out[i, P_S_T + point] = (sp - sm) / (2.0 * FD_ANCHOR_M)
        _external_torque(Sp, t, phi + FD_ANGLE_RAD, dphi, row, belt, L, C, grf_mode, True)
        _external_torque(Sm, t, phi - FD_ANGLE_RAD, dphi, row, belt, L, C, grf_mode, True)
        for point in range(2):
            ap, am = _anchor_on_belt(Sp, point, belt), _anchor_on_belt(Sm, point, belt)
            if out[i, P_IN_T + point] > 0.5 and not (math.isnan(ap) or math.isnan(am)):
                out[i, P_C_T + point] = (ap - am) / (2.0 * FD_ANGLE_RAD)


def fill_anchor_gains(points: np.ndarray) -> None:
    """One anchor gain per contact: within each stretch of samples in contact (``P_IN_*``), the
    median of the ``P_C_*`` values the shifted runs gave (an anchor is set once per contact; near
    touch-down and lift-off a shifted run may not be in contact yet), 0 out of contact, in place."""
    for point in range(2):
        inside = points[:, P_IN_T + point] > 0.5
        c = points[:, P_C_T + point]
        edges = np.flatnonzero(np.diff(np.concatenate(([0], inside.astype(np.int8), [0]))))
        filled = np.zeros_like(c)
        for start, stop in zip(edges[0::2], edges[1::2]):
            vals = c[start:stop]
            vals = vals[np.isfinite(vals)]
            filled[start:stop] = float(np.median(vals)) if vals.size else 0.0
        points[:, P_C_T + point] = filled


def continuous_matrix(
    k: float, d: float, j: float, r: float, m_req: float, new_acts: bool, lag_s: float = 0.0
) -> np.ndarray:
    """A of the augmented state (e, ė, F_old, F_new, 1, d): ė' = (-K e - D ė + r F - M_req + d)/J,
    F the new level's force if ``new_acts`` else the old one's; the last four states are constant.

    With a force lag τ_f = ``lag_s`` > 0 the state is (e, ė, F_act, F_old, F_new, 1, d): the
    actuator force F_act acts on the shank and follows the commanded one, τ_f Ḟ_act = F - F_act
    (``mpc_long_lag``)."""
    if lag_s > 0.0:
        A = np.zeros((7, 7))
        A[0, 1] = 1.0
        A[1, 0], A[1, 1], A[1, 2] = -k / j, -d / j, r / j
        A[1, 5], A[1, 6] = -m_req / j, 1.0 / j
        A[2, 2] = -1.0 / lag_s
        A[2, 4 if new_acts else 3] = 1.0 / lag_s
        return A
    A = np.zeros((6, 6))
    A[0, 1] = 1.0
    A[1, 0], A[1, 1] = -k / j, -d / j
    A[1, 3 if new_acts else 2] = r / j
    A[1, 4], A[1, 5] = -m_req / j, 1.0 / j
    return A


# the force lag's state at the end of a period may differ from the new level's force by at most
# this fraction of the step (``period_models``)
LAG_SETTLED_TOL = 1e-3


@numba.njit(cache=True)
def _matmul(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """out = a @ b for small square matrices, as plain loops: a BLAS call would wake the BLAS
    library's worker threads, whose spinning then shows up in the process's CPU time."""
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            s = 0.0
            for k in range(n):
                s += a[i, k] * b[k, j]
            out[i, j] = s


@numba.njit(cache=True)
def expm_small(A: np.ndarray, out: np.ndarray) -> None:
    """e^A of a small matrix by scaling and squaring with a Taylor series (order 18 at
    ‖A/2^s‖∞ <= 1/2: truncation below 1e-19 relative)."""
    n = A.shape[0]
    norm = 0.0
    for i in range(n):
        r = 0.0
        for j in range(n):
            r += abs(A[i, j])
        norm = max(norm, r)
    s = 0
    while norm > 0.5:
        norm *= 0.5
        s += 1
    scale = 0.5**s
    term = np.eye(n)
    tmp = np.empty((n, n))
    As = A * scale
    for i in range(n):
        for j in range(n):
            out[i, j] = term[i, j]
    for k in range(1, 19):
        _matmul(term, As, tmp)
        for i in range(n):
            for j in range(n):
                term[i, j] = tmp[i, j] / k
                out[i, j] += term[i, j]
    for _ in range(s):
        _matmul(out, out, tmp)
        for i in range(n):
            for j in range(n):
                out[i, j] = tmp[i, j]


@numba.njit(cache=True)
def _period_products(exp_old: np.ndarray, exp_new: np.ndarray, m: int, dead: int, out: np.ndarray) -> None:
    """out[j] = E_{j+m-1} ⋯ E_j, E_{j+q} = exp_old[j+q] for q < dead, else exp_new[j+q]."""
    n6 = exp_new.shape[1]
    acc = np.empty((n6, n6))
    tmp = np.empty((n6, n6))
    for j in range(out.shape[0]):
        for a in range(n6):
            for b in range(n6):
                acc[a, b] = exp_old[j, a, b] if dead > 0 else exp_new[j, a, b]
        for q in range(1, m):
            E = exp_old[j + q] if q < dead else exp_new[j + q]
            _matmul(E, acc, tmp)
            for a in range(n6):
                for b in range(n6):
                    acc[a, b] = tmp[a, b]
        for a in range(n6):
            for b in range(n6):
                out[j, a, b] = acc[a, b]


def period_models(mid: np.ndarray, h: float, m: int, dead: int, lag_s: float = 0.0) -> np.ndarray:
    """Rows ``T_*`` of the exact period transitions from the interval coefficients ``mid``
    (``P_*`` columns at the interval midpoints): period j is intervals j … j+m-1, the first
    ``dead`` of them under the old level.

    With a force lag τ_f = ``lag_s`` > 0 the actuator force is a state of the continuous model
    (``continuous_matrix``), integrated exactly over the period. It starts each period at the
    old level's force, F_act = F_old: the lag has settled by the end of the period before, to
    within e^{-(Ts - τ_d)/τ_f} of the step (< 1e-7 with the nominal hydraulics), which is checked
    against ``LAG_SETTLED_TOL`` (ValueError). So the discrete state stays (e, ė), the model
    stays affine in the commanded forces F_old, F_new, and the search's cost stays quadratic in
    them."""
    n = mid.shape[0] - m + 1
    nz = 7 if lag_s > 0.0 else 6
    exps = {}
    for new_acts in (False, True):
        E = np.empty((mid.shape[0], nz, nz))
        for i, c in enumerate(mid):
            expm_small(continuous_matrix(c[P_K], c[P_D], c[P_J], c[P_R], c[P_MREQ], new_acts, lag_s) * h, E[i])
        exps[new_acts] = E
    P = np.empty((n, nz, nz))
    _period_products(exps[False], exps[True], m, dead, P)
    out = np.empty((n, T_SIZE))
    out[:, T_PHI : T_PHI + 4] = P[:, 0:2, 0:2].reshape(n, 4)
    o = 0
    if lag_s > 0.0:
        # F_act(0) = F_old: its column joins F_old's; what is left of the old force at the end
        unsettled = np.max(np.abs(P[:, 2, 2] + P[:, 2, 3]))
        if unsettled > LAG_SETTLED_TOL:
            raise ValueError(
                f"mpc-long: the force lag ({lag_s * 1e3:.3g} ms) leaves {unsettled:.2g} of a step unsettled at the "
                f"end of a control period (at most {LAG_SETTLED_TOL:g}): it is too slow for this model"
            )
        out[:, T_A : T_A + 2] = P[:, 0:2, 2] + P[:, 0:2, 3]
        o = 1
    else:
        out[:, T_A : T_A + 2] = P[:, 0:2, 2]
    out[:, T_B : T_B + 2] = P[:, 0:2, 3 + o]
    out[:, T_C : T_C + 2] = P[:, 0:2, 4 + o]
    out[:, T_G : T_G + 2] = P[:, 0:2, 5 + o]
    return out


def build_preview_tables(
    description: EnvDescription, horizon: int, grid_s: float = 1e-3, dead_time_s: float = 0.0, lag_s: float = 0.0
) -> PreviewTables:
    """The tables of the nominal model in ``description`` for predictions of ``horizon`` periods,
    the force acting after ``dead_time_s`` (rounded to the grid) and, with ``lag_s`` > 0, through
    a first-order lag of that time constant [s] (``period_models``).

    Raises ValueError if the description lacks the gait (an environment older than this
    controller) or ``grid_s`` does not divide the control period into whole intervals.
    """
    d = description
    if d.gait is None:
        raise ValueError("mpc-long needs the gait in the environment description (EnvDescription.gait)")
    m = max(1, round(d.dt / grid_s))
    h = d.dt / m
    if not 0.2e-3 <= h <= 5e-3:
        raise ValueError(f"grid_s must divide the control period into steps of 0.2-5 ms, got {h * 1e3:.3f} ms")
    dead = round(dead_time_s / h)
    if not 0 <= dead < m:
        raise ValueError(f"dead_time_s must lie in [0, dt), got {dead_time_s!r}")
    table = build_gait_table(d.gait, d.leg)
    grf_mode = GRF_MODES[d.grf]
    contact = d.contact if d.contact is not None else ContactParams()
    T = d.transmission.to_array(d.hydraulics.stroke_ab_m)
    n_grid = math.ceil(table.period_s / h) + (horizon + 2) * m + 2
    fine = np.empty((2 * n_grid + 1, P_SIZE))  # grid points and interval midpoints
    tabulate_reference(
        table.table,
        table.period_s,
        table.belt_speed_m_s,
        d.leg.to_array(),
        T,
        contact.to_array(),
        grf_mode,
        K.state_size(d.n_rails),
        0.5 * h,
        fine,
    )
    fill_anchor_gains(fine)
    points = np.ascontiguousarray(fine[0::2])
    mid = fine[1::2]
    steps = period_models(mid, h, m, dead, lag_s)
    if not (np.all(np.isfinite(points)) and np.all(np.isfinite(steps))):
        raise ValueError("mpc-long: the nominal model along the reference is not finite")
    return PreviewTables(
        grid_s=h,
        dt=d.dt,
        steps_per_period=m,
        dead_steps=dead,
        period_s=table.period_s,
        points=points,
        steps=np.ascontiguousarray(steps),
    )
