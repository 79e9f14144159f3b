"""Sagittal forward kinematics of subject01.osim and the segment parameters derived from it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml

from exo_env.gait import GaitDataError
from exo_env.gait.cycle import DATA_DIR
from exo_env.gait.kinematics import (
    body_poses,
    coordinates_si,
    right_leg_points,
    validate_against_markers,
)
from exo_env.gait.opensim import OffsetFrame, read_mot, read_osim, read_trc
from exo_env.gait.segments import segment_parameters

TRIAL = DATA_DIR / "opensim-gait10dof18musc"
LEG_YAML = DATA_DIR.parent / "configs" / "leg" / "opensim_subject01.yaml"


@pytest.fixture(scope="module")
def model():
    return read_osim(TRIAL / "subject01.osim")


def rot(angle: float, v) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def coords(**values):
    base = {k: 0.0 for k in ("pelvis_tilt", "pelvis_tx", "pelvis_ty", "hip_flexion_r", "knee_angle_r", "ankle_angle_r")}
    base.update(values)
    return {k: np.array([v]) for k, v in base.items()}


def test_fk_against_hand_computation(model):
    """Joint centres from the numbers of subject01.osim, typed in by hand. The knee angle is a
    knot of both knee splines, so the spline values are the tabulated knot values."""
    tilt, hip_q, knee_q, ankle_q = 0.1, 0.3, -0.174533, 0.2
    pelvis = np.array([0.5, 1.0])
    pts = right_leg_points(
        model,
        coords(
            pelvis_tilt=tilt,
            pelvis_tx=0.5,
            pelvis_ty=1.0,
            hip_flexion_r=hip_q,
            knee_angle_r=knee_q,
            ankle_angle_r=ankle_q,
        ),
        np.zeros(1),
    )
    hip = pelvis + rot(tilt, [-0.0724378, -0.0677247])
    femur = tilt + hip_q
    knee = hip + rot(femur, 1.14724 * np.array([-0.0031, -0.3966]))
    tibia = femur + knee_q
    ankle = knee + rot(tibia, [0.0, -0.425065])
    foot = tibia + ankle_q
    calcn = ankle + rot(foot, [-0.0543288, -0.0467315])
    toe = calcn + rot(foot, [0.183642, -0.00205416])
    heel = calcn + rot(foot, [-0.0204819, 0.0172884])
    for name, expected in (("hip", hip), ("knee", knee), ("ankle", ankle), ("toe", toe)):
        np.testing.assert_allclose(getattr(pts, name)[0], expected, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(pts.markers["R.Heel"][0], heel, atol=1e-9)


def test_fk_matches_markers_within_2cm(model):
    rms = validate_against_markers(
        model, read_mot(TRIAL / "subject01_walk_IK.mot"), read_trc(TRIAL / "subject01_walk.trc")
    )
    # measured: R.Heel 9.6 mm, R.Toe.Tip 6.9 mm
    assert rms["R.Heel"] <= 0.02
    assert rms["R.Toe.Tip"] <= 0.02
    assert min(rms.values()) > 1e-4  # real data never match exactly


def test_fk_detects_a_wrong_frame(model):
    """Mirroring the knee angle (wrong sign convention) must spoil the marker agreement."""
    ik = read_mot(TRIAL / "subject01_walk_IK.mot")
    trc = read_trc(TRIAL / "subject01_walk.trc")
    flipped = dataclasses.replace(ik, columns={**ik.columns, "knee_angle_r": -ik.columns["knee_angle_r"]})
    assert validate_against_markers(model, flipped, trc)["R.Heel"] > 0.05


def test_segment_lengths_over_the_trial(model):
    ik = read_mot(TRIAL / "subject01_walk_IK.mot")
    pts = right_leg_points(model, coordinates_si(model, ik), ik.time)
    thigh = np.linalg.norm(pts.hip - pts.knee, axis=1)
    shank = np.linalg.norm(pts.knee - pts.ankle, axis=1)
    foot = np.linalg.norm(pts.ankle - pts.toe, axis=1)
    assert thigh.mean() == pytest.approx(0.458, abs=0.002)
    assert np.ptp(thigh) > 1e-3  # the knee centre slides along the femur with the angle
    np.testing.assert_allclose(shank, 0.425065, atol=1e-12)
    np.testing.assert_allclose(foot, 0.1382, atol=2e-4)


def test_degrees_converted_only_for_rotations(model):
    ik = read_mot(TRIAL / "subject01_walk_IK.mot")
    si = coordinates_si(model, ik)
    np.testing.assert_allclose(si["knee_angle_r"], np.radians(ik.columns["knee_angle_r"]))
    np.testing.assert_array_equal(si["pelvis_tx"], ik.columns["pelvis_tx"])


def test_missing_coordinate_is_named(model):
    values = coords()
    values.pop("ankle_angle_r")
    with pytest.raises(GaitDataError, match="ankle_angle_r"):
        body_poses(model, values)


def test_non_planar_model_is_rejected(model):
    joint = model.joints["ankle_r"]
    tilted = dataclasses.replace(
        joint, parent=OffsetFrame(joint.parent.body, joint.parent.translation, np.array([0.2, 0.0, 0.0]))
    )
    bad = dataclasses.replace(model, joints={**model.joints, "ankle_r": tilted})
    with pytest.raises(GaitDataError, match="not planar"):
        body_poses(bad, coords())


def test_segment_parameters_by_hand(model):
    p = segment_parameters(model)
    masses = np.array([0.096588021488839201, 1.20735026861049, 0.20920965454482601])
    assert p.foot_mass_kg == pytest.approx(masses.sum())
    assert p.shank_mass_kg == pytest.approx(3.5810008966987099)
    # foot bodies share the talus orientation; positions in the talus frame (ankle at 0)
    calcn = np.array([-0.0543288, -0.0467315])
    toe = calcn + [0.183642, -0.00205416]
    cms = np.array([[0.0, 0.0], calcn + [0.102708, 0.0308124], calcn + toe - calcn + [0.035537, 0.00616248]])
    cm = masses @ cms / masses.sum()
    zeta = -toe / np.linalg.norm(toe)
    eta = np.array([-zeta[1], zeta[0]])
    assert p.foot_length_m == pytest.approx(np.linalg.norm(toe))
    assert p.foot_cm_along_m == pytest.approx((cm - toe) @ zeta)
    assert p.foot_cm_normal_m == pytest.approx((cm - toe) @ eta)
    izz = np.array([0.0011986099999999999, 0.0041774899999999998, 0.00010189])
    inertia = izz.sum() + masses @ np.sum((cms - cm) ** 2, axis=1)
    assert p.foot_inertia_kg_m2 == pytest.approx(inertia)
    assert p.shank_length_m == pytest.approx(0.425065)
    assert p.shank_cm_along_m == pytest.approx(0.425065 - 0.184557)
    assert p.shank_cm_normal_m == pytest.approx(0.0)
    assert p.shank_inertia_kg_m2 == pytest.approx(0.048230099999999998)


def test_shipped_leg_yaml_matches_the_model(model):
    shipped = yaml.safe_load(LEG_YAML.read_text())
    computed = segment_parameters(model).to_dict()
    assert set(shipped) == set(computed)
    for key, value in computed.items():
        assert shipped[key] == pytest.approx(value, rel=1e-5, abs=1e-8), key
    # plausible magnitudes (foot ~2 %, shank ~5 % of 72.6 kg)
    assert 1.0 < shipped["foot_mass_kg"] < 2.0 and 3.0 < shipped["shank_mass_kg"] < 4.5
