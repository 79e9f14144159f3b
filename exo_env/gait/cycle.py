"""One periodic gait cycle of the right leg in the project's sagittal frame, and its file format.

A gait cycle is shipped (or brought by a user) as ``NAME.csv`` plus a JSON sidecar ``NAME.json``.
The CSV holds exactly the columns of :data:`COLUMNS` (SI units: s, m, N):

- ``hip``, ``knee``, ``ankle``, ``toe``: joint centres H, G3, G2, G1 (toe = MTP joint), m;
- ``grf``: force of the ground on the right foot, N;
- ``cop``: centre of pressure (point of application of ``grf``), m;

in a frame with x in the walking direction and y up, in which the hip does not progress on
average (treadmill frame). The first sample is a right heel strike (t = 0), the samples are
uniform (>= 100 Hz) and cover exactly one cycle: the sample after the last one equals the first,
so the period is ``n_samples * dt``. The sidecar holds at least ``belt_speed_m_s``,
``subject_mass_kg``, ``source`` and ``license``; other keys are kept in :attr:`GaitCycle.meta`.

:func:`load_gait` validates a file pair and raises :class:`GaitDataError` (naming the file and
the problem) on anything that would otherwise turn into a silent error downstream: wrong columns,
non-numeric or non-finite values, a time base that is not uniform or starts elsewhere than 0,
too coarse sampling, positions in mm or forces in kN, implausible segment lengths, a cycle
without stance or without swing, a non-periodic cycle, a missing or incomplete sidecar; and data
that is well-formed but not a plausible walk (:func:`check_plausible`): a mirrored walking
direction, knee angles outside the human range, reference accelerations or jerks of noisy or
linearly upsampled positions, ground forces far above body weight, an implausible belt speed.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.params import read_text_utf8
from exo_env.paths import DATA_DIR

GAIT_DIR = DATA_DIR / "gait"

COLUMNS: tuple[str, ...] = (
    "t",
    "hip_x",
    "hip_y",
    "knee_x",
    "knee_y",
    "ankle_x",
    "ankle_y",
    "toe_x",
    "toe_y",
    "grf_x",
    "grf_y",
    "cop_x",
    "cop_y",
)
POINTS: tuple[str, ...] = ("hip", "knee", "ankle", "toe", "grf", "cop")
REQUIRED_META: tuple[str, ...] = ("belt_speed_m_s", "subject_mass_kg", "source", "license")

MIN_ROWS = 50
MIN_RATE_HZ = 100.0
TIME_TOL_REL = 1e-6  # tolerated deviation of t from i*dt, relative to the period
MAX_COORD_M = 3.0  # larger |coordinate| or segment length: probably millimetres
SEGMENT_RANGE_M = (0.2, 0.7)  # plausible knee-ankle and hip-knee distances (adults)
STANCE_FRACTION_BW = 0.05  # stance: grf_y exceeds 5 % of body weight somewhere
MIN_PEAK_FRACTION_BW = 0.3  # walking peaks near 1.0-1.2 body weights; < 0.3 means kN or wrong mass
PERIODIC_FACTOR = 3.0  # allowed wrap-around jump, in units of the largest step
GRAVITY = 9.80665  # m/s^2, for body weight
# Plausibility of a walking cycle (docs in data/gait/README.md "Plausibility checks"; the shipped
# gait's values in brackets). Accelerations scale with cadence squared and jerks with its cube,
# so the limits admit the shipped gait at 1.7 x its cadence for the accelerations and at
# 2 x for the jerks, while data that was upsampled by linear interpolation or carries
# millimetres of position noise exceed them many times over.
KNEE_ANGLE_RANGE_DEG = (70.0, 200.0)  # psi: flexion <= 110 deg, hyperextension <= 20 deg [110-185]
MAX_ANGULAR_ACC_RAD_S2 = 300.0  # shank, thigh and knee angle [77, 37, 104]
MAX_ANGULAR_JERK_RAD_S3 = 20000.0  # shank, thigh and knee angle [1936, 965, 2477]
MAX_GRF_Y_BW = 2.5  # walking peaks 1.0-1.5 body weights, running 2-3 [1.08]
MAX_BELT_SPEED_M_S = 3.0  # walking: the walk-run transition is near 2 m/s [1.13]
STANCE_SPEED_TOL = (0.3, 0.15)  # |foot speed in stance - belt| <= 30 % of the belt + 0.15 m/s [2 %]
FOOT_FLAT_FRACTION_BW = 0.5  # stance samples for the foot speed: grf_y above half body weight


class GaitDataError(ValueError):
    """A gait data file is invalid; the message names the file and the problem."""


@dataclasses.dataclass(frozen=True, eq=False)
class GaitCycle:
    """One periodic right-leg gait cycle (see the module docstring for the conventions).

    Arrays are read-only. ``hip``, ``knee``, ``ankle``, ``toe``, ``grf``, ``cop`` have shape
    (n, 2) with (x, y) columns; ``t`` has shape (n,) and starts at 0 (right heel strike).
    """

    name: str
    t: np.ndarray  # s, (n,)
    hip: np.ndarray  # m, hip joint centre H
    knee: np.ndarray  # m, knee joint G3
    ankle: np.ndarray  # m, ankle joint G2
    toe: np.ndarray  # m, toe (MTP) joint G1
    grf: np.ndarray  # N, force of the ground on the right foot
    cop: np.ndarray  # m, centre of pressure
    belt_speed_m_s: float  # m/s, speed of the belt (ground) moving in -x
    subject_mass_kg: float  # kg
    source: str
    license: str
    meta: dict = dataclasses.field(default_factory=dict)
    # folder of the sidecar the cycle was read from (None: built in memory); relative paths in
    # the sidecar (``leg_params``) resolve against it, not against the current directory
    folder: Path | None = None

    def __post_init__(self) -> None:
        t = np.array(self.t, dtype=np.float64)
        if t.ndim != 1:
            raise GaitDataError(f"{self.name}: t must be a 1-D array, got shape {t.shape}")
        t.setflags(write=False)
        object.__setattr__(self, "t", t)
        for field in POINTS:
            a = np.array(getattr(self, field), dtype=np.float64)
            if a.shape != (t.size, 2):
                raise GaitDataError(f"{self.name}: '{field}' must have shape ({t.size}, 2), got {a.shape}")
            a.setflags(write=False)
            object.__setattr__(self, field, a)
        object.__setattr__(self, "belt_speed_m_s", float(self.belt_speed_m_s))
        object.__setattr__(self, "subject_mass_kg", float(self.subject_mass_kg))
        object.__setattr__(self, "meta", dict(self.meta))

    # ----------------------------------------------------------------- time base
    @property
    def n_samples(self) -> int:
        """Number of samples n in the cycle."""
        return int(self.t.size)

    @property
    def dt_s(self) -> float:
        """Sampling interval dt, s (uniform by validation: t[-1] / (n - 1))."""
        return float(self.t[-1] / (self.n_samples - 1))

    @property
    def period_s(self) -> float:
        """Cycle period T = n * dt, s (the sample after the last one equals the first)."""
        return self.n_samples * self.dt_s

    # --------------------------------------------------------------- derived data
    def derivative(self, values: np.ndarray, order: int = 1) -> np.ndarray:
        """Periodic time derivative of ``values`` along axis 0 (unit of values per s^order).

        Method: periodic 4th-order central differences (5-point stencils, the sample after
        the last being the first). First derivative
        ``(-f[i+2] + 8 f[i+1] - 8 f[i-1] + f[i-2]) / (12 dt)``, second derivative
        ``(-f[i+2] + 16 f[i+1] - 30 f[i] + 16 f[i-1] - f[i-2]) / (12 dt^2)``; higher orders
        repeat these. The truncation error for a harmonic of frequency f is about
        ``(2 pi f dt)^4 / 30`` relative (first derivative): < 1e-4 for f <= 6 Hz at 200 Hz.
        Being local, the stencils do not ring at the force steps of heel strike and toe-off
        the way a spectral (FFT) derivative would.
        """
        if order < 0:
            raise ValueError(f"{self.name}: derivative order must be >= 0, got {order}")
        f = np.asarray(values, dtype=np.float64)
        if f.shape[:1] != (self.n_samples,):
            raise ValueError(f"{self.name}: values must have {self.n_samples} rows (axis 0), got {f.shape}")
        h = self.dt_s
        for _ in range(order // 2):
            f = (
                -np.roll(f, -2, axis=0)
                + 16 * np.roll(f, -1, axis=0)
                - 30 * f
                + 16 * np.roll(f, 1, axis=0)
                - np.roll(f, 2, axis=0)
            ) / (12 * h * h)
        if order % 2:
            f = (
                -np.roll(f, -2, axis=0) + 8 * np.roll(f, -1, axis=0) - 8 * np.roll(f, 1, axis=0) + np.roll(f, 2, axis=0)
            ) / (12 * h)
        return f

    def segment_angles(self) -> dict[str, np.ndarray]:
        """Unwrapped segment angles, rad, counter-clockwise from +x (project conventions).

        Each angle is continuous over the cycle, on the branch whose circular mean lies in
        (-pi, pi] (e.g. phi2, phi3 near pi/2; phi1 near 150 deg at mid-stance).

        ``phi1`` foot: direction of toe G1 -> ankle G2; ``phi2`` shank: ankle G2 -> knee G3;
        ``phi3`` thigh: knee G3 -> hip H; ``psi`` knee angle = pi + phi2 - phi3
        (pi = full extension, smaller = flexion).
        """

        def direction(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            d = b - a
            angle = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
            # branch: the circular mean of the angle lies in (-pi, pi]
            mean = np.angle(np.mean(np.exp(1j * angle)))
            return angle - 2 * np.pi * np.round((angle.mean() - mean) / (2 * np.pi))

        phi1 = direction(self.toe, self.ankle)
        phi2 = direction(self.ankle, self.knee)
        phi3 = direction(self.knee, self.hip)
        psi = np.pi + phi2 - phi3
        return {"phi1": phi1, "phi2": phi2, "phi3": phi3, "psi": psi}

    def time_scaled(self, factor: float) -> GaitCycle:
        """The same samples on the time base ``t * factor`` (cadence divided by ``factor``).

        Positions, forces and the belt speed are unchanged, so velocities scale by
        ``1 / factor`` and accelerations by ``1 / factor**2``. Because the belt speed is kept,
        the stance foot then moves at ``1/factor`` times its original speed relative to a belt
        running at :attr:`belt_speed_m_s`: the scaled cycle is a kinematic what-if, not a
        physically consistent walk at another speed.
        """
        factor = float(factor)
        if not math.isfinite(factor) or factor <= 0:
            raise ValueError(f"{self.name}: time scale factor must be finite and > 0, got {factor}")
        meta = dict(self.meta)
        meta["time_scale_factor"] = meta.get("time_scale_factor", 1.0) * factor
        return dataclasses.replace(self, t=self.t * factor, meta=meta)

    # ----------------------------------------------------------------- validation
    def validate(self, where: str | None = None) -> None:
        """Check the cycle against the interchange-format rules; raise :class:`GaitDataError`.

        ``where`` names the origin in the messages (file name); defaults to :attr:`name`.
        """
        where = where or self.name
        _check_time(where, self.t)
        _check_meta_values(where, self.belt_speed_m_s, self.subject_mass_kg, self.source, self.license)
        _check_units_and_lengths(where, self)
        _check_phases(where, self.grf[:, 1], self.subject_mass_kg)
        _check_force_units(where, self.grf[:, 1], self.subject_mass_kg)
        _check_periodic(where, self)
        check_plausible(where, self)

    # ------------------------------------------------------------------------ I/O
    def to_csv(self, path: str | Path) -> Path:
        """Write ``path`` (``NAME.csv``) and its sidecar ``NAME.json``; returns the CSV path.

        Values are written with the shortest decimal representation that reads back to the
        same float64, so :func:`load_gait` reproduces the arrays exactly.
        """
        path = Path(path)
        if path.suffix != ".csv":
            raise ValueError(f"{path}: a gait cycle file must end in .csv")
        table = np.column_stack([self.t] + [getattr(self, p) for p in POINTS])
        lines = [",".join(COLUMNS)]
        lines += [",".join(repr(float(v)) for v in row) for row in table]
        path.write_text("\n".join(lines) + "\n")
        sidecar = {
            "belt_speed_m_s": self.belt_speed_m_s,
            "subject_mass_kg": self.subject_mass_kg,
            "source": self.source,
            "license": self.license,
            **{k: v for k, v in self.meta.items() if k not in REQUIRED_META},
        }
        path.with_suffix(".json").write_text(json.dumps(sidecar, indent=2, default=_jsonable) + "\n")
        return path


def _jsonable(value: Any) -> Any:
    """numpy scalars and arrays in ``meta`` -> plain JSON values."""
    if isinstance(value, (np.generic, np.ndarray)):
        return value.tolist()
    raise TypeError(f"meta value {value!r} is not JSON serialisable")


# ------------------------------------------------------------------------- loading
def list_shipped_gaits() -> list[str]:
    """Names of the gait cycles shipped in ``data/gait/`` (file stems with a .csv and .json)."""
    if not GAIT_DIR.is_dir():
        return []
    return sorted(p.stem for p in GAIT_DIR.glob("*.csv") if p.with_suffix(".json").is_file())


def load_gait(name_or_path: str | Path) -> GaitCycle:
    """Load and validate a gait cycle: a shipped name (see :func:`list_shipped_gaits`) or a
    path to ``NAME.csv`` with its sidecar ``NAME.json`` beside it."""
    if not isinstance(name_or_path, (str, Path)):
        raise GaitDataError(f"gait must be a shipped gait name or a path to a gait CSV, got {name_or_path!r}")
    text = str(name_or_path)
    path = Path(name_or_path)
    if path.suffix != ".csv" and "/" not in text and "\\" not in text:
        path = GAIT_DIR / f"{text}.csv"
        if not path.is_file():
            import difflib

            close = difflib.get_close_matches(text, list_shipped_gaits(), n=3)
            hint = f"did you mean {', '.join(close)}? " if close else ""
            raise GaitDataError(
                f"{path.name}: no shipped gait cycle named '{text}'; {hint}`exo gait list` shows the shipped "
                "cycles; pass a path to a NAME.csv file to load your own"
            )
    if not path.is_file():
        raise GaitDataError(f"{path}: gait cycle file not found")
    columns = _read_csv_columns(path)
    meta = _read_sidecar(path)
    cycle = GaitCycle(
        name=path.stem,
        t=columns["t"],
        **{p: np.column_stack([columns[f"{p}_x"], columns[f"{p}_y"]]) for p in POINTS},
        belt_speed_m_s=meta.pop("belt_speed_m_s"),
        subject_mass_kg=meta.pop("subject_mass_kg"),
        source=meta.pop("source"),
        license=meta.pop("license"),
        meta=meta,
        folder=path.resolve().parent,
    )
    cycle.validate(where=str(path))
    return cycle


def _read_csv_columns(path: Path) -> dict[str, np.ndarray]:
    text = read_text_utf8(path, "gait CSV", GaitDataError)
    rows = [r for r in csv.reader(io.StringIO(text, newline="")) if r and any(c.strip() for c in r)]
    if not rows:
        raise GaitDataError(f"{path}: empty file (expected a header line and data rows)")
    header = [c.strip() for c in rows[0]]
    if len(header) == 1 and any(sep in header[0] for sep in (";", "\t")):
        sep = "';'" if ";" in header[0] else "tabs"
        raise GaitDataError(
            f"{path}: line 1 separates its fields with {sep}; a gait CSV separates them with commas "
            f"(header: {','.join(COLUMNS)})"
        )
    duplicated = sorted({c for c in header if header.count(c) > 1})
    missing = [c for c in COLUMNS if c not in header]
    extra = [c for c in header if c not in COLUMNS]
    if missing or extra or duplicated:
        parts = []
        if missing:
            parts.append("missing column(s) " + ", ".join(repr(c) for c in missing))
        if extra:
            parts.append("unexpected column(s) " + ", ".join(repr(c) for c in extra))
        if duplicated:
            parts.append("duplicated column(s) " + ", ".join(repr(c) for c in duplicated))
        raise GaitDataError(f"{path}: {'; '.join(parts)}; the header must be exactly: {','.join(COLUMNS)}")
    data = np.empty((len(rows) - 1, len(header)))
    for i, row in enumerate(rows[1:]):
        line = i + 2
        if len(row) != len(header):
            raise GaitDataError(
                f"{path}: line {line} has {len(row)} fields, the header has {len(header)} (expected one "
                "comma-separated value per column)"
            )
        for j, cell in enumerate(row):
            try:
                value = float(cell)
            except ValueError:
                raise GaitDataError(f"{path}: line {line}, column '{header[j]}': non-numeric value {cell!r}") from None
            if not math.isfinite(value):
                raise GaitDataError(
                    f"{path}: line {line}, column '{header[j]}': value {cell.strip()} is "
                    "NaN/inf (every value must be finite)"
                )
            data[i, j] = value
    if data.shape[0] < MIN_ROWS:
        raise GaitDataError(f"{path}: too few rows ({data.shape[0]}); a cycle needs at least {MIN_ROWS} samples")
    return {name: data[:, header.index(name)] for name in COLUMNS}


def load_sidecar(name: str) -> dict[str, Any]:
    """The checked sidecar (``NAME.json``: required keys and their values, as :func:`load_gait`
    checks them) of the shipped cycle ``name``, without reading its CSV: what listing the library
    needs (``exo gait list``); ``exo gait check`` and :func:`load_gait` check the cycle itself."""
    path = GAIT_DIR / f"{name}.csv"
    if name not in list_shipped_gaits():
        raise GaitDataError(f"{path.name}: no shipped gait cycle named '{name}'")
    return _read_sidecar(path)


def _read_sidecar(csv_path: Path) -> dict[str, Any]:
    path = csv_path.with_suffix(".json")
    if not path.is_file():
        raise GaitDataError(f"{path}: missing JSON sidecar for {csv_path.name} (needs keys {', '.join(REQUIRED_META)})")
    try:
        meta = json.loads(read_text_utf8(path, "sidecar", GaitDataError))
    except json.JSONDecodeError as exc:
        raise GaitDataError(f"{path}: sidecar is not valid JSON ({exc})") from None
    if not isinstance(meta, dict):
        raise GaitDataError(f"{path}: sidecar must hold a JSON object (a mapping of keys)")
    missing = [k for k in REQUIRED_META if k not in meta]
    if missing:
        raise GaitDataError(f"{path}: sidecar is missing key(s) {', '.join(missing)}")
    for key in ("belt_speed_m_s", "subject_mass_kg"):
        value = meta[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise GaitDataError(f"{path}: sidecar key '{key}' must be a number, got {value!r}")
    _check_meta_values(str(path), meta["belt_speed_m_s"], meta["subject_mass_kg"], meta["source"], meta["license"])
    return meta


# ---------------------------------------------------------------------- the checks
def _check_meta_values(where: str, belt: Any, mass: Any, source: Any, license: Any) -> None:
    if not math.isfinite(belt) or belt < 0:
        raise GaitDataError(f"{where}: belt_speed_m_s must be finite and >= 0, got {belt}")
    if not math.isfinite(mass) or not 10.0 <= mass <= 300.0:
        raise GaitDataError(f"{where}: subject_mass_kg must be in [10, 300] kg, got {mass}")
    for key, value in (("source", source), ("license", license)):
        if not isinstance(value, str) or not value.strip():
            raise GaitDataError(f"{where}: '{key}' must be a non-empty string, got {value!r}")


def _check_time(where: str, t: np.ndarray) -> None:
    n = t.size
    if n < MIN_ROWS:
        raise GaitDataError(f"{where}: too few rows ({n}); a cycle needs at least {MIN_ROWS}")
    if not np.all(np.isfinite(t)):
        raise GaitDataError(f"{where}: time column 't' contains NaN/inf")
    if t[0] != 0.0:
        raise GaitDataError(f"{where}: time must start at t[0] = 0 (heel strike), got t[0] = {t[0]:g} s")
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise GaitDataError(
            f"{where}: time is not increasing (non-monotone) at row {i + 2}: t = {t[i]:g} s then {t[i + 1]:g} s"
        )
    dt = (t[-1] - t[0]) / (n - 1)
    deviation = np.abs(t - dt * np.arange(n))
    if deviation.max() > TIME_TOL_REL * n * dt:
        i = int(np.argmax(deviation))
        raise GaitDataError(
            f"{where}: time is not uniformly sampled (non-uniform): t at row {i + 2} deviates "
            f"by {deviation[i]:.3g} s from the uniform grid dt = {dt:.6g} s"
        )
    if dt > 1.0 / MIN_RATE_HZ * (1 + 1e-9):
        raise GaitDataError(f"{where}: sampling rate {1 / dt:.4g} Hz is too low (needs >= {MIN_RATE_HZ:g} Hz)")


def _check_units_and_lengths(where: str, c: GaitCycle) -> None:
    for field in ("hip", "knee", "ankle", "toe", "cop"):
        peak = float(np.abs(getattr(c, field)).max())
        if peak > MAX_COORD_M:
            raise GaitDataError(
                f"{where}: '{field}' coordinates reach {peak:.4g}, more than {MAX_COORD_M} m: "
                "units look like millimetres (positions must be in metres)"
            )
    for label, a, b in (("knee-ankle", c.knee, c.ankle), ("hip-knee", c.hip, c.knee)):
        length = np.linalg.norm(a - b, axis=1)
        if length.max() > MAX_COORD_M:
            raise GaitDataError(
                f"{where}: {label} segment length reaches {length.max():.4g}: units look like "
                "millimetres (positions must be in metres)"
            )
        lo, hi = SEGMENT_RANGE_M
        if length.min() < lo or length.max() > hi:
            raise GaitDataError(
                f"{where}: implausible {label} segment length {length.min():.3f}-"
                f"{length.max():.3f} m (expected within [{lo}, {hi}] m); check the columns"
            )


def _check_force_units(where: str, grf_y: np.ndarray, mass_kg: float) -> None:
    weight = mass_kg * GRAVITY
    peak = float(grf_y.max())
    if peak < MIN_PEAK_FRACTION_BW * weight:
        raise GaitDataError(
            f"{where}: peak grf_y {peak:.4g} is below {MIN_PEAK_FRACTION_BW} body weights "
            f"({weight:.0f} N for {mass_kg:g} kg): forces look like kN (must be N), "
            "or subject_mass_kg is wrong"
        )


def _check_phases(where: str, grf_y: np.ndarray, mass_kg: float) -> None:
    limit = STANCE_FRACTION_BW * mass_kg * GRAVITY
    if grf_y.max() <= limit:
        raise GaitDataError(
            f"{where}: no stance phase: grf_y never exceeds {limit:.0f} N "
            f"({STANCE_FRACTION_BW:.0%} of body weight; forces in kN would also look like this)"
        )
    if grf_y.min() >= limit:
        raise GaitDataError(
            f"{where}: no swing phase: grf_y never falls below {limit:.0f} N "
            f"({STANCE_FRACTION_BW:.0%} of body weight); a cycle must contain the swing"
        )


def _check_periodic(where: str, c: GaitCycle) -> None:
    table = np.column_stack([getattr(c, p) for p in POINTS])
    names = [f"{p}_{a}" for p in POINTS for a in "xy"]
    wrap = np.abs(table[0] - table[-1])
    # the largest step between samples, leaving out the step into the last sample (a bad last
    # sample must not widen its own tolerance)
    step = np.abs(np.diff(table[:-1], axis=0)).max(axis=0)
    tol = PERIODIC_FACTOR * step + 1e-9 * (1.0 + np.abs(table).max(axis=0))
    bad = np.flatnonzero(wrap > tol)
    if bad.size:
        j = int(bad[np.argmax(wrap[bad] / tol[bad])])
        raise GaitDataError(
            f"{where}: the cycle is not periodic: '{names[j]}' jumps by {wrap[j]:.4g} from the "
            f"last sample back to the first (largest step between samples {step[j]:.3g}); "
            "the sample "
            "after the last must equal the first. Hint: blend the end of the cycle into the "
            "data preceding its start (exo_env.gait.processing.periodic_blend) and use a frame "
            "in which the hip does not progress (processing.overground_to_treadmill)"
        )


def check_plausible(where: str, c: GaitCycle) -> None:
    """Refuse a well-formed cycle that is not a plausible human walk (:class:`GaitDataError`
    naming ``where`` and the quantity): walking direction, knee angle range, angular
    acceleration and jerk of the shank, thigh and knee angles, ground reaction force against
    body weight, belt speed and its agreement with the stance foot. Thresholds: the module's
    constants, documented with their reasons in ``data/gait/README.md``."""
    foot = float(np.mean(c.toe[:, 0] - c.ankle[:, 0]))
    if foot <= 0.0:
        raise GaitDataError(
            f"{where}: the foot points in -x (toe behind the ankle by {-foot * 100:.1f} cm on average): x must be "
            "the walking direction; the data look mirrored (negate every *_x column)"
        )
    angles = c.segment_angles()
    psi = np.degrees(angles["psi"])
    lo, hi = KNEE_ANGLE_RANGE_DEG
    if psi.min() < lo or psi.max() > hi:
        raise GaitDataError(
            f"{where}: knee angle psi reaches {psi.min():.0f}-{psi.max():.0f} deg, outside the human range "
            f"[{lo:.0f}, {hi:.0f}] deg (180 = straight, flexion below; walking spans about 110-185): check the "
            "joint columns and that x is the walking direction"
        )
    for label, key in (("shank angle phi2", "phi2"), ("thigh angle phi3", "phi3"), ("knee angle psi", "psi")):
        acc = float(np.abs(c.derivative(angles[key], 2)).max())
        jerk = float(np.abs(c.derivative(angles[key], 3)).max())
        if acc > MAX_ANGULAR_ACC_RAD_S2 or jerk > MAX_ANGULAR_JERK_RAD_S3:
            what, value, limit, unit = (
                ("acceleration", acc, MAX_ANGULAR_ACC_RAD_S2, "rad/s^2")
                if acc > MAX_ANGULAR_ACC_RAD_S2
                else ("jerk", jerk, MAX_ANGULAR_JERK_RAD_S3, "rad/s^3")
            )
            raise GaitDataError(
                f"{where}: the {label} has an angular {what} of {value:.4g} {unit} (walking stays below "
                f"{limit:.4g}): positions with noise, or upsampled by linear interpolation (at "
                f"{1 / c.dt_s:.0f} Hz); low-pass filter the positions (e.g. 6 Hz) or resample smoothly"
            )
    weight = c.subject_mass_kg * GRAVITY
    peak = float(c.grf[:, 1].max()) / weight
    if peak > MAX_GRF_Y_BW:
        raise GaitDataError(
            f"{where}: grf_y peaks at {peak:.2f} body weights ({c.subject_mass_kg:g} kg), more than the "
            f"{MAX_GRF_Y_BW:g} of walking: check subject_mass_kg and the force units and scale"
        )
    belt = c.belt_speed_m_s
    if belt > MAX_BELT_SPEED_M_S:
        raise GaitDataError(
            f"{where}: belt_speed_m_s = {belt:g} m/s is not a walking speed (at most {MAX_BELT_SPEED_M_S:g} m/s)"
        )
    stance = c.grf[:, 1] > FOOT_FLAT_FRACTION_BW * weight
    if stance.any():
        foot_speed = -float(np.median(c.derivative(c.ankle[:, 0])[stance]))  # moves back with the belt
        rel, abs_tol = STANCE_SPEED_TOL
        if abs(foot_speed - belt) > rel * belt + abs_tol:
            raise GaitDataError(
                f"{where}: belt_speed_m_s = {belt:g} m/s, but the ankle moves back at {foot_speed:.3g} m/s in "
                "stance: in the project's frame (the hip does not progress) the stance foot moves with the belt; "
                "check belt_speed_m_s and the frame (exo_env.gait.processing.overground_to_treadmill)"
            )
