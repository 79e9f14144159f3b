"""PPO for KneeExo-v0: training (Stable-Baselines3) and the trained controller.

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

``PPOController`` (name ``"ppo"``) loads a policy directory and decides with a numpy forward
pass of the actor (:class:`agents.mlp_policy.MLPPolicy`: the same float32 arithmetic and argmax
as SB3's ``predict(obs, deterministic=True)``, ≈ 5 times faster than torch for one observation),
so deciding needs no torch: only training does. It reads only JSON and arrays
(``policy_weights.npz`` with ``allow_pickle=False``; without it, ``policy.pth`` inside the zip,
as tensors, which needs torch): no pickle is loaded, so a policy directory from elsewhere
cannot run code. Checkpoints and ``--resume`` do unpickle (SB3's own formats), so
every checkpoint and the final policy get a signed manifest (``NAME.manifest.json``: the
SHA-256 of each file, HMAC-signed with this user account's key, :mod:`agents.manifest`) and
resume loads only files that match one: a run directory written by another account or machine,
by an older version, or altered since, is refused with the file named.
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

from agents.manifest import manifest_path, read_verified, write_manifest
from agents.mlp_policy import (
    WEIGHTS_FILE,
    MLPPolicy,
    actor_layers,
    check_trained_for,
    export_weights,
    file_sha256,
    zip_activation,
    zip_state_dict,
)
from agents.ppo_config import PPOConfig, load_config
from agents.run_files import atomic, write_json
from agents.stop_signals import StopRequest, TrainingStopped, stop_callback, stop_requests

DEFAULT_POLICY_DIR = Path(__file__).resolve().parent / "policies" / "ppo"
# the final policy's files besides vecnormalize.pkl (written for SB3's VecNormalize.load).
# PPOController reads JSON and arrays (no pickles, so a policy directory from elsewhere cannot
# run code): the two JSON files and policy_weights.npz (policy.zip, with torch, if it is absent)
POLICY_FILES = ("policy.zip", WEIGHTS_FILE, "normalization.json", "policy.json")
CONTROLLER_FILES = ("normalization.json", "policy.json")
FORMAT_VERSION = 1
_CKPT = "step_{:012d}"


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


# ------------------------------------------------------------------------------ files
def save_checkpoint(
    model: Any, venv: Any, ckpt_dir: Path, wall_time_s: float = 0.0, cpu_time_s: float | None = None
) -> Path:
    """Model zip, VecNormalize pickle and step-count JSON for ``model.num_timesteps``
    (``wall_time_s``: training time of the run so far [s]; ``cpu_time_s``: the process CPU time
    of the run so far, all threads [s])."""
    ckpt_dir.mkdir(parents=True, exist_ok=True)
    stem = _CKPT.format(int(model.num_timesteps))
    atomic(ckpt_dir / f"{stem}.zip", lambda p: model.save(p))
    atomic(ckpt_dir / f"{stem}.pkl", lambda p: venv.save(p))
    # signed hashes of what resume will unpickle, before the JSON that marks the checkpoint complete
    write_manifest(manifest_path(ckpt_dir / stem), [ckpt_dir / f"{stem}.zip", ckpt_dir / f"{stem}.pkl"])
    write_json(
        ckpt_dir / f"{stem}.json",
        {
            "num_timesteps": int(model.num_timesteps),
            "wall_time_s": float(wall_time_s),
            **({} if cpu_time_s is None else {"cpu_time_s": float(cpu_time_s)}),
            "time": time.time(),
        },
    )
    return ckpt_dir / f"{stem}.zip"


def latest_checkpoint(out_dir: Path) -> tuple[Path, Path, int] | None:
    """(model zip, VecNormalize pickle, steps) of the newest complete checkpoint, or None.
    Its JSON (same stem) also holds the run's wall time so far."""
    best = None
    for js in (out_dir / "checkpoints").glob("step_*.json"):
        if not js.stem[len("step_") :].isdigit():  # step_N.manifest.json
            continue
        try:
            steps = int(json.loads(js.read_text())["num_timesteps"])
        except (ValueError, KeyError, json.JSONDecodeError) as exc:
            raise ValueError(f"{js}: not a checkpoint step file ({exc})") from None
        z, pk = js.with_suffix(".zip"), js.with_suffix(".pkl")
        if z.is_file() and pk.is_file() and (best is None or steps > best[2]):
            best = (z, pk, steps)
    return best


def _load_checkpoint(zip_path: Path, pkl_path: Path, base: Any) -> tuple[Any, Any]:
    """(VecNormalize over ``base``, PPO model) of a checkpoint; both files unpickle, so they are
    read once and checked against the checkpoint's signed manifest first (``UntrustedFileError``,
    a ``ValueError`` naming the file, for anything this account did not write)."""
    import io
    import pickle

    from stable_baselines3 import PPO

    data = read_verified(manifest_path(zip_path.with_suffix("")), [zip_path, pkl_path])
    venv = pickle.loads(data[pkl_path.name])  # what VecNormalize.load does, on the verified bytes
    venv.set_venv(base)
    venv.training, venv.norm_reward = True, True
    model = PPO.load(io.BytesIO(data[zip_path.name]), env=venv, device="cpu")
    return venv, model


# ------------------------------------------------------------------------------ callbacks
# the last training run's time split (``_callbacks``' TimeSplit): rollouts against updates
TIME_SPLIT: dict[str, float] = {}


def _callbacks(
    cfg: PPOConfig,
    venv: Any,
    out_dir: Path,
    total: int,
    progress: bool,
    wall: Callable[[], float],
    cpu: Callable[[], float] | None = None,
    stop: StopRequest | None = None,
) -> list[Any]:
    """Periodic checkpoints (and the simple progress printer); ``wall()``: the run's training
    time [s], ``cpu()``: its process CPU time [s]; ``stop``: ends the run after the step in
    which it was requested."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Checkpoints(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.last = None

        def _on_training_start(self) -> None:
            self.last = self.num_timesteps

        def _on_step(self) -> bool:
            if self.num_timesteps - self.last >= cfg.checkpoint_every:
                save_checkpoint(self.model, venv, out_dir / "checkpoints", wall(), None if cpu is None else cpu())
                self.last = self.num_timesteps
            return True

    class TimeSplit(BaseCallback):
        """Where the training time goes: collecting rollouts (stepping the environments, the
        policy's forward passes, normalisation) against the PPO updates in between, as wall and
        process CPU time [s] (``TIME_SPLIT``, written into policy.json)."""

        def _on_training_start(self) -> None:
            TIME_SPLIT.clear()
            TIME_SPLIT.update(dict.fromkeys(("rollout_wall_s", "rollout_cpu_s", "update_wall_s", "update_cpu_s"), 0.0))
            self.mark = None  # (wall, cpu) at the end of the last rollout

        def _on_rollout_start(self) -> None:
            now = (time.perf_counter(), time.process_time())
            if self.mark is not None:
                TIME_SPLIT["update_wall_s"] += now[0] - self.mark[0]
                TIME_SPLIT["update_cpu_s"] += now[1] - self.mark[1]
            self.start = now

        def _on_rollout_end(self) -> None:
            self.mark = (time.perf_counter(), time.process_time())
            TIME_SPLIT["rollout_wall_s"] += self.mark[0] - self.start[0]
            TIME_SPLIT["rollout_cpu_s"] += self.mark[1] - self.start[1]

        def _on_step(self) -> bool:
            return True

        def _on_training_end(self) -> None:  # the last update follows the last rollout
            if self.mark is not None:
                TIME_SPLIT["update_wall_s"] += time.perf_counter() - self.mark[0]
                TIME_SPLIT["update_cpu_s"] += time.process_time() - self.mark[1]

    class Progress(BaseCallback):
        """One line every ~5 % of the run (when tqdm + rich are not both available)."""

        def _on_training_start(self) -> None:
            self.t0, self.next = time.perf_counter(), 0.05

        def _on_step(self) -> bool:
            frac = self.num_timesteps / total
            if frac >= self.next or self.num_timesteps >= total:
                elapsed = time.perf_counter() - self.t0
                print(
                    f"  {100 * min(frac, 1):5.1f} %  {self.num_timesteps}/{total} steps  ({elapsed:.0f} s)", flush=True
                )
                while self.next <= frac:
                    self.next += 0.05
            return True

    out = [Checkpoints(), TimeSplit()] + ([stop_callback(stop)] if stop is not None else [])
    if progress and not _rich_progress_available():
        out.append(Progress())
    return out


def _rich_progress_available() -> bool:
    try:
        import rich  # noqa: F401
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


def _logger_formats(progress: bool = True) -> list[str]:
    """SB3's log outputs: the CSV log always, its stdout table only with progress output."""
    formats = ["csv", "stdout"] if progress else ["csv"]
    try:
        import tensorboard  # noqa: F401
    except ImportError:
        return formats
    return formats + ["tensorboard"]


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
                    callback=_callbacks(cfg, venv, out, cfg.total_timesteps, progress, wall, cpu, stop)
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


def _reward_curve(run_dir: Path) -> tuple[list[int], list[float]]:
    """(timesteps, episode reward mean) from a run's CSV logs (all resumed parts)."""
    import csv

    points: dict[int, float] = {}
    for f in sorted(run_dir.glob("progress*.csv")):
        with open(f, newline="") as fh:
            for row in csv.DictReader(fh):
                t, r = row.get("time/total_timesteps", ""), row.get("rollout/ep_rew_mean", "")
                if t and r:
                    points[int(float(t))] = float(r)
    if not points:
        raise ValueError(f"{run_dir}: no logged episode rewards (rollout/ep_rew_mean) yet")
    ts = sorted(points)
    return ts, [points[t] for t in ts]


def plot_training_curves(runs: dict[str, str | Path], path: str | Path, title: str = "PPO on KneeExo-v0") -> Path:
    """One PNG with the episode reward mean vs timesteps of each run (label -> run directory)."""
    from exo_env.figure_io import pyplot, save_figure

    fig, ax = pyplot().subplots(figsize=(6, 3.5))
    for label, run_dir in runs.items():
        ts, rewards = _reward_curve(Path(run_dir))
        ax.plot(ts, rewards, marker="." if len(ts) < 50 else None, label=label)
    ax.set_xlabel("timesteps")
    ax.set_ylabel("episode reward (mean, symlog)")
    # early episodes end at the angle bound and are charged its cost for every remaining step:
    # a linear axis would hide the later progress
    ax.set_yscale("symlog", linthresh=100.0)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if len(runs) > 1:
        ax.legend()
    fig.tight_layout()
    return save_figure(fig, path, dpi=120)


def training_curve(out_dir: str | Path) -> Path:
    """``training_curve.png``: episode reward mean vs timesteps from the run's CSV logs."""
    out = Path(out_dir)
    return plot_training_curves({"": out}, out / "training_curve.png")


# ------------------------------------------------------------------------------ controller
def _action_logits(policy: Any, obs: np.ndarray) -> Any:
    """The action logits of an SB3 actor-critic policy for one observation (no autograd)."""
    import torch

    with torch.no_grad():
        x = torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0)
        latent = policy.mlp_extractor.forward_actor(policy.extract_features(x, policy.pi_features_extractor))
        return policy.action_net(latent)[0]


def deterministic_action(policy: Any, obs: np.ndarray, sizes: list[int] | None) -> Any:
    """``predict(obs, deterministic=True)``'s action straight from an SB3 actor-critic policy's
    actor modules (the policy in eval mode; no autograd, argmax of the action logits): an index
    for ``Discrete`` (``sizes`` None), one index per sub-space of ``MultiDiscrete(sizes)``."""
    import torch

    logits = _action_logits(policy, obs)
    if sizes is None:
        return int(logits.argmax())
    return np.array([int(part.argmax()) for part in torch.split(logits, sizes)], dtype=np.int64)


def sampled_action(policy: Any, obs: np.ndarray, sizes: list[int] | None, generator: Any) -> Any:
    """An action drawn from the policy's distribution, as PPO acts while it trains (layout as
    ``deterministic_action``); ``generator`` is a ``torch.Generator`` (reproducible draws)."""
    import torch

    logits = _action_logits(policy, obs)
    parts = [logits] if sizes is None else torch.split(logits, sizes)
    draws = [int(torch.multinomial(torch.softmax(q, -1), 1, generator=generator)) for q in parts]
    return draws[0] if sizes is None else np.array(draws, dtype=np.int64)


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a JSON object")
    return data


def _action_sizes(meta: dict[str, Any], where: Path) -> list[int] | None:
    """None for force-level actions (Discrete), else the MultiDiscrete sub-space sizes."""
    kind = meta["action_space"]
    if kind == "force-levels":
        return None
    if kind == "multidiscrete":
        return [int(meta["n_rails"])] * 4
    raise ValueError(f"{where}: unknown action_space {kind!r}")


def _n_logits(meta: dict[str, Any]) -> int:
    if meta["action_space"] == "force-levels":
        return len(meta["force_level_commands"])
    return 4 * int(meta["n_rails"])


def _wrong_weights(path: Path, n_obs: int, meta: dict[str, Any], detail: str) -> ValueError:
    return ValueError(
        f"{path}: not the weights of a {meta['net_arch']} policy over {n_obs} observations and "
        f"{meta['action_space']} actions as policy.json describes ({detail})"
    )


def load_actor(policy_dir: Path, n_obs: int, meta: dict[str, Any]) -> MLPPolicy:
    """The actor of a policy directory as arrays: ``policy_weights.npz`` (no torch needed; it must
    come from the directory's ``policy.zip`` when that is there too: recorded SHA-256), else the
    tensors of ``policy.zip`` (``torch.load(weights_only=True)``; ImportError without torch).
    Checked against ``policy.json`` (observations, hidden layers, actions), the file named."""
    sizes = _action_sizes(meta, policy_dir / "policy.json")
    npz, zip_path = policy_dir / WEIGHTS_FILE, policy_dir / "policy.zip"
    if npz.is_file():
        source = npz
        actor = MLPPolicy.load(npz, sizes)
        if zip_path.is_file() and actor.source_sha256 and actor.source_sha256 != file_sha256(zip_path):
            raise ValueError(
                f"{npz}: exported from another policy.zip than {zip_path} (SHA-256 differs); "
                f"export it again: python -m agents.mlp_policy {policy_dir}"
            )
    else:
        source = zip_path
        try:
            import torch  # noqa: F401
        except ImportError:
            raise ImportError(
                f"{policy_dir} has no {WEIGHTS_FILE}, and reading policy.zip needs torch (the RL "
                f"extras); or export it where torch is installed: python -m agents.mlp_policy "
                f"{policy_dir}"
            ) from None
        try:
            actor = MLPPolicy(
                actor_layers(zip_state_dict(zip_path), len(meta["net_arch"])),
                sizes,
                zip_activation(zip_path),
                where=str(zip_path),
            )
        except (KeyError, ValueError) as exc:
            raise _wrong_weights(zip_path, n_obs, meta, str(exc).splitlines()[0]) from None
    want = ([int(k) for k in meta["net_arch"]], n_obs, _n_logits(meta))
    got = (actor.net_arch, actor.n_obs, actor.n_logits)
    if got != want:
        raise _wrong_weights(source, n_obs, meta, f"found hidden layers {got[0]}, {got[1]} inputs, {got[2]} logits")
    return actor


def _load_policy_network(zip_path: Path, n_obs: int, meta: dict[str, Any]) -> Any:
    """SB3's actor-critic network (torch) described by ``policy.json`` with the weights of
    ``policy.zip``'s ``policy.pth``, read as tensors only (``torch.load(weights_only=True)``):
    unlike ``PPO.load``, nothing in the zip is unpickled. For comparisons with the numpy actor
    (tests, ``python -m tools.bench train``); ``PPOController`` does not need it."""
    import torch
    from gymnasium import spaces
    from stable_baselines3.common.policies import ActorCriticPolicy

    sizes = _action_sizes(meta, zip_path.parent / "policy.json")
    action_space: Any = spaces.Discrete(_n_logits(meta)) if sizes is None else spaces.MultiDiscrete(sizes)
    obs_space = spaces.Box(-np.inf, np.inf, shape=(n_obs,), dtype=np.float32)
    policy = ActorCriticPolicy(
        obs_space, action_space, lr_schedule=lambda _: 0.0, net_arch=[int(k) for k in meta["net_arch"]]
    )
    state = {k: torch.as_tensor(v) for k, v in zip_state_dict(zip_path).items()}
    try:
        policy.load_state_dict(state)
    except RuntimeError as exc:
        raise _wrong_weights(zip_path, n_obs, meta, str(exc).splitlines()[0]) from None
    policy.set_training_mode(False)
    return policy


class PPOController:
    """A trained PPO policy as a controller (``name = "ppo"``).

    ``policy_dir`` holds ``policy_weights.npz`` (or ``policy.zip``, read with torch),
    ``normalization.json`` and ``policy.json`` as written by :func:`train` (default
    ``agents/policies/ppo``); nothing is unpickled and torch is not needed when the npz is there.
    ``reset`` checks that the environment's observation names and number of rails are those the
    policy was trained on (``ValueError`` naming the mismatch). ``act`` normalises the
    observation with the saved statistics (not updated), takes the argmax of the actor's logits
    (numpy forward pass, ``agents.mlp_policy``) and returns the 4 rail indices.
    ``required_preview_steps`` is the trained environment's ``preview_steps`` and
    ``required_env_options`` its ``preview_torque`` (the harness builds its environment with them).
    """

    name = "ppo"

    def __init__(self, policy_dir: str | Path | None = None) -> None:
        d = Path(policy_dir) if policy_dir is not None else DEFAULT_POLICY_DIR
        missing = [f for f in CONTROLLER_FILES if not (d / f).is_file()]
        if not ((d / WEIGHTS_FILE).is_file() or (d / "policy.zip").is_file()):
            missing.append(f"{WEIGHTS_FILE} (or policy.zip)")
        if missing:
            raise FileNotFoundError(
                f"PPO policy directory {d} lacks {', '.join(missing)}; train a policy with "
                "exo train ppo --config configs/ppo.yaml --out OUT_DIR and pass policy_dir=OUT_DIR "
                f"(or copy {', '.join(POLICY_FILES)} into {d})"
            )
        self.policy_dir = d
        self.meta = _read_json(d / "policy.json")
        for key in ("observation_names", "n_rails", "action_space", "force_level_commands", "net_arch"):
            if key not in self.meta:
                raise ValueError(f"{d / 'policy.json'}: missing key '{key}'")
        n_obs = len(self.meta["observation_names"])
        stats = _read_json(d / "normalization.json")
        try:
            self._obs_mean = np.asarray(stats["obs_mean"], dtype=np.float64)
            self._obs_std = np.sqrt(np.asarray(stats["obs_var"], dtype=np.float64) + float(stats["epsilon"]))
            self._clip = float(stats["clip_obs"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(
                f"{d / 'normalization.json'}: needs obs_mean, obs_var, epsilon, clip_obs ({exc})"
            ) from None
        if (
            self._obs_mean.shape != (n_obs,)
            or self._obs_std.shape != (n_obs,)
            or not np.all(np.isfinite(self._obs_std))
        ):
            raise ValueError(f"{d / 'normalization.json'}: statistics of {n_obs} observations expected")
        self.actor = load_actor(d, n_obs, self.meta)
        # the harness builds the environment with at least this reference preview
        self.required_preview_steps = int(self.meta.get("env_kwargs", {}).get("preview_steps", 2))
        # and with the reference torque preview if the policy was trained with it
        torque = bool(self.meta.get("env_kwargs", {}).get("preview_torque", False))
        self.required_env_options = {"preview_torque": True} if torque else {}
        self._commands = np.asarray(self.meta["force_level_commands"], dtype=np.int64)
        self._force_levels = self.meta["action_space"] == "force-levels"
        self._sizes = self.actor.sizes

    def reset(self, seed: int | None, description: Any) -> None:
        check_trained_for(
            f"PPO policy {self.policy_dir}", self.meta["observation_names"], self.meta["n_rails"], description
        )
        if self._force_levels and not np.array_equal(description.force_levels.commands, self._commands):
            raise ValueError(
                f"PPO policy {self.policy_dir}: the environment's force levels differ from the "
                "force_level_commands the policy was trained with"
            )

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """The observation as the policy saw it in training (VecNormalize, frozen statistics)."""
        return np.clip((np.asarray(obs, dtype=np.float64) - self._obs_mean) / self._obs_std, -self._clip, self._clip)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self._command(self.actor.deterministic(self.normalize(obs)))

    def sample(self, obs: np.ndarray, generator: Any) -> np.ndarray:
        """A valve command drawn from the policy's distribution, as during training (``act``
        takes its argmax); ``generator``: a ``numpy.random.Generator`` (numpy's draw) or a
        ``torch.Generator`` (torch's multinomial on the same probabilities)."""
        x = self.normalize(obs)
        if isinstance(generator, np.random.Generator):
            return self._command(self.actor.sample(x, generator))
        import torch

        draws = [
            int(torch.multinomial(torch.as_tensor(p), 1, generator=generator)) for p in self.actor.probabilities(x)
        ]
        return self._command(draws[0] if self._sizes is None else np.array(draws, dtype=np.int64))

    def _command(self, action: Any) -> np.ndarray:
        return self._commands[action].copy() if self._sizes is None else action


GAITS_POLICY_DIR = DEFAULT_POLICY_DIR.with_name("ppo-gaits")


class PPOGaitsController(PPOController):
    """The PPO policy trained on the gait library's train split (``name = "ppo-gaits"``;
    ``configs/ppo_gaits_pt_w5.yaml`` continued by ``configs/ppo_gaits_pt_w5_polish.yaml``, default
    ``agents/policies/ppo-gaits``): every training episode
    walked one of the train walkers with that walker's leg and contact model. Decides as
    :class:`PPOController` does."""

    name = "ppo-gaits"

    def __init__(self, policy_dir: str | Path | None = None) -> None:
        super().__init__(GAITS_POLICY_DIR if policy_dir is None else policy_dir)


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
