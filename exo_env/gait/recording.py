"""A motion-capture recording: marker trajectories and force plates, read from ``.c3d`` or from a
``.trc`` + ``.mot`` pair, in SI units and in the file's own laboratory frame.

:func:`read_c3d` uses ezc3d (the optional ``c3d`` extra): markers from the POINT group, forces
from the FORCE_PLATFORM group through ezc3d's force-plate extraction (force of the ground on the
body and centre of pressure, both in the laboratory frame), subject mass from the SUBJECT or
PROCESSING group when the file has one. :func:`read_trc_mot` reads an OpenSim marker file and an
OpenSim external-loads table; every force in the table (columns ``<prefix>vx, vy, vz, px, py,
pz``, e.g. ``ground_force_vx`` or ``1_ground_force_vx`` or ``ground_force_1_vx``) becomes one
"plate". Which foot a plate's force belongs to is decided later, from the markers
(:mod:`exo_env.gait.importer`). Errors name the file and the field.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from exo_env.gait.cycle import GaitDataError
from exo_env.gait.opensim import read_mot, read_trc

_MM = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


@dataclasses.dataclass(frozen=True)
class Plate:
    """One force: ``force`` (n, 3), N, of the ground on the body; ``cop`` (n, 3), m, its centre
    of pressure (NaN or arbitrary where there is no load); sampled at ``rate_hz`` from
    ``t0_s``."""

    name: str
    force: np.ndarray
    cop: np.ndarray
    rate_hz: float
    t0_s: float = 0.0

    @property
    def time(self) -> np.ndarray:
        return self.t0_s + np.arange(self.force.shape[0]) / self.rate_hz


@dataclasses.dataclass(frozen=True)
class Recording:
    """Markers (name -> (n, 3), m, laboratory frame, NaN in gaps) at ``time`` (s), the force
    plates, and the subject's mass if the file states it (kg, else None)."""

    path: Path
    time: np.ndarray
    rate_hz: float
    markers: dict[str, np.ndarray]
    plates: list[Plate]
    mass_kg: float | None = None
    # foot strikes stated in the file (c3d EVENT group), s, per side "R"/"L"
    strikes: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)

    def marker(self, name: str) -> np.ndarray:
        if name not in self.markers:
            raise GaitDataError(f"{self.path}: no marker '{name}' (markers: {', '.join(sorted(self.markers))})")
        return self.markers[name]


def _param(params: dict, group: str, name: str):
    try:
        return params[group][name]["value"]
    except KeyError:
        return None


def _c3d_mass(params: dict) -> float | None:
    """Subject mass from SUBJECT:weight/mass or PROCESSING:Bodymass (kg), if present."""
    subject = params.get("SUBJECT", {})
    labels = subject.get("LABELS", {}).get("value")
    values = subject.get("VALUES", {}).get("value")
    if labels is not None and values is not None:
        for label, value in zip(labels, np.ravel(values)):
            if str(label).strip().lower() in ("weight", "mass", "bodymass", "body_mass"):
                return float(value)
    for group, name in (("PROCESSING", "Bodymass"), ("SUBJECTS", "WEIGHT"), ("SUBJECT", "WEIGHT"), ("SUBJECT", "MASS")):
        value = _param(params, group, name)
        if value is not None and np.size(value):
            return float(np.ravel(value)[0])
    return None


def read_c3d(path: str | Path) -> Recording:
    """Markers and force plates of a ``.c3d`` file (ezc3d)."""
    path = Path(path)
    if not path.is_file():
        raise GaitDataError(f"{path}: c3d file not found")
    try:
        import ezc3d
    except ImportError:
        raise GaitDataError(f"{path}: reading .c3d needs ezc3d: pip install 'exo-env[c3d]'") from None
    try:
        c3d = ezc3d.c3d(str(path), extract_forceplat_data=True)
    except Exception as exc:  # ezc3d raises plain RuntimeError/IOError on malformed files
        raise GaitDataError(f"{path}: not a readable c3d file ({exc})") from None
    params = c3d["parameters"]
    labels = [str(s).strip() for s in (_param(params, "POINT", "LABELS") or [])]
    rate = _param(params, "POINT", "RATE")
    if rate is None or not np.size(rate) or float(np.ravel(rate)[0]) <= 0:
        raise GaitDataError(f"{path}: parameter POINT:RATE missing or not positive")
    rate = float(np.ravel(rate)[0])
    units = (_param(params, "POINT", "UNITS") or ["mm"])[0].strip().lower()
    if units not in _MM:
        raise GaitDataError(f"{path}: parameter POINT:UNITS is {units!r}; expected mm, cm or m")
    points = np.asarray(c3d["data"]["points"], dtype=float)  # (4, n_markers, n_frames)
    if points.ndim != 3 or points.shape[1] != len(labels) or points.shape[2] < 2:
        raise GaitDataError(f"{path}: POINT data has shape {points.shape} for {len(labels)} labels")
    markers = {}
    for k, name in enumerate(labels):
        xyz = points[:3, k, :].T * _MM[units]
        # c3d marks a gap with a negative residual or all-zero coordinates
        gap = np.all(xyz == 0.0, axis=1)
        xyz[gap] = np.nan
        markers[name] = xyz
    first = int(c3d["header"]["points"]["first_frame"])
    n = points.shape[2]
    time = (first + np.arange(n)) / rate
    plates = []
    for i, pf in enumerate(c3d["data"].get("platform", [])):
        force = np.asarray(pf["force"], dtype=float).T
        cop = np.asarray(pf["center_of_pressure"], dtype=float).T
        f_unit = str(pf.get("unit_force", "N")).strip()
        p_unit = str(pf.get("unit_position", "mm")).strip().lower()
        if f_unit != "N" or p_unit not in _MM:
            raise GaitDataError(f"{path}: force platform {i + 1}: units {f_unit!r}/{p_unit!r}; expected N and mm/m")
        analog_rate = force.shape[0] / n * rate
        plates.append(
            Plate(name=f"plate {i + 1}", force=force, cop=cop * _MM[p_unit], rate_hz=analog_rate, t0_s=time[0])
        )
    return Recording(
        path=path,
        time=time,
        rate_hz=rate,
        markers=markers,
        plates=plates,
        mass_kg=_c3d_mass(params),
        strikes=_c3d_strikes(params),
    )


def _c3d_strikes(params: dict) -> dict[str, np.ndarray]:
    """Foot strikes of the EVENT group (labels containing 'strike', context Right/Left), s."""
    contexts = _param(params, "EVENT", "CONTEXTS")
    labels = _param(params, "EVENT", "LABELS")
    times = _param(params, "EVENT", "TIMES")
    if not contexts or not labels or times is None:
        return {}
    times = np.asarray(times, dtype=float)
    seconds = times[1] + 60.0 * times[0] if times.ndim == 2 else np.ravel(times)
    out: dict[str, list[float]] = {}
    for ctx, label, value in zip(contexts, labels, seconds):
        side = str(ctx).strip()[:1].upper()
        if "strike" in str(label).lower() and side in ("R", "L"):
            out.setdefault(side, []).append(float(value))
    return {k: np.sort(v) for k, v in out.items()}


def _printed_resolution_s(time: np.ndarray) -> float:
    """The step of the decimals the times are printed with (1e-4 s for ``0.0017``, the OpenSim
    examples' 600 Hz time column): a uniform grid rounded to it deviates by up to half of it."""
    for digits in range(10):
        scaled = time * 10.0**digits
        if np.all(np.abs(scaled - np.round(scaled)) < 1e-6):
            return 10.0**-digits
    return 0.0


def read_trc_mot(trc: str | Path, mot: str | Path) -> Recording:
    """Markers of an OpenSim ``.trc`` and the forces of an OpenSim external-loads ``.mot``."""
    markers = read_trc(trc, allow_gaps=True)
    table = read_mot(mot)
    plates = []
    for name in table.columns:
        if not name.endswith("vx"):
            continue
        prefix = name[:-2]
        needed = [prefix + s for s in ("vx", "vy", "vz", "px", "py", "pz")]
        missing = [c for c in needed if c not in table.columns]
        if missing:
            raise GaitDataError(f"{table.path}: force '{prefix}' lacks column(s) {', '.join(missing)}")
        force = np.column_stack([table.columns[c] for c in needed[:3]])
        cop = np.column_stack([table.columns[c] for c in needed[3:]])
        rate = (len(table.time) - 1) / (table.time[-1] - table.time[0])
        uniform = table.time[0] + np.arange(len(table.time)) / rate
        if np.max(np.abs(table.time - uniform)) > max(0.01 / rate, 0.5 * _printed_resolution_s(table.time)):
            raise GaitDataError(f"{table.path}: column 'time' is not uniformly sampled")
        plates.append(Plate(name=prefix.rstrip("_") or "force", force=force, cop=cop, rate_hz=rate, t0_s=table.time[0]))
    if not plates:
        raise GaitDataError(
            f"{table.path}: no force columns: expected <prefix>vx, vy, vz, px, py, pz for each force (e.g. "
            f"ground_force_vx ... ground_force_pz); the columns are {', '.join(table.columns) or 'none'}"
        )
    n = len(markers.time)
    time = markers.time[0] + np.arange(n) / markers.rate_hz  # the Time column is often rounded
    return Recording(path=Path(trc), time=time, rate_hz=markers.rate_hz, markers=markers.markers, plates=plates)
