"""Decision time per call at swing start (N = 56) against the thesis's Table V (SPEC-MED B6),
all controllers in one run:

    python -m baselines.med.bench_med [--repeats 20]

Hybrid MPC: linearisation + predictions + exact MIQP (enumeration + DAQP), per variant; the
thesis-logic MIQP also through SCIP (optional). Parabolic: one cold-start Algorithm 2 search.
Ratios are to the thesis's 0.2 s (MLD-MPC with Gurobi, i7-9750H).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from baselines.med.mld_enum import solve_enumeration
from baselines.med.mld_mpc import build_problem
from baselines.med.parabolic import landing_distance, parabolic_search
from exo_env.med.params import cgb_array, load_cgb

TOE_OFF = np.array([-0.1479, 0.3980, 1.1123, -1.0205])
THESIS_MLD_S = 0.2


def _median_ms(fn, repeats: int) -> tuple[float, object]:
    out = fn()  # warm-up (numba compilation, imports)
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(ts)), out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args(argv)
    P = cgb_array(load_cgb("kreuk2021_table2"))
    print(f"{'controller':28s} {'median ms':>10s} {'vs 0.2 s':>9s}  detail")
    for name, lam, logic in (
        ("mld-l0", 0.0, "crossing"),
        ("mld-l05", 0.5, "crossing"),
        ("mld-thesis-l0", 0.0, "thesis"),
        ("mld-thesis-l05", 0.5, "thesis"),
    ):

        def call(lam=lam, logic=logic):
            prob, _ = build_problem(TOE_OFF, P, 0.01, 56, 0.7, lam, logic, False)
            return solve_enumeration(prob)

        ms, sol = _median_ms(call, args.repeats)
        print(
            f"{name + ' (enumeration)':28s} {ms:10.2f} {ms / 1e3 / THESIS_MLD_S:9.3f}  "
            f"{sol.n_qps} QPs, switch {sol.switch}, u(0) {sol.u[0]:.3f} N·m"
        )
    try:
        from baselines.med.mld_scip import solve_scip

        for name, lam in (("mld-thesis-l0", 0.0), ("mld-thesis-l05", 0.5)):

            def call_scip(lam=lam):
                prob, model = build_problem(TOE_OFF, P, 0.01, 56, 0.7, lam, "thesis", False)
                return solve_scip(prob, *model, time_limit_s=60.0)

            ms, sol = _median_ms(call_scip, max(1, args.repeats // 10))
            print(f"{name + ' (SCIP)':28s} {ms:10.2f} {ms / 1e3 / THESIS_MLD_S:9.3f}  switch {sol.switch}")
    except ImportError:
        print("SCIP backend skipped (pyscipopt not installed)")
    ms, res = _median_ms(
        lambda: parabolic_search(lambda u: (landing_distance(TOE_OFF, P, u, False) - 0.7) ** 2, 0.0, 5.0), args.repeats
    )
    print(f"{'parabolic (cold start)':28s} {ms:10.2f} {ms / 1e3 / THESIS_MLD_S:9.3f}  {res[2]} evaluations")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
