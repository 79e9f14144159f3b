"""Planar foot + shank dynamics with the knee point and the thigh prescribed (docs/MODEL.md §4).

Model
-----
Two rigid segments in the sagittal plane, generalised coordinates q = [phi1, phi2]:

* phi1 foot angle  = direction of the vector toe joint G1 (MTP) -> ankle G2,
* phi2 shank angle = direction of the vector ankle G2 -> knee G3,
* phi3 thigh angle = direction of knee G3 -> hip (prescribed), knee angle psi = pi + phi2 - phi3.

The knee point K = (x_K, y_K) and phi3 are prescribed by gait data, so the chain hangs from a
moving pivot::

    G2 (ankle) = K - l2 e(phi2),            G1 (toe) = G2 - l1 e(phi1),
    CM2 = G2 + R(phi2) [zeta_CM2, eta_CM2], CM1 = G1 + R(phi1) [zeta_CM1, eta_CM1],

with e(a) = (cos a, sin a), R the rotation matrix, J1/J2 the inertias about each segment's CM.
Lagrange's equations of E_kin - E_pot (g along -y) with virtual work give the 2-DOF model::

    M(q) q_dd = b(q, q_d, xK_dd, yK_dd) + Q_ankle + Q_knee + Q_GRF            (full_dynamics)

    M11 = J1 + m1 (a1^2 + eta1^2)            a1 = l1 - zeta_CM1 (CM1 -> ankle, along the foot)
    M22 = J2 + m2 (a2^2 + eta2^2) + m1 l2^2  a2 = l2 - zeta_CM2 (CM2 -> knee, along the shank)
    M12 = m1 l2 (a1 cos(phi1-phi2) + eta1 sin(phi1-phi2))
    b   = -sum_i m_i (dr_CMi/dq)^T (K_dd + g y_hat) + h [-phi2_d^2, +phi1_d^2],
    h   = m1 l2 (a1 sin(phi1-phi2) - eta1 cos(phi1-phi2)).

Generalised forces: an ankle torque M_A on the foot (reaction on the shank) gives
Q_ankle = [M_A, -M_A]; the knee torque M_knee on the shank in the +psi direction gives
Q_knee = [0, +M_knee]; a force F of the ground at a foot point C gives
Q_GRF = [(C - G2) x F, (G2 - K) x F] (2-D cross product a x b = a_x b_y - a_y b_x).

Summing the two rows (the thesis's k = [1 1]) removes the ankle torque and leaves the moment
balance of foot + shank about the knee, solved for phi2_dd with phi1(t) prescribed::

    J_eff phi2_dd = M_knee + M_GRF + M_passive                              (shank_dynamics)
    J_eff     = M12 + M22
    M_passive = b1 + b2 - (M11 + M12) phi1_dd
    M_GRF     = (x_C - x_K) F_y - (y_C - y_K) F_x                      (knee_moment_of_grf)

M_knee is the total knee moment on the shank: the actuator plus the viscous friction
friction_torque = -beta_eq psi_d (thesis Eq. 3.64 mirrored).

Frame and mirroring of the thesis
---------------------------------
Project frame: x forward (walking direction), y up, angles counter-clockwise from +x. The thesis's
HuMoD frame has x against the walking direction, so its formulas and constants are mirrored:
a point (x, y) -> (-x, y), an angle phi -> pi - phi, a limb-frame CM offset (zeta, eta) ->
(zeta, -eta). The knee angle psi is unchanged by the mirroring, so the thesis's M_G3 (virtual work
M_G3 d(psi), Eq. 3.32) is M_knee here; its phi2 equation changes sign (phi2_dd -> -phi2_dd), which
is why M_hyd enters Eq. 3.63 with a minus and M_knee enters here with a plus. The equations above
were derived afresh in this frame (the OCR'd thesis text contains sign errors) and are checked
against an independent symbolic derivation in the tests.

Compiled kernels take the parameters as a float64 array ``P`` in the order of
:data:`LEG_ARRAY_FIELDS` (:meth:`LegParams.to_array`); the ``*_np`` variants accept arrays of any
broadcastable shape (and a :class:`LegParams` or an array) for whole trajectories.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np

# the parameters live numba-free in leg_params; re-exported here, the dynamics' own home
from exo_env.plant.leg_params import (
    DEFAULT_GAIT_LEG,
    LEG_ARRAY_FIELDS,
    LegParams,
    leg_params_of_gait,
    resolve_gait_leg,
)

__all__ = [
    "LEG_ARRAY_FIELDS",
    "LegParams",
    "chain_points",
    "chain_points_np",
    "chain_velocities",
    "chain_velocities_np",
    "friction_torque",
    "full_dynamics",
    "full_dynamics_np",
    "hanging_equilibrium",
    "inverse_dynamics",
    "knee_moment_of_grf",
    "leg_params_of_gait",
    "resolve_gait_leg",
    "DEFAULT_GAIT_LEG",
    "linear_knee_gain",
    "mass_matrix",
    "shank_dynamics",
    "shank_dynamics_np",
]

# Indices into P (compile-time constants for numba).
_M1, _M2, _L1, _L2, _J1, _J2, _ZETA1, _ETA1, _ZETA2, _ETA2, _BETA, _G = range(12)

_jit = numba.njit(cache=True, fastmath=False, error_model="numpy")


@_jit
def mass_matrix(phi1, phi2, P):
    """Mass matrix entries (M11, M12, M22) [kg m^2]; M21 = M12."""
    m1, l2 = P[_M1], P[_L2]
    a1, eta1 = P[_L1] - P[_ZETA1], P[_ETA1]
    a2, eta2 = l2 - P[_ZETA2], P[_ETA2]
    m11 = P[_J1] + m1 * (a1 * a1 + eta1 * eta1)
    m22 = P[_J2] + P[_M2] * (a2 * a2 + eta2 * eta2) + m1 * l2 * l2
    m12 = m1 * l2 * (a1 * np.cos(phi1 - phi2) + eta1 * np.sin(phi1 - phi2))
    return m11, m12, m22


@_jit
def full_dynamics(phi1, dphi1, phi2, dphi2, ddxk, ddyk, P):
    """2-DOF model M(q) q_dd = b + Q with the knee acceleration (ddxk, ddyk) prescribed.

    Returns (M11, M12, M22, b1, b2) [kg m^2, N m]; b holds gravity, base excitation and the
    centripetal coupling. Add Q_ankle = [M_A, -M_A], Q_knee = [0, M_knee] and Q_GRF.
    """
    m1, m2, l2 = P[_M1], P[_M2], P[_L2]
    a1, eta1 = P[_L1] - P[_ZETA1], P[_ETA1]
    a2, eta2 = l2 - P[_ZETA2], P[_ETA2]
    c1, s1, c2, s2 = np.cos(phi1), np.sin(phi1), np.cos(phi2), np.sin(phi2)
    c12 = c1 * c2 + s1 * s2  # cos(phi1 - phi2)
    s12 = s1 * c2 - c1 * s2  # sin(phi1 - phi2)
    m11 = P[_J1] + m1 * (a1 * a1 + eta1 * eta1)
    m22 = P[_J2] + m2 * (a2 * a2 + eta2 * eta2) + m1 * l2 * l2
    m12 = m1 * l2 * (a1 * c12 + eta1 * s12)
    h = m1 * l2 * (a1 * s12 - eta1 * c12)
    # Effective gravity in the knee's accelerating frame: K_dd + g y_hat.
    gx, gy = ddxk, ddyk + P[_G]
    # d(CM1)/d(phi1) = (a1 s1 - eta1 c1, -a1 c1 - eta1 s1); d(ankle)/d(phi2) = l2 (s2, -c2);
    # d(CM2)/d(phi2) = (a2 s2 - eta2 c2, -a2 c2 - eta2 s2).
    b1 = -m1 * (gx * (a1 * s1 - eta1 * c1) - gy * (a1 * c1 + eta1 * s1)) - h * dphi2 * dphi2
    b2 = (
        -gx * ((m2 * a2 + m1 * l2) * s2 - m2 * eta2 * c2)
        + gy * ((m2 * a2 + m1 * l2) * c2 + m2 * eta2 * s2)
        + h * dphi1 * dphi1
    )
    return m11, m12, m22, b1, b2


@_jit
def shank_dynamics(phi1, dphi1, ddphi1, phi2, dphi2, ddxk, ddyk, P):
    """Reduced knee equation J_eff phi2_dd = M_knee + M_GRF + M_passive, phi1(t) prescribed.

    Returns (j_eff [kg m^2], m_passive [N m]).
    """
    m11, m12, m22, b1, b2 = full_dynamics(phi1, dphi1, phi2, dphi2, ddxk, ddyk, P)
    return m12 + m22, b1 + b2 - (m11 + m12) * ddphi1


@_jit
def chain_points(xk, yk, phi1, phi2, P):
    """(ankle_x, ankle_y, toe_x, toe_y) [m] from the knee position and the segment angles."""
    ax = xk - P[_L2] * np.cos(phi2)
    ay = yk - P[_L2] * np.sin(phi2)
    return ax, ay, ax - P[_L1] * np.cos(phi1), ay - P[_L1] * np.sin(phi1)


@_jit
def chain_velocities(dxk, dyk, phi1, dphi1, phi2, dphi2, P):
    """(ankle_vx, ankle_vy, toe_vx, toe_vy) [m/s]: time derivatives of chain_points."""
    w2, w1 = P[_L2] * dphi2, P[_L1] * dphi1
    avx = dxk + w2 * np.sin(phi2)
    avy = dyk - w2 * np.cos(phi2)
    return avx, avy, avx + w1 * np.sin(phi1), avy - w1 * np.cos(phi1)


@_jit
def friction_torque(dphi2, dphi3, P):
    """Viscous knee friction on the shank in the +psi direction, -beta_eq psi_d [N m]."""
    return -P[_BETA] * (dphi2 - dphi3)


@_jit
def knee_moment_of_grf(xc, yc, xk, yk, fx, fy):
    """M_GRF = (x_C - x_K) F_y - (y_C - y_K) F_x [N m]: ground-force moment about the knee."""
    return (xc - xk) * fy - (yc - yk) * fx


# ---- whole-trajectory (broadcasting) variants ---------------------------------------------------


def _param_array(P: LegParams | np.ndarray) -> np.ndarray:
    if isinstance(P, LegParams):
        return P.to_array()
    arr = np.ascontiguousarray(P, dtype=np.float64)
    if arr.shape != (len(LEG_ARRAY_FIELDS),):
        raise ValueError(f"leg parameter array must have shape ({len(LEG_ARRAY_FIELDS)},), got {arr.shape}")
    return arr


def _apply(kernel: Callable[..., Any], args: tuple[Any, ...], P: LegParams | np.ndarray) -> tuple[np.ndarray, ...]:
    """Run a compiled kernel on flattened float64 copies of broadcast arguments."""
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in args))
    shape = arrays[0].shape
    flat = [np.ascontiguousarray(a).reshape(-1) for a in arrays]
    out = kernel(*flat, _param_array(P))
    return tuple(np.broadcast_to(o, flat[0].shape).reshape(shape).copy() for o in out)


def full_dynamics_np(phi1, dphi1, phi2, dphi2, ddxk, ddyk, P):
    """Vectorised :func:`full_dynamics`."""
    return _apply(full_dynamics, (phi1, dphi1, phi2, dphi2, ddxk, ddyk), P)


def shank_dynamics_np(phi1, dphi1, ddphi1, phi2, dphi2, ddxk, ddyk, P):
    """Vectorised :func:`shank_dynamics`."""
    return _apply(shank_dynamics, (phi1, dphi1, ddphi1, phi2, dphi2, ddxk, ddyk), P)


def chain_points_np(xk, yk, phi1, phi2, P):
    """Vectorised :func:`chain_points`."""
    return _apply(chain_points, (xk, yk, phi1, phi2), P)


def chain_velocities_np(dxk, dyk, phi1, dphi1, phi2, dphi2, P):
    """Vectorised :func:`chain_velocities`."""
    return _apply(chain_velocities, (dxk, dyk, phi1, dphi1, phi2, dphi2), P)


def inverse_dynamics(phi1, dphi1, ddphi1, phi2, dphi2, ddphi2, ddxk, ddyk, m_grf, P):
    """Reference knee torque [N m] (+psi direction, net joint moment incl. any friction).

    The knee moment on the shank that reproduces the given motion with the given GRF moment
    about the knee: M_knee = J_eff phi2_dd - M_passive - M_GRF (thesis Eq. 3.59, re-derived).
    """
    j_eff, m_passive = shank_dynamics_np(phi1, dphi1, ddphi1, phi2, dphi2, ddxk, ddyk, P)
    ddphi2 = np.asarray(ddphi2, dtype=np.float64)
    return j_eff * ddphi2 - m_passive - np.asarray(m_grf, dtype=np.float64)


def hanging_equilibrium(phi1, P):
    """Stable static shank angle phi2 [rad]: knee fixed, foot held at phi1, no GRF, no actuator.

    The combined CM of shank + foot lies straight below the knee:
    R cos(phi2 - delta) = m1 x_r1(phi1), with R cos(delta) = m2 a2 + m1 l2, R sin(delta) = m2 eta2
    and x_r1 = -(a1 cos phi1 + eta1 sin phi1) the horizontal offset of CM1 from the ankle.
    The stable root has phi2 - delta in (0, pi) (CM below the knee).
    """
    p = _param_array(P)
    m1, m2, l2 = p[_M1], p[_M2], p[_L2]
    a1, eta1, a2, eta2 = p[_L1] - p[_ZETA1], p[_ETA1], l2 - p[_ZETA2], p[_ETA2]
    phi1 = np.asarray(phi1, dtype=np.float64)
    big_r = np.hypot(m2 * a2 + m1 * l2, m2 * eta2)
    delta = np.arctan2(m2 * eta2, m2 * a2 + m1 * l2)
    ratio = -m1 * (a1 * np.cos(phi1) + eta1 * np.sin(phi1)) / big_r
    if np.any(np.abs(ratio) > 1.0):
        raise ValueError("hanging_equilibrium: no static equilibrium for this foot angle phi1")
    out = delta + np.arccos(ratio)
    return float(out) if out.ndim == 0 else out


def linear_knee_gain(phi1, phi2, P):
    """K_hyd = 1 / J_eff [1/(kg m^2)] so that phi2_dd = K_hyd (M_hyd + M_ext) (thesis Eq. 3.82)."""
    m11, m12, m22 = _apply(mass_matrix, (phi1, phi2), P)
    out = 1.0 / (m12 + m22)
    return float(out) if out.ndim == 0 else out
