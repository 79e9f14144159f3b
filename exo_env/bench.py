"""Benchmarks (``exo bench ...``): speed measured against a reference in the same run.

These machines are noisy, so every figure is reported beside a reference workload timed in the
same process, interleaved in rounds, and the ratio is what the acceptance criteria use.
"""

from __future__ import annotations

import gc
import os
import time
from typing import Callable

import numpy as np


def _steps_per_second(make: Callable[[], object], n_steps: int, seed: int) -> float:
    """Random-action steps per second through the full Gymnasium wrapper stack."""
    env = make()
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps)]
    for a in actions[:50]:  # warm-up (compilation, caches)
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    rate = n_steps / (time.perf_counter() - t0)
    env.close()
    return rate


def _rss_bytes() -> int:
    import psutil

    return psutil.Process(os.getpid()).memory_info().rss


def bench_env(n_steps: int = 20000, rounds: int = 3, n_instances: int = 100, seed: int = 0) -> dict:
    """Steps/s of KneeExo-v0 and CartPole-v1 (both through ``gymnasium.make``), their ratio,
    and the resident memory one more KneeExo-v0 instance costs (over ``n_instances``)."""
    import gymnasium as gym

    import exo_env  # noqa: F401  (registers the environment)

    knee, cart = [], []
    for r in range(rounds):
        knee.append(_steps_per_second(lambda: gym.make("exo_env/KneeExo-v0"), n_steps, seed + r))
        cart.append(_steps_per_second(lambda: gym.make("CartPole-v1"), n_steps, seed + r))
        print(f"  round {r + 1}/{rounds}: KneeExo-v0 {knee[-1]:9.0f} steps/s   CartPole-v1 {cart[-1]:9.0f} steps/s",
              flush=True)
    ratios = [k / c for k, c in zip(knee, cart)]

    gc.collect()
    first = gym.make("exo_env/KneeExo-v0")
    first.reset(seed=seed)
    gc.collect()
    before = _rss_bytes()
    envs = []
    for i in range(n_instances):
        e = gym.make("exo_env/KneeExo-v0")
        e.reset(seed=i)
        envs.append(e)
    gc.collect()
    per_instance = (_rss_bytes() - before) / n_instances
    return {
        "kneeexo_steps_per_s": float(np.median(knee)),
        "cartpole_steps_per_s": float(np.median(cart)),
        "ratio": float(np.median(ratios)),
        "ratios": ratios,
        "memory_per_instance_mb": per_instance / 2**20,
        "n_steps": n_steps,
        "rounds": rounds,
        "n_instances": n_instances,
    }


def print_env_report(res: dict) -> None:
    print(f"KneeExo-v0 : {res['kneeexo_steps_per_s']:10.0f} steps/s (median of {res['rounds']} rounds, random actions)")
    print(f"CartPole-v1: {res['cartpole_steps_per_s']:10.0f} steps/s")
    ok = "meets" if res["ratio"] >= 0.2 else "BELOW"
    print(f"ratio      : {res['ratio']:.3f} x CartPole-v1  ({ok} the 0.2x requirement)")
    ok = "meets" if res["memory_per_instance_mb"] <= 10 else "ABOVE"
    print(f"memory     : {res['memory_per_instance_mb']:.2f} MB per additional instance "
          f"(over {res['n_instances']}; {ok} the 10 MB requirement)")
