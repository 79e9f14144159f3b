"""``exo leaderboard``: every controller on the protocol's test walkers, scenarios and evaluation
seeds, one citable table (docs/PROTOCOL.md).

For each controller × scenario the table gives the mean of each metric over the walker × seed
cells with a 95 % bootstrap confidence interval (the cells resampled with replacement), and the
paired difference of the angle error against the best MPC of that scenario (the MPC-family
controller with the lowest mean e_φ2,rms there), paired on the same walker and seed, with its
interval. Best-found sequences (``exo_harness.best_found``: the true simulator, noise none,
the whole future known) are searched on each test walker at the protocol's switch budgets:
reachable points, drawn as a line in the Pareto figures; a target, not a limit.

Each controller's ``provenance`` (what it was tuned and selected on) is checked against the
protocol (:func:`exo_harness.protocol.violations`) and shown beside its row; a controller of a
user's package without one is marked "not recorded".

Output directory (staged, renamed into place at the end: an interrupted run leaves nothing that
looks complete):

* ``leaderboard.md``: the tables (one per scenario) and the figures;
* ``leaderboard.csv``: one row per controller × scenario × metric (mean, CI, n);
* ``leaderboard.json``: the protocol (version, walkers, seeds, scenarios), the code revision and
  source hash, the SHA-256 of the gaits, configurations and policies used, each controller's
  family and provenance, the table, the paired differences and the best-found points;
* ``runs.json``: every run's record (as ``exo compare``'s ``summary.json``);
* ``figures/pareto_SCENARIO.png``: e_φ2,rms against E_in and against n_F,sw, each controller a
  point with its intervals, the best-found points as a line.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import subprocess
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.outdir import atomic_output_dir
from exo_harness import protocol as P
from exo_harness import registry as R
from exo_harness.harness import make_specs, print_progress, registered_controllers, run_many
from exo_harness.jsonable import jsonable
from exo_harness.trace import write_csv_atomic, write_text_atomic

LEADERBOARD_FORMAT = "exo-leaderboard/1"
ENV = "knee-exo"
#: (metric, unit, label) of the table, in its column order
TABLE_METRICS: tuple[tuple[str, str, str], ...] = (
    ("e_pos_rms_deg", "°", "e_φ2,rms"),
    ("e_vel_rms_rad_s", "rad/s", "e_φ̇2,rms"),
    ("e_mgrf_rms_nm", "N·m", "e_MGRF,rms"),
    ("energy_in_j", "J", "E_in"),
    ("n_force_switches", "-", "n_F,sw"),
    ("max_abs_pos_err_deg", "°", "max \\|e_φ2\\|"),
)
PAIRED_METRICS = ("e_pos_rms_deg", "energy_in_j", "n_force_switches")
N_BOOTSTRAP = 2000
CONFIDENCE = 0.95
BOOTSTRAP_SEED = 0  # the intervals are reproducible


# ------------------------------------------------------------------------------ statistics
def bootstrap_mean(values: Sequence[float], n_boot: int = N_BOOTSTRAP, seed: int = BOOTSTRAP_SEED) -> dict[str, float]:
    """Mean of ``values`` (the walker × seed cells) and its percentile bootstrap interval at
    :data:`CONFIDENCE`: the cells resampled with replacement ``n_boot`` times. One cell: the
    interval is the value itself."""
    x = np.asarray([v for v in values if v is not None], dtype=float)
    if x.size == 0:
        return {"mean": float("nan"), "lo": float("nan"), "hi": float("nan"), "n": 0}
    if x.size == 1:
        return {"mean": float(x[0]), "lo": float(x[0]), "hi": float(x[0]), "n": 1}
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, x.size, size=(n_boot, x.size))].mean(axis=1)
    a = (1.0 - CONFIDENCE) / 2.0
    lo, hi = np.quantile(means, [a, 1.0 - a])
    return {"mean": float(x.mean()), "lo": float(lo), "hi": float(hi), "n": int(x.size)}


def paired_difference(
    runs: Mapping[tuple[str, int], Mapping[str, Any]], ref: Mapping[tuple[str, int], Mapping[str, Any]], key: str
) -> dict[str, float]:
    """Mean over the shared (walker, seed) cells of ``runs[cell][key] − ref[cell][key]``, with
    its bootstrap interval (the cells resampled, each keeping its pair)."""
    cells = sorted(set(runs) & set(ref))
    d = [runs[c][key] - ref[c][key] for c in cells if runs[c].get(key) is not None and ref[c].get(key) is not None]
    return bootstrap_mean(d)


# ------------------------------------------------------------------------------ provenance, hashes
def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def gait_hashes(walkers: Sequence[str]) -> dict[str, dict[str, str]]:
    """SHA-256 of each walker's cycle, sidecar, leg and contact files."""
    from exo_env.gait.cycle import GAIT_DIR, load_sidecar

    out = {}
    for name in walkers:
        meta = load_sidecar(name)
        files = [f"{name}.csv", f"{name}.json", meta.get("leg_params"), meta.get("contact_params")]
        out[name] = {f: _sha256(GAIT_DIR / f) for f in files if f and (GAIT_DIR / f).is_file()}
    return out


def config_hashes() -> dict[str, str]:
    """SHA-256 of every shipped configuration file (hydraulics, transmission, legs, contact, training)."""
    from exo_env.paths import CONFIG_DIR

    return {str(p.relative_to(CONFIG_DIR)): _sha256(p) for p in sorted(CONFIG_DIR.rglob("*.yaml"))}


def policy_hashes(controllers: Sequence[str]) -> dict[str, dict[str, str]]:
    """SHA-256 of the files a learned controller decides with (its policy directory's weights,
    normalisation and metadata), for each controller that names a ``policy_dir``."""
    out = {}
    for name in controllers:
        entry = R.entry(ENV, name)
        provenance = dict(entry.provenance or {}) if entry else {}
        folder = provenance.get("policy_dir")
        if not folder:
            continue
        d = Path(folder)
        out[name] = {p.name: _sha256(p) for p in sorted(d.iterdir()) if p.suffix in (".npz", ".json", ".yaml")}
    return out


def code_revision() -> dict[str, Any]:
    """The git revision of a source checkout (with ``dirty`` if it has uncommitted changes), and
    the SHA-256 of the project's Python sources either way (an installed copy has no git)."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for pkg in ("exo_env", "exo_harness", "baselines", "agents"):
        for p in sorted((root / pkg).rglob("*.py")):
            digest.update(p.relative_to(root).as_posix().encode())
            digest.update(p.read_bytes())
    rev: dict[str, Any] = {"source_sha256": digest.hexdigest(), "git": None, "dirty": None}
    if (root / ".git").exists():
        try:
            head = subprocess.run(
                ["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10, check=True
            ).stdout.strip()
            status = subprocess.run(
                ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                capture_output=True,
                text=True,
                timeout=10,
                check=True,
            ).stdout
            rev.update(git=head, dirty=bool(status.strip()))
        except (OSError, subprocess.SubprocessError):
            pass
    return rev


def controller_meta(name: str) -> dict[str, Any]:
    """Family, provenance and the protocol check of controller ``name``."""
    entry = R.entry(ENV, name)
    provenance = None if entry is None else entry.provenance
    problems = P.violations(provenance, name)
    status = "complies" if not problems else ("not recorded" if provenance is None else "violates the protocol")
    return {
        "family": "" if entry is None else entry.family,
        "provenance": jsonable(dict(provenance)) if provenance else None,
        "protocol": status,
        "problems": problems,
    }


# ------------------------------------------------------------------------------ the run
@dataclasses.dataclass
class LeaderboardResult:
    out: Path
    document: dict[str, Any]
    wall_time_s: float


def run_leaderboard(
    out: str | Path,
    controllers: Sequence[str] | None = None,
    quick: bool = False,
    jobs: int | None = None,
    overwrite: bool = False,
    figures: bool = True,
    best_found: bool = True,
    controller_params: Mapping[str, Mapping[str, Any]] | None = None,
    command: str = "",
    progress: Callable[..., None] | None = print_progress,
    notice: Callable[[str], None] = print,
    protocol: P.Protocol | None = None,
) -> LeaderboardResult:
    """Run the protocol (``quick``: its preview) for ``controllers`` (default: every registered
    knee-exo controller; ``module:attribute`` for a user's own) and write ``out``. ``protocol``
    replaces the protocol's walkers, seeds and scenarios (for tests and studies: such a table is
    not the headline)."""
    from exo_harness.request import check_controller_params

    t0 = time.perf_counter()
    proto = protocol or P.protocol(quick)
    controllers = list(controllers or registered_controllers(ENV))
    controller_params = check_controller_params(controllers, controller_params, ENV)
    specs = []
    for walker in proto.walkers:
        specs += make_specs(
            controllers,
            proto.scenarios,
            proto.seeds,
            gait=walker,
            keep_trace=False,
            controller_params=controller_params,
        )
    meta = {c: controller_meta(c) for c in controllers}
    with atomic_output_dir(out, overwrite) as staging:
        notice(
            f"exo leaderboard: {len(controllers)} controller(s) × {len(proto.walkers)} test walker(s) × "
            f"{len(proto.scenarios)} scenario(s) × {len(proto.seeds)} seed(s) = {len(specs)} runs -> {out}"
        )
        # on a first run the search compiles beside the controllers, not after the runs
        warm = [("the best-found search", _compile_search)] if best_found else []
        outcomes = run_many(specs, jobs=jobs, progress=progress, warm=warm)
        records = [o.record for o in outcomes]
        fronts = search_fronts(proto, jobs, notice) if best_found else {}
        doc = build_document(proto, controllers, meta, records, fronts, command)
        doc["wall_time_s"] = time.perf_counter() - t0
        write_outputs(staging, doc, records, figures)
    return LeaderboardResult(Path(out), doc, time.perf_counter() - t0)


def _compile_search() -> None:
    from exo_harness.best_found import compile_search

    compile_search()


def search_fronts(proto: P.Protocol, jobs: int | None, notice: Callable[[str], None]) -> dict[str, Any]:
    """Best-found sequences on each test walker at the protocol's switch budgets (quick: a small beam)."""
    from exo_harness import best_found as B

    beam, per_level = (B.QUICK["beam"], B.QUICK["per_level"]) if proto.quick else (B.DEFAULT_BEAM, B.DEFAULT_PER_LEVEL)
    fronts = {}
    for walker in proto.walkers:
        t = time.perf_counter()
        doc = B.run_best_found(
            walker, (), (), beam=beam, per_level=per_level, jobs=jobs, budgets=proto.budgets, progress=None
        )
        points = [
            {
                "max_switches": p["max_switches"],
                "within_budget": p["within_budget"],
                **{k: p["metrics"][k] for k, _, _ in TABLE_METRICS},
            }
            for p in doc["points"]
        ]
        fronts[walker] = {"beam": beam, "points": monotone_front(points)}
        notice(
            f"best-found on {walker}: "
            + ", ".join(f"≤{p['max_switches']} sw {p['e_pos_rms_deg']:.3f}°" for p in fronts[walker]["points"])
            + f" ({time.perf_counter() - t:.0f} s)"
        )
    return fronts


def monotone_front(points: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The best-found points by budget, each the better of its own search and the best point of a
    smaller budget: a sequence within a budget is within every larger one, so the front's angle
    error never rises with the budget (a beam search per budget need not find that itself). A
    carried point keeps its metrics and says where it was found (``found_at_budget``)."""
    out: list[dict[str, Any]] = []
    best: dict[str, Any] | None = None  # the lowest-angle-error point within its budget so far
    for p in sorted(points, key=lambda q: q["max_switches"]):
        mine = dict(p)
        if best is not None and (not mine["within_budget"] or best["e_pos_rms_deg"] < mine["e_pos_rms_deg"]):
            mine = {**best, "max_switches": p["max_switches"], "found_at_budget": best["max_switches"]}
        elif mine["within_budget"]:
            best = mine
        out.append(mine)
    return out


def _cells(records: Sequence[Mapping[str, Any]], controller: str, scenario: str) -> dict[tuple[str, int], dict]:
    return {
        (r["gait"], int(r["seed"])): r["metrics"]
        for r in records
        if r["controller"] == controller and r["scenario"] == scenario
    }


def build_document(
    proto: P.Protocol,
    controllers: Sequence[str],
    meta: Mapping[str, Mapping[str, Any]],
    records: Sequence[Mapping[str, Any]],
    fronts: Mapping[str, Any],
    command: str,
) -> dict[str, Any]:
    """The leaderboard's results: per scenario and controller the bootstrap means, the early
    ends, the decision time, and the paired differences against the scenario's best MPC."""
    table: dict[str, dict[str, Any]] = {}
    for scenario in proto.scenarios:
        rows: dict[str, Any] = {}
        for c in controllers:
            cells = _cells(records, c, scenario)
            rs = [r for r in records if r["controller"] == c and r["scenario"] == scenario]
            rows[c] = {
                "metrics": {k: bootstrap_mean([m.get(k) for m in cells.values()]) for k, _, _ in TABLE_METRICS},
                "early_ends": sum(bool(r["terminated_by"]) for r in rs),
                "decision_time_us_median": float(
                    np.median(
                        [
                            r["metrics"]["decision_time_us_median"]
                            for r in rs
                            if r["metrics"].get("decision_time_us_median") is not None
                        ]
                        or [np.nan]
                    )
                ),
            }
        mpcs = [c for c in controllers if meta[c]["family"] == "mpc"]
        best = min(mpcs, key=lambda c: rows[c]["metrics"]["e_pos_rms_deg"]["mean"]) if mpcs else None
        if best is not None:
            ref = _cells(records, best, scenario)
            for c in controllers:
                cells = _cells(records, c, scenario)
                rows[c]["vs_best_mpc"] = {k: paired_difference(cells, ref, k) for k in PAIRED_METRICS}
        table[scenario] = {"best_mpc": best, "controllers": rows}
    return {
        "format": LEADERBOARD_FORMAT,
        "protocol": proto.as_dict(),
        "revision": code_revision(),
        "hashes": {
            "gaits": gait_hashes(proto.walkers),
            "configs": config_hashes(),
            "policies": policy_hashes(controllers),
        },
        "controllers": {c: dict(meta[c]) for c in controllers},
        "confidence": CONFIDENCE,
        "bootstrap": {"resamples": N_BOOTSTRAP, "seed": BOOTSTRAP_SEED, "over": "walker x seed cells"},
        "table": table,
        "best_found": dict(fronts),
        "command": command,
    }


# ------------------------------------------------------------------------------ outputs
def _ci(stat: Mapping[str, float], digits: int) -> str:
    if not np.isfinite(stat["mean"]):
        return "–"
    return f"{stat['mean']:.{digits}f} [{stat['lo']:.{digits}f}, {stat['hi']:.{digits}f}]"


DIGITS = {"e_pos_rms_deg": 3, "e_vel_rms_rad_s": 3, "e_mgrf_rms_nm": 2, "energy_in_j": 1, "n_force_switches": 1}


def scenario_markdown(doc: Mapping[str, Any], scenario: str) -> str:
    """One scenario's table: each controller's means with their 95 % intervals, the paired
    difference of e_φ2,rms against the best MPC, early ends, decision time and protocol status."""
    part = doc["table"][scenario]
    best = part["best_mpc"]
    buf = io.StringIO()
    w = buf.write
    head = [f"{label} [{unit}]" for _, unit, label in TABLE_METRICS]
    w(f"| controller | {' | '.join(head)} | Δe_φ2 vs `{best}` [°] | early ends | decision [µs] | protocol |\n")
    w("|---|" + "---:|" * (len(TABLE_METRICS) + 3) + "---|\n")
    for c, row in part["controllers"].items():
        m = row["metrics"]
        cells = [_ci(m[k], DIGITS.get(k, 2)) for k, _, _ in TABLE_METRICS]
        diff = row.get("vs_best_mpc", {}).get("e_pos_rms_deg")
        d = "–" if diff is None or c == best else _ci(diff, 3)
        status = doc["controllers"][c]["protocol"]
        dt = row["decision_time_us_median"]
        w(
            f"| `{c}` | {' | '.join(cells)} | {d} | {row['early_ends']} | "
            f"{'–' if not np.isfinite(dt) else f'{dt:.1f}'} | {status} |\n"
        )
    return buf.getvalue()


def leaderboard_markdown(doc: Mapping[str, Any], figures: Sequence[str] = ()) -> str:
    proto = doc["protocol"]
    rev = doc["revision"]
    buf = io.StringIO()
    w = buf.write
    w("# Leaderboard" + (" (quick preview, not the headline)" if proto["quick"] else "") + "\n\n")
    seeds = proto["seeds"]
    walkers = ", ".join(f"`{g}`" for g in proto["walkers"])
    seed_text = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}–{seeds[-1]} ({len(seeds)})"
    w(
        f"Protocol `{proto['version']}` (docs/PROTOCOL.md): the test walkers {walkers}"
        f" × evaluation seeds {seed_text} × the scenarios below; code "
        f"`{rev['git'] or 'unknown'}`{' (uncommitted changes)' if rev.get('dirty') else ''}, sources "
        f"`{rev['source_sha256'][:12]}`.\n"
    )
    if doc.get("command"):
        w(f"Command: `{doc['command']}` ({doc.get('wall_time_s', 0):.0f} s).\n")
    w(
        f"\nCells: mean over the {len(proto['walkers'])} × {len(seeds)} walker × seed runs [95 % bootstrap interval, "
        "the runs resampled]. Δe_φ2: the paired difference to the scenario's best MPC (same walker and seed), "
        "with its interval. Protocol: whether the controller's recorded tuning and selection avoid the test "
        "walkers and the evaluation seeds.\n"
    )
    for scenario in proto["scenarios"]:
        w(f"\n## `{scenario}`\n\n")
        w(scenario_markdown(doc, scenario))
    if doc.get("best_found"):
        w(
            "\n## Best-found sequences (true simulator, no noise, the whole future known)\n\n"
            "Reachable points, a target, not a limit: each is a valve sequence found by search and replayed "
            "(`exo best-found`), so the optimum is at least this good; no controller has what the search has.\n\n"
        )
        budgets = proto["best_found_budgets"]
        w("| walker | " + " | ".join(f"≤ {b} switches: e_φ2 [°] / e_φ̇2 [rad/s] / E_in [J]" for b in budgets) + " |\n")
        w("|---|" + "---:|" * len(budgets) + "\n")
        for walker, front in doc["best_found"].items():
            by = {p["max_switches"]: p for p in front["points"]}
            cells = [_front_cell(by.get(b)) for b in budgets]
            w(f"| `{walker}` | " + " | ".join(cells) + " |\n")
        means = []
        for b in budgets:
            pts = [p for f in doc["best_found"].values() for p in f["points"] if p["max_switches"] == b]
            keys = ("e_pos_rms_deg", "e_vel_rms_rad_s", "energy_in_j", "n_force_switches")
            mean = {k: float(np.mean([p[k] for p in pts])) for k in keys} if pts else None
            over = sum(not p.get("within_budget", True) for p in pts)
            cell = _front_cell(mean and {**mean, "within_budget": True})
            means.append(cell + (f" ({over} of {len(pts)} walkers over the budget)" if over else ""))
        w("| mean over the walkers | " + " | ".join(means) + " |\n")
    for fig in figures:
        w(f"\n![{Path(fig).stem}]({fig})\n")
    return buf.getvalue()


def _front_cell(p: Mapping[str, Any] | None) -> str:
    if p is None:
        return "–"
    over = "" if p.get("within_budget", True) else f" ({p['n_force_switches']:g} switches: over the budget)"
    found = f" (the ≤ {p['found_at_budget']} point)" if "found_at_budget" in p else ""
    return f"{p['e_pos_rms_deg']:.3f} / {p['e_vel_rms_rad_s']:.3f} / {p['energy_in_j']:.1f}{over}{found}"


def write_outputs(staging: Path, doc: Mapping[str, Any], records: Sequence[Mapping[str, Any]], figures: bool) -> None:
    paths = []
    if figures:
        for scenario in doc["protocol"]["scenarios"]:
            paths.append(plot_pareto(doc, scenario, staging / "figures" / f"pareto_{scenario}.png"))
    rel = [str(p.relative_to(staging)) for p in paths]
    write_text_atomic(staging / "leaderboard.md", leaderboard_markdown(doc, rel))
    write_text_atomic(staging / "leaderboard.json", json.dumps(jsonable(doc), indent=1) + "\n")
    write_text_atomic(staging / "runs.json", json.dumps(jsonable(list(records)), indent=1) + "\n")
    rows = []
    for scenario, part in doc["table"].items():
        for c, row in part["controllers"].items():
            for k, stat in row["metrics"].items():
                rows.append([scenario, c, k, stat["mean"], stat["lo"], stat["hi"], stat["n"]])
            for k, stat in row.get("vs_best_mpc", {}).items():
                rows.append(
                    [scenario, c, f"{k}_minus_{part['best_mpc']}", stat["mean"], stat["lo"], stat["hi"], stat["n"]]
                )
    write_csv_atomic(
        staging / "leaderboard.csv", ["scenario", "controller", "metric", "mean", "ci_lo", "ci_hi", "n"], rows
    )


def plot_pareto(doc: Mapping[str, Any], scenario: str, path: Path) -> Path:
    """e_φ2,rms against E_in and against n_F,sw: each controller a point with its 95 %
    intervals on both axes; the best-found points (mean over the test walkers per switch budget)
    as a line."""
    from exo_harness.figures import finish_figure, pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    rows = doc["table"][scenario]["controllers"]
    budgets = doc["protocol"]["best_found_budgets"]
    fronts = doc.get("best_found") or {}
    for ax, key, label in ((axes[0], "energy_in_j", "E_in [J]"), (axes[1], "n_force_switches", "n_F,sw")):
        for i, (c, row) in enumerate(rows.items()):
            x, y = row["metrics"][key], row["metrics"]["e_pos_rms_deg"]
            if not (np.isfinite(x["mean"]) and np.isfinite(y["mean"])):
                continue
            ax.errorbar(
                x["mean"],
                y["mean"],
                xerr=[[x["mean"] - x["lo"]], [x["hi"] - x["mean"]]],
                yerr=[[y["mean"] - y["lo"]], [y["hi"] - y["mean"]]],
                fmt="o",
                color=f"C{i % 10}",
                capsize=3,
                label=c,
            )
        if fronts:
            pts = [[p for f in fronts.values() for p in f["points"] if p["max_switches"] == b] for b in budgets]
            line = [(np.mean([p[key] for p in ps]), np.mean([p["e_pos_rms_deg"] for p in ps])) for ps in pts if ps]
            if line:
                xs, ys = zip(*sorted(line))
                ax.plot(xs, ys, "k--", lw=1, marker="s", ms=4, label="best-found (no noise; reachable)")
        ax.set_xlabel(label)
        ax.set_ylabel("e_φ2,rms [deg]")
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7, loc="upper right")
    return finish_figure(fig, path, f"{scenario}: test walkers × evaluation seeds (mean, 95 % interval)")
