"""Nonlinear MPC for MedSwing-v0 (baselines/med/nmpc.py): the RK4 prediction against an
independent integrator, the adjoint gradient against central differences, and the closed loops
of the thesis's §IV-C controller and the corrected ones."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate

from baselines.med import MED_CONTROLLERS
from baselines.med import nmpc_kernel as NK
from baselines.med.nmpc import Nmpc, NmpcProblem
from exo_env.med import cgb as K
from exo_env.med.env import MedSwingEnv
from exo_env.med.params import cgb_array, load_cgb

TOE_OFF = np.array([-0.1479, 0.3980, 1.1123, -1.0205])  # opensim_subject01 right toe-off
P_NOM = cgb_array(load_cgb("kreuk2021_table2"))
H = 0.01


def _state_after(t: float, u: float = 0.0) -> tuple[np.ndarray, bool]:
    """The plant's (env kernel's) state t s after toe-off under a constant torque, and whether
    θ1 + θ2 has been negative."""
    x = TOE_OFF.copy()
    A = K.new_inputs()
    A[K.A_COMMAND] = u
    K.advance(x, P_NOM, A, t, 1e-3, np.zeros(K.O_SIZE))
    return x, bool(A[K.A_SNEG] > 0.5)


def _predict(x0, u, mode, s_neg=False, h=H):
    X = np.empty((len(u) + 1, 4))
    J, z, k, tau = NK.cost_grad(x0, u, P_NOM, h, 0.7, 1e8, 1.0, mode, s_neg, X, np.empty(len(u)), False)
    return X, z, k, tau


def test_rk4_prediction_matches_an_independent_integrator():
    # 25 steps from toe-off: θ1 + θ2 stays ≥ 0 until step 20 and never crosses up again (no event)
    rng = np.random.default_rng(1)
    u = rng.uniform(0.0, 5.0, 25)
    X, _z, k, _tau = _predict(TOE_OFF, u, NK.MODE_SAMPLED)
    assert k == 25
    x, ref = TOE_OFF.copy(), [TOE_OFF.copy()]
    for uk in u:
        # the environment's vector field (exo_env.med.cgb.accel), not the NMPC kernel's own copy
        def f(_t, y, uk=uk):
            return [y[2], y[3], *K.accel(y[0], y[1], y[2], y[3], P_NOM, 0.0, -uk, 0.0)]

        x = scipy.integrate.solve_ivp(f, (0.0, H), x, method="DOP853", rtol=1e-12, atol=1e-12).y[:, -1]
        ref.append(x)
    err = np.abs(np.array(ref) - X).max(axis=0)
    assert err[:2].max() < 1e-6 and err[2:].max() < 5e-6, err
    # fourth order: the same inputs at half the step are ~16x closer
    X2, *_ = _predict(TOE_OFF, np.repeat(u, 2), NK.MODE_SAMPLED, h=H / 2)
    err2 = np.abs(np.array(ref) - X2[::2]).max()
    assert err2 < np.abs(np.array(ref) - X).max() / 10


def test_accel_jacobian_matches_central_differences():
    rng = np.random.default_rng(2)
    for _ in range(20):
        y = rng.uniform([-0.6, -0.6, -4, -4], [0.6, 0.6, 4, 4])
        u = rng.uniform(0, 5)
        j = np.array(NK.accel_jac(*y, P_NOM, u))
        assert j[:2] == pytest.approx(K.accel(*y, P_NOM, 0.0, -u, 0.0), rel=1e-12)
        for i in range(5):
            d = 1e-6
            yp, ym = np.append(y, u), np.append(y, u)
            yp[i] += d
            ym[i] -= d
            fd = (
                np.array(K.accel(*yp[:4], P_NOM, 0.0, -yp[4], 0.0))
                - np.array(K.accel(*ym[:4], P_NOM, 0.0, -ym[4], 0.0))
            ) / (2 * d)
            assert np.allclose([j[2 + i], j[7 + i]], fd, rtol=1e-6, atol=1e-7), (i, fd)


@pytest.mark.parametrize("mode", [NK.MODE_THESIS, NK.MODE_SAMPLED, NK.MODE_INTERPOLATED])
def test_adjoint_gradient_equals_central_differences(mode):
    rng = np.random.default_rng(10 + mode)
    checked = 0
    for trial in range(8):
        t0 = rng.uniform(0.0, 0.3) if mode != NK.MODE_THESIS else rng.uniform(0.22, 0.3)  # thesis: s < 0 at x0
        x0, s_neg = _state_after(t0, rng.uniform(0.0, 2.0))
        x0 = x0 + rng.normal(0.0, [0.005, 0.005, 0.05, 0.05])
        N = int(rng.integers(10, 57))
        prob = NmpcProblem(x0, P_NOM, H, N, rng.uniform(0.6, 0.8), mode, s_neg)
        u = rng.uniform(0.0, 5.0 * (trial % 3 + 1) / 3, N)
        J, g, _z, k, _tau = prob.evaluate(u)
        d = 1e-6
        for i in range(N):
            e = np.zeros(N)
            e[i] = d
            Jp, _, _, kp, _ = prob.evaluate(u + e, want_grad=False)
            Jm, _, _, km, _ = prob.evaluate(u - e, want_grad=False)
            if mode != NK.MODE_INTERPOLATED and not kp == km == k:
                continue  # a sampled landing jumps here: J1 is not differentiable at u
            fd = (Jp - Jm) / (2 * d)
            roundoff = 4.0 * np.finfo(float).eps * J / (2 * d)  # J1 ~ 1e7 when far off: cancellation
            assert fd == pytest.approx(g[i], rel=1e-6, abs=1e-6 * np.abs(g).max() + roundoff), (trial, i, k)
            checked += 1
        # inputs after the frozen sample only cost Q_u u²
        assert np.allclose(g[k:], 2.0 * u[k:])
    assert checked >= 200


def test_region_row_gradient_equals_central_differences():
    x0, _ = _state_after(0.1, 1.0)
    rng = np.random.default_rng(3)
    u = rng.uniform(0, 5, 30)
    c = np.array([1.0, 1.0, 0.0, 0.0])
    X, g = np.empty((31, 4)), np.empty(30)
    NK.sample_grad(x0, u, P_NOM, H, 20, c, X, g)
    fd = np.empty(30)
    for i in range(30):
        e = np.zeros(30)
        e[i] = 1e-6
        fd[i] = (
            NK.sample_grad(x0, u + e, P_NOM, H, 20, c, X, np.empty(30))
            - NK.sample_grad(x0, u - e, P_NOM, H, 20, c, X, np.empty(30))
        ) / 2e-6
    assert np.allclose(g, fd, rtol=1e-6, atol=1e-9) and np.all(g[20:] == 0.0)


def test_interpolated_landing_is_continuous_and_sampled_jumps():
    # the same inputs scaled: the sampled ẑ jumps by ~ż dt when the frozen sample changes, the
    # interpolated ẑ does not
    x0, _ = TOE_OFF, False
    alphas = np.linspace(0.0, 2.0, 401)
    zs = np.array([_predict(x0, a * np.ones(56), NK.MODE_SAMPLED)[1] for a in alphas])
    zi = np.array([_predict(x0, a * np.ones(56), NK.MODE_INTERPOLATED)[1] for a in alphas])
    # second differences: ~0 on a smooth curve, the size of a jump on the sampled one
    assert np.abs(np.diff(zs, 2)).max() > 5e-3
    assert np.abs(np.diff(zi, 2)).max() < 1e-4
    # interpolated ẑ lies within one step behind the sampled one
    assert np.all(zi <= zs + 1e-12) and np.all(zs - zi < 0.03)


def test_interpolated_landing_agrees_with_the_plant_event():
    # the model's event-located landing at 10 ms steps equals the plant's at 1 ms (constant u)
    for u in (0.0, 0.7, 1.5, 3.0):
        _X, z, k, _tau = _predict(TOE_OFF, u * np.ones(56), NK.MODE_INTERPOLATED)
        status, xe, _t = K.swing(TOE_OFF, P_NOM, u, t_max=1.0, h=1e-3)
        assert status == K.HEEL_STRIKE and k < 56
        assert z == pytest.approx(P_NOM[4] * (np.sin(xe[0]) - np.sin(xe[1])), abs=2e-5)


def test_solution_is_a_kkt_point_of_j1():
    # the lifted SLSQP form must return a minimiser of J1 itself: projected gradient ~ 0
    x0, s_neg = _state_after(0.05, 1.0)
    prob = NmpcProblem(x0, P_NOM, H, 50, 0.72, NK.MODE_INTERPOLATED, s_neg)
    sol = prob.solve(np.zeros(50))
    assert sol.status == 0 and abs(sol.z_pred - 0.72) < 1e-4
    _J, g, *_ = prob.evaluate(sol.u)
    free = (sol.u > 1e-6) & (sol.u < 5 - 1e-6)
    scale = np.abs(g).max() + 2.0 * np.abs(sol.u).max()
    assert np.abs(g[free]).max() < 1e-3 * scale
    assert np.all(g[sol.u <= 1e-6] >= -1e-3 * scale) and np.all(g[sol.u >= 5 - 1e-6] <= 1e-3 * scale)
    # and no random perturbation within the bounds does better
    rng = np.random.default_rng(4)
    for _ in range(50):
        v = np.clip(sol.u + rng.normal(0, 0.05, 50), 0, 5)
        assert prob.evaluate(v, want_grad=False)[0] >= sol.cost * (1 - 1e-9)


def _closed_loop(controller, env=None, options=None):
    env = env or MedSwingEnv()
    obs, info = env.reset(seed=0, options=options)
    controller.reset(0, env.describe())
    torques = []
    while True:
        obs, _r, term, trunc, info = env.step(controller.act(obs))
        torques.append(info["torque"])
        if term or trunc:
            return info, np.array(torques)


def test_nmpc_thesis_returns_zero_at_toe_off_C5():
    env = MedSwingEnv()
    obs, _ = env.reset(seed=0)
    c = MED_CONTROLLERS["nmpc-thesis"]()
    c.reset(0, env.describe())
    assert c.act(obs)[0] == 0.0
    assert c.solutions[0].frozen_at == 0 and np.all(c.solutions[0].u == 0.0)
    # closed loop: zero torque until θ1 + θ2 < 0, then too late (thesis's failure mode)
    info, torques = _closed_loop(MED_CONTROLLERS["nmpc-thesis"]())
    assert info["terminated_by"] == "heel_strike" and info["z_hs"] < 0.55
    assert torques[:10].max() == 0.0


def test_nmpc_lands_at_the_target_C3():
    info, torques = _closed_loop(MED_CONTROLLERS["nmpc"]())
    assert info["terminated_by"] == "heel_strike"
    assert abs(info["z_hs"] - 0.7) <= 0.01
    assert np.all((torques >= 0) & (torques <= 5))


def test_event_located_nmpc_lands_within_a_millimetre_C3():
    info, torques = _closed_loop(MED_CONTROLLERS["nmpc-event"]())
    assert info["terminated_by"] == "heel_strike"
    assert abs(info["z_hs"] - 0.7) <= 1e-3
    assert np.all((torques >= 0) & (torques <= 5))


def test_landing_aware_nmpc_lands_where_the_thesis_horizon_waits():
    """From a test walker's toe-off the Table II walker falls without torque and the 0.56 s
    horizon holds no landing from u = 0: nmpc-event outputs u = 0 and loses the walker, the
    landing-aware form starts from a constant torque that lands and lands at the target (u ≡ 5
    N·m lands at 1.21 m from here, so 0.7 m is reachable)."""
    env = lambda: MedSwingEnv(gait="sm2019_2014004_c4", z_ref=0.7)  # noqa: E731
    waits, torques = _closed_loop(MED_CONTROLLERS["nmpc-event"](), env())
    assert waits["terminated_by"] != "heel_strike" and np.all(torques == 0.0)
    info, torques = _closed_loop(MED_CONTROLLERS["nmpc-event-landing"](), env())
    assert info["terminated_by"] == "heel_strike" and abs(info["z_hs"] - 0.7) <= 1e-3
    assert np.all((torques >= 0) & (torques <= 5)) and torques[0] > 0.0


def test_landing_aware_nmpc_changes_nothing_where_the_landing_is_inside_the_horizon():
    # the shipped toe-off: the warm start lands inside the thesis's horizon already
    a, ta = _closed_loop(MED_CONTROLLERS["nmpc-event"]())
    b, tb = _closed_loop(MED_CONTROLLERS["nmpc-event-landing"]())
    assert b["terminated_by"] == "heel_strike" and abs(b["z_hs"] - a["z_hs"]) <= 1e-4


def test_landing_start_is_a_constant_that_lands_when_zero_falls():
    from baselines.med.nmpc import landing_start, predicts_landing

    obs, _ = MedSwingEnv(gait="sm2019_2014004_c4").reset(seed=0)
    x = np.asarray(obs[:4], dtype=np.float64)  # θ1, θ2, θ̇1, θ̇2 (noise "none"), as a controller reads them
    problem = NmpcProblem(x, P_NOM, H, 100, 0.7, NK.MODE_INTERPOLATED, False)
    assert not predicts_landing(problem, np.zeros(100))  # u = 0: no heel strike within 1 s
    u0, lands = landing_start(problem, np.zeros(100), (0.0, 5.0))
    assert lands and predicts_landing(problem, u0) and np.ptp(u0) == 0.0 and u0[0] > 0.0
    # the cheapest landing constant of the scan
    costs = {
        c: problem.evaluate(np.full(100, c), want_grad=False)[0]
        for c in np.linspace(0.0, 5.0, 6)
        if predicts_landing(problem, np.full(100, c))
    }
    assert u0[0] == min(costs, key=costs.get)


def test_nmpc_rejects_bad_options():
    with pytest.raises(ValueError, match="logic"):
        Nmpc(logic="sampled")
    with pytest.raises(ValueError, match="landing"):
        Nmpc(landing="exact")
    with pytest.raises(ValueError, match="interpolated"):
        Nmpc(logic="thesis", landing="interpolated")
    with pytest.raises(ValueError, match="landing_aware"):
        Nmpc(logic="thesis", landing_aware=True)
    with pytest.raises(ValueError, match="horizon"):
        NmpcProblem(TOE_OFF, P_NOM, H, 0, 0.7, NK.MODE_SAMPLED, False)
    with pytest.raises(ValueError, match="u0"):
        NmpcProblem(TOE_OFF, P_NOM, H, 5, 0.7, NK.MODE_SAMPLED, False).solve(np.zeros(4))
