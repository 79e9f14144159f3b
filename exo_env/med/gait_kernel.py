"""Compiled step of the gait-driven swing leg (``plant="gait"``, docs/MODEL-MED.md §10).

Leg state y = [φ3, φ2, φ̇3, φ̇2] (thigh knee->hip and shank ankle->knee directions, rad, rad/s;
``tools/codegen/med_gait_leg.py``). The prescribed inputs (hip acceleration, foot angle relative to the
shank, thigh length, reference trajectory, recorded inverse-dynamics torques, hip and stance-ankle x) come
from a table ``T`` sampled every ``G[G_TAB_DT]`` seconds from the recorded toe-off and are
interpolated linearly. Joint torques (N·m)::

    τ_h = τ_h,rec(t) - κ K_h (φ3 - φ3,ref) - κ D_h (φ̇3 - φ̇3,ref)             (on the thigh)
    M_k = M_k,rec(t) - κ K_k (ψ - ψ_ref) - κ D_k (ψ̇ - ψ̇_ref),  ψ = π + φ2 - φ3 (on the shank, +ψ)

with the generalised forces Q = [τ_h - M_k + u_thigh, M_k + u_shank]; the hip angle is the
absolute thigh angle q_h = φ3 - π/2 (the pelvis is taken upright, the gait file has no pelvis
tilt). The controllers see the CGB state of Eqs. 4-6 computed from the hip, the recorded
stance ankle and the plant's ankle.
"""

from __future__ import annotations

import math

from exo_env.med import cgb as K
from exo_env.med import env_kernel as EK
from exo_env.med.gait_leg_eqs import dynamics
from exo_env.plant.jit import hot_njit

# table columns
(
    T_AXH,
    T_AYH,
    T_BETA,
    T_BETA_D,
    T_BETA_DD,
    T_P3,
    T_P2,
    T_P3_D,
    T_P2_D,
    T_TAU_H,
    T_TAU_K,
    T_XH,
    T_XH_D,
    T_YH,
    T_XL,
    T_XL_D,
    T_L3,
    T_L3_D,
    T_L3_DD,
) = range(19)
T_COLS = 19

# gait-plant scalars ``G``
(G_KH, G_DH, G_KK, G_DK, G_ON_SHANK, G_C_HIP, G_L, G_HEEL_E, G_HEEL_N, G_HEEL_Y_HS, G_ARM_T, G_TAB_DT, G_T0) = range(13)
G_SIZE = 13


@hot_njit
def _row(T, G, t):
    """Fractional table index of time t (s since the episode start) -> (i, w)."""
    s = (t + G[G_T0]) / G[G_TAB_DT]
    i = int(s)
    n = T.shape[0] - 2
    i = max(min(i, n), 0)
    return i, s - i


@hot_njit
def _col(T, i, w, c):
    return T[i, c] + w * (T[i + 1, c] - T[i, c])


@hot_njit
def accel(p3, p2, w3, w2, u, t, P, G, T):
    """(φ̈3, φ̈2), rad/s², at time t (s since the episode start) under the MED moment u (N·m)."""
    i, w = _row(T, G, t)
    m11, m12, m22, f1, f2 = dynamics(
        p3,
        p2,
        w3,
        w2,
        _col(T, i, w, T_AXH),
        _col(T, i, w, T_AYH),
        _col(T, i, w, T_BETA),
        _col(T, i, w, T_BETA_D),
        _col(T, i, w, T_BETA_DD),
        _col(T, i, w, T_L3),
        _col(T, i, w, T_L3_D),
        _col(T, i, w, T_L3_DD),
        P,
    )
    e3 = p3 - _col(T, i, w, T_P3)
    e3d = w3 - _col(T, i, w, T_P3_D)
    ek = p2 - _col(T, i, w, T_P2) - e3
    ekd = w2 - _col(T, i, w, T_P2_D) - e3d
    tau_h = _col(T, i, w, T_TAU_H) - G[G_KH] * e3 - G[G_DH] * e3d
    m_k = _col(T, i, w, T_TAU_K) - G[G_KK] * ek - G[G_DK] * ekd
    on_shank = G[G_ON_SHANK]
    r1 = f1 + tau_h - m_k + (1.0 - on_shank) * u
    r2 = f2 + m_k + on_shank * u
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


@hot_njit
def rk4(p3, p2, w3, w2, u, t, h, P, G, T):
    a1, b1 = accel(p3, p2, w3, w2, u, t, P, G, T)
    hh = 0.5 * h
    v3, v2 = w3 + hh * a1, w2 + hh * b1
    a2, b2 = accel(p3 + hh * w3, p2 + hh * w2, v3, v2, u, t + hh, P, G, T)
    y3, y2 = w3 + hh * a2, w2 + hh * b2
    a3, b3 = accel(p3 + hh * v3, p2 + hh * v2, y3, y2, u, t + hh, P, G, T)
    z3, z2 = w3 + h * a3, w2 + h * b3
    a4, b4 = accel(p3 + h * y3, p2 + h * y2, z3, z2, u, t + h, P, G, T)
    h6 = h / 6.0
    return (
        p3 + h6 * (w3 + 2.0 * v3 + 2.0 * y3 + z3),
        p2 + h6 * (w2 + 2.0 * v2 + 2.0 * y2 + z2),
        w3 + h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        w2 + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
    )


@hot_njit
def heel_y(p3, p2, t, P, G, T):
    """Height of the heel point (m): ankle + heel offset in the foot frame (foot φ1 = φ2 + β)."""
    i, w = _row(T, G, t)
    ay = _col(T, i, w, T_YH) - _col(T, i, w, T_L3) * math.sin(p3) - P[7] * math.sin(p2)
    p1 = p2 + _col(T, i, w, T_BETA)
    return ay + G[G_HEEL_E] * math.sin(p1) + G[G_HEEL_N] * math.cos(p1)


@hot_njit
def toe_y(p3, p2, t, P, G, T):
    """Height of the toe (MTP) joint (m): the ankle less the foot length (``P[12]``) along the
    foot axis, which points from the toe to the ankle at φ1 = φ2 + β."""
    i, w = _row(T, G, t)
    ay = _col(T, i, w, T_YH) - _col(T, i, w, T_L3) * math.sin(p3) - P[7] * math.sin(p2)
    return ay - P[12] * math.sin(p2 + _col(T, i, w, T_BETA))


@hot_njit
def cgb_state(y, t, P, G, T, x):
    """CGB state (Eqs. 4-6) into x; returns False if a leg is horizontally longer than L."""
    i, w = _row(T, G, t)
    L = G[G_L]
    xh = _col(T, i, w, T_XH) - G[G_C_HIP]
    xhd = _col(T, i, w, T_XH_D)
    s3, c3, s2, c2 = math.sin(y[0]), math.cos(y[0]), math.sin(y[1]), math.cos(y[1])
    l3 = _col(T, i, w, T_L3)
    xa = _col(T, i, w, T_XH) - l3 * c3 - P[7] * c2
    xad = xhd - _col(T, i, w, T_L3_D) * c3 + l3 * y[2] * s3 + P[7] * y[3] * s2
    r1 = (xh - _col(T, i, w, T_XL)) / L
    r2 = (xh - xa) / L
    if not (abs(r1) < 1.0 and abs(r2) < 1.0):
        return False
    x[0] = math.asin(r1)
    x[1] = math.asin(r2)
    x[2] = (xhd - _col(T, i, w, T_XL_D)) / (L * math.cos(x[0]))
    x[3] = (xhd - xad) / (L * math.cos(x[1]))
    return True


@hot_njit
def advance(y, P, G, T, A, duration, h, out):
    """Integrate up to ``duration`` s with RK4 substeps of at most h and the command held;
    stops at the heel strike (heel descending through its recorded heel-strike height, armed
    after G[G_ARM_T] s of swing; located by linear interpolation inside the substep). Returns
    a code of :mod:`exo_env.med.cgb` (RUNNING, HEEL_STRIKE, FAIL_RATE, FAIL_NONFINITE)."""
    u = A[K.A_COMMAND]
    on_shank = G[G_ON_SHANK]
    t_end = A[K.A_TIME] + duration
    p3, p2, w3, w2 = y[0], y[1], y[2], y[3]
    t = A[K.A_TIME]
    hy = heel_y(p3, p2, t, P, G, T)
    thr = G[G_HEEL_Y_HS]
    while t < t_end - 1e-12:
        tau = min(h, t_end - t)
        n3, n2, m3, m2 = rk4(p3, p2, w3, w2, u, t, tau, P, G, T)
        if not (math.isfinite(n3) and math.isfinite(n2) and math.isfinite(m3) and math.isfinite(m2)):
            return K.FAIL_NONFINITE
        hy_new = heel_y(n3, n2, t + tau, P, G, T)
        frac = 1.0
        hit = False
        if t + tau + G[G_T0] >= G[G_ARM_T] and hy_new <= thr < hy and hy_new < hy:
            frac = (hy - thr) / (hy - hy_new)
            hit = True
            n3, n2 = p3 + frac * (n3 - p3), p2 + frac * (n2 - p2)
            m3, m2 = w3 + frac * (m3 - w3), w2 + frac * (m2 - w2)
        dt = frac * tau
        ws = on_shank * (w2 + m2) + (1.0 - on_shank) * (w3 + m3)
        out[K.O_IMPULSE] += u * dt
        out[K.O_TORQUE_SQ] += u * u * dt
        out[K.O_WORK] += u * dt * 0.5 * ws
        p3, p2, w3, w2 = n3, n2, m3, m2
        t += dt
        hy = hy_new
        y[0], y[1], y[2], y[3] = p3, p2, w3, w2
        A[K.A_TIME] = t
        if hit:
            out[K.O_T_EVENT] = t
            return K.HEEL_STRIKE
        if abs(w3) > K.MAX_RATE or abs(w2) > K.MAX_RATE:
            return K.FAIL_RATE
    return K.RUNNING


@hot_njit
def env_step(command, y, x, P, G, T, A, out, S, normals, lo, hi, obs):
    """One control period of the gait plant (single swing): as :func:`env_kernel.env_step`."""
    A[K.A_COMMAND] = command
    t0 = A[K.A_TIME]
    qz = S[EK.S_QZ]
    z_ref = S[EK.S_Z_REF]
    reward = 0.0
    reason = EK.R_RUNNING
    S[EK.S_HS] = 0.0
    status = advance(y, P, G, T, A, S[EK.S_DT], S[EK.S_H], out)
    S[EK.S_T_SWING] += A[K.A_TIME] - t0
    ok = status != K.FAIL_NONFINITE and cgb_state(y, A[K.A_TIME], P, G, T, x)
    if not ok:
        reason = EK.R_NONFINITE if status == K.FAIL_NONFINITE else EK.R_ANGLE
        reward -= qz * z_ref * z_ref
    elif status == K.HEEL_STRIKE:
        S[EK.S_HS] = 1.0
        S[EK.S_NSTRIKES] += 1.0
        z = G[G_L] * (math.sin(x[0]) - math.sin(x[1]))
        S[EK.S_ZHS] = z
        S[EK.S_THS] = A[K.A_TIME]
        reward -= qz * (z - z_ref) * (z - z_ref)
        reason = EK.R_HEEL_STRIKE
    elif status == K.FAIL_RATE:
        reason = EK.R_RATE
        reward -= qz * z_ref * z_ref
    reward -= S[EK.S_QU] * command * command
    S[EK.S_TORQUE_PREV] = command
    S[EK.S_U] = command
    if reason == EK.R_RUNNING and S[EK.S_T_SWING] >= S[EK.S_TMAX] - 1e-9:
        reason = EK.R_NO_HS
        z = G[G_L] * (math.sin(x[0]) - math.sin(x[1]))
        reward -= qz * (z - z_ref) * (z - z_ref)
    S[EK.S_REWARD] = reward
    S[EK.S_REASON] = reason
    EK.observe(x, 0.0, S, normals, lo, hi, obs)
    return reason
