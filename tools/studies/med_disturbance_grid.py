"""The thesis's disturbance study on MedSwing-v0 (Kreuk 2021, Figs. 8-11): success of the
controllers over a grid of 10 ms pulses, magnitude × onset, on the swing leg, the stance leg and
the hip (docs/RESULTS-MED.md, "Disturbance grid"):

    python -m tools.studies.med_disturbance_grid --out results/med-disturbance-grid [--jobs 2] [--quick]

Plant = model = Table II from the shipped toe-off, z_ref = 0.7 m, no noise; one deterministic run
per cell. A cell succeeds when the heel strike lands within 1 cm of z_ref; a fall (|θ| > π/2) or
no heel strike within the episode is a miss. Pulses on a leg are torques (N·m), on the hip a
horizontal force (N), as the environment's ``disturbance`` option. Writes ``grid.csv`` (one row
per run), ``grid.json`` (the settings, the command, the success rate per controller and segment)
and ``success_maps.png`` (controller × segment, |z_hs − z_ref| over magnitude × onset, the
successes ringed, the falls crossed). One line per run as it ends.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import multiprocessing
import sys
import time
from pathlib import Path

import numpy as np

from baselines.med import MED_CONTROLLERS
from exo_env.med.env import MedSwingEnv
from exo_env.outdir import atomic_output_dir

CONTROLLERS = (
    "pd-swing",
    "parabolic",
    "mld-thesis-l0",
    "mld-l0",
    "mld-l0-landing",
    "nmpc-thesis",
    "nmpc",
    "nmpc-event",
    "nmpc-event-landing",
)
SEGMENTS = ("swing_leg", "stance_leg", "hip")
AMPLITUDES = (-50.0, -25.0, -10.0, -5.0, 5.0, 10.0, 25.0, 50.0)  # N·m on a leg, N on the hip
ONSETS_S = (0.0, 0.05, 0.1, 0.15, 0.2, 0.25)  # s after toe-off (the swing lasts ≈ 0.4 s)
QUICK = {"amplitudes": (-25.0, 25.0), "onsets": (0.0, 0.1)}
Z_REF_M = 0.7
TOLERANCE_M = 0.01


def run_cell(cell: tuple[str, str, float, float]) -> dict:
    """One closed-loop swing with one pulse: its landing and whether it succeeded."""
    name, segment, amplitude, onset = cell
    env = MedSwingEnv(
        z_ref=Z_REF_M,
        disturbance={"segment": segment, "amplitude": amplitude, "onset_s": onset, "duration_s": 0.01},
    )
    controller = MED_CONTROLLERS[name]()
    obs, info = env.reset(seed=0)
    controller.reset(0, env.describe())
    t0 = time.perf_counter()
    while True:
        obs, _, terminated, truncated, info = env.step(controller.act(obs))
        if terminated or truncated:
            break
    landed = info["terminated_by"] == "heel_strike"
    z = float(info["z_hs"]) if landed else None
    return {
        "controller": name,
        "segment": segment,
        "amplitude": amplitude,
        "onset_s": onset,
        "terminated_by": info["terminated_by"],
        "z_hs_m": z,
        "abs_error_m": None if z is None else abs(z - Z_REF_M),
        "success": int(z is not None and abs(z - Z_REF_M) <= TOLERANCE_M),
        "wall_s": time.perf_counter() - t0,
    }


def success_maps(rows: list[dict], controllers, segments, amplitudes, onsets, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        len(controllers),
        len(segments),
        figsize=(3.0 * len(segments) + 1.2, 2.2 * len(controllers) + 0.6),
        squeeze=False,
        layout="constrained",
    )
    by = {(r["controller"], r["segment"], r["amplitude"], r["onset_s"]): r for r in rows}
    image = None
    for (i, name), (j, seg) in itertools.product(enumerate(controllers), enumerate(segments)):
        ax = axes[i][j]
        err = np.full((len(amplitudes), len(onsets)), np.nan)
        for (a, amp), (b, on) in itertools.product(enumerate(amplitudes), enumerate(onsets)):
            r = by[(name, seg, amp, on)]
            if r["abs_error_m"] is not None:
                err[a, b] = 100.0 * r["abs_error_m"]
            if r["success"]:
                ax.plot(b, a, "o", mfc="none", mec="k", ms=7)
            elif r["z_hs_m"] is None:
                ax.plot(b, a, "x", color="k", ms=6)
        image = ax.imshow(np.clip(err, 0, 10), origin="lower", aspect="auto", cmap="viridis_r", vmin=0, vmax=10)
        rate = np.mean([by[(name, seg, a, o)]["success"] for a in amplitudes for o in onsets])
        ax.set_title(f"{name}, {seg.replace('_', ' ')}: {100 * rate:.0f} %", fontsize=8)
        ax.set_xticks(range(len(onsets)), [f"{1000 * o:.0f}" for o in onsets], fontsize=6)
        ax.set_yticks(range(len(amplitudes)), [f"{a:g}" for a in amplitudes], fontsize=6)
        if i == len(controllers) - 1:
            ax.set_xlabel("onset after toe-off [ms]", fontsize=7)
        if j == 0:
            ax.set_ylabel("pulse [N·m; N on the hip]", fontsize=7)
    fig.colorbar(image, ax=axes, shrink=0.4, label="|z_hs − z_ref| [cm], clipped at 10 (o: ≤ 1 cm, x: fall)")
    fig.suptitle(f"MedSwing-v0, Table II from the shipped toe-off, z_ref = {Z_REF_M} m: 10 ms pulses", fontsize=9)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--controllers", nargs="+", default=list(CONTROLLERS))
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    ap.add_argument("--quick", action="store_true", help="two magnitudes × two onsets")
    ap.add_argument("--out", type=Path, required=True, help="directory for grid.csv / grid.json / success_maps.png")
    args = ap.parse_args(argv)
    unknown = [c for c in args.controllers if c not in MED_CONTROLLERS]
    if unknown:
        raise SystemExit(f"--controllers: unknown {', '.join(unknown)} (known: {', '.join(MED_CONTROLLERS)})")
    amplitudes = QUICK["amplitudes"] if args.quick else AMPLITUDES
    onsets = QUICK["onsets"] if args.quick else ONSETS_S
    cells = list(itertools.product(args.controllers, SEGMENTS, amplitudes, onsets))
    print(
        f"{len(cells)} runs: {len(args.controllers)} controllers × {len(SEGMENTS)} segments × "
        f"{len(amplitudes)} magnitudes × {len(onsets)} onsets, {args.jobs} processes",
        flush=True,
    )
    rows: list[dict] = []
    t0 = time.perf_counter()
    with atomic_output_dir(args.out, overwrite=True) as tmp:
        with multiprocessing.get_context("fork").Pool(max(1, args.jobs)) as pool:
            for r in pool.imap(run_cell, cells):
                rows.append(r)
                shown = "fall" if r["z_hs_m"] is None else f"z_hs {r['z_hs_m']:.3f} m"
                print(
                    f"[{len(rows)}/{len(cells)}] {r['controller']} {r['segment']} {r['amplitude']:+g} at "
                    f"{1000 * r['onset_s']:.0f} ms: {shown}{' (success)' if r['success'] else ''} "
                    f"({time.perf_counter() - t0:.0f} s)",
                    flush=True,
                )
        with open(tmp / "grid.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        rates = {
            c: {
                s: float(np.mean([r["success"] for r in rows if r["controller"] == c and r["segment"] == s]))
                for s in SEGMENTS
            }
            for c in args.controllers
        }
        doc = {
            "command": "python -m tools.studies.med_disturbance_grid "
            + " ".join(argv if argv is not None else sys.argv[1:]),
            "z_ref_m": Z_REF_M,
            "tolerance_m": TOLERANCE_M,
            "amplitudes": list(amplitudes),
            "onsets_s": list(onsets),
            "pulse_duration_s": 0.01,
            "success_rate": rates,
            "wall_time_s": time.perf_counter() - t0,
        }
        (tmp / "grid.json").write_text(json.dumps(doc, indent=1), encoding="utf-8")
        success_maps(rows, args.controllers, SEGMENTS, amplitudes, onsets, tmp / "success_maps.png")
    print("success rate (controller × segment):")
    for c, by_seg in rates.items():
        print(f"  {c:20s} " + "  ".join(f"{s} {100 * v:5.1f} %" for s, v in by_seg.items()))
    print(f"wrote {args.out}/grid.csv, grid.json, success_maps.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
