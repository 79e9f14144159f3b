"""MED plant: the CGB against independent references (docs/RESULTS-MED.md A1-A4, A6, A7, B7, C2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad, solve_ivp

from exo_env.gait import load_gait
from exo_env.med import cgb
from exo_env.med.actuator import momentum_remaining
from exo_env.med.params import CgbParams, cgb_array, load_actuator, load_cgb, table1_bounds
from exo_env.med.reference import z_ref_linear
from exo_env.med.state_map import recorded_swing
from exo_env.params import ConfigError

TABLE2 = load_cgb("kreuk2021_table2")


# ------------------------------------------------------------------ the thesis's equations, transcribed
def thesis_matrices(t1, t2, w1, w2, m, mh, a, b, L, g0, cos=sp.cos, sin=sp.sin):
    """M, C, g of Eqs. 23-25 as printed (with l = L)."""
    M = [[mh * L**2 + m * a**2 + m * L**2, -m * b * L * cos(t1 - t2)], [-m * b * L * cos(t1 - t2), m * b**2]]
    C = [[0, -m * b * L * sin(t1 - t2) * w2], [m * b * L * sin(t1 - t2) * w1, 0]]
    g = [-(mh * L + m * a + m * L) * sin(t1) * g0, m * b * sin(t2) * g0]
    return M, C, g


def thesis_virtual_gravity(t1, t2, m, mh, a, b, L, g0, f1, f2, cos=sp.cos, tan=sp.tan):
    """S [u_ank, u_hip, 0]ᵀ of Eqs. 20-21, 26."""
    u_ank = (mh * L + m * L + m * a) * g0 * cos(t1) * tan(f1) - m * b * g0 * cos(t2) * tan(f2)
    u_hip = m * b * g0 * cos(t2) * tan(f2)
    return [u_ank + u_hip, -u_hip]


def geometry(t1, t2, a, b, L):
    """Point positions of §2.1 (stance foot at the origin, angles clockwise from the vertical)."""
    hip = sp.Matrix([L * sp.sin(t1), L * sp.cos(t1)])
    stance = sp.Matrix([a * sp.sin(t1), a * sp.cos(t1)])
    swing = hip - b * sp.Matrix([sp.sin(t2), sp.cos(t2)])
    return hip, stance, swing


def test_a1_lagrange_equals_eqs_23_25():
    t = sp.symbols("t")
    m, mh, a, b, L, g0 = sp.symbols("m m_H a b L g0", positive=True)
    q1, q2 = sp.Function("q1")(t), sp.Function("q2")(t)
    hip, stance, swing = geometry(q1, q2, a, b, L)
    masses = [(mh, hip), (m, stance), (m, swing)]
    T = sum(mi * (p.diff(t).T * p.diff(t))[0] / 2 for mi, p in masses)
    V = sum(mi * g0 * p[1] for mi, p in masses)
    lag = T - V
    eqs = [sp.diff(lag.diff(q.diff(t)), t) - lag.diff(q) for q in (q1, q2)]
    M, C, g = thesis_matrices(q1, q2, q1.diff(t), q2.diff(t), m, mh, a, b, L, g0)
    qdd = [q1.diff(t, 2), q2.diff(t, 2)]
    qd = [q1.diff(t), q2.diff(t)]
    for i in range(2):
        thesis = sum(M[i][j] * qdd[j] + C[i][j] * qd[j] for j in range(2)) + g[i]
        assert sp.simplify(sp.expand_trig(eqs[i] - thesis)) == 0


def test_a2_virtual_gravity_is_the_generalised_force_of_horizontal_fields():
    m, mh, a, b, L, g0, f1, f2, t1, t2 = sp.symbols("m m_H a b L g0 phi1 phi2 theta1 theta2", real=True)
    hip, stance, swing = geometry(t1, t2, a, b, L)
    # field g0 tan φ1 (+x) on everything that moves with θ1, g0 tan φ2 on the swing leg's own rotation
    q1 = g0 * sp.tan(f1) * (mh * hip[0].diff(t1) + m * stance[0].diff(t1) + m * swing[0].diff(t1))
    q2 = g0 * sp.tan(f2) * m * swing[0].diff(t2)
    su = thesis_virtual_gravity(t1, t2, m, mh, a, b, L, g0, f1, f2)
    assert sp.simplify(q1 - su[0]) == 0
    assert sp.simplify(q2 - su[1]) == 0


def _thesis_rhs(p: CgbParams, u: float = 0.0):
    m, mh, a, b, L, g0 = p.leg_mass_kg, p.hip_mass_kg, p.a_m, p.b_m, p.leg_length_m, p.gravity_m_s2

    def f(_t, x):
        t1, t2, w1, w2 = x
        M, C, g = thesis_matrices(t1, t2, w1, w2, m, mh, a, b, L, g0, cos=math.cos, sin=math.sin)
        su = thesis_virtual_gravity(t1, t2, m, mh, a, b, L, g0, p.phi1_rad, p.phi2_rad, cos=math.cos, tan=math.tan)
        rhs = np.array(su) + np.array([0.0, -u]) - np.array(C) @ [w1, w2] - np.array(g)
        return [w1, w2, *np.linalg.solve(np.array(M, dtype=float), rhs)]

    return f


def _thesis_energy(p: CgbParams, x) -> float:
    m, mh, a, b, L, g0 = p.leg_mass_kg, p.hip_mass_kg, p.a_m, p.b_m, p.leg_length_m, p.gravity_m_s2
    t1, t2, w1, w2 = x
    M, _, _ = thesis_matrices(t1, t2, w1, w2, m, mh, a, b, L, g0, cos=math.cos, sin=math.sin)
    w = np.array([w1, w2])
    k1 = mh * L + m * a + m * L
    v = g0 * (k1 * math.cos(t1) - m * b * math.cos(t2))
    vg = -g0 * math.tan(p.phi1_rad) * k1 * math.sin(t1) + g0 * math.tan(p.phi2_rad) * m * b * math.sin(t2)
    return 0.5 * w @ np.array(M, dtype=float) @ w + v + vg


X0_SPEC = np.array([-0.1479, 0.3980, 1.1123, -1.0205])


def test_kernel_accelerations_equal_the_thesis_equations():
    rng = np.random.default_rng(0)
    for p in (TABLE2, load_cgb("kreuk2021_initial_guess"), load_cgb("goswami1998")):
        P = cgb_array(p)
        for _ in range(20):
            x = rng.uniform([-1, -1, -5, -5], [1, 1, 5, 5])
            u = rng.uniform(0, 5)
            ref = _thesis_rhs(p, u)(0.0, x)
            got = cgb.accel(x[0], x[1], x[2], x[3], P, 0.0, -u, 0.0)
            np.testing.assert_allclose(got, ref[2:], rtol=1e-12, atol=1e-12)


def test_a2_energy_conserved_with_zero_torque():
    p = TABLE2
    x0 = np.array([-0.1479, 0.3980, 1.1123, -1.0205])
    e0 = _thesis_energy(p, x0)
    sol = solve_ivp(_thesis_rhs(p), (0.0, 2.0), x0, method="DOP853", rtol=1e-13, atol=1e-13, dense_output=True)
    drift_ref = max(abs(_thesis_energy(p, sol.sol(t)) - e0) for t in np.linspace(0, 2, 201)) / abs(e0)
    assert drift_ref < 1e-8
    x = x0.copy()
    P = cgb_array(p)
    drift = 0.0
    for _ in range(200):
        cgb.integrate(x, P, 0.0, 0.0, 0.0, 1e-3, 10)
        drift = max(drift, abs(_thesis_energy(p, x) - e0) / abs(e0))
        assert abs(cgb.energy(x, P) - _thesis_energy(p, x)) < 1e-9 * abs(e0)
    assert drift < 1e-5
    np.testing.assert_allclose(x, sol.sol(2.0), atol=1e-6)  # the RK4 path itself follows the reference


def test_energy_conserved_on_a_slope():
    p = TABLE2
    P = cgb_array(p, slope_rad=0.05)
    x = X0_SPEC.copy()
    e0 = cgb.energy(x, P)
    cgb.integrate(x, P, 0.0, 0.0, 0.0, 1e-3, 500)
    assert abs(cgb.energy(x, P) - e0) < 1e-6 * abs(e0)
    # and the slope changes the motion (a downhill slope speeds the stance leg up)
    y = X0_SPEC.copy()
    cgb.integrate(y, cgb_array(p), 0.0, 0.0, 0.0, 1e-3, 500)
    assert x[2] > y[2] + 0.01


def test_slope_equals_virtual_gravity_of_the_same_direction():
    """A real slope γ with no virtual gravity is the field g0 (sin γ, -cos γ); virtual gravity
    φ1 = φ2 = γ with g0 cos γ is the same field, so both give the same swing to rounding."""
    gam = math.radians(3.0)
    base = load_cgb("goswami1998")
    slope = cgb_array(base.replace(phi1_rad=0.0, phi2_rad=0.0), slope_rad=gam)
    virtual = cgb_array(base.replace(gravity_m_s2=9.81 * math.cos(gam)))
    x0 = np.array([-0.2711, 0.2711, 1.0933, 0.3773])
    s1, xa, ta = cgb.swing(x0, slope, 0.0, s_negative=False)
    s2, xb, tb = cgb.swing(x0, virtual, 0.0, s_negative=False)
    assert s1 == s2 == cgb.HEEL_STRIKE
    np.testing.assert_allclose(xa, xb, atol=1e-12)
    assert ta == pytest.approx(tb, abs=1e-12)


def _momenta(p: CgbParams, x, pre: bool) -> tuple[float, float]:
    """Angular momenta (whole system about the new stance foot, trailing leg about the hip) from
    the point masses' positions and velocities (r × m v), in the frame of the old stance foot."""
    m, mh, a, b, L = p.leg_mass_kg, p.hip_mass_kg, p.a_m, p.b_m, p.leg_length_m
    t1, t2, w1, w2 = x
    if pre:  # old stance foot at the origin; trailing leg = old stance leg θ1
        hip = np.array([L * math.sin(t1), L * math.cos(t1)])
        vhip = L * w1 * np.array([math.cos(t1), -math.sin(t1)])
        trail = (a * np.array([math.sin(t1), math.cos(t1)]), a * w1 * np.array([math.cos(t1), -math.sin(t1)]))
        lead = (
            hip - b * np.array([math.sin(t2), math.cos(t2)]),
            vhip - b * w2 * np.array([math.cos(t2), -math.sin(t2)]),
        )
        foot = hip - L * np.array([math.sin(t2), math.cos(t2)])
    else:  # new stance foot at the origin; new stance = θ1, trailing leg = new swing leg θ2
        hip = np.array([L * math.sin(t1), L * math.cos(t1)])
        vhip = L * w1 * np.array([math.cos(t1), -math.sin(t1)])
        lead = (a * np.array([math.sin(t1), math.cos(t1)]), a * w1 * np.array([math.cos(t1), -math.sin(t1)]))
        trail = (
            hip - b * np.array([math.sin(t2), math.cos(t2)]),
            vhip - b * w2 * np.array([math.cos(t2), -math.sin(t2)]),
        )
        foot = np.zeros(2)

    def cross(r: np.ndarray, v: np.ndarray) -> float:
        return r[0] * v[1] - r[1] * v[0]

    total = mh * cross(hip - foot, vhip) + m * cross(trail[0] - foot, trail[1]) + m * cross(lead[0] - foot, lead[1])
    # about the (moving) hip with absolute velocities: the joint impulse passes through the hip
    about_hip = m * cross(trail[0] - hip, trail[1])
    return total, about_hip


def test_a3_impact_map_conserves_both_angular_momenta():
    rng = np.random.default_rng(1)
    for p in (TABLE2, load_cgb("goswami1998")):
        P = cgb_array(p)
        for _ in range(10):
            th = rng.uniform(0.1, 0.4)
            x = np.array([th, -th, rng.uniform(0.5, 2), rng.uniform(-2, 1)])
            h_pre, hh_pre = _momenta(p, x, pre=True)
            y = x.copy()
            cgb.impact(y, P)
            assert (y[0], y[1]) == (x[1], x[0])
            h_post, hh_post = _momenta(p, y, pre=False)
            assert abs(h_post - h_pre) <= 1e-12 * max(1.0, abs(h_pre))
            assert abs(hh_post - hh_pre) <= 1e-12 * max(1.0, abs(hh_pre))


def test_a4_table1_bounds():
    b = table1_bounds(load_cgb("kreuk2021_initial_guess"))
    printed = {
        "leg_mass_kg": (9.28, 17.23),
        "hip_mass_kg": (37.45, 69.55),
        "a_m": (0.38, 0.71),
        "phi1_rad": (0.052, 0.44),
        "phi2_rad": (0.052, 0.44),
    }
    for k, (lo, hi) in printed.items():  # to the table's rounding (half a unit of its last digit)
        assert abs(b[k][0] - lo) <= (0.0005 if lo < 0.1 else 0.005) + 1e-12, k
        assert abs(b[k][1] - hi) <= 0.005 + 1e-12, k
    assert b["a_m"] == pytest.approx((0.7 * 0.5487, 1.3 * 0.5487))


def test_a6_cmg_momentum_budget_along_a_trajectory():
    act = load_actuator("cmg")
    P = cgb_array(TABLE2)
    x = X0_SPEC.copy()
    A = cgb.new_inputs()
    A[cgb.A_KIND], A[cgb.A_HMAX] = cgb.KIND_CMG, act.h_max
    A[cgb.A_SNEG] = 0.0
    out = np.zeros(cgb.O_SIZE)
    rng = np.random.default_rng(2)
    impulse_quad = 0.0
    for _ in range(30):
        rate = rng.uniform(-2.0, 6.0)
        g_start = A[cgb.A_GAMMA]
        A[cgb.A_COMMAND] = rate
        t_before = A[cgb.A_TIME]
        status = cgb.advance(x, P, A, 0.01, 1e-3, out)
        tau = A[cgb.A_TIME] - t_before
        impulse_quad += quad(lambda t, g=g_start, r=rate: act.h_max * math.cos(g + r * t) * r, 0.0, tau)[0]
        if status != cgb.RUNNING:
            break
    gamma = A[cgb.A_GAMMA]
    assert abs((act.h_max - out[cgb.O_IMPULSE]) - momentum_remaining(gamma, act.h_max)) < 1e-6
    assert abs(out[cgb.O_IMPULSE] - impulse_quad) < 1e-9


def test_a7_reference_compensation_at_heel_strike():
    P = cgb_array(TABLE2)
    for u in (0.0, 1.0, 3.0):
        status, x, _ = cgb.swing(X0_SPEC, P, u)
        assert status == cgb.HEEL_STRIKE
        z = math.sin(x[0]) - math.sin(x[1])
        assert abs((x[0] - x[1]) - z_ref_linear(z)) < 1e-12
    assert z_ref_linear(0.7) == pytest.approx(0.7151, abs=1e-4)


# ------------------------------------------------------------------------------ start state and C2
def test_toe_off_state_of_the_shipped_gait():
    r = recorded_swing(load_gait("opensim_subject01"))
    assert r.toe_off_index == 159
    assert r.toe_off_fraction == pytest.approx(0.644, abs=1e-3)
    np.testing.assert_allclose(r.x[0], X0_SPEC, atol=1e-4)
    assert r.c_hip_m == pytest.approx(-0.0088, abs=1e-4)
    assert r.duration_s == pytest.approx(0.44)
    assert r.z_hs_m == pytest.approx(0.6383, abs=1e-4)
    assert abs(r.x[-1, 0] + r.x[-1, 1]) < 1e-12  # c_hip makes θ1 + θ2 = 0 at heel strike
    s = r.x[:, 0] + r.x[:, 1]
    n = len(s) - 1
    assert s[0] == pytest.approx(0.25, abs=0.01) and s[n // 2] == pytest.approx(0.10, abs=0.01)
    assert s[3 * n // 4] == pytest.approx(-0.05, abs=0.01)
    np.testing.assert_allclose(r.state_at(0.0), r.x[0])


@pytest.mark.parametrize("torque, z_expected, t_expected", [(0.0, 0.4535, 0.323), (5.0, 1.3695, 0.580)])
def test_c2_constant_torque_landings(torque, z_expected, t_expected):
    x0 = recorded_swing(load_gait("opensim_subject01")).x[0]
    status, x, t = cgb.swing(x0, cgb_array(TABLE2), torque)
    assert status == cgb.HEEL_STRIKE
    assert abs(math.sin(x[0]) - math.sin(x[1]) - z_expected) <= 2e-3
    assert t == pytest.approx(t_expected, abs=2e-3)
    assert abs(x[0] + x[1]) < 1e-12 and x[0] > 0 > x[1]


def test_heel_strike_ignores_the_mid_swing_crossing():
    """From toe-off s > 0; the foot passes through the ground near mid-swing (s turns negative
    with θ1 > 0 > θ2) and the landing is the later upward crossing, not the first sign change."""
    P = cgb_array(TABLE2)
    status, _, t = cgb.swing(X0_SPEC, P, 0.0)
    assert status == cgb.HEEL_STRIKE
    # an integration without events shows the downward crossing earlier
    y = X0_SPEC.copy()
    t_down = None
    for k in range(1, 400):
        cgb.integrate(y, P, 0.0, 0.0, 0.0, 1e-3, 1)
        if y[0] + y[1] < 0:
            t_down = k * 1e-3
            break
    assert t_down is not None and t_down < t - 0.02


# ---------------------------------------------------------------------------------- B7: passive gait
def _poincare(P, z):
    alpha, w1, w2 = z
    status, x, t = cgb.swing(np.array([-alpha, alpha, w1, w2]), P, 0.0, t_max=3.0, s_negative=False)
    assert status == cgb.HEEL_STRIKE
    cgb.impact(x, P)
    return np.array([x[1], x[2], x[3]]), t


def test_b7_goswami_walker_stable_period_one_gait():
    P = cgb_array(load_cgb("goswami1998"))
    z = np.array([0.27, 1.09, 0.38])
    for _ in range(8):
        fz, _ = _poincare(P, z)
        J = np.empty((3, 3))
        for j in range(3):
            dz = np.zeros(3)
            dz[j] = 1e-6
            J[:, j] = (_poincare(P, z + dz)[0] - _poincare(P, z - dz)[0]) / 2e-6
        step = np.linalg.solve(J - np.eye(3), fz - z)
        z = z - step
        if np.max(np.abs(step)) < 1e-11:
            break
    fz, period = _poincare(P, z)
    assert np.max(np.abs(fz - z)) < 1e-9
    alpha, w1, w2 = z
    assert alpha == pytest.approx(0.2711, abs=1e-3)
    assert (0.2187 + 0.3234) / 2 == pytest.approx(alpha, abs=1e-3)
    # literature post-impact rates (θ̇_ns, θ̇_s) = (-0.3772, -1.0918) on a true slope; flat virtual
    # gravity g0/cos φ speeds time by (cos φ)^-1/2
    assert abs(w1 / 1.0918 - 1) < 2e-3 and abs(w2 / 0.3772 - 1) < 2e-3
    assert period == pytest.approx(0.7339, abs=1e-3)
    lam = np.sort(np.abs(np.linalg.eigvals(J)))
    assert np.all(lam < 1)
    np.testing.assert_allclose(lam, [0.131, 0.580, 0.580], atol=0.01)


def test_cgb_params_validation_names_field_and_file(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("leg_mass_kg: -3\n")
    with pytest.raises(ConfigError, match=r"bad.yaml.*leg_mass_kg"):
        load_cgb(f)
    f.write_text("a_m: 1.2\n")
    with pytest.raises(ConfigError, match="a_m"):
        load_cgb(f)
    f.write_text("mass: 3\n")
    with pytest.raises(ConfigError, match="unknown key"):
        load_cgb(f)
    with pytest.raises(ConfigError, match="no cgb preset named 'nope'"):
        load_cgb("nope")
    assert TABLE2.b_m == pytest.approx(0.32)


def test_a_cycle_cut_at_heel_strike_with_rising_force_gives_the_same_swing():
    """Imported cycles start at heel strike with the vertical force still below the contact
    threshold for a sample or two: those samples are stance, and the swing is unchanged; a cycle
    that starts well inside the swing is still refused."""
    import dataclasses

    from exo_env.gait import GaitDataError

    g = load_gait("opensim_subject01")
    grf = g.grf.copy()
    grf[:2, 1] = 0.0  # the force rising from zero at the heel strike
    r0, r1 = recorded_swing(g), recorded_swing(dataclasses.replace(g, grf=grf))
    assert r1.toe_off_index == r0.toe_off_index
    np.testing.assert_array_equal(r1.x, r0.x)
    grf[: len(grf) // 10, 1] = 0.0  # 10 % of the cycle without contact first: not a stance start
    with pytest.raises(GaitDataError, match="must start in stance"):
        recorded_swing(dataclasses.replace(g, grf=grf))
