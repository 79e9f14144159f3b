"""Readers for OpenSim files: markers (.trc), tables (.mot/.sto) and model geometry (.osim).

Frames: OpenSim's ground has x forward, y up, z to the right; rotations about z are sagittal and
counter-clockwise seen from +z (from the subject's right). For a right leg this is the project's
sagittal frame with no mirroring. Every reader raises :class:`GaitDataError` naming the file on
malformed input.

Only the parts of the .osim format needed for sagittal forward kinematics and segment inertia
are read (OpenSim 4 format): bodies (mass, mass centre, inertia), joints with their parent/child
offset frames, CustomJoint transform axes with their functions (LinearFunction, Constant,
PolynomialFunction, SimmSpline, NaturalCubicSpline and MultiplierFunction of any of these: those
of the Gait2354, Gait2392, Rajagopal 2016 and Lai-Arnold knees), and the MarkerSet.
"""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from exo_env.gait.cycle import GaitDataError


# ============================================================================ tables
@dataclasses.dataclass(frozen=True)
class MarkerData:
    """Marker trajectories of a .trc file, converted to metres.

    ``markers[name]`` has shape (n, 3): x, y, z in the file's (OpenSim ground) frame, m.
    ``time`` is the file's Time column, s (often rounded to 1 ms: use ``rate_hz`` for spacing).
    """

    path: Path
    time: np.ndarray
    rate_hz: float
    markers: dict[str, np.ndarray]
    units: str  # length unit stated in the file


@dataclasses.dataclass(frozen=True)
class TableData:
    """A .mot/.sto table: ``time`` (s) and ``columns[name]`` (values as in the file).

    ``in_degrees`` is the header's ``inDegrees`` flag (rotational coordinates in degrees).
    """

    path: Path
    time: np.ndarray
    columns: dict[str, np.ndarray]
    in_degrees: bool
    header: dict[str, str]

    def column(self, name: str) -> np.ndarray:
        """The named column; a missing name raises :class:`GaitDataError` naming the file."""
        if name not in self.columns:
            raise GaitDataError(f"{self.path}: missing column '{name}' (columns: {', '.join(self.columns)})")
        return self.columns[name]


_LENGTH_TO_M = {
    "mm": 1e-3,
    "millimeters": 1e-3,
    "millimetres": 1e-3,
    "cm": 1e-2,
    "centimeters": 1e-2,
    "centimetres": 1e-2,
    "m": 1.0,
    "meters": 1.0,
    "metres": 1.0,
}
TRC_REQUIRED_KEYS = ("DataRate", "NumMarkers", "Units")


def _read_lines(path: Path) -> list[str]:
    """The lines of a text file (UTF-8 with or without a byte-order mark, else Latin-1, which
    every byte decodes: marker names of Windows exports), line ends LF, CRLF or CR."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise GaitDataError(f"{path}: cannot read the file ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    return text.splitlines()


def _tab_cells(line: str) -> list[str]:
    """The tab-separated cells of ``line``, stripped, without the empty cells at its end (some
    writers end every line with a tab, others pad the header rows with tabs)."""
    cells = [c.strip() for c in line.split("\t")]
    while cells and not cells[-1]:
        cells.pop()
    return cells


def _trc_header(path: Path, key_line: str, value_line: str) -> tuple[dict[str, str], str]:
    """The header of a .trc (line 2: keys, line 3: their values) as {key: value}, and a note for
    the error messages when the two rows have different counts ('' otherwise).

    Keys and values never contain white space, so both rows are split on runs of white space
    (several tabs, spaces) and matched by position. Only if the counts then differ are they
    matched by tab column: an empty value cell in the middle, or the last values left out."""
    keys, values = key_line.split(), value_line.split()
    if len(keys) == len(values):
        return dict(zip(keys, values)), ""
    note = f" (line 3 has {len(values)} values for the {len(keys)} keys of line 2: {', '.join(keys)})"
    key_cells, value_cells = _tab_cells(key_line), _tab_cells(value_line)
    aligned = len(value_cells) == len(key_cells) or (all(key_cells) and len(value_cells) < len(key_cells))
    if aligned and sum(bool(k) for k in key_cells) == len(keys):
        value_cells += [""] * (len(key_cells) - len(value_cells))
        return {k: v for k, v in zip(key_cells, value_cells) if k}, note
    raise GaitDataError(f"{path}: header{note.replace(' (', ': ', 1).rstrip(')')}; expected one value under each key")


def _trc_header_value(path: Path, header: dict[str, str], key: str, note: str) -> str:
    """The value of ``key`` (case-insensitive) in a .trc header (``note``: see :func:`_trc_header`)."""
    lowered = {k.lower(): v for k, v in header.items()}
    value = lowered.get(key.lower(), "")
    if not value:
        what = "no value" if key.lower() in lowered else "no key"
        raise GaitDataError(
            f"{path}: header line 2/3 has {what} '{key}' (keys: {', '.join(header) or 'none'}); "
            f"a .trc header needs {', '.join(TRC_REQUIRED_KEYS)}{note}"
        )
    return value


def _is_frame_label(cell: str) -> bool:
    return cell.lower().replace(" ", "").startswith("frame")


def _is_time_label(cell: str) -> bool:
    return cell.lower().startswith("time")


def read_trc(path: str | Path, allow_gaps: bool = False) -> MarkerData:
    """Read a .trc marker file (Motion Analysis "track row column" layout, as OpenSim writes it
    and as Vicon, Motive and others export it).

    Layout: line 1 ``PathFileType ...``; line 2 header keys and line 3 their values
    (``DataRate``, ``NumMarkers`` and ``Units`` are needed; any white space between cells);
    line 4 ``Frame#``, ``Time`` and the marker names, each over its X, Y, Z columns; line 5 the
    coordinate labels ``X1 Y1 Z1 X2 ...``; then one row per frame (blank lines ignored).
    Coordinates are converted to metres with ``Units`` (mm, cm or m). Empty cells are gaps: they
    raise :class:`GaitDataError` unless ``allow_gaps``, in which case the marker is NaN in that
    row. Every error names the file, the line and what was expected.
    """
    path = Path(path)
    if not path.is_file():
        raise GaitDataError(f"{path}: marker file not found")
    lines = _read_lines(path)
    first = lines[0].split()[:1] if lines else []
    if first != ["PathFileType"]:
        got = lines[0][:40] if lines else "an empty file"
        raise GaitDataError(f"{path}: not a .trc file: expected 'PathFileType' on line 1, got {got!r}")
    if len(lines) < 5:
        raise GaitDataError(f"{path}: the .trc header needs 5 lines (PathFileType, keys, values, names, X1 Y1 Z1 ...)")
    header, note = _trc_header(path, lines[1], lines[2])
    rate_text, count_text, units_text = (_trc_header_value(path, header, k, note) for k in TRC_REQUIRED_KEYS)
    try:
        rate = float(rate_text)
    except ValueError:
        rate = math.nan
    if not (math.isfinite(rate) and rate > 0):
        raise GaitDataError(
            f"{path}: line 3: DataRate {rate_text!r} is not a sampling rate (expected a number > 0, Hz){note}"
        )
    try:
        count = float(count_text)
    except ValueError:
        count = math.nan
    n_markers = int(count) if math.isfinite(count) and count.is_integer() else 0
    if n_markers < 1:
        raise GaitDataError(
            f"{path}: line 3: NumMarkers {count_text!r} is not a marker count (expected an integer >= 1){note}"
        )
    units = units_text.lower()
    if units not in _LENGTH_TO_M:
        raise GaitDataError(
            f"{path}: line 3: Units {units_text!r} (the value under 'Units' on line 2) is not a length unit; "
            f"expected mm, cm or m{note}"
        )

    # leading columns (Frame#, Time, ...): those before X1 on line 5
    labels = [c.strip() for c in lines[4].split("\t")]
    lead = next((i for i, c in enumerate(labels) if c.upper() in ("X1", "X01")), None)
    name_cells = [c.strip() for c in lines[3].split("\t")]
    if len(name_cells) < 2:
        name_cells = lines[3].split()
    if lead is None:
        lead = 2
    if not name_cells or not _is_frame_label(name_cells[0]):
        got = name_cells[0] if name_cells else ""
        raise GaitDataError(f"{path}: line 4 must start with the frame column 'Frame#', got {got!r}")
    time_col = next((i for i, c in enumerate(name_cells[:lead]) if _is_time_label(c)), None)
    names = _trc_marker_names(path, name_cells, lead, n_markers)

    width = lead + 3 * n_markers
    rows = []
    numbers = []
    for line_no, line in enumerate(lines[5:], start=6):
        if not line.strip():
            continue
        cells = _tab_cells(line)
        if len(cells) != width and len(line.split()) == width:
            cells = line.split()  # several tabs, or spaces, between the values (then there are no gaps)
        if len(cells) > width:
            raise GaitDataError(
                f"{path}: line {line_no} has {len(cells)} values, expected at most {width} "
                f"({lead} leading columns and X, Y, Z of the {n_markers} markers of line 4)"
            )
        cells += [""] * (width - len(cells))  # trailing gaps: some writers leave them out
        row = []
        for j, cell in enumerate(cells):
            if not cell:
                row.append(math.nan)
                continue
            try:
                row.append(float(cell))
            except ValueError:
                raise GaitDataError(
                    f"{path}: line {line_no}, column {_trc_column_label(name_cells, names, lead, j)}: "
                    f"non-numeric value {cell!r} (expected a number, or an empty cell for a gap)"
                ) from None
        rows.append(row)
        numbers.append(line_no)
    if not rows:
        raise GaitDataError(f"{path}: no data rows after the 5 header lines")
    data = np.array(rows)
    if time_col is not None:
        time = data[:, time_col]
        missing = np.flatnonzero(~np.isfinite(time))
        if missing.size:
            raise GaitDataError(f"{path}: line {numbers[missing[0]]}: missing Time value")
    else:  # no Time column: frame numbers at the stated rate
        frames = data[:, 0]
        if not np.all(np.isfinite(frames)):
            raise GaitDataError(f"{path}: line {numbers[int(np.argmax(~np.isfinite(frames)))]}: missing frame number")
        time = (frames - frames[0]) / rate
    step = np.diff(time)
    if np.any(step <= 0):
        k = int(np.argmax(step <= 0))
        raise GaitDataError(
            f"{path}: line {numbers[k + 1]}: Time {time[k + 1]:g} s is not after the previous row's {time[k]:g} s "
            "(the Time column is not increasing)"
        )
    coords = data[:, lead:]
    for k, name in enumerate(names):
        block = coords[:, 3 * k : 3 * k + 3]
        partial = np.isnan(block).any(axis=1)
        if partial.any():
            if not allow_gaps:
                i = int(np.argmax(partial))
                raise GaitDataError(
                    f"{path}: line {numbers[i]}: marker '{name}' has a blank coordinate (a gap); "
                    "fill gaps first or pass allow_gaps=True"
                )
            block[partial] = np.nan  # a marker half blank is missing in that row
    scale = _LENGTH_TO_M[units]
    markers = {name: coords[:, 3 * k : 3 * k + 3] * scale for k, name in enumerate(names)}
    return MarkerData(path=path, time=time, rate_hz=rate, markers=markers, units=units)


def _trc_marker_names(path: Path, cells: list[str], lead: int, n_markers: int) -> list[str]:
    """Marker names of line 4 of a .trc: each above its X column (lead + 3 k), the two cells after
    it empty. A file that separates the names otherwise (one tab, spaces) gives them in order."""
    body = cells[lead:]
    while body and not body[-1]:
        body.pop()
    named = [i for i, c in enumerate(body) if c]
    if named and all(i % 3 == 0 for i in named) and named[-1] == 3 * (n_markers - 1):
        names = [body[3 * k] if 3 * k < len(body) else "" for k in range(n_markers)]
        names = [n or f"unnamed marker {k + 1}" for k, n in enumerate(names)]
    else:
        names = [c for c in body if c]
    if len(names) != n_markers:
        raise GaitDataError(
            f"{path}: the header says {n_markers} markers (NumMarkers, line 3), line 4 names {len(names)}"
        )
    seen = set()
    for name in names:
        if name in seen:
            raise GaitDataError(f"{path}: line 4: marker name '{name}' appears twice (duplicated marker names)")
        seen.add(name)
    return names


def _trc_column_label(cells: list[str], names: list[str], lead: int, j: int) -> str:
    """Human name of data column ``j`` of a .trc ('Time', "marker 'A' Y")."""
    if j < lead:
        return repr(cells[j]) if j < len(cells) and cells[j] else str(j + 1)
    k, axis = divmod(j - lead, 3)
    return f"{j + 1} (marker '{names[k]}' {'XYZ'[axis]})"


def _table_cells(line: str, width: int | None = None) -> list[str]:
    """The cells of a .mot/.sto line: tab separated (OpenSim; a label may hold spaces), else
    comma separated, else separated by spaces. A row of ``width`` columns written with runs of
    tabs or spaces is split on the runs."""
    if "\t" in line:
        cells = _tab_cells(line)
    elif "," in line:
        cells = [c.strip() for c in line.split(",")]
    else:
        cells = line.split()
    if width is not None and len(cells) != width and len(line.split()) == width:
        cells = line.split()
    return cells


def read_mot(path: str | Path) -> TableData:
    """Read an OpenSim .mot or .sto table: header lines up to ``endheader``, then a line of
    column names (the first is ``time``), then numeric rows (tab, comma or space separated).
    Every error names the file, the line (and column) and what was expected."""
    path = Path(path)
    if not path.is_file():
        raise GaitDataError(f"{path}: table file not found")
    lines = _read_lines(path)
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise GaitDataError(
            f"{path}: no 'endheader' line (not an OpenSim .mot/.sto: its header ends with a line 'endheader', "
            "then a line of column names starting with 'time')"
        ) from None
    header: dict[str, str] = {}
    for line in lines[:end]:
        if "=" in line:
            key, _, value = line.partition("=")
            header[key.strip()] = value.strip()
    body = [(i + 1, line) for i, line in enumerate(lines[end + 1 :], start=end + 1) if line.strip()]
    if not body:
        raise GaitDataError(f"{path}: no column names after 'endheader' (line {end + 1})")
    names_line, names_text = body[0]
    names = _table_cells(names_text)
    if "" in names:  # runs of tabs between the labels
        names = names_text.split()
    if not names or names[0].lower() != "time":
        raise GaitDataError(
            f"{path}: line {names_line}: the first column must be 'time', got {names[0] if names else ''!r}"
        )
    duplicated = sorted({n for n in names if names.count(n) > 1})
    if duplicated:
        raise GaitDataError(f"{path}: line {names_line}: duplicated column names {', '.join(duplicated)}")
    rows = []
    for line_no, line in body[1:]:
        cells = _table_cells(line, len(names))
        if len(cells) != len(names):
            raise GaitDataError(
                f"{path}: line {line_no} has {len(cells)} values, expected {len(names)} (one per column named on "
                f"line {names_line})"
            )
        row = []
        for name, cell in zip(names, cells):
            try:
                value = float(cell)
            except ValueError:
                raise GaitDataError(
                    f"{path}: line {line_no}, column '{name}': non-numeric value {cell!r} (expected a number)"
                ) from None
            if not math.isfinite(value):
                raise GaitDataError(
                    f"{path}: line {line_no}, column '{name}': NaN/inf value (expected a finite number)"
                )
            row.append(value)
        rows.append(row)
    if not rows:
        raise GaitDataError(f"{path}: no data rows after the column names of line {names_line}")
    data = np.array(rows)
    for key, actual in (("nRows", data.shape[0]), ("nColumns", data.shape[1])):
        if key in header:
            try:
                stated = int(header[key])
            except ValueError:
                raise GaitDataError(f"{path}: header {key}={header[key]!r} is not an integer") from None
            if stated != actual:
                raise GaitDataError(f"{path}: header says {key}={stated}, file has {actual}")
    time = data[:, 0]
    step = np.diff(time)
    if np.any(step <= 0):
        k = int(np.argmax(step <= 0))
        raise GaitDataError(
            f"{path}: line {body[k + 2][0]}: time {time[k + 1]:g} s is not after the previous row's {time[k]:g} s "
            "(the time column is not increasing)"
        )
    in_degrees = header.get("inDegrees", "no").lower() in ("yes", "true", "1")
    columns = {name: data[:, j] for j, name in enumerate(names) if j > 0}
    return TableData(path=path, time=time, columns=columns, in_degrees=in_degrees, header=header)


read_sto = read_mot


# ============================================================================ model
@dataclasses.dataclass(frozen=True)
class Body:
    """A rigid body: mass, kg; mass centre in the body frame, m; inertia about the mass centre
    in the body frame (Ixx, Iyy, Izz, Ixy, Ixz, Iyz), kg m^2."""

    name: str
    mass: float
    mass_center: np.ndarray
    inertia: np.ndarray


@dataclasses.dataclass(frozen=True)
class OffsetFrame:
    """A frame fixed to ``body``: translation (m) and body-fixed XYZ orientation (rad)."""

    body: str
    translation: np.ndarray
    orientation: np.ndarray


class SimmSpline:
    """OpenSim's SimmSpline: a cubic interpolating spline with the Forsythe-Malcolm-Moler end
    conditions (the third derivative at each end equals that of the cubic through the four
    nearest knots; with three knots, one parabola; with two, a line), extrapolated linearly
    outside the knots. It reproduces cubics exactly.

    OpenSim's NaturalCubicSpline (the knee functions of OpenSim 2 models such as Gait2392) is,
    despite its name, computed by the same code from SIMM, with these end conditions, not with a
    zero second derivative at the ends: both are read into this class."""

    def __init__(self, x: np.ndarray, y: np.ndarray) -> None:
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.shape != y.shape or x.ndim != 1 or x.size < 2 or np.any(np.diff(x) <= 0):
            raise ValueError("SimmSpline needs >= 2 knots with increasing x and matching y")
        self.x, self.y = x, y
        n = x.size
        h = np.diff(x)
        if n == 2:
            slope = (y[1] - y[0]) / h[0]
            self.b = np.full(2, slope)
            self.c = np.zeros(2)
            self.d = np.zeros(2)
            return
        # Tridiagonal system for sigma_i = s''(x_i) / 6 (diagonal b, off-diagonal h).
        diag = np.empty(n)
        rhs = np.empty(n)
        slopes = np.diff(y) / h
        diag[1:-1] = 2.0 * (h[:-1] + h[1:])
        rhs[1:-1] = slopes[1:] - slopes[:-1]
        diag[0], diag[-1] = -h[0], -h[-1]
        rhs[0] = rhs[-1] = 0.0
        if n > 3:
            # third divided differences of the first and last four knots
            dd_first = rhs[2] / (x[3] - x[1]) - rhs[1] / (x[2] - x[0])
            dd_last = rhs[-2] / (x[-1] - x[-3]) - rhs[-3] / (x[-2] - x[-4])
            rhs[0] = dd_first * h[0] ** 2 / (x[3] - x[0])
            rhs[-1] = -dd_last * h[-1] ** 2 / (x[-1] - x[-4])
        off = np.append(h, 0.0)
        for i in range(1, n):  # forward elimination
            factor = off[i - 1] / diag[i - 1]
            diag[i] -= factor * off[i - 1]
            rhs[i] -= factor * rhs[i - 1]
        sigma = np.empty(n)
        sigma[-1] = rhs[-1] / diag[-1]
        for i in range(n - 2, -1, -1):  # back substitution
            sigma[i] = (rhs[i] - off[i] * sigma[i + 1]) / diag[i]
        self.b = np.empty(n)
        self.b[:-1] = slopes - h * (sigma[1:] + 2.0 * sigma[:-1])
        self.b[-1] = slopes[-1] + h[-1] * (sigma[-2] + 2.0 * sigma[-1])
        self.c = 3.0 * sigma
        self.d = np.append(np.diff(sigma) / h, (sigma[-1] - sigma[-2]) / h[-1])

    def __call__(self, q: np.ndarray | float, derivative: int = 0) -> np.ndarray:
        """Value (or 1st/2nd derivative) at ``q``."""
        q = np.asarray(q, dtype=float)
        k = np.clip(np.searchsorted(self.x, q, side="right") - 1, 0, self.x.size - 2)
        dx = q - self.x[k]
        below, above = q < self.x[0], q > self.x[-1]
        if derivative == 0:
            v = self.y[k] + dx * (self.b[k] + dx * (self.c[k] + dx * self.d[k]))
            v = np.where(below, self.y[0] + (q - self.x[0]) * self.b[0], v)
            return np.where(above, self.y[-1] + (q - self.x[-1]) * self.b[-1], v)
        if derivative == 1:
            v = self.b[k] + dx * (2.0 * self.c[k] + 3.0 * dx * self.d[k])
            return np.where(below, self.b[0], np.where(above, self.b[-1], v))
        if derivative == 2:
            v = 2.0 * self.c[k] + 6.0 * dx * self.d[k]
            return np.where(below | above, 0.0, v)
        raise ValueError("SimmSpline derivative order must be 0, 1 or 2")


@dataclasses.dataclass(frozen=True)
class Function1D:
    """A scalar function of one coordinate q, times ``scale`` (the product of the enclosing
    MultiplierFunctions' factors: the subject's scale factor for the knee).

    ``kind``: ``linear`` (``coefficients`` = slope, intercept: slope q + intercept), ``constant``
    (``value``), ``polynomial`` (``coefficients`` from the highest power to the constant, as
    OpenSim's PolynomialFunction: c0 q^(n-1) + ... + c(n-1)) or ``spline`` (``spline``: SimmSpline
    or NaturalCubicSpline). ``source`` is the OpenSim element it was read from. Units: those of
    the coordinate (rad or m) in, those of the axis (rad or m) out."""

    kind: str
    coefficients: tuple[float, ...] = ()
    value: float = 0.0
    spline: SimmSpline | None = None
    scale: float = 1.0
    source: str = ""

    def __call__(self, q: np.ndarray | float) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if self.kind == "linear":
            slope, intercept = self.coefficients
            out = slope * q + intercept
        elif self.kind == "constant":
            out = np.full_like(q, self.value)
        elif self.kind == "polynomial":
            out = np.zeros_like(q)
            for c in self.coefficients:  # Horner, highest power first
                out = out * q + c
        else:
            out = self.spline(q)
        return self.scale * out


@dataclasses.dataclass(frozen=True)
class TransformAxis:
    """One axis of a CustomJoint's SpatialTransform: ``kind`` rotation/translation about/along
    ``axis`` (parent frame for translations), driven by ``coordinates`` through ``function``."""

    name: str
    kind: str
    axis: np.ndarray
    coordinates: tuple[str, ...]
    function: Function1D


@dataclasses.dataclass(frozen=True)
class Joint:
    """A joint: ``kind`` (PinJoint, CustomJoint, WeldJoint, ...), the parent and child offset
    frames, its coordinates and, for CustomJoints, the transform axes. A PinJoint rotates about
    the z axis of its frames."""

    name: str
    kind: str
    parent: OffsetFrame
    child: OffsetFrame
    coordinates: tuple[str, ...]
    axes: tuple[TransformAxis, ...] = ()


@dataclasses.dataclass(frozen=True)
class Marker:
    """A model marker: ``location`` (m) in the frame of ``body``."""

    name: str
    body: str
    location: np.ndarray


@dataclasses.dataclass(frozen=True)
class OsimModel:
    """The parts of an OpenSim model this project uses."""

    path: Path
    name: str
    bodies: dict[str, Body]
    joints: dict[str, Joint]
    markers: dict[str, Marker]
    gravity: np.ndarray
    credits: str

    @property
    def total_mass(self) -> float:
        """Sum of all body masses, kg."""
        return float(sum(b.mass for b in self.bodies.values()))

    def joint_to_child(self, body: str) -> Joint:
        """The joint whose child frame is attached to ``body``."""
        for joint in self.joints.values():
            if joint.child.body == body:
                return joint
        raise GaitDataError(f"{self.path}: no joint has body '{body}' as its child")

    def marker(self, name: str) -> Marker:
        if name not in self.markers:
            raise GaitDataError(f"{self.path}: model has no marker '{name}'")
        return self.markers[name]


def _floats(path: Path, element: ET.Element | None, what: str, count: int | None) -> np.ndarray:
    if element is None or element.text is None:
        expected = "numbers" if count is None else f"{count} number{'s' if count > 1 else ''}"
        raise GaitDataError(f"{path}: missing <{what}> (expected {expected})")
    try:
        values = np.array([float(v) for v in element.text.split()])
    except ValueError:
        raise GaitDataError(f"{path}: <{what}> is not numeric: {element.text.strip()!r}") from None
    if count is not None and values.size != count:
        raise GaitDataError(f"{path}: <{what}> must hold {count} numbers, got {values.size}")
    if not np.all(np.isfinite(values)):
        raise GaitDataError(f"{path}: <{what}> contains NaN/inf")
    return values


# The function types of CustomJoint axes read (those of the Gait2354, Gait2392, Rajagopal 2016 and
# Lai-Arnold knees); MultiplierFunction may wrap any of them.
FUNCTION_TYPES = ("LinearFunction", "Constant", "PolynomialFunction", "SimmSpline", "NaturalCubicSpline")


def _parse_function(path: Path, element: ET.Element, where: str) -> Function1D:
    kind = element.tag
    here = f"{where}/{kind}"
    if kind == "function":  # OpenSim 3 layout: the function wrapped in a <function> element
        inner = list(element)
        if len(inner) != 1:
            raise GaitDataError(f"{path}: {where}: <function> must hold one function, it holds {len(inner)}")
        return _parse_function(path, inner[0], where)
    if kind == "MultiplierFunction":
        inner_el = element.find("function")
        inner = list(inner_el) if inner_el is not None else []
        if len(inner) != 1:
            raise GaitDataError(
                f"{path}: {here}: expected one function inside its <function> element, found {len(inner)}"
            )
        scale_el = element.find("scale")
        scale = float(_floats(path, scale_el, f"{here}/scale", 1)[0]) if scale_el is not None else 1.0
        base = _parse_function(path, inner[0], here)
        return dataclasses.replace(base, scale=base.scale * scale)
    if kind == "LinearFunction":
        coefficients = _floats(path, element.find("coefficients"), f"{here}/coefficients", 2)
        return Function1D("linear", coefficients=tuple(coefficients), source=kind)
    if kind == "Constant":
        value = _floats(path, element.find("value"), f"{here}/value", 1)[0]
        return Function1D("constant", value=float(value), source=kind)
    if kind == "PolynomialFunction":
        coefficients = _floats(path, element.find("coefficients"), f"{here}/coefficients", None)
        if coefficients.size == 0:
            raise GaitDataError(
                f"{path}: <{here}/coefficients> is empty; expected the coefficients, highest power first"
            )
        return Function1D("polynomial", coefficients=tuple(float(c) for c in coefficients), source=kind)
    if kind in ("SimmSpline", "NaturalCubicSpline"):
        x = _floats(path, element.find("x"), f"{here}/x", None)
        y = _floats(path, element.find("y"), f"{here}/y", x.size)
        try:
            return Function1D("spline", spline=SimmSpline(x, y), source=kind)
        except ValueError as exc:
            raise GaitDataError(f"{path}: {here}: {exc}") from None
    raise GaitDataError(
        f"{path}: {where}: unsupported function type <{kind}> (supported: {', '.join(FUNCTION_TYPES)}, "
        "and MultiplierFunction of any of them)"
    )


def _body_name(path: Path, socket: str | None, where: str) -> str:
    if not socket:
        raise GaitDataError(f"{path}: {where}: missing socket to a body")
    name = socket.strip().rstrip("/").split("/")[-1]
    return name


def read_osim(path: str | Path) -> OsimModel:
    """Parse an OpenSim 4 model file (.osim) into an :class:`OsimModel`."""
    path = Path(path)
    if not path.is_file():
        raise GaitDataError(f"{path}: model file not found")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise GaitDataError(f"{path}: not valid XML ({exc})") from None
    model = root.find("Model")
    if model is None:
        raise GaitDataError(f"{path}: no <Model> element (not an OpenSim model)")
    if model.find(".//JointSet") is None:
        raise GaitDataError(
            f"{path}: no <JointSet>: OpenSim 3 layout (joints inside bodies) is not supported; "
            "open and save the model with OpenSim 4"
        )
    units = (model.findtext("length_units") or "meters").strip().lower()
    if units not in ("meters", "m"):
        raise GaitDataError(f"{path}: length_units {units!r} not supported (meters only)")

    bodies: dict[str, Body] = {}
    for el in model.iterfind("./BodySet/objects/Body"):
        name = el.get("name", "")
        where = f"body '{name}'"
        mass = float(_floats(path, el.find("mass"), f"{where}/mass", 1)[0])
        if mass < 0:
            raise GaitDataError(f"{path}: {where}: negative mass {mass}")
        bodies[name] = Body(
            name=name,
            mass=mass,
            mass_center=_floats(path, el.find("mass_center"), f"{where}/mass_center", 3),
            inertia=_floats(path, el.find("inertia"), f"{where}/inertia", 6),
        )
    if not bodies:
        raise GaitDataError(f"{path}: no bodies in <BodySet>")

    joints: dict[str, Joint] = {}
    joint_list = model.find(".//JointSet/objects")
    for el in list(joint_list) if joint_list is not None else []:
        name = el.get("name", "")
        where = f"joint '{name}'"
        frames = {}
        for fr in el.iterfind("./frames/PhysicalOffsetFrame"):
            frames[fr.get("name", "")] = OffsetFrame(
                body=_body_name(path, fr.findtext("socket_parent"), where),
                translation=_floats(path, fr.find("translation"), f"{where}/translation", 3),
                orientation=_floats(path, fr.find("orientation"), f"{where}/orientation", 3),
            )
        sides = []
        for socket in ("socket_parent_frame", "socket_child_frame"):
            ref = (el.findtext(socket) or "").strip()
            if ref in frames:
                sides.append(frames[ref])
            elif ref:  # connected directly to a body (or ground)
                sides.append(OffsetFrame(_body_name(path, ref, where), np.zeros(3), np.zeros(3)))
            else:
                raise GaitDataError(f"{path}: {where}: missing <{socket}>")
        coords = tuple(c.get("name", "") for c in el.iterfind("./coordinates/Coordinate"))
        axes = []
        for ax in el.iterfind("./SpatialTransform/TransformAxis"):
            ax_name = ax.get("name", "")
            ax_where = f"{where}/{ax_name}"
            func_el = next((c for c in ax if c.tag not in ("coordinates", "axis") and isinstance(c.tag, str)), None)
            if func_el is None:
                raise GaitDataError(f"{path}: {ax_where}: no function (expected one of {', '.join(FUNCTION_TYPES)})")
            axes.append(
                TransformAxis(
                    name=ax_name,
                    kind="rotation" if ax_name.startswith("rotation") else "translation",
                    axis=_floats(path, ax.find("axis"), f"{ax_where}/axis", 3),
                    coordinates=tuple((ax.findtext("coordinates") or "").split()),
                    function=_parse_function(path, func_el, ax_where),
                )
            )
        joints[name] = Joint(
            name=name, kind=el.tag, parent=sides[0], child=sides[1], coordinates=coords, axes=tuple(axes)
        )

    markers: dict[str, Marker] = {}
    for el in model.iterfind("./MarkerSet/objects/Marker"):
        name = el.get("name", "")
        markers[name] = Marker(
            name=name,
            body=_body_name(path, el.findtext("socket_parent_frame"), f"marker '{name}'"),
            location=_floats(path, el.find("location"), f"marker '{name}'/location", 3),
        )
    gravity_el = model.find("gravity")
    gravity = _floats(path, gravity_el, "gravity", 3) if gravity_el is not None else np.array([0.0, -9.80665, 0.0])
    return OsimModel(
        path=path,
        name=model.get("name", path.stem),
        bodies=bodies,
        joints=joints,
        markers=markers,
        gravity=gravity,
        credits=(model.findtext("credits") or ""),
    )
