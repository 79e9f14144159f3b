"""PD + torque compensation + feed-forward + FSA (thesis §4.1).

The force reference is checked against the formula written out by hand on synthetic
observations (K_hyd from the leg model's ``linear_knee_gain``) and on round numbers, the FSA1 and
FSA2 decisions on cases worked out by hand on the default level table, the thesis's Table 4.2 against
the linear loop of Eq. 4.6 (the evidence for the units of K_P and K_D), and the closed loop on
the embedded gait.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from baselines.pd_fsa import PDFSAController
from baselines.registry import make_controller
from exo_env.env import KneeExoEnv
from exo_env.plant.leg import linear_knee_gain
from exo_harness.simulate import run_episode


@pytest.fixture(scope="module")
def env():
    return KneeExoEnv(noise="small", torque_sensor=True, grf="model", preview_steps=2)


def synthetic_obs(description, **values):
    """An observation vector with the named measurements set (others: plausible defaults)."""
    base = dict(
        shank_angle=1.45,
        shank_rate=0.3,
        shank_angle_ref=1.46,
        shank_rate_ref=0.25,
        shank_accel_ref=-4.0,
        knee_torque_ref=12.0,
        knee_angle=math.radians(170),
        knee_rate=0.1,
        knee_rate_ref=0.2,
        foot_angle=0.4,
        transmission_ratio=0.085,
        ext_torque=-20.0,
        torque_sensor=1.0,
        valve_a=0,
        valve_b=0,
        valve_c=0,
        valve_d=0,
    )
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
    ctl = PDFSAController(
        "fsa1", kp=500.0, kd=0.0, lowpass_tau_s=tau, accel_feedforward=False, torque_compensation=False
    )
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


def test_force_reference_by_hand(env):
    """K_P = 800 N/rad, K_D = 40 N·s/rad, e = 0.1 rad, ė = 0.5 rad/s: F_PD = 80 + 20 = 100 N
    (first call: the low-pass starts at its input). With K_hyd = 2 kg⁻¹m⁻² fixed, φ̈2* = -4 rad/s²
    and a measured M_ext = -20 N·m at dz1/dψ = 0.085 m/rad: (-4/2 + 20)/0.085 = 211.76 N more."""
    d = env.describe()
    obs = synthetic_obs(
        d,
        shank_angle=1.4,
        shank_angle_ref=1.5,
        shank_rate=0.25,
        shank_rate_ref=0.75,
        shank_accel_ref=-4.0,
        ext_torque=-20.0,
        transmission_ratio=0.085,
        torque_sensor=1.0,
    )
    cases = [
        ({"torque_compensation": False, "accel_feedforward": False}, 100.0),
        ({"torque_compensation": False, "accel_feedforward": False, "pd_domain": "torque"}, 100.0 / 0.085),
        ({"knee_gain": 2.0}, 100.0 + 18.0 / 0.085),
    ]
    for kwargs, expected in cases:
        ctl = PDFSAController("fsa1", kp=800.0, kd=40.0, **kwargs)
        ctl.reset(0, d)
        ctl.act(obs)
        assert ctl.last_force_reference_n == pytest.approx(expected, rel=1e-6), kwargs


# The default 2-rail table (Table 3.1 areas, 1.01325 / 200 bar), by hand: F = Σ ± p A per command
# (A, B, C, D), e.g. (1,0,0,0): 200e5·5.03e-5 - 101325·2.2e-5 + ½·101325·(2.2e-5 - 5.03e-5) = 1002.34 N.
LEVELS_BY_HAND = {
    (0, 1, 1, 0): -217.45,
    (0, 0, 0, 0): 1.43,
    (1, 1, 0, 1): 64.11,
    (0, 0, 1, 0): 220.32,
    (1, 1, 1, 1): 283.00,
    (1, 1, 1, 0): 783.45,
    (1, 0, 0, 0): 1002.34,
    (1, 0, 1, 0): 1221.22,
}


def test_hand_level_table_is_the_environments(env):
    levels = env.describe().force_levels
    for cmd, force in LEVELS_BY_HAND.items():
        assert levels.forces_n[levels.index_of(np.array(cmd))] == pytest.approx(force, abs=0.01)


def test_fsa1_penalty_decision_by_hand(env):
    """Previous level (1,0,0,0) = 1002.34 N, F* = 8500 N/rad · 0.1 rad = 850 N: staying costs
    152.34 N, the nearest other level (1,1,1,0) = 783.45 N costs 66.55 N + W: W = 80 N switches,
    W = 90 N stays."""
    d = env.describe()
    obs = synthetic_obs(d, shank_angle=1.4, shank_angle_ref=1.5, shank_rate=0.5, shank_rate_ref=0.5, valve_a=1)
    for w, expected in ((80.0, (1, 1, 1, 0)), (90.0, (1, 0, 0, 0))):
        ctl = PDFSAController(
            "fsa1", kp=8500.0, kd=0.0, fsa1_weight_n=w, torque_compensation=False, accel_feedforward=False
        )
        ctl.reset(0, d)
        assert tuple(ctl.act(obs)) == expected, w
        assert ctl.last_force_reference_n == pytest.approx(850.0, rel=1e-6)


def test_fsa2_decision_by_hand_uses_the_switching_energy_at_the_measured_knee_angle(env):
    """Previous level (0,1,1,0), F* = 100 N, F_b = 250 N, knee at ψ_c = 160° (mid-stroke: z1 = 44.8 mm,
    z2 = 22.4 mm, so V = 1e-6 m³ + A·z: 3.253, 1.986, 1.493, 2.127 cm³).
    E_sh = Σ ½ V_i/β0 Δp_i² with Δp = 198.99 bar for each chamber that changes rail:
    below F* in the band: (0,0,0,0) 1.43 N, E_sh = ½(1.986 + 1.493)e-6 · (198.99e5)²/14000e5 = 0.492 J;
    (1,1,0,1) 64.11 N, E_sh = ½(3.253 + 1.493 + 2.127)e-6 · … = 0.972 J → k- = (0,0,0,0);
    above: (0,0,1,0) 220.32 N, 0.281 J; (1,1,1,1) 283.00 N, 0.761 J → k+ = (0,0,1,0).
    Of (previous, k-, k+) the smallest force error is k- (98.6 N against 317.5 N and 120.3 N), though
    the nearest level is (1,1,0,1): FSA2 trades 63 N of force error for 0.48 J."""
    d = env.describe()
    obs = synthetic_obs(
        d,
        shank_angle=1.4,
        shank_angle_ref=1.5,
        shank_rate=0.25,
        shank_rate_ref=0.75,
        knee_angle=math.radians(160.0),
        valve_b=1,
        valve_c=1,
    )
    ctl = PDFSAController(
        "fsa2", kp=800.0, kd=40.0, force_band_n=250.0, torque_compensation=False, accel_feedforward=False
    )
    ctl.reset(0, d)
    assert tuple(ctl.act(obs)) == (0, 0, 0, 0)
    assert ctl.last_force_reference_n == pytest.approx(100.0, rel=1e-6)
    # the volumes and switching energies it decided on (its work arrays) are the hand values
    np.testing.assert_allclose(ctl._vol, [3.25344e-6, 1.98560e-6, 1.49280e-6, 2.12672e-6], rtol=1e-6)
    levels = d.force_levels
    for cmd, e_sh in (((0, 0, 0, 0), 0.4919), ((1, 1, 0, 1), 0.9719), ((0, 0, 1, 0), 0.2808), ((1, 1, 1, 1), 0.7608)):
        assert ctl._esh[levels.index_of(np.array(cmd))] == pytest.approx(e_sh, abs=1e-4)
    # a band too narrow to reach (0,0,0,0) (below 100 - 98.57 N) leaves the nearest level
    ctl = PDFSAController(
        "fsa2", kp=800.0, kd=40.0, force_band_n=90.0, torque_compensation=False, accel_feedforward=False
    )
    ctl.reset(0, d)
    assert tuple(ctl.act(obs)) == (1, 1, 0, 1)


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
    [
        (dict(fsa="fsa3"), "fsa"),
        (dict(kp=-1.0), "kp"),
        (dict(force_band_n=math.nan), "force_band_n"),
        (dict(pd_domain="x"), "pd_domain"),
        (dict(no_sensor_ext_torque="x"), "no_sensor_ext_torque"),
        (dict(knee_gain=-2.0), "knee_gain"),
    ],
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
