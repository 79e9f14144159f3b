"""The MLD prediction model of the hybrid MPC (thesis §IV-B, Eqs. 8, 28-45; docs/MODEL-MED.md §2, §3.2).

Linearisation of the CGB at x_lin = (1 − λ) x_now + λ x_hs (Eq. 8; x_hs the heel-strike state of
the nominal model under u = 0), forward-Euler discretisation (Eqs. 30-32; the thesis calls it a
zero-order hold, docs/MODEL-MED.md §8 item 3) or the exact zero-order hold, and the affine predictions
x(k) = F_k + G_k u of the swing dynamics x(k+1) = A x(k) + B u(k) + b over a horizon.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import scipy.linalg

from exo_env.med import cgb as K

FD_STEP = 1e-6  # rad, rad/s: central-difference step of the Jacobian (truncation error ~1e-12)


def vector_field(x: np.ndarray, P: np.ndarray, u: float) -> np.ndarray:
    """ẋ = f(x, u) of Eq. 27 (thesis sign: the MED torque u enters the θ2 row as −u)."""
    a1, a2 = K.accel(x[0], x[1], x[2], x[3], P, 0.0, -u, 0.0)
    return np.array([x[2], x[3], a1, a2])


def linearise(x_lin: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous (A_c, B_c, b_c) with ẋ ≈ A_c x + B_c u + b_c, first order at (x_lin, u = 0)
    (Eqs. 28-29). u enters linearly, so B_c is exact."""
    f0 = vector_field(x_lin, P, 0.0)
    A = np.empty((4, 4))
    for i in range(4):
        d = np.zeros(4)
        d[i] = FD_STEP
        A[:, i] = (vector_field(x_lin + d, P, 0.0) - vector_field(x_lin - d, P, 0.0)) / (2.0 * FD_STEP)
    B = vector_field(x_lin, P, 1.0) - f0
    return A, B, f0 - A @ x_lin


def discretise(
    A_c: np.ndarray, B_c: np.ndarray, b_c: np.ndarray, dt: float, method: str = "euler"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Discrete (A, B, b): forward Euler A = I + dt A_c (the thesis's code, buildMLD.m) or the exact
    zero-order hold (matrix exponential of the augmented system)."""
    if method == "euler":
        return np.eye(4) + dt * A_c, dt * B_c, dt * b_c
    if method == "zoh":
        M = np.zeros((6, 6))
        M[:4, :4], M[:4, 4], M[:4, 5] = A_c, B_c, b_c
        E = scipy.linalg.expm(M * dt)
        return E[:4, :4], E[:4, 4].copy(), E[:4, 5].copy()
    raise ValueError(f"discretisation must be 'euler' or 'zoh', got {method!r}")


def heel_strike_state(x: np.ndarray, P: np.ndarray, s_negative: bool, t_max: float = 0.55) -> np.ndarray | None:
    """The nominal model's state at its next heel strike under u = 0 (the event of docs/MODEL-MED.md §3,
    1 ms RK4; the thesis's ode45 window is 0.55 s), or None if there is none within t_max."""
    status, xe, _ = K.swing(x, P, 0.0, t_max=t_max, h=1e-3, s_negative=s_negative)
    return xe if status == K.HEEL_STRIKE else None


def predict_along(x0: np.ndarray, P: np.ndarray, dt: float, u_bar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F (N+1, 4) and G (N+1, 4, N) with x(k) ≈ F[k] + G[k] @ u: the nominal CGB's RK4 map Φ over
    one control period linearised along its own trajectory x̄ under the inputs ``u_bar`` (N,)
    (a time-varying model: x(k+1) ≈ Φ(x̄_k, ū_k) + A_k (x(k) − x̄_k) + B_k (u_k − ū_k), A_k and
    B_k the central differences of Φ), exact on x̄ itself. The landing-aware hybrid MPC's
    prediction: one linearisation point (Eq. 8) mispredicts a long swing."""
    from baselines.med.nmpc_kernel import rk4_step

    N = len(u_bar)
    xbar = np.empty((N + 1, 4))
    xbar[0] = x0
    A = np.empty((N, 4, 4))
    B = np.empty((N, 4))
    plus, minus = np.empty(4), np.empty(4)
    for k in range(N):
        rk4_step(xbar[k], P, float(u_bar[k]), dt, xbar[k + 1])
        for i in range(4):
            d = np.zeros(4)
            d[i] = FD_STEP
            rk4_step(xbar[k] + d, P, float(u_bar[k]), dt, plus)
            rk4_step(xbar[k] - d, P, float(u_bar[k]), dt, minus)
            A[k, :, i] = (plus - minus) / (2.0 * FD_STEP)
        rk4_step(xbar[k], P, float(u_bar[k]) + FD_STEP, dt, plus)
        rk4_step(xbar[k], P, float(u_bar[k]) - FD_STEP, dt, minus)
        B[k] = (plus - minus) / (2.0 * FD_STEP)
    G = np.zeros((N + 1, 4, N))
    for k in range(N):
        G[k + 1] = A[k] @ G[k]
        G[k + 1, :, k] += B[k]
    F = xbar - G @ np.asarray(u_bar, dtype=np.float64)  # x(k) = x̄_k + G_k (u − ū)
    return F, G


def predict(A: np.ndarray, B: np.ndarray, b: np.ndarray, x0: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray]:
    """F (N+1, 4) and G (N+1, 4, N) with x(k) = F[k] + G[k] @ u under the swing dynamics."""
    F = np.empty((N + 1, 4))
    G = np.zeros((N + 1, 4, N))
    F[0] = x0
    for k in range(N):
        F[k + 1] = A @ F[k] + b
        G[k + 1] = A @ G[k]
        G[k + 1, :, k] += B
    return F, G


@dataclasses.dataclass
class MldProblem:
    """One hybrid-MPC decision: the affine swing predictions and the switch logic.

    ``logic``: ``"thesis"`` (Eqs. 36-38: switch at the first k with x_p = 1, θ1 ≥ c and
    θ1 + θ2 ≥ 0) or ``"crossing"`` (the direction-aware heel strike: switch at the first k with
    θ1 + θ2 ≥ 0 after it was ≤ −ε; ``s_negative`` says whether it already was, before k = 0).
    In the switching step the state is propagated once more, then frozen (Eqs. 39-44), so the
    output is C x(j + 1) for a switch at j, C x(N) without a switch.
    """

    F: np.ndarray
    G: np.ndarray
    z_ref_lin: float
    L: float = 1.0
    q_z: float = 1e8
    q_u: float = 1.0
    u_min: float = 0.0
    u_max: float = 5.0
    logic: str = "thesis"
    s_negative: bool = False
    c: float = 0.001  # rad, the late-swing threshold of Eq. 37
    eps: float = 1e-6  # rad, the big-M margin ε of Eq. 47
    theta_max: float = math.pi / 2
    rate_max: float = K.MAX_RATE

    def __post_init__(self) -> None:
        if self.logic not in ("thesis", "crossing"):
            raise ValueError(f"logic must be 'thesis' or 'crossing', got {self.logic!r}")

    @property
    def N(self) -> int:
        return self.G.shape[2]

    def output(self, k: int) -> tuple[float, np.ndarray]:
        """C x(k) − z_ref,lin as (constant, gradient in u) with C = [L, −L, 0, 0] (Eq. 45)."""
        return (self.L * (self.F[k, 0] - self.F[k, 1]) - self.z_ref_lin, self.L * (self.G[k, 0] - self.G[k, 1]))

    def cost(self, u: np.ndarray, switch: int | None) -> float:
        """J1 = Q_z (C x(o) − z_ref,lin)² + Q_u Σ u² with o = switch + 1 or N (Eqs. 10-11)."""
        e0, g = self.output(self.N if switch is None else switch + 1)
        e = e0 + g @ u
        return float(self.q_z * e * e + self.q_u * u @ u)


def simulate_mld(problem: MldProblem, u: np.ndarray) -> tuple[float, int | None]:
    """Run the MLD step by step (Eqs. 34-44 with the logic of Eqs. 36-38, or the crossing logic)
    under the input sequence ``u`` and return (J1, switch step): the reference semantics the
    solvers must agree with (thesis testMIQP.m: optimum = simulated cost)."""
    p = problem
    F, G = p.F, p.G
    # the swing-dynamics state at k is F[k] + G[k] u as long as x_p = 1; frozen after the switch
    x_p, seen_negative, switch = 1, p.s_negative, None
    for k in range(p.N):
        x = F[k] + G[k] @ u
        s = x[0] + x[1]
        if p.logic == "thesis":
            fire = x[0] >= p.c and s >= 0.0
        else:
            fire = seen_negative and s >= 0.0
            seen_negative = seen_negative or s <= -p.eps
        if x_p and fire:
            switch = k
            x_p = 0
            break
    active = np.array(u, dtype=np.float64)
    if switch is not None:
        active[switch + 1 :] = 0.0  # z2 = u x_p = 0 after the switch: these inputs do nothing
    e0, g = p.output(p.N if switch is None else switch + 1)
    e = e0 + g @ active
    return float(p.q_z * e * e + p.q_u * np.asarray(u) @ np.asarray(u)), switch
