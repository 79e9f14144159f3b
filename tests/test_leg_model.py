"""Leg model against an independent symbolic Lagrangian, analytic limits and parameter checks."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
import yaml

from exo_env.params import ConfigError
from exo_env.plant import leg
from exo_env.plant.leg import LEG_ARRAY_FIELDS, LegParams

RNG = np.random.default_rng(20240611)


# ---- independent symbolic derivation ------------------------------------------------------------


def _symbolic_model():
    """Euler-Lagrange equations of foot + shank hanging from a prescribed knee path (sympy)."""
    t = sp.symbols("t")
    names = "m1 m2 l1 l2 J1 J2 z1 e1 z2 e2 g"
    m1, m2, l1, l2, J1, J2, z1, e1, z2, e2, g = sp.symbols(names, real=True)
    cz, ce, fx, fy, m_knee, m_ankle = sp.symbols("cz ce fx fy m_knee m_ankle", real=True)
    p1, p2, xk, yk = (sp.Function(n)(t) for n in ("p1", "p2", "xk", "yk"))

    def unit(a):
        return sp.Matrix([sp.cos(a), sp.sin(a)])

    def rot(a):
        return sp.Matrix([[sp.cos(a), -sp.sin(a)], [sp.sin(a), sp.cos(a)]])

    knee = sp.Matrix([xk, yk])
    ankle = knee - l2 * unit(p2)
    toe = ankle - l1 * unit(p1)
    cm1 = toe + rot(p1) * sp.Matrix([z1, e1])
    cm2 = ankle + rot(p2) * sp.Matrix([z2, e2])
    v1, v2 = cm1.diff(t), cm2.diff(t)
    kinetic = (m1 * v1.dot(v1) + m2 * v2.dot(v2) + J1 * p1.diff(t) ** 2 + J2 * p2.diff(t) ** 2) / 2
    potential = g * (m1 * cm1[1] + m2 * cm2[1])
    lagrangian = kinetic - potential
    el = [sp.diff(sp.diff(lagrangian, q.diff(t)), t) - sp.diff(lagrangian, q) for q in (p1, p2)]

    # Virtual work: ground force at a foot-fixed point C, ankle torque on the foot relative to
    # the shank, knee torque in +psi = pi + phi2 - phi3 (thigh prescribed, so d psi = d phi2).
    contact = toe + rot(p1) * sp.Matrix([cz, ce])
    force = sp.Matrix([fx, fy])
    psi_rel_ankle = p1 - p2
    q_gen = [
        force.dot(contact.diff(q)) + m_ankle * psi_rel_ankle.diff(q) + m_knee * (sp.pi + p2).diff(q) for q in (p1, p2)
    ]

    # Replace time functions by plain symbols (highest derivatives first).
    s = sp.symbols("p1 p2 dp1 dp2 ddp1 ddp2 xk yk dxk dyk ddxk ddyk", real=True)
    subs = [
        (p1.diff(t, 2), s[4]),
        (p2.diff(t, 2), s[5]),
        (xk.diff(t, 2), s[10]),
        (yk.diff(t, 2), s[11]),
        (p1.diff(t), s[2]),
        (p2.diff(t), s[3]),
        (xk.diff(t), s[8]),
        (yk.diff(t), s[9]),
        (p1, s[0]),
        (p2, s[1]),
        (xk, s[6]),
        (yk, s[7]),
    ]
    el = sp.Matrix([e.subs(subs) for e in el])
    q_gen = sp.Matrix([q.subs(subs) for q in q_gen])
    mass = el.jacobian([s[4], s[5]])
    bias = -el.subs({s[4]: 0, s[5]: 0})  # M q_dd = b + Q  =>  b = -EL(q_dd = 0)
    params = (m1, m2, l1, l2, J1, J2, z1, e1, z2, e2, g)
    args = (*s, *params)
    contact_xy = contact.subs(subs)
    return {
        "mass": sp.lambdify(args, mass, "numpy"),
        "bias": sp.lambdify(args, bias, "numpy"),
        "q_gen": sp.lambdify((*args, cz, ce, fx, fy, m_knee, m_ankle), q_gen, "numpy"),
        "contact": sp.lambdify((*args, cz, ce), contact_xy, "numpy"),
    }


@pytest.fixture(scope="module")
def sym():
    return _symbolic_model()


def _random_params() -> np.ndarray:
    """A random but physical parameter array in LEG_ARRAY_FIELDS order (beta unused here)."""
    l1, l2 = RNG.uniform(0.1, 0.3), RNG.uniform(0.3, 0.5)
    return np.array(
        [
            RNG.uniform(0.5, 3.0),
            RNG.uniform(2.0, 6.0),
            l1,
            l2,
            RNG.uniform(0.002, 0.02),
            RNG.uniform(0.02, 0.1),
            RNG.uniform(0.0, l1),
            RNG.uniform(-0.05, 0.05),
            RNG.uniform(0.0, l2),
            RNG.uniform(-0.05, 0.05),
            1.0,
            RNG.uniform(5.0, 15.0),
        ]
    )


def _random_state() -> np.ndarray:
    """p1 p2 dp1 dp2 ddp1 ddp2 xk yk dxk dyk ddxk ddyk."""
    return np.concatenate(
        [
            RNG.uniform(-np.pi, np.pi, 2),
            RNG.uniform(-10, 10, 2),
            RNG.uniform(-50, 50, 2),
            RNG.uniform(-1, 1, 2),
            RNG.uniform(-2, 2, 2),
            RNG.uniform(-30, 30, 2),
        ]
    )


def _sym_params(P: np.ndarray) -> list[float]:
    idx = [LEG_ARRAY_FIELDS.index(n) for n in (*LEG_ARRAY_FIELDS[:10], "gravity_m_s2")]
    return [P[i] for i in idx]


def test_full_and_reduced_dynamics_match_symbolic_lagrangian(sym):
    for _ in range(50):
        P, x = _random_params(), _random_state()
        args = (*x, *_sym_params(P))
        mass_ref = np.asarray(sym["mass"](*args), dtype=float)
        bias_ref = np.asarray(sym["bias"](*args), dtype=float).ravel()
        p1, p2, dp1, dp2, ddp1, ddp2, _, _, _, _, ddxk, ddyk = x
        m11, m12, m22, b1, b2 = leg.full_dynamics(p1, dp1, p2, dp2, ddxk, ddyk, P)
        scale = np.max(np.abs(bias_ref)) + np.max(np.abs(mass_ref))
        np.testing.assert_allclose([[m11, m12], [m12, m22]], mass_ref, rtol=1e-9, atol=1e-12 * scale)
        np.testing.assert_allclose([b1, b2], bias_ref, rtol=1e-9, atol=1e-12 * scale)
        # Reduced (row-sum) equation with phi1_dd prescribed.
        j_eff, m_passive = leg.shank_dynamics(p1, dp1, ddp1, p2, dp2, ddxk, ddyk, P)
        np.testing.assert_allclose(j_eff, mass_ref[0, 1] + mass_ref[1, 1], rtol=1e-9)
        passive_ref = bias_ref.sum() - (mass_ref[0, 0] + mass_ref[1, 0]) * ddp1
        np.testing.assert_allclose(m_passive, passive_ref, rtol=1e-9, atol=1e-12 * scale)
        # The symbolic equations do not depend on the knee velocity (only its acceleration).
        alt = np.array(args)
        alt[8:10] += 3.0
        bias_alt = np.asarray(sym["bias"](*alt), dtype=float).ravel()
        np.testing.assert_allclose(bias_alt, bias_ref, rtol=1e-9)


def test_generalised_forces_of_knee_ankle_and_ground(sym):
    """Row sum of the virtual-work forces = +M_knee + M_GRF (ankle torque cancels)."""
    for _ in range(50):
        P, x = _random_params(), _random_state()
        cz, ce = RNG.uniform(-0.1, 0.3), RNG.uniform(-0.1, 0.1)
        fx, fy = RNG.uniform(-300, 300), RNG.uniform(0, 900)
        m_knee, m_ankle = RNG.normal(0, 40), RNG.normal(0, 80)
        args = (*x, *_sym_params(P))
        q = np.asarray(sym["q_gen"](*args, cz, ce, fx, fy, m_knee, m_ankle), dtype=float).ravel()
        xc, yc = np.asarray(sym["contact"](*args, cz, ce), dtype=float).ravel()
        m_grf = leg.knee_moment_of_grf(xc, yc, x[6], x[7], fx, fy)
        np.testing.assert_allclose(q.sum(), m_knee + m_grf, rtol=1e-9, atol=1e-9)
        # Ankle-torque-free, ground-free: the knee torque acts on phi2 with a + sign only.
        q_knee = np.asarray(sym["q_gen"](*args, cz, ce, 0.0, 0.0, m_knee, 0.0), dtype=float).ravel()
        np.testing.assert_allclose(q_knee, [0.0, m_knee], atol=1e-12)


# ---- kinematics ---------------------------------------------------------------------------------


def test_chain_points_and_velocities():
    P = LegParams().to_array()
    t = np.linspace(0.0, 1.0, 2001)
    xk, yk = 0.1 * np.sin(3 * t), 0.9 + 0.05 * np.cos(5 * t)
    phi1, phi2 = np.pi - 0.4 * np.sin(4 * t), np.pi / 2 + 0.6 * np.sin(2 * t)
    ax, ay, tx, ty = leg.chain_points_np(xk, yk, phi1, phi2, P)
    np.testing.assert_allclose(np.hypot(xk - ax, yk - ay), P[3], rtol=1e-12)
    np.testing.assert_allclose(np.hypot(ax - tx, ay - ty), P[2], rtol=1e-12)
    wrap = lambda a: np.arctan2(np.sin(a), np.cos(a))  # noqa: E731
    np.testing.assert_allclose(np.arctan2(yk - ay, xk - ax), wrap(phi2), atol=1e-12)
    np.testing.assert_allclose(np.arctan2(ay - ty, ax - tx), wrap(phi1), atol=1e-12)
    # Standing straight with the foot horizontal: ankle below the knee, toe in front of the ankle.
    ax0, ay0, tx0, ty0 = leg.chain_points(0.0, 1.0, np.pi, np.pi / 2, P)
    np.testing.assert_allclose([ax0, ay0, tx0, ty0], [0.0, 1.0 - P[3], P[2], 1.0 - P[3]], atol=1e-15)
    vel = leg.chain_velocities_np(
        np.gradient(xk, t),
        np.gradient(yk, t),
        phi1,
        np.gradient(phi1, t),
        phi2,
        np.gradient(phi2, t),
        P,
    )
    for v, pos in zip(vel, (ax, ay, tx, ty)):
        np.testing.assert_allclose(v[5:-5], np.gradient(pos, t)[5:-5], atol=1e-5)
    # Scalar kernels agree with the vectorised ones.
    k = 777
    scalar = leg.chain_velocities(1.0, -2.0, phi1[k], 3.0, phi2[k], -4.0, P)
    vector = leg.chain_velocities_np(1.0, -2.0, phi1[k], 3.0, phi2[k], -4.0, P)
    np.testing.assert_allclose(scalar, vector, rtol=1e-15)


def test_grf_moment_is_cross_product_and_vanishes_through_knee():
    xk, yk = RNG.normal(size=20), RNG.normal(size=20)
    f = RNG.normal(size=(20, 2)) * 300
    lam = RNG.uniform(-2, 2, 20)
    xc, yc = xk + lam * f[:, 0], yk + lam * f[:, 1]  # points on the line of action through K
    through = leg.knee_moment_of_grf(xc, yc, xk, yk, f[:, 0], f[:, 1])
    assert np.all(np.abs(through) < 1e-9)
    xc, yc = RNG.normal(size=20), RNG.normal(size=20)
    ref = np.cross(np.c_[xc - xk, yc - yk, np.zeros(20)], np.c_[f, np.zeros(20)])[:, 2]
    m_grf = leg.knee_moment_of_grf(xc, yc, xk, yk, f[:, 0], f[:, 1])
    np.testing.assert_allclose(m_grf, ref, rtol=1e-12)
    # An upward ground force in front of the knee extends it (+psi, M_GRF > 0).
    assert leg.knee_moment_of_grf(0.1, 0.0, 0.0, 0.5, 0.0, 700.0) > 0


def test_friction_opposes_knee_velocity():
    P = LegParams(knee_friction_nms=2.5).to_array()
    assert leg.friction_torque(1.0, 0.2, P) == pytest.approx(-2.5 * 0.8)
    assert leg.friction_torque(0.3, 0.3, P) == 0.0


def test_gravity_restores_a_hanging_shank():
    P = LegParams().to_array()
    eq = leg.hanging_equilibrium(np.pi, P)
    for d in (-0.2, 0.2):
        _, m_passive = leg.shank_dynamics(np.pi, 0.0, 0.0, eq + d, 0.0, 0.0, 0.0, P)
        assert np.sign(m_passive) == -np.sign(d)


def test_linear_knee_gain_is_inverse_effective_inertia():
    p = LegParams()
    phi1, phi2 = np.array([np.pi, 2.6]), np.array([np.pi / 2, 1.2])
    j_eff, _ = leg.shank_dynamics_np(phi1, 0, 0, phi2, 0, 0, 0, p)
    np.testing.assert_allclose(leg.linear_knee_gain(phi1, phi2, p), 1.0 / j_eff, rtol=1e-14)
    # Hand value at standing, foot horizontal: J2 + m2 d2^2 + m1 l2^2 + m1 l2 eta1.
    m1, m2, l1, l2, J1, J2, z1, e1, z2, e2 = (getattr(p, f) for f in LEG_ARRAY_FIELDS[:10])
    hand = J2 + m2 * ((l2 - z2) ** 2 + e2**2) + m1 * l2**2 + m1 * l2 * e1
    assert leg.linear_knee_gain(np.pi, np.pi / 2, p) == pytest.approx(1.0 / hand, rel=1e-12)


# ---- parameters ---------------------------------------------------------------------------------


def test_defaults_are_mirrored_thesis_table_and_config_matches():
    p = LegParams()
    assert (p.foot_cm_normal_m, p.shank_cm_normal_m) == (0.032, 0.0206)  # thesis: -0.032, -0.0206
    assert LegParams.load("thesis_humod") == p
    assert p.to_array().dtype == np.float64 and p.to_array().shape == (len(LEG_ARRAY_FIELDS),)
    assert list(p.to_array()) == [getattr(p, f) for f in LEG_ARRAY_FIELDS]


def test_bad_parameters_raise_config_error_naming_key(tmp_path):
    with pytest.raises(ConfigError, match="shank_mass_kg"):
        LegParams(shank_mass_kg=-1.0)
    with pytest.raises(ConfigError, match="foot_length_m"):
        LegParams.from_mapping({"foot_length_m": 1.5})
    with pytest.raises(ConfigError, match="foot_cm_along_m"):
        LegParams(foot_cm_along_m=-0.9, foot_length_m=0.3)  # foot CM 1.2 m from the ankle
    base = {k: v for k, v in LegParams().to_dict().items() if k in LEG_ARRAY_FIELDS[:10]}
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**base, "shin_mass_kg": 3.0}))
    with pytest.raises(ConfigError, match="shin_mass_kg") as err:
        LegParams.load(bad)
    assert "bad.yaml" in str(err.value)
    neg = tmp_path / "neg.yaml"
    neg.write_text(yaml.safe_dump({**base, "foot_mass_kg": -0.5}))
    with pytest.raises(ConfigError, match="foot_mass_kg"):
        LegParams.load(neg)
    short = tmp_path / "short.yaml"
    short.write_text(yaml.safe_dump({k: v for k, v in base.items() if k != "shank_inertia_kg_m2"}))
    with pytest.raises(ConfigError, match="shank_inertia_kg_m2"):
        LegParams.load(short)
    with pytest.raises(ConfigError, match="not found"):
        LegParams.load("no_such_subject")


def test_subject_file_without_friction_and_gravity_takes_defaults(tmp_path):
    data = {k: v for k, v in LegParams().to_dict().items() if k in LEG_ARRAY_FIELDS[:10]}
    data["shank_mass_kg"] = 3.1
    path = tmp_path / "subj.yaml"
    path.write_text(yaml.safe_dump(data))
    p = LegParams.load(path)
    assert (p.shank_mass_kg, p.knee_friction_nms, p.gravity_m_s2) == (3.1, 1.0, 9.81)
