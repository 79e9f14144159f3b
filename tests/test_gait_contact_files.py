"""A gait's contact-model file reloads as the fitted model, bit for bit: the writer's floats
round-trip through YAML, and the fit leaves its thresholds off the sample heights, so that what
the fit records (the sidecar's errors, ``exo gait list``) is what the shipped file gives."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml
from test_contact_fit import FAST, LEG, TRUE, model_gait  # tests/ is on sys.path (pytest's prepend import mode)

from exo_env.plant.contact import ContactParams
from exo_env.plant.contact_fit import (
    THRESHOLD_SAMPLE_MARGIN_M,
    chain_kinematics,
    evaluate_fit,
    fit_contact_model,
    threshold_off_samples,
    write_contact_config,
    yaml_float,
)

AWKWARD = [1e-05, -3.2358041327e-05, 1e16, 0.1, 1 / 3, 2.0**-40, 5e-324, 1.7976931348623157e308, 0.0, 123456.789]


@pytest.mark.parametrize("value", AWKWARD + list(np.random.default_rng(0).normal(size=50) * 10.0 ** np.arange(-25, 25)))
def test_yaml_float_reads_back_as_the_same_float(value):
    text = yaml_float(value)
    assert yaml.safe_load(f"x: {text}")["x"] == value and isinstance(yaml.safe_load(f"x: {text}")["x"], float)


def test_yaml_float_refuses_non_finite_values():
    for bad in (math.inf, math.nan):
        with pytest.raises(ValueError, match="finite"):
            yaml_float(bad)


def _heights() -> np.ndarray:
    return np.array([0.0300000000001, 0.031, 0.031, 0.0310000000004, 0.05, 0.02])


def _below(heights: np.ndarray, threshold: float) -> np.ndarray:
    return heights < threshold  # the contact rule of exo_env.plant.contact (y < y_thres)


@pytest.mark.parametrize("threshold", [0.031, 0.0310000000004, 0.02, 0.05, 0.0305, 0.0300000000001, 0.01, 0.06])
def test_threshold_off_samples_keeps_the_contact_set_and_leaves_the_heights(threshold):
    h = _heights()
    moved = threshold_off_samples(threshold, h)
    np.testing.assert_array_equal(_below(h, moved), _below(h, threshold))
    # the two neighbouring distinct heights, by brute force
    below, above = h[h < threshold], h[h >= threshold]
    gap = (above.min() if above.size else math.inf) - (below.max() if below.size else -math.inf)
    assert np.min(np.abs(h - moved)) >= min(THRESHOLD_SAMPLE_MARGIN_M, gap / 2) * (1 - 1e-12)
    assert abs(moved - threshold) <= THRESHOLD_SAMPLE_MARGIN_M * (1 + 1e-6)  # a move of at most the margin


def test_a_threshold_well_off_the_samples_is_left_alone():
    assert threshold_off_samples(0.0405, _heights()) == 0.0405


def test_fit_bounded_onto_a_sample_height_writes_a_file_that_gives_its_report(tmp_path):
    """A toe threshold whose search box ends on a sample's height (the best value lies above it,
    at the true 3 cm): the search ends on that height, and the fit moves it off, below it (the
    sample stays out of contact, as the search evaluated it). The written file, reloaded, is
    the fitted model exactly and gives the report's errors."""
    gait = model_gait()
    kin = chain_kinematics(gait, LEG)
    toe_y = kin.toe[:, 1]
    cap = float(np.max(toe_y[toe_y < TRUE.toe_threshold_y_m - 0.004]))  # a sample height 4+ mm below the truth
    bounds = [(float(toe_y.min()), cap), (0.07, 0.11), (1.0, 100.0), (-0.2, 0.2)]
    # one fit (no quality targets: a refit at raised weights is not what this checks)
    params, report = fit_contact_model(gait, LEG, bounds=bounds, targets=None, **FAST)
    assert cap - 2 * THRESHOLD_SAMPLE_MARGIN_M < params.toe_threshold_y_m < cap  # at the box's end, just below
    for y, threshold in ((toe_y, params.toe_threshold_y_m), (kin.ankle[:, 1], params.ankle_threshold_y_m)):
        assert np.min(np.abs(y - threshold)) > 0.5 * THRESHOLD_SAMPLE_MARGIN_M
    path = write_contact_config(params, report, tmp_path / "fit.yaml")
    loaded = ContactParams.load(path)
    assert dataclasses.asdict(loaded) == dataclasses.asdict(params)
    errors = evaluate_fit(gait, LEG, loaded)
    assert errors["e_mgrf_rms_nm"] == report.e_mgrf_rms_nm
    assert errors["e_fy_rms_n"] == report.e_fy_rms_n and errors["e_fx_rms_n"] == report.e_fx_rms_n
