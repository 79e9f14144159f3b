"""The actor of a trained PPO policy as plain arrays: export from SB3's ``policy.zip`` and a
numpy forward pass (no torch needed to decide).

SB3's ``MlpPolicy`` decides with ``action_net(tanh(W_k ... tanh(W_0 x + b_0) ... + b_k))``
(``mlp_extractor.policy_net``: ``Linear``/``Tanh`` pairs, SB3's default activation; then the
``action_net`` ``Linear`` giving the logits of a categorical distribution, one per sub-space of
a ``MultiDiscrete``). :func:`export_weights` writes those matrices to ``policy_weights.npz``
(``np.savez`` with ``allow_pickle=False`` arrays only: float32 weights, the activation name and
the SHA-256 of the ``policy.zip`` they came from); :class:`MLPPolicy` loads it
(``allow_pickle=False``: nothing is unpickled) and computes the logits in float32, as torch
does, so its argmax is SB3's ``predict(obs, deterministic=True)`` (``tests/test_mlp_policy.py``:
equal on 10⁴ observations).

``python -m agents.mlp_policy DIR`` exports the weights of ``DIR/policy.zip`` (needs torch);
``exo train ppo`` writes the file for every new policy.
"""

from __future__ import annotations

import hashlib
import io
import itertools
import json
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

WEIGHTS_FILE = "policy_weights.npz"
WEIGHTS_FORMAT = 1


Layers = list[tuple[np.ndarray, np.ndarray]]


def check_trained_for(policy: str, trained_names: Sequence[str], trained_rails: int, description: Any) -> None:
    """``ValueError`` naming ``policy`` unless the environment of ``description`` has the
    observation names (in order) and the rail count the policy was trained with."""
    names, want = list(description.observation_names), list(trained_names)
    if names != want:
        extra, lacking = sorted(set(names) - set(want)), sorted(set(want) - set(names))
        raise ValueError(
            f"{policy}: observation_names differ from the environment's (policy {len(want)}, environment "
            f"{len(names)}; environment has extra {extra}, lacks {lacking}"
            f"{'' if extra or lacking else ', different order'})"
        )
    if int(description.n_rails) != int(trained_rails):
        raise ValueError(f"{policy}: trained with {trained_rails} rails, the environment has {description.n_rails}")


def read_json_object(path: Path) -> dict[str, Any]:
    """A policy directory's JSON file (``policy.json``, ``normalization.json``) as a mapping;
    ValueError naming the file if it is unreadable, not JSON or not an object."""
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not readable JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a JSON object")
    return data


def checked_layers(layers: Layers, where: str) -> Layers:
    """``layers`` [(W, b), …] as contiguous float32 arrays, each W (n_out, n_in) taking what the
    layer before gives, all finite; ``ValueError`` naming ``where`` and the layer."""
    out = [(np.ascontiguousarray(w, dtype=np.float32), np.ascontiguousarray(b, dtype=np.float32)) for w, b in layers]
    for k, (w, b) in enumerate(out):
        if w.ndim != 2 or b.shape != (w.shape[0],):
            raise ValueError(f"{where}: layer {k} has weight {w.shape} and bias {b.shape}")
        if k and w.shape[1] != out[k - 1][0].shape[0]:
            raise ValueError(
                f"{where}: layer {k} takes {w.shape[1]} inputs, layer {k - 1} gives {out[k - 1][0].shape[0]}"
            )
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(b))):
            raise ValueError(f"{where}: layer {k} holds non-finite weights")
    return out


def read_weights(path: Path, kind_key: str, version: int = WEIGHTS_FORMAT) -> tuple[dict[str, np.ndarray], Layers]:
    """The arrays of an exported actor ``policy_weights.npz`` (``allow_pickle=False``) and its
    layers [(W, b) of hidden_0, hidden_1, …, action], float32 as trained; ``ValueError`` naming
    the file (not such a file, a missing array, another format version, another dtype).
    ``kind_key`` names the array that says how to read the layers (activation or policy kind)."""
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{path}: not a policy weights file ({str(exc).splitlines()[0]})") from None
    for key in ("format_version", kind_key, "action_weight", "action_bias"):
        if key not in data:
            raise ValueError(f"{path}: missing array '{key}'")
    if int(data["format_version"]) != version:
        raise ValueError(f"{path}: format_version {int(data['format_version'])}, this version reads {version}")
    n_hidden = sum(1 for k in data if k.startswith("hidden_") and k.endswith("_weight"))
    try:
        layers = [(data[f"hidden_{k}_weight"], data[f"hidden_{k}_bias"]) for k in range(n_hidden)]
    except KeyError as exc:
        raise ValueError(f"{path}: missing array {exc}") from None
    layers.append((data["action_weight"], data["action_bias"]))
    for w, b in layers:
        if w.dtype != np.float32 or b.dtype != np.float32:
            raise ValueError(f"{path}: weights must be float32 (as trained), found {w.dtype}/{b.dtype}")
    return data, layers


ACTIVATIONS = {"tanh": np.tanh}  # SB3's default activation_fn (nn.Tanh); the only one trained here


def file_sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# ------------------------------------------------------------------------------ export (torch)
def zip_state_dict(zip_path: Path) -> dict[str, np.ndarray]:
    """The tensors of ``policy.pth`` in an SB3 model zip as float32 arrays, read with
    ``torch.load(weights_only=True)`` (tensors only: a pickled object is refused, not run).
    ``ValueError`` naming the zip for anything else."""
    import pickle  # only for its error type: torch's weights-only loader refuses any other object

    import torch

    try:
        with zipfile.ZipFile(zip_path) as z, z.open("policy.pth") as f:
            state = torch.load(io.BytesIO(f.read()), map_location="cpu", weights_only=True)
        if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
            raise ValueError("policy.pth is not a mapping of tensors")
        return {str(k): v.detach().numpy().astype(np.float32) for k, v in state.items()}
    except (zipfile.BadZipFile, KeyError, RuntimeError, OSError, pickle.UnpicklingError, ValueError) as exc:
        raise ValueError(f"{zip_path}: not an SB3 policy's weights ({str(exc).splitlines()[0]})") from None


def actor_layers(state: dict[str, np.ndarray], n_hidden: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(weight, bias) of the actor's ``n_hidden`` hidden layers and of the action head, from an SB3
    ``ActorCriticPolicy`` state dict (``mlp_extractor.policy_net.{0,2,...}``, ``action_net``)."""
    names = [f"mlp_extractor.policy_net.{2 * k}" for k in range(n_hidden)] + ["action_net"]
    return [(state[f"{n}.weight"], state[f"{n}.bias"]) for n in names]


def zip_activation(zip_path: str | Path) -> str:
    """The hidden-layer activation of an SB3 model zip, from its ``data`` entry (JSON, read without
    unpickling): SB3's default tanh when ``policy_kwargs`` sets no ``activation_fn`` (what
    ``exo train ppo`` trains). Any other (or one only a pickle could tell) is a ``ValueError``."""
    import json

    try:
        with zipfile.ZipFile(zip_path) as z:
            data = json.loads(z.read("data"))
        kwargs = data.get("policy_kwargs", {})
    except (zipfile.BadZipFile, KeyError, OSError, ValueError, AttributeError) as exc:
        raise ValueError(f"{zip_path}: no readable SB3 'data' entry ({str(exc).splitlines()[0]})") from None
    if not isinstance(kwargs, dict) or ":serialized:" in kwargs or "activation_fn" in kwargs:
        keys = sorted(kwargs) if isinstance(kwargs, dict) else type(kwargs).__name__
        raise ValueError(
            f"{zip_path}: policy_kwargs {keys} may set another activation than SB3's default tanh; "
            "only tanh actors are exported"
        )
    return "tanh"


def export_weights(zip_path: str | Path, out_path: str | Path, n_hidden: int) -> Path:
    """Write the actor of ``zip_path`` (``n_hidden`` hidden tanh layers) to ``out_path`` (npz)."""
    zip_path, out_path = Path(zip_path), Path(out_path)
    activation = zip_activation(zip_path)
    try:
        layers = actor_layers(zip_state_dict(zip_path), n_hidden)
    except KeyError as exc:
        raise ValueError(f"{zip_path}: no actor layer {exc} in policy.pth") from None
    arrays: dict[str, np.ndarray] = {
        "format_version": np.array(WEIGHTS_FORMAT),
        "activation": np.array(activation),
        "source_sha256": np.array(file_sha256(zip_path)),
    }
    return write_layer_arrays(out_path, layers, arrays)


def write_layer_arrays(path: Path, layers: Layers, arrays: dict[str, np.ndarray]) -> Path:
    """Write ``arrays`` and the ``layers`` (``hidden_K_weight``/``_bias``, the last as
    ``action_weight``/``_bias``) to ``path`` (npz, arrays only), atomically: a crash leaves the
    previous file or the new one."""
    arrays = dict(arrays)
    for k, (w, b) in enumerate(layers):
        key = "action" if k == len(layers) - 1 else f"hidden_{k}"
        arrays[f"{key}_weight"], arrays[f"{key}_bias"] = w, b
    tmp = path.with_name(f".{path.stem}.tmp.npz")
    try:
        with open(tmp, "wb") as f:  # a file object: np.savez would append ".npz" to a name
            np.savez(f, **arrays)
        tmp.replace(path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


# ------------------------------------------------------------------------------ forward pass
class MLPPolicy:
    """The actor of a PPO policy: float32 matrices, tanh hidden layers, categorical logits.

    ``sizes``: None for a ``Discrete`` action (one index), else the sub-space sizes of a
    ``MultiDiscrete`` (one index per sub-space, each the argmax of its own slice of logits).
    """

    def __init__(
        self,
        layers: list[tuple[np.ndarray, np.ndarray]],
        sizes: list[int] | None,
        activation: str = "tanh",
        where: str = "policy",
    ) -> None:
        if activation not in ACTIVATIONS:
            raise ValueError(f"{where}: activation {activation!r} unknown (known: {', '.join(ACTIVATIONS)})")
        self.activation = activation
        self._act = ACTIVATIONS[activation]
        self.layers = checked_layers(layers, where)
        self.sizes = None if sizes is None else [int(s) for s in sizes]
        n_out = self.layers[-1][0].shape[0]
        if self.sizes is not None and n_out != sum(self.sizes):
            raise ValueError(f"{where}: the action head gives {n_out} logits, the action space needs {sum(self.sizes)}")
        ends = np.cumsum([0] + (self.sizes or [n_out]))
        self._slices = [slice(int(a), int(b)) for a, b in itertools.pairwise(ends)]
        self.n_obs = self.layers[0][0].shape[1]
        self.n_logits = n_out
        self.net_arch = [w.shape[0] for w, _ in self.layers[:-1]]

    @classmethod
    def load(cls, path: str | Path, sizes: list[int] | None) -> MLPPolicy:
        """Read ``policy_weights.npz`` (arrays only, ``allow_pickle=False``); ``ValueError``
        naming the file when it is not such a file."""
        path = Path(path)
        data, layers = read_weights(path, "activation")
        policy = cls(layers, sizes, str(data["activation"]), where=str(path))
        policy.source_sha256 = str(data["source_sha256"]) if "source_sha256" in data else None
        return policy

    def logits(self, x: np.ndarray) -> np.ndarray:
        """The action logits (float32) of one normalised observation ``x`` (or a batch, rows)."""
        h = np.asarray(x, dtype=np.float32)  # torch's input conversion (as_tensor(..., float32))
        act = self._act
        for w, b in self.layers[:-1]:
            h = act(h @ w.T + b)
        w, b = self.layers[-1]
        return h @ w.T + b

    def deterministic(self, x: np.ndarray) -> Any:
        """``predict(x, deterministic=True)``: the argmax of the logits (per sub-space)."""
        q = self.logits(x)
        if self.sizes is None:
            return int(np.argmax(q))
        return np.array([int(np.argmax(q[s])) for s in self._slices], dtype=np.int64)

    def deterministic_batch(self, x: np.ndarray) -> np.ndarray:
        """``deterministic`` for each row of ``x``: (n,) indices, or (n, len(sizes)) for MultiDiscrete."""
        q = self.logits(np.atleast_2d(x))
        if self.sizes is None:
            return np.argmax(q, axis=1)
        return np.stack([np.argmax(q[:, s], axis=1) for s in self._slices], axis=1)

    def probabilities(self, x: np.ndarray) -> list[np.ndarray]:
        """The categorical distribution(s) of one observation: softmax of each logit slice (float64)."""
        q = self.logits(x).astype(np.float64)
        out = []
        for s in self._slices:
            e = np.exp(q[s] - q[s].max())
            out.append(e / e.sum())
        return out

    def sample(self, x: np.ndarray, rng: np.random.Generator) -> Any:
        """An action drawn from the policy's distribution (as PPO acts while it trains) with the
        numpy generator ``rng`` (one uniform draw per sub-space: reproducible for a seed)."""
        draws = [
            int(min(np.searchsorted(np.cumsum(p), rng.random(), side="right"), len(p) - 1))
            for p in self.probabilities(x)
        ]
        return draws[0] if self.sizes is None else np.array(draws, dtype=np.int64)


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.mlp_policy DIR``: write ``DIR/policy_weights.npz`` from ``DIR/policy.zip``."""
    import argparse
    import json

    p = argparse.ArgumentParser(
        prog="python -m agents.mlp_policy",
        description="Export a PPO policy's actor to policy_weights.npz (needs torch).",
    )
    p.add_argument("policy_dir", help="directory with policy.zip and policy.json (exo train ppo's output)")
    args = p.parse_args(argv)
    d = Path(args.policy_dir)
    meta = json.loads((d / "policy.json").read_text())
    out = export_weights(d / "policy.zip", d / WEIGHTS_FILE, n_hidden=len(meta["net_arch"]))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
