"""Nonlinear MPC on the CGB (thesis §IV-C), faithful and corrected: RK4 single shooting with exact
gradients (discrete adjoint, :mod:`baselines.med.nmpc_kernel`) and SLSQP with bounds.

Every control period of the prosthetic swing (Algorithm 1): predict the nominal CGB from the
measured state with RK4 at the control period (10 ms), u piecewise constant in the torque bounds,
freeze at the predicted heel strike, minimise J1 = Q_z (ẑ − z_ref)² + Q_u Σu² (Eqs. 10-11, exact
output ẑ = L (sin θ1 − sin θ2)), apply u(0). Horizon and stop as the hybrid MPC (the thesis's code):
N = 57 − counter (56 at toe-off), u = 0 once 49 − counter ≤ 0.

* ``nmpc-thesis``: the thesis's code, frozen once θ1 + θ2 ≥ 0 without the late-swing guard (at
  toe-off θ1 + θ2 > 0, so the prediction is frozen at x(0), J1 does not depend on u and the
  optimum is u = 0); started from u = 0 every call, as its fmincon;
* ``nmpc``: frozen at the direction-aware heel strike (the first sample with θ1 + θ2 ≥ 0 after it
  was < 0, with the memory of a negative θ1 + θ2 measured earlier in the swing), warm-started
  from the shifted previous solution;
* ``nmpc-event``: ``nmpc`` with the crossing located inside the last RK4 step
  (``landing="interpolated"``), so ẑ is the value at the event and J1 is continuous in u;
* ``nmpc-event-landing``: ``nmpc-event`` made **landing-aware** (``landing_aware=True``): the
  thesis's horizon ends 0.56 s after toe-off and its torque stops at 0.48 s, so from a toe-off
  whose swing lands later, or falls without torque, no landing lies inside the horizon, J1 is
  charged at x(N) instead (a proxy that u = 0 can satisfy while the walker falls) and the
  controller waits. Here the horizon ends 1 s after toe-off (``N_LANDING_END``: the episode's
  default end) and shrinks toward it, torque is applied until the heel strike, and when the warm
  start predicts no landing inside the horizon SLSQP starts from the best of ``CONSTANT_STARTS``
  constant inputs that land (the parabolic search's family), or, if none lands, the one that
  comes closest to a heel strike; an optimum that does not land is not taken over a start that
  does.

The thesis's fmincon used finite-difference gradients; here the gradient is exact (one forward
and one backward pass), and SLSQP (scipy) replaces MATLAB's SQP.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.optimize

from baselines.med import nmpc_kernel as NK
from baselines.med.blas import single_blas_thread
from exo_env.med.controller import MedController

N_START = 56  # horizon at the first swing sample (0.56 s)
K_IMP_OFFSET = 8  # N = k_imp + 8; u = 0 once k_imp ≤ 0
N_LANDING_END = 100  # landing-aware: the horizon ends 1 s after toe-off (the env's default t_max)
CONSTANT_STARTS = 6  # landing-aware: constant inputs tried when the warm start predicts no landing
Z_SCALE_M = 0.01  # the optimiser sees J1 / (Q_z · 1 cm²): a 1 cm miss costs 1
MODES = {
    ("thesis", "sampled"): NK.MODE_THESIS,
    ("crossing", "sampled"): NK.MODE_SAMPLED,
    ("crossing", "interpolated"): NK.MODE_INTERPOLATED,
}


@dataclasses.dataclass
class NmpcSolution:
    u: np.ndarray  # (N,) N·m, the optimised input sequence
    cost: float  # J1 at u
    z_pred: float  # m, predicted landing ẑ
    frozen_at: int  # sample K of the predicted heel strike (N: none within the horizon)
    iterations: int  # SLSQP iterations
    evaluations: int  # cost + gradient evaluations
    status: int  # SLSQP exit mode (0: converged)


class NmpcProblem:
    """One NMPC decision: J1 (and its gradient) of an input sequence from the state x."""

    def __init__(
        self,
        x: np.ndarray,
        P: np.ndarray,
        dt: float,
        N: int,
        z_ref: float,
        mode: int,
        s_negative: bool,
        q: tuple[float, float] = (1e8, 1.0),
    ) -> None:
        if N < 1:
            raise ValueError(f"horizon N must be >= 1, got {N!r}")
        self.x = np.ascontiguousarray(x, dtype=np.float64)
        self.P = np.ascontiguousarray(P, dtype=np.float64)
        self.dt, self.N, self.z_ref, self.mode, self.s_negative = float(dt), int(N), float(z_ref), mode, s_negative
        self.q_z, self.q_u = float(q[0]), float(q[1])
        self.X = np.empty((N + 1, 4))
        self._grad = np.empty(N)

    def evaluate(
        self,
        u: np.ndarray,
        want_grad: bool = True,
        output_grad: bool = False,
        k_fixed: int = -1,
        surrogate: bool = False,
    ) -> tuple[float, np.ndarray, float, int, float]:
        """(J1, ∂J1/∂u (a copy; ∂ẑ/∂u if ``output_grad``), ẑ, K, τ) of the inputs u (N,) N·m;
        ``k_fixed`` ≥ 0: frozen at that sample (the smooth piece of a sampled landing);
        ``surrogate``: with the landing interpolated inside the step instead (continuous J1)."""
        mode, s_neg = self.mode, self.s_negative
        if surrogate:
            # the thesis's freeze with θ1 + θ2 < 0 at x0 is the crossing logic with the memory set
            s_neg = s_neg or mode == NK.MODE_THESIS
            mode = NK.MODE_INTERPOLATED
        u = np.ascontiguousarray(u, dtype=np.float64)
        J, z, K, tau = NK.cost_grad(
            self.x,
            u,
            self.P,
            self.dt,
            self.z_ref,
            self.q_z,
            self.q_u,
            mode,
            s_neg,
            self.X,
            self._grad,
            want_grad,
            output_grad,
            k_fixed,
        )
        return J, self._grad.copy(), z, K, tau

    def solve(
        self,
        u0: np.ndarray,
        bounds: tuple[float, float] = (0.0, 5.0),
        ftol: float = 1e-10,
        maxiter: int = 100,
        max_pieces: int = 4,
    ) -> NmpcSolution:
        """Minimise J1 by SLSQP from u0 within the torque bounds (N·m).

        Interpolated landing: one SLSQP run on J1 (continuous). Sampled landing: J1 jumps where
        the frozen sample K changes (by up to ż dt in ẑ, 2 cm at toe-off), which stalls SLSQP's
        line search (measured: 100 iterations without convergence). So (1) if the prediction is
        frozen at x(0) (K = 0, whatever u), J1 = const + Q_u Σu² and u = 0 is the exact optimum;
        else (2) SLSQP solves the interpolated-landing problem (continuous, a surrogate), (3) then
        the smooth pieces of the sampled J1 with K held at the surrogate optimum's K and at K − 1
        (with the piece's rows θ1 + θ2 ≥ 0 at K, < 0 at K − 1), and the piece of any other K a
        piece's optimum lands in (at most ``max_pieces`` pieces). The answer is the input
        sequence with the lowest sampled J1 among the start, the surrogate's and these optima."""
        if not (self.q_z > 0.0 and self.q_u > 0.0):
            raise ValueError(f"the NMPC needs Q_z > 0 and Q_u > 0, got {(self.q_z, self.q_u)!r}")
        u = np.clip(np.asarray(u0, dtype=np.float64), *bounds)
        if u.shape != (self.N,):
            raise ValueError(f"u0 must have the horizon's length {self.N}, got shape {u.shape}")
        J, _g, z, K, _tau = self.evaluate(u, want_grad=False)
        if K == 0:
            u = np.zeros(self.N)
            J, _g, z, K, _tau = self.evaluate(u, want_grad=False)
            return NmpcSolution(u, float(J), float(z), 0, 0, 1, 0)
        best = (J, u, z, K)
        u, iterations, evaluations, status = self._slsqp(
            u, bounds, ftol, maxiter, -1, self.mode != NK.MODE_INTERPOLATED
        )
        J, _g, z, K, _tau = self.evaluate(u, want_grad=False)
        if J < best[0]:
            best = (J, u, z, K)
        # the piece of the surrogate's K and the one before it (whose upper edge, crossing at
        # sample K − 1, is where a target in the jump between the two is best approached)
        pieces = [k for k in (K - 1, K) if 1 <= k <= self.N] if self.mode != NK.MODE_INTERPOLATED else []
        seen = set(pieces)
        u_surrogate = u
        while pieces:
            k_fixed = pieces.pop()
            u, nit, nev, status = self._slsqp(u_surrogate, bounds, ftol, maxiter, k_fixed, False)
            iterations, evaluations = iterations + nit, evaluations + nev
            J, _g, z, K, _tau = self.evaluate(u, want_grad=False)
            if J < best[0]:
                best = (J, u, z, K)
            if K not in seen and len(seen) < max_pieces:
                seen.add(K)
                pieces.append(K)
        J, u, z, K = best
        return NmpcSolution(u, float(J), float(z), int(K), iterations, evaluations, status)

    def _slsqp(
        self,
        u_start: np.ndarray,
        bounds: tuple[float, float],
        ftol: float,
        maxiter: int,
        k_fixed: int,
        surrogate: bool,
    ) -> tuple[np.ndarray, int, int, int]:
        """One SLSQP run from u_start: (u, iterations, evaluations, exit mode).

        SLSQP sees J1 in the equivalent lifted form min e'² + |u'|² s.t. Z e' = ẑ(u'/σ) − z_ref,
        with e' = (ẑ − z_ref)/Z, Z = 1 cm and u' = σ u, σ = sqrt(Q_u / (Q_z Z²)): the same
        minimiser, but the objective's Hessian is 2 I (SLSQP's initial quasi-Newton matrix) and
        the rank-one curvature Q_z ∇ẑ ∇ẑᵀ of J1, which a quasi-Newton update needs about N
        iterations to learn (measured: 115 instead of 8 at toe-off), moves into the linearised
        constraint."""
        sigma = np.sqrt(self.q_u / (self.q_z * Z_SCALE_M * Z_SCALE_M))
        N = self.N
        cache: dict[str, object] = {"u": None}
        n_eval = [0]

        def at(v: np.ndarray) -> tuple[float, np.ndarray]:
            u = v[1:] / sigma
            if cache["u"] is None or not np.array_equal(cache["u"], u):
                n_eval[0] += 1
                _J, dz, z, _K, _tau = self.evaluate(u, output_grad=True, k_fixed=k_fixed, surrogate=surrogate)
                cache["u"], cache["z"], cache["dz"] = u.copy(), z, dz
            return cache["z"], cache["dz"]  # type: ignore[return-value]

        def constraint(v: np.ndarray) -> np.ndarray:
            z, _dz = at(v)
            return np.array([Z_SCALE_M * v[0] - (z - self.z_ref)])

        def constraint_jac(v: np.ndarray) -> np.ndarray:
            _z, dz = at(v)
            row = np.empty(N + 1)
            row[0], row[1:] = Z_SCALE_M, -dz / sigma
            return row[None, :]

        rows = [{"type": "eq", "fun": constraint, "jac": constraint_jac}]
        if k_fixed >= 1:
            # the piece of K: θ1 + θ2 ≥ 0 at sample K and < 0 at K − 1 (the crossing in step K − 1 → K)
            rows.append(self._region_row(k_fixed, 1.0, sigma))
            rows.append(self._region_row(k_fixed - 1, -1.0, sigma))
        z0, _ = at(np.concatenate(([0.0], sigma * u_start)))
        v0 = np.concatenate((((z0 - self.z_ref) / Z_SCALE_M,), sigma * u_start))
        with single_blas_thread():
            res = scipy.optimize.minimize(
                lambda v: (float(v @ v), 2.0 * v),
                v0,
                jac=True,
                method="SLSQP",
                bounds=[(None, None)] + [(sigma * bounds[0], sigma * bounds[1])] * N,
                constraints=rows,
                options={"ftol": ftol, "maxiter": maxiter},
            )
        return np.clip(res.x[1:] / sigma, *bounds), int(res.nit), n_eval[0], int(res.status)

    def _region_row(self, k: int, sign: float, sigma: float) -> dict:
        """SLSQP inequality sign·(θ1 + θ2)(k) ≥ 1e-9 rad in the lifted variables (k ≥ 1): the margin
        keeps an optimum on the piece's edge inside the piece despite SLSQP's feasibility
        tolerance."""
        c = np.array([sign, sign, 0.0, 0.0])
        margin = 1e-9
        X, g = np.empty((self.N + 1, 4)), np.empty(self.N)

        def fun(v: np.ndarray) -> np.ndarray:
            return np.array([NK.sample_grad(self.x, v[1:] / sigma, self.P, self.dt, k, c, X, g) - margin])

        def jac(v: np.ndarray) -> np.ndarray:
            NK.sample_grad(self.x, v[1:] / sigma, self.P, self.dt, k, c, X, g)
            row = np.zeros(self.N + 1)
            row[1:] = g / sigma
            return row[None, :]

        return {"type": "ineq", "fun": fun, "jac": jac}


class Nmpc(MedController):
    """``logic``: ``"crossing"`` (direction-aware heel strike, corrected) or ``"thesis"`` (frozen
    once θ1 + θ2 ≥ 0); ``landing``: ``"sampled"`` (the state at the first sample past the event,
    as the thesis) or ``"interpolated"`` (the event located inside the RK4 step; crossing logic
    only); ``warm_start``: start SLSQP from the shifted previous solution (else from u = 0);
    ``landing_aware``: the horizon to 1 s after toe-off, torque until the heel strike and a start
    that lands (module docstring; crossing logic only)."""

    def __init__(
        self,
        logic: str = "crossing",
        landing: str = "sampled",
        warm_start: bool = True,
        ftol: float = 1e-10,
        maxiter: int = 100,
        landing_aware: bool = False,
        name: str | None = None,
    ) -> None:
        if logic not in ("thesis", "crossing"):
            raise ValueError(f"logic must be 'thesis' or 'crossing', got {logic!r}")
        if landing not in ("sampled", "interpolated"):
            raise ValueError(f"landing must be 'sampled' or 'interpolated', got {landing!r}")
        if (logic, landing) not in MODES:
            raise ValueError("landing='interpolated' needs logic='crossing' (the thesis's freeze has no crossing)")
        if not (0.0 < ftol < 1.0):
            raise ValueError(f"ftol must lie in (0, 1), got {ftol!r}")
        if not (isinstance(maxiter, (int, np.integer)) and maxiter >= 1):
            raise ValueError(f"maxiter must be a positive integer, got {maxiter!r}")
        if landing_aware and logic != "crossing":
            raise ValueError("landing_aware=True needs logic='crossing' (the thesis's freeze fires at toe-off)")
        self.logic, self.landing, self.warm_start = logic, landing, warm_start
        self.landing_aware = bool(landing_aware)
        self.mode = MODES[(logic, landing)]
        self.ftol, self.maxiter = float(ftol), int(maxiter)
        if name is not None:
            self.name = name

    def reset(self, seed, description) -> None:
        super().reset(seed, description)
        self.counter = 0
        self.u_prev: np.ndarray | None = None
        self.solutions: list[NmpcSolution] = []

    def horizon(self) -> int:
        """N = 57 − counter (counter = 1 at the first swing sample); landing-aware: 101 − counter,
        at least 1."""
        return max((N_LANDING_END if self.landing_aware else N_START) + 1 - self.counter, 1)

    def problem(self, x: np.ndarray, N: int, z_ref: float) -> NmpcProblem:
        w = self.description.reward_weights
        return NmpcProblem(x, self.P, self.dt, N, z_ref, self.mode, bool(self.s_negative), (w[0], w[1]))

    def torque(self, x: np.ndarray, obs: np.ndarray) -> float:
        self.counter += 1
        if not self.landing_aware and N_START + 1 - K_IMP_OFFSET - self.counter <= 0:
            return 0.0
        N = self.horizon()
        if self.warm_start and self.u_prev is not None and len(self.u_prev) > N:
            u0 = self.u_prev[1 : N + 1]  # shifted: the horizon shrinks by one per step
        elif self.warm_start and self.u_prev is not None and len(self.u_prev) == N:
            u0 = self.u_prev  # landing-aware past 1 s: the horizon stays at one step
        else:
            u0 = np.zeros(N)
        problem = self.problem(x, N, self.z_ref(obs))
        bounds = (self.u_min, self.u_max)
        if not self.landing_aware:
            sol = problem.solve(u0, bounds, self.ftol, self.maxiter)
        else:
            u0, start_lands = landing_start(problem, u0, bounds)
            sol = problem.solve(u0, bounds, self.ftol, self.maxiter)
            if start_lands and not predicts_landing(problem, sol.u):
                J, _g, z, K, _tau = problem.evaluate(u0, want_grad=False)
                sol = NmpcSolution(u0, float(J), float(z), int(K), sol.iterations, sol.evaluations, sol.status)
        self.solutions.append(sol)
        self.u_prev = sol.u
        return float(sol.u[0])


def predicts_landing(problem: NmpcProblem, u: np.ndarray) -> bool:
    """Whether the prediction under u reaches a heel strike inside the horizon without a fall
    on the way (|θ1|, |θ2| ≤ π/2, as the environment's fall condition)."""
    _J, _g, _z, K, _tau = problem.evaluate(u, want_grad=False)
    X = problem.X[: K + 1]
    upright = bool(np.all(np.abs(X[:, :2]) <= np.pi / 2))
    return upright and bool(X[K, 0] + X[K, 1] >= 0.0) and K >= 1


def landing_start(problem: NmpcProblem, u0: np.ndarray, bounds: tuple[float, float]) -> tuple[np.ndarray, bool]:
    """The landing-aware start (module docstring): ``u0`` if it lands, else the constant input
    of ``CONSTANT_STARTS`` in the torque bounds with the lowest J1 among those that land, else
    the one whose θ1 + θ2 comes closest to 0 (the heel strike). Returns (start, whether it lands)."""
    if predicts_landing(problem, u0):
        return u0, True
    best_landing: tuple[float, np.ndarray] | None = None
    best_reach: tuple[float, np.ndarray] | None = None
    for c in np.linspace(bounds[0], bounds[1], CONSTANT_STARTS):
        u = np.full(problem.N, c)
        if predicts_landing(problem, u):
            J = problem.evaluate(u, want_grad=False)[0]
            if best_landing is None or J < best_landing[0]:
                best_landing = (J, u)
        else:
            K = problem.evaluate(u, want_grad=False)[3]
            s = problem.X[: K + 1, 0] + problem.X[: K + 1, 1]  # the written part of the prediction
            upright = np.all(np.abs(problem.X[: K + 1, :2]) <= np.pi / 2, axis=1)
            reach = float(np.max(np.where(upright & np.isfinite(s), s, -np.inf)))
            if best_reach is None or reach > best_reach[0]:
                best_reach = (reach, u)
    if best_landing is not None:
        return best_landing[1], True
    assert best_reach is not None
    return best_reach[1], False


def nmpc_thesis() -> Nmpc:
    return Nmpc("thesis", "sampled", warm_start=False, name="nmpc-thesis")


def nmpc() -> Nmpc:
    return Nmpc("crossing", "sampled", name="nmpc")


def nmpc_event() -> Nmpc:
    return Nmpc("crossing", "interpolated", name="nmpc-event")


def nmpc_event_landing() -> Nmpc:
    return Nmpc("crossing", "interpolated", landing_aware=True, name="nmpc-event-landing")
