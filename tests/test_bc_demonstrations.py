"""The demonstration collector (agents.demonstrations): its labels are the expert's decisions,
the executed levels reach the plant, the force-level mapping round-trips."""

from __future__ import annotations

import numpy as np
import pytest

from agents.demonstrations import LevelMap, collect, dart_behaviour, tell_applied_level
from exo_env.env import KneeExoEnv
from exo_harness.harness import make_controller

ENV = {
    "gait": "opensim_subject01",
    "noise": "small",
    "n_cycles": 1,
    "preview_steps": 5,
    "randomize": {
        "gaits": ["opensim_subject01", "sm2019_2014001_c1"],
        "noise_level": [0.0, 1.0],
        "torque_sensor_probability": 0.5,
        "cadence": [0.9, 1.1],
        "mass_spread": 0.1,
        "random_phase": True,
    },
}


def _row_of(commands: np.ndarray, command: np.ndarray) -> int:
    (rows,) = np.nonzero(np.all(commands == np.asarray(command), axis=1))
    assert len(rows) == 1
    return int(rows[0])


def test_labels_are_the_experts_decisions_in_its_own_closed_loop():
    """Expert in control, no perturbation: the collector's observations and labels are those of
    the expert run on a plain KneeExoEnv (same seed, automatic restarts), the labels the index
    of the returned valve command in the environment's force-level table."""
    steps, seed = 300, 7
    demo = collect(ENV, 1, steps, seed, lambda: make_controller("mpc-long"))
    env = KneeExoEnv(**ENV)
    commands = env.plant.levels.commands
    expert = make_controller("mpc-long")
    obs, _ = env.reset(seed=seed)
    expert.reset(seed, env.describe())
    want_obs, want_lab, restarts = [], [], 0
    for _ in range(steps):
        cmd = expert.act(obs.copy())
        want_obs.append(obs.copy())
        want_lab.append(_row_of(commands, cmd))
        obs, _, term, trunc, _ = env.step(cmd)
        if term or trunc:
            restarts += 1
            obs, _ = env.reset()
            expert.reset(None, env.describe())
    assert restarts >= 1  # the short episodes (random phase) exercise the expert's reset
    np.testing.assert_array_equal(demo.obs, np.asarray(want_obs, dtype=np.float32))
    np.testing.assert_array_equal(demo.labels, want_lab)
    np.testing.assert_array_equal(demo.executed, demo.labels)
    assert demo.n_episodes == restarts and demo.episode_starts.sum() == 1 + restarts


def test_dart_executes_the_perturbed_level_and_labels_the_experts():
    """With perturbations the next observation's valve command is the executed level's, the
    executed level differs from the label by at most the span, and the share is as asked."""
    demo = collect(ENV, 2, 120, 3, lambda: make_controller("mpc-long"), behaviour=dart_behaviour(0.3, 2, 16))
    commands = KneeExoEnv(**ENV).plant.levels.commands
    off = demo.executed != demo.labels
    assert 0.15 < off.mean() < 0.45
    assert np.all(np.abs(demo.executed - demo.labels) <= 2)
    names = KneeExoEnv(**ENV).observation_names
    valves = [names.index(f"valve_{c}") for c in "abcd"]
    n = 2
    for t in range(len(demo) - n):
        if not demo.episode_starts[t + n]:  # the next step of the same sub-environment
            np.testing.assert_array_equal(demo.obs[t + n, valves], commands[demo.executed[t]])


def test_telling_the_expert_its_own_level_changes_nothing():
    env = KneeExoEnv(**ENV)
    obs, _ = env.reset(seed=1)
    expert = make_controller("mpc-long")
    expert.reset(1, env.describe())
    cmd = expert.act(obs.copy())
    before = expert._X.copy()
    tell_applied_level(expert, _row_of(env.describe().force_levels.commands, cmd))
    np.testing.assert_array_equal(expert._X, before)
    other = (_row_of(env.describe().force_levels.commands, cmd) + 5) % 16
    tell_applied_level(expert, other)
    assert not np.array_equal(expert._X, before)  # the filter now predicts with the applied force
    with pytest.raises(ValueError, match="level must be in"):
        expert.set_applied_level(16)
    with pytest.raises(RuntimeError, match="reset"):
        make_controller("mpc-long").set_applied_level(0)


@pytest.mark.parametrize("rails", [2, 3])
def test_level_map_round_trips(rails):
    env = KneeExoEnv(pressure_rails=rails)
    table = env.plant.levels.commands
    m = LevelMap(table, rails)
    assert m.n_levels == len(table) == rails**4
    for k in range(m.n_levels):
        cmd = m.command(k)
        assert m.level(cmd) == k
        np.testing.assert_array_equal(cmd, table[k])
    assert len({tuple(c) for c in table.tolist()}) == m.n_levels
    with pytest.raises(ValueError, match="rail indices"):
        m.level(np.array([0, 0, 0, rails]))


def test_level_map_agrees_with_the_training_action_wrapper():
    from agents.vec_actions import VecForceLevelActions
    from exo_env.vector import KneeExoVecEnv

    venv = VecForceLevelActions(KneeExoVecEnv(1, n_threads=1, **ENV))
    m = LevelMap(KneeExoEnv(**ENV).describe().force_levels.commands, 2)
    np.testing.assert_array_equal(venv.commands, m.commands)
