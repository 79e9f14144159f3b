"""Exact solution of the hybrid-MPC MIQP by enumerating the switch step × small QPs (SPEC-MED §5.2).

The binaries of the MLD (Eqs. 36-38) only decide *when* the switch (the predicted heel strike)
happens, plus, before it, which condition keeps it from firing. For a switch at step j the
inputs after j do nothing (z2 = u x_p = 0) and are 0 at the optimum, and the output is
C x(j + 1), affine in u_0..u_j; what remains is a convex QP per pattern:

* thesis logic, late-swing index k_c ≤ j (θ1 crosses c once, see below):
  θ1(k) ≤ c − ε (k < k_c); θ1(k) ≥ c (k_c ≤ k ≤ j); s(k) ≤ −ε (k_c ≤ k < j); s(j) ≥ 0;
* crossing logic, emergence index k_e < j (first k with s ≤ −ε; none if s was negative before):
  s(k) ≥ 0 (k < k_e); s(k) ≤ −ε (k_e ≤ k < j); s(j) ≥ 0 — exact, no assumption;
* no switch within the horizon: the same patterns with j = N and no condition at j;

with s = θ1 + θ2, 0 ≤ u ≤ 5 N·m and the MLD's state bounds (|θ| ≤ π/2 up to the output,
|θ̇| ≤ 100 rad/s while x_p = 1). Patterns whose constraints are infeasible over the input box
(interval bounds a_k + Σ min(g_ki u_min, g_ki u_max) …) are skipped without a QP; rows that hold
over the whole box are dropped. The thesis logic's decomposition assumes θ1 crosses c at most
once along the optimal prediction; :attr:`MldSolution.monotone` reports whether θ1 rose
monotonically on it (the SCIP backend is the check when it does not).

Each QP is solved by DAQP (an open dual active-set solver, MIT), scaled by 1/Q_z.
"""

from __future__ import annotations

import dataclasses

import daqp
import numpy as np

from baselines.med.mld_model import MldProblem

INF = 1e30


@dataclasses.dataclass
class MldSolution:
    u: np.ndarray             # (N,) N·m, the optimal input sequence
    cost: float               # J1 at the optimum
    switch: int | None        # predicted switch step j (None: no switch within the horizon)
    index: int | None         # k_c (thesis) or k_e (crossing) of the optimal pattern
    n_qps: int                # QPs solved
    monotone: bool = True     # θ1 non-decreasing along the optimal prediction


class _Rows:
    """Linear rows lo ≤ a + g·u ≤ hi on the first n inputs, with interval pruning."""

    def __init__(self, p: MldProblem, n: int) -> None:
        self.p, self.n = p, n
        self.A: list[np.ndarray] = []
        self.lo: list[float] = []
        self.hi: list[float] = []
        self.feasible = True

    def add(self, a: float, g: np.ndarray, lo: float, hi: float) -> None:
        g = g[: self.n]
        gl, gh = g * self.p.u_min, g * self.p.u_max
        vmin = a + np.minimum(gl, gh).sum()
        vmax = a + np.maximum(gl, gh).sum()
        if vmin > hi or vmax < lo:
            self.feasible = False
        elif vmin < lo or vmax > hi:
            self.A.append(g)
            self.lo.append(lo - a if lo > -INF else -INF)
            self.hi.append(hi - a if hi < INF else INF)


def _interval(p: MldProblem, row: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounds over the input box of c·x(k), k = 0..N, for a state weight row c (4,)."""
    a = p.F @ row
    g = np.einsum("i,kin->kn", row, p.G)
    gl, gh = g * p.u_min, g * p.u_max
    return a + np.minimum(gl, gh).sum(axis=1), a + np.maximum(gl, gh).sum(axis=1)


def patterns(p: MldProblem) -> list[tuple[int, int | None]]:
    """(switch step j or N for none, k_c or k_e) that survive the interval test of the
    threshold conditions (the state bounds are checked per QP)."""
    N = p.N
    s_row, t_row = np.array([1.0, 1.0, 0, 0]), np.array([1.0, 0, 0, 0])
    s_lo, s_hi = _interval(p, s_row)
    out: list[tuple[int, int | None]] = []
    can_s_nonneg = s_hi >= 0.0
    can_s_neg = s_lo <= -p.eps

    def run(start: int, idx: int | None, can_wait: np.ndarray, can_fire: np.ndarray) -> None:
        # switch at j ≥ start: every step in [start, j) waits, step j fires; j = N: all wait
        for j in range(start, N):
            if can_fire[j]:
                out.append((j, idx))
            if not can_wait[j]:
                return
        out.append((N, idx))

    if p.logic == "thesis":
        t_lo, t_hi = _interval(p, t_row)
        can_early = t_lo <= p.c - p.eps
        can_late = t_hi >= p.c
        for kc in range(N + 1):
            if kc > 0 and not can_early[kc - 1]:
                break
            run(kc, kc, can_late & can_s_neg, can_late & can_s_nonneg)
    elif p.s_negative:
        run(0, None, can_s_neg, can_s_nonneg)
    else:
        for ke in range(N + 1):
            if ke > 0 and not can_s_nonneg[ke - 1]:
                break
            if ke == N:
                out.append((N, N))
            elif can_s_neg[ke]:
                run(ke + 1, ke, can_s_neg, can_s_nonneg)
    return sorted(set(out), key=lambda t: (t[0], -1 if t[1] is None else t[1]))


def _pattern_rows(p: MldProblem, j: int, idx: int | None) -> _Rows:
    N = p.N
    switch = j < N
    n = j + 1 if switch else N
    o = j + 1 if switch else N
    rows = _Rows(p, n)
    F, G = p.F, p.G
    s = lambda k: (F[k, 0] + F[k, 1], G[k, 0] + G[k, 1])
    last = j if switch else N - 1   # the last step whose logic is evaluated with x_p = 1
    for k in range(last + 1):
        a, g = s(k)
        if p.logic == "thesis":
            if k < idx:
                rows.add(F[k, 0], G[k, 0], -INF, p.c - p.eps)
            else:
                rows.add(F[k, 0], G[k, 0], p.c, INF)
                if k < j:
                    rows.add(a, g, -INF, -p.eps)
            if switch and k == j:
                rows.add(a, g, 0.0, INF)
        else:
            if switch and k == j or idx is not None and k < idx:
                rows.add(a, g, 0.0, INF)
            else:
                rows.add(a, g, -INF, -p.eps)
        if not rows.feasible:
            return rows
    for k in range(o + 1):  # MLD state bounds: angles up to the output, rates while x_p = 1
        for i in (0, 1):
            rows.add(F[k, i], G[k, i], -p.theta_max, p.theta_max)
        if k <= last:
            for i in (2, 3):
                rows.add(F[k, i], G[k, i], -p.rate_max, p.rate_max)
        if not rows.feasible:
            return rows
    return rows


def solve_enumeration(p: MldProblem) -> MldSolution:
    """The exact MIQP optimum by enumeration (module docstring). Raises RuntimeError if no
    pattern is feasible (the MIQP is infeasible)."""
    N = p.N
    best: MldSolution | None = None
    n_qps = 0
    r = p.q_u / p.q_z
    for j, idx in patterns(p):
        rows = _pattern_rows(p, j, idx)
        if not rows.feasible:
            continue
        switch = j < N
        n = rows.n
        e0, g = p.output(j + 1 if switch else N)
        g = g[:n]
        H = 2.0 * (np.outer(g, g) + r * np.eye(n))
        f = 2.0 * e0 * g
        m = len(rows.A)
        A = np.array(rows.A).reshape(m, n) if m else np.zeros((0, n))
        bu = np.concatenate((np.full(n, p.u_max), np.array(rows.hi)))
        bl = np.concatenate((np.full(n, p.u_min), np.array(rows.lo)))
        x, _fval, flag, _ = daqp.solve(H, f, A, bu, bl, np.zeros(n + m, dtype=np.int32))
        n_qps += 1
        if flag != 1:
            continue
        u = np.zeros(N)
        u[:n] = np.clip(x, p.u_min, p.u_max)
        cost = p.cost(u, j if switch else None)
        if best is None or cost < best.cost:
            best = MldSolution(u, cost, j if switch else None, idx, 0)
    if best is None:
        raise RuntimeError("hybrid MPC: no feasible switch pattern (the MIQP is infeasible)")
    best.n_qps = n_qps
    o = N if best.switch is None else best.switch + 1
    th1 = p.F[: o + 1, 0] + p.G[: o + 1, 0] @ best.u
    best.monotone = bool(np.all(np.diff(th1) >= -1e-12))
    return best
