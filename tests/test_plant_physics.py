"""Whole-plant physics against hand predictions: the actuator's sign chain, a static equilibrium,
the valve timing inside the compiled step, and measurement noise that does not depend on the
actions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.nearest_level import NearestLevelController
from exo_env.env import KneeExoEnv
from exo_env.plant import kernel as K
from exo_env.plant.hydraulics import BAR, HydraulicParams
from exo_env.plant.leg import LegParams
from exo_env.plant.plant import Plant
from exo_env.plant.trajectory import GaitTable
from exo_env.plant.transmission import TransmissionParams
from exo_env.vector import KneeExoVectorEnv

HIGH, LOW = np.array([1, 0, 1, 0]), np.array([0, 1, 0, 1])  # A, C on HP / B, D on HP


def j_eff_by_hand(lp: LegParams, phi1: float, phi2: float) -> float:
    """Inertia of foot + shank about the knee for a shank rotation with the foot angle held:
    J2 + m2 |CM2 - K|² + m1 l2² + m1 l2 ((l1 - ζ1) cos(φ1 - φ2) + η1 sin(φ1 - φ2))."""
    a1, a2 = lp.foot_length_m - lp.foot_cm_along_m, lp.shank_length_m - lp.shank_cm_along_m
    return (
        lp.shank_inertia_kg_m2
        + lp.shank_mass_kg * (a2**2 + lp.shank_cm_normal_m**2)
        + lp.foot_mass_kg * lp.shank_length_m**2
        + lp.foot_mass_kg
        * lp.shank_length_m
        * (a1 * math.cos(phi1 - phi2) + lp.foot_cm_normal_m * math.sin(phi1 - phi2))
    )


# ------------------------------------------------------------------------------ actuator sign
def test_pressure_in_the_extending_chambers_extends_the_knee_in_the_env() -> None:
    """Valves A, C on HP (B, D on LP) vs the converse, from the same state in swing (room in the
    stroke both ways): A and C fill, the piston force and the knee torque are positive, the knee
    extends relative to the other run, by ½ ΔM/J_eff (t - t_valve)² with the valve lag between
    the dead time (2 ms) and the 95 % pressure rise (6.6 ms)."""
    runs = {}
    for name, cmd in (("high", HIGH), ("low", LOW)):
        env = KneeExoEnv(noise="none", grf="none", torque_sensor=True)
        obs, info0 = env.reset(seed=0, options={"phase": 0.7})
        infos = []
        for _ in range(2):
            obs, _, terminated, _, info = env.step(cmd)
            assert not terminated
            infos.append(info)
        runs[name] = (info0, infos)
    (h0, high), (l0, low) = runs["high"], runs["low"]
    assert h0["shank_angle"] == l0["shank_angle"]
    p_hp, p_lp = 200 * BAR, 1.01325 * BAR
    for i, (hi, lo) in enumerate(zip(high[-1]["pressures"], low[-1]["pressures"])):
        extending = i in (0, 2)  # A and C push the piston out
        assert (hi if extending else lo) == pytest.approx(p_hp, rel=0.02)
        assert (lo if extending else hi) < 10 * BAR  # near LP (oil pushed out by the piston lifts it a little)
    assert high[-1]["actuator_force"] > 1000.0 and low[-1]["actuator_force"] < -800.0
    assert high[-1]["actuator_torque"] > 0.0 > low[-1]["actuator_torque"]
    # extension: φ2 and ψ grow with the thigh prescribed (ψ = π + φ2 - φ3)
    d_phi = high[-1]["shank_angle"] - low[-1]["shank_angle"]
    assert high[-1]["knee_angle"] - low[-1]["knee_angle"] == pytest.approx(d_phi, rel=1e-9)
    # magnitude: ΔF = (p_HP - p_LP)(A_A + A_B + ½ A_C + ½ A_D) once the chambers have switched
    hp = HydraulicParams()
    d_force = (p_hp - p_lp) * (hp.area_a_m2 + hp.area_b_m2 + 0.5 * (hp.area_c_m2 + hp.area_d_m2))
    assert high[-1]["actuator_force"] - low[-1]["actuator_force"] == pytest.approx(d_force, rel=0.03)
    ratio = h0["transmission_ratio"]
    env = KneeExoEnv(noise="none", grf="none")
    obs, _ = env.reset(seed=0, options={"phase": 0.7})
    n = env.observation_names
    j_eff = j_eff_by_hand(env.leg, float(obs[n.index("foot_angle")]), h0["shank_angle"])
    accel = d_force * ratio / j_eff  # rad/s², a few hundred
    t = 2 * env.dt
    assert 0.5 * accel * (t - 6.6e-3) ** 2 * 0.9 < d_phi < 0.5 * accel * (t - 2e-3) ** 2 * 1.1, (d_phi, accel)


# --------------------------------------------------------------------------- static equilibrium
def still_plant(lp: LegParams, hp: HydraulicParams, phi1: float, phi2: float, phi3: float, dt: float = 0.01) -> Plant:
    """A plant on a motionless 'gait': thigh, knee point and foot fixed, no ground force."""
    table = np.zeros((8, K.G_SIZE))
    table[:, K.G_PHI1], table[:, K.G_PHI2], table[:, K.G_PHI3] = phi1, phi2, phi3
    table[:, K.G_XK], table[:, K.G_YK], table[:, K.G_XH] = 0.0, 0.5, 0.0
    gait = GaitTable(table=table, period_s=1.0, belt_speed_m_s=0.0, name="still")
    return Plant(gait, hp, TransmissionParams(), lp, None, grf="none", dt=dt)


def test_actuator_torque_holds_the_shank_against_gravity_where_predicted_by_hand() -> None:
    """Thigh upright (φ3 = 90°), knee flexed to ψ = 120° (φ2 = 30°, the shank slanting back),
    foot horizontal (φ1 = 180°), CM offsets η = 0. Gravity's moment about the knee,
    M_g = g [(m2 (l2 - ζ2) + m1 l2) cos φ2 - m1 (l1 - ζ1)] > 0, pulls the shank toward hanging
    (extension); valves (A, B, C, D) on (LP, HP, LP, LP) give F = p_LP (A_A + ½A_C - ½A_D) - p_HP A_B,
    and the HP rail that makes F dz1/dψ = -M_g holds the shank still. 5 % more HP pressure
    flexes it at ΔM/J_eff."""
    lp = LegParams().replace(foot_cm_normal_m=0.0, shank_cm_normal_m=0.0)
    tp = TransmissionParams()
    phi1, phi2, phi3 = math.pi, math.radians(30.0), math.pi / 2
    psi = math.pi + phi2 - phi3
    x = (psi - math.radians(tp.transition_knee_angle_deg)) / math.radians(tp.transition_width_deg)
    ratio = tp.ratio_low_m_rad + (tp.ratio_high_m_rad - tp.ratio_low_m_rad) / (1 + math.exp(-x))  # ≈ 0.040 m/rad
    m_g = lp.gravity_m_s2 * (
        (lp.shank_mass_kg * (lp.shank_length_m - lp.shank_cm_along_m) + lp.foot_mass_kg * lp.shank_length_m)
        * math.cos(phi2)
        - lp.foot_mass_kg * (lp.foot_length_m - lp.foot_cm_along_m)
    )  # ≈ 8.95 N·m
    base = HydraulicParams()
    p_lp = base.rail_pressures_bar[0] * BAR
    p_hp = (p_lp * (base.area_a_m2 + 0.5 * base.area_c_m2 - 0.5 * base.area_d_m2) + m_g / ratio) / base.area_b_m2
    assert 90 * BAR < p_hp < 120 * BAR  # ≈ 103 bar: a plausible supply
    cmd = np.array([0, 1, 0, 0])
    drift = {}
    for scale in (1.0, 1.05):
        hp = base.replace(rail_pressures_bar=(base.rail_pressures_bar[0], scale * p_hp / BAR))
        plant = still_plant(lp, hp, phi1, phi2, phi3)
        S, hist = plant.new_state(0.0, cmd)
        out = np.zeros(K.O_SIZE)
        angles = []
        for _ in range(50 if scale == 1.0 else 1):  # 0.5 s held; 10 ms with the extra pressure
            plant.step(S, hist, cmd, out)
            angles.append(S[K.S_PHI2])
        drift[scale] = np.array(angles) - phi2
    assert np.max(np.abs(drift[1.0])) < math.radians(1e-4), np.degrees(np.abs(drift[1.0]).max())
    accel = -0.05 * p_hp * base.area_b_m2 * ratio / j_eff_by_hand(lp, phi1, phi2)  # flexion, ≈ -1 rad/s²
    assert drift[1.05][0] == pytest.approx(0.5 * accel * 0.01**2, rel=0.05)


# -------------------------------------------------------------------------------- valve timing
@pytest.mark.parametrize("dt", [1e-4, 2.5e-4])
def test_valves_in_the_compiled_step_wait_the_dead_time_then_ramp(dt: float) -> None:
    """Chamber A switched from LP to HP at t = 0, observed in the kernel's own state every period:
    its HP opening is 0 until 2 ms, then (t - 2 ms)/1 ms, 1 from 3 ms (the LP valve closes in
    step); no oil comes from the HP rail before 2 ms, and it does right after."""
    lp = LegParams()
    hp = HydraulicParams()
    plant = still_plant(lp, hp, math.pi, math.radians(70.0), math.pi / 2, dt=dt)
    start = np.array([0, 0, 0, 0])
    S, hist = plant.new_state(0.0, start)
    cmd = np.array([1, 0, 0, 0])
    out = np.zeros(K.O_SIZE)
    p0 = S[K.S_P]
    for k in range(1, round(5e-3 / dt) + 1):
        plant.step(S, hist, cmd, out)
        t = k * dt
        y = S[K.S_Y :].reshape(4, plant.n_rails)
        expected = min(max((t - 2e-3) / 1e-3, 0.0), 1.0)
        assert y[0, 1] == pytest.approx(expected, abs=1e-9), t
        assert y[0, 0] == pytest.approx(1.0 - expected, abs=1e-9), t
        np.testing.assert_array_equal(y[1:, 0], 1.0)  # the other chambers were not commanded
        if t <= 2e-3 + 1e-12:
            # nothing from the HP rail; the LP valve holds the pressure while the shank moves
            assert S[K.S_E_GROSS] == 0.0 and abs(S[K.S_P] - p0) < 0.1 * BAR, t
        elif t >= 2e-3 + dt - 1e-12:
            assert S[K.S_P] > p0 + 0.01 * BAR and S[K.S_E_GROSS] > 0.0, t
    assert S[K.S_P] > 50 * BAR  # 5 ms: well on the way to the rail


# ------------------------------------------------------------------------------------ noise
NOISE = {"angle_std_rad": 0.01, "rate_std_rad_s": 0.05, "torque_std_nm": 2.0}


class _Streams:
    """Two action streams on the same episode: the nearest-level controller, and the same with a
    random level offset of up to ±2 (other motions, other switching)."""

    def __init__(self, description) -> None:
        self.levels = description.force_levels
        self.ctrl = [NearestLevelController(), NearestLevelController()]
        for c in self.ctrl:
            c.reset(0, description)
        self.rng = np.random.default_rng(5)

    def act(self, i: int, obs: np.ndarray) -> np.ndarray:
        cmd = self.ctrl[i].act(obs)
        if i == 1:
            k = self.levels.index_of(cmd) + int(self.rng.integers(-2, 3))
            cmd = self.levels.commands[min(max(k, 0), self.levels.n_levels - 1)]
        return np.asarray(cmd, dtype=np.int64)


def _noise_rows(obs: np.ndarray, names: tuple, info: dict) -> list:
    """Measured minus true shank angle, rate and external torque (one env, or one per sub-env)."""
    return [obs[..., names.index(k)] - np.asarray(info[k]) for k in ("shank_angle", "shank_rate", "ext_torque")]


def _assert_same_noise(errors: list[np.ndarray], truths: list[np.ndarray]) -> None:
    m = min(len(e) for e in errors)
    assert m > 130  # past the first block of 128 noise draws
    assert np.max(np.abs(truths[0][:m] - truths[1][:m])) > math.radians(0.5)  # the motions differ
    # float32 observations of |x| < 40: rounding below 4e-6 (noise: 0.01 rad, 0.05 rad/s, 2 N·m)
    np.testing.assert_allclose(errors[0][:m], errors[1][:m], rtol=0, atol=1e-5)
    assert np.std(errors[0][:m, 0]) == pytest.approx(0.01, rel=0.25)  # and it is the configured noise


def test_measurement_noise_does_not_depend_on_the_actions() -> None:
    """Same seed, two different action streams: the measured minus the true shank angle, rate
    and external torque are the same sequence, while the true motions differ."""
    errors, truths = [], []
    streams = None
    for i in range(2):
        env = KneeExoEnv(noise=NOISE, grf="none", torque_sensor=True, n_cycles=2)
        obs, info = env.reset(seed=11)
        streams = streams or _Streams(env.describe())
        rows, true = [_noise_rows(obs, env.observation_names, info)], [info["shank_angle"]]
        while True:
            obs, _, terminated, truncated, info = env.step(streams.act(i, obs))
            if terminated or truncated:
                break
            rows.append(_noise_rows(obs, env.observation_names, info))
            true.append(info["shank_angle"])
        errors.append(np.array(rows))
        truths.append(np.array(true))
    _assert_same_noise(errors, truths)


def test_vector_env_noise_does_not_depend_on_the_actions() -> None:
    """The same in the vectorised environment: two sub-environments with one seed."""
    venv = KneeExoVectorEnv(2, autoreset_mode="Disabled", noise=NOISE, grf="none", torque_sensor=True, n_cycles=2)
    names = venv._batch.envs[0].observation_names
    obs, info = venv.reset(seed=[11, 11])
    streams = _Streams(venv._batch.envs[0].describe())
    rows, true = [np.array(_noise_rows(obs, names, info)).T], [np.asarray(info["shank_angle"])]
    while True:
        actions = np.stack([streams.act(i, obs[i]) for i in range(2)])
        obs, _, terminated, truncated, info = venv.step(actions)
        if (terminated | truncated).any():
            break
        rows.append(np.array(_noise_rows(obs, names, info)).T)
        true.append(np.asarray(info["shank_angle"]))
    rows, true = np.array(rows), np.array(true)  # (steps, env, 3), (steps, env)
    _assert_same_noise([rows[:, 0], rows[:, 1]], [true[:, 0], true[:, 1]])
