"""The compiled environment step: action check, switching loss, plant, sensors, observation,
reward and termination in one call (shared by ``KneeExoEnv`` and the vectorised environment).

Keeping the whole step in one compiled function is what makes the environment fast: the
Python side only converts the action, draws no random numbers per step (noise comes from a
pre-drawn block) and builds the ``info`` dict.
"""

from __future__ import annotations

import math

import numpy as np

from exo_env.plant import kernel as K
from exo_env.plant.contact import CONTACT_SIZE
from exo_env.plant.hydraulics import FLUID_TABLE_P_MAX, HYD_ARRAY_SIZE, HYD_BETA0, HYD_Z1MAX, chamber_volumes
from exo_env.plant.jit import hot_njit
from exo_env.plant.leg import LEG_ARRAY_FIELDS

LEG_SIZE = len(LEG_ARRAY_FIELDS)

# --- episode settings (float64 array E) ---------------------------------------------------------
E_ANGLE_STD, E_RATE_STD, E_TORQUE_STD, E_TORQUE_SENSOR = 0, 1, 2, 3  # rad, rad/s, N·m, 0/1
E_W1, E_W2, E_W3, E_BOUND_DEG, E_N_PREVIEW, E_N_STEPS, E_W4 = 4, 5, 6, 7, 8, 9, 10
E_PREVIEW_TORQUE = 11  # 0/1: the preview also gives the reference knee torque M_req at each step
# the sensor model (``exo_env.sensors.SensorModel``; all 0 for the thesis's ideal sensors) and
# the episode's draws of its errors
E_ANGLE_RES, E_INL_AMP, E_INL_PHASE = 12, 13, 14  # encoder LSB [rad], INL amplitude [rad], phase [rad]
E_RATE_FROM_ANGLE, E_RATE_ALPHA = 15, 16  # 0/1: rate = filtered difference of the angle; filter α
E_TQ_GAIN, E_TQ_OFFSET, E_TQ_DRIFT, E_T0 = 17, 18, 19, 20  # g [-], b0 [N·m], b1 [N·m/s], t0 [s]
E_SIZE = 21

# --- per-step results (float64 array R) ---------------------------------------------------------
R_REWARD, R_ESH, R_ERR_DEG, R_TERMINATED, R_REASON = 0, 1, 2, 3, 4
R_ANGLE_MEAS, R_RATE_MEAS, R_EXT_MEAS = 5, 6, 7
R_RATE_FILT = 8  # the rate filter's state (``rate_from_angle``) [rad/s]
R_SIZE = 9
REASONS = ("", "angle-error", "stroke", "non-finite", "runaway")
# A finite state beyond physics ("runaway", an unstable plant of extreme parameters): a shank
# rate beyond the observation bound (walking peaks below 10 rad/s) or a chamber pressure beyond
# the fluid table's top (twice the highest admissible rail). Its cost, squared by a reward
# normaliser, could overflow; the episode ends like a non-finite one.
RUNAWAY_RATE_RAD_S = 100.0
RUNAWAY_PRESSURE_PA = FLUID_TABLE_P_MAX

# --- info scalars (float64 array, in this order), then pressures (4) and GRF force (2) ----------
INFO_SCALARS = (
    "t",
    "shank_angle",
    "shank_angle_ref",
    "shank_rate",
    "shank_rate_ref",
    "knee_angle",
    "knee_angle_ref",
    "actuator_force",
    "actuator_torque",
    "grf_torque",
    "grf_torque_ref",
    "knee_torque_ref",
    "ext_torque",
    "transmission_ratio",
    "piston_position",
    "switching_energy",
    "energy_in",
    "energy_drawn",
    "energy_throttle",
    "energy_returned",
    "work_on_knee",
)
INFO_SIZE = len(INFO_SCALARS) + 6

# --- counters (int64 array N) --------------------------------------------------------------------
N_STEPS, N_FORCE_SWITCHES, N_LEVEL, N_VALVE = 0, 1, 2, 3  # N_VALVE..N_VALVE+3: per chamber
N_SIZE = 7


@hot_njit
def command_code(cmd: np.ndarray, n_rails: int) -> int:
    """Mixed-radix code of a valve command (chamber A is the least significant digit)."""
    code = 0
    for i in range(3, -1, -1):
        code = code * n_rails + cmd[i]
    return code


@hot_njit
def _put(obs: np.ndarray, i: int, value: float, low: np.ndarray, high: np.ndarray) -> None:
    """obs[i] = value clipped into [low[i], high[i]] (±inf land on the bounds); NaN is not
    stored: obs[i] keeps its last value."""
    if value == value:
        obs[i] = min(max(value, low[i]), high[i])


@hot_njit
def _keep_finite(buf: np.ndarray, i: int, value: float) -> None:
    """buf[i] = value if it is finite; otherwise buf[i] keeps its last (finite) value."""
    if math.isfinite(value):
        buf[i] = value


@hot_njit
def fill_observation(
    S: np.ndarray,
    G: np.ndarray,
    period: float,
    dt: float,
    row: np.ndarray,
    out: np.ndarray,
    cmd: np.ndarray,
    E: np.ndarray,
    R: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    obs: np.ndarray,
    ahead: np.ndarray,
    T: np.ndarray,
) -> None:
    """Write the observation (layout: ``KneeExoEnv.observation_names``) into ``obs``, clipped
    into [low, high]; an entry whose value is NaN keeps its previous (finite) value, so no NaN
    ever leaves the environment (the step reports the non-finite state as its termination).
    ``row`` is the gait sample at the current time, ``ahead`` a work row of ``G.shape[1]``,
    ``T`` the transmission's constants.

    Every entry is a function of what a real controller has (docs/MODEL.md, "What a controller
    observes"): the measurements in ``R`` (with their noise), the gait reference in ``G`` (whose
    reference knee torque is the *nominal* leg's inverse dynamics, see ``KneeExoEnv``), the
    nominal transmission ``T`` and the controller's own last command. Nothing here reads the
    plant's state ``S`` except the time: in particular the knee angle and the transmission
    ratio dz1/dψ are computed from the *measured* shank angle, not from the true one."""
    t = S[K.S_T]
    n_prev = int(E[E_N_PREVIEW])
    torque_prev = E[E_PREVIEW_TORQUE] > 0.5
    _put(obs, 0, R[R_ANGLE_MEAS], low, high)
    _put(obs, 1, R[R_RATE_MEAS], low, high)
    _put(obs, 2, row[K.G_PHI2], low, high)
    _put(obs, 3, row[K.G_DPHI2], low, high)
    _put(obs, 4, row[K.G_DDPHI2], low, high)
    k = 5
    for j in range(1, n_prev + 1):
        K.gait_sample(G, t + j * dt, period, ahead)
        _put(obs, k, ahead[K.G_PHI2], low, high)
        _put(obs, k + 1, ahead[K.G_DPHI2], low, high)
        k += 2
        if torque_prev:
            _put(obs, k, ahead[K.G_MKNEE], low, high)
            k += 1
    _put(obs, k, row[K.G_MKNEE], low, high)
    psi_meas = math.pi + R[R_ANGLE_MEAS] - row[K.G_PHI3]  # measured knee angle ψ (thigh from the gait)
    _put(obs, k + 1, psi_meas, low, high)
    _put(obs, k + 2, R[R_RATE_MEAS] - row[K.G_DPHI3], low, high)
    _put(obs, k + 3, row[K.G_DPHI2] - row[K.G_DPHI3], low, high)
    _put(obs, k + 4, row[K.G_PHI1], low, high)
    _put(obs, k + 5, K.transmission(psi_meas, T)[1], low, high)  # dz1/dψ at the measured ψ
    _put(obs, k + 6, R[R_EXT_MEAS], low, high)
    _put(obs, k + 7, E[E_TORQUE_SENSOR], low, high)
    for i in range(4):
        _put(obs, k + 8 + i, cmd[i], low, high)
    phase = 2.0 * math.pi * (t % period) / period
    _put(obs, k + 12, math.sin(phase), low, high)
    _put(obs, k + 13, math.cos(phase), low, high)


@hot_njit
def measure(
    S: np.ndarray, out: np.ndarray, E: np.ndarray, normals: np.ndarray, R: np.ndarray, dt: float, first: bool
) -> None:
    """Measurements of the shank angle, rate and (with a sensor) the external torque: the true
    signals with the white noise ``normals`` (scaled by ``E_*_STD``) and the sensor model's
    effects (``exo_env.sensors.SensorModel``: encoder rounding and non-linearity, the rate by
    differentiation, the torque sensor's gain error, offset and drift). ``first``: the episode's
    first sample (at reset), which starts the rate filter on the true rate (the encoder was read
    before the episode began) and the difference on the angle one period earlier."""
    angle = S[K.S_PHI2] + E[E_ANGLE_STD] * normals[0]
    if E[E_INL_AMP] > 0.0:
        angle += E[E_INL_AMP] * math.sin(out[K.O_PSI] + E[E_INL_PHASE])
    lsb = E[E_ANGLE_RES]
    if lsb > 0.0:
        angle = lsb * math.floor(angle / lsb + 0.5)
    if E[E_RATE_FROM_ANGLE] > 0.5:
        if first:
            R[R_RATE_FILT] = S[K.S_DPHI2]
            R[R_ANGLE_MEAS] = angle - dt * S[K.S_DPHI2]
        alpha = E[E_RATE_ALPHA]
        R[R_RATE_FILT] = alpha * R[R_RATE_FILT] + (1.0 - alpha) * (angle - R[R_ANGLE_MEAS]) / dt
        R[R_RATE_MEAS] = R[R_RATE_FILT]
    else:
        R[R_RATE_MEAS] = S[K.S_DPHI2] + E[E_RATE_STD] * normals[1]
    R[R_ANGLE_MEAS] = angle
    if E[E_TORQUE_SENSOR] > 0.5:
        m = (1.0 + E[E_TQ_GAIN]) * out[K.O_MEXT] + E[E_TQ_OFFSET] + E[E_TQ_DRIFT] * (S[K.S_T] - E[E_T0])
        R[R_EXT_MEAS] = m + E[E_TORQUE_STD] * normals[2]
    else:
        R[R_EXT_MEAS] = 0.0


@hot_njit
def fill_info(S: np.ndarray, row: np.ndarray, out: np.ndarray, R: np.ndarray, t0: float, info: np.ndarray) -> None:
    """The ``info`` values (``INFO_SCALARS``, then the pressures and the GRF force); a value that
    is not finite is not stored (the entry keeps its last finite value, see ``_keep_finite``)."""
    _keep_finite(info, 0, S[K.S_T] - t0)
    _keep_finite(info, 1, S[K.S_PHI2])
    _keep_finite(info, 2, row[K.G_PHI2])
    _keep_finite(info, 3, S[K.S_DPHI2])
    _keep_finite(info, 4, row[K.G_DPHI2])
    _keep_finite(info, 5, out[K.O_PSI])
    _keep_finite(info, 6, math.pi + row[K.G_PHI2] - row[K.G_PHI3])
    _keep_finite(info, 7, out[K.O_FHYD])
    _keep_finite(info, 8, out[K.O_MHYD])
    _keep_finite(info, 9, out[K.O_MGRF])
    _keep_finite(info, 10, row[K.G_MGRF])
    _keep_finite(info, 11, row[K.G_MKNEE])
    _keep_finite(info, 12, out[K.O_MEXT])
    _keep_finite(info, 13, out[K.O_RATIO])
    _keep_finite(info, 14, out[K.O_Z1])
    _keep_finite(info, 15, R[R_ESH])
    _keep_finite(info, 16, S[K.S_E_IN])
    _keep_finite(info, 17, S[K.S_E_GROSS])
    _keep_finite(info, 18, S[K.S_E_THROTTLE])
    _keep_finite(info, 19, S[K.S_E_RETURN])
    _keep_finite(info, 20, S[K.S_W_MECH])
    for i in range(4):
        _keep_finite(info, 21 + i, S[K.S_P + i])
    _keep_finite(info, 25, out[K.O_FX])
    _keep_finite(info, 26, out[K.O_FY])


# --- layout of the step's integer array Z and float scratch array W ------------------------------
Z_CMD, Z_COUNTERS = 0, 4  # previous valve command (4), then the counters (N_*)
Z_SIZE = 4 + N_SIZE
W_OUT = 0
W_R = W_OUT + K.O_SIZE
W_ROW = W_R + R_SIZE
W_INFO = W_ROW + K.G_SIZE
W_VOL = W_INFO + INFO_SIZE  # chamber volumes (4)
W_AHEAD = W_VOL + 4  # a gait row for the preview
W_PLANT = W_AHEAD + K.G_SIZE  # then the plant step's work array to the end (kernel.step_scratch_size)


def work_size(n_rails: int) -> int:
    """Length of the float work array W of a plant with ``n_rails`` pressure rails."""
    return W_PLANT + K.step_scratch_size(n_rails, K.G_SIZE)


# --- the plant's constants packed into one array (fewer arguments = a cheaper call) ----------
PK_PERIOD, PK_BELT, PK_GRF = 0, 1, 2  # gait period [s], belt speed [m/s], GRF mode
PK_I = 3
PK_H = PK_I + K.I_SIZE
PK_T = PK_H + HYD_ARRAY_SIZE
PK_L = PK_T + 5
PK_C = PK_L + LEG_SIZE
PK_RAILS = PK_C + CONTACT_SIZE  # then the rail pressures to the end


def pack_plant(plant) -> np.ndarray:
    """The constants of an ``exo_env.plant.plant.Plant`` in the layout ``PK_*``."""
    head = [plant.gait.period_s, plant.gait.belt_speed_m_s, float(plant.grf_mode)]
    return np.concatenate([head, plant.I, plant.H, plant.T, plant.L, plant.C, plant.rails])


@hot_njit
def env_step(
    cmd: np.ndarray,
    normals: np.ndarray,
    k_normal: int,
    t0: float,
    S: np.ndarray,
    hist: np.ndarray,
    Z: np.ndarray,
    W: np.ndarray,
    PK: np.ndarray,
    E: np.ndarray,
    G: np.ndarray,
    code_table: np.ndarray,
    bounds: np.ndarray,
    obs: np.ndarray,
) -> bool:
    """One environment step; returns False (and changes nothing) if ``cmd`` is not a valid
    valve command. ``normals[k_normal]`` are this step's three standard-normal draws, ``t0`` the
    episode's start time, ``Z`` and ``W`` the integer and float work arrays (``Z_*``, ``W_*``),
    ``PK`` the packed plant constants (``pack_plant``), ``E`` the episode settings,
    ``code_table`` (2 × n_rails⁴) the level and the force class of each command code
    (``Plant.code_table``; a force switch is a change of force class), ``bounds``
    the observation bounds (2 × n). Results land in ``Z``, ``W`` and ``obs``. Allocates nothing
    (``W`` has ``work_size`` floats), so it is compiled without numba's reference counting."""
    period, belt, grf_mode = PK[PK_PERIOD], PK[PK_BELT], int(PK[PK_GRF])
    I, H, T = PK[PK_I:PK_H], PK[PK_H:PK_T], PK[PK_T:PK_L]
    L, C, rails = PK[PK_L:PK_C], PK[PK_C:PK_RAILS], PK[PK_RAILS:]
    cmd_prev, counters = Z[Z_CMD : Z_CMD + 4], Z[Z_COUNTERS:]
    out, R = W[W_OUT : W_OUT + K.O_SIZE], W[W_R : W_R + R_SIZE]
    row, info = W[W_ROW : W_ROW + K.G_SIZE], W[W_INFO : W_INFO + INFO_SIZE]
    n_rails = rails.shape[0]
    if cmd.shape[0] != 4:
        return False
    for i in range(4):
        if cmd[i] < 0 or cmd[i] >= n_rails:
            return False
    # switching loss of the command change (Eq. 4.17, β = β0) at the current chamber volumes
    vol = W[W_VOL : W_VOL + 4]
    chamber_volumes(out[K.O_Z1], H, vol)
    e_sh = 0.0
    class_prev = code_table[1, command_code(cmd_prev, n_rails)]
    for i in range(4):
        if cmd[i] != cmd_prev[i]:
            dp = rails[cmd[i]] - rails[cmd_prev[i]]
            e_sh += 0.5 * vol[i] * dp * dp / H[HYD_BETA0]
            counters[N_VALVE + i] += 1
        cmd_prev[i] = cmd[i]
    code = command_code(cmd, n_rails)
    counters[N_LEVEL] = code_table[0, code]
    if code_table[1, code] != class_prev:  # a change of force, not merely of command
        counters[N_FORCE_SWITCHES] += 1
    e_in_before = S[K.S_E_IN]
    K.plant_step_into(S, hist, cmd, I, G, period, belt, H, rails, T, L, C, grf_mode, out, W[W_PLANT:])
    counters[N_STEPS] += 1
    measure(S, out, E, normals[k_normal], R, I[K.I_DT], False)

    K.gait_sample(G, S[K.S_T], period, row)
    err_deg = math.degrees(S[K.S_PHI2] - row[K.G_PHI2])
    err_rate = S[K.S_DPHI2] - row[K.G_DPHI2]
    w1, bound = E[E_W1], E[E_BOUND_DEG]
    reward = -(w1 * err_deg * err_deg + E[E_W2] * err_rate * err_rate + E[E_W3] * e_sh)
    reward -= E[E_W4] * (S[K.S_E_IN] - e_in_before)  # supply energy of this step (optional W4)
    # a non-finite state, or a cost that overflowed (extreme weights and errors), ends the episode
    finite = math.isfinite(reward)
    for k in range(K.S_MEM):
        if not math.isfinite(S[k]):
            finite = False
    runaway = abs(S[K.S_DPHI2]) > RUNAWAY_RATE_RAD_S
    for i in range(4):
        if S[K.S_P + i] > RUNAWAY_PRESSURE_PA:
            runaway = True
    reason = 0
    if not finite:
        reason = 3
    elif runaway:
        reason = 4
    elif out[K.O_Z1] < 0.0 or out[K.O_Z1] > H[HYD_Z1MAX]:
        reason = 2
    elif abs(err_deg) > bound:
        reason = 1
    if reason > 0:
        # charge the remaining steps at the cost of the angle bound: ending early never pays
        remaining = max(0.0, E[E_N_STEPS] - counters[N_STEPS])
        if reason <= 2:
            reward -= remaining * w1 * bound * bound
        else:  # the step's own cost is meaningless (non-finite or runaway): the full charge
            reward = -E[E_N_STEPS] * w1 * bound * bound
    R[R_REWARD] = reward
    R[R_ESH] = e_sh
    R[R_ERR_DEG] = err_deg
    R[R_TERMINATED] = 1.0 if reason > 0 else 0.0
    R[R_REASON] = reason
    fill_observation(S, G, period, I[K.I_DT], row, out, cmd, E, R, bounds[0], bounds[1], obs, W[W_AHEAD:W_PLANT], T)
    fill_info(S, row, out, R, t0, info)
    return True
