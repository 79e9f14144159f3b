"""Per-run metrics computed from a recorded trace (the thesis's Tables 5.1, 6.1, 6.2), and
their aggregation over seeds."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

METRIC_UNITS = {
    "e_pos_rms_deg": "deg",
    "e_vel_rms_rad_s": "rad/s",
    "e_mgrf_rms_nm": "N·m",
    "energy_in_j": "J",
    "n_force_switches": "-",
    "valve_switches": "-",
    "max_abs_pos_err_deg": "deg",
    "decision_time_us_median": "µs",
    "decision_time_us_max": "µs",
    "decision_cpu_us_median": "µs",
    "decision_cpu_us_max": "µs",
}
# The headline metrics of a run, in the thesis's table order (tables, best-found points, leaderboard).
TRACKING_METRICS = (
    "e_pos_rms_deg",
    "e_vel_rms_rad_s",
    "e_mgrf_rms_nm",
    "energy_in_j",
    "n_force_switches",
    "max_abs_pos_err_deg",
)
# Physicality of the simulated ground force (:func:`grf_metrics`; None without the contact
# model). Kept apart from the run metrics (a record's ``physical`` block, not ``metrics``): they
# need the subject's body mass and the gait period, which the trace does not hold.
GRF_METRIC_UNITS = {"grf_peak_bw": "BW", "grf_midstance_min_bw": "BW"}
# Mid-stance window of the dropout indicator (fraction of the gait cycle from heel strike): past
# the loading response, before the heel rises; the recorded F_y stays above ~0.5 BW there.
MIDSTANCE_PHASE = (0.15, 0.45)
STANDARD_GRAVITY_M_S2 = 9.80665

# The trace columns holding the controller's compute time for the command in ``valve_command_*``
# of the same row [µs]: wall-clock (``time.perf_counter_ns``) and CPU time of the process
# (``time.process_time_ns``: unaffected by the scheduler pre-empting the process, as happens
# when runs share the CPUs). NaN in the first row (the valves set at reset, no decision).
DECISION_TIME_COLUMN = "decision_time_us"
DECISION_CPU_COLUMN = "decision_cpu_us"

# Metrics for which "worst" is the largest value (all of them: errors, energy, switches, time).
AGGREGATED_METRICS = tuple(METRIC_UNITS)


def run_metrics(
    trace: Mapping[str, np.ndarray], episode_steps: int | None = None
) -> dict[str, float | int | list[int] | None]:
    """Metrics of one run from its trace columns (``info`` keys; vectors as ``name_i``).

    The trace has one row per control step plus the reset row: row k is the state at the start
    of control period k (t = k·dt), the last row the state at the end of the episode.
    ``episode_steps`` is the full episode's number of control steps (``env.n_steps`` =
    round(n_cycles·period/dt)): the error metrics (RMS, max) use the first ``episode_steps``
    rows, one sample per control period from the reset on, so their window spans exactly the
    episode's n_cycles gait periods; the last row, at t = episode_steps·dt ≈ n_cycles·period,
    starts the next cycle (its phase is the reset row's) and is left out. A run that terminated early has fewer rows and
    all of them count (its last row holds the state that ended it). ``None``: every row.

    * ``e_pos_rms_deg``: RMS shank (= knee) angle error [deg];
    * ``e_vel_rms_rad_s``: RMS shank rate error [rad/s];
    * ``e_mgrf_rms_nm``: RMS of the simulated minus the data's GRF knee moment [N·m];
    * ``energy_in_j``: net supply energy E_in at the end (the last row: over every control period) [J];
    * ``n_force_switches``, ``valve_switches`` (A, B, C, D): switch counts at the end;
    * ``max_abs_pos_err_deg``: largest |angle error| in the window [deg];
    * ``decision_time_us_median``, ``decision_time_us_max``: the controller's own compute time
      per control step [µs] (wall clock), from the ``decision_time_us`` column;
    * ``decision_cpu_us_median``, ``decision_cpu_us_max``: the same in CPU time, from the
      ``decision_cpu_us`` column (None without the column).
    """
    if episode_steps is not None and int(episode_steps) < 1:
        raise ValueError(f"run_metrics: episode_steps must be >= 1, got {episode_steps!r}")
    window = slice(None if episode_steps is None else int(episode_steps))
    e_pos = np.degrees(np.asarray(trace["shank_angle"]) - np.asarray(trace["shank_angle_ref"]))[window]
    e_vel = (np.asarray(trace["shank_rate"]) - np.asarray(trace["shank_rate_ref"]))[window]
    e_grf = (np.asarray(trace["grf_torque"]) - np.asarray(trace["grf_torque_ref"]))[window]
    if len(e_pos) == 0:
        raise ValueError("run_metrics: the trace is empty")
    metrics: dict[str, Any] = {
        "e_pos_rms_deg": float(np.sqrt(np.mean(e_pos**2))),
        "e_vel_rms_rad_s": float(np.sqrt(np.mean(e_vel**2))),
        "e_mgrf_rms_nm": float(np.sqrt(np.mean(e_grf**2))),
        "energy_in_j": float(np.asarray(trace["energy_in"])[-1]),
        "n_force_switches": int(np.asarray(trace["n_force_switches"])[-1]),
        "valve_switches": [int(np.asarray(trace[f"valve_switches_{i}"])[-1]) for i in range(4)],
        "max_abs_pos_err_deg": float(np.max(np.abs(e_pos))),
    }
    metrics.update(decision_time_metrics(trace.get(DECISION_TIME_COLUMN), "decision_time_us"))
    metrics.update(decision_time_metrics(trace.get(DECISION_CPU_COLUMN), "decision_cpu_us"))
    return metrics


def grf_metrics(
    trace: Mapping[str, np.ndarray], body_mass_kg: float, period_s: float, episode_steps: int | None = None
) -> dict[str, float]:
    """Physicality of the simulated vertical ground force (trace column ``grf_force_1`` [N]):

    * ``grf_peak_bw``: its largest value as a multiple of body weight m g (walking: ~1.1-1.3;
      above ~2.5 BW is an impact spike no walker produces);
    * ``grf_midstance_min_bw``: its smallest value over the mid-stance phases
      :data:`MIDSTANCE_PHASE` of every cycle (phase = t / period mod 1, heel strike at 0), in body
      weights: ~0 is a mid-stance dropout of the contact (the measured force stays near 0.5-0.8 BW).

    Same window as :func:`run_metrics` (``episode_steps``).
    """
    if not (body_mass_kg > 0 and period_s > 0):
        raise ValueError(f"grf_metrics: body mass and period must be > 0, got {body_mass_kg!r}, {period_s!r}")
    window = slice(None if episode_steps is None else int(episode_steps))
    fy = np.asarray(trace["grf_force_1"], dtype=float)[window]
    t = np.asarray(trace["t"], dtype=float)[window]
    weight = body_mass_kg * STANDARD_GRAVITY_M_S2
    phase = np.mod(t / period_s, 1.0)
    mid = (phase >= MIDSTANCE_PHASE[0]) & (phase <= MIDSTANCE_PHASE[1])
    return {
        "grf_peak_bw": float(np.max(fy)) / weight,
        "grf_midstance_min_bw": float(np.min(fy[mid])) / weight if mid.any() else None,
    }


def decision_time_metrics(
    times_us: Sequence[float] | np.ndarray | None, prefix: str = "decision_time_us"
) -> dict[str, float | None]:
    """``PREFIX_median`` and ``PREFIX_max`` of per-step decision times [µs]; NaN entries (steps
    without a decision) are ignored; None when there is no decision at all."""
    t = np.asarray([] if times_us is None else times_us, dtype=float)
    t = t[np.isfinite(t)]
    if t.size == 0:
        return {f"{prefix}_median": None, f"{prefix}_max": None}
    if np.any(t < 0):
        raise ValueError(f"decision times must be >= 0 µs, got a minimum of {t.min()!r}")
    return {f"{prefix}_median": float(np.median(t)), f"{prefix}_max": float(np.max(t))}


WORST_RULES = ("max", "min", "absmax", "absdev1")


def _worst(arr: np.ndarray, rule: str) -> np.ndarray:
    """The worst of the values along axis 0: the largest ("max", lower is better), the smallest
    ("min", higher is better), the one of largest magnitude ("absmax", a signed error) or the
    one farthest from 1 ("absdev1", a ratio whose target is 1)."""
    if rule == "max":
        return arr.max(axis=0)
    if rule == "min":
        return arr.min(axis=0)
    if rule in ("absmax", "absdev1"):
        dev = np.abs(arr - (1.0 if rule == "absdev1" else 0.0))
        return np.take_along_axis(arr, np.argmax(dev, axis=0)[None, ...], axis=0)[0]
    raise ValueError(f"unknown worst-case rule {rule!r}; valid: {WORST_RULES}")


def _stats(values: list[Any], rule: str = "max") -> tuple[Any, Any, Any]:
    """(mean, sample std, worst) of scalars or of equal-length vectors (worst by ``rule``, see
    :func:`_worst`); std is None for a single value; None entries make the statistic None (a
    metric that was not measured)."""
    if any(v is None for v in values):
        return None, None, None
    arr = np.asarray(values, dtype=float)
    mean = arr.mean(axis=0)
    std = arr.std(axis=0, ddof=1) if len(arr) > 1 else None
    worst = _worst(arr, rule)

    def out(x: Any) -> Any:
        if x is None:
            return None
        return [float(v) for v in x] if np.ndim(x) else float(x)

    return out(mean), out(std), out(worst)


def aggregate(
    records: Iterable[Mapping[str, Any]],
    by: Sequence[str] = ("controller", "scenario", "gait"),
    metrics: Sequence[str] = AGGREGATED_METRICS,
    worst_rule: Mapping[str, str] | None = None,
) -> list[dict[str, Any]]:
    """Mean, sample standard deviation (ddof = 1; None for one seed) and worst case of each of
    ``metrics`` (default: the knee-exo set) over the records sharing the keys ``by``. The worst
    case is the largest value (every knee-exo metric is lower-is-better) unless ``worst_rule``
    names another rule for the metric (:data:`WORST_RULES`). ``valve_switches`` is aggregated
    per chamber.

    Returns one dict per group, in order of first appearance:
    ``{**group keys, "n_runs", "seeds", "n_terminated", "mean": {...}, "std": {...}, "worst": {...}}``.
    """
    groups: dict[tuple, list[Mapping[str, Any]]] = {}
    for rec in records:
        try:
            key = tuple(rec[k] for k in by)
        except KeyError as exc:
            raise ValueError(f"aggregate: record without the key {exc.args[0]!r}: {dict(rec)!r:.200}") from None
        groups.setdefault(key, []).append(rec)
    result = []
    for key, recs in groups.items():
        names = [m for m in metrics if any(m in r["metrics"] for r in recs)]
        for r in recs:
            missing = [m for m in names if m not in r["metrics"]]
            if missing:
                raise ValueError(f"aggregate: a record of {dict(zip(by, key))} lacks the metric(s) {missing}")
        entry: dict[str, Any] = dict(zip(by, key))
        entry["n_runs"] = len(recs)
        entry["seeds"] = [r.get("seed") for r in recs]
        entry["n_terminated"] = sum(1 for r in recs if r.get("terminated_by"))
        entry["mean"], entry["std"], entry["worst"] = {}, {}, {}
        for m in names:
            mean, std, worst = _stats([r["metrics"][m] for r in recs], (worst_rule or {}).get(m, "max"))
            entry["mean"][m], entry["std"][m], entry["worst"][m] = mean, std, worst
        result.append(entry)
    return result
