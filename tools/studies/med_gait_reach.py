"""Why the thesis's controllers land short on the gait-driven swing leg: the reach fraction
ρ = (z_hs − z_0)/(z_ref − z_0) of every MedSwing baseline on ``plant="gait"`` (the controllers'
model is the Table II CGB), for targets inside the plant's reach (docs/RESULTS-MED.md,
"Landing distances"):

    python -m tools.studies.med_gait_reach [--z-ref 0.65 0.66 0.7] [--out results/med-gait-reach]

z_0 is the landing under u ≡ 0 and z_5 under u ≡ 5 N·m on the same plant; a target between them is
reachable. Writes ``reach.csv`` (one row per target and controller) and prints the table; each
line is printed when its run ends.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from baselines.med import MED_CONTROLLERS
from exo_env.med.env import MedSwingEnv
from exo_env.outdir import atomic_output_dir

CONTROLLERS = (
    "parabolic",
    "mld-l0",
    "mld-l05",
    "mld-thesis-l0",
    "mld-thesis-l05",
    "nmpc-thesis",
    "nmpc",
    "nmpc-event",
)


def landing(name: str, z_ref: float, seed: int = 0) -> tuple[float | None, float]:
    """(z_hs in m or None without a heel strike, ∫u dt in N·m·s) of one closed-loop swing."""
    env = MedSwingEnv(plant="gait", z_ref=z_ref)
    controller = MED_CONTROLLERS[name]()
    obs, info = env.reset(seed=seed)
    controller.reset(seed, env.describe())
    impulse = 0.0
    while True:
        obs, _, terminated, truncated, info = env.step(controller.act(obs))
        impulse += float(info["torque"]) * env.dt
        if terminated or truncated:
            return info.get("z_hs"), impulse


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--z-ref", type=float, nargs="+", default=[0.65, 0.66, 0.7], help="targets, m")
    ap.add_argument("--out", type=Path, default=None, help="directory for reach.csv (default: print only)")
    args = ap.parse_args(argv)
    rows = []
    for z_ref in args.z_ref:
        z0, _ = landing("zero", z_ref)
        z5, _ = landing("max", z_ref)
        print(f"z_ref {z_ref:.3f} m: u ≡ 0 lands at {z0:.4f} m, u ≡ 5 N·m at {z5:.4f} m", flush=True)
        for name in CONTROLLERS:
            z, impulse = landing(name, z_ref)
            rho = None if z is None else (z - z0) / (z_ref - z0)
            rows.append({"z_ref_m": z_ref, "controller": name, "z_hs_m": z, "rho": rho, "impulse_Nms": impulse})
            shown = "no heel strike" if z is None else f"z_hs {z:.4f} m  ρ {rho:.2f}"
            print(f"  {name:15s} {shown}  ∫u dt {impulse:.3f} N·m·s", flush=True)
    if args.out is not None:
        with atomic_output_dir(args.out) as tmp:
            with open(Path(tmp) / "reach.csv", "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)
        print(f"wrote {args.out / 'reach.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
