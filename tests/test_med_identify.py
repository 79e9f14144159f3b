"""Grey-box estimation and Table III / Appendix C (docs/MODEL-MED.md §9, §4.8 B1-B4)."""

from __future__ import annotations

import numpy as np
import pytest

from exo_env.gait import load_gait
from exo_env.med import cgb as K
from exo_env.med.identify import fit_cgb, lambda_opt, nrmse, params_from_vector, predict_nonlinear, table3
from exo_env.med.params import cgb_array, load_cgb
from exo_env.med.state_map import recorded_swing

SWING = recorded_swing(load_gait("opensim_subject01"))


def test_nrmse_eq7_by_hand():
    y_ref = np.array([1.0, 2.0, 3.0])
    assert nrmse(y_ref, y_ref) == 1.0
    assert nrmse(np.full(3, 2.0), y_ref) == pytest.approx(0.0)  # the mean: 0
    # ‖(0, 0, 1)‖ / ‖(-1, 0, 1)‖ = 1 / √2
    assert nrmse(np.array([1.0, 2.0, 2.0]), y_ref) == pytest.approx(1 - 1 / np.sqrt(2))


def test_b1_fit_recovers_known_parameters_with_the_mass_scale_fixed():
    initial = load_cgb("kreuk2021_initial_guess")
    truth = np.array([4.5, 0.60, 0.12, 0.08])
    P = cgb_array(params_from_vector(truth, initial, 72.6))
    x = predict_nonlinear(SWING.x[0], P, len(SWING.t), float(SWING.t[1]))
    res = fit_cgb(SWING.t, x, 72.6, initial=initial)
    np.testing.assert_allclose(res.vector, truth, rtol=1e-2)
    assert res.params.total_mass_kg == pytest.approx(72.6)
    assert res.nrmse_theta1 > 0.999 and res.nrmse_theta2 > 0.999


def test_b2_nonlinear_nrmse_on_the_shipped_swing():
    res = fit_cgb(SWING.t, SWING.x, SWING.subject_mass_kg)
    assert res.nrmse_theta1 >= 0.89 and res.nrmse_theta2 >= 0.89  # thesis 0.92/0.89 (H3); specification 0.94/0.93
    assert res.params.total_mass_kg == pytest.approx(72.6)


def test_b3_table3_ordering_with_table2_parameters():
    t = table3(SWING, load_cgb("kreuk2021_table2"))
    assert t["lin λ=0.5"]["theta2_0"] > t["lin λ=0"]["theta2_0"]  # thesis 0.86 > 0.44; specification 0.83 > 0.65
    assert abs(t["lin λ=0.5"]["theta2_50"] - t["lin λ=0"]["theta2_50"]) <= 0.05  # thesis 0.74 vs 0.75
    assert t["nonlin"]["theta1_0"] == pytest.approx(0.69, abs=0.01)  # specification 0.69/0.82
    assert t["nonlin"]["theta2_0"] == pytest.approx(0.82, abs=0.01)


def test_b4_lambda_opt_over_the_first_half_of_the_model_swing():
    """Appendix C with the nonlinear CGB as reference: at states of its own swing from toe-off."""
    P = cgb_array(load_cgb("kreuk2021_table2"))
    status, _, t_hs = K.swing(SWING.x[0], P, 0.0)
    assert status == K.HEEL_STRIKE
    n = int(t_hs / 0.01) + 1
    traj = predict_nonlinear(SWING.x[0], P, n, 0.01)
    lams = [lambda_opt(traj[k], P)[0] for k in range(0, n // 2 + 1, 2)]
    assert all(0.40 <= lam <= 0.65 for lam in lams), lams  # thesis ≈ 0.5 (H4); specification 0.50-0.55


def test_linearisation_equals_the_symbolic_jacobian_of_eq27():
    import sympy as sp

    from exo_env.med.identify import linearise

    p = load_cgb("kreuk2021_table2")
    m, mh, a, b, L, g0 = p.leg_mass_kg, p.hip_mass_kg, p.a_m, p.b_m, p.leg_length_m, p.gravity_m_s2
    t1, t2, w1, w2, u = sp.symbols("t1 t2 w1 w2 u")
    M = sp.Matrix(
        [[mh * L**2 + m * a**2 + m * L**2, -m * b * L * sp.cos(t1 - t2)], [-m * b * L * sp.cos(t1 - t2), m * b**2]]
    )
    C = sp.Matrix([[0, -m * b * L * sp.sin(t1 - t2) * w2], [m * b * L * sp.sin(t1 - t2) * w1, 0]])
    g = sp.Matrix([-(mh * L + m * a + m * L) * sp.sin(t1) * g0, m * b * sp.sin(t2) * g0])
    u_ank = (mh * L + m * L + m * a) * g0 * sp.cos(t1) * sp.tan(p.phi1_rad) - m * b * g0 * sp.cos(t2) * sp.tan(
        p.phi2_rad
    )
    u_hip = m * b * g0 * sp.cos(t2) * sp.tan(p.phi2_rad)
    su = sp.Matrix([[1, 1, 0], [0, -1, -1]]) * sp.Matrix([u_ank, u_hip, u])
    f = sp.Matrix([w1, w2, *(M.inv() * (su - C * sp.Matrix([w1, w2]) - g))])
    jac = sp.lambdify((t1, t2, w1, w2, u), f.jacobian([t1, t2, w1, w2]))
    jb = sp.lambdify((t1, t2, w1, w2, u), f.diff(u))
    P = cgb_array(p)
    for x in ([-0.15, 0.4, 1.1, -1.0], [0.2, -0.3, 1.5, -0.5]):
        A, B, aff = linearise(np.array(x), P)
        np.testing.assert_allclose(A, np.array(jac(*x, 0.0), dtype=float), rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(B, np.array(jb(*x, 0.0), dtype=float).ravel(), rtol=1e-6, atol=1e-8)
        fx = np.array(sp.lambdify((t1, t2, w1, w2, u), f)(*x, 0.0), dtype=float).ravel()
        np.testing.assert_allclose(A @ np.array(x) + aff, fx, rtol=1e-9, atol=1e-9)


# ------------------------------------------------------------------------- a model per walker
def test_every_shipped_cycle_ships_its_own_cgb_within_table_i():
    """Each cycle's sidecar names its fitted CGB (cgb_params); the file loads, keeps the
    subject's total mass and lies inside Table I's bounds (the thesis's estimation)."""
    from exo_env.gait import load_gait
    from exo_env.gait.cycle import list_shipped_gaits
    from exo_env.med.env import walker_cgb
    from exo_env.med.identify import fit_bounds
    from exo_env.med.params import load_cgb
    from exo_env.med.state_map import recorded_swing

    lo, hi = fit_bounds(load_cgb("kreuk2021_initial_guess"))
    names = list_shipped_gaits()
    assert len(names) >= 20
    for name in names:
        cycle = load_gait(name)
        q = walker_cgb(cycle)
        mass = recorded_swing(cycle).subject_mass_kg
        assert q.leg_mass_kg * 2 + q.hip_mass_kg == pytest.approx(mass, rel=1e-9), name
        v = np.array([q.hip_mass_kg / q.leg_mass_kg, q.a_m, q.phi1_rad, q.phi2_rad])
        assert np.all(v >= lo - 1e-9) and np.all(v <= hi + 1e-9), name


def test_a_shipped_walker_cgb_is_what_its_command_fits():
    # the shipped file of one test walker against a fresh fit by the study's own command path
    from exo_env.gait import load_gait
    from exo_env.med.env import walker_cgb
    from tools.studies.med_walker_cgb import fit_walker

    row = fit_walker("sm2019_2014004_c4")
    shipped = walker_cgb(load_gait("sm2019_2014004_c4"))
    for key in ("leg_mass_kg", "hip_mass_kg", "a_m", "phi1_rad", "phi2_rad"):
        assert getattr(shipped, key) == pytest.approx(row[key], rel=1e-6, abs=1e-9), key


def test_walker_cgb_is_the_plant_and_the_model_and_a_missing_one_says_how_to_fit(tmp_path):
    from gait_variants import copy_without_fits

    from exo_env.gait import load_gait
    from exo_env.med.env import MedSwingEnv, walker_cgb
    from exo_env.params import ConfigError

    env = MedSwingEnv(gait="sm2019_2014004_c4", cgb="walker")
    fit = walker_cgb(load_gait("sm2019_2014004_c4"))
    assert env.cgb == fit and env.describe().cgb == fit  # the controllers' nominal model too
    assert MedSwingEnv(gait="sm2019_2014004_c4", cgb="walker", model_cgb="kreuk2021_table2").describe().cgb != fit
    # u ≡ 0 lands on the walker's own model from its toe-off, where Table II falls
    for cgb, lands in (("walker", True), ("kreuk2021_table2", False)):
        e = MedSwingEnv(gait="sm2019_2014004_c4", cgb=cgb)
        e.reset(seed=0)
        while True:
            *_, term, trunc, info = e.step(np.zeros(1, np.float32))
            if term or trunc:
                break
        assert (info["terminated_by"] == "heel_strike") == lands, cgb
    # a copied cycle without the key
    mine = copy_without_fits("sm2019_2014004_c4", tmp_path)
    with pytest.raises(ConfigError, match="cgb_params.*exo fit-cgb --gait mine"):
        MedSwingEnv(gait=str(mine), cgb="walker")
