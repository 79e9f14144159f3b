"""Hybrid MPC on the MLD model of the CGB (thesis §IV-B), faithful and corrected, solved exactly.

Every control period during the prosthetic swing (Algorithm 1): linearise the nominal CGB at
x_lin = (1 − λ) x_now + λ x_hs (Eq. 8), discretise (forward Euler, as the thesis's code), build
the MLD predictions over the horizon, solve the MIQP (enumeration + DAQP, or SCIP), apply u(0).

* Horizon: the thesis's code schedule N = 57 − counter (counter = 1 at the first swing sample, so
  N = 56 at toe-off) and u = 0 once k_imp = 49 − counter ≤ 0 [code: mldController.m];
* reference: the linear output C x̄ = L(θ1 − θ2) gets z_ref,lin = 2L asin(z_ref / 2L) (A7);
* ``logic="thesis"``: Eqs. 36-38 (heel strike ⇔ θ1 + θ2 ≥ 0 and θ1 ≥ c); ``"crossing"``: the
  first upward crossing of θ1 + θ2 after it was negative (docs/MODEL-MED.md §3), with the memory of a
  negative s measured before the decision;
* ``mld-l0-landing``: the corrected controller made landing-aware (:class:`MldMpc`'s
  ``landing_aware``): a horizon that reaches the landing, a model linearised along the predicted
  swing, a reference that allows for the sampled output, torque until the heel strike.
"""

from __future__ import annotations

import numpy as np

from baselines.med.mld_enum import MldSolution, solve_enumeration
from baselines.med.mld_model import MldProblem, discretise, heel_strike_state, linearise, predict, predict_along
from exo_env.med import cgb as K
from exo_env.med.controller import MedController
from exo_env.med.reference import z_ref_linear

N_START = 56  # horizon at the first swing sample (0.56 s)
K_IMP_OFFSET = 8  # N = k_imp + 8; u = 0 once k_imp ≤ 0
N_LANDING_END = 100  # landing-aware: the horizon ends 1 s after toe-off at the latest (the env's default t_max)
LANDING_TORQUES = 6  # landing-aware: the constant torques whose landings the horizon reaches


def build_problem(
    x: np.ndarray,
    P: np.ndarray,
    dt: float,
    N: int,
    z_ref: float,
    lam: float,
    logic: str,
    s_negative: bool,
    q: tuple[float, float] = (1e8, 1.0),
    u_limits: tuple[float, float] = (0.0, 5.0),
    discretisation: str = "euler",
) -> tuple[MldProblem, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The MIQP of one decision from the measured state x (and the discrete model (A, B, b))."""
    x_lin = x
    if lam != 0.0:
        x_hs = heel_strike_state(x, P, s_negative)
        if x_hs is not None:
            x_lin = (1.0 - lam) * x + lam * x_hs
    A, B, b = discretise(*linearise(x_lin, P), dt, discretisation)
    F, G = predict(A, B, b, x, N)
    L = float(P[4])
    prob = MldProblem(
        F,
        G,
        z_ref_linear(z_ref, L),
        L=L,
        q_z=q[0],
        q_u=q[1],
        u_min=u_limits[0],
        u_max=u_limits[1],
        logic=logic,
        s_negative=s_negative,
    )
    return prob, (A, B, b)


class MldMpc(MedController):
    """``lam``: linearisation point λ (0 or 0.5 in the thesis); ``logic``: ``"crossing"``
    (corrected) or ``"thesis"``; ``backend``: ``"enumeration"`` (default), ``"scip"`` (the ``med``
    extra) or ``"highs"`` (the ``highs`` extra): the same MIQP, for cross-checks in closed loop;
    ``landing_aware`` (``mld-l0-landing``; crossing logic, enumeration): the thesis's horizon
    (0.56 s, torque stopped at 0.48 s) holds no landing from a toe-off whose swing lands later or
    falls without torque, and its cost at x(N) lets it wait. Here, per decision: the horizon
    reaches the latest heel strike of the nominal CGB under six constant torques (+ K_IMP_OFFSET
    samples, at most 1 s after toe-off, ``N_LANDING_END``); the model is the RK4 map linearised
    along the nominal trajectory under ū (the previous solution shifted, at the start the
    constant torque whose landing is nearest z_ref) instead of at one point (Eq. 8), which
    mispredicts a long swing; the reference is z_ref,lin plus the output's lag (the MLD's output
    is C x one sample after the switching sample, 1-2 samples after the event: on ū's trajectory
    that is 3-6 cm of step length); λ is not used; the optimum is taken among the patterns that switch inside
    the horizon (:func:`solve_enumeration`'s ``require_switch``); torque is applied until the
    heel strike; where no input keeps the linear prediction inside the state bounds, ū is
    followed."""

    def __init__(
        self,
        lam: float = 0.0,
        logic: str = "crossing",
        backend: str = "enumeration",
        discretisation: str = "euler",
        landing_aware: bool = False,
        name: str | None = None,
    ) -> None:
        if not 0.0 <= lam <= 1.0:
            raise ValueError(f"lam must lie in [0, 1], got {lam!r}")
        if logic not in ("thesis", "crossing"):
            raise ValueError(f"logic must be 'thesis' or 'crossing', got {logic!r}")
        if backend not in ("enumeration", "scip", "highs"):
            raise ValueError(f"backend must be 'enumeration', 'scip' or 'highs', got {backend!r}")
        if discretisation not in ("euler", "zoh"):
            raise ValueError(f"discretisation must be 'euler' or 'zoh', got {discretisation!r}")
        if landing_aware and (logic != "crossing" or backend != "enumeration"):
            raise ValueError("landing_aware=True needs logic='crossing' and the enumeration backend")
        self.lam, self.logic, self.backend, self.discretisation = lam, logic, backend, discretisation
        self.landing_aware = bool(landing_aware)
        if name is not None:
            self.name = name

    def reset(self, seed, description) -> None:
        super().reset(seed, description)
        self.counter = 0
        self.solutions: list[MldSolution] = []
        self.u_prev: np.ndarray | None = None

    def horizon(self) -> int:
        """N = 57 − counter (counter = 1 at the first swing sample); landing-aware: at most
        101 − counter (the decision sets it from :meth:`landing_scan`)."""
        if self.landing_aware:
            return max(N_LANDING_END + 1 - self.counter, 1)
        return N_START + 1 - self.counter

    def landing_scan(self, x: np.ndarray, cap: int) -> list[tuple[float, float, float]]:
        """(u N·m, t_hs s, z_hs m) of the nominal CGB's heel strikes from x under the constant
        torques of ``LANDING_TORQUES`` within ``cap`` samples (1 ms RK4, the event located)."""
        out = []
        for u in np.linspace(self.u_min, self.u_max, LANDING_TORQUES):
            status, xe, t = K.swing(x, self.P, float(u), t_max=cap * self.dt, h=1e-3, s_negative=bool(self.s_negative))
            if status == K.HEEL_STRIKE:
                out.append((float(u), float(t), float(self.L * (np.sin(xe[0]) - np.sin(xe[1])))))
        return out

    def torque(self, x: np.ndarray, obs: np.ndarray) -> float:
        self.counter += 1
        if self.landing_aware:
            return self._landing_aware_torque(x, obs)
        if N_START + 1 - K_IMP_OFFSET - self.counter <= 0:
            return 0.0
        w = self.description.reward_weights
        prob, model = build_problem(
            x,
            self.P,
            self.dt,
            self.horizon(),
            self.z_ref(obs),
            self.lam,
            self.logic,
            bool(self.s_negative),
            (w[0], w[1]),
            (self.u_min, self.u_max),
            self.discretisation,
        )
        if self.backend == "scip":
            from baselines.med.mld_scip import solve_scip

            sol = solve_scip(prob, *model)
        elif self.backend == "highs":
            from baselines.med.mld_highs import solve_highs

            sol = solve_highs(prob, *model)
        else:
            sol = solve_enumeration(prob)
        self.solutions.append(sol)
        return float(sol.u[0])

    def _landing_aware_torque(self, x: np.ndarray, obs: np.ndarray) -> float:
        """One landing-aware decision (class docstring): the MIQP on the model linearised along
        the nominal trajectory under ū (the previous solution shifted, else the constant torque
        whose landing is nearest z_ref), among the patterns that switch inside the horizon."""
        cap = max(N_LANDING_END + 1 - self.counter, 1)
        z_ref = self.z_ref(obs)
        scan = self.landing_scan(x, cap)
        N = cap if not scan else int(min(cap, np.ceil(max(t for _u, t, _z in scan) / self.dt - 1e-9) + K_IMP_OFFSET))
        if self.u_prev is not None and len(self.u_prev) > 1:
            tail = self.u_prev[1:]
            u_bar = np.concatenate((tail, np.full(max(N - len(tail), 0), tail[-1])))[:N]
        else:
            u_const = min(scan, key=lambda r: abs(r[2] - z_ref))[0] if scan else self.u_max
            u_bar = np.full(N, u_const)
        F, G = predict_along(x, self.P, self.dt, u_bar)
        w = self.description.reward_weights
        prob = MldProblem(
            F,
            G,
            z_ref_linear(z_ref, self.L) + self._output_lag(F + G @ u_bar),
            L=self.L,
            q_z=w[0],
            q_u=w[1],
            u_min=self.u_min,
            u_max=self.u_max,
            logic=self.logic,
            s_negative=bool(self.s_negative),
        )
        try:
            sol = solve_enumeration(prob, require_switch=True)
        except RuntimeError:
            # no input keeps the linear prediction inside the MLD's state bounds: follow ū
            sol = MldSolution(u_bar.copy(), float("nan"), None, None, 0)
        self.solutions.append(sol)
        self.u_prev = sol.u
        return float(sol.u[0])

    def _output_lag(self, xbar: np.ndarray) -> float:
        """How far the MLD's output C x(j + 1) (the sample after the switching sample j, Eqs.
        39-44) runs ahead of C x at the heel strike itself, on the nominal trajectory x̄ (C x =
        L (θ1 − θ2), the event between the samples j − 1 and j by linear interpolation of
        θ1 + θ2): the landing-aware decision asks the output for z_ref,lin plus this, so that the
        event, not the sample after it, lands at the target. 0 without a crossing on x̄."""
        s = xbar[:, 0] + xbar[:, 1]
        neg = bool(self.s_negative)
        for j in range(len(s) - 1):
            if neg and s[j] >= 0.0 and j >= 1:
                tau = s[j - 1] / (s[j - 1] - s[j])
                c = self.L * (xbar[:, 0] - xbar[:, 1])
                return float(c[j + 1] - (c[j - 1] + tau * (c[j] - c[j - 1])))
            neg = neg or s[j] < 0.0
        return 0.0


def mld_l0() -> MldMpc:
    return MldMpc(0.0, "crossing", name="mld-l0")


def mld_l05() -> MldMpc:
    return MldMpc(0.5, "crossing", name="mld-l05")


def mld_l0_landing() -> MldMpc:
    return MldMpc(0.0, "crossing", landing_aware=True, name="mld-l0-landing")


def mld_thesis_l0() -> MldMpc:
    return MldMpc(0.0, "thesis", name="mld-thesis-l0")


def mld_thesis_l05() -> MldMpc:
    return MldMpc(0.5, "thesis", name="mld-thesis-l05")
