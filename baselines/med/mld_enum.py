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
over the whole box are dropped. Patterns are visited in the order of a cheap lower bound of their
QP, and the search stops when the bound reaches the best cost found (branch and bound, one
level). The thesis logic's decomposition assumes θ1 crosses c at most once along the optimal
prediction; :attr:`MldSolution.monotone` reports whether θ1 rose monotonically on it (the SCIP
backend is the check when it does not).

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
    u: np.ndarray  # (N,) N·m, the optimal input sequence
    cost: float  # J1 at the optimum
    switch: int | None  # predicted switch step j (None: no switch within the horizon)
    index: int | None  # k_c (thesis) or k_e (crossing) of the optimal pattern
    n_qps: int  # QPs solved
    monotone: bool = True  # θ1 non-decreasing along the optimal prediction
    proven: bool = True  # SCIP backend: optimality proven (False: stopped by the time limit)


class _Quantities:
    """The affine predictions a + g·u (k = 0..N) of s = θ1 + θ2, θ1, θ2, θ̇1, θ̇2 with their
    interval bounds over the input box, computed once per problem. Rows at step k depend on
    u_0..u_{k-1} only, so a pattern's truncation of the inputs never cuts a row."""

    S, T1, T2, W1, W2 = range(5)

    def __init__(self, p: MldProblem) -> None:
        rows = np.array([[1.0, 1.0, 0, 0], [1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])
        self.a = p.F @ rows.T  # (N+1, 5)
        self.g = np.einsum("qi,kin->qkn", rows, p.G)  # (5, N+1, N)
        gl, gh = self.g * p.u_min, self.g * p.u_max
        self.vmin = self.a.T + np.minimum(gl, gh).sum(axis=2)  # (5, N+1)
        self.vmax = self.a.T + np.maximum(gl, gh).sum(axis=2)
        self.gnorm = np.linalg.norm(self.g, axis=2)  # (5, N+1)


class _Rows:
    """Linear rows lo ≤ a + g·u ≤ hi on the first n inputs, with interval pruning."""

    def __init__(self, q: _Quantities, n: int, radius: float = np.inf) -> None:
        # radius: inputs with a cost below the best found satisfy |u|₂ < radius = sqrt(J_best / Q_u),
        # which tightens the interval test (box ∩ ball)
        self.q, self.n, self.radius = q, n, radius
        self.parts: list[tuple[int, np.ndarray, float, float]] = []
        self.feasible = True

    def add(self, quantity: int, ks: np.ndarray, lo: float, hi: float) -> None:
        """Rows lo ≤ quantity(k) ≤ hi for the steps ``ks``."""
        if not self.feasible or len(ks) == 0:
            return
        vmin, vmax = self.q.vmin[quantity, ks], self.q.vmax[quantity, ks]
        if self.radius < np.inf:
            a, reach = self.q.a[ks, quantity], self.radius * self.q.gnorm[quantity, ks]
            if np.any(a - reach > hi) or np.any(a + reach < lo):
                self.feasible = False
                return
        if np.any(vmin > hi) or np.any(vmax < lo):
            self.feasible = False
            return
        keep = ks[(vmin < lo) | (vmax > hi)]
        if len(keep):
            self.parts.append((quantity, keep, lo, hi))

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, lo, hi) of the non-redundant rows, constants moved to the bounds."""
        if not self.parts:
            return np.zeros((0, self.n)), np.zeros(0), np.zeros(0)
        A = np.concatenate([self.q.g[qq, ks, : self.n] for qq, ks, _, _ in self.parts])
        a = np.concatenate([self.q.a[ks, qq] for qq, ks, _, _ in self.parts])
        lo = np.concatenate([np.full(len(ks), lo) for _, ks, lo, _ in self.parts])
        hi = np.concatenate([np.full(len(ks), hi) for _, ks, _, hi in self.parts])
        return A, np.maximum(lo - a, -INF), np.minimum(hi - a, INF)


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


def _pattern_rows(p: MldProblem, q: _Quantities, j: int, idx: int | None, radius: float = np.inf) -> _Rows:
    N = p.N
    switch = j < N
    n = o = j + 1 if switch else N
    rows = _Rows(q, n, radius)
    last = j if switch else N - 1  # the last step whose logic is evaluated with x_p = 1
    r = np.arange
    if p.logic == "thesis":
        rows.add(q.T1, r(0, idx), -INF, p.c - p.eps)
        rows.add(q.T1, r(idx, last + 1), p.c, INF)
        rows.add(q.S, r(idx, j if switch else N), -INF, -p.eps)
    else:
        k0 = 0 if idx is None else idx
        rows.add(q.S, r(0, k0), 0.0, INF)
        rows.add(q.S, r(k0, j if switch else N), -INF, -p.eps)
    if switch:
        rows.add(q.S, np.array([j]), 0.0, INF)
    # MLD state bounds: angles up to the output, rates while x_p = 1
    rows.add(q.T1, r(0, o + 1), -p.theta_max, p.theta_max)
    rows.add(q.T2, r(0, o + 1), -p.theta_max, p.theta_max)
    rows.add(q.W1, r(0, last + 1), -p.rate_max, p.rate_max)
    rows.add(q.W2, r(0, last + 1), -p.rate_max, p.rate_max)
    return rows


def _ordered(p: MldProblem) -> list[tuple[float, int, int | None]]:
    """Patterns with a lower bound of their QP, cheapest first: the larger of the unconstrained
    ridge minimum Q_z Q_u e0² / (Q_u + Q_z |g|²) and Q_z · (distance of 0 from the output's
    interval over the input box)²."""
    N = p.N
    out = []
    for j, idx in patterns(p):
        n = j + 1 if j < N else N
        e0, g = p.output(j + 1 if j < N else N)
        g = g[:n]
        ridge = p.q_z * p.q_u * e0 * e0 / (p.q_u + p.q_z * float(g @ g))
        gl, gh = g * p.u_min, g * p.u_max
        lo, hi = e0 + np.minimum(gl, gh).sum(), e0 + np.maximum(gl, gh).sum()
        gap = lo if lo > 0.0 else (-hi if hi < 0.0 else 0.0)
        out.append((max(ridge, p.q_z * gap * gap), j, idx))
    out.sort(key=lambda t: t[0])
    return out


def _solve_qp(p: MldProblem, rows: _Rows, j: int) -> tuple[np.ndarray, float] | None:
    """min Q_z e² + Q_u Σu² over the pattern's rows (scaled by 1/Q_z for DAQP); None if infeasible."""
    N = p.N
    n = rows.n
    e0, g = p.output(j + 1 if j < N else N)
    g = g[:n]
    H = 2.0 * (np.outer(g, g) + (p.q_u / p.q_z) * np.eye(n))
    A, lo, hi = rows.matrices()
    bu = np.concatenate((np.full(n, p.u_max), hi))
    bl = np.concatenate((np.full(n, p.u_min), lo))
    x, _fval, flag, _ = daqp.solve(H, 2.0 * e0 * g, A, bu, bl, np.zeros(n + len(lo), dtype=np.int32))
    if flag != 1:
        return None
    u = np.zeros(N)
    u[:n] = np.clip(x, p.u_min, p.u_max)
    return u, p.cost(u, j if j < N else None)


def _pattern_of(p: MldProblem, q: _Quantities, u: np.ndarray, j: int) -> int | None | bool:
    """The pattern index (k_c or k_e) whose rows the inputs ``u`` satisfy for switch step j, or
    False if they satisfy none (the logic rows only; the state bounds hold by construction)."""
    N = p.N
    top = j  # steps that must not fire (j = N: none fires)
    s = q.a[: top + 1, q.S] + q.g[q.S, : top + 1] @ u
    tol = 1e-9
    if j < N and s[j] < -tol:
        return False
    if p.logic == "thesis":
        t1 = q.a[: top + 1, q.T1] + q.g[q.T1, : top + 1] @ u
        late = t1[:top] >= p.c - tol
        kc = int(np.argmax(late)) if late.any() else top
        if j < N and t1[j] < p.c - tol:
            return False
        if np.any(t1[:kc] > p.c - p.eps + tol) or np.any(t1[kc:top] < p.c - tol) or np.any(s[kc:top] > -p.eps + tol):
            return False
        return kc if j < N or kc < N else N
    if p.s_negative:
        return None if not np.any(s[:top] > -p.eps + tol) else False
    neg = s[:top] <= -p.eps + tol
    ke = int(np.argmax(neg)) if neg.any() else top
    if np.any(s[:ke] < -tol) or np.any(s[ke:top] > -p.eps + tol):
        return False
    if j < N and ke >= j:
        return False  # a switch needs s ≤ −ε before it
    return ke


def solve_enumeration(p: MldProblem) -> MldSolution:
    """The exact MIQP optimum by enumeration (module docstring). Raises RuntimeError if no
    pattern is feasible (the MIQP is infeasible).

    Per switch step j (in the order of the lower bounds) the QP without the "not yet" rows is
    solved first: a relaxation of all patterns of j. If its optimum satisfies one of them, it is
    j's optimum; otherwise the patterns of j are solved one by one."""
    N = p.N
    best: MldSolution | None = None
    n_qps = 0
    q = _Quantities(p)
    by_switch: dict[int, list[tuple[float, int | None]]] = {}
    for lb, j, idx in _ordered(p):
        by_switch.setdefault(j, []).append((lb, idx))
    for j, group in sorted(by_switch.items(), key=lambda t: t[1][0][0]):
        if best is not None and group[0][0] >= best.cost:
            continue  # every pattern of j costs at least its bound
        switch = j < N
        n = j + 1 if switch else N
        relaxed = _Rows(q, n)
        if switch:
            relaxed.add(q.S, np.array([j]), 0.0, INF)
        o, last = (j + 1, j) if switch else (N, N - 1)
        for qq, top in ((q.T1, o), (q.T2, o)):
            relaxed.add(qq, np.arange(top + 1), -p.theta_max, p.theta_max)
        for qq in (q.W1, q.W2):
            relaxed.add(qq, np.arange(last + 1), -p.rate_max, p.rate_max)
        if not relaxed.feasible:
            continue
        res = _solve_qp(p, relaxed, j)
        n_qps += 1
        if res is None or (best is not None and res[1] >= best.cost):
            continue
        idx = _pattern_of(p, q, res[0], j)
        if idx is not False:
            best = MldSolution(res[0], res[1], j if switch else None, idx, 0)
            continue
        for lb, idx in group:
            if best is not None and lb >= best.cost:
                break
            radius = np.inf if best is None else float(np.sqrt(best.cost / p.q_u))
            rows = _pattern_rows(p, q, j, idx, radius)
            if not rows.feasible:
                continue
            res = _solve_qp(p, rows, j)
            n_qps += 1
            if res is not None and (best is None or res[1] < best.cost):
                best = MldSolution(res[0], res[1], j if switch else None, idx, 0)
    if best is None:
        raise RuntimeError("hybrid MPC: no feasible switch pattern (the MIQP is infeasible)")
    best.n_qps = n_qps
    o = N if best.switch is None else best.switch + 1
    th1 = p.F[: o + 1, 0] + p.G[: o + 1, 0] @ best.u
    best.monotone = bool(np.all(np.diff(th1) >= -1e-12))
    return best
