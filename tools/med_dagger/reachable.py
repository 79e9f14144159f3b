"""Success on the reachable targets, from ``exo compare --env med-swing`` outputs: the table of
docs/RESULTS-MED.md, "A learned controller that lands".

    python -m tools.med_dagger.reachable DIR [DIR ...]

Each DIR is one comparison (``--scenarios reference-sweep-perturbed mismatch-random``, one gait).
A ``reference-sweep-perturbed`` run counts when its target lies within what its start reaches:
between the landings of the same plant from the same perturbed start (the run's seed) under
u ≡ 0 (or no bound where that swing falls) and u ≡ 5 N·m (:func:`tools.med_dagger.train.reachable`,
two open-loop swings per run). Per gait and controller: the reachable runs, the success within
1 cm among them, the falls over every run of the sweep, and ``mismatch-random``'s successes.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path
from typing import Any

from exo_env.med.env import MedSwingEnv
from tools.med_dagger.train import reachable

SWEEP, MISMATCH = "reference-sweep-perturbed", "mismatch-random"


def reachable_table(out_dir: Path) -> list[dict[str, Any]]:
    """One row per controller of the comparison in ``out_dir``."""
    records = json.loads((out_dir / "summary.json").read_text())
    gait = records[0]["gait"]
    cache: dict[tuple, bool] = {}
    rows: dict[str, dict[str, Any]] = defaultdict(lambda: {"reachable": 0, "success": 0, "falls": 0, "runs": 0})
    mismatch: dict[str, list[int]] = defaultdict(list)
    for r in records:
        c = r["controller"]
        if r["scenario"] == MISMATCH:
            mismatch[c].append(int(r["metrics"]["success"]))
            continue
        if r["scenario"] != SWEEP:
            continue
        env_kw = {k: v for k, v in r["config"]["env"].items() if k in ("gait", "cgb", "model_cgb", "randomize")}
        z_ref, seed = float(r["config"]["env"]["z_ref"]), int(r["seed"])
        key = (json.dumps(env_kw, sort_keys=True), seed, z_ref)
        if key not in cache:
            cache[key] = reachable(MedSwingEnv(**env_kw), seed, z_ref)
        row = rows[c]
        row["runs"] += 1
        row["falls"] += r["terminated_by"] != ""
        if cache[key]:
            row["reachable"] += 1
            row["success"] += int(r["metrics"]["success"])
    return [
        {
            "gait": gait,
            "controller": c,
            **row,
            "success_rate": row["success"] / max(row["reachable"], 1),
            "mismatch_success": sum(mismatch[c]),
            "mismatch_runs": len(mismatch[c]),
        }
        for c, row in rows.items()
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.med_dagger.reachable", description=__doc__.split("\n\n")[0])
    ap.add_argument("dirs", nargs="+", type=Path, help="exo compare --env med-swing output directories")
    args = ap.parse_args(argv)
    print("| gait | controller | reachable runs | success (reachable) | falls (all sweep runs) | mismatch-random |")
    print("|---|---|---:|---:|---:|---:|")
    for d in args.dirs:
        for r in reachable_table(d):
            print(
                f"| `{r['gait']}` | `{r['controller']}` | {r['reachable']} | {100 * r['success_rate']:.0f} % | "
                f"{r['falls']} of {r['runs']} | {r['mismatch_success']} of {r['mismatch_runs']} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
