"""A PPO run's checkpoints: written every ``checkpoint_every`` steps and on a stop signal (the
model zip, the ``VecNormalize`` statistics, their signed SHA-256 manifest and the step count, the
JSON last, so that a checkpoint with a JSON is complete), found again and loaded for ``--resume``
only when this account's signed manifest matches (:mod:`agents.manifest`)."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from agents.manifest import manifest_path, read_verified, write_manifest
from agents.run_files import atomic, write_json

_CKPT = "step_{:012d}"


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
