"""PPO for KneeExo-v0: the training (Stable-Baselines3).

``train(config, out_dir)`` trains ``PPO("MlpPolicy")`` on
``VecNormalize(VecMonitor(KneeExoVecEnv(...)))`` (observation and reward normalisation; the
statistics are saved with the model). A run directory holds:

* ``config.yaml`` (the exact configuration), ``command.txt`` (the command line);
* ``checkpoints/step_NNNNNNNNNNNN.{zip,pkl,manifest.json,json}`` every ``checkpoint_every``
  steps and on Ctrl-C or SIGTERM, after the current step (model, VecNormalize statistics,
  their signed SHA-256 manifest, step count; each written to a temporary file and renamed,
  the JSON last, so a checkpoint with a JSON is complete);
* ``progress*.csv`` (SB3's logger; a resumed run moves the previous one aside), ``training_curve.png``;
* at the end ``policy.zip``, ``policy_weights.npz`` (the actor's matrices as plain arrays,
  :mod:`agents.mlp_policy`), ``normalization.json``, ``policy.json`` (what ``PPOController``
  loads), ``vecnormalize.pkl`` (the same statistics for SB3's ``VecNormalize.load``) and
  ``policy.manifest.json`` (their signed SHA-256).

With a ``demonstrations`` section in the configuration the run first learns from an expert
(:mod:`agents.bc`: demonstrations, cloning into the actor, ``bc_only/`` the clone as a policy
directory, the value network pretrained with the actor frozen), then PPO fine-tunes; policy.json
holds the time of every stage (``stages``; the PPO stages count every part of a resumed run: the
run's wall time since PPO began, which ``pretrain.json`` records as ``ppo_start_wall_s``).

The training's parts are their own modules: the configuration (:mod:`agents.ppo_config`), the
callbacks (:mod:`agents.ppo_callbacks`), the checkpoints and resume (:mod:`agents.ppo_checkpoints`:
they unpickle SB3's own formats, so every checkpoint and the final policy get a signed manifest,
:mod:`agents.manifest`, and resume loads only files that match one), the curves
(:mod:`agents.ppo_curves`) and the export to numpy weights (:mod:`agents.mlp_policy`); the trained
policy decides through :mod:`agents.ppo_controller` (``PPOController``, no torch, no pickle).
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from agents.manifest import manifest_path, write_manifest
from agents.mlp_policy import WEIGHTS_FILE, export_weights
from agents.ppo_callbacks import TIME_SPLIT, _callbacks, _logger_formats, _rich_progress_available
from agents.ppo_checkpoints import _load_checkpoint, latest_checkpoint, save_checkpoint
from agents.ppo_config import PPOConfig, load_config
from agents.ppo_controller import FORMAT_VERSION, POLICY_FILES
from agents.ppo_curves import training_curve
from agents.run_files import atomic, write_json
from agents.stop_signals import TrainingStopped, stop_requests


# ------------------------------------------------------------------------------ environment
def make_vec_env(cfg: PPOConfig, seed: int) -> Any:
    """``VecMonitor(KneeExoVecEnv)`` (with force-level actions if configured), seeded with ``seed``
    (sub-environment i: seed + i), without the physics infos (training does not read them)."""
    from stable_baselines3.common.vec_env import VecMonitor

    from agents.vec_actions import VecForceLevelActions
    from exo_env.vector import KneeExoVecEnv

    venv: Any = KneeExoVecEnv(cfg.n_envs, n_threads=cfg.n_threads, full_info=False, **cfg.env)
    if cfg.action_space == "force-levels":
        venv = VecForceLevelActions(venv)
    venv = VecMonitor(venv)
    venv.seed(seed)
    return venv


def _base_env(venv: Any) -> Any:
    while hasattr(venv, "venv"):
        venv = venv.venv
    return venv


# ------------------------------------------------------------------------------ training
# may change when a run is resumed: its length, and the step size from the resumed step on (the
# schedule is a function of the run's step count, so a resumed run continues on the new one: e.g.
# a decay to 0 over steps added to a run trained at a constant step size)
RESUMABLE_KEYS = ("total_timesteps", "checkpoint_every", "ppo.learning_rate", "ppo.learning_rate_final")


class LinearStepSize:
    """A step size falling linearly from ``start`` at step 0 to ``end`` at the run's last step, as
    SB3 calls a schedule: with the progress remaining, 1 - steps / total_timesteps. A module-level
    class (not a closure) so that SB3's model file stores it by reference."""

    def __init__(self, start: float, end: float) -> None:
        self.start, self.end = float(start), float(end)

    def __call__(self, progress_remaining: float) -> float:
        return self.end + (self.start - self.end) * min(max(float(progress_remaining), 0.0), 1.0)


def step_size_schedule(ppo: dict[str, Any]) -> float | LinearStepSize:
    """SB3's ``learning_rate`` argument of a config's ``ppo`` section: the constant
    ``learning_rate``, or with ``learning_rate_final`` the line from it at step 0 to
    ``learning_rate_final`` at ``total_timesteps``."""
    if ppo["learning_rate_final"] is None:
        return ppo["learning_rate"]
    return LinearStepSize(ppo["learning_rate"], ppo["learning_rate_final"])


def _changed_keys(a: PPOConfig, b: PPOConfig) -> list[str]:
    """Configuration keys (other than ``RESUMABLE_KEYS``) whose values differ."""
    skip = set(RESUMABLE_KEYS) | {"source", "path"}
    out = []
    for name in PPOConfig.__dataclass_fields__:
        if name in skip:
            continue
        va, vb = getattr(a, name), getattr(b, name)
        if isinstance(va, dict) and isinstance(vb, dict):
            keys = [f"{name}.{k}" for k in sorted(set(va) | set(vb)) if va.get(k) != vb.get(k)]
            out += [k for k in keys if k not in skip]
        elif va != vb:
            out.append(name)
    return out


def train(
    config_path: str | Path,
    out_dir: str | Path,
    resume: bool = False,
    progress: bool = True,
    make_controller: Callable[..., Any] | None = None,
) -> Path:
    """Train PPO as configured in ``config_path`` into ``out_dir``; returns the policy directory.

    ``resume=True`` continues the run in ``out_dir`` from its latest checkpoint (the same
    configuration is required, except ``RESUMABLE_KEYS``: the length and the step size;
    ``total_timesteps`` counts the whole run, from its start). A fresh run refuses a
    directory that already holds checkpoints. ``make_controller(name, **params)`` builds the
    expert of a configuration with a ``demonstrations`` section (``exo train ppo`` passes the
    harness's registry; the expert's name is checked with it before anything is built).
    """
    from exo_env.outdir import check_writable_dir

    c0 = time.process_time()  # the CPU time counts from here: building the environments is part of it
    cfg = load_config(config_path)
    make_expert = _expert_factory(cfg, config_path, make_controller)
    out = Path(out_dir)
    if resume and not out.is_dir():
        raise FileNotFoundError(f"{out}: no run directory to resume (train without resume first)")
    check_writable_dir(out)  # before anything is built: an unwritable run directory fails at once
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecNormalize

    ckpt = latest_checkpoint(out) if out.is_dir() else None
    saved_cfg = out / "config.yaml"
    if resume:
        if ckpt is None:
            raise FileNotFoundError(f"{out}: no complete checkpoint to resume from (train without resume first)")
        if saved_cfg.is_file():
            changed = _changed_keys(load_config(saved_cfg), cfg)
            if changed:
                raise ValueError(
                    f"{config_path}: {', '.join(changed)} differ(s) from the run's configuration "
                    f"{saved_cfg}; a resumed run must use the same configuration (only "
                    f"{', '.join(RESUMABLE_KEYS)} may change)"
                )
    elif ckpt is not None:
        raise FileExistsError(f"{out}: already holds checkpoints; resume the run or choose another directory")
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(config_path, saved_cfg)  # the exact configuration of the latest part of the run
    with open(out / "command.txt", "a") as f:
        f.write(
            shlex.join(sys.argv)
            + (f"   # resume=True, config {config_path}" if resume else f"   # config {config_path}")
            + "\n"
        )

    if cfg.torch_threads is not None:
        import torch

        torch.set_num_threads(cfg.torch_threads)
    start = ckpt[2] if resume and ckpt else 0
    set_random_seed(cfg.seed + start)
    base = make_vec_env(cfg, cfg.seed + start)  # a resumed run continues with fresh episodes
    if resume:
        venv, model = _load_checkpoint(ckpt[0], ckpt[1], base)
        model.learning_rate = step_size_schedule(cfg.ppo)  # this configuration's, which may differ
        model._setup_lr_schedule()
    else:
        venv = VecNormalize(
            base,
            norm_obs=True,
            norm_reward=True,
            gamma=cfg.ppo["gamma"],
            clip_obs=cfg.normalize["clip_obs"],
            clip_reward=cfg.normalize["clip_reward"],
        )
        p = dict(cfg.ppo)
        arch = p.pop("net_arch")
        del p["learning_rate_final"]
        p["learning_rate"] = step_size_schedule(cfg.ppo)
        model = PPO(
            "MlpPolicy", venv, seed=cfg.seed, device="cpu", policy_kwargs={"net_arch": list(arch)}, verbose=0, **p
        )

    # keep earlier CSV logs of the run (SB3's CSV logger overwrites progress.csv)
    if (out / "progress.csv").is_file():
        os.replace(out / "progress.csv", out / f"progress_until_{start:012d}.csv")
    model.set_logger(configure(str(out), _logger_formats(progress)))

    remaining = cfg.total_timesteps - int(model.num_timesteps)
    saved = json.loads(ckpt[0].with_suffix(".json").read_text()) if resume else {}
    wall0, cpu0 = saved.get("wall_time_s", 0.0), saved.get("cpu_time_s", 0.0)
    t0 = time.perf_counter()

    def wall() -> float:
        return wall0 + time.perf_counter() - t0

    def cpu() -> float:  # CPU time of every thread of this process (numba's and torch's included)
        return cpu0 + time.process_time() - c0

    stages: dict[str, float] = {}  # learning from demonstrations: the time of every stage [s]
    callbacks_extra: list[Any] = []
    ppo_start_s = 0.0  # the run's wall time when PPO began (after the pretraining), over all its parts
    if cfg.demonstrations is not None:
        from agents.bc import PRETRAIN_FILE, actor_freeze, pretrain, update_pretrain_record

        if not resume:
            pretrain(
                cfg,
                model,
                venv,
                out,
                lambda m, v, d: (d.mkdir(parents=True, exist_ok=True), _write_policy(cfg, m, v, d, wall(), cpu())),
                make_expert,
                progress,
            )
            update_pretrain_record(out, ppo_start_wall_s=round(wall(), 2))
        record = json.loads((out / PRETRAIN_FILE).read_text()) if (out / PRETRAIN_FILE).is_file() else {}
        stages.update(record.get("time_split", {}))
        # a run pretrained before the start was recorded: its PPO time counts from this part
        ppo_start_s = record.get("ppo_start_wall_s", wall())
        if cfg.bc["value_pretrain_steps"] > 0:
            callbacks_extra.append(actor_freeze(cfg.bc["value_pretrain_steps"], stages, wall, ppo_start_s, out))

    if remaining > 0:
        rich = progress and _rich_progress_available()
        resume_hint = f"continue with: exo train ppo --config {config_path} --out {out} --resume"
        try:
            # Ctrl-C / SIGTERM: learn() ends after the current step (stop_signals), then the checkpoint
            with warnings.catch_warnings(), stop_requests() as stop:
                warnings.filterwarnings("ignore", message="rich is experimental")  # tqdm's note on its rich bar
                model.learn(
                    remaining,
                    callback=_callbacks(cfg, venv, out, cfg.total_timesteps, progress and not rich, wall, cpu, stop)
                    + callbacks_extra,
                    reset_num_timesteps=not resume,
                    progress_bar=rich,
                )
        except KeyboardInterrupt:  # a second signal: at once
            path = save_checkpoint(model, venv, out / "checkpoints", wall(), cpu())
            print(f"interrupted: checkpoint {path} written; {resume_hint}", file=sys.stderr)
            raise
        path = save_checkpoint(model, venv, out / "checkpoints", wall(), cpu())
        if stop.requested:
            venv.close()
            raise TrainingStopped(
                stop.signum,
                f"{stop.name}: stopped after {model.num_timesteps} of {cfg.total_timesteps} steps; checkpoint "
                f"{path} written, the log in {out / 'progress.csv'}; {resume_hint}",
            )
    if cfg.demonstrations is not None:
        # value pretraining + fine-tuning, every part of a resumed run
        stages["ppo_wall_s"] = round(wall() - ppo_start_s, 2)
        if "value_pretrain_wall_s" in stages:
            stages["fine_tune_wall_s"] = round(stages["ppo_wall_s"] - stages["value_pretrain_wall_s"], 2)
    _write_policy(cfg, model, venv, out, wall(), cpu(), stages or None)
    venv.close()
    try:
        training_curve(out)
    except ValueError as exc:  # too short a run for a curve: the policy is still complete
        print(f"no training curve: {exc}", file=sys.stderr)
    return out


def _write_policy(
    cfg: PPOConfig,
    model: Any,
    venv: Any,
    out: Path,
    wall_s: float,
    cpu_s: float | None = None,
    stages: dict[str, float] | None = None,
) -> None:
    env = _base_env(venv).envs[0]
    meta = {
        "format_version": FORMAT_VERSION,
        "observation_names": list(env.observation_names),
        "n_rails": int(env.hydraulics.n_rails),
        "action_space": cfg.action_space,
        "force_level_commands": env.plant.levels.commands.astype(int).tolist(),
        "env_kwargs": cfg.env,
        "normalize": cfg.normalize,
        "net_arch": cfg.ppo["net_arch"],
        "config_sha256": cfg.sha256,
        "num_timesteps": int(model.num_timesteps),
        "wall_time_s": float(wall_s),  # training time of the whole run (all resumed parts)
        **({} if cpu_s is None else {"cpu_time_s": float(cpu_s)}),  # its process CPU time, all threads
        # this part of the run: collecting rollouts (env steps, policy forward passes) vs PPO updates
        **({"time_split": {k: round(v, 2) for k, v in TIME_SPLIT.items()}} if TIME_SPLIT else {}),
        # learning from demonstrations: demonstrations, cloning, value pretraining, fine-tuning [s]
        **({"stages": stages} if stages else {}),
        "seed": cfg.seed,
    }
    atomic(out / "policy.zip", lambda p: model.save(p))
    export_weights(out / "policy.zip", out / WEIGHTS_FILE, n_hidden=len(cfg.ppo["net_arch"]))  # deciding without torch
    atomic(out / "vecnormalize.pkl", lambda p: venv.save(p))
    write_json(out / "normalization.json", normalization_stats(venv))
    write_json(out / "policy.json", meta)
    # for whoever loads policy.zip with PPO.load or vecnormalize.pkl (both unpickle):
    # agents.manifest.verify_manifest(DIR / "policy.manifest.json", [files]) first
    write_manifest(manifest_path(out / "policy"), [out / f for f in (*POLICY_FILES, "vecnormalize.pkl")])


def normalization_stats(vec_normalize: Any) -> dict[str, Any]:
    """The observation statistics of a ``VecNormalize`` as plain numbers (``normalization.json``):
    the policy sees ``clip((obs - obs_mean) / sqrt(obs_var + epsilon), ±clip_obs)``."""
    return {
        "obs_mean": np.asarray(vec_normalize.obs_rms.mean, dtype=float).tolist(),
        "obs_var": np.asarray(vec_normalize.obs_rms.var, dtype=float).tolist(),
        "epsilon": float(vec_normalize.epsilon),
        "clip_obs": float(vec_normalize.clip_obs),
    }


# ------------------------------------------------------------------------------ command line
def main(argv: list[str] | None = None) -> int:
    """``exo train ppo --config configs/ppo.yaml --out DIR [--resume] [--quiet]``."""
    import argparse

    from agents.manifest import RESUME_HELP, SAFETY_NOTE

    p = argparse.ArgumentParser(prog="exo train ppo", description="Train a PPO policy for KneeExo-v0. " + SAFETY_NOTE)
    p.add_argument("--config", default="configs/ppo.yaml", help="training configuration (YAML)")
    p.add_argument("--out", required=True, help="run directory (checkpoints, logs, the final policy)")
    p.add_argument("--resume", action="store_true", help=RESUME_HELP)
    p.add_argument("--quiet", action="store_true", help="no progress output")
    args = p.parse_args(argv)
    run(args.config, args.out, resume=args.resume, quiet=args.quiet)
    return 0


def _expert_factory(cfg: Any, config_path: str | Path, make_controller: Callable[..., Any] | None) -> Any:
    """``make_expert()`` for the ``demonstrations`` section (None without one); the expert is
    built once here, so that an unknown name or parameter fails before the run starts."""
    if cfg.demonstrations is None:
        return None
    name, params = cfg.demonstrations["expert"], dict(cfg.demonstrations["expert_params"])
    if make_controller is None:
        raise ValueError(
            f"{config_path}: demonstrations need a factory of the expert {name!r} (make_controller=; "
            "exo train ppo passes the harness's controller registry)"
        )
    try:
        make_controller(name, **params)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{config_path}: demonstrations.expert: {exc}") from None
    return lambda: make_controller(name, **params)


def run(
    config: str | Path,
    out: str | Path,
    *,
    resume: bool = False,
    quiet: bool = False,
    make_controller: Callable[..., Any] | None = None,
) -> Path:
    """``exo train ppo`` (the trainer registry's call, ``exo_harness.trainers``): :func:`train`,
    then a line naming what it wrote; returns the policy directory."""
    policy = train(config, out, resume=resume, progress=not quiet, make_controller=make_controller)
    print(
        f"wrote {policy / 'policy.zip'}, {WEIGHTS_FILE}, normalization.json, policy.json, vecnormalize.pkl; "
        f"evaluate with PPOController(policy_dir={str(policy)!r})"
    )
    return policy


if __name__ == "__main__":
    raise SystemExit(main())
