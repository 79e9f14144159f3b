"""Hardening: no non-finite value leaves an environment, every configuration value has a range,
and bad input gets an error that names the argument or the file (docs/RELIABILITY.md)."""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from exo_env import env_kernel as EK
from exo_env.env import KneeExoEnv
from exo_env.gait.cycle import GAIT_DIR
from exo_env.params import ConfigError, ParamGroup
from exo_env.paths import CONFIG_DIR
from exo_env.plant import kernel as K
from exo_env.plant.contact import ContactParams
from exo_env.plant.hydraulics import MAX_RAILS, HydraulicParams, force_levels
from exo_env.plant.leg import LegParams
from exo_env.plant.transmission import TransmissionParams
from exo_env.vector import KneeExoVectorEnv

ENV_ID = "exo_env/KneeExo-v0"
GAIT = "opensim_subject01"


@pytest.fixture(scope="module")
def env() -> KneeExoEnv:
    return KneeExoEnv(noise="none")


def _numeric_info_finite(info: dict) -> bool:
    return all(np.all(np.isfinite(np.asarray(v, dtype=float))) for k, v in info.items() if k != "terminated_by")


# ------------------------------------------------------------------ (1) nothing non-finite leaves
def test_non_finite_state_ends_with_finite_observation_and_reward(env):
    obs0, _ = env.reset(seed=0)
    env.step([0, 1, 1, 0])
    env._S[K.S_PHI2] = np.nan  # the state turns non-finite (as an unstable plant would)
    obs, reward, terminated, truncated, info = env.step([0, 1, 1, 0])
    assert terminated and not truncated and info["terminated_by"] == "non-finite"
    assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
    assert math.isfinite(reward)
    assert _numeric_info_finite(info)


def test_non_finite_reward_terminates_with_a_finite_reward(env):
    env.reset(seed=0)
    env._E[EK.E_W2] = 1e308  # a rate-error term that overflows to inf
    env._S[K.S_DPHI2] += 50.0
    _, reward, terminated, _, info = env.step([0, 1, 1, 0])
    assert math.isfinite(reward) and terminated and info["terminated_by"] == "non-finite"


def test_runaway_state_terminates_with_a_bounded_reward(env):
    """A finite state far outside physics (a shank rate of 300 rad/s) ends the episode: the cost
    of a running-away plant can reach 1e290, which overflows when a reward normaliser squares it."""
    env.reset(seed=0)
    env._S[K.S_DPHI2] = 300.0
    obs, reward, terminated, _, info = env.step([0, 1, 1, 0])
    assert terminated and info["terminated_by"] == "runaway"
    assert reward == -env.n_steps * env.reward_weights[0] * env.max_angle_error_deg**2
    assert env.observation_space.contains(obs)


def test_vector_env_non_finite_row_stays_finite():
    venv = KneeExoVectorEnv(2, noise="none")
    venv.reset(seed=0)
    venv._batch.S[1, K.S_PHI2] = np.nan
    obs, reward, terminated, truncated, info = venv.step(np.zeros((2, 4), dtype=np.int64))
    assert terminated[1] and not terminated[0]
    assert np.all(np.isfinite(obs)) and venv.observation_space.contains(obs)
    assert np.all(np.isfinite(reward))
    venv.close()


def _numeric_fields(group: type[ParamGroup]):
    for f in dataclasses.fields(group):
        if f.metadata.get("kind") in ("num", "seq"):
            yield f


@pytest.mark.parametrize("group", [HydraulicParams, LegParams, ContactParams, TransmissionParams])
def test_every_parameter_has_a_finite_range(group):
    for f in _numeric_fields(group):
        lo, hi = f.metadata["low"], f.metadata["high"]
        assert lo is not None and hi is not None, f"{group.__name__}.{f.name} needs a range"
        assert math.isfinite(lo) and math.isfinite(hi) and lo < hi


def test_absurd_stroke_rejected_naming_field_and_file(tmp_path):
    path = tmp_path / "huge.yaml"
    path.write_text("stroke_ab_m: 1.0e+300\n")
    with pytest.raises(ConfigError, match=r"huge\.yaml.*stroke_ab_m.*out of range"):
        KneeExoEnv(hydraulics=str(path))


@pytest.mark.parametrize("weights", [(1e300, 1, 1), (1, 1, 1, 1e12)])
def test_reward_weights_bounded(weights):
    with pytest.raises(ValueError, match="reward_weights"):
        KneeExoEnv(reward_weights=weights)


# ------------------------------------------------------------------ (2) pressure rails bounded
@pytest.mark.parametrize("n", [MAX_RAILS + 1, 100])
def test_pressure_rails_bounded_with_reason(n):
    with pytest.raises(ConfigError, match=rf"pressure_rails.*{MAX_RAILS}.*{MAX_RAILS**4} valve commands"):
        KneeExoEnv(pressure_rails=n)


def test_rail_list_in_yaml_bounded(tmp_path):
    path = tmp_path / "many.yaml"
    path.write_text(f"rail_pressures_bar: {list(range(1, MAX_RAILS + 3))}\n")
    with pytest.raises(ConfigError, match=r"many\.yaml.*rail_pressures_bar.*at most"):
        HydraulicParams.load(str(path))


@pytest.mark.parametrize("n", [2, 3, MAX_RAILS])
def test_force_levels_match_enumeration(n):
    hp = HydraulicParams().with_rails(n)
    lv = force_levels(hp)
    signs = (1.0, -1.0, 0.5, -0.5)
    areas = (hp.area_a_m2, hp.area_b_m2, hp.area_c_m2, hp.area_d_m2)
    expected = {}
    for cmd in itertools.product(range(n), repeat=4):  # independent enumeration, Eq. 3.8
        expected[cmd] = sum(s * a * hp.rail_pressures_bar[c] * 1e5 for s, a, c in zip(signs, areas, cmd))
    assert lv.n_levels == n**4 and len({tuple(c) for c in lv.commands}) == n**4
    assert np.all(np.diff(lv.forces_n) >= 0)
    got = {tuple(int(x) for x in c): f for c, f in zip(lv.commands, lv.forces_n)}
    for cmd, f in expected.items():
        assert got[cmd] == pytest.approx(f, rel=1e-12, abs=1e-9)


# ------------------------------------------------------------------ (6) registration never truncates
def test_make_does_not_impose_a_step_limit():
    env = gym.make(ENV_ID, dt=1e-3, n_cycles=5, noise="none", grf="data")
    assert env.spec.max_episode_steps is None
    wrapper = env
    while isinstance(wrapper, gym.Wrapper):
        assert not isinstance(wrapper, gym.wrappers.TimeLimit)
        wrapper = wrapper.env
    assert env.unwrapped.n_steps > 5000  # longer than the old limit: the env's own n_cycles decides
    env.close()


def test_make_vec_does_not_impose_a_step_limit():
    venv = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="vector_entry_point", noise="none")
    assert venv._batch.max_episode_steps is None
    venv.close()


# ------------------------------------------------------------------ (7) configuration files
@pytest.mark.parametrize("text", ["", "# only a comment\n", "\n\n"])
def test_empty_configuration_file_is_an_error(tmp_path, text):
    path = tmp_path / "empty.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=r"empty\.yaml.*empty"):
        KneeExoEnv(hydraulics=str(path))


def test_duplicate_yaml_key_is_an_error(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text("stroke_ab_m: 0.09\narea_a_m2: 5.0e-5\nstroke_ab_m: 0.08\n")
    with pytest.raises(ConfigError, match=r"dup\.yaml.*duplicate key 'stroke_ab_m'"):
        HydraulicParams.load(str(path))


@pytest.mark.parametrize(
    "kwargs", [{"contact": "no_such_contact"}, {"leg": "no_such_leg"}, {"transmission": "no_such_transmission"}]
)
def test_missing_configuration_file_is_an_error(kwargs):
    name = next(iter(kwargs.values()))
    with pytest.raises(ConfigError, match=name):
        KneeExoEnv(**kwargs)


# ------------------------------------------------------------------ (8) errors name file or argument
def _copy_gait(tmp_path, name="g"):
    csv = tmp_path / f"{name}.csv"
    shutil.copyfile(GAIT_DIR / f"{GAIT}.csv", csv)
    shutil.copyfile(GAIT_DIR / f"{GAIT}.json", csv.with_suffix(".json"))
    return csv


@pytest.mark.parametrize("which", ["csv", "json"])
@pytest.mark.parametrize("payload", [b"\xff\xfe\x00\x01binary\x00", "t,hip_x\n0,caf\xe9\n".encode("latin-1")])
def test_undecodable_gait_files_name_the_file(tmp_path, which, payload):
    csv = _copy_gait(tmp_path)
    target = csv if which == "csv" else csv.with_suffix(".json")
    target.write_bytes(payload)
    with pytest.raises(ValueError, match=rf"{target.name}.*UTF-8"):
        KneeExoEnv(gait=str(csv), grf="data")


def test_undecodable_yaml_names_the_file(tmp_path):
    path = tmp_path / "latin.yaml"
    path.write_bytes("stroke_ab_m: 0.09 # caf\xe9\n".encode("latin-1"))
    with pytest.raises(ConfigError, match=r"latin\.yaml.*UTF-8"):
        KneeExoEnv(hydraulics=str(path))


def test_sidecar_leg_params_of_wrong_type_names_the_sidecar(tmp_path):
    csv = _copy_gait(tmp_path)
    side = csv.with_suffix(".json")
    meta = json.loads(side.read_text())
    meta["leg_params"] = 5
    side.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=r"g\.json.*leg_params"):
        KneeExoEnv(gait=str(csv), grf="data")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"gait": 123}, r"\bgait\b"),
        ({"hydraulics": 5}, r"\bhydraulics\b"),
        ({"transmission": 5}, r"\btransmission\b"),
        ({"leg": 5.0}, r"\bleg\b"),
        ({"contact": 5}, r"\bcontact\b"),
        ({"dt": None}, r"\bdt\b"),
        ({"dt": "0.01"}, r"\bdt\b"),
        ({"n_cycles": True}, r"\bn_cycles\b"),
        ({"n_cycles": 10**6}, r"\bn_cycles\b"),
        ({"reward_weights": "123"}, r"\breward_weights\b"),
        ({"reward_weights": b"123"}, r"\breward_weights\b"),
        ({"pressure_rails": 2.0}, r"\bpressure_rails\b"),
        ({"pressure_rails": 3.0}, r"\bpressure_rails\b"),
        ({"pressure_rails": True}, r"\bpressure_rails\b"),
        ({"max_angle_error_deg": "20"}, r"\bmax_angle_error_deg\b"),
        ({"integrator": {"mech_step_s": 0}}, r"'mech_step_s'"),
        ({"integrator": 5}, r"\bintegrator\b"),
        ({"grf": "data", "contact": "thesis_humod"}, r"\bcontact\b.*\bgrf\b"),
        ({"noise": {"angle_std_rad": 100.0}}, r"angle_std_rad"),
    ],
    ids=lambda x: repr(x) if isinstance(x, dict) else "",
)
def test_bad_arguments_name_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        KneeExoEnv(**kwargs)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"dt": np.float32(0.01)},
        {"max_angle_error_deg": np.float32(20.0)},
        {"noise": {"angle_std_rad": np.float32(0.01)}},
        {"integrator": {"mech_step_s": np.float32(2e-3)}},
        {"randomize": {"mass_spread": np.float32(0.1)}},
        {"reward_weights": np.array([10.0, 1.0, 0.75], dtype=np.float32)},
        {"n_cycles": np.int32(1), "pressure_rails": np.int64(3)},
    ],
    ids=lambda x: repr(x),
)
def test_numpy_scalars_accepted_like_python_numbers(kwargs):
    KneeExoEnv(**kwargs).close()


@pytest.mark.parametrize(
    "action",
    [
        [2**70, 0, 0, 0],
        np.array([2**70, 0, 0, 0], dtype=object),
        ["a", "b", "c", "d"],
        "0000",
        [1 + 0j, 0, 0, 0],
        np.array([0, 1, 1, 0], dtype=complex),
        [None, 0, 0, 0],
    ],
    ids=repr,
)
def test_bad_actions_name_the_action(env, action):
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(action)


@pytest.mark.parametrize("action", [[2**70, 0, 0, 0], ["a", "b", "c", "d"], [1 + 0j, 0, 0, 0]], ids=repr)
def test_vector_env_bad_actions_name_the_action(action):
    venv = KneeExoVectorEnv(2, noise="none")
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        venv.step([[0, 1, 1, 0], action])
    venv.close()


@pytest.mark.parametrize("phase", ["x", None, [0.5], float("nan"), 1.0, True])
def test_bad_phase_option_names_the_option(env, phase):
    with pytest.raises(ValueError, match=r"options\['phase'\]"):
        env.reset(seed=0, options={"phase": phase})


def test_phase_option_accepts_numpy_scalars(env):
    obs_a, _ = env.reset(seed=0, options={"phase": 0.25})
    obs_b, _ = env.reset(seed=0, options={"phase": np.float32(0.25)})
    np.testing.assert_array_equal(obs_a, obs_b)


# ------------------------------------------------------------------ (9) one validation for gait check
def test_gait_check_rejects_leg_params_the_env_rejects(tmp_path, capsys):
    from exo_harness.cli import main

    csv = _copy_gait(tmp_path)
    side = csv.with_suffix(".json")
    meta = json.loads(side.read_text())
    meta["leg_params"] = "no_such_leg_file"
    side.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="no_such_leg_file"):
        KneeExoEnv(gait=str(csv), grf="data")
    assert main(["gait", "check", str(csv)]) != 0
    assert "no_such_leg_file" in capsys.readouterr().err


def test_yaml_numbers_in_configs_directory_all_load():
    # the shipped configuration files stay within the ranges
    for sub, group in (
        ("hydraulics", HydraulicParams),
        ("transmission", TransmissionParams),
        ("leg", LegParams),
        ("contact", ContactParams),
    ):
        for path in sorted((CONFIG_DIR / sub).glob("*.yaml")):
            group.load(str(path))


def test_bad_input_table_cases_all_named():
    """The cases of docs/RELIABILITY.md's table (those that need no stepping environment; the
    action, gait-file and reset cases are covered above) all raise an error naming their input."""
    from tools.bad_inputs import CASES, run_cases

    quick = [c for c in CASES if c[0].startswith("argument") or c[0] == "configuration file"]
    results = run_cases(quick)
    assert len(results) > 40
    assert [r for r in results if not r["ok"]] == []
    _assert_the_doc_shows(results)


def _assert_the_doc_shows(results):
    """docs/RELIABILITY.md's table holds exactly these rows for their classes: the valid keys,
    shipped names and ranges the errors list are the code's, not an older copy."""
    from tools.bad_inputs import markdown_table

    doc = (Path(__file__).resolve().parents[1] / "docs" / "RELIABILITY.md").read_text(encoding="utf-8")
    table = doc[doc.index("| class | input | error |") :].split("\n\n")[0].splitlines()[2:]
    classes = {r["class"] for r in results}
    documented = [row for row in table if row.split(" | ")[0].removeprefix("| ") in classes]
    generated = markdown_table(results).splitlines()[2:]
    stale = sorted(set(documented) - set(generated))
    missing = sorted(set(generated) - set(documented))
    assert (stale, missing) == ([], []), "docs/RELIABILITY.md: paste the rows of `python -m tools.fuzz --bad-inputs`"


def test_run_wide_contact_model_skips_scenarios_without_it():
    """``exo compare --contact X`` over every scenario: the no-GRF scenario drops the contact
    model instead of passing an argument the environment now rejects."""
    from exo_harness.harness import make_specs, registered_controllers

    specs = make_specs(registered_controllers()[:1], ["nominal", "no-grf"], [0], env_overrides={"contact": GAIT})
    by_scenario = {s.scenario.name: s.env_kwargs() for s in specs}
    assert by_scenario["nominal"]["contact"] == GAIT
    assert "contact" not in by_scenario["no-grf"] and by_scenario["no-grf"]["grf"] == "none"
    KneeExoEnv(**by_scenario["no-grf"]).close()
