"""The controller interface every controller implements (baselines and trained agents alike).

A controller sees only what a real one could: the environment's description before the run
(:class:`exo_env.env.EnvDescription`: observation names, control period, force levels, the
nominal model parameters, sensors) and one observation vector per step. It never reads the
simulator's state.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from exo_env.env import EnvDescription


@runtime_checkable
class Controller(Protocol):
    """``reset`` once per episode, then one ``act`` per control period."""

    name: str

    def reset(self, seed: int | None, description: EnvDescription) -> None:
        """Prepare for an episode on an environment described by ``description``."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        """The valve command (4 rail indices, int) for observation ``obs``."""


class ObservationIndex:
    """Positions of the named measurements in the observation vector (``idx.shank_angle``)."""

    def __init__(self, names: tuple[str, ...]) -> None:
        for i, name in enumerate(names):
            setattr(self, name, i)
        self.names = names


def check_choices(**named: tuple[object, tuple]) -> None:
    """Raise ValueError naming the first parameter whose value is not among its choices:
    ``check_choices(fsa=(fsa, ("fsa1", "fsa2")))``."""
    for name, (value, choices) in named.items():
        if value not in choices:
            raise ValueError(f"{name} must be one of {choices}, got {value!r}")
