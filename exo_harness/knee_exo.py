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
from exo_harness.scenario import Scenario


def knee_scenario(
    name: str,
    description: str,
    noise: str = "small",
    torque_sensor: bool = True,
    sensors: str = "ideal",
    grf: str = "model",
    n_cycles: int = 1,
    randomize: tuple[tuple[str, Any], ...] = (),
) -> Scenario:
    """A knee-exo scenario (the conditions of one of the thesis's runs): ``noise`` the
    measurement-noise preset ("none", "small", "large", "realistic"), ``torque_sensor`` M_ext
    measured (torque compensation possible), ``sensors`` the sensor model beyond the white noise
    ("ideal", the thesis's, or "realistic"), ``grf`` the ground reaction ("model", "data" or
    "none"), ``n_cycles`` gait cycles per episode, ``randomize`` plant perturbations drawn per seed
    at reset (``exo_env.randomization.Randomization`` fields as (name, value) pairs; the
    controllers' description stays nominal)."""
    kwargs: dict[str, Any] = {"noise": noise, "torque_sensor": torque_sensor, "grf": grf, "n_cycles": n_cycles}
    if sensors != "ideal":  # the thesis's scenarios keep their configuration as it was
        kwargs["sensors"] = sensors
    if randomize:
        kwargs["randomize"] = dict(randomize)
    return Scenario(name, description, "knee-exo", tuple(kwargs.items()))


# The ``model-mismatch`` scenario's relative half-ranges (uniform, one factor per group and seed).
# Masses and friction as in the shipped policy's training randomisation (configs/ppo.yaml);
# contact stiffness and damping, dead volume (itself an assumed value) and valve timing are
# assumed identification uncertainties, well inside the gap between the fitted and the thesis's
# contact constants (docs/RESULTS.md, "Model mismatch").
MISMATCH_SPREADS: tuple[tuple[str, float], ...] = (
    ("mass_spread", 0.1),  # segment masses and inertias ±10 %
    ("friction_spread", 0.3),  # knee friction ±30 %
    ("contact_stiffness_spread", 0.2),  # ground-contact stiffnesses ±20 %
    ("contact_damping_spread", 0.3),  # ground-contact dampings ±30 %
    ("dead_volume_spread", 0.5),  # chamber dead volume ±50 %
    ("valve_timing_spread", 0.25),  # valve dead time and ramp ±25 %
)

SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in (
        knee_scenario("nominal", "small noise, torque sensor, GRF contact model (thesis Table 5.1)"),
        knee_scenario(
            "no-torque-sensor",
            "small noise, no torque sensor, GRF model (thesis Table 6.1, right)",
            torque_sensor=False,
        ),
        knee_scenario("large-noise", "large noise, torque sensor, GRF model (thesis Table 6.2, right)", noise="large"),
        knee_scenario("no-noise", "no measurement noise, torque sensor, GRF model", noise="none"),
        knee_scenario(
            "no-grf", "small noise, torque sensor, no ground reaction (the thesis's tuning runs, §4.1-4.2)", grf="none"
        ),
        knee_scenario(
            "model-mismatch",
            "nominal conditions, but the plant's masses, friction, contact, dead volume and "
            "valve timing perturbed per seed; controllers keep the nominal model",
            randomize=MISMATCH_SPREADS,
        ),
        knee_scenario(
            "realistic-sensors",
            "a 14-bit knee encoder (the rate by differentiation) and a strain-gauge torque sensor "
            "with gain error, offset and drift (data-sheet figures: exo_env.sensors, docs/MODEL.md §12)",
            noise="realistic",
            sensors="realistic",
        ),
    )
}

# The scenarios of the thesis's result tables (5.1, 6.1, 6.2): the defaults of ``exo compare``.
THESIS_SCENARIOS: tuple[str, ...] = ("nominal", "no-torque-sensor", "large-noise")


class KneeExoProfile(EnvProfile):
    key = "knee-exo"
    gym_id = "exo_env/KneeExo-v0"
    title = "knee exoskeleton (KneeExo-v0)"
    default_gait = DEFAULT_GAIT
    scenarios = SCENARIOS
    default_scenarios = THESIS_SCENARIOS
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
