"""``exo compare``: every controller on the thesis's scenarios, with tables, traces and figures.

The same for every environment (``env``: ``knee-exo``, the default, or ``med-swing``); what
differs per environment (scenarios, metrics, table rows, the per-run figures) comes from its
profile (:mod:`exo_harness.envs`). For the knee exoskeleton the tables follow the thesis's.

Output directory layout (written into a hidden staging directory beside ``DIR`` and renamed
into place at the end, so an interrupted run never leaves a summary that looks complete;
:mod:`exo_env.outdir`):

* ``summary.json``: one record per controller × scenario × seed
  (``controller, scenario, seed, gait, metrics, config``, plus ``n_steps``, ``terminated_by``,
  ``wall_time_s``);
* ``aggregate.json``: mean, sample std and worst case over the seeds, with the metric units;
* ``summary.md``, ``summary.csv``: the tables in the layout of the thesis's Tables 5.1, 6.1 and
  6.2, with the thesis's numbers beside ours;
* ``traces/CONTROLLER__SCENARIO__SEED.csv``: the per-step time series of every run;
* ``figures/``: per controller and scenario (first seed) the analogues of the thesis's
  Figures 5.2–5.12, and comparison plots across the controllers.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.outdir import atomic_output_dir
from exo_harness import envs as E
from exo_harness.figures import pyplot, save_figure
from exo_harness.harness import RunOutcome, make_specs, print_progress, run_many
from exo_harness.metrics import aggregate
from exo_harness.request import DEFAULT_SEEDS, CompareRequest
from exo_harness.tables import groups_by, metric_value, summary_table_rows
from exo_harness.trace import write_csv_atomic, write_text_atomic


# ------------------------------------------------------------------------------ running
@dataclasses.dataclass
class CompareResult:
    out: Path
    records: list[dict[str, Any]]
    aggregates: list[dict[str, Any]]
    wall_time_s: float


QUICK = {"seeds": 1, "figure_scenarios": ("nominal",)}  # the README demo: seconds (half a minute uncompiled)


def run_compare(
    out: str | Path,
    controllers: Sequence[str] | None = None,
    scenarios: Sequence[str] | None = None,
    gait: str | None = None,
    seeds: int | Sequence[int] = DEFAULT_SEEDS,
    n_cycles: int | None = None,
    contact: str | None = None,
    jobs: int | None = None,
    overwrite: bool = False,
    figures: bool = True,
    figure_scenarios: Sequence[str] | None = None,
    progress: Callable[..., None] | None = print_progress,
    command: str = "",
    controller_params: Mapping[str, Mapping[str, Any]] | None = None,
    best_found: str | Path | None = None,
    rails: int | None = None,
    env: str = "knee-exo",
    backend: str = "local",
    env_options: Mapping[str, Any] | None = None,
) -> CompareResult:
    """Run ``controllers`` (default: every one registered for ``env``) × ``scenarios`` (default:
    the environment's; for the knee exoskeleton the thesis's) × ``seeds`` (an int N means seeds
    0 … N-1) on ``gait`` (default: the environment's) and write ``out``: :func:`execute` of the
    request these arguments make (:meth:`CompareRequest.build`, which checks them all first).

    ``contact``: the ground-contact configuration (name in ``configs/contact/`` or YAML path) for
    the GRF-model scenarios (default: the one fitted to the gait, ``exo fit-grf``).
    ``figure_scenarios`` limits the per-run figures to these scenarios (default: all).
    ``controller_params``: constructor parameters by controller name (e.g. another policy for
    ``ppo``: ``{"ppo": {"policy_dir": "runs/ppo"}}``).
    ``best_found``: a ``best_found.json`` of ``exo best-found`` (or its directory) on the same
    gait: its reachable points are shown beside the controllers in ``summary.md``.
    ``rails``: the number of pressure rails of every run (``KneeExoEnv(pressure_rails=...)``;
    default: the configuration's); controllers build their force levels from the description.
    ``contact``, ``rails``, ``best_found`` and ``n_cycles`` are knee-exo options.
    ``backend``: where the runs execute, "local" (worker processes) or "ray"
    (:mod:`exo_harness.ray_backend`); the results are the same.
    ``env_options``: further environment overrides for every run, which the environment's
    profile interprets (MedSwing's ``cgb_basis``: ``exo compare --cgb``); recorded in the settings.
    """
    request = CompareRequest.build(
        out,
        controllers,
        scenarios,
        gait=gait,
        seeds=seeds,
        n_cycles=n_cycles,
        contact=contact,
        jobs=jobs,
        overwrite=overwrite,
        figures=figures,
        figure_scenarios=figure_scenarios,
        command=command,
        controller_params=controller_params,
        best_found=best_found,
        rails=rails,
        env=env,
        backend=backend,
        env_options=env_options,
    )
    return execute(request, progress)


def execute(request: CompareRequest, progress: Callable[..., None] | None = print_progress) -> CompareResult:
    """Run a checked one-gait ``request`` (:class:`~exo_harness.request.CompareRequest`) and
    write its directory; nothing of it is checked again."""
    t0 = time.perf_counter()
    r = request
    if r.several_gaits:
        raise ValueError("a request over several gaits runs with exo_harness.compare_gaits.execute_gaits")
    specs = make_specs(
        list(r.controllers),
        list(r.scenarios),
        list(r.seeds),
        gait=r.gait,
        n_cycles=r.n_cycles,
        env_overrides=dict(r.env_overrides) or None,
        controller_params=r.controller_params,
        env=r.env,
    )
    with atomic_output_dir(r.out, r.overwrite) as staging:  # checked before any run

        def save_trace(outcome: RunOutcome) -> None:
            write_trace(staging / "traces" / f"{outcome.spec.tag}.csv", outcome.trace)

        outcomes = run_many(specs, jobs=r.jobs, progress=progress, on_result=save_trace, backend=r.backend)
        best = None
        if r.best_found_doc is not None:
            from exo_harness.best_found import best_found_summary

            best = best_found_summary(r.best_found_doc, str(r.best_found))
        settings = compare_settings(
            r.controllers,
            r.scenarios,
            r.seeds,
            r.gait,
            r.n_cycles,
            r.contact,
            r.command,
            r.controller_params,
            rails=r.rails,
            best_found=best,
            env=r.env,
            env_options=r.env_options or None,
        )
        records, aggregates = write_compare_dir(
            staging, outcomes, list(r.controllers), settings, r.figures, r.figure_scenarios, t0, r.jobs
        )
    return CompareResult(r.out, records, aggregates, time.perf_counter() - t0)


def compare_settings(
    controllers: Sequence[str],
    scenarios: Sequence[str],
    seeds: Sequence[int],
    gait: str,
    n_cycles: int | None,
    contact: str | None,
    command: str,
    controller_params: Mapping[str, Mapping[str, Any]] | None,
    rails: int | None = None,
    best_found: Mapping[str, Any] | None = None,
    env: str = "knee-exo",
    env_options: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The ``settings`` of one gait's comparison (``aggregate.json``, ``summary.md``);
    ``wall_time_s`` is filled in by :func:`write_compare_dir`."""
    return {
        **({"env_options": dict(env_options)} if env_options else {}),
        **({} if env == "knee-exo" else {"env": env}),
        "controllers": list(controllers),
        "scenarios": list(scenarios),
        "seeds": list(seeds),
        "gait": str(gait),
        "n_cycles": n_cycles or 1,
        "contact": contact,
        "pressure_rails": rails,
        "wall_time_s": 0.0,
        "command": command,
        "controller_params": {k: dict(v) for k, v in (controller_params or {}).items()},
        "best_found": best_found,
    }


def write_compare_dir(
    staging: Path,
    outcomes: Sequence[RunOutcome],
    controllers: Sequence[str],
    settings: dict[str, Any],
    figures: bool,
    figure_scenarios: Sequence[str] | None,
    t0: float,
    jobs: int | None = 1,
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The files of one gait's comparison (all but the traces, written as the runs finish) into
    ``staging``: figures (drawn in ``jobs`` processes), then the summaries (their presence marks a
    complete directory). ``settings["wall_time_s"]`` is set to the time since ``t0``. Returns
    (records, aggregates)."""
    prof = E.profile(settings.get("env", "knee-exo"))
    records = [o.record for o in outcomes]
    aggregates = aggregate(
        [{**r, "metrics": {**r["metrics"], **r.get("physical", {})}} for r in records],
        metrics=tuple(prof.metric_units) + tuple(prof.physical_units),
        worst_rule=prof.worst_rule,
    )
    if figures:
        wanted = set(figure_scenarios) if figure_scenarios else set(settings["scenarios"])
        write_figures(staging / "figures", outcomes, aggregates, wanted, prof, jobs)
    settings["wall_time_s"] = time.perf_counter() - t0
    write_text_atomic(
        staging / "aggregate.json",
        json.dumps(
            {
                "units": {**prof.metric_units, **prof.physical_units},
                "settings": settings,
                "groups": aggregates,
            },
            indent=2,
            allow_nan=False,
        )
        + "\n",
    )
    header, rows = summary_table_rows(aggregates, controllers, prof)
    write_csv_atomic(staging / "summary.csv", header, rows)
    write_text_atomic(staging / "summary.md", prof.summary_markdown(aggregates, controllers, settings))
    write_text_atomic(staging / "summary.json", json.dumps(records, indent=2, allow_nan=False) + "\n")
    return records, aggregates


def write_trace(path: Path, trace: Mapping[str, np.ndarray]) -> Path:
    """The trace columns as CSV, one row per control step: floats in their shortest exact
    (round-trip) form, so that the metrics recomputed from the file are the reported ones;
    counters and valve commands as integers; ``nan`` where a row has no value."""
    names = list(trace)
    integer = {
        n
        for n in names
        if np.all(np.isfinite(trace[n]))
        and np.all(trace[n] == np.round(trace[n]))
        and (n.startswith(("valve_", "n_force", "force_level")))
    }
    cols = [
        [str(v) for v in trace[n].astype(np.int64).tolist()]
        if n in integer
        else [repr(v) for v in np.asarray(trace[n], dtype=float).tolist()]
        for n in names
    ]
    return write_csv_atomic(path, names, zip(*cols))


def plot_compare_metrics(
    aggregates: Sequence[Mapping[str, Any]],
    controllers: Sequence[str],
    path: Path,
    prof: E.EnvProfile | None = None,
) -> Path:
    """Bar charts of the table metrics (mean, error bar = sample std, dot = worst case) per
    scenario and controller, with the thesis's values (knee exoskeleton) as black markers."""
    plt = pyplot()
    prof = E.profile(prof or "knee-exo")
    keys = list(prof.bar_metrics)
    labels = {k: f"{p} [{u}]" for k, p, u in E.jsonable_rows(prof.table_rows)}
    by = groups_by(aggregates)
    scenarios = list(dict.fromkeys(g["scenario"] for g in aggregates))
    fig, axes = plt.subplots(2, 4, figsize=(16, 7))
    width = 0.8 / max(1, len(controllers))
    x = np.arange(len(scenarios))
    for ax, key in zip(axes.ravel(), keys):
        for j, c in enumerate(controllers):
            means = [metric_value(by[(c, s)]["mean"], key) if (c, s) in by else None for s in scenarios]
            stds = [metric_value(by[(c, s)]["std"], key) if (c, s) in by else None for s in scenarios]
            worst = [metric_value(by[(c, s)]["worst"], key) if (c, s) in by else None for s in scenarios]
            m = np.array([np.nan if v is None else v for v in means], dtype=float)
            e = np.array([0.0 if v is None else v for v in stds], dtype=float)
            wv = np.array([np.nan if v is None else v for v in worst], dtype=float)
            xs = x - 0.4 + width * (j + 0.5)
            ax.bar(xs, m, width, yerr=e, capsize=2, label=c)
            ax.plot(xs, wv, "k.", ms=4)
            for xi, s in zip(xs, scenarios):
                v = prof.thesis_values(s, c, key)
                if v is not None:
                    ax.plot([xi], [v], "kx", ms=7, mew=1.5)
        finite = [
            v
            for bars in ax.containers
            if hasattr(bars, "datavalues")
            for v in bars.datavalues
            if np.isfinite(v) and v > 0
        ]
        if key.startswith("decision_time_us") and finite and max(finite) > 20 * min(finite):
            ax.set_yscale("log")
        ax.set_title(labels[key], fontsize=9)
        ax.set_xticks(x, scenarios, fontsize=8, rotation=15)
    axes.ravel()[-1].axis("off")
    handles, names = axes.ravel()[0].get_legend_handles_labels()
    title = "bars: mean ± std, dots: worst" + ("\n× : thesis" if prof.thesis_tables else "")
    axes.ravel()[-1].legend(handles, names, loc="center", title=title)
    fig.tight_layout()
    return save_figure(fig, path)


def write_figures(
    fig_dir: Path,
    outcomes: Sequence[RunOutcome],
    aggregates: Sequence[Mapping[str, Any]],
    scenarios: set[str],
    prof: E.EnvProfile | None = None,
    jobs: int | None = 1,
) -> list[Path]:
    """Per controller and scenario (first seed) the run figures (knee exoskeleton: the thesis's);
    per scenario the side-by-side comparison; one bar chart of all the table metrics. With
    ``jobs`` > 1 they are drawn in that many processes (matplotlib draws in one thread: a demo's
    figures took most of its wall time)."""
    prof = E.profile(prof or "knee-exo")
    first: dict[tuple[str, str], RunOutcome] = {}
    for o in outcomes:
        first.setdefault((o.spec.controller, o.spec.scenario.name), o)
    controllers = list(dict.fromkeys(o.spec.controller for o in outcomes))
    # (what, arguments): the bar chart first, the longest to draw
    tasks: list[tuple[str, tuple[Any, ...]]] = [
        ("metrics", (prof.key, list(aggregates), controllers, fig_dir / "compare__metrics.png"))
    ]
    for scenario in dict.fromkeys(o.spec.scenario.name for o in outcomes):
        if scenario not in scenarios:
            continue
        traces = {c: first[(c, scenario)].trace for c in controllers if (c, scenario) in first}
        seed = next(iter(first[(c, scenario)].spec.seed for c in controllers if (c, scenario) in first))
        title = f"all controllers — {scenario} (seed {seed})"
        tasks.append(("compare", (prof.key, traces, fig_dir / f"compare__{scenario}.png", title)))
    for (controller, scenario), o in first.items():
        if scenario not in scenarios or o.trace is None:
            continue
        for kind in prof.run_plots():
            title = f"{controller} — {scenario} (seed {o.spec.seed})"
            tasks.append((kind, (prof.key, o.trace, fig_dir / f"{o.spec.tag}__{kind}.png", title)))
    return _in_listed_order(_draw_figures(tasks, jobs))


def _in_listed_order(paths: list[Path]) -> list[Path]:
    """The run figures, then the comparisons, then the bar chart (the order callers have read)."""
    metrics, rest = paths[0], paths[1:]
    compares = [p for p in rest if p.name.startswith("compare__")]
    runs = [p for p in rest if not p.name.startswith("compare__")]
    return runs + compares + [metrics]


def _draw_figure(task: tuple[str, tuple[Any, ...]]) -> Path:
    what, (env, *args) = task
    prof = E.profile(env)
    if what == "metrics":
        aggregates, controllers, path = args
        return plot_compare_metrics(aggregates, controllers, path, prof)
    if what == "compare":
        return prof.plot_compare_traces(*args)
    return prof.run_plots()[what](*args)


def _draw_figures(tasks: Sequence[tuple[str, tuple[Any, ...]]], jobs: int | None) -> list[Path]:
    """Draw the figures, in ``jobs`` forked processes where the platform forks and torch is not
    loaded here (its thread pools do not survive a fork; a spawned process would spend longer
    importing than drawing), else in this process."""
    import concurrent.futures
    import multiprocessing
    import os
    import sys

    n = min(int(jobs or os.cpu_count() or 1), len(tasks))  # None: a process per core, as run_many
    if n < 2 or "torch" in sys.modules or "fork" not in multiprocessing.get_all_start_methods():
        return [_draw_figure(t) for t in tasks]
    with concurrent.futures.ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("fork")) as pool:
        return list(pool.map(_draw_figure, tasks))
