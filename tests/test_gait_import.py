"""exo gait import: known joint angles -> markers + force plate -> .c3d (ezc3d) or .trc + .mot ->
import -> the angles, speed, period and mass recovered; bad input names the file and the field.

The synthetic walker is built independently of the importer: a planar right leg (hip, knee,
ankle, toe joint centres from prescribed smooth periodic paths), skin markers placed around the
joint centres (epicondyles, malleoli, metatarsal heads, and pelvis markers placed from the hip
centre with the published Harrington et al. 2007 regression), overground progression at a known
speed, and one force plate under the second right stance.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from exo_env.gait import load_gait
from exo_harness.cli import main as exo_main

C3D_EXTRA = "reading and writing .c3d needs the c3d extra: pip install 'exo-env[c3d]'"

PERIOD_S = 1.0
SPEED_M_S = 1.0
MASS_KG = 70.0
RATE_HZ = 100.0
ANALOG_HZ = 1000.0
STANCE = 0.62
L_THIGH, L_SHANK, L_FOOT = 0.44, 0.43, 0.14
PW, PD = 0.25, 0.16  # inter-ASIS width and ASIS-PSIS depth, m
# Harrington et al. (2007): hip centre in the pelvis frame (x anterior, y up, z right), m
HJC_LOCAL = (-0.24 * PD - 0.0099, -0.30 * PW - 0.0109, 0.33 * PW + 0.0073)


def _lowpass_fourier(p: np.ndarray, values: np.ndarray, harmonics: int = 4) -> np.ndarray:
    """The periodic signal values(p), p in [0, 1), truncated to its first harmonics, evaluated at p."""
    grid = np.arange(400) / 400
    coef = np.fft.rfft(np.interp(grid, p, values, period=1.0)) / 400
    out = np.full_like(p, coef[0].real)
    for k in range(1, harmonics + 1):
        out += 2 * (coef[k] * np.exp(2j * np.pi * k * p)).real
    return out


def true_leg(t: np.ndarray) -> dict[str, np.ndarray]:
    """Sagittal joint centres (n, 2) in the laboratory (x forward, progression included), m."""
    p = np.mod(t / PERIOD_S, 1.0)
    grid = np.arange(400) / 400
    # ankle in the frame moving with the hip: back at the walking speed in stance, forward in swing
    stance = grid < STANCE
    x_start = 0.5 * SPEED_M_S * PERIOD_S * STANCE
    x = np.where(stance, x_start - SPEED_M_S * PERIOD_S * grid, 0.0)
    q = (grid - STANCE) / (1 - STANCE)
    x = np.where(stance, x, -x_start + 2 * x_start * (3 * q**2 - 2 * q**3))
    y = np.where(stance, 0.085, 0.085 + 0.06 * np.sin(np.pi * np.clip(q, 0, 1)) ** 2)
    ax = _lowpass_fourier(p, np.interp(p, grid, x))
    ay = _lowpass_fourier(p, np.interp(p, grid, y))
    hip = np.column_stack([np.zeros_like(t), 0.84 + 0.015 * np.cos(4 * np.pi * p)])
    ankle = np.column_stack([ax, ay])
    # knee by two-link inverse kinematics, knee in front of the hip-ankle line
    d = ankle - hip
    dist = np.linalg.norm(d, axis=1)
    base = np.arctan2(d[:, 1], d[:, 0])
    alpha = np.arccos((L_THIGH**2 + dist**2 - L_SHANK**2) / (2 * L_THIGH * dist))
    knee = hip + L_THIGH * np.column_stack([np.cos(base + alpha), np.sin(base + alpha)])
    phi1 = np.radians(160 + 12 * np.sin(2 * np.pi * p + 0.5))  # toe -> ankle direction
    toe = ankle - L_FOOT * np.column_stack([np.cos(phi1), np.sin(phi1)])
    heel = ankle + np.column_stack([-0.06 + 0 * t, -0.06 + 0 * t])
    shift = np.column_stack([SPEED_M_S * t, np.zeros_like(t)])
    return {k: v + shift for k, v in dict(hip=hip, knee=knee, ankle=ankle, toe=toe, heel=heel).items()}


def angles(hip, knee, ankle) -> dict[str, np.ndarray]:
    phi2 = np.unwrap(np.arctan2(*(knee - ankle).T[::-1]))
    phi3 = np.unwrap(np.arctan2(*(hip - knee).T[::-1]))
    return {"phi2": phi2, "phi3": phi3, "psi": np.pi + phi2 - phi3}


def markers_3d(t: np.ndarray) -> dict[str, np.ndarray]:
    """Laboratory markers (n, 3), m: x forward, y left, z up (the right side at negative y)."""
    leg = true_leg(t)

    def at(point: np.ndarray, lateral: float) -> np.ndarray:
        return np.column_stack([point[:, 0], np.full(len(t), lateral), point[:, 1]])

    hip_y = -0.09
    out = {
        "R_FLE": at(leg["knee"], hip_y - 0.05),
        "R_FME": at(leg["knee"], hip_y + 0.05),
        "R_FAL": at(leg["ankle"], hip_y - 0.035),
        "R_TAM": at(leg["ankle"], hip_y + 0.035),
        "R_FM1": at(leg["toe"], hip_y + 0.03),
        "R_FM5": at(leg["toe"], hip_y - 0.03),
        "R_FCC": at(leg["heel"], hip_y),
    }
    # pelvis frame: x = +x_lab, y = +z_lab, z (toward the right ASIS) = -y_lab
    hjc = at(leg["hip"], hip_y)
    ex, ey, ez = np.array([1.0, 0, 0]), np.array([0, 0, 1.0]), np.array([0, -1.0, 0])
    origin = hjc - (HJC_LOCAL[0] * ex + HJC_LOCAL[1] * ey + HJC_LOCAL[2] * ez)
    out["R_IAS"] = origin + 0.5 * PW * ez
    out["L_IAS"] = origin - 0.5 * PW * ez
    out["R_IPS"] = origin - PD * ex + 0.05 * ez
    out["L_IPS"] = origin - PD * ex - 0.05 * ez
    return out


def plate_signals(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Force of the ground on the right foot (n, 3), N, and centre of pressure (n, 3), m, for
    the stance that starts at t = PERIOD_S (the plate's contact)."""
    q = (t - PERIOD_S) / (STANCE * PERIOD_S)
    on = (q >= 0) & (q <= 1)
    w = MASS_KG * 9.81
    fz = np.where(on, 0.95 * w * (np.sin(np.pi * q) + 0.3 * np.sin(3 * np.pi * q)), 0.0)
    fx = np.where(on, -0.18 * w * np.sin(2 * np.pi * q), 0.0)
    heel_x = true_leg(np.array([PERIOD_S]))["heel"][0, 0]
    cop = np.column_stack([heel_x + 0.22 * np.clip(q, 0, 1), np.full(len(t), -0.09), np.zeros(len(t))])
    return np.column_stack([fx, np.zeros_like(fx), fz]), cop


N_FRAMES = int(2.6 * PERIOD_S * RATE_HZ)


def _int_param(c3d, group: str, name: str, values) -> None:
    from ezc3d import ezc3d as core

    arr = np.asarray(values)
    c3d.add_parameter(group, name, arr.astype(float))
    c3d["parameters"][group][name]["type"] = core.INT
    c3d["parameters"][group][name]["value"] = arr.astype(int)


Scheme = Callable[[dict[str, np.ndarray]], dict[str, np.ndarray]]


def write_c3d(path: Path, drop: str | None = None, scheme: Scheme | None = None, plates: bool = True) -> Path:
    """The synthetic walk as a c3d; ``scheme`` turns its (ISB) markers into those of another
    naming scheme; ``plates=False`` leaves the force plate out."""
    t = np.arange(N_FRAMES) / RATE_HZ
    m = markers_3d(t) if scheme is None else scheme(markers_3d(t))
    if drop:
        m.pop(drop)
    ezc3d = pytest.importorskip("ezc3d", reason=C3D_EXTRA)  # the .trc + .mot tests run without it
    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [RATE_HZ]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(m)
    c3d.add_parameter("POINT", "UNITS", ["mm"])
    pts = np.ones((4, len(m), N_FRAMES))
    for k, xyz in enumerate(m.values()):
        pts[:3, k, :] = xyz.T * 1000
    c3d["data"]["points"] = pts
    ta = np.arange(N_FRAMES * int(ANALOG_HZ / RATE_HZ)) / ANALOG_HZ
    force, cop = plate_signals(ta)
    # plate: corners in mm, x 0..600 around the stance, axes parallel to the laboratory's
    x0 = 1000 * (cop[0, 0] - 0.2)
    corners = np.array([[x0 + 600, 400, 0], [x0, 400, 0], [x0, -400, 0], [x0 + 600, -400, 0]], float)
    centre = corners.mean(axis=0) / 1000
    local = cop - centre  # COP relative to the plate centre (ORIGIN 0), m
    analog = np.zeros((1, 6, len(ta)))
    analog[0, :3] = force.T
    analog[0, 3] = 1000 * force[:, 2] * local[:, 1]  # Mx = Fz y_c, N mm
    analog[0, 4] = -1000 * force[:, 2] * local[:, 0]  # My = -Fz x_c
    c3d["parameters"]["ANALOG"]["RATE"]["value"] = [ANALOG_HZ]
    c3d["parameters"]["ANALOG"]["LABELS"]["value"] = ("Fx1", "Fy1", "Fz1", "Mx1", "My1", "Mz1")
    c3d["data"]["analogs"] = analog
    _int_param(c3d, "FORCE_PLATFORM", "USED", [1 if plates else 0])
    _int_param(c3d, "FORCE_PLATFORM", "TYPE", [2])
    _int_param(c3d, "FORCE_PLATFORM", "ZERO", [1, 0])
    c3d.add_parameter("FORCE_PLATFORM", "CORNERS", corners.T.reshape(3, 4, 1))
    c3d.add_parameter("FORCE_PLATFORM", "ORIGIN", np.zeros((3, 1)))
    _int_param(c3d, "FORCE_PLATFORM", "CHANNEL", np.arange(1, 7).reshape(6, 1))
    if not plates:
        del c3d["parameters"]["FORCE_PLATFORM"]
    c3d.add_parameter("SUBJECT", "LABELS", ["weight"])
    c3d.add_parameter("SUBJECT", "VALUES", np.array([MASS_KG]))
    c3d.write(str(path))
    return path


def write_trc_mot(
    folder: Path,
    drop_column: str | None = None,
    scheme: Scheme | None = None,
    units: str = "mm",
    value_sep: str = "\t",
    line_end: str = "\n",
    trailing: str = "",
    first_frame: int = 1,
    blank_line: bool = True,
) -> tuple[Path, Path]:
    """The same walk as OpenSim files: x forward, y up, z right (markers in ``units``); the
    other options write the .trc in the layouts of other writers (``value_sep`` between the
    values of header line 3, ``trailing`` at the end of every line)."""
    t = np.arange(N_FRAMES) / RATE_HZ
    m = markers_3d(t) if scheme is None else scheme(markers_3d(t))

    def osim(xyz: np.ndarray) -> np.ndarray:
        return np.column_stack([xyz[:, 0], xyz[:, 2], -xyz[:, 1]])

    names = list(m)
    values = [f"{RATE_HZ:g}", f"{RATE_HZ:g}", str(N_FRAMES), str(len(names)), units, f"{RATE_HZ:g}", "1", str(N_FRAMES)]
    lines = [
        "PathFileType\t4\t(X/Y/Z)\twalk.trc",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
        value_sep.join(values),
        "Frame#\tTime\t" + "\t\t\t".join(names) + "\t\t",
        "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(names))),
    ] + ([""] if blank_line else [])
    scale = {"mm": 1000.0, "m": 1.0, "cm": 100.0}[units]
    data = np.column_stack([osim(m[n]) * scale for n in names])
    for i in range(N_FRAMES):
        lines.append(f"{first_frame + i}\t{t[i]:.5f}\t" + "\t".join(f"{v:.7g}" for v in data[i]))
    trc = folder / "walk.trc"
    trc.write_bytes(line_end.join(line + trailing if line else line for line in lines).encode() + line_end.encode())
    ta = np.arange(N_FRAMES * 10) / ANALOG_HZ
    force, cop = plate_signals(ta)
    cols = {"time": ta}
    for name, arr in (("v", osim(force)), ("p", osim(cop))):
        for k, ax in enumerate("xyz"):
            cols[f"ground_force_{name}{ax}"] = arr[:, k]
    if drop_column:
        cols.pop(drop_column)
    head = ["walk_grf", "version=1", f"nRows={len(ta)}", f"nColumns={len(cols)}", "inDegrees=no", "endheader"]
    body = ["\t".join(cols)] + ["\t".join(f"{cols[c][i]:.6f}" for c in cols) for i in range(len(ta))]
    mot = folder / "walk_grf.mot"
    mot.write_text("\n".join(head + body) + "\n")
    return trc, mot


def _check_recovered(out: Path, name: str) -> None:
    g = load_gait(out / f"{name}.csv")
    assert abs(g.period_s - PERIOD_S) <= g.dt_s
    assert g.subject_mass_kg == MASS_KG
    assert g.belt_speed_m_s == pytest.approx(SPEED_M_S, rel=0.02)
    t0 = g.meta["trial_window_s"][0]
    truth = true_leg(t0 + g.t)
    ref = angles(truth["hip"], truth["knee"], truth["ankle"])
    got = g.segment_angles()
    for key in ("phi2", "phi3", "psi"):
        err = np.degrees(np.angle(np.exp(1j * (got[key] - ref[key]))))
        assert np.max(np.abs(err)) < 1.0, f"{key}: max error {np.max(np.abs(err)):.2f} deg"
        assert np.sqrt(np.mean(err**2)) < 0.4, key
    # the leg file is written beside the cycle and referenced relative to it, scaled to the data
    sidecar = json.loads((out / f"{name}.json").read_text())
    assert sidecar["leg_params"] == f"{name}_leg.yaml"
    leg = (out / sidecar["leg_params"]).read_text()
    shank = float(next(ln for ln in leg.splitlines() if ln.startswith("shank_length_m")).split(":")[1])
    assert shank == pytest.approx(L_SHANK, abs=0.01)
    assert exo_main(["gait", "check", str(out / f"{name}.csv")]) == 0


def test_c3d_import_recovers_known_angles(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the leg reference must not depend on the current folder
    c3d = write_c3d(tmp_path / "walk.c3d")
    out = tmp_path / "gaits"
    assert exo_main(["gait", "import", "--c3d", str(c3d), "--name", "synth", "--out-dir", str(out), "--no-fit"]) == 0
    _check_recovered(out, "synth")
    assert json.loads((out / "synth.json").read_text())["periodic_blend"] == "previous"


def test_c3d_import_of_a_very_slow_walk_with_a_long_stride(tmp_path, monkeypatch):
    """0.4 m/s with a 2.6 s stride, as in the slowest condition of Schreiber & Moissenet (2019):
    the stride is accepted and the walk recovered like the 1 m/s one."""
    import sys

    here = sys.modules[__name__]
    monkeypatch.setattr(here, "PERIOD_S", 2.6)
    monkeypatch.setattr(here, "SPEED_M_S", 0.4)
    monkeypatch.setattr(here, "N_FRAMES", int(2.6 * 2.6 * RATE_HZ))
    c3d = write_c3d(tmp_path / "slow.c3d")
    out = tmp_path / "gaits"
    assert exo_main(["gait", "import", "--c3d", str(c3d), "--name", "slow", "--out-dir", str(out), "--no-fit"]) == 0
    _check_recovered(out, "slow")
    assert load_gait(out / "slow.csv").period_s == pytest.approx(2.6, abs=0.01)


def test_trc_mot_import_recovers_known_angles(tmp_path):
    trc, mot = write_trc_mot(tmp_path)
    out = tmp_path / "gaits"
    argv = ["gait", "import", "--trc", str(trc), "--mot", str(mot), "--name", "synth2", "--out-dir", str(out)]
    assert exo_main(argv + ["--no-fit", "--mass", str(MASS_KG), "--blend", "next"]) == 0
    _check_recovered(out, "synth2")


def test_bad_input_names_the_file_and_the_field(tmp_path, capsys):
    # the medial epicondyle alone is no knee (the lateral one alone would be: see the schemes below)
    c3d = write_c3d(tmp_path / "nofle.c3d", drop="R_FLE")
    assert exo_main(["gait", "import", "--c3d", str(c3d), "--name", "x", "--out-dir", str(tmp_path), "--no-fit"]) == 2
    err = capsys.readouterr().err
    assert "nofle.c3d" in err and "'knee'" in err and "--marker knee=" in err
    assert "R_FLE,R_FME" in err and "RKNE" in err and "R_FME" in err.split("its markers:")[1]  # tried, and present
    trc, mot = write_trc_mot(tmp_path, drop_column="ground_force_pz")
    argv = ["gait", "import", "--trc", str(trc), "--mot", str(mot), "--name", "x", "--out-dir", str(tmp_path)]
    assert exo_main(argv + ["--no-fit", "--mass", "70"]) == 2
    err = capsys.readouterr().err
    assert "walk_grf.mot" in err and "ground_force_pz" in err
    trc, mot = write_trc_mot(tmp_path)
    assert exo_main(argv + ["--no-fit"]) == 2
    assert "--mass" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()


def test_offset_blend_is_periodic_to_second_order():
    from exo_env.gait.importer import periodic_offset_blend
    from exo_env.gait.processing import CycleWindow

    t = np.linspace(0.0, 3.0, 601)
    v = np.sin(2 * np.pi * t / 1.0) + 0.3 * t + 0.05 * t**2  # a drifting, not quite periodic signal
    w = CycleWindow(start_s=0.0, stride_s=1.0, n=200, dt_s=0.005)
    u = periodic_offset_blend(t, v, w)
    ext = np.concatenate([u, u[:3]])  # periodic extension
    d1 = np.diff(ext) / 0.005
    d2 = np.diff(ext, 2) / 0.005**2
    # the wrap is no larger a step than the neighbouring steps (value, slope, curvature)
    assert abs(d1[199] - d1[198]) < 5 * np.max(np.abs(np.diff(d1[150:198])))
    assert abs(d2[198] - d2[197]) < 5 * np.max(np.abs(np.diff(d2[150:197])))
    np.testing.assert_allclose(u[:180], v[:180], atol=1e-9)  # untouched before the blend zone


# ------------------------------------------------------------------------ marker schemes
# The synthetic walker's markers (ISB names) as other schemes name and place them. A lateral
# marker alone stands for its joint: its lateral offset is out of the sagittal plane, so the
# recovered angles are those of the medial + lateral pairs.
def plug_in_gait(m: dict[str, np.ndarray], side: str = "R", prefix: str = "") -> dict[str, np.ndarray]:
    """Plug-in Gait, lateral markers only (RTOE on the forefoot: here the metatarsal heads'
    midpoint); ``side`` names the leg's markers (the pelvis keeps both)."""
    out = {"RASI": m["R_IAS"], "LASI": m["L_IAS"], "RPSI": m["R_IPS"], "LPSI": m["L_IPS"]}
    out |= {f"{side}KNE": m["R_FLE"], f"{side}ANK": m["R_FAL"], f"{side}HEE": m["R_FCC"]}
    out[f"{side}TOE"] = 0.5 * (m["R_FM1"] + m["R_FM5"])
    return {prefix + k: v for k, v in out.items()}


def plug_in_gait_medial(m: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Plug-in Gait with medial markers and one sacral marker (the mid-PSIS point)."""
    out = {"RASI": m["R_IAS"], "LASI": m["L_IAS"], "SACR": 0.5 * (m["R_IPS"] + m["L_IPS"])}
    out |= {"RKNE": m["R_FLE"], "RKNM": m["R_FME"], "RANK": m["R_FAL"], "RMED": m["R_TAM"]}
    return out | {"RMT1": m["R_FM1"], "RMT5": m["R_FM5"], "RHEE": m["R_FCC"]}


def opensim_lateral(m: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """OpenSim example models (Gait2354's subject): lateral knee and ankle, toe + fifth metatarsal."""
    out = {"R.ASIS": m["R_IAS"], "L.ASIS": m["L_IAS"], "V.Sacral": 0.5 * (m["R_IPS"] + m["L_IPS"])}
    out |= {"R.Knee": m["R_FLE"], "R.Ankle": m["R_FAL"], "R.Toe": m["R_FM1"], "R.MT5": m["R_FM5"]}
    return out | {"R.Heel": m["R_FCC"]}


def unknown_names(m: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A lab's own names, in no scheme."""
    return {"ASIS_R": m["R_IAS"], "ASIS_L": m["L_IAS"], "PSIS_R": m["R_IPS"], "PSIS_L": m["L_IPS"]} | {
        "KneeLat": m["R_FLE"],
        "AnkleLat": m["R_FAL"],
        "Meta1": m["R_FM1"],
        "Meta5": m["R_FM5"],
        "Calc": m["R_FCC"],
    }


UNKNOWN_FLAGS = ["knee=KneeLat", "ankle=AnkleLat", "toe=Meta1,Meta5", "heel=Calc"]
UNKNOWN_FLAGS += ["asis_r=ASIS_R", "asis_l=ASIS_L", "psis_r=PSIS_R", "psis_l=PSIS_L"]
SCHEMES = {
    "isb-pairs": (None, [], {"knee": "R_FLE, R_FME (ISB", "toe": "R_FM1, R_FM5 (ISB", "psis_l": "L_IPS (ISB"}),
    "plug-in-gait-lateral": (
        plug_in_gait,
        [],
        {"knee": "RKNE (Plug-in Gait", "ankle": "RANK (P", "toe": "RTOE (P", "heel": "RHEE (P", "asis_r": "RASI (P"},
    ),
    "plug-in-gait-medial-sacrum": (
        plug_in_gait_medial,
        [],
        {"knee": "RKNE, RKNM (P", "ankle": "RANK, RMED (P", "toe": "RMT1, RMT5 (P", "psis_r": "SACR (P"},
    ),
    "opensim-lateral": (
        opensim_lateral,
        [],
        {"knee": "R.Knee (OpenSim", "ankle": "R.Ankle (O", "toe": "R.Toe, R.MT5 (O", "psis_l": "V.Sacral (O"},
    ),
    "vicon-subject-prefix": (
        lambda m: plug_in_gait(m, prefix="Walker:"),
        [],
        {"knee": "Walker:RKNE (Plug-in Gait", "psis_r": "Walker:RPSI (P"},
    ),
    "plug-in-gait-left-side": (
        lambda m: plug_in_gait(m, side="L"),
        ["--side", "left"],
        {"knee": "LKNE (P", "ankle": "LANK (P", "toe": "LTOE (P", "heel": "LHEE (P"},
    ),
    "own-names-with---marker": (
        unknown_names,
        [a for flag in UNKNOWN_FLAGS for a in ("--marker", flag)],
        {"knee": "KneeLat (given by --marker", "toe": "Meta1, Meta5 (given by --marker"},
    ),
}


@pytest.mark.parametrize("scheme", list(SCHEMES))
def test_import_recognises_the_marker_schemes_and_prints_its_choice(tmp_path, capsys, scheme):
    make, flags, expected = SCHEMES[scheme]
    c3d = write_c3d(tmp_path / f"{scheme}.c3d", scheme=make)
    out = tmp_path / "gaits"
    argv = ["gait", "import", "--c3d", str(c3d), "--name", "walker", "--out-dir", str(out), "--no-fit", *flags]
    assert exo_main(argv) == 0, capsys.readouterr().err
    printed = capsys.readouterr().out
    lines = [ln for ln in printed.splitlines() if ln.startswith("markers ")]
    assert len(lines) == 8, printed  # knee, ankle, toe, heel and the four pelvis markers: one line each
    for role, start in expected.items():
        assert any(ln.startswith(f"markers {role}: {start}") for ln in lines), (role, printed)
    _check_recovered(out, "walker")


def test_marker_flag_errors_name_the_role_and_the_recording(tmp_path, capsys):
    c3d = write_c3d(tmp_path / "pig.c3d", scheme=plug_in_gait)
    base = ["gait", "import", "--c3d", str(c3d), "--name", "x", "--out-dir", str(tmp_path), "--no-fit"]
    assert exo_main(base + ["--marker", "knee=RKNE,RKNM"]) == 2
    err = capsys.readouterr().err
    assert "pig.c3d" in err and "--marker knee=RKNE,RKNM" in err and "'RKNM'" in err and "RANK" in err
    assert exo_main(base + ["--marker", "shin=RTIB"]) == 2
    err = capsys.readouterr().err
    assert "--marker 'shin=RTIB'" in err and "knee, ankle, toe, heel, hip, asis_r" in err


def test_import_help_lists_the_marker_roles_schemes_and_an_example(capsys):
    with pytest.raises(SystemExit):
        exo_main(["gait", "import", "--help"])
    text = capsys.readouterr().out
    assert "ROLE one of knee, ankle, toe, heel, hip, asis_r, asis_l, psis_r, psis_l" in " ".join(text.split())
    assert "Plug-in Gait:" in text and "RKNE+RKNM | RKNE+RMKNE" in text and "R.Toe+R.MT5" in text
    assert "--marker knee=" in text.split("other names:")[1]  # an example line


# ------------------------------------------------------------------------ .trc layouts, .osim
TRC_LAYOUTS = {
    # the newcomer's file: several tabs between the header's values, CRLF line ends, trailing tabs
    "several-tabs-crlf": dict(value_sep="\t\t", line_end="\r\n", trailing="\t"),
    # Motive: metres, frames from 0, no blank line before the data
    "motive": dict(units="m", first_frame=0, blank_line=False),
    # Vicon: Plug-in Gait labels with the subject's name, frames from the trial's first frame
    "vicon": dict(scheme=lambda m: plug_in_gait(m, prefix="Walker:"), first_frame=245, trailing="\t"),
    "centimetres": dict(units="cm"),
}


@pytest.mark.parametrize("layout", list(TRC_LAYOUTS))
def test_trc_mot_import_of_the_trc_layouts(tmp_path, layout):
    trc, mot = write_trc_mot(tmp_path, **TRC_LAYOUTS[layout])
    out = tmp_path / "gaits"
    argv = ["gait", "import", "--trc", str(trc), "--mot", str(mot), "--name", "walker", "--out-dir", str(out)]
    assert exo_main(argv + ["--no-fit", "--mass", str(MASS_KG), "--blend", "next"]) == 0
    _check_recovered(out, "walker")


KNEE_FUNCTIONS_OSIM = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="knees">
 <BodySet><objects>
  <Body name="femur_r"><mass>8</mass><mass_center>0 -0.17 0</mass_center><inertia>0.1 0.03 0.1 0 0 0</inertia></Body>
  <Body name="tibia_r"><mass>3</mass><mass_center>0 -0.18 0</mass_center><inertia>0.04 0.004 0.04 0 0 0</inertia></Body>
 </objects></BodySet>
 <JointSet><objects>
  <PinJoint name="hip_r"><socket_parent_frame>/ground</socket_parent_frame>
   <socket_child_frame>/bodyset/femur_r</socket_child_frame>
   <coordinates><Coordinate name="hip_flexion_r"/></coordinates></PinJoint>
  <CustomJoint name="knee_r"><socket_parent_frame>/bodyset/femur_r</socket_parent_frame>
   <socket_child_frame>/bodyset/tibia_r</socket_child_frame>
   <coordinates><Coordinate name="knee_angle_r"/></coordinates>
   <SpatialTransform>
    <TransformAxis name="rotation1"><coordinates>knee_angle_r</coordinates><axis>0 0 1</axis>
     <LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
    <TransformAxis name="rotation2"><coordinates></coordinates><axis>1 0 0</axis>
     <Constant name="function"><value>0</value></Constant></TransformAxis>
    <TransformAxis name="rotation3"><coordinates>knee_angle_r</coordinates><axis>0 1 0</axis>
     <MultiplierFunction name="function"><function><PolynomialFunction><coefficients>0 0</coefficients>
     </PolynomialFunction></function><scale>1</scale></MultiplierFunction></TransformAxis>
    <TransformAxis name="translation1"><coordinates>knee_angle_r</coordinates><axis>1 0 0</axis>
     <MultiplierFunction name="function"><function><SimmSpline><x>-2 -1 0 0.3</x><y>-0.003 0.004 -0.003 -0.005</y>
     </SimmSpline></function><scale>1.05</scale></MultiplierFunction></TransformAxis>
    <TransformAxis name="translation2"><coordinates>knee_angle_r</coordinates><axis>0 1 0</axis>
     <MultiplierFunction name="function"><function><NaturalCubicSpline><x>-2 -1 0 0.3</x>
     <y>-0.42 -0.40 -0.396 -0.395</y></NaturalCubicSpline></function><scale>1.05</scale>
     </MultiplierFunction></TransformAxis>
    <TransformAxis name="translation3"><coordinates>knee_angle_r</coordinates><axis>0 0 1</axis>
     <PolynomialFunction name="function"><coefficients>0.001 0.002 0</coefficients></PolynomialFunction>
    </TransformAxis>
   </SpatialTransform></CustomJoint>
 </objects></JointSet>
 <MarkerSet><objects>
  <Marker name="R.Thigh"><socket_parent_frame>/bodyset/femur_r</socket_parent_frame>
   <location>0.05 -0.2 0.06</location></Marker>
 </objects></MarkerSet>
</Model></OpenSimDocument>
"""


def test_import_with_a_model_whose_knee_uses_every_supported_function(tmp_path, capsys):
    """A full-body model's knee coupled by PolynomialFunction, SimmSpline, NaturalCubicSpline,
    LinearFunction, Constant and MultiplierFunction is read (it used to be refused); its markers
    are not in the recording, so the cycle is the one imported without the model."""
    trc, mot = write_trc_mot(tmp_path)
    model = tmp_path / "knees.osim"
    model.write_text(KNEE_FUNCTIONS_OSIM)
    base = ["gait", "import", "--trc", str(trc), "--mot", str(mot), "--no-fit", "--mass", str(MASS_KG)]
    base += ["--blend", "next"]
    assert exo_main(base + ["--name", "with", "--out-dir", str(tmp_path / "a"), "--osim", str(model)]) == 0
    assert exo_main(base + ["--name", "with", "--out-dir", str(tmp_path / "b")]) == 0
    assert (tmp_path / "a" / "with.csv").read_text() == (tmp_path / "b" / "with.csv").read_text()
    model.write_text(
        KNEE_FUNCTIONS_OSIM.replace(
            "<PolynomialFunction><coefficients>0 0</coefficients>\n     </PolynomialFunction>", "<GCVSpline/>"
        )
    )
    assert exo_main(base + ["--name", "bad", "--out-dir", str(tmp_path / "c"), "--osim", str(model)]) == 2
    err = capsys.readouterr().err
    assert "knees.osim" in err and "joint 'knee_r'/rotation3" in err and "<GCVSpline>" in err


def test_c3d_errors_name_the_file_and_what_was_expected(tmp_path, capsys):
    out = ["--name", "x", "--out-dir", str(tmp_path), "--no-fit"]
    c3d = write_c3d(tmp_path / "noplates.c3d", plates=False)
    assert exo_main(["gait", "import", "--c3d", str(c3d), *out]) == 2
    err = capsys.readouterr().err
    assert "noplates.c3d" in err and "no force plates" in err and "FORCE_PLATFORM" in err
    text = tmp_path / "notes.c3d"
    text.write_text("PathFileType\t4\n")  # a text file named .c3d
    assert exo_main(["gait", "import", "--c3d", str(text), *out]) == 2
    err = capsys.readouterr().err
    assert "notes.c3d" in err and "not a readable c3d file" in err
