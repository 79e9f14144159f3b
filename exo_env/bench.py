"""Benchmarks (``exo bench ...``): speed measured against a reference in the same run.

These machines are noisy, so every figure is reported beside a reference workload timed in the
same process, interleaved in rounds, and the ratio is what the acceptance criteria use.
"""

from __future__ import annotations

import gc
import os
import time

import numpy as np


class EnvStepper:
    """Steps one environment with pre-drawn random actions, resetting at episode ends."""

    def __init__(self, env, n_actions: int, seed: int) -> None:
        self.env = env
        env.reset(seed=seed)
        env.action_space.seed(seed)
        self.actions = [env.action_space.sample() for _ in range(n_actions)]
        self.k = 0

    def run(self, n: int) -> float:
        """Seconds taken by the next ``n`` steps."""
        env, actions = self.env, self.actions
        t0 = time.perf_counter()
        for _ in range(n):
            _, _, term, trunc, _ = env.step(actions[self.k % len(actions)])
            self.k += 1
            if term or trunc:
                env.reset()
        return time.perf_counter() - t0


def _rss_bytes() -> int:
    import psutil

    return psutil.Process(os.getpid()).memory_info().rss


def bench_env(n_steps: int = 20000, rounds: int = 3, n_instances: int = 100, seed: int = 0) -> dict:
    """Steps/s of KneeExo-v0 and CartPole-v1 (both through ``gymnasium.make``, random actions,
    resets at episode ends), their ratio, and the resident memory one more KneeExo-v0 instance
    costs (over ``n_instances``). ``n_steps`` per environment and round."""
    import gymnasium as gym

    import exo_env  # noqa: F401  (registers the environment)

    # Short chunks of the two environments alternate, so that whatever else the machine does
    # slows both alike; the ratio is the median over chunks.
    knee = EnvStepper(gym.make("exo_env/KneeExo-v0"), 5000, seed)
    cart = EnvStepper(gym.make("CartPole-v1"), 5000, seed)
    knee.run(200), cart.run(200)  # warm-up (compilation, caches)
    chunk = 500
    n_chunks = max(1, n_steps // chunk)
    knee_t, cart_t, ratios = [], [], []
    for r in range(rounds):
        for _ in range(n_chunks):
            tk, tc = knee.run(chunk), cart.run(chunk)
            knee_t.append(tk)
            cart_t.append(tc)
            ratios.append(tc / tk)
        print(
            f"  round {r + 1}/{rounds}: KneeExo-v0 {chunk / np.median(knee_t):9.0f} steps/s   "
            f"CartPole-v1 {chunk / np.median(cart_t):9.0f} steps/s   ratio {np.median(ratios):.3f}",
            flush=True,
        )
    knee.env.close()
    cart.env.close()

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
        "kneeexo_steps_per_s": float(chunk / np.median(knee_t)),
        "cartpole_steps_per_s": float(chunk / np.median(cart_t)),
        "ratio": float(np.median(ratios)),
        "ratio_quartiles": [float(q) for q in np.percentile(ratios, [25, 75])],
        "memory_per_instance_mb": per_instance / 2**20,
        "n_steps": n_steps,
        "rounds": rounds,
        "n_instances": n_instances,
    }


def print_env_report(res: dict) -> None:
    print(f"KneeExo-v0 : {res['kneeexo_steps_per_s']:10.0f} steps/s (median chunk, random actions)")
    print(f"CartPole-v1: {res['cartpole_steps_per_s']:10.0f} steps/s")
    ok = "meets" if res["ratio"] >= 0.2 else "BELOW"
    q1, q3 = res["ratio_quartiles"]
    print(f"ratio      : {res['ratio']:.3f} x CartPole-v1 (quartiles {q1:.3f}-{q3:.3f}; {ok} the 0.2x requirement)")
    ok = "meets" if res["memory_per_instance_mb"] <= 10 else "ABOVE"
    print(
        f"memory     : {res['memory_per_instance_mb']:.2f} MB per additional instance "
        f"(over {res['n_instances']}; {ok} the 10 MB requirement)"
    )
