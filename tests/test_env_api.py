"""Gymnasium API of KneeExo-v0: registration, checkers, seeding, copies, vector envs, spaces,
episode logic (truncation, termination, reward, info), bad input and rendering.

References are computed independently of the environment's own code where possible: the
period from the shipped gait CSV, the force levels from Eq. 3.8, the switching loss from
Eq. 4.17 with chamber volumes written out from the cylinder geometry, the reward from Eq. 4.27.
"""

from __future__ import annotations

import copy
import itertools
import math
import os
import pickle
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from info_checks import assert_info_equal

import exo_env
from exo_env import env_kernel as EK
from exo_env.env import EnvDescription, KneeExoEnv
from exo_env.plant.hydraulics import BAR, HydraulicParams, chamber_volumes
from exo_env.wrappers import ForceLevelActions

REPO = Path(__file__).resolve().parent.parent
GAIT_CSV = REPO / "data" / "gait" / "opensim_subject01.csv"
ENV_ID = "exo_env/KneeExo-v0"

SCALAR_INFO_KEYS = EK.INFO_SCALARS
VECTOR_INFO_KEYS = {"pressures": 4, "grf_force": 2, "valve_command": 4, "valve_switches": 4}
COUNT_INFO_KEYS = ("force_level", "n_force_switches")


# --------------------------------------------------------------------------------------- helpers
def obs_value(env: KneeExoEnv, obs: np.ndarray, name: str) -> float:
    return float(obs[env.observation_names.index(name)])


def tracking_command(env: KneeExoEnv, obs: np.ndarray, kp: float = 500.0, kd: float = 20.0) -> np.ndarray:
    """Feed-forward of the reference knee torque plus PD on the shank angle, rounded to the
    nearest force level: tracks the embedded gait within a few degrees."""
    g = lambda name: obs_value(env, obs, name)  # noqa: E731
    torque = (
        g("knee_torque_ref")
        + kp * (g("shank_angle_ref") - g("shank_angle"))
        + kd * (g("shank_rate_ref") - g("shank_rate"))
    )
    force = torque / max(g("transmission_ratio"), 1e-3)
    levels = env.plant.levels
    return levels.commands[int(np.argmin(np.abs(levels.forces_n - force)))].copy()


def run_tracking(env: KneeExoEnv, seed: int = 0):
    """One episode under ``tracking_command``; returns (reset info, list of step tuples)."""
    obs, info0 = env.reset(seed=seed)
    steps = []
    while True:
        action = tracking_command(env, obs)
        obs, reward, terminated, truncated, info = env.step(action)
        steps.append((action, obs, reward, terminated, truncated, info))
        if terminated or truncated:
            return info0, steps


def assert_step_equal(s1, s2) -> None:
    obs1, r1, te1, tr1, info1 = s1
    obs2, r2, te2, tr2, info2 = s2
    np.testing.assert_array_equal(obs1, obs2)
    assert r1 == r2
    assert (te1, tr1) == (te2, tr2)
    assert_info_equal(info1, info2)


def gait_period_from_csv() -> float:
    """Period of the shipped default cycle straight from its CSV: n_samples * sample spacing."""
    data = np.loadtxt(GAIT_CSV, delimiter=",", skiprows=1)
    return data.shape[0] * (data[1, 0] - data[0, 0])


@pytest.fixture(scope="module")
def tracked_actions() -> list[np.ndarray]:
    """The action sequence of a full, untruncated-by-failure episode of the tracking controller
    on the noise-free plant. Measurement noise does not change the true state, so replaying it
    open loop on a noisy env also runs the whole episode."""
    env = KneeExoEnv(noise="none")
    _, steps = run_tracking(env)
    assert steps[-1][4] and not steps[-1][3], "tracking controller should survive the episode"
    return [s[0] for s in steps]


# ---------------------------------------------------------------------------------- registration
def _fresh_python(code: str, extra_env: dict[str, str] | None = None, cwd: Path | None = None):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(extra_env or {})
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=cwd,
    )


def test_make_in_gymnasiums_module_form_needs_no_prior_import(tmp_path):
    """``gymnasium.make("exo_env:exo_env/KneeExo-v0")`` imports the package, which registers the
    environments (Gymnasium's convention): a fresh interpreter that never imported exo_env."""
    code = (
        "import sys, gymnasium\n"
        "before = 'exo_env' in sys.modules\n"
        f"env = gymnasium.make('exo_env:' + {ENV_ID!r})\n"
        "env.reset(seed=0)\n"
        "print(before, env.spec.max_episode_steps)\n"
    )
    result = _fresh_python(code, extra_env={"PYTHONPATH": str(REPO)}, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["False", "None"]  # no step limit: the env's own n_cycles ends an episode


def test_register_envs_with_the_module_as_gymnasium_documents(tmp_path):
    code = (
        "import gymnasium as gym\n"
        "import exo_env\n"
        "gym.register_envs(exo_env)\n"
        f"print(gym.make({ENV_ID!r}).observation_space.shape[0], 'exo_env/MedSwing-v0' in gym.registry)\n"
    )
    result = _fresh_python(code, extra_env={"PYTHONPATH": str(REPO)}, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == [str(len(KneeExoEnv().observation_names)), "True"]


def test_nothing_of_the_project_runs_at_interpreter_start_up(tmp_path):
    """No start-up hook: an interpreter of the project's environment that never imports it
    loads none of its modules (``python -c pass`` costs what it costs without the project)."""
    assert not list(REPO.glob("*.pth"))  # nothing for the build to install into site-packages
    project = ("exo_env", "exo_env_autoregister", "exo_harness", "baselines", "agents")
    code = f"import sys\nprint(sorted(m for m in sys.modules if m.split('.')[0] in {project!r}))\n"
    result = _fresh_python(code, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["[]"]


def test_make_after_import_in_fresh_interpreter(tmp_path):
    code = (
        "import exo_env, gymnasium\n"
        f"env = gymnasium.make({ENV_ID!r})\n"
        "env.reset(seed=0)\n"
        "print(env.spec.max_episode_steps)\n"
    )
    result = _fresh_python(code, extra_env={"PYTHONPATH": str(REPO)}, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split()[-1] == "None"


def test_spec_and_registration_idempotent():
    exo_env.register_envs()  # a second registration must not raise or duplicate
    env = gym.make(ENV_ID)
    assert env.spec.id == ENV_ID
    assert env.spec.max_episode_steps is None  # the env's own truncation is what ends an episode
    assert isinstance(env.unwrapped, KneeExoEnv)
    env.close()


# ---------------------------------------------------------------------------------- env checkers
CHECKED_CONFIGS = [
    {},
    {"pressure_rails": 3},
    {"grf": "data"},
    {"grf": "none"},
    {"torque_sensor": False},
    {"noise": "large"},
    {"preview_steps": 0},
]


def _config_id(kwargs: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in kwargs.items()) or "default"


@pytest.mark.parametrize("kwargs", CHECKED_CONFIGS, ids=_config_id)
def test_env_checkers(kwargs):
    from gymnasium.utils.env_checker import check_env as gym_check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(ENV_ID, **kwargs).unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env)
        sb3_check_env(env)
    assert [str(w.message) for w in caught] == []
    env.close()


def test_env_checkers_force_level_wrapper():
    from gymnasium.utils.env_checker import check_env as gym_check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = ForceLevelActions(KneeExoEnv())
    assert env.action_space == gym.spaces.Discrete(16)
    expected = ("different from the unwrapped", "Not able to test alternative render modes")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env)
        sb3_check_env(env)
    unexpected = [str(w.message) for w in caught if not any(e in str(w.message) for e in expected)]
    assert unexpected == []


def test_force_level_wrapper_spec_is_recreatable():
    env = ForceLevelActions(gym.make(ENV_ID))
    remade = gym.make(env.spec)
    assert isinstance(remade.action_space, gym.spaces.Discrete)


# --------------------------------------------------------------------------------------- seeding
def _rollout(env: KneeExoEnv, seed: int, actions) -> list:
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, False, False, info)]
    for a in actions:
        step = env.step(a)
        out.append(step)
        if step[2] or step[3]:
            break
    return out


def test_same_seed_same_actions_bit_identical(tracked_actions):
    r1 = _rollout(KneeExoEnv(noise="large"), 123, tracked_actions)
    r2 = _rollout(KneeExoEnv(noise="large"), 123, tracked_actions)
    assert len(r1) == len(tracked_actions) + 1
    assert r1[-1][3], "the replayed episode should run to truncation"
    for s1, s2 in zip(r1, r2, strict=True):
        assert_step_equal(s1, s2)


def test_different_seeds_differ_only_in_measurements(tracked_actions):
    r1 = _rollout(KneeExoEnv(noise="small"), 1, tracked_actions)
    r2 = _rollout(KneeExoEnv(noise="small"), 2, tracked_actions)
    names = KneeExoEnv().observation_names
    # the presets put noise on the shank angle and rate (and what is derived from them)
    measured = [names.index(n) for n in ("shank_angle", "shank_rate", "knee_angle", "knee_rate")]
    # dz1/dψ at the measured knee angle: it moves with the angle's noise where the ratio varies
    derived = [*measured, names.index("transmission_ratio")]
    for (o1, _, _, _, i1), (o2, _, _, _, i2) in zip(r1, r2, strict=True):
        assert np.all(o1[measured] != o2[measured])
        # the noise is on the measurements only: the true trajectory is the same
        assert i1["shank_angle"] == i2["shank_angle"] and i1["pressures"].tolist() == i2["pressures"].tolist()
        assert np.array_equal(np.delete(o1, derived), np.delete(o2, derived))


def test_no_noise_is_seed_independent(tracked_actions):
    r1 = _rollout(KneeExoEnv(noise="none"), 1, tracked_actions[:40])
    r2 = _rollout(KneeExoEnv(noise="none"), 99, tracked_actions[:40])
    for s1, s2 in zip(r1, r2, strict=True):
        assert_step_equal(s1, s2)
    # and the measurements are then the true values
    env = KneeExoEnv(noise="none")
    obs, info = env.reset(seed=5)
    assert obs_value(env, obs, "shank_angle") == np.float32(info["shank_angle"])
    assert obs_value(env, obs, "ext_torque") == np.float32(info["ext_torque"])


def test_measurement_noise_statistics(tracked_actions):
    """The noise has the documented standard deviations ("large": var 1e-3 rad², 0.1 (rad/s)²)."""
    env = KneeExoEnv(noise="large")
    errors = []
    for seed in range(8):
        for obs, _, _, _, info in _rollout(env, seed, tracked_actions):
            errors.append(
                (
                    obs_value(env, obs, "shank_angle") - info["shank_angle"],
                    obs_value(env, obs, "shank_rate") - info["shank_rate"],
                )
            )
    errors = np.array(errors)
    assert len(errors) > 900
    np.testing.assert_allclose(errors.std(axis=0), [math.sqrt(1e-3), math.sqrt(0.1)], rtol=0.08)
    assert np.all(np.abs(errors.mean(axis=0)) < 4 * errors.std(axis=0) / math.sqrt(len(errors)))


RANDOMIZE = {
    "random_phase": True,
    "cadence": (0.9, 1.1),
    "mass_spread": 0.1,
    "friction_spread": 0.2,
    "noise_level": (0, 1),
    "torque_sensor_probability": 0.5,
}


def test_randomized_env_reproducible_by_seed():
    rng = np.random.default_rng(0)
    actions = [rng.integers(0, 2, 4) for _ in range(60)]
    env1, env2 = KneeExoEnv(randomize=RANDOMIZE), KneeExoEnv(randomize=RANDOMIZE)
    for seed in (7, None, None):  # a seeded reset, then two resets continuing the generator
        r1 = _rollout(env1, seed, actions)
        r2 = _rollout(env2, seed, actions)
        for s1, s2 in zip(r1, r2, strict=True):
            assert_step_equal(s1, s2)
        assert env1.n_steps == env2.n_steps and env1.time_scale == env2.time_scale


def test_randomization_varies_episodes():
    env = KneeExoEnv(randomize=RANDOMIZE)
    period = gait_period_from_csv()
    starts, sensors, periods = set(), set(), set()
    for seed in range(12):
        obs, info = env.reset(seed=seed)
        starts.add(round(obs_value(env, obs, "phase_sin"), 6))
        sensor = obs_value(env, obs, "torque_sensor")
        sensors.add(sensor)
        if sensor == 0.0:
            assert obs_value(env, obs, "ext_torque") == 0.0
        periods.add(env.plant.gait.period_s)
        assert period / 1.1 - 1e-9 <= env.plant.gait.period_s <= period / 0.9 + 1e-9
        assert info["t"] == 0.0
    assert len(starts) == 12 and sensors == {0.0, 1.0} and len(periods) == 12


# ------------------------------------------------------------------------------ copies and vectors
def _mid_episode_env(actions) -> KneeExoEnv:
    env = KneeExoEnv(noise="small")
    env.reset(seed=3)
    for a in actions[:30]:
        env.step(a)
    return env


def test_pickle_before_reset_then_reset_matches(tracked_actions):
    env = KneeExoEnv(noise="small")
    clone = pickle.loads(pickle.dumps(env))
    for s1, s2 in zip(_rollout(env, 4, tracked_actions), _rollout(clone, 4, tracked_actions), strict=True):
        assert_step_equal(s1, s2)


def test_pickled_mid_episode_env_resets_like_the_original(tracked_actions):
    env = _mid_episode_env(tracked_actions)
    clone = pickle.loads(pickle.dumps(env))
    for s1, s2 in zip(_rollout(env, 8, tracked_actions[:20]), _rollout(clone, 8, tracked_actions[:20]), strict=True):
        assert_step_equal(s1, s2)


@pytest.mark.parametrize(
    "make_copy",
    [pytest.param(lambda e: pickle.loads(pickle.dumps(e)), id="pickle"), pytest.param(copy.deepcopy, id="deepcopy")],
)
def test_copy_mid_episode_continues_identically(tracked_actions, make_copy):
    env = _mid_episode_env(tracked_actions)
    clone = make_copy(env)
    for a in tracked_actions[30:]:
        s1, s2 = env.step(a), clone.step(a)
        assert_step_equal(s1, s2)
        if s1[2] or s1[3]:
            break
    assert s1[3], "the episode should end by truncation"


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_env_runs_and_autoresets(mode):
    vec = gym.make_vec(
        ENV_ID,
        num_envs=2,
        vectorization_mode=mode,
        noise="none",
        max_angle_error_deg=5.0,
    )
    try:
        lowest = KneeExoEnv().plant.levels.commands[0]
        obs, info = vec.reset(seed=[0, 1])
        assert obs.shape == (2, vec.single_observation_space.shape[0]) and obs.dtype == np.float32
        assert info["pressures"].shape == (2, 4)
        # the lowest force level drives the shank off the reference (5 steps to 5 degrees)
        done_at = None
        for k in range(1, 12):
            obs, reward, terminated, truncated, info = vec.step(np.stack([lowest, lowest]))
            assert obs in vec.observation_space
            if done_at is None and terminated.all():
                done_at = k
                assert list(info["terminated_by"]) == ["angle-error", "angle-error"]
            elif done_at is not None and k == done_at + 1:
                # next-step autoreset: the reset observation, no reward, time back at 0
                assert not terminated.any() and np.all(reward == 0.0)
                np.testing.assert_array_equal(info["t"], [0.0, 0.0])
            elif done_at is not None and k == done_at + 2:
                np.testing.assert_allclose(info["t"], [0.01, 0.01])
                break
        assert done_at is not None
    finally:
        vec.close()


def test_sync_vector_env_from_lambdas_with_wrapper():
    vec = gym.vector.SyncVectorEnv([lambda: ForceLevelActions(KneeExoEnv()) for _ in range(2)])
    obs, _ = vec.reset(seed=0)
    for _ in range(5):
        obs, reward, terminated, truncated, info = vec.step(vec.action_space.sample())
    assert obs.shape == (2, len(KneeExoEnv().observation_names)) and np.all(np.isfinite(reward))
    vec.close()


def test_sb3_dummy_vec_env():
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: gym.make(ENV_ID, noise="none", max_angle_error_deg=5.0) for _ in range(2)])
    lowest = KneeExoEnv().plant.levels.commands[0]
    first = venv.reset()
    for k in range(1, 10):  # noqa: B007 (k is checked after the loop)
        obs, reward, done, infos = venv.step(np.stack([lowest, lowest]))
        if done.all():
            break
    assert done.all() and k == 5
    for i in range(2):
        assert infos[i]["terminated_by"] == "angle-error" and not infos[i]["TimeLimit.truncated"]
        assert infos[i]["terminal_observation"].shape == first.shape[1:]
    # SB3 resets on done: the returned observation is the (noise-free) start again
    np.testing.assert_array_equal(obs, first)
    venv.close()


# ---------------------------------------------------------------------------------------- spaces
@pytest.mark.parametrize("kwargs", [{"noise": "large"}, {"noise": "small", "pressure_rails": 3}, {"preview_steps": 0}])
def test_observations_in_space_including_terminal(kwargs):
    env = KneeExoEnv(**kwargs)
    space = env.observation_space
    assert space.dtype == np.float32 and space.shape == (len(env.observation_names),)
    rng = np.random.default_rng(1)
    obs, _ = env.reset(seed=0)
    n_terminal = 0
    for _ in range(400):
        assert obs.dtype == np.float32 and obs.shape == space.shape
        assert space.contains(obs), dict(zip(env.observation_names, obs))
        obs, _, terminated, truncated, _ = env.step(rng.integers(0, env.hydraulics.n_rails, 4))
        if terminated or truncated:
            assert space.contains(obs)
            n_terminal += 1
            obs, _ = env.reset()
    assert n_terminal >= 5


def test_observation_names_and_preview():
    names = KneeExoEnv(preview_steps=3).observation_names
    assert [n for n in names if "_p" in n and n.startswith("shank")] == [
        f"shank_{q}_ref_p{k}" for k in (1, 2, 3) for q in ("angle", "rate")
    ]
    assert len(set(names)) == len(names)
    base = KneeExoEnv(preview_steps=0).observation_names
    assert len(names) == len(base) + 6 and not any("_p1" in n for n in base)


def test_observation_content_matches_info(tracked_actions):
    """Noise-free observations equal the true values reported in info; the preview equals
    the reference at the following control periods; phase from t and the period."""
    env = KneeExoEnv(noise="none", preview_steps=2)
    period = gait_period_from_csv()
    run = _rollout(env, 0, tracked_actions)
    for k, (obs, _, _, _, info) in enumerate(run):

        def v(name: str, obs: np.ndarray = obs) -> float:
            return obs_value(env, obs, name)

        assert v("shank_angle") == np.float32(info["shank_angle"])
        assert v("shank_angle_ref") == np.float32(info["shank_angle_ref"])
        assert v("shank_rate_ref") == np.float32(info["shank_rate_ref"])
        assert v("knee_angle") == pytest.approx(info["knee_angle"], abs=1e-6)
        assert v("transmission_ratio") == np.float32(info["transmission_ratio"])
        assert v("knee_torque_ref") == np.float32(info["knee_torque_ref"])
        assert v("ext_torque") == np.float32(info["ext_torque"]) and v("torque_sensor") == 1.0
        assert [v(f"valve_{c}") for c in "abcd"] == info["valve_command"].tolist()
        phase = 2 * math.pi * info["t"] / period
        assert v("phase_sin") == pytest.approx(math.sin(phase), abs=1e-6)
        assert v("phase_cos") == pytest.approx(math.cos(phase), abs=1e-6)
        for j in (1, 2):
            if k + j < len(run):
                ahead = run[k + j][4]
                assert v(f"shank_angle_ref_p{j}") == pytest.approx(ahead["shank_angle_ref"], abs=1e-6)
                assert v(f"shank_rate_ref_p{j}") == pytest.approx(ahead["shank_rate_ref"], abs=1e-5)


def test_no_torque_sensor_zeroes_ext_torque():
    env = KneeExoEnv(torque_sensor=False, noise="small")
    obs, info = env.reset(seed=0)
    for _ in range(10):
        assert obs_value(env, obs, "ext_torque") == 0.0 and obs_value(env, obs, "torque_sensor") == 0.0
        obs, *_ = env.step(info["valve_command"])
    assert env.describe().torque_sensor is False


@pytest.mark.parametrize("n_rails", [2, 3, 4])
def test_action_spaces_match_rails(n_rails):
    env = KneeExoEnv(pressure_rails=n_rails)
    assert env.action_space == gym.spaces.MultiDiscrete([n_rails] * 4)
    wrapped = ForceLevelActions(env)
    assert wrapped.action_space == gym.spaces.Discrete(n_rails**4)
    np.testing.assert_allclose(env.hydraulics.rail_pressures_bar, np.linspace(1.01325, 200.0, n_rails))
    # a force level index selects that level's valve command
    wrapped.reset(seed=0)
    k = n_rails**4 // 2
    _, _, _, _, info = wrapped.step(k)
    assert info["force_level"] == k
    np.testing.assert_array_equal(info["valve_command"], env.plant.levels.commands[k])


@pytest.mark.parametrize("n_rails", [2, 3])
def test_describe_is_consistent(n_rails):
    env = KneeExoEnv(pressure_rails=n_rails, dt=0.005, preview_steps=1, reward_weights=(2.0, 1.5, 0.5))
    d = env.describe()
    assert isinstance(d, EnvDescription)
    assert d.observation_names == env.observation_names and d.dt == 0.005 and d.n_rails == n_rails
    assert d.preview_steps == 1 and d.reward_weights == (2.0, 1.5, 0.5)
    assert d.index("knee_angle") == env.observation_names.index("knee_angle")
    lv = d.force_levels
    assert lv.n_levels == n_rails**4 and lv.commands.shape == (n_rails**4, 4)
    assert np.all(np.diff(lv.forces_n) >= 0)
    assert {tuple(c) for c in lv.commands} == set(itertools.product(range(n_rails), repeat=4))
    # Eq. 3.8 written out: F = p_A A_A - p_B A_B + ½ p_C A_C - ½ p_D A_D
    hp = d.hydraulics
    rails = np.asarray(hp.rail_pressures_bar) * 1e5
    for cmd, force in zip(lv.commands, lv.forces_n):
        pa, pb, pc, pd = rails[cmd]
        expected = pa * hp.area_a_m2 - pb * hp.area_b_m2 + 0.5 * pc * hp.area_c_m2 - 0.5 * pd * hp.area_d_m2
        assert force == pytest.approx(expected, rel=1e-12, abs=1e-9)
    # two rails: the extremes are all-high on the pushing side, all-high on the pulling side
    if n_rails == 2:
        np.testing.assert_array_equal(lv.commands[0], [0, 1, 0, 1])
        np.testing.assert_array_equal(lv.commands[-1], [1, 0, 1, 0])


def test_reset_phase_option():
    env = KneeExoEnv(noise="none")
    obs, info = env.reset(seed=0, options={"phase": 0.25})
    assert info["t"] == 0.0
    assert obs_value(env, obs, "phase_sin") == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(ValueError, match="phase"):
        env.reset(options={"phase": 1.5})


# ---------------------------------------------------------------------------------- episode logic
@pytest.mark.parametrize("kwargs", [{}, {"n_cycles": 2}, {"dt": 0.005}])
def test_truncation_after_n_steps(kwargs):
    env = KneeExoEnv(noise="none", **kwargs)
    dt, n_cycles = kwargs.get("dt", 0.01), kwargs.get("n_cycles", 1)
    period = gait_period_from_csv()
    assert env.plant.gait.period_s == pytest.approx(period, rel=1e-12)
    expected = round(n_cycles * period / dt)
    assert env.n_steps == expected
    if n_cycles == 2:
        assert abs(expected - 2 * KneeExoEnv().n_steps) <= 1
    info0, steps = run_tracking(env)
    assert info0["t"] == 0.0
    assert len(steps) == expected
    for k, (_, _, _, terminated, truncated, info) in enumerate(steps, start=1):
        assert not terminated
        assert truncated == (k == expected)
        assert info["t"] == pytest.approx(k * dt, abs=1e-9)
        assert info["terminated_by"] == ""


def test_termination_on_angle_error_and_penalty():
    w1, w2, w3, bound = 3.0, 2.0, 5.0, 5.0
    env = KneeExoEnv(noise="none", max_angle_error_deg=bound, reward_weights=(w1, w2, w3))
    _, info = env.reset(seed=0)
    lowest = env.plant.levels.commands[0]
    for k in range(1, 50):
        z_prev, cmd_prev = info["piston_position"], info["valve_command"]
        _, reward, terminated, truncated, info = env.step(lowest)
        e_deg = math.degrees(info["shank_angle"] - info["shank_angle_ref"])
        if not terminated:
            assert abs(e_deg) <= bound and info["terminated_by"] == ""
            continue
        assert not truncated and abs(e_deg) > bound
        assert info["terminated_by"] == "angle-error"
        e_sh = switching_energy_reference(env.hydraulics, z_prev, cmd_prev, lowest)
        stage = w1 * e_deg**2 + w2 * (info["shank_rate"] - info["shank_rate_ref"]) ** 2 + w3 * e_sh
        penalty = (env.n_steps - k) * w1 * bound**2
        assert reward == pytest.approx(-(stage + penalty), rel=1e-12)
        break
    assert terminated and 2 <= k < 20


def test_info_keys_and_types():
    env = KneeExoEnv(pressure_rails=3)
    _, info0 = env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([2, 0, 1, 0]))
    expected_keys = set(SCALAR_INFO_KEYS) | set(VECTOR_INFO_KEYS) | set(COUNT_INFO_KEYS) | {"terminated_by"}
    assert set(info) == expected_keys
    assert set(info0) == expected_keys - {"terminated_by"}
    for d in (info0, info):
        for key in SCALAR_INFO_KEYS:
            assert type(d[key]) is float and math.isfinite(d[key]), key
        for key, n in VECTOR_INFO_KEYS.items():
            assert isinstance(d[key], np.ndarray) and d[key].shape == (n,), key
            assert np.all(np.isfinite(d[key]))
        for key in ("valve_command", "valve_switches"):
            assert np.issubdtype(d[key].dtype, np.integer), key
        for key in COUNT_INFO_KEYS:
            assert type(d[key]) is int, key
    assert info["terminated_by"] in EK.REASONS
    np.testing.assert_array_equal(info["valve_command"], [2, 0, 1, 0])
    assert info["force_level"] == env.plant.levels.index_of([2, 0, 1, 0])
    # returned arrays are copies: stepping on does not change an info already handed out
    saved = copy.deepcopy(info)
    env.step(np.array([0, 0, 0, 0]))
    assert_info_equal(info, saved)


def test_switch_counters_on_hand_made_sequence():
    env = KneeExoEnv(noise="none", max_angle_error_deg=180.0)
    _, info = env.reset(seed=0)
    c0 = info["valve_command"].copy()
    b = c0.copy()
    b[[0, 2]] = 1 - b[[0, 2]]  # another level: chambers A and C on the other rail
    sequence = [b, c0, b, b, c0, c0, c0, b, c0, b]
    expected_valves = np.zeros(4, dtype=int)
    expected_levels = 0
    prev = c0
    levels = env.plant.levels
    for a in sequence:
        _, _, terminated, _, info = env.step(a)
        assert not terminated
        expected_valves += a != prev
        expected_levels += levels.index_of(a) != levels.index_of(prev)
        prev = a
        np.testing.assert_array_equal(info["valve_switches"], expected_valves)
        assert info["n_force_switches"] == expected_levels
        assert info["force_level"] == levels.index_of(a)
    np.testing.assert_array_equal(expected_valves, [7, 0, 7, 0])  # counted by hand
    assert expected_levels == 7
    # counters restart at reset
    _, info = env.reset(seed=0)
    assert info["n_force_switches"] == 0 and info["valve_switches"].tolist() == [0, 0, 0, 0]


def switching_energy_reference(hp: HydraulicParams, z1: float, cmd_from, cmd_to) -> float:
    """Eq. 4.17 with β = β0: E_sh = ½ Σ_i V_i/β0 Δp_i², volumes from the cylinder geometry
    (z2 = z1/2, V0 dead volume per chamber) written out here."""
    z2 = z1 / 2
    volumes = np.array(
        [
            hp.dead_volume_m3 + hp.area_a_m2 * z1,
            hp.dead_volume_m3 + hp.area_b_m2 * (hp.stroke_ab_m - z1),
            hp.dead_volume_m3 + hp.area_c_m2 * z2,
            hp.dead_volume_m3 + hp.area_d_m2 * (hp.stroke_cd_m - z2),
        ]
    )
    check = np.empty(4)
    chamber_volumes(z1, hp.to_array(), check)
    np.testing.assert_allclose(check, volumes, rtol=1e-12)
    rails = np.asarray(hp.rail_pressures_bar) * BAR
    dp = rails[np.asarray(cmd_to)] - rails[np.asarray(cmd_from)]
    return float(0.5 * np.sum(volumes * dp**2) / (hp.bulk_modulus_bar * BAR))


@pytest.mark.parametrize("n_rails, w", [(2, (3.0, 2.0, 5.0)), (3, (3.0, 2.0, 5.0)), (2, (3.0, 2.0, 5.0, 7.0))])
def test_switching_energy_and_reward_recomputed_from_info(n_rails, w):
    """The reward from the info's angles, rates, switching loss and (with W4) supply energy."""
    env = KneeExoEnv(noise="small", pressure_rails=n_rails, reward_weights=w)
    info0, steps = run_tracking(env, seed=2)
    assert steps[-1][4], "the tracking controller should run the whole episode"
    prev_info = info0
    n_switching = 0
    for action, _, reward, _terminated, _, info in steps:
        e_sh = switching_energy_reference(
            env.hydraulics, prev_info["piston_position"], prev_info["valve_command"], action
        )
        assert info["switching_energy"] == pytest.approx(e_sh, rel=1e-10, abs=1e-15)
        if np.array_equal(action, prev_info["valve_command"]):
            assert info["switching_energy"] == 0.0
        else:
            n_switching += 1
            assert info["switching_energy"] > 0.0
        e_deg = math.degrees(info["shank_angle"] - info["shank_angle_ref"])
        e_rate = info["shank_rate"] - info["shank_rate_ref"]
        supply = w[3] * (info["energy_in"] - prev_info["energy_in"]) if len(w) == 4 else 0.0
        expected = -(w[0] * e_deg**2 + w[1] * e_rate**2 + w[2] * e_sh + supply)
        assert reward == pytest.approx(expected, rel=1e-10, abs=1e-12)
        if len(w) == 3:
            assert reward <= 0.0
        prev_info = info
    assert n_switching >= 20


def test_grf_modes_against_data():
    data = np.loadtxt(GAIT_CSV, delimiter=",", skiprows=1)
    header = GAIT_CSV.read_text().splitlines()[0].split(",")
    col = {name: i for i, name in enumerate(header)}
    env = KneeExoEnv(grf="data", noise="none", max_angle_error_deg=180.0)
    _, info = env.reset(seed=0)
    for _k in range(30):
        j = round(info["t"] / 0.005)
        row = data[j]
        fx, fy = row[col["grf_x"]], row[col["grf_y"]]
        np.testing.assert_allclose(info["grf_force"], [fx, fy], rtol=1e-9, atol=1e-9)
        # M_GRF = (x_C - x_K) F_y - (y_C - y_K) F_x about the recorded knee
        m = (row[col["cop_x"]] - row[col["knee_x"]]) * fy - (row[col["cop_y"]] - row[col["knee_y"]]) * fx
        assert info["grf_torque"] == pytest.approx(m, rel=1e-9, abs=1e-9)
        assert info["grf_torque_ref"] == pytest.approx(m, rel=1e-9, abs=1e-9)
        _, _, _, _, info = env.step(info["valve_command"])
    env = KneeExoEnv(grf="none", noise="none", max_angle_error_deg=180.0)
    _, info = env.reset(seed=0)
    for _ in range(30):
        _, _, _, _, info = env.step(info["valve_command"])
        assert info["grf_force"].tolist() == [0.0, 0.0] and info["grf_torque"] == 0.0


# -------------------------------------------------------------------------------------- bad input
def _gait_files(tmp_path: Path, csv_text: str) -> Path:
    path = tmp_path / "bad_gait.csv"
    path.write_text(csv_text)
    (tmp_path / "bad_gait.json").write_text(
        '{"belt_speed_m_s": 1.0, "subject_mass_kg": 70, "source": "test", "license": "CC0"}'
    )
    return path


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"grf": "foo"}, r"\bgrf\b.*foo"),
        ({"noise": "medium"}, "noise.*medium"),
        ({"noise": {"bogus": 1}}, "noise.*bogus"),
        ({"noise": {"angle_std_rad": -1}}, "angle_std_rad"),
        ({"n_cycles": 0}, "n_cycles"),
        ({"n_cycles": 1.5}, "n_cycles"),
        ({"pressure_rails": 1}, "pressure_rails"),
        ({"dt": 0}, r"\bdt\b"),
        ({"dt": 1.0}, r"\bdt\b"),
        ({"dt": float("nan")}, r"\bdt\b"),
        ({"preview_steps": -1}, "preview_steps"),
        ({"reward_weights": (1, 2)}, "reward_weights"),
        ({"reward_weights": (1, 2, 3, 4, 5)}, "reward_weights"),
        ({"reward_weights": (1, 2, 3, float("nan"))}, "reward_weights"),
        ({"reward_weights": (1, 2, -3)}, "reward_weights"),
        ({"max_angle_error_deg": 0}, "max_angle_error_deg"),
        ({"randomize": {"cadence": (2, 1)}}, "cadence"),
        ({"randomize": {"unknown": 1}}, "randomize.*unknown"),
        ({"randomize": {"mass_spread": 1.5}}, "mass_spread"),
        ({"integrator": {"mech_step_s": -1}}, "mech_step_s"),
        ({"integrator": {"bogus_step": 1e-3}}, "integrator.*bogus_step"),
        ({"gait": "no_such_gait"}, "no_such_gait"),
        ({"hydraulics": "no_such_config"}, "no_such_config"),
        ({"render_mode": "human"}, "render_mode"),
        ({"torque_sensor": "yes"}, "torque_sensor"),
    ],
    ids=lambda x: repr(x) if isinstance(x, dict) else "",
)
def test_invalid_constructor_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        KneeExoEnv(**kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"noise": {"angle_std_rad": "abc"}}, "angle_std_rad"),
        ({"randomize": {"cadence": 1.1}}, "cadence"),
        ({"randomize": {"torque_sensor_probability": "x"}}, "torque_sensor_probability"),
        ({"randomize": {"random_phase": "no"}}, "random_phase"),
        ({"reward_weights": 5}, "reward_weights"),
    ],
    ids=lambda x: repr(x) if isinstance(x, dict) else "",
)
def test_wrongly_typed_arguments_name_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        KneeExoEnv(**kwargs)


def test_invalid_arguments_through_make():
    with pytest.raises(ValueError, match="grf"):
        gym.make(ENV_ID, grf="foo")


@pytest.mark.parametrize(
    "csv_text, match",
    [
        ("t,hip_x,hip_y\n0,1,2\n", "missing column"),
        (GAIT_CSV.read_text().replace("\n0.005,", "\n0.005x,", 1), "line 3.*non-numeric"),
        ("", "empty"),
    ],
    ids=["missing-columns", "non-numeric", "empty"],
)
def test_malformed_gait_csv(tmp_path, csv_text, match):
    path = _gait_files(tmp_path, csv_text)
    with pytest.raises(ValueError, match=match) as err:
        KneeExoEnv(gait=str(path), grf="data")
    assert "bad_gait.csv" in str(err.value)


@pytest.mark.parametrize(
    "yaml_text, match",
    [
        ("stroke_ab_m: 0.09\nbogus_key: 1\n", "bogus_key"),
        ("area_a_m2: 1.0\n", "area_a_m2.*out of range"),
        ("stroke_ab_m: -0.1\n", "stroke_ab_m.*out of range"),
        ("rail_pressures_bar: [200.0, 1.0]\n", "rail_pressures_bar"),
        ("- just a list\n", "mapping"),
    ],
    ids=["unknown-key", "area-too-large", "negative-stroke", "rails-decreasing", "not-a-mapping"],
)
def test_bad_hydraulics_yaml(tmp_path, yaml_text, match):
    path = tmp_path / "bad_hydraulics.yaml"
    path.write_text(yaml_text)
    with pytest.raises(ValueError, match=match) as err:
        KneeExoEnv(hydraulics=str(path))
    if "rail_pressures" not in yaml_text:
        assert "bad_hydraulics.yaml" in str(err.value)


BAD_ACTIONS = [
    [0, 0, 0, 2],
    [-1, 0, 0, 0],
    [0, 0, 0],
    [0, 0, 0, 0, 0],
    [0.5, 0, 0, 0],
    np.array([0, 1, 0, 1.5]),
    [float("nan"), 0, 0, 0],
    np.int64(1),
]


@pytest.mark.parametrize("action", BAD_ACTIONS, ids=repr)
@pytest.mark.parametrize("through_make", [False, True], ids=["unwrapped", "make"])
def test_invalid_actions_raise_and_leave_state(action, through_make):
    env = gym.make(ENV_ID, noise="none") if through_make else KneeExoEnv(noise="none")
    env.reset(seed=0)
    good = np.array([0, 1, 1, 0])
    env.step(good)
    with pytest.raises(ValueError, match="action"):
        env.step(action)
    # a rejected action changes nothing: the next step equals that of an untouched env
    ref = KneeExoEnv(noise="none")
    ref.reset(seed=0)
    ref.step(good)
    assert_step_equal(env.step(good), ref.step(good))


def test_integer_valued_actions_of_other_dtypes_are_accepted():
    env = KneeExoEnv(noise="none")
    results = []
    for action in ([0, 1, 1, 0], np.array([0, 1, 1, 0], dtype=np.int32), np.array([0.0, 1.0, 1.0, 0.0]), (0, 1, 1, 0)):
        env.reset(seed=0)
        results.append(env.step(action))
    for r in results[1:]:
        assert_step_equal(results[0], r)


def test_wrongly_shaped_action_raises():
    env = KneeExoEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([[0, 1], [1, 0]]))


@pytest.mark.parametrize("level", [-1, 16, 100])
def test_force_level_wrapper_rejects_out_of_range(level):
    env = ForceLevelActions(KneeExoEnv())
    env.reset(seed=0)
    with pytest.raises(ValueError, match="force level"):
        env.step(level)


def test_force_level_wrapper_rejects_non_integer():
    env = ForceLevelActions(KneeExoEnv())
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(2.5)


def test_step_before_reset_raises():
    with pytest.raises(RuntimeError, match="reset"):
        KneeExoEnv().step(np.zeros(4, dtype=np.int64))
    with pytest.raises(gym.error.ResetNeeded):
        gym.make(ENV_ID).step(np.zeros(4, dtype=np.int64))


# -------------------------------------------------------------------------------------- rendering
def test_render_rgb_array():
    env = gym.make(ENV_ID, render_mode="rgb_array", noise="none")
    env.reset(seed=0)
    first = env.render()
    assert isinstance(first, np.ndarray) and first.dtype == np.uint8
    assert first.ndim == 3 and first.shape[2] == 3 and first.shape[0] > 100 and first.shape[1] > 100
    lowest = env.unwrapped.plant.levels.commands[0]
    for _ in range(4):
        env.step(lowest)
    second = env.render()
    assert second.shape == first.shape and second.dtype == np.uint8
    assert np.mean(np.any(second != first, axis=2)) > 0.001
    assert first.std() > 0  # not a blank frame
    env.close()
    env.close()  # closing twice is allowed


def test_render_without_mode_returns_none():
    env = KneeExoEnv()
    env.reset(seed=0)
    assert env.render() is None
    with pytest.raises(RuntimeError, match="reset"):
        KneeExoEnv(render_mode="rgb_array").render()
