"""Decision time of controllers in closed loop, side by side in one run (a benchmark, not a test).

    python -m tools.bench.decisions [--controllers dagger mpc-long ppo-gaits] [--rounds 5] [--json FILE]

Each round runs one episode (one gait cycle, nominal scenario) of every controller in turn on
each of the validation walkers, with its environment built as the harness builds it, and times
every ``act()`` call (wall clock, ``perf_counter_ns``, as the harness's ``t_decision``). The
controllers alternate within each round, so a change of the machine's load falls on all of them;
the report gives the median, the 90th percentile and the maximum per controller, and the median's
ratio to the reference controller's (``--reference``, default ``mpc-long``). The first decision
of each episode is left out (the compiled kernels' first call). Nothing is chosen on this
benchmark; it uses the validation walkers and seeds below the evaluation seeds.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np


def episode_times_ns(name: str, gait: str, seed: int) -> list[int]:
    """The ``act()`` wall times [ns] of one nominal episode of controller ``name`` on ``gait``."""
    from exo_env.env import KneeExoEnv
    from exo_harness.harness import RunSpec, controller_env_kwargs, get_scenario, make_controller

    ctl = make_controller(name)
    spec = RunSpec(controller=name, scenario=get_scenario("nominal"), seed=seed, gait=gait, keep_trace=False)
    env = KneeExoEnv(**controller_env_kwargs(spec, ctl))
    obs, _ = env.reset(seed=seed)
    ctl.reset(seed, env.describe())
    times = []
    while True:
        view = obs.copy()
        t0 = time.perf_counter_ns()
        action = ctl.act(view)
        times.append(time.perf_counter_ns() - t0)
        obs, _, terminated, truncated, _ = env.step(np.asarray(action))
        if terminated or truncated:
            break
    env.close()
    return times[1:]


def main(argv: list[str] | None = None) -> int:
    from exo_env.gait.library import gaits_in_split

    p = argparse.ArgumentParser(prog="python -m tools.bench.decisions", description=__doc__.split("\n\n")[0])
    p.add_argument("--controllers", nargs="+", default=["dagger", "mpc-long", "ppo-gaits"])
    p.add_argument("--reference", default="mpc-long", help="the controller the ratios refer to")
    p.add_argument("--rounds", type=int, default=5, help="episodes per controller and walker (default 5)")
    p.add_argument("--json", default=None, help="also write the figures to this file")
    args = p.parse_args(argv)
    if args.reference not in args.controllers:
        raise SystemExit(f"--reference {args.reference!r} must be one of --controllers {args.controllers}")
    if args.rounds < 1:
        raise SystemExit("--rounds must be >= 1")
    walkers = gaits_in_split("validation")
    times: dict[str, list[int]] = {c: [] for c in args.controllers}
    total = args.rounds * len(walkers) * len(args.controllers)
    done = 0
    t_start = time.perf_counter()
    for r in range(args.rounds):
        for gait in walkers:
            for name in args.controllers:
                times[name] += episode_times_ns(name, gait, seed=200 + r)
                done += 1
                print(
                    f"\r[{done}/{total}] {name} on {gait}, seed {200 + r} ({time.perf_counter() - t_start:.0f} s)",
                    end="",
                    file=sys.stderr,
                    flush=True,
                )
    print(file=sys.stderr)
    ref = float(np.median(times[args.reference]))
    rows = {}
    print(f"| controller | decisions | median [µs] | p90 [µs] | max [µs] | median / {args.reference} |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, t in times.items():
        a = np.asarray(t, dtype=float) / 1e3
        rows[name] = {
            "n": int(a.size),
            "median_us": float(np.median(a)),
            "p90_us": float(np.percentile(a, 90)),
            "max_us": float(a.max()),
            "ratio_to_reference": float(np.median(a) / (ref / 1e3)),
        }
        m = rows[name]
        print(
            f"| `{name}` | {m['n']} | {m['median_us']:.1f} | {m['p90_us']:.1f} | {m['max_us']:.0f} | "
            f"{m['ratio_to_reference']:.2f} |"
        )
    if args.json:
        doc = {"command": "python -m tools.bench.decisions " + " ".join(argv or sys.argv[1:]), "walkers": walkers}
        Path(args.json).write_text(json.dumps({**doc, "controllers": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
