"""The nominal-model estimator alone (exo_env.plant.nominal_estimator.NominalEstimator) gives,
step for step, the estimate mpc-long's own first stage makes on the same observations: the
same filter, run by a controller that is not the MPC."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from baselines.mpc_long import MPCLongController
from exo_env.env import KneeExoEnv
from exo_env.plant.nominal_estimator import NominalEstimator
from exo_harness.knee_exo import SCENARIOS


@pytest.mark.parametrize(
    "scenario, active", [("nominal", "rate"), ("large-noise", "kalman-d"), ("no-torque-sensor", "kalman-d")]
)
def test_the_estimator_alone_equals_mpc_longs_first_stage(scenario, active):
    env = KneeExoEnv(gait="sm2019_2014031_c4", **SCENARIOS[scenario].env_kwargs())
    obs, _ = env.reset(seed=7)
    d = env.describe()
    mpc, est = MPCLongController(), NominalEstimator()
    mpc.reset(7, d)
    est.reset(d)
    assert est.active_estimator == mpc.active_estimator == active
    rng = np.random.default_rng(0)
    commands = d.force_levels.commands
    for k in range(60):
        e, de, dist = est.update(obs)
        command = mpc.act(obs)
        np.testing.assert_allclose([e, de, dist], [*mpc.last_estimate, mpc.last_disturbance_nm], rtol=0, atol=1e-12)
        if k % 7 == 3:  # another level than the MPC's: both read the applied command from the next observation
            command = commands[rng.integers(len(commands))]
        obs, _, term, trunc, _ = env.step(command)
        assert not (term or trunc)
    # an episode later, on the same model: the state starts afresh
    obs, _ = env.reset(seed=8)
    mpc.reset(8, env.describe())
    est.reset(env.describe())
    e, de, dist = est.update(obs)
    mpc.act(obs)
    np.testing.assert_allclose([e, de, dist], [*mpc.last_estimate, mpc.last_disturbance_nm], rtol=0, atol=1e-12)


def test_bad_settings_and_observations_are_named():
    with pytest.raises(ValueError, match="estimator must be one of"):
        NominalEstimator(estimator="kalman")
    with pytest.raises(ValueError, match="disturbance_gain"):
        NominalEstimator(disturbance_gain=0.0)
    lacking = SimpleNamespace(observation_names=("shank_angle", "shank_rate"))
    with pytest.raises(ValueError, match="observation lacks shank_angle_ref, shank_rate_ref"):
        NominalEstimator().reset(lacking)
