"""Decision time of the shipped MedSwing-v0 agent per call, with ratios against references timed
in the same run (timings on a shared machine are noisy; the ratios travel better).

    python -m tools.bench.med_rl [--calls 20000] [--policy DIR]

Times, per call, over the observations of closed-loop episodes (nominal and the reference sweep):

* ``rl.act``: the controller's full call (observation → torque → action), numpy only;
* ``actor``: the numpy forward pass alone;
* ``env.step``: one 10 ms MedSwing-v0 step (compiled RK4, 10 substeps), the reference;
* ``torch``: SB3's ``predict(obs, deterministic=True)`` of the same weights, when torch is installed.

The median of ``repeats`` timed blocks is reported (µs per call).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from agents.med_policy import MedRLController
from exo_env.med.env import MedSwingEnv


def _observations(ctl: MedRLController) -> np.ndarray:
    env = MedSwingEnv()
    out = []
    for z in (0.5, 0.7, 0.9, 1.1, 1.3):
        obs, _ = env.reset(seed=0, options={"z_ref": z})
        ctl.reset(0, env.describe())
        done = False
        while not done:
            out.append(obs)
            obs, _, done, _, _ = env.step(ctl.act(obs))
    return np.array(out, dtype=np.float32)


def _per_call_us(fn, items, repeats: int) -> float:
    blocks = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for x in items:
            fn(x)
        blocks.append((time.perf_counter() - t0) / len(items))
    return 1e6 * float(np.median(blocks))


def bench(policy_dir: str | Path | None = None, calls: int = 20000, repeats: int = 5) -> dict[str, float]:
    ctl = MedRLController(policy_dir)
    obs = _observations(ctl)
    items = [obs[k % len(obs)] for k in range(calls // repeats)]
    env = MedSwingEnv()
    env.reset(seed=0)
    ctl.reset(0, env.describe())
    u = np.array([1.0], np.float32)

    def env_step(_x) -> None:
        _, _, done, _, _ = env.step(u)
        if done:
            env.reset(seed=0)

    res = {
        "rl_act_us": _per_call_us(ctl.act, items, repeats),
        "actor_us": _per_call_us(ctl.actor.action, items, repeats),
        "env_step_us": _per_call_us(env_step, items, repeats),
    }
    try:
        from agents.med_rl import _make_model, load_config
        from agents.med_task import MedTrainingEnv
        from agents.mlp_policy import zip_state_dict

        d = Path(policy_dir) if policy_dir is not None else ctl.policy_dir
        cfg = load_config(d / "config.yaml")
        from stable_baselines3.common.vec_env import DummyVecEnv

        model = _make_model(cfg, DummyVecEnv([lambda: MedTrainingEnv(cfg.env, cfg.task)]))
        import torch

        state = {k: torch.as_tensor(v) for k, v in zip_state_dict(d / "policy.zip").items()}
        model.policy.load_state_dict(state)
        torch.set_num_threads(1)
        res["torch_predict_us"] = _per_call_us(lambda x: model.predict(x, deterministic=True), items[:2000], repeats)
    except ImportError:
        pass
    res["ratio_act_to_env_step"] = res["rl_act_us"] / res["env_step_us"]
    if "torch_predict_us" in res:
        res["ratio_torch_to_act"] = res["torch_predict_us"] / res["rl_act_us"]
    return res


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m tools.bench.med_rl", description="Decision time of the MedSwing-v0 agent."
    )
    p.add_argument("--calls", type=int, default=20000)
    p.add_argument("--policy", default=None, help="policy directory (default: the shipped one)")
    args = p.parse_args(argv)
    r = bench(args.policy, args.calls)
    for k, v in r.items():
        print(f"{k:24s} {v:10.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
