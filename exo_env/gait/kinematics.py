"""Planar (sagittal) forward kinematics of an OpenSim model's right leg.

The chain ground -> pelvis -> femur_r -> tibia_r -> talus_r -> calcn_r -> toes_r is evaluated in
OpenSim's ground frame (x forward, y up; rotations about z, counter-clockwise seen from the
subject's right), which is the project's sagittal frame for the right leg. Per joint:

- the parent offset frame F is fixed to the parent body (translation, orientation);
- the joint maps F to the mobilized frame M: a PinJoint rotates by its coordinate about z; a
  WeldJoint is the identity; a CustomJoint rotates by the sum of its z-rotation functions and
  translates by its translation functions along axes expressed in F (for the knee these are the
  spline functions of knee_angle_r, scaled to the subject);
- M coincides with the child offset frame, which is fixed to the child body.

The joint centre of a joint is the origin of its child frame: hip = femur origin, knee = tibia
origin (which moves along the femur with the knee angle), ankle = talus origin, toe (MTP) =
toes origin. Out-of-plane offsets (z) do not affect x and y; a joint that rotates about x or y
makes the model non-planar and is rejected.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from exo_env.gait.cycle import GaitDataError
from exo_env.gait.opensim import Joint, MarkerData, OffsetFrame, OsimModel, TableData

RIGHT_LEG_BODIES = ("pelvis", "femur_r", "tibia_r", "talus_r", "calcn_r", "toes_r")
RIGHT_LEG_JOINTS = {"hip": "femur_r", "knee": "tibia_r", "ankle": "talus_r", "toe": "toes_r"}
VALIDATION_MARKERS = ("R.Heel", "R.Toe.Tip")


@dataclasses.dataclass(frozen=True)
class Pose2D:
    """Planar poses of a body over time: ``origin`` (n, 2), m, and ``angle`` (n,), rad."""

    origin: np.ndarray
    angle: np.ndarray

    def point(self, local: np.ndarray) -> np.ndarray:
        """Ground positions (n, 2) of a point with body-frame coordinates ``local`` (x, y[, z])."""
        c, s = np.cos(self.angle), np.sin(self.angle)
        x, y = float(local[0]), float(local[1])
        return self.origin + np.column_stack([c * x - s * y, s * x + c * y])

    def compose(self, translation: np.ndarray, angle: np.ndarray | float) -> Pose2D:
        """This pose followed by a body-fixed translation and rotation."""
        return Pose2D(self.point(translation), self.angle + angle)


def _planar_offset(model: OsimModel, joint: Joint, frame: OffsetFrame) -> tuple[np.ndarray, float]:
    if abs(frame.orientation[0]) > 1e-9 or abs(frame.orientation[1]) > 1e-9:
        raise GaitDataError(
            f"{model.path}: joint '{joint.name}' has an offset frame rotated out of the "
            "sagittal plane (x/y orientation); the model is not planar"
        )
    return frame.translation[:2], float(frame.orientation[2])


def _joint_motion(
    model: OsimModel, joint: Joint, coords: Mapping[str, np.ndarray], n: int
) -> tuple[np.ndarray, np.ndarray]:
    """Translation (n, 2) in F and rotation angle (n,) of M relative to F."""
    translation = np.zeros((n, 2))
    angle = np.zeros(n)
    if joint.kind == "WeldJoint":
        return translation, angle
    if joint.kind == "PinJoint":
        (name,) = joint.coordinates
        return translation, _coordinate(model, coords, name, n)
    if joint.kind != "CustomJoint":
        raise GaitDataError(f"{model.path}: joint '{joint.name}': type {joint.kind} not supported")
    for axis in joint.axes:
        if len(axis.coordinates) > 1:
            raise GaitDataError(
                f"{model.path}: joint '{joint.name}' axis '{axis.name}' couples several coordinates; not supported"
            )
        q = _coordinate(model, coords, axis.coordinates[0], n) if axis.coordinates else np.zeros(n)
        value = axis.function(q)
        if axis.kind == "rotation":
            if np.any(value != 0) and (abs(axis.axis[0]) > 1e-12 or abs(axis.axis[1]) > 1e-12):
                raise GaitDataError(
                    f"{model.path}: joint '{joint.name}' rotates about a non-z axis "
                    f"({axis.name}); the model is not planar"
                )
            angle = angle + value * axis.axis[2]
        else:
            translation = translation + np.outer(value, axis.axis[:2])
    return translation, angle


def _coordinate(model: OsimModel, coords: Mapping[str, np.ndarray], name: str, n: int) -> np.ndarray:
    if name not in coords:
        raise GaitDataError(f"{model.path}: no values given for coordinate '{name}'")
    q = np.asarray(coords[name], dtype=float)
    return np.broadcast_to(q, (n,)) if q.ndim == 0 else q


def body_poses(
    model: OsimModel, coords: Mapping[str, np.ndarray], bodies: tuple[str, ...] = RIGHT_LEG_BODIES
) -> dict[str, Pose2D]:
    """Ground poses of ``bodies`` (a chain from the ground, each the child of the previous or of
    an earlier one) for coordinate values ``coords`` (rad for rotations, m for translations;
    arrays of one length n, or scalars)."""
    sizes = {np.size(v) for v in coords.values() if np.ndim(v) > 0}
    if len(sizes) > 1:
        raise ValueError(f"coordinate arrays have different lengths: {sorted(sizes)}")
    n = sizes.pop() if sizes else 1
    poses = {"ground": Pose2D(np.zeros((n, 2)), np.zeros(n))}
    for body in bodies:
        joint = model.joint_to_child(body)
        if joint.parent.body not in poses:
            raise GaitDataError(
                f"{model.path}: body '{body}' hangs from '{joint.parent.body}', which is not earlier in the chain"
            )
        p_trans, p_angle = _planar_offset(model, joint, joint.parent)
        c_trans, c_angle = _planar_offset(model, joint, joint.child)
        frame_f = poses[joint.parent.body].compose(p_trans, p_angle)
        m_trans, m_angle = _joint_motion(model, joint, coords, n)
        frame_m = Pose2D(_apply(frame_f, m_trans), frame_f.angle + m_angle)
        # child body frame B: M = B o (c_trans, c_angle)  =>  B = M o inverse(c_trans, c_angle)
        angle_b = frame_m.angle - c_angle
        cb, sb = np.cos(angle_b), np.sin(angle_b)
        origin_b = frame_m.origin - np.column_stack(
            [cb * c_trans[0] - sb * c_trans[1], sb * c_trans[0] + cb * c_trans[1]]
        )
        poses[body] = Pose2D(origin_b, angle_b)
    return poses


def _apply(frame: Pose2D, local: np.ndarray) -> np.ndarray:
    """Ground positions of per-sample local offsets ``local`` (n, 2) in ``frame``."""
    c, s = np.cos(frame.angle), np.sin(frame.angle)
    return frame.origin + np.column_stack([c * local[:, 0] - s * local[:, 1], s * local[:, 0] + c * local[:, 1]])


def joint_centre(model: OsimModel, poses: Mapping[str, Pose2D], child_body: str) -> np.ndarray:
    """Ground position (n, 2) of the joint whose child is ``child_body`` (child-frame origin)."""
    joint = model.joint_to_child(child_body)
    return poses[child_body].point(joint.child.translation)


def coordinates_si(model: OsimModel, table: TableData) -> dict[str, np.ndarray]:
    """Coordinate columns of an IK table in SI units: degrees -> rad for rotational
    coordinates (those of PinJoints and of CustomJoint rotation axes) if ``inDegrees``."""
    rotational = set()
    for joint in model.joints.values():
        if joint.kind == "PinJoint":
            rotational.update(joint.coordinates)
        for axis in joint.axes:
            if axis.kind == "rotation":
                rotational.update(axis.coordinates)
    out = {}
    for name, values in table.columns.items():
        scale = np.pi / 180.0 if (table.in_degrees and name in rotational) else 1.0
        out[name] = values * scale
    return out


@dataclasses.dataclass(frozen=True)
class LegPoints:
    """Right-leg points over time, each (n, 2) in m: joint centres and validation markers."""

    t: np.ndarray
    hip: np.ndarray
    knee: np.ndarray
    ankle: np.ndarray
    toe: np.ndarray
    markers: dict[str, np.ndarray]


def right_leg_points(
    model: OsimModel, coords: Mapping[str, np.ndarray], t: np.ndarray, markers: tuple[str, ...] = VALIDATION_MARKERS
) -> LegPoints:
    """Hip, knee, ankle and toe (MTP) joint centres and the model markers ``markers`` (located
    by the model's MarkerSet on their bodies) for coordinates in SI units."""
    poses = body_poses(model, coords)
    joints = {k: joint_centre(model, poses, body) for k, body in RIGHT_LEG_JOINTS.items()}
    points = {}
    for name in markers:
        marker = model.marker(name)
        if marker.body not in poses:
            raise GaitDataError(f"{model.path}: marker '{name}' is on body '{marker.body}', not on the right leg")
        points[name] = poses[marker.body].point(marker.location)
    return LegPoints(t=np.asarray(t, dtype=float), markers=points, **joints)


def validate_against_markers(
    model: OsimModel, ik: TableData, markers: MarkerData, names: tuple[str, ...] = VALIDATION_MARKERS
) -> dict[str, float]:
    """RMS sagittal distance, m, between the model markers ``names`` placed by forward
    kinematics of the (unfiltered) IK coordinates and the measured markers of the trial."""
    points = right_leg_points(model, coordinates_si(model, ik), ik.time, markers=names)
    return {name: marker_rms(points.markers[name], ik.time, markers, name) for name in names}


def marker_rms(points: np.ndarray, t_points: np.ndarray, data: MarkerData, name: str) -> float:
    """RMS sagittal (x, y) distance, m, between model points (n, 2) at ``t_points`` and the
    measured marker ``name``. Frames are paired by nearest time (within half a frame), which
    tolerates the rounded Time column of .trc files."""
    if name not in data.markers:
        raise GaitDataError(f"{data.path}: no marker '{name}'")
    measured = data.markers[name][:, :2]
    index = np.clip(np.searchsorted(t_points, data.time), 1, len(t_points) - 1)
    nearest = np.where(np.abs(t_points[index - 1] - data.time) <= np.abs(t_points[index] - data.time), index - 1, index)
    matched = np.abs(t_points[nearest] - data.time) <= 0.5 / data.rate_hz
    if not np.any(matched):
        raise GaitDataError(f"{data.path}: no marker frame matches the model time base")
    error = points[nearest[matched]] - measured[matched]
    valid = np.all(np.isfinite(error), axis=1)
    return float(np.sqrt(np.mean(np.sum(error[valid] ** 2, axis=1))))
