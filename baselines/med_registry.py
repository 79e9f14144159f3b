"""The MedSwing-v0 controllers for the harness's controller registry (``exo_harness.registry``),
named by import path so that listing them imports none (``MED_CONTROLLERS`` in
``baselines.med`` imports them all). A controller added to ``MED_CONTROLLERS`` is added here too
(a test checks that both name the same controllers)."""

from __future__ import annotations

from typing import Any

MED_ENTRY_POINTS: dict[str, str] = {
    "zero": "baselines.med.constant:ZeroTorque",
    "max": "baselines.med.constant:MaxTorque",
    "pd-swing": "baselines.med.pd_swing:PdSwing",
    "parabolic": "baselines.med.parabolic:Parabolic",
    "mld-l0": "baselines.med.mld_mpc:mld_l0",
    "mld-l05": "baselines.med.mld_mpc:mld_l05",
    "mld-l0-landing": "baselines.med.mld_mpc:mld_l0_landing",
    "mld-thesis-l0": "baselines.med.mld_mpc:mld_thesis_l0",
    "mld-thesis-l05": "baselines.med.mld_mpc:mld_thesis_l05",
    "nmpc-thesis": "baselines.med.nmpc:nmpc_thesis",
    "nmpc": "baselines.med.nmpc:nmpc",
    "nmpc-event": "baselines.med.nmpc:nmpc_event",
    "nmpc-event-landing": "baselines.med.nmpc:nmpc_event_landing",
}


def controller_entries() -> list[dict[str, Any]]:
    return [{"name": n, "entry_point": ep, "envs": ("med-swing",)} for n, ep in MED_ENTRY_POINTS.items()]
