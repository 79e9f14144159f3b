"""exo gait import on the shipped OpenSim example trial (data/opensim-gait10dof18musc/): the
library's left-leg cycle re-imported byte for byte, and the right leg against the shipped cycle
opensim_subject01, which exo_env.gait.build_default built by another route (forward kinematics of
the inverse-kinematics angles with the scaled model) from the same trial.

The walking trial has no knee or ankle markers (femoral epicondyles, malleoli: the model's
R.Knee.*/R.Ankle.* markers belong to the static trial); ``--osim`` places them from the thigh and
shank clusters with the model's marker set (exo_env.gait.virtual_markers).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from exo_env.gait import load_gait
from exo_env.gait.cycle import GaitDataError
from exo_env.gait.recording import read_trc_mot
from exo_env.paths import DATA_DIR
from exo_harness.cli import main as exo_main

TRIAL = DATA_DIR / "opensim-gait10dof18musc"


def _mot(path: Path, time: np.ndarray, fmt: str) -> Path:
    cols = ["time"] + [f"ground_force_{q}{a}" for q in "vp" for a in "xyz"]
    rows = ["\t".join([fmt.format(t)] + ["0.0", "700.0", "0.0", "0.1", "-0.0075", "0.0"]) for t in time]
    head = ["grf", "version=1", f"nRows={len(time)}", f"nColumns={len(cols)}", "endheader", "\t".join(cols)]
    path.write_text("\n".join(head + rows) + "\n")
    return path


def test_a_600_hz_time_column_printed_to_0_1_ms_is_uniform(tmp_path):
    trc = TRIAL / "subject01_walk.trc"
    t = np.arange(601) / 600.0
    rec = read_trc_mot(trc, _mot(tmp_path / "rounded.mot", t, "{:.4f}"))  # 0.0017, 0.0033, ...
    (plate,) = rec.plates
    assert plate.rate_hz == pytest.approx(600.0, rel=1e-9)
    np.testing.assert_allclose(plate.time, t, atol=1e-12)
    # a real jitter of 5 % of a sample (printed with 6 decimals) is not rounding
    jitter = t + 0.05 / 600.0 * (np.arange(t.size) % 2)
    with pytest.raises(GaitDataError, match="jitter.mot.*not uniformly sampled"):
        read_trc_mot(trc, _mot(tmp_path / "jitter.mot", jitter, "{:.6f}"))


def test_import_of_the_right_leg_matches_the_shipped_cycle_built_from_inverse_kinematics(tmp_path):
    from tools.gait.build_opensim_library import command

    cmd = command("right", trial_dir=str(TRIAL), out_dir=str(tmp_path))
    cmd[cmd.index("--name") + 1] = "osim"
    assert exo_main(cmd[1:] + ["--no-fit"]) == 0
    new, shipped = load_gait(tmp_path / "osim.csv"), load_gait("opensim_subject01")
    assert new.meta["frame"] == "treadmill" and new.meta["axes"] == {"forward": "+x", "up": "+y"}
    # heel strike: the right plate's onset, within one force sample (600 Hz)
    assert new.meta["trial_window_s"][0] == pytest.approx(shipped.meta["trial_window_s"][0], abs=1 / 600)
    # the next strike's contact runs past the end of the recording: the stride ends at the marker
    # event (Zeni et al. 2008) instead of the plate's onset, within 10 ms
    assert new.meta["trial_stride_s"] == pytest.approx(shipped.meta["trial_stride_s"], abs=0.01)
    n = min(new.n_samples, shipped.n_samples)
    stance = shipped.grf[:n, 1] > 20.0
    assert 0.6 < stance.mean() < 0.7
    np.testing.assert_allclose(new.grf[:n][stance], shipped.grf[:n][stance], atol=0.1)  # N, of up to 769 N
    swing = (shipped.grf[:n, 1] == 0.0) & (np.arange(n) < int(0.9 * n))  # before the blend zone
    assert swing.sum() > 0.2 * n and np.all(new.grf[:n][swing] == 0.0)
    np.testing.assert_allclose(new.cop[:n][stance], shipped.cop[:n][stance], atol=0.005)  # m
    # belt speed: the toe markers' backward speed in stance against the model's MTP joint
    assert new.belt_speed_m_s == pytest.approx(shipped.belt_speed_m_s, abs=0.01)
    # joint paths (each about its mean: Harrington's hip, the epicondyles' and malleoli's
    # midpoints and the metatarsal markers are not the model's joint centres) against forward
    # kinematics of the inverse-kinematics angles
    for point, tol_m in (("hip", 0.01), ("knee", 0.02), ("ankle", 0.01), ("toe", 0.015)):
        a, b = getattr(new, point)[:n], getattr(shipped, point)[:n]
        rms = np.sqrt(np.mean(((a - a.mean(0)) - (b - b.mean(0))) ** 2, axis=0))
        assert np.all(rms < tol_m), (point, rms)


def test_import_reproduces_the_shipped_left_cycle_from_the_opensim_trial(tmp_path):
    from exo_env.gait.cycle import GAIT_DIR
    from tools.gait.build_opensim_library import command

    name = "opensim_subject01_left"
    cmd = command("left", trial_dir=str(TRIAL), out_dir=str(tmp_path))
    assert exo_main(cmd[1:] + ["--no-fit"]) == 0
    for suffix in (".csv", "_leg.yaml"):
        assert (tmp_path / f"{name}{suffix}").read_text() == (GAIT_DIR / f"{name}{suffix}").read_text()
    new, shipped = load_gait(tmp_path / f"{name}.csv"), load_gait(name)
    fitted = {"contact_params", "contact_fit", "cgb_params"}  # written after the import (the fits)
    assert {k: v for k, v in new.meta.items() if k not in fitted} == {
        k: v for k, v in shipped.meta.items() if k not in fitted
    }
    assert new.meta["side"] == "left" and new.meta["split"] == "train"


def _rotation(angle: float, axis: np.ndarray) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k  # Rodrigues


def test_virtual_markers_follow_their_body():
    from exo_env.gait.opensim import Marker, OsimModel
    from exo_env.gait.recording import Recording
    from exo_env.gait.virtual_markers import add_virtual_markers

    local = {"a": [0.05, -0.1, 0.04], "b": [0.1, -0.2, -0.01], "c": [0.0, -0.3, 0.05], "epi": [0.0, -0.43, 0.06]}
    model = OsimModel(
        path=Path("m.osim"),
        name="m",
        bodies={},
        joints={},
        markers={k: Marker(k, "femur", np.array(v)) for k, v in local.items()},
        gravity=np.array([0, -9.81, 0]),
        credits="",
    )
    t = np.linspace(0, 1, 50)
    poses = [(_rotation(0.8 * np.sin(2 * np.pi * s), np.array([0.2, 0.3, 1.0])), np.array([s, 0.9, 0.1])) for s in t]
    truth = {k: np.array([r @ np.array(v) + p for r, p in poses]) for k, v in local.items()}
    seen = {k: v.copy() for k, v in truth.items() if k != "epi"}
    seen["a"][7] = np.nan  # two markers left in that frame: no pose
    rec = Recording(path=Path("w.trc"), time=t, rate_hz=49.0, markers=seen, plates=[])
    out, added = add_virtual_markers(rec, model)
    assert added == {"epi": "femur"}
    ok = np.arange(t.size) != 7
    np.testing.assert_allclose(out.markers["epi"][ok], truth["epi"][ok], atol=1e-12)
    assert np.all(np.isnan(out.markers["epi"][7]))
    # a cluster that does not match the model's geometry is refused
    seen["c"] = seen["c"] + np.array([0.0, 0.1, 0.0])  # 10 cm off
    with pytest.raises(GaitDataError, match="femur.*m.osim"):
        add_virtual_markers(dataclasses.replace(rec, markers=seen), model)


def test_a_marker_attached_to_another_body_follows_that_body():
    """attach_to_body: a knee landmark placed with the thigh, sliding 2 cm along the shank over the
    trial (soft-tissue artefact), re-attached to the shank keeps a constant distance to the ankle;
    a landmark already rigid with the shank is reproduced exactly (its calibrated location is its
    true one)."""
    from exo_env.gait.opensim import Marker, OsimModel
    from exo_env.gait.recording import Recording
    from exo_env.gait.virtual_markers import attach_to_body

    shank = {"s1": [0.03, -0.07, 0.07], "s2": [0.05, -0.12, -0.02], "s3": [-0.01, -0.11, 0.08]}
    ankle_local = np.array([0.0, -0.42, 0.0])
    knee_local = np.array([0.0, 0.0, 0.0])
    markers = {k: Marker(k, "tibia", np.array(v)) for k, v in shank.items()}
    markers["knee"] = Marker("knee", "femur", np.array([0.0, -0.43, 0.0]))
    model = OsimModel(
        path=Path("m.osim"),
        name="m",
        bodies={},
        joints={},
        markers=markers,
        gravity=np.array([0, -9.81, 0]),
        credits="",
    )
    t = np.linspace(0, 1, 60)
    poses = [(_rotation(0.6 * np.sin(2 * np.pi * s), np.array([0.0, 0.0, 1.0])), np.array([s, 0.5, 0.1])) for s in t]
    seen = {k: np.array([r @ np.array(v) + p for r, p in poses]) for k, v in shank.items()}
    ankle = np.array([r @ ankle_local + p for r, p in poses])
    slide = 0.01 * np.sin(2 * np.pi * t)  # +-1 cm along the shank axis (its local y), mean 0
    knee_true = np.array([r @ knee_local + p for r, p in poses])
    seen["knee"] = np.array([r @ (knee_local + [0.0, d, 0.0]) + p for (r, p), d in zip(poses, slide)])
    rec = Recording(path=Path("w.trc"), time=t, rate_hz=59.0, markers=seen, plates=[])
    before = np.linalg.norm(seen["knee"] - ankle, axis=1)
    assert np.ptp(before) > 0.019
    out, done = attach_to_body(rec, model, {"knee": "tibia"}, set(shank))
    assert done == {"knee": "tibia"}
    after = np.linalg.norm(out.markers["knee"] - ankle, axis=1)
    assert np.ptp(after) < 1e-9  # rigid with the shank
    # the calibration is the trial mean of the slide (zero up to the sampling): the true point
    np.testing.assert_allclose(out.markers["knee"], knee_true, atol=abs(slide.mean()) + 1e-9)
    # a landmark already on the shank comes back unchanged
    seen2 = dict(seen, knee=knee_true)
    out2, _ = attach_to_body(dataclasses.replace(rec, markers=seen2), model, {"knee": "tibia"}, set(shank))
    np.testing.assert_allclose(out2.markers["knee"], knee_true, atol=1e-12)
    # bad input names the flag, the marker or the body
    with pytest.raises(GaitDataError, match="no marker 'patella'"):
        attach_to_body(rec, model, {"patella": "tibia"}, set(shank))
    with pytest.raises(GaitDataError, match="no markers on 'fibula'"):
        attach_to_body(rec, model, {"knee": "fibula"}, set(shank))
    with pytest.raises(GaitDataError, match="'tibia'.*2 tracked markers"):
        attach_to_body(rec, model, {"knee": "tibia"}, {"s1", "s2"})


def test_the_left_cycle_keeps_its_knee_at_a_constant_distance_from_the_ankle():
    """The shipped left cycle's knee follows the shank cluster (--osim-body): its distance to the
    malleoli stays within a few millimetres of the rigid shank's l2 (with the thigh-fixed
    epicondyles it varied by 29 mm), so the plant's chain ankle is the measured one."""
    from exo_env.plant.contact_fit import chain_kinematics
    from exo_env.plant.leg import resolve_gait_leg

    gait = load_gait("opensim_subject01_left")
    d = np.linalg.norm(np.asarray(gait.knee) - np.asarray(gait.ankle), axis=1)
    assert np.ptp(d) < 0.005, np.ptp(d)
    leg, _ = resolve_gait_leg(gait)
    kin = chain_kinematics(gait, leg)
    assert np.abs(kin.ankle - np.asarray(gait.ankle)).max() < 0.003
    assert gait.meta["virtual_markers"]["attached"]["markers"] == {"L.Knee.Lat": "tibia_l", "L.Knee.Med": "tibia_l"}


def test_import_fit_options_are_checked_and_recorded():
    import argparse

    from exo_env.gait import importer

    with pytest.raises(GaitDataError, match="--osim-body 'L.Knee.Lat'"):
        importer._parse_body_flag("L.Knee.Lat")
    with pytest.raises(GaitDataError, match="--osim-body"):
        importer._parse_body_flag("L.Knee.Lat=tibia_l,femur_l")
    assert importer._parse_body_flag(" L.Knee.Lat = tibia_l ") == ("L.Knee.Lat", "tibia_l")
    from exo_env.plant.contact_fit import FitWeights

    for bad in (0.0, -2.0, float("nan")):
        with pytest.raises(GaitDataError, match="--weight-force-y"):
            importer._fit_weights(argparse.Namespace(weight_force_y=bad))
    w = importer._fit_weights(argparse.Namespace(weight_force_y=5.0))
    assert w == FitWeights(force_y=5.0)
    assert importer._fit_weights(argparse.Namespace(weight_force_y=None)) == FitWeights()  # exo fit-grf's
    # the sidecar's record: exo fit-grf's default command, plus the options that differ from its defaults
    parser = argparse.ArgumentParser()
    importer.add_arguments(parser)
    default = parser.parse_args(["--c3d", "x.c3d", "--name", "n"])
    assert importer._fit_command(default, "n", True) == "exo fit-grf --gait n.csv --out n_contact.yaml"
    other = parser.parse_args(
        ["--c3d", "x.c3d", "--name", "n", "--weight-force-y", "5", "--max-stiffness-y", "inf", "--seed", "2"]
    )
    assert importer._fit_command(other, "n", False) == (
        "exo fit-grf --gait n.csv --toe-contact free --weight-force-y 5 --max-stiffness-y inf --seed 2 "
        "--out n_contact.yaml"
    )
    # --osim-body without a model to follow is refused before anything is read
    p = argparse.ArgumentParser()
    importer.add_arguments(p)
    args = p.parse_args(["--trc", "x.trc", "--mot", "x.mot", "--name", "n", "--osim-body", "a=b"])
    with pytest.raises(GaitDataError, match="--osim-body needs --osim"):
        importer.import_recording(read_trc_mot(TRIAL / "subject01_walk.trc", TRIAL / "subject01_walk_grf.mot"), args)
