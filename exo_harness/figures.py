"""Figures of a run (PNG): tracking, torques, pressures, energy and switching; and the helpers
every figure of the project is drawn and saved with."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.figure_io import pyplot, save_figure


def finish_figure(fig: Any, path: str | Path, title: str, time_axes: Iterable[Any] = (), dpi: int = 100) -> Path:
    """Label ``time_axes`` with "t [s]", set the figure title, lay out and ``save_figure``."""
    for a in time_axes:
        a.set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path, dpi)


def plot_run(trace: Mapping[str, np.ndarray], path: str | Path, title: str = "") -> Path:
    """Six panels of one run: shank angle and error, rate, torques, GRF moment, chamber
    pressures, supply energy and force level."""
    plt = pyplot()
    t = trace["t"]
    fig, ax = plt.subplots(3, 2, figsize=(12, 9), sharex=True)
    a = ax[0, 0]
    a.plot(t, np.degrees(trace["shank_angle_ref"]), "k--", lw=1, label="reference")
    a.plot(t, np.degrees(trace["shank_angle"]), lw=1.2, label="simulated")
    a.set_ylabel("shank angle φ2 [deg]")
    b = a.twinx()
    b.plot(t, np.degrees(trace["shank_angle"] - trace["shank_angle_ref"]), color="tab:red", lw=0.8, alpha=0.7)
    b.set_ylabel("error [deg]", color="tab:red")
    a.legend(loc="upper left", fontsize=8)
    a = ax[0, 1]
    a.plot(t, trace["shank_rate_ref"], "k--", lw=1, label="reference")
    a.plot(t, trace["shank_rate"], lw=1.2, label="simulated")
    a.set_ylabel("shank rate [rad/s]")
    a.legend(fontsize=8)
    a = ax[1, 0]
    a.plot(t, trace["knee_torque_ref"], "k--", lw=1, label="inverse dynamics (reference)")
    a.plot(t, trace["actuator_torque"], lw=1, label="actuator M_hyd")
    a.set_ylabel("knee torque [N·m]")
    a.legend(fontsize=8)
    a = ax[1, 1]
    a.plot(t, trace["grf_torque_ref"], "k--", lw=1, label="data")
    a.plot(t, trace["grf_torque"], lw=1, label="simulated")
    a.set_ylabel("GRF knee moment [N·m]")
    a.legend(fontsize=8)
    a = ax[2, 0]
    for i, c in enumerate("ABCD"):
        a.plot(t, trace[f"pressures_{i}"] / 1e5, lw=0.9, label=c)
    a.set_ylabel("chamber pressure [bar]")
    a.set_xlabel("t [s]")
    a.legend(fontsize=8, ncol=4)
    a = ax[2, 1]
    a.plot(t, trace["energy_in"], lw=1.2, label="E_in (net)")
    a.plot(t, trace["energy_drawn"], lw=1, ls=":", label="drawn from the supply rails")
    a.set_ylabel("energy [J]")
    a.set_xlabel("t [s]")
    b = a.twinx()
    b.step(t, trace["force_level"], where="post", color="0.5", lw=0.7)
    b.set_ylabel("force level", color="0.4")
    a.legend(fontsize=8, loc="upper left")
    return finish_figure(fig, path, title, dpi=110)
