"""The tracking-error estimator on the nominal model: ``mpc-long``'s, for any controller.

At each decision it turns the observation into the estimated tracking error (ê, ê̇) and the
disturbance torque d̂, with the nominal period model along the reference
(:mod:`exo_env.plant.period_model`) and the filters of :mod:`exo_env.plant.tracking_filters`:
``"kalman-d"``, the augmented Kalman filter over (e, ė, d_r, d_a, δ_T, δ_A) (``_kalman_d``);
``"rate"``, a scalar filter integrating the measured rate error; ``"kalman"``, a two-state
filter over (e, ė); ``"none"``, the measurements; ``"auto"``: ``"rate"`` under small rate noise
with the torque sensor, else ``"kalman-d"``. The long-horizon MPC (``baselines.mpc_long``, whose
docstring describes the filters) runs it as the first stage of its compiled step;
:class:`NominalEstimator` runs it alone, for a controller that reads the estimate (a learned
policy, for instance). It reads only what a controller has: the measured signals, the
description's nominal model, the valve commands applied (the previous command is observed).

The compiled stage works on two arrays: the parameters Q (``Q_*``, :data:`Q_ESTIMATOR_SIZE`
entries) and the state X (``X_*``, :data:`X_ESTIMATOR_SIZE` entries); a controller that embeds
the stage appends entries of its own after these.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numba
import numpy as np

from exo_env.plant.period_model import (
    P_C_T,
    P_D,
    P_IN_T,
    P_K,
    P_MEXT,
    P_S_A,
    P_S_T,
    T_A,
    T_B,
    T_C,
    T_G,
    T_PHI,
    T_SIZE,
    PreviewTables,
    build_preview_tables,
    valve_loss_table,
)
from exo_env.plant.tracking_filters import innovation, kalman2, kalman_predict, kalman_update, rate_filter

ESTIMATORS = ("kalman", "none", "rate", "kalman-d")
EST_KALMAN, EST_NONE, EST_RATE, EST_KALMAN_D = range(4)
AUTO_RATE_STD_LIMIT = 0.05  # rad/s: a better rate measurement is integrated as is ("rate")
AUTO_ANGLE_STD_LIMIT = 0.02  # rad: with a worse angle measurement d is not estimated
# the filter's angle process noise [rad] where the rate noise exceeds AUTO_RATE_STD_LIMIT
# (noise-aware; tuned with mpc-long on large-noise, seeds 0-5)
NOISY_ANGLE_PROCESS_STD = 1e-3

# observation positions (``observation_layout``)
OB_ANGLE, OB_RATE, OB_ANGLE_REF, OB_RATE_REF, OB_KNEE, OB_EXT, OB_SENSOR, OB_VALVE = 0, 1, 2, 3, 4, 5, 6, 7
OB_SIN, OB_COS = 11, 12
OBSERVATION_NAMES = (
    "shank_angle",
    "shank_rate",
    "shank_angle_ref",
    "shank_rate_ref",
    "knee_angle",
    "ext_torque",
    "torque_sensor",
    "valve_a",
    "valve_b",
    "valve_c",
    "valve_d",
    "phase_sin",
    "phase_cos",
)

PACKED_LEVEL_OF_CODE = len(OBSERVATION_NAMES)  # in the packed integer buffer, after the layout

# parameter array Q: whether the torque sensor is used, the angle and rate process variances
# [rad², (rad/s)²], the measurement variances [rad², (rad/s)²], the disturbance low-pass gain,
# the estimator (ESTIMATORS index), the control period Ts [s], the gait period [s], the grid
# step [s] and its steps per control period
Q_USE_D, Q_QACC, Q_RANG, Q_RRATE, Q_DGAIN, Q_EST, Q_TS, Q_PERIOD, Q_H, Q_M, Q_QRATE = range(11)
# the augmented filter (``kalman-d``): process variances of d_s [(N·m)²] and d_a [(N·m)²] per
# period, of the ground anchors' offsets [m²], the torque measurement's variance [(N·m)²], the
# prior variances of d_s and d_a [(N·m)²], the valves' loss in its forces (0/1), the torque
# innovation's jump gate [σ], an anchor's variance at touch-down [m²]
Q_QDS, Q_QDA, Q_QDELTA, Q_RTORQUE, Q_PDS0, Q_PDA0, Q_KD_VLOSS, Q_KD_GATE, Q_PDELTA0 = range(11, 20)
Q_ESTIMATOR_SIZE = 20
# state array X: (ê, ê̇), the two-state filter's covariance (P00, P01, P11), d̂, whether started,
# the forces of the period just ended as the controller predicted them (F_old, F_new: the
# two-state filter's, set by the controller), the level applied when the last estimate was made
X_E, X_DE, X_P00, X_P01, X_P11, X_D, X_STARTED, X_FOLD, X_FAPPLIED, X_KPREV = range(10)
X_MODEL = 10  # the model of the period just started (T_SIZE entries), for the next prediction
# the augmented filter (``_kalman_d``): its state z (``KF_*``), then its covariance (KF_N × KF_N)
KF_E, KF_DE, KF_DR, KF_DA, KF_DT, KF_DAN = range(6)
KF_N = 6
X_KF = X_MODEL + T_SIZE
X_KD_J = X_KF + KF_N + KF_N * KF_N  # the last estimate's grid position (index, fraction)
X_KD_FR = X_KD_J + 1
X_KD_LOLD = X_KD_J + 2  # the level applied before the period now starting (its F_old)
X_ESTIMATOR_SIZE = X_KD_J + 3
# NominalEstimator's packed buffers (``packed_arrays``): floats Q | X | (ê, ê̇) | the levels'
# forces; integers: the observation layout | the level of each command code
PACKED_X0 = Q_ESTIMATOR_SIZE + X_ESTIMATOR_SIZE
PACKED_FORCES = PACKED_X0 + 2
VARIANCE_FLOOR_ANGLE = (1e-4) ** 2  # rad²: a noise-free measurement is still trusted finitely
VARIANCE_FLOOR_RATE = (1e-3) ** 2  # (rad/s)²
# the augmented filter's priors at the first step [N·m]: d_s as good as unknown (the first torque
# measurement sets it, the error being known to be 0 there); d_a of the order of the force
# levels' steady-state error (≈ 150 N of valve loss through r ≈ 0.05 m/rad)
PRIOR_DS_STD_NM, PRIOR_DA_STD_NM = 100.0, 5.0
# the filters' rate process noise per period [rad/s] unless given: the two-state filter's, and the
# augmented one's, whose model has the valves' loss and the disturbance (its one-period rate
# error from the true state: ≈ 0.06 rad/s in the periods that hold the level)
RATE_PROCESS_STD_KALMAN, RATE_PROCESS_STD_KALMAN_D = 0.1, 0.05


def observation_layout(description: Any, who: str = "the nominal estimator") -> np.ndarray:
    """Positions of :data:`OBSERVATION_NAMES` in the description's observation (``OB_*`` order);
    a ValueError naming ``who`` and the missing names if the observation lacks any."""
    names = list(description.observation_names)
    missing = [n for n in OBSERVATION_NAMES if n not in names]
    if missing:
        raise ValueError(f"{who}: observation lacks {', '.join(missing)}")
    return np.array([names.index(n) for n in OBSERVATION_NAMES], dtype=np.int64)


@numba.njit(cache=True)
def interp_row(table: np.ndarray, j: int, fr: float, out: np.ndarray) -> None:
    for c in range(table.shape[1]):
        out[c] = (1.0 - fr) * table[j, c] + fr * table[j + 1, c]


@numba.njit(cache=True)
def interp_at(points: np.ndarray, j: int, fr: float, col: int) -> float:
    return (1.0 - fr) * points[j, col] + fr * points[j + 1, col]


@numba.njit(cache=True)
def _kalman_d(
    X: np.ndarray,
    Q: np.ndarray,
    sensor: bool,
    e_m: float,
    de_m: float,
    m_meas: float,
    points: np.ndarray,
    j: int,
    fr: float,
    f_old: float,
    f_new: float,
) -> tuple[float, float]:
    """One period of the augmented filter; returns (ê, ê̇). The state (``KF_*``) is
    z = (e, ė, d_r, d_a, δ_T, δ_A): the tracking error, the external torque's model error the
    sensor sees (d_r), the actuator's force error it does not (d_a) [N·m], and the offsets of the
    toe's and the ankle's ground anchors from the reference's [m]. The disturbance of the model,
    d = d_r + d_a + s_T(t) δ_T + s_A(t) δ_A, with s(t) the sensitivities of M_ext to the anchors.

    Prediction over the period just ended (its model ``X[X_MODEL:]``, d not folded in): the
    rate by the period model, ė⁺ = Φ10 e + Φ11 ė + a1 F_old + b1 F_new + c1 + g1 d̄ (the
    sensitivities at the period's middle), the angle by its trapezoidal integral
    e⁺ = e + Ts/2 (ė + ė⁺) (as ``kalman2``); d_r, d_a and the anchors random walks, except that a
    point touching down in the reference during the period is anchored where the shank puts
    it, δ⁺ = c (e + Ts/2 ė) (c: the anchor's shift per radian of shank error). Measurements:
    e_m = e + v, ė_m = ė + v and, with the torque sensor,
    M_ext,meas = M_ext*(t) - K(t) e - D(t) ė + d_r + s_T(t) δ_T + s_A(t) δ_A + v. Without it d_r
    is held at 0 (it would be indistinguishable from d_a) and the rest is estimated through the
    dynamics (integral action)."""
    n = KF_N
    nn = n * n
    W = np.zeros(4 * nn + 5 * n)  # one allocation for every matrix of the step
    P = W[0:nn].reshape((n, n))
    A = W[nn : 2 * nn].reshape((n, n))
    Qn = W[2 * nn : 3 * nn].reshape((n, n))
    T = W[3 * nn : 4 * nn + n].reshape((n + 1, n))
    xs = W[4 * nn + n : 4 * nn + 2 * n]
    u = W[4 * nn + 2 * n : 4 * nn + 3 * n]
    h = W[4 * nn + 3 * n : 4 * nn + 4 * n]
    hm = W[4 * nn + 4 * n : 4 * nn + 5 * n]
    half = 0.5 * Q[Q_TS]
    qr = Q[Q_QRATE]
    Qn[KF_E, KF_E], Qn[KF_E, KF_DE], Qn[KF_DE, KF_DE] = Q[Q_QACC] + half * half * qr, half * qr, qr
    Qn[KF_DE, KF_E] = Qn[KF_E, KF_DE]
    k_now = interp_at(points, j, fr, P_K)
    started = X[X_STARTED] > 0.5
    if started:
        for i in range(n):
            xs[i] = X[X_KF + i]
            for q in range(n):
                P[i, q] = X[X_KF + n + i * n + q]
        mo = X[X_MODEL : X_MODEL + T_SIZE]
        u1 = mo[T_A + 1] * f_old + mo[T_B + 1] * f_new + mo[T_C + 1]
        g1 = mo[T_G + 1]
        # the period just ended: from the last decision's grid position to this one's
        j0, fr0 = int(X[X_KD_J]), X[X_KD_FR]
        jm = j0 + int(Q[Q_M]) // 2
        A[KF_DE, KF_E], A[KF_DE, KF_DE] = mo[T_PHI + 2], mo[T_PHI + 3]
        A[KF_DE, KF_DR], A[KF_DE, KF_DA] = g1, g1
        A[KF_DE, KF_DT] = g1 * interp_at(points, jm, fr0, P_S_T)
        A[KF_DE, KF_DAN] = g1 * interp_at(points, jm, fr0, P_S_A)
        for q in range(n):
            A[KF_E, q] = half * A[KF_DE, q]
        A[KF_E, KF_E] += 1.0
        A[KF_E, KF_DE] += half
        u[KF_E], u[KF_DE] = half * u1, u1
        A[KF_DR, KF_DR], A[KF_DA, KF_DA] = 1.0, 1.0
        for point in range(2):
            iz = KF_DT + point
            was_in = interp_at(points, j0, fr0, P_IN_T + point) > 0.5
            is_in = interp_at(points, j, fr, P_IN_T + point) > 0.5
            if is_in and not was_in:  # touch-down: the anchor is set by the shank's error
                # then, e + τ ė after the τ from the period's start to the reference's touch-down
                jc = j0 + 1
                while jc < j0 + int(Q[Q_M]) and points[jc, P_IN_T + point] < 0.5:
                    jc += 1
                tau = min(max((jc - j0 - fr0) * Q[Q_H], 0.0), Q[Q_TS])
                c = points[jc, P_C_T + point]
                A[iz, KF_E], A[iz, KF_DE] = c, c * tau
                Qn[iz, iz] = Q[Q_PDELTA0]
            else:
                A[iz, iz] = 1.0
                if is_in:
                    Qn[iz, iz] = Q[Q_QDELTA]
        if sensor:
            Qn[KF_DR, KF_DR] = Q[Q_QDS]
        Qn[KF_DA, KF_DA] = Q[Q_QDA]
    else:  # x⁻ = 0 exactly (started on the reference), P⁻ = the process noise and the priors
        if sensor:
            Qn[KF_DR, KF_DR] = Q[Q_PDS0]
        Qn[KF_DA, KF_DA] = Q[Q_PDA0]
        for point in range(2):
            if interp_at(points, j, fr, P_IN_T + point) > 0.5:  # on the ground already
                Qn[KF_DT + point, KF_DT + point] = Q[Q_PDELTA0]
    X[X_KD_J], X[X_KD_FR] = j, fr
    kalman_predict(xs, P, A, u, Qn, T)
    m_ref = interp_at(points, j, fr, P_MEXT)
    if sensor:
        h[KF_E], h[KF_DE], h[KF_DR] = -k_now, -interp_at(points, j, fr, P_D), 1.0
        h[KF_DT], h[KF_DAN] = interp_at(points, j, fr, P_S_T), interp_at(points, j, fr, P_S_A)
        gate = Q[Q_KD_GATE]
        if gate > 0.0 and started:
            # a torque innovation beyond `gate` standard deviations is a jump of d_r (a contact
            # event the reference's timing does not match): d_r's variance is raised until the
            # innovation is 1σ, so that the jump goes to d_r, not to the angle through K
            nu, s_m = innovation(xs, P, h, m_ref, m_meas, Q[Q_RTORQUE])
            if nu * nu > gate * gate * s_m:
                P[KF_DR, KF_DR] += nu * nu - s_m
    k = T[n]  # scratch
    hm[KF_E] = 1.0
    kalman_update(xs, P, hm, 0.0, e_m, Q[Q_RANG], k)
    hm[KF_E], hm[KF_DE] = 0.0, 1.0
    kalman_update(xs, P, hm, 0.0, de_m, Q[Q_RRATE], k)
    if sensor:
        kalman_update(xs, P, h, m_ref, m_meas, Q[Q_RTORQUE], k)
    for i in range(n):
        X[X_KF + i] = xs[i]
        for q in range(n):
            X[X_KF + n + i * n + q] = P[i, q]
    return xs[KF_E], xs[KF_DE]


@numba.njit(cache=True)
def estimate(
    obs: np.ndarray,
    ix: np.ndarray,
    Q: np.ndarray,
    X: np.ndarray,
    points: np.ndarray,
    est_steps: np.ndarray,
    forces: np.ndarray,
    level_of_code: np.ndarray,
    n_rails: int,
    v_loss: np.ndarray,
    x0: np.ndarray,
) -> tuple[int, float, int, float]:
    """One estimate from observation ``obs``: writes (ê [rad], ê̇ [rad/s]) into ``x0`` and the
    state X (``X_*``: the filter, d̂, the period model for the next prediction, the level
    applied); returns (j, fr, k_prev, d̂): the decision's grid position (index and fraction in
    ``points``), the level of the previous valve command and the disturbance [N·m]. ``points`` /
    ``est_steps``: the reference's tabulation and the estimator's period models
    (:class:`~exo_env.plant.period_model.PreviewTables`, ``points`` and ``steps``); ``forces``:
    the levels' nominal forces [N]; ``v_loss``: the valves' loss per grid point and level
    (``valve_loss_table``, for ``kalman-d``). ``X[X_STARTED]`` is left to the caller (set to 1
    after its first decision)."""
    period, h, m = Q[Q_PERIOD], Q[Q_H], int(Q[Q_M])
    # time in the cycle from the observed phase
    ph = math.atan2(obs[ix[OB_SIN]], obs[ix[OB_COS]]) / (2.0 * math.pi)
    if ph < 0.0:
        ph += 1.0
    t = ph * period
    xj = t / h
    j = int(xj)
    fr = xj - j
    # level applied over the period just ended (the previous valve command)
    code = 0
    for i in range(3, -1, -1):
        code = code * n_rails + int(obs[ix[OB_VALVE + i]] + 0.5)
    k_prev = level_of_code[code]
    e_m = obs[ix[OB_ANGLE]] - obs[ix[OB_ANGLE_REF]]
    de_m = obs[ix[OB_RATE]] - obs[ix[OB_RATE_REF]]
    # the linear external torque's coefficients at the decision time
    m_ext_ref = (1.0 - fr) * points[j, P_MEXT] + fr * points[j + 1, P_MEXT]
    k_now = (1.0 - fr) * points[j, P_K] + fr * points[j + 1, P_K]
    d_now = (1.0 - fr) * points[j, P_D] + fr * points[j + 1, P_D]
    sensor = Q[Q_USE_D] > 0.5 and obs[ix[OB_SENSOR]] > 0.5
    est_kind = int(Q[Q_EST] + 0.5)
    # 1. estimator (started on the reference: the error is known to be 0 at the first step)
    if est_kind == EST_RATE:
        if X[X_STARTED] < 0.5:
            X[X_E], X[X_DE], X[X_P00] = 0.0, de_m, 0.0
        e, de, X[X_P00] = rate_filter(X[X_E], X[X_DE], X[X_P00], e_m, de_m, Q[Q_TS], Q[Q_QACC], Q[Q_RANG], Q[Q_RRATE])
    elif est_kind == EST_NONE:
        e, de = e_m, de_m
    elif est_kind == EST_KALMAN:
        xs = np.zeros(2)
        P = np.zeros(3)
        phi = np.zeros(4)  # first step: x⁻ = 0 exactly, P⁻ = process noise only
        u = np.zeros(2)
        if X[X_STARTED] > 0.5:
            mo = X[X_MODEL : X_MODEL + T_SIZE]
            xs[0], xs[1] = X[X_E], X[X_DE]
            P[0], P[1], P[2] = X[X_P00], X[X_P01], X[X_P11]
            # rate: the dynamic model (d folded into c); angle: the trapezoidal integral of the
            # rate, e⁻ = e + Ts/2 (ė + ė⁻) — the model's acceleration within the period is off
            # by the force's transient (≈ 0.1° of angle per switch), its rate much less so
            f_new = X[X_FAPPLIED]  # the chosen level's force in the period just ended
            u[1] = mo[T_A + 1] * X[X_FOLD] + mo[T_B + 1] * f_new + mo[T_C + 1]
            half = 0.5 * Q[Q_TS]
            phi[2], phi[3] = mo[T_PHI + 2], mo[T_PHI + 3]
            phi[0], phi[1] = 1.0 + half * phi[2], half * (1.0 + phi[3])
            u[0] = half * u[1]
        # process noise: the rate's (σ_r² per period) enters the trapezoidal angle by Ts/2
        half = 0.5 * Q[Q_TS]
        qr = Q[Q_QRATE]
        kalman2(
            xs,
            P,
            phi,
            u,
            np.array([e_m, de_m]),
            np.array([Q[Q_QACC] + half * half * qr, half * qr, qr]),
            np.array([Q[Q_RANG], Q[Q_RRATE]]),
        )
        e, de = xs[0], xs[1]
        X[X_P00], X[X_P01], X[X_P11] = P[0], P[1], P[2]
    else:
        # the forces of the period just ended: its level (the valve command observed now) and
        # the one before it, less the valves' pressure-drop loss at the reference piston rate
        f_old = f_new = 0.0
        if X[X_STARTED] > 0.5:
            l_old = int(X[X_KD_LOLD])
            f_old, f_new = forces[l_old], forces[k_prev]
            if Q[Q_KD_VLOSS] > 0.5:  # tabulated along the reference (``valve_loss_table``)
                jv, fv = int(X[X_KD_J]) + m // 2, X[X_KD_FR]
                f_old += (1.0 - fv) * v_loss[jv, l_old] + fv * v_loss[jv + 1, l_old]
                f_new += (1.0 - fv) * v_loss[jv, k_prev] + fv * v_loss[jv + 1, k_prev]
        e, de = _kalman_d(X, Q, sensor, e_m, de_m, obs[ix[OB_EXT]], points, j, fr, f_old, f_new)
        X[X_KD_LOLD] = k_prev
    X[X_E], X[X_DE] = e, de
    x0[0], x0[1] = e, de
    # 2. disturbance (offset-free)
    d = 0.0
    if est_kind == EST_KALMAN_D:  # estimated with the state, at the decision time
        d = X[X_KF + KF_DR] + X[X_KF + KF_DA]
        d += interp_at(points, j, fr, P_S_T) * X[X_KF + KF_DT] + interp_at(points, j, fr, P_S_A) * X[X_KF + KF_DAN]
    elif sensor:  # measured external torque against the linear model
        d_raw = obs[ix[OB_EXT]] - m_ext_ref + k_now * e + d_now * de
        if X[X_STARTED] < 0.5:
            d = d_raw
        else:
            d = X[X_D] + Q[Q_DGAIN] * (d_raw - X[X_D])
    X[X_D] = d
    # the estimator's model of the period now starting: the valve dead time and half the ramp
    # modelled (the force acts late by that much; ignoring it biases the predicted rate by
    # ≈ 0.1 rad/s per switch), d folded in
    est = X[X_MODEL : X_MODEL + T_SIZE]
    interp_row(est_steps, j, fr, est)
    if est_kind != EST_KALMAN_D:  # the augmented filter carries d as a state of its own
        for q in range(2):
            est[T_C + q] += est[T_G + q] * d
    X[X_KPREV] = k_prev
    return j, fr, k_prev, d


@numba.njit(cache=True)
def estimate_packed(
    obs: np.ndarray,
    fbuf: np.ndarray,
    ibuf: np.ndarray,
    points: np.ndarray,
    steps: np.ndarray,
    v_loss: np.ndarray,
    n_rails: int,
) -> float:
    """:func:`estimate` on :meth:`NominalEstimator.packed_arrays`, ``X[X_STARTED]`` set after it;
    returns d̂ [N·m] ((ê, ê̇) in ``fbuf[PACKED_X0:PACKED_FORCES]``)."""
    X = fbuf[Q_ESTIMATOR_SIZE:PACKED_X0]
    _, _, _, d = estimate(
        obs,
        ibuf[:PACKED_LEVEL_OF_CODE],
        fbuf[:Q_ESTIMATOR_SIZE],
        X,
        points,
        steps,
        fbuf[PACKED_FORCES:],
        ibuf[PACKED_LEVEL_OF_CODE:],
        n_rails,
        v_loss,
        fbuf[PACKED_X0:PACKED_FORCES],
    )
    X[X_STARTED] = 1.0
    return d


def configure(Q: np.ndarray, d: Any, tables: PreviewTables, settings: Any) -> tuple[str, bool]:
    """Fill the estimator's entries of Q for description ``d`` (its noise levels and sensors)
    and ``tables``' grid, from ``settings`` (an object with the attributes of
    :class:`NominalEstimator`'s parameters); returns the active estimator (``"auto"`` resolved)
    and whether the torque sensor's measurement is used."""
    noise = d.noise
    noisy = settings.noise_aware and noise.rate_std_rad_s > AUTO_RATE_STD_LIMIT
    estimator = settings.estimator
    if estimator == "auto":  # docs/RESULTS.md: "The augmented filter (kalman-d)"
        small_rate_noise = noise.rate_std_rad_s <= AUTO_RATE_STD_LIMIT
        estimator = "rate" if small_rate_noise and d.torque_sensor else "kalman-d"
    use_d = settings.use_ext_torque
    if use_d == "auto":  # the augmented filter weighs the sensor against the angle itself
        use_d = estimator == "kalman-d" or noise.angle_std_rad <= AUTO_ANGLE_STD_LIMIT
    Q[Q_USE_D] = 1.0 if use_d else 0.0
    Q[Q_QACC] = (NOISY_ANGLE_PROCESS_STD if noisy else settings.angle_process_std_rad) ** 2
    rate_std = settings.rate_process_std_rad_s
    if rate_std is None:
        rate_std = RATE_PROCESS_STD_KALMAN_D if estimator == "kalman-d" else RATE_PROCESS_STD_KALMAN
    Q[Q_QRATE] = rate_std**2
    Q[Q_RANG] = noise.angle_std_rad**2 + VARIANCE_FLOOR_ANGLE
    Q[Q_RRATE] = noise.rate_std_rad_s**2 + VARIANCE_FLOOR_RATE
    Q[Q_DGAIN] = settings.disturbance_gain
    Q[Q_EST] = ESTIMATORS.index(estimator)
    Q[Q_TS] = d.dt
    Q[Q_PERIOD], Q[Q_H], Q[Q_M] = tables.period_s, tables.grid_s, tables.steps_per_period
    Q[Q_QDS] = settings.disturbance_process_std_nm**2
    Q[Q_QDA] = settings.actuator_disturbance_std_nm**2
    Q[Q_QDELTA] = settings.anchor_process_std_m**2
    Q[Q_PDELTA0] = settings.anchor_touchdown_std_m**2
    Q[Q_RTORQUE] = noise.torque_std_nm**2 + settings.torque_noise_floor_nm**2
    Q[Q_PDS0], Q[Q_PDA0] = PRIOR_DS_STD_NM**2, PRIOR_DA_STD_NM**2
    Q[Q_KD_VLOSS] = 1.0 if settings.estimator_valve_loss else 0.0
    Q[Q_KD_GATE] = settings.disturbance_jump_gate
    return estimator, bool(use_d)


#: the estimator's settings (:func:`set_estimator_settings`): the constructor keywords that
#: :class:`NominalEstimator` and the controllers that run it (``mpc-long``) both take
ESTIMATOR_SETTINGS = (
    "use_ext_torque",
    "angle_process_std_rad",
    "rate_process_std_rad_s",
    "grid_s",
    "noise_aware",
    "disturbance_gain",
    "disturbance_process_std_nm",
    "actuator_disturbance_std_nm",
    "anchor_process_std_m",
    "anchor_touchdown_std_m",
    "torque_noise_floor_nm",
    "estimator_valve_loss",
    "disturbance_jump_gate",
)


def estimator_settings_of(arguments: Mapping[str, Any]) -> dict[str, Any]:
    """The :data:`ESTIMATOR_SETTINGS` among a constructor's ``arguments`` (its ``locals()``)."""
    return {k: arguments[k] for k in ESTIMATOR_SETTINGS}


def set_estimator_settings(
    obj: Any,
    *,
    use_ext_torque: bool | str,
    angle_process_std_rad: float,
    rate_process_std_rad_s: float | None,
    grid_s: float,
    noise_aware: bool,
    disturbance_gain: float,
    disturbance_process_std_nm: float,
    actuator_disturbance_std_nm: float,
    anchor_process_std_m: float,
    anchor_touchdown_std_m: float,
    torque_noise_floor_nm: float,
    estimator_valve_loss: bool,
    disturbance_jump_gate: float,
) -> None:
    """Check the estimator's settings (:class:`NominalEstimator`'s parameters but ``estimator``,
    whose choices differ between callers) and set them as attributes of ``obj`` (what
    :func:`configure` reads); a ValueError names the first bad one."""
    if not (isinstance(use_ext_torque, (bool, np.bool_)) or use_ext_torque == "auto"):
        raise ValueError(f"use_ext_torque must be True, False or 'auto', got {use_ext_torque!r}")
    for name, v in (
        ("angle_process_std_rad", angle_process_std_rad),
        ("rate_process_std_rad_s", 0.0 if rate_process_std_rad_s is None else rate_process_std_rad_s),
        ("disturbance_process_std_nm", disturbance_process_std_nm),
        ("actuator_disturbance_std_nm", actuator_disturbance_std_nm),
        ("anchor_process_std_m", anchor_process_std_m),
        ("anchor_touchdown_std_m", anchor_touchdown_std_m),
        ("torque_noise_floor_nm", torque_noise_floor_nm),
    ):
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
    if isinstance(grid_s, bool) or not (isinstance(grid_s, (int, float)) and 2e-4 <= grid_s <= 5e-3):
        raise ValueError(f"grid_s must lie in [0.2, 5] ms, got {grid_s!r}")
    if isinstance(disturbance_gain, bool) or not (
        isinstance(disturbance_gain, (int, float)) and 0.0 < disturbance_gain <= 1.0
    ):
        raise ValueError(f"disturbance_gain must lie in (0, 1], got {disturbance_gain!r}")
    if not isinstance(noise_aware, (bool, np.bool_)):
        raise ValueError(f"noise_aware must be True or False, got {noise_aware!r}")
    obj.use_ext_torque = use_ext_torque if use_ext_torque == "auto" else bool(use_ext_torque)
    obj.angle_process_std_rad = float(angle_process_std_rad)
    obj.rate_process_std_rad_s = None if rate_process_std_rad_s is None else float(rate_process_std_rad_s)
    obj.grid_s = float(grid_s)
    obj.noise_aware = bool(noise_aware)
    obj.disturbance_gain = float(disturbance_gain)
    obj.disturbance_process_std_nm = float(disturbance_process_std_nm)
    obj.actuator_disturbance_std_nm = float(actuator_disturbance_std_nm)
    obj.anchor_process_std_m = float(anchor_process_std_m)
    obj.anchor_touchdown_std_m = float(anchor_touchdown_std_m)
    obj.torque_noise_floor_nm = float(torque_noise_floor_nm)
    obj.estimator_valve_loss = bool(estimator_valve_loss)
    obj.disturbance_jump_gate = float(disturbance_jump_gate)


def estimator_lag_s(d: Any) -> float:
    """The estimator's model of the valves' delay [s]: the dead time and half the ramp, at most
    0.9 control periods (the force acts late by that much)."""
    lag = d.hydraulics.valve_dead_time_s + 0.5 * d.hydraulics.valve_ramp_time_s
    return min(lag, 0.9 * d.dt)


class NominalEstimator:
    """``mpc-long``'s estimator alone: per observation the estimated tracking error and
    disturbance, from the description's nominal model only.

    Parameters are ``mpc-long``'s of the same names (defaults equal): ``estimator`` one of
    ``"auto"``, ``"kalman-d"``, ``"rate"``, ``"none"`` (``"kalman"`` needs the force the
    controller predicted for each period: only inside ``mpc-long``); ``use_ext_torque`` True,
    False or ``"auto"``; process noises ``angle_process_std_rad`` [rad], ``rate_process_std_rad_s``
    [rad/s] (None: the filter's default), ``grid_s`` [s] the reference's tabulation step,
    ``noise_aware``, ``disturbance_gain`` (0, 1], the augmented filter's
    ``disturbance_process_std_nm``, ``actuator_disturbance_std_nm`` [N·m],
    ``anchor_process_std_m``, ``anchor_touchdown_std_m`` [m], ``torque_noise_floor_nm`` [N·m],
    ``estimator_valve_loss`` and ``disturbance_jump_gate`` [σ].

    ``reset(description)`` once per episode (the tables are rebuilt only for another nominal
    model), then ``update(obs)`` at every step, before the decision, returns (ê [rad], ê̇ [rad/s],
    d̂ [N·m]). The previous valve command is read from the observation, so the estimate follows
    whatever level was applied."""

    def __init__(
        self,
        estimator: str = "auto",
        use_ext_torque: bool | str = "auto",
        angle_process_std_rad: float = 3e-4,
        rate_process_std_rad_s: float | None = None,
        grid_s: float = 1e-3,
        noise_aware: bool = True,
        disturbance_gain: float = 1.0,
        disturbance_process_std_nm: float = 0.1,
        actuator_disturbance_std_nm: float = 0.15,
        anchor_process_std_m: float = 1e-5,
        anchor_touchdown_std_m: float = 1e-3,
        torque_noise_floor_nm: float = 0.1,
        estimator_valve_loss: bool = True,
        disturbance_jump_gate: float = 2.5,
    ) -> None:
        if estimator not in ("auto", "kalman-d", "rate", "none"):
            raise ValueError(f"estimator must be one of auto, kalman-d, rate, none; got {estimator!r}")
        if isinstance(disturbance_jump_gate, bool) or not (
            isinstance(disturbance_jump_gate, (int, float)) and math.isfinite(disturbance_jump_gate)
        ):
            raise ValueError(f"disturbance_jump_gate must be a finite number, got {disturbance_jump_gate!r}")
        self.estimator = estimator
        set_estimator_settings(self, **estimator_settings_of(locals()))
        self.active_estimator = ""
        self._key: tuple | None = None

    def reset(self, description: Any) -> None:
        from exo_env.plant.hydraulics import level_code_table

        d = description
        ix = observation_layout(d)
        key = (id(d.gait), id(d.leg), id(d.contact), d.grf, id(d.transmission), id(d.hydraulics), d.dt)
        key += (id(d.force_levels), d.n_rails)
        if self._key != key:  # the tables depend on the nominal model only
            self.tables = build_preview_tables(d, 1, self.grid_s, estimator_lag_s(d))
            commands = np.ascontiguousarray(d.force_levels.commands, dtype=np.int64)
            forces = np.ascontiguousarray(d.force_levels.forces_n, dtype=np.float64)
            self._n_rails = int(d.n_rails)
            rails = np.ascontiguousarray(d.hydraulics.rails_pa, dtype=np.float64)
            p_lev = np.ascontiguousarray(rails[commands], dtype=np.float64)  # rail pressure per level, chamber
            self._v_loss_full = valve_loss_table(self.tables.points, p_lev, d.hydraulics.to_array())
            # the float and the integer arrays packed into one buffer each (PACKED_*), with views
            self._fbuf = np.zeros(PACKED_FORCES + len(forces))
            self._Q = self._fbuf[:Q_ESTIMATOR_SIZE]
            self._X = self._fbuf[Q_ESTIMATOR_SIZE:PACKED_X0]
            self._x0 = self._fbuf[PACKED_X0:PACKED_FORCES]
            self._forces = self._fbuf[PACKED_FORCES:]
            self._forces[:] = forces
            self._ibuf = np.concatenate([ix, level_code_table(commands, self._n_rails)])
            self._ix = self._ibuf[:PACKED_LEVEL_OF_CODE]
            self._level_of_code = self._ibuf[PACKED_LEVEL_OF_CODE:]
            self._key = key
        self._ix[:] = ix
        self._Q[:] = 0.0
        self.active_estimator, self.active_use_ext_torque = configure(self._Q, d, self.tables, self)
        uses_loss = self.active_estimator == "kalman-d" and self.estimator_valve_loss
        self._v_loss = self._v_loss_full if uses_loss else np.zeros((1, 1))
        self._X[:] = 0.0
        self._x0[:] = 0.0

    def packed_arrays(self) -> tuple[Any, ...]:
        """:meth:`compiled_arrays` in six arguments instead of ten, for a compiled caller whose
        dispatch counts (each array argument costs numba's dispatch ≈ 0.3 µs): the float buffer
        (Q, X, (ê, ê̇), the levels' forces at the offsets ``PACKED_*``), the integer buffer (the
        observation layout, then the level of each command code), the reference's tabulation,
        the estimator's period models, the valves' loss table and the number of rails.
        :func:`estimate_packed` reads them. Valid until the next ``reset``."""
        return (self._fbuf, self._ibuf, self.tables.points, self.tables.steps, self._v_loss, self._n_rails)

    def compiled_arrays(self) -> tuple[Any, ...]:
        """What :func:`estimate` reads after the observation, in its order (the state arrays
        among them, updated in place), for a caller that runs it inside its own compiled step
        (which then sets ``X[X_STARTED]`` to 1 after each estimate). Valid until the next
        ``reset``."""
        return (
            self._ix,
            self._Q,
            self._X,
            self.tables.points,
            self.tables.steps,
            self._forces,
            self._level_of_code,
            self._n_rails,
            self._v_loss,
            self._x0,
        )

    def update(self, obs: np.ndarray) -> tuple[float, float, float]:
        """The estimate at this observation: (ê [rad], ê̇ [rad/s], d̂ [N·m])."""
        # the observation as the environment gives it (float32): the same arithmetic as mpc-long's
        _, _, _, d = estimate(np.asarray(obs), *self.compiled_arrays())
        self._X[X_STARTED] = 1.0
        return float(self._x0[0]), float(self._x0[1]), float(d)
