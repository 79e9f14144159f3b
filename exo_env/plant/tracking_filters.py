"""Estimators of the tracking error (e, ė) from noisy measurements on the nominal period model
(:mod:`exo_env.plant.period_model`): the long-horizon MPC's (``baselines.mpc_long``) and any
controller's that uses the nominal model.

* ``rate_filter`` — a scalar Kalman filter: the angle error integrates the measured rate error
  (trapezoidal rule over the period), corrected with the measured angle error; the rate error
  is taken as measured. Right when the rate measurement is good (noise "small": 0.01 rad/s)
  and the model is not: it needs no model at all.
* ``kalman2`` — a two-state Kalman filter over (e, ė), predicted with the period model
  x⁺ = Φ x + u of the MPC (u: the applied force's and the reference's contribution), corrected
  with both measurements. Needed when the rate measurement is poor (noise "large": 0.32 rad/s).

* ``kalman_predict``, ``innovation``, ``kalman_update`` — the steps of a general linear Kalman
  filter (prediction; one scalar measurement at a time, which with independent measurement
  noises equals the joint update), for the augmented filter of ``mpc-long``
  (``exo_env.plant.nominal_estimator._kalman_d``: the tracking error with the disturbance and the ground
  anchors' offsets).

All work in place on small arrays and are compiled (numba).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def rate_filter(
    e_prev: float,
    de_prev: float,
    p_prev: float,
    e_meas: float,
    de_meas: float,
    ts: float,
    q_angle: float,
    r_angle: float,
    r_rate: float,
) -> tuple[float, float, float]:
    """One period of the scalar filter; returns (ê, ê̇, P) [rad, rad/s, rad²]. ``q_angle`` is
    the angle's process variance per period [rad²], ``r_angle``, ``r_rate`` the measurement
    variances [rad², (rad/s)²]; the integrated rate noise adds (Ts/2)²·2 r_rate."""
    e = e_prev + 0.5 * ts * (de_prev + de_meas)
    p = p_prev + q_angle + 0.5 * ts * ts * r_rate
    gain = p / (p + r_angle)
    return e + gain * (e_meas - e), de_meas, (1.0 - gain) * p


@numba.njit(cache=True)
def kalman2(
    x: np.ndarray,
    P: np.ndarray,
    phi: np.ndarray,
    u: np.ndarray,
    y: np.ndarray,
    q: np.ndarray,
    r: np.ndarray,
) -> None:
    """One predict + correct step of the two-state filter, in place.

    ``x`` = (e, ė); ``P`` = (P00, P01, P11) its covariance; ``phi`` = (Φ00, Φ01, Φ10, Φ11);
    ``u`` the known input of the period (x⁻ = Φ x + u); ``y`` the measured (e, ė); ``q`` the
    process covariance (Q00, Q01, Q11), ``r`` the (diagonal) measurement variances.
    """
    a, b, c, d = phi[0], phi[1], phi[2], phi[3]
    e = a * x[0] + b * x[1] + u[0]
    de = c * x[0] + d * x[1] + u[1]
    q00, q01, q11 = P[0], P[1], P[2]
    t1 = a * q00 + b * q01
    t2 = a * q01 + b * q11
    t3 = c * q00 + d * q01
    t4 = c * q01 + d * q11
    p00 = t1 * a + t2 * b + q[0]
    p01 = t1 * c + t2 * d + q[1]
    p11 = t3 * c + t4 * d + q[2]
    # correction: K = P⁻ (P⁻ + R)⁻¹, x = x⁻ + K (y - x⁻), P = (I - K) P⁻
    s00, s01, s11 = p00 + r[0], p01, p11 + r[1]
    det = s00 * s11 - s01 * s01
    i00, i01, i11 = s11 / det, -s01 / det, s00 / det
    k00 = p00 * i00 + p01 * i01
    k01 = p00 * i01 + p01 * i11
    k10 = p01 * i00 + p11 * i01
    k11 = p01 * i01 + p11 * i11
    r0, r1 = y[0] - e, y[1] - de
    x[0] = e + k00 * r0 + k01 * r1
    x[1] = de + k10 * r0 + k11 * r1
    P[0] = (1.0 - k00) * p00 - k01 * p01
    P[1] = (1.0 - k00) * p01 - k01 * p11
    P[2] = -k10 * p01 + (1.0 - k11) * p11


@numba.njit(cache=True)
def kalman_predict(x: np.ndarray, P: np.ndarray, A: np.ndarray, u: np.ndarray, Qn: np.ndarray, T: np.ndarray) -> None:
    """Prediction of a linear Kalman filter, in place: x = A x + u, P = A P Aᵀ + Qn (n states;
    ``T`` is scratch of at least n + 1 rows of n)."""
    n = x.shape[0]
    for i in range(n):
        s = u[i]
        for j in range(n):
            s += A[i, j] * x[j]
        T[n, i] = s
    for i in range(n):
        x[i] = T[n, i]
    for i in range(n):  # T = A P
        for j in range(n):
            s = 0.0
            for q in range(n):
                s += A[i, q] * P[q, j]
            T[i, j] = s
    for i in range(n):  # P = T Aᵀ + Qn
        for j in range(n):
            s = Qn[i, j]
            for q in range(n):
                s += T[i, q] * A[j, q]
            P[i, j] = s


@numba.njit(cache=True)
def innovation(x: np.ndarray, P: np.ndarray, h: np.ndarray, c: float, y: float, r: float) -> tuple[float, float]:
    """(ν, S): the innovation ν = y - h x - c of a scalar measurement and its variance
    S = h P hᵀ + r."""
    n = x.shape[0]
    nu = y - c
    s_tot = r
    for i in range(n):
        nu -= h[i] * x[i]
        s = 0.0
        for j in range(n):
            s += P[i, j] * h[j]
        s_tot += h[i] * s
    return nu, s_tot


@numba.njit(cache=True)
def kalman_update(x: np.ndarray, P: np.ndarray, h: np.ndarray, c: float, y: float, r: float, ph: np.ndarray) -> None:
    """Correction with one scalar measurement y = h x + c + v, v ~ N(0, r), in place.

    With S = h P hᵀ + r and the gain k = P hᵀ / S: x += k (y - h x - c) and
    P -= (P hᵀ)(P hᵀ)ᵀ / S, the symmetric form of P = (I - k h) P (a rank-one downdate, kept
    exactly symmetric). Independent measurements (a diagonal R) in sequence equal the joint
    update K = P Hᵀ (H P Hᵀ + R)⁻¹. ``ph`` (n) is scratch."""
    n = x.shape[0]
    nu = y - c
    s_tot = r
    for i in range(n):
        nu -= h[i] * x[i]
        s = 0.0
        for j in range(n):
            s += P[i, j] * h[j]
        ph[i] = s
        s_tot += h[i] * s
    g = nu / s_tot
    for i in range(n):
        x[i] += ph[i] * g
    for i in range(n):
        w = ph[i] / s_tot
        for j in range(i, n):
            v = P[i, j] - w * ph[j]
            P[i, j] = v
            P[j, i] = v
