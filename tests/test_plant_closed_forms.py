"""The kernel's physics functions, each against a closed form, a sympy derivation or the
independent reference solver's own implementation (``exo_env/plant/reference.py``).

These localise an equation error that ``test_integrator.py`` would only see as a trajectory
difference; hand values are worked out in the comments.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from exo_env.plant import kernel as K
from exo_env.plant import reference as R
from exo_env.plant.hydraulics import (
    BAR,
    HydraulicParams,
    chamber_volumes,
    hydraulic_force,
    log_specific_volume,
    orifice_flow,
)
from exo_env.plant.leg import LegParams, shank_dynamics
from exo_env.plant.transmission import TransmissionParams, transmission

HP = HydraulicParams()
H = HP.to_array()
RNG = np.random.default_rng(1313)


# ------------------------------------------------------------------------------------ orifice
def test_orifice_flow_is_eq_3_2_with_the_laminar_cubic_and_its_sympy_slope() -> None:
    dp, ptr, k = sp.symbols("dp p_tr k", positive=True)
    laminar = k * (sp.Rational(5, 4) * dp / sp.sqrt(ptr) - sp.Rational(1, 4) * dp**3 / ptr ** sp.Rational(5, 2))
    turbulent = k * sp.sqrt(dp)
    # value and slope continuous at the transition (what the cubic's coefficients are for)
    assert sp.simplify(laminar.subs(dp, ptr) - turbulent.subs(dp, ptr)) == 0
    assert sp.simplify(sp.diff(laminar, dp).subs(dp, ptr) - sp.diff(turbulent, dp).subs(dp, ptr)) == 0
    gain = 1.5e-3 / 60.0 / math.sqrt(35.0 * BAR)  # Q_nom / sqrt(p_nom) [m³/(s √Pa)]
    subs = {ptr: 0.5 * BAR, k: 0.6 * gain}
    for d in (0.01, 0.2, 0.37, 0.499, 0.5, 0.8, 7.0, 199.0):
        expr = laminar if d < 0.5 else turbulent
        q, dq = orifice_flow(d * BAR, 0.6, H)
        assert q == pytest.approx(float(expr.subs(subs).subs(dp, d * BAR)), rel=1e-12)
        assert dq == pytest.approx(float(sp.diff(expr, dp).subs(subs).subs(dp, d * BAR)), rel=1e-12)
        assert orifice_flow(-d * BAR, 0.6, H)[0] == pytest.approx(-q, rel=1e-14)  # odd in Δp
    # by hand: Q_nom = 1.5 L/min = 2.5e-5 m³/s at 35 bar; at 140 bar, fully open, twice that
    assert orifice_flow(140 * BAR, 1.0, H)[0] == pytest.approx(5.0e-5, rel=1e-12)
    assert orifice_flow(50 * BAR, 0.0, H) == (0.0, 0.0)


# ------------------------------------------------------------------------ chambers and force
def test_chamber_volumes_by_hand_and_clipped_at_the_stroke_ends() -> None:
    v0 = HP.dead_volume_m3
    vol = np.empty(4)
    chamber_volumes(0.03, H, vol)
    # z1 = 0.03, z2 = 0.015: V_A = V0 + A_A z1, V_B = V0 + A_B (0.0896 - z1), V_C, V_D alike with z2
    expected = [v0 + 5.03e-5 * 0.03, v0 + 2.20e-5 * 0.0596, v0 + 2.20e-5 * 0.015, v0 + 5.03e-5 * 0.0298]
    np.testing.assert_allclose(vol, expected, rtol=1e-12)
    chamber_volumes(-0.01, H, vol)  # beyond the retracted end: A and C at their dead volume
    np.testing.assert_allclose(vol, [v0, v0 + 2.20e-5 * 0.0896, v0, v0 + 5.03e-5 * 0.0448], rtol=1e-12)
    chamber_volumes(0.2, H, vol)  # beyond the extended end: B and D at their dead volume
    np.testing.assert_allclose(vol, [v0 + 5.03e-5 * 0.0896, v0, v0 + 2.20e-5 * 0.0448, v0], rtol=1e-12)


def test_hydraulic_force_is_the_virtual_work_of_the_chamber_volumes() -> None:
    """F_hyd = Σ p_i ∂V_i/∂z1: the force law and the volume law describe the same cylinder."""
    vol_a, vol_b = np.empty(4), np.empty(4)
    z1, dz = 0.04, 1e-6
    chamber_volumes(z1 + dz, H, vol_a)
    chamber_volumes(z1 - dz, H, vol_b)
    dv_dz = (vol_a - vol_b) / (2 * dz)
    for _ in range(20):
        p = RNG.uniform(0.5, 250.0, 4) * BAR
        assert hydraulic_force(p, H) == pytest.approx(float(p @ dv_dz), rel=1e-7)
    # by hand: only A at 100 bar → 1e7 Pa · 5.03e-5 m² = 503 N; only D at 100 bar → -½ 503 N
    assert hydraulic_force(np.array([1e7, 0.0, 0.0, 0.0]), H) == pytest.approx(503.0, rel=1e-12)
    assert hydraulic_force(np.array([0.0, 0.0, 0.0, 1e7]), H) == pytest.approx(-251.5, rel=1e-12)


# ----------------------------------------------------------------------------------------- fluid
def test_fluid_model_is_the_sympy_derivative_of_the_mixture_volume() -> None:
    """1/β = -d ln v/dp of v(p) = (1-α)(1 + s(p-p0)/β0)^(-1/s) + α (p0/p)^(1/κ), and β equals
    Eq. 3.3 as printed in the specification (the rational form)."""
    p, a, kap, s, b0, p0 = sp.symbols("p alpha kappa s beta0 p0", positive=True)
    v = (1 - a) * (1 + s * (p - p0) / b0) ** (-1 / s) + a * (p0 / p) ** (1 / kap)
    inv_beta = -sp.diff(sp.log(v), p)
    base = 1 + s * (p - p0) / b0
    beta_spec = ((1 - a) * base ** (-1 / s) + a * (p0 / p) ** (1 / kap)) / (
        (1 - a) / b0 * base ** (-(s + 1) / s) + a / (kap * p0) * (p0 / p) ** ((kap + 1) / kap)
    )
    consts = {a: 0.002, kap: 1.4, s: 11.4, b0: 14000 * BAR, p0: 1 * BAR}
    for bar in (0.05, 0.7, 1.0, 3.0, 20.0, 120.0, 200.0, 450.0):
        x = {**consts, p: bar * BAR}
        lv, ib = log_specific_volume(bar * BAR, H)
        assert lv == pytest.approx(float(sp.log(v).subs(x)), rel=1e-12, abs=1e-15)
        assert ib == pytest.approx(float(inv_beta.subs(x)), rel=1e-10)
        assert 1.0 / ib == pytest.approx(float(beta_spec.subs(x)), rel=1e-10)
    # limits: pure oil (α = 0) at p0 has β = β0
    assert 1.0 / log_specific_volume(1 * BAR, HP.replace(air_content=0.0).to_array())[1] == pytest.approx(14000 * BAR)


# ---------------------------------------------------------------------------------- transmission
def test_transmission_ratio_is_the_logistic_step_and_z1_its_sympy_integral() -> None:
    tp = TransmissionParams()
    T = tp.to_array(HP.stroke_ab_m)
    psi, r_lo, r_hi, psi_t, w = sp.symbols("psi r_lo r_hi psi_t w", real=True)
    ratio = r_lo + (r_hi - r_lo) / (1 + sp.exp(-(psi - psi_t) / w))
    z1 = r_lo * psi + (r_hi - r_lo) * w * sp.log(1 + sp.exp((psi - psi_t) / w))  # + a constant
    assert sp.simplify(sp.diff(z1, psi) - ratio) == 0
    vals = {
        r_lo: tp.ratio_low_m_rad,
        r_hi: tp.ratio_high_m_rad,
        psi_t: math.radians(tp.transition_knee_angle_deg),
        w: math.radians(tp.transition_width_deg),
    }
    psi_c = math.radians(tp.mid_stroke_knee_angle_deg)
    z1_c = float(z1.subs(vals).subs(psi, psi_c))
    for deg in (100.0, 140.0, 150.0, 153.0, 155.0, 157.5, 160.0, 172.0, 186.0):
        x = math.radians(deg)
        z, r = transmission(x, T)
        assert r == pytest.approx(float(ratio.subs(vals).subs(psi, x)), rel=1e-12)
        assert z == pytest.approx(0.5 * HP.stroke_ab_m + float(z1.subs(vals).subs(psi, x)) - z1_c, abs=1e-12)


# ------------------------------------------------------------------------------------------ gait
def test_gait_sample_is_periodic_linear_interpolation() -> None:
    n, period = 7, 0.7
    table = RNG.normal(size=(n, K.G_SIZE))
    knots = np.arange(n + 1) * period / n
    row = np.empty(K.G_SIZE)
    for t in (0.0, 0.05, 0.1, 0.33, 0.6999, 0.7, 1.05, -0.2):
        K.gait_sample(table, t, period, row)
        expected = [np.interp(t % period, knots, np.append(table[:, c], table[0, c])) for c in range(K.G_SIZE)]
        np.testing.assert_allclose(row, expected, rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------- kernel vs reference, unit-wise
@pytest.mark.parametrize("leg_name", ["default", "opensim_subject01"])
def test_lagrangian_shank_dynamics_equals_the_reference_newton_euler_balance(leg_name: str) -> None:
    lp = LegParams() if leg_name == "default" else LegParams.load(leg_name)
    P, leg = lp.to_array(), R.Leg(lp)
    for _ in range(40):
        phi1, phi2 = RNG.uniform(0.0, 2 * math.pi, 2)
        dphi1, dphi2, ddphi1 = RNG.uniform(-8, 8, 3)
        ddxk, ddyk = RNG.uniform(-15, 15, 2)
        m_knee, m_grf = RNG.uniform(-60, 60, 2)
        j_eff, m_passive = shank_dynamics(phi1, dphi1, ddphi1, phi2, dphi2, ddxk, ddyk, P)
        expected = leg.shank_acceleration(phi1, dphi1, ddphi1, phi2, dphi2, ddxk, ddyk, m_knee, m_grf)
        assert (m_knee + m_grf + m_passive) / j_eff == pytest.approx(expected, rel=1e-10, abs=1e-10)


def test_reference_hydraulics_and_transmission_agree_with_the_kernel() -> None:
    hyd, tp = R.Hydraulics(HP), TransmissionParams()
    trans, T = R.Transmission(tp, HP.stroke_ab_m), tp.to_array(HP.stroke_ab_m)
    vol = np.empty(4)
    for _ in range(50):
        z1 = RNG.uniform(-0.01, 0.1)
        chamber_volumes(z1, H, vol)
        np.testing.assert_allclose(hyd.volumes(z1)[0], vol, rtol=1e-14)
        p = RNG.uniform(0.1, 300.0, 4) * BAR
        assert hyd.force(p) == pytest.approx(hydraulic_force(p, H), rel=1e-12)
        dp, y = RNG.uniform(-2, 2) * BAR * 10 ** RNG.integers(0, 3), RNG.uniform(0, 1)
        assert hyd.flow(dp, y) == pytest.approx(orifice_flow(dp, y, H)[0], rel=1e-12, abs=1e-20)
        assert hyd.bulk_modulus(p[0]) == pytest.approx(1.0 / log_specific_volume(p[0], H)[1], rel=1e-10)
        psi = math.radians(RNG.uniform(90, 200))
        np.testing.assert_allclose(trans(psi), transmission(psi, T), rtol=1e-12)
