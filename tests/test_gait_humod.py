"""HuMoD loader on synthetic .mat files laid out like the database (written by the tests).

The synthetic trial repeats the shipped default cycle in HuMoD's conventions (x against the
walking direction, mm, 500 Hz motion, 1000 Hz force, COP undefined in swing), so the loader's
output can be compared with the cycle the trial was made from.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.io
from scipy.interpolate import CubicSpline

from exo_env.gait import DEFAULT_GAIT, GaitCycle, GaitDataError, load_gait
from exo_env.gait.humod import load_humod

LEAD_S = 0.4  # trial time of the first heel strike
LABELS = ["LNJ", "HJ_L", "HJ_R", "KJ_R", "AJ_R", "TJ_R"]


@pytest.fixture(scope="module")
def cycle() -> GaitCycle:
    return load_gait(DEFAULT_GAIT)


def periodic(cycle: GaitCycle, values: np.ndarray, t: np.ndarray, kind: str) -> np.ndarray:
    """Values of the periodic cycle at trial times t (heel strikes at LEAD_S + k T)."""
    period = cycle.period_s
    tt = np.append(cycle.t, period)
    vv = np.vstack([values, values[:1]])
    phase = np.mod(t - LEAD_S, period)
    if kind == "cubic":
        return CubicSpline(tt, vv, axis=0, bc_type="periodic")(phase)
    return np.column_stack([np.interp(phase, tt, vv[:, k]) for k in range(vv.shape[1])])


def humod_content(cycle: GaitCycle, strides: int = 4) -> dict:
    duration = strides * cycle.period_s
    t_m = np.arange(int(duration * 500)) / 500.0
    t_f = np.arange(int(duration * 1000)) / 1000.0
    joint_x = np.zeros((len(LABELS), t_m.size))
    joint_y = np.zeros_like(joint_x)
    for label, key in (("HJ_R", "hip"), ("KJ_R", "knee"), ("AJ_R", "ankle"), ("TJ_R", "toe")):
        xy = periodic(cycle, getattr(cycle, key), t_m, "cubic") * 1000.0  # m -> mm
        joint_x[LABELS.index(label)] = -xy[:, 0]  # HuMoD x points backward
        joint_y[LABELS.index(label)] = xy[:, 1]
    grf = periodic(cycle, cycle.grf, t_f, "linear")
    cop = periodic(cycle, cycle.cop, t_f, "linear") * 1000.0
    swing = grf[:, 1] <= 0.0
    cop[swing] = np.nan  # HuMoD leaves the COP undefined in swing
    return {
        "motion": {
            "frameRate": 500.0,
            "frames": t_m.size,
            "jointX": {"estimated": joint_x},
            "jointY": {"estimated": joint_y},
            "jointZ": {"estimated": np.zeros_like(joint_x)},
            "jointLabels": {"estimated": np.array(LABELS, dtype=object)},
        },
        "force": {
            "frameRate": 1000.0,
            "frames": t_f.size,
            "grfX_R": -grf[:, 0],
            "grfY_R": grf[:, 1],
            "grfZ_R": np.zeros(t_f.size),
            "copX_R": -cop[:, 0],
            "copY_R": cop[:, 1],
            "copZ_R": np.zeros(t_f.size),
            "treadmillVelocity": np.full(t_f.size, cycle.belt_speed_m_s),
        },
        "meta": {"subject": "X", "experiment": "1.1 synthetic", "license": "test data, no restrictions"},
    }


def save(tmp_path: Path, content: dict, name: str = "synthetic.mat") -> Path:
    path = tmp_path / name
    scipy.io.savemat(path, content)
    return path


def test_recovers_the_cycle_it_was_made_from(tmp_path, cycle):
    path = save(tmp_path, humod_content(cycle))
    got = load_humod(path, subject_mass_kg=72.6, lowpass_hz=None, grf_lowpass_hz=None)
    assert got.n_samples == cycle.n_samples
    assert got.meta["trial_window_s"][0] == pytest.approx(LEAD_S, abs=0.002)
    for name in ("hip", "knee", "ankle", "toe"):
        # < 3 mm: the heel strike is re-detected from the force (sub-millisecond shift)
        np.testing.assert_allclose(getattr(got, name), getattr(cycle, name), atol=3e-3, err_msg=name)
    assert np.abs(got.grf - cycle.grf).max() < 10.0
    assert np.sqrt(np.mean((got.grf - cycle.grf) ** 2)) < 3.0
    stance = cycle.grf[:, 1] > 50
    np.testing.assert_allclose(got.cop[stance], cycle.cop[stance], atol=3e-3)
    assert got.belt_speed_m_s == pytest.approx(cycle.belt_speed_m_s, abs=1e-3)
    assert got.meta["belt_speed_foot_estimate_m_s"] == pytest.approx(cycle.belt_speed_m_s, rel=0.03)
    assert got.subject_mass_kg == 72.6
    assert "HuMoD" in got.source and got.license == "test data, no restrictions"


def test_default_filters_keep_the_knee_angle(tmp_path, cycle):
    path = save(tmp_path, humod_content(cycle))
    got = load_humod(path, subject_mass_kg=72.6, cycle=1)
    psi, ref = got.segment_angles()["psi"], cycle.segment_angles()["psi"]
    assert np.degrees(np.abs(psi - ref).max()) < 3.0
    assert got.meta["trial_window_s"][0] == pytest.approx(LEAD_S + cycle.period_s, abs=0.002)


def test_unmirrored_frame_is_detected(tmp_path, cycle):
    path = save(tmp_path, humod_content(cycle))
    with pytest.raises(GaitDataError, match="mirror_x=True") as info:
        load_humod(path, subject_mass_kg=72.6, mirror_x=False)
    assert path.name in str(info.value)


def drop(content: dict, group: str, field: str) -> dict:
    content[group] = {k: v for k, v in content[group].items() if k != field}
    return content


@pytest.mark.parametrize(
    "change, words",
    [
        (lambda c: drop(c, "force", "grfY_R"), ("missing field", "force.grfY_R")),
        (lambda c: drop(c, "force", "copX_R"), ("missing field", "force.copX_R")),
        (lambda c: drop(c, "motion", "frameRate"), ("missing field", "motion.frameRate")),
        (lambda c: {k: v for k, v in c.items() if k != "motion"}, ("missing field", "motion")),
        (
            lambda c: c["motion"].update(
                jointLabels={"estimated": np.array(["LNJ", "HJ_L", "HJ_R", "XX", "AJ_R", "TJ_R"], dtype=object)}
            ),
            ("KJ_R",),
        ),
        (
            lambda c: c["motion"].update(jointX={"smoothed": c["motion"]["jointX"]["estimated"]}),
            ("motion.jointX.estimated",),
        ),
        (lambda c: c["force"].update(copX_R=np.full(c["force"]["copX_R"].size, np.nan)), ("copX_R", "NaN")),
        (lambda c: c["force"].update(grfY_R=c["force"]["grfY_R"][:-10]), ("different lengths",)),
        (lambda c: c["force"].update(frameRate=-1.0), ("force.frameRate", "positive")),
    ],
    ids=["no-grfY", "no-copX", "no-rate", "no-motion", "no-knee", "no-set", "nan-cop", "lengths", "rate"],
)
def test_malformed_files(tmp_path, cycle, change, words):
    content = humod_content(cycle)
    result = change(content)
    path = save(tmp_path, result if isinstance(result, dict) else content, "bad.mat")
    with pytest.raises(GaitDataError) as info:
        load_humod(path, subject_mass_kg=72.6)
    message = str(info.value)
    assert "bad.mat" in message
    for word in words:
        assert word.lower() in message.lower(), message


def test_mass_required(tmp_path, cycle):
    path = save(tmp_path, humod_content(cycle))
    with pytest.raises(GaitDataError, match="subject_mass_kg"):
        load_humod(path)
    content = humod_content(cycle)
    content["parameters"] = {"bodyMass": 80.0}
    assert load_humod(save(tmp_path, content, "with_mass.mat")).subject_mass_kg == 80.0


def test_cycle_out_of_range_and_garbage(tmp_path, cycle):
    path = save(tmp_path, humod_content(cycle, strides=3))
    with pytest.raises(GaitDataError, match="cycle 5 not available"):
        load_humod(path, subject_mass_kg=72.6, cycle=5)
    garbage = tmp_path / "garbage.mat"
    garbage.write_bytes(b"this is not a MATLAB file")
    with pytest.raises(GaitDataError, match="garbage.mat"):
        load_humod(garbage, subject_mass_kg=72.6)
