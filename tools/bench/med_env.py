"""``python -m tools.bench env --env med-swing``: the MedSwing-v0 step time beside CartPole-v1 in the same
run, and a long random-action rollout that counts non-finite values."""

from __future__ import annotations

import math
import time

import numpy as np

from tools.bench.env import EnvStepper


def bench_med_env(n_steps: int = 20000, rounds: int = 5, seed: int = 0) -> dict:
    """Median time per step (µs) of MedSwing-v0 and CartPole-v1, both through ``gymnasium.make``
    with random actions and resets at episode ends, measured in alternating chunks so that the
    machine's load slows both alike. ``n_steps`` per environment and round."""
    import gymnasium as gym

    import exo_env  # noqa: F401  (registers the environments)

    med = EnvStepper(gym.make("exo_env/MedSwing-v0"), 5000, seed)
    cart = EnvStepper(gym.make("CartPole-v1"), 5000, seed)
    med.run(500), cart.run(500)  # warm-up (compilation, caches)
    chunk = 500
    n_chunks = max(1, n_steps // chunk)
    med_t, cart_t, ratios = [], [], []
    for r in range(rounds):
        for _ in range(n_chunks):
            med_t.append(med.run(chunk) / chunk)
            cart_t.append(cart.run(chunk) / chunk)
            ratios.append(med_t[-1] / cart_t[-1])
        print(
            f"  round {r + 1}/{rounds}: MedSwing-v0 {1e6 * np.median(med_t):6.2f} µs/step   "
            f"CartPole-v1 {1e6 * np.median(cart_t):6.2f} µs/step",
            flush=True,
        )
    med.env.close()
    cart.env.close()
    med_us = 1e6 * float(np.median(med_t))
    cart_us = 1e6 * float(np.median(cart_t))
    return {
        "medswing_us_per_step": med_us,
        "medswing_us_quartiles": [1e6 * float(q) for q in np.percentile(med_t, [25, 75])],
        "cartpole_us_per_step": cart_us,
        "ratio_to_cartpole": float(np.median(ratios)),
        "medswing_us_best_chunk": 1e6 * float(np.min(med_t)),
        "cartpole_us_best_chunk": 1e6 * float(np.min(cart_t)),
        "n_steps": n_steps,
        "rounds": rounds,
    }


def random_rollout(n_steps: int = 100_000, seed: int = 0, **env_kwargs) -> dict:
    """Random actions for ``n_steps`` steps (resets at episode ends); counts every non-finite
    value in observations, rewards and numeric info entries, and the episode-end reasons."""
    import gymnasium as gym

    import exo_env  # noqa: F401

    env = gym.make("exo_env/MedSwing-v0", **env_kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    bad = 0
    reasons: dict[str, int] = {}
    for _ in range(n_steps):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        bad += int(np.count_nonzero(~np.isfinite(obs))) + (not math.isfinite(r))
        bad += sum(int(np.count_nonzero(~np.isfinite(v))) for v in info.values() if isinstance(v, (float, np.ndarray)))
        if term or trunc:
            reasons[str(info["terminated_by"])] = reasons.get(str(info["terminated_by"]), 0) + 1
            env.reset()
    env.close()
    return {"n_steps": n_steps, "non_finite_values": bad, "episode_ends": reasons, "env_kwargs": env_kwargs}


def print_med_report(res: dict, rollouts: list[dict]) -> None:
    q1, q3 = res["medswing_us_quartiles"]
    ok = "meets" if res["medswing_us_per_step"] <= 10.0 else "ABOVE"
    print(
        f"MedSwing-v0: {res['medswing_us_per_step']:7.2f} µs/step median (quartiles {q1:.2f}-{q3:.2f}; "
        f"{ok} the 10 µs target)"
    )
    print(
        f"CartPole-v1: {res['cartpole_us_per_step']:7.2f} µs/step median, same run "
        f"(MedSwing-v0 / CartPole-v1 time, median over adjacent chunks = {res['ratio_to_cartpole']:.2f})"
    )
    print(
        f"best chunk : MedSwing-v0 {res['medswing_us_best_chunk']:.2f} µs/step, "
        f"CartPole-v1 {res['cartpole_us_best_chunk']:.2f} µs/step (least contended)"
    )
    for ro in rollouts:
        print(
            f"random rollout {ro['env_kwargs'] or 'default'}: {ro['n_steps']} steps, "
            f"{ro['non_finite_values']} non-finite values; episode ends {ro['episode_ends']}"
        )


def run(n_steps: int, rounds: int, rollout_steps: int = 100_000) -> dict:
    print("MedSwing-v0 vs CartPole-v1 through gymnasium.make, random actions, same process ...", flush=True)
    t0 = time.perf_counter()
    res = bench_med_env(n_steps=n_steps, rounds=rounds)
    rollouts = [
        random_rollout(rollout_steps),
        random_rollout(rollout_steps, actuator="cmg", noise="small"),
        random_rollout(
            rollout_steps, torque_limits=(-5.0, 5.0), randomize={"initial_state": (0.2, 2.0), "params": True}
        ),
    ]
    print_med_report(res, rollouts)
    res["random_rollouts"] = rollouts
    res["wall_time_s"] = time.perf_counter() - t0
    return res
