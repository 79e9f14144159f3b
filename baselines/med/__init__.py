"""Controllers for MedSwing-v0 (SPEC-MED §4.6): name → factory, for the comparison harness.

Each factory returns an object with ``reset(seed, description)`` and ``act(obs)``
(:class:`baselines.med.common.MedController`)."""

from __future__ import annotations

from pathlib import Path

from baselines.med.constant import MaxTorque, ZeroTorque
from baselines.med.mld_mpc import mld_l0, mld_l05, mld_thesis_l0, mld_thesis_l05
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
        "mld-thesis-l0": mld_thesis_l0,
        "mld-thesis-l05": mld_thesis_l05,
    }
)


def _rl():
    """The shipped MedSwing-v0 agent (numpy inference; torch not needed)."""
    from agents.med_policy import MedRLController

    return MedRLController()


# where the shipped agent lives (checked without importing the agents package)
MED_RL_WEIGHTS = Path(__file__).resolve().parents[2] / "agents" / "policies" / "med-rl" / "policy_weights.npz"
if MED_RL_WEIGHTS.is_file():
    MED_CONTROLLERS["rl"] = _rl
