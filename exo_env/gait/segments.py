"""Foot and shank inertial parameters of an OpenSim model in the project's limb frames.

Limb frames (project conventions): the foot frame has its origin at the toe joint G1 (MTP) and
its zeta axis along phi1, toward the ankle G2; the shank frame has its origin at the ankle G2
and its zeta axis along phi2, toward the knee G3; each eta axis is its zeta axis rotated +90 deg
(counter-clockwise in the sagittal x-up frame). CM offsets (zeta, eta) are in m, inertias J are
about each segment's own CM and the sagittal (z) axis, kg m^2.

The foot is talus + calcaneus + toes, welded together (the model's subtalar and MTP joints are
fixed), so its CM and inertia do not depend on posture; the shank is the tibia body, whose
frame origin is the knee, so its parameters do not depend on posture either. Inertias of
several bodies are combined about the common CM with the parallel-axis theorem.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from exo_env.gait.kinematics import Pose2D, body_poses, joint_centre
from exo_env.gait.opensim import OsimModel

FOOT_BODIES = ("talus_r", "calcn_r", "toes_r")
SHANK_BODIES = ("tibia_r",)


@dataclasses.dataclass(frozen=True)
class SegmentParameters:
    """Foot (1) and shank (2) parameters; field names match ``configs/leg/*.yaml``."""

    foot_mass_kg: float
    shank_mass_kg: float
    foot_length_m: float  # l1: toe joint G1 -> ankle G2
    shank_length_m: float  # l2: ankle G2 -> knee G3
    foot_inertia_kg_m2: float  # J1 about CM1, sagittal axis
    shank_inertia_kg_m2: float  # J2 about CM2, sagittal axis
    foot_cm_along_m: float  # zeta_cm1
    foot_cm_normal_m: float  # eta_cm1
    shank_cm_along_m: float  # zeta_cm2
    shank_cm_normal_m: float  # eta_cm2

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)


def _combined(model: OsimModel, poses: dict[str, Pose2D], bodies: tuple[str, ...]) -> tuple[float, np.ndarray, float]:
    """Total mass, kg; CM (2,) in ground, m; sagittal inertia about that CM, kg m^2."""
    masses = np.array([model.bodies[b].mass for b in bodies])
    centres = np.array([poses[b].point(model.bodies[b].mass_center)[0] for b in bodies])
    mass = float(masses.sum())
    cm = (masses[:, None] * centres).sum(axis=0) / mass
    # Izz of each body about its own CM (inertia order Ixx Iyy Izz Ixy Ixz Iyz), plus m d^2
    izz = np.array([model.bodies[b].inertia[2] for b in bodies])
    inertia = float(np.sum(izz + masses * np.sum((centres - cm) ** 2, axis=1)))
    return mass, cm, inertia


def _limb_coordinates(origin: np.ndarray, toward: np.ndarray, point: np.ndarray) -> tuple[float, float, float]:
    """(length |toward - origin|, zeta, eta) of ``point`` in the limb frame at ``origin``."""
    axis = toward - origin
    length = float(np.hypot(*axis))
    zeta_dir = axis / length
    eta_dir = np.array([-zeta_dir[1], zeta_dir[0]])  # zeta rotated +90 deg
    rel = point - origin
    return length, float(rel @ zeta_dir), float(rel @ eta_dir)


def segment_parameters(
    model: OsimModel, shank_length_m: float | None = None, posture: dict[str, float] | None = None
) -> SegmentParameters:
    """Foot and shank parameters of the right leg of ``model`` at ``posture`` (coordinate
    values, default all zero = neutral). ``shank_length_m`` overrides the knee-ankle distance
    (e.g. with its mean over a gait cycle when the knee centre moves along the tibia)."""
    coords = {name: 0.0 for joint in model.joints.values() for name in joint.coordinates}
    coords.update(posture or {})
    poses = body_poses(model, {k: np.array([v]) for k, v in coords.items()})
    knee = joint_centre(model, poses, "tibia_r")[0]
    ankle = joint_centre(model, poses, "talus_r")[0]
    toe = joint_centre(model, poses, "toes_r")[0]
    foot_mass, foot_cm, foot_j = _combined(model, poses, FOOT_BODIES)
    shank_mass, shank_cm, shank_j = _combined(model, poses, SHANK_BODIES)
    foot_length, foot_zeta, foot_eta = _limb_coordinates(toe, ankle, foot_cm)
    shank_len, shank_zeta, shank_eta = _limb_coordinates(ankle, knee, shank_cm)
    return SegmentParameters(
        foot_mass_kg=foot_mass,
        shank_mass_kg=shank_mass,
        foot_length_m=foot_length,
        shank_length_m=float(shank_length_m) if shank_length_m is not None else shank_len,
        foot_inertia_kg_m2=foot_j,
        shank_inertia_kg_m2=shank_j,
        foot_cm_along_m=foot_zeta,
        foot_cm_normal_m=foot_eta,
        shank_cm_along_m=shank_zeta,
        shank_cm_normal_m=shank_eta,
    )
