"""MedSwing-v0 controllers (baselines/med): closed loops against the environment directly."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baselines.med import MED_CONTROLLERS
from baselines.med.parabolic import landing_distance, parabolic_search
from exo_env.med.env import MedSwingEnv
from exo_env.med.params import cgb_array, load_cgb

TOE_OFF = np.array([-0.1479, 0.3980, 1.1123, -1.0205])  # opensim_subject01 right toe-off (docs/MODEL-MED.md §4)


def closed_loop(controller, env=None, seed=0, options=None):
    env = env or MedSwingEnv()
    obs, info = env.reset(seed=seed, options=options)
    controller.reset(seed, env.describe())
    torques = []
    while True:
        action = controller.act(obs)
        assert action.shape == (1,) and np.all(np.isfinite(action))
        obs, _, term, trunc, info = env.step(action)
        torques.append(info["torque"])
        if term or trunc:
            return info, np.array(torques)


def test_registry_names():
    assert {"zero", "max", "pd-swing", "parabolic"} <= set(MED_CONTROLLERS)
    for name, factory in MED_CONTROLLERS.items():
        assert factory().name == name


@pytest.mark.parametrize(("name", "z_hs"), [("zero", 0.4535), ("max", 1.3695)])
def test_constant_torque_baselines_C2(name, z_hs):
    info, torques = closed_loop(MED_CONTROLLERS[name]())
    assert info["terminated_by"] == "heel_strike"
    assert abs(info["z_hs"] - z_hs) <= 2e-3
    assert np.all(torques == (0.0 if name == "zero" else 5.0))


def test_parabolic_search_affine_landing_needs_four_evaluations():
    # z affine in u makes J2 an exact parabola: three evaluations, then the vertex is the root
    calls = []

    def j2(u):
        calls.append(u)
        return (0.45 + 0.18 * u - 0.7) ** 2

    u, j, n = parabolic_search(j2, 0.0, 5.0)
    assert n == 4 == len(calls)
    assert u == pytest.approx(0.25 / 0.18, abs=1e-9) and j < 1e-16


def test_parabolic_search_unreachable_target_stops_at_the_bound():
    u, j, n = parabolic_search(lambda u: (0.45 + 0.18 * u - 2.0) ** 2, 0.0, 5.0)
    assert u == 5.0 and n <= 15 and j == pytest.approx((0.45 + 0.9 - 2.0) ** 2)


def test_parabolic_evaluations_B5():
    P = cgb_array(load_cgb("kreuk2021_table2"))
    z0, z5 = landing_distance(TOE_OFF, P, 0.0, False), landing_distance(TOE_OFF, P, 5.0, False)
    assert 0.44 < z0 < 0.47 and 1.35 < z5 < 1.39
    counts = []
    for z_ref in np.linspace(z0 + 0.02, z5 - 0.02, 20):
        _u, j, n = parabolic_search(lambda u, zr=z_ref: (landing_distance(TOE_OFF, P, u, False) - zr) ** 2, 0.0, 5.0)
        assert j < 1e-8 and n <= 10, (z_ref, n)
        counts.append(n)
    assert max(counts) <= 10


@pytest.mark.parametrize("z_ref", [0.5, 0.6, 0.7, 0.9, 1.1, 1.3])
def test_parabolic_lands_on_every_reachable_target_C6(z_ref):
    info, torques = closed_loop(MED_CONTROLLERS["parabolic"](), options={"z_ref": z_ref})
    assert info["terminated_by"] == "heel_strike"
    assert abs(info["z_hs"] - z_ref) <= 1e-4
    assert np.all((torques >= 0.0) & (torques <= 5.0))


def test_pd_swing_pushes_the_step_longer_than_zero_torque():
    z_zero = closed_loop(MED_CONTROLLERS["zero"]())[0]["z_hs"]
    info, torques = closed_loop(MED_CONTROLLERS["pd-swing"]())
    assert info["terminated_by"] == "heel_strike"
    assert z_zero + 0.1 < info["z_hs"] < 0.7 + 0.05
    assert torques.max() <= 5.0 and torques[:5].max() == 0.0  # late push: the leg leads its reference early


def test_pd_swing_rejects_bad_gains():
    with pytest.raises(ValueError, match="omega_rad_s"):
        MED_CONTROLLERS["pd-swing"](omega_rad_s=-1.0)


def test_controllers_run_on_the_cmg_actuator():
    env = MedSwingEnv(actuator="cmg")
    info, _torques = closed_loop(MED_CONTROLLERS["parabolic"](), env=env)
    assert info["terminated_by"] == "heel_strike"
    assert info["z_hs"] > closed_loop(MED_CONTROLLERS["zero"](), env=env)[0]["z_hs"] + 0.05
    assert math.isfinite(info["z_hs"])


# ------------------------------------------------------------------------------ hybrid MPC

P_NOM = cgb_array(load_cgb("kreuk2021_table2"))


def _mld(x, N, logic, lam=0.0, z_ref=0.7, s_negative=False):
    from baselines.med.mld_mpc import build_problem

    return build_problem(np.asarray(x, float), P_NOM, 0.01, N, z_ref, lam, logic, s_negative)


def _state_after(t, u=0.0):
    from exo_env.med import cgb as K

    x = TOE_OFF.copy()
    A = K.new_inputs()
    A[K.A_COMMAND] = u
    K.advance(x, P_NOM, A, t, 1e-3, np.zeros(K.O_SIZE))
    return x, bool(A[K.A_SNEG] > 0.5)


def test_mld_thesis_logic_switches_at_the_first_late_swing_step_C5():
    from baselines.med.mld_enum import solve_enumeration

    for lam in (0.0, 0.5):
        prob, _ = _mld(TOE_OFF, 56, "thesis", lam)
        sol = solve_enumeration(prob)
        assert sol.switch == 15, lam
        theta1 = prob.F[:, 0] + prob.G[:, 0] @ sol.u
        s = theta1 + prob.F[:, 1] + prob.G[:, 1] @ sol.u
        # the false heel strike: step 15 is the first with θ1 ≥ c while θ1 + θ2 is still ≥ 0
        assert np.argmax(theta1 >= prob.c) == 15 and s[15] > 0.05
        assert sol.u[0] == pytest.approx(5.0)


@pytest.mark.parametrize("N", [1, 3, 10, 20, 50])
def test_mld_optimum_equals_its_simulated_cost_and_beats_random_inputs_A5(N):
    from baselines.med.mld_enum import solve_enumeration
    from baselines.med.mld_model import simulate_mld

    rng = np.random.default_rng(N)
    for logic, x, s_neg in (
        ("thesis", TOE_OFF, False),
        ("crossing", *_state_after(0.2)),
        ("crossing", *_state_after(0.28, 1.0)),
    ):
        for lam in (0.0, 0.5):
            prob, _ = _mld(x, N, logic, lam, s_negative=s_neg)
            sol = solve_enumeration(prob)
            cost, switch = simulate_mld(prob, sol.u)
            assert cost == pytest.approx(sol.cost, rel=1e-6) and switch == sol.switch
            # no sampled input sequence (box corners, uniform, constant) beats the optimum
            trials = np.concatenate(
                (
                    rng.uniform(0, 5, (150, N)),
                    5.0 * rng.integers(0, 2, (50, N)),
                    np.linspace(0, 5, 26)[:, None] * np.ones(N),
                )
            )
            best = min(simulate_mld(prob, u)[0] for u in trials)
            assert sol.cost <= best * (1 + 1e-9)


def test_mld_enumeration_matches_scip_C1():
    pytest.importorskip("pyscipopt")
    from baselines.med.mld_enum import solve_enumeration
    from baselines.med.mld_scip import solve_scip

    cases = [
        (TOE_OFF, False, 20, "thesis", 0.0),
        (TOE_OFF, False, 18, "thesis", 0.5),
        (*_state_after(0.18), 12, "crossing", 0.0),
        (*_state_after(0.25, 0.5), 10, "crossing", 0.5),
        (*_state_after(0.3), 8, "crossing", 0.0),
        (*_state_after(0.12, 2.0), 10, "thesis", 0.0),
    ]
    for x, s_neg, N, logic, lam in cases:
        prob, model = _mld(x, N, logic, lam, s_negative=s_neg)
        e, s = solve_enumeration(prob), solve_scip(prob, *model, time_limit_s=30.0)
        assert e.cost == pytest.approx(s.cost, rel=1e-6), (N, logic, lam)
        assert abs(e.u[0] - s.u[0]) <= 1e-4 and e.switch == s.switch


def test_mld_enumeration_matches_highs_C1():
    """The second MIQP solver (outer approximation with HiGHS, its own MLD formulation) agrees
    with the enumeration, thesis and crossing logic, up to a crossing-logic horizon of 20."""
    pytest.importorskip("highspy", reason="needs the 'highs' extra (pip install .[highs])")
    from baselines.med.mld_enum import solve_enumeration
    from baselines.med.mld_highs import solve_highs

    cases = [
        (TOE_OFF, False, 20, "thesis", 0.0),
        (TOE_OFF, False, 30, "thesis", 0.5),
        (*_state_after(0.18), 20, "crossing", 0.0),
        (*_state_after(0.25, 0.5), 12, "crossing", 0.5),
        (*_state_after(0.12, 2.0), 16, "thesis", 0.0),
    ]
    for x, s_neg, N, logic, lam in cases:
        prob, model = _mld(x, N, logic, lam, s_negative=s_neg)
        e, h = solve_enumeration(prob), solve_highs(prob, *model, time_limit_s=60.0)
        assert h.proven, (N, logic, lam)
        assert e.cost == pytest.approx(h.cost, rel=1e-6), (N, logic, lam)
        assert abs(e.u[0] - h.u[0]) <= 1e-4 and e.switch == h.switch


def test_linearisation_along_the_trajectory_is_exact_on_it_and_first_order_off_it():
    """predict_along: F + G ū is the trajectory under ū, checked against scipy's DOP853 on the
    vector field (piecewise-constant u); an input change δu leaves an error of order δu²."""
    import scipy.integrate

    from baselines.med.mld_model import predict_along, vector_field

    x0, N, dt = TOE_OFF.copy(), 30, 0.01
    u_bar = np.linspace(1.0, 3.0, N)
    F, G = predict_along(x0, P_NOM, dt, u_bar)
    x = x0.copy()
    for k in range(N):
        sol = scipy.integrate.solve_ivp(
            lambda t, y, k=k: vector_field(y, P_NOM, u_bar[k]), (0, dt), x, method="DOP853", rtol=1e-12, atol=1e-12
        )
        x = sol.y[:, -1]
        assert np.max(np.abs(F[k + 1] + G[k + 1] @ u_bar - x)) < 1e-6  # RK4 at 10 ms against the exact flow
    # off it, against the RK4 map itself (its 10 ms discretisation error, ~1e-7 here, is the
    # same on both sides): an input change δu leaves an error of second order
    from baselines.med.nmpc_kernel import rk4_step

    errors = []
    for scale in (2.0, 1.0):
        du = scale * np.sin(np.arange(N))
        y, out = x0.copy(), np.empty(4)
        for k in range(N):
            rk4_step(y, P_NOM, u_bar[k] + du[k], dt, out)
            y = out.copy()
        errors.append(np.max(np.abs(F[N] + G[N] @ (u_bar + du) - y)))
    assert errors[0] > 1e-6 and 0.2 < errors[1] / errors[0] < 0.3  # halving δu quarters the error (1.3e-6, 3.2e-7)


def test_require_switch_returns_the_best_pattern_that_lands():
    from baselines.med.mld_enum import solve_enumeration

    # late in the swing over a short horizon: the unconstrained optimum does not switch
    x, s_neg = _state_after(0.25)
    prob, _ = _mld(x, 10, "crossing", 0.0, z_ref=0.75, s_negative=s_neg)
    free, landing = solve_enumeration(prob), solve_enumeration(prob, require_switch=True)
    assert free.switch is None and landing.switch is not None
    # its pattern: θ1 + θ2 reaches 0 at the switch step (to the QP's tolerance), and its cost is J1 there
    j = landing.switch
    s_j = prob.F[j, 0] + prob.F[j, 1] + (prob.G[j, 0] + prob.G[j, 1]) @ landing.u
    assert s_j >= -1e-9 and prob.cost(landing.u, j) == pytest.approx(landing.cost, rel=1e-9)
    assert landing.cost >= free.cost
    # where the optimum switches anyway, nothing changes
    prob, _ = _mld(TOE_OFF, 56, "crossing", 0.0)
    a, b = solve_enumeration(prob), solve_enumeration(prob, require_switch=True)
    assert a.switch is not None and b.switch == a.switch and np.array_equal(a.u, b.u)


def test_landing_aware_mld_lands_where_the_thesis_horizon_falls():
    """From a test walker's toe-off the Table II walker falls without torque: mld-l0 loses it,
    mld-l0-landing lands within 1 cm (as from the shipped toe-off)."""
    env = lambda: MedSwingEnv(gait="sm2019_2014004_c4", z_ref=0.7)  # noqa: E731
    info, _ = closed_loop(MED_CONTROLLERS["mld-l0"](), env())
    assert info["terminated_by"] != "heel_strike"
    info, torques = closed_loop(MED_CONTROLLERS["mld-l0-landing"](), env())
    assert info["terminated_by"] == "heel_strike" and abs(info["z_hs"] - 0.7) <= 0.01
    assert np.all((torques >= 0) & (torques <= 5)) and torques[0] > 0.0
    info, _ = closed_loop(MED_CONTROLLERS["mld-l0-landing"]())
    assert abs(info["z_hs"] - 0.7) <= 0.01  # the shipped toe-off, where mld-l0 lands 2.8 cm short


@pytest.mark.parametrize(("name", "z_hs"), [("mld-l0", 0.6725), ("mld-l05", 0.6582)])
def test_corrected_mld_lands_near_the_target_C4(name, z_hs):
    info, torques = closed_loop(MED_CONTROLLERS[name]())
    assert info["terminated_by"] == "heel_strike"
    assert abs(info["z_hs"] - z_hs) <= 0.05 and abs(info["z_hs"] - 0.7) <= 0.05
    assert np.all((torques >= 0) & (torques <= 5))


def test_faithful_mld_overshoots_after_its_false_heel_strike():
    for name in ("mld-thesis-l0", "mld-thesis-l05"):
        info, torques = closed_loop(MED_CONTROLLERS[name]())
        assert info["z_hs"] > 0.8  # docs/RESULTS-MED.md prototype: 0.8590 m
        assert torques[0] == 5.0


def test_mld_rejects_bad_options():
    from baselines.med.mld_mpc import MldMpc

    with pytest.raises(ValueError, match="logic"):
        MldMpc(logic="sampled")
    with pytest.raises(ValueError, match="lam"):
        MldMpc(lam=2.0)


def test_mld_one_row_bounds_prune_without_changing_the_optimum():
    from baselines.med.mld_enum import solve_enumeration

    rng = np.random.default_rng(7)
    pruned = 0
    for i in range(30):
        x, s_neg = _state_after(rng.uniform(0.0, 0.3), rng.uniform(0.0, 2.0))
        N = 56 if i < 2 else int(rng.integers(5, 57))
        prob, _ = _mld(x, N, ("crossing", "thesis")[i % 2], (0.0, 0.5)[(i // 2) % 2], rng.uniform(0.6, 0.8), s_neg)
        a, b = solve_enumeration(prob), solve_enumeration(prob, one_row_bounds=False)
        assert a.cost == pytest.approx(b.cost, rel=1e-12) and a.switch == b.switch
        assert np.allclose(a.u, b.u, atol=1e-9)
        pruned += b.n_qps - a.n_qps
    assert pruned > 0


def test_mld_search_matches_solving_every_pattern():
    """The two-phase search (relaxations, bound-ordered patterns, pruning) returns the optimum of
    the plain search that solves every pattern's QP, on random states, horizons and targets."""
    from baselines.med.mld_enum import solve_enumeration, solve_every_pattern

    rng = np.random.default_rng(12)
    saved = 0
    for i in range(32):
        # early swing, mostly the corrected logic: reachable targets, where phase 2 runs
        x, s_neg = _state_after(rng.uniform(0.0, 0.15), rng.uniform(0.0, 1.0))
        N = 56 - int(rng.integers(0, 20))
        logic = "thesis" if i % 4 == 3 else "crossing"
        prob, _ = _mld(x, N, logic, (0.0, 0.5)[(i // 2) % 2], rng.uniform(0.62, 0.78), s_neg)
        fast, plain = solve_enumeration(prob), solve_every_pattern(prob)
        assert fast.cost == pytest.approx(plain.cost, rel=1e-9), i
        assert fast.switch == plain.switch, i
        assert abs(fast.u[0] - plain.u[0]) <= 1e-6, i
        saved += plain.n_qps - fast.n_qps
    assert saved > 0
