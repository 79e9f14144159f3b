"""The hybrid-MPC MIQP as the thesis writes it (Eqs. 39-50), solved by SCIP (``pyscipopt``, an
optional extra): the independent cross-check of the enumeration (check C1 of docs/RESULTS-MED.md).

Not condensed: the states x(k), x_p(k), the auxiliaries z1 = x·x_p, z2 = u·x_p and the binaries
δ_ls, δ_imp, δ_sw (thesis logic) are variables, tied by the MLD dynamics and the big-M rows of
Eqs. 47-49. The crossing logic replaces δ_ls by a binary memory x_n ("s was ≤ −ε") with
x_n(k+1) = x_n(k) ∨ ¬δ_imp(k) and fires on δ_imp ∧ x_n ∧ x_p. The quadratic objective goes
through two epigraph variables, in the units of J1; the returned cost is that of SCIP's inputs run
through :func:`baselines.med.mld_model.simulate_mld`.
"""

from __future__ import annotations

import math

import numpy as np

from baselines.med.mld_enum import MldSolution
from baselines.med.mld_model import MldProblem, simulate_mld


def solve_scip(
    p: MldProblem,
    A: np.ndarray,
    B: np.ndarray,
    b: np.ndarray,
    gap: float = 1e-7,
    time_limit_s: float | None = None,
    fix_u: np.ndarray | None = None,
) -> MldSolution:
    """Solve the MLD MIQP with SCIP from x(0) = p.F[0] with the discrete model (A, B, b).
    ``fix_u``: fix the inputs (a feasibility check of a given sequence in this model)."""
    import pyscipopt

    N = p.N
    m = pyscipopt.Model()
    m.hideOutput()
    m.setParam("limits/gap", gap)
    if time_limit_s is not None:
        m.setParam("limits/time", time_limit_s)
    th, rt = p.theta_max, p.rate_max
    lo_x = [-th, -th, -rt, -rt]
    hi_x = [th, th, rt, rt]
    big = [math.pi / 2, math.pi / 2]
    x = [[m.addVar(lb=None, ub=None) for _ in range(4)] for _ in range(N + 1)]
    xp = [m.addVar(lb=0.0, ub=1.0) for _ in range(N + 1)]
    u = [m.addVar(lb=p.u_min, ub=p.u_max) for _ in range(N)]
    z1 = [[m.addVar(lb=None, ub=None) for _ in range(4)] for _ in range(N)]
    z2 = [m.addVar(lb=None, ub=None) for _ in range(N)]
    d_imp = [m.addVar(vtype="B") for _ in range(N)]
    d_sw = [m.addVar(vtype="B") for _ in range(N)]
    d_2 = [m.addVar(vtype="B") for _ in range(N)]  # δ_ls (thesis) or the memory x_n (crossing)
    for i in range(4):
        m.addCons(x[0][i] == float(p.F[0, i]))
    if fix_u is not None:
        for k in range(N):
            m.addCons(u[k] == float(fix_u[k]))
    m.addCons(xp[0] == 1.0)
    eps, c = p.eps, p.c
    for k in range(N + 1):
        for i in (0, 1):  # state bounds θ ∈ ±π/2
            m.addCons(x[k][i] <= th)
            m.addCons(x[k][i] >= -th)
    for k in range(N):
        xk, s = x[k], x[k][0] + x[k][1]
        # MLD dynamics x̄(k+1) = Ā x̄ + B̄_w w (Eqs. 39-44)
        for i in range(4):
            m.addCons(
                x[k + 1][i]
                == xk[i]
                + pyscipopt.quicksum(float(A[i, j] - (i == j)) * z1[k][j] for j in range(4))
                + float(B[i]) * z2[k]
                + float(b[i]) * xp[k]
            )
        m.addCons(xp[k + 1] == xp[k] - d_sw[k])
        # δ_imp ⇔ s ≥ 0 (47c-d)
        m.addCons(-s + math.pi * d_imp[k] <= math.pi)
        m.addCons(s + (-math.pi - eps) * d_imp[k] <= -eps)
        if p.logic == "thesis":
            # δ_ls ⇔ θ1 ≥ c (47a-b)
            m.addCons(-xk[0] + big[0] * d_2[k] <= big[0] - c)
            m.addCons(xk[0] + (-big[0] - eps) * d_2[k] <= -eps + c)
        else:
            # x_n(0) = s_negative; x_n(k+1) = x_n(k) ∨ ¬δ_imp(k)
            if k == 0:
                m.addCons(d_2[0] == float(p.s_negative))
            if k + 1 < N:
                m.addCons(d_2[k + 1] >= d_2[k])
                m.addCons(d_2[k + 1] >= 1 - d_imp[k])
                m.addCons(d_2[k + 1] <= d_2[k] + 1 - d_imp[k])
        # δ_sw ⇔ x_p + δ_imp + δ_2 ≥ 2.5 (47e-f)
        m.addCons(-xp[k] - d_imp[k] - d_2[k] + 4 * d_sw[k] <= 1.5)
        m.addCons(xp[k] + d_imp[k] + d_2[k] - (1 + eps) * d_sw[k] <= 2.5 - eps)
        # products z1 = x x_p, z2 = u x_p (Eqs. 48-49)
        for i in range(4):
            mi, Mi = lo_x[i], hi_x[i]
            m.addCons(z1[k][i] <= Mi * xp[k])
            m.addCons(-z1[k][i] <= -mi * xp[k])
            m.addCons(z1[k][i] <= xk[i] - mi * (1 - xp[k]))
            m.addCons(-z1[k][i] <= -xk[i] + Mi * (1 - xp[k]))
        m.addCons(z2[k] <= p.u_max * xp[k])
        m.addCons(-z2[k] <= -p.u_min * xp[k])
        m.addCons(z2[k] <= u[k] - p.u_min * (1 - xp[k]))
        m.addCons(-z2[k] <= -u[k] + p.u_max * (1 - xp[k]))
    # J1 in its own units through two epigraphs: t_e ≥ (√Q_z e)², t_u ≥ Q_u Σ u² (SCIP's absolute
    # feasibility tolerance then means 1e-6 of J1, whatever the size of the optimum)
    t_e, t_u = m.addVar(lb=0.0, ub=None), m.addVar(lb=0.0, ub=None)
    e = math.sqrt(p.q_z) * (p.L * (x[N][0] - x[N][1]) - p.z_ref_lin)
    ev = m.addVar(lb=None, ub=None)
    m.addCons(ev == e)
    m.addCons(t_e >= ev * ev)
    m.addCons(t_u >= p.q_u * pyscipopt.quicksum(v * v for v in u))
    t = m.addVar(lb=0.0, ub=None)
    m.addCons(t == t_e + t_u)
    m.setObjective(t, "minimize")
    m.optimize()
    status = m.getStatus()
    if status not in ("optimal", "gaplimit") and not (status == "timelimit" and m.getNSols() > 0):
        raise RuntimeError(f"SCIP: MLD MIQP not solved to optimality (status {status})")
    uu = np.array([m.getVal(v) for v in u])
    sw = [k for k in range(N) if m.getVal(d_sw[k]) > 0.5]
    switch = sw[0] if sw else None
    # the cost of SCIP's inputs through the MLD itself (the epigraph value carries SCIP's tolerance)
    cost, sim_switch = simulate_mld(p, uu)
    sol = MldSolution(uu, cost, switch if switch == sim_switch else sim_switch, None, 0)
    sol.proven = status in ("optimal", "gaplimit")
    return sol
