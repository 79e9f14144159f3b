"""``exo best-found`` on tiny problems: the beam search equals exhaustive enumeration when its beam
covers every sequence, is never worse than a controller's sequence it is seeded with, and its
cost is the one the replay through ``env.step`` gives. Costs are recomputed here from the
environment's own ``info`` (the public step), never with the search's code."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest

from exo_harness.best_found import (
    beam_search,
    best_found_summary,
    load_best_found,
    pareto,
    replay,
    run_best_found,
    search_env,
    write_best_found,
)
from exo_harness.knee_exo_report import best_found_markdown

W_SW, W_E = 0.5, 0.05  # deg² per switch, deg² per J: every term of the cost matters


def _step_cost(info: dict) -> float:
    return math.degrees(info["shank_angle"] - info["shank_angle_ref"]) ** 2


def _cost_of(env, commands) -> float:
    """Σ e² + w_sw n_F,sw + w_E E_in of a sequence, through env.step from reset."""
    env.reset(seed=0)
    total, info = 0.0, {}
    for c in commands:
        info = env.step(np.asarray(c))[4]
        total += _step_cost(info)
    return total + W_SW * info["n_force_switches"] + W_E * info["energy_in"]


COMMANDS = [np.array(c) for c in itertools.product(range(2), repeat=4)]


@pytest.fixture(scope="module")
def every_three_step_sequence():
    """(env, {(i, j, k): (Σ e² [deg²], Σ ė² [(rad/s)²], n_F,sw, E_in [J])}) over all 16³ sequences
    of three steps from the reset, through the public step and snapshots (depth first)."""
    env = search_env()
    env.reset(seed=0)
    root = env.get_state()
    out: dict[tuple[int, int, int], tuple[float, float, int, float]] = {}
    for i, c1 in enumerate(COMMANDS):
        env.set_state(root)
        i1 = env.step(c1)[4]
        s1 = env.get_state()
        for j, c2 in enumerate(COMMANDS):
            env.set_state(s1)
            i2 = env.step(c2)[4]
            s2 = env.get_state()
            for k, c3 in enumerate(COMMANDS):
                env.set_state(s2)
                i3 = env.step(c3)[4]
                steps = (i1, i2, i3)
                angle = sum(_step_cost(inf) for inf in steps)
                rate = sum((inf["shank_rate"] - inf["shank_rate_ref"]) ** 2 for inf in steps)
                out[(i, j, k)] = (angle, rate, i3["n_force_switches"], i3["energy_in"])
    return env, out


def _cost(parts: tuple[float, float, int, float], w_rate: float = 0.0) -> float:
    angle, rate, n_sw, energy = parts
    return angle + w_rate * rate + W_SW * n_sw + W_E * energy


def test_full_beam_equals_exhaustive_enumeration(every_three_step_sequence):
    env, costs = every_three_step_sequence
    best = min(costs, key=lambda q: _cost(costs[q]))
    res = beam_search(env, W_SW, W_E, beam=256, per_level=256, n_steps=3)
    assert res.cost == pytest.approx(_cost(costs[best]), rel=1e-12)
    np.testing.assert_array_equal(res.commands, np.array([COMMANDS[q] for q in best]))
    assert res.n_expanded == 16 + 256 + 4096
    # a small beam can only be as good or worse
    assert beam_search(env, W_SW, W_E, beam=2, per_level=1, n_steps=3).cost >= _cost(costs[best]) - 1e-12


def test_rate_term_equals_a_hand_computation_over_every_three_step_sequence(every_three_step_sequence):
    """With a rate weight, the search's optimum over 16³ sequences equals the one computed here
    from env.step's info (Σ e² + w_ė Σ (φ̇2 - φ̇2*)² + w_sw n_F,sw + w_E E_in), and the rate
    term changes which sequence is best at that weight."""
    w_rate = 100.0  # deg² per (rad/s)²: large enough that the rate decides
    env, costs = every_three_step_sequence
    best = min(costs, key=lambda q: _cost(costs[q], w_rate))
    res = beam_search(env, W_SW, W_E, beam=256, per_level=256, n_steps=3, rate_weight=w_rate)
    assert res.cost == pytest.approx(_cost(costs[best], w_rate), rel=1e-12)
    np.testing.assert_array_equal(res.commands, np.array([COMMANDS[q] for q in best]))
    best_without = min(costs, key=lambda q: _cost(costs[q]))
    assert best_without != best
    assert costs[best][1] < costs[best_without][1]  # the rate term bought rate error
    with pytest.raises(ValueError, match="rate_weight"):
        beam_search(env, W_SW, W_E, n_steps=3, rate_weight=-1.0)


def test_search_is_no_worse_than_the_controller_it_is_seeded_with():
    from exo_harness.harness import make_controller

    env = search_env()
    obs, _ = env.reset(seed=0)
    ctl = make_controller("pd-fsa2")
    ctl.reset(0, env.describe())
    seed = []
    for _ in range(15):
        a = np.asarray(ctl.act(obs.copy()), dtype=np.int64)
        seed.append(a)
        obs = env.step(a)[0]
    seed = np.array(seed)
    seed_cost = _cost_of(env, seed)
    # a greedy search (beam 1) alone does worse than the controller here; seeded it cannot
    assert beam_search(env, W_SW, W_E, beam=1, per_level=1, n_steps=15).cost > seed_cost
    for beam in (1, 2, 3):
        res = beam_search(env, W_SW, W_E, beam=beam, per_level=1, n_steps=15, seed_commands=seed)
        assert res.cost <= seed_cost + 1e-9
    # the search's cost is the replayed cost of its sequence, exactly (the same compiled step)
    assert _cost_of(env, res.commands) == pytest.approx(res.cost, rel=1e-12)
    with pytest.raises(ValueError, match="seed_commands"):
        beam_search(env, W_SW, W_E, beam=3, n_steps=15, seed_commands=seed[:5])


def test_best_found_run_files_and_fronts(tmp_path):
    doc = run_best_found(switch_weights=(0.0, 5.0), energy_weights=(1.0,), beam=4, per_level=2, n_steps=8, jobs=1)
    assert [(p["switch_weight"], p["energy_weight"]) for p in doc["points"]] == [(0.0, 0.0), (5.0, 0.0), (0.2, 1.0)]
    env = search_env()
    for p in doc["points"]:
        # the reported metrics are the replay's: recompute the RMS error from env.step here
        env.reset(seed=0)
        errs = [0.0] + [
            math.degrees(i["shank_angle"] - i["shank_angle_ref"])
            for i in (env.step(np.asarray(c))[4] for c in p["commands"])
        ]
        assert p["metrics"]["e_pos_rms_deg"] == pytest.approx(math.sqrt(np.mean(np.square(errs))), rel=1e-12)
        assert p["search_cost"] == pytest.approx(p["replay_cost"], rel=1e-12)
    paths = write_best_found(doc, tmp_path, figure=False)
    assert {p.name for p in paths} == {"best_found.json", "best_found.csv"}
    loaded = load_best_found(tmp_path)
    assert loaded["front_switches"] == doc["front_switches"]
    md = best_found_markdown(best_found_summary(loaded, "best_found.json"), [], [])
    assert "Best-found sequences" in md and "not a controller" in md and "reachable" in md
    # a file of the command's former name and format still loads
    legacy = dict(doc, format="exo-oracle/1")
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "oracle.json").write_text(json.dumps(legacy, default=list))
    assert load_best_found(tmp_path / "old")["points"][0]["commands"] == doc["points"][0]["commands"]


def test_pareto_front_by_hand():
    pts = [{"metrics": {"n": n, "e_pos_rms_deg": e}} for n, e in [(10, 0.5), (20, 0.2), (15, 0.6), (30, 0.2), (5, 0.9)]]
    assert pareto(pts, "n") == [4, 0, 1]


def test_bad_best_found_files(tmp_path):
    (tmp_path / "best_found.json").write_text(json.dumps({"format": "something else", "points": []}))
    with pytest.raises(ValueError, match="exo best-found"):
        load_best_found(tmp_path / "best_found.json")
    with pytest.raises(ValueError, match="noise"):
        search_env(noise="small")
    with pytest.raises(ValueError, match="switch_weight"):
        beam_search(search_env(), -1.0, 0.0)


def test_cli_best_found_then_compare_shows_the_points(tmp_path, capsys):
    from exo_harness import cli

    odir = tmp_path / "o"
    argv = [
        "best-found",
        "--switch-weights",
        "0",
        "3",
        "--energy-weights",
        "--beam",
        "4",
        "--per-level",
        "2",
        "--steps",
        "6",
        "--jobs",
        "1",
        "--no-figures",
        "--out",
        str(odir),
    ]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "[2/2]" in out and "switches front" in out
    assert cli.main(argv) == 2  # refuses to overwrite without --overwrite
    capsys.readouterr()
    cdir = tmp_path / "c"

    def compare(option: str, points, out) -> int:
        argv = ["compare", "--controllers", "nearest-level", "--scenarios", "no-noise", "--seeds", "1"]
        return cli.main([*argv, "--jobs", "1", "--no-figures", option, str(points), "--out", str(out)])

    assert compare("--best-found", odir / "best_found.json", cdir) == 0
    md = (cdir / "summary.md").read_text()
    assert "## Best-found sequences" in md and "not a controller" in md and "`nearest-level` | `no-noise`" in md
    agg = json.loads((cdir / "aggregate.json").read_text())
    assert agg["settings"]["best_found"]["label"].startswith("best-found")
    # the former command and option names still work
    capsys.readouterr()
    assert cli.main(["oracle", *argv[1:], "--overwrite"]) == 0
    # best-found sequences of another gait are refused
    doc = json.loads((odir / "best_found.json").read_text())
    doc["gait"] = "another_gait"
    (tmp_path / "other.json").write_text(json.dumps(doc))
    capsys.readouterr()
    assert compare("--oracle", tmp_path / "other.json", tmp_path / "c2") == 2  # the option's former name
    assert "another_gait" in capsys.readouterr().err


def test_a_switch_budget_is_a_hard_cap_and_the_search_is_exact_under_it(every_three_step_sequence):
    """Under a budget of one force switch the full-beam search over 16³ sequences finds the
    optimum of the enumeration restricted to sequences with at most one switch."""
    env, costs = every_three_step_sequence
    within = [q for q in costs if costs[q][2] <= 1]
    assert 0 < len(within) < len(costs)  # the budget binds
    best = min(within, key=lambda q: _cost(costs[q]))
    res = beam_search(env, W_SW, W_E, beam=256, per_level=256, n_steps=3, max_switches=1)
    assert res.cost == pytest.approx(_cost(costs[best]), rel=1e-12)
    env.reset(seed=0)
    assert [env.step(c)[4] for c in res.commands][-1]["n_force_switches"] <= 1
    with pytest.raises(ValueError, match="max_switches"):
        beam_search(env, W_SW, W_E, n_steps=3, max_switches=-1)


def test_a_replayed_sequence_is_scored_on_the_rows_of_a_controller_run():
    """The best-found points and the controllers are scored on the same rows: a controller's own
    commands, replayed, give exactly the metrics of its harness run (no-noise scenario)."""
    from exo_harness.harness import RunSpec, get_scenario, run_one

    outcome = run_one(RunSpec("pd-fsa2", get_scenario("no-noise"), seed=0))
    commands = np.column_stack([outcome.trace[f"valve_command_{i}"][1:] for i in range(4)]).astype(np.int64)
    metrics, trace, _ = replay(search_env(), commands)
    for key in ("e_pos_rms_deg", "e_vel_rms_rad_s", "max_abs_pos_err_deg", "n_force_switches"):
        assert metrics[key] == pytest.approx(outcome.record["metrics"][key], rel=1e-12), key
    assert len(trace["t"]) == search_env().n_steps + 1  # the reset row and one per step; the last is not scored
