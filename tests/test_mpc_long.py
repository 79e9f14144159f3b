"""Long-horizon MPC (``mpc-long``): exact search against enumeration, discretisation against a
closed form, the estimators against textbook formulas, and short episodes in every scenario."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.mpc_long import MPCLongController
from baselines.registry import make_controller
from exo_env.env import KneeExoEnv
from exo_env.plant.period_model import P_D, P_J, P_K, T_A, T_B, T_C, T_G, T_PHI, period_models
from exo_env.plant.tracking_filters import kalman2, rate_filter
from exo_harness.knee_exo import SCENARIOS


# ---------------------------------------------------------------------------------------------
# exact search = full enumeration
# ---------------------------------------------------------------------------------------------
def _record_problems(n_rails: int, horizon: int, n_states: int, seed: int = 0, force_lag: bool = False) -> list[dict]:
    """Decision problems met along episodes of the nominal scenario (uncapped search); the valve
    dead time modelled, or with ``force_lag`` the force's whole response to a switch."""
    env = KneeExoEnv(noise="small", pressure_rails=n_rails)
    ctl = MPCLongController(
        horizon=horizon,
        node_cap=10**9,
        w_energy=1.0,
        w_move=0.3,
        dead_time_s=0.0 if force_lag else 0.002,
        force_lag=force_lag,
        valve_loss=True,
    )
    problems: list[dict] = []
    while len(problems) < n_states:
        obs, _ = env.reset(seed=seed)
        ctl.reset(seed, env.describe())
        done = False
        while not done and len(problems) < n_states:
            action = ctl.act(obs)
            problems.append(ctl.last_problem())
            obs, _, term, trunc, _ = env.step(action)
            done = term or trunc
        seed += 1
    return problems


def _enumerate(p: dict) -> tuple[float, np.ndarray]:
    """Cost of every level sequence (row-major: step 0 slowest), by plain forward simulation of
    the period models, one prefix level at a time; returns (minimum, all costs)."""
    forces_n, p_lev, sw_w = p["forces_by_period"], p["p_lev"], p["sw_w"]
    n_lev, nh = p_lev.shape[0], p["phi"].shape[0]
    x = p["x0"][None, :]
    cost = np.zeros(1)
    prev = np.array([p["k_prev"]])
    f_old = np.array([p["f_prev"]])
    levels = np.arange(n_lev)
    for n in range(nh):
        # every prefix (rows) times every level of step n (columns), flattened prefix-major
        x = (x @ p["phi"][n].reshape(2, 2).T + np.outer(f_old, p["a"][n]) + p["w"][n])[:, None, :] + (
            forces_n[n][None, :, None] * p["b"][n][None, None, :]
        )
        x = x.reshape(-1, 2)
        dp = p_lev[None, :, :] - p_lev[prev][:, None, :]
        step = (dp * dp) @ sw_w[0] + (np.maximum(dp, 0.0) * p_lev[None, :, :]) @ sw_w[1] + p["lev_cost"][n][None, :]
        step += sw_w[2, 0] * (levels[None, :] != prev[:, None])  # W_n per change of level
        cost = (cost[:, None] + step).reshape(-1) + p["w1"] * x[:, 0] ** 2 + p["w2"] * x[:, 1] ** 2
        prev = np.tile(levels, len(prev))
        f_old = np.tile(forces_n[n], len(f_old))
    cost += p["lev_const"]  # the cheapest level's energy in every period (a constant of the cost)
    return float(cost.min()), cost


@pytest.mark.parametrize(
    "n_rails, horizon, n_states, force_lag",
    [
        (2, 2, 120, False),
        (2, 3, 120, False),
        (2, 4, 120, False),
        (3, 2, 300, False),
        (3, 3, 30, False),
        (2, 3, 150, True),
        (2, 4, 150, True),
        (3, 2, 300, True),
    ],
)
def test_sphere_decoding_equals_enumeration(n_rails, horizon, n_states, force_lag):
    problems = _record_problems(n_rails, horizon, n_states, force_lag=force_lag)
    assert len(problems[0]["forces"]) == n_rails**4
    for p in problems:
        best, costs = _enumerate(p)
        seq = p["sequence"]
        idx = np.ravel_multi_index(tuple(seq), (len(p["forces"]),) * horizon)
        scale = max(1.0, abs(best))
        assert costs[idx] <= best + 1e-9 * scale, (costs[idx], best)  # the search's sequence is optimal
        assert abs(p["cost"] - costs[idx]) <= 1e-7 * scale  # and its reported cost is that sequence's


def test_node_cap_falls_back_to_the_shifted_previous_sequence():
    env = KneeExoEnv(noise="small")
    ctl = MPCLongController(horizon=10, node_cap=1)
    obs, _ = env.reset(seed=0)
    ctl.reset(0, env.describe())
    obs, *_ = env.step(ctl.act(obs))
    prev = ctl.last_sequence
    ctl.act(obs)
    assert ctl.last_nodes <= 1
    # stopped after one node: the result is the shifted previous sequence or better
    p = ctl.last_problem()
    guess = np.r_[prev[1:], prev[-1]]
    assert p["cost"] <= _sequence_cost(p, guess) + 1e-9 * abs(p["cost"])


def _sequence_cost(p: dict, seq: np.ndarray) -> float:
    x = p["x0"].copy()
    f_old, prev, cost = p["f_prev"], p["k_prev"], 0.0
    for n, s in enumerate(seq):
        f_new = p["forces_by_period"][n, s]
        x = p["phi"][n].reshape(2, 2) @ x + p["a"][n] * f_old + p["b"][n] * f_new + p["w"][n]
        cost += p["w1"] * x[0] ** 2 + p["w2"] * x[1] ** 2
        dp = p["p_lev"][s] - p["p_lev"][prev]
        cost += float(np.sum(p["sw_w"][0] * dp * dp + p["sw_w"][1] * np.maximum(dp, 0.0) * p["p_lev"][s]))
        cost += p["sw_w"][2, 0] * (s != prev)
        cost += p["lev_cost"][n, s]
        f_old, prev = f_new, s
    return cost


# ---------------------------------------------------------------------------------------------
# discretisation
# ---------------------------------------------------------------------------------------------
def _closed_form(k: float, d: float, j: float, ts: float) -> tuple[np.ndarray, np.ndarray]:
    """Transition Φ and the response to a unit constant acceleration input of ë + 2ζω ė + ω² e = u
    (underdamped), by the textbook formulas."""
    w = math.sqrt(k / j)
    z = d / (2 * j * w)
    wd = w * math.sqrt(1 - z * z)
    ex = math.exp(-z * w * ts)
    c, s = math.cos(wd * ts), math.sin(wd * ts)
    phi = np.array(
        [
            [ex * (c + z * w / wd * s), ex * s / wd],
            [-ex * w * w / wd * s, ex * (c - z * w / wd * s)],
        ]
    )
    # unit step of u: e(t) = (1 - ex (c + zw/wd s)) / w², ė = ex s / wd
    step = np.array([(1 - ex * (c + z * w / wd * s)) / (w * w), ex * s / wd])
    return phi, step


@pytest.mark.parametrize("k, d", [(2500.0, 15.0), (900.0, 3.0), (50.0, 1.0)])
def test_period_model_matches_the_closed_form(k, d):
    j, r, m_req, h, m = 0.45, 0.08, 12.0, 1e-3, 10
    mid = np.zeros((m, 8))
    mid[:, P_K], mid[:, P_D], mid[:, P_J] = k, d, j
    mid[:, 4], mid[:, 5] = r, m_req  # P_R, P_MREQ
    row = period_models(mid, h, m, 0)[0]
    phi, step = _closed_form(k, d, j, m * h)
    np.testing.assert_allclose(row[T_PHI : T_PHI + 4].reshape(2, 2), phi, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(row[T_B : T_B + 2], step * r / j, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(row[T_C : T_C + 2], -step * m_req / j, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(row[T_G : T_G + 2], step / j, rtol=1e-9, atol=1e-15)
    assert np.all(row[T_A : T_A + 2] == 0.0)
    # with a dead time the old and the new level share the period: a + b is the whole step,
    # and a is the old level's impulse over the dead time carried to the end of the period
    rows = period_models(mid, h, m, 3)[0]
    np.testing.assert_allclose(rows[T_A : T_A + 2] + rows[T_B : T_B + 2], step * r / j, rtol=1e-9)
    phi_rest, _ = _closed_form(k, d, j, (m - 3) * h)
    _, step_dead = _closed_form(k, d, j, 3 * h)
    np.testing.assert_allclose(rows[T_A : T_A + 2], phi_rest @ step_dead * r / j, rtol=1e-9)


# ---------------------------------------------------------------------------------------------
# estimators
# ---------------------------------------------------------------------------------------------
def test_kalman2_equals_the_matrix_kalman_filter():
    rng = np.random.default_rng(3)
    phi = np.array([[1.0, 0.01], [-0.4, 0.97]])
    q = np.array([[2e-8, 1e-7], [1e-7, 1e-3]])
    r = np.diag([1e-3, 0.1])
    x_ref, P_ref = np.zeros(2), np.diag([1e-6, 1e-4])
    x, P = x_ref.copy(), np.array([1e-6, 0.0, 1e-4])
    for _ in range(50):
        u, y = rng.normal(size=2) * [1e-3, 0.05], rng.normal(size=2) * [0.03, 0.3]
        kalman2(x, P, phi.ravel(), u, y, np.array([q[0, 0], q[0, 1], q[1, 1]]), np.diag(r).copy())
        xm, Pm = phi @ x_ref + u, phi @ P_ref @ phi.T + q
        gain = Pm @ np.linalg.inv(Pm + r)
        x_ref, P_ref = xm + gain @ (y - xm), (np.eye(2) - gain) @ Pm
        np.testing.assert_allclose(x, x_ref, rtol=1e-9, atol=1e-14)
        np.testing.assert_allclose(P, [P_ref[0, 0], P_ref[0, 1], P_ref[1, 1]], rtol=1e-8, atol=1e-18)


def test_rate_filter_tracks_a_sine_through_angle_noise():
    """e = A sin ωt measured with 0.57° noise, ė exactly: the filter's error is far below the noise."""
    ts, a, w = 0.01, math.radians(1.0), 2 * math.pi * 1.5
    sa = 0.01  # rad
    rng = np.random.default_rng(0)
    t = np.arange(400) * ts
    e_true, de_true = a * np.sin(w * t), a * w * np.cos(w * t)
    e, de, p = 0.0, de_true[0], 0.0
    err = []
    for k in range(1, len(t)):
        e, de, p = rate_filter(e, de, p, e_true[k] + sa * rng.normal(), de_true[k], ts, (3e-4) ** 2, sa * sa, 0.0)
        err.append(e - e_true[k])
    rms = float(np.sqrt(np.mean(np.square(err[50:]))))
    assert rms < sa / 4  # the raw measurement's error is sa
    # steady state of the scalar filter: P⁻ = P + q, K = P⁻/(P⁻ + R), P = (1 - K) P⁻ (Riccati fixed point)
    qv, rv = (3e-4) ** 2, sa * sa
    pm = (qv + math.sqrt(qv * qv + 4 * qv * rv)) / 2
    assert p == pytest.approx(pm * rv / (pm + rv), rel=1e-6)


# ---------------------------------------------------------------------------------------------
# episodes
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
def test_short_episode_in_every_scenario(scenario):
    env = KneeExoEnv(**SCENARIOS[scenario].env_kwargs())
    ctl = make_controller("mpc-long")
    obs, _ = env.reset(seed=1)
    ctl.reset(1, env.describe())
    for _ in range(60):
        obs, _, term, _, info = env.step(ctl.act(obs))
        assert not term, info["terminated_by"]
    assert abs(math.degrees(info["shank_angle"] - info["shank_angle_ref"])) < 5.0


def test_three_rails_episode():
    env = KneeExoEnv(pressure_rails=3)
    ctl = make_controller("mpc-long")
    obs, _ = env.reset(seed=0)
    ctl.reset(0, env.describe())
    for _ in range(40):
        action = ctl.act(obs)
        assert action.shape == (4,) and action.max() <= 2
        obs, _, term, _, _ = env.step(action)
        assert not term


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="horizon"):
        MPCLongController(horizon=0)
    with pytest.raises(ValueError, match="node_cap"):
        MPCLongController(node_cap=0)
    with pytest.raises(ValueError, match="estimator"):
        MPCLongController(estimator="magic")
    with pytest.raises(ValueError, match="w_switch"):
        MPCLongController(w_switch=-1.0)
    with pytest.raises(ValueError, match="w_move"):
        MPCLongController(w_move=-0.1)
    with pytest.raises(ValueError, match="disturbance_decay"):
        MPCLongController(disturbance_decay=1.5)


def test_disturbance_decays_geometrically_over_the_horizon():
    """The disturbance's share of the predicted affine term in period n is decay^n times the
    held one's (the share: the difference to the prediction without a disturbance estimate)."""
    env = KneeExoEnv(noise="small")
    obs, _ = env.reset(seed=3)
    for _ in range(20):  # into stance, where d is large
        obs, *_ = env.step(np.array([1, 0, 1, 0]))
    w = {}
    for key, params in (("none", {"use_ext_torque": False}), ("held", {}), ("half", {"disturbance_decay": 0.5})):
        ctl = MPCLongController(horizon=6, **params)
        ctl.reset(3, env.describe())
        ctl.act(obs.copy())
        w[key] = ctl.last_problem()["w"]
    held, half = w["held"] - w["none"], w["half"] - w["none"]
    assert np.max(np.abs(held)) > 1e-6  # the disturbance does act
    np.testing.assert_allclose(half, held * (0.5 ** np.arange(6))[:, None], rtol=1e-9, atol=1e-15)


def test_expm_small_matches_scipy():
    import scipy.linalg

    from exo_env.plant.period_model import expm_small

    rng = np.random.default_rng(5)
    for scale in (1e-3, 0.3, 4.0, 40.0):
        A = rng.normal(size=(6, 6)) * scale
        out = np.empty((6, 6))
        expm_small(A, out)
        np.testing.assert_allclose(out, scipy.linalg.expm(A), rtol=1e-10, atol=1e-12 * np.abs(out).max())
