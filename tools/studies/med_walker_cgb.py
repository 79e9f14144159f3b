"""A compass-gait model per walker: the grey-box estimation of `exo fit-cgb` (Eq. 7, Table I's
bounds, the thesis's criterion) on every shipped cycle's own right swing, and what each model
does without torque against the recorded step (docs/RESULTS-MED.md, "A model per walker"):

    python -m tools.studies.med_walker_cgb --out results/med-walker-cgb [--gaits NAME ...] [--write]

Per cycle: the fitted (m, m_H, a, φ1, φ2) with the subject's mass (2m + m_H fixed), the NRMSE of
θ1 and θ2 from toe-off, which parameters sit on a bound, and the landing under u ≡ 0 of the fitted
model and of Table II from the recorded toe-off (t_hs, z_hs, or a fall) beside the recorded step
(t_rec, z_rec). Writes ``walker_cgb.csv``, ``walker_cgb.md`` and ``walker_cgb.png`` (z_hs at u ≡ 0
against z_rec). ``--write`` ships each fit beside its cycle as ``data/gait/NAME_cgb.yaml`` and
names it in the cycle's sidecar (``cgb_params``), where ``MedSwingEnv(cgb="walker")`` finds it.
Each cycle's line is printed when its fit ends.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from exo_env.gait import load_gait
from exo_env.gait.cycle import GAIT_DIR, list_shipped_gaits
from exo_env.med.identify import FIT_NAMES, fit_bounds, fit_cgb, landing_without_torque
from exo_env.med.params import cgb_array, load_cgb
from exo_env.med.state_map import recorded_swing
from exo_env.outdir import atomic_output_dir

COMMAND = "python -m tools.studies.med_walker_cgb --write"


def fit_walker(name: str) -> dict:
    """The fit of one shipped cycle and its landings (module docstring)."""
    swing = recorded_swing(load_gait(name))
    res = fit_cgb(swing.t, swing.x, swing.subject_mass_kg, criterion="angles")
    lo, hi = fit_bounds(load_cgb("kreuk2021_initial_guess"))
    on_bound = [
        FIT_NAMES[i] for i in range(4) if min(res.vector[i] - lo[i], hi[i] - res.vector[i]) < 1e-6 * (hi[i] - lo[i])
    ]
    t_fit, z_fit = landing_without_torque(swing.x[0], cgb_array(res.params))
    t_t2, z_t2 = landing_without_torque(swing.x[0], cgb_array(load_cgb("kreuk2021_table2")))
    q = res.params
    return {
        "gait": name,
        "leg_mass_kg": q.leg_mass_kg,
        "hip_mass_kg": q.hip_mass_kg,
        "a_m": q.a_m,
        "phi1_rad": q.phi1_rad,
        "phi2_rad": q.phi2_rad,
        "on_bound": " ".join(on_bound),
        "nrmse_theta1": res.nrmse_theta1,
        "nrmse_theta2": res.nrmse_theta2,
        "t_rec_s": swing.duration_s,
        "z_rec_m": swing.z_hs_m,
        "t_hs_fit_s": t_fit,
        "z_hs_fit_m": z_fit,
        "t_hs_table2_s": t_t2,
        "z_hs_table2_m": z_t2,
        "_params": q,
        "_mass": swing.subject_mass_kg,
    }


def ship(row: dict) -> Path:
    """Write ``data/gait/NAME_cgb.yaml`` and name it in the sidecar (its formatting kept)."""
    import yaml

    name, q = row["gait"], row["_params"]
    path = GAIT_DIR / f"{name}_cgb.yaml"
    header = (
        f"# CGB fitted to the right swing of {name} ({COMMAND}; exo fit-cgb, criterion angles: Eq. 7,\n"
        f"# Table I's bounds, total mass fixed to the subject's {row['_mass']} kg); NRMSE θ1/θ2 from toe-off:\n"
        f"# {row['nrmse_theta1']:.3f}/{row['nrmse_theta2']:.3f}. MedSwingEnv(gait='{name}', cgb='walker') uses it.\n"
    )
    path.write_text(header + yaml.safe_dump(q.to_dict(), sort_keys=False), encoding="utf-8")
    sidecar = GAIT_DIR / f"{name}.json"
    text = sidecar.read_text(encoding="utf-8")
    meta = json.loads(text)
    ascii_only = text.isascii()
    meta["cgb_params"] = path.name
    out = json.dumps(meta, indent=2, ensure_ascii=ascii_only) + ("\n" if text.endswith("\n") else "")
    sidecar.write_text(out, encoding="utf-8")
    return path


def _fmt(v: float | None, digits: int) -> str:
    return "fall" if v is None else f"{v:.{digits}f}"


def markdown(rows: list[dict]) -> str:
    head = (
        "| cycle | m [kg] | m_H [kg] | a [m] | φ1 [rad] | φ2 [rad] | on a bound | NRMSE θ1 / θ2 "
        "| recorded step: t [s], z [m] | u ≡ 0, own fit: t_hs, z_hs | u ≡ 0, Table II: t_hs, z_hs |"
    )
    lines = [head, "|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(
            f"| `{r['gait']}` | {r['leg_mass_kg']:.2f} | {r['hip_mass_kg']:.2f} | {r['a_m']:.3f} | "
            f"{r['phi1_rad']:.3f} | {r['phi2_rad']:.3f} | {r['on_bound'] or '–'} | "
            f"{r['nrmse_theta1']:.2f} / {r['nrmse_theta2']:.2f} | "
            f"{r['t_rec_s']:.3f}, {r['z_rec_m']:.3f} | {_fmt(r['t_hs_fit_s'], 3)}, {_fmt(r['z_hs_fit_m'], 3)} | "
            f"{_fmt(r['t_hs_table2_s'], 3)}, {_fmt(r['z_hs_table2_m'], 3)} |"
        )
    return "\n".join(lines) + "\n"


def figure(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 4.5))
    z_rec = np.array([r["z_rec_m"] for r in rows])
    for key, marker, label in (("z_hs_fit_m", "o", "own fit"), ("z_hs_table2_m", "x", "Table II")):
        z = np.array([np.nan if r[key] is None else r[key] for r in rows])
        ax.plot(z_rec, z, marker, label=f"{label} ({int(np.sum(np.isnan(z)))} falls, not drawn)")
    lim = [0.3, 1.0]
    ax.plot(lim, lim, "k:", lw=0.8, label="z_hs = z_rec")
    ax.set(
        xlabel="recorded step z_rec [m]", ylabel="z_hs under u ≡ 0 from the recorded toe-off [m]", xlim=lim, ylim=lim
    )
    ax.set_title("The compass-gait model of each walker, without torque")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--gaits", nargs="+", default=None, help="shipped cycles (default: every one)")
    ap.add_argument(
        "--write", action="store_true", help="ship each fit as data/gait/NAME_cgb.yaml and name it in the sidecar"
    )
    ap.add_argument("--out", type=Path, default=None, help="directory for walker_cgb.csv / .md / .png")
    args = ap.parse_args(argv)
    names = args.gaits or list_shipped_gaits()
    unknown = sorted(set(names) - set(list_shipped_gaits()))
    if unknown:
        raise SystemExit(f"--gaits: no shipped cycle named {', '.join(unknown)}")
    rows = []
    for i, name in enumerate(names):
        row = fit_walker(name)
        rows.append(row)
        shipped = f"; shipped {ship(row).name}" if args.write else ""
        print(
            f"[{i + 1}/{len(names)}] {name}: NRMSE {row['nrmse_theta1']:.2f}/{row['nrmse_theta2']:.2f}; u ≡ 0 lands "
            f"{_fmt(row['z_hs_fit_m'], 3)} m (Table II {_fmt(row['z_hs_table2_m'], 3)}), "
            f"recorded {row['z_rec_m']:.3f} m{shipped}",
            flush=True,
        )
    table = markdown(rows)
    print(table)
    if args.out is not None:
        with atomic_output_dir(args.out, overwrite=True) as tmp:
            public = [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows]
            with open(tmp / "walker_cgb.csv", "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(public[0]))
                w.writeheader()
                w.writerows(public)
            (tmp / "walker_cgb.md").write_text(table, encoding="utf-8")
            figure(rows, tmp / "walker_cgb.png")
        print(f"wrote {args.out}/walker_cgb.csv, walker_cgb.md, walker_cgb.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
