"""``exo compare`` / ``exo sweep`` outputs: files, tables, traces, atomicity, the command line."""

from __future__ import annotations

import argparse
import csv
import json

import numpy as np
import pytest
from compare_outputs import read_aggregate, read_summary, read_summary_csv

from exo_harness import cli, cli_eval
from exo_harness import compare as C
from exo_harness import envs as E
from exo_harness import knee_exo_report as R
from exo_harness import sweep as SW
from exo_harness.knee_exo import SCENARIOS
from exo_harness.metrics import METRIC_UNITS, run_metrics
from exo_harness.trace import read_trace_csv


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "result"
    res = C.run_compare(
        out,
        controllers=["nearest-level"],
        scenarios=["nominal", "no-grf"],
        seeds=2,
        jobs=1,
        figure_scenarios=["nominal"],
        progress=None,
    )
    return out, res


def test_compare_writes_the_documented_files(compared):
    out, res = compared
    assert {p.name for p in out.iterdir()} == {
        "summary.json",
        "summary.md",
        "summary.csv",
        "aggregate.json",
        "traces",
        "figures",
    }
    records = read_summary(out)
    assert isinstance(records, list) and len(records) == 4
    assert [(r["controller"], r["scenario"], r["seed"]) for r in records] == [
        ("nearest-level", "nominal", 0),
        ("nearest-level", "nominal", 1),
        ("nearest-level", "no-grf", 0),
        ("nearest-level", "no-grf", 1),
    ]
    for r in records:
        assert {"controller", "scenario", "seed", "gait", "metrics", "config"} <= set(r)
        assert set(r["metrics"]) == set(METRIC_UNITS)
        assert r["gait"] == "opensim_subject01"
        assert r["config"]["env"]["grf"] == SCENARIOS[r["scenario"]].env_kwargs()["grf"]
    traces = sorted(p.name for p in (out / "traces").iterdir())
    assert traces == [f"nearest-level__{s}__{k}.csv" for s in ("no-grf", "nominal") for k in (0, 1)]
    figs = {p.name for p in (out / "figures").iterdir()}
    for kind in R.FIGURE_KINDS:
        assert f"nearest-level__nominal__0__{kind}.png" in figs
        assert f"nearest-level__no-grf__0__{kind}.png" not in figs  # figures limited to nominal
    assert {"compare__nominal.png", "compare__metrics.png"} <= figs
    assert all((out / "figures" / f).stat().st_size > 5000 for f in figs)
    agg = read_aggregate(out)
    assert agg["units"]["e_pos_rms_deg"] == "deg" and len(agg["groups"]) == 2


def test_every_metric_recomputes_from_the_trace_csv(compared):
    out, _ = compared
    for r in read_summary(out):
        trace = read_trace_csv(out / "traces" / f"{r['controller']}__{r['scenario']}__{r['seed']}.csv")
        again = run_metrics(trace, episode_steps=r["config"]["env"]["n_steps_max"])
        for key, value in r["metrics"].items():
            if isinstance(value, list):
                assert again[key] == value
            else:
                assert again[key] == pytest.approx(value, rel=1e-12, abs=1e-9), key


def test_trace_columns_are_the_info_keys(compared):
    out, _ = compared
    with open(out / "traces" / "nearest-level__nominal__0.csv") as f:
        header = next(csv.reader(f))
    assert header[:3] == ["t", "shank_angle", "shank_angle_ref"]
    for name in (
        "pressures_0",
        "pressures_3",
        "grf_force_0",
        "valve_command_3",
        "valve_switches_0",
        "force_level",
        "n_force_switches",
        "energy_in",
        "decision_time_us",
        "decision_cpu_us",
    ):
        assert name in header


def test_tables_follow_the_thesis_layout_with_its_numbers(compared):
    out, res = compared
    md = (out / "summary.md").read_text()
    for text in (
        "## Table 5.1",
        "## Table 6.1",
        "## Table 6.2",
        "## Scenario no-grf",
        "thesis PD+FSA2",
        "thesis MPC",
        "| e_φ2,rms | ° |",
        "| E_in(end) | J |",
        "| n_F,sw(end) | - |",
        "max \\|e_φ2\\|",
    ):
        assert text in md, text
    # the thesis's Table 5.1 numbers sit beside ours
    row = next(line for line in md.splitlines() if line.startswith("| e_φ2,rms"))
    assert row.rstrip().endswith("| 1.32 | 0.63 |")
    # scenarios that did not run are left out (Table 6.1 right: no-torque-sensor)
    assert "no-torque-sensor" not in md
    # mean ± std (worst) over the two seeds
    g = next(a for a in res.aggregates if a["scenario"] == "nominal")
    mean, std, worst = (g[s]["e_pos_rms_deg"] for s in ("mean", "std", "worst"))
    assert f"{mean:.2f} ± {std:.2f} ({worst:.2f})" in row
    rows = read_summary_csv(out)
    t51 = [r for r in rows if r["table"] == "Table 5.1"]
    assert [r["metric"] for r in t51] == [k for k, _, _ in R.ROWS]
    e = next(r for r in t51 if r["metric"] == "e_pos_rms_deg")
    assert float(e["nearest-level__mean"]) == pytest.approx(mean, rel=1e-8)
    assert float(e["thesis_pd_fsa2"]) == 1.32 and float(e["thesis_mpc"]) == 0.63
    nsw = next(r for r in rows if r["table"] == "Table 5.1" and r["metric"] == "n_force_switches")
    assert float(nsw["thesis_pd_fsa2"]) == 52 and float(nsw["thesis_mpc"]) == 33


def test_thesis_numbers_are_the_published_ones():
    T = R.THESIS_RESULTS
    assert [
        T["nominal"]["PD"][k]
        for k in ("e_pos_rms_deg", "e_vel_rms_rad_s", "e_mgrf_rms_nm", "energy_in_j", "n_force_switches")
    ] == [1.32, 0.46, 18.89, 14.46, 52]
    assert [
        T["nominal"]["MPC"][k]
        for k in ("e_pos_rms_deg", "e_vel_rms_rad_s", "e_mgrf_rms_nm", "energy_in_j", "n_force_switches")
    ] == [0.63, 0.19, 11.76, 11.97, 33]
    assert (
        T["no-torque-sensor"]["PD"]["energy_in_j"] == 45.34 and T["no-torque-sensor"]["MPC"]["n_force_switches"] == 39
    )
    assert T["large-noise"]["PD"]["n_force_switches"] == 81 and T["large-noise"]["MPC"]["e_mgrf_rms_nm"] == 29.94
    assert R.thesis_family("pd-fsa2") == "PD" and R.thesis_family("mpc-de") == "MPC" and R.thesis_family("ppo") is None


def _small(out, **kw):
    return C.run_compare(
        out, controllers=["nearest-level"], scenarios=["no-grf"], seeds=1, jobs=1, figures=False, progress=None, **kw
    )


def test_refuses_a_non_empty_directory_unless_overwrite(tmp_path):
    out = tmp_path / "r"
    out.mkdir()  # an empty directory is fine
    _small(out)
    before = (out / "summary.json").read_text()
    with pytest.raises(FileExistsError, match="not empty"):
        _small(out)
    assert (out / "summary.json").read_text() == before
    (out / "stale.txt").write_text("old")
    _small(out, overwrite=True)
    assert not (out / "stale.txt").exists() and (out / "summary.json").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["r"]  # no staging or backup directories left


def test_an_interrupted_run_leaves_no_summary(tmp_path, monkeypatch):
    out = tmp_path / "r"

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    knee = E.profile("knee-exo")
    monkeypatch.setattr(knee, "summary_markdown", interrupted)  # after the traces, before the summaries
    with pytest.raises(KeyboardInterrupt):
        _small(out)
    assert list(tmp_path.iterdir()) == []
    # and an existing result stays as it was
    monkeypatch.undo()
    _small(out)
    monkeypatch.setattr(knee, "summary_markdown", interrupted)
    with pytest.raises(KeyboardInterrupt):
        _small(out, overwrite=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]
    assert read_summary(out)[0]["scenario"] == "no-grf"


def test_bad_arguments_fail_before_running(tmp_path):
    with pytest.raises(ValueError, match="unknown controller 'nope'"):
        C.run_compare(tmp_path / "a", controllers=["nope"], progress=None)
    with pytest.raises(ValueError, match="unknown scenario"):
        C.run_compare(tmp_path / "a", controllers=["nearest-level"], scenarios=["mars"], progress=None)
    with pytest.raises(ValueError, match="no shipped gait"):
        C.run_compare(tmp_path / "a", controllers=["nearest-level"], gait="nowhere", seeds=1, progress=None)
    with pytest.raises(ValueError, match="parameters given for controller 'pd-fsa2'"):
        C.run_compare(
            tmp_path / "a",
            controllers=["nearest-level"],
            seeds=1,
            progress=None,
            controller_params={"pd-fsa2": {"kp": 1.0}},
        )
    with pytest.raises(ValueError, match="parameters of controller 'nearest-level' must be a mapping"):
        C.run_compare(
            tmp_path / "a",
            controllers=["nearest-level"],
            seeds=1,
            progress=None,
            controller_params={"nearest-level": 3},
        )
    assert not (tmp_path / "a").exists()


def test_cli_compare_and_its_errors(tmp_path, capsys):
    out = tmp_path / "c"
    argv = [
        "compare",
        "--controllers",
        "nearest-level",
        "--scenarios",
        "no-grf",
        "--seeds",
        "1",
        "--jobs",
        "1",
        "--no-figures",
        "--out",
        str(out),
    ]
    assert cli.main(argv) == 0
    assert "wrote" in capsys.readouterr().out
    assert cli.main(argv) == 2
    assert "not empty" in capsys.readouterr().err
    assert cli.main(argv[:-2] + ["--out", str(tmp_path / "d"), "--controllers", "nope"]) == 2
    assert "unknown controller 'nope'" in capsys.readouterr().err
    assert cli.main(argv[:-2] + ["--out", str(tmp_path / "d"), "--policy", str(tmp_path)]) == 2
    assert "--policy sets the policy of the 'ppo' controller" in capsys.readouterr().err


def test_add_subcommands_registers_compare_and_sweep():
    p = argparse.ArgumentParser(prog="exo")
    cli_eval.add_subcommands(p.add_subparsers(dest="command", required=True))
    a = p.parse_args(["compare", "--out", "x"])
    assert a.controllers is None and a.scenarios is None and a.seeds is None and a.jobs is None and not a.quick
    a = p.parse_args(["compare", "--controllers", "pd-fsa2,mpc-brute", "--quick", "--out", "x"])
    assert cli_eval._names(a.controllers) == ["pd-fsa2", "mpc-brute"] and a.quick
    a = p.parse_args(["sweep", "fsa", "horizon", "--out", "y"])
    assert a.studies == ["fsa", "horizon"] and a.func is cli_eval._cmd_sweep


# ------------------------------------------------------------------------------ sweeps
def test_studies_cover_the_thesis_figures_with_valid_parameters():
    studies = SW.build_studies()
    assert set(studies) == {
        "fsa",
        "horizon",
        "sample-time",
        "weight-ratio",
        "switch-weight",
        "de-iterations",
        "brute-time",
        "long-horizon",
        "long-switch-weight",
        "long-rate-weight",
    }
    assert {studies[n].scenario for n in studies if n.startswith("long-")} == {"nominal"}
    assert {studies[n].scenario for n in studies if not n.startswith("long-")} == {SW.TUNING_SCENARIO}
    from exo_harness.harness import make_controller

    for study in studies.values():
        for p in study.points:
            make_controller(p.controller, **p.params)  # the parameter names exist
    h = studies["horizon"]
    assert sorted({p.x for p in h.points if p.controller == "mpc-de"}) == [1, 2, 3, 4, 5]
    assert all(p.env["preview_steps"] == p.params["horizon"] for p in h.points)
    assert [p.x for p in studies["brute-time"].points] == list(range(1, 9))
    assert {p.env["dt"] for p in studies["sample-time"].points} >= {0.005, 0.01, 0.02}
    quick = SW.build_studies(quick=True)
    for s in quick.values():
        for series in {p.series for p in s.points}:
            assert len([p for p in s.points if p.series == series and p.x is not None]) <= 3, (s.name, series)


def tiny_study() -> SW.Study:
    """A two-point sweep of a PD gain on the nearest-level controller (fast)."""
    return SW.Study(
        "kp",
        "-",
        "PD gain (test)",
        "K_P [N·m/rad]",
        tuple(SW.SweepPoint("nearest-level", "nearest-level", kp, {"kp_nm_rad": kp}) for kp in (50.0, 150.0)),
        ("e_pos_rms_deg", "energy_in_j", "valve_switches"),
    )


def test_sweep_writes_csv_png_and_json(tmp_path, monkeypatch):
    tiny = tiny_study()
    monkeypatch.setattr(SW, "build_studies", lambda quick=False: {"kp": tiny})
    out = tmp_path / "s"
    res = SW.run_sweep(out, seeds=2, jobs=1, progress=None)
    assert sorted(p.name for p in out.iterdir()) == ["kp.csv", "kp.png", "sweep.json"]
    with open(out / "kp.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(float(r["x"]), int(r["seed"])) for r in rows] == [(50.0, 0), (50.0, 1), (150.0, 0), (150.0, 1)]
    rec = res.outcomes["kp"][2].record
    assert float(rows[2]["e_pos_rms_deg"]) == pytest.approx(rec["metrics"]["e_pos_rms_deg"], rel=1e-8)
    assert int(rows[2]["valve_switches_D"]) == rec["metrics"]["valve_switches"][3]
    assert rec["config"]["controller_params"] == {"kp_nm_rad": 150.0} and rec["scenario"] == "no-grf"
    # the gain matters: a stiffer PD tracks better
    e = {float(r["x"]): [] for r in rows}
    for r in rows:
        e[float(r["x"])].append(float(r["e_pos_rms_deg"]))
    assert np.mean(e[150.0]) < np.mean(e[50.0])
    assert json.loads((out / "sweep.json").read_text())["settings"]["scenario"] == "no-grf"
    with pytest.raises(ValueError, match="unknown sweep study 'nope'"):
        SW.run_sweep(tmp_path / "t", studies=["nope"], progress=None)


def test_rails_reach_every_run_and_the_summary(tmp_path, capsys):
    res = _small(tmp_path / "r3", rails=3)
    rec = res.records[0]
    assert rec["config"]["env"]["pressure_rails"] == 3 and rec["config"]["env"]["n_rails"] == 3
    trace = read_trace_csv(tmp_path / "r3" / "traces" / "nearest-level__no-grf__0.csv")
    valves = np.stack([trace[f"valve_command_{i}"] for i in range(4)])
    assert valves.max() == 2  # rail index 2 exists only with three rails
    # the chambers start at their commanded rails; the middle rail sits half-way between the 1 atm
    # tank and the 200 bar supply (configs/hydraulics/default.yaml)
    rails_pa = {0: 101325.0, 1: (101325.0 + 200e5) / 2, 2: 200e5}
    assert [trace[f"pressures_{i}"][0] for i in range(4)] == pytest.approx([rails_pa[int(v)] for v in valves[:, 0]])
    assert "3 pressure rails" in (tmp_path / "r3" / "summary.md").read_text()
    agg = read_aggregate(tmp_path / "r3")
    assert agg["settings"]["pressure_rails"] == 3
    assert "pressure rails" not in (_small(tmp_path / "r2").out / "summary.md").read_text()
    argv = [
        "compare",
        "--controllers",
        "nearest-level",
        "--scenarios",
        "no-grf",
        "--seeds",
        "1",
        "--jobs",
        "1",
        "--no-figures",
        "--rails",
        "9",
        "--out",
        str(tmp_path / "bad"),
    ]
    assert cli.main(argv) == 2
    assert "--rails: pressure_rails must be an integer in [2, 6], got 9" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()
