"""The multi-stride study's gimbal (tools/studies/med_strides.py): the stance reset against closed
forms, and the gimbal carried from swing to swing."""

from __future__ import annotations

import math

import pytest

from tools.studies.med_strides import run_strides, stance_reset


def test_the_stance_reset_follows_the_rate_limit_and_the_torque_limit_in_closed_form():
    # rate-limited throughout (the torque limit far away): |Δγ| / γ̇_max
    gamma, t = stance_reset(0.8, 0.0, 1.0, h_max=2.5, rate_max=4.0, torque_max=1e6)
    assert gamma == 0.0 and t == pytest.approx(0.8 / 4.0, abs=1e-3)
    # torque-limited throughout (H cos γ γ̇ = T): H (sin γ_start − sin γ0) / T
    gamma, t = stance_reset(1.0, 0.0, 2.0, h_max=2.5, rate_max=1e6, torque_max=5.0)
    assert gamma == 0.0 and t == pytest.approx(2.5 * math.sin(1.0) / 5.0, rel=2e-3)
    # too short a stance: the gimbal stops on the way, after the whole stance
    gamma, t = stance_reset(1.0, 0.0, 0.1, h_max=2.5, rate_max=4.0, torque_max=1e6)
    assert t == 0.1 and gamma == pytest.approx(0.6, abs=1e-9)


def test_the_gimbal_is_carried_over_or_reset_between_the_strides():
    reset = run_strides("parabolic", "reset", 0, 3, (1.1,), "opensim_subject01")
    carried = run_strides("parabolic", "none", 0, 3, (1.1,), "opensim_subject01")
    assert [r["gamma_start_rad"] for r in reset] == [0.0, 0.0, 0.0]
    assert all(r["success"] for r in reset)
    assert carried[1]["gamma_start_rad"] == carried[0]["gamma_end_rad"] > 0.3
    assert carried[2]["momentum_start_nms"] < carried[1]["momentum_start_nms"] < carried[0]["momentum_start_nms"]
    assert reset[0]["reset_time_s"] > 0.0 and reset[0]["gamma_after_stance_rad"] == 0.0


def test_the_gimbal_angle_at_reset_is_a_cmg_option_within_its_range():
    from exo_env.med.env import MedSwingEnv

    env = MedSwingEnv(actuator="cmg")
    obs, _ = env.reset(seed=0, options={"gimbal_angle": 0.4})
    assert obs[list(env.observation_names).index("gimbal_angle")] == pytest.approx(0.4)
    with pytest.raises(ValueError, match="gimbal_angle.*must lie in"):
        env.reset(seed=0, options={"gimbal_angle": 4.0})
    with pytest.raises(ValueError, match="applies to the CMG actuator"):
        MedSwingEnv().reset(seed=0, options={"gimbal_angle": 0.1})
