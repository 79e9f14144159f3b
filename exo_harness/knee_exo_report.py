"""The knee exoskeleton's report in ``exo compare``: the thesis's tables (Tables 5.1, 6.1, 6.2,
its PD and MPC numbers beside ours), the best-found fronts beside the controllers, and the
per-run figures after the thesis's Figures 5.2–5.12 (its profile, :mod:`exo_harness.knee_exo`,
hands them to the generic comparison)."""

from __future__ import annotations

import io
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from exo_harness import envs as E
from exo_harness.figures import finish_figure, pyplot, save_figure
from exo_harness.harness import get_scenario
from exo_harness.tables import (
    TableSpec,
    cell,
    fmt_value,
    groups_by,
    metric_value,
    seed_list,
    settings_lines,
    table_parts,
)

# ------------------------------------------------------------------------------ thesis numbers
# The thesis's results (HuMoD data, its own transmission curve): for reference, not targets.
# Keys: scenario -> controller family ("PD" = PD + FSA2, "MPC" = brute-force FCS-MPC) -> metric.
THESIS_RESULTS: dict[str, dict[str, dict[str, float]]] = {
    "nominal": {  # Table 5.1 (and the left halves of Tables 6.1, 6.2); max error: Figs. 5.2, 5.8
        "PD": {
            "e_pos_rms_deg": 1.32,
            "e_vel_rms_rad_s": 0.46,
            "e_mgrf_rms_nm": 18.89,
            "energy_in_j": 14.46,
            "n_force_switches": 52,
            "max_abs_pos_err_deg": 2.6,
        },
        "MPC": {
            "e_pos_rms_deg": 0.63,
            "e_vel_rms_rad_s": 0.19,
            "e_mgrf_rms_nm": 11.76,
            "energy_in_j": 11.97,
            "n_force_switches": 33,
            "max_abs_pos_err_deg": 1.4,
            "decision_time_us_median": 350.0,
        },
    },
    "no-torque-sensor": {  # Table 6.1, right
        "PD": {
            "e_pos_rms_deg": 3.25,
            "e_vel_rms_rad_s": 0.75,
            "e_mgrf_rms_nm": 34.95,
            "energy_in_j": 45.34,
            "n_force_switches": 57,
        },
        "MPC": {
            "e_pos_rms_deg": 3.21,
            "e_vel_rms_rad_s": 0.34,
            "e_mgrf_rms_nm": 35.25,
            "energy_in_j": 21.94,
            "n_force_switches": 39,
        },
    },
    "large-noise": {  # Table 6.2, right
        "PD": {
            "e_pos_rms_deg": 2.01,
            "e_vel_rms_rad_s": 0.83,
            "e_mgrf_rms_nm": 39.14,
            "energy_in_j": 44.22,
            "n_force_switches": 81,
        },
        "MPC": {
            "e_pos_rms_deg": 1.57,
            "e_vel_rms_rad_s": 0.32,
            "e_mgrf_rms_nm": 29.94,
            "energy_in_j": 37.92,
            "n_force_switches": 64,
        },
    },
}


THESIS_FAMILIES = ("PD", "MPC")


THESIS_COLUMN_NAMES = {"PD": "thesis PD+FSA2", "MPC": "thesis MPC"}


SPEC_MAX_POS_ERR_DEG = 3.0  # the design specification ±3° (thesis §2)


TABLES: tuple[TableSpec, ...] = (
    TableSpec(
        "Table 5.1", "Comparison of the controller performance (torque compensation, small noise)", (("", "nominal"),)
    ),
    TableSpec(
        "Table 6.1",
        "Results with (left) and without (right) torque compensation",
        (("left: with torque compensation", "nominal"), ("right: without torque compensation", "no-torque-sensor")),
    ),
    TableSpec(
        "Table 6.2",
        "Results with small (left) and large (right) measurement noise",
        (("left: small noise", "nominal"), ("right: large noise", "large-noise")),
    ),
)


# Table rows: (metric key, parameter as the thesis writes it, unit); the first five are the
# thesis's rows, the rest are ours (the thesis reports them in the text and figures).
ROWS: tuple[tuple[str, str, str], ...] = (
    ("e_pos_rms_deg", "e_φ2,rms", "°"),
    ("e_vel_rms_rad_s", "e_φ̇2,rms", "rad/s"),
    ("e_mgrf_rms_nm", "e_MGRF,rms", "N·m"),
    ("energy_in_j", "E_in(end)", "J"),
    ("n_force_switches", "n_F,sw(end)", "-"),
    ("max_abs_pos_err_deg", "max |e_φ2|", "°"),
    ("valve_switches[0]", "n_sw,A(end)", "-"),
    ("valve_switches[1]", "n_sw,B(end)", "-"),
    ("valve_switches[2]", "n_sw,C(end)", "-"),
    ("valve_switches[3]", "n_sw,D(end)", "-"),
    ("decision_time_us_median", "t_decision, median", "µs"),
    ("decision_time_us_max", "t_decision, max", "µs"),
    ("decision_cpu_us_max", "t_decision CPU, max", "µs"),
    ("grf_peak_bw", "F_y,max / BW (model GRF)", "-"),
    ("grf_midstance_min_bw", "F_y,min 15-45 % / BW (model GRF)", "-"),
)


N_THESIS_ROWS = 5


FIGURE_KINDS = ("tracking", "energy_switching", "pressures", "torque_level", "grf")


def thesis_family(controller: str) -> str | None:
    """The thesis controller a name corresponds to (``pd-*`` -> PD, ``mpc-*`` -> MPC)."""
    if controller.startswith("pd-"):
        return "PD"
    if controller.startswith("mpc-"):
        return "MPC"
    return None


def summary_markdown(
    aggregates: Sequence[Mapping[str, Any]], controllers: Sequence[str], settings: Mapping[str, Any]
) -> str:
    """The knee exoskeleton's ``summary.md``: the tables in the thesis's layout (parameter, unit,
    one column per controller, then the thesis's PD and MPC columns), then the other scenarios'
    tables and the best-found section."""
    n_seeds = len(settings["seeds"])
    buf = io.StringIO()
    w = buf.write
    w("# Controller comparison\n\n")
    w(
        f"Gait `{settings['gait']}`, {settings['n_cycles']} gait cycle(s) per run, seeds "
        f"{seed_list(settings['seeds'])}; controllers {', '.join(f'`{c}`' for c in controllers)}"
        + (f"; {settings['pressure_rails']} pressure rails" if settings.get("pressure_rails") else "")
        + ".\n"
    )
    w(settings_lines(settings))
    w(
        "\nCells: "
        + ("mean ± sample standard deviation over the seeds (worst case)" if n_seeds > 1 else "one seed")
        + "; † = at least one run ended early (see `summary.json`, `terminated_by`). "
        "The thesis's numbers come from HuMoD data and its own transmission curve; they are "
        "given for reference and are not expected to match. Its PD column is PD + FSA2, its MPC "
        "the brute-force FCS-MPC (decision time ≈ 0.35 ms, Fig. 4.21). The design specification "
        f"on the position error is ±{SPEC_MAX_POS_ERR_DEG:g}°. Rows below the rule are not in the "
        "thesis's tables.\n"
    )
    w(tables_markdown(aggregates, controllers))
    if settings.get("best_found"):
        w(best_found_markdown(settings["best_found"], aggregates, controllers))
    return buf.getvalue()


def tables_markdown(aggregates: Sequence[Mapping[str, Any]], controllers: Sequence[str], heading: str = "##") -> str:
    """The thesis-layout tables of ``aggregates`` (one gait), each under a ``heading`` title."""
    buf = io.StringIO()
    w = buf.write
    by = groups_by(aggregates)
    current = None
    for name, caption, side, scenario, with_thesis in table_parts(aggregates, E.profile("knee-exo")):
        if name != current:
            w(f"\n{heading} {name}: {caption}\n")
            current = name
        w(f"\n**{side + ' — ' if side else ''}scenario `{scenario}`** ({get_scenario(scenario).description})\n\n")
        cols = ["Parameter", "Unit"] + [f"`{c}`" for c in controllers]
        if with_thesis:
            cols += [THESIS_COLUMN_NAMES[f] for f in THESIS_FAMILIES]
        w("| " + " | ".join(cols) + " |\n")
        w("|" + "|".join(["---", "---"] + ["---:"] * (len(cols) - 2)) + "|\n")
        thesis = THESIS_RESULTS.get(scenario, {})
        for i, (key, param, unit) in enumerate(ROWS):
            if i == N_THESIS_ROWS:
                w("| " + " | ".join(["*ours only*"] + [""] * (len(cols) - 1)) + " |\n")
            cells = [param.replace("|", "\\|"), unit] + [cell(by.get((c, scenario)), key) for c in controllers]
            if with_thesis:
                for f in THESIS_FAMILIES:
                    v = metric_value(thesis.get(f), key)
                    cells.append("" if v is None else ("≈" if key.startswith("decision") else "") + fmt_value(v, key))
            w("| " + " | ".join(cells) + " |\n")
    return buf.getvalue()


# ------------------------------------------------------------------------------ best-found sequences
def best_found_at_switches(best: Mapping[str, Any], n_switches: float) -> dict[str, Any] | None:
    """The most accurate best-found point with at most ``n_switches`` force switches (None if none)."""
    ok = [p for p in best["all_points"] if p["n_force_switches"] <= n_switches]
    return min(ok, key=lambda p: p["e_pos_rms_deg"]) if ok else None


def best_found_markdown(
    best: Mapping[str, Any], aggregates: Sequence[Mapping[str, Any]], controllers: Sequence[str]
) -> str:
    """The best-found section of ``summary.md``: both fronts, and each controller against the
    most accurate best-found point at no more force switches than it used."""
    buf = io.StringIO()
    w = buf.write
    w(f"\n## Best-found sequences: {best['label']}\n\n")
    w(
        f"From `{best['source']}` (gait `{best['gait']}`, beam {best['search'].get('beam', '?')}). Each point "
        "is a valve sequence found by search over the simulator itself (the true state, the whole future, no "
        "noise) and replayed through `env.step`, scored on the rows a controller is scored on. A point found is "
        "reachable: its cost bounds the optimal cost from above. It is a target, not a limit: a better "
        "sequence may exist, and no controller knows what the search knows.\n\n"
    )
    w("| front | n_F,sw | e_φ2,rms [°] | e_φ̇2,rms [rad/s] | e_MGRF,rms [N·m] | E_in [J] | max \\|e_φ2\\| [°] |\n")
    w("|---|---:|---:|---:|---:|---:|---:|\n")
    for name, key in (("switches", "front_switches"), ("energy", "front_energy")):
        for p in best[key]:
            w(
                f"| best-found, {name} | {p['n_force_switches']} | {p['e_pos_rms_deg']:.3f} | "
                f"{p['e_vel_rms_rad_s']:.3f} | {p['e_mgrf_rms_nm']:.2f} | {p['energy_in_j']:.1f} | "
                f"{p['max_abs_pos_err_deg']:.2f} |\n"
            )
    by = groups_by(aggregates)
    rows = []
    for scenario in dict.fromkeys(g["scenario"] for g in aggregates):
        for c in controllers:
            g = by.get((c, scenario))
            if g is None or g["mean"].get("n_force_switches") is None:
                continue
            n_sw, e = g["mean"]["n_force_switches"], g["mean"]["e_pos_rms_deg"]
            point = best_found_at_switches(best, n_sw)
            ref = "– | –" if point is None else f"{point['e_pos_rms_deg']:.3f} | {e / point['e_pos_rms_deg']:.1f}×"
            rows.append(f"| `{c}` | `{scenario}` | {n_sw:.1f} | {e:.3f} | {ref} |\n")
    if rows:
        w(
            "\nEach controller (mean over its seeds) against the best-found e_φ2,rms with at most as many "
            "force switches (the search ran without noise: compare with the `no-noise` scenario for a "
            "like-for-like ratio):\n\n"
        )
        w("| controller | scenario | n_F,sw | e_φ2,rms [°] | best-found e_φ2,rms at ≤ n_F,sw [°] | ratio |\n")
        w("|---|---|---:|---:|---:|---:|\n")
        for r in rows:
            w(r)
    return buf.getvalue()


# ------------------------------------------------------------------------------ figures
CHAMBERS = "ABCD"


def plot_tracking(trace: Mapping[str, np.ndarray], path: Path, title: str) -> Path:
    """Thesis Fig. 5.2 / 5.8: shank angle and its error (top), shank rate and its error (bottom)."""
    plt = pyplot()
    t = trace["t"]
    fig, ax = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    ax[0, 0].plot(t, np.degrees(trace["shank_angle_ref"]), "r--", lw=1, label="reference φ2*")
    ax[0, 0].plot(t, np.degrees(trace["shank_angle"]), lw=1.2, label="simulated φ2")
    ax[0, 0].set_ylabel("shank angle [deg]")
    ax[0, 0].legend(fontsize=8)
    e = np.degrees(trace["shank_angle"] - trace["shank_angle_ref"])
    ax[0, 1].plot(t, e, lw=1)
    for s in (-SPEC_MAX_POS_ERR_DEG, SPEC_MAX_POS_ERR_DEG):
        ax[0, 1].axhline(s, color="0.5", ls=":", lw=1)
    ax[0, 1].set_ylabel("position error φ2 − φ2* [deg]")
    ax[1, 0].plot(t, trace["shank_rate_ref"], "r--", lw=1, label="reference")
    ax[1, 0].plot(t, trace["shank_rate"], lw=1.2, label="simulated")
    ax[1, 0].set_ylabel("shank rate [rad/s]")
    ax[1, 0].legend(fontsize=8)
    ax[1, 1].plot(t, trace["shank_rate"] - trace["shank_rate_ref"], lw=1)
    ax[1, 1].set_ylabel("speed error [rad/s]")
    return finish_figure(fig, path, title, ax[1])


def plot_energy_switching(trace: Mapping[str, np.ndarray], path: Path, title: str) -> Path:
    """Thesis Fig. 5.3 / 5.9: input energy, force-level switches, switches per chamber."""
    plt = pyplot()
    t = trace["t"]
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    ax[0].plot(t, trace["energy_in"], lw=1.2)
    ax[0].set_ylabel("input energy E_in [J]")
    ax[1].step(t, trace["n_force_switches"], where="post")
    ax[1].set_ylabel("force-level switches n_F,sw [-]")
    for i, c in enumerate(CHAMBERS):
        ax[2].step(t, trace[f"valve_switches_{i}"], where="post", label=c)
    ax[2].set_ylabel("chamber pressure switches [-]")
    ax[2].legend(fontsize=8)
    return finish_figure(fig, path, title, ax)


def plot_pressures(trace: Mapping[str, np.ndarray], path: Path, title: str) -> Path:
    """Thesis Fig. 5.4 / 5.10: the four chamber pressures."""
    plt = pyplot()
    t = trace["t"]
    fig, ax = plt.subplots(4, 1, figsize=(9, 7), sharex=True)
    for i, c in enumerate(CHAMBERS):
        ax[i].plot(t, trace[f"pressures_{i}"] / 1e5, lw=1)
        ax[i].set_ylabel(f"p_{c} [bar]")
    return finish_figure(fig, path, title, [ax[-1]])


def plot_torque_level(trace: Mapping[str, np.ndarray], path: Path, title: str) -> Path:
    """Thesis Fig. 5.5 / 5.11: actuator torque, the controller's torque reference (when it
    reports one in its diagnostics) and the ideal torque (inverse dynamics); force-level index."""
    plt = pyplot()
    t = trace["t"]
    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax[0].plot(t, trace["actuator_torque"], lw=1.2, label="actuator M_hyd")
    for name in trace:
        if name.startswith("ctrl_") and "torque" in name:
            ax[0].plot(t, trace[name], "r--", lw=0.8, label=f"controller {name[5:]}")
    ax[0].plot(t, trace["knee_torque_ref"], "g--", lw=1, label="ideal (inverse dynamics)")
    ax[0].set_ylabel("knee torque [N·m]")
    ax[0].legend(fontsize=8)
    ax[1].step(t, trace["force_level"], where="post")
    ax[1].set_ylabel("force-level index k_idx")
    return finish_figure(fig, path, title, [ax[1]])


def plot_grf(trace: Mapping[str, np.ndarray], path: Path, title: str) -> Path:
    """Thesis Fig. 5.7 / 5.12: simulated ground-reaction knee torque against the data's."""
    plt = pyplot()
    t = trace["t"]
    fig, ax = plt.subplots(figsize=(9, 3.8))
    ax.plot(t, trace["grf_torque_ref"], "g--", lw=1, label="data M_GRF")
    ax.plot(t, trace["grf_torque"], lw=1.2, label="simulated M_GRF")
    ax.set_ylabel("ground-reaction knee torque [N·m]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    ax.set_title(title)
    fig.tight_layout()
    return save_figure(fig, path)


RUN_PLOTS: dict[str, Callable[[Mapping[str, np.ndarray], Path, str], Path]] = {
    "tracking": plot_tracking,
    "energy_switching": plot_energy_switching,
    "pressures": plot_pressures,
    "torque_level": plot_torque_level,
    "grf": plot_grf,
}


def plot_compare_traces(traces: Mapping[str, Mapping[str, np.ndarray]], path: Path, title: str) -> Path:
    """Side by side over time: position error, speed error, input energy and force switches of
    every controller (one scenario, one seed)."""
    plt = pyplot()
    fig, ax = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for name, tr in traces.items():
        t = tr["t"]
        ax[0, 0].plot(t, np.degrees(tr["shank_angle"] - tr["shank_angle_ref"]), lw=1, label=name)
        ax[0, 1].plot(t, tr["shank_rate"] - tr["shank_rate_ref"], lw=1, label=name)
        ax[1, 0].plot(t, tr["energy_in"], lw=1.2, label=name)
        ax[1, 1].step(t, tr["n_force_switches"], where="post", label=name)
    for s in (-SPEC_MAX_POS_ERR_DEG, SPEC_MAX_POS_ERR_DEG):
        ax[0, 0].axhline(s, color="0.5", ls=":", lw=1)
    ax[0, 0].set_ylabel("position error [deg]")
    ax[0, 1].set_ylabel("speed error [rad/s]")
    ax[1, 0].set_ylabel("input energy E_in [J]")
    ax[1, 1].set_ylabel("force-level switches [-]")
    ax[0, 0].legend(fontsize=8)
    return finish_figure(fig, path, title, ax[1])


def thesis_cells(scenario: str, key: str) -> list[Any]:
    """The thesis's PD and MPC values of metric ``key`` in ``scenario`` (``""`` where none)."""
    thesis = THESIS_RESULTS.get(scenario, {})
    return [
        metric_value(thesis.get(f), key) if thesis.get(f) and metric_value(thesis.get(f), key) is not None else ""
        for f in THESIS_FAMILIES
    ]
