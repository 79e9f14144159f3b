"""The guide-groove transmission dz1/dψ(ψ): unit properties and the docs/MODEL.md §3 design checks.

Design checks, for every shipped gait with the default hydraulics (Table 3.1):

(a) stroke: over the gait's knee range the AB piston stays at least ``STROKE_MARGIN_M`` from
    both ends of its stroke (z2 = z1/2 and z2,max = z1,max/2, so CD follows);
(b) force range: at every sample the reference actuator torque — the inverse-dynamics knee
    torque plus the friction compensation β_eq ψ̇ — lies at least ``TORQUE_MARGIN_NM`` inside
    [F_min, F_max] · dz1/dψ(ψ), F_min/F_max the lowest and highest steady-state force levels.

Measured on ``opensim_subject01`` with ``configs/transmission/default.yaml``: ψ = 110.0°–185.2°,
z1 = 5.05 mm … z1,max - 5.69 mm; torque margin ≥ 23.7 N·m, at t = 0.585 s (late stance,
ψ = 179.9°, -60.6 N·m against a range of -84.3 … +109.9 N·m).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from exo_env.gait import list_shipped_gaits, load_gait
from exo_env.plant import kernel as K
from exo_env.plant.hydraulics import HydraulicParams, force_levels
from exo_env.plant.leg import friction_torque, leg_params_of_gait
from exo_env.plant.trajectory import build_gait_table
from exo_env.plant.transmission import TransmissionParams, transmission, transmission_np

STROKE_MARGIN_M = 2.0e-3  # each end of the stroke
TORQUE_MARGIN_NM = 10.0  # each side of the achievable torque range

SHIPPED = list_shipped_gaits()

# The environment's default transmission is the shipped configuration; the dataclass defaults
# are what `TransmissionParams()` gives a user who builds one in code.
SOURCES = [
    pytest.param("config", id="configs/transmission/default.yaml"),
    pytest.param("dataclass", id="TransmissionParams()"),
]


def _params(source: str) -> TransmissionParams:
    return TransmissionParams.load("default") if source == "config" else TransmissionParams()


def _case(name: str) -> dict:
    gait = load_gait(name)
    leg = leg_params_of_gait(gait)  # the sidecar's leg, relative paths against its folder
    table = build_gait_table(gait, leg).table
    psi = np.pi + table[:, K.G_PHI2] - table[:, K.G_PHI3]
    # friction-compensated actuator torque: M_knee = M_act + M_fric, M_fric = -β_eq ψ̇
    m_act = table[:, K.G_MKNEE] - friction_torque(table[:, K.G_DPHI2], table[:, K.G_DPHI3], leg.to_array())
    return dict(name=name, gait=gait, psi=psi, m_act=m_act)


@pytest.fixture(scope="module", params=SHIPPED)
def gait_case(request):
    return _case(request.param)


def test_there_is_a_shipped_gait() -> None:
    assert "opensim_subject01" in SHIPPED


# ------------------------------------------------------------------------------ design checks
@pytest.mark.parametrize("source", SOURCES)
def test_pistons_stay_inside_their_strokes(gait_case, source: str) -> None:
    hp = HydraulicParams()
    T = _params(source).to_array(hp.stroke_ab_m)
    z1, _ = transmission_np(gait_case["psi"], T)
    low, high = z1.min(), hp.stroke_ab_m - z1.max()
    assert low >= STROKE_MARGIN_M and high >= STROKE_MARGIN_M, (
        f"{gait_case['name']}: margins {low * 1e3:.2f} mm (z1 = 0), {high * 1e3:.2f} mm (z1,max)"
    )
    z2 = 0.5 * z1  # Eq. 3.6
    assert z2.min() >= 0.5 * STROKE_MARGIN_M and hp.stroke_cd_m - z2.max() >= 0.5 * STROKE_MARGIN_M


@pytest.mark.parametrize("source", ["config", "dataclass"])
def test_reference_torque_lies_inside_the_force_range(gait_case, source: str) -> None:
    hp = HydraulicParams()
    levels = force_levels(hp)
    f_min, f_max = levels.forces_n[0], levels.forces_n[-1]
    assert f_min < 0.0 < f_max
    _, ratio = transmission_np(gait_case["psi"], _params(source).to_array(hp.stroke_ab_m))
    m_act = gait_case["m_act"]
    margin = np.minimum(m_act - f_min * ratio, f_max * ratio - m_act)
    k = int(np.argmin(margin))
    assert margin[k] >= TORQUE_MARGIN_NM, (
        f"{gait_case['name']}: margin {margin[k]:.1f} N·m at t = {gait_case['gait'].t[k]:.3f} s, "
        f"psi = {math.degrees(gait_case['psi'][k]):.1f} deg, torque {m_act[k]:.1f} N·m, "
        f"range [{f_min * ratio[k]:.1f}, {f_max * ratio[k]:.1f}] N·m"
    )


def test_the_design_check_can_fail() -> None:
    """The torque check has teeth: a constant low ratio cannot carry the stance torque of the
    gait the transmission was designed on (a lighter walker's gait may not need more)."""
    gait_case = _case("opensim_subject01")
    hp = HydraulicParams()
    levels = force_levels(hp)
    flat = TransmissionParams(ratio_low_m_rad=0.04, ratio_high_m_rad=0.04).to_array(hp.stroke_ab_m)
    _, ratio = transmission_np(gait_case["psi"], flat)
    m_act = gait_case["m_act"]
    margin = np.minimum(m_act - levels.forces_n[0] * ratio, levels.forces_n[-1] * ratio - m_act)
    assert margin.min() < 0.0


# ------------------------------------------------------------------------------ unit properties
PARAMS = TransmissionParams.load("default")
STROKE = HydraulicParams().stroke_ab_m
T_DEFAULT = PARAMS.to_array(STROKE)
PSI_T = math.radians(PARAMS.transition_knee_angle_deg)
WIDTH = math.radians(PARAMS.transition_width_deg)


def test_ratio_is_monotone_increasing() -> None:
    psi = np.radians(np.linspace(60.0, 200.0, 14001))
    _, ratio = transmission_np(psi, T_DEFAULT)
    assert np.all(np.diff(ratio) >= 0.0)
    assert np.all(np.diff(ratio)[np.abs(psi[1:] - PSI_T) < 3 * WIDTH] > 0.0)  # strictly in the step


def test_ratio_equals_low_and_high_values_far_from_the_transition() -> None:
    far = 15.0 * WIDTH  # the logistic tail beyond 15 widths is below e^-15 = 3e-7 of the step
    tol = 3.1e-7 * (PARAMS.ratio_high_m_rad - PARAMS.ratio_low_m_rad)
    for psi in np.linspace(PSI_T - far - math.radians(60.0), PSI_T - far, 7):
        assert transmission(psi, T_DEFAULT)[1] == pytest.approx(PARAMS.ratio_low_m_rad, abs=tol)
    for psi in np.linspace(PSI_T + far, PSI_T + far + math.radians(60.0), 7):
        assert transmission(psi, T_DEFAULT)[1] == pytest.approx(PARAMS.ratio_high_m_rad, abs=tol)
    assert transmission(PSI_T, T_DEFAULT)[1] == pytest.approx(
        0.5 * (PARAMS.ratio_low_m_rad + PARAMS.ratio_high_m_rad), rel=1e-12
    )


@pytest.mark.parametrize(
    "params",
    [
        PARAMS,
        TransmissionParams(
            ratio_low_m_rad=0.03,
            ratio_high_m_rad=0.1,
            transition_knee_angle_deg=150.0,
            transition_width_deg=10.0,
            mid_stroke_knee_angle_deg=140.0,
        ),
    ],
    ids=["default", "wide-step"],
)
def test_z1_is_the_integral_of_the_ratio(params: TransmissionParams) -> None:
    T = params.to_array(STROKE)
    psi_c = math.radians(params.mid_stroke_knee_angle_deg)
    assert transmission(psi_c, T)[0] == pytest.approx(0.5 * STROKE, abs=1e-12)

    def ratio(x: float) -> float:
        return transmission(x, T)[1]

    for deg in (80.0, 110.0, 150.0, 154.0, 156.0, 170.0, 185.0, 200.0):
        psi = math.radians(deg)
        integral, _ = quad(
            ratio,
            psi_c,
            psi,
            epsabs=1e-13,
            epsrel=1e-12,
            limit=200,
            points=[math.radians(params.transition_knee_angle_deg)],
        )
        assert transmission(psi, T)[0] == pytest.approx(0.5 * STROKE + integral, abs=1e-10)


def test_ratio_near_full_extension_is_the_design_value() -> None:
    """Eq. 4.5: 0.09 m/rad where the stance torque peaks, the knee nearly straight."""
    for deg in (175.0, 180.0, 185.0):
        assert transmission(math.radians(deg), T_DEFAULT)[1] == pytest.approx(0.09, abs=1e-4)
    assert transmission(math.radians(165.0), T_DEFAULT)[1] > 0.088  # 97 % of the step done


def test_ratio_is_low_in_deep_flexion() -> None:
    for deg in (100.0, 120.0, 140.0):
        assert transmission(math.radians(deg), T_DEFAULT)[1] < 0.045
