"""Controllers for MedSwing-v0 (docs/RESULTS-MED.md): name → factory, for the comparison harness.

Each factory returns an object with ``reset(seed, description)`` and ``act(obs)``
(:class:`exo_env.med.controller.MedController`)."""

from __future__ import annotations

from baselines.med.constant import MaxTorque, ZeroTorque
from baselines.med.mld_mpc import mld_l0, mld_l0_landing, mld_l05, mld_thesis_l0, mld_thesis_l05
from baselines.med.nmpc import nmpc, nmpc_event, nmpc_event_landing, nmpc_thesis
from baselines.med.parabolic import Parabolic
from baselines.med.pd_swing import PdSwing

MED_CONTROLLERS = {
    "zero": ZeroTorque,
    "max": MaxTorque,
    "pd-swing": PdSwing,
    "parabolic": Parabolic,
}

MED_CONTROLLERS.update(
    {
        "mld-l0": mld_l0,
        "mld-l05": mld_l05,
        "mld-l0-landing": mld_l0_landing,
        "mld-thesis-l0": mld_thesis_l0,
        "mld-thesis-l05": mld_thesis_l05,
    }
)

MED_CONTROLLERS.update(
    {"nmpc-thesis": nmpc_thesis, "nmpc": nmpc, "nmpc-event": nmpc_event, "nmpc-event-landing": nmpc_event_landing}
)
