"""An experiment, not a shipped controller: the imitation fed with ``mpc-long``'s own estimate.

``mpc-long``'s augmented Kalman filter knows the tracking error better under large noise than any
feature of the policy's memory (``python -m tools.studies.tracking_estimation``: 0.30° RMS
against 0.44° for the best linear map of the features). Does the imitation close its gap under
noise once it reads that estimate? Answering it needs no new estimator: an ``mpc-long`` instance
runs beside the policy on the same observations, is told the level the policy applied
(``tell_applied_level``), and its estimate (ê [°], ê̇ [rad/s], d̂ [N·m]) is appended to the
policy's features (``policy.expert_state: true`` in a configuration of ``tools/dagger/train.py``).
The estimate reads only what a controller has (the measured signals, the nominal model, the
applied levels). The controller here lives in the tooling because it needs ``baselines``; a
shipped version would need the filter and its period model in ``exo_env``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from agents.dagger import FeatureBuilder, hysteresis_choice, load_layers, relu_mlp_logits
from agents.demonstrations import tell_applied_level
from agents.mlp_policy import WEIGHTS_FILE
from baselines.registry import make_controller
from exo_env.plant.hydraulics import command_codes, level_code_table

EXPERT_STATE_NAMES = ("expert_e_deg", "expert_de_rad_s", "expert_d_nm")


def expert_state(expert: Any) -> np.ndarray:
    """``mpc-long``'s estimate at its last decision: (ê [°], ê̇ [rad/s], d̂ [N·m])."""
    e, de = expert.last_estimate  # a property: a copy of (e [rad], ė [rad/s])
    return np.array([np.degrees(e), de, expert.last_disturbance_nm], dtype=np.float64)


class ExpertStateDagger:
    """A round's policy trained with ``policy.expert_state``, with its ``mpc-long`` beside it."""

    name = "dagger-expert-state"

    def __init__(self, policy_dir: str | Path, hysteresis: float | None = None, expert: str = "mpc-long") -> None:
        d = Path(policy_dir)
        self.meta = json.loads((d / "policy.json").read_text())
        if not self.meta.get("expert_state"):
            raise ValueError(f"{d / 'policy.json'}: not a policy trained with policy.expert_state")
        self._commands = np.asarray(self.meta["force_level_commands"], dtype=np.int64)
        self._n_rails = int(self.meta["n_rails"])
        self.builder = FeatureBuilder(
            tuple(self.meta["observation_names"]),
            self._commands,
            self._n_rails,
            self.meta["memory_lags"],
            self.meta.get("filter_time_constants", ()),
            self.meta.get("actuator_level_forces_n"),
        )
        stats = json.loads((d / "normalization.json").read_text())
        if list(stats["feature_names"]) != list(self.builder.names) + list(EXPERT_STATE_NAMES):
            raise ValueError(f"{d / 'normalization.json'}: not the features of this policy")
        self._mean = np.asarray(stats["mean"], dtype=np.float64)
        self._inv_std = 1.0 / np.asarray(stats["std"], dtype=np.float64)
        self.layers = load_layers(d / WEIGHTS_FILE)
        h = self.meta.get("hysteresis_logits", 0.0) if hysteresis is None else hysteresis
        self.hysteresis = float(h)
        env = self.meta["env_kwargs"]
        self.required_preview_steps = int(env.get("preview_steps", 0))
        self.required_env_options = {"preview_torque": True} if env.get("preview_torque") else {}
        self._level_of_code = level_code_table(self._commands, self._n_rails)
        self.expert = make_controller(expert)

    def reset(self, seed: int | None, description: Any) -> None:
        self.builder.reset(description.noise)
        self.expert.reset(seed, description)

    def act(self, obs: np.ndarray) -> np.ndarray:
        f = self.builder.features(obs)
        own = int(self._level_of_code[command_codes(self.expert.act(obs.copy())[None, :], self._n_rails)[0]])
        x = np.concatenate([f, expert_state(self.expert)])
        logits = relu_mlp_logits(self.layers, ((x - self._mean) * self._inv_std).astype(np.float32))
        level = hysteresis_choice(logits, self.builder.previous_level, self.hysteresis)
        if level != own:
            tell_applied_level(self.expert, level)
        return self._commands[level].copy()
