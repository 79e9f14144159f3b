"""Controllers for MedSwing-v0 (SPEC-MED §4.6): name → factory, for the comparison harness.

Each factory returns an object with ``reset(seed, description)`` and ``act(obs)``
(:class:`baselines.med.common.MedController`)."""

from __future__ import annotations

from baselines.med.constant import MaxTorque, ZeroTorque
from baselines.med.parabolic import Parabolic
from baselines.med.pd_swing import PdSwing

MED_CONTROLLERS = {
    "zero": ZeroTorque,
    "max": MaxTorque,
    "pd-swing": PdSwing,
    "parabolic": Parabolic,
}
