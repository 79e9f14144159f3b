"""What the installed start-up hook costs an interpreter that never uses the project.

    python -m tools.bench.startup [--runs 30] [--python PATH]

An installed copy puts ``exo_env_autoregister.pth`` into site-packages: every interpreter of
that environment imports the tiny ``exo_env_autoregister`` at start-up (it adds an import hook
that registers the environments once Gymnasium is imported; nothing else is imported). This
benchmark runs ``PYTHON -X importtime -c pass`` ``--runs`` times and reports, per run, the
interpreter's whole start-up (wall clock of the process) and the hook module's own import time
(``-X importtime``'s cumulative figure for ``exo_env_autoregister``), and their medians' ratio.
``--python`` (default: this interpreter) must be one of an environment the project is installed
in; without the hook the report says so.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

HOOK = "exo_env_autoregister"


def one_run(python: str) -> tuple[float, float | None]:
    """(start-up wall time [µs], the hook's cumulative import time [µs] or None without it)."""
    t0 = time.perf_counter()
    done = subprocess.run([python, "-X", "importtime", "-c", "pass"], capture_output=True, text=True, check=True)
    wall_us = (time.perf_counter() - t0) * 1e6
    hook_us = None
    for line in done.stderr.splitlines():  # "import time: self [us] | cumulative | imported package"
        parts = [p.strip() for p in line.removeprefix("import time:").split("|")]
        if len(parts) == 3 and parts[2] == HOOK:
            hook_us = float(parts[1])
    return wall_us, hook_us


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.bench.startup", description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=30, help="interpreter starts (default 30)")
    p.add_argument("--python", default=sys.executable, help="the interpreter of an installed environment")
    args = p.parse_args(argv)
    if args.runs < 3:
        raise SystemExit("--runs must be >= 3")
    walls, hooks = [], []
    for k in range(args.runs):
        wall, hook = one_run(args.python)
        walls.append(wall)
        if hook is not None:
            hooks.append(hook)
        print(f"\r{k + 1}/{args.runs} interpreter starts", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    wall = statistics.median(walls)
    print(f"{args.python}: start-up of `python -c pass`, median of {args.runs}: {wall / 1e3:.1f} ms")
    if not hooks:
        print(f"no {HOOK} imported at start-up: the project's hook is not installed in this environment")
        return 0
    hook = statistics.median(hooks)
    print(f"the start-up hook ({HOOK}), median cumulative import time: {hook:.0f} µs = {100 * hook / wall:.2f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
