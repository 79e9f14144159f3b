"""The compiled plant step: hydraulics + transmission + leg + ground contact over one control period.

Everything the hot loop touches is a float64/int64 array, so one plant (the Gymnasium
environment) and N plants (the vectorised environment) share the same compiled code.

Per control period ``dt`` the kernel (``plant_step_into``) advances the mechanics in Heun steps of
``h = dt/n_mech`` and each chamber pressure in implicit steps whose length depends on what its
valves do: short steps while they open or close, medium ones during a settling window after,
long ones at rest (one per mechanical step when the chamber is so stiff that its pressure simply
follows the piston). Valve openings follow the command issued one dead time earlier and ramp at
1/T_ramp. A mechanical step in which a foot contact point touches down or lifts off is redone in
sub-steps, since the ground force jumps there. The step lengths are
``plant.IntegratorSettings`` (defaults: 2 ms mechanics, 1 ms / 0.25 ms / 0.34 ms chambers,
2 ms settling window), chosen against the stiff reference solution of ``reference.py``.

The chamber pressure equations are stiff (time constants down to microseconds in the laminar
range of the orifices), which rules out explicit schemes at any useful step; the implicit
pressure step (``hydraulics.chamber_pressure_step``) is unconditionally stable, and the
mechanics is slow enough for explicit steps of milliseconds.

Energy bookkeeping (per chamber, an identity of the discrete step):
``Σ_rails p_rail Q h = Σ_rails (p_rail - p̄) Q h + p̄ Q h`` with p̄ the mean chamber pressure of
the sub-step: the first sum is the throttling loss, the second the fluid's compression and
piston work.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from exo_env.plant.contact import contact_force, knee_moment
from exo_env.plant.hydraulics import (
    HYD_PMIN,
    HYD_TDEAD,
    HYD_TRAMP,
    PRESSURE_TOL_PA,
    chamber_pressure_step,
    chamber_volumes,
    fluid_state,
    hydraulic_force,
    orifice_flow,
    ramp_openings,
)
from exo_env.plant.jit import hot_njit
from exo_env.plant.leg import chain_points, chain_velocities, friction_torque, shank_dynamics
from exo_env.plant.transmission import transmission

# --- gait table columns (one row per gait sample; see trajectory.py) ------------------------
G_PHI1, G_DPHI1, G_DDPHI1 = 0, 1, 2  # foot angle φ1 [rad], rate, acceleration
G_PHI2, G_DPHI2, G_DDPHI2 = 3, 4, 5  # reference shank angle φ2* and its derivatives
G_PHI3, G_DPHI3 = 6, 7  # thigh angle φ3 and rate
G_XK, G_YK, G_DXK, G_DYK, G_DDXK, G_DDYK = 8, 9, 10, 11, 12, 13  # knee point
G_XH = 14  # hip x [m]
G_FX, G_FY, G_COPX, G_COPY = 15, 16, 17, 18  # measured GRF [N] and centre of pressure [m]
G_MKNEE, G_MGRF = 19, 20  # inverse-dynamics knee torque and data GRF knee moment [N·m]
G_SIZE = 21

# --- plant state (float64) --------------------------------------------------------------------
S_T, S_PHI2, S_DPHI2, S_DDPHI2 = 0, 1, 2, 3  # time [s], φ2 [rad], φ̇2 [rad/s], last φ̈2 [rad/s²]
S_P = 4  # chamber pressures p_A..p_D [Pa] (4)
S_E_IN = 8  # E_in: net energy from the supply rails (all above the tank), Eq. 3.4; recuperation negative [J]
S_E_GROSS = 9  # energy drawn from the supply rails, outflow only [J]
S_E_THROTTLE = 10  # throttling loss in the valves [J]
S_E_RETURN = 11  # net energy delivered into the tank (the lowest rail) [J]
S_W_MECH = 12  # work of the actuator on the knee, ∫ F_hyd dz1 = ∫ M_hyd dψ [J]
S_MEM = 13  # ground-contact memory (4), see contact.py
S_FINE = 17  # per chamber: mechanical steps left in its settling window after a valve motion
S_LV = 21  # per chamber: ln v(p) of the fluid model, kept with the pressure (4)
S_IB = 25  # per chamber: 1/β(p) [1/Pa], kept with the pressure (4)
S_Y = 29  # valve openings, 4 × n_rails, row-major
S_FIXED = S_Y

# --- integrator settings (float64 array I) -------------------------------------------------------
# control period [s]; mechanical steps per period; chamber sub-steps per mechanical step while its
# valves move, during the settling window after, and otherwise; mechanical steps in that window
I_DT, I_NMECH, I_NFINE, I_NSETTLE, I_SETTLE, I_NCOARSE = 0, 1, 2, 3, 4, 5
I_SIZE = 6

# --- outputs of a step (float64) ------------------------------------------------------------------
O_MHYD, O_FHYD, O_RATIO, O_Z1, O_PSI, O_DPSI = 0, 1, 2, 3, 4, 5
O_MGRF, O_FX, O_FY, O_MEXT, O_JEFF, O_DDPHI2 = 6, 7, 8, 9, 10, 11
O_SIZE = 12

GRF_MODEL, GRF_DATA, GRF_NONE = 0, 1, 2
# mechanical sub-steps of a step in which a contact point touches down or lifts off
N_CONTACT_SUBSTEPS = 16
# a resting chamber whose pressure time constant is below 1/STIFF_RATIO of a mechanical step
# follows the piston quasi-statically and takes one chamber step per mechanical step
STIFF_RATIO = 50.0


def state_size(n_rails: int) -> int:
    return S_FIXED + 4 * n_rails


@hot_njit
def gait_sample(G: np.ndarray, t: float, period: float, row: np.ndarray) -> None:
    """Linear interpolation of the periodic gait table at time t [s] into ``row``."""
    n = G.shape[0]
    x = (t % period) / period * n
    i = int(x)
    if i >= n:
        i = n - 1
    f = x - i
    j = i + 1 if i + 1 < n else 0
    for c in range(G.shape[1]):
        row[c] = G[i, c] + f * (G[j, c] - G[i, c])


@hot_njit
def external_moments(
    S: np.ndarray, row: np.ndarray, belt: float, L: np.ndarray, C: np.ndarray, grf_mode: int, update_memory: bool
) -> tuple[float, float, float, float, float, int]:
    """The leg's inertia and external moments at the current state and gait sample.

    Returns ``(j_eff, m_passive, m_grf, fx, fy, contacts)``: the reduced inertia, the passive
    moment (gravity, knee acceleration, foot coupling), the ground reaction (moment about the
    knee and force) for the simulated shank angle, and which contact points touch the ground
    (bit 0 toe, bit 1 ankle; 0 without the contact model).
    """
    phi2, dphi2 = S[S_PHI2], S[S_DPHI2]
    j_eff, m_passive = shank_dynamics(
        row[G_PHI1], row[G_DPHI1], row[G_DDPHI1], phi2, dphi2, row[G_DDXK], row[G_DDYK], L
    )
    xk, yk = row[G_XK], row[G_YK]
    if grf_mode == GRF_MODEL:
        ax, ay, tx, ty = chain_points(xk, yk, row[G_PHI1], phi2, L)
        avx, avy, tvx, tvy = chain_velocities(row[G_DXK], row[G_DYK], row[G_PHI1], row[G_DPHI1], phi2, dphi2, L)
        mem = S[S_MEM : S_MEM + 4]
        m0, m1, m2, m3 = mem[0], mem[1], mem[2], mem[3]
        fx, fy, xc, yc = contact_force(S[S_T], tx, ty, tvx, tvy, ax, ay, avx, avy, row[G_XH], belt, mem, C)
        contacts = (0 if math.isnan(mem[0]) else 1) + (0 if math.isnan(mem[2]) else 2)
        if not update_memory:  # a trial evaluation: leave the contact memory as it was
            mem[0], mem[1], mem[2], mem[3] = m0, m1, m2, m3
    elif grf_mode == GRF_DATA:
        fx, fy, xc, yc, contacts = row[G_FX], row[G_FY], row[G_COPX], row[G_COPY], 0
    else:
        fx, fy, xc, yc, contacts = 0.0, 0.0, xk, yk, 0
    return j_eff, m_passive, knee_moment(fx, fy, xc, yc, xk, yk), fx, fy, contacts


@numba.njit(cache=True, inline="always", error_model="numpy")
def _valve_target(hist: np.ndarray, i: int, tau: float, dt: float, t_dead: float) -> int:
    """Rail chamber i's valves head for at ``tau`` seconds into the current period: the
    command issued one dead time earlier (``hist`` newest first, one row per period)."""
    lag = 0
    if tau < t_dead:
        lag = int(math.ceil((t_dead - tau) / dt - 1e-12))
        if lag > hist.shape[0] - 1:
            lag = hist.shape[0] - 1
    return hist[lag, i]


@hot_njit
def _chamber_interval(
    S: np.ndarray,
    i: int,
    y: np.ndarray,
    vol0: float,
    vol1: float,
    n: int,
    h: float,
    tau0: float,
    dt: float,
    hist: np.ndarray,
    rails: np.ndarray,
    H: np.ndarray,
    flows: np.ndarray,
    y_mean: np.ndarray,
    work: np.ndarray,
) -> tuple[float, float]:
    """Integrate chamber i's pressure over ``n`` implicit sub-steps of ``h`` from ``tau0``
    (seconds into the period) while its volume goes linearly from vol0 to vol1 [m³].

    Updates the pressure, ln v, the valve openings ``y`` (this chamber's row) and the energy
    integrals in ``S``. Returns (time-mean pressure [Pa], 1/β at the end [1/Pa]).
    """
    n_rails = rails.shape[0]
    t_dead, rate = H[HYD_TDEAD], h / H[HYD_TRAMP]
    p, lv, inv_beta = S[S_P + i], S[S_LV + i], S[S_IB + i]
    p_mean = 0.0
    e_in = e_gross = e_throttle = e_return = 0.0
    dvol = (vol1 - vol0) / n
    target = _valve_target(hist, i, tau0, dt, t_dead)
    static = target == _valve_target(hist, i, tau0 + n * h, dt, t_dead) and _valve_settled(y, target)
    if static:  # the valves rest over the whole interval: the openings are the mean openings
        for j in range(n_rails):
            y_mean[j] = y[j]
    for s in range(n):
        if not static:
            ramp_openings(y, _valve_target(hist, i, tau0 + (s + 0.5) * h, dt, t_dead), rate, y_mean)
        p_new, lv, inv_beta = chamber_pressure_step(
            p, lv, inv_beta, vol0 + dvol * (s + 1), dvol, y_mean, rails, h, H, flows, work
        )
        p_bar = 0.5 * (p + p_new)
        p_mean += p_bar
        # rail 0 is the tank; every rail above it supplies energy (with more than two rails the
        # middle ones too), and oil pushed back into a supply rail is recuperated (negative)
        e_return -= rails[0] * flows[0]
        for j in range(n_rails):
            e_throttle += (rails[j] - p_bar) * flows[j]
            if j > 0:
                pq = rails[j] * flows[j]
                e_in += pq
                if pq > 0.0:
                    e_gross += pq
        p = p_new
    S[S_E_IN] += e_in * h
    S[S_E_GROSS] += e_gross * h
    S[S_E_THROTTLE] += e_throttle * h
    S[S_E_RETURN] += e_return * h
    p_mean /= n
    S[S_P + i] = p
    S[S_LV + i] = lv
    S[S_IB + i] = inv_beta
    return p_mean, inv_beta


@hot_njit
def _stiffness(S: np.ndarray, i: int, y: np.ndarray, vol: float, h: float, rails: np.ndarray, H: np.ndarray) -> float:
    """h/τ of chamber i: the step length over its pressure time constant τ = V/(β ∂Q/∂p)."""
    dq = 0.0
    for j in range(rails.shape[0]):
        dq += orifice_flow(rails[j] - S[S_P + i], y[j], H)[1]
    return h * dq / (vol * S[S_IB + i])


@numba.njit(cache=True, inline="always", error_model="numpy")
def _copy(src: np.ndarray, dst: np.ndarray) -> None:
    """dst[:] = src as a loop (slice assignment needs numba's runtime, see ``jit.hot_njit``)."""
    for k in range(src.shape[0]):
        dst[k] = src[k]


@numba.njit(cache=True, inline="always", error_model="numpy")
def _valve_settled(y: np.ndarray, target: int) -> bool:
    for j in range(y.shape[0]):
        if y[j] != (1.0 if j == target else 0.0):
            return False
    return True


@hot_njit
def _shank_accel(
    S: np.ndarray,
    phi2: float,
    dphi2: float,
    t: float,
    row: np.ndarray,
    m_hyd: float,
    belt: float,
    L: np.ndarray,
    C: np.ndarray,
    grf_mode: int,
    commit: bool,
) -> tuple[float, int]:
    """(φ̈2 [rad/s²], contacts) at (φ2, φ̇2, t) for the actuator torque m_hyd; ``commit``
    updates the contact memory (only a step's first stage does)."""
    phi2_s, dphi2_s, t_s = S[S_PHI2], S[S_DPHI2], S[S_T]
    S[S_PHI2], S[S_DPHI2], S[S_T] = phi2, dphi2, t
    j_eff, m_passive, m_grf, fx, fy, contacts = external_moments(S, row, belt, L, C, grf_mode, commit)
    S[S_PHI2], S[S_DPHI2], S[S_T] = phi2_s, dphi2_s, t_s
    return (m_hyd + friction_torque(dphi2, row[G_DPHI3], L) + m_grf + m_passive) / j_eff, contacts


@hot_njit
def _heun(
    S: np.ndarray,
    t: float,
    h: float,
    f_mean: float,
    row_a: np.ndarray,
    row_b: np.ndarray,
    T: np.ndarray,
    belt: float,
    L: np.ndarray,
    C: np.ndarray,
    grf_mode: int,
) -> int:
    """One Heun step of the mechanics over [t, t+h] (gait samples ``row_a`` at t and ``row_b``
    at t+h) with the actuator force f_mean [N]. Updates φ2, φ̇2, φ̈2 in ``S``; returns the
    contact points that changed between the two stages (0: none)."""
    phi2, dphi2 = S[S_PHI2], S[S_DPHI2]
    _, ratio_a = transmission(math.pi + phi2 - row_a[G_PHI3], T)
    acc_a, c_a = _shank_accel(S, phi2, dphi2, t, row_a, f_mean * ratio_a, belt, L, C, grf_mode, True)
    phi2_b, dphi2_b = phi2 + h * dphi2, dphi2 + h * acc_a
    _, ratio_b = transmission(math.pi + phi2_b - row_b[G_PHI3], T)
    acc_b, c_b = _shank_accel(S, phi2_b, dphi2_b, t + h, row_b, f_mean * ratio_b, belt, L, C, grf_mode, False)
    S[S_DDPHI2] = 0.5 * (acc_a + acc_b)
    S[S_PHI2] = phi2 + 0.5 * h * (dphi2 + dphi2_b)
    S[S_DPHI2] = dphi2 + h * S[S_DDPHI2]
    return c_a ^ c_b


@hot_njit
def step_scratch_size(n_rails: int, n_gait_columns: int) -> int:
    """Length of the float64 work array ``plant_step_into`` needs."""
    return 4 * n_gait_columns + 20 + 3 * n_rails


@hot_njit
def plant_step_into(
    S: np.ndarray,
    hist: np.ndarray,
    cmd: np.ndarray,
    I: np.ndarray,
    G: np.ndarray,
    period: float,
    belt: float,
    H: np.ndarray,
    rails: np.ndarray,
    T: np.ndarray,
    L: np.ndarray,
    C: np.ndarray,
    grf_mode: int,
    out: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """Advance one plant by one control period under valve command ``cmd`` (4 rail indices).

    ``hist`` (n_hist × 4, int64) holds the commands of the last periods, newest first; it is
    shifted here. ``I`` holds the integrator settings (``I_*``), ``out`` receives the
    end-of-period outputs (``O_*``); ``scratch`` is a work array of ``step_scratch_size`` floats.

    Multi-rate scheme, per mechanical step h = dt/n_mech:
    1. every chamber pressure is integrated implicitly along the predicted piston motion: in
       ``n_fine`` sub-steps while its valves move, ``n_settle`` during the settling window
       after, one step otherwise;
    2. the mechanics takes one Heun (explicit trapezoidal) step with the time-mean actuator
       force of the step, which keeps the actuator impulse second-order accurate;
    3. each chamber is corrected for the small difference between the predicted and the actual
       piston displacement through its compressibility 1/β, so the fluid sees exactly the
       volume change the piston made.
    """
    n_rails = rails.shape[0]
    for k in range(hist.shape[0] - 1, 0, -1):
        for i in range(4):
            hist[k, i] = hist[k - 1, i]
    for i in range(4):
        hist[0, i] = cmd[i]

    dt, n_mech, settle = I[I_DT], int(I[I_NMECH]), I[I_SETTLE]
    n_fine, n_settle, n_coarse = int(I[I_NFINE]), int(I[I_NSETTLE]), int(I[I_NCOARSE])
    t_dead = H[HYD_TDEAD]
    h = dt / n_mech
    y = S[S_Y : S_Y + 4 * n_rails].reshape((4, n_rails))
    # the work array, cut into the step's work vectors
    ng = G.shape[1]
    row_a, row_b, row_s, row_e = scratch[0:ng], scratch[ng : 2 * ng], scratch[2 * ng : 3 * ng], scratch[3 * ng : 4 * ng]
    o = 4 * ng
    vol0, vol_pred, vol1 = scratch[o : o + 4], scratch[o + 4 : o + 8], scratch[o + 8 : o + 12]
    p_mean, inv_beta = scratch[o + 12 : o + 16], scratch[o + 16 : o + 20]
    o += 20
    flows, work, y_mean = scratch[o : o + n_rails], scratch[o + n_rails : o + 2 * n_rails], scratch[o + 2 * n_rails :]

    t_start = S[S_T]
    gait_sample(G, t_start, period, row_a)
    z1_0, _ = transmission(math.pi + S[S_PHI2] - row_a[G_PHI3], T)
    chamber_volumes(z1_0, H, vol0)
    for m in range(n_mech):
        t = t_start + m * h
        tau0 = m * h
        phi2, dphi2 = S[S_PHI2], S[S_DPHI2]
        gait_sample(G, t + h, period, row_b)
        # 1. chambers along the predicted piston motion
        phi2_pred = phi2 + h * dphi2 + 0.5 * h * h * S[S_DDPHI2]
        z1_pred, _ = transmission(math.pi + phi2_pred - row_b[G_PHI3], T)
        chamber_volumes(z1_pred, H, vol_pred)
        for i in range(4):
            yi = y[i]
            tgt_end = _valve_target(hist, i, tau0 + h * (1.0 - 1e-9), dt, t_dead)
            moving = not _valve_settled(yi, tgt_end) or _valve_target(hist, i, tau0, dt, t_dead) != tgt_end
            if moving:
                n = n_fine
                S[S_FINE + i] = settle
            elif S[S_FINE + i] > 0.0:
                n = n_settle
                S[S_FINE + i] -= 1.0
            elif n_coarse > 1 and _stiffness(S, i, yi, vol_pred[i], h, rails, H) > STIFF_RATIO:
                n = 1  # the pressure follows the piston quasi-statically: one implicit step is exact enough
            else:
                n = n_coarse
            p_mean[i], inv_beta[i] = _chamber_interval(
                S, i, yi, vol0[i], vol_pred[i], n, h / n, tau0, dt, hist, rails, H, flows, y_mean, work
            )
        f_mean = hydraulic_force(p_mean, H)
        # 2. mechanics: Heun step with the mean actuator force; a foot touching down or lifting
        # off within the step makes the ground force jump, so such a step is redone in
        # N_CONTACT_SUBSTEPS sub-steps (which place the jump to within h/N)
        if _heun(S, t, h, f_mean, row_a, row_b, T, belt, L, C, grf_mode) != 0:
            S[S_PHI2], S[S_DPHI2] = phi2, dphi2
            hs = h / N_CONTACT_SUBSTEPS
            _copy(row_a, row_s)
            for s in range(N_CONTACT_SUBSTEPS):
                gait_sample(G, t + (s + 1) * hs, period, row_e)
                _heun(S, t + s * hs, hs, f_mean, row_s, row_e, T, belt, L, C, grf_mode)
                _copy(row_e, row_s)
        S[S_T] = t + h
        z1_1, _ = transmission(math.pi + S[S_PHI2] - row_b[G_PHI3], T)
        chamber_volumes(z1_1, H, vol1)
        S[S_W_MECH] += f_mean * (z1_1 - z1_0)
        # 3. compressibility correction for the actual displacement: dp = -β dV / V
        for i in range(4):
            dp = -(vol1[i] - vol_pred[i]) / (vol1[i] * inv_beta[i])
            p_i = S[S_P + i] + dp
            if abs(dp) >= PRESSURE_TOL_PA and p_i > H[HYD_PMIN]:
                S[S_P + i] = p_i
                S[S_LV + i], S[S_IB + i] = fluid_state(p_i, H)
            vol0[i] = vol1[i]
        z1_0 = z1_1
        _copy(row_b, row_a)

    plant_outputs_into(S, G, period, belt, H, T, L, C, grf_mode, out, row_a)


@hot_njit
def plant_outputs_into(
    S: np.ndarray,
    G: np.ndarray,
    period: float,
    belt: float,
    H: np.ndarray,
    T: np.ndarray,
    L: np.ndarray,
    C: np.ndarray,
    grf_mode: int,
    out: np.ndarray,
    row: np.ndarray,
) -> None:
    """Evaluate the outputs (``O_*``) at the current state without advancing it; ``row`` is a
    work row of ``G.shape[1]`` floats."""
    gait_sample(G, S[S_T], period, row)
    p = S[S_P : S_P + 4]
    psi = math.pi + S[S_PHI2] - row[G_PHI3]
    z1, ratio = transmission(psi, T)
    f_hyd = hydraulic_force(p, H)
    j_eff, m_passive, m_grf, fx, fy, _ = external_moments(S, row, belt, L, C, grf_mode, False)
    m_fric = friction_torque(S[S_DPHI2], row[G_DPHI3], L)
    out[O_MHYD] = f_hyd * ratio
    out[O_FHYD] = f_hyd
    out[O_RATIO] = ratio
    out[O_Z1] = z1
    out[O_PSI] = psi
    out[O_DPSI] = S[S_DPHI2] - row[G_DPHI3]
    out[O_MGRF] = m_grf
    out[O_FX] = fx
    out[O_FY] = fy
    out[O_MEXT] = m_fric + m_grf + m_passive
    out[O_JEFF] = j_eff
    out[O_DDPHI2] = (out[O_MHYD] + out[O_MEXT]) / j_eff


@numba.njit(cache=True, error_model="numpy")
def warm_contact_memory(
    S: np.ndarray, G: np.ndarray, period: float, belt: float, L: np.ndarray, C: np.ndarray, n_steps: int
) -> None:
    """Bring the contact memory of ``S`` into its steady state at time ``S[S_T]``.

    Runs the contact model along the reference motion over the preceding gait cycle (the foot
    may already be on the ground at the start of an episode, anchored since its touch-down).
    """
    t_end = S[S_T]
    phi2, dphi2 = S[S_PHI2], S[S_DPHI2]
    row = np.empty(G.shape[1])
    for i in range(4):
        S[S_MEM + i] = math.nan
    for k in range(n_steps + 1):
        t = t_end - period + period * k / n_steps
        gait_sample(G, t, period, row)
        S[S_T] = t
        S[S_PHI2] = row[G_PHI2]
        S[S_DPHI2] = row[G_DPHI2]
        external_moments(S, row, belt, L, C, GRF_MODEL, True)
    S[S_T], S[S_PHI2], S[S_DPHI2] = t_end, phi2, dphi2
