"""Run metrics and their aggregation, checked against hand computations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exo_harness.metrics import METRIC_UNITS, aggregate, decision_time_metrics, run_metrics


def _synthetic_trace() -> dict[str, np.ndarray]:
    """Four control steps with round numbers (angle errors 0, 3, -4, 0 degrees, …)."""
    deg = math.pi / 180.0
    ref = np.array([1.0, 1.1, 1.2, 1.3])
    return {
        "shank_angle_ref": ref,
        "shank_angle": ref + np.array([0.0, 3.0, -4.0, 0.0]) * deg,
        "shank_rate_ref": np.array([0.5, 0.5, -0.5, 1.0]),
        "shank_rate": np.array([0.5, 1.5, -1.5, 3.0]),  # errors 0, 1, -1, 2 rad/s
        "grf_torque_ref": np.array([10.0, 20.0, 30.0, 40.0]),
        "grf_torque": np.array([10.0, 22.0, 28.0, 44.0]),  # errors 0, 2, -2, 4 N·m
        "energy_in": np.array([0.0, 5.0, 9.0, 7.5]),  # recuperation at the end
        "n_force_switches": np.array([0, 1, 3, 3]),
        "valve_switches_0": np.array([0, 1, 1, 1]),
        "valve_switches_1": np.array([0, 0, 2, 2]),
        "valve_switches_2": np.array([0, 0, 0, 0]),
        "valve_switches_3": np.array([0, 1, 2, 3]),
        "decision_time_us": np.array([np.nan, 10.0, 30.0, 20.0]),
        "decision_cpu_us": np.array([np.nan, 9.0, 29.0, 40.0]),
    }


def test_metrics_match_a_hand_computation():
    m = run_metrics(_synthetic_trace())
    # e_pos: sqrt((0 + 9 + 16 + 0) / 4) = 2.5 deg; max |e| = 4 deg
    assert m["e_pos_rms_deg"] == pytest.approx(2.5, rel=1e-12)
    assert m["max_abs_pos_err_deg"] == pytest.approx(4.0, rel=1e-12)
    # e_vel: sqrt((0 + 1 + 1 + 4) / 4) = sqrt(1.5)
    assert m["e_vel_rms_rad_s"] == pytest.approx(1.2247448713915890, rel=1e-12)
    # e_MGRF: sqrt((0 + 4 + 4 + 16) / 4) = sqrt(6)
    assert m["e_mgrf_rms_nm"] == pytest.approx(2.4494897427831781, rel=1e-12)
    assert m["energy_in_j"] == 7.5  # E_in at the end, not its maximum
    assert m["n_force_switches"] == 3
    assert m["valve_switches"] == [1, 2, 0, 3]
    # decision times: the NaN of the initial row is no decision; median of 10, 30, 20 = 20
    assert m["decision_time_us_median"] == 20.0
    assert m["decision_time_us_max"] == 30.0
    assert m["decision_cpu_us_median"] == 29.0
    assert m["decision_cpu_us_max"] == 40.0
    assert set(m) == set(METRIC_UNITS)


def test_metrics_types_are_json_friendly():
    m = run_metrics(_synthetic_trace())
    assert isinstance(m["n_force_switches"], int)
    assert all(isinstance(v, int) for v in m["valve_switches"])
    assert all(isinstance(m[k], float) for k in ("e_pos_rms_deg", "energy_in_j", "decision_time_us_max"))


def test_decision_time_without_a_column_or_a_decision_is_none():
    trace = _synthetic_trace()
    del trace["decision_time_us"], trace["decision_cpu_us"]
    m = run_metrics(trace)
    assert m["decision_time_us_median"] is None and m["decision_cpu_us_max"] is None
    assert decision_time_metrics([np.nan, np.nan]) == {"decision_time_us_median": None, "decision_time_us_max": None}
    assert decision_time_metrics([5.0, 1.0, 3.0, 100.0]) == {
        "decision_time_us_median": 4.0,
        "decision_time_us_max": 100.0,
    }


def test_negative_decision_time_is_rejected():
    with pytest.raises(ValueError, match="decision times"):
        decision_time_metrics([np.nan, 3.0, -1.0])


def test_empty_trace_is_rejected():
    trace = {k: v[:0] for k, v in _synthetic_trace().items()}
    with pytest.raises(ValueError, match="empty"):
        run_metrics(trace)


def _record(controller, scenario, seed, e_pos, switches, valves, t_max=None, terminated=""):
    return {
        "controller": controller,
        "scenario": scenario,
        "seed": seed,
        "gait": "g",
        "terminated_by": terminated,
        "metrics": {
            "e_pos_rms_deg": e_pos,
            "n_force_switches": switches,
            "valve_switches": valves,
            "decision_time_us_max": t_max,
        },
    }


def test_aggregate_mean_std_worst_by_hand():
    records = [
        _record("a", "nominal", 0, 1.0, 10, [1, 2, 3, 4], 5.0),
        _record("a", "nominal", 1, 2.0, 20, [3, 2, 1, 0], 7.0),
        _record("a", "nominal", 2, 6.0, 30, [2, 2, 2, 2], 6.0, terminated="angle_error"),
        _record("b", "nominal", 0, 0.5, 4, [0, 0, 0, 4], None),
    ]
    groups = aggregate(records)
    assert [(g["controller"], g["scenario"]) for g in groups] == [("a", "nominal"), ("b", "nominal")]
    a, b = groups
    assert a["n_runs"] == 3 and a["seeds"] == [0, 1, 2] and a["n_terminated"] == 1
    # mean 3, sample std sqrt(((1-3)^2 + (2-3)^2 + (6-3)^2) / 2) = sqrt(7)
    assert a["mean"]["e_pos_rms_deg"] == pytest.approx(3.0)
    assert a["std"]["e_pos_rms_deg"] == pytest.approx(math.sqrt(7.0))
    assert a["worst"]["e_pos_rms_deg"] == 6.0
    assert a["mean"]["n_force_switches"] == 20.0 and a["std"]["n_force_switches"] == pytest.approx(10.0)
    assert a["worst"]["n_force_switches"] == 30.0
    # per chamber
    assert a["mean"]["valve_switches"] == pytest.approx([2.0, 2.0, 2.0, 2.0])
    assert a["std"]["valve_switches"] == pytest.approx([1.0, 0.0, 1.0, 2.0])
    assert a["worst"]["valve_switches"] == [3.0, 2.0, 3.0, 4.0]
    assert a["worst"]["decision_time_us_max"] == 7.0
    # one seed: no standard deviation; an unmeasured metric stays unmeasured
    assert b["n_runs"] == 1 and b["std"]["e_pos_rms_deg"] is None
    assert b["mean"]["e_pos_rms_deg"] == 0.5 and b["worst"]["e_pos_rms_deg"] == 0.5
    assert b["mean"]["decision_time_us_max"] is None


def test_aggregate_rejects_records_without_a_metric_or_key():
    r1 = _record("a", "s", 0, 1.0, 1, [0, 0, 0, 0])
    r2 = _record("a", "s", 1, 1.0, 1, [0, 0, 0, 0])
    del r2["metrics"]["n_force_switches"]
    with pytest.raises(ValueError, match="n_force_switches"):
        aggregate([r1, r2])
    r3 = dict(r1)
    del r3["scenario"]
    with pytest.raises(ValueError, match="scenario"):
        aggregate([r3])


# ------------------------------------------------------------------------------ the RMS window
def test_window_leaves_out_the_row_that_starts_the_next_cycle():
    """Five rows = reset row + 4 control steps: with episode_steps = 4 the error metrics use
    rows 0-3 (errors 0, 3, -4, 0 deg and a last row of 100 deg that must not count)."""
    deg = math.pi / 180.0
    trace = {k: np.append(v, v[-1]) for k, v in _synthetic_trace().items()}
    trace["shank_angle"][-1] = trace["shank_angle_ref"][-1] + 100.0 * deg
    trace["energy_in"][-1] = 8.0  # the energy of the last control period still counts
    m = run_metrics(trace, episode_steps=4)
    assert m["e_pos_rms_deg"] == pytest.approx(2.5, rel=1e-12)  # sqrt((0 + 9 + 16 + 0) / 4)
    assert m["max_abs_pos_err_deg"] == pytest.approx(4.0, rel=1e-12)
    assert m["e_vel_rms_rad_s"] == pytest.approx(math.sqrt(1.5), rel=1e-12)
    assert m["energy_in_j"] == 8.0
    # a run that terminated early (fewer rows than episode_steps + 1): every row counts
    short = {k: v[:3] for k, v in trace.items()}
    assert run_metrics(short, episode_steps=4)["e_pos_rms_deg"] == pytest.approx(math.sqrt(25.0 / 3.0), rel=1e-12)
    with pytest.raises(ValueError, match="episode_steps"):
        run_metrics(trace, episode_steps=0)


@pytest.mark.parametrize("n_cycles, n_samples", [(1, 124), (2, 247)])
def test_harness_window_is_one_gait_period_per_cycle(n_cycles, n_samples):
    """The reported RMS is over the samples with 0 <= t < n_cycles x 1.235 s (the shipped
    gait's period; dt = 10 ms): 124 samples for one cycle (t = 0 ... 1.23 s), 247 for two."""
    from exo_harness import harness as H

    spec = H.RunSpec("nearest-level", H.get_scenario("nominal"), seed=0, env_overrides={"n_cycles": n_cycles})
    out = H.run_one(spec)
    t = out.trace["t"]
    inside = t < n_cycles * 1.235 - 1e-9
    assert int(inside.sum()) == n_samples and len(t) == n_samples + 1  # the last row is past the period
    e = np.degrees(out.trace["shank_angle"] - out.trace["shank_angle_ref"])[inside]
    assert out.record["metrics"]["e_pos_rms_deg"] == pytest.approx(math.sqrt(np.sum(e**2) / n_samples), rel=1e-12)
    assert out.record["metrics"]["max_abs_pos_err_deg"] == pytest.approx(np.max(np.abs(e)), rel=1e-12)
