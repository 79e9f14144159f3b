"""Compiled single-shooting cost of the nonlinear MPC on the CGB (thesis §IV-C) and its exact
gradient by the discrete adjoint of the RK4 map: one forward and one backward pass.

Prediction: x(k+1) = Φ(x(k), u(k)), Φ one classical RK4 step of length h (s) of Eq. 27 with the
MED torque u(k) (N·m) constant over the step (thesis sign: it enters the θ2 row as −u). The state
freezes at the first sample k where the landing condition holds, and the output is

    ẑ = L (sin θ1 − sin θ2) at the frozen state x(K)   (K = N if it never holds)
    J1 = Q_z (ẑ − z_ref)² + Q_u Σ_k u(k)²              (Eqs. 10-11)

Landing modes:

* :data:`MODE_THESIS`: the thesis's code, frozen once θ1 + θ2 ≥ 0 (no direction, no late-swing
  guard: at toe-off θ1 + θ2 > 0, so x(K) = x(0) and J1 does not depend on u);
* :data:`MODE_SAMPLED`: direction-aware, frozen at the first sample with θ1 + θ2 ≥ 0 after it
  was < 0 (the plant's heel-strike event, sampled every h: ẑ lies up to one step past it);
* :data:`MODE_INTERPOLATED`: the same crossing, located inside the last RK4 step on the cubic
  Hermite interpolant of θ1, θ2 through x(K−1), x(K) (their rates are the end slopes), and ẑ
  evaluated there. J1 is then continuous in u (the sampled modes jump when K changes).

The adjoint treats K (and, in the sampled modes, the frozen sample) as locally constant: J1 is
differentiable wherever K does not change, and the gradient is exact there.
"""

from __future__ import annotations

import math

import numba
import numpy as np

MODE_THESIS, MODE_SAMPLED, MODE_INTERPOLATED = 0, 1, 2

njit = numba.njit(cache=True, error_model="numpy")


@njit
def accel_jac(t1, t2, w1, w2, P, u):
    """Accelerations (θ̈1, θ̈2) of Eq. 27 under the MED torque u (generalised force −u on θ2) and
    their partial derivatives in (θ1, θ2, θ̇1, θ̇2, u): returns (a1, a2, ∂a1/∂·(5), ∂a2/∂·(5)),
    12 scalars. Same equations as :func:`exo_env.med.cgb.accel`, differentiated by hand."""
    m, mh, a, b, L, g0 = P[0], P[1], P[2], P[3], P[4], P[5]
    gx, gy = P[8], P[9]
    G1, G2 = gx + g0 * P[6], gx + g0 * P[7]
    s1, c1, s2, c2 = math.sin(t1), math.cos(t1), math.sin(t2), math.cos(t2)
    k1 = mh * L + m * a + m * L
    mb = m * b
    mbL = mb * L
    sd, cd = s1 * c2 - c1 * s2, c1 * c2 + s1 * s2
    m11 = mh * L * L + m * a * a + m * L * L
    m12 = -mbL * cd
    m22 = mb * b
    r1 = k1 * (G1 * c1 - gy * s1) + mbL * sd * w2 * w2
    r2 = mb * (-G2 * c2 + gy * s2) - u - mbL * sd * w1 * w1
    det = m11 * m22 - m12 * m12
    a1 = (m22 * r1 - m12 * r2) / det
    a2 = (m11 * r2 - m12 * r1) / det
    # partials of m12, r1, r2; d(sd)/dθ1 = cd, d(cd)/dθ1 = −sd (and the opposite in θ2)
    dm = mbL * sd  # ∂m12/∂θ1 = −∂m12/∂θ2
    r1_t1 = k1 * (-G1 * s1 - gy * c1) + mbL * cd * w2 * w2
    r1_t2 = -mbL * cd * w2 * w2
    r1_w2 = 2.0 * mbL * sd * w2
    r2_t1 = -mbL * cd * w1 * w1
    r2_t2 = mb * (G2 * s2 + gy * c2) + mbL * cd * w1 * w1
    r2_w1 = -2.0 * mbL * sd * w1
    # θ1: ∂det = −2 m12 dm; ∂n1 = m22 ∂r1 − dm r2 − m12 ∂r2; ∂n2 = m11 ∂r2 − dm r1 − m12 ∂r1
    dd = -2.0 * m12 * dm
    a1_t1 = (m22 * r1_t1 - dm * r2 - m12 * r2_t1 - a1 * dd) / det
    a2_t1 = (m11 * r2_t1 - dm * r1 - m12 * r1_t1 - a2 * dd) / det
    a1_t2 = (m22 * r1_t2 + dm * r2 - m12 * r2_t2 + a1 * dd) / det
    a2_t2 = (m11 * r2_t2 + dm * r1 - m12 * r1_t2 + a2 * dd) / det
    a1_w1 = -m12 * r2_w1 / det
    a2_w1 = m11 * r2_w1 / det
    a1_w2 = m22 * r1_w2 / det
    a2_w2 = -m12 * r1_w2 / det
    a1_u = m12 / det
    a2_u = -m11 / det
    return a1, a2, a1_t1, a1_t2, a1_w1, a1_w2, a1_u, a2_t1, a2_t2, a2_w1, a2_w2, a2_u


@njit
def _f(t1, t2, w1, w2, P, u):
    a1, a2 = accel_jac(t1, t2, w1, w2, P, u)[:2]
    return w1, w2, a1, a2


@njit
def _f_vjp(t1, t2, w1, w2, P, u, b0, b1, b2, b3):
    """(∂f/∂y)ᵀ b and (∂f/∂u)ᵀ b for f(y) = (θ̇1, θ̇2, θ̈1, θ̈2), b the stage adjoint."""
    j = accel_jac(t1, t2, w1, w2, P, u)
    return (
        b2 * j[2] + b3 * j[7],
        b2 * j[3] + b3 * j[8],
        b0 + b2 * j[4] + b3 * j[9],
        b1 + b2 * j[5] + b3 * j[10],
        b2 * j[6] + b3 * j[11],
    )


@njit
def rk4_step(x, P, u, h, out):
    """out = Φ(x, u): one RK4 step of length h (s)."""
    x0, x1, x2, x3 = x[0], x[1], x[2], x[3]
    hh = 0.5 * h
    p0, p1, p2, p3 = _f(x0, x1, x2, x3, P, u)
    q0, q1, q2, q3 = _f(x0 + hh * p0, x1 + hh * p1, x2 + hh * p2, x3 + hh * p3, P, u)
    r0, r1, r2, r3 = _f(x0 + hh * q0, x1 + hh * q1, x2 + hh * q2, x3 + hh * q3, P, u)
    s0, s1, s2, s3 = _f(x0 + h * r0, x1 + h * r1, x2 + h * r2, x3 + h * r3, P, u)
    h6 = h / 6.0
    out[0] = x0 + h6 * (p0 + 2.0 * q0 + 2.0 * r0 + s0)
    out[1] = x1 + h6 * (p1 + 2.0 * q1 + 2.0 * r1 + s1)
    out[2] = x2 + h6 * (p2 + 2.0 * q2 + 2.0 * r2 + s2)
    out[3] = x3 + h6 * (p3 + 2.0 * q3 + 2.0 * r3 + s3)


@njit
def rk4_vjp(x, P, u, h, lam):
    """Adjoint of one RK4 step: given λ = ∂J/∂x(k+1), overwrite it with ∂J/∂x(k) and return
    ∂J/∂u(k). The stages are recomputed (cheaper than storing them).

    x⁺ = x + h/6 (k1 + 2 k2 + 2 k3 + k4), k1 = f(x), k2 = f(x + h/2 k1), k3 = f(x + h/2 k2),
    k4 = f(x + h k3): the stage adjoints are k̄1 = k̄4 = h/6 λ, k̄2 = k̄3 = h/3 λ, then backwards
    through the stages, each adding (∂f/∂y)ᵀ k̄ to x̄ and h/2 (or h) of it to the previous k̄."""
    x0, x1, x2, x3 = x[0], x[1], x[2], x[3]
    hh = 0.5 * h
    p0, p1, p2, p3 = _f(x0, x1, x2, x3, P, u)
    y20, y21, y22, y23 = x0 + hh * p0, x1 + hh * p1, x2 + hh * p2, x3 + hh * p3
    q0, q1, q2, q3 = _f(y20, y21, y22, y23, P, u)
    y30, y31, y32, y33 = x0 + hh * q0, x1 + hh * q1, x2 + hh * q2, x3 + hh * q3
    r0, r1, r2, r3 = _f(y30, y31, y32, y33, P, u)
    y40, y41, y42, y43 = x0 + h * r0, x1 + h * r1, x2 + h * r2, x3 + h * r3
    l0, l1, l2, l3 = lam[0], lam[1], lam[2], lam[3]
    c6, c3 = h / 6.0, h / 3.0
    # stage 4 (y4 = x + h k3)
    e0, e1, e2, e3, ub = _f_vjp(y40, y41, y42, y43, P, u, c6 * l0, c6 * l1, c6 * l2, c6 * l3)
    xb0, xb1, xb2, xb3 = l0 + e0, l1 + e1, l2 + e2, l3 + e3
    k0, k1, k2, k3 = c3 * l0 + h * e0, c3 * l1 + h * e1, c3 * l2 + h * e2, c3 * l3 + h * e3
    # stage 3 (y3 = x + h/2 k2)
    e0, e1, e2, e3, g = _f_vjp(y30, y31, y32, y33, P, u, k0, k1, k2, k3)
    ub += g
    xb0, xb1, xb2, xb3 = xb0 + e0, xb1 + e1, xb2 + e2, xb3 + e3
    k0, k1, k2, k3 = c3 * l0 + hh * e0, c3 * l1 + hh * e1, c3 * l2 + hh * e2, c3 * l3 + hh * e3
    # stage 2 (y2 = x + h/2 k1)
    e0, e1, e2, e3, g = _f_vjp(y20, y21, y22, y23, P, u, k0, k1, k2, k3)
    ub += g
    xb0, xb1, xb2, xb3 = xb0 + e0, xb1 + e1, xb2 + e2, xb3 + e3
    k0, k1, k2, k3 = c6 * l0 + hh * e0, c6 * l1 + hh * e1, c6 * l2 + hh * e2, c6 * l3 + hh * e3
    # stage 1 (y1 = x)
    e0, e1, e2, e3, g = _f_vjp(x0, x1, x2, x3, P, u, k0, k1, k2, k3)
    lam[0], lam[1], lam[2], lam[3] = xb0 + e0, xb1 + e1, xb2 + e2, xb3 + e3
    return ub + g


@njit
def _hermite(tau):
    """Cubic Hermite basis (h00, h10, h01, h11) on [0, 1] and its derivatives in τ."""
    t2, t3 = tau * tau, tau * tau * tau
    return (
        2.0 * t3 - 3.0 * t2 + 1.0,
        t3 - 2.0 * t2 + tau,
        -2.0 * t3 + 3.0 * t2,
        t3 - t2,
        6.0 * t2 - 6.0 * tau,
        3.0 * t2 - 4.0 * tau + 1.0,
        -6.0 * t2 + 6.0 * tau,
        3.0 * t2 - 2.0 * tau,
    )


@njit
def _crossing(xa, xb, h):
    """τ ∈ [0, 1] where s = θ1 + θ2 of the Hermite interpolant between xa (s < 0) and xb
    (s ≥ 0) is zero: safeguarded Newton from the linear estimate, within the bracket."""
    sa, sb = xa[0] + xa[1], xb[0] + xb[1]
    da, db = h * (xa[2] + xa[3]), h * (xb[2] + xb[3])  # end slopes of s in τ
    lo, hi = 0.0, 1.0
    tau = sa / (sa - sb) if sb != sa else 1.0
    for _ in range(50):
        c00, c10, c01, c11, d00, d10, d01, d11 = _hermite(tau)
        s = c00 * sa + c10 * da + c01 * sb + c11 * db
        ds = d00 * sa + d10 * da + d01 * sb + d11 * db
        if s < 0.0:
            lo = tau
        else:
            hi = tau
        if abs(s) < 1e-15:
            break
        nxt = tau - s / ds if ds != 0.0 else 0.5 * (lo + hi)
        if not (lo < nxt < hi):
            nxt = 0.5 * (lo + hi)
        if abs(nxt - tau) < 1e-15:
            tau = nxt
            break
        tau = nxt
    return tau


@njit
def _interp_output(xa, xb, h, L, za, zb):
    """ẑ at the located crossing and its partials za = ∂ẑ/∂xa, zb = ∂ẑ/∂xb (written in place).

    θi(τ) = h00 θi,a + h10 h θ̇i,a + h01 θi,b + h11 h θ̇i,b; s(τ*) = 0 defines τ*, so
    dτ*/dp = −(∂s/∂p)/(∂s/∂τ) (implicit function theorem) and dẑ/dp = ∂ẑ/∂p + ∂ẑ/∂τ dτ*/dp."""
    tau = _crossing(xa, xb, h)
    c00, c10, c01, c11, d00, d10, d01, d11 = _hermite(tau)
    th1 = c00 * xa[0] + c10 * h * xa[2] + c01 * xb[0] + c11 * h * xb[2]
    th2 = c00 * xa[1] + c10 * h * xa[3] + c01 * xb[1] + c11 * h * xb[3]
    dth1 = d00 * xa[0] + d10 * h * xa[2] + d01 * xb[0] + d11 * h * xb[2]
    dth2 = d00 * xa[1] + d10 * h * xa[3] + d01 * xb[1] + d11 * h * xb[3]
    z = L * (math.sin(th1) - math.sin(th2))
    ct1, ct2 = math.cos(th1), math.cos(th2)
    dz_dtau = L * (ct1 * dth1 - ct2 * dth2)
    ds_dtau = dth1 + dth2
    # ∂θi(τ)/∂(θi,a, θ̇i,a, θi,b, θ̇i,b) = (h00, h h10, h01, h h11); s has the same for both legs
    ca = (c00, c10 * h)
    cb = (c01, c11 * h)
    r = -dz_dtau / ds_dtau if ds_dtau != 0.0 else 0.0
    for j in range(2):  # j = 0: angle, j = 1: rate
        za[2 * j] = L * ct1 * ca[j] + r * ca[j]
        za[2 * j + 1] = -L * ct2 * ca[j] + r * ca[j]
        zb[2 * j] = L * ct1 * cb[j] + r * cb[j]
        zb[2 * j + 1] = -L * ct2 * cb[j] + r * cb[j]
    return z, tau


@njit
def cost_grad(x0, u, P, h, z_ref, q_z, q_u, mode, s_negative, X, grad, want_grad, output_grad=False, k_fixed=-1):
    """J1 of the input sequence u (N,) from x0 (module docstring), and ∂J1/∂u in ``grad`` (N,)
    if ``want_grad`` (∂ẑ/∂u instead if ``output_grad``). ``k_fixed`` ≥ 0 freezes at that sample
    whatever the landing condition (the smooth piece of a sampled mode's J1 around a given K).
    ``X`` (N+1, 4) receives the predicted states (frozen ones not written). ``s_negative``:
    whether θ1 + θ2 was already < 0 in this swing (before x0).

    Returns (J1, ẑ, K, τ): K the frozen sample (N: none), τ ∈ [0, 1] the located crossing inside
    step K−1 → K (interpolated mode; 1 otherwise)."""
    N = u.shape[0]
    L = P[4]
    for i in range(4):
        X[0, i] = x0[i]
    neg = s_negative
    K = N
    for k in range(N + 1):
        s = X[k, 0] + X[k, 1]
        if k_fixed >= 0:
            if k == k_fixed:
                K = k
                break
        elif s >= 0.0 and (mode == MODE_THESIS or neg):
            K = k
            break
        if s < 0.0:
            neg = True
        if k == N:
            break
        rk4_step(X[k], P, u[k], h, X[k + 1])
    fired = k_fixed < 0 and (K < N or (X[N, 0] + X[N, 1] >= 0.0 and (mode == MODE_THESIS or neg)))
    za, zb = np.zeros(4), np.zeros(4)
    tau = 1.0
    interp = mode == MODE_INTERPOLATED and fired and K >= 1
    if interp:
        z, tau = _interp_output(X[K - 1], X[K], h, L, za, zb)
    else:
        z = L * (math.sin(X[K, 0]) - math.sin(X[K, 1]))
        zb[0], zb[1] = L * math.cos(X[K, 0]), -L * math.cos(X[K, 1])
    e = z - z_ref
    J = q_z * e * e
    for k in range(N):
        J += q_u * u[k] * u[k]
    if want_grad:
        dJdz = 1.0 if output_grad else 2.0 * q_z * e
        lam = np.empty(4)
        for i in range(4):
            lam[i] = dJdz * zb[i]
        for k in range(N):
            grad[k] = 0.0 if output_grad else 2.0 * q_u * u[k]
        for k in range(K - 1, -1, -1):
            grad[k] += rk4_vjp(X[k], P, u[k], h, lam)
            if interp and k == K - 1:
                for i in range(4):
                    lam[i] += dJdz * za[i]
    return J, z, K, tau


@njit
def sample_grad(x0, u, P, h, k, c, X, grad):
    """c·x(k) of the unfrozen prediction (RK4 from x0 under u) and its gradient in u (in
    ``grad``, N; zero for the inputs from k on): the region rows of a sampled landing's piece."""
    N = u.shape[0]
    for i in range(4):
        X[0, i] = x0[i]
    for j in range(k):
        rk4_step(X[j], P, u[j], h, X[j + 1])
    val = c[0] * X[k, 0] + c[1] * X[k, 1] + c[2] * X[k, 2] + c[3] * X[k, 3]
    lam = np.empty(4)
    for i in range(4):
        lam[i] = c[i]
    for j in range(N):
        grad[j] = 0.0
    for j in range(k - 1, -1, -1):
        grad[j] = rk4_vjp(X[j], P, u[j], h, lam)
    return val
