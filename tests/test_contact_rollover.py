"""Heel-to-toe roll-over contact structure (docs/MODEL.md §5.1): hand cases, passivity, the
thesis structure untouched, configuration errors."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from test_contact import P  # tests/ is on sys.path (pytest's prepend import mode)

from exo_env.params import ConfigError
from exo_env.plant.contact import (
    CONTACT_SIZE,
    ContactParams,
    contact_force,
    evaluate_contact,
    new_contact_memory,
)

BELT = 1.2  # m/s
THESIS = P  # the hand-calculation constants of test_contact.py: the thesis's structure
ROLL = THESIS.replace(toe_contact_after_heel=True)
HIGH = 1.0  # m: far above both thresholds


def force(t, toe, toe_v, ankle, ankle_v, hip_x, memory, params, belt=BELT):
    return contact_force(t, *toe, *toe_v, *ankle, *ankle_v, hip_x, belt, memory, params.to_array())


def test_toe_cannot_touch_down_while_the_heel_is_in_the_air():
    toe, ankle = (0.25, 0.02), (0.10, 0.15)  # toe 1 cm below its threshold, ankle 5 cm above its
    hip = 5.0  # alpha = 1: the toe carries the load
    # thesis: k_y,G1 * 0.01 = 200 N
    assert force(0.0, toe, (0, 0), ankle, (0, 0), hip, new_contact_memory(), THESIS)[1] == pytest.approx(200.0)
    mem = new_contact_memory()
    fx, fy, _, _ = force(0.0, toe, (0, 0), ankle, (0, 0), hip, mem, ROLL)
    assert (fx, fy) == (0.0, 0.0) and np.all(np.isnan(mem))


def test_toe_touches_down_once_the_heel_is_down_and_stays_after_the_heel_lifts():
    mem = new_contact_memory()
    hip = 5.0
    # heel 1 cm into the ground, toe 1 cm: both in contact; alpha = 1 -> the toe's 200 N
    fy = force(0.0, (0.25, 0.02), (0, 0), (0.10, 0.09), (0, 0), hip, mem, ROLL)[1]
    assert fy == pytest.approx(20000.0 * 0.01, rel=1e-12)
    assert mem.tolist()[:2] == [0.0, 0.25]
    # heel rises 5 cm above its threshold (push-off): the toe contact continues, 2 cm deep now
    fy = force(0.01, (0.25, 0.01), (0, 0), (0.10, 0.15), (0, 0.0), hip, mem, ROLL)[1]
    assert fy == pytest.approx(20000.0 * 0.02, rel=1e-12)
    # toe lifts off: no force, and the next toe contact again needs the heel
    assert force(0.02, (0.25, 0.05), (0, 0), (0.10, 0.15), (0, 0), hip, mem, ROLL)[1] == 0.0
    assert force(0.03, (0.25, 0.02), (0, 0), (0.10, 0.15), (0, 0), hip, mem, ROLL)[1] == 0.0


def test_centre_of_pressure_offsets_along_the_foot_line():
    # foot line G2 -> G1 pitched: (0.12, -0.05), |.| = 0.13; e_x = 12/13
    ankle, toe = (0.10, 0.09), (0.22, 0.04)
    params = ROLL.replace(heel_cop_offset_m=0.04, toe_cop_offset_m=0.065)
    a = 0.5 + 0.5 * math.tanh(10.0 * 0.0)  # hip at x_G2 - a2: alpha = 1/2
    hip = ankle[0] - 0.1
    _, _, xc, yc = force(0.0, toe, (0, 0), ankle, (0, 0), hip, new_contact_memory(), params)
    heel_x, tip_x = 0.10 - 0.04 * 12 / 13, 0.22 + 0.065 * 12 / 13
    assert xc == pytest.approx((1 - a) * heel_x + a * tip_x, rel=1e-12)
    assert yc == 0.005
    # the offsets move the point of application only, not the force
    f_off = force(0.0, toe, (0, 0), ankle, (0, 0), hip, new_contact_memory(), params)[:2]
    f_none = force(0.0, toe, (0, 0), ankle, (0, 0), hip, new_contact_memory(), ROLL)[:2]
    assert f_off == f_none


def _work_on_foot(params, toe, toe_v, ankle, ankle_v, hip_x, t, belt):
    ev = evaluate_contact(t, toe, toe_v, ankle, ankle_v, hip_x, belt, params)
    # alpha saturated at the toe (hip far ahead): the whole force acts at the toe point
    power = ev.force[:, 0] * toe_v[:, 0] + ev.force[:, 1] * toe_v[:, 1]
    return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))


@pytest.mark.parametrize("damping", [0.0, 1.0])
def test_closed_penetration_cycle_does_not_generate_energy(damping):
    """Heel on the ground, toe pressed 1 cm in along a closed loop (down, back, up, forward) with
    the ground at rest (belt 0): the springs are conservative, the dampers dissipate, so the net
    work of the contact on the foot is <= 0 (= 0 without damping, to the integration error)."""
    params = ROLL.replace(
        toe_damping_x_ns_m=10.0 * damping,
        toe_damping_y_ns_m=200.0 * damping,
        blend_gain_1_m=1000.0,
    )
    n = 20001
    t = np.linspace(0.0, 1.0, n)
    w = 2 * math.pi
    # toe: enters at t=0 from its threshold, an ellipse below it, back to the threshold at t=1
    toe = np.column_stack([0.25 + 0.005 * np.sin(w * t), 0.03 - 0.005 * (1 - np.cos(w * t))])
    toe_v = np.column_stack([0.005 * w * np.cos(w * t), -0.005 * w * np.sin(w * t)])
    toe[0, 1] = toe[-1, 1] = 0.03 - 1e-12  # in contact from the first to the last sample
    ankle = np.tile([0.10, 0.09], (n, 1))  # the heel stays down
    hip = np.full(n, 5.0)
    work = _work_on_foot(params, toe, toe_v, ankle, np.zeros((n, 2)), hip, t, 0.0)
    energy_scale = 20000.0 * 0.01**2  # k_y * depth^2 [J]
    if damping == 0.0:
        assert abs(work) < 1e-5 * energy_scale
    else:
        assert work < -1e-3 * energy_scale


def test_thesis_structure_is_the_default_and_packs_zeros():
    p = ContactParams()
    assert p.toe_contact_after_heel is False and p.heel_cop_offset_m == 0.0 and p.toe_cop_offset_m == 0.0
    arr = p.to_array()
    assert arr.shape == (CONTACT_SIZE,) and np.all(arr[13:] == 0.0)
    # a file without the roll-over keys is the thesis's structure
    q = ContactParams.load("thesis_humod")
    assert not q.toe_contact_after_heel and q.heel_cop_offset_m == 0.0 and q.toe_cop_offset_m == 0.0
    # the default gait's shipped fit is exo fit-grf's default, the roll-over structure (docs/MODEL.md §5.3)
    assert ContactParams.load("opensim_subject01").toe_contact_after_heel


def test_roll_over_keys_are_validated_by_name(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("toe_contact_after_heel: yes please\n")
    with pytest.raises(ConfigError, match="toe_contact_after_heel.*true or false"):
        ContactParams.load(path)
    path.write_text("toe_contact_after_heel: 1\n")
    with pytest.raises(ConfigError, match="toe_contact_after_heel"):
        ContactParams.load(path)
    path.write_text("toe_contact_after_heel: true\nheel_cop_offset_m: 0.5\n")
    with pytest.raises(ConfigError, match="heel_cop_offset_m.*out of range"):
        ContactParams.load(path)
    path.write_text("toe_contact_after_heel: true\ntoe_cop_offset: 0.05\n")
    with pytest.raises(ConfigError, match="'toe_cop_offset'"):
        ContactParams.load(path)
    path.write_text("toe_contact_after_heel: true\ntoe_cop_offset_m: 0.05\n")
    assert ContactParams.load(path).toe_cop_offset_m == 0.05


def test_vector_env_and_state_round_trip_follow_the_roll_over_model():
    """A library gait whose shipped contact model is the roll-over structure: the compiled vector
    env reproduces the single env bit for bit, and get_state/set_state continues identically."""
    from baselines.registry import make_controller
    from exo_env.env import KneeExoEnv
    from exo_env.vector import KneeExoVecEnv

    gait = "sm2019_2014001_c4"
    single = KneeExoEnv(gait=gait)
    assert single.contact.toe_contact_after_heel and single.contact.toe_cop_offset_m != 0.0
    venv = KneeExoVecEnv(1, gait=gait)
    venv.seed(5)
    obs_v = venv.reset()
    obs, _ = single.reset(seed=5)
    np.testing.assert_array_equal(obs_v[0], obs)
    ctrl = make_controller("pd-fsa2")
    ctrl.reset(5, single.describe())
    fy_max, saved, replay = 0.0, None, []
    for k in range(single.n_steps - 1):  # the last step would auto-reset the vector env
        action = ctrl.act(obs)
        obs, _, term, trunc, info = single.step(action)
        obs_v, _, _, _ = venv.step(action[None, :])
        np.testing.assert_array_equal(obs_v[0], obs, err_msg=f"step {k}")
        fy_max = max(fy_max, float(info["grf_force"][1]))
        assert not (term or trunc)
        if saved is not None:
            replay.append((action, obs))
        if k == 30:  # early stance: the heel carries the load
            saved = single.get_state()
    venv.close()
    assert fy_max > 200.0  # the contact carried load
    # into the same env and, pickled, into a fresh one of the same configuration
    fresh = KneeExoEnv(gait=gait)
    fresh.reset(seed=0)
    for env, state in ((single, saved), (fresh, pickle.loads(pickle.dumps(saved)))):
        env.set_state(state)
        for k, (action, expected) in enumerate(replay):
            np.testing.assert_array_equal(env.step(action)[0], expected, err_msg=f"replayed step {k}")
