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

import numpy as np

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


def _parse_spec(what: str, value: Any, presets: Mapping[str, Any], cls: type) -> Any:
    """``value`` as a ``cls``: itself, the preset it names or a mapping of ``cls``'s fields;
    errors name ``what`` and the valid presets or keys."""
    if isinstance(value, cls):
        return value
    if isinstance(value, str):
        if value not in presets:
            raise ValueError(f"{what}: unknown preset {value!r}; choose one of {sorted(presets)} or a mapping")
        return presets[value]
    if isinstance(value, Mapping):
        valid = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(value) - valid)
        if unknown:
            raise ValueError(f"{what}: unknown key(s) {unknown}; valid keys: {sorted(valid)}")
        return cls(**value)
    raise ValueError(f"{what}: expected a preset name, a mapping or {cls.__name__}, got {type(value).__name__}")


def parse_noise(noise: str | Mapping[str, Any] | NoiseSpec) -> NoiseSpec:
    """A preset name (``"none"``, ``"small"``, ``"large"``, ``"realistic"``), a mapping of standard
    deviations (``angle_std_rad``, ``rate_std_rad_s``, ``torque_std_nm``) or a :class:`NoiseSpec`."""
    return _parse_spec("noise", noise, NOISE_PRESETS, NoiseSpec)


# ============================================================================ sensor models
# The thesis's measurements are the true signals plus white Gaussian noise (``NoiseSpec``). A
# real exoskeleton measures the knee with an absolute encoder, differentiates it for the rate
# and has a strain-gauge torque sensor with a zero offset and a sensitivity error. The
# ``SensorModel`` adds those effects on top of the white noise; ``"ideal"`` adds none (the
# thesis's model, every shipped scenario but ``realistic-sensors``).
ENCODER_BITS_REALISTIC = 14  # AS5048A: 14-bit absolute magnetic encoder, 0.0219°/LSB
TORQUE_RATED_NM_REALISTIC = 200.0  # a ±200 N·m sensor: twice the knee's peak walking torque (~1 N·m/kg)


@dataclasses.dataclass(frozen=True)
class SensorModel:
    """How the measured shank angle, rate and external torque depart from the truth beyond the
    white noise of :class:`NoiseSpec` (docs/MODEL.md, "What a controller observes").

    Angle (an absolute encoder): φ2,meas = q(φ2 + a_INL sin(ψ + θ_INL) + σ_φ n), with q the
    rounding to ``angle_resolution_rad`` (0: none), a_INL = ``angle_nonlinearity_rad`` the
    amplitude of the encoder's residual integral non-linearity (a first harmonic of the knee
    angle ψ; its phase θ_INL is drawn per episode, uniform in [0, 2π)).

    Rate: with ``rate_from_angle`` the measured rate is the backward difference of the measured
    angle over the control period, low-passed by a first-order filter of cut-off
    ``rate_filter_hz`` (0: unfiltered), y_k = α y_(k-1) + (1 − α)(φ2,meas,k − φ2,meas,k-1)/Δt,
    α = exp(−2π f_c Δt), as a drive estimates speed from its encoder; the white rate noise of
    the ``NoiseSpec`` must then be 0. Otherwise the rate is the true rate plus that noise.

    Torque (a strain-gauge sensor, with ``torque_sensor``): M_ext,meas = (1 + g) M_ext + b0 +
    b1 (t − t0) + σ_M n, with the sensitivity error g, the zero offset b0 and the zero drift rate
    b1 drawn per episode, uniform in ±``torque_gain_error``, ±``torque_offset_nm`` and
    ±``torque_drift_nm_per_s``.
    """

    angle_resolution_rad: float = dataclasses.field(default=0.0, metadata={"unit": "rad", "max": 0.05})
    angle_nonlinearity_rad: float = dataclasses.field(default=0.0, metadata={"unit": "rad", "max": 0.1})
    rate_from_angle: bool = False
    rate_filter_hz: float = dataclasses.field(default=0.0, metadata={"unit": "Hz", "max": 1000.0})
    torque_gain_error: float = dataclasses.field(default=0.0, metadata={"unit": "-", "max": 0.2})
    torque_offset_nm: float = dataclasses.field(default=0.0, metadata={"unit": "N·m", "max": 50.0})
    torque_drift_nm_per_s: float = dataclasses.field(default=0.0, metadata={"unit": "N·m/s", "max": 10.0})

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.name == "rate_from_angle":
                if not isinstance(self.rate_from_angle, (bool, np.bool_)):
                    raise ValueError(f"sensors: 'rate_from_angle' must be True or False, got {self.rate_from_angle!r}")
                object.__setattr__(self, f.name, bool(self.rate_from_angle))
                continue
            v = real_in(f"sensors: '{f.name}'", getattr(self, f.name), 0.0, f.metadata["max"], unit=f.metadata["unit"])
            object.__setattr__(self, f.name, v)
        if self.rate_filter_hz > 0 and not self.rate_from_angle:
            raise ValueError("sensors: 'rate_filter_hz' filters the differentiated angle: set 'rate_from_angle' too")

    @property
    def is_ideal(self) -> bool:
        """No effect beyond the white noise (the thesis's sensors)."""
        return self == SensorModel()

    @property
    def draws_per_episode(self) -> bool:
        """Whether resets draw this model's per-episode errors (INL phase, torque errors)."""
        return (
            self.angle_nonlinearity_rad > 0
            or self.torque_gain_error > 0
            or self.torque_offset_nm > 0
            or self.torque_drift_nm_per_s > 0
        )

    def rate_filter_alpha(self, dt: float) -> float:
        """α = exp(−2π f_c Δt) of the rate filter (0 without one)."""
        return math.exp(-2.0 * math.pi * self.rate_filter_hz * dt) if self.rate_filter_hz > 0 else 0.0

    def rate_noise_std(self, noise: NoiseSpec, dt: float) -> float:
        """Standard deviation [rad/s] of the measured rate's noise: the white rate noise, or, with
        ``rate_from_angle``, that of the filtered difference of the angle's white noise and
        rounding error (variance σ² = σ_φ² + LSB²/12, independent per sample):
        σ_rate² = 2 σ² (1 − α)² / ((1 + α) Δt²) (the difference is an MA(1) process of
        variance 2σ²/Δt² and lag-one covariance −σ²/Δt², filtered by (1 − α)/(1 − α z⁻¹)). The
        encoder's non-linearity is a slowly varying error, not noise, and is left out."""
        if not self.rate_from_angle:
            return noise.rate_std_rad_s
        var = noise.angle_std_rad**2 + self.angle_resolution_rad**2 / 12.0
        a = self.rate_filter_alpha(dt)
        return math.sqrt(2.0 * var * (1.0 - a) ** 2 / ((1.0 + a) * dt * dt))


SENSOR_PRESETS: dict[str, SensorModel] = {
    "ideal": SensorModel(),
    # A 14-bit absolute magnetic encoder (ams AS5048A datasheet: 0.0219°/LSB, output noise
    # 0.06° rms, system accuracy 0.05° after linearisation and averaging), the rate by
    # differentiation over the control period (unfiltered), and a ±200 N·m strain-gauge torque sensor
    # with a combined accuracy of ±0.3 % of its rated torque (compact reaction torque sensors:
    # ±0.1-0.3 % FS): a sensitivity error of ±0.3 %, a zero offset of ±0.6 N·m after taring, and
    # the zero's temperature effect of ≤ 0.07 % of the rated torque per 10 K (HBK T40 data
    # sheet) for a sensor warming by 10 K in ten minutes of walking (±2.3e-4 N·m/s).
    "realistic": SensorModel(
        angle_resolution_rad=2.0 * math.pi / 2**ENCODER_BITS_REALISTIC,
        angle_nonlinearity_rad=math.radians(0.05),
        rate_from_angle=True,
        rate_filter_hz=0.0,
        torque_gain_error=0.003,
        torque_offset_nm=0.003 * TORQUE_RATED_NM_REALISTIC,
        torque_drift_nm_per_s=0.0007 * TORQUE_RATED_NM_REALISTIC / 600.0,
    ),
}
# The white noise of the realistic sensors: the encoder's 0.06° rms averaged over four reads
# per control period (the data sheet's own averaging example halves it: 0.03°), no white rate
# noise (the rate is differentiated), and the torque sensor's amplifier and converter noise
# (0.05 % of its rated torque: 0.1 N·m).
REALISTIC_NOISE = NoiseSpec(angle_std_rad=math.radians(0.03), rate_std_rad_s=0.0, torque_std_nm=0.1)
NOISE_PRESETS["realistic"] = REALISTIC_NOISE  # the white part of the "realistic" sensors


def parse_sensors(sensors: str | Mapping[str, Any] | SensorModel | None) -> SensorModel:
    """A preset name (``"ideal"``, ``"realistic"``), a mapping of :class:`SensorModel` fields,
    a :class:`SensorModel` or None (ideal)."""
    return _parse_spec("sensors", "ideal" if sensors is None else sensors, SENSOR_PRESETS, SensorModel)
