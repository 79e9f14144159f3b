"""Figure of the long-horizon MPC's predicted against its realised trajectories (``exo mpc-figure``).

One episode of a harness scenario: the true tracking errors e, ė (from ``info``), the
estimator's ê, and, every ``every`` decisions, the NH-period prediction the controller made for
the sequence it chose, drawn from the decision time on. Where the thin predicted curves leave the
realised one, the model is wrong (dead time, pressure transients, contact memory) or the estimate is.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from baselines.mpc_long import MPCLongController
from exo_env.env import KneeExoEnv
from exo_harness.figures import finish_figure, pyplot
from exo_harness.harness import get_scenario


def record_predictions(scenario: str = "nominal", seed: int = 0, **params: Any) -> dict[str, np.ndarray]:
    """One episode: times [s], true (e, ė), estimated e, and per decision the predicted (e, ė)."""
    env = KneeExoEnv(**get_scenario(scenario).env_kwargs())
    ctl = MPCLongController(**params)
    obs, info = env.reset(seed=seed)
    ctl.reset(seed, env.describe())
    t, e, de, e_est, pred = [info["t"]], [0.0], [0.0], [], []
    while True:
        action = ctl.act(obs)
        e_est.append(ctl.diagnostics["e_est_deg"])
        pred.append(ctl.predicted_trajectory())
        obs, _, term, trunc, info = env.step(action)
        t.append(info["t"])
        e.append(math.degrees(info["shank_angle"] - info["shank_angle_ref"]))
        de.append(info["shank_rate"] - info["shank_rate_ref"])
        if term or trunc:
            break
    return {
        "t": np.array(t),
        "e_deg": np.array(e),
        "de_rad_s": np.array(de),
        "e_est_deg": np.array(e_est),
        "predicted": np.array(pred),
        "dt": np.array(env.dt),
    }


def plot_predictions(path: str | Path, scenario: str = "nominal", seed: int = 0, every: int = 5, **params: Any) -> Path:
    """Write the figure to ``path`` (PNG)."""
    r = record_predictions(scenario, seed, **params)
    plt = pyplot()
    fig, ax = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    t, dt = r["t"], float(r["dt"])
    ax[0].plot(t, r["e_deg"], "k", lw=1.4, label="realised e")
    ax[0].plot(t[:-1], r["e_est_deg"], color="tab:green", lw=0.8, alpha=0.8, label="estimated ê")
    ax[1].plot(t, r["de_rad_s"], "k", lw=1.4, label="realised ė")
    nh = r["predicted"].shape[1]
    for k in range(0, len(r["predicted"]), every):
        tk = t[k] + dt * np.arange(0, nh + 1)
        p = r["predicted"][k]
        lab = f"predicted over NH = {nh}" if k == 0 else None
        ax[0].plot(tk, np.r_[r["e_est_deg"][k], np.degrees(p[:, 0])], color="tab:red", lw=0.8, alpha=0.7, label=lab)
        ax[1].plot(tk[1:], p[:, 1], color="tab:red", lw=0.8, alpha=0.7, label=lab)
    ax[0].set_ylabel("angle error e [deg]")
    ax[1].set_ylabel("rate error ė [rad/s]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8, loc="upper right")
    title = f"mpc-long: predicted vs realised tracking error ({scenario}, seed {seed}, every {every}th decision)"
    return finish_figure(fig, path, title, time_axes=[ax[1]])
