"""Run one controller on KneeExo-v0 and keep everything: trace, metrics, figure."""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.env import KneeExoEnv
from exo_env.outdir import atomic_output_dir, check_output_dir
from exo_harness.figures import plot_run
from exo_harness.metrics import run_metrics
from exo_harness.trace import TraceRecorder, write_text_atomic


@dataclass
class RunResult:
    trace: dict[str, np.ndarray]
    metrics: dict[str, Any]
    terminated_by: str
    wall_time_s: float


def run_episode(env: KneeExoEnv, controller: Any, seed: int) -> RunResult:
    """One episode of ``controller`` (``reset(seed, description)`` / ``act(obs)``) on ``env``."""
    t0 = time.perf_counter()
    obs, info = env.reset(seed=seed)
    controller.reset(seed, env.describe())
    rec = TraceRecorder()
    rec.add(info)
    while True:
        obs, _, terminated, truncated, info = env.step(controller.act(obs))
        rec.add(info)
        if terminated or truncated:
            break
    trace = rec.columns()
    metrics = run_metrics(trace, episode_steps=env.n_steps)
    return RunResult(trace, metrics, info["terminated_by"], time.perf_counter() - t0)


def simulate_to_dir(
    out: str | Path, env_kwargs: Mapping[str, Any], seed: int = 0, overwrite: bool = False
) -> RunResult:
    """Simulate the feed-forward + PD nearest-level controller and write ``trace.csv``,
    ``summary.json`` and ``run.png`` into ``out`` (atomically, as ``exo compare``: a staging
    directory beside ``out`` renamed onto it when complete; ``out`` is checked first)."""
    from exo_harness.harness import make_controller

    out = Path(out)
    check_output_dir(out, overwrite)  # before building the environment
    env = KneeExoEnv(**env_kwargs)
    with atomic_output_dir(out, overwrite) as staging:
        res = run_episode(env, make_controller("nearest-level"), seed)  # through the registry (baselines)
        rec = TraceRecorder()
        rec.rows = [dict(zip(res.trace, vals)) for vals in zip(*res.trace.values())]
        rec.write_csv(staging / "trace.csv")
        plot_run(res.trace, staging / "run.png", title=f"nearest-level PD on {env.gait_cycle.name} (seed {seed})")
        summary = {
            "controller": "nearest-level-pd",
            "gait": env.gait_cycle.name,
            "seed": seed,
            "env": {
                k: (v if isinstance(v, (int, float, str, bool)) or v is None else str(v)) for k, v in env_kwargs.items()
            },
            "steps": int(len(res.trace["t"]) - 1),
            "terminated_by": res.terminated_by,
            "metrics": res.metrics,
            "wall_time_s": res.wall_time_s,
        }
        write_text_atomic(staging / "summary.json", json.dumps(summary, indent=2) + "\n")  # last: complete
    return res
