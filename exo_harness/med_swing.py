"""The MED-actuated prosthetic swing (``MedSwing-v0``) in the harness: its scenarios, the
torque (or gimbal-rate) action, the landing / effort / timing / CMG metrics, and its figures.

Scenarios (after Kreuk 2021, transposed to the benchmark; docs/MODEL-MED.md):

* ``nominal``: CGB plant with the Table II parameters, the controllers' model identical;
* ``reference-sweep``: as nominal for z_ref = 0.5, 0.6, …, 1.3 m (one run per reference and seed);
* ``reference-sweep-coarse``: the sweep at 0.5, 0.9 and 1.3 m only (the demo's; not run by default);
* ``reference-sweep-perturbed``: the sweep from a start state perturbed per seed (the
  environment's initial-state noise, σ = 0.01 rad, 0.05 rad/s): the sweep's seed statistics;
* ``mismatch-opensim``: the plant is the CGB fitted to ``opensim_subject01`` (angles + landing),
  the controllers keep Table II; z_ref at 55.3 % of the plant's reachable range (the thesis's
  situation: a model fitted on another walker);
* ``mismatch-random``: plant parameters drawn per seed within the Table I bounds (total mass
  fixed), the controllers keep Table II; z_ref at 55.3 % of the drawn plant's landing range (the
  z_hs of the constant torques in [0, u_max] that land; most of the Table I box makes a walker
  that falls, |θ| > π/2, under u ≡ 0 or u ≡ u_max). A draw under which no two constant torques
  land is replaced by the seed's next draw (:func:`landing_plant`): the target must be reachable
  for the success rate to mean anything;
* ``noise``: σ_θ = 0.5°, σ_θ̇ = 0.05 rad/s on the measured angles and rates (assumed);
* ``disturbance-torque``: a 10 ms torque pulse at swing start, ±25 and ±50 N·m, on the swing
  and on the stance leg;
* ``disturbance-push``: a 10 ms horizontal force on the hip mass at swing start, ±25 and ±50 N;
* ``slope``: ground slope ±3° (the controllers' model is flat);
* ``cmg``: the scissor-pair CMG actuator (saturation, singularity, momentum budget); the
  controllers use the torque model and convert to gimbal rates;
* ``gait``: the gait-driven thigh-shank-foot swing leg (the recorded walker as plant);
* ``walker``, ``walker-sweep``: plant and model the CGB fitted to the gait's own swing
  (``cgb="walker"``, the sidecar's ``cgb_params``), nominal and z_ref = 0.5 … 1.3 m; not run by
  default (the reproduction's tables are Table II's): ``--scenarios walker walker-sweep``.

"Reachable range" is [z_hs(u ≡ 0), z_hs(u ≡ u_max)] of the plant itself (two open-loop swings).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from exo_harness.envs import EnvProfile, TableRow
from exo_harness.figures import finish_figure, pyplot
from exo_harness.metrics import DECISION_CPU_COLUMN, DECISION_TIME_COLUMN
from exo_harness.scenario import Scenario

if TYPE_CHECKING:  # the environment module is imported when a run needs it (it loads scipy)
    from exo_env.med.env import MedSwingEnv

SUCCESS_TOLERANCE_M = 0.01  # a landing within 1 cm of z_ref is a success
# ``exo compare --env med-swing --cgb``: the CGB every scenario's Table II stands for, the
# thesis's (``table2``) or the one fitted to the gait's own swing (``walker``: its sidecar's
# ``cgb_params``); carried to the runs as this environment override
CGB_OPTION = "cgb_basis"
TABLE2, WALKER = "table2", "walker"
CGB_CHOICES = (TABLE2, WALKER)
# where the thesis's fixed target z_ref = 0.7 m sits in the Table II walker's reach from the
# shipped toe-off, (0.7 − 0.4535) / (1.3695 − 0.4535) m: with ``--cgb walker`` a scenario that keeps
# the fixed target aims at the same fraction of the walker's own reach (0.7 m may lie outside it)
NOMINAL_REACH_FRACTION = 0.2691
MISMATCH_Z_REF_FRACTION = 0.553  # the thesis's target within the plant's reachable range


def med_scenario(
    name: str,
    description: str,
    kwargs: tuple[tuple[str, Any], ...] = (),
    points: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = (),
    z_ref_fraction: float | None = None,
    draw_plant: bool = False,
) -> Scenario:
    """A MedSwing-v0 scenario: environment arguments (``kwargs``), optional parameter points (one
    run per point and seed, labelled), optionally the target as a fraction of the plant's
    reachable range (``z_ref_fraction``) and the plant's CGB parameters drawn per seed
    (``draw_plant``: :func:`landing_plant`)."""
    options = (("z_ref_fraction", z_ref_fraction), ("draw_plant", bool(draw_plant)))
    return Scenario(name, description, "med-swing", kwargs, points, options)


def with_cgb(kwargs: Mapping[str, Any], basis: str) -> dict[str, Any]:
    """A scenario's environment arguments with ``basis`` (:data:`CGB_CHOICES`) for the Table II
    CGB: with ``walker`` the plant is the gait's own CGB where the scenario keeps Table II (no
    ``cgb`` of its own; a drawn plant is drawn later), and so is the controllers' model where
    the scenario gives them Table II; ``table2`` leaves them as they are."""
    if basis not in CGB_CHOICES:
        raise ValueError(f"cgb: expected one of {', '.join(CGB_CHOICES)}, got {basis!r}")
    out = dict(kwargs)
    if basis == WALKER:
        out.setdefault("cgb", "walker")
        if out.get("model_cgb") == "kreuk2021_table2":
            out["model_cgb"] = "walker"
    return out


def _pulse(segment: str, amplitude: float) -> dict[str, Any]:
    return {"segment": segment, "amplitude": amplitude, "onset_s": 0.0, "duration_s": 0.01}


SWEEP_Z_REF_M = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3)  # the reference sweep's targets [m]
AMPLITUDES = (-50.0, -25.0, 25.0, 50.0)  # N·m on a leg, N on the hip
SLOPE_RAD = math.radians(3.0)

MED_SCENARIOS: dict[str, Scenario] = {
    s.name: s
    for s in (
        med_scenario("nominal", "CGB plant with the Table II parameters; the controllers' model is the plant"),
        med_scenario(
            "reference-sweep",
            "as nominal, z_ref = 0.5, 0.6, ..., 1.3 m",
            points=tuple((f"z_ref-{z:.2f}", (("z_ref", z),)) for z in SWEEP_Z_REF_M),
        ),
        med_scenario(
            "reference-sweep-coarse",
            "as nominal, z_ref = 0.5, 0.9, 1.3 m: the sweep's ends and middle (the demo's; not in the defaults)",
            points=tuple((f"z_ref-{z:.2f}", (("z_ref", z),)) for z in SWEEP_Z_REF_M[::4]),
        ),
        med_scenario(
            "reference-sweep-perturbed",
            "reference-sweep from a start state perturbed per seed (the env's initial-state noise, "
            "0.01 rad / 0.05 rad/s)",
            kwargs=(("randomize", {"initial_state": True}),),
            points=tuple((f"z_ref-{z:.2f}", (("z_ref", z),)) for z in SWEEP_Z_REF_M),
        ),
        med_scenario(
            "mismatch-opensim",
            "plant: the CGB fitted to opensim_subject01; model: Table II; z_ref at 55.3 % of the plant's reach",
            kwargs=(("cgb", "opensim_subject01_landing"), ("model_cgb", "kreuk2021_table2")),
            z_ref_fraction=MISMATCH_Z_REF_FRACTION,
        ),
        med_scenario(
            "mismatch-random",
            "plant parameters drawn per seed in the Table I bounds (mass fixed; redrawn until constant torques "
            "land); model: Table II; z_ref at 55.3 % of the plant's constant-torque landing range",
            kwargs=(("model_cgb", "kreuk2021_table2"),),
            z_ref_fraction=MISMATCH_Z_REF_FRACTION,
            draw_plant=True,
        ),
        med_scenario("noise", "nominal with 0.5° / 0.05 rad/s measurement noise", kwargs=(("noise", "small"),)),
        med_scenario(
            "disturbance-torque",
            "nominal with a 10 ms torque pulse at swing start, ±25 / ±50 N·m on the swing or the stance leg",
            points=tuple(
                (f"{seg}{a:+.0f}", (("disturbance", _pulse(seg, a)),))
                for seg in ("swing_leg", "stance_leg")
                for a in AMPLITUDES
            ),
        ),
        med_scenario(
            "disturbance-push",
            "nominal with a 10 ms horizontal push on the hip at swing start, ±25 / ±50 N",
            points=tuple((f"hip{a:+.0f}", (("disturbance", _pulse("hip", a)),)) for a in AMPLITUDES),
        ),
        med_scenario(
            "slope",
            "ground slope ±3° (> 0 downhill); the controllers' model is flat",
            points=tuple((f"slope{d:+.0f}deg", (("slope_rad", d * SLOPE_RAD / 3.0),)) for d in (-3, 3)),
        ),
        med_scenario(
            "cmg", "nominal with the scissor-pair CMG actuator (action: gimbal rate)", kwargs=(("actuator", "cmg"),)
        ),
        med_scenario(
            "gait",
            "the gait-driven thigh-shank-foot swing leg as plant; the controllers' model is the Table II CGB",
            kwargs=(("plant", "gait"),),
        ),
        med_scenario(
            "walker",
            "plant and model: the CGB fitted to the gait's own swing (cgb='walker'), from its recorded toe-off "
            "(not in the defaults)",
            kwargs=(("cgb", "walker"),),
        ),
        med_scenario(
            "walker-sweep",
            "walker with z_ref = 0.5, 0.6, ..., 1.3 m (not in the defaults)",
            kwargs=(("cgb", "walker"),),
            points=tuple((f"z_ref-{z:.2f}", (("z_ref", z),)) for z in SWEEP_Z_REF_M),
        ),
    )
}
OPTIONAL_SCENARIOS = ("reference-sweep-coarse", "walker", "walker-sweep")  # run only when named

MED_METRIC_UNITS: dict[str, str] = {
    "abs_error_m": "m",
    "error_m": "m",
    "success": "-",
    "reach_fraction": "-",
    "z_hs_m": "m",
    "z_hs_uncontrolled_m": "m",
    "t_hs_s": "s",
    "momentum_nms": "N·m·s",
    "torque_sq_integral_n2m2s": "N²·m²·s",
    "peak_torque_nm": "N·m",
    "med_work_j": "J",
    "decision_time_us_mean": "µs",
    "decision_time_us_max": "µs",
    "decision_time_us_first": "µs",
    "decision_cpu_us_max": "µs",
    "step_length_error_m": "m",
    "step_time_error_s": "s",
    "min_foot_height_m": "m",
    "min_toe_clearance_m": "m",
    "toe_clearance_error_m": "m",
    "cmg_min_abs_cos_gimbal": "-",
    "cmg_momentum_remaining_nms": "N·m·s",
    "cmg_saturation_fraction": "-",
    "cmg_peak_gimbal_rate_rad_s": "rad/s",
}
CMG_METRICS = (
    "cmg_min_abs_cos_gimbal",
    "cmg_momentum_remaining_nms",
    "cmg_saturation_fraction",
    "cmg_peak_gimbal_rate_rad_s",
)

ROWS = (
    TableRow("abs_error_m", "|z_hs − z_ref|", "m"),
    TableRow("error_m", "z_hs − z_ref", "m"),
    TableRow("success", "success rate (|z_hs − z_ref| ≤ 1 cm)", "-"),
    TableRow("reach_fraction", "reach fraction ρ", "-"),
    TableRow("z_hs_m", "z_hs", "m"),
    TableRow("z_hs_uncontrolled_m", "z_hs at u ≡ 0", "m"),
    TableRow("t_hs_s", "t_hs", "s"),
    TableRow("momentum_nms", "∫u dt", "N·m·s"),
    TableRow("torque_sq_integral_n2m2s", "∫u² dt", "N²·m²·s"),
    TableRow("peak_torque_nm", "peak |u|", "N·m"),
    TableRow("med_work_j", "MED work", "J"),
    TableRow("decision_time_us_mean", "t_decision, mean", "µs"),
    TableRow("decision_time_us_max", "t_decision, max", "µs"),
    TableRow("decision_time_us_first", "t_decision at swing start", "µs"),
    TableRow("decision_cpu_us_max", "t_decision CPU, max", "µs"),
    TableRow("step_length_error_m", "step length − recorded", "m"),
    TableRow("step_time_error_s", "step time − recorded", "s"),
    TableRow("min_foot_height_m", "min swing-foot height (CGB)", "m"),
    TableRow("min_toe_clearance_m", "minimum toe clearance (gait-driven leg)", "m"),
    TableRow("toe_clearance_error_m", "minimum toe clearance − recorded", "m"),
    TableRow("cmg_min_abs_cos_gimbal", "CMG min |cos γ|", "-"),
    TableRow("cmg_momentum_remaining_nms", "CMG H_rem at the end", "N·m·s"),
    TableRow("cmg_saturation_fraction", "CMG time in saturation", "-"),
    TableRow("cmg_peak_gimbal_rate_rad_s", "CMG peak |γ̇|", "rad/s"),
)


def _last(trace: Mapping[str, np.ndarray], name: str) -> float | None:
    col = trace.get(name)
    if col is None:
        return None
    v = np.asarray(col, dtype=float)
    v = v[np.isfinite(v)]
    return float(v[-1]) if v.size else None


def med_metrics(
    trace: Mapping[str, np.ndarray],
    z_uncontrolled: float | None,
    tolerance_m: float = SUCCESS_TOLERANCE_M,
    recorded_step: tuple[float, float] | None = None,
    leg_length_m: float = 1.0,
    recorded_toe_clearance_m: float | None = None,
) -> dict[str, Any]:
    """The metrics of one MedSwing-v0 run from its trace (``info`` columns, one row per control
    step plus the reset row) and the landing of the same plant without torque, ``z_uncontrolled``:

    * ``z_hs_m``, ``error_m`` = z_hs − z_ref, ``abs_error_m``, ``success`` (1 if
      |z_hs − z_ref| ≤ ``tolerance_m``, else 0; 0 without a heel strike) and the reach fraction
      ``reach_fraction`` ρ = (z_hs − z_0)/(z_ref − z_0), z_0 the uncontrolled landing;
    * ``t_hs_s``; ``momentum_nms`` ∫u dt; ``torque_sq_integral_n2m2s`` ∫u² dt; ``peak_torque_nm``
      the largest |mean torque| of a step; ``med_work_j`` the MED's work on the leg;
    * ``decision_time_us_mean``, ``_max`` and ``_first`` (the first decision, at swing start);
      ``decision_cpu_us_max``;
    * the prosthesis measures a clinician reads beside the sound leg's: with ``recorded_step`` =
      (step length z_rec m, swing time t_rec s) of the walker's recorded swing,
      ``step_length_error_m`` z_hs − z_rec and ``step_time_error_s`` t_hs − t_rec; and
      ``min_foot_height_m``, the lowest height of the swing foot above the ground between toe-off
      and heel strike, L (cos θ1 − cos θ2) from the trace's CGB state (``x_0``, ``x_1``; the ground
      is the stance foot's, along the slope). A compass-gait leg has no knee to shorten it, so
      its foot passes below the ground around mid-swing (a negative value: how deep the
      kneeless model's foot would scuff), as every compass-gait model ignores;
    * on the gait-driven leg (``plant="gait"``, whose foot is modelled; its trace has
      ``toe_clearance``, the toe joint's height above its stance height): ``min_toe_clearance_m``,
      the minimum toe clearance of the swing (``exo_env.med.gait_plant.mid_swing_minimum``: the
      lowest point between the toe's first and last rise), and ``toe_clearance_error_m``, it less
      the recording's own (``recorded_toe_clearance_m``); None on the compass-gait plants;
    * with the CMG: ``cmg_min_abs_cos_gimbal`` (distance to the singularity),
      ``cmg_momentum_remaining_nms`` (H_rem at the end), ``cmg_saturation_fraction`` (fraction
      of the steps whose gimbal-rate command was clipped to its limit), ``cmg_peak_gimbal_rate_rad_s``.

    Landing metrics are None when the swing ended without a heel strike.
    """
    z_ref = _last(trace, "z_ref")
    z_hs = _last(trace, "z_hs")
    m: dict[str, Any] = {}
    if z_hs is None or z_ref is None:
        m.update(abs_error_m=None, error_m=None, success=0, reach_fraction=None, z_hs_m=None, t_hs_s=None)
    else:
        err = z_hs - z_ref
        reach = None
        if z_uncontrolled is not None and abs(z_ref - z_uncontrolled) > 1e-9:
            reach = (z_hs - z_uncontrolled) / (z_ref - z_uncontrolled)
        m.update(
            abs_error_m=abs(err),
            error_m=err,
            success=int(abs(err) <= tolerance_m),
            reach_fraction=reach,
            z_hs_m=z_hs,
            t_hs_s=_last(trace, "t_hs"),
        )
    m["z_hs_uncontrolled_m"] = z_uncontrolled
    landed = m["z_hs_m"] is not None and recorded_step is not None
    m["step_length_error_m"] = m["z_hs_m"] - recorded_step[0] if landed else None
    m["step_time_error_s"] = m["t_hs_s"] - recorded_step[1] if landed and m["t_hs_s"] is not None else None
    m["min_foot_height_m"] = None
    if "x_0" in trace and "x_1" in trace:
        th1, th2 = (np.asarray(trace[k], dtype=float)[1:-1] for k in ("x_0", "x_1"))  # between toe-off and the end
        height = leg_length_m * (np.cos(th1) - np.cos(th2))
        height = height[np.isfinite(height)]
        m["min_foot_height_m"] = float(np.min(height)) if height.size else None
    m["min_toe_clearance_m"] = None
    if "toe_clearance" in trace:
        from exo_env.med.gait_plant import mid_swing_minimum

        m["min_toe_clearance_m"] = mid_swing_minimum(trace["toe_clearance"])
    m["toe_clearance_error_m"] = (
        m["min_toe_clearance_m"] - recorded_toe_clearance_m
        if m["min_toe_clearance_m"] is not None and recorded_toe_clearance_m is not None
        else None
    )
    torque = np.asarray(trace["torque"], dtype=float)
    m["momentum_nms"] = _last(trace, "momentum_used")
    m["torque_sq_integral_n2m2s"] = _last(trace, "torque_sq_integral")
    m["peak_torque_nm"] = float(np.max(np.abs(torque))) if torque.size else None
    m["med_work_j"] = _last(trace, "med_work")
    t = np.asarray(trace.get(DECISION_TIME_COLUMN, []), dtype=float)
    tf = t[np.isfinite(t)]
    m["decision_time_us_mean"] = float(np.mean(tf)) if tf.size else None
    m["decision_time_us_max"] = float(np.max(tf)) if tf.size else None
    m["decision_time_us_first"] = float(tf[0]) if tf.size else None
    c = np.asarray(trace.get(DECISION_CPU_COLUMN, []), dtype=float)
    c = c[np.isfinite(c)]
    m["decision_cpu_us_max"] = float(np.max(c)) if c.size else None
    if "gimbal_angle" in trace:
        gamma = np.asarray(trace["gimbal_angle"], dtype=float)
        clipped = np.asarray(trace["action_clipped"], dtype=float)[1:]  # row 0: the reset, no command
        m["cmg_min_abs_cos_gimbal"] = float(np.min(np.abs(np.cos(gamma))))
        m["cmg_momentum_remaining_nms"] = _last(trace, "momentum_remaining")
        m["cmg_saturation_fraction"] = float(np.mean(clipped)) if clipped.size else 0.0
        rate = np.asarray(trace.get("gimbal_rate", []), dtype=float)
        rate = rate[np.isfinite(rate)]
        m["cmg_peak_gimbal_rate_rad_s"] = float(np.max(np.abs(rate))) if rate.size else None
    return m


def open_loop_landing(env: MedSwingEnv, seed: int, action: float) -> float | None:
    """z_hs of one swing of ``env`` (reset with ``seed``) under a constant action; None
    without a heel strike."""
    env.reset(seed=int(seed))
    a = np.array([action], dtype=np.float32)
    while True:
        _, _, terminated, truncated, info = env.step(a)
        if terminated or truncated:
            return info.get("z_hs") if info["terminated_by"] == "heel_strike" else None


_reach_cache: dict[str, tuple[float, float]] = {}


def reachable_range(kwargs: Mapping[str, Any], seed: int) -> tuple[float, float]:
    """(z_hs at u ≡ 0, z_hs at u ≡ u_max) of the plant ``MedSwingEnv(**kwargs)`` reset with
    ``seed``, with the direct torque actuator (the CMG's reach depends on its gimbal path)."""
    plain = {k: v for k, v in kwargs.items() if k not in ("noise", "actuator")}
    key = json.dumps([plain, int(seed)], sort_keys=True, default=str)
    if key not in _reach_cache:
        from exo_env.med.env import MedSwingEnv

        env = MedSwingEnv(**plain)
        lo, hi = env.action_limits
        z0, z1 = open_loop_landing(env, seed, 0.0), open_loop_landing(env, seed, hi)
        if z0 is None or z1 is None:
            raise ValueError(f"MedSwing-v0 {plain}: no heel strike under a constant torque; no reachable range")
        if len(_reach_cache) > 256:
            _reach_cache.clear()
        _reach_cache[key] = (z0, z1)
    return _reach_cache[key]


MAX_PLANT_DRAWS = 100
_plant_cache: dict[str, tuple[Any, tuple[float, float]]] = {}
RANGE_TORQUES = 21  # constant torques 0, 0.25, ..., 5 N·m tried for a drawn plant's landing range


def landing_plant(kwargs: Mapping[str, Any], seed: int) -> tuple[Any, tuple[float, float]]:
    """The CGB plant of run ``seed`` of ``mismatch-random`` and its landing range.

    Parameters drawn uniformly within the Table I bounds (total mass fixed;
    ``MedSwingEnv(randomize={"params": True})``'s draw), the k-th draw from the seed sequence
    (seed, k) for k = 0, 1, … until at least two of :data:`RANGE_TORQUES` constant torques
    evenly in [0, u_max] land; the range is [min z_hs, max z_hs] over the constant torques that
    land (reproducible by seed; ValueError after :data:`MAX_PLANT_DRAWS` draws)."""
    from exo_env.med.env import MedSwingEnv

    plain = {k: v for k, v in kwargs.items() if k not in ("noise", "actuator", "model_cgb", "z_ref")}
    # every controller's run of a seed draws the same plant (and prepare() builds each spec once
    # more): the draws and their open-loop swings are made once per plant description and seed
    key = json.dumps([plain, int(seed)], sort_keys=True, default=str)
    if key in _plant_cache:
        return _plant_cache[key]
    drawer = MedSwingEnv(**{**plain, "randomize": {"params": True}})
    for k in range(MAX_PLANT_DRAWS):
        drawer.reset(seed=int(np.random.SeedSequence([int(seed), k]).generate_state(1)[0]))
        plant = drawer.plant_cgb
        env = MedSwingEnv(**{**plain, "cgb": plant})
        lands = [open_loop_landing(env, seed, u) for u in np.linspace(*env.action_limits, RANGE_TORQUES)]
        z = [v for v in lands if v is not None]
        if len(z) >= 2:
            if len(_plant_cache) > 256:
                _plant_cache.clear()
            _plant_cache[key] = plant, (min(z), max(z))
            return _plant_cache[key]
    raise ValueError(f"mismatch-random seed {seed}: no plant in {MAX_PLANT_DRAWS} draws lands under a constant torque")


class MedSwingProfile(EnvProfile):
    key = "med-swing"
    gym_id = "exo_env/MedSwing-v0"
    title = "MED-actuated prosthetic swing (MedSwing-v0)"
    scenarios = MED_SCENARIOS
    # every scenario but the demo's coarse sweep (the full sweep holds its points) and the walker's
    # own model (the reproduction's tables run on Table II)
    default_scenarios = tuple(name for name in MED_SCENARIOS if name not in OPTIONAL_SCENARIOS)
    # the demo: the thesis's nominal landing, three points of its reference sweep and the model
    # mismatch (every scenario: `exo compare --env med-swing`)
    quick_scenarios = ("nominal", "reference-sweep-coarse", "mismatch-random")
    # the demo's comparison: the thesis's controllers as written, their corrected and landing-aware
    # forms, the agents (not pd-swing, the λ = 0.5 twins and the sampled-landing nmpc: the slowest)
    quick_controllers = (
        "zero",
        "max",
        "parabolic",
        "mld-thesis-l0",
        "mld-l0",
        "mld-l0-landing",
        "nmpc-thesis",
        "nmpc-event",
        "nmpc-event-landing",
        "rl",
        "med-dagger",
    )
    # a walker's toe-off may not suit every scenario (no gait-plant configuration, no landing of
    # the OpenSim fit under a constant torque): `--gait NAME` runs the others
    leaves_out_unavailable = True
    metric_units = MED_METRIC_UNITS
    worst_rule = {"success": "min", "error_m": "absmax", "reach_fraction": "absdev1"}
    compiled_kernel = "cgb.advance"
    table_rows = ROWS
    bar_metrics = (
        "abs_error_m",
        "success",
        "reach_fraction",
        "t_hs_s",
        "momentum_nms",
        "peak_torque_nm",
        "decision_time_us_mean",
    )

    @property
    def default_gait(self) -> str:  # type: ignore[override]
        from exo_env.med.env import DEFAULT_GAIT

        return DEFAULT_GAIT

    def scenario_record(self, scenario: Scenario) -> dict[str, Any]:
        """The scenario as MedSwing's records name it: arguments, points, target and plant options."""
        return {
            "name": scenario.name,
            "description": scenario.description,
            "kwargs": scenario.kwargs,
            "points": scenario.points,
            "z_ref_fraction": scenario.option("z_ref_fraction"),
            "draw_plant": scenario.option("draw_plant", False),
        }

    def expand(self, scenario: Scenario) -> list[tuple[str, dict[str, Any]]]:
        if not scenario.points:
            return [("", {})]
        return [(label, dict(kw)) for label, kw in scenario.points]

    def env_kwargs(self, spec: Any, preview_steps: int = 0) -> dict[str, Any]:
        overrides = dict(spec.env_overrides)
        basis = overrides.pop(CGB_OPTION, TABLE2)
        kwargs: dict[str, Any] = {"gait": str(spec.gait), **with_cgb(spec.scenario.env_kwargs(), basis), **overrides}
        reach = None
        if spec.scenario.option("draw_plant") and "cgb" not in spec.env_overrides:
            kwargs["cgb"], reach = landing_plant(kwargs, spec.seed)
        f = spec.scenario.option("z_ref_fraction")
        if f is not None and "z_ref" not in spec.env_overrides:
            z0, z1 = reach or reachable_range(kwargs, spec.seed)
            kwargs["z_ref"] = z0 + f * (z1 - z0)
        elif basis == WALKER and "z_ref" not in kwargs and kwargs.get("plant", "cgb") == "cgb":
            # the thesis's fixed target, moved to the same fraction of the walker's own reach
            # (from its unperturbed toe-off, undisturbed); a walker without a reach keeps 0.7 m
            try:
                z0, z1 = reachable_range({"gait": kwargs["gait"], "cgb": "walker"}, 0)
            except ValueError:
                pass
            else:
                kwargs["z_ref"] = z0 + NOMINAL_REACH_FRACTION * (z1 - z0)
        return kwargs

    def make_env(self, kwargs: Mapping[str, Any]) -> MedSwingEnv:
        from exo_env.med.env import MedSwingEnv

        return MedSwingEnv(**kwargs)

    def check_action(self, action: Any, env: MedSwingEnv, where: str) -> np.ndarray:
        from exo_harness.run_errors import InvalidActionError

        what = "gimbal rate [rad/s]" if env.is_cmg else "MED torque [N·m]"
        try:
            a = np.asarray(action, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise InvalidActionError(f"{where}: invalid action {action!r}: expected one number, the {what}") from None
        if a.shape != (1,) or not np.isfinite(a[0]):
            raise InvalidActionError(f"{where}: invalid action {action!r}: expected one finite number, the {what}")
        return a.astype(np.float32)

    def run_metrics(self, trace: Mapping[str, np.ndarray], env: MedSwingEnv, spec: Any) -> dict[str, Any]:
        z0 = open_loop_landing(env, spec.seed, 0.0)  # the same plant (same seed) without torque
        recorded = (env.swing.z_hs_m, env.swing.duration_s)  # the walker's own step: the sound leg's
        toe = None
        if env.gait_plant is not None:
            from exo_env.med.gait_plant import recorded_min_toe_clearance

            toe = recorded_min_toe_clearance(env.gait_plant, env.gait_cycle)
        return med_metrics(
            trace, z0, recorded_step=recorded, leg_length_m=env.cgb.leg_length_m, recorded_toe_clearance_m=toe
        )

    def config_env(self, env: MedSwingEnv, kwargs: Mapping[str, Any]) -> dict[str, Any]:
        return {
            **kwargs,
            **({"cgb": dataclasses.asdict(kwargs["cgb"])} if dataclasses.is_dataclass(kwargs.get("cgb")) else {}),
            "noise_std": dataclasses.asdict(env.noise),
            "action_limits": list(env.action_limits),
            "torque_limits": list(env.torque_limits),
            "z_ref_configured": env.z_ref,
        }

    def abnormal_end(self, info: Mapping[str, Any]) -> str:
        reason = info.get("terminated_by") or ""
        return "" if reason == "heel_strike" else reason

    def progress_text(self, m: Mapping[str, Any]) -> str:
        e = m.get("error_m")
        err = "no heel strike" if e is None else f"z_hs - z_ref {1000 * e:+.1f} mm"
        return f"{err}, ∫u dt {m['momentum_nms']:.3f} N·m·s"

    def gait_name(self, env: MedSwingEnv) -> str:
        return env.gait_cycle.name

    def run_plots(self):
        return {"swing": plot_swing}

    def plot_compare_traces(self, traces, path: Path, title: str) -> Path:
        """The controllers of one scenario overlaid (the thesis's Fig. 8 layout, over time):
        the swing-leg angle θ2, z against z_ref, the torque, ∫u dt, and with the CMG the gimbal
        angle γ."""
        plt = pyplot()
        cmg = all("gimbal_angle" in tr for tr in traces.values())
        fig, ax = plt.subplots(1, 5 if cmg else 4, figsize=(22 if cmg else 18, 4))
        for name, tr in traces.items():
            t = tr["t"]
            ax[0].plot(t, np.degrees(tr["x_1"]), lw=1.2, label=name)
            ax[1].plot(t, tr["z"], lw=1.2, label=name)
            ax[2].plot(t, tr["torque"], lw=1.2, label=name)
            ax[3].plot(t, tr["momentum_used"], lw=1.2, label=name)
            if cmg:
                ax[4].plot(t, np.degrees(tr["gimbal_angle"]), lw=1.2, label=name)
        first = next(iter(traces.values()))
        ax[1].axhline(float(first["z_ref"][-1]), color="k", ls="--", lw=1, label="z_ref")
        ax[0].set_ylabel("swing-leg angle θ2 [deg]")
        ax[1].set_ylabel("ankle distance z [m]")
        ax[2].set_ylabel("MED torque u [N·m]")
        ax[3].set_ylabel("∫u dt [N·m·s]")
        if cmg:
            ax[4].set_ylabel("CMG gimbal angle γ [deg]")
        ax[1].legend(fontsize=8)
        return finish_figure(fig, path, title, ax)


def plot_swing(trace: Mapping[str, np.ndarray], path: Path, title: str) -> Path:
    """One swing: the leg angles, z against z_ref (and z_hs), the MED torque (and with the CMG
    its gimbal angle)."""
    plt = pyplot()
    t = trace["t"]
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    ax[0].plot(t, np.degrees(trace["x_0"]), lw=1.2, label="θ1 (stance)")
    ax[0].plot(t, np.degrees(trace["x_1"]), lw=1.2, label="θ2 (swing)")
    ax[0].set_ylabel("CGB leg angle [deg]")
    ax[0].legend(fontsize=8)
    ax[1].plot(t, trace["z"], lw=1.2, label="z")
    ax[1].axhline(float(trace["z_ref"][-1]), color="k", ls="--", lw=1, label="z_ref")
    z_hs = _last(trace, "z_hs")
    if z_hs is not None:
        ax[1].plot([_last(trace, "t_hs")], [z_hs], "ro", label="heel strike")
    ax[1].set_ylabel("ankle distance z [m]")
    ax[1].legend(fontsize=8)
    ax[2].step(t, trace["torque"], where="pre", lw=1.2)
    ax[2].set_ylabel("MED torque u [N·m]")
    if "gimbal_angle" in trace:  # the CMG: its gimbal angle on the torque panel's second axis
        g = ax[2].twinx()
        g.plot(t, np.degrees(trace["gimbal_angle"]), color="C3", lw=1.0)
        g.set_ylabel("gimbal angle γ [deg]", color="C3")
    return finish_figure(fig, path, title, ax)
