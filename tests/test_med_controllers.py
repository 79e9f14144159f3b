"""MedSwing-v0 controllers (baselines/med): closed loops against the environment directly."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.med import MED_CONTROLLERS
from baselines.med.parabolic import landing_distance, parabolic_search
from exo_env.med.env import MedSwingEnv
from exo_env.med.params import cgb_array, load_cgb

TOE_OFF = np.array([-0.1479, 0.3980, 1.1123, -1.0205])  # opensim_subject01 right toe-off (SPEC-MED §2.4)


def closed_loop(controller, env=None, seed=0, options=None):
    env = env or MedSwingEnv()
    obs, info = env.reset(seed=seed, options=options)
    controller.reset(seed, env.describe())
    torques = []
    while True:
        action = controller.act(obs)
        assert action.shape == (1,) and np.all(np.isfinite(action))
        obs, _, term, trunc, info = env.step(action)
        torques.append(info["torque"])
        if term or trunc:
            return info, np.array(torques)


def test_registry_names():
    assert {"zero", "max", "pd-swing", "parabolic"} <= set(MED_CONTROLLERS)
    for name, factory in MED_CONTROLLERS.items():
        assert factory().name == name


@pytest.mark.parametrize(("name", "z_hs"), [("zero", 0.4535), ("max", 1.3695)])
def test_constant_torque_baselines_C2(name, z_hs):
    info, torques = closed_loop(MED_CONTROLLERS[name]())
    assert info["terminated_by"] == "heel_strike"
    assert abs(info["z_hs"] - z_hs) <= 2e-3
    assert np.all(torques == (0.0 if name == "zero" else 5.0))


def test_parabolic_search_affine_landing_needs_four_evaluations():
    # z affine in u makes J2 an exact parabola: three evaluations, then the vertex is the root
    calls = []

    def j2(u):
        calls.append(u)
        return (0.45 + 0.18 * u - 0.7) ** 2

    u, j, n = parabolic_search(j2, 0.0, 5.0)
    assert n == 4 == len(calls)
    assert u == pytest.approx(0.25 / 0.18, abs=1e-9) and j < 1e-16


def test_parabolic_search_unreachable_target_stops_at_the_bound():
    u, j, n = parabolic_search(lambda u: (0.45 + 0.18 * u - 2.0) ** 2, 0.0, 5.0)
    assert u == 5.0 and n <= 15 and j == pytest.approx((0.45 + 0.9 - 2.0) ** 2)


def test_parabolic_evaluations_B5():
    P = cgb_array(load_cgb("kreuk2021_table2"))
    z0, z5 = landing_distance(TOE_OFF, P, 0.0, False), landing_distance(TOE_OFF, P, 5.0, False)
    assert 0.44 < z0 < 0.47 and 1.35 < z5 < 1.39
    counts = []
    for z_ref in np.linspace(z0 + 0.02, z5 - 0.02, 20):
        u, j, n = parabolic_search(lambda u: (landing_distance(TOE_OFF, P, u, False) - z_ref) ** 2, 0.0, 5.0)
        assert j < 1e-8 and n <= 10, (z_ref, n)
        counts.append(n)
    assert max(counts) <= 10


@pytest.mark.parametrize("z_ref", [0.5, 0.6, 0.7, 0.9, 1.1, 1.3])
def test_parabolic_lands_on_every_reachable_target_C6(z_ref):
    info, torques = closed_loop(MED_CONTROLLERS["parabolic"](), options={"z_ref": z_ref})
    assert info["terminated_by"] == "heel_strike"
    assert abs(info["z_hs"] - z_ref) <= 1e-4
    assert np.all((torques >= 0.0) & (torques <= 5.0))


def test_pd_swing_pushes_the_step_longer_than_zero_torque():
    z_zero = closed_loop(MED_CONTROLLERS["zero"]())[0]["z_hs"]
    info, torques = closed_loop(MED_CONTROLLERS["pd-swing"]())
    assert info["terminated_by"] == "heel_strike"
    assert z_zero + 0.1 < info["z_hs"] < 0.7 + 0.05
    assert torques.max() <= 5.0 and torques[:5].max() == 0.0  # late push: the leg leads its reference early


def test_pd_swing_rejects_bad_gains():
    with pytest.raises(ValueError, match="omega_rad_s"):
        MED_CONTROLLERS["pd-swing"](omega_rad_s=-1.0)


def test_controllers_run_on_the_cmg_actuator():
    env = MedSwingEnv(actuator="cmg")
    info, torques = closed_loop(MED_CONTROLLERS["parabolic"](), env=env)
    assert info["terminated_by"] == "heel_strike"
    assert info["z_hs"] > closed_loop(MED_CONTROLLERS["zero"](), env=env)[0]["z_hs"] + 0.05
    assert math.isfinite(info["z_hs"])
