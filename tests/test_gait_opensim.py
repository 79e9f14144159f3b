"""OpenSim readers (.trc, .mot/.sto, .osim) on small files written by the tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from exo_env.gait import GaitDataError
from exo_env.gait.cycle import DATA_DIR
from exo_env.gait.opensim import SimmSpline, read_mot, read_osim, read_sto, read_trc

TRIAL = DATA_DIR / "opensim-gait10dof18musc"


def trc_text(units: str = "mm", rows: list[str] | None = None, n_markers: int = 2, names: str = "A\t\t\tB\t\t") -> str:
    rows = (
        rows
        if rows is not None
        else [
            "1\t0.000\t1000.0\t500.0\t10.0\t2000.0\t100.0\t-5.0",
            "2\t0.010\t1010.0\t501.0\t11.0\t2010.0\t101.0\t-5.5",
            "3\t0.020\t1020.0\t502.0\t12.0\t2020.0\t102.0\t-6.0",
        ]
    )
    return (
        "\n".join(
            [
                "PathFileType\t4\t(X/Y/Z)\tsmall.trc",
                "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
                f"100.00\t100.00\t3\t{n_markers}\t{units}\t100.00\t1\t3",
                f"Frame#\tTime\t{names}",
                "\t\tX1\tY1\tZ1\tX2\tY2\tZ2",
                "",
                *rows,
            ]
        )
        + "\n"
    )


def mot_text(
    header: str = "nRows=3\nnColumns=3\ninDegrees=yes",
    rows: list[str] | None = None,
    columns: str = "time\tknee_angle_r\tpelvis_tx",
) -> str:
    rows = rows if rows is not None else ["0.00\t-10.0\t0.5", "0.01\t-12.0\t0.51", "0.02\t-14.0\t0.52"]
    return "\n".join(["Coordinates", "version=1", header, "endheader", columns, *rows]) + "\n"


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def expect(exc_info, path: Path, *words: str) -> None:
    message = str(exc_info.value)
    assert path.name in message, message
    for word in words:
        assert word.lower() in message.lower(), message


# ------------------------------------------------------------------------------ .trc
def test_trc_reads_markers_in_metres(tmp_path):
    data = read_trc(write(tmp_path, "small.trc", trc_text()))
    assert data.rate_hz == 100.0
    assert list(data.markers) == ["A", "B"]
    np.testing.assert_allclose(data.markers["A"][1], [1.010, 0.501, 0.011])
    np.testing.assert_allclose(data.markers["B"][:, 2], [-0.005, -0.0055, -0.006])
    np.testing.assert_allclose(data.time, [0.0, 0.01, 0.02])


def test_trc_in_metres_is_not_rescaled(tmp_path):
    data = read_trc(write(tmp_path, "m.trc", trc_text(units="m")))
    assert data.markers["A"][0, 0] == 1000.0


@pytest.mark.parametrize(
    "text, words",
    [
        ("hello\nworld\n", ("not a .trc",)),
        (trc_text(n_markers=3), ("3 markers",)),
        (trc_text(units="furlong"), ("unit",)),
        (trc_text(rows=["1\t0.000\t1000.0\tx\t10.0\t2000.0\t100.0\t-5.0"]), ("non-numeric",)),
        (trc_text(rows=["1\t0.000\t1000.0\t\t10.0\t2000.0\t100.0\t-5.0"]), ("gap",)),
        (trc_text(rows=["1\t0.02\t1\t1\t1\t1\t1\t1", "2\t0.01\t1\t1\t1\t1\t1\t1"]), ("not increasing",)),
        (trc_text(rows=[]), ("no data rows",)),
        (trc_text(names="A\t\t\tA\t\t"), ("duplicated",)),
    ],
    ids=["not-trc", "marker-count", "units", "non-numeric", "gap", "time", "empty", "dup"],
)
def test_trc_malformed(tmp_path, text, words):
    path = write(tmp_path, "bad.trc", text)
    with pytest.raises(GaitDataError) as info:
        read_trc(path)
    expect(info, path, *words)


def test_trc_gaps_allowed_on_request(tmp_path):
    path = write(tmp_path, "gap.trc", trc_text(rows=["1\t0.000\t1000.0\t\t10.0\t2000.0\t100.0\t-5.0"]))
    data = read_trc(path, allow_gaps=True)
    assert np.isnan(data.markers["A"][0, 1])


def test_trc_missing_file(tmp_path):
    with pytest.raises(GaitDataError, match="not found"):
        read_trc(tmp_path / "none.trc")


# The same two markers over three frames in the layouts .trc writers use. The expected values are
# the numbers of the rows below converted by hand to metres.
A_M = np.array([[1.000, 0.500, 0.010], [1.010, 0.501, 0.011], [1.020, 0.502, 0.012]])
B_M = np.array([[2.000, 0.100, -0.005], [2.010, 0.101, -0.0055], [2.020, 0.102, -0.006]])
ROWS_MM = [
    ("1000.0", "500.0", "10.0", "2000.0", "100.0", "-5.0"),
    ("1010.0", "501.0", "11.0", "2010.0", "101.0", "-5.5"),
    ("1020.0", "502.0", "12.0", "2020.0", "102.0", "-6.0"),
]
KEYS = (
    "DataRate",
    "CameraRate",
    "NumFrames",
    "NumMarkers",
    "Units",
    "OrigDataRate",
    "OrigDataStartFrame",
    "OrigNumFrames",
)


def layout(
    units: str = "mm",
    scale: float = 1.0,
    key_sep: str = "\t",
    value_sep: str = "\t",
    values: tuple[str, ...] = ("100.00", "100.00", "3", "2", "{units}", "100.00", "1", "3"),
    line_end: str = "\n",
    trailing: str = "",
    names: str = "Frame#\tTime\tA\t\t\tB\t\t",
    blank_line: bool = True,
    first_frame: int = 1,
    time_format: str = "{:.3f}",
    row_sep: str = "\t",
    first_line: str = "PathFileType\t4\t(X/Y/Z)\tlayout.trc",
) -> str:
    """A .trc of the two markers (``scale`` converts the mm of ROWS_MM into ``units``)."""
    head = [
        first_line,
        key_sep.join(KEYS) + trailing,
        value_sep.join(values).format(units=units) + trailing,
        names + trailing,
        "\t\tX1\tY1\tZ1\tX2\tY2\tZ2" + trailing,
    ]
    if blank_line:
        head.append("")
    body = []
    for i, row in enumerate(ROWS_MM):
        cells = [str(first_frame + i), time_format.format(0.01 * i)] + [f"{float(v) * scale:g}" for v in row]
        body.append(row_sep.join(cells) + trailing)
    return line_end.join(head + body) + line_end


LAYOUTS = {
    "opensim": layout(),
    # the newcomer's file: several tabs between the values of the header (the Units value used to be
    # matched to a number)
    "several-tabs-in-values": layout(value_sep="\t\t"),
    "several-tabs-in-keys": layout(key_sep="\t\t\t"),
    "spaces-in-header": layout(
        key_sep="  ", values=("100.00", "100.00", "       3", "2", "{units}", "100.00", "1", "       3")
    ),
    "trailing-tabs": layout(trailing="\t\t\t"),
    "crlf": layout(line_end="\r\n"),
    "cr": layout(line_end="\r"),
    "no-blank-line-before-data": layout(blank_line=False),
    "one-tab-between-names": layout(names="Frame#\tTime\tA\tB"),
    "space-separated-rows": layout(row_sep="   "),
    "first-line-with-spaces": layout(first_line="PathFileType    4   (X/Y/Z) layout.trc"),
    # Motive: metres, frames from 0, times to 0.01 ms
    "motive-metres": layout(units="m", scale=1e-3, first_frame=0, time_format="{:.5f}"),
    # Vicon: frames counted from the trial's first frame, trailing tab on every line
    "vicon-first-frame-245": layout(first_frame=245, time_format="{:.5f}", trailing="\t"),
    "centimetres": layout(units="cm", scale=0.1),
    "units-in-words": layout(units="millimeters"),
}


@pytest.mark.parametrize("name", list(LAYOUTS))
def test_trc_layouts_read_to_the_same_markers(tmp_path, name):
    path = tmp_path / f"{name}.trc"
    path.write_bytes(LAYOUTS[name].encode())
    data = read_trc(path)
    assert data.rate_hz == 100.0 and list(data.markers) == ["A", "B"]
    np.testing.assert_allclose(data.markers["A"], A_M, rtol=0, atol=1e-12)
    np.testing.assert_allclose(data.markers["B"], B_M, rtol=0, atol=1e-12)
    np.testing.assert_allclose(data.time, [0.0, 0.01, 0.02], rtol=0, atol=1e-12)


def test_trc_with_a_byte_order_mark_and_latin1_names(tmp_path):
    bom = tmp_path / "bom.trc"
    bom.write_bytes(b"\xef\xbb\xbf" + layout().encode())
    assert list(read_trc(bom).markers) == ["A", "B"]
    latin = tmp_path / "latin.trc"
    latin.write_bytes(layout(names="Frame#\tTime\tGenou_\xe9\t\t\tB\t\t").encode("latin-1"))
    assert list(read_trc(latin).markers) == ["Genou_\u00e9", "B"]


def test_trc_empty_cells_are_gaps(tmp_path):
    text = layout().splitlines()
    text[6] = "1\t0.000\t\t\t\t2000.0\t100.0\t-5.0"  # A missing in the first row
    text[7] = "2\t0.010\t1010.0\t501.0\t11.0"  # B's cells left out at the end of the row
    text[8] = "3\t0.020\t1020.0\t\t12.0\t2020.0\t102.0\t-6.0"  # one coordinate of A blank
    data = read_trc(write(tmp_path, "gaps.trc", "\n".join(text) + "\n"), allow_gaps=True)
    a, b = data.markers["A"], data.markers["B"]
    assert np.isnan(a[0]).all() and np.isnan(b[1]).all() and np.isnan(a[2]).all()  # a half-blank marker is a gap
    np.testing.assert_allclose(a[1], A_M[1])
    np.testing.assert_allclose(b[[0, 2]], B_M[[0, 2]])
    with pytest.raises(GaitDataError) as info:
        read_trc(tmp_path / "gaps.trc")
    expect(info, tmp_path / "gaps.trc", "line 7", "'A'", "gap")


def test_trc_with_an_unnamed_marker_keeps_the_others_in_place(tmp_path):
    text = layout(values=("100", "100", "3", "3", "mm", "100", "1", "3"), names="Frame#\tTime\tA\t\t\t\t\t\tB\t\t")
    lines = text.splitlines()
    lines[4] = "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3"
    for i in range(6, 9):  # the unnamed marker's columns between A and B
        cells = lines[i].split("\t")
        lines[i] = "\t".join(cells[:5] + ["7", "8", "9"] + cells[5:])
    data = read_trc(write(tmp_path, "unnamed.trc", "\n".join(lines) + "\n"))
    assert list(data.markers) == ["A", "unnamed marker 2", "B"]
    np.testing.assert_allclose(data.markers["B"], B_M)


def test_trc_without_a_time_column_takes_the_frames_at_the_rate(tmp_path):
    lines = layout(names="Frame#\tA\t\t\tB\t\t").splitlines()
    lines[4] = "\tX1\tY1\tZ1\tX2\tY2\tZ2"
    lines[6:] = ["\t".join([str(7 + i), *row]) for i, row in enumerate(ROWS_MM)]
    data = read_trc(write(tmp_path, "notime.trc", "\n".join(lines) + "\n"))
    np.testing.assert_allclose(data.time, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(data.markers["B"], B_M)


@pytest.mark.parametrize(
    "text, words",
    [
        (layout(values=("100", "100", "3", "2", "100", "1", "3")), ("line 3", "units '100'", "7 values", "8 keys")),
        (layout(values=("100", "100", "3", "2", "12", "100", "1", "3")), ("line 3", "units '12'", "mm, cm or m")),
        (layout(key_sep="\t\t", values=("100", "100", "3", "2", "mm", "100", "1")), ("7 values", "8 keys", "each key")),
        (layout(values=("fast", "100", "3", "2", "mm", "100", "1", "3")), ("line 3", "datarate 'fast'", "> 0")),
        (layout(values=("100", "100", "3", "2.5", "mm", "100", "1", "3")), ("numMarkers '2.5'", "integer")),
        (layout().replace("Units", "Unit"), ("no key 'units'", "datarate, nummarkers, units")),
        (layout(names="Sample\tTime\tA\t\t\tB\t\t"), ("line 4", "frame#", "'sample'")),
        (layout().replace("2\t0.010\t1010", "2\t0.010\t1\t2\t3\t1010"), ("line 8", "11 values", "at most 8")),
        (layout().replace("-5.5", "-5.5mm"), ("line 8", "marker 'b' z", "'-5.5mm'", "number")),
        (layout().replace("2\t0.010", "2\t"), ("line 8", "missing time")),
        (layout().replace("0.020", "0.005"), ("line 9", "0.005 s is not after", "0.01 s")),
        (layout(first_line="Version\t4"), ("line 1", "pathfiletype")),
    ],
    ids=[
        "value-left-out",
        "units-a-number",
        "value-count",
        "rate",
        "marker-count-not-integer",
        "no-units-key",
        "no-frame-column",
        "row-too-long",
        "non-numeric-cell",
        "no-time",
        "time-order",
        "first-line",
    ],
)
def test_trc_errors_name_the_line_and_what_was_expected(tmp_path, text, words):
    path = write(tmp_path, "bad.trc", text)
    with pytest.raises(GaitDataError) as info:
        read_trc(path)
    expect(info, path, *words)


# ------------------------------------------------------------------------- .mot/.sto
def test_mot_reads_columns_and_flag(tmp_path):
    table = read_mot(write(tmp_path, "ik.mot", mot_text()))
    assert table.in_degrees
    np.testing.assert_allclose(table.column("knee_angle_r"), [-10, -12, -14])
    np.testing.assert_allclose(table.time, [0, 0.01, 0.02])
    assert table.header["nRows"] == "3"
    sto = read_sto(write(tmp_path, "id.sto", mot_text(header="inDegrees=no")))
    assert not sto.in_degrees


@pytest.mark.parametrize(
    "text, words",
    [
        ("time\tx\n0\t1\n", ("endheader",)),
        (mot_text(header="nRows=4"), ("nrows=4",)),
        (mot_text(header="nColumns=2"), ("ncolumns=2",)),
        (mot_text(rows=["0.0\t1\t2", "0.01\tabc\t2"]), ("non-numeric",)),
        (mot_text(rows=["0.0\t1\t2", "0.01\t2"]), ("2 values",)),
        (mot_text(rows=["0.0\t1\t2", "0.01\tnan\t2"]), ("nan",)),
        (mot_text(header="", columns="frame\tx\ty"), ("time",)),
        (mot_text(header="", rows=["0.01\t1\t2", "0.0\t1\t2"]), ("not increasing",)),
        (mot_text(header="", rows=[]), ("no data rows",)),
    ],
    ids=["no-endheader", "nrows", "ncolumns", "non-numeric", "row-length", "nan", "no-time", "time-order", "empty"],
)
def test_mot_malformed(tmp_path, text, words):
    path = write(tmp_path, "bad.mot", text)
    with pytest.raises(GaitDataError) as info:
        read_mot(path)
    expect(info, path, *words)


@pytest.mark.parametrize(
    "sep, line_end",
    [("\t", "\n"), (",", "\n"), ("   ", "\n"), ("\t\t", "\r\n"), ("\t", "\r")],
    ids=["tabs", "commas", "spaces", "double-tabs-crlf", "cr"],
)
def test_mot_layouts_read_to_the_same_table(tmp_path, sep, line_end):
    rows = [sep.join(r.split("\t")) for r in ["0.00\t-10.0\t0.5", "0.01\t-12.0\t0.51", "0.02\t-14.0\t0.52"]]
    text = mot_text(rows=rows, columns=sep.join(["time", "knee_angle_r", "pelvis_tx"]))
    path = tmp_path / "ik.mot"
    path.write_bytes(text.replace("\n", line_end).encode())
    table = read_mot(path)
    np.testing.assert_allclose(table.column("knee_angle_r"), [-10, -12, -14])
    np.testing.assert_allclose(table.column("pelvis_tx"), [0.5, 0.51, 0.52])
    np.testing.assert_allclose(table.time, [0, 0.01, 0.02])


@pytest.mark.parametrize(
    "text, words",
    [
        (mot_text(rows=["0.0\t1\t2", "0.01\tabc\t2"]), ("line 9", "column 'knee_angle_r'", "'abc'", "number")),
        (mot_text(rows=["0.0\t1\t2", "0.01\t2"]), ("line 9", "2 values", "expected 3", "line 7")),
        (mot_text(rows=["0.0\t1\tinf"]), ("line 8", "column 'pelvis_tx'", "nan/inf")),
        (mot_text(header="", rows=["0.0\t1\t2", "0.02\t1\t2", "0.01\t1\t2"]), ("line 8", "0.01 s is not after")),
        (mot_text(columns="frame\tx\ty"), ("line 7", "first column must be 'time'", "'frame'")),
        (mot_text(columns="time\tx\tx"), ("line 7", "duplicated column names x")),
    ],
    ids=["non-numeric", "row-length", "inf", "time-order", "no-time", "duplicated"],
)
def test_mot_errors_name_the_line_column_and_what_was_expected(tmp_path, text, words):
    path = write(tmp_path, "bad.mot", text)
    with pytest.raises(GaitDataError) as info:
        read_mot(path)
    expect(info, path, *words)


def test_mot_without_force_columns_lists_its_columns(tmp_path):
    from exo_env.gait.recording import read_trc_mot

    trc = write(tmp_path, "m.trc", layout())
    mot = write(tmp_path, "ik.mot", mot_text())
    with pytest.raises(GaitDataError) as info:
        read_trc_mot(trc, mot)
    expect(info, mot, "no force columns", "ground_force_vx", "knee_angle_r, pelvis_tx")


def test_mot_missing_column_names_file(tmp_path):
    path = write(tmp_path, "ik.mot", mot_text())
    with pytest.raises(GaitDataError) as info:
        read_mot(path).column("hip_flexion_r")
    expect(info, path, "missing column", "hip_flexion_r")


def test_shipped_tables():
    ik = read_mot(TRIAL / "subject01_walk_IK.mot")
    assert ik.in_degrees and len(ik.time) == 151
    assert {"pelvis_tilt", "knee_angle_r", "ankle_angle_r"} <= set(ik.columns)
    grf = read_mot(TRIAL / "subject01_walk_grf.mot")
    assert len(grf.time) == 1501
    assert np.all(grf.column("ground_force_py") == -0.0075)
    trc = read_trc(TRIAL / "subject01_walk.trc")
    assert len(trc.markers) == 41 and trc.units == "mm"
    # mm -> m: the heel marker is a few cm above the floor, not metres
    assert 0.03 < trc.markers["R.Heel"][:, 1].min() < 0.1


# ----------------------------------------------------------------------------- .osim
OSIM = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
 <Model name="tiny">
  <gravity>0 -9.80665 0</gravity>
  <BodySet name="bodyset"><objects>
   <Body name="shank"><mass>{mass}</mass><mass_center>0 -0.2 0</mass_center>
    <inertia>0.05 0.005 0.05 0 0 0</inertia></Body>
  </objects></BodySet>
  <JointSet name="jointset"><objects>
   <CustomJoint name="knee">
    <socket_parent_frame>ground_offset</socket_parent_frame>
    <socket_child_frame>shank_offset</socket_child_frame>
    <coordinates><Coordinate name="q"><default_value>0</default_value></Coordinate></coordinates>
    <frames>
     <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent>
      <translation>0 1 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
     <PhysicalOffsetFrame name="shank_offset"><socket_parent>/bodyset/shank</socket_parent>
      <translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
    </frames>
    <SpatialTransform>
     <TransformAxis name="rotation1"><coordinates>q</coordinates><axis>0 0 1</axis>
      <LinearFunction name="function"><coefficients> 1 0</coefficients></LinearFunction>
     </TransformAxis>
     <TransformAxis name="translation1"><coordinates>q</coordinates><axis>1 0 0</axis>
      <MultiplierFunction name="function"><function>{function}</function>
       <scale>2</scale></MultiplierFunction>
     </TransformAxis>
    </SpatialTransform>
   </CustomJoint>
  </objects></JointSet>
  <MarkerSet name="markerset"><objects>
   <Marker name="M"><socket_parent_frame>/bodyset/shank</socket_parent_frame>
    <location>0.1 -0.3 0.02</location></Marker>
  </objects></MarkerSet>
 </Model>
</OpenSimDocument>
"""
SPLINE = "<SimmSpline><x> -1 0 1 2</x><y> 0 0.5 0.25 1</y></SimmSpline>"


def test_osim_tiny_model(tmp_path):
    model = read_osim(write(tmp_path, "tiny.osim", OSIM.format(mass=3.5, function=SPLINE)))
    assert model.total_mass == 3.5
    body = model.bodies["shank"]
    np.testing.assert_allclose(body.mass_center, [0, -0.2, 0])
    assert body.inertia[2] == 0.05
    joint = model.joints["knee"]
    assert joint.kind == "CustomJoint" and joint.parent.body == "ground"
    np.testing.assert_allclose(joint.parent.translation, [0, 1, 0])
    translation = next(a for a in joint.axes if a.name == "translation1")
    assert translation.kind == "translation" and translation.coordinates == ("q",)
    # the MultiplierFunction scale multiplies the spline, which interpolates its knots
    np.testing.assert_allclose(translation.function(np.array([-1, 0, 1, 2.0])), 2 * np.array([0, 0.5, 0.25, 1]))
    assert model.markers["M"].body == "shank"
    assert model.joint_to_child("shank") is joint


@pytest.mark.parametrize(
    "text, words",
    [
        ("<OpenSimDocument><Model", ("not valid xml",)),
        ("<OpenSimDocument></OpenSimDocument>", ("no <model>",)),
        (OSIM.format(mass="heavy", function=SPLINE), ("mass", "not numeric")),
        (OSIM.format(mass=-1, function=SPLINE), ("negative mass",)),
        (OSIM.format(mass=1, function="<PiecewiseLinearFunction/>"), ("unsupported",)),
        (OSIM.format(mass=1, function="<SimmSpline><x>0 1 2</x><y>0 1</y></SimmSpline>"), ("3 numbers",)),
        (OSIM.format(mass="", function=SPLINE), ("missing <body 'shank'/mass>", "expected 1 number")),
        (
            OSIM.format(mass=1, function=SPLINE)
            .replace("<JointSet", "<JointSetX")
            .replace("</JointSet>", "</JointSetX>"),
            ("opensim 3",),
        ),
    ],
    ids=["xml", "no-model", "mass-text", "mass-negative", "function", "knots", "mass-empty", "no-jointset"],
)
def test_osim_malformed(tmp_path, text, words):
    path = write(tmp_path, "bad.osim", text)
    with pytest.raises(GaitDataError) as info:
        read_osim(path)
    expect(info, path, *words)


def test_shipped_model():
    model = read_osim(TRIAL / "subject01.osim")
    assert model.total_mass == pytest.approx(72.6, abs=1e-6)
    assert "Creative Commons" in model.credits
    knee = model.joints["knee_r"]
    ty = next(a for a in knee.axes if a.name == "translation2")
    assert ty.function.scale == pytest.approx(1.14724)
    # at the knot 0.159149 the spline equals its knot value -0.395264 times the scale
    assert ty.function(np.array([0.159149]))[0] == pytest.approx(-0.395264 * 1.14724)
    np.testing.assert_allclose(model.joints["ankle_r"].parent.translation, [0, -0.425065, 0])
    assert model.marker("R.Heel").body == "calcn_r"
    generic = read_osim(TRIAL / "gait10dof18musc.osim")
    assert generic.total_mass == pytest.approx(75.16, abs=0.05)


# --------------------------------------------------------------------------- SimmSpline
def test_simm_spline_reproduces_cubics():
    """The Forsythe-Malcolm-Moler end conditions make the spline exact for cubics."""
    x = np.array([-2.0, -1.2, -0.3, 0.4, 1.5, 2.0, 3.1])
    f = lambda q: 0.7 * q**3 - 0.4 * q**2 + 0.1 * q - 2.0  # noqa: E731
    spline = SimmSpline(x, f(x))
    q = np.linspace(-2, 3.1, 101)
    np.testing.assert_allclose(spline(q), f(q), atol=1e-12)
    np.testing.assert_allclose(spline(q, 1), 2.1 * q**2 - 0.8 * q + 0.1, atol=1e-11)
    np.testing.assert_allclose(spline(q, 2), 4.2 * q - 0.8, atol=1e-10)


def test_simm_spline_extrapolates_linearly():
    x = np.array([0.0, 1.0, 2.0, 3.0])
    spline = SimmSpline(x, x**2)
    slope = spline(3.0, 1)
    assert spline(4.0) == pytest.approx(9.0 + slope)
    assert spline(-1.0) == pytest.approx(0.0 - spline(0.0, 1))
    two = SimmSpline(np.array([0.0, 2.0]), np.array([1.0, 5.0]))
    assert two(1.0) == pytest.approx(3.0)


# ------------------------------------------------------------- CustomJoint knee functions
def fmm_spline_reference(x: np.ndarray, y: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The cubic spline with the Forsythe-Malcolm-Moler end conditions, derived here on its own:
    unknowns M_i = s''(x_i); interior rows: continuity of s'; end rows: s''' on the first (last)
    interval = that of the cubic through the first (last) four knots, i.e. 6 x their third
    divided difference (np.polyfit's leading coefficient); three knots: one parabola (M equal).
    Evaluated with the textbook form of a cubic spline in its second derivatives, extended by
    the tangent lines at the ends."""
    n = x.size
    h = np.diff(x)
    slope = np.diff(y) / h
    a = np.zeros((n, n))
    r = np.zeros(n)
    for i in range(1, n - 1):
        a[i, i - 1 : i + 2] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
        r[i] = 6 * (slope[i] - slope[i - 1])
    a[0, :2] = -1 / h[0], 1 / h[0]
    a[-1, -2:] = -1 / h[-1], 1 / h[-1]
    if n > 3:
        r[0] = 6 * np.polyfit(x[:4], y[:4], 3)[0]
        r[-1] = 6 * np.polyfit(x[-4:], y[-4:], 3)[0]
    m = np.linalg.solve(a, r)
    k = np.clip(np.searchsorted(x, q, side="right") - 1, 0, n - 2)
    u, v, hk = x[k + 1] - q, q - x[k], h[k]
    s = (
        (m[k] * u**3 + m[k + 1] * v**3) / (6 * hk)
        + (y[k] / hk - m[k] * hk / 6) * u
        + (y[k + 1] / hk - m[k + 1] * hk / 6) * v
    )
    d0 = slope[0] - h[0] * (2 * m[0] + m[1]) / 6  # s'(x_0)
    d1 = slope[-1] + h[-1] * (m[-2] + 2 * m[-1]) / 6  # s'(x_n-1)
    s = np.where(q < x[0], y[0] + d0 * (q - x[0]), s)
    return np.where(q > x[-1], y[-1] + d1 * (q - x[-1]), s)


# knots like those of a knee translation (knee angle, rad -> m), unevenly spaced
KNEE_X = np.array([-2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344, 0.337395])
KNEE_Y = np.array([-0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435])
Q = np.linspace(-2.3, 0.5, 157)  # beyond both ends: the extrapolation too


def _axis_function(tmp_path: Path, function_xml: str):
    model = read_osim(write(tmp_path, "knee.osim", OSIM.format(mass=1, function=function_xml)))
    return next(a for a in model.joints["knee"].axes if a.name == "translation1").function


def _knots(tag: str, x: np.ndarray, y: np.ndarray) -> str:
    return f"<{tag}><x>{' '.join(map(repr, map(float, x)))}</x><y>{' '.join(map(repr, map(float, y)))}</y></{tag}>"


@pytest.mark.parametrize("tag", ["SimmSpline", "NaturalCubicSpline"])
def test_knee_splines_match_the_forsythe_malcolm_moler_spline_derived_independently(tmp_path, tag):
    """SimmSpline, and OpenSim's NaturalCubicSpline (the same SIMM code, whose end conditions
    are those of SimmSpline, not a zero curvature), inside the MultiplierFunction of the OSIM
    template (scale 2)."""
    f = _axis_function(tmp_path, _knots(tag, KNEE_X, KNEE_Y))
    np.testing.assert_allclose(f(Q), 2 * fmm_spline_reference(KNEE_X, KNEE_Y, Q), rtol=0, atol=1e-12)
    # with four knots the spline is the cubic through them (scipy's not-a-knot spline is too)
    from scipy.interpolate import CubicSpline

    x4, y4 = KNEE_X[[0, 2, 5, 8]], KNEE_Y[[0, 2, 5, 8]]
    inside = np.linspace(x4[0], x4[-1], 50)
    f4 = _axis_function(tmp_path, _knots(tag, x4, y4))
    np.testing.assert_allclose(f4(inside), 2 * CubicSpline(x4, y4, bc_type="not-a-knot")(inside), atol=1e-12)
    # three knots: the parabola through them; two: the line
    x3, y3 = KNEE_X[[0, 4, 8]], KNEE_Y[[0, 4, 8]]
    f3 = _axis_function(tmp_path, _knots(tag, x3, y3))
    np.testing.assert_allclose(f3(inside), 2 * np.polyval(np.polyfit(x3, y3, 2), inside), atol=1e-12)
    f2 = _axis_function(tmp_path, _knots(tag, KNEE_X[[0, 8]], KNEE_Y[[0, 8]]))
    line = KNEE_Y[0] + (Q - KNEE_X[0]) * (KNEE_Y[8] - KNEE_Y[0]) / (KNEE_X[8] - KNEE_X[0])
    np.testing.assert_allclose(f2(Q), 2 * line, atol=1e-12)


def test_natural_cubic_spline_is_not_the_zero_curvature_spline(tmp_path):
    """Why NaturalCubicSpline is not read as scipy's bc_type='natural': the OpenSim class keeps
    SIMM's end conditions, so it reproduces a cubic exactly, which a zero-curvature end cannot."""
    from scipy.interpolate import CubicSpline

    x = np.array([0.0, 0.3, 0.7, 1.2, 1.6])
    y = 0.5 * x**3 - x**2 + 0.2
    f = _axis_function(tmp_path, _knots("NaturalCubicSpline", x, y))
    q = np.linspace(0, 1.6, 41)
    np.testing.assert_allclose(f(q), 2 * (0.5 * q**3 - q**2 + 0.2), atol=1e-12)
    assert np.max(np.abs(CubicSpline(x, y, bc_type="natural")(q) - (0.5 * q**3 - q**2 + 0.2))) > 1e-3


def test_polynomial_function_takes_the_highest_power_first(tmp_path):
    """OpenSim's PolynomialFunction: coefficients from the highest power to the constant."""
    f = _axis_function(
        tmp_path, "<PolynomialFunction><coefficients>0.3 -0.2 0.05 0.01</coefficients></PolynomialFunction>"
    )
    np.testing.assert_allclose(f(Q), 2 * (0.3 * Q**3 - 0.2 * Q**2 + 0.05 * Q + 0.01), rtol=0, atol=1e-13)
    const = _axis_function(tmp_path, "<PolynomialFunction><coefficients>0.042</coefficients></PolynomialFunction>")
    np.testing.assert_allclose(const(Q), np.full_like(Q, 0.084))


def test_linear_constant_and_nested_multiplier_functions(tmp_path):
    linear = _axis_function(tmp_path, "<LinearFunction><coefficients>-0.5 0.1</coefficients></LinearFunction>")
    np.testing.assert_allclose(linear(Q), 2 * (-0.5 * Q + 0.1))
    constant = _axis_function(tmp_path, "<Constant><value>-0.0031</value></Constant>")
    np.testing.assert_allclose(constant(Q), np.full_like(Q, -0.0062))
    nested = _axis_function(
        tmp_path,
        "<MultiplierFunction><function><PolynomialFunction><coefficients>1 0 0</coefficients>"
        "</PolynomialFunction></function><scale>1.5</scale></MultiplierFunction>",
    )
    np.testing.assert_allclose(nested(Q), 2 * 1.5 * Q**2)  # the scales multiply
    wrapped = _axis_function(tmp_path, "<function><Constant><value>1</value></Constant></function>")  # OpenSim 3
    np.testing.assert_allclose(wrapped(Q), np.full_like(Q, 2.0))


def test_a_polynomial_knee_moves_the_tibia_in_the_forward_kinematics(tmp_path):
    """A knee whose translations follow the knee angle through a PolynomialFunction and a
    NaturalCubicSpline (as in Gait2392-style models): the tibia origin = femur origin + the
    functions' values, rotated by the knee angle's frame, computed here by hand."""
    from exo_env.gait.kinematics import body_poses

    text = OSIM.format(mass=1, function=_knots("NaturalCubicSpline", KNEE_X, KNEE_Y)).replace(
        '<LinearFunction name="function"><coefficients> 1 0</coefficients></LinearFunction>',
        '<LinearFunction name="function"><coefficients> 1 0</coefficients></LinearFunction>\n     </TransformAxis>\n'
        '     <TransformAxis name="translation2"><coordinates>q</coordinates><axis>0 1 0</axis>\n'
        "      <PolynomialFunction><coefficients>0.01 0.02 -0.4</coefficients></PolynomialFunction>",
    )
    model = read_osim(write(tmp_path, "poly_knee.osim", text))
    q = np.array([-1.2, -0.4, 0.0, 0.2])
    poses = body_poses(model, {"q": q}, bodies=("shank",))
    tx = 2 * fmm_spline_reference(KNEE_X, KNEE_Y, q)  # the template's MultiplierFunction, scale 2
    ty = 0.01 * q**2 + 0.02 * q - 0.4
    # translations along the parent offset frame (ground + (0, 1)); rotation by q about z
    np.testing.assert_allclose(poses["shank"].origin, np.column_stack([tx, 1.0 + ty]), atol=1e-12)
    np.testing.assert_allclose(poses["shank"].angle, q, atol=1e-12)


@pytest.mark.parametrize(
    "function, words",
    [
        (
            "<PolynomialFunction><coefficients></coefficients></PolynomialFunction>",
            ("polynomialfunction/coefficients",),
        ),
        ("<PolynomialFunction><coefficients>1 x</coefficients></PolynomialFunction>", ("not numeric", "'1 x'")),
        ("<LinearFunction><coefficients>1 2 3</coefficients></LinearFunction>", ("2 numbers", "got 3")),
        ("<Constant/>", ("constant/value",)),
        ("<NaturalCubicSpline><x>0 1 1</x><y>0 1 2</y></NaturalCubicSpline>", ("increasing x",)),
        ("<MultiplierFunction><scale>2</scale></MultiplierFunction>", ("one function", "found 0")),
        ("<GCVSpline/>", ("unsupported", "<gcvspline>", "polynomialfunction", "simmspline")),
    ],
    ids=["poly-empty", "poly-text", "linear-3", "constant-empty", "spline-knots", "multiplier-empty", "gcv"],
)
def test_knee_function_errors_name_the_joint_axis_and_field(tmp_path, function, words):
    path = write(tmp_path, "bad_knee.osim", OSIM.format(mass=1, function=function))
    with pytest.raises(GaitDataError) as info:
        read_osim(path)
    expect(info, path, "joint 'knee'/translation1", *words)
