"""``mpc-long``'s horizon and weights chosen again, on the validation walkers (docs/PROTOCOL.md).

The shipped defaults were tuned on the shipped gait's seeds 0-19 (docs/RESULTS.md, "Long-horizon
MPC"). This study runs a grid around them on the gait library's **validation** walkers (nominal,
seeds 100-102: neither the evaluation seeds nor the seeds of the first tuning) and applies one
rule fixed before the run: the lowest mean e_φ2,rms among the settings whose mean supply energy
and force switches are no more than 5 % above the defaults' on the same runs (a setting that
buys angle with energy or switches is a different point of the trade-off, not a better one).

    python -m tools.studies.mpc_long_validation --out results/mpc-long-validation [--jobs 2] [--quick]

Writes ``grid.csv`` (one row per setting: the means over walkers × seeds), ``grid.json`` (the
rule, the choice, the command) and ``grid.png`` (e_φ2,rms against E_in and n_F,sw, the default
and the choice marked). Progress is printed per run.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from pathlib import Path

import numpy as np

from exo_env.gait.library import gaits_in_split
from exo_env.outdir import atomic_output_dir
from exo_harness.harness import make_specs, print_progress, run_many
from exo_harness.trace import write_csv_atomic, write_text_atomic

DEFAULTS = {"horizon": 10, "w_angle": 1.5, "w_rate": 3.0, "w_switch": 9.5, "w_fill": 5.0}
GRID = {
    "horizon": (8, 10, 12),
    "w_angle": (1.0, 1.5, 2.0),
    "w_switch": (7.0, 9.5, 12.0),
    "w_fill": (3.0, 5.0, 7.0),
}
QUICK_GRID = {"horizon": (8, 10), "w_angle": (1.5,), "w_switch": (9.5, 12.0), "w_fill": (5.0,)}
SEEDS = (100, 101, 102)
SLACK = 0.05  # the energy and switch allowance over the defaults' (fraction)
KEYS = ("e_pos_rms_deg", "e_vel_rms_rad_s", "e_mgrf_rms_nm", "energy_in_j", "n_force_switches", "max_abs_pos_err_deg")


def settings(grid: dict[str, tuple]) -> list[dict[str, float]]:
    """Every grid point, the defaults included (first)."""
    points = [dict(zip(grid, values)) for values in itertools.product(*grid.values())]
    full = [{**DEFAULTS, **p} for p in points]
    default = dict(DEFAULTS)
    return [default] + [p for p in full if p != default]


def label(p: dict[str, float]) -> str:
    return "nh{horizon}_w1{w_angle:g}_w3{w_switch:g}_wf{w_fill:g}".format(**p)


def choose(rows: list[dict]) -> dict:
    """The rule: the lowest e_φ2,rms among the settings within the energy and switch allowance."""
    d = rows[0]
    ok = [
        r
        for r in rows
        if r["energy_in_j"] <= d["energy_in_j"] + SLACK * abs(d["energy_in_j"])
        and r["n_force_switches"] <= (1 + SLACK) * d["n_force_switches"]
    ]
    return min(ok, key=lambda r: r["e_pos_rms_deg"])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int, default=None)
    ap.add_argument("--quick", action="store_true", help="four settings, one seed: a check of the study itself")
    ap.add_argument("--overwrite", action="store_true")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    points = settings(QUICK_GRID if args.quick else GRID)
    seeds = SEEDS[:1] if args.quick else SEEDS
    walkers = gaits_in_split("validation")
    names = [f"mpc-long@{label(p)}" for p in points]
    params = {n: dict(p) for n, p in zip(names, points)}
    specs = []
    for g in walkers:
        specs += make_specs(names, ["nominal"], seeds, gait=g, keep_trace=False, controller_params=params)
    print(
        f"{len(points)} settings × {len(walkers)} validation walkers × {len(seeds)} seeds = {len(specs)} runs",
        flush=True,
    )
    with atomic_output_dir(args.out, args.overwrite) as staging:
        records = [o.record for o in run_many(specs, jobs=args.jobs, progress=print_progress)]
        rows = []
        for n, p in zip(names, points):
            mine = [r["metrics"] for r in records if r["controller"] == n]
            rows.append({**p, "label": label(p), **{k: float(np.mean([m[k] for m in mine])) for k in KEYS}})
        chosen = choose(rows)
        cols = [*DEFAULTS, "label", *KEYS]
        write_csv_atomic(staging / "grid.csv", cols, [[r[c] for c in cols] for r in rows])
        doc = {
            "walkers": walkers,
            "seeds": list(seeds),
            "scenario": "nominal",
            "rule": f"lowest e_pos_rms_deg, energy_in_j and n_force_switches at most {SLACK:.0%} above the defaults'",
            "defaults": rows[0],
            "chosen": chosen,
            "rows": rows,
            "command": " ".join(["python", "-m", "tools.studies.mpc_long_validation", *(argv or sys.argv[1:])]),
            "wall_time_s": time.perf_counter() - t0,
        }
        write_text_atomic(staging / "grid.json", json.dumps(doc, indent=1) + "\n")
        plot(rows, chosen, staging / "grid.png")
    print(
        f"defaults {rows[0]['label']}: {rows[0]['e_pos_rms_deg']:.3f} deg, {rows[0]['energy_in_j']:.1f} J, "
        f"{rows[0]['n_force_switches']:.1f} switches"
    )
    print(
        f"chosen   {chosen['label']}: {chosen['e_pos_rms_deg']:.3f} deg, {chosen['energy_in_j']:.1f} J, "
        f"{chosen['n_force_switches']:.1f} switches  ({time.perf_counter() - t0:.0f} s) -> {args.out}"
    )
    return 0


def plot(rows: list[dict], chosen: dict, path: Path) -> Path:
    from exo_harness.figures import finish_figure, pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, xl in ((axes[0], "energy_in_j", "E_in [J]"), (axes[1], "n_force_switches", "n_F,sw")):
        ax.plot([r[key] for r in rows], [r["e_pos_rms_deg"] for r in rows], "o", color="0.6", ms=4, label="grid")
        ax.plot(rows[0][key], rows[0]["e_pos_rms_deg"], "s", color="C0", ms=8, label="defaults")
        ax.plot(chosen[key], chosen["e_pos_rms_deg"], "*", color="C3", ms=12, label="chosen by the rule")
        ax.set_xlabel(xl)
        ax.set_ylabel("e_φ2,rms [deg]")
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=8)
    return finish_figure(fig, path, "mpc-long settings on the validation walkers (nominal, seeds 100-102)")


if __name__ == "__main__":
    sys.exit(main())
