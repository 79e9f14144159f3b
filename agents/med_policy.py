"""A trained MedSwing-v0 agent as plain arrays: numpy inference and the ``MedController`` that ships it.

The actor of SB3's SAC decides (deterministically) with a = tanh(W_mu h + b_mu),
h = relu(W_k ... relu(W_0 x + b_0) ...) (``actor.latent_pi``: ``Linear``/``ReLU`` pairs, then
``actor.mu``); PPO's with a = clip(W_a h + b_a, -1, 1), tanh hidden layers
(``mlp_extractor.policy_net``, ``action_net``; the Gaussian's mean, clipped to the action box as
SB3's ``predict`` does). The torque is u = u_lo + (a + 1)/2 (u_hi − u_lo)
(:func:`agents.med_task.torque_of_action`).

``policy_weights.npz`` holds float32 matrices and a few scalars only (read with
``allow_pickle=False``: nothing is unpickled); ``policy.json`` the observation names and the
torque limits the policy was trained with. Neither needs torch.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from agents.med_task import torque_of_action
from agents.mlp_policy import checked_layers, read_weights
from exo_env.med.controller import MedController

WEIGHTS_FILE = "policy_weights.npz"
META_FILE = "policy.json"
WEIGHTS_FORMAT = 1
#: algorithm → (hidden activation, output map)
KINDS = {"sac": "relu", "ppo": "tanh"}
SHIPPED_DIR = Path(__file__).resolve().parent / "policies" / "med-rl"
DAGGER_DIR = SHIPPED_DIR.with_name("med-dagger")  # the imitation of nmpc-event-landing (tools/med_dagger)


def _relu(h: np.ndarray) -> np.ndarray:
    return np.maximum(h, np.float32(0.0))


_ACT = {"relu": _relu, "tanh": np.tanh}


def actor_layers_from_state(state: dict[str, np.ndarray], kind: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """(weight, bias) of the hidden layers and the output layer of an SB3 SAC or PPO policy's
    state dict (the deterministic actor only)."""
    if kind == "sac":
        prefix, head = "actor.latent_pi", "actor.mu"
    elif kind == "ppo":
        prefix, head = "mlp_extractor.policy_net", "action_net"
    else:
        raise ValueError(f"kind must be one of {sorted(KINDS)}, got {kind!r}")
    hidden = sorted({int(k.split(".")[-2]) for k in state if k.startswith(prefix + ".") and k.endswith(".weight")})
    layers = [(state[f"{prefix}.{i}.weight"], state[f"{prefix}.{i}.bias"]) for i in hidden]
    layers.append((state[f"{head}.weight"], state[f"{head}.bias"]))
    return [(np.asarray(w, np.float32), np.asarray(b, np.float32)) for w, b in layers]


def write_weights(path: str | Path, layers: list[tuple[np.ndarray, np.ndarray]], kind: str) -> Path:
    """``policy_weights.npz`` from (weight, bias) pairs (last = output layer)."""
    path = Path(path)
    arrays: dict[str, np.ndarray] = {
        "format_version": np.array(WEIGHTS_FORMAT),
        "kind": np.array(kind),
        "activation": np.array(KINDS[kind]),
    }
    for k, (w, b) in enumerate(layers[:-1]):
        arrays[f"hidden_{k}_weight"], arrays[f"hidden_{k}_bias"] = w, b
    arrays["action_weight"], arrays["action_bias"] = layers[-1]
    with open(path, "wb") as f:  # a file object: np.savez would append ".npz" to a name
        np.savez(f, **arrays)
    return path


class MedActor:
    """The deterministic actor of a SAC (ReLU, tanh output) or PPO (tanh, clipped mean) policy."""

    def __init__(self, layers: list[tuple[np.ndarray, np.ndarray]], kind: str, where: str = "policy") -> None:
        if kind not in KINDS:
            raise ValueError(f"{where}: kind {kind!r} unknown (known: {', '.join(KINDS)})")
        self.kind = kind
        self._act = _ACT[KINDS[kind]]
        self.layers = checked_layers(layers, where)
        if self.layers[-1][0].shape[0] != 1:
            raise ValueError(f"{where}: the output layer gives {self.layers[-1][0].shape[0]} actions, expected 1")
        self.n_obs = self.layers[0][0].shape[1]
        self.net_arch = [w.shape[0] for w, _ in self.layers[:-1]]
        # transposed copies: h @ W.T without a transpose per call
        self._wt = [np.ascontiguousarray(w.T) for w, _ in self.layers]

    @classmethod
    def load(cls, path: str | Path) -> MedActor:
        """Read ``policy_weights.npz`` (``allow_pickle=False``); ``ValueError`` naming the file."""
        path = Path(path)
        data, layers = read_weights(path, "kind", WEIGHTS_FORMAT)
        return cls(layers, str(data["kind"]), where=str(path))

    def action(self, obs: np.ndarray) -> np.ndarray:
        """The normalised action(s) a ∈ [-1, 1] of one observation (1,) or a batch (n, 1), float32."""
        h = np.asarray(obs, dtype=np.float32)
        act, wt = self._act, self._wt
        for k in range(len(wt) - 1):
            h = act(h @ wt[k] + self.layers[k][1])
        a = h @ wt[-1] + self.layers[-1][1]
        return np.tanh(a) if self.kind == "sac" else np.clip(a, np.float32(-1.0), np.float32(1.0))


class MedRLController(MedController):
    """A trained agent (``agents/policies/med-rl`` by default) as a MedSwing-v0 controller.

    The policy sees the environment's observation as it was trained on it (the names must match
    ``policy.json``'s); ``torque`` maps its action onto the trained torque limits and the base
    class clips it to the environment's.
    """

    name = "rl"

    def __init__(self, policy_dir: str | Path | None = None) -> None:
        d = Path(policy_dir) if policy_dir is not None else SHIPPED_DIR
        meta_path = d / META_FILE
        try:
            meta: dict[str, Any] = json.loads(meta_path.read_text())
        except (OSError, ValueError) as exc:
            raise ValueError(f"{meta_path}: not a policy description ({exc})") from None
        for key in ("observation_names", "torque_limits", "algorithm"):
            if key not in meta:
                raise ValueError(f"{meta_path}: missing key '{key}'")
        self.meta = meta
        self.policy_dir = d
        self.actor = MedActor.load(d / WEIGHTS_FILE)
        self.policy_names = tuple(meta["observation_names"])
        if self.actor.n_obs != len(self.policy_names):
            raise ValueError(
                f"{d / WEIGHTS_FILE}: takes {self.actor.n_obs} inputs, policy.json names {len(self.policy_names)}"
            )
        self.train_lo, self.train_hi = (float(v) for v in meta["torque_limits"])

    def reset(self, seed: int | None, description) -> None:
        super().reset(seed, description)
        names = tuple(description.observation_names)
        missing = [n for n in self.policy_names if n not in names]
        if missing:
            raise ValueError(
                f"the environment observes {names}, the policy was trained on {self.policy_names} "
                f"(missing: {', '.join(missing)})"
            )
        # the policy's entries picked by name: the CMG actuator appends gimbal angle and momentum
        self._obs_index = None if names == self.policy_names else np.array([names.index(n) for n in self.policy_names])

    def torque(self, x: np.ndarray, obs: np.ndarray) -> float:
        if self._obs_index is not None:
            obs = np.asarray(obs)[self._obs_index]
        a = float(self.actor.action(obs)[0])
        return torque_of_action(a, self.train_lo, self.train_hi)


class MedDaggerController(MedRLController):
    """``med-dagger``: the imitation of the landing-aware nonlinear MPC (``agents/policies/med-dagger``,
    trained by ``python -m tools.med_dagger.train``), the same numpy actor (tanh hidden layers, the
    output clipped to [-1, 1] and mapped onto the torque limits)."""

    name = "med-dagger"

    def __init__(self, policy_dir: str | Path | None = None) -> None:
        super().__init__(DAGGER_DIR if policy_dir is None else policy_dir)
