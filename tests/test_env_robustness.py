"""Robustness of KneeExo-v0 under random valve commands: no NaN/inf anywhere, pressures and
piston positions within physical limits, termination when a piston leaves its stroke.

Physical pressure bound. A chamber can only exceed the highest rail while the piston
compresses it faster than its open valve lets the oil out to that rail. The valve flow is
Q = Q_nom sqrt(Δp / p_nom) (Eq. 3.2), so the overpressure needed to pass the displaced flow
Q = A · dz/dψ · ψ̇ is Δp = p_nom (Q / Q_nom)². The largest displacement rate belongs to the
bore-side chamber A (largest area, on the AB piston whose dz1/dψ is at most r_hi), and the
knee rate stays below 20 rad/s (checked below on the noise-free runs), so
p <= p_HP + p_nom (A_A r_hi 20 rad/s / Q_nom)² holds on every step. Below, pressures never
fall under the cavitation floor p_min.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from exo_env.env import KneeExoEnv
from exo_env.plant.hydraulics import BAR

# rad/s: bound on |ψ̇|. Walking peaks near 7 rad/s; random valve commands reach 15.7 rad/s on the
# default gait (10.9 with its earlier thesis-structure contact model: the roll-over model keeps the
# toe on the ground until toe-off, where the random forces drive the shank against it)
KNEE_RATE_BOUND = 20.0
DEFAULT_STEPS = 10_000
OTHER_STEPS = 1_500

COMBINATIONS = list(itertools.product(["none", "small", "large"], [True, False], ["model", "data", "none"]))


def pressure_margin_pa(env: KneeExoEnv) -> float:
    """Δp = p_nom (Q/Q_nom)² for the largest displacement flow Q = max_i A_i dz_i/dψ · ψ̇_max."""
    hp, tp = env.hydraulics, env.transmission
    dz1 = max(tp.ratio_low_m_rad, tp.ratio_high_m_rad)  # the logistic ratio lies between them
    # chambers A, B sit on the AB piston (dz1/dψ), C, D on the CD piston (dz2/dψ = ½ dz1/dψ)
    rates = [hp.area_a_m2 * dz1, hp.area_b_m2 * dz1, hp.area_c_m2 * dz1 / 2, hp.area_d_m2 * dz1 / 2]
    q = max(rates) * KNEE_RATE_BOUND  # m³/s
    q_nom = hp.nominal_flow_l_min / 60e3  # L/min -> m³/s
    return hp.nominal_pressure_drop_bar * BAR * (q / q_nom) ** 2


def all_finite(info: dict) -> bool:
    for key, value in info.items():
        if key == "terminated_by":
            continue
        if not np.all(np.isfinite(np.asarray(value, dtype=float))):
            return False
    return True


def run_random(env: KneeExoEnv, n_steps: int, seed: int) -> dict[str, float]:
    """``n_steps`` random valve commands with a reset at every episode end; checks every step
    and returns what was observed."""
    rng = np.random.default_rng(seed)
    hp = env.hydraulics
    p_hp = hp.rails_pa[-1]
    p_top = p_hp + pressure_margin_pa(env)
    p_floor = hp.min_pressure_bar * BAR
    stroke = hp.stroke_ab_m
    i_rate = env.observation_names.index("knee_rate")
    noise_free = env.noise.rate_std_rad_s == 0 and env.noise.angle_std_rad == 0
    stats = {"p_max": 0.0, "p_min": math.inf, "knee_rate_max": math.nan, "episodes": 0, "stroke_ends": 0}
    obs, info = env.reset(seed=seed)
    for _ in range(n_steps):
        action = rng.integers(0, hp.n_rails, 4)
        obs, reward, terminated, truncated, info = env.step(action)
        assert np.all(np.isfinite(obs)) and obs in env.observation_space
        assert math.isfinite(reward) and reward <= 0.0
        assert all_finite(info), info
        p = info["pressures"]
        assert np.all(p >= 0.0) and np.all(p >= p_floor - 1.0), p
        assert np.all(p <= p_top), (p / BAR, p_top / BAR)
        stats["p_max"] = max(stats["p_max"], float(p.max()))
        stats["p_min"] = min(stats["p_min"], float(p.min()))
        if noise_free:
            stats["knee_rate_max"] = np.fmax(stats["knee_rate_max"], abs(float(obs[i_rate])))
        z1 = info["piston_position"]
        outside = not 0.0 <= z1 <= stroke
        assert info["terminated_by"] != "non-finite"
        if outside:
            assert terminated and info["terminated_by"] == "stroke", (z1, info["terminated_by"])
            stats["stroke_ends"] += 1
        if info["terminated_by"] == "stroke":
            assert outside
        if terminated:
            assert info["terminated_by"] in ("angle-error", "stroke") and not truncated
        else:
            assert info["terminated_by"] == ""
        if terminated or truncated:
            stats["episodes"] += 1
            obs, info = env.reset()
    if noise_free:
        assert stats["knee_rate_max"] < KNEE_RATE_BOUND  # the margin's premise holds
    return stats


def _record(name: str, env: KneeExoEnv, stats: dict[str, float]) -> None:
    """Print what a run saw (shown with ``pytest -s``): the overpressure above p_HP in bar."""
    over = (stats["p_max"] - env.hydraulics.rails_pa[-1]) / BAR
    print(
        f"\n{name}: max p - p_HP = {over:.1f} bar (bound {pressure_margin_pa(env) / BAR:.1f} bar), "
        f"min p = {stats['p_min'] / BAR:.3f} bar, "
        f"max |knee rate| = {stats['knee_rate_max']:.2f} rad/s (noise-free runs only), "
        f"{stats['episodes']} episodes, {stats['stroke_ends']} stroke ends"
    )


@pytest.mark.parametrize("noise, torque_sensor, grf", COMBINATIONS, ids=lambda v: str(v))
def test_random_actions_stay_physical(noise, torque_sensor, grf):
    default = (noise, torque_sensor, grf) == ("small", True, "model")
    env = KneeExoEnv(noise=noise, torque_sensor=torque_sensor, grf=grf)
    seed = COMBINATIONS.index((noise, torque_sensor, grf))
    stats = run_random(env, DEFAULT_STEPS if default else OTHER_STEPS, seed)
    assert stats["episodes"] >= 20  # random commands end episodes often: many resets covered
    _record(f"noise={noise},torque_sensor={torque_sensor},grf={grf}", env, stats)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"pressure_rails": 3},
        {"pressure_rails": 4, "grf": "data"},
        # a loose angle bound lets random commands push the pistons to their stroke ends
        {"max_angle_error_deg": 180.0, "noise": "none"},
        {
            "randomize": {
                "random_phase": True,
                "cadence": (0.9, 1.1),
                "mass_spread": 0.1,
                "friction_spread": 0.2,
                "noise_level": (0, 1),
                "torque_sensor_probability": 0.5,
            }
        },
        {"dt": 0.005, "pressure_rails": 3},
    ],
    ids=["rails3", "rails4-data", "loose-bound", "randomized", "dt5ms-rails3"],
)
def test_random_actions_other_settings(kwargs):
    env = KneeExoEnv(**kwargs)
    stats = run_random(env, 3_000, 100)
    assert stats["episodes"] >= 10
    if kwargs.get("max_angle_error_deg") == 180.0:
        assert stats["stroke_ends"] >= 5  # the stroke check was exercised
    _record(",".join(f"{k}={v}" for k, v in kwargs.items() if k != "randomize") or "randomized", env, stats)


def test_margin_is_physically_sized():
    """The bound used above: ≈ 459 bar with the default parameters (A_A = 5.03e-5 m²,
    r_hi = 0.09 m/rad, Q_nom = 1.5 L/min, p_nom = 35 bar), computed by hand here."""
    env = KneeExoEnv()
    q = 5.03e-5 * 0.09 * 20.0 * 60e3  # L/min
    assert pressure_margin_pa(env) / BAR == pytest.approx(35.0 * (q / 1.5) ** 2, rel=1e-12)
    assert 400 < pressure_margin_pa(env) / BAR < 500
