"""The knee exoskeleton (``KneeExo-v0``) in the harness: the thesis's scenarios, valve-command
actions, the tracking / energy / switching metrics, the thesis-layout tables and figures (drawn
and written by :mod:`exo_harness.knee_exo_report`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.env import DEFAULT_GAIT, KneeExoEnv
from exo_env.sensors import parse_noise
from exo_harness import harness as H
from exo_harness import knee_exo_report as R
from exo_harness.envs import EnvProfile, TableRow
from exo_harness.metrics import GRF_METRIC_UNITS, METRIC_UNITS, TRACKING_METRICS, grf_metrics, run_metrics


class KneeExoProfile(EnvProfile):
    key = "knee-exo"
    gym_id = "exo_env/KneeExo-v0"
    title = "knee exoskeleton (KneeExo-v0)"
    default_gait = DEFAULT_GAIT
    scenarios = H.SCENARIOS
    default_scenarios = H.THESIS_SCENARIOS
    metric_units = METRIC_UNITS
    physical_units = GRF_METRIC_UNITS
    worst_rule = {"grf_midstance_min_bw": "min"}  # a dropout is a small value
    compiled_kernel = "env_kernel.env_step"
    bar_metrics = (*TRACKING_METRICS, "decision_time_us_median")

    def scenario_record(self, scenario: Any) -> dict[str, Any]:
        """The scenario as the knee exoskeleton's records name it: its conditions by name."""
        kw = scenario.env_kwargs()
        return {
            "name": scenario.name,
            "description": scenario.description,
            "noise": kw["noise"],
            "torque_sensor": kw["torque_sensor"],
            "sensors": kw.get("sensors", "ideal"),
            "grf": kw["grf"],
            "n_cycles": kw["n_cycles"],
            "randomize": tuple(kw.get("randomize", {}).items()),
        }

    table_rows = tuple(TableRow(*r) for r in R.ROWS)
    thesis_tables = R.TABLES
    thesis_csv_columns = ("thesis_pd_fsa2", "thesis_mpc")

    def env_kwargs(self, spec: Any, preview_steps: int = 0) -> dict[str, Any]:
        kwargs: dict[str, Any] = {"gait": str(spec.gait), **spec.scenario.env_kwargs(), **dict(spec.env_overrides)}
        if kwargs.get("grf", "model") != "model":
            kwargs.pop("contact", None)  # a run-wide contact model applies to the contact-model scenarios only
        base = int(kwargs.get("preview_steps", 2))
        kwargs["preview_steps"] = max(base, preview_steps)
        return kwargs

    def make_env(self, kwargs: Mapping[str, Any]) -> KneeExoEnv:
        return KneeExoEnv(**kwargs)

    def check_action(self, action: Any, env: KneeExoEnv, where: str) -> np.ndarray:
        return H.check_action(action, env.hydraulics.n_rails, where)

    def run_metrics(self, trace: Mapping[str, np.ndarray], env: KneeExoEnv, spec: Any) -> dict[str, Any]:
        return run_metrics(trace, episode_steps=env.n_steps)  # one sample per control period

    def physical_metrics(self, trace: Mapping[str, np.ndarray], env: KneeExoEnv, spec: Any) -> dict[str, Any]:
        if env.grf != "model":  # the recorded GRF or none: nothing simulated to check
            return dict.fromkeys(GRF_METRIC_UNITS)
        return grf_metrics(trace, env.gait_cycle.subject_mass_kg, env.plant.gait.period_s, episode_steps=env.n_steps)

    def config_env(self, env: KneeExoEnv, kwargs: Mapping[str, Any]) -> dict[str, Any]:
        return {
            **kwargs,
            "noise_std": dataclasses.asdict(parse_noise(kwargs["noise"])),
            "n_rails": env.hydraulics.n_rails,
            "n_steps_max": env.n_steps,
        }

    def progress_text(self, m: Mapping[str, Any]) -> str:
        return f"e_pos {m['e_pos_rms_deg']:.2f} deg, E_in {m['energy_in_j']:.1f} J, {m['n_force_switches']} switches"

    def run_plots(self):
        return R.RUN_PLOTS

    def plot_compare_traces(self, traces, path: Path, title: str) -> Path:
        return R.plot_compare_traces(traces, path, title)

    def thesis_values(self, scenario: str, controller: str, key: str) -> Any:
        fam = R.thesis_family(controller)
        return R.metric_value(R.THESIS_RESULTS.get(scenario, {}).get(fam), key) if fam else None

    def thesis_cells(self, scenario: str, key: str) -> list[Any]:
        return R.thesis_cells(scenario, key)

    def summary_markdown(self, aggregates, controllers, settings) -> str:
        return R.summary_markdown(aggregates, controllers, settings)
