"""The controller interface every controller implements (baselines and trained agents alike).

A controller sees only what a real one could: the environment's description before the run
and one observation vector per step. It never reads the simulator's state. The interface is
the same for every environment; what differs is the description and the action:

* KneeExo-v0: :class:`exo_env.env.EnvDescription` (observation names, control period, force
  levels, the nominal model parameters, sensors); the action is the valve command, 4 rail
  indices (``description.action_space``);
* MedSwing-v0: :class:`exo_env.med.env.MedEnvDescription` (observation names, dt, the nominal
  CGB, actuator, z_ref); the action is the MED torque in N·m, or the gimbal rate in rad/s
  with the CMG actuator.

Every description carries ``env_id`` (the Gymnasium id) and ``action_space``, so a controller
can check that it was given an environment it supports.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from exo_env.env import EnvDescription


@runtime_checkable
class Controller(Protocol):
    """``reset`` once per episode, then one ``act`` per control period."""

    name: str

    def reset(self, seed: int | None, description: EnvDescription | Any) -> None:
        """Prepare for an episode on an environment described by ``description``."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        """The action for observation ``obs``, in ``description.action_space`` (a valve command
        of 4 rail indices for KneeExo-v0, a torque or gimbal rate for MedSwing-v0)."""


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
