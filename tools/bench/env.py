"""Benchmarks (``python -m tools.bench ...``): speed measured against a reference in the same run.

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


def bench_resets(
    config: str = "configs/ppo_gaits.yaml",
    n_envs: int = 16,
    n_steps: int = 40000,
    rounds: int = 3,
    chunk: int = 50,
    seed: int = 0,
) -> dict:
    """Sub-environment steps/s of the training environment of a PPO configuration (its ``env``
    section: per-episode gait sampling and domain randomisation, so every episode end rebuilds
    the plant) as ``KneeExoVecEnv(n_envs, full_info=False)`` with the reset caches
    (``KneeExoEnv._cache_resets``) and without them, and of the same vector environment on one
    fixed gait without randomisation (resets keep the plant: the reference). Random valve
    commands (short episodes: many resets). Interleaved chunks of ``chunk`` vector steps; the
    ratios are medians of per-chunk ratios; the cached and uncached trajectories are checked
    equal."""
    import yaml

    from exo_env.vector import KneeExoVecEnv

    with open(config) as f:
        env_kwargs = dict(yaml.safe_load(f)["env"])
    fixed = {k: v for k, v in env_kwargs.items() if k != "randomize"}

    def make(kwargs: dict, cache: bool) -> KneeExoVecEnv:
        venv = KneeExoVecEnv(n_envs, n_threads=1, full_info=False, **kwargs)
        for env in venv.envs:
            env._cache_resets = cache
        venv.seed(seed)
        venv.reset()
        return venv

    names = ("sampled gaits, cached resets", "sampled gaits, uncached resets", "one gait, no randomisation")
    venvs = dict(zip(names, (make(env_kwargs, True), make(env_kwargs, False), make(fixed, True))))
    n_rails = venvs[names[0]].envs[0].hydraulics.n_rails
    actions = np.random.default_rng(seed).integers(0, n_rails, size=(1000, n_envs, 4))
    k = {name: 0 for name in names}
    resets = {name: 0 for name in names}
    last_obs = {}

    def run(name: str) -> float:
        venv = venvs[name]
        t0 = time.perf_counter()
        for _ in range(chunk):
            obs, _, dones, _ = venv.step(actions[k[name] % len(actions)])
            k[name] += 1
            resets[name] += int(dones.sum())
        last_obs[name] = obs
        return time.perf_counter() - t0

    for name in names:
        run(name)  # warm-up
    times = {name: [] for name in names}
    n_chunks = max(1, n_steps // (chunk * n_envs))
    for r in range(rounds):
        for _ in range(n_chunks):
            for name in names:
                times[name].append(run(name))
            if not np.array_equal(last_obs[names[0]], last_obs[names[1]]):
                raise RuntimeError("the cached and uncached resets gave different observations")
        rate = {name: chunk * n_envs / np.median(t) for name, t in times.items()}
        print(
            f"  round {r + 1}/{rounds}: " + "   ".join(f"{name} {rate[name]:7.0f}" for name in names) + "  steps/s",
            flush=True,
        )
    for venv in venvs.values():
        venv.close()
    t = {name: np.array(v) for name, v in times.items()}

    def ratio(a: str, b: str) -> dict:
        r = t[b] / t[a]
        return {"median": float(np.median(r)), "quartiles": [float(q) for q in np.percentile(r, [25, 75])]}

    return {
        "config": config,
        "n_envs": n_envs,
        "chunk_vector_steps": chunk,
        "steps_per_s": {name: float(chunk * n_envs / np.median(t[name])) for name in names},
        "steps_per_reset": {name: float(k[name] * n_envs / max(1, resets[name])) for name in names},
        "cached_vs_uncached": ratio(names[0], names[1]),
        "cached_vs_fixed_gait": ratio(names[0], names[2]),
    }


def print_resets_report(res: dict) -> None:
    print(f"KneeExoVecEnv (N = {res['n_envs']}, 1 thread, full_info=False), env of {res['config']}, random actions:")
    for name, rate in res["steps_per_s"].items():
        print(f"  {name:34s} {rate:9.0f} steps/s  ({res['steps_per_reset'][name]:.0f} steps per episode)")
    for key, label in (
        ("cached_vs_uncached", "cached / uncached resets"),
        ("cached_vs_fixed_gait", "cached, sampled gaits / one gait"),
    ):
        r = res[key]
        q1, q3 = r["quartiles"]
        print(f"  {label:34s} {r['median']:9.2f}x  (chunk quartiles {q1:.2f}-{q3:.2f})")
