"""Gait data: the :class:`GaitCycle` interchange format, readers for OpenSim and HuMoD files,
sagittal forward kinematics and the processing that turns a trial into one periodic cycle.

The embedded default cycle is ``load_gait("opensim_subject01")``; rebuild it with
``python -m exo_env.gait.build_default``.
"""

from exo_env.gait.cycle import (
    COLUMNS,
    GaitCycle,
    GaitDataError,
    list_shipped_gaits,
    load_gait,
)

DEFAULT_GAIT = "opensim_subject01"

__all__ = [
    "COLUMNS",
    "DEFAULT_GAIT",
    "GaitCycle",
    "GaitDataError",
    "list_shipped_gaits",
    "load_gait",
]
