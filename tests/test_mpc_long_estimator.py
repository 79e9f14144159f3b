"""The augmented filter of ``mpc-long`` (``estimator="kalman-d"``): the compiled Kalman steps against
the textbook filter and the steady-state Riccati solution, the disturbance estimate on a linear
plant with and without the torque sensor, the ground-anchor model against the simulator's
contact, and that the filter reads only the description and the observations."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from baselines.mpc_long import MPCLongController
from exo_env.env import KneeExoEnv
from exo_env.plant import kernel as K
from exo_env.plant import nominal_estimator as M
from exo_env.plant.leg import friction_torque
from exo_env.plant.period_model import (
    P_C_A,
    P_C_T,
    P_D,
    P_IN_A,
    P_IN_T,
    P_J,
    P_K,
    P_MEXT,
    P_R,
    P_S_A,
    P_S_T,
    P_SIZE,
    T_A,
    T_B,
    T_C,
    T_G,
    T_PHI,
    build_preview_tables,
)
from exo_env.plant.tracking_filters import innovation, kalman_predict, kalman_update
from exo_env.plant.trajectory import build_gait_table
from exo_harness.knee_exo import SCENARIOS


# ---------------------------------------------------------------------------------------------
# the compiled steps against the textbook filter
# ---------------------------------------------------------------------------------------------
def _random_system(rng: np.random.Generator, n: int, m: int):
    A = np.eye(n) + 0.1 * rng.normal(size=(n, n))
    G = rng.normal(size=(n, n)) * 0.05
    Qn = G @ G.T + 1e-6 * np.eye(n)
    H = rng.normal(size=(m, n))
    R = rng.uniform(0.01, 1.0, size=m)
    return A, Qn, H, R


def test_predict_and_sequential_updates_equal_the_textbook_filter():
    """x⁻ = A x + u, P⁻ = A P Aᵀ + Q; K = P⁻Hᵀ(HP⁻Hᵀ + R)⁻¹, x = x⁻ + K(y - Hx⁻ - c), P = (I - KH)P⁻
    (numpy, the joint update with the matrix inverse) against the compiled prediction and the
    scalar updates in sequence, over 60 steps of a random 6-state system with 3 measurements,
    one of them nearly exact (as the torque sensor)."""
    rng = np.random.default_rng(11)
    n, m = 6, 3
    A, Qn, H, R = _random_system(rng, n, m)
    R[2] = 1e-8
    x_ref, P_ref = np.zeros(n), np.eye(n)
    x, P = x_ref.copy(), P_ref.copy()
    T = np.empty((n + 1, n))
    ph = np.empty(n)
    for _ in range(60):
        u, y, c = rng.normal(size=n) * 0.1, rng.normal(size=m), rng.normal(size=m) * 0.1
        xm, Pm = A @ x_ref + u, A @ P_ref @ A.T + Qn
        S = H @ Pm @ H.T + np.diag(R)
        gain = Pm @ H.T @ np.linalg.inv(S)
        x_ref = xm + gain @ (y - H @ xm - c)
        P_ref = (np.eye(n) - gain @ H) @ Pm
        kalman_predict(x, P, A, u, Qn, T)
        for i in range(m):
            kalman_update(x, P, H[i].copy(), c[i], y[i], R[i], ph)
        np.testing.assert_allclose(x, x_ref, rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(P, P_ref, rtol=1e-6, atol=1e-10)
        assert np.all(np.linalg.eigvalsh(P) > -1e-12)


def test_innovation_is_the_residual_and_its_variance():
    rng = np.random.default_rng(2)
    n = 5
    G = rng.normal(size=(n, n))
    P = G @ G.T
    x, h = rng.normal(size=n), rng.normal(size=n)
    nu, s = innovation(x, P, h, 0.3, 1.7, 0.25)
    assert nu == pytest.approx(1.7 - 0.3 - h @ x, rel=1e-12)
    assert s == pytest.approx(h @ P @ h + 0.25, rel=1e-12)


def test_constant_model_converges_to_the_riccati_solution():
    """For a constant model the prior covariance of the compiled filter converges to the
    stabilising solution of the discrete algebraic Riccati equation (scipy)."""
    ts = 0.01
    A = np.array([[1.0, ts, 0.0], [-0.3, 0.98, 0.02], [0.0, 0.0, 1.0]])  # (e, ė, d), d a random walk
    Qn = np.diag([1e-6, 2.5e-3, 0.01])
    H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-2000.0, -5.0, 1.0]])
    R = np.array([1e-3, 0.1, 0.01])
    P_dare = scipy.linalg.solve_discrete_are(A.T, H.T, Qn, np.diag(R))  # the prior's steady state
    x, P = np.zeros(3), np.eye(3)
    T, ph = np.empty((4, 3)), np.empty(3)
    for _ in range(3000):
        kalman_predict(x, P, A, np.zeros(3), Qn, T)
        prior = P.copy()
        for i in range(3):
            kalman_update(x, P, H[i].copy(), 0.0, 0.0, R[i], ph)
    np.testing.assert_allclose(prior, P_dare, rtol=1e-6, atol=1e-14)


# ---------------------------------------------------------------------------------------------
# the disturbance on a linear plant
# ---------------------------------------------------------------------------------------------
J_KGM2, K_NM_RAD, D_NMS_RAD, R_M_RAD = 0.45, 1500.0, 3.0, 0.06  # a shank in stance, no contact anchors
TS = 0.01
GRID = 10  # grid points per period


def _linear_plant():
    """(Φ, Γ_F, Γ_d) of J ë + D ė + K e = r F + d over one period (scipy's matrix exponential)."""
    Ac = np.array([[0.0, 1.0], [-K_NM_RAD / J_KGM2, -D_NMS_RAD / J_KGM2]])
    Bc = np.array([[0.0, 0.0], [R_M_RAD / J_KGM2, 1.0 / J_KGM2]])
    E = scipy.linalg.expm(np.block([[Ac, Bc], [np.zeros((2, 4))]]) * TS)
    return E[:2, :2], E[:2, 2], E[:2, 3]


def _filter_arrays(sensor: bool, angle_std: float, rate_std: float, angle_process_std: float):
    """The controller's parameter and state arrays for the linear plant above: Q at the
    controller's defaults for the given noise, a points table of constant coefficients and no
    contact, the period model in the state array."""
    ctl = MPCLongController(estimator="kalman-d")
    Q = np.zeros(M.Q_ESTIMATOR_SIZE)
    Q[M.Q_TS], Q[M.Q_M], Q[M.Q_H] = TS, GRID, TS / GRID
    Q[M.Q_QACC], Q[M.Q_QRATE] = angle_process_std**2, M.RATE_PROCESS_STD_KALMAN_D**2
    Q[M.Q_RANG], Q[M.Q_RRATE] = angle_std**2, rate_std**2
    Q[M.Q_QDS], Q[M.Q_QDA] = ctl.disturbance_process_std_nm**2, ctl.actuator_disturbance_std_nm**2
    Q[M.Q_RTORQUE] = ctl.torque_noise_floor_nm**2
    Q[M.Q_PDS0], Q[M.Q_PDA0] = M.PRIOR_DS_STD_NM**2, M.PRIOR_DA_STD_NM**2
    Q[M.Q_KD_GATE] = ctl.disturbance_jump_gate
    Q[M.Q_USE_D] = 1.0 if sensor else 0.0
    points = np.zeros((3 * GRID, P_SIZE))
    points[:, P_K], points[:, P_D], points[:, P_J], points[:, P_R] = K_NM_RAD, D_NMS_RAD, J_KGM2, R_M_RAD
    X = np.zeros(M.X_ESTIMATOR_SIZE)
    phi, gam_f, gam_d = _linear_plant()
    row = X[M.X_MODEL : M.X_MODEL + M.T_SIZE]
    row[T_PHI : T_PHI + 4] = phi.ravel()
    row[T_B : T_B + 2] = gam_f  # the new level's force over the whole period
    row[T_A : T_A + 2] = 0.0
    row[T_C : T_C + 2] = 0.0
    row[T_G : T_G + 2] = gam_d
    return Q, X, points


@pytest.mark.parametrize(
    "sensor, angle_std, rate_std, angle_process_std",
    [(True, math.sqrt(1e-3), math.sqrt(0.1), 1e-3), (False, 0.01, 0.01, 3e-4)],  # large-noise, no-torque-sensor
)
def test_disturbance_converges_to_a_constant_torque(sensor, angle_std, rate_std, angle_process_std):
    """A constant torque d = 6 N·m on a linear plant, a force switching between two levels,
    measured with a scenario's angle and rate noise (and, with the sensor, the external torque
    -K e - D ė + d): the filter's d = d_r + d_a converges to it, also without the sensor
    (observable through the dynamics: integral action); its variance shrinks far below its prior,
    and its angle beats the raw measurement."""
    rng = np.random.default_rng(4 if sensor else 5)
    Q, X, points = _filter_arrays(sensor, angle_std, rate_std, angle_process_std)
    phi, gam_f, gam_d = _linear_plant()
    d_true = 6.0
    x = np.zeros(2)
    est = []
    for k in range(400):
        force = 150.0 if (k // 25) % 2 else -150.0  # the applied level's force [N]
        y_m = -K_NM_RAD * x[0] - D_NMS_RAD * x[1] + d_true
        e_hat, _ = M._kalman_d(
            X,
            Q,
            sensor,
            x[0] + angle_std * rng.normal(),
            x[1] + rate_std * rng.normal(),
            y_m,
            points,
            0,
            0.0,
            force,
            force,
        )
        X[M.X_STARTED] = 1.0
        est.append((X[M.X_KF + M.KF_DR] + X[M.X_KF + M.KF_DA], e_hat - x[0]))
        x = phi @ x + gam_f * force + gam_d * d_true
    est = np.array(est)
    d_hat = est[200:, 0]
    # within 10 %: the filter's angle is the trapezoidal integral of its rate, not the plant's exact
    # discretisation (at ω_n Ts ≈ 0.6 the two differ, and the steady d takes up the difference)
    assert abs(np.mean(d_hat) - d_true) < 0.1 * d_true
    assert np.std(d_hat) < 1.0
    P = X[M.X_KF + M.KF_N : M.X_KF + M.KF_N + M.KF_N * M.KF_N].reshape(M.KF_N, M.KF_N)
    i = M.KF_DR if sensor else M.KF_DA
    assert P[i, i] < 0.1 * (M.PRIOR_DS_STD_NM if sensor else M.PRIOR_DA_STD_NM) ** 2
    if not sensor:  # d_r has no measurement to tell it from d_a: it stays at 0
        assert X[M.X_KF + M.KF_DR] == 0.0
    assert np.sqrt(np.mean(est[200:, 1] ** 2)) < 0.4 * angle_std


# ---------------------------------------------------------------------------------------------
# the ground anchors
# ---------------------------------------------------------------------------------------------
def test_anchor_model_predicts_the_contact_of_a_shifted_shank():
    """The simulator's contact along the reference shifted by ε = 0.3° in φ2 through a whole
    cycle (touch-down included, so the anchors are set where the shifted foot lands): its external
    torque differs from the reference's by -K ε + (s_T c_T + s_A c_A) ε of the tables (the
    anchors' share), not by -K ε alone."""
    env = KneeExoEnv()
    env.reset(seed=0)
    d = env.describe()
    tb = build_preview_tables(d, 1)
    gt = build_gait_table(d.gait, d.leg)
    G, period, belt = gt.table, gt.period_s, gt.belt_speed_m_s
    L, C = d.leg.to_array(), d.contact.to_array()
    eps = math.radians(0.3)
    S = np.zeros(K.state_size(d.n_rails))
    row = np.empty(G.shape[1])
    S[K.S_MEM : K.S_MEM + 4] = math.nan
    for k in range(2001):  # the cycle before, shifted: the anchors of a foot already down
        t = -period + period * k / 2000
        K.gait_sample(G, t, period, row)
        S[K.S_T], S[K.S_PHI2], S[K.S_DPHI2] = t, row[K.G_PHI2] + eps, row[K.G_DPHI2]
        K.external_moments(S, row, belt, L, C, K.GRF_MODEL, True)
    actual, model, stiffness_only = [], [], []
    for i in range(int(period / tb.grid_s)):
        t = i * tb.grid_s
        K.gait_sample(G, t, period, row)
        S[K.S_T], S[K.S_PHI2], S[K.S_DPHI2] = t, row[K.G_PHI2] + eps, row[K.G_DPHI2]
        _, m_passive, m_grf, *_ = K.external_moments(S, row, belt, L, C, K.GRF_MODEL, True)
        p = tb.points[i]
        if p[P_K] * eps < 5.0:  # stance only (K ε >= 5 N·m)
            continue
        actual.append(friction_torque(row[K.G_DPHI2], row[K.G_DPHI3], L) + m_grf + m_passive - p[P_MEXT])
        stiffness_only.append(-p[P_K] * eps)
        model.append(stiffness_only[-1] + (p[P_S_T] * p[P_C_T] + p[P_S_A] * p[P_C_A]) * eps)
    actual, model, stiffness_only = map(np.array, (actual, model, stiffness_only))
    assert len(actual) > 200  # a stance's worth of grid points (1 ms apart)
    err_model = np.abs(actual - model)
    assert np.median(err_model) < 0.03 * np.median(np.abs(stiffness_only))
    # the anchors explain most of what the stiffness alone misses (73 % with the shipped gait's
    # roll-over model, whose toe has no horizontal spring; the rest sits at the touch-downs)
    assert np.sqrt(np.mean(err_model**2)) < 0.3 * np.sqrt(np.mean((actual - stiffness_only) ** 2))


def test_anchor_columns_are_set_in_contact_only():
    env = KneeExoEnv()
    env.reset(seed=0)
    d = env.describe()
    p = build_preview_tables(d, 1).points
    springs = {P_S_T: d.contact.toe_stiffness_x_n_m, P_S_A: d.contact.ankle_stiffness_x_n_m}
    assert max(springs.values()) > 0.0  # at least one anchored horizontal spring to check
    for inside, s, c in ((P_IN_T, P_S_T, P_C_T), (P_IN_A, P_S_A, P_C_A)):
        on = p[:, inside] > 0.5
        assert 0.1 < on.mean() < 0.9  # each point is down for part of the cycle
        assert np.all(p[~on, s] == 0.0) and np.all(p[~on, c] == 0.0)
        if springs[s] > 0.0:  # the anchor acts through the point's horizontal spring
            assert np.all(np.abs(p[on, s]) > 0.0)
        else:  # a point without one: its anchor moves no torque
            assert np.all(p[:, s] == 0.0)
        # one anchor gain per contact (the anchor is set once per touch-down)
        starts = np.flatnonzero(np.diff(on.astype(int)) == 1) + 1
        for a in starts:
            b = a + np.argmax(~on[a:]) if not on[a:].all() else len(on)
            assert np.ptp(p[a:b, c]) == 0.0


# ---------------------------------------------------------------------------------------------
# what the filter reads
# ---------------------------------------------------------------------------------------------
def test_filter_reads_the_description_and_the_observations_only():
    """Two controllers reset with the descriptions of a nominal and of a perturbed plant (masses,
    friction, contact, hydraulics off by up to twice the mismatch scenario's spreads: the
    description stays nominal), fed the same
    observations, estimate and predict exactly alike; the perturbed plant's own observations
    then lead elsewhere (the filter does see its measurements)."""
    scen = SCENARIOS["model-mismatch"]
    spreads = {k: min(2.0 * v, 0.9) for k, v in scen.env_kwargs()["randomize"].items()}
    env_nom = KneeExoEnv(noise="large")
    env_mis = KneeExoEnv(noise="large", randomize=spreads)
    obs_nom, _ = env_nom.reset(seed=7)
    obs_mis, _ = env_mis.reset(seed=7)
    a = MPCLongController(estimator="kalman-d")
    b = MPCLongController(estimator="kalman-d")
    c = MPCLongController(estimator="kalman-d")
    a.reset(7, env_nom.describe())
    b.reset(7, env_mis.describe())
    c.reset(7, env_mis.describe())
    diverged = False
    for _ in range(40):
        act_a = a.act(obs_nom.copy())
        act_b = b.act(obs_nom.copy())
        act_c = c.act(obs_mis.copy())
        np.testing.assert_array_equal(act_a, act_b)
        np.testing.assert_array_equal(a.last_estimate, b.last_estimate)
        np.testing.assert_array_equal(a.predicted_trajectory(), b.predicted_trajectory())
        assert a.last_disturbance_nm == b.last_disturbance_nm
        diverged |= not np.array_equal(a.last_estimate, c.last_estimate)
        obs_nom, *_ = env_nom.step(act_a)
        obs_mis, *_ = env_mis.step(act_c)
    assert diverged


def test_auto_chooses_the_augmented_filter_where_it_was_measured_better():
    """``auto``: the rate filter and the sensor's disturbance under small noise with the torque
    sensor (unchanged), the augmented filter under large rate noise and without the sensor."""
    for scenario, expected, sensor_used in (
        ("nominal", "rate", True),
        ("model-mismatch", "rate", True),
        ("large-noise", "kalman-d", True),
        ("no-torque-sensor", "kalman-d", True),  # the sensor is used where there is one
    ):
        env = KneeExoEnv(**SCENARIOS[scenario].env_kwargs())
        env.reset(seed=0)
        ctl = MPCLongController()
        ctl.reset(0, env.describe())
        assert ctl.active_estimator == expected, scenario
        assert ctl.active_use_ext_torque == sensor_used, scenario
    env = KneeExoEnv(noise="large")
    env.reset(seed=0)
    ctl = MPCLongController(estimator="kalman", use_ext_torque="auto")
    ctl.reset(0, env.describe())
    assert (ctl.active_estimator, ctl.active_use_ext_torque) == ("kalman", False)  # as before


def test_large_noise_episode_tracks_better_than_the_measurement():
    env = KneeExoEnv(**SCENARIOS["large-noise"].env_kwargs())
    obs, info = env.reset(seed=3)
    ctl = MPCLongController()
    ctl.reset(3, env.describe())
    err, est_err = [], []
    for _ in range(124):
        e_true = info["shank_angle"] - info["shank_angle_ref"]
        act = ctl.act(obs)
        est_err.append(ctl.last_estimate[0] - e_true)
        obs, _, term, trunc, info = env.step(act)
        err.append(info["shank_angle"] - info["shank_angle_ref"])
        assert not term
        if trunc:
            break
    assert math.degrees(np.sqrt(np.mean(np.square(est_err)))) < 0.6 * math.degrees(math.sqrt(1e-3))
    assert math.degrees(np.sqrt(np.mean(np.square(err)))) < 1.2


def test_without_the_sensor_the_touch_down_anchors_the_disturbance():
    """No torque sensor, small noise: through stance the filter's disturbance (its anchors' share
    s δ and d_a) follows the true model error of the external torque, M_ext - (M_ext* - K e - D ė)
    from the simulator, which the anchored contact makes ≈ K e_touch-down: the anchors are set by
    the estimated shank error at touch-down (a filter that left them at 0 would see the error
    only later, through d_a)."""
    env = KneeExoEnv(**SCENARIOS["no-torque-sensor"].env_kwargs())
    obs, info = env.reset(seed=2)
    ctl = MPCLongController()
    ctl.reset(2, env.describe())
    assert ctl.active_estimator == "kalman-d"
    pts, h, period = ctl.tables.points, ctl.tables.grid_s, ctl.tables.period_s
    d_true, d_hat = [], []
    for _ in range(124):
        act = ctl.act(obs)
        t = info["t"] % period
        j = int(t / h)
        fr = t / h - j
        p = (1.0 - fr) * pts[j] + fr * pts[j + 1]
        e, de = info["shank_angle"] - info["shank_angle_ref"], info["shank_rate"] - info["shank_rate_ref"]
        if p[P_S_A] != 0.0:  # the heel down in the reference
            d_true.append(info["ext_torque"] - p[P_MEXT] + p[P_K] * e + p[P_D] * de)
            d_hat.append(ctl.last_disturbance_nm)
        obs, _, term, trunc, info = env.step(act)
        assert not term
        if trunc:
            break
    d_true, d_hat = np.array(d_true[3:]), np.array(d_hat[3:])  # from three periods after touch-down
    assert np.sqrt(np.mean(d_true**2)) > 2.0  # there is a disturbance to follow
    assert np.sqrt(np.mean((d_hat - d_true) ** 2)) < 0.25 * np.sqrt(np.mean(d_true**2))
