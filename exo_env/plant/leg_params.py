"""Leg parameters (foot and shank segment constants) and the leg of a gait cycle.

Kept apart from the compiled dynamics (:mod:`exo_env.plant.leg`, which re-exports everything
here) so that reading and checking a gait or a leg file (``exo gait check``, ``exo gait list``)
does not load numba.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.params import ConfigError, ParamGroup, as_array, config_path, load_yaml_mapping, param

__all__ = ["DEFAULT_GAIT_LEG", "LEG_ARRAY_FIELDS", "LegParams", "leg_params_of_gait", "resolve_gait_leg"]

# Segment keys a subject file must provide (friction and gravity have defaults).
_SEGMENT_KEYS = (
    "foot_mass_kg",
    "shank_mass_kg",
    "foot_length_m",
    "shank_length_m",
    "foot_inertia_kg_m2",
    "shank_inertia_kg_m2",
    "foot_cm_along_m",
    "foot_cm_normal_m",
    "shank_cm_along_m",
    "shank_cm_normal_m",
)


@dataclasses.dataclass(frozen=True)
class LegParams(ParamGroup):
    """Segment constants of foot and shank.

    Defaults: the thesis's HuMoD subject (Table 3.4) mirrored into the project frame, i.e. the
    normal CM offsets change sign (eta -> -eta): eta_CM1 = +0.032 m (foot CM below the
    toe->ankle line), eta_CM2 = +0.0206 m (shank CM behind the ankle->knee line).
    """

    foot_mass_kg: float = param(1.0058, unit="kg", doc="m1: foot mass", low=0.0, high=10.0, low_open=True)
    shank_mass_kg: float = param(4.0370, unit="kg", doc="m2: shank mass", low=0.0, high=20.0, low_open=True)
    foot_length_m: float = param(
        0.1607, unit="m", doc="l1: toe joint G1 to ankle G2", low=0.02, high=1.0, low_open=True
    )
    shank_length_m: float = param(0.4344, unit="m", doc="l2: ankle G2 to knee G3", low=0.02, high=1.0, low_open=True)
    foot_inertia_kg_m2: float = param(
        0.006, unit="kg m^2", doc="J1: foot inertia about its CM", low=0.0, high=1.0, low_open=True
    )
    shank_inertia_kg_m2: float = param(
        0.0582,
        unit="kg m^2",
        doc="J2: shank inertia about its CM",
        low=0.0,
        high=1.0,
        low_open=True,
    )
    foot_cm_along_m: float = param(0.0607, unit="m", doc="zeta_CM1: foot CM from G1 along G1->G2", low=-1.0, high=1.0)
    foot_cm_normal_m: float = param(
        0.032,
        unit="m",
        doc="eta_CM1: foot CM offset along the zeta axis rotated +90 deg",
        low=-0.3,
        high=0.3,
    )
    shank_cm_along_m: float = param(0.253, unit="m", doc="zeta_CM2: shank CM from G2 along G2->G3", low=-1.0, high=1.0)
    shank_cm_normal_m: float = param(
        0.0206,
        unit="m",
        doc="eta_CM2: shank CM offset along the zeta axis rotated +90 deg",
        low=-0.3,
        high=0.3,
    )
    knee_friction_nms: float = param(
        1.0, unit="N m s", doc="beta_eq: equivalent viscous knee friction", low=0.0, high=100.0
    )
    gravity_m_s2: float = param(9.81, unit="m/s^2", doc="g: gravitational acceleration", low=0.0, high=30.0)

    def __post_init__(self) -> None:
        super().__post_init__()
        # J_eff = M12 + M22 >= J2 + m2 d2^2 + m1 l2 (l2 - d1) stays positive if the foot CM is
        # closer to the ankle than the knee is (true of any real foot).
        d1 = float(np.hypot(self.foot_length_m - self.foot_cm_along_m, self.foot_cm_normal_m))
        if d1 >= self.shank_length_m:
            raise ConfigError(
                f"{type(self).__name__}: 'foot_cm_along_m'/'foot_cm_normal_m' put the foot CM "
                f"{d1:.3f} m from the ankle, not less than "
                f"'shank_length_m' = {self.shank_length_m} m"
            )

    @classmethod
    def load(cls, name_or_path: str | Path) -> LegParams:
        """Load ``configs/leg/NAME.yaml`` (or a YAML path); the ten segment keys are required."""
        path = config_path("leg", name_or_path, "leg")
        data = load_yaml_mapping(path)
        missing = [k for k in _SEGMENT_KEYS if k not in data]
        if missing:
            raise ConfigError(f"{path}: missing key(s) {', '.join(repr(k) for k in missing)}")
        return cls.from_mapping(data, source=str(path))

    def to_array(self) -> np.ndarray:
        """The float64 parameter array ``P`` of the compiled kernels (order LEG_ARRAY_FIELDS)."""
        return as_array(self, LEG_ARRAY_FIELDS)


# The leg of a gait whose sidecar names none: the thesis's HuMoD subject (its segment lengths
# and inertias are those the thesis's plant was built with).
DEFAULT_GAIT_LEG = "thesis_humod"


def resolve_gait_leg(cycle: Any) -> tuple[LegParams, str]:
    """The leg parameters of a gait cycle and a one-line statement of where they come from.

    The sidecar key ``leg_params`` names a set in ``configs/leg/`` or a YAML file; a relative
    path resolves against the sidecar's folder (:func:`exo_env.gait.sidecar.sidecar_config`).
    Without the key: :data:`DEFAULT_GAIT_LEG`. The one resolution for the environment,
    ``exo fit-grf`` and ``exo gait check``; errors name the sidecar and the key."""
    from exo_env.gait.sidecar import sidecar_config  # the gait package imports the plant

    target = sidecar_config(cycle, "leg_params", "leg")
    if target is None:
        leg = LegParams.load(DEFAULT_GAIT_LEG)
        return leg, f"leg '{DEFAULT_GAIT_LEG}' (default: the sidecar of '{cycle.name}' has no 'leg_params')"
    try:
        leg = LegParams.load(target)
    except ConfigError as exc:
        raise ConfigError(f"{cycle.name}.json: sidecar key 'leg_params': {exc}") from None
    name = cycle.meta["leg_params"]
    return leg, f"leg '{name}' (sidecar 'leg_params' of '{cycle.name}'" + (
        f", {target})" if isinstance(target, Path) else ")"
    )


def leg_params_of_gait(cycle: Any) -> LegParams:
    """The leg parameters of a gait cycle (:func:`resolve_gait_leg`, without the statement)."""
    return resolve_gait_leg(cycle)[0]


LEG_ARRAY_FIELDS: tuple[str, ...] = (*_SEGMENT_KEYS, "knee_friction_nms", "gravity_m_s2")
