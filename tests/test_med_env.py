"""MedSwing-v0: API, checkers, seeding, pickling, vector envs, the plant through the env."""

from __future__ import annotations

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest

import exo_env  # noqa: F401  (registers the environments)
from exo_env.med.env import MedSwingEnv
from exo_env.med.wrappers import CmgTorqueCommand, NormalizedAction

ENV_ID = "exo_env/MedSwing-v0"
RECOMMENDATION = ("symmetric and normalized",)  # the checkers' advice for a [0, 5] N·m Box
WRAPPER_NOTES = ("different from the unwrapped", "Not able to test alternative render modes")


def _episode(env, action, seed=0, options=None):
    obs, info = env.reset(seed=seed, options=options)
    rewards, observations, infos = [], [obs], [info]
    while True:
        obs, r, term, trunc, info = env.step(np.array([action], np.float32) if np.isscalar(action) else action)
        rewards.append(r)
        observations.append(obs)
        infos.append(info)
        assert not trunc
        if term:
            return np.array(rewards), np.array(observations), infos


def _checked(env, allowed):
    from gymnasium.utils.env_checker import check_env as gym_check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env)
        sb3_check_env(env)
    return [str(w.message) for w in caught if not any(a in str(w.message) for a in allowed)]


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"actuator": "cmg", "noise": "small"},
        {"randomize": {"initial_state": True, "z_ref_range": (0.5, 0.9), "params": True}},
    ],
)
def test_checkers(kwargs):
    env = gym.make(ENV_ID, **kwargs).unwrapped
    assert _checked(env, RECOMMENDATION) == []
    assert _checked(NormalizedAction(gym.make(ENV_ID, **kwargs).unwrapped), WRAPPER_NOTES) == []


def test_spaces_and_names():
    env = gym.make(ENV_ID)
    assert env.action_space == gym.spaces.Box(np.float32([0.0]), np.float32([5.0]), dtype=np.float32)
    names = env.unwrapped.observation_names
    assert names[:5] == ("theta1", "theta2", "theta1_rate", "theta2_rate", "z")
    assert env.observation_space.shape == (len(names),)
    cmg = gym.make(ENV_ID, actuator="cmg")
    assert cmg.action_space.high[0] == pytest.approx(10.0)
    assert cmg.unwrapped.observation_names[-2:] == ("gimbal_angle", "momentum_remaining")
    assert env.spec.max_episode_steps is None  # the environment ends its episodes itself


@pytest.mark.parametrize("torque, z_expected", [(0.0, 0.4535), (5.0, 1.3695)])
def test_c2_zero_and_max_landings_through_the_env(torque, z_expected):
    rewards, obs, infos = _episode(gym.make(ENV_ID), torque)
    last = infos[-1]
    assert last["terminated_by"] == "heel_strike" and last["heel_strike"]
    assert abs(last["z_hs"] - z_expected) <= 2e-3
    assert obs[0][:4] == pytest.approx([-0.1479, 0.3980, 1.1123, -1.0205], abs=1e-4)
    # the return is -s J1 of the realised swing (Eq. 10): s = 1e-4, Q_z = 1e8, Q_u = 1
    n = len(rewards)
    j1 = 1e8 * (last["z_hs"] - 0.7) ** 2 + n * torque**2
    assert rewards.sum() == pytest.approx(-1e-4 * j1, rel=1e-9)
    assert last["momentum_used"] == pytest.approx(torque * last["t_hs"], rel=1e-9)
    assert obs[-1][4] == pytest.approx(last["z_hs"], abs=1e-6)  # z observed at the event


def test_start_phase_and_reset_options():
    env = MedSwingEnv(start_phase=0.5)
    obs, _ = env.reset(seed=0)
    swing = env.swing
    assert obs[:4] == pytest.approx(swing.state_at(0.5), abs=1e-6)
    assert obs[6] == pytest.approx(0.22) and obs[7] == pytest.approx(0.5)
    obs, info = env.reset(options={"z_ref": 0.8, "start_phase": 0.0})
    assert info["z_ref"] == 0.8 and obs[5] == pytest.approx(0.8)
    with pytest.raises(ValueError, match="start_phase"):
        env.reset(options={"start_phase": 1.0})
    with pytest.raises(ValueError, match="unknown key"):
        env.reset(options={"phase": 0.2})


def test_actions_clipped_and_reported_non_finite_rejected():
    env = MedSwingEnv()
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([7.0], np.float32))
    assert info["action_clipped"] and info["torque"] == 5.0
    _, _, _, _, info = env.step(np.array([-1.0], np.float32))
    assert info["action_clipped"] and info["torque"] == 0.0
    _, _, _, _, info = env.step(np.array([2.0], np.float32))
    assert not info["action_clipped"]
    for bad in (np.array([np.nan], np.float32), np.array([np.inf])):
        with pytest.raises(ValueError, match="action must be finite"):
            env.step(bad)
    with pytest.raises(ValueError, match="action must hold one number"):
        env.step(np.array([1.0, 2.0]))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"plant": "nms"}, "plant"),
        ({"z_ref": -1}, "z_ref"),
        ({"dt": 0}, "dt"),
        ({"substeps": 0}, "substeps"),
        ({"noise": "huge"}, "noise"),
        ({"noise": {"angle_std": 1}}, "noise"),
        ({"torque_limits": (3, 1)}, "torque_limits"),
        ({"disturbance": {"segment": "arm"}}, "segment"),
        ({"disturbance": {"onset_s": 0.0005}}, "onset_s"),
        ({"randomize": {"mass": 1}}, "randomize"),
        ({"reward_weights": (1,)}, "reward_weights"),
        ({"n_steps": 0}, "n_steps"),
        ({"slope_rad": 1.0}, "slope_rad"),
        ({"cgb": "unknown"}, "cgb preset"),
        ({"actuator": "cmg", "torque_limits": (0, 5)}, "torque_limits"),
        ({"start_phase": 1.0}, "start_phase"),
        ({"med_segment": "hip"}, "med_segment"),
    ],
)
def test_invalid_arguments_name_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MedSwingEnv(**kwargs)


def test_reproducible_by_seed_with_noise_and_randomisation():
    kw = {"noise": "small", "randomize": {"initial_state": True, "z_ref_range": (0.5, 0.9), "params": True}}
    a, b = MedSwingEnv(**kw), MedSwingEnv(**kw)
    rng = np.random.default_rng(5)
    actions = rng.uniform(0, 5, size=(200, 1)).astype(np.float32)
    for env in (a, b):
        env.reset(seed=11)
    trace = {id(a): [], id(b): []}
    for act in actions:
        for env in (a, b):
            obs, r, term, _, _ = env.step(act)
            trace[id(env)].append((obs.copy(), r))
            if term:
                env.reset()
    for (oa, ra), (ob, rb) in zip(trace[id(a)], trace[id(b)], strict=True):
        assert np.array_equal(oa, ob) and ra == rb
    c = MedSwingEnv(**kw)
    assert not np.array_equal(c.reset(seed=12)[0], a.reset(seed=11)[0])


def test_pickles_mid_episode():
    env = MedSwingEnv(noise="small", actuator="cmg")
    env.reset(seed=3)
    for _ in range(5):
        env.step(np.array([3.0], np.float32))
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(10):
        oa, ra, ta, _, ia = env.step(np.array([2.0], np.float32))
        ob, rb, tb, _, ib = clone.step(np.array([2.0], np.float32))
        assert np.array_equal(oa, ob) and ra == rb and ta == tb and ia["t"] == ib["t"]


def test_random_steps_stay_finite():
    """A short version of the 1e5-step check of ``python -m tools.bench env --env med-swing``: random actions
    over all options, disturbances that knock the walker over, no non-finite value anywhere."""
    configs = [
        {},
        {"actuator": "cmg"},
        {"noise": "small", "slope_rad": 0.1},
        {"disturbance": {"segment": "stance_leg", "amplitude": -400.0}},
        {"disturbance": {"segment": "hip", "amplitude": 500.0, "duration_s": 0.05}},
        {"torque_limits": (-5.0, 5.0), "randomize": {"params": True, "initial_state": (0.2, 2.0)}},
    ]
    reasons = set()
    for kw in configs:
        env = gym.make(ENV_ID, **kw)
        env.reset(seed=0)
        env.action_space.seed(0)
        for _ in range(400):
            obs, r, term, _, info = env.step(env.action_space.sample())
            assert np.all(np.isfinite(obs)) and math.isfinite(r) and env.observation_space.contains(obs)
            assert all(np.all(np.isfinite(v)) for v in info.values() if isinstance(v, (float, np.ndarray)))
            if term:
                reasons.add(info["terminated_by"])
                env.reset()
    assert "heel_strike" in reasons and reasons & {"leg_angle", "leg_rate"}


def test_failure_and_timeout_penalties():
    env = MedSwingEnv(disturbance={"segment": "stance_leg", "amplitude": -400.0})
    rewards, obs, infos = _episode(env, 0.0)
    assert infos[-1]["terminated_by"] in ("leg_angle", "leg_rate")
    assert rewards[-1] == pytest.approx(-1e-4 * 1e8 * 0.7**2)
    assert np.all(np.isfinite(obs))
    env = MedSwingEnv(t_max=0.1)
    rewards, _, infos = _episode(env, 0.0)
    assert infos[-1]["terminated_by"] == "no_heel_strike" and len(rewards) == 10
    assert rewards[-1] == pytest.approx(-1e4 * (infos[-1]["z"] - 0.7) ** 2)


def test_disturbance_and_slope_change_the_landing():
    z0 = _episode(MedSwingEnv(), 0.0)[2][-1]["z_hs"]
    fwd = _episode(MedSwingEnv(disturbance={"segment": "swing_leg", "amplitude": 20.0}), 0.0)[2][-1]["z_hs"]
    assert z0 < fwd  # a counter-clockwise pulse on the swing leg acts like the MED torque
    # a clockwise pulse holds the swing leg back: its foot never gets ahead and the walker falls
    back = _episode(MedSwingEnv(disturbance={"segment": "swing_leg", "amplitude": -5.0}), 0.0)[2][-1]
    assert back["terminated_by"] == "leg_angle" and "z_hs" not in back
    up = _episode(MedSwingEnv(slope_rad=math.radians(-3)), 0.0)[2][-1]
    assert up["z_hs"] == pytest.approx(0.5527, abs=1e-3)  # (the slope physics itself: test_med_cgb)


def test_cmg_actuator_budget_and_torque_command():
    env = MedSwingEnv(actuator="cmg")
    env.reset(seed=0)
    h_max = env.actuator.h_max
    gamma = 0.0
    for _ in range(20):
        obs, _, term, _, info = env.step(np.array([6.0], np.float32))
        gamma += 6.0 * 0.01
        assert info["gimbal_angle"] == pytest.approx(gamma, abs=1e-12)
        assert info["momentum_remaining"] == pytest.approx(h_max - info["momentum_used"], abs=1e-9)  # Eq. 18, A6
        assert info["torque"] == pytest.approx(h_max * (math.sin(gamma) - math.sin(gamma - 0.06)) / 0.01, rel=1e-9)
        assert obs[-1] == pytest.approx(info["momentum_remaining"], abs=1e-6)
        if term:
            break
    # the torque wrapper: a constant 2 N·m request is met while the gimbal is far from the singularity
    w = CmgTorqueCommand(MedSwingEnv(actuator="cmg"))
    w.reset(seed=0)
    _, _, _, _, info = w.step(np.array([2.0], np.float32))
    assert info["torque"] == pytest.approx(2.0, rel=1e-3)
    # at the singularity no torque is available
    s = MedSwingEnv(actuator="cmg")
    s.reset(seed=0)
    s.unwrapped._A[3] = math.pi / 2
    _, _, _, _, info = s.step(np.array([0.1], np.float32))
    assert info["singular"] and abs(info["torque"]) < 1e-3


def test_multi_step_walking_of_the_passive_walker():
    """The Goswami walker from its period-one post-impact state walks on, step after step."""
    env = MedSwingEnv(cgb="goswami1998", n_steps=4, z_ref=0.5356, t_max=1.5)
    alpha, w1, w2 = 0.27113, 1.0933, 0.3773
    _, obs, infos = _episode(env, 0.0, options={"state": [-alpha, alpha, w1, w2]})
    strikes = [i for i in infos if i["heel_strike"]]
    assert infos[-1]["terminated_by"] == "heel_strike" and len(strikes) == 4
    assert [s["n_heel_strikes"] for s in strikes] == [1, 2, 3, 4]
    for s in strikes:
        assert s["z_hs"] == pytest.approx(2 * math.sin(alpha), abs=2e-3)
    assert infos[-1]["t_hs"] == pytest.approx(4 * 0.7339, abs=5e-3)
    assert sorted({float(o[8]) for o in obs}) == [0.0, 1.0]  # the MED leg alternates between swing and stance


def test_vector_env():
    envs = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="sync")
    obs, _ = envs.reset(seed=[0, 1, 2])
    assert obs.shape == (3, 10)
    for _ in range(80):  # past the first episode ends (autoreset)
        obs, r, *_ = envs.step(np.full((3, 1), 1.0, np.float32))
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(r))
    envs.close()
    sync = gym.vector.SyncVectorEnv([lambda: gym.make(ENV_ID) for _ in range(2)])
    obs, _ = sync.reset(seed=0)
    assert obs.shape == (2, 10)
    sync.close()


def test_render_rgb_array_and_checker():
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for _ in range(20):
        env.step(np.array([5.0], np.float32))
    later = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert first.shape == later.shape and not np.array_equal(first, later)
    env.close()
    assert _checked(gym.make(ENV_ID, render_mode="rgb_array").unwrapped, RECOMMENDATION) == []
    with pytest.raises(ValueError, match="render_mode"):
        MedSwingEnv(render_mode="human")


def test_discrete_torque_wrapper():
    from exo_env.med.wrappers import DiscreteTorque

    env = DiscreteTorque(gym.make(ENV_ID), levels=11)
    assert env.action_space == gym.spaces.Discrete(11)
    env.reset(seed=0)
    _, _, _, _, info = env.step(3)
    assert info["torque"] == pytest.approx(1.5)
    assert _checked(DiscreteTorque(gym.make(ENV_ID).unwrapped), WRAPPER_NOTES) == []


def test_late_start_lands_and_describe():
    env = MedSwingEnv(start_phase=0.9)
    _, _, infos = _episode(env, 0.0)
    assert infos[-1]["terminated_by"] == "heel_strike"
    assert infos[-1]["t_hs"] < 0.1 and infos[-1]["z_hs"] == pytest.approx(env.swing.z_hs_m, abs=0.05)
    d = env.describe()
    assert d.cgb == env.cgb and d.c_hip_m == pytest.approx(-0.0088, abs=1e-4) and d.index("z") == 4
    assert d.torque_limits == (0.0, 5.0) and d.dt == 0.01


def test_sb3_vector_env_and_a_short_ppo_run():
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.logger import Logger

    from exo_env.med.wrappers import NormalizedAction

    venv = make_vec_env(lambda: NormalizedAction(gym.make(ENV_ID)), n_envs=2, seed=0)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.set_logger(Logger(folder=None, output_formats=[]))  # no SB3-<date> directory in the temp dir
    model.learn(total_timesteps=128)
    obs = venv.reset()
    action, _ = model.predict(obs, deterministic=True)
    obs, rewards, _, _ = venv.step(action)
    assert np.all(np.isfinite(obs)) and np.all(np.isfinite(rewards))
    venv.close()


def test_model_cgb_changes_the_description_not_the_plant():
    plant = MedSwingEnv(cgb="opensim_subject01_landing")
    mismatched = MedSwingEnv(cgb="opensim_subject01_landing", model_cgb="kreuk2021_table2")
    nominal = MedSwingEnv()
    landings = [_episode(e, 0.0)[2][-1]["z_hs"] for e in (plant, mismatched, nominal)]
    assert landings[0] == landings[1]  # the same plant, bit for bit
    assert abs(landings[0] - landings[2]) > 0.05  # and a different one from Table II's
    assert mismatched.describe().cgb == nominal.cgb and plant.describe().cgb == plant.cgb
    with pytest.raises(Exception, match="no_such_fit"):
        MedSwingEnv(model_cgb="no_such_fit")


def test_the_description_names_the_environment_and_its_action_space():
    d = MedSwingEnv(actuator="cmg").describe()
    assert d.env_id == "exo_env/MedSwing-v0" and d.plant == "cgb"
    assert d.action_space == MedSwingEnv(actuator="cmg").action_space and d.action_space.shape == (1,)
    from exo_env.env import KneeExoEnv

    k = KneeExoEnv()
    assert k.describe().env_id == "exo_env/KneeExo-v0" and k.describe().action_space == k.action_space
