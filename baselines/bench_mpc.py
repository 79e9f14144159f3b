"""Decision time of the MPC (``exo bench mpc``): brute force (NH = 2) against differential
evolution (thesis variant, 1000 iterations), measured per call in the same run.

The observations are realistic: recorded along one episode of the nominal scenario (small noise,
torque sensor, contact-model GRF) driven by the brute-force MPC. Both controllers then decide on
the same observations, interleaved call by call so that machine noise hits both alike; a
decision is one ``act(obs)`` call (building the prediction model and switching costs, the
search, the valve command), timed with ``time.perf_counter_ns``. The thesis reports ≈ 0.35 ms
(brute force) and ≥ 1 ms (DE) in Simulink; the requirement here is a median of at most 30 µs
for brute force at NH = 2.
"""

from __future__ import annotations

import gc
import time

import numpy as np

from baselines.mpc import MPCController
from exo_env.env import KneeExoEnv

BRUTE_MEDIAN_LIMIT_US = 30.0


def _record_observations(env: KneeExoEnv, seed: int) -> list[np.ndarray]:
    ctl = MPCController(optimizer="brute")
    obs, _ = env.reset(seed=seed)
    ctl.reset(seed, env.describe())
    out = [obs]
    while True:
        obs, _, terminated, truncated, _ = env.step(ctl.act(obs))
        if terminated or truncated:
            return out
        out.append(obs)


def bench_mpc(n_calls: int = 5000, seed: int = 0, de_iterations: int = 1000) -> dict:
    """Median and max decision time per call [µs] of brute force (NH = 2) and DE
    (``de_iterations``), on ``n_calls`` realistic observations each; prints a summary."""
    if not isinstance(n_calls, int) or n_calls < 1:
        raise ValueError(f"n_calls must be a positive integer, got {n_calls!r}")
    env = KneeExoEnv(noise="small", torque_sensor=True, grf="model", preview_steps=2)
    observations = _record_observations(env, seed)
    description = env.describe()
    brute = MPCController(optimizer="brute", horizon=2)
    de = MPCController(optimizer="de", horizon=2, de_iterations=de_iterations)
    for ctl in (brute, de):
        ctl.reset(seed, description)
        for obs in observations[:20]:  # warm-up: compilation and caches
            ctl.act(obs)
    times = {"brute": np.empty(n_calls), "de": np.empty(n_calls)}
    clock = time.perf_counter_ns
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for i in range(n_calls):
            obs = observations[i % len(observations)]
            if i % len(observations) == 0:  # a new pass over the episode starts a new episode
                brute.reset(seed, description)
                de.reset(seed, description)
            for name, ctl in (("brute", brute), ("de", de)):
                t0 = clock()
                ctl.act(obs)
                times[name][i] = (clock() - t0) * 1e-3
    finally:
        if gc_was_enabled:
            gc.enable()
    res = {
        "n_calls": n_calls,
        "n_observations": len(observations),
        "de_iterations": de_iterations,
        "brute_median_us": float(np.median(times["brute"])),
        "brute_max_us": float(np.max(times["brute"])),
        "de_median_us": float(np.median(times["de"])),
        "de_max_us": float(np.max(times["de"])),
    }
    res["de_over_brute"] = res["de_median_us"] / res["brute_median_us"]
    res["brute_meets_limit"] = res["brute_median_us"] <= BRUTE_MEDIAN_LIMIT_US
    print_mpc_report(res)
    return res


def print_mpc_report(res: dict) -> None:
    ok = "meets" if res["brute_meets_limit"] else "ABOVE"
    print(f"MPC decision time per call, {res['n_calls']} calls each on {res['n_observations']} recorded observations:")
    print(f"  brute force NH=2    : median {res['brute_median_us']:8.1f} us   max {res['brute_max_us']:9.1f} us"
          f"  ({ok} the {BRUTE_MEDIAN_LIMIT_US:.0f} us median requirement)")
    print(f"  DE {res['de_iterations']:5d} iterations: median {res['de_median_us']:8.1f} us   "
          f"max {res['de_max_us']:9.1f} us"
          f"  ({res['de_over_brute']:.0f}x brute force)")


if __name__ == "__main__":
    bench_mpc()
