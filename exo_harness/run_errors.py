"""The errors of a run: an invalid action from a controller, a run that failed (raised by the
run loop, the process pool and the Ray backend alike)."""

from __future__ import annotations


class InvalidActionError(ValueError):
    """A controller returned something that is not a valid action (valve command, torque ...)."""


class RunError(RuntimeError):
    """A run failed; the message names the run (controller, scenario, seed) and the cause."""
