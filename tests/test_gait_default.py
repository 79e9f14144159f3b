"""The embedded default cycle data/gait/opensim_subject01 against the raw trial it came from."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from exo_env.gait import DEFAULT_GAIT, load_gait
from exo_env.gait import processing as proc
from exo_env.gait.build_default import COORDINATES, build_cycle
from exo_env.gait.cycle import DATA_DIR, GAIT_DIR
from exo_env.gait.kinematics import coordinates_si, right_leg_points
from exo_env.gait.opensim import read_mot, read_osim

TRIAL = DATA_DIR / "opensim-gait10dof18musc"


@pytest.fixture(scope="module")
def cycle():
    return load_gait(DEFAULT_GAIT)


@pytest.fixture(scope="module")
def filtered_fk():
    """Joint centres from the IK angles filtered at 6 Hz, at the trial's 60 Hz (no blend)."""
    model = read_osim(TRIAL / "subject01.osim")
    ik = read_mot(TRIAL / "subject01_walk_IK.mot")
    si = coordinates_si(model, ik)
    q = proc.lowpass(np.column_stack([si[c] for c in COORDINATES]), 60.0, 6.0)
    return ik.time, right_leg_points(model, dict(zip(COORDINATES, q.T)), ik.time)


def test_sampling_uniform_and_fast(cycle):
    assert 1 / cycle.dt_s >= 100
    np.testing.assert_allclose(np.diff(cycle.t), cycle.dt_s, rtol=1e-9)
    assert cycle.t[0] == 0.0
    assert 200 <= cycle.n_samples <= 400
    assert cycle.period_s == pytest.approx(1.235, abs=0.01)


def test_one_stance_of_about_64_percent(cycle):
    contact = cycle.grf[:, 1] > proc.HEEL_STRIKE_THRESHOLD_N
    rises = np.flatnonzero(~np.roll(contact, 1) & contact)
    assert list(rises) == [0]  # exactly one stance, beginning at t = 0
    assert 0.60 <= contact.mean() <= 0.66
    # swing is exactly force-free
    swing = cycle.grf[int(0.7 * cycle.n_samples) : int(0.95 * cycle.n_samples)]
    assert np.all(swing == 0.0)
    assert np.all(cycle.grf[:, 1] >= 0.0)


def test_belt_speed(cycle):
    assert 1.0 <= cycle.belt_speed_m_s <= 1.4
    # independent estimate: median backward velocity of the toe joint in mid-stance
    contact = np.flatnonzero(cycle.grf[:, 1] > proc.HEEL_STRIKE_THRESHOLD_N)
    mid = contact[int(0.3 * contact.size) : int(0.7 * contact.size)]
    toe_vx = cycle.derivative(cycle.toe)[:, 0]
    assert -np.median(toe_vx[mid]) == pytest.approx(cycle.belt_speed_m_s, rel=0.03)


def test_knee_angle_range(cycle):
    psi = np.degrees(cycle.segment_angles()["psi"])
    # measured: 110.0 to 185.2 deg (flexion in swing, ~5 deg hyperextension in late stance)
    assert 106 <= psi.min() <= 114
    assert 182 <= psi.max() <= 189


def test_hip_does_not_progress(cycle):
    hip_v = cycle.derivative(cycle.hip)
    assert abs(hip_v[:, 0].mean()) < 1e-9
    assert np.ptp(cycle.hip[:, 0]) < 0.05
    assert abs(hip_v[:, 1].mean()) < 1e-9


def test_periodic_with_continuous_acceleration(cycle):
    for name in ("hip", "knee", "ankle", "toe"):
        a = cycle.derivative(getattr(cycle, name), 2)
        wrap = np.abs(a[0] - a[-1])
        inner = np.abs(np.diff(a, axis=0)).max(axis=0)
        assert np.all(wrap <= 1.5 * inner), name


def test_accelerations_match_an_independent_derivative(cycle, filtered_fk):
    """Second derivative of the shipped cycle (periodic finite differences) against the second
    derivative of a cubic spline through the 60 Hz filtered trial, outside the blend zone."""
    t_trial, points = filtered_fk
    start = cycle.meta["trial_window_s"][0]
    inner = cycle.t < (1 - proc.BLEND_FRACTION) * cycle.period_s - 0.02
    for name in ("knee", "ankle", "toe"):
        reference = CubicSpline(t_trial, getattr(points, name), axis=0)(start + cycle.t, 2)
        ours = cycle.derivative(getattr(cycle, name), 2)
        error = np.sqrt(np.mean((ours[inner] - reference[inner]) ** 2))
        scale = np.sqrt(np.mean(reference[inner] ** 2))
        assert error < 0.02 * scale, name
        # no spikes anywhere (including the blend zone): bounded by the raw data's peak
        assert np.abs(ours).max() < 1.2 * np.abs(reference).max(), name


def test_grf_matches_the_plate_data(cycle):
    grf = read_mot(TRIAL / "subject01_walk_grf.mot")
    start = cycle.meta["trial_window_s"][0]
    inner = cycle.t < (1 - proc.BLEND_FRACTION) * cycle.period_s
    for k, column in enumerate(("ground_force_vx", "ground_force_vy")):
        raw = np.interp(start + cycle.t, grf.time, grf.column(column))
        assert np.abs(cycle.grf[inner, k] - raw[inner]).max() < 10.0, column
    assert cycle.grf[:, 1].max() == pytest.approx(769, abs=5)
    # COP on the belt surface, 7.5 mm below the lab origin
    np.testing.assert_allclose(cycle.cop[:, 1], -0.0075)


def test_metadata(cycle):
    meta = cycle.meta
    assert cycle.subject_mass_kg == pytest.approx(72.6)
    assert "CC BY 3.0" in cycle.license and "OpenSim" in cycle.source
    assert meta["leg_params"] == "opensim_subject01"
    assert (DATA_DIR.parent / "configs" / "leg" / "opensim_subject01.yaml").is_file()
    assert meta["lowpass_hz"] == 6.0 and meta["sampling_hz"] == 200.0
    np.testing.assert_allclose(meta["trial_window_s"], [0.618, 1.853], atol=0.002)
    assert all(0 < v <= 0.02 for v in meta["fk_validation_rms_m"].values())


def test_csv_round_trip_exact(cycle, tmp_path):
    out = cycle.to_csv(tmp_path / f"{DEFAULT_GAIT}.csv")
    assert out.read_text() == (GAIT_DIR / f"{DEFAULT_GAIT}.csv").read_text()
    assert json.loads(out.with_suffix(".json").read_text()) == json.loads(
        (GAIT_DIR / f"{DEFAULT_GAIT}.json").read_text()
    )
    again = load_gait(out)
    for field in ("t", "hip", "knee", "ankle", "toe", "grf", "cop"):
        assert np.array_equal(getattr(again, field), getattr(cycle, field)), field


def test_shipped_file_is_what_the_build_script_produces(cycle):
    built = build_cycle().cycle
    for field in ("t", "hip", "knee", "ankle", "toe", "grf", "cop"):
        assert np.array_equal(getattr(built, field), getattr(cycle, field)), field
    assert built.belt_speed_m_s == cycle.belt_speed_m_s
    # cgb_params: MedSwing's compass-gait fit, named after the build (python -m tools.studies.med_walker_cgb)
    assert built.meta == {k: v for k, v in cycle.meta.items() if k != "cgb_params"}
