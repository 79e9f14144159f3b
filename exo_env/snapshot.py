"""A picklable snapshot of a ``KneeExoEnv`` episode (``get_state`` / ``set_state``).

The snapshot holds copies of everything a step reads or writes — plant state, valve command
history (dead time), contact memory, energy integrals, counters, work arrays, the episode's
settings, the pre-drawn noise block and the state of the random generator — as numpy arrays
and Python scalars. It holds no reference to the environment, so it can be pickled, sent to
another process and restored into any environment built with the same configuration.

``config`` is a fingerprint of that configuration (plain values); restoring into an
environment whose fingerprint differs raises :class:`SnapshotMismatchError` naming the fields
that differ.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np


class SnapshotMismatchError(ValueError):
    """A snapshot was taken from an environment with another configuration."""


@dataclasses.dataclass(frozen=True)
class EnvState:
    """One instant of an episode (see the module docstring). Arrays are private copies."""

    config: tuple[tuple[str, Any], ...]  # configuration fingerprint, (field, value) pairs
    plant: tuple[tuple[str, Any], ...]  # the episode's plant parameters (randomisation may change them)
    S: np.ndarray  # plant state (kernel.S_*): time, angle, rate, pressures, energies, contact memory, valves
    hist: np.ndarray  # valve commands of the last periods, newest first (the dead time reads it)
    Z: np.ndarray  # previous command and counters (env_kernel.Z_*)
    W: np.ndarray  # outputs, step results, gait row, info and work arrays (env_kernel.W_*)
    E: np.ndarray  # episode settings: noise, torque sensor, reward weights (env_kernel.E_*)
    obs: np.ndarray  # the last observation
    normals: np.ndarray  # the pre-drawn block of measurement-noise draws
    k_normal: int  # next row of ``normals``
    t0: float  # episode start time [s]
    rng_state: dict[str, Any]  # ``np_random.bit_generator.state``
    episode_noise: tuple[float, float, float]  # angle [rad], rate [rad/s], torque [N·m] standard deviations
    episode_torque_sensor: bool

    def copy(self) -> EnvState:
        """A deep copy (the arrays and the generator state are copied)."""
        arrays = {
            f.name: getattr(self, f.name).copy()
            for f in dataclasses.fields(self)
            if isinstance(getattr(self, f.name), np.ndarray)
        }
        return dataclasses.replace(self, rng_state=_copy_nested(self.rng_state), **arrays)


def _copy_nested(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _copy_nested(v) for k, v in x.items()}
    if isinstance(x, np.ndarray):
        return x.copy()
    return x


def freeze(x: Any) -> Any:
    """``x`` as hashable, comparable plain values (dicts become sorted tuples, lists tuples)."""
    if isinstance(x, dict):
        return tuple(sorted((str(k), freeze(v)) for k, v in x.items()))
    if isinstance(x, (list, tuple)):
        return tuple(freeze(v) for v in x)
    if isinstance(x, np.ndarray):
        return tuple(freeze(v) for v in x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    return x


def check_config(theirs: tuple[tuple[str, Any], ...], ours: tuple[tuple[str, Any], ...]) -> None:
    """Raise :class:`SnapshotMismatchError` naming the fields in which two fingerprints differ."""
    a, b = dict(theirs), dict(ours)
    differ = [k for k in sorted(set(a) | set(b)) if a.get(k, "<absent>") != b.get(k, "<absent>")]
    if differ:
        details = "; ".join(
            f"{k}: snapshot {a.get(k, '<absent>')!r:.80} vs environment {b.get(k, '<absent>')!r:.80}" for k in differ
        )
        raise SnapshotMismatchError(
            f"set_state: the snapshot comes from an environment with another configuration ({details})"
        )
