"""The scenario: one named environment configuration, the same type for every environment
(each environment's profile builds its own: ``exo_harness.knee_exo.knee_scenario``,
``exo_harness.med_swing.med_scenario``; a plugin's environment builds it directly)."""

from __future__ import annotations

import copy
import dataclasses
from typing import Any


@dataclasses.dataclass(frozen=True)
class Scenario:
    """A named environment configuration, the one scenario type of every environment: the
    environment arguments of its runs (``kwargs``), optionally labelled parameter points swept
    over (one run per point and seed, each point's arguments over ``kwargs``), and options that
    the environment's profile reads beyond the arguments (``options``: MedSwing's target as a
    fraction of the plant's reach, its plant drawn per seed)."""

    name: str
    description: str
    env: str = "knee-exo"
    kwargs: tuple[tuple[str, Any], ...] = ()
    points: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = ()
    options: tuple[tuple[str, Any], ...] = ()

    def env_kwargs(self) -> dict[str, Any]:
        """The environment arguments (a copy: a run may not change the scenario)."""
        return copy.deepcopy(dict(self.kwargs))

    def option(self, key: str, default: Any = None) -> Any:
        return dict(self.options).get(key, default)

    def with_kwargs(self, **kwargs: Any) -> Scenario:
        """The scenario with these arguments replaced (in their place) or added (at the end)."""
        merged = {**dict(self.kwargs), **kwargs}
        return dataclasses.replace(self, kwargs=tuple(merged.items()))
