"""MedSwing-v0 over several strides with the CMG (Kreuk 2021's full gait cycle): the gimbal carried
from swing to swing and returned toward its start angle during the prosthesis's stance:

    python -m tools.studies.med_strides --out results/med-strides [--strides 10] [--seeds 5] [--jobs 2]

Each stride is the prosthetic swing from the walker's recorded toe-off (the environment's
initial-state noise, σ = 0.01 rad / 0.05 rad/s, drawn per stride), the controller landing on
the stride's z_ref (``--z-ref``, cycled), then the prosthesis's stance, as long as the recorded
stance (the cycle's period less its swing). Between swings the gimbal angle γ is

* ``reset``: driven back toward γ0 during the stance at the largest rate the actuator allows,
  |γ̇| ≤ γ̇_max and the reaction torque on the stance leg |H_max cos γ γ̇| ≤ u_max (its torque
  limit), integrated in 1 ms steps;
* ``none``: left where the swing left it (no reset: the momentum budget shrinks stride by stride);
* ``fresh``: γ0 at every swing (the single-swing scenarios' assumption).

The stance itself is not simulated (each swing starts from the recorded toe-off, the walker's
own step in between): what carries over is the actuator's state, which is what the reset is
for. A stride succeeds when its heel strike lands within 1 cm of z_ref; a fall or no heel strike
is a miss. Writes ``strides.csv`` (one row per controller, policy, seed and stride),
``strides.json`` (the settings, the command, the success over the strides per controller and
policy) and ``strides.png`` (γ at each swing start, the landing error per stride, the success
rates). One line per controller, policy and seed as it ends.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import multiprocessing
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from baselines.med import MED_CONTROLLERS
from exo_env.med.env import MedSwingEnv
from exo_env.outdir import atomic_output_dir

CONTROLLERS = ("parabolic", "mld-l0-landing", "nmpc-event-landing")
POLICIES = ("reset", "none", "fresh")
Z_REFS = (0.7, 0.9, 1.1)
SUCCESS_M = 0.01
RESET_STEP_S = 1e-3


def stance_reset(gamma: float, gamma0: float, stance_s: float, h_max: float, rate_max: float, torque_max: float):
    """γ after a stance of ``stance_s`` s driving it toward ``gamma0`` as fast as the limits allow
    (|γ̇| ≤ ``rate_max``, |H_max cos γ γ̇| ≤ ``torque_max``), and the time the return took (s;
    ``stance_s`` if it did not finish)."""
    t = 0.0
    while t < stance_s - 1e-12:
        gap = gamma0 - gamma
        if abs(gap) < 1e-9:
            return gamma0, t
        c = abs(math.cos(gamma)) * h_max
        rate = rate_max if c * rate_max <= torque_max else torque_max / c
        h = min(RESET_STEP_S, stance_s - t)
        step = math.copysign(min(abs(gap), rate * h), gap)
        gamma += step
        t += h
    return gamma, stance_s


def run_strides(controller: str, policy: str, seed: int, strides: int, z_refs: Sequence[float], gait: str):
    """One walk of ``strides`` swings: a row per stride."""
    env = MedSwingEnv(gait=gait, actuator="cmg", randomize={"initial_state": True})
    act = env.actuator
    stance_s = env.gait_cycle.period_s - env.swing.duration_s
    ctrl = MED_CONTROLLERS[controller]()
    gamma = act.gimbal_angle0_rad
    rows = []
    for k in range(strides):
        z_ref = float(z_refs[k % len(z_refs)])
        start = act.gimbal_angle0_rad if policy == "fresh" else gamma
        obs, info = env.reset(seed=1000 * seed + k, options={"z_ref": z_ref, "gimbal_angle": start})
        ctrl.reset(1000 * seed + k, env.describe())
        while True:
            obs, _, term, trunc, info = env.step(ctrl.act(obs))
            if term or trunc:
                break
        landed = info["terminated_by"] == "heel_strike"
        err = info["z_hs"] - z_ref if landed else math.nan
        gamma_end = float(info["gimbal_angle"])
        reset_s = 0.0
        gamma = gamma_end
        if policy == "reset":
            gamma, reset_s = stance_reset(
                gamma_end, act.gimbal_angle0_rad, stance_s, act.h_max, act.gimbal_rate_max_rad_s, act.torque_max_nm
            )
        rows.append(
            {
                "controller": controller,
                "policy": policy,
                "seed": seed,
                "stride": k,
                "z_ref_m": z_ref,
                "gamma_start_rad": start,
                "momentum_start_nms": act.h_max * (1.0 - math.sin(start)),
                "z_hs_m": info["z_hs"] if landed else math.nan,
                "error_m": err,
                "success": int(landed and abs(err) <= SUCCESS_M),
                "terminated_by": info["terminated_by"],
                "momentum_used_nms": info["momentum_used"],
                "gamma_end_rad": gamma_end,
                "reset_time_s": reset_s,
                "gamma_after_stance_rad": gamma,
            }
        )
    return rows


def _job(args):
    return run_strides(*args)


def summary(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for (c, p), rs in itertools.groupby(
        sorted(rows, key=lambda r: (r["controller"], r["policy"])), key=lambda r: (r["controller"], r["policy"])
    ):
        rs = list(rs)
        ok = [r for r in rs if r["success"]]
        out[f"{c}/{p}"] = {
            "controller": c,
            "policy": p,
            "strides": len(rs),
            "success": len(ok) / len(rs),
            "falls": sum(r["terminated_by"] != "heel_strike" for r in rs),
            "min_momentum_start_nms": min(r["momentum_start_nms"] for r in rs),
            "max_reset_time_s": max(r["reset_time_s"] for r in rs),
        }
    return out


def figure(rows: list[dict[str, Any]], controllers: Sequence[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(controllers), 2, figsize=(11, 2.6 * len(controllers)), squeeze=False)
    colors = {"reset": "C0", "none": "C3", "fresh": "C2"}
    for i, c in enumerate(controllers):
        for p in POLICIES:
            rs = sorted(
                (r for r in rows if r["controller"] == c and r["policy"] == p and r["seed"] == 0),
                key=lambda r: r["stride"],
            )
            k = [r["stride"] + 1 for r in rs]
            axes[i, 0].plot(k, [r["gamma_start_rad"] for r in rs], "o-", color=colors[p], label=p)
            axes[i, 1].plot(k, [100 * r["error_m"] for r in rs], "o-", color=colors[p], label=p)
        axes[i, 0].set_ylabel(f"{c}\nγ at swing start [rad]")
        axes[i, 1].set_ylabel("z_hs − z_ref [cm]")
        axes[i, 1].axhspan(-1, 1, color="0.9")
        for ax in axes[i]:
            ax.grid(alpha=0.3)
    axes[0, 0].legend(title="gimbal between swings")
    for ax in axes[-1]:
        ax.set_xlabel("stride (seed 0)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.studies.med_strides", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--strides", type=int, default=10)
    p.add_argument("--seeds", type=int, default=5, help="walks per controller and policy (seeds 0 … N-1)")
    p.add_argument("--controllers", nargs="+", default=list(CONTROLLERS))
    p.add_argument("--z-ref", type=float, nargs="+", default=list(Z_REFS), help="targets [m], cycled over the strides")
    p.add_argument("--gait", default="opensim_subject01")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--overwrite", action="store_true")
    args = p.parse_args(argv)
    unknown = [c for c in args.controllers if c not in MED_CONTROLLERS]
    if unknown:
        p.error(f"unknown controller(s) {unknown}; valid: {', '.join(MED_CONTROLLERS)}")
    if args.strides < 1 or args.seeds < 1:
        p.error("--strides and --seeds must be >= 1")
    jobs = [
        (c, pol, s, args.strides, tuple(args.z_ref), args.gait)
        for c in args.controllers
        for pol in POLICIES
        for s in range(args.seeds)
    ]
    t0 = time.perf_counter()
    print(
        f"{len(jobs)} walks of {args.strides} strides ({len(args.controllers)} controllers × {len(POLICIES)} "
        f"gimbal policies × {args.seeds} seeds) with {args.jobs} process(es)",
        flush=True,
    )
    rows: list[dict[str, Any]] = []
    with atomic_output_dir(args.out, args.overwrite) as staging:
        ctx = multiprocessing.get_context("spawn")
        with ctx.Pool(args.jobs) as pool:
            for n, walk in enumerate(pool.imap_unordered(_job, jobs), start=1):
                rows += walk
                w = walk[0]
                ok = sum(r["success"] for r in walk)
                print(
                    f"  [{n}/{len(jobs)}] {w['controller']} / {w['policy']} / seed {w['seed']}: "
                    f"{ok}/{len(walk)} strides within 1 cm ({time.perf_counter() - t0:.0f} s)",
                    flush=True,
                )
        rows.sort(key=lambda r: (r["controller"], r["policy"], r["seed"], r["stride"]))
        with open(staging / "strides.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        doc = {
            "command": "python -m tools.studies.med_strides " + " ".join(sys.argv[1:] if argv is None else argv),
            "strides": args.strides,
            "seeds": args.seeds,
            "z_ref_m": args.z_ref,
            "gait": args.gait,
            "summary": summary(rows),
            "wall_s": round(time.perf_counter() - t0, 1),
        }
        (staging / "strides.json").write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n")
        figure(rows, args.controllers, staging / "strides.png")
    for key, v in doc["summary"].items():
        print(
            f"{key:32s} success {100 * v['success']:5.1f} % over {v['strides']} strides, {v['falls']} falls, "
            f"H_rem at swing start ≥ {v['min_momentum_start_nms']:.2f} N·m·s, reset ≤ {v['max_reset_time_s']:.2f} s"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
