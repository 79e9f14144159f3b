"""PD + torque compensation + feed-forward + FSA (thesis §4.1).

The force reference is checked against the formula written out by hand on synthetic
observations (K_hyd from the leg model's ``linear_knee_gain``), the thesis's Table 4.2 against
the linear loop of Eq. 4.6 (the evidence for the units of K_P and K_D), and the closed loop on
the embedded gait.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from baselines.fsa import fsa1, fsa2, switching_energies, chamber_volumes_at_knee, hydraulic_arrays
from baselines.pd_fsa import PDFSAController
from baselines.registry import make_controller
from exo_env.env import KneeExoEnv
from exo_env.plant.leg import linear_knee_gain
from exo_env.simulate import run_episode


@pytest.fixture(scope="module")
def env():
    return KneeExoEnv(noise="small", torque_sensor=True, grf="model", preview_steps=2)


def synthetic_obs(description, **values):
    """An observation vector with the named measurements set (others: plausible defaults)."""
    base = dict(shank_angle=1.45, shank_rate=0.3, shank_angle_ref=1.46, shank_rate_ref=0.25, shank_accel_ref=-4.0,
                knee_torque_ref=12.0, knee_angle=math.radians(170), knee_rate=0.1, knee_rate_ref=0.2,
                foot_angle=0.4, transmission_ratio=0.085, ext_torque=-20.0, torque_sensor=1.0,
                valve_a=0, valve_b=0, valve_c=0, valve_d=0)
    base.update(values)
    names = description.observation_names
    obs = np.zeros(len(names), dtype=np.float32)
    for k, v in base.items():
        obs[names.index(k)] = v
    return obs


def expected_force(d, obs, kp, kd, domain="force", sensor_mode="zero"):
    """F* = F_PD + (J_eff φ̈2* - M_ext)/(dz1/dψ) on the first call (filter = its input)."""
    n = d.observation_names
    g = lambda name: float(obs[n.index(name)])  # noqa: E731
    pd = kp * (g("shank_angle_ref") - g("shank_angle")) + kd * (g("shank_rate_ref") - g("shank_rate"))
    j_eff = 1.0 / linear_knee_gain(g("foot_angle"), g("shank_angle"), d.leg)
    r = g("transmission_ratio")
    if g("torque_sensor") > 0.5:
        m_ext = g("ext_torque")
    elif sensor_mode == "reference":
        m_ext = j_eff * g("shank_accel_ref") - g("knee_torque_ref") - d.leg.knee_friction_nms * g("knee_rate_ref")
    else:
        m_ext = 0.0
    torque_terms = j_eff * g("shank_accel_ref") - m_ext
    return (pd + torque_terms / r) if domain == "force" else (pd + torque_terms) / r


@pytest.mark.parametrize("domain", ["force", "torque"])
@pytest.mark.parametrize("sensor, mode", [(1.0, "zero"), (0.0, "zero"), (0.0, "reference")])
def test_force_reference_formula(env, domain, sensor, mode):
    d = env.describe()
    ctl = PDFSAController("fsa1", kp=300.0, kd=40.0, pd_domain=domain, no_sensor_ext_torque=mode)
    ctl.reset(0, d)
    obs = synthetic_obs(d, torque_sensor=sensor)
    k = d.force_levels.index_of(ctl.act(obs))
    f_ref = expected_force(d, obs, 300.0, 40.0, domain, mode)
    assert ctl.last_force_reference_n == pytest.approx(f_ref, rel=1e-5)
    assert k == int(np.argmin(np.abs(d.force_levels.forces_n - f_ref)))  # FSA1, W = 0: nearest level


def test_no_sensor_reference_mode_is_reference_torque_plus_friction(env):
    d = env.describe()
    ctl = PDFSAController("fsa1", kp=0.0, kd=0.0, no_sensor_ext_torque="reference")
    ctl.reset(0, d)
    obs = synthetic_obs(d, torque_sensor=0.0, ext_torque=99.0)  # an unmeasured torque must be ignored
    ctl.act(obs)
    n = d.observation_names
    expected = obs[n.index("knee_torque_ref")] + d.leg.knee_friction_nms * obs[n.index("knee_rate_ref")]
    assert ctl.last_torque_reference_nm == pytest.approx(float(expected), rel=1e-5)


def test_lowpass_filters_the_pd_at_the_control_period(env):
    d = env.describe()
    tau = 0.0458
    ctl = PDFSAController("fsa1", kp=500.0, kd=0.0, lowpass_tau_s=tau, accel_feedforward=False,
                          torque_compensation=False)
    ctl.reset(0, d)
    a = math.exp(-d.dt / tau)
    errors = [0.0, 0.02, 0.02, 0.02, -0.01]
    y = None
    for e in errors:
        obs = synthetic_obs(d, shank_angle=1.0, shank_angle_ref=1.0 + e)
        ctl.act(obs)
        u = 500.0 * float(np.float32(1.0 + e) - np.float32(1.0))
        y = u if y is None else a * y + (1 - a) * u
        assert ctl.last_force_reference_n == pytest.approx(y, rel=1e-5, abs=1e-9)


def test_fsa2_decision_uses_switching_energy_from_the_measured_knee_angle(env):
    d = env.describe()
    ctl = PDFSAController("fsa2", force_band_n=250.0)
    ctl.reset(0, d)
    obs = synthetic_obs(d, valve_b=1, valve_c=1)  # previous level: B and C on the high rail
    k = d.force_levels.index_of(ctl.act(obs))
    levels = d.force_levels
    k_prev = levels.index_of(np.array([0, 1, 1, 0]))
    H, rails, beta0 = hydraulic_arrays(d.hydraulics)
    vol, e_sh = np.empty(4), np.empty(16)
    chamber_volumes_at_knee(float(obs[d.observation_names.index("knee_angle")]),
                            d.transmission.to_array(d.hydraulics.stroke_ab_m), H, vol)
    switching_energies(k_prev, levels.commands, rails, vol, beta0, e_sh)
    assert k == fsa2(ctl.last_force_reference_n, levels.forces_n, k_prev, 250.0, e_sh)


def test_fsa2_with_zero_band_runs_exactly_like_fsa1(env):
    a = run_episode(env, make_controller("pd-fsa1"), seed=3)
    b = run_episode(env, make_controller("pd-fsa2", force_band_n=0.0), seed=3)
    np.testing.assert_array_equal(a.trace["force_level"], b.trace["force_level"])
    assert a.metrics == b.metrics


def test_default_pd_fsa2_tracks_the_embedded_gait_within_spec(env):
    res = run_episode(env, make_controller("pd-fsa2"), seed=0)
    assert res.terminated_by == ""
    assert res.metrics["max_abs_pos_err_deg"] < 3.0
    # the band saves energy and switching against the nearest level (FSA1, W = 0)
    ref = run_episode(env, make_controller("pd-fsa1"), seed=0)
    assert res.metrics["energy_in_j"] < ref.metrics["energy_in_j"]
    assert res.metrics["n_force_switches"] < ref.metrics["n_force_switches"]


def test_act_returns_rail_indices(env):
    ctl = make_controller("pd-fsa2")
    obs, _ = env.reset(seed=0)
    ctl.reset(0, env.describe())
    a = ctl.act(obs)
    assert a.dtype == np.int64 and a.shape == (4,) and np.all((a >= 0) & (a <= 1))
    assert ctl.name == "pd-fsa2"


def test_thesis_table_4_2_follows_from_force_domain_gains():
    """The thesis's step-response data (bandwidth 10 rad/s, 8.2 % overshoot, rise 0.2 s,
    settling 0.87 s) are those of its Eq. 4.6 loop with K_P, K_D acting on the force."""
    k_hyd, ratio, beta, tau_f = 2.4, 0.09, 1.0, 0.00165
    kp, kd, tau = 106.2, 29.5, 0.0458
    num = np.polymul([kd, kp], [k_hyd * ratio])
    den = np.polymul(np.polymul([tau, 1.0], [1.0, k_hyd * beta, 0.0]), [tau_f, 1.0])
    closed = signal.TransferFunction(num, np.polyadd(den, num))
    t, y = signal.step(closed, T=np.linspace(0, 3, 30001))
    overshoot = (y.max() / y[-1] - 1) * 100
    rise = t[np.argmax(y >= 0.9 * y[-1])] - t[np.argmax(y >= 0.1 * y[-1])]
    settle = t[np.max(np.nonzero(np.abs(y - y[-1]) > 0.02 * y[-1]))]
    w, mag, _ = signal.bode(closed, np.logspace(-1, 3, 4000))
    bandwidth = w[np.argmax(mag < -3)]
    assert overshoot == pytest.approx(8.2, abs=0.3)
    assert rise == pytest.approx(0.2, abs=0.02)
    assert settle == pytest.approx(0.87, abs=0.03)
    assert bandwidth == pytest.approx(10.0, abs=0.5)


@pytest.mark.parametrize(
    "kwargs, match",
    [(dict(fsa="fsa3"), "fsa"), (dict(kp=-1.0), "kp"), (dict(force_band_n=math.nan), "force_band_n"),
     (dict(pd_domain="x"), "pd_domain"), (dict(no_sensor_ext_torque="x"), "no_sensor_ext_torque"),
     (dict(knee_gain=-2.0), "knee_gain")],
)
def test_bad_parameters_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        PDFSAController(**kwargs)


def test_observation_without_needed_measurements_is_rejected(env):
    import dataclasses

    d = env.describe()
    names = tuple(n for n in d.observation_names if n != "ext_torque")
    with pytest.raises(ValueError, match="ext_torque"):
        PDFSAController().reset(0, dataclasses.replace(d, observation_names=names))


def test_fsa_functions_are_consistent_with_controller_choice(env):
    # FSA1 with a penalty: the controller's level equals fsa1() on its own force reference
    d = env.describe()
    ctl = PDFSAController("fsa1", fsa1_weight_n=80.0)
    ctl.reset(0, d)
    obs = synthetic_obs(d, valve_a=1)
    k = d.force_levels.index_of(ctl.act(obs))
    k_prev = d.force_levels.index_of(np.array([1, 0, 0, 0]))
    assert k == fsa1(ctl.last_force_reference_n, d.force_levels.forces_n, k_prev, 80.0)
