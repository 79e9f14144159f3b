"""Decision time of the MPC (``python -m tools.bench mpc``): brute force (NH = 2) against differential
evolution (thesis variant, 1000 iterations) and the long-horizon MPC (``mpc-long``, at its
defaults or given settings, sphere decoding), measured per call in the same run.

The observations are realistic: recorded along one episode of the nominal scenario (small noise,
torque sensor, contact-model GRF) driven by the brute-force MPC. Both controllers then decide on
the same observations, interleaved call by call so that machine noise hits both alike; a
decision is one ``act(obs)`` call (building the prediction model and switching costs, the
search, the valve command), timed with ``time.perf_counter_ns``. The thesis reports ≈ 0.35 ms
(brute force) and ≥ 1 ms (DE) in Simulink; the requirement here is a median of at most 30 µs
for brute force at NH = 2. For ``mpc-long`` (its own episode's observations, since its
decisions depend on its previous solution) the wall and CPU time per call
(``time.process_time_ns``) and the search's node counts are reported; its requirement is a
median of at most 50 µs and a maximum CPU time of at most 300 µs per decision at NH >= 8.

Each of the episode's decisions is timed once per pass over it (``n_calls`` / episode length
times). The maximum over all calls includes the machine's jitter (interrupts, cache and TLB
refills after another process ran), which can double a call's CPU time; the median over a
decision's own repeats does not. The worst decision by that median is reported beside the
maximum, as the cost of the search itself on its hardest decision: the maximum is what a
deployment without a real-time kernel would see, the worst decision's median what the
algorithm costs.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from baselines.mpc import MPCController
from baselines.mpc_long import MPCLongController
from exo_env.env import KneeExoEnv

BRUTE_MEDIAN_LIMIT_US = 30.0
LONG_MEDIAN_LIMIT_US = 50.0
LONG_CPU_MAX_LIMIT_US = 300.0


def _record_observations(env: KneeExoEnv, seed: int, ctl=None) -> list[np.ndarray]:
    ctl = ctl if ctl is not None else MPCController(optimizer="brute")
    obs, _ = env.reset(seed=seed)
    ctl.reset(seed, env.describe())
    out = [obs]
    while True:
        obs, _, terminated, truncated, _ = env.step(ctl.act(obs))
        if terminated or truncated:
            return out
        out.append(obs)


def bench_mpc(
    n_calls: int = 5000,
    seed: int = 0,
    de_iterations: int = 1000,
    long_horizon: int | None = None,
    long_node_cap: int | None = None,
    n_rails: int = 2,
    long_params: Mapping[str, Any] | None = None,
) -> dict:
    """Median and max decision time per call [µs] of brute force (NH = 2), DE
    (``de_iterations``) and ``mpc-long`` (its defaults, but NH = ``long_horizon``, the node cap
    ``long_node_cap`` and any other of its parameters in ``long_params`` where given), on
    ``n_calls`` realistic observations each with ``n_rails`` pressure rails; prints a summary."""
    if not isinstance(n_calls, int) or n_calls < 1:
        raise ValueError(f"n_calls must be a positive integer, got {n_calls!r}")
    env = KneeExoEnv(noise="small", torque_sensor=True, grf="model", preview_steps=2, pressure_rails=n_rails)
    observations = _record_observations(env, seed)
    description = env.describe()
    params = dict(long_params or {})
    for key, value in (("horizon", long_horizon), ("node_cap", long_node_cap)):
        if value is not None:
            params[key] = value
    long = MPCLongController(**params)
    long_observations = _record_observations(env, seed, long)
    brute = MPCController(optimizer="brute", horizon=2)
    de = MPCController(optimizer="de", horizon=2, de_iterations=de_iterations)
    for ctl, obs_list in ((brute, observations), (de, observations), (long, long_observations)):
        ctl.reset(seed, description)
        for obs in obs_list[:20]:  # warm-up: compilation and caches
            ctl.act(obs)
        ctl.reset(seed, description)
    times = {"brute": np.empty(n_calls), "de": np.empty(n_calls), "long": np.empty(n_calls)}
    long_cpu = np.empty(n_calls)
    long_nodes = np.empty(n_calls, dtype=np.int64)
    clock = time.perf_counter_ns
    cpu_clock = time.process_time_ns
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
            j = i % len(long_observations)
            if j == 0:
                long.reset(seed, description)
            obs = long_observations[j]
            c0, t0 = cpu_clock(), clock()
            long.act(obs)
            t1, c1 = clock(), cpu_clock()
            times["long"][i], long_cpu[i] = (t1 - t0) * 1e-3, (c1 - c0) * 1e-3
            long_nodes[i] = long.last_nodes
    finally:
        if gc_was_enabled:
            gc.enable()
    res = {
        "n_calls": n_calls,
        "n_rails": n_rails,
        "n_observations": len(observations),
        "de_iterations": de_iterations,
        "brute_median_us": float(np.median(times["brute"])),
        "brute_max_us": float(np.max(times["brute"])),
        "de_median_us": float(np.median(times["de"])),
        "de_max_us": float(np.max(times["de"])),
    }
    res["de_over_brute"] = res["de_median_us"] / res["brute_median_us"]
    res["brute_meets_limit"] = res["brute_median_us"] <= BRUTE_MEDIAN_LIMIT_US
    res.update(
        {
            "long_horizon": long.horizon,
            "long_params": params,
            "long_node_cap": long.node_cap,
            "long_median_us": float(np.median(times["long"])),
            "long_max_us": float(np.max(times["long"])),
            "long_cpu_median_us": float(np.median(long_cpu)),
            "long_cpu_max_us": float(np.max(long_cpu)),
            "long_cpu_p99_us": float(np.percentile(long_cpu, 99)),
            "long_nodes_median": float(np.median(long_nodes)),
            "long_nodes_p99": float(np.percentile(long_nodes, 99)),
            "long_nodes_max": int(np.max(long_nodes)),
            "long_capped_fraction": float(np.mean(long_nodes >= long.node_cap)),
            **_worst_decision(long_cpu, long_nodes, len(long_observations)),
        }
    )
    # the load-independent figure: mpc-long's median against brute force's, timed interleaved
    res["long_over_brute"] = res["long_median_us"] / res["brute_median_us"]
    res["long_meets_limits"] = (
        res["long_median_us"] <= LONG_MEDIAN_LIMIT_US and res["long_cpu_max_us"] <= LONG_CPU_MAX_LIMIT_US
    )
    res["long_worst_decision_meets_cpu_limit"] = res["long_cpu_worst_decision_median_us"] <= LONG_CPU_MAX_LIMIT_US
    print_mpc_report(res)
    return res


def _worst_decision(cpu_us: np.ndarray, nodes: np.ndarray, n_decisions: int) -> dict:
    """The episode's decision (step index) with the largest median CPU time [µs] over its repeats:
    call i timed decision i mod ``n_decisions``."""
    step = np.arange(len(cpu_us)) % n_decisions
    medians = np.array([np.median(cpu_us[step == j]) for j in range(min(n_decisions, len(cpu_us)))])
    worst = int(np.argmax(medians))
    return {
        "long_cpu_worst_decision": worst,
        "long_cpu_worst_decision_median_us": float(medians[worst]),
        "long_cpu_worst_decision_nodes": int(nodes[worst]),
        "long_repeats_per_decision": int(np.sum(step == worst)),
    }


def print_mpc_report(res: dict) -> None:
    ok = "meets" if res["brute_meets_limit"] else "ABOVE"
    print(
        f"MPC decision time per call, {res['n_calls']} calls each on {res['n_observations']} recorded observations "
        f"({res.get('n_rails', 2)} rails):"
    )
    print(
        f"  brute force NH=2    : median {res['brute_median_us']:8.1f} us   max {res['brute_max_us']:9.1f} us"
        f"  ({ok} the {BRUTE_MEDIAN_LIMIT_US:.0f} us median requirement)"
    )
    print(
        f"  DE {res['de_iterations']:5d} iterations: median {res['de_median_us']:8.1f} us   "
        f"max {res['de_max_us']:9.1f} us"
        f"  ({res['de_over_brute']:.0f}x brute force)"
    )
    ok = "meets" if res["long_meets_limits"] else "MISSES"
    print(
        f"  mpc-long NH={res['long_horizon']:<2d}     : median {res['long_median_us']:8.1f} us   "
        f"max {res['long_max_us']:9.1f} us; CPU median {res['long_cpu_median_us']:.1f} us, "
        f"p99 {res['long_cpu_p99_us']:.1f} us, max {res['long_cpu_max_us']:.1f} us  ({ok} the "
        f"{LONG_MEDIAN_LIMIT_US:.0f} us median / {LONG_CPU_MAX_LIMIT_US:.0f} us CPU max requirement)"
    )
    ok = "meets" if res["long_worst_decision_meets_cpu_limit"] else "ABOVE"
    print(
        f"    worst decision (step {res['long_cpu_worst_decision']}, {res['long_cpu_worst_decision_nodes']} nodes): "
        f"CPU median {res['long_cpu_worst_decision_median_us']:.1f} us over its {res['long_repeats_per_decision']} "
        f"repeats ({ok} {LONG_CPU_MAX_LIMIT_US:.0f} us; the search's own cost, without the machine's jitter)"
    )
    print(f"    median {res['long_over_brute']:.1f}x brute force's (timed interleaved in this run: load-independent)")
    print(
        f"    search nodes per decision: median {res['long_nodes_median']:.0f}, p99 {res['long_nodes_p99']:.0f}, "
        f"max {res['long_nodes_max']} (cap {res['long_node_cap']}, reached in "
        f"{100 * res['long_capped_fraction']:.2f} % of the decisions)"
    )


if __name__ == "__main__":
    bench_mpc()
