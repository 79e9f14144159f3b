"""The hybrid-MPC MIQP as the thesis writes it (Eqs. 39-50), solved with HiGHS (``highspy``, MIT,
an optional extra): the second independent cross-check of the enumeration, beside SCIP
(check C1 of docs/RESULTS-MED.md).

HiGHS solves MILPs and convex QPs, not MIQPs, so the MIQP goes through **outer approximation**
(Duran & Grossmann 1986) with two HiGHS solvers:

* the *master* MILP: the MLD model of Eqs. 39-49 (lifted, not condensed: the states x(k), x_p(k),
  the products z1 = x·x_p, z2 = u·x_p and the binaries δ_imp, δ_sw, δ_2 are variables, as in
  :mod:`baselines.med.mld_scip`), its convex objective J1 = e² + Q_u Σ u² (e = √Q_z (C x(N) −
  z_ref,lin)) replaced by epigraph variables τ_e ≥ e², τ_k ≥ u_k² bounded from below by tangent
  cuts. Every cut under-estimates, so the master's dual bound is a lower bound on J1*;
* the *subproblem*: the binaries fixed to the master's, the quadratic objective itself, a convex
  QP (HiGHS's active-set QP solver). Its optimum is feasible in the MIQP: an upper bound. Its
  tangents join the master's cuts. Where HiGHS's QP solver fails on a pattern, the master's own
  point (feasible too) is the candidate and its tangents the cuts (Kelley's cutting planes).

At a KKT point of a pattern's QP the tangents keep the master from returning that pattern below
its QP optimum, so the loop ends when the bounds meet, after at most as many iterations as there
are patterns (in practice a few). The returned cost is that of the inputs run through
:func:`baselines.med.mld_model.simulate_mld`, as for SCIP.

The model is built row by row from the same equations as the SCIP backend but in matrix form and
with none of its code, so the two formulations check each other as well as the enumeration.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from baselines.med.mld_enum import MldSolution
from baselines.med.mld_model import MldProblem, simulate_mld

FEASIBILITY_TOL = 1e-9  # primal feasibility: well inside the big-M margin ε = 1e-6 rad of Eq. 47
# MIP feasibility (integrality and rows at the incumbent): still ten times inside ε; at 1e-9 HiGHS
# declares some feasible masters infeasible (python -m tools.checks.med_mld --cases 100 --seed 0,
# case 73, whose enumeration inputs are feasible in this model)
MIP_FEASIBILITY_TOL = 1e-7
MIP_REL_GAP = 1e-10  # the master's gap; the loop's own stop is ``rel_gap``
U_CUTS = 5  # tangents of each u_k² at the start, evenly over the input box
MAX_ITERATIONS = 200


class HighsFailure(RuntimeError):
    """HiGHS did not solve a master or a subproblem (its model status in the message)."""


@dataclasses.dataclass
class _Model:
    """A sparse model: columns (bounds, integrality) and rows (lo ≤ a·x ≤ hi), built by name."""

    lower: list[float] = dataclasses.field(default_factory=list)
    upper: list[float] = dataclasses.field(default_factory=list)
    binary: list[bool] = dataclasses.field(default_factory=list)
    rows: list[tuple[dict[int, float], float, float]] = dataclasses.field(default_factory=list)

    def var(self, lo: float = -math.inf, hi: float = math.inf, binary: bool = False) -> int:
        self.lower.append(lo)
        self.upper.append(hi)
        self.binary.append(binary)
        return len(self.lower) - 1

    def row(self, coeffs: dict[int, float], lo: float = -math.inf, hi: float = math.inf) -> None:
        self.rows.append(({k: v for k, v in coeffs.items() if v != 0.0}, lo, hi))


@dataclasses.dataclass
class _Mld:
    """The MLD model of one decision and the indices of its variables."""

    model: _Model
    u: list[int]
    e: int  # √Q_z (C x(N) − z_ref,lin)
    binaries: list[int]
    sw: list[int]  # δ_sw(k)


def _build(p: MldProblem, A: np.ndarray, B: np.ndarray, b: np.ndarray) -> _Mld:
    """Eqs. 39-49 row by row (the crossing logic's memory x_n in place of δ_ls, as in the SCIP
    backend's docstring)."""
    N, M = p.N, _Model()
    th, rt = p.theta_max, p.rate_max
    lo_x, hi_x = (-th, -th, -rt, -rt), (th, th, rt, rt)
    big = math.pi / 2  # |θ1| ≤ π/2: the big-M of δ_ls (47a-b)
    inf = math.inf
    # θ1, θ2 within ±π/2 at every k (the state bounds); x(0) the measured state
    x = [[M.var(-th, th) if i < 2 else M.var() for i in range(4)] for _ in range(N + 1)]
    for i in range(4):
        M.row({x[0][i]: 1.0}, float(p.F[0, i]), float(p.F[0, i]))
    xp = [M.var(0.0, 1.0) for _ in range(N + 1)]
    M.row({xp[0]: 1.0}, 1.0, 1.0)
    u = [M.var(p.u_min, p.u_max) for _ in range(N)]
    d_imp = [M.var(0.0, 1.0, True) for _ in range(N)]
    d_sw = [M.var(0.0, 1.0, True) for _ in range(N)]
    d_2 = [M.var(0.0, 1.0, True) for _ in range(N)]
    for k in range(N):
        z1 = [M.var() for _ in range(4)]
        z2 = M.var()
        for i in range(4):  # x(k+1) = x(k) + (A − I) z1 + B z2 + b x_p (Eqs. 39-44)
            row = {x[k + 1][i]: 1.0, x[k][i]: -1.0, z2: -float(B[i]), xp[k]: -float(b[i])}
            for j in range(4):
                row[z1[j]] = row.get(z1[j], 0.0) - float(A[i, j] - (i == j))
            M.row(row, 0.0, 0.0)
        M.row({xp[k + 1]: 1.0, xp[k]: -1.0, d_sw[k]: 1.0}, 0.0, 0.0)  # x_p(k+1) = x_p(k) − δ_sw(k)
        s = {x[k][0]: 1.0, x[k][1]: 1.0}  # s = θ1 + θ2
        # δ_imp ⇔ s ≥ 0 (47c-d): s ≥ −π (1 − δ_imp), s ≤ −ε + (π + ε) δ_imp
        M.row({**s, d_imp[k]: -math.pi}, -math.pi, inf)
        M.row({**s, d_imp[k]: -(math.pi + p.eps)}, -inf, -p.eps)
        if p.logic == "thesis":  # δ_ls ⇔ θ1 ≥ c (47a-b)
            M.row({x[k][0]: 1.0, d_2[k]: -big}, p.c - big, inf)
            M.row({x[k][0]: 1.0, d_2[k]: -(big + p.eps)}, -inf, p.c - p.eps)
        else:  # x_n(0) = "s was ≤ −ε before"; x_n(k+1) = x_n(k) ∨ ¬δ_imp(k)
            if k == 0:
                M.row({d_2[0]: 1.0}, float(p.s_negative), float(p.s_negative))
            if k + 1 < N:
                M.row({d_2[k + 1]: 1.0, d_2[k]: -1.0}, 0.0, inf)
                M.row({d_2[k + 1]: 1.0, d_imp[k]: 1.0}, 1.0, inf)
                M.row({d_2[k + 1]: 1.0, d_2[k]: -1.0, d_imp[k]: 1.0}, -inf, 1.0)
        # δ_sw ⇔ x_p + δ_imp + δ_2 ≥ 2.5 (47e-f)
        M.row({xp[k]: -1.0, d_imp[k]: -1.0, d_2[k]: -1.0, d_sw[k]: 4.0}, -inf, 1.5)
        M.row({xp[k]: 1.0, d_imp[k]: 1.0, d_2[k]: 1.0, d_sw[k]: -(1.0 + p.eps)}, -inf, 2.5 - p.eps)
        # z1 = x x_p, z2 = u x_p (Eqs. 48-49), x within [m, M] of the big-M rows
        for i in range(4):
            m_i, M_i = lo_x[i], hi_x[i]
            M.row({z1[i]: 1.0, xp[k]: -M_i}, -inf, 0.0)
            M.row({z1[i]: 1.0, xp[k]: -m_i}, 0.0, inf)
            M.row({z1[i]: 1.0, x[k][i]: -1.0, xp[k]: -m_i}, -inf, -m_i)
            M.row({z1[i]: 1.0, x[k][i]: -1.0, xp[k]: -M_i}, -M_i, inf)
        M.row({z2: 1.0, xp[k]: -p.u_max}, -inf, 0.0)
        M.row({z2: 1.0, xp[k]: -p.u_min}, 0.0, inf)
        M.row({z2: 1.0, u[k]: -1.0, xp[k]: -p.u_min}, -inf, -p.u_min)
        M.row({z2: 1.0, u[k]: -1.0, xp[k]: -p.u_max}, -p.u_max, inf)
    # e = √Q_z (L (θ1(N) − θ2(N)) − z_ref,lin) (Eq. 45: C x(N), the state frozen after the switch)
    e = M.var()
    r = math.sqrt(p.q_z)
    M.row({e: 1.0, x[N][0]: -r * p.L, x[N][1]: r * p.L}, -r * p.z_ref_lin, -r * p.z_ref_lin)
    return _Mld(M, u, e, d_imp + d_sw + d_2, d_sw)


def _highs(time_limit_s: float | None):
    import highspy

    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("threads", 1)
    h.setOptionValue("random_seed", 0)
    h.setOptionValue("primal_feasibility_tolerance", FEASIBILITY_TOL)
    h.setOptionValue("mip_feasibility_tolerance", MIP_FEASIBILITY_TOL)
    h.setOptionValue("mip_rel_gap", MIP_REL_GAP)
    h.setOptionValue("mip_abs_gap", 0.0)
    if time_limit_s is not None:
        h.setOptionValue("time_limit", max(float(time_limit_s), 1e-3))
    return h


def _pass(h, M: _Model, cost: np.ndarray, integer: bool) -> None:
    """Load ``M`` with the linear objective ``cost`` (CSC matrix) into HiGHS."""
    import highspy

    n = len(M.lower)
    cols: list[list[tuple[int, float]]] = [[] for _ in range(n)]
    for r, (coeffs, _, _) in enumerate(M.rows):
        for j, v in coeffs.items():
            cols[j].append((r, v))
    start, index, value = [0], [], []
    for entries in cols:
        index += [r for r, _ in entries]
        value += [v for _, v in entries]
        start.append(len(index))
    inf = highspy.kHighsInf
    clip = lambda v: max(min(v, inf), -inf)  # noqa: E731
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = n, len(M.rows)
    lp.col_cost_ = np.asarray(cost, dtype=np.float64)
    lp.col_lower_ = np.array([clip(v) for v in M.lower])
    lp.col_upper_ = np.array([clip(v) for v in M.upper])
    lp.row_lower_ = np.array([clip(lo) for _, lo, _ in M.rows])
    lp.row_upper_ = np.array([clip(hi) for _, _, hi in M.rows])
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.array(start, dtype=np.int32)
    lp.a_matrix_.index_ = np.array(index, dtype=np.int32)
    lp.a_matrix_.value_ = np.array(value, dtype=np.float64)
    if integer:
        lp.integrality_ = [highspy.HighsVarType.kInteger if bi else highspy.HighsVarType.kContinuous for bi in M.binary]
    h.passModel(lp)


def _status(h) -> str:
    return h.modelStatusToString(h.getModelStatus())


def solve_highs(
    p: MldProblem,
    A: np.ndarray,
    B: np.ndarray,
    b: np.ndarray,
    rel_gap: float = 1e-9,
    time_limit_s: float | None = None,
    fix_u: np.ndarray | None = None,
) -> MldSolution:
    """Solve the MLD MIQP from x(0) = p.F[0] with the discrete model (A, B, b) by outer
    approximation with HiGHS (module docstring) until the upper and lower bounds on J1 lie within
    ``rel_gap`` (relative). ``fix_u``: fix the inputs (a feasibility check of a given sequence in
    this model). Raises :class:`HighsFailure` when HiGHS solves no master or subproblem (its
    status named); a time limit reached with an upper bound returns that bound, ``proven=False``."""
    import highspy

    t0 = time.perf_counter()
    mld = _build(p, A, B, b)
    M = mld.model
    if fix_u is not None:
        for k, j in enumerate(mld.u):
            M.lower[j] = M.upper[j] = float(fix_u[k])
    # the master's epigraphs: τ_e ≥ e², τ_k ≥ u_k², cut below by tangents v ≥ 2 a x − a²
    tau_e = M.var(0.0)
    tau_u = [M.var(0.0) for _ in mld.u]
    n_master_rows = len(M.rows)

    def cut(tau: int, var: int, a: float) -> None:
        M.row({tau: 1.0, var: -2.0 * a}, -a * a, math.inf)

    for k, j in enumerate(mld.u):
        for a in np.linspace(max(p.u_min, M.lower[j]), min(p.u_max, M.upper[j]), U_CUTS):
            cut(tau_u[k], j, float(a))
    cost = np.zeros(len(M.lower))
    cost[tau_e] = 1.0
    cost[tau_u] = p.q_u
    best_u: np.ndarray | None = None
    upper, lower = math.inf, -math.inf
    proven = False
    hessian_cols = [mld.e, *mld.u]
    iterations = qp_failures = 0
    for _ in range(MAX_ITERATIONS):
        left = None if time_limit_s is None else time_limit_s - (time.perf_counter() - t0)
        if left is not None and left <= 0:
            break
        h = _highs(left)
        _pass(h, M, cost, integer=True)
        h.run()
        status = h.getModelStatus()
        info = h.getInfo()
        if status == highspy.HighsModelStatus.kTimeLimit:
            break
        if status != highspy.HighsModelStatus.kOptimal:
            raise HighsFailure(f"HiGHS: the master MILP is not solved (status {_status(h)!r})")
        lower = max(lower, float(info.mip_dual_bound))
        x = np.asarray(h.getSolution().col_value)
        fixed = [(j, round(float(x[j]))) for j in mld.binaries]
        # the subproblem: the master's binaries fixed, the quadratic objective itself
        sub = _Model(list(M.lower), list(M.upper), [False] * len(M.lower), M.rows[:n_master_rows])
        for j, v in fixed:
            sub.lower[j] = sub.upper[j] = float(v)
        left = None if time_limit_s is None else time_limit_s - (time.perf_counter() - t0)
        hq = _highs(left)
        _pass(hq, sub, np.zeros(len(sub.lower)), integer=False)
        diag = [2.0] + [2.0 * p.q_u] * len(mld.u)  # ½ zᵀ Q z = e² + Q_u Σ u²
        order = np.argsort(hessian_cols)
        cols = np.asarray(hessian_cols)[order]
        q = np.zeros(len(sub.lower))
        q[cols] = np.asarray(diag)[order]
        # lower-triangular CSC Hessian, diagonal: one entry in each column of the objective's variables
        start = np.zeros(len(sub.lower) + 1, dtype=np.int32)
        start[1:] = np.cumsum(q != 0.0)
        hq.passHessian(
            len(sub.lower), int(len(cols)), highspy.HessianFormat.kTriangular, start, cols.astype(np.int32), q[cols]
        )
        hq.run()
        if hq.getModelStatus() == highspy.HighsModelStatus.kTimeLimit:
            break
        if hq.getModelStatus() == highspy.HighsModelStatus.kOptimal:
            z = np.asarray(hq.getSolution().col_value)
        else:
            # HiGHS's QP solver gave up on this pattern (it reports 'Solve error' on some long
            # crossing-logic horizons): the master's point is feasible in the MIQP too, so it is
            # the upper-bound candidate, and the loop goes on as Kelley's cutting planes
            z = x
            qp_failures += 1
        uu = np.clip(z[mld.u], p.u_min, p.u_max)
        value = float(z[mld.e] ** 2 + p.q_u * uu @ uu)
        if value < upper:
            upper, best_u = value, uu
        if upper - lower <= rel_gap * max(abs(upper), 1e-12):
            proven = True
            break
        # tangents at the subproblem's optimum (the OA cuts) and at the master's point (Kelley's
        # cuts: they tighten the approximation where the master looks)
        for point in (z, x):
            cut(tau_e, mld.e, float(point[mld.e]))
            for k, j in enumerate(mld.u):
                cut(tau_u[k], j, float(np.clip(point[j], p.u_min, p.u_max)))
        iterations += 1
    if best_u is None:
        raise HighsFailure("HiGHS: no feasible input sequence within the time limit")
    cost_sim, sim_switch = simulate_mld(p, best_u)
    sol = MldSolution(best_u, cost_sim, sim_switch, None, 0)
    sol.proven = proven
    sol.n_qps = iterations + 1 - qp_failures  # the subproblems solved (one per master)
    return sol
