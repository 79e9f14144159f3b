"""Benchmarks: speed against a reference timed in the same run (machines are noisy).

    python -m tools.bench env      [--env med-swing] [--gait-sampling CONFIG] [--steps N] [--rounds R] [--json FILE]
    python -m tools.bench mpc      [--env med-swing] [--node-cap N] [--param mpc-long.KEY=VALUE] [--rails N]
    python -m tools.bench train    [--envs N] [--workloads random controller policy] [--rounds R]

``env``: KneeExo-v0 (or MedSwing-v0) against CartPole-v1 through ``gymnasium.make``
(``tools/bench/env.py``, ``tools/bench/med_env.py``), or the gait-sampling resets with and without
their caches; ``mpc``: the MPC baselines' decision times (``tools/bench/mpc.py``,
``tools/bench/med_mpc.py``); ``train``: the vectorised environment and the policies' decisions
(``tools/bench/train.py``). Run from the repository (tooling, not installed).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def run(args: argparse.Namespace) -> int:
    from exo_env.outdir import check_output_file
    from tools.bench.env import bench_env, print_env_report

    if args.json:
        check_output_file(args.json)  # before the benchmark, not after it

    if args.what == "env" and args.env == "med-swing":
        from tools.bench.med_env import run as bench_med

        res = bench_med(n_steps=args.steps, rounds=args.rounds, rollout_steps=args.rollout_steps)
    elif args.what == "env" and args.gait_sampling:
        from tools.bench.env import bench_resets, print_resets_report

        print("gait-sampling resets with and without their caches, same process ...", flush=True)
        res = bench_resets(config=args.gait_sampling, n_envs=args.envs, n_steps=args.steps, rounds=args.rounds)
        print_resets_report(res)
    elif args.what == "env":
        print("KneeExo-v0 vs CartPole-v1 through gymnasium.make, random actions, same process ...", flush=True)
        res = bench_env(n_steps=args.steps, rounds=args.rounds, n_instances=args.instances)
        print_env_report(res)
    elif args.what == "mpc" and args.env == "med-swing":
        from tools.bench.med_mpc import main as bench_med_mpc

        return bench_med_mpc(["--repeats", str(args.repeats)])
    elif args.what == "mpc":
        from exo_harness.cli_eval import parse_param
        from tools.bench.mpc import bench_mpc

        long_params = {}
        for text in args.param or []:
            controller, key, value = parse_param(text)
            if controller != "mpc-long":
                raise SystemExit(f"python -m tools.bench mpc: --param {text!r}: only mpc-long's parameters can be set")
            long_params[key] = value
        from exo_harness.harness import make_controller

        try:
            make_controller(
                "mpc-long", **long_params
            )  # an unknown or out-of-range parameter fails here, before any timing
        except (TypeError, ValueError) as exc:
            raise SystemExit(f"python -m tools.bench mpc: --param: {exc}") from None
        print(
            "FCS-MPC decision time per call, brute force (NH = 2), DE (1000 iterations) and mpc-long "
            f"({', '.join(f'{k}={v}' for k, v in long_params.items()) or 'its defaults'}), same run ...",
            flush=True,
        )
        res = bench_mpc(long_node_cap=args.node_cap, n_rails=args.rails, long_params=long_params)  # prints its report
    else:
        raise SystemExit(f"unknown benchmark {args.what!r}")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


def parser() -> argparse.ArgumentParser:
    b = argparse.ArgumentParser(
        prog="python -m tools.bench",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description=__doc__.split("\n\n")[0],
        epilog="example: python -m tools.bench env            (or: mpc, train; --env med-swing)",
    )
    b.add_argument("what", choices=["env", "mpc", "train"])
    b.add_argument("--steps", type=int, default=20000)
    b.add_argument("--rounds", type=int, default=5)
    b.add_argument("--instances", type=int, default=100, help="env: instances for the memory figure")
    b.add_argument("--envs", type=int, default=16, help="train: sub-environments of the vectorised env")
    b.add_argument("--json", help="also write the figures to this JSON file")
    b.add_argument("--node-cap", type=int, default=None, help="mpc: mpc-long's node cap (default: its default)")
    b.add_argument(
        "--param",
        action="append",
        metavar="mpc-long.KEY=VALUE",
        help="mpc: one of mpc-long's parameters for the benchmark (repeatable), e.g. mpc-long.horizon=8",
    )
    b.add_argument("--rails", type=int, default=2, help="mpc: pressure rails of the knee-exo runs (default 2)")
    b.add_argument("--env", default="knee-exo", choices=["knee-exo", "med-swing"], help="env, mpc: which environment")
    b.add_argument(
        "--gait-sampling",
        metavar="CONFIG",
        default=None,
        help="env: time the training environment of a PPO configuration (e.g. configs/ppo_gaits.yaml) with "
        "and without the reset caches instead",
    )
    b.add_argument("--repeats", type=int, default=20, help="mpc --env med-swing: timed calls per controller")
    b.add_argument(
        "--rollout-steps", type=int, default=100_000, help="env --env med-swing: random steps per non-finite check"
    )
    return b


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["train"]:  # its own options (--workloads, --no-subproc, --ppo-calls, ...)
        from tools.bench.train import main as bench_train_main

        return bench_train_main(argv[1:])
    try:
        return run(parser().parse_args(argv))
    except (OSError, ValueError) as exc:  # an unwritable --json, a bad option value: one line naming it
        print(f"python -m tools.bench: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
