"""Train SB3 SAC or PPO on MedSwing-v0 (:class:`agents.med_task.MedTrainingEnv`) and write a
policy directory that decides without torch.

    python -m agents.med_rl --config configs/med_sac.yaml --out runs/med-sac
    exo train med-sac --config configs/med_sac.yaml --out runs/med-sac
    python -m agents.med_rl curves --png curves.png SAC=runs/med-sac/progress.csv PPO=runs/med-ppo/progress.csv

The config (``configs/med_sac.yaml``, ``configs/med_ppo.yaml``) holds the seed, the step
budget, the environment arguments, the randomisation (``task``), the held-out evaluation used
for the learning curve (``curve``) and the algorithm's hyper-parameters; an unknown key is a
``ValueError`` naming the file and the key. One process, one environment (``DummyVecEnv``), torch
on one thread: a run is reproducible by its seed on the same machine.

The run directory gets ``config.yaml`` (the file as read), ``command.txt``, ``progress.csv``
(per curve point: steps, wall time, the training episodes' mean return and success rate since the
last point, and the deterministic policy's success rate and mean |z_hs − z_ref| on held-out
seeds), ``training_curve.png``, ``policy.json``, ``policy_weights.npz`` (numpy inference,
:mod:`agents.med_policy`) and SB3's ``policy.zip`` (for :func:`torch_actor_action` and
continued study; the shipped controller never reads it).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from agents.med_policy import META_FILE, WEIGHTS_FILE, MedActor, actor_layers_from_state, write_weights
from agents.med_task import MedTrainingEnv, check_task
from agents.stop_signals import TrainingStopped, stop_callback, stop_requests

ALGORITHMS = ("sac", "ppo")
TOP_KEYS = {"algorithm", "seed", "total_timesteps", "env", "task", "curve", "hyperparameters"}
CURVE_DEFAULTS = {"every": 5000, "episodes": 40, "seed": 1_000_000}
HYPER_DEFAULTS: dict[str, dict[str, Any]] = {
    "sac": {
        "learning_rate": 3e-4,
        "buffer_size": 200_000,
        "learning_starts": 2000,
        "batch_size": 256,
        "tau": 0.005,
        "gamma": 0.995,
        "train_freq": 1,
        "gradient_steps": 1,
        "net_arch": [64, 64],
    },
    "ppo": {
        "learning_rate": 3e-4,
        "n_steps": 2048,
        "batch_size": 64,
        "n_epochs": 10,
        "gamma": 0.995,
        "gae_lambda": 0.95,
        "clip_range": 0.2,
        "ent_coef": 0.0,
        "net_arch": [64, 64],
    },
}
PROGRESS_FIELDS = (
    "timesteps",
    "wall_s",
    "episodes",
    "train_return",
    "train_success",
    "eval_success",
    "eval_abs_miss_m",
    "eval_return",
)


@dataclasses.dataclass(frozen=True)
class MedRLConfig:
    algorithm: str
    seed: int
    total_timesteps: int
    env: dict[str, Any]
    task: dict[str, Any]
    curve: dict[str, int]
    hyperparameters: dict[str, Any]
    source: str


def load_config(path: str | Path) -> MedRLConfig:
    """Read and check a training config; ``ValueError`` naming the file and the key
    (``FileNotFoundError`` naming a missing file)."""
    from agents.config_checks import check_section
    from agents.ppo_config import read_training_config

    path = Path(path)
    parsed, text = read_training_config(path)
    raw = check_section(str(path), parsed, TOP_KEYS)
    algo = raw.get("algorithm")
    if algo not in ALGORITHMS:
        raise ValueError(f"{path}: algorithm must be one of {ALGORITHMS}, got {algo!r}")
    for key in ("seed", "total_timesteps"):
        v = raw.get(key)
        if isinstance(v, bool) or not isinstance(v, int) or v < (0 if key == "seed" else 1):
            raise ValueError(f"{path}: {key} must be an integer >= {0 if key == 'seed' else 1}, got {v!r}")
    sections = {}
    for key in ("env", "task", "curve", "hyperparameters"):
        v = raw.get(key) or {}
        if not isinstance(v, dict):
            raise ValueError(f"{path}: {key} must be a mapping, got {v!r}")
        sections[key] = v
    task = check_task(sections["task"], where=f"{path}: task")
    bad = sorted(set(sections["curve"]) - set(CURVE_DEFAULTS))
    if bad:
        raise ValueError(f"{path}: curve: unknown key(s) {bad}; valid: {sorted(CURVE_DEFAULTS)}")
    curve = {**CURVE_DEFAULTS, **sections["curve"]}
    for k, v in curve.items():
        if isinstance(v, bool) or not isinstance(v, int) or v < (0 if k == "seed" else 1):
            raise ValueError(f"{path}: curve.{k} must be a positive integer, got {v!r}")
    defaults = HYPER_DEFAULTS[algo]
    bad = sorted(set(sections["hyperparameters"]) - set(defaults))
    if bad:
        raise ValueError(f"{path}: hyperparameters: unknown key(s) {bad} for {algo}; valid: {sorted(defaults)}")
    hyper = {**defaults, **sections["hyperparameters"]}
    if not (
        isinstance(hyper["net_arch"], list)
        and hyper["net_arch"]
        and all(isinstance(n, int) and n > 0 for n in hyper["net_arch"])
    ):
        raise ValueError(f"{path}: hyperparameters.net_arch must be a list of positive integers")
    try:
        MedTrainingEnv(sections["env"], task)  # the environment's own checks, naming the argument
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: env: {exc}") from None
    return MedRLConfig(algo, raw["seed"], raw["total_timesteps"], sections["env"], task, curve, hyper, text)


def evaluate_deterministic(predict, cfg: MedRLConfig, n_episodes: int, seed0: int) -> dict[str, float]:
    """Success rate, mean |miss| and mean return of ``predict(obs) -> action`` on ``n_episodes``
    held-out episodes of the training distribution (seeds ``seed0``, ``seed0 + 1``, ...)."""
    env = MedTrainingEnv(cfg.env, cfg.task)
    succ, miss, ret = [], [], []
    for i in range(n_episodes):
        obs, _ = env.reset(seed=seed0 + i)
        total, done = 0.0, False
        while not done:
            obs, r, done, _, info = env.step(predict(obs))
            total += r
        succ.append(info["success"])
        miss.append(abs(info["miss"]))
        ret.append(total)
    return {"success": float(np.mean(succ)), "abs_miss_m": float(np.mean(miss)), "return": float(np.mean(ret))}


def _make_model(cfg: MedRLConfig, venv: Any) -> Any:
    import torch.nn as nn
    from stable_baselines3 import PPO, SAC

    h = dict(cfg.hyperparameters)
    arch = h.pop("net_arch")
    if cfg.algorithm == "sac":
        return SAC("MlpPolicy", venv, policy_kwargs={"net_arch": arch}, seed=cfg.seed, verbose=0, device="cpu", **h)
    kwargs = {"net_arch": {"pi": arch, "vf": arch}, "activation_fn": nn.Tanh}
    return PPO("MlpPolicy", venv, policy_kwargs=kwargs, seed=cfg.seed, verbose=0, device="cpu", **h)


def torch_actor_action(model: Any, obs: np.ndarray) -> np.ndarray:
    """The SB3 model's deterministic normalised action(s) for observation rows (torch)."""
    a, _ = model.predict(np.atleast_2d(obs).astype(np.float32), deterministic=True)
    return np.asarray(a, dtype=np.float32)


def export_actor(model: Any, algorithm: str, path: str | Path) -> Path:
    state = {k: v.detach().cpu().numpy() for k, v in model.policy.state_dict().items()}
    return write_weights(path, actor_layers_from_state(state, algorithm), algorithm)


def train(config_path: str | Path, out_dir: str | Path, command: str | None = None, quiet: bool = False) -> Path:
    """Train as the config says; write the policy directory ``out_dir``; return it."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import DummyVecEnv

    cfg = load_config(config_path)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)
    set_random_seed(cfg.seed)
    venv = DummyVecEnv([lambda: Monitor(MedTrainingEnv(cfg.env, cfg.task))])
    venv.seed(cfg.seed)
    model = _make_model(cfg, venv)
    # a logger without outputs: SB3's default would make an empty SB3-<date> directory in the
    # system's temporary directory at every run (the curve is progress.csv, written below)
    model.set_logger(Logger(folder=None, output_formats=[]))
    rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    every, n_eval, seed_eval = cfg.curve["every"], cfg.curve["episodes"], cfg.curve["seed"]

    def det(obs: np.ndarray) -> np.ndarray:
        a, _ = model.predict(obs, deterministic=True)
        return a

    class Curve(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.returns: list[float] = []
            self.success: list[bool] = []
            self.episodes = 0
            self.next = every
            self.eval_s = 0.0

        def _on_step(self) -> bool:
            for info in self.locals["infos"]:
                if "episode" in info:
                    self.returns.append(float(info["episode"]["r"]))
                    self.success.append(bool(info.get("success", False)))
                    self.episodes += 1
            if self.num_timesteps >= self.next:
                self.next += every
                self.point()
            return True

        def point(self) -> None:
            te = time.perf_counter()
            ev = evaluate_deterministic(det, cfg, n_eval, seed_eval)
            self.eval_s += time.perf_counter() - te
            row = {
                "timesteps": self.num_timesteps,
                "wall_s": round(time.perf_counter() - t0 - self.eval_s, 2),
                "episodes": self.episodes,
                "train_return": float(np.mean(self.returns)) if self.returns else math.nan,
                "train_success": float(np.mean(self.success)) if self.success else math.nan,
                "eval_success": ev["success"],
                "eval_abs_miss_m": ev["abs_miss_m"],
                "eval_return": ev["return"],
            }
            rows.append(row)
            self.returns, self.success = [], []
            _write_progress(out / "progress.csv", rows)
            if not quiet:
                print(
                    f"{row['timesteps']:>8} steps {row['wall_s']:>7.0f} s  train return {row['train_return']:8.3f}"
                    f"  eval success {row['eval_success']:.2f}  |miss| {100 * row['eval_abs_miss_m']:.2f} cm",
                    flush=True,
                )

    cb = Curve()
    with stop_requests() as stop:  # Ctrl-C / SIGTERM: learn() ends after the step; the policy so far is written
        model.learn(total_timesteps=cfg.total_timesteps, callback=[cb, stop_callback(stop)])
    if not rows or rows[-1]["timesteps"] != model.num_timesteps:
        cb.point()
    wall = time.perf_counter() - t0 - cb.eval_s
    model.save(out / "policy.zip")
    export_actor(model, cfg.algorithm, out / WEIGHTS_FILE)
    (out / "config.yaml").write_text(cfg.source)
    cmd = command or f"python -m agents.med_rl --config {config_path} --out {out_dir}"
    (out / "command.txt").write_text(
        f"{cmd}\n# {model.num_timesteps} environment steps, one environment, {wall:.0f} s training wall time "
        f"(curve evaluations excluded), seed {cfg.seed}, torch {torch.__version__} on 1 thread\n"
    )
    env = MedTrainingEnv(cfg.env, cfg.task)
    meta = {
        "format_version": 1,
        "env_id": "exo_env/MedSwing-v0",
        "algorithm": cfg.algorithm,
        "observation_names": list(env.observation_names),
        "torque_limits": [env.u_lo, env.u_hi],
        "action": "a in [-1, 1]; torque u = u_lo + (a + 1) / 2 * (u_hi - u_lo)",
        "net_arch": cfg.hyperparameters["net_arch"],
        "env": cfg.env,
        "total_timesteps": int(model.num_timesteps),
        "train_wall_s": round(wall, 1),
        "seed": cfg.seed,
    }
    (out / META_FILE).write_text(json.dumps(meta, indent=2) + "\n")
    actor = MedActor.load(out / WEIGHTS_FILE)
    probe = np.stack([env.reset(seed=seed_eval + 10_000 + i)[0] for i in range(64)])
    gap = float(np.max(np.abs(actor.action(probe) - torch_actor_action(model, probe))))
    if gap > 1e-5:
        raise RuntimeError(f"exported actor differs from the torch actor by {gap}")
    plot_curves({cfg.algorithm.upper(): out / "progress.csv"}, out / "training_curve.png")
    if stop.requested:
        raise TrainingStopped(
            stop.signum,
            f"{stop.name}: stopped after {model.num_timesteps} of {cfg.total_timesteps} steps; the policy "
            f"so far and its progress.csv are in {out}",
        )
    return out


def _write_progress(path: Path, rows: list[dict[str, Any]]) -> None:
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=PROGRESS_FIELDS)
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)


def read_progress(path: str | Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in PROGRESS_FIELDS}


def plot_curves(runs: dict[str, str | Path], path: str | Path, title: str = "MedSwing-v0") -> Path:
    """Held-out success rate and mean |miss| against environment steps and wall time, one line per run."""
    from exo_env.figure_io import pyplot, save_figure

    fig, ax = pyplot().subplots(1, 3, figsize=(13, 3.8))
    for label, p in runs.items():
        d = read_progress(p)
        ax[0].plot(d["timesteps"], 100 * d["eval_success"], label=label)
        ax[1].plot(d["timesteps"], 100 * d["eval_abs_miss_m"], label=label)
        ax[2].plot(d["wall_s"], 100 * d["eval_success"], label=label)
    ax[0].set(xlabel="environment steps", ylabel="held-out success (|miss| ≤ 1 cm), %", title=title)
    ax[1].set(xlabel="environment steps", ylabel="held-out mean |z_hs − z_ref|, cm", yscale="log")
    ax[2].set(xlabel="training wall time, s", ylabel="held-out success, %")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend()
    fig.tight_layout()
    return save_figure(fig, path, dpi=110)


def curves_main(argv: list[str]) -> int:
    """``python -m agents.med_rl curves --png PATH LABEL=progress.csv ...``: one figure, several runs."""
    p = argparse.ArgumentParser(prog="python -m agents.med_rl curves", description="Plot learning curves together.")
    p.add_argument("runs", nargs="+", help="LABEL=PATH of a progress.csv")
    p.add_argument("--png", required=True, help="figure to write")
    args = p.parse_args(argv)
    runs = {}
    for item in args.runs:
        label, sep, path = item.partition("=")
        if not sep or not Path(path).is_file():
            p.error(f"{item!r}: expected LABEL=PATH of an existing progress.csv")
        runs[label] = path
    print(f"wrote {plot_curves(runs, args.png)}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["curves"]:
        return curves_main(argv[1:])
    p = argparse.ArgumentParser(prog="python -m agents.med_rl", description="Train SAC or PPO on MedSwing-v0.")
    p.add_argument(
        "--config", required=True, help="training configuration (configs/med_sac.yaml, configs/med_ppo.yaml)"
    )
    p.add_argument("--out", required=True, help="run directory (policy, progress.csv, curve)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--algorithm", choices=ALGORITHMS, help="refuse a config for another algorithm")
    args = p.parse_args(argv)
    cmd = "python -m agents.med_rl " + " ".join(argv)
    try:
        run(args.config, args.out, quiet=args.quiet, algorithm=args.algorithm, command=cmd)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


def run(
    config: str | Path,
    out: str | Path,
    *,
    resume: bool = False,
    quiet: bool = False,
    algorithm: str | None = None,
    command: str | None = None,
) -> Path:
    """``exo train med-sac`` / ``med-ppo`` (the trainer registry's call, ``exo_harness.trainers``):
    :func:`train`, refusing a configuration for another ``algorithm`` (ValueError naming the
    file); MedSwing runs start afresh (``resume`` is refused)."""
    if resume:
        raise ValueError("MedSwing-v0 training runs start afresh (no --resume)")
    if algorithm is not None and algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm must be one of {list(ALGORITHMS)}, got {algorithm!r}")
    if algorithm and load_config(config).algorithm != algorithm:
        raise ValueError(f"{config}: algorithm is {load_config(config).algorithm}, not {algorithm}")
    if command is None:
        command = f"exo train med-{algorithm or load_config(config).algorithm} --config {config} --out {out}"
    return train(config, out, command=command, quiet=quiet)


if __name__ == "__main__":
    raise SystemExit(main())
