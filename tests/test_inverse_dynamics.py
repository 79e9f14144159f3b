"""The project's inverse dynamics against OpenSim's on the shipped trial (docs/MODEL.md §4, §4).

The reference knee torque of the embedded cycle (``build_gait_table(...).table[:, G_MKNEE]``,
the OpenSim subject's foot and shank, the measured GRF) is compared with the knee moment that
OpenSim's inverse-dynamics tool computed for the same trial (``subject01_walk_ID.sto``), over
the trial window the cycle was cut from (``trial_window_s`` in the cycle's JSON).

Sign alignment is checked, not assumed: OpenSim's ``knee_angle_r`` must equal ψ - π (the same
direction of rotation, so its generalised force ``knee_angle_r_moment`` is extension-positive
like ours), and during stance the OpenSim moment must oppose the ground-reaction moment about
the knee, which a flexing GRF moment (negative here) needs from an extension moment.

The remaining stance difference (≈3 N·m) is the knee's moving centre: OpenSim's knee is a
CustomJoint whose tibia origin slides along the femur with the knee angle, so its generalised
force is ``Q = M_K + F_R · ∂r_K/∂q`` (the moment about the knee point plus the work of the joint
reaction F_R, femur on shank, along that slide), while the plant uses M_K. Adding the slide
term, computed here from the model file, closes the stance difference to a fraction of a N·m.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from exo_env.gait import load_gait
from exo_env.gait import processing as proc
from exo_env.gait.build_default import COORDINATES
from exo_env.gait.cycle import DATA_DIR, GAIT_DIR
from exo_env.gait.kinematics import coordinates_si, right_leg_points
from exo_env.gait.opensim import read_mot, read_osim, read_sto
from exo_env.plant import kernel as K
from exo_env.plant.leg import LegParams
from exo_env.plant.trajectory import build_gait_table

NAME = "opensim_subject01"
TRIAL = DATA_DIR / "opensim-gait10dof18musc"
STANCE_N = 20.0  # vertical force above which the foot counts as loaded [N]


@pytest.fixture(scope="module")
def case():
    gait = load_gait(NAME)
    leg = LegParams.load(NAME)
    table = build_gait_table(gait, leg).table
    meta = json.loads((GAIT_DIR / f"{NAME}.json").read_text())
    t_start, t_end = meta["trial_window_s"]
    # the cycle's samples in the trial's time base (the period equals the window length)
    assert t_end - t_start == pytest.approx(gait.period_s, abs=1e-6)
    trial_t = t_start + gait.t
    ident = read_sto(TRIAL / "subject01_walk_ID.sto")
    assert ident.time[0] <= t_start and ident.time[-1] >= t_end
    # OpenSim's moment resampled (cubic spline of its 60 Hz samples) to the cycle's 200 Hz times
    opensim = CubicSpline(ident.time, ident.column("knee_angle_r_moment"))(trial_t)
    return dict(gait=gait, leg=leg, table=table, meta=meta, trial_t=trial_t, opensim=opensim)


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def test_opensim_knee_coordinate_is_psi_minus_pi(case) -> None:
    """Same rotation direction: knee_angle_r (IK) = ψ - π, slope +1, within a degree RMS."""
    gait = case["gait"]
    ik = read_mot(TRIAL / "subject01_walk_IK.mot")
    assert ik.in_degrees
    knee_r = np.radians(CubicSpline(ik.time, ik.column("knee_angle_r"))(case["trial_t"]))
    psi = gait.segment_angles()["psi"]
    slope, _ = np.polyfit(psi - np.pi, knee_r, 1)
    assert slope == pytest.approx(1.0, abs=0.05)
    # the cycle is filtered at 6 Hz and its last 10 % blended; the IK angles are raw
    assert np.degrees(_rms(psi - np.pi - knee_r)) < 1.0


def test_opensim_moment_opposes_the_grf_moment_in_stance(case) -> None:
    """A model-free sign check: in stance the knee moment is mostly the reaction to M_GRF."""
    gait, table = case["gait"], case["table"]
    stance = gait.grf[:, 1] > STANCE_N
    m_grf = table[stance, K.G_MGRF]
    assert np.corrcoef(case["opensim"][stance], -m_grf)[0, 1] > 0.95
    # loading response: the GRF passes behind the knee (flexing, < 0), the knee extends (> 0)
    early = stance & (gait.t < 0.25 * gait.period_s)
    peak = np.argmax(case["opensim"] * early)
    assert case["opensim"][peak] > 20.0 and table[peak, K.G_MGRF] < -20.0


def test_reference_knee_torque_matches_opensim_inverse_dynamics(case) -> None:
    """Correlation >= 0.95 and RMS difference <= 10 % of OpenSim's peak-to-peak moment.

    Measured: r = 0.996, RMS 3.0 N·m = 3.1 % of 97.4 N·m.
    """
    ours = case["table"][:, K.G_MKNEE]
    ref = case["opensim"]
    corr = np.corrcoef(ours, ref)[0, 1]
    rms = _rms(ours - ref)
    span = np.ptp(ref)
    assert span > 50.0  # a real gait moment, not an empty column
    assert corr >= 0.95, f"correlation {corr:.4f}"
    assert rms <= 0.10 * span, f"RMS {rms:.2f} N·m = {rms / span:.1%} of {span:.1f} N·m"
    # the sign is part of the claim: the opposite sign would anti-correlate
    assert np.corrcoef(-ours, ref)[0, 1] < 0


def test_no_time_shift_between_the_cycle_and_the_trial(case) -> None:
    """The window bookkeeping is right: shifting OpenSim's moment by ±5 ms only worsens the RMS."""
    ident = read_sto(TRIAL / "subject01_walk_ID.sto")
    spline = CubicSpline(ident.time, ident.column("knee_angle_r_moment"))
    ours = case["table"][:, K.G_MKNEE]
    rms = {lag: _rms(ours - spline(case["trial_t"] + lag)) for lag in (-0.005, 0.0, 0.005)}
    assert rms[0.0] < rms[-0.005] and rms[0.0] < rms[0.005]


def test_moving_knee_centre_explains_the_stance_difference(case) -> None:
    """Q_OpenSim = M_K + F_R · ∂r_K/∂q: with the slide term the stance RMS drops below 1 N·m."""
    gait, leg, table = case["gait"], case["leg"], case["table"]
    model = read_osim(TRIAL / "subject01.osim")
    ik = read_mot(TRIAL / "subject01_walk_IK.mot")
    si = coordinates_si(model, ik)
    q = proc.lowpass(np.column_stack([si[c] for c in COORDINATES]), 60.0, proc.KINEMATICS_LOWPASS_HZ)
    q = CubicSpline(ik.time, q)(case["trial_t"])
    coords = {c: np.zeros(gait.n_samples) for j in model.joints.values() for c in j.coordinates}
    coords.update(zip(COORDINATES, q.T))

    def knee_point(dq: float) -> np.ndarray:
        shifted = dict(coords, knee_angle_r=coords["knee_angle_r"] + dq)
        return right_leg_points(model, shifted, gait.t).knee

    h = 1e-5
    slide = (knee_point(h) - knee_point(-h)) / (2 * h)  # ∂r_K/∂q in ground [m/rad]
    assert 0.003 < np.linalg.norm(slide, axis=1).min() < np.linalg.norm(slide, axis=1).max() < 0.03

    # joint reaction of the femur on shank + foot: Σ m a_CM - GRF - Σ m g
    ang = gait.segment_angles()

    def cm(origin: np.ndarray, phi: np.ndarray, zeta: float, eta: float) -> np.ndarray:
        c, s = np.cos(phi), np.sin(phi)
        return origin + np.column_stack([c * zeta - s * eta, s * zeta + c * eta])

    cm1 = cm(gait.toe, ang["phi1"], leg.foot_cm_along_m, leg.foot_cm_normal_m)
    cm2 = cm(gait.ankle, ang["phi2"], leg.shank_cm_along_m, leg.shank_cm_normal_m)
    m1, m2 = leg.foot_mass_kg, leg.shank_mass_kg
    gravity = np.array([0.0, -leg.gravity_m_s2])
    reaction = m1 * gait.derivative(cm1, 2) + m2 * gait.derivative(cm2, 2) - gait.grf - (m1 + m2) * gravity
    ours = table[:, K.G_MKNEE]
    q_pred = ours + np.sum(reaction * slide, axis=1)

    stance = gait.grf[:, 1] > STANCE_N
    ref = case["opensim"]
    before, after = _rms(ours[stance] - ref[stance]), _rms(q_pred[stance] - ref[stance])
    assert before > 2.0  # the offset is there without the slide term (measured 3.3 N·m) ...
    assert after < 1.0, f"stance RMS with the slide term {after:.2f} N·m"  # ... and gone with it (0.49)


def test_grf_moment_column_matches_the_raw_force_plate_file(case) -> None:
    """G_MGRF against M = (x_C - x_K) F_y - (y_C - y_K) F_x from the raw grf.mot (right foot).

    The raw force and centre of pressure are linearly resampled to the cycle's times; the cycle
    is in a treadmill frame from which the pelvis drift (``pelvis_drift_removed_m_s``) was
    removed, so the same shift is applied to the raw x_C. Measured: 0.20 N·m RMS, 1.4 N·m max.
    """
    gait, table, meta = case["gait"], case["table"], case["meta"]
    grf = read_mot(TRIAL / "subject01_walk_grf.mot")
    t = case["trial_t"]

    def raw(column: str) -> np.ndarray:
        return np.interp(t, grf.time, grf.column(column))

    fx, fy = raw("ground_force_vx"), raw("ground_force_vy")
    drift = meta["pelvis_drift_removed_m_s"]
    xc = raw("ground_force_px") - drift * (t - t[0])
    yc = raw("ground_force_py")
    knee = gait.knee
    expected = (xc - knee[:, 0]) * fy - (yc - knee[:, 1]) * fx
    error = table[:, K.G_MGRF] - expected
    assert np.ptp(expected) > 50.0
    assert _rms(error) < 1.0, f"RMS {_rms(error):.2f} N·m"
    assert np.max(np.abs(error)) < 3.0
