"""What the harness knows per environment: its scenarios, how to build it, what a valid action
is, its metric set, its tables and its figures (:class:`EnvProfile`).

The run loop (:mod:`exo_harness.harness`), ``exo compare`` and the figures are shared; an
environment plugs in by a profile registered in :data:`PROFILES` under its harness key
(``knee-exo``, ``med-swing``; :data:`exo_harness.registry.ENV_IDS`), named by its import path;
another package's environment by an entry point of the group ``exo_harness.environments``
(name: its key, value: its profile class), with no change to the harness::

    [project.entry-points."exo_harness.environments"]
    toy = "toyenv:ToyProfile"
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from exo_harness.registry import ENV_ENTRY_POINT_GROUP, load_object

RunPlot = Callable[[Mapping[str, np.ndarray], Path, str], Path]


@dataclasses.dataclass(frozen=True)
class TableRow:
    """A row of the summary tables: metric key (``name`` or ``name[i]``), parameter, unit."""

    key: str
    parameter: str
    unit: str


class EnvProfile:
    """The per-environment part of the harness. Subclasses set the attributes and implement
    the methods; everything a profile returns is plain data (JSON-able records, arrays)."""

    key: str = ""  # harness key (exo compare --env KEY)
    gym_id: str = ""
    title: str = ""  # for headings: "knee exoskeleton (KneeExo-v0)"
    default_gait: str = ""
    scenarios: Mapping[str, Any] = {}
    default_scenarios: tuple[str, ...] = ()
    quick_scenarios: tuple[str, ...] = ()  # ``exo compare --quick`` without --scenarios (empty: the defaults)
    # ``exo compare --quick`` without --controllers: these of the registered ones (empty: all)
    quick_controllers: tuple[str, ...] = ()
    # ``exo compare`` without --scenarios leaves out the default scenarios whose environment
    # cannot be built on the gait (``harness.unavailable_scenarios``), saying why, instead of failing
    leaves_out_unavailable: bool = False
    metric_units: Mapping[str, str] = {}
    # how "worst" over seeds is taken per metric: "max" (lower is better; the default), "min"
    # (higher is better) or "absmax" (the largest magnitude; signed errors)
    worst_rule: Mapping[str, str] = {}
    # metrics that need more than the trace (a record's "physical" block; aggregated and tabled
    # like the run metrics)
    physical_units: Mapping[str, str] = {}
    table_rows: tuple[TableRow, ...] = ()
    bar_metrics: tuple[str, ...] = ()  # the panels of figures/compare__metrics.png
    # the compiled function whose presence in numba's cache says the environment was compiled
    # before (``exo_env.plant.jit.cache_holds``): without it, the harness compiles the
    # controllers in parallel with the environment (``harness.prepare``)
    compiled_kernel: str = ""

    # ---------------------------------------------------------------------------- scenarios
    def get_scenario(self, name: Any) -> Any:
        if not isinstance(name, str):
            if getattr(name, "env", self.key) != self.key:
                raise ValueError(f"scenario {name.name!r} is for {name.env!r}, not {self.key!r}")
            return name
        try:
            return self.scenarios[name]
        except KeyError:
            raise ValueError(
                f"unknown scenario {name!r} for {self.key}; valid scenarios: {', '.join(self.scenarios)}"
            ) from None

    def expand(self, scenario: Any) -> list[tuple[str, dict[str, Any]]]:
        """(label, environment overrides) of the runs a scenario makes per seed (one unlabelled
        run unless the scenario sweeps a parameter)."""
        return [("", {})]

    # ---------------------------------------------------------------------------- runs
    def env_kwargs(self, spec: Any, preview_steps: int = 0) -> dict[str, Any]:
        raise NotImplementedError

    def make_env(self, kwargs: Mapping[str, Any]) -> Any:
        raise NotImplementedError

    def check_action(self, action: Any, env: Any, where: str) -> Any:
        raise NotImplementedError

    def physical_metrics(self, trace: Mapping[str, np.ndarray], env: Any, spec: Any) -> dict[str, Any]:
        """Metrics of the run that need the environment besides the trace (``physical_units``)."""
        return {}

    def run_metrics(self, trace: Mapping[str, np.ndarray], env: Any, spec: Any) -> dict[str, Any]:
        raise NotImplementedError

    def scenario_record(self, scenario: Any) -> dict[str, Any]:
        """The record's ``config.scenario``: the scenario's fields."""
        return dataclasses.asdict(scenario)

    def config_env(self, env: Any, kwargs: Mapping[str, Any]) -> dict[str, Any]:
        """The record's ``config.env``: the arguments and what they resolved to."""
        return dict(kwargs)

    def abnormal_end(self, info: Mapping[str, Any]) -> str:
        """``terminated_by`` of the record: empty when the episode ended as it should."""
        return info.get("terminated_by", "") or ""

    def progress_text(self, metrics: Mapping[str, Any]) -> str:
        return ""

    def gait_name(self, env: Any) -> str:
        return env.gait_cycle.name

    # ---------------------------------------------------------------------------- outputs
    def run_plots(self) -> Mapping[str, RunPlot]:
        return {}

    def plot_compare_traces(self, traces: Mapping[str, Mapping[str, np.ndarray]], path: Path, title: str) -> Path:
        """Every controller's trace over time, one panel per column the traces share (up to
        six, in the first trace's order; the decision times left out): a profile draws its own
        comparison by overriding this."""
        from exo_harness.figures import finish_figure, pyplot

        first = next(iter(traces.values()))
        columns = [
            c for c in first if c != "t" and not c.startswith("decision_") and all(c in tr for tr in traces.values())
        ][:6]
        plt = pyplot()
        n = max(1, len(columns))
        fig, ax = plt.subplots(n, 1, figsize=(9, 2.2 * n), sharex=True, squeeze=False)
        for a, column in zip(ax[:, 0], columns):
            for name, tr in traces.items():
                a.plot(tr["t"], tr[column], lw=1, label=name)
            a.set_ylabel(column)
        ax[0, 0].legend(fontsize=8)
        return finish_figure(fig, path, title, [ax[-1, 0]])

    def thesis_values(self, scenario: str, controller: str, key: str) -> Any:
        """A reference value from the source thesis for the bar chart (None: none)."""
        return None

    # the source's reference tables (the knee exoskeleton's thesis tables, exo_harness.tables.TableSpec)
    # and, in summary.csv, its columns beside the controllers' and their cells per scenario and metric
    thesis_tables: tuple[Any, ...] = ()
    thesis_csv_columns: tuple[str, ...] = ()

    def thesis_cells(self, scenario: str, key: str) -> list[Any]:
        return [""] * len(self.thesis_csv_columns)

    def summary_markdown(
        self, aggregates: Sequence[Mapping[str, Any]], controllers: Sequence[str], settings: Mapping[str, Any]
    ) -> str:
        """``summary.md``: by default one table per scenario of the profile's ``table_rows``."""
        from exo_harness.tables import env_summary_markdown

        return env_summary_markdown(aggregates, controllers, settings, self)


#: The environments' profiles by harness key, as ``"module:Class"`` (imported when first used,
#: like the controllers' and the trainers' entries; a profile's module may import the run loop).
PROFILES: dict[str, str | Callable[[], EnvProfile]] = {
    "knee-exo": "exo_harness.knee_exo:KneeExoProfile",
    "med-swing": "exo_harness.med_swing:MedSwingProfile",
}
_made: dict[str, EnvProfile] = {}


def profile(env: str | EnvProfile = "knee-exo") -> EnvProfile:
    """The profile of harness environment ``env`` (built once)."""
    if isinstance(env, EnvProfile):
        return env
    if env not in _made:
        known = {**{ep.name: ep.value for ep in _plugin_entry_points()}, **PROFILES}
        if env not in known:
            raise ValueError(f"unknown environment {env!r}; valid: {', '.join(known)}")
        make = known[env]
        _made[env] = (load_object(make) if isinstance(make, str) else make)()
    return _made[env]


def _plugin_entry_points() -> list[Any]:
    """Other packages' environment profiles (entry-point group ``exo_harness.environments``)."""
    import importlib.metadata

    return list(importlib.metadata.entry_points(group=ENV_ENTRY_POINT_GROUP))


def env_of_scenario(scenario: Any) -> str:
    return getattr(scenario, "env", "knee-exo")


def jsonable_rows(rows: Sequence[TableRow]) -> list[tuple[str, str, str]]:
    return [(r.key, r.parameter, r.unit) for r in rows]
