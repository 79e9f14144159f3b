"""Measurement noise of the controller's signals (docs/MODEL.md, thesis §5 and §6.3).

Gaussian, zero-mean, independent per sample, drawn from the environment's seeded generator.
The thesis states variances: "small" 1e-4 on both the shank angle [rad²] and rate
[(rad/s)²]; "large" 1e-3 on the angle and 0.1 on the rate.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from exo_env.checks import real_in

# Largest standard deviations: ten times the thesis's "large" noise on the angle (0.032 rad)
# and the rate (0.32 rad/s); a torque error beyond the knee's peak walking torque (~100 N·m)
# would be no measurement at all.
NOISE_STD_MAX = {"angle_std_rad": 0.5, "rate_std_rad_s": 5.0, "torque_std_nm": 100.0}


@dataclasses.dataclass(frozen=True)
class NoiseSpec:
    """Standard deviations of the measurement noise."""

    angle_std_rad: float = dataclasses.field(default=0.0, metadata={"unit": "rad"})
    rate_std_rad_s: float = dataclasses.field(default=0.0, metadata={"unit": "rad/s"})
    torque_std_nm: float = dataclasses.field(default=0.0, metadata={"unit": "N·m"})

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            name, high = f"noise: '{f.name}'", NOISE_STD_MAX[f.name]
            v = real_in(name, getattr(self, f.name), 0.0, high, unit=f.metadata["unit"])
            object.__setattr__(self, f.name, v)

    def scaled(self, factor: float) -> NoiseSpec:
        return NoiseSpec(*(factor * getattr(self, f.name) for f in dataclasses.fields(self)))


NOISE_PRESETS: dict[str, NoiseSpec] = {
    "none": NoiseSpec(),
    "small": NoiseSpec(angle_std_rad=math.sqrt(1e-4), rate_std_rad_s=math.sqrt(1e-4)),
    "large": NoiseSpec(angle_std_rad=math.sqrt(1e-3), rate_std_rad_s=math.sqrt(0.1)),
}


def parse_noise(noise: str | Mapping[str, Any] | NoiseSpec) -> NoiseSpec:
    """A preset name (``"none"``, ``"small"``, ``"large"``), a mapping of standard deviations
    (``angle_std_rad``, ``rate_std_rad_s``, ``torque_std_nm``) or a :class:`NoiseSpec`."""
    if isinstance(noise, NoiseSpec):
        return noise
    if isinstance(noise, str):
        if noise not in NOISE_PRESETS:
            raise ValueError(f"noise: unknown preset {noise!r}; choose one of {sorted(NOISE_PRESETS)} or a mapping")
        return NOISE_PRESETS[noise]
    if isinstance(noise, Mapping):
        valid = {f.name for f in dataclasses.fields(NoiseSpec)}
        unknown = sorted(set(noise) - valid)
        if unknown:
            raise ValueError(f"noise: unknown key(s) {unknown}; valid keys: {sorted(valid)}")
        return NoiseSpec(**noise)
    raise ValueError(f"noise: expected a preset name, a mapping or NoiseSpec, got {type(noise).__name__}")
