"""Per-run metrics computed from a recorded trace (the thesis's Tables 5.1, 6.1, 6.2)."""

from __future__ import annotations

from typing import Mapping

import numpy as np

METRIC_UNITS = {
    "e_pos_rms_deg": "deg",
    "e_vel_rms_rad_s": "rad/s",
    "e_mgrf_rms_nm": "N·m",
    "energy_in_j": "J",
    "n_force_switches": "-",
    "max_abs_pos_err_deg": "deg",
}


def run_metrics(trace: Mapping[str, np.ndarray]) -> dict[str, float | int | list[int]]:
    """Metrics of one run from its trace columns (``info`` keys; vectors as ``name_i``).

    * ``e_pos_rms_deg``: RMS shank (= knee) angle error [deg];
    * ``e_vel_rms_rad_s``: RMS shank rate error [rad/s];
    * ``e_mgrf_rms_nm``: RMS of the simulated minus the data's GRF knee moment [N·m];
    * ``energy_in_j``: net supply energy E_in at the end [J];
    * ``n_force_switches``, ``valve_switches`` (A, B, C, D): switch counts at the end;
    * ``max_abs_pos_err_deg``: largest |angle error| [deg].
    """
    e_pos = np.degrees(np.asarray(trace["shank_angle"]) - np.asarray(trace["shank_angle_ref"]))
    e_vel = np.asarray(trace["shank_rate"]) - np.asarray(trace["shank_rate_ref"])
    e_grf = np.asarray(trace["grf_torque"]) - np.asarray(trace["grf_torque_ref"])
    if len(e_pos) == 0:
        raise ValueError("run_metrics: the trace is empty")
    return {
        "e_pos_rms_deg": float(np.sqrt(np.mean(e_pos**2))),
        "e_vel_rms_rad_s": float(np.sqrt(np.mean(e_vel**2))),
        "e_mgrf_rms_nm": float(np.sqrt(np.mean(e_grf**2))),
        "energy_in_j": float(np.asarray(trace["energy_in"])[-1]),
        "n_force_switches": int(np.asarray(trace["n_force_switches"])[-1]),
        "valve_switches": [int(np.asarray(trace[f"valve_switches_{i}"])[-1]) for i in range(4)],
        "max_abs_pos_err_deg": float(np.max(np.abs(e_pos))),
    }
