"""Vectorised KneeExo-v0 (``exo_env.vector``).

The references are independent of the batch: single ``KneeExoEnv`` instances stepped one by one
(bit-for-bit equality of observations, rewards, ends and infos, across autoresets, with and
without domain randomisation, on one and on several threads), Gymnasium's own
``SyncVectorEnv`` for the Gymnasium front end (its autoreset modes and info batching), and
SB3's wrappers and PPO for the ``VecEnv`` contract.
"""

from __future__ import annotations

import copy
import pickle

import gymnasium as gym
import numba
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from info_checks import assert_info_equal

import exo_env  # noqa: F401  (registers the environment)
from exo_env.env import KneeExoEnv
from exo_env.vector import KneeExoVecEnv, KneeExoVectorEnv

N = 3
SEED = 11
N_STEPS = 300
RANDOMIZED = {
    "noise_level": (0.0, 1.0),
    "torque_sensor_probability": 0.5,
    "cadence": (0.85, 1.15),
    "mass_spread": 0.1,
    "friction_spread": 0.2,
    "random_phase": True,
}
CONFIGS = {
    "default": {},
    "randomized": {"randomize": RANDOMIZED},
    # episodes longer than the 128-step noise block: the block is redrawn mid-episode
    "two-cycles-large-noise": {"n_cycles": 2, "noise": "large"},
}
THREADS = sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)})
_REF = KneeExoEnv()
NAMES = _REF.observation_names
LEVELS = _REF.plant.levels


# ------------------------------------------------------------------------------- shared utilities
def tracking_command(obs: np.ndarray) -> np.ndarray:
    """Feed-forward of the reference knee torque plus PD on the shank angle, nearest force level
    (tracks the gait through whole episodes, so they end by truncation)."""

    def g(name: str) -> float:
        return float(obs[NAMES.index(name)])

    torque = (
        g("knee_torque_ref")
        + 500.0 * (g("shank_angle_ref") - g("shank_angle"))
        + 20.0 * (g("shank_rate_ref") - g("shank_rate"))
    )
    force = torque / max(g("transmission_ratio"), 1e-3)
    return LEVELS.commands[int(np.argmin(np.abs(LEVELS.forces_n - force)))].astype(np.int64)


def policy(obs: np.ndarray, t: int, rng: np.random.Generator) -> np.ndarray:
    """Row 0 tracks, row 1 acts at random (short episodes ending in termination), row 2 tracks
    with bursts of random actions; further rows alternate."""
    actions = rng.integers(0, 2, size=(len(obs), 4))
    for i in range(len(obs)):
        if i % 3 == 0 or (i % 3 == 2 and t % 60 >= 8):
            actions[i] = tracking_command(obs[i])
    return actions


def assert_batched_equal(a: dict, b: dict, where: str = "infos") -> None:
    """Gymnasium vector infos: same keys, arrays (values and dtype), masks, nested dicts."""
    assert a.keys() == b.keys(), where
    for key in a:
        x, y = a[key], b[key]
        if isinstance(x, dict):
            assert_batched_equal(x, y, f"{where}[{key}]")
        elif x.dtype == object:
            assert len(x) == len(y), key
            for xi, yi in zip(x, y):
                if isinstance(xi, np.ndarray):
                    np.testing.assert_array_equal(xi, yi, err_msg=f"{where}[{key}]")
                else:
                    assert xi == yi, f"{where}[{key}]"
        else:
            np.testing.assert_array_equal(x, y, err_msg=f"{where}[{key}]")
            assert x.dtype == y.dtype, f"{where}[{key}]"


# ------------------------------------------------------------------ SB3 VecEnv = single envs
@pytest.mark.parametrize("n_threads", THREADS)
@pytest.mark.parametrize("config", list(CONFIGS), ids=str)
def test_sb3_vec_env_matches_single_envs_bit_for_bit(config, n_threads):
    kwargs = CONFIGS[config]
    venv = KneeExoVecEnv(N, n_threads=n_threads, **kwargs)
    singles = [KneeExoEnv(**kwargs) for _ in range(N)]
    assert venv.seed(SEED) == [SEED + i for i in range(N)]
    obs = venv.reset()
    for i, env in enumerate(singles):
        o, info = env.reset(seed=SEED + i)
        np.testing.assert_array_equal(obs[i], o)
        assert_info_equal(venv.reset_infos[i], info)
    rng = np.random.default_rng(0)
    ends = {"terminated": 0, "truncated": 0}
    for t in range(N_STEPS):
        actions = policy(obs, t, rng)
        obs, rewards, dones, infos = venv.step(actions)
        assert rewards.dtype == np.float64 and dones.dtype == np.bool_
        for i, env in enumerate(singles):
            o, r, term, trunc, info = env.step(actions[i])
            assert rewards[i] == r, (t, i)
            assert dones[i] == (term or trunc), (t, i)
            step_info = dict(infos[i])
            assert step_info.pop("TimeLimit.truncated") == (trunc and not term)
            if term or trunc:
                ends["terminated" if term else "truncated"] += 1
                np.testing.assert_array_equal(step_info.pop("terminal_observation"), o)
                o, reset_info = env.reset()
                assert_info_equal(venv.reset_infos[i], reset_info)
            else:
                assert "terminal_observation" not in step_info
            assert_info_equal(step_info, info)
            np.testing.assert_array_equal(obs[i], o, err_msg=f"step {t}, sub-environment {i}")
    # the comparison crossed both kinds of episode end
    assert ends["terminated"] >= 2 and ends["truncated"] >= 1, ends
    venv.close()


def test_randomization_differs_between_sub_environments():
    venv = KneeExoVecEnv(N, randomize=RANDOMIZED)
    venv.seed(SEED)
    venv.reset()
    periods = [env.plant.gait.period_s for env in venv.envs]
    assert len(set(periods)) == N
    np.testing.assert_array_equal(venv._batch.PK[:, 0], periods)  # the batch steps each row's own plant
    assert len({env._t0 for env in venv.envs}) == N


def test_env_method_reset_and_step_keep_rows_consistent():
    """A sub-environment reset (plant rebuilt) or stepped directly through env_method is what
    the batch then continues from."""
    venv = KneeExoVecEnv(N, **CONFIGS["randomized"])
    venv.seed(SEED)
    obs = venv.reset()
    ref = KneeExoEnv(**CONFIGS["randomized"])
    ref_obs, _ = ref.reset(seed=99)
    [(o, _)] = venv.env_method("reset", seed=99, indices=[1])
    np.testing.assert_array_equal(o, ref_obs)
    a = np.array([1, 0, 1, 0])
    [step] = venv.env_method("step", a, indices=1)
    np.testing.assert_array_equal(step[0], ref.step(a)[0])
    rng = np.random.default_rng(1)
    for _t in range(40):
        actions = rng.integers(0, 2, size=(N, 4))
        obs, rewards, _, _ = venv.step(actions)
        o, r, term, trunc, _ = ref.step(actions[1])
        if term or trunc:
            o, _ = ref.reset()
        np.testing.assert_array_equal(obs[1], o)
        assert rewards[1] == r


@pytest.mark.parametrize("cls", [KneeExoVecEnv, KneeExoVectorEnv])
def test_lean_infos_same_trajectory(cls):
    full, lean = cls(N, noise="small"), cls(N, noise="small", full_info=False)
    if cls is KneeExoVecEnv:
        full.seed(SEED), lean.seed(SEED)
        np.testing.assert_array_equal(full.reset(), lean.reset())
    else:
        (obs, _), (obs_lean, info_lean) = full.reset(seed=SEED), lean.reset(seed=SEED)
        np.testing.assert_array_equal(obs, obs_lean)
        assert info_lean == {}
    rng = np.random.default_rng(0)
    for _t in range(80):
        actions = rng.integers(0, 2, size=(N, 4))
        a, b = full.step(actions), lean.step(actions)
        for x, y in zip(a[:-1], b[:-1]):
            np.testing.assert_array_equal(x, y)
        infos, infos_lean = a[-1], b[-1]
        if cls is KneeExoVecEnv:
            for info, info_lean in zip(infos, infos_lean):
                assert info_lean.keys() == {"terminated_by", "TimeLimit.truncated"} | (
                    {"terminal_observation"} if "terminal_observation" in info else set()
                )
                assert all(np.array_equal(info_lean[k], info[k]) for k in info_lean)
        else:
            assert set(infos_lean) <= {"terminated_by", "_terminated_by"}
            assert_batched_equal(infos_lean, {k: infos[k] for k in infos_lean})
    with pytest.raises(ValueError, match="full_info"):
        cls(1, full_info="no")


@pytest.mark.parametrize(
    "make_copy", [copy.deepcopy, lambda v: pickle.loads(pickle.dumps(v))], ids=["deepcopy", "pickle"]
)
def test_copy_mid_episode_continues_identically(make_copy):
    venv = KneeExoVecEnv(N, **CONFIGS["randomized"])
    venv.seed(SEED)
    venv.reset()
    rng = np.random.default_rng(2)
    actions = rng.integers(0, 2, size=(200, N, 4))
    for a in actions[:30]:
        venv.step(a)
    clone = make_copy(venv)
    for a in actions[30:]:
        out, out_clone = venv.step(a), clone.step(a)
        for x, y in zip(out[:3], out_clone[:3]):
            np.testing.assert_array_equal(x, y)
        for info, info_clone in zip(out[3], out_clone[3]):
            info, info_clone = dict(info), dict(info_clone)
            if "terminal_observation" in info:
                np.testing.assert_array_equal(info.pop("terminal_observation"), info_clone.pop("terminal_observation"))
            assert_info_equal(info, info_clone)


def test_max_episode_steps_truncates_like_time_limit():
    venv = KneeExoVecEnv(2, noise="none", max_episode_steps=7)
    ref = gym.make("exo_env/KneeExo-v0", noise="none", max_episode_steps=7)
    venv.seed(0)
    hold = np.tile(tracking_command(venv.reset()[0]), (2, 1))
    ref.reset(seed=0)
    for _k in range(1, 8):
        _, _, dones, infos = venv.step(hold)
        _, _, term, trunc, _ = ref.step(hold[0])
        assert dones[0] == (term or trunc)
    assert dones.all() and trunc and infos[0]["TimeLimit.truncated"]
    with pytest.raises(ValueError, match="max_episode_steps"):
        KneeExoVecEnv(1, max_episode_steps=0)


# -------------------------------------------------------- Gymnasium VectorEnv = SyncVectorEnv
@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP], ids=lambda m: m.value)
@pytest.mark.parametrize("config", ["default", "randomized"])
def test_gymnasium_vector_env_matches_sync_vector_env(config, mode):
    kwargs = CONFIGS[config]
    venv = KneeExoVectorEnv(N, autoreset_mode=mode, **kwargs)
    sync = gym.vector.SyncVectorEnv([lambda: KneeExoEnv(**kwargs) for _ in range(N)], autoreset_mode=mode)
    obs, infos = venv.reset(seed=SEED)
    obs_ref, infos_ref = sync.reset(seed=SEED)
    np.testing.assert_array_equal(obs, obs_ref)
    assert_batched_equal(infos, infos_ref)
    rng = np.random.default_rng(0)
    n_done = 0
    for t in range(N_STEPS):
        actions = policy(obs_ref, t, rng)
        obs, rewards, term, trunc, infos = venv.step(actions)
        obs_ref, rewards_ref, term_ref, trunc_ref, infos_ref = sync.step(actions)
        np.testing.assert_array_equal(obs, obs_ref, err_msg=f"step {t}")
        np.testing.assert_array_equal(rewards, rewards_ref)
        assert rewards.dtype == rewards_ref.dtype
        np.testing.assert_array_equal(term, term_ref)
        np.testing.assert_array_equal(trunc, trunc_ref)
        assert_batched_equal(infos, infos_ref, f"step {t}")
        n_done += int((term | trunc).sum())
    assert n_done >= 4
    venv.close()
    sync.close()


def test_usable_as_vector_entry_point_of_make_vec():
    """Registered as a ``vector_entry_point``, ``gymnasium.make_vec`` builds it (with the spec's
    time limit) and it runs like the "sync" vectorisation of the same id."""
    env_id = "exo_env_test/KneeExoVectorised-v0"
    if env_id not in gym.registry:
        gym.register(
            id=env_id,
            entry_point="exo_env.env:KneeExoEnv",
            vector_entry_point="exo_env.vector:KneeExoVectorEnv",
            max_episode_steps=40,
        )
    venv = gym.make_vec(env_id, num_envs=2, noise="none")
    sync = gym.make_vec(env_id, num_envs=2, vectorization_mode="sync", noise="none")
    assert isinstance(venv.unwrapped, KneeExoVectorEnv) and venv.unwrapped._batch.max_episode_steps == 40
    obs, _ = venv.reset(seed=0)
    obs_ref, _ = sync.reset(seed=0)
    n_trunc = 0
    for t in range(90):
        actions = np.stack([tracking_command(o) for o in obs_ref])
        obs, rewards, term, trunc, infos = venv.step(actions)
        obs_ref, rewards_ref, term_ref, trunc_ref, infos_ref = sync.step(actions)
        np.testing.assert_array_equal(obs, obs_ref)
        np.testing.assert_array_equal(rewards, rewards_ref)
        np.testing.assert_array_equal(term, term_ref)
        np.testing.assert_array_equal(trunc, trunc_ref)
        assert_batched_equal(infos, infos_ref, f"step {t}")
        n_trunc += int(trunc.sum())
    assert n_trunc == 4  # the spec's 40-step limit, twice per sub-environment
    venv.close()
    sync.close()


def test_gymnasium_disabled_autoreset_with_reset_mask():
    kwargs = {"noise": "none", "max_angle_error_deg": 5.0}
    venv = KneeExoVectorEnv(2, autoreset_mode="Disabled", **kwargs)
    sync = gym.vector.SyncVectorEnv(
        [lambda: KneeExoEnv(**kwargs) for _ in range(2)], autoreset_mode=AutoresetMode.DISABLED
    )
    assert venv.metadata["autoreset_mode"] is AutoresetMode.DISABLED
    venv.reset(seed=3)
    sync.reset(seed=3)
    lowest = np.tile(LEVELS.commands[0], (2, 1))  # drives both shanks off the reference
    for _ in range(30):
        obs, _, term, _, infos = venv.step(lowest)
        obs_ref, _, term_ref, _, _ = sync.step(lowest)
        np.testing.assert_array_equal(obs, obs_ref)
        np.testing.assert_array_equal(term, term_ref)
        if term.any():
            break
    assert term.all() and list(infos["terminated_by"]) == ["angle-error"] * 2
    with pytest.raises(RuntimeError, match=r"sub-environment\(s\) \[0, 1\].*reset_mask"):
        venv.step(lowest)
    mask = np.array([False, True])
    obs, infos = venv.reset(options={"reset_mask": mask})
    obs_ref, infos_ref = sync.reset(options={"reset_mask": mask})
    np.testing.assert_array_equal(obs, obs_ref)
    assert_batched_equal(infos, infos_ref)
    with pytest.raises(RuntimeError, match=r"sub-environment\(s\) \[0\]"):
        venv.step(lowest)
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": np.zeros(2, dtype=bool)})
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reset_mask": [True, False]})


def test_gymnasium_api_shapes_spaces_and_next_step_autoreset():
    venv = KneeExoVectorEnv(N, noise="none", max_angle_error_deg=5.0)
    n_obs = len(NAMES)
    assert isinstance(venv, gym.vector.VectorEnv) and venv.num_envs == N
    assert venv.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert venv.single_observation_space == _REF.observation_space
    assert venv.single_action_space == _REF.action_space
    assert venv.observation_space.shape == (N, n_obs) and venv.observation_space.dtype == np.float32
    # batched as Gymnasium batches a MultiDiscrete space (an integer Box of N rows)
    assert venv.action_space == gym.vector.utils.batch_space(_REF.action_space, N)
    assert venv.action_space.shape == (N, 4) and venv.action_space.dtype == np.int64
    obs, infos = venv.reset(seed=[5, 6, 7])
    assert obs.shape == (N, n_obs) and obs.dtype == np.float32 and obs in venv.observation_space
    assert infos["pressures"].shape == (N, 4) and infos["_pressures"].all() and "terminated_by" not in infos
    assert venv.np_random_seed == (5, 6, 7)
    first = obs.copy()
    lowest = np.tile(LEVELS.commands[0], (N, 1))
    for _k in range(1, 20):
        obs, rewards, term, trunc, infos = venv.step(lowest)
        assert obs.shape == (N, n_obs) and rewards.shape == term.shape == trunc.shape == (N,)
        assert obs in venv.observation_space
        if term.any():
            break
    assert term.all() and (rewards < 0).all()
    # the next step resets instead of stepping: its action is ignored, even an invalid one
    obs, rewards, term, trunc, infos = venv.step(np.full((N, 4), 99))
    np.testing.assert_array_equal(obs, first)
    assert not (term | trunc).any() and (rewards == 0).all()
    np.testing.assert_array_equal(infos["t"], np.zeros(N))
    assert "terminated_by" not in infos
    obs, *_, infos = venv.step(lowest)
    np.testing.assert_allclose(infos["t"], 0.01)
    assert list(infos["terminated_by"]) == [""] * N
    assert venv.get_attr("n_steps") == tuple(env.n_steps for env in venv.envs)
    assert all(d.n_rails == 2 for d in venv.call("describe"))
    venv.set_attr("max_angle_error_deg", [10.0, 11.0, 12.0])
    assert venv.get_attr("max_angle_error_deg") == (10.0, 11.0, 12.0)
    with pytest.raises(ValueError, match="3 values"):
        venv.set_attr("max_angle_error_deg", [1.0])
    with pytest.raises(ValueError, match="3 entries"):
        venv.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="autoreset_mode"):
        KneeExoVectorEnv(1, autoreset_mode="sometimes")
    venv.close()
    assert venv.closed


# ----------------------------------------------------------------------------- SB3 contract
def test_sb3_wrappers_and_vec_env_methods():
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

    venv = KneeExoVecEnv(N, noise="none")
    assert isinstance(venv, VecEnv) and venv.num_envs == N
    assert venv.observation_space == _REF.observation_space and venv.action_space == _REF.action_space
    wrapped = VecNormalize(VecMonitor(venv))
    wrapped.seed(0)
    obs = wrapped.reset()
    assert obs.shape == (N, len(NAMES))
    rng = np.random.default_rng(0)
    episodes = []
    for _ in range(120):
        obs, rewards, dones, infos = wrapped.step(rng.integers(0, 2, size=(N, 4)))
        assert obs.shape == (N, len(NAMES)) and rewards.shape == (N,) and np.isfinite(obs).all()
        for info, done in zip(infos, dones):
            if done:
                assert info["terminal_observation"].shape == (len(NAMES),)
                episodes.append(info["episode"])
    assert episodes and all(e["l"] >= 1 for e in episodes)
    assert venv.get_attr("n_steps") == [env.n_steps for env in venv.envs]
    assert len(venv.env_method("describe", indices=[0, 2])) == 2
    venv.set_attr("max_angle_error_deg", 7.0, indices=1)
    assert venv.get_attr("max_angle_error_deg") == [20.0, 7.0, 20.0]
    assert venv.env_is_wrapped(gym.Wrapper) == [False] * N
    assert venv.has_attr("plant") and not venv.has_attr("no_such_attribute")
    with pytest.raises(RuntimeError, match="step_async"):
        venv.step_wait()
    wrapped.close()


def test_ppo_learns_on_it():
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import Logger

    venv = KneeExoVecEnv(2, noise="none")
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.set_logger(Logger(folder=None, output_formats=[]))  # no SB3-<date> directory in the temp dir
    model.learn(total_timesteps=64)
    action, _ = model.predict(venv.reset()[0], deterministic=True)
    assert action.shape == (4,)


# -------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("front", ["sb3", "gymnasium"])
def test_invalid_actions_name_the_sub_environment_and_change_nothing(front):
    make = (lambda: KneeExoVecEnv(N, noise="none")) if front == "sb3" else (lambda: KneeExoVectorEnv(N, noise="none"))
    venv, ref = make(), make()

    def reset(v):
        if front == "sb3":
            v.seed(0)
            return v.reset()
        return v.reset(seed=0)[0]

    reset(venv)
    reset(ref)
    good = np.array([[0, 1, 1, 0], [1, 1, 0, 0], [0, 0, 1, 1]])
    bad_range, bad_fraction, bad_nan = good.copy(), good.astype(float), good.astype(float)
    bad_range[2, 3] = 2
    negative = good.copy()
    negative[1, 1] = -1
    bad_fraction[1, 0] = 0.5
    bad_nan[0, 2] = np.nan
    for actions, match in [
        (bad_range, r"sub-environment 2: .*\[0, 1\]"),
        (negative, "sub-environment 1"),
        (bad_fraction, "sub-environment 1: .*integer"),
        (bad_nan, "sub-environment 0"),
        (good[:, :3], r"shape \(3, 4\)"),
        (good[:2], r"shape \(3, 4\)"),
        (np.array([["a"] * 4] * N), "integer"),
    ]:
        with pytest.raises(ValueError, match=match):
            venv.step(actions)
    # integer-valued actions of other dtypes are fine, and the rejected ones changed nothing
    out, out_ref = venv.step(good.astype(np.float32)), ref.step(good.tolist())
    np.testing.assert_array_equal(out[0], out_ref[0])
    np.testing.assert_array_equal(out[1], out_ref[1])


@pytest.mark.parametrize("num_envs", [0, -2, 1.5, True, "4", None])
@pytest.mark.parametrize("cls", [KneeExoVecEnv, KneeExoVectorEnv])
def test_num_envs_must_be_a_positive_integer(cls, num_envs):
    with pytest.raises(ValueError, match="num_envs must be an integer >= 1"):
        cls(num_envs)


@pytest.mark.parametrize("n_threads", [0, 10**6, 1.5, True])
def test_bad_thread_count(n_threads):
    with pytest.raises(ValueError, match="n_threads"):
        KneeExoVecEnv(2, n_threads=n_threads)


def test_bad_env_argument_is_reported_by_the_env():
    with pytest.raises(ValueError, match="n_cycles"):
        KneeExoVecEnv(2, n_cycles=0)


@pytest.mark.parametrize("cls", [KneeExoVecEnv, KneeExoVectorEnv])
def test_step_before_reset_raises(cls):
    venv = cls(2)
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros((2, 4), dtype=np.int64))


def test_bench_train_smoke():
    """``python -m tools.bench train`` on a tiny workload: every candidate timed under each action workload,
    ratios against DummyVecEnv, the decision time of the shipped policy's controller as the
    headline when it ships."""
    pytest.importorskip("stable_baselines3")
    from tools.bench.train import WORKLOADS, _shipped_policy_available, bench_train

    res = bench_train(n_envs=2, n_steps=40, rounds=1, chunk=5, subproc=False, ppo_calls=20)
    assert list(res["workloads"]) == [w for w in WORKLOADS if w != "policy" or _shipped_policy_available()]
    for w in res["workloads"].values():
        table = w["table"]
        assert table["DummyVecEnv"]["ratio_to_dummy"] == 1.0
        assert all(row["steps_per_s"] > 0 and row["ratio_to_dummy"] > 0 for row in table.values())
        assert w["ratio"] == table[res["train"]]["ratio_to_dummy"]
        assert w["ratio_full_info"] == table[res["main"]]["ratio_to_dummy"]
    with pytest.raises(ValueError, match="workloads"):
        bench_train(n_envs=2, workloads=("greedy",))
    ppo = res["ppo"]
    assert ppo["median_us"] == ppo[ppo["headline"]]["median_us"] > 0


def test_replayed_controller_actions_reproduce_the_closed_loop():
    """The benchmark's controller workload: replaying PD + FSA2's recorded commands on a
    differently seeded environment (other noise) gives the same plant trajectory, so every
    replayed episode runs its full length, as in closed loop."""
    from tools.bench.train import controller_actions

    actions = controller_actions(2, seed=0)
    env = KneeExoEnv()
    assert actions.shape == (env.n_steps, 2, 4)
    recorded = KneeExoEnv()
    recorded.reset(seed=1)  # the run sub-environment 1's commands were recorded on: its closed loop
    env.reset(seed=99)  # other noise
    for k in range(actions.shape[0]):
        *_, info_c = recorded.step(actions[k, 1])
        _, _, term, trunc, info = env.step(actions[k, 1])
        assert info["shank_angle"] == info_c["shank_angle"] and np.array_equal(info["pressures"], info_c["pressures"])
        assert not term and trunc == (k == actions.shape[0] - 1)


def test_sampled_policy_actions_are_reproducible():
    """The policy workload: the shipped policy's sampled commands depend on the seed only."""
    from tools.bench.train import _shipped_policy_available, controller_actions

    if not _shipped_policy_available():
        pytest.skip("needs torch and the shipped PPO policy")
    a, b = (
        controller_actions(1, seed=3, controller="ppo-sampled"),
        controller_actions(1, seed=3, controller="ppo-sampled"),
    )
    assert np.array_equal(a, b) and a.shape[0] == KneeExoEnv().n_steps
    assert not np.array_equal(a, controller_actions(1, seed=4, controller="ppo-sampled"))
