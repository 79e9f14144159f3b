"""Filtering, event detection, cycle extraction and the periodic blend on synthetic signals."""

from __future__ import annotations

import numpy as np
import pytest

from exo_env.gait import GaitDataError
from exo_env.gait import processing as proc


def test_lowpass_cutoff_is_minus_3db_and_zero_lag():
    rate, fc = 600.0, 20.0
    t = np.arange(6000) / rate
    design = fc / (np.sqrt(2) - 1) ** 0.25
    for f in (0.25 * fc, fc, 3 * fc):
        # two passes of a 2nd-order Butterworth: |H| = 1 / (1 + (f / f_design)^4) (analog;
        # the digital design deviates by < 0.004 at these frequencies)
        gain = 1 / (1 + (f / design) ** 4)
        x = np.sin(2 * np.pi * f * t)
        y = proc.lowpass(x, rate, fc)
        mid = slice(1200, 4800)  # whole periods of every test frequency
        amplitude = np.sqrt(2 * np.mean(y[mid] ** 2))
        assert amplitude == pytest.approx(gain, abs=4e-3), f
        if f == fc:
            assert gain == pytest.approx(1 / np.sqrt(2))
        if gain > 0.5:  # zero phase: output in phase with input
            corr = np.dot(y[mid], x[mid]) / np.sqrt(np.dot(y[mid], y[mid]) * np.dot(x[mid], x[mid]))
            assert corr > 0.9999


def test_lowpass_rejects_cutoff_above_nyquist():
    with pytest.raises(ValueError, match="Nyquist"):
        proc.lowpass(np.zeros(100), 60.0, 28.0)


def test_heel_strikes_interpolate_the_threshold_crossing():
    t = np.arange(0, 3, 0.01)
    fy = np.clip(800 * np.sin(2 * np.pi * (t - 0.2) / 1.2), 0, None)
    strikes = proc.heel_strikes(t, fy, 20.0)
    expected = 0.2 + np.arcsin(20 / 800) * 1.2 / (2 * np.pi) + np.array([0, 1.2, 2.4])
    np.testing.assert_allclose(strikes, expected, atol=2e-5)
    offs = proc.toe_offs(t, fy, 20.0)
    np.testing.assert_allclose(offs[0], 0.2 + 0.6 - np.arcsin(20 / 800) * 1.2 / (2 * np.pi), atol=2e-5)


def test_cycle_window_grid():
    window = proc.cycle_window(np.array([0.618178, 1.852224]), 0, 200.0)
    assert window.n == 247 and window.dt_s == 0.005
    assert abs(window.period_s - window.stride_s) <= 0.5 * window.dt_s
    np.testing.assert_allclose(window.trial_times[[0, -1]], [0.618178, 0.618178 + 1.23])
    with pytest.raises(GaitDataError, match="heel strike"):
        proc.cycle_window(np.array([0.5]), 0)


def test_periodic_blend_is_c2_and_leaves_the_rest_alone():
    # a stride-to-stride varying signal: amplitude and offset change from stride to stride
    t = np.arange(0, 4, 0.002)
    stride = 1.1
    v = (1 + 0.1 * t) * np.sin(2 * np.pi * t / stride) + 0.05 * t**2
    window = proc.CycleWindow(start_s=1.3, stride_s=stride, n=220, dt_s=0.005)
    out = proc.periodic_blend(t, v, window, fraction=0.1)
    s = window.t

    def v_at(x):
        return (1 + 0.1 * x) * np.sin(2 * np.pi * x / stride) + 0.05 * x**2

    raw = v_at(window.start_s + s)
    untouched = s < 0.9 * window.period_s
    np.testing.assert_allclose(out[untouched], raw[untouched], atol=1e-6)

    # the raw cycle does not close; the blended one closes with matching derivatives
    def closing(x: np.ndarray) -> np.ndarray:
        return np.array(
            [
                x[0] - x[-1],
                (x[1] - x[-1]) - (x[0] - x[-2]),
                (x[1] - 2 * x[0] + x[-1]) - (x[0] - 2 * x[-1] + x[-2]),
            ]
        )

    assert abs(closing(raw)[0]) > 0.1
    typical = [np.abs(np.diff(out, k)).max() for k in (1, 2, 3)]
    c = np.abs(closing(out))
    assert c[0] < 1.5 * typical[0]
    assert c[1] < 3 * typical[1]
    assert c[2] < 3 * typical[2]
    # multi-column input keeps its shape
    both = proc.periodic_blend(t, np.column_stack([v, 2 * v]), window)
    np.testing.assert_allclose(both[:, 1], 2 * both[:, 0])


def test_periodic_blend_needs_the_preceding_stride():
    t = np.arange(0, 2, 0.01)
    window = proc.CycleWindow(start_s=0.05, stride_s=1.0, n=200, dt_s=0.005)
    with pytest.raises(GaitDataError, match="needs data"):
        proc.periodic_blend(t, np.sin(t), window)


def test_remove_linear_drift_closes_the_cycle():
    n, period = 100, 1.0
    s = np.arange(n) / n * period
    x = np.sin(2 * np.pi * s) + 0.3 * s
    out = proc.remove_linear_drift(x, end_value=np.sin(2 * np.pi) + 0.3)
    np.testing.assert_allclose(out, np.sin(2 * np.pi * s), atol=1e-12)


def test_overground_to_treadmill_removes_walking_speed():
    period, speed = 1.2, 1.35
    t = np.arange(0, 3, 0.01)
    hip = speed * t + 0.03 * np.sin(2 * np.pi * t / period)
    toe = speed * t + 0.3 * np.sin(2 * np.pi * t / period + 1)
    shifted, v = proc.overground_to_treadmill(t, {"hip": hip, "toe": toe}, hip, 0.4, period)
    assert v == pytest.approx(speed, rel=1e-6)
    np.testing.assert_allclose(shifted["hip"], 0.4 * speed + 0.03 * np.sin(2 * np.pi * t / period), atol=1e-6)


def test_zero_swing_and_stance_fraction():
    force = np.array([[5.0, -1.0], [-3.0, 200.0], [1.0, 0.5]])
    out = proc.zero_swing(force, np.array([True, True, False]))
    np.testing.assert_array_equal(out, [[5.0, 0.0], [-3.0, 200.0], [0.0, 0.0]])
    assert proc.stance_fraction(np.array([0, 30, 40, 10.0])) == 0.5


def test_belt_speed_from_a_foot_on_the_belt():
    t = np.arange(0, 1.0, 0.005)
    fy = np.where(t < 0.62, 700.0, 0.0)
    x = np.where(t < 0.62, 0.4 - 1.15 * t, 0.4 - 1.15 * 0.62 + 2.0 * (t - 0.62))
    x = x + np.where(t < 0.1, 0.05 * (0.1 - t), 0.0)  # heel-strike transient outside the window
    assert proc.belt_speed_from_foot(t, x, fy) == pytest.approx(1.15, rel=1e-9)
    with pytest.raises(GaitDataError, match="no stance"):
        proc.belt_speed_from_foot(t, x, np.zeros_like(t))
