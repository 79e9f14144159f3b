"""The PPO training configuration (``configs/ppo.yaml``): load, validate, hash.

Every key is checked on load; an unknown key or a value of the wrong kind raises ``ValueError``
naming the file and the key.
"""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import math
from pathlib import Path
from typing import Any

from agents.config_checks import check_int, check_number, check_section

ACTION_SPACES = ("multidiscrete", "force-levels")

# the valid keys of each section, with their defaults (None in REQUIRED_TOP: must be given)
TOP_KEYS = {
    "seed",
    "n_envs",
    "n_threads",
    "torch_threads",
    "action_space",
    "total_timesteps",
    "checkpoint_every",
    "env",
    "normalize",
    "ppo",
    "demonstrations",  # learning from demonstrations (agents.bc_config): the expert's data ...
    "bc",  # ... and the cloning before PPO fine-tunes
}
NORMALIZE_DEFAULTS = {"clip_obs": 10.0, "clip_reward": 10.0}
PPO_DEFAULTS: dict[str, Any] = {
    "n_steps": 256,
    "batch_size": 512,
    "n_epochs": 10,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "learning_rate": 3e-4,
    "learning_rate_final": None,  # None: constant learning_rate; a number: linear decay to it at the last step
    "clip_range": 0.2,
    "ent_coef": 0.01,
    "net_arch": [64, 64],
}
# KneeExoEnv arguments that a training config may not set (not plain data / not for training)
_ENV_EXCLUDED = {"render_mode"}


@dataclasses.dataclass(frozen=True)
class PPOConfig:
    """A validated training configuration (see ``configs/ppo.yaml`` for the meaning of each key;
    ``ppo.learning_rate_final``, not set there: a linear decay of the step size from
    ``learning_rate`` at step 0 to it at ``total_timesteps``, constant when null)."""

    seed: int
    n_envs: int
    n_threads: int | None
    action_space: str
    total_timesteps: int
    checkpoint_every: int
    env: dict[str, Any]
    normalize: dict[str, float]
    ppo: dict[str, Any]
    source: str  # the file's text, exactly as read
    path: str
    torch_threads: int | None = None  # torch's intra-op threads in training (None: torch's default)
    demonstrations: dict[str, Any] | None = None  # None: PPO from scratch; else agents.bc_config
    bc: dict[str, Any] | None = None  # the cloning settings (with demonstrations)

    @property
    def sha256(self) -> str:
        """Hash of the configuration file's text (identifies the run's configuration)."""
        return hashlib.sha256(self.source.encode()).hexdigest()


def _env_keys() -> set[str]:
    from exo_env.env import KneeExoEnv

    return set(inspect.signature(KneeExoEnv.__init__).parameters) - {"self"} - _ENV_EXCLUDED


def parse_config(raw: Any, source: str = "", path: str = "<config>") -> PPOConfig:
    """Validate a loaded configuration mapping (``path`` names it in errors)."""
    top = check_section(path, raw, TOP_KEYS)
    for key in ("total_timesteps", "env", "ppo"):
        if key not in top:
            raise ValueError(f"{path}: missing key '{key}'")
    seed = check_int(f"{path}: 'seed'", top.get("seed", 0), 0)
    n_envs = check_int(f"{path}: 'n_envs'", top.get("n_envs", 16), 1)
    n_threads = top.get("n_threads")
    if n_threads is not None:
        n_threads = check_int(f"{path}: 'n_threads'", n_threads, 1)
    torch_threads = top.get("torch_threads")
    if torch_threads is not None:
        torch_threads = check_int(f"{path}: 'torch_threads'", torch_threads, 1)
    action_space = top.get("action_space", "multidiscrete")
    if action_space not in ACTION_SPACES:
        raise ValueError(f"{path}: 'action_space' must be one of {list(ACTION_SPACES)}, got {action_space!r}")
    total = check_int(f"{path}: 'total_timesteps'", top["total_timesteps"], 1)
    every = check_int(f"{path}: 'checkpoint_every'", top.get("checkpoint_every", 100_000), 1)

    env = check_section(f"{path}: env", top["env"], _env_keys())
    if "randomize" in env:
        from exo_env.randomization import Randomization

        try:
            Randomization.parse(env["randomize"])
        except ValueError as exc:
            raise ValueError(f"{path}: env.{exc}") from None

    try:  # the values themselves: build one environment (its arguments say what is wrong)
        from exo_env.env import KneeExoEnv

        KneeExoEnv(**env).close()
    except (ValueError, TypeError, FileNotFoundError) as exc:
        raise ValueError(f"{path}: env: {exc}") from None

    normalize = {
        **NORMALIZE_DEFAULTS,
        **check_section(f"{path}: normalize", top.get("normalize"), set(NORMALIZE_DEFAULTS)),
    }
    for key, v in normalize.items():
        normalize[key] = check_number(f"{path}: normalize.{key}", v, 0.0, math.inf, lo_open=True)

    ppo = {**PPO_DEFAULTS, **check_section(f"{path}: ppo", top["ppo"], set(PPO_DEFAULTS))}
    w = f"{path}: ppo."
    for key in ("n_steps", "batch_size", "n_epochs"):
        ppo[key] = check_int(w + key, ppo[key], 1)
    if ppo["n_steps"] * n_envs < 2:
        raise ValueError(f"{w}n_steps * n_envs must be >= 2 (advantage normalisation), got {ppo['n_steps'] * n_envs}")
    rollout = ppo["n_steps"] * n_envs
    if ppo["batch_size"] > rollout:
        raise ValueError(
            f"{w}batch_size = {ppo['batch_size']} is larger than the rollout n_steps * n_envs = "
            f"{ppo['n_steps']} * {n_envs} = {rollout}: a minibatch cannot exceed the data it is "
            "drawn from"
        )
    for key in ("gamma", "gae_lambda"):
        ppo[key] = check_number(w + key, ppo[key], 0.0, 1.0)
    ppo["learning_rate"] = check_number(w + "learning_rate", ppo["learning_rate"], 0.0, 1.0, lo_open=True)
    if ppo["learning_rate_final"] is not None:
        ppo["learning_rate_final"] = check_number(
            w + "learning_rate_final", ppo["learning_rate_final"], 0.0, ppo["learning_rate"]
        )
    ppo["clip_range"] = check_number(w + "clip_range", ppo["clip_range"], 0.0, 10.0, lo_open=True)
    ppo["ent_coef"] = check_number(w + "ent_coef", ppo["ent_coef"], 0.0, 10.0)
    arch = ppo["net_arch"]
    if (
        not isinstance(arch, list)
        or not arch
        or not all(isinstance(k, int) and not isinstance(k, bool) and k >= 1 for k in arch)
    ):
        raise ValueError(f"{w}net_arch must be a non-empty list of positive integers, got {arch!r}")
    demonstrations = bc = None
    if "bc" in top and "demonstrations" not in top:
        raise ValueError(f"{path}: 'bc' needs a 'demonstrations' section (what is cloned)")
    if "demonstrations" in top:
        from agents.bc_config import parse_bc, parse_demonstrations

        if action_space != "force-levels":
            raise ValueError(
                f"{path}: 'demonstrations' needs action_space: force-levels (the expert's decisions are "
                f"cloned as force-level indices), got {action_space!r}"
            )
        demonstrations = parse_demonstrations(path, top["demonstrations"])
        bc = parse_bc(path, top.get("bc"))
    return PPOConfig(
        seed=seed,
        n_envs=n_envs,
        n_threads=n_threads,
        action_space=action_space,
        total_timesteps=total,
        checkpoint_every=every,
        env=env,
        normalize=normalize,
        ppo=ppo,
        source=source,
        path=path,
        torch_threads=torch_threads,
        demonstrations=demonstrations,
        bc=bc,
    )


def read_training_config(path: str | Path) -> tuple[Any, str]:
    """The parsed YAML of a training configuration (PPO here, SAC/PPO of MedSwing-v0 in
    ``agents.med_rl``) and the file's text, exactly as read; errors name the file."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"training configuration {p} does not exist")
    from exo_env.params import load_yaml_text, read_text_utf8

    text = read_text_utf8(p, "training configuration")
    raw = load_yaml_text(text, str(p))  # duplicate keys are errors, as in every configuration file
    if raw is None:
        raise ValueError(f"{p}: training configuration is empty")
    return raw, text


def load_config(path: str | Path) -> PPOConfig:
    """Read and validate a YAML training configuration."""
    raw, text = read_training_config(path)
    return parse_config(raw, source=text, path=str(path))
