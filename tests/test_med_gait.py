"""MedSwing-v0 with plant="gait": generated equations, replay identity, energy balance against a
scipy reference, calibration, checkers, seeding and pickling (docs/MODEL-MED.md §10)."""

from __future__ import annotations

import dataclasses
import math
import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import exo_env  # noqa: F401  (registers the environments)
from exo_env.gait import load_gait
from exo_env.med import gait_kernel as GK
from exo_env.med import gait_leg_eqs as EQ
from exo_env.med.env import MedSwingEnv
from exo_env.med.gait_plant import GaitPlantConfig, calibrate_kappa, gait_plant, landing_ratio
from exo_env.med.state_map import recorded_swing
from exo_env.params import load_yaml_mapping
from exo_env.paths import CONFIG_DIR

ENV_ID = "exo_env/MedSwing-v0"
RNG = np.random.default_rng(7)


@pytest.fixture(scope="module")
def plant():
    return gait_plant("opensim_subject01")


def _episode(env, torque, seed=0):
    obs, info = env.reset(seed=seed)
    out = [(obs, info)]
    while True:
        obs, _, term, trunc, info = env.step(np.array([torque], np.float32))
        out.append((obs, info))
        if term or trunc:
            return out


# ---------------------------------------------------------------------------- equations
def test_generated_file_is_the_derivation():
    from tools.codegen.med_gait_leg import generate

    assert generate() == (Path(EQ.__file__)).read_text()


def test_thigh_pendulum_closed_form():
    """Massless shank and foot: a physical pendulum hanging from an accelerating hip,
    (J3 + m3 c²) φ̈3 = m3 c ((g + a_y) cos φ3 - a_x sin φ3), c = CM distance from the hip."""
    m3, J3, l3, c, g = 8.0, 0.15, 0.45, 0.19, 9.81
    P = np.zeros(16)
    P[:5] = m3, J3, l3, l3 - c, 0.0
    P[7], P[12], P[15] = 0.42, 0.14, g
    for _ in range(5):
        p3, p2, w3, w2, ax, ay, b, bd, bdd = RNG.uniform(-2, 2, 9)
        m11, m12, m22, f1, _ = EQ.dynamics(p3, p2, w3, w2, ax, ay, b, bd, bdd, l3, 0.0, 0.0, P)
        assert m11 == pytest.approx(J3 + m3 * c * c, rel=1e-12)
        assert m12 == pytest.approx(0.0, abs=1e-12) and m22 == pytest.approx(0.0, abs=1e-12)
        assert f1 == pytest.approx(m3 * c * ((g + ay) * math.cos(p3) - ax * math.sin(p3)), rel=1e-10, abs=1e-10)


# ---------------------------------------------------------------------------- replay identity
def test_replay_identity_u0(plant):
    """u = 0 reproduces the recorded thigh and knee angles and CGB angles within 0.1°, and the
    recorded landing z_hs = 0.6383 m at 0.44 s within ±2 mm."""
    env = MedSwingEnv(plant="gait")
    steps = _episode(env, 0.0)
    cycle = load_gait("opensim_subject01")
    ang = cycle.segment_angles()
    sw = recorded_swing(cycle)
    to = sw.toe_off_index
    last = steps[-1][1]
    assert last["terminated_by"] == "heel_strike"
    assert abs(last["z_hs"] - 0.6383) <= 2e-3
    assert abs(last["t_hs"] - 0.44) <= 5e-3
    env2 = MedSwingEnv(plant="gait")
    env2.reset(seed=0)
    worst_leg = worst_cgb = 0.0
    for k in range(1, 44):
        env2.step(np.array([0.0], np.float32))
        i = (to + 2 * k) % cycle.n_samples  # 10 ms = two 200 Hz samples
        p3, p2 = env2._y[0], env2._y[1]
        worst_leg = max(worst_leg, abs(p3 - ang["phi3"][i]), abs((math.pi + p2 - p3) - ang["psi"][i]))
        worst_cgb = max(worst_cgb, *np.abs(env2._x[:2] - sw.x[2 * k, :2]))
    assert math.degrees(worst_leg) < 0.1
    assert math.degrees(worst_cgb) < 0.1


def test_observation_layout_is_the_cgb_plants():
    a, b = MedSwingEnv(), MedSwingEnv(plant="gait")
    assert a.observation_names == b.observation_names
    assert a.observation_space == b.observation_space and a.action_space == b.action_space
    oa, _ = a.reset(seed=0)
    ob, _ = b.reset(seed=0)
    assert ob[:4] == pytest.approx(oa[:4], abs=2e-2)  # the same toe-off (spline vs central-difference rates)


# ---------------------------------------------------------------------------- energy balance
def test_energy_balance_scipy_reference(plant):
    """d(T + V)/dt = joint powers + MED power + power of the prescribed hip and foot motion,
    integrated with solve_ivp (DOP853, rtol 1e-11); the shipped RK4 step follows that solution."""
    P, spl, t0 = plant.P, plant.splines, plant.t_toe_off
    c = plant.config
    kh, dh, kk, dk = (c.kappa * v for v in (c.hip_stiffness, c.hip_damping, c.knee_stiffness, c.knee_damping))
    u = 3.0
    from scipy.interpolate import CubicSpline, PPoly

    # recorded torques as splines of the shipped table (any torque law balances the energy)
    grid = np.arange(plant.T.shape[0]) * plant.tab_dt
    tau_spl = CubicSpline(grid, plant.T[:, [GK.T_TAU_H, GK.T_TAU_K]])
    # the prescribed motions' splines (one knot grid) as one vector-valued piecewise polynomial
    # with the same coefficients: one evaluation per derivative order, not one per spline (the
    # solver calls the right-hand side tens of thousands of times)
    names = list(spl)
    assert all(np.array_equal(spl[k].x, spl[names[0]].x) for k in names)
    motions = PPoly(np.stack([spl[k].c for k in names], axis=-1), spl[names[0]].x, extrapolate="periodic")

    def inputs(t):
        tc = t0 + t
        value, rate, accel = (motions(tc, nu) for nu in (0, 1, 2))
        return {k: (float(value[i]), float(rate[i]), float(accel[i])) for i, k in enumerate(names)}

    def forces(t, y):
        v = inputs(t)
        th, tk = tau_spl(t)
        e3, e3d = y[0] - v["p3"][0], y[2] - v["p3"][1]
        ek, ekd = y[1] - v["p2"][0] - e3, y[3] - v["p2"][1] - e3d
        tau_h = th - kh * e3 - dh * e3d
        m_k = tk - kk * ek - dk * ekd
        return v, tau_h, m_k

    def accel(t, y):
        v, tau_h, m_k = forces(t, y)
        m11, m12, m22, f1, f2 = EQ.dynamics(y[0], y[1], y[2], y[3], v["xH"][2], v["yH"][2], *v["beta"], *v["l3"], P)
        M = np.array([[m11, m12], [m12, m22]])
        qdd = np.linalg.solve(M, [f1 + tau_h - m_k, f2 + m_k + u])
        return v, tau_h, m_k, qdd

    def rhs(t, s):
        y = s[:4]
        v, tau_h, m_k, qdd = accel(t, y)
        p_joint = tau_h * y[2] + m_k * (y[3] - y[2]) + u * y[3]
        p_pres = EQ.prescribed_power(
            y[0],
            y[1],
            y[2],
            y[3],
            qdd[0],
            qdd[1],
            v["xH"][1],
            v["yH"][1],
            v["xH"][2],
            v["yH"][2],
            *v["beta"],
            *v["l3"],
            P,
        )
        return [y[2], y[3], qdd[0], qdd[1], p_joint + p_pres]

    def energy(t, y):
        v = inputs(t)
        return EQ.energy(
            y[0],
            y[1],
            y[2],
            y[3],
            v["xH"][1],
            v["yH"][1],
            v["yH"][0],
            v["beta"][0],
            v["beta"][1],
            v["l3"][0],
            v["l3"][1],
            P,
        )

    y0 = plant.reference_state(0.0)
    t_end = 0.4
    sol = solve_ivp(
        rhs, (0.0, t_end), [*y0, 0.0], method="DOP853", rtol=1e-11, atol=1e-12, t_eval=np.linspace(0, t_end, 9)
    )
    assert sol.success
    e = np.array([energy(t, s[:4]) for t, s in zip(sol.t, sol.y.T)])
    scale = np.abs(np.diff(e)).max()
    assert scale > 0.5  # J: the balance is not trivially zero
    assert np.abs(e - e[0] - sol.y[4]).max() < 1e-7 * max(scale, np.abs(e).max())

    # the compiled RK4 on its 0.5 ms input table, against the reference
    from exo_env.med import cgb as K

    y = y0.copy()
    G = plant.g_array("shank", 0.0)
    G[GK.G_ARM_T] = 1e9  # no heel event inside this check
    A = K.new_inputs()
    A[K.A_COMMAND] = u
    GK.advance(y, P, G, plant.T, A, t_end, 1e-3, np.zeros(K.O_SIZE))
    assert y[:2] == pytest.approx(sol.y[:2, -1], abs=2e-4)


# ---------------------------------------------------------------------------- calibration
def test_shipped_kappa_reproduces_its_ratio(plant):
    data = load_yaml_mapping(CONFIG_DIR / "med" / "gait" / "opensim_subject01.yaml")
    assert plant.config.kappa == data["kappa"]
    assert landing_ratio(plant, data["kappa"]) == pytest.approx(data["calibration_ratio"], rel=1e-3)


def test_calibration_reaches_an_attainable_ratio_and_refuses_the_thesis_ratio(plant):
    k = calibrate_kappa(plant, target=1.03)
    assert abs(landing_ratio(plant, k) / 1.03 - 1.0) < 0.01
    with pytest.raises(ValueError, match="no impedance scale reaches the ratio 1.3436"):
        calibrate_kappa(plant)


def test_thigh_mount_lands_shorter_than_shank(plant):
    """The thesis's H8 in direction: the same torque on the thigh gives a shorter step."""
    zs = {seg: _episode(MedSwingEnv(plant="gait", med_segment=seg), 5.0)[-1][1]["z_hs"] for seg in ("shank", "thigh")}
    assert zs["thigh"] < zs["shank"]
    assert zs["shank"] > 0.6383


# ---------------------------------------------------------------------------- environment
def test_checkers_gait_plant():
    from test_med_env import RECOMMENDATION, _checked

    env = gym.make(ENV_ID, plant="gait", noise="small", randomize={"initial_state": True}).unwrapped
    assert _checked(env, RECOMMENDATION) == []


def test_reproducible_by_seed_and_pickles():
    kw = {"plant": "gait", "noise": "small", "randomize": {"initial_state": True, "z_ref_range": (0.6, 0.8)}}
    a = [o for o, _ in _episode(MedSwingEnv(**kw), 2.0, seed=3)]
    b = [o for o, _ in _episode(MedSwingEnv(**kw), 2.0, seed=3)]
    c = [o for o, _ in _episode(MedSwingEnv(**kw), 2.0, seed=4)]
    assert np.array_equal(np.array(a), np.array(b))
    assert not np.array_equal(np.array(a[:5]), np.array(c[:5]))
    env = MedSwingEnv(plant="gait")
    env.reset(seed=0)
    for _ in range(10):
        env.step(np.array([1.0], np.float32))
    twin = pickle.loads(pickle.dumps(env))
    for _ in range(5):
        oa = env.step(np.array([4.0], np.float32))[0]
        ob = twin.step(np.array([4.0], np.float32))[0]
        assert np.array_equal(oa, ob)


def test_random_actions_stay_finite():
    env = MedSwingEnv(plant="gait", torque_limits=(-5.0, 5.0))
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    for _ in range(3000):
        obs, r, term, _, _info = env.step(rng.uniform(-5, 5, 1).astype(np.float32))
        assert np.all(np.isfinite(obs)) and math.isfinite(r) and env.observation_space.contains(obs)
        if term:
            env.reset()


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"actuator": "cmg"}, "actuator"),
        ({"n_steps": 2}, "n_steps"),
        ({"slope_rad": 0.05}, "slope_rad"),
        ({"disturbance": {"amplitude": 1.0}}, "disturbance"),
        ({"randomize": {"params": True}}, "params"),
        ({"t_max": 3.0}, "t_max"),
        ({"substeps": 5}, "substeps"),
        ({"med_segment": "foot"}, "med_segment"),
    ],
)
def test_invalid_options_name_the_argument(kwargs, field):
    with pytest.raises(ValueError, match=field):
        MedSwingEnv(plant="gait", **kwargs)


def test_config_errors_name_the_file(tmp_path):
    with pytest.raises(Exception, match="no_such_gait.yaml"):
        GaitPlantConfig.load("no_such_gait")
    assert dataclasses.is_dataclass(GaitPlantConfig.load("opensim_subject01"))


def test_a_gait_without_a_gait_plant_configuration_gets_the_templates_model_and_gains(tmp_path, monkeypatch):
    """``python -m exo_env.med.gait_plant NAME`` for a walker without a configuration starts from
    the template gait's (its thigh model and nominal gains, its comments naming the walker; the
    thigh stated as a stand-in); only κ is then calibrated."""
    import shutil

    from exo_env.med import gait_plant as GP
    from exo_env.params import load_yaml_mapping

    shutil.copy(GP.GAIT_CONFIG_DIR / f"{GP.TEMPLATE_GAIT}.yaml", tmp_path / f"{GP.TEMPLATE_GAIT}.yaml")
    monkeypatch.setattr(GP, "GAIT_CONFIG_DIR", tmp_path)
    lines = GP.template_lines("sm2019_2014004_c4")
    text = "\n".join(lines)
    assert "opensim_subject01 gait" not in text and "for the sm2019_2014004_c4 gait" in text
    assert "a stand-in for this walker's" in text
    assert not any(ln.startswith(("kappa:", "calibration_ratio:", "# calibration:")) for ln in lines)
    (tmp_path / "new.yaml").write_text(text + "\nkappa: 300\n")
    template = load_yaml_mapping(tmp_path / f"{GP.TEMPLATE_GAIT}.yaml")
    new = load_yaml_mapping(tmp_path / "new.yaml")
    for key in ("osim", "hip_stiffness_nm_rad", "hip_damping_nms_rad", "knee_stiffness_nm_rad", "knee_damping_nms_rad"):
        assert new[key] == template[key], key


def test_the_toe_of_the_gait_driven_leg_replays_the_recorded_toe_and_its_clearance():
    """Without torque the gait plant replays the recording, so its toe (the ankle less the foot
    length along the foot axis, through the model's own chain) follows the recorded toe joint,
    read from the cycle's own samples, within 3 mm over the swing; the minimum toe clearance of
    that run is the recording's. ``mid_swing_minimum`` on hand-made curves: the dip between the
    first and the last rise, None without two."""
    from exo_env.gait import load_gait
    from exo_env.med.env import MedSwingEnv
    from exo_env.med.gait_plant import mid_swing_minimum, recorded_min_toe_clearance
    from exo_harness.med_swing import med_metrics

    env = MedSwingEnv(plant="gait")
    _, info = env.reset(seed=0)
    ts, clearance = [info["t"]], [info["toe_clearance"]]
    while True:
        *_, term, trunc, info = env.step(np.zeros(1, np.float32))
        ts.append(info["t"])
        clearance.append(info["toe_clearance"])
        if term or trunc:
            break
    assert info["terminated_by"] == "heel_strike"
    cycle, gp = load_gait("opensim_subject01"), env.gait_plant
    t = cycle.t - cycle.t[0]
    recorded = np.interp((gp.t_toe_off + np.array(ts)) % cycle.period_s, t, cycle.toe[:, 1]) - gp.toe_ground_y
    np.testing.assert_allclose(clearance, recorded, atol=3e-3)
    trace = {"toe_clearance": np.array(clearance), "torque": np.zeros(len(ts)), "z_ref": np.full(len(ts), 0.7)}
    m = med_metrics(trace, None, recorded_toe_clearance_m=recorded_min_toe_clearance(gp, cycle))
    assert 0.01 < m["min_toe_clearance_m"] < 0.04
    assert abs(m["toe_clearance_error_m"]) < 1e-3
    assert mid_swing_minimum([0.0, 2.0, 1.0, 0.5, 1.5, 3.0, 2.5]) == 0.5
    assert mid_swing_minimum([0.0, 1.0, 2.0, 3.0]) is None and mid_swing_minimum([0.0, 2.0, 1.0]) is None
