"""Are the comparison's outputs unchanged? A check for refactorings that must not change a number.

Record the outputs of the commit before the change, then check the commit after against them:

    python -m tools.identical_outputs record --out results/identical-before
    # ... the refactoring ...
    python -m tools.identical_outputs check --reference results/identical-before/reference.json

Both run the same two commands through the command line, as a user would: ``exo compare`` with
every default knee-exo controller × every knee-exo scenario × ``--seeds`` seeds (default 5), and
the MedSwing demo (``exo compare --env med-swing --quick``). Each ``summary.json`` is reduced to
what must not change: every field except the timing fields (the decision times
``metrics.decision_*`` and ``wall_time_s``), the runs in a fixed order; ``summary.md`` and
``summary.csv`` to their lines without the decision-time rows and with the command line's wall
time and output directory masked (a reference recorded before the tables were part of it is
checked on its runs alone). ``check`` exits 1 and
names the first runs and fields that differ; 0 when every run is the same, field for field
(floats compared exactly: a refactoring that reorders a sum shows here).

The reference is machine-specific only in principle (the kernels are compiled without fastmath,
so the same commit gives the same numbers on the same numba and CPU family); record and check on
one machine.
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

# fields of a run that measure the machine, not the controller
TIMING_FIELDS = ("wall_time_s",)
TIMING_METRIC_PREFIX = "decision_"

SCENARIOS = ("nominal", "no-torque-sensor", "large-noise", "no-noise", "no-grf", "model-mismatch", "realistic-sensors")


def reduced(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """``runs`` (a ``summary.json``) without its timing fields, in the order of (controller,
    scenario, gait, seed, label)."""
    out = []
    for run in runs:
        r = {k: v for k, v in run.items() if k not in TIMING_FIELDS}
        if isinstance(r.get("metrics"), dict):
            r["metrics"] = {k: v for k, v in r["metrics"].items() if not k.startswith(TIMING_METRIC_PREFIX)}
        out.append(r)

    def key(r: dict[str, Any]) -> tuple[str, ...]:
        label = str((r.get("config") or {}).get("label", ""))
        return (str(r.get("controller")), str(r.get("scenario")), str(r.get("gait")), f"{r.get('seed', 0):09}", label)

    return sorted(out, key=key)


def tables(out: Path) -> dict[str, list[str]]:
    """``summary.md`` and ``summary.csv`` of a comparison in ``out`` as lines, without what
    measures the machine: the decision-time rows (``t_decision …`` in the Markdown, the
    ``decision_*`` metrics in the CSV) and the command line (its wall time and output path)."""
    md = [
        "Command: (masked)" if line.startswith("Command: ") else line
        for line in (out / "summary.md").read_text().splitlines()
        if not line.startswith("| t_decision")
    ]
    with open(out / "summary.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    metric = rows[0].index("metric") if rows else -1
    kept = [rows[0]] + [r for r in rows[1:] if not r[metric].startswith(TIMING_METRIC_PREFIX)] if rows else []
    return {"summary.md": md, "summary.csv": [",".join(r) for r in kept]}


def differences(reference: dict[str, Any], current: dict[str, Any], most: int = 10) -> list[str]:
    """Up to ``most`` lines naming what differs between two recorded documents."""
    lines: list[str] = []

    def walk(a: Any, b: Any, where: str) -> None:
        if len(lines) >= most:
            return
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) | set(b)):
                if k not in a or k not in b:
                    lines.append(f"{where}.{k}: only in the {'current' if k not in a else 'reference'} outputs")
                else:
                    walk(a[k], b[k], f"{where}.{k}")
        elif isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                lines.append(f"{where}: {len(a)} entries in the reference, {len(b)} now")
            if a and b and all(isinstance(r, dict) and "controller" in r for r in (*a, *b)):
                # runs: matched by their name, so that one added or missing run names itself only
                ra = {_run_name(r, i): r for i, r in enumerate(a)}
                rb = {_run_name(r, i): r for i, r in enumerate(b)}
                for name in sorted(set(ra) | set(rb)):
                    if name not in ra or name not in rb:
                        side = "current" if name not in ra else "reference"
                        lines.append(f"{where}[{name}]: only in the {side} outputs")
                    else:
                        walk(ra[name], rb[name], f"{where}[{name}]")
                    if len(lines) >= most:
                        return
                return
            for i, (x, y) in enumerate(zip(a, b)):
                walk(x, y, f"{where}[{i}]")
        elif a != b or type(a) is not type(b):
            lines.append(f"{where}: {a!r} in the reference, {b!r} now")

    walk(reference, current, "")
    return lines


def _run_name(run: dict[str, Any], index: int) -> str:
    label = (run.get("config") or {}).get("label", "")
    name = f"{run['controller']}/{run.get('scenario')}/{run.get('gait')}/seed {run.get('seed')}"
    return f"{name}/{label}" if label else name


def run_commands(seeds: int, jobs: int | None, work: Path) -> dict[str, Any]:
    """Run both comparisons into ``work`` and return their reduced summaries."""
    commands = {
        "knee-exo": ["compare", "--scenarios", *SCENARIOS, "--seeds", str(seeds)],
        "med-swing": ["compare", "--env", "med-swing", "--quick"],
    }
    doc: dict[str, Any] = {"seeds": seeds, "commands": {}}
    for name, args in commands.items():
        out = work / name
        argv = [sys.executable, "-m", "exo_harness.cli", *args, "--no-figures", "--overwrite", "--out", str(out)]
        if jobs is not None:
            argv += ["--jobs", str(jobs)]
        print(f"running exo {' '.join(args)}", flush=True)
        subprocess.run(argv, check=True)
        doc["commands"][name] = "exo " + " ".join(args)
        doc[name] = reduced(json.loads((out / "summary.json").read_text()))
        doc[f"{name}:tables"] = tables(out)
    return doc


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.identical_outputs", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="what", required=True)
    rec = sub.add_parser("record", help="run both comparisons and write DIR/reference.json")
    rec.add_argument("--out", required=True, help="directory for reference.json and the runs")
    chk = sub.add_parser("check", help="run both comparisons and compare them with a recorded reference")
    chk.add_argument("--reference", required=True, help="reference.json written by record")
    for s in (rec, chk):
        s.add_argument("--seeds", type=int, default=None, help="knee-exo seeds 0 … N-1 (default 5; check: as recorded)")
        s.add_argument("--jobs", type=int, default=None, help="worker processes (default: the CPU count)")
    args = p.parse_args(argv)

    if args.what == "record":
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        doc = run_commands(args.seeds or 5, args.jobs, out)
        path = out / "reference.json"
        path.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")
        n = len(doc["knee-exo"]) + len(doc["med-swing"])
        print(f"wrote {path}: {n} runs")
        return 0

    try:
        reference = json.loads(Path(args.reference).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise SystemExit(f"{args.reference}: not a reference written by record ({exc})") from None
    seeds = args.seeds or int(reference.get("seeds", 5))
    with tempfile.TemporaryDirectory(prefix="identical-") as tmp:
        current = run_commands(seeds, args.jobs, Path(tmp))
    older = [k for k in current if k.endswith(":tables") and k not in reference]  # recorded before the tables
    for k in older:
        current.pop(k)
    diff = differences(reference, current)
    if diff:
        print("the outputs differ:\n  " + "\n  ".join(diff))
        return 1
    n = len(current["knee-exo"]) + len(current["med-swing"])
    what = "every field but the timing fields" + ("" if older else "; summary.md and summary.csv but their timings")
    print(f"identical: {n} runs, {what}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
