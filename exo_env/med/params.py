"""Parameter groups of the MED environment: the CGB (Table I/II of Kreuk 2021) and the actuator.

Presets live in ``configs/med/cgb/`` and ``configs/med/actuator/``; a name or a YAML path is
accepted. Errors name the field and the file (see :mod:`exo_env.params`).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from exo_env.params import ConfigError, ParamGroup, param
from exo_env.paths import CONFIG_DIR

CGB_DIR = CONFIG_DIR / "med" / "cgb"
ACTUATOR_DIR = CONFIG_DIR / "med" / "actuator"


@dataclasses.dataclass(frozen=True)
class CgbParams(ParamGroup):
    """Compass-gait biped with virtual gravity (docs/MODEL-MED.md §2, thesis Eqs. 1, 20-25).

    Two rigid kneeless legs of length L with a point mass m at distance a from the foot
    (b = L - a from the hip) and a hip point mass m_H. Virtual gravity tilts gravity by φ1 for
    the terms in θ1 and by φ2 for the swing leg's own rotation (Eqs. 20-21).
    """

    leg_mass_kg: float = param(9.28, unit="kg", doc="leg point mass m", low=0.1, high=100.0, low_open=True)
    hip_mass_kg: float = param(37.7, unit="kg", doc="hip point mass m_H", low=0.1, high=500.0, low_open=True)
    a_m: float = param(0.68, unit="m", doc="foot to leg mass distance a", low=0.01, high=2.0)
    leg_length_m: float = param(
        1.0, unit="m", doc="leg length L = a + b (thesis: l, undefined; §9 item 1)", low=0.3, high=2.0
    )
    phi1_rad: float = param(0.098, unit="rad", doc="virtual-gravity angle of the θ1 terms", low=-0.6, high=0.6)
    phi2_rad: float = param(0.0524, unit="rad", doc="virtual-gravity angle of the swing leg", low=-0.6, high=0.6)
    gravity_m_s2: float = param(9.81, unit="m/s^2", doc="gravity g0 (thesis code: 9.81)", low=1.0, high=20.0)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.a_m < self.leg_length_m:
            raise ConfigError(
                f"{type(self).__name__}: 'a_m' = {self.a_m} m must be smaller than 'leg_length_m' = "
                f"{self.leg_length_m} m (b = L - a > 0)"
            )

    @property
    def b_m(self) -> float:
        """Hip to leg mass distance b = L - a, m."""
        return self.leg_length_m - self.a_m

    @property
    def total_mass_kg(self) -> float:
        """2 m + m_H, kg."""
        return 2 * self.leg_mass_kg + self.hip_mass_kg


def load_cgb(spec: str | Path | CgbParams) -> CgbParams:
    """A preset name in ``configs/med/cgb/`` (e.g. ``kreuk2021_table2``), a YAML path or params."""
    if isinstance(spec, CgbParams):
        return spec
    return CgbParams.from_yaml(_resolve(spec, CGB_DIR, "cgb"))


def _resolve(spec: str | Path, directory: Path, what: str) -> Path:
    text = str(spec)
    if text.endswith((".yaml", ".yml")) or "/" in text or "\\" in text:
        return Path(spec)
    path = directory / f"{text}.yaml"
    if not path.is_file():
        names = ", ".join(sorted(p.stem for p in directory.glob("*.yaml"))) or "none"
        raise ConfigError(f"{path.name}: no {what} preset named {text!r} (shipped: {names}); pass a YAML path")
    return path


def cgb_array(p: CgbParams, slope_rad: float = 0.0) -> np.ndarray:
    """Pack the CGB parameters for the compiled kernels (layout: :data:`exo_env.med.cgb.P_NAMES`).

    A ground slope γ (> 0 downhill) turns gravity g0 (0, -1) into g0 (sin γ, -cos γ) in
    ground-aligned coordinates (docs/MODEL-MED.md §2); virtual gravity stays the model's.
    """
    g0 = p.gravity_m_s2
    return np.array(
        [
            p.leg_mass_kg,
            p.hip_mass_kg,
            p.a_m,
            p.b_m,
            p.leg_length_m,
            g0,
            math.tan(p.phi1_rad),
            math.tan(p.phi2_rad),
            g0 * math.sin(slope_rad),
            -g0 * math.cos(slope_rad),
        ],
        dtype=np.float64,
    )


@dataclasses.dataclass(frozen=True)
class ActuatorParams(ParamGroup):
    """The MED: direct torque source or a scissor pair of control-moment gyroscopes (Eqs. 13-19).

    The CMG values are assumptions (the thesis gives none, docs/MODEL-MED.md §6 and §8 item 18).
    """

    kind: str = param("torque", unit="-", doc="'torque' (u is the free moment) or 'cmg' (u is the gimbal rate)")
    torque_min_nm: float = param(0.0, unit="N·m", doc="lower torque bound (thesis 0)", low=-50.0, high=0.0)
    torque_max_nm: float = param(
        5.0, unit="N·m", doc="upper torque bound (thesis 5)", low=0.0, high=50.0, low_open=True
    )
    flywheel_inertia_kg_m2: float = param(
        2.5e-3, unit="kg·m^2", doc="CMG flywheel spin inertia I_Ws (assumed)", low=1e-6, high=1.0, low_open=True
    )
    spin_rate_rad_s: float = param(500.0, unit="rad/s", doc="CMG flywheel spin rate Ω (assumed)", low=1.0, high=5000.0)
    gimbal_rate_max_rad_s: float = param(
        10.0, unit="rad/s", doc="CMG gimbal-rate limit (assumed)", low=0.01, high=100.0
    )
    gimbal_angle0_rad: float = param(
        0.0, unit="rad", doc="gimbal angle γ0 at swing start (assumed)", low=-math.pi / 2, high=math.pi / 2
    )
    singular_cos: float = param(
        0.05, unit="-", doc="|cos γ| below which the pair is reported singular", low=0.0, high=1.0
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.kind not in ("torque", "cmg"):
            raise ConfigError(f"{type(self).__name__}: 'kind' must be 'torque' or 'cmg', got {self.kind!r}")
        if not self.torque_min_nm < self.torque_max_nm:
            raise ConfigError(f"{type(self).__name__}: 'torque_min_nm' must be below 'torque_max_nm'")

    @property
    def h_max(self) -> float:
        """Momentum exchangeable from γ = 0 to π/2, H_max = 2 I_Ws Ω, N·m·s (Eq. 17)."""
        return 2.0 * self.flywheel_inertia_kg_m2 * self.spin_rate_rad_s


def load_actuator(spec: str | Path | ActuatorParams) -> ActuatorParams:
    """``"torque"``, ``"cmg"`` (the shipped ``cmg_default``), a preset name or a YAML path."""
    if isinstance(spec, ActuatorParams):
        return spec
    if spec == "cmg":
        spec = "cmg_default"
    return ActuatorParams.from_yaml(_resolve(spec, ACTUATOR_DIR, "actuator"))


def table1_bounds(
    initial: CgbParams,
    spread: float = 0.3,
    phi_range_rad: tuple[float, float] = (math.radians(3.0), math.radians(25.0)),
) -> dict[str, tuple[float, float]]:
    """Search bounds of the thesis's grey-box estimation (Table I): ±30 % of the initial guess for
    m, m_H and a (the thesis's code; its comment says 50 %, docs/MODEL-MED.md §8 item 13) and φ1, φ2 in
    [3°, 25°]."""
    out = {
        k: ((1 - spread) * getattr(initial, k), (1 + spread) * getattr(initial, k))
        for k in ("leg_mass_kg", "hip_mass_kg", "a_m")
    }
    out["phi1_rad"] = out["phi2_rad"] = (float(phi_range_rad[0]), float(phi_range_rad[1]))
    return out
