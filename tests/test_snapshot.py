"""State snapshot / restore (``KneeExoEnv.get_state`` / ``set_state``): restoring and stepping
reproduces observations, rewards, infos and the run's metrics bit for bit, noise included."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from info_checks import assert_info_equal

from exo_env.env import KneeExoEnv
from exo_env.snapshot import EnvState, SnapshotMismatchError
from exo_harness.knee_exo import MISMATCH_SPREADS
from exo_harness.metrics import run_metrics
from exo_harness.trace import flatten_info


def _tracking(env: KneeExoEnv, obs: np.ndarray) -> np.ndarray:
    """Reference knee torque plus PD on the measured shank angle, on the nearest force level."""
    g = lambda name: float(obs[env.observation_names.index(name)])  # noqa: E731
    torque = (
        g("knee_torque_ref")
        + 500.0 * (g("shank_angle_ref") - g("shank_angle"))
        + 20.0 * (g("shank_rate_ref") - g("shank_rate"))
    )
    levels = env.plant.levels
    return levels.commands[int(np.argmin(np.abs(levels.forces_n - torque / max(g("transmission_ratio"), 1e-3))))]


def _run(env: KneeExoEnv, n: int) -> list[tuple]:
    """``n`` steps of the tracking controller from the environment's current observation."""
    obs, out = env._obs.copy(), []
    for _ in range(n):
        obs, reward, terminated, truncated, info = env.step(_tracking(env, obs))
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return out


def _assert_same(a: list[tuple], b: list[tuple]) -> None:
    assert len(a) == len(b)
    for (oa, ra, ta, ua, ia), (ob, rb, tb, ub, ib) in zip(a, b):
        assert oa.tobytes() == ob.tobytes()  # bit for bit, not approximately
        assert np.float64(ra).tobytes() == np.float64(rb).tobytes()
        assert (ta, ua) == (tb, ub)
        assert_info_equal(ia, ib)
    rows_a = [flatten_info(x[4]) for x in a]
    rows_b = [flatten_info(x[4]) for x in b]
    cols = lambda rows: {k: np.array([r[k] for r in rows]) for k in rows[0]}  # noqa: E731
    assert run_metrics(cols(rows_a)) == run_metrics(cols(rows_b))


def test_restore_reproduces_the_trajectory_bit_for_bit_with_noise():
    env = KneeExoEnv(noise="large", n_cycles=2)
    env.reset(seed=11)
    _run(env, 40)
    state = env.get_state()
    # long enough to cross the end of the pre-drawn noise block (a fresh block is drawn there)
    first = _run(env, 160)
    assert len(first) == 160
    env.set_state(state)
    _assert_same(first, _run(env, 160))
    # a second restore of the same snapshot (the snapshot itself is not consumed)
    env.set_state(state)
    _assert_same(first[:30], _run(env, 30))


def test_snapshot_is_a_copy():
    env = KneeExoEnv()
    env.reset(seed=0)
    state = env.get_state()
    s_before = state.S.copy()
    _run(env, 10)
    np.testing.assert_array_equal(state.S, s_before)  # stepping does not alter the snapshot
    assert not np.shares_memory(state.S, env._S)


def test_pickled_snapshot_restores_into_a_fresh_environment():
    env = KneeExoEnv(noise="small")
    env.reset(seed=5)
    _run(env, 25)
    blob = pickle.dumps(env.get_state())
    first = _run(env, 65)
    assert len(first) == 65

    fresh = KneeExoEnv(noise="small")  # never reset
    restored = pickle.loads(blob)
    assert isinstance(restored, EnvState)
    fresh.set_state(restored)
    _assert_same(first, _run(fresh, 65))


@pytest.mark.parametrize(
    "randomize",
    [
        {"mass_spread": 0.2, "friction_spread": 0.3, "cadence": (0.9, 1.1)},
        dict(MISMATCH_SPREADS),  # hydraulics and contact rebuilt too
    ],
)
def test_restore_rebuilds_a_randomised_plant(randomize):
    kw = {"randomize": randomize}
    env = KneeExoEnv(**kw)
    env.reset(seed=2)
    _run(env, 10)
    state = env.get_state()
    first = _run(env, 50)
    other = KneeExoEnv(**kw)
    other.reset(seed=99)  # another episode: other masses, friction and cadence
    assert other.plant.leg != env.plant.leg
    other.set_state(state)
    assert other.plant.leg == env.plant.leg and other.time_scale == env.time_scale
    assert other.plant.hydraulics == env.plant.hydraulics and other.plant.contact == env.plant.contact
    _assert_same(first, _run(other, 50))


@pytest.mark.parametrize(
    "kwargs, field",
    [({"dt": 0.005}, "dt"), ({"pressure_rails": 3}, "rail_pressures_bar"), ({"noise": "none"}, "noise")],
)
def test_a_snapshot_of_another_configuration_is_refused(kwargs, field):
    env = KneeExoEnv()
    env.reset(seed=0)
    state = env.get_state()
    other = KneeExoEnv(**kwargs)
    with pytest.raises(SnapshotMismatchError, match=field):
        other.set_state(state)


def test_bad_calls():
    env = KneeExoEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.get_state()
    with pytest.raises(TypeError, match="EnvState"):
        env.set_state({"S": np.zeros(3)})
