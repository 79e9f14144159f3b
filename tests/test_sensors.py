"""The sensor models (``exo_env.sensors.SensorModel``) and the ``realistic-sensors`` scenario.

The checks are against independent references: a Monte Carlo estimate of the differentiated
rate's noise against the closed form, the backward difference recomputed from the observed
angles, the encoder's grid, and a least-squares fit recovering the torque sensor's gain error,
offset and drift from the measured against the true external torque.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from exo_env import env_kernel as EK
from exo_env.env import KneeExoEnv
from exo_env.plant import kernel as K
from exo_env.sensors import REALISTIC_NOISE, SENSOR_PRESETS, NoiseSpec, SensorModel, parse_sensors
from exo_harness.harness import RunSpec, available_controllers, get_scenario, run_one

DT = 0.01


def _measure_constant_angle(model: SensorModel, noise: NoiseSpec, n: int, seed: int) -> np.ndarray:
    """The measured rates of the compiled ``measure`` for a shank at rest (angle 0.3 rad)."""
    env_like = KneeExoEnv(noise="none")  # only for the sizes of the arrays
    E = np.zeros(EK.E_SIZE)
    E[EK.E_ANGLE_STD], E[EK.E_TORQUE_SENSOR] = noise.angle_std_rad, 0.0
    E[EK.E_ANGLE_RES] = model.angle_resolution_rad
    E[EK.E_RATE_FROM_ANGLE] = 1.0
    E[EK.E_RATE_ALPHA] = model.rate_filter_alpha(DT)
    S = np.zeros(env_like.plant.new_state(0.0, np.zeros(4, dtype=np.int64))[0].shape)
    S[K.S_PHI2] = 0.3
    out, R = np.zeros(K.O_SIZE), np.zeros(EK.R_SIZE)
    normals = np.random.default_rng(seed).standard_normal((n, 3))
    rates = np.empty(n)
    for k in range(n):
        EK.measure(S, out, E, normals[k], R, DT, k == 0)
        rates[k] = R[EK.R_RATE_MEAS]
    return rates[50:]  # past the filter's start


@pytest.mark.parametrize("filter_hz", [0.0, 25.0])
def test_the_differentiated_rates_noise_matches_its_closed_form(filter_hz):
    model = SensorModel(angle_resolution_rad=2 * math.pi / 2**14, rate_from_angle=True, rate_filter_hz=filter_hz)
    noise = NoiseSpec(angle_std_rad=math.radians(0.03))
    rates = _measure_constant_angle(model, noise, 40_000, seed=3)
    expected = model.rate_noise_std(noise, DT)
    assert abs(np.mean(rates)) < 0.02 * expected  # unbiased at rest
    assert np.std(rates) == pytest.approx(expected, rel=0.03)
    if filter_hz == 0:  # the plain difference of white noise: σ √2 / Δt (rounding included)
        sigma2 = noise.angle_std_rad**2 + model.angle_resolution_rad**2 / 12
        assert expected == pytest.approx(math.sqrt(2 * sigma2) / DT, rel=1e-12)


def _run(env: KneeExoEnv, seed: int, n: int | None = None):
    """(observation, info) pairs of a run under PD + FSA2."""
    from baselines.registry import make_controller

    controller = make_controller("pd-fsa2")
    obs, info = env.reset(seed=seed)
    controller.reset(seed, env.describe())
    pairs = [(obs, info)]
    for _ in range(n or env.n_steps):
        obs, _, term, trunc, info = env.step(controller.act(obs))
        pairs.append((obs, info))
        if term or trunc:
            break
    return pairs


def test_the_rate_is_the_backward_difference_of_the_measured_angle():
    env = KneeExoEnv(noise={"angle_std_rad": 0.002, "rate_std_rad_s": 0.0}, sensors={"rate_from_angle": True})
    names = env.observation_names
    ia, ir = names.index("shank_angle"), names.index("shank_rate")
    pairs = _run(env, seed=4)
    lagged = 0
    for (o0, _), (o1, info) in zip(pairs[:-1], pairs[1:]):
        assert o1[ir] == pytest.approx((float(o1[ia]) - float(o0[ia])) / DT, abs=2e-4)
        lagged += abs(o1[ir] - info["shank_rate"]) > 0.05
    assert lagged > len(pairs) // 4  # not the true rate: it lags by half a period and carries noise


def test_the_encoder_rounds_the_angle_to_its_grid():
    lsb = 2 * math.pi / 2**12
    env = KneeExoEnv(noise="none", sensors={"angle_resolution_rad": lsb})
    ia = env.observation_names.index("shank_angle")
    for obs, info in _run(env, seed=0, n=60):
        counts = float(obs[ia]) / lsb
        assert abs(counts - round(counts)) < 1e-3  # float32 rounding of a multiple of the LSB
        assert abs(float(obs[ia]) - info["shank_angle"]) <= 0.5 * lsb + 1e-6


def test_the_torque_sensors_gain_offset_and_drift_are_drawn_per_episode_and_recovered():
    model = SensorModel(torque_gain_error=0.05, torque_offset_nm=3.0, torque_drift_nm_per_s=2.0)
    noise_std = 0.05
    fits = []
    for seed in (1, 2, 3):
        env = KneeExoEnv(noise={"torque_std_nm": noise_std}, sensors=model)
        ie = env.observation_names.index("ext_torque")
        pairs = _run(env, seed=seed)
        m_true = np.array([info["ext_torque"] for _, info in pairs])
        t = np.array([info["t"] for _, info in pairs])
        err = np.array([float(o[ie]) for o, _ in pairs]) - m_true
        A = np.column_stack([m_true, np.ones_like(t), t])
        coef, *_ = np.linalg.lstsq(A, err, rcond=None)
        resid = err - A @ coef
        assert np.std(resid) == pytest.approx(noise_std, rel=0.3, abs=2e-5)  # white noise (+ float32 rounding)
        g, b0, b1 = coef
        assert abs(g) <= 0.05 + 5e-3 and abs(b0) <= 3.0 + 0.05 and abs(b1) <= 2.0 + 0.1
        fits.append(coef)
        d = env.describe()
        assert d.sensors == model and d.noise.torque_std_nm == noise_std  # the data sheet, not the draws
    assert np.ptp(np.array(fits)[:, 1]) > 0.1  # the offset differs between episodes


def test_ideal_sensors_draw_nothing_more():
    """The thesis's scenarios keep their noise streams: an ideal sensor model draws nothing."""
    a = KneeExoEnv(noise="large")
    b = KneeExoEnv(noise="large", sensors="ideal")
    for (oa, _), (ob, _) in zip(_run(a, 7, 30), _run(b, 7, 30)):
        np.testing.assert_array_equal(oa, ob)
    assert parse_sensors(None).is_ideal and SENSOR_PRESETS["ideal"].is_ideal


def test_the_realistic_scenario_describes_its_sensors():
    env = KneeExoEnv(**get_scenario("realistic-sensors").env_kwargs())
    d = env.describe()
    assert d.sensors == SENSOR_PRESETS["realistic"] and not d.sensors.is_ideal
    assert d.noise.angle_std_rad == REALISTIC_NOISE.angle_std_rad
    assert d.noise.rate_std_rad_s == pytest.approx(SENSOR_PRESETS["realistic"].rate_noise_std(REALISTIC_NOISE, env.dt))
    with pytest.raises(ValueError, match="rate_std_rad_s"):
        KneeExoEnv(noise="small", sensors="realistic")


@pytest.mark.parametrize("controller", sorted(available_controllers("knee-exo")))
def test_every_registered_controller_runs_with_realistic_sensors(controller):
    record = run_one(RunSpec(controller, get_scenario("realistic-sensors"), seed=0, keep_trace=False)).record
    assert record["config"]["env"]["sensors"] == "realistic"
    assert record["n_steps"] > 0 and math.isfinite(record["metrics"]["e_pos_rms_deg"])
