"""What the project costs an interpreter of its environment that never uses it: nothing, if no
module of the project is imported at start-up.

    python -m tools.bench.startup [--runs 30] [--python PATH]

Runs ``PYTHON -X importtime -c pass`` ``--runs`` times and reports the interpreter's start-up
(wall clock of the process, median) and every module of the project (``exo_env``,
``exo_env_autoregister``, ``exo_harness``, ``baselines``, ``agents``) that ``-X importtime``
shows imported, with its cumulative import time. ``--python`` (default: this interpreter)
should be one of an environment the project is installed in. (An installed copy once imported
``exo_env_autoregister`` at every start through a ``.pth`` file: 2.8 ms of 19 ms; since the
environments are registered by ``import exo_env``, the report lists no module.)
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

PROJECT = ("exo_env", "exo_env_autoregister", "exo_harness", "baselines", "agents")


def one_run(python: str) -> tuple[float, dict[str, float]]:
    """(start-up wall time [µs], {module of the project: cumulative import time [µs]})."""
    t0 = time.perf_counter()
    done = subprocess.run([python, "-X", "importtime", "-c", "pass"], capture_output=True, text=True, check=True)
    wall_us = (time.perf_counter() - t0) * 1e6
    found: dict[str, float] = {}
    for line in done.stderr.splitlines():  # "import time: self [us] | cumulative | imported package"
        parts = [p.strip() for p in line.removeprefix("import time:").split("|")]
        if len(parts) == 3 and parts[2].split(".")[0] in PROJECT:
            found[parts[2]] = float(parts[1])
    return wall_us, found


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.bench.startup", description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=30, help="interpreter starts (default 30)")
    p.add_argument("--python", default=sys.executable, help="the interpreter of an installed environment")
    args = p.parse_args(argv)
    if args.runs < 3:
        raise SystemExit("--runs must be >= 3")
    walls: list[float] = []
    modules: dict[str, list[float]] = {}
    for k in range(args.runs):
        wall, found = one_run(args.python)
        walls.append(wall)
        for name, us in found.items():
            modules.setdefault(name, []).append(us)
        print(f"\r{k + 1}/{args.runs} interpreter starts", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    wall = statistics.median(walls)
    print(f"{args.python}: start-up of `python -c pass`, median of {args.runs}: {wall / 1e3:.1f} ms")
    if not modules:
        print("no module of the project is imported at start-up: it costs this interpreter nothing")
        return 0
    for name, times in sorted(modules.items()):
        us = statistics.median(times)
        print(f"  {name} imported at start-up: median cumulative {us:.0f} µs = {100 * us / wall:.2f} %")
    return 1


if __name__ == "__main__":
    raise SystemExit(main())
