"""The trained PPO policy as a controller: ``PPOController`` (``"ppo"``) and
``PPOGaitsController`` (``"ppo-gaits"``).

It loads a policy directory and decides with a numpy forward pass of the actor
(:class:`agents.mlp_policy.MLPPolicy`: the same float32 arithmetic and argmax as SB3's
``predict(obs, deterministic=True)``), so deciding needs no torch. It reads only JSON and arrays
(``policy_weights.npz`` with ``allow_pickle=False``; without it, ``policy.pth`` inside the zip,
as tensors, which needs torch): nothing is unpickled, so a policy directory from elsewhere cannot
run code.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from agents.mlp_policy import (
    WEIGHTS_FILE,
    MLPPolicy,
    actor_layers,
    check_trained_for,
    file_sha256,
    read_json_object,
    zip_activation,
    zip_state_dict,
)

DEFAULT_POLICY_DIR = Path(__file__).resolve().parent / "policies" / "ppo"


# the final policy's files besides vecnormalize.pkl (written for SB3's VecNormalize.load).
# PPOController reads JSON and arrays (no pickles, so a policy directory from elsewhere cannot
# run code): the two JSON files and policy_weights.npz (policy.zip, with torch, if it is absent)
POLICY_FILES = ("policy.zip", WEIGHTS_FILE, "normalization.json", "policy.json")


CONTROLLER_FILES = ("normalization.json", "policy.json")


FORMAT_VERSION = 1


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
        self.meta = read_json_object(d / "policy.json")
        for key in ("observation_names", "n_rails", "action_space", "force_level_commands", "net_arch"):
            if key not in self.meta:
                raise ValueError(f"{d / 'policy.json'}: missing key '{key}'")
        n_obs = len(self.meta["observation_names"])
        stats = read_json_object(d / "normalization.json")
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
