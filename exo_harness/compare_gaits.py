"""``exo compare --gaits``: the comparison on several gait cycles at once.

All runs (controllers × scenarios × seeds × gaits) go to one process pool
(:func:`exo_harness.harness.run_many`). Output directory:

* ``GAIT/``: per gait the single-gait layout of :mod:`exo_harness.compare` (summary.md, .csv, .json,
  aggregate.json, traces/; figures/ only with ``gait_figures``: drawing every controller's run
  figures on every gait takes longer than simulating the runs, docs/COMMANDS.md, "Figures over several gaits");
* ``summary.md``: one block of tables per gait, then an "over gaits" block whose cells are the
  mean over the gaits of the per-gait means (± the sample std of those means over the gaits;
  worst run over all gaits in brackets);
* ``summary.csv`` (the tables with a leading ``gait`` column, ``over gaits`` for the last block),
  ``summary.json`` (every run), ``aggregate.json`` (per gait and over gaits);
* ``figures/compare__gaits__SCENARIO.png``: per metric one panel, one bar group per gait (and one
  for the mean over gaits), one bar per controller.

Each gait uses its own contact model (the one its sidecar names, ``contact_params``, or the
shipped fit ``configs/contact/NAME.yaml``), unless one is given per gait.
"""

from __future__ import annotations

import io
import json
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.gait import load_gait
from exo_env.outdir import atomic_output_dir
from exo_harness import compare as C
from exo_harness import envs as E
from exo_harness import knee_exo_report as R
from exo_harness.figures import pyplot, save_figure
from exo_harness.harness import RunOutcome, make_specs, print_progress, run_many
from exo_harness.metrics import METRIC_UNITS, _worst
from exo_harness.request import DEFAULT_SEEDS, CompareRequest
from exo_harness.tables import seed_list, settings_lines, summary_table_rows
from exo_harness.trace import write_csv_atomic, write_text_atomic

OVER_GAITS = "over gaits"
FIGURE_METRICS = (
    "e_pos_rms_deg",
    "max_abs_pos_err_deg",
    "e_vel_rms_rad_s",
    "e_mgrf_rms_nm",
    "energy_in_j",
    "n_force_switches",
)


# Metrics whose worst case is the smallest value (as the knee-exo profile's worst_rule).
WORST_OVER_GAITS = {"grf_midstance_min_bw": "min"}


def over_gaits(aggregates: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per (controller, scenario): the mean over the gaits of the per-gait means, the sample std
    of those means over the gaits (None for one gait), the worst run over all gaits."""
    groups: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for g in aggregates:
        groups.setdefault((g["controller"], g["scenario"]), []).append(g)
    result = []
    for (controller, scenario), gs in groups.items():
        entry: dict[str, Any] = {
            "controller": controller,
            "scenario": scenario,
            "gait": OVER_GAITS,
            "gaits": [g["gait"] for g in gs],
            "n_gaits": len(gs),
            "n_runs": sum(g["n_runs"] for g in gs),
            "n_terminated": sum(g["n_terminated"] for g in gs),
            "mean": {},
            "std": {},
            "worst": {},
        }
        for m in gs[0]["mean"]:
            means = [g["mean"].get(m) for g in gs]
            worsts = [g["worst"].get(m) for g in gs]
            if any(v is None for v in means):
                entry["mean"][m] = entry["std"][m] = entry["worst"][m] = None
                continue
            arr = np.asarray(means, dtype=float)
            worst = _worst(np.asarray(worsts, dtype=float), WORST_OVER_GAITS.get(m, "max"))

            def plain(x: Any) -> Any:
                return [float(v) for v in x] if np.ndim(x) else float(x)

            entry["mean"][m] = plain(arr.mean(axis=0))
            entry["std"][m] = plain(arr.std(axis=0, ddof=1)) if len(gs) > 1 else None
            entry["worst"][m] = plain(worst)
        result.append(entry)
    return result


def run_compare_gaits(
    out: str | Path,
    gaits: Sequence[str],
    controllers: Sequence[str] | None = None,
    scenarios: Sequence[str] | None = None,
    seeds: int | Sequence[int] = DEFAULT_SEEDS,
    n_cycles: int | None = None,
    contact: str | Sequence[str] | None = None,
    jobs: int | None = None,
    overwrite: bool = False,
    figures: bool = True,
    figure_scenarios: Sequence[str] | None = None,
    progress: Callable[..., None] | None = print_progress,
    command: str = "",
    controller_params: Mapping[str, Mapping[str, Any]] | None = None,
    backend: str = "local",
    gait_figures: bool = False,
) -> C.CompareResult:
    """:func:`exo_harness.compare.run_compare` on every gait of ``gaits`` (see
    :func:`~exo_harness.request.expand_gaits`), in one process pool; the layout of the module
    docstring. One gait: the single-gait layout. ``figures``: the over-gaits figures;
    ``gait_figures`` (with ``figures``): each gait's single-gait figures as well."""
    request = CompareRequest.build(
        out,
        controllers,
        scenarios,
        seeds=seeds,
        n_cycles=n_cycles,
        contact=contact,
        jobs=jobs,
        overwrite=overwrite,
        figures=figures,
        figure_scenarios=figure_scenarios,
        command=command,
        controller_params=controller_params,
        backend=backend,
        gaits=gaits,
        gait_figures=gait_figures,
    )
    return execute_gaits(request, progress) if request.several_gaits else C.execute(request, progress)


def execute_gaits(request: CompareRequest, progress: Callable[..., None] | None = print_progress) -> C.CompareResult:
    """Run a checked request over several gaits and write its directory (the module docstring)."""
    t0 = time.perf_counter()
    r = request
    out, gaits, controllers, scenarios, seeds = r.out, list(r.gaits), list(r.controllers), list(r.scenarios), r.seeds
    n_cycles, command, controller_params, figures = r.n_cycles, r.command, r.controller_params, r.figures
    contact_labels = list(r.contact_labels)
    names = [load_gait(g).name for g in gaits]
    specs = []
    for g, c in zip(gaits, r.contacts):
        specs += make_specs(
            controllers,
            scenarios,
            list(seeds),
            gait=g,
            n_cycles=n_cycles,
            env_overrides={"contact": c} if c else None,
            controller_params=controller_params,
        )
    folder_of = dict(zip(gaits, names))
    with atomic_output_dir(out, r.overwrite) as staging:

        def save_trace(outcome: RunOutcome) -> None:
            C.write_trace(staging / folder_of[outcome.spec.gait] / "traces" / f"{outcome.spec.tag}.csv", outcome.trace)

        outcomes = run_many(specs, jobs=r.jobs, progress=progress, on_result=save_trace, backend=r.backend)
        per_gait: list[dict[str, Any]] = []
        settings_of: dict[str, dict[str, Any]] = {}
        for g, name, label in zip(gaits, names, contact_labels):
            mine = [o for o in outcomes if o.spec.gait == g]
            settings = C.compare_settings(controllers, scenarios, seeds, g, n_cycles, label, command, controller_params)
            _, aggs = C.write_compare_dir(
                staging / name, mine, controllers, settings, figures and r.gait_figures, r.figure_scenarios, t0
            )
            per_gait += aggs
            settings_of[name] = settings
        pooled = over_gaits(per_gait)
        records = [o.record for o in outcomes]
        wall = time.perf_counter() - t0
        settings = {
            "controllers": controllers,
            "scenarios": scenarios,
            "seeds": list(seeds),
            "gaits": gaits,
            "gait_names": names,
            "contacts": contact_labels,
            "n_cycles": n_cycles or 1,
            "wall_time_s": wall,
            "command": command,
            "controller_params": controller_params,
        }
        if figures:
            for scenario in scenarios:
                plot_over_gaits(
                    per_gait,
                    pooled,
                    controllers,
                    names,
                    scenario,
                    staging / "figures" / f"compare__gaits__{scenario}.png",
                )
        write_text_atomic(
            staging / "aggregate.json",
            json.dumps(
                {"units": METRIC_UNITS, "settings": settings, "groups": per_gait, "over_gaits": pooled},
                indent=2,
                allow_nan=False,
            )
            + "\n",
        )
        header, rows = [], []
        for name in [*names, OVER_GAITS]:
            aggs = pooled if name == OVER_GAITS else [a for a in per_gait if a["gait"] == name]
            h, r = summary_table_rows(aggs, controllers, E.profile("knee-exo"))
            header = ["gait", *h]
            rows += [[name, *row] for row in r]
        write_csv_atomic(staging / "summary.csv", header, rows)
        write_text_atomic(staging / "summary.md", summary_markdown(per_gait, pooled, controllers, names, settings))
        write_text_atomic(staging / "summary.json", json.dumps(records, indent=2, allow_nan=False) + "\n")
    return C.CompareResult(out, records, per_gait + pooled, time.perf_counter() - t0)


def summary_markdown(
    per_gait: Sequence[Mapping[str, Any]],
    pooled: Sequence[Mapping[str, Any]],
    controllers: Sequence[str],
    names: Sequence[str],
    settings: Mapping[str, Any],
) -> str:
    buf = io.StringIO()
    w = buf.write
    w(f"# Controller comparison over {len(names)} gaits\n\n")
    w(
        f"Gaits {', '.join(f'`{n}`' for n in names)}; {settings['n_cycles']} gait cycle(s) per run, seeds "
        f"{seed_list(settings['seeds'])}; controllers {', '.join(f'`{c}`' for c in controllers)}.\n"
    )
    w(settings_lines(settings))
    w(
        "\nOne block per gait (cells as in a single-gait comparison: mean ± sample std over the seeds (worst case); "
        "the per-gait folders hold the traces and run figures), then the block **over gaits**: the mean over the "
        "gaits of the per-gait means ± the sample std of those means over the gaits (the worst run over all gaits). "
        "† = at least one run ended early. Contact model per gait: "
        + ", ".join(f"`{n}`: {c}" for n, c in zip(names, settings["contacts"]))
        + ". The thesis's columns are its "
        "HuMoD results, for reference.\n"
    )
    for name in names:
        w(f"\n## Gait `{name}`\n")
        w(R.tables_markdown([a for a in per_gait if a["gait"] == name], controllers, heading="###"))
    w(f"\n## Over gaits ({len(names)} gaits: mean of the per-gait means)\n")
    w(R.tables_markdown(pooled, controllers, heading="###"))
    return buf.getvalue()


def plot_over_gaits(
    per_gait: Sequence[Mapping[str, Any]],
    pooled: Sequence[Mapping[str, Any]],
    controllers: Sequence[str],
    names: Sequence[str],
    scenario: str,
    path: Path,
) -> Path:
    """Per metric one panel; one bar group per gait and one for the mean over gaits; a bar per
    controller (mean over seeds, error bar = std over seeds; over gaits: std over the gaits)."""
    plt = pyplot()
    labels = {k: f"{p} [{u}]" for k, p, u in R.ROWS}
    by = {(a["controller"], a["gait"]): a for a in [*per_gait, *pooled] if a["scenario"] == scenario}
    groups = [*names, OVER_GAITS]
    fig, axes = plt.subplots(2, 3, figsize=(4 + 2.2 * len(groups), 7))
    width = 0.8 / max(1, len(controllers))
    x = np.arange(len(groups))
    for ax, key in zip(axes.ravel(), FIGURE_METRICS):
        for j, c in enumerate(controllers):
            m = [by[(c, g)]["mean"].get(key) if (c, g) in by else None for g in groups]
            e = [by[(c, g)]["std"].get(key) if (c, g) in by else None for g in groups]
            ax.bar(
                x - 0.4 + width * (j + 0.5),
                [np.nan if v is None else v for v in m],
                width,
                yerr=[0.0 if v is None else v for v in e],
                capsize=2,
                label=c,
            )
        if key == "max_abs_pos_err_deg":
            ax.axhline(R.SPEC_MAX_POS_ERR_DEG, color="0.4", ls=":", lw=1)
        ax.set_title(labels[key], fontsize=9)
        ax.set_xticks(x, groups, fontsize=8, rotation=15)
    axes.ravel()[0].legend(fontsize=8)
    fig.suptitle(f"scenario {scenario}: per gait and over gaits")
    fig.tight_layout()
    return save_figure(fig, path)
