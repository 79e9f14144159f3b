"""Measurement noise of the controller's signals (SPEC §2, thesis §5 and §6.3).

Gaussian, zero-mean, independent per sample, drawn from the environment's seeded generator.
The thesis states variances: "small" 1e-4 on both the shank angle [rad²] and rate
[(rad/s)²]; "large" 1e-3 on the angle and 0.1 on the rate.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Mapping


@dataclasses.dataclass(frozen=True)
class NoiseSpec:
    """Standard deviations of the measurement noise."""

    angle_std_rad: float = 0.0
    rate_std_rad_s: float = 0.0
    torque_std_nm: float = 0.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ValueError(f"noise: '{f.name}' must be a finite number >= 0, got {v!r}")

    def scaled(self, factor: float) -> "NoiseSpec":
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
        values = {}
        for k, v in noise.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ValueError(f"noise: '{k}' must be a number (a standard deviation), got {v!r}")
            values[k] = float(v)
        return NoiseSpec(**values)
    raise ValueError(f"noise: expected a preset name, a mapping or NoiseSpec, got {type(noise).__name__}")
