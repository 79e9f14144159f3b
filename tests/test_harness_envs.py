"""One harness for both environments: the environment package stands alone, controllers come
from the registry (entry points, ``module:attribute``), ``exo compare --env med-swing``."""

from __future__ import annotations

import ast
import importlib.metadata
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from compare_outputs import COMPARE_FILES, read_aggregate, read_summary, read_summary_csv

from exo_harness import registry as R
from exo_harness.cli import main
from exo_harness.harness import make_specs
from exo_harness.med_swing import MED_SCENARIOS, med_metrics
from exo_harness.metrics import aggregate

ROOT = Path(__file__).resolve().parents[1]
HARNESS_SIDE = ("baselines", "agents", "exo_harness")


# ------------------------------------------------------------------------------ controllers of a user
class HalfTorque:
    """An outside MedSwing controller: half the upper torque limit, all swing."""

    envs = ("med-swing",)

    def reset(self, seed, description):
        assert description.env_id == "exo_env/MedSwing-v0"
        self.u = 0.5 * float(description.action_space.high[0])

    def act(self, obs):
        return np.array([self.u], dtype=np.float32)


class ConstantValves:
    """An outside knee-exo controller: one fixed valve command (chambers A, B, C, D)."""

    def reset(self, seed, description):
        assert description.env_id == "exo_env/KneeExo-v0"
        assert description.action_space.shape == (4,)

    def act(self, obs):
        return np.array([0, 1, 1, 0])


def my_entries():
    """What a user's package returns from its ``exo_harness.controllers`` entry point."""
    return [{"name": "half-torque", "entry_point": f"{__name__}:HalfTorque", "envs": ["med-swing"]}]


# ------------------------------------------------------------------------------ the import graph
def _imported_modules(path: Path) -> list[tuple[int, str]]:
    """Every module an ``import`` or ``from`` statement anywhere in the file names (also those
    inside functions), and every constant string given to ``importlib.import_module``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.append((node.lineno, node.module))
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) in (
            "import_module",
            "__import__",
        ):
            if node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str):
                out.append((node.lineno, node.args[0].value))
    return out


def test_the_environment_package_imports_no_harness_and_no_controllers():
    files = sorted((ROOT / "exo_env").rglob("*.py"))
    assert len(files) > 40
    arrows = [
        f"{f.relative_to(ROOT)}:{line}: {mod}"
        for f in files
        for line, mod in _imported_modules(f)
        if mod.partition(".")[0] in HARNESS_SIDE
    ]
    assert arrows == []


def test_the_import_scan_sees_function_level_imports(tmp_path):
    p = tmp_path / "m.py"
    p.write_text("def f():\n    from baselines.registry import CONTROLLERS\n    import agents.ppo\n")
    assert [m for _, m in _imported_modules(p)] == ["baselines.registry", "agents.ppo"]


BLOCKED = """
import sys
for name in ("baselines", "agents", "exo_harness"):
    sys.modules[name] = None  # any import of them raises ImportError
import gymnasium as gym
import numpy as np
import exo_env
from gymnasium.utils.env_checker import check_env
ACTIONS = (("exo_env/KneeExo-v0", np.array([0, 1, 1, 0])), ("exo_env/MedSwing-v0", np.array([1.0], np.float32)))
for env_id, action in ACTIONS:
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=0)
    for _ in range(5):
        obs, r, term, trunc, info = env.step(action)
        assert np.all(np.isfinite(obs)) and np.isfinite(r)
    print(env_id, "ok")
from exo_env.vector import KneeExoVectorEnv
v = KneeExoVectorEnv(num_envs=2)
v.reset(seed=0)
v.step(np.zeros((2, 4), dtype=np.int64))
print("vector ok")
"""


def test_both_environments_work_with_the_harness_and_controllers_absent():
    res = subprocess.run([sys.executable, "-c", BLOCKED], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.split("\n")[:3] == ["exo_env/KneeExo-v0 ok", "exo_env/MedSwing-v0 ok", "vector ok"]


# ------------------------------------------------------------------------------ the registry
LISTING = """
import sys
from exo_harness import registry as R
names = {env: R.controller_names(env) for env in R.ENV_IDS}
loaded = sorted(m for m in sys.modules if m.startswith(("baselines.", "agents.")))
print(names)
print(loaded)
"""


def test_listing_the_controllers_imports_none_of_them():
    res = subprocess.run([sys.executable, "-c", LISTING], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    names_line, loaded_line = res.stdout.strip().split("\n")[-2:]
    names = eval(names_line)  # noqa: S307 - our own subprocess's repr of a dict of lists
    assert {"pd-fsa1", "pd-fsa2", "mpc-brute", "mpc-de", "mpc-long", "nearest-level"} <= set(names["knee-exo"])
    assert {"zero", "max", "pd-swing", "parabolic", "mld-l0"} <= set(names["med-swing"])
    # only the small registration modules: no controller implementation (mpc, pd_fsa, med.*)
    assert set(eval(loaded_line)) <= {
        "baselines.base",
        "baselines.registry",
        "baselines.med_registry",
        "agents.registry",
    }


def test_med_registry_names_every_med_controller():
    from baselines.med import MED_CONTROLLERS
    from baselines.med_registry import MED_ENTRY_POINTS

    assert set(MED_ENTRY_POINTS) == set(MED_CONTROLLERS)
    for name, factory in MED_CONTROLLERS.items():
        assert R.resolve(name, "med-swing") is factory


def test_defaults_unknown_names_and_outside_controllers():
    assert "nearest-level" not in R.default_controllers("knee-exo")  # on request only
    assert "nearest-level" in R.controller_names("knee-exo")
    with pytest.raises(ValueError, match="unknown controller 'zero' for 'knee-exo' .*registered for med-swing"):
        R.resolve("zero", "knee-exo")
    with pytest.raises(ValueError, match="unknown environment 'moon'"):
        R.resolve("zero", "moon")
    assert R.resolve(f"{__name__}:HalfTorque", "med-swing") is HalfTorque
    with pytest.raises(ValueError, match="supports the environments \\['med-swing'\\], not 'knee-exo'"):
        R.resolve(f"{__name__}:HalfTorque", "knee-exo")
    with pytest.raises(ValueError, match="has no attribute 'Nope'"):
        R.resolve(f"{__name__}:Nope", "med-swing")
    with pytest.raises(ValueError, match="cannot import module 'no_such_pkg.mod'"):
        R.resolve("no_such_pkg.mod:X", "med-swing")
    with pytest.raises(ValueError, match="envs must be among"):
        R.ControllerEntry("x", "a:b", ("mars",))


def test_a_package_registers_through_its_entry_point(monkeypatch):
    ep = importlib.metadata.EntryPoint("mypkg", f"{__name__}:my_entries", R.ENTRY_POINT_GROUP)
    real = importlib.metadata.entry_points

    def entry_points(group=None, **kw):
        found = list(real(group=group, **kw)) if group else []
        return found + [ep] if group == R.ENTRY_POINT_GROUP else real(group=group, **kw)

    monkeypatch.setattr(R.importlib.metadata, "entry_points", entry_points)
    R.reload()
    try:
        assert "half-torque" in R.default_controllers("med-swing")
        assert R.resolve("half-torque", "med-swing") is HalfTorque
        assert "half-torque" not in R.controller_names("knee-exo")
        ep = importlib.metadata.EntryPoint("broken", f"{__name__}:broken_entries", R.ENTRY_POINT_GROUP)
        R.reload()
        with pytest.raises(ValueError, match="entry point broken = .*bad controller entry.*colour"):
            R.controller_names("med-swing")
    finally:
        R.reload()


def broken_entries():
    return [{"name": "x", "entry_point": "a:b", "envs": ["med-swing"], "colour": "red"}]


# ------------------------------------------------------------------------------ scenarios, metrics
def test_med_scenarios_expand_into_their_parameter_points():
    specs = make_specs(["zero"], ["nominal", "reference-sweep", "slope", "disturbance-torque"], [3], env="med-swing")
    assert len(specs) == 1 + 9 + 2 + 8
    sweep = [s for s in specs if s.scenario.name == "reference-sweep"]
    assert [s.env_kwargs()["z_ref"] for s in sweep] == pytest.approx(np.arange(0.5, 1.31, 0.1))
    assert sweep[0].tag == "zero__reference-sweep__z_ref-0.50__3"
    slopes = sorted(s.env_kwargs()["slope_rad"] for s in specs if s.scenario.name == "slope")
    assert slopes == pytest.approx([-math.radians(3), math.radians(3)])
    dist = [s.env_kwargs()["disturbance"] for s in specs if s.scenario.name == "disturbance-torque"]
    assert {(d["segment"], d["amplitude"]) for d in dist} == {
        (seg, a) for seg in ("swing_leg", "stance_leg") for a in (-50, -25, 25, 50)
    }
    assert all(d["onset_s"] == 0.0 and d["duration_s"] == 0.01 for d in dist)
    with pytest.raises(ValueError, match="unknown scenario 'no-grf' for med-swing"):
        make_specs(["zero"], ["no-grf"], [0], env="med-swing")
    with pytest.raises(ValueError, match="n_cycles"):
        make_specs(["zero"], ["nominal"], [0], env="med-swing", n_cycles=2)


def test_mismatch_target_sits_at_the_plants_reach_fraction():
    from exo_env.med.env import MedSwingEnv

    (spec,) = make_specs(["zero"], ["mismatch-opensim"], [0], env="med-swing")
    kw = spec.env_kwargs()
    z_ref = kw["z_ref"]
    env = MedSwingEnv(cgb="opensim_subject01_landing")  # the plant, under constant torques by hand
    landings = []
    for u in (0.0, 5.0):
        env.reset(seed=0)
        while True:
            _, _, term, _, info = env.step(np.array([u], np.float32))
            if term:
                landings.append(info["z_hs"])
                break
    assert z_ref == pytest.approx(landings[0] + 0.553 * (landings[1] - landings[0]), abs=1e-12)
    # the controllers are told the thesis's Table II model, not the plant
    d = MedSwingEnv(**kw).describe()
    assert d.cgb == MedSwingEnv().cgb and d.cgb != env.cgb


def test_med_metrics_on_a_hand_made_trace():
    # three steps of 10 ms at u = 2, 4, 0 N·m, heel strike at t_hs = 0.025 s, z_hs = 0.705 m
    nan = math.nan
    trace = {
        "t": np.array([0.0, 0.01, 0.02, 0.025]),
        "z": np.array([-0.5, -0.1, 0.4, 0.705]),
        "z_ref": np.full(4, 0.7),
        "torque": np.array([0.0, 2.0, 4.0, 0.0]),
        "momentum_used": np.array([0.0, 0.02, 0.06, 0.06]),
        "torque_sq_integral": np.array([0.0, 0.04, 0.2, 0.2]),
        "med_work": np.array([0.0, 0.1, 0.3, 0.3]),
        "z_hs": np.array([nan, nan, nan, 0.705]),
        "t_hs": np.array([nan, nan, nan, 0.025]),
        "decision_time_us": np.array([nan, 30.0, 10.0, 20.0]),
        "decision_cpu_us": np.array([nan, 25.0, 9.0, 19.0]),
    }
    m = med_metrics(trace, z_uncontrolled=0.455)
    assert m["error_m"] == pytest.approx(0.005) and m["abs_error_m"] == pytest.approx(0.005)
    assert m["success"] == 1
    assert m["reach_fraction"] == pytest.approx((0.705 - 0.455) / (0.7 - 0.455))
    assert (m["t_hs_s"], m["momentum_nms"], m["torque_sq_integral_n2m2s"]) == (0.025, 0.06, 0.2)
    assert (m["peak_torque_nm"], m["med_work_j"]) == (4.0, 0.3)
    assert (m["decision_time_us_mean"], m["decision_time_us_max"], m["decision_time_us_first"]) == (20.0, 30.0, 30.0)
    assert "cmg_min_abs_cos_gimbal" not in m
    assert m["step_length_error_m"] is None and m["min_foot_height_m"] is None  # no recorded step, no state
    # the prosthesis measures: against a recorded step of 0.68 m in 0.03 s; the swing foot's height
    # L (cos θ1 − cos θ2) at the two inner rows: cos 0.1 − cos 0.3 = 0.0454, cos 0.2 − cos 0.2 = 0
    states = {"x_0": np.array([-0.2, 0.1, 0.2, 0.35]), "x_1": np.array([0.4, 0.3, 0.2, -0.35])}
    pm = med_metrics({**trace, **states}, 0.455, recorded_step=(0.68, 0.03), leg_length_m=2.0)
    assert pm["step_length_error_m"] == pytest.approx(0.025) and pm["step_time_error_s"] == pytest.approx(-0.005)
    assert pm["min_foot_height_m"] == pytest.approx(0.0)  # the legs side by side: the kneeless foot at the ground
    # the stance leg past the swing leg's angle: the kneeless foot below the ground (a scuff)
    pm = med_metrics({**trace, **states, "x_0": np.array([-0.2, 0.1, 0.25, 0.35])}, 0.455, leg_length_m=2.0)
    assert pm["min_foot_height_m"] == pytest.approx(2.0 * (math.cos(0.25) - math.cos(0.2)))
    assert pm["min_foot_height_m"] < 0.0
    miss = med_metrics({**trace, "z_hs": trace["z_hs"] + 0.02}, z_uncontrolled=0.455)
    assert miss["success"] == 0 and miss["error_m"] == pytest.approx(0.025)
    fell = med_metrics({k: v for k, v in trace.items() if k not in ("z_hs", "t_hs")}, z_uncontrolled=None)
    assert fell["success"] == 0 and fell["error_m"] is None and fell["reach_fraction"] is None
    cmg = med_metrics(
        {
            **trace,
            "gimbal_angle": np.array([0.0, 0.5, 1.0, 1.2]),
            "momentum_remaining": np.array([4.0, 3.0, 2.0, 1.5]),
            "action_clipped": np.array([0.0, 1.0, 0.0, 1.0]),
            "gimbal_rate": np.array([0.0, 50.0, -80.0, 20.0]),
        },
        0.455,
    )
    assert cmg["cmg_peak_gimbal_rate_rad_s"] == 80.0
    assert cmg["cmg_min_abs_cos_gimbal"] == pytest.approx(math.cos(1.2))
    assert cmg["cmg_momentum_remaining_nms"] == 1.5
    assert cmg["cmg_saturation_fraction"] == pytest.approx(2 / 3)


def test_worst_case_rules():
    recs = [
        {"controller": "c", "scenario": "s", "gait": "g", "metrics": {"success": s, "error_m": e, "reach_fraction": r}}
        for s, e, r in ((1, 0.002, 0.9), (0, -0.03, 1.05), (1, 0.01, 0.7))
    ]
    (g,) = aggregate(
        recs,
        metrics=("success", "error_m", "reach_fraction"),
        worst_rule={"success": "min", "error_m": "absmax", "reach_fraction": "absdev1"},
    )
    assert g["mean"]["success"] == pytest.approx(2 / 3)  # the success rate
    assert (g["worst"]["success"], g["worst"]["error_m"], g["worst"]["reach_fraction"]) == (0.0, -0.03, 0.7)
    with pytest.raises(ValueError, match="unknown worst-case rule"):
        aggregate(recs, metrics=("success",), worst_rule={"success": "median"})


def test_every_med_scenario_builds_its_environment():
    from exo_env.med.env import MedSwingEnv

    assert {"nominal", "reference-sweep", "mismatch-opensim", "mismatch-random", "noise", "slope", "cmg"} <= set(
        MED_SCENARIOS
    )
    assert {"disturbance-torque", "disturbance-push", "gait"} <= set(MED_SCENARIOS)
    for spec in make_specs(["zero"], list(MED_SCENARIOS), [0], env="med-swing"):
        env = MedSwingEnv(**spec.env_kwargs())
        obs, _ = env.reset(seed=0)
        assert np.all(np.isfinite(obs))


# ------------------------------------------------------------------------------ exo compare end to end
@pytest.fixture(scope="module")
def med_quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("med") / "cmp"
    argv = ["compare", "--env", "med-swing", "--controllers", "zero", "max", "--quick", "--jobs", "1"]
    assert main(argv + ["--scenarios", *MED_SCENARIOS, "--out", str(out)]) == 0
    return out


def test_med_quick_runs_the_demos_scenarios(tmp_path):
    from exo_harness.envs import profile

    out = tmp_path / "q"
    argv = ["compare", "--env", "med-swing", "--controllers", "zero", "--quick", "--jobs", "1", "--no-figures"]
    assert main(argv + ["--out", str(out)]) == 0
    quick = profile("med-swing").quick_scenarios
    assert {r["scenario"] for r in read_summary(out)} == set(quick) and len(quick) < len(MED_SCENARIOS)


def test_med_quick_controllers_are_registered_ones():
    # the demo's subset names registered controllers only (a typo would silently drop one)
    from exo_harness.envs import profile
    from exo_harness.harness import registered_controllers

    quick = profile("med-swing").quick_controllers
    registered = set(registered_controllers("med-swing"))
    assert quick and set(quick) <= registered and len(quick) < len(registered)
    assert {"parabolic", "mld-l0-landing", "nmpc-event-landing", "mld-thesis-l0", "nmpc-thesis"} <= set(quick)


def test_med_compare_writes_the_knee_exo_layout(med_quick):
    out = med_quick
    assert {p.name for p in out.iterdir()} == COMPARE_FILES
    records = read_summary(out)
    n_points = sum(max(1, len(s.points)) for s in MED_SCENARIOS.values())
    assert len(records) == 2 * n_points
    assert sorted(p.name for p in (out / "traces").iterdir()) == sorted(
        f"{r['controller']}__{r['scenario']}__{r['label'] + '__' if r.get('label') else ''}0.csv" for r in records
    )
    figs = {p.name for p in (out / "figures").iterdir()}
    assert {"compare__metrics.png", "compare__nominal.png", "zero__nominal__0__swing.png"} <= figs
    agg = read_aggregate(out)
    assert agg["settings"]["env"] == "med-swing" and agg["units"]["abs_error_m"] == "m"
    rows = read_summary_csv(out)
    assert {r["scenario"] for r in rows} == set(MED_SCENARIOS)
    assert "success" in {r["metric"] for r in rows}
    md = (out / "summary.md").read_text()
    assert "MedSwing-v0" in md and "## Scenario `reference-sweep`" in md


def test_med_compare_numbers(med_quick):
    by = {(r["controller"], r["scenario"], r.get("label", "")): r for r in read_summary(med_quick)}
    zero, top = by[("zero", "nominal", "")]["metrics"], by[("max", "nominal", "")]["metrics"]
    # the thesis's constant-torque baselines (H5, H6) within ±2 mm
    assert abs(zero["z_hs_m"] - 0.4535) <= 2e-3 and abs(top["z_hs_m"] - 1.3695) <= 2e-3
    assert zero["momentum_nms"] == 0.0 and zero["reach_fraction"] == 0.0 and zero["success"] == 0
    # u ≡ 5 N·m until heel strike: ∫u dt = 5 t_hs and ∫u² dt = 25 t_hs (to the event-located step)
    assert top["momentum_nms"] == pytest.approx(5.0 * top["t_hs_s"], rel=1e-6)
    assert top["torque_sq_integral_n2m2s"] == pytest.approx(25.0 * top["t_hs_s"], rel=1e-6)
    assert top["peak_torque_nm"] == 5.0 and top["z_hs_uncontrolled_m"] == zero["z_hs_m"]
    # mismatch-opensim: z_ref at 55.3 % of the plant's reach, so the constant torques bracket it
    mz, mm = by[("zero", "mismatch-opensim", "")], by[("max", "mismatch-opensim", "")]
    z_ref = mz["config"]["env"]["z_ref"]
    assert mz["metrics"]["z_hs_m"] < z_ref < mm["metrics"]["z_hs_m"]
    assert (z_ref - mz["metrics"]["z_hs_m"]) / (mm["metrics"]["z_hs_m"] - mz["metrics"]["z_hs_m"]) == pytest.approx(
        0.553
    )
    assert mm["metrics"]["reach_fraction"] == pytest.approx(1 / 0.553)
    cmg = by[("max", "cmg", "")]["metrics"]
    assert 0.0 <= cmg["cmg_min_abs_cos_gimbal"] <= 1.0 and 0.0 <= cmg["cmg_saturation_fraction"] <= 1.0
    groups = {(g["controller"], g["scenario"]): g for g in read_aggregate(med_quick)["groups"]}
    assert groups[("max", "reference-sweep")]["n_runs"] == 9
    # the max-torque landing hits no reference of the sweep within 1 cm: a success rate of 0
    assert groups[("max", "reference-sweep")]["mean"]["success"] == 0.0


def test_an_outside_controller_runs_through_exo_compare(tmp_path, capsys):
    out = tmp_path / "mine"
    name = f"{__name__}:HalfTorque"
    argv = ["compare", "--env", "med-swing", "--controllers", name, "zero", "--scenarios", "nominal"]
    assert main(argv + ["--seeds", "2", "--no-figures", "--jobs", "1", "--out", str(out)]) == 0
    records = read_summary(out)
    assert [r["controller"] for r in records] == [name, name, "zero", "zero"]
    mine = records[0]["metrics"]
    assert mine["peak_torque_nm"] == 2.5 and mine["momentum_nms"] == pytest.approx(2.5 * mine["t_hs_s"], rel=1e-6)
    assert records[0]["metrics"]["z_hs_m"] > records[2]["metrics"]["z_hs_m"]  # torque lengthens the step
    assert (out / "traces" / f"{__name__}.HalfTorque__nominal__0.csv").is_file()


def test_an_outside_knee_exo_controller_in_a_fresh_process(tmp_path):
    out = tmp_path / "knee"
    code = (
        "import sys; from exo_harness.cli import main; sys.exit(main(['compare', '--controllers', "
        f"'{__name__}:ConstantValves', '--scenarios', 'no-grf', '--seeds', '1', '--no-figures', '--jobs', '1', "
        f"'--out', {str(out)!r}]))"
    )
    # this tree's sources first (the current directory), then this test file's module
    paths = os.pathsep.join(filter(None, [str(ROOT / "tests"), os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "PYTHONPATH": paths}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    (rec,) = read_summary(out)
    assert rec["controller"] == f"{__name__}:ConstantValves" and rec["scenario"] == "no-grf"
    assert rec["metrics"]["n_force_switches"] == 0  # one valve command for the whole cycle


def test_knee_only_options_are_refused_for_med(tmp_path, capsys):
    argv = ["compare", "--env", "med-swing", "--rails", "3", "--out", str(tmp_path / "x")]
    assert main(argv) == 2
    assert "--rails: knee-exo option(s), not for --env med-swing" in capsys.readouterr().err


def test_mismatch_random_draws_plants_whose_target_a_constant_torque_reaches():
    """mismatch-random: the plant is drawn in the Table I bounds (total mass fixed), by seed, and
    its target lies between the landings of two constant torques, simulated here step by step."""
    from exo_env.med.env import MedSwingEnv
    from exo_env.med.params import load_cgb, table1_bounds

    def kwargs(seed):
        (spec,) = make_specs(["zero"], ["mismatch-random"], [seed], env="med-swing")
        return spec.env_kwargs()

    nominal, bounds = load_cgb("kreuk2021_table2"), table1_bounds(load_cgb("kreuk2021_initial_guess"))
    kw = kwargs(3)
    plant = kw["cgb"]
    assert kw["model_cgb"] == "kreuk2021_table2"  # the controllers keep the nominal model
    assert 2 * plant.leg_mass_kg + plant.hip_mass_kg == pytest.approx(nominal.total_mass_kg)
    for key in ("a_m", "phi1_rad", "phi2_rad"):
        lo, hi = bounds[key]
        assert lo <= getattr(plant, key) <= hi, key
    assert kwargs(3)["cgb"] == plant and kwargs(4)["cgb"] != plant  # by seed

    env = MedSwingEnv(**kw)
    landings = []
    for u in np.linspace(0.0, 5.0, 11):
        env.reset(seed=3)
        while True:
            _, _, term, trunc, info = env.step(np.array([u], dtype=np.float32))
            if term or trunc:
                break
        if info["terminated_by"] == "heel_strike":
            landings.append(info["z_hs"])
    assert len(landings) >= 2
    assert min(landings) - 0.02 <= kw["z_ref"] <= max(landings) + 0.02  # 21 torques in the code, 11 here


def test_the_walkers_own_cgb_replaces_table_two_wherever_a_scenario_uses_it():
    """``--cgb walker`` (carried as the ``cgb_basis`` override): the plant is the walker's fit
    where the scenario keeps Table II, and so is the controllers' model where the scenario gives
    them Table II; a scenario's own plant (the OpenSim fit) and a drawn plant stay theirs."""
    from exo_env.gait import load_gait
    from exo_env.med.env import MedSwingEnv, walker_cgb
    from exo_harness.med_swing import CGB_OPTION, with_cgb

    fit = walker_cgb(load_gait("sm2019_2014004_c4"))
    options = {CGB_OPTION: "walker"}
    for name, plant_is_fit in (("nominal", True), ("noise", True), ("mismatch-opensim", False)):
        # (a z_ref of its own: the OpenSim fit's reach-fraction target is no part of this check)
        overrides = {**options, "z_ref": 0.7}
        (spec,) = make_specs(["zero"], [name], [0], gait="sm2019_2014004_c4", env="med-swing", env_overrides=overrides)
        kwargs = spec.env_kwargs()
        assert CGB_OPTION not in kwargs
        env = MedSwingEnv(**kwargs)
        assert (env.cgb == fit) == plant_is_fit, name
        assert env.describe().cgb == fit, name  # the controllers' model: the walker's in every case
    (drawn,) = make_specs(
        ["zero"], ["mismatch-random"], [3], gait="sm2019_2014004_c4", env="med-swing", env_overrides=options
    )
    kwargs = drawn.env_kwargs()
    assert kwargs["cgb"] != "walker" and kwargs["model_cgb"] == "walker"
    # the thesis's fixed 0.7 m sits at NOMINAL_REACH_FRACTION of the Table II walker's reach; on a
    # walker's own CGB a scenario with that fixed target aims at the same fraction of its reach
    from exo_harness.med_swing import NOMINAL_REACH_FRACTION, reachable_range

    z0, z1 = reachable_range({"gait": "opensim_subject01"}, 0)
    assert (0.7 - z0) / (z1 - z0) == pytest.approx(NOMINAL_REACH_FRACTION, abs=1e-4)
    w0, w1 = reachable_range({"gait": "sm2019_2014004_c4", "cgb": "walker"}, 0)
    (nominal,) = make_specs(
        ["zero"], ["nominal"], [0], gait="sm2019_2014004_c4", env="med-swing", env_overrides=options
    )
    assert nominal.env_kwargs()["z_ref"] == pytest.approx(w0 + NOMINAL_REACH_FRACTION * (w1 - w0))
    assert w0 > 0.7  # the thesis's target lies below this walker's landing without torque
    (table2,) = make_specs(["zero"], ["nominal"], [0], gait="sm2019_2014004_c4", env="med-swing")
    assert "z_ref" not in table2.env_kwargs()  # Table II keeps the thesis's 0.7 m
    assert with_cgb({"model_cgb": "kreuk2021_table2"}, "table2") == {"model_cgb": "kreuk2021_table2"}
    with pytest.raises(ValueError, match="cgb: expected one of table2, walker"):
        with_cgb({}, "mine")


def test_a_walker_named_by_gait_is_simulated_as_itself_and_the_scenarios_it_cannot_build_are_said(tmp_path, capsys):
    """``exo compare --env med-swing --gait NAME`` uses the walker's own CGB unless ``--cgb table2``,
    and runs the default scenarios that can be built on that walker, naming the others and why
    (here: the gait-driven plant without a gait-plant configuration for this walker, and the
    OpenSim fit that no constant torque lands from this toe-off); a named scenario that cannot be
    built still fails; --cgb is refused for the knee exoskeleton."""
    from exo_harness.harness import unavailable_scenarios
    from exo_harness.med_swing import CGB_OPTION

    left_out = unavailable_scenarios(["nominal", "gait", "mismatch-opensim"], "sm2019_2015007_c4", "med-swing")
    assert set(left_out) == {"gait", "mismatch-opensim"}
    assert "no gait-plant configuration" in left_out["gait"] and "no reachable range" in left_out["mismatch-opensim"]
    assert unavailable_scenarios(["nominal", "gait"], "opensim_subject01", "med-swing") == {}
    assert unavailable_scenarios(["nominal"], "sm2019_2015007_c4", "med-swing", {CGB_OPTION: "walker"}) == {}
    out = tmp_path / "w"
    argv = ["compare", "--env", "med-swing", "--gait", "sm2019_2015007_c4", "--controllers", "zero", "--seeds", "1"]
    assert main(argv + ["--jobs", "1", "--no-figures", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "scenario 'gait' left out on gait 'sm2019_2015007_c4'" in err and "'mismatch-opensim' left out" in err
    records = read_summary(out)
    assert {r["scenario"] for r in records} == set(MED_SCENARIOS) - {"gait", "mismatch-opensim"} - {
        "reference-sweep-coarse",
        "walker",
        "walker-sweep",
    }
    assert all(r["config"]["env"]["cgb"] != "kreuk2021_table2" for r in records)
    assert "`cgb_basis` = walker" in (out / "summary.md").read_text()
    table2 = tmp_path / "t"
    assert (
        main(argv + ["--cgb", "table2", "--scenarios", "nominal", "--jobs", "1", "--no-figures", "--out", str(table2)])
        == 0
    )
    (rec,) = read_summary(table2)
    assert rec["config"]["env"].get("cgb", "kreuk2021_table2") == "kreuk2021_table2"
    assert main(argv + ["--scenarios", "gait", "--jobs", "1", "--no-figures", "--out", str(tmp_path / "g")]) == 2
    assert main(["compare", "--cgb", "walker", "--out", str(tmp_path / "k")]) == 2
    assert "--cgb: a med-swing option" in capsys.readouterr().err


def test_a_gait_without_a_fitted_cgb_stays_on_table_two_and_says_so(tmp_path, capsys):
    """A user's own gait without ``cgb_params`` in its sidecar (before ``exo fit-cgb``): ``--gait``
    alone runs it on the thesis's Table II walker and says why; ``--cgb walker`` asks for the fit."""
    from gait_variants import copy_without_fits

    mine = copy_without_fits("sm2019_2014004_c4", tmp_path)
    argv = ["compare", "--env", "med-swing", "--gait", str(mine), "--controllers", "zero"]
    argv += ["--scenarios", "nominal", "--seeds", "1", "--jobs", "1", "--no-figures"]
    assert main(argv + ["--out", str(tmp_path / "a")]) == 0
    assert "has no fitted CGB" in capsys.readouterr().err
    (rec,) = read_summary(tmp_path / "a")
    assert rec["config"]["env"].get("cgb", "kreuk2021_table2") == "kreuk2021_table2"
    assert main(argv + ["--cgb", "walker", "--out", str(tmp_path / "b")]) == 2
    assert "exo fit-cgb --gait mine" in capsys.readouterr().err
