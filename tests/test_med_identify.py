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
