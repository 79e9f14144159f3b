"""The evaluation harness: scenarios, controller lookup, action checks, timing, traces,
reproducibility and serial = parallel."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from exo_harness import harness as H
from exo_harness.trace import flatten_info


class _Scripted:
    """A controller for tests: holds the first valve command of the nearest-level controller,
    then returns ``bad`` at step ``bad_step``; optional sleep per act and extra first-call delay."""

    name = "scripted"

    def __init__(self, bad=None, bad_step=3, sleep_s=0.0, first_call_s=0.0, preview=None, fail=False):
        self.bad, self.bad_step, self.sleep_s, self.first_call_s, self.fail = bad, bad_step, sleep_s, first_call_s, fail
        if preview is not None:
            self.required_preview_steps = preview
        self.n_calls_total = 0
        self.resets = 0

    def reset(self, seed, description):
        self.resets += 1
        self.steps = 0
        self.names = description.observation_names

    def act(self, obs):
        if self.n_calls_total == 0 and self.first_call_s:
            time.sleep(self.first_call_s)  # stands for a one-time JIT compilation
        self.n_calls_total += 1
        if self.sleep_s:
            time.sleep(self.sleep_s)
        step, self.steps = self.steps, self.steps + 1
        if self.fail and step == self.bad_step:
            raise RuntimeError("boom")
        if self.bad is not None and step == self.bad_step:
            return self.bad
        return np.array([0, 1, 1, 0])


@pytest.fixture
def scripted(monkeypatch):
    """Register ``scripted`` (with keyword parameters) for in-process runs."""
    made = []

    def factory(**params):
        c = _Scripted(**params)
        made.append(c)
        return c

    monkeypatch.setitem(H.EXTRA_CONTROLLERS, "scripted", factory)
    return made


def _spec(controller="nearest-level", scenario="nominal", seed=0, **kw):
    return H.RunSpec(controller=controller, scenario=H.get_scenario(scenario), seed=seed, **kw)


# ------------------------------------------------------------------------------ scenarios, names
def test_scenarios_are_the_thesis_conditions():
    from exo_harness.knee_exo import SCENARIOS as S
    from exo_harness.knee_exo import THESIS_SCENARIOS

    assert set(THESIS_SCENARIOS) <= set(S)
    assert S["nominal"].env_kwargs() == {"noise": "small", "torque_sensor": True, "grf": "model", "n_cycles": 1}
    kw = {name: sc.env_kwargs() for name, sc in S.items()}
    assert kw["no-torque-sensor"]["torque_sensor"] is False and kw["no-torque-sensor"]["noise"] == "small"
    assert kw["large-noise"]["noise"] == "large" and kw["large-noise"]["torque_sensor"]
    assert kw["no-noise"]["noise"] == "none"
    assert kw["no-grf"]["grf"] == "none" and kw["no-grf"]["noise"] == "small"
    with pytest.raises(ValueError, match="unknown scenario 'windy'.*nominal"):
        H.get_scenario("windy")


def test_unknown_controller_names_the_valid_ones():
    with pytest.raises(ValueError, match="unknown controller 'ppo-x'.*nearest-level"):
        H.make_controller("ppo-x")
    with pytest.raises(ValueError, match="unknown controller"):
        H.make_specs(["nope"], ["nominal"], [0])
    assert "nearest-level" in H.available_controllers()


def test_spec_validation():
    with pytest.raises(ValueError, match="seed"):
        _spec(seed=-1)
    with pytest.raises(ValueError, match="no seeds"):
        H.make_specs(["nearest-level"], ["nominal"], [])
    specs = H.make_specs(["nearest-level"], ["nominal", "no-grf"], [0, 1], n_cycles=2)
    assert [s.tag for s in specs] == [
        "nearest-level__nominal__0",
        "nearest-level__nominal__1",
        "nearest-level__no-grf__0",
        "nearest-level__no-grf__1",
    ]
    assert all(s.scenario.env_kwargs()["n_cycles"] == 2 for s in specs)


# ------------------------------------------------------------------------------ actions
@pytest.mark.parametrize(
    "bad, why",
    [
        ([0, 0, 0, 2], "out of range"),
        ([0, 0, -1, 0], "out of range"),
        ([0, 0, 0], "shape"),
        ([[0, 0, 0, 0]], "shape"),
        ([0, 0.5, 0, 0], "non-integer"),
        ([0, np.nan, 0, 0], "non-integer"),
        (None, "shape"),
        (["a", "b", "c", "d"], "dtype"),
    ],
)
def test_check_action_rejects(bad, why):
    with pytest.raises(H.InvalidActionError, match=why):
        H.check_action(bad, 2, "here")


def test_check_action_accepts_integer_valued_input():
    for good in ([0, 1, 1, 0], np.array([1.0, 0.0, 0.0, 1.0]), np.array([True, False, True, False])):
        a = H.check_action(good, 2, "here")
        assert a.dtype == np.int64 and a.shape == (4,)
    assert H.check_action([2, 0, 1, 2], 3, "here").tolist() == [2, 0, 1, 2]  # three rails


def test_harness_rejects_a_controller_returning_an_invalid_action(scripted):
    spec = _spec("scripted", controller_params={"bad": np.array([0, 3, 0, 0]), "bad_step": 5})
    with pytest.raises(H.InvalidActionError) as exc:
        H.run_one(spec)
    msg = str(exc.value)
    assert "controller 'scripted'" in msg and "step 5" in msg and "scripted__nominal__0" in msg
    assert "out of range" in msg and "[0, 1]" in msg


def test_invalid_first_action_is_caught_before_any_run(scripted):
    spec = _spec("scripted", controller_params={"bad": [1, 1], "bad_step": 0})
    with pytest.raises(H.InvalidActionError, match="step 0"):
        H.run_many([spec], jobs=1)


def test_a_failing_controller_names_the_run(scripted):
    spec = _spec("scripted", seed=3, controller_params={"fail": True, "bad_step": 4})
    with pytest.raises(H.RunError, match=r"scripted__nominal__3: RuntimeError: boom"):
        H.run_one(spec)


# ------------------------------------------------------------------------------ one run
def test_trace_has_every_info_key_and_the_metrics_follow_from_it():
    out = H.run_one(_spec())
    env = H._env_for(out.spec.env_kwargs())
    _, info = env.reset(seed=0)
    info_columns = set(flatten_info(info))
    assert info_columns <= set(out.trace)
    assert {"pressures_0", "pressures_3", "valve_switches_3", "grf_force_1", "decision_time_us"} <= set(out.trace)
    n = out.record["n_steps"]
    assert n == env.n_steps and len(out.trace["t"]) == n + 1
    assert out.record["terminated_by"] == ""
    # the metrics against a hand computation on an independent rerun of the same episode
    from baselines.nearest_level import NearestLevelController
    from exo_env.env import KneeExoEnv

    rerun = KneeExoEnv(**out.spec.env_kwargs())
    ctrl = NearestLevelController()
    obs, info = rerun.reset(seed=0)
    ctrl.reset(0, rerun.describe())
    rows = [info]
    while True:
        obs, _, terminated, truncated, info = rerun.step(ctrl.act(obs))
        rows.append(info)
        if terminated or truncated:
            break
    np.testing.assert_array_equal(out.trace["shank_angle"], [r["shank_angle"] for r in rows])
    e_deg = np.array([math.degrees(r["shank_angle"] - r["shank_angle_ref"]) for r in rows])
    e_vel = np.array([r["shank_rate"] - r["shank_rate_ref"] for r in rows])
    e_grf = np.array([r["grf_torque"] - r["grf_torque_ref"] for r in rows])
    m = out.record["metrics"]
    assert m["energy_in_j"] == rows[-1]["energy_in"] and m["max_abs_pos_err_deg"] > 0.0

    def rms(x: np.ndarray) -> float:
        return math.sqrt(sum(v * v for v in x) / len(x))

    # the RMS window is the episode's gait cycles: the first n_steps rows, one per control period
    # (the row that starts the next cycle is left out; tests/test_metrics.py)
    w = slice(None, n)
    assert m["e_pos_rms_deg"] == pytest.approx(rms(e_deg[w]), rel=1e-9)
    assert m["e_vel_rms_rad_s"] == pytest.approx(rms(e_vel[w]), rel=1e-9)
    assert m["e_mgrf_rms_nm"] == pytest.approx(rms(e_grf[w]), rel=1e-9)
    assert m["max_abs_pos_err_deg"] == pytest.approx(max(abs(e_deg[w])), rel=1e-9)
    # the counters agree with the recorded commands (an independent count)
    lvl, cmd = out.trace["force_level"], np.stack([out.trace[f"valve_command_{i}"] for i in range(4)], 1)
    assert out.record["metrics"]["n_force_switches"] == int(np.count_nonzero(np.diff(lvl)))
    assert out.record["metrics"]["valve_switches"] == np.count_nonzero(np.diff(cmd, axis=0), axis=0).tolist()
    assert set(out.record) >= {"controller", "scenario", "seed", "gait", "metrics", "config"}
    assert out.record["gait"] == "opensim_subject01"
    assert out.record["config"]["env"]["noise_std"]["angle_std_rad"] == pytest.approx(0.01)


def test_decision_time_measures_act_only(scripted):
    out = H.run_one(_spec("scripted", scenario="no-grf", controller_params={"sleep_s": 0.002}))
    d = out.trace["decision_time_us"]
    assert np.isnan(d[0]) and np.all(np.isfinite(d[1:]))
    m = out.record["metrics"]
    assert 2000.0 <= m["decision_time_us_median"] < 8000.0  # 2 ms sleep, the env step not included
    # a sleeping controller uses no CPU
    assert m["decision_cpu_us_median"] < 1000.0
    fast = H.run_one(_spec("scripted", scenario="no-grf"))
    assert fast.record["metrics"]["decision_time_us_median"] < 1000.0


def test_warm_up_absorbs_one_time_costs_and_resets_the_controller(scripted):
    out = H.run_one(_spec("scripted", controller_params={"first_call_s": 0.05}))
    c = scripted[-1]
    assert c.resets == 2  # reset, warm-up act, reset again
    assert out.record["metrics"]["decision_time_us_max"] < 50_000.0
    cold = H.run_one(_spec("scripted", controller_params={"first_call_s": 0.05}, warmup_acts=0))
    assert cold.record["metrics"]["decision_time_us_max"] >= 50_000.0


def test_required_preview_steps_builds_the_environment(scripted):
    H.run_one(_spec("scripted", controller_params={"preview": 4}))
    names = scripted[-1].names
    assert "shank_angle_ref_p4" in names and "shank_angle_ref_p5" not in names
    H.run_one(_spec("scripted"))
    assert "shank_angle_ref_p2" in scripted[-1].names and "shank_angle_ref_p3" not in scripted[-1].names
    with pytest.raises(H.RunError, match="required_preview_steps"):
        H.run_one(_spec("scripted", controller_params={"preview": -1}))


# ------------------------------------------------------------------------------ reproducibility
def _strip_timing(record):
    r = {k: v for k, v in record.items() if k != "wall_time_s"}
    r["metrics"] = {k: v for k, v in record["metrics"].items() if not k.startswith("decision_")}
    return r


def _timing_free(trace):
    return {k: v for k, v in trace.items() if not k.startswith("decision_")}


def test_runs_are_reproducible_by_seed():
    a, b, c = (H.run_one(_spec(seed=s)) for s in (7, 7, 8))
    assert _strip_timing(a.record) == _strip_timing(b.record)
    for k, v in _timing_free(a.trace).items():
        np.testing.assert_array_equal(v, b.trace[k])
    assert a.record["metrics"]["e_pos_rms_deg"] != c.record["metrics"]["e_pos_rms_deg"]  # noise differs
    # without noise the seed changes nothing
    n1, n2 = H.run_one(_spec(scenario="no-noise", seed=1)), H.run_one(_spec(scenario="no-noise", seed=2))
    assert _strip_timing(n1.record)["metrics"] == _strip_timing(n2.record)["metrics"]


def test_parallel_runs_equal_serial_runs():
    specs = H.make_specs(["nearest-level"], ["nominal", "large-noise", "no-grf"], [0, 1])
    serial = H.run_many(specs, jobs=1)
    seen = []
    parallel = H.run_many(specs, jobs=2, progress=lambda done, total, o, el: seen.append((done, total)))
    assert [o.spec.tag for o in parallel] == [s.tag for s in specs]  # in the order of the specs
    assert seen == [(i, len(specs)) for i in range(1, len(specs) + 1)]
    for s, p in zip(serial, parallel):
        assert _strip_timing(s.record) == _strip_timing(p.record)
        for k, v in _timing_free(s.trace).items():
            np.testing.assert_array_equal(v, p.trace[k], err_msg=f"{s.spec.tag}: {k}")


def test_progress_line_has_count_and_eta(capsys):
    specs = H.make_specs(["nearest-level"], ["nominal"], [0, 1])
    H.run_many(specs, jobs=1, progress=H.print_progress)
    out = [line for line in capsys.readouterr().out.splitlines() if line.strip()]
    preparing = [line for line in out if line.startswith("  preparing: ")]
    lines = [line for line in out if not line.startswith("  preparing: ")]
    # said before the runs: one line once the kernels are compiled (each run's name while compiling)
    assert preparing and ("checking 1 run configuration" in preparing[0] or "nearest-level__nominal__0" in preparing[0])
    assert len(lines) == 2
    bar = H.PROGRESS_BAR
    assert lines[0].startswith("[" + "#" * (bar // 2) + " " * (bar - bar // 2) + "] 1/2 nearest-level__nominal__0")
    assert "ETA" in lines[0]
    assert lines[1].startswith("[" + "#" * bar + "] 2/2 nearest-level__nominal__1")


def test_prepare_compiles_controllers_in_helper_processes_on_a_cold_cache(monkeypatch):
    """Without the environment's kernel in numba's cache and with two jobs, a helper process
    compiles controllers (from the end of the list) while this process compiles the environment;
    every spec is still checked here, and a bad one still fails with its own error."""
    monkeypatch.setattr(H, "cache_holds", lambda _name: False)
    specs = H.make_specs(["nearest-level", "nearest-level@b", "pd-fsa2"], ["nominal"], [0])
    said: list[str] = []
    H.prepare(specs, jobs=2, progress=said.append)
    assert said[0].startswith("compiling the simulator and 3 controller(s) in 2 processes")
    checked = [t for t in said if t.startswith("checking ")]
    assert [t.split()[1] for t in checked] == [s.tag for s in specs]
    said.clear()
    H.prepare(specs, jobs=1, progress=said.append)  # one job: no helper
    assert not any(t.startswith("compiling") for t in said)
    bad = H.make_specs(["nearest-level", "pd-fsa2"], ["nominal"], [0], controller_params={"pd-fsa2": {"kp": -1}})
    with pytest.raises((ValueError, H.RunError)):
        H.prepare(bad, jobs=2)


def test_prepare_compiles_the_warm_code_after_the_first_check_on_a_cold_cache_only(monkeypatch):
    """``warm`` code (the leaderboard's best-found search, which builds on the environment's
    kernels) is compiled once, right after the first check has compiled the environment, and
    not at all when the cache already holds the environment's kernel."""
    events: list[str] = []
    monkeypatch.setattr(H, "_check_spec", lambda spec: events.append(spec.tag))
    specs = H.make_specs(["nearest-level", "pd-fsa2"], ["nominal", "no-noise"], [0])
    warm = [("the search", lambda: events.append("warm"))]
    monkeypatch.setattr(H, "cache_holds", lambda _name: False)
    said: list[str] = []
    H.prepare(specs, jobs=1, progress=said.append, warm=warm)
    assert events == [specs[0].tag, "warm"] + [s.tag for s in specs[1:]]
    assert "compiling the search meanwhile" in said
    events.clear()
    monkeypatch.setattr(H, "cache_holds", lambda _name: True)
    H.prepare(specs, jobs=1, warm=warm)
    assert "warm" not in events and events


def test_prepare_on_a_warm_cache_checks_each_controller_and_environment_once(monkeypatch):
    """With the compiled code cached, the checks cover every controller (with its parameters) and
    every environment configuration, not every pairing; a bad parameter still fails at once."""
    monkeypatch.setattr(H, "cache_holds", lambda _name: True)
    checked: list[H.RunSpec] = []
    monkeypatch.setattr(H, "_check_spec", checked.append)
    specs = H.make_specs(["nearest-level", "pd-fsa2", "pd-fsa1"], ["nominal", "no-noise"], [0, 1])
    said: list[str] = []
    H.prepare(specs, progress=said.append)
    assert said == [f"checking {len(checked)} run configuration(s)"]
    assert {s.controller for s in checked} == {"nearest-level", "pd-fsa2", "pd-fsa1"}
    assert {s.scenario.name for s in checked} == {"nominal", "no-noise"}
    assert len(checked) < len({(s.controller, s.scenario.name) for s in specs})
    monkeypatch.undo()
    monkeypatch.setattr(H, "cache_holds", lambda _name: True)
    bad = H.make_specs(["nearest-level", "pd-fsa2"], ["nominal"], [0], controller_params={"pd-fsa2": {"kp": -1}})
    with pytest.raises((ValueError, H.RunError)):
        H.prepare(bad)
