"""Decision time per call at swing start (N = 56) against the thesis's Table V (check B6 of docs/RESULTS-MED.md),
all controllers in one run:

    python -m tools.bench.med_mpc [--repeats 20]     (or: python -m tools.bench mpc --env med-swing)

Hybrid MPC: linearisation + predictions + exact MIQP (enumeration + DAQP), per variant; the
thesis-logic MIQP also through SCIP (optional). Parabolic: one cold-start Algorithm 2 search.
Nonlinear MPC: one decision from u = 0 (no previous solution at swing start), and the decision
times over a nominal closed-loop swing (warm-started). Ratios are to the thesis's Table V
budgets (0.2 s MLD-MPC with Gurobi, 0.06 s NMPC with fmincon, i7-9750H) and, against the
machine's load, to a reference timed beside each call in the same run: one zero-torque swing of
the nominal CGB to heel strike (RK4 at 1 ms, compiled).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from baselines.med.mld_enum import solve_enumeration
from baselines.med.mld_mpc import build_problem
from baselines.med.nmpc import nmpc, nmpc_event, nmpc_thesis
from baselines.med.parabolic import landing_distance, parabolic_search
from exo_env.med import cgb as K
from exo_env.med.params import cgb_array, load_cgb

TOE_OFF = np.array([-0.1479, 0.3980, 1.1123, -1.0205])
THESIS_MLD_S = 0.2
THESIS_NMPC_S = 0.06


def _reference(P: np.ndarray):
    """The same-run reference workload: one zero-torque swing to heel strike (compiled RK4, 1 ms)."""
    return lambda: K.swing(TOE_OFF, P, 0.0, t_max=1.0, h=1e-3)


def _median_ms(fn, repeats: int, ref=None) -> tuple[float, object, float]:
    """(median ms of fn, its last result, median of fn's time / the reference's, timed alternately)."""
    out = fn()  # warm-up (numba compilation, imports)
    if ref is not None:
        ref()
    ts, rs = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
        if ref is not None:
            t0 = time.perf_counter()
            ref()
            rs.append(time.perf_counter() - t0)
    ratio = float(np.median(ts) / np.median(rs)) if rs else float("nan")
    return 1e3 * float(np.median(ts)), out, ratio


def _closed_loop_ms(factory) -> tuple[list[float], float]:
    """Decision times (ms) of one nominal closed-loop swing (shipped toe-off, z_ref = 0.7 m) and z_hs."""
    from exo_env.med.env import MedSwingEnv

    env = MedSwingEnv()
    obs, _ = env.reset(seed=0)
    c = factory()
    c.reset(0, env.describe())
    ts = []
    while True:
        t0 = time.perf_counter()
        a = c.act(obs)
        ts.append(1e3 * (time.perf_counter() - t0))
        obs, _r, term, trunc, info = env.step(a)
        if term or trunc:
            return ts, float(info["z_hs"])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args(argv)
    P = cgb_array(load_cgb("kreuk2021_table2"))
    ref = _reference(P)
    ref_ms, _, _ = _median_ms(ref, max(args.repeats, 20))
    print(f"reference (zero-torque CGB swing to heel strike, RK4 1 ms): {1e3 * ref_ms:.1f} µs median")
    print(f"{'controller':28s} {'median ms':>10s} {'/ ref':>8s} {'/ thesis':>9s}  detail")
    for name, lam, logic in (
        ("mld-l0", 0.0, "crossing"),
        ("mld-l05", 0.5, "crossing"),
        ("mld-thesis-l0", 0.0, "thesis"),
        ("mld-thesis-l05", 0.5, "thesis"),
    ):

        def call(lam=lam, logic=logic):
            prob, _ = build_problem(TOE_OFF, P, 0.01, 56, 0.7, lam, logic, False)
            return solve_enumeration(prob)

        ms, sol, r = _median_ms(call, args.repeats, ref)
        print(
            f"{name + ' (enumeration)':28s} {ms:10.2f} {r:8.0f} {ms / 1e3 / THESIS_MLD_S:9.3f}  "
            f"{sol.n_qps} QPs, switch {sol.switch}, u(0) {sol.u[0]:.3f} N·m"
        )
    try:
        from baselines.med.mld_scip import solve_scip

        for name, lam in (("mld-thesis-l0", 0.0), ("mld-thesis-l05", 0.5)):

            def call_scip(lam=lam):
                prob, model = build_problem(TOE_OFF, P, 0.01, 56, 0.7, lam, "thesis", False)
                return solve_scip(prob, *model, time_limit_s=60.0)

            ms, sol, r = _median_ms(call_scip, max(1, args.repeats // 10), ref)
            print(f"{name + ' (SCIP)':28s} {ms:10.2f} {r:8.0f} {ms / 1e3 / THESIS_MLD_S:9.3f}  switch {sol.switch}")
    except ImportError:
        print("SCIP backend skipped (pyscipopt not installed)")
    ms, res, r = _median_ms(
        lambda: parabolic_search(lambda u: (landing_distance(TOE_OFF, P, u, False) - 0.7) ** 2, 0.0, 5.0),
        args.repeats,
        ref,
    )
    print(f"{'parabolic (cold start)':28s} {ms:10.2f} {r:8.0f} {ms / 1e3 / THESIS_MLD_S:9.3f}  {res[2]} evaluations")
    for factory in (nmpc_thesis, nmpc, nmpc_event):
        c = factory()

        def call_nmpc(c=c):
            return c.problem(TOE_OFF, 56, 0.7).solve(np.zeros(56), (0.0, 5.0), c.ftol, c.maxiter)

        c.reset(0, _description())
        c.s_negative = False
        ms, sol, r = _median_ms(call_nmpc, args.repeats, ref)
        print(
            f"{c.name + ' (from u = 0)':28s} {ms:10.2f} {r:8.0f} {ms / 1e3 / THESIS_NMPC_S:9.3f}  "
            f"{sol.iterations} SLSQP iterations, {sol.evaluations} evaluations, frozen at {sol.frozen_at}, "
            f"u(0) {sol.u[0]:.3f} N·m, predicted z {sol.z_pred:.4f} m"
        )
    print("nonlinear MPC over a nominal closed-loop swing (warm-started after the first call):")
    for factory in (nmpc, nmpc_event):
        ts, z_hs = _closed_loop_ms(factory)
        active = [t for t in ts if t > 0.05]  # the calls that solve (u = 0 without solving at the end)
        print(
            f"  {factory().name:12s} {len(active)} solves: median {np.median(active):.2f} ms, "
            f"max {np.max(active):.2f} ms (first {ts[0]:.2f} ms); z_hs {z_hs:.5f} m"
        )
    return 0


def _description():
    from exo_env.med.env import MedSwingEnv

    return MedSwingEnv().describe()


if __name__ == "__main__":
    raise SystemExit(main())
