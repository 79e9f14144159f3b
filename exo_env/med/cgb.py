"""Compiled kernels of the compass-gait biped (CGB) with virtual gravity (docs/MODEL-MED.md §2–3).

State x = [θ1, θ2, θ̇1, θ̇2] (rad, rad/s): leg angles from the vertical, clockwise positive
(thesis convention), θ1 the stance leg, θ2 the swing leg. With the stance foot at the origin the
hip is at L (sin θ1, cos θ1) and the swing foot at hip - L (sin θ2, cos θ2).

Dynamics (Eqs. 22-27) written as M(θ) θ̈ = Q - C(θ, θ̇) θ̇ with the generalised forces Q of
gravity (any direction, for the slope option), virtual gravity (Eqs. 20-21, S·[u_ank, u_hip]),
the MED's free moment and disturbances. The MED torque u is a counter-clockwise free moment:
its generalised force is -u on the leg it is mounted on ([0, -1] on the swing leg, Eq. 26, the
thesis's sign; [-1, 0] when that leg is the stance leg).

Parameter array ``P`` (:data:`P_NAMES`, built by :func:`exo_env.med.params.cgb_array`).
"""

from __future__ import annotations

import math

import numpy as np

from exo_env.plant.jit import hot_njit

P_NAMES = ("m", "m_H", "a", "b", "L", "g0", "tan_phi1", "tan_phi2", "gravity_x", "gravity_y")

# Actuator/input array ``A`` of :func:`advance` (float64, read and written by the kernel).
A_KIND, A_COMMAND, A_HMAX, A_GAMMA, A_W1, A_W2 = 0, 1, 2, 3, 4, 5
A_DIST_KIND, A_DIST_AMP, A_DIST_ON, A_DIST_OFF, A_TIME, A_SNEG = 6, 7, 8, 9, 10, 11
A_SIZE = 12
KIND_TORQUE, KIND_CMG = 0.0, 1.0
DIST_NONE, DIST_SWING_TORQUE, DIST_STANCE_TORQUE, DIST_HIP_PUSH = 0.0, 1.0, 2.0, 3.0

# Accumulators ``out`` of :func:`advance`.
O_IMPULSE, O_TORQUE_SQ, O_WORK, O_T_EVENT = 0, 1, 2, 3
O_SIZE = 4

# Return codes of :func:`advance`.
RUNNING, HEEL_STRIKE, FAIL_ANGLE, FAIL_RATE, FAIL_NONFINITE = 0, 1, 2, 3, 4
MAX_RATE = 100.0  # rad/s; the thesis's big-M bound on the rates (buildMLD.m), a failure beyond it


@hot_njit
def accel(t1, t2, w1, w2, P, q1, q2, f_hip):
    """Accelerations (θ̈1, θ̈2), rad/s², under the generalised forces q1, q2 (N·m) and a
    horizontal force f_hip (N, +x) on the hip mass."""
    m, mh, a, b, L, g0 = P[0], P[1], P[2], P[3], P[4], P[5]
    gx, gy = P[8], P[9]
    s1, c1, s2, c2 = math.sin(t1), math.cos(t1), math.sin(t2), math.cos(t2)
    k1 = mh * L + m * a + m * L
    mb = m * b
    sd, cd = s1 * c2 - c1 * s2, c1 * c2 + s1 * s2  # sin, cos of θ1 - θ2 without two more trig calls
    m11 = mh * L * L + m * a * a + m * L * L
    m12 = -mb * L * cd
    m22 = mb * b
    # gravity in any direction (gx, gy), plus the virtual-gravity fields g0 tan φ1 and g0 tan φ2 (+x)
    r1 = k1 * ((gx + g0 * P[6]) * c1 - gy * s1) + f_hip * L * c1 + q1 + mb * L * sd * w2 * w2
    r2 = mb * (-(gx + g0 * P[7]) * c2 + gy * s2) + q2 - mb * L * sd * w1 * w1
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


@hot_njit
def rk4(t1, t2, w1, w2, P, q1, q2, f_hip, h):
    """One classical Runge-Kutta step of length h (s) with constant inputs."""
    a1, b1 = accel(t1, t2, w1, w2, P, q1, q2, f_hip)
    hh = 0.5 * h
    a2, b2 = accel(t1 + hh * w1, t2 + hh * w2, w1 + hh * a1, w2 + hh * b1, P, q1, q2, f_hip)
    v1, v2 = w1 + hh * a1, w2 + hh * b1
    a3, b3 = accel(t1 + hh * v1, t2 + hh * v2, w1 + hh * a2, w2 + hh * b2, P, q1, q2, f_hip)
    y1, y2 = w1 + hh * a2, w2 + hh * b2
    a4, b4 = accel(t1 + h * y1, t2 + h * y2, w1 + h * a3, w2 + h * b3, P, q1, q2, f_hip)
    z1, z2 = w1 + h * a3, w2 + h * b3
    h6 = h / 6.0
    return (
        t1 + h6 * (w1 + 2.0 * v1 + 2.0 * y1 + z1),
        t2 + h6 * (w2 + 2.0 * v2 + 2.0 * y2 + z2),
        w1 + h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        w2 + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
    )


@hot_njit
def energy(x, P):
    """E = ½ θ̇ᵀ M θ̇ + potential of gravity (any direction) + virtual-gravity potential, J.

    Conserved with u = 0 and no disturbance (docs/MODEL-MED.md §2)."""
    m, mh, a, b, L, g0 = P[0], P[1], P[2], P[3], P[4], P[5]
    gx, gy = P[8], P[9]
    t1, t2, w1, w2 = x[0], x[1], x[2], x[3]
    s1, c1, s2, c2 = math.sin(t1), math.cos(t1), math.sin(t2), math.cos(t2)
    k1 = mh * L + m * a + m * L
    mb = m * b
    m11 = mh * L * L + m * a * a + m * L * L
    m12 = -mb * L * math.cos(t1 - t2)
    m22 = mb * b
    kin = 0.5 * (m11 * w1 * w1 + 2.0 * m12 * w1 * w2 + m22 * w2 * w2)
    pot = -gx * (k1 * s1 - mb * s2) - gy * (k1 * c1 - mb * c2)
    virt = -g0 * P[6] * k1 * s1 + g0 * P[7] * mb * s2
    return kin + pot + virt


@hot_njit
def integrate(x, P, q1, q2, f_hip, h, n):
    """n RK4 steps of length h (s) with constant inputs, in place (no events)."""
    t1, t2, w1, w2 = x[0], x[1], x[2], x[3]
    for _ in range(n):
        t1, t2, w1, w2 = rk4(t1, t2, w1, w2, P, q1, q2, f_hip, h)
    x[0], x[1], x[2], x[3] = t1, t2, w1, w2


@hot_njit
def _sub_inputs(A, tau, t_sub):
    """MED torque u (mean over a substep of length tau, N·m), generalised forces and hip force."""
    if A[A_KIND] == KIND_CMG:
        # scissor pair, Eq. 14 with γ̇ constant: ∫ 2 I Ω cos γ γ̇ dt = H_max (sin γ_end - sin γ_start)
        g0 = A[A_GAMMA]
        u = A[A_HMAX] * (math.sin(g0 + A[A_COMMAND] * tau) - math.sin(g0)) / tau
    else:
        u = A[A_COMMAND]
    q1 = A[A_W1] * u
    q2 = A[A_W2] * u
    f_hip = 0.0
    kind = A[A_DIST_KIND]
    if kind != DIST_NONE and A[A_DIST_ON] - 1e-12 <= t_sub < A[A_DIST_OFF] - 1e-12:
        amp = A[A_DIST_AMP]
        if kind == DIST_SWING_TORQUE:
            q2 -= amp
        elif kind == DIST_STANCE_TORQUE:
            q1 -= amp
        else:
            f_hip = amp
    return u, q1, q2, f_hip


@hot_njit
def _account(A, out, u, tau, w1a, w2a, w1b, w2b):
    out[O_IMPULSE] += u * tau
    out[O_TORQUE_SQ] += u * u * tau
    # MED power u (w·θ̇) (w the MED column), trapezoidal over the substep
    out[O_WORK] += u * tau * 0.5 * (A[A_W1] * (w1a + w1b) + A[A_W2] * (w2a + w2b))
    if A[A_KIND] == KIND_CMG:
        A[A_GAMMA] += A[A_COMMAND] * tau
    A[A_TIME] += tau


@hot_njit
def advance(x, P, A, duration, h_max, out):
    """Integrate over ``duration`` (s) in equal RK4 substeps of at most ``h_max`` (s), stopping at
    heel strike or failure. ``x`` (state), ``A`` (time, gimbal angle, crossing flag) and ``out``
    (accumulators ∫u dt, ∫u² dt, MED work) are updated in place.

    Heel strike is the first upward zero crossing of s = θ1 + θ2 after s was negative, with
    θ1 > 0 > θ2 at the crossing (docs/MODEL-MED.md §3); it is located inside the substep by Illinois
    regula falsi on the substep length, and ``x`` is the state at the event,
    ``out[O_T_EVENT]`` its time. Returns :data:`RUNNING`, :data:`HEEL_STRIKE` or a failure code
    (|θ| > π/2, |θ̇| > :data:`MAX_RATE`, non-finite: then ``x`` keeps the last finite state).
    """
    n = max(math.ceil(duration / h_max - 1e-9), 1)
    h = duration / n
    t1, t2, w1, w2 = x[0], x[1], x[2], x[3]
    half_pi = 0.5 * math.pi
    for _ in range(n):
        t_sub = A[A_TIME]
        u, q1, q2, fh = _sub_inputs(A, h, t_sub)
        n1, n2, n3, n4 = rk4(t1, t2, w1, w2, P, q1, q2, fh, h)
        if not (math.isfinite(n1) and math.isfinite(n2) and math.isfinite(n3) and math.isfinite(n4)):
            x[0], x[1], x[2], x[3] = t1, t2, w1, w2
            return FAIL_NONFINITE
        s_old = t1 + t2
        s_new = n1 + n2
        if A[A_SNEG] > 0.5 and s_old < 0.0 and s_new >= 0.0:
            # locate s(τ) = 0, τ in (0, h]: the substep's RK4 map is smooth in its length
            lo, hi = 0.0, h
            f_lo, f_hi = s_old, s_new
            side = 0
            tau = h
            e1, e2, e3, e4 = n1, n2, n3, n4
            ue = u
            for _it in range(60):
                tau = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
                if tau <= lo or tau >= hi:
                    tau = 0.5 * (lo + hi)
                ue, r1, r2, rf = _sub_inputs(A, tau, t_sub)
                e1, e2, e3, e4 = rk4(t1, t2, w1, w2, P, r1, r2, rf, tau)
                f = e1 + e2
                if abs(f) < 1e-14 or hi - lo < 1e-15:
                    break
                if f < 0.0:
                    lo, f_lo = tau, f
                    if side == -1:
                        f_hi *= 0.5
                    side = -1
                else:
                    hi, f_hi = tau, f
                    if side == 1:
                        f_lo *= 0.5
                    side = 1
            if e1 > 0.0 and e2 < 0.0:
                _account(A, out, ue, tau, w1, w2, e3, e4)
                x[0], x[1], x[2], x[3] = e1, e2, e3, e4
                out[O_T_EVENT] = A[A_TIME]
                return HEEL_STRIKE
        if s_new < 0.0:
            A[A_SNEG] = 1.0
        _account(A, out, u, h, w1, w2, n3, n4)
        t1, t2, w1, w2 = n1, n2, n3, n4
        if abs(t1) > half_pi or abs(t2) > half_pi:
            x[0], x[1], x[2], x[3] = t1, t2, w1, w2
            return FAIL_ANGLE
        if abs(w1) > MAX_RATE or abs(w2) > MAX_RATE:
            x[0], x[1], x[2], x[3] = t1, t2, w1, w2
            return FAIL_RATE
    x[0], x[1], x[2], x[3] = t1, t2, w1, w2
    return RUNNING


@hot_njit
def impact(x, P):
    """Heel-strike impact map in place (docs/MODEL-MED.md §3): the legs swap, θ⁺ = [θ2⁻, θ1⁻], and
    Q⁺ θ̇⁺ = Q⁻ θ̇⁻ conserves the angular momentum of the whole system about the new stance foot
    and of the trailing leg about the hip."""
    m, mh, a, b, L = P[0], P[1], P[2], P[3], P[4]
    t1, t2, w1, w2 = x[0], x[1], x[2], x[3]
    c = math.cos(t1 - t2)
    p11 = mh * L * L + m * a * a + m * L * (L - b * c)
    p12 = m * b * (b - L * c)
    p21 = -m * b * L * c
    p22 = m * b * b
    n11 = (mh * L * L + 2.0 * m * a * L) * c - m * a * b
    n12 = -m * a * b
    n21 = -m * a * b
    r1 = n11 * w1 + n12 * w2
    r2 = n21 * w1
    det = p11 * p22 - p12 * p21
    x[0], x[1] = t2, t1
    x[2] = (p22 * r1 - p12 * r2) / det
    x[3] = (p11 * r2 - p21 * r1) / det


def new_inputs() -> np.ndarray:
    """A zeroed actuator/input array ``A`` (direct torque on the swing leg, no disturbance)."""
    A = np.zeros(A_SIZE)
    A[A_W2] = -1.0
    return A


def swing(
    x0: np.ndarray,
    P: np.ndarray,
    torque_nm: float = 0.0,
    t_max: float = 2.0,
    h: float = 1e-3,
    s_negative: bool | None = None,
) -> tuple[int, np.ndarray, float]:
    """Simulate one swing with a constant MED torque on the swing leg until heel strike, failure
    or ``t_max`` (s). Returns (status, state at the end, time of the end). ``s_negative``: whether
    s = θ1 + θ2 counts as already negative (default: s(x0) < 0)."""
    x = np.array(x0, dtype=np.float64)
    A = new_inputs()
    A[A_COMMAND] = torque_nm
    A[A_SNEG] = float(x[0] + x[1] < 0.0) if s_negative is None else float(s_negative)
    out = np.zeros(O_SIZE)
    status = advance(x, P, A, t_max, h, out)
    return int(status), x, float(A[A_TIME])
