"""The summary tables every environment's comparison writes (``summary.md``, ``summary.csv``):
cells of mean ± std (worst) over the seeds, the tables per scenario, and the hooks through
which an environment's profile adds its own reference tables (the knee exoskeleton's thesis
tables: :mod:`exo_harness.knee_exo_report`)."""

from __future__ import annotations

import dataclasses
import io
import json
from collections.abc import Mapping, Sequence
from typing import Any


@dataclasses.dataclass(frozen=True)
class TableSpec:
    """A thesis table: its name, caption and (side, scenario) parts."""

    name: str
    caption: str
    parts: tuple[tuple[str, str], ...]


def metric_value(values: Mapping[str, Any] | None, key: str) -> Any:
    """``values[key]``, where ``key`` may index a vector metric (``valve_switches[2]``)."""
    if values is None:
        return None
    if key.endswith("]"):
        name, idx = key[:-1].split("[")
        v = values.get(name)
        return None if v is None else v[int(idx)]
    return values.get(key)


# ------------------------------------------------------------------------------ tables
_COUNTS = ("n_force_switches", "valve_switches")


def fmt_value(x: Any, key: str, exact_count: bool = True, unit: str = "") -> str:
    """A table number: counts as integers (``exact_count``; a mean of counts gets one decimal),
    decision times in µs without decimals above 100 µs, lengths in metres to 0.1 mm, everything
    else with two decimals."""
    if x is None:
        return "–"
    if key.startswith(_COUNTS):
        return f"{int(round(x))}" if exact_count and float(x) == int(x) else f"{x:.1f}"
    if key.startswith("decision_"):
        return f"{x:.0f}" if x >= 100 else f"{x:.1f}"
    if unit == "m":
        return f"{x:.4f}"
    if unit in ("N·m·s", "N²·m²·s", "J", "-", "s"):
        return f"{x:.3f}"
    return f"{x:.2f}"


def cell(group: Mapping[str, Any] | None, key: str, unit: str = "") -> str:
    """``mean ± std (worst)`` of a group's metric (just the value for a single seed)."""
    if group is None:
        return "n/a"
    mean, std, worst = (metric_value(group[s], key) for s in ("mean", "std", "worst"))
    mark = " †" if group.get("n_terminated") else ""
    if mean is None:
        return "–" + mark
    if group["n_runs"] == 1 or std is None:
        return fmt_value(mean, key, unit=unit) + mark
    spread = f"{fmt_value(mean, key, False, unit)} ± {fmt_value(std, key, False, unit)}"
    return f"{spread} ({fmt_value(worst, key, unit=unit)}){mark}"


def groups_by(aggregates: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str], Mapping[str, Any]]:
    return {(g["controller"], g["scenario"]): g for g in aggregates}


def seed_list(seeds: Sequence[int]) -> str:
    seeds = list(seeds)
    if len(seeds) > 2 and seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}–{seeds[-1]}"
    return ", ".join(str(s) for s in seeds)


def table_parts(aggregates: Sequence[Mapping[str, Any]], prof: Any) -> list[tuple[str, str, str, str, bool]]:
    """(table name, caption, side, scenario, with the source's numbers) for every scenario that
    ran: the environment's reference tables first (``prof.thesis_tables``: the knee
    exoskeleton's thesis tables), then one table per other scenario."""
    ran = list(dict.fromkeys(g["scenario"] for g in aggregates))
    parts = []
    for t in prof.thesis_tables:
        for side, scenario in t.parts:
            if scenario in ran:
                parts.append((t.name, t.caption, side, scenario, True))
    in_tables = {s for t in prof.thesis_tables for _, s in t.parts}
    for scenario in ran:
        if scenario not in in_tables:
            parts.append((f"Scenario {scenario}", prof.get_scenario(scenario).description, "", scenario, False))
    return parts


def summary_table_rows(
    aggregates: Sequence[Mapping[str, Any]], controllers: Sequence[str], prof: Any
) -> tuple[list[str], list[list[Any]]]:
    """The tables as one CSV: a row per (table, side, parameter); per controller the mean, the
    sample std and the worst case over the seeds, then the source's values where the
    environment has them (``prof.thesis_csv_columns``, ``prof.thesis_cells``: the knee
    exoskeleton's thesis PD and MPC)."""
    by = groups_by(aggregates)
    header = ["table", "side", "scenario", "metric", "parameter", "unit"]
    for c in controllers:
        header += [f"{c}__mean", f"{c}__std", f"{c}__worst", f"{c}__n_runs", f"{c}__n_terminated"]
    header += list(prof.thesis_csv_columns)
    rows = []
    for name, _, side, scenario, with_thesis in table_parts(aggregates, prof):
        for row_spec in prof.table_rows:
            key = row_spec.key
            row: list[Any] = [name, side, scenario, key, row_spec.parameter, row_spec.unit]
            for c in controllers:
                g = by.get((c, scenario))
                if g is None:
                    row += ["", "", "", 0, 0]
                    continue
                vals = [metric_value(g[s], key) for s in ("mean", "std", "worst")]
                row += ["" if v is None else v for v in vals] + [g["n_runs"], g["n_terminated"]]
            if prof.thesis_csv_columns:
                row += prof.thesis_cells(scenario, key) if with_thesis else [""] * len(prof.thesis_csv_columns)
            rows.append(row)
    return header, rows


def env_summary_markdown(
    aggregates: Sequence[Mapping[str, Any]], controllers: Sequence[str], settings: Mapping[str, Any], prof: Any
) -> str:
    """``summary.md`` of an environment without thesis tables: one table per scenario."""
    n_seeds = len(settings["seeds"])
    buf = io.StringIO()
    w = buf.write
    w(f"# Controller comparison: {prof.title}\n\n")
    w(
        f"Gait `{settings['gait']}`, seeds {seed_list(settings['seeds'])}; controllers "
        f"{', '.join(f'`{c}`' for c in controllers)}.\n"
    )
    if settings.get("env_options"):
        opts = ", ".join(f"`{k}` = {v}" for k, v in settings["env_options"].items())
        w(f"Environment options of every run: {opts}.\n")
    w(settings_lines(settings))
    w(
        "\nCells: "
        + ("mean ± sample standard deviation (worst case)" if n_seeds > 1 or len(aggregates) else "one run")
        + " over the seeds and the scenario's parameter points (one run: its value); "
        "† = at least one run ended without a heel strike (see `summary.json`, `terminated_by`). "
        "The mean of `success` is the success rate.\n"
    )
    by = groups_by(aggregates)
    for _, caption, _, scenario, _ in table_parts(aggregates, prof):
        w(f"\n## Scenario `{scenario}`\n\n{caption}\n\n")
        cols = ["Parameter", "Unit"] + [f"`{c}`" for c in controllers]
        w("| " + " | ".join(cols) + " |\n")
        w("|" + "|".join(["---", "---"] + ["---:"] * (len(cols) - 2)) + "|\n")
        for row in prof.table_rows:
            cells = [cell(by.get((c, scenario)), row.key, row.unit) for c in controllers]
            if all(c.startswith("–") or c == "n/a" for c in cells):
                continue  # a metric this scenario does not have (the CMG's on the torque actuator)
            w("| " + " | ".join([row.parameter.replace("|", "\\|"), row.unit] + cells) + " |\n")
    return buf.getvalue()


def params_markdown(controller_params: Mapping[str, Mapping[str, Any]] | None) -> str:
    """The ``summary.md`` line of the controllers' parameters (empty when none were set)."""
    parts = [
        f"`{c}`: " + ", ".join(f"{k} = {json.dumps(v, default=str)}" for k, v in p.items())
        for c, p in (controller_params or {}).items()
        if p
    ]
    return f"Controller parameters: {'; '.join(parts)}.\n" if parts else ""


def settings_lines(settings: Mapping[str, Any]) -> str:
    """The lines of ``summary.md`` under its first: the controllers' parameters (when set) and
    the command with its wall time (when given)."""
    text = params_markdown(settings.get("controller_params"))
    if settings.get("command"):
        text += f"Command: `{settings['command']}` ({settings['wall_time_s']:.0f} s).\n"
    return text
