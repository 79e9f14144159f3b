"""Exact solution of the hybrid-MPC MIQP by enumerating the switch step × small QPs (docs/RESULTS-MED.md, hybrid MPC).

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
over the whole box are dropped. The search is a one-level branch and bound in two phases: first,
per switch step j, the QP without the logic rows (a relaxation of all of j's patterns; its
optimum is j's when it satisfies one of them, which gives an incumbent early); then the patterns
of the steps whose relaxation beats the incumbent, each skipped when a lower bound reaches it:
the interval/ridge bound, or the closed-form minimum of J1 under one logic row alone
(:class:`_RowBounds`). Every bound is a relaxation, so the optimum is the same as solving every
pattern. The thesis logic's decomposition assumes θ1 crosses c at most once along the optimal
prediction; ``python -m tools.checks.med_mld`` counts the crossings along the MIQP solvers'
predictions where they beat the enumeration.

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
        self._bands: dict[tuple[int, float, float], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}

    def band(self, quantity: int, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """For the rows lo ≤ quantity(k) ≤ hi, k = 0..N, computed once per band and problem (the
        patterns share a handful of bands): the running count of steps infeasible over the input
        box (a range's test is one subtraction); the mask of steps not implied by the box; the
        least input norm r_k for which a + g·u can meet the row, (a − hi)/|g| or (lo − a)/|g|
        (a ball of radius r < r_k misses it), and its running maximum (ranges from k = 0)."""
        key = (quantity, lo, hi)
        band = self._bands.get(key)
        if band is None:
            vmin, vmax = self.vmin[quantity], self.vmax[quantity]
            bad = np.concatenate(([0], np.cumsum((vmin > hi) | (vmax < lo))))
            a, gn = self.a[:, quantity], self.gnorm[quantity]
            with np.errstate(divide="ignore", invalid="ignore"):
                r_need = np.maximum((a - hi) / gn, (lo - a) / gn)
            r_need = np.where(gn > 0.0, r_need, np.where((a > hi) | (a < lo), np.inf, -np.inf))
            band = self._bands[key] = (bad, (vmin < lo) | (vmax > hi), r_need, np.maximum.accumulate(r_need))
        return band


class _Rows:
    """Linear rows lo ≤ a + g·u ≤ hi on the first n inputs, with interval pruning."""

    def __init__(self, q: _Quantities, n: int, radius: float = np.inf) -> None:
        # radius: inputs with a cost below the best found satisfy |u|₂ < radius = sqrt(J_best / Q_u),
        # which tightens the interval test (box ∩ ball)
        self.q, self.n, self.radius = q, n, radius
        self.parts: list[tuple[int, np.ndarray, float, float]] = []
        self.feasible = True

    def add(self, quantity: int, k0: int, k1: int, lo: float, hi: float) -> None:
        """Rows lo ≤ quantity(k) ≤ hi for the steps k0 ≤ k < k1."""
        if not self.feasible or k1 <= k0:
            return
        bad, need, r_need, r_need_max = self.q.band(quantity, lo, hi)
        if self.radius < np.inf and self.radius < (r_need_max[k1 - 1] if k0 == 0 else r_need[k0:k1].max()):
            self.feasible = False
            return
        if bad[k1] != bad[k0]:
            self.feasible = False
            return
        keep = np.flatnonzero(need[k0:k1])
        if len(keep):
            self.parts.append((quantity, keep + k0, lo, hi))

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


def _logic_rows(p: MldProblem, q: _Quantities, j: int, idx: int | None) -> list[tuple[int, int, int, float, float]]:
    """The switch-logic rows (quantity, k0, k1, lo, hi) of pattern (j, idx): lo ≤ quantity(k) ≤ hi
    for k0 ≤ k < k1 (module docstring)."""
    N = p.N
    switch = j < N
    last = j if switch else N - 1  # the last step whose logic is evaluated with x_p = 1
    out = []
    if p.logic == "thesis":
        out.append((q.T1, 0, idx, -INF, p.c - p.eps))
        out.append((q.T1, idx, last + 1, p.c, INF))
        out.append((q.S, idx, j if switch else N, -INF, -p.eps))
    else:
        k0 = 0 if idx is None else idx
        out.append((q.S, 0, k0, 0.0, INF))
        out.append((q.S, k0, j if switch else N, -INF, -p.eps))
    if switch:
        out.append((q.S, j, j + 1, 0.0, INF))
    return out


class _RowBounds:
    """Lower bounds of the pattern QPs of switch step j from one row each (dropping every
    constraint but one row gives a relaxation with a closed-form minimum).

    J(u) = Q_z (e0 + gᵀu)² + Q_u uᵀu has its free minimum J* at u* = −Q_z e0 g / (Q_u + Q_z |g|²)
    with Hessian 2 (Q_z g gᵀ + Q_u I). Its minimum subject to a row c ᵀu ≥ d that u* violates by
    v = d − cᵀu* is J* + v² / (2 cᵀ H⁻¹ c), with 2 cᵀ H⁻¹ c = (|c|² − Q_z (gᵀc)² / (Q_u + Q_z |g|²))
    / Q_u. The bound of a pattern is the largest over its logic rows.

    The patterns of j share a handful of row bands (quantity, lo, hi) and their ranges start at
    k = 0 or end at a step fixed by j, so the gains v² / (2 cᵀ H⁻¹ c) are computed once per band
    and a range's maximum is one look-up in a running maximum (forward from k = 0, or backward
    from the range's end)."""

    def __init__(self, p: MldProblem, q: _Quantities, j: int) -> None:
        N = p.N
        n = j + 1 if j < N else N
        e0, g = p.output(j + 1 if j < N else N)
        g = g[:n]
        den = p.q_u + p.q_z * float(g @ g)
        u_star = -p.q_z * e0 * g / den
        self.j_star = p.q_z * p.q_u * e0 * e0 / den
        G = q.g[:, :, :n]  # (5, N+1, n)
        self.at_star = q.a.T + G @ u_star  # (5, N+1): each quantity at u*
        quad = (np.einsum("qkn,qkn->qk", G, G) - p.q_z * (G @ g) ** 2 / den) / p.q_u
        self.inv_quad = np.where(quad > 1e-300, 1.0 / np.maximum(quad, 1e-300), np.inf)
        self.q_z = p.q_z
        self._gain: dict[tuple[int, float, float], np.ndarray] = {}
        self._forward: dict[tuple[int, float, float], list[float]] = {}
        self._backward: dict[tuple[int, float, float, int], list[float]] = {}

    def _gains(self, key: tuple[int, float, float]) -> np.ndarray:
        gain = self._gain.get(key)
        if gain is None:
            quantity, lo, hi = key
            v = self.at_star[quantity]
            viol = np.maximum(np.maximum(lo - v, v - hi), 0.0)
            # a violated row with no reach (c = 0 or c ∥ g at zero input cost) bounds by +inf
            with np.errstate(invalid="ignore"):
                gain = self._gain[key] = np.where(viol > 0.0, viol * viol * self.inv_quad[quantity], 0.0)
        return gain

    def _range_max(self, quantity: int, k0: int, k1: int, lo: float, hi: float) -> float:
        """max of the gains of the rows k0 ≤ k < k1 of one band (k1 > k0)."""
        key = (quantity, lo, hi)
        if k0 == 0:
            fwd = self._forward.get(key)
            if fwd is None:
                fwd = self._forward[key] = np.maximum.accumulate(self._gains(key)).tolist()
            return fwd[k1 - 1]
        bkey = (quantity, lo, hi, k1)
        bwd = self._backward.get(bkey)
        if bwd is None:
            bwd = self._backward[bkey] = np.maximum.accumulate(self._gains(key)[:k1][::-1])[::-1].tolist()
        return bwd[k0]

    def bound(self, rows: list[tuple[int, int, int, float, float]]) -> float:
        gain = 0.0
        for quantity, k0, k1, lo, hi in rows:
            if k1 > k0:
                gain = max(gain, self._range_max(quantity, k0, k1, lo, hi))
        return self.j_star + gain


def _pattern_rows(p: MldProblem, q: _Quantities, j: int, idx: int | None, radius: float = np.inf) -> _Rows:
    N = p.N
    switch = j < N
    n = o = j + 1 if switch else N
    rows = _Rows(q, n, radius)
    last = j if switch else N - 1  # the last step whose logic is evaluated with x_p = 1
    for row in _logic_rows(p, q, j, idx):
        rows.add(*row)
    # MLD state bounds: angles up to the output, rates while x_p = 1
    rows.add(q.T1, 0, o + 1, -p.theta_max, p.theta_max)
    rows.add(q.T2, 0, o + 1, -p.theta_max, p.theta_max)
    rows.add(q.W1, 0, last + 1, -p.rate_max, p.rate_max)
    rows.add(q.W2, 0, last + 1, -p.rate_max, p.rate_max)
    return rows


def _ordered(p: MldProblem) -> list[tuple[float, int, int | None]]:
    """Patterns with a lower bound of their QP, cheapest first: the larger of the unconstrained
    ridge minimum Q_z Q_u e0² / (Q_u + Q_z |g|²) and Q_z · (distance of 0 from the output's
    interval over the input box)². The bound depends on the output step only (j + 1, or N
    without a switch), so it is computed for all steps at once; the inputs a pattern drops
    (after j) have no weight in the output, g_k = 0 beyond k − 1."""
    N = p.N
    e0 = p.L * (p.F[:, 0] - p.F[:, 1]) - p.z_ref_lin  # (N+1,)
    g = p.L * (p.G[:, 0] - p.G[:, 1])  # (N+1, N)
    ridge = p.q_z * p.q_u * e0 * e0 / (p.q_u + p.q_z * np.einsum("kn,kn->k", g, g))
    gl, gh = g * p.u_min, g * p.u_max
    lo, hi = e0 + np.minimum(gl, gh).sum(axis=1), e0 + np.maximum(gl, gh).sum(axis=1)
    gap = np.where(lo > 0.0, lo, np.where(hi < 0.0, -hi, 0.0))
    lb = np.maximum(ridge, p.q_z * gap * gap).tolist()
    out = [(lb[j + 1 if j < N else N], j, idx) for j, idx in patterns(p)]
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


def solve_enumeration(p: MldProblem, one_row_bounds: bool = True, require_switch: bool = False) -> MldSolution:
    """The exact MIQP optimum by enumeration (module docstring). Raises RuntimeError if no
    pattern is feasible (the MIQP is infeasible). ``require_switch``: the optimum among the
    patterns with a switch (a heel strike) inside the horizon, those without only if none is
    feasible (the landing-aware hybrid MPC, :mod:`baselines.med.mld_mpc`)."""
    if require_switch:
        try:
            return _search(p, one_row_bounds, switch_only=True)
        except RuntimeError:
            pass
    return _search(p, one_row_bounds, switch_only=False)


def _search(p: MldProblem, one_row_bounds: bool, switch_only: bool) -> MldSolution:
    """:func:`solve_enumeration`'s search (``switch_only``: without the no-switch patterns).

    Phase 1, per switch step j (in the order of the lower bounds): the QP without the "not yet"
    rows, a relaxation of all patterns of j. If its optimum satisfies one of them, it is j's
    optimum. Phase 2: the patterns of the other steps, in the order of their relaxation's cost,
    each step's patterns cheapest bound first, stopping at the first bound that reaches the
    incumbent (``one_row_bounds=False``: without the one-row bounds, a reference for tests;
    :func:`solve_every_pattern` is the plain search)."""
    N = p.N
    best: MldSolution | None = None
    n_qps = 0
    q = _Quantities(p)
    by_switch: dict[int, list[tuple[float, int | None]]] = {}
    for lb, j, idx in _ordered(p):
        if not (switch_only and j == N):
            by_switch.setdefault(j, []).append((lb, idx))
    # phase 1: per switch step j, the QP without the "not yet" rows (a relaxation of all of j's
    # patterns); its optimum is j's if it satisfies one of them, and its cost bounds the rest
    relaxed_cost: dict[int, float] = {}
    for j, group in sorted(by_switch.items(), key=lambda t: t[1][0][0]):
        if best is not None and group[0][0] >= best.cost:
            continue  # every pattern of j costs at least its bound
        switch = j < N
        n = j + 1 if switch else N
        relaxed = _Rows(q, n)
        if switch:
            relaxed.add(q.S, j, j + 1, 0.0, INF)
        o, last = (j + 1, j) if switch else (N, N - 1)
        for qq, top in ((q.T1, o), (q.T2, o)):
            relaxed.add(qq, 0, top + 1, -p.theta_max, p.theta_max)
        for qq in (q.W1, q.W2):
            relaxed.add(qq, 0, last + 1, -p.rate_max, p.rate_max)
        if not relaxed.feasible:
            continue
        res = _solve_qp(p, relaxed, j)
        n_qps += 1
        if res is None:
            continue
        idx = _pattern_of(p, q, res[0], j)
        if idx is not False:
            if best is None or res[1] < best.cost:
                best = MldSolution(res[0], res[1], j if switch else None, idx, 0)
        else:
            relaxed_cost[j] = res[1]
    # phase 2: the patterns of the steps whose relaxation beats the incumbent, cheapest first,
    # each skipped when its lower bound (interval/ridge, or one-row closed form) reaches it
    for j in sorted(relaxed_cost, key=relaxed_cost.__getitem__):
        if best is not None and relaxed_cost[j] >= best.cost:
            break
        switch = j < N
        group = by_switch[j]
        if one_row_bounds:
            # the larger of each pattern's two bounds, cheapest first: the first QP solved is
            # usually j's optimum and the rest stop at the first bound that reaches it
            one_row = _RowBounds(p, q, j)
            group = sorted(
                ((max(lb, one_row.bound(_logic_rows(p, q, j, idx))), idx) for lb, idx in group), key=lambda t: t[0]
            )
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
    return best


def solve_every_pattern(p: MldProblem) -> MldSolution:
    """The plain reference search: every pattern's QP solved, no relaxation, bound or radius;
    the least cost wins (ties: the first pattern in (j, index) order). Slow; for tests."""
    N = p.N
    q = _Quantities(p)
    best: MldSolution | None = None
    n_qps = 0
    for j, idx in patterns(p):
        rows = _pattern_rows(p, q, j, idx)
        if not rows.feasible:
            continue
        res = _solve_qp(p, rows, j)
        n_qps += 1
        if res is not None and (best is None or res[1] < best.cost):
            best = MldSolution(res[0], res[1], j if j < N else None, idx, 0)
    if best is None:
        raise RuntimeError("hybrid MPC: no feasible switch pattern (the MIQP is infeasible)")
    best.n_qps = n_qps
    return best
