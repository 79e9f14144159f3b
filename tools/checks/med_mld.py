"""Cross-check of the hybrid MPC's enumeration against two MIQP solvers, SCIP and HiGHS, on
random states and horizons (check C1 of docs/RESULTS-MED.md), as a command:

    python -m tools.checks.med_mld --cases 100 --seed 0 --horizons 20,40,56 --crossing-horizons 20,40,56 --jobs 2

Each case: a state along a constant-torque swing of the nominal CGB from the shipped toe-off at a
random time, perturbed (σ 0.01 rad, 0.05 rad/s); random z_ref in [0.55, 0.9] m, λ ∈ {0, 0.5},
logic ∈ {thesis, crossing}, N from ``--horizons`` / ``--crossing-horizons``. Each solver
(``--solvers``; SCIP needs the ``med`` extra, HiGHS the ``highs`` extra) solves the lifted MLD of
Eqs. 39-49, its own formulation, with a time limit per case. One line per case, then a summary.

A solver that raises, or stops at its time limit, is a failure *of that solver* on that case:
reported with the case and counted, and the command goes on. Every objective difference above
1e-6 (relative) is then explained or counted as unexplained:

* the solver is worse and the enumeration's inputs, fixed in the solver's own model, are feasible
  there with the enumeration's cost: the solver missed the optimum (suboptimal, explained);
* the solver is worse and stopped at its time limit with that incumbent: unproven (explained);
* the enumeration is worse and the solver's prediction puts s = θ1 + θ2 (or, thesis logic, θ1 − c)
  strictly inside the big-M margin (−ε, 0) of Eq. 47 at a step before its switch: a point the
  MLD's rows exclude, accepted within the solver's feasibility tolerance (the enumeration keeps
  the margin exactly; :func:`baselines.med.mld_model.simulate_mld` reads s < 0 as "no heel
  strike", so the point's simulated cost is lower): the margin, explained;
* the enumeration is worse on the thesis logic and θ1 crosses the late-swing threshold c more than
  once along the solver's prediction: outside the decomposition's assumption (module docstring of
  :mod:`baselines.med.mld_enum`; explained, and reported as such);
* anything else: unexplained. Exit status 1 if any difference is unexplained.
"""

from __future__ import annotations

import argparse
import functools
import multiprocessing
import sys
import time
from collections import Counter
from collections.abc import Callable

import numpy as np

from baselines.med.mld_enum import MldSolution, solve_enumeration
from baselines.med.mld_model import MldProblem
from baselines.med.mld_mpc import build_problem
from exo_env.med import cgb as K
from exo_env.med.params import cgb_array, load_cgb

TOE_OFF = np.array([-0.1479, 0.3980, 1.1123, -1.0205])
REL_TOL = 1e-6  # objective, relative
U0_TOL = 1e-4  # N·m, u(0) where the objectives agree and the optimum is unique enough to compare


def random_case(rng: np.random.Generator, P: np.ndarray, horizons: list[int], crossing_horizons: list[int]):
    u, t = rng.uniform(0.0, 3.0), rng.uniform(0.0, 0.3)
    x = TOE_OFF.copy()
    A = K.new_inputs()
    A[K.A_COMMAND] = u
    K.advance(x, P, A, max(t, 1e-3), 1e-3, np.zeros(K.O_SIZE))
    x = x + rng.normal(0.0, [0.01, 0.01, 0.05, 0.05])
    s_neg = bool(A[K.A_SNEG] > 0.5 or x[0] + x[1] < 0.0)
    logic = str(rng.choice(["thesis", "crossing"]))
    N = int(rng.choice(horizons if logic == "thesis" else crossing_horizons))
    return x, s_neg, N, float(rng.choice([0.0, 0.5])), logic, float(rng.uniform(0.55, 0.9))


def c_crossings(p: MldProblem, s: MldSolution) -> int:
    """How often θ1 = F[k, 0] + G[k, 0] u rises through c along a solution's prediction, up to its
    output step (the switch step + 1, or N: the state is frozen after the switch)."""
    o = p.N if s.switch is None else s.switch + 1
    above = (p.F[: o + 1, 0] + p.G[: o + 1, 0, :] @ s.u) >= p.c
    return int(np.count_nonzero(above[1:] & ~above[:-1]) + above[0])


def in_margin(p: MldProblem, s: MldSolution) -> bool:
    """Whether the solution's prediction has s = θ1 + θ2, or (thesis logic) θ1 − c, strictly
    inside (−ε, 0) at a step up to its switch: excluded by the MLD's big-M rows (Eq. 47)."""
    o = p.N - 1 if s.switch is None else s.switch
    x = p.F[: o + 1] + p.G[: o + 1] @ s.u
    inside = lambda v: bool(np.any((v > -p.eps) & (v < 0.0)))  # noqa: E731
    return inside(x[:, 0] + x[:, 1]) or (p.logic == "thesis" and inside(x[:, 0] - p.c))


def _solvers(names: list[str]) -> dict[str, Callable[..., MldSolution]]:
    out: dict[str, Callable[..., MldSolution]] = {}
    for name in names:
        if name == "scip":
            from baselines.med.mld_scip import solve_scip

            out[name] = solve_scip
        elif name == "highs":
            from baselines.med.mld_highs import solve_highs

            out[name] = solve_highs
        else:
            raise SystemExit(f"--solvers: unknown solver {name!r} (known: scip, highs)")
    return out


def _probe(prob, model, e: MldSolution, solver: Callable[..., MldSolution], time_limit: float) -> str:
    """After a failure: are the enumeration's inputs, fixed, feasible in the solver's own model?
    (Then an "infeasible" is the solver's error, not the model's.)"""
    try:
        f = solver(prob, *model, time_limit_s=time_limit, fix_u=e.u)
    except Exception as exc:
        return f" [the enumeration's inputs fixed in its model fail too: {type(exc).__name__}: {exc}]"
    return f" [the enumeration's inputs fixed in its model are feasible, J {f.cost:.9g}: a failure of the solver]"


def compare(prob, model, e: MldSolution, solver: Callable[..., MldSolution], time_limit: float) -> tuple[str, str]:
    """One solver on one case: (outcome, text). Outcome: agree, failed, unproven, suboptimal,
    margin, assumption, unexplained."""
    t0 = time.perf_counter()
    try:
        s = solver(prob, *model, time_limit_s=time_limit)
    except Exception as exc:  # a solver's failure is reported with the case, and the check goes on
        return "failed", f"FAILED ({type(exc).__name__}: {exc}){_probe(prob, model, e, solver, time_limit)}"
    ms = 1e3 * (time.perf_counter() - t0)
    rel = abs(e.cost - s.cost) / max(abs(s.cost), 1e-12)
    text = f"J {s.cost:.9g} rel {rel:.1e} switch {s.switch} {ms:.0f} ms"
    if rel <= REL_TOL:
        du = abs(e.u[0] - s.u[0])
        if du > U0_TOL:  # the same cost with another u(0): a flat optimum, not an error of either
            text += f" Δu0 {du:.1e} N·m (equal cost)"
        return "agree", text + ("" if s.proven else " (time limit, same cost)")
    if s.cost > e.cost:
        if not s.proven:
            return "unproven", text + " (time limit, worse incumbent)"
        try:
            f = solver(prob, *model, time_limit_s=time_limit, fix_u=e.u)
        except Exception as exc:
            return "unexplained", text + f" [enumeration's inputs fixed in its model: {type(exc).__name__}: {exc}]"
        if abs(f.cost - e.cost) <= REL_TOL * abs(e.cost):
            return (
                "suboptimal",
                text + f" [enumeration's inputs feasible in its model, J {f.cost:.9g}: solver suboptimal]",
            )
        return "unexplained", text + f" [enumeration's inputs in its model: J {f.cost:.9g}]"
    if in_margin(prob, s):
        return "margin", text + " [the solver's prediction lies inside the big-M margin (−ε, 0): within its tolerance]"
    n_c = c_crossings(prob, s)
    if prob.logic == "thesis" and n_c > 1:
        return (
            "assumption",
            text + f" [θ1 crosses c {n_c}× on the solver's prediction: outside the enumeration's assumption]",
        )
    return "unexplained", text + " [enumeration worse]"


def _run_case(case, P: np.ndarray, solvers: dict[str, Callable[..., MldSolution]], time_limit: float):
    i, x, s_neg, N, lam, logic, z_ref = case
    prob, model = build_problem(x, P, 0.01, N, z_ref, lam, logic, s_neg)
    t0 = time.perf_counter()
    e = solve_enumeration(prob)
    head = (
        f"{i:3d} {logic:8s} λ={lam:.1f} N={N:2d} s_neg={s_neg!s:5s} z_ref={z_ref:.3f} "
        f"enum J {e.cost:.9g} switch {e.switch} ({e.n_qps} QPs, {1e3 * (time.perf_counter() - t0):.1f} ms)"
    )
    outcomes = {name: compare(prob, model, e, solver, time_limit) for name, solver in solvers.items()}
    return head, outcomes


def _report(results, counts: dict[str, Counter]) -> None:
    """Print each case's line as it arrives (in case order) and count the outcomes."""
    for head, outcomes in results:
        for name, (outcome, _) in outcomes.items():
            counts[name][outcome] += 1
        print(head + " | " + " | ".join(f"{n}: {o} {t}" for n, (o, t) in outcomes.items()), flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=50)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--horizons", default="20,40,56", help="horizons of the thesis-logic cases")
    ap.add_argument("--crossing-horizons", default="10,16,20", help="horizons of the crossing-logic cases")
    ap.add_argument("--solvers", default="scip,highs", help="comma-separated: scip (extra med), highs (extra highs)")
    ap.add_argument("--time-limit", type=float, default=10.0, help="time limit per solver and case, s")
    ap.add_argument("--jobs", type=int, default=1, help="cases solved in parallel (processes)")
    args = ap.parse_args(argv)
    horizons = [int(v) for v in args.horizons.split(",")]
    crossing = [int(v) for v in args.crossing_horizons.split(",")]
    solvers = _solvers([v.strip() for v in args.solvers.split(",") if v.strip()])
    P = cgb_array(load_cgb("kreuk2021_table2"))
    rng = np.random.default_rng(args.seed)
    cases = [(i, *random_case(rng, P, horizons, crossing)) for i in range(args.cases)]
    counts = {name: Counter() for name in solvers}
    work = functools.partial(_run_case, P=P, solvers=solvers, time_limit=args.time_limit)
    if args.jobs > 1:
        with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
            _report(pool.imap(work, cases), counts)
    else:
        _report(map(work, cases), counts)
    unexplained = 0
    for name, c in counts.items():
        unexplained += c["unexplained"]
        print(
            f"{name}: {c['agree']} of {args.cases} agree; solver failed {c['failed']}, time limit {c['unproven']}, "
            f"solver suboptimal (the enumeration's inputs feasible in its model) {c['suboptimal']}, inside the "
            f"big-M margin {c['margin']}, outside the "
            f"enumeration's assumption {c['assumption']}, unexplained {c['unexplained']}"
        )
    return int(unexplained > 0)


if __name__ == "__main__":
    sys.exit(main())
