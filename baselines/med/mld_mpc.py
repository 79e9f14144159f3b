"""Hybrid MPC on the MLD model of the CGB (thesis §IV-B), faithful and corrected, solved exactly.

Every control period during the prosthetic swing (Algorithm 1): linearise the nominal CGB at
x_lin = (1 − λ) x_now + λ x_hs (Eq. 8), discretise (forward Euler, as the thesis's code), build
the MLD predictions over the horizon, solve the MIQP (enumeration + DAQP, or SCIP), apply u(0).

* Horizon: the thesis's code schedule N = 57 − counter (counter = 1 at the first swing sample, so
  N = 56 at toe-off) and u = 0 once k_imp = 49 − counter ≤ 0 [code: mldController.m];
* reference: the linear output C x̄ = L(θ1 − θ2) gets z_ref,lin = 2L asin(z_ref / 2L) (A7);
* ``logic="thesis"``: Eqs. 36-38 (heel strike ⇔ θ1 + θ2 ≥ 0 and θ1 ≥ c); ``"crossing"``: the
  first upward crossing of θ1 + θ2 after it was negative (docs/MODEL-MED.md §3), with the memory of a
  negative s measured before the decision.
"""

from __future__ import annotations

import numpy as np

from baselines.med.mld_enum import MldSolution, solve_enumeration
from baselines.med.mld_model import MldProblem, discretise, heel_strike_state, linearise, predict
from exo_env.med.controller import MedController
from exo_env.med.reference import z_ref_linear

N_START = 56  # horizon at the first swing sample (0.56 s)
K_IMP_OFFSET = 8  # N = k_imp + 8; u = 0 once k_imp ≤ 0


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
    extra) or ``"highs"`` (the ``highs`` extra): the same MIQP, for cross-checks in closed loop."""

    def __init__(
        self,
        lam: float = 0.0,
        logic: str = "crossing",
        backend: str = "enumeration",
        discretisation: str = "euler",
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
        self.lam, self.logic, self.backend, self.discretisation = lam, logic, backend, discretisation
        if name is not None:
            self.name = name

    def reset(self, seed, description) -> None:
        super().reset(seed, description)
        self.counter = 0
        self.solutions: list[MldSolution] = []

    def horizon(self) -> int:
        """N = 57 − counter (counter = 1 at the first swing sample)."""
        return N_START + 1 - self.counter

    def torque(self, x: np.ndarray, obs: np.ndarray) -> float:
        self.counter += 1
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


def mld_l0() -> MldMpc:
    return MldMpc(0.0, "crossing", name="mld-l0")


def mld_l05() -> MldMpc:
    return MldMpc(0.5, "crossing", name="mld-l05")


def mld_thesis_l0() -> MldMpc:
    return MldMpc(0.0, "thesis", name="mld-thesis-l0")


def mld_thesis_l05() -> MldMpc:
    return MldMpc(0.5, "thesis", name="mld-thesis-l05")
