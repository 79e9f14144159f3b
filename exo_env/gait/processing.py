"""Signal processing that turns a recorded walking trial into one periodic gait cycle.

Steps (used by :mod:`exo_env.gait.build_default` and :mod:`exo_env.gait.humod`):

1. :func:`lowpass`: zero-lag Butterworth filter (forward-backward), applied to the whole trial
   so that the filter's edge transients stay outside the extracted cycle.
2. :func:`heel_strikes`: right heel strikes = rising crossings of the right vertical GRF through
   a threshold (20 N), linearly interpolated between samples.
3. :func:`cycle_window`: one cycle from a heel strike, sampled on a uniform grid of exactly
   ``rate_hz`` (default 200 Hz) with ``n = round(stride / dt)`` samples, so the period is
   ``n * dt`` (within dt/2 of the measured stride time).
4. :func:`overground_to_treadmill`: removes the mean forward progression over the cycle (the hip
   must not progress on average).
5. :func:`periodic_blend`: makes the cycle periodic by blending its last part smoothly into the
   data that precede its start (the previous stride), so that value, velocity and
   acceleration are continuous across the wrap.
6. :func:`zero_swing`: forces exactly zero where the foot is off the ground.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import butter, filtfilt

from exo_env.gait.cycle import GaitDataError

DEFAULT_RATE_HZ = 200.0
HEEL_STRIKE_THRESHOLD_N = 20.0
KINEMATICS_LOWPASS_HZ = 6.0
GRF_LOWPASS_HZ = 20.0
CONTACT_THRESHOLD_N = 1.0  # below this the plate reports no contact (swing force set to 0)
BLEND_FRACTION = 0.1


def lowpass(values: np.ndarray, rate_hz: float, cutoff_hz: float, order: int = 2, axis: int = 0) -> np.ndarray:
    """Zero-lag low-pass: an ``order``-th order Butterworth run forward and backward
    (``scipy.signal.filtfilt``), i.e. effective order ``2 * order`` with no phase lag.

    The design frequency is raised by the two-pass correction ``1 / (sqrt(2) - 1)**(1/(2 order))``
    (0.802 for order 2, Winter 2009), so that ``cutoff_hz`` is the -3 dB frequency of the combined
    filter. Units of ``values`` are kept; ``rate_hz`` and ``cutoff_hz`` in Hz.
    """
    correction = (np.sqrt(2.0) - 1.0) ** (1.0 / (2 * order))
    design = cutoff_hz / correction
    if not 0 < design < 0.5 * rate_hz:
        raise ValueError(
            f"cut-off {cutoff_hz} Hz (design {design:.3g} Hz) must be below Nyquist ({0.5 * rate_hz:g} Hz)"
        )
    b, a = butter(order, design / (0.5 * rate_hz))
    return filtfilt(b, a, values, axis=axis)


def heel_strikes(t: np.ndarray, force_y: np.ndarray, threshold_n: float = HEEL_STRIKE_THRESHOLD_N) -> np.ndarray:
    """Times, s, at which ``force_y`` (N) rises through ``threshold_n`` (linear interpolation)."""
    above = force_y > threshold_n
    i = np.flatnonzero(~above[:-1] & above[1:])
    frac = (threshold_n - force_y[i]) / (force_y[i + 1] - force_y[i])
    return t[i] + frac * (t[i + 1] - t[i])


def toe_offs(t: np.ndarray, force_y: np.ndarray, threshold_n: float = HEEL_STRIKE_THRESHOLD_N) -> np.ndarray:
    """Times, s, at which ``force_y`` (N) falls through ``threshold_n`` (linear interpolation)."""
    return heel_strikes(t, -force_y, -threshold_n)


@dataclasses.dataclass(frozen=True)
class CycleWindow:
    """One gait cycle in the time base of a trial.

    ``start_s``: heel strike (cycle time 0); ``stride_s``: measured time to the next heel strike;
    ``n``: samples; ``dt_s``: sampling interval; the period is ``n * dt_s``.
    """

    start_s: float
    stride_s: float
    n: int
    dt_s: float

    @property
    def period_s(self) -> float:
        return self.n * self.dt_s

    @property
    def t(self) -> np.ndarray:
        """Cycle times 0, dt, ..., (n-1) dt, s."""
        return np.arange(self.n) * self.dt_s

    @property
    def trial_times(self) -> np.ndarray:
        """The cycle's sample times in the trial's time base, s."""
        return self.start_s + self.t


def cycle_window(strikes: np.ndarray, index: int = 0, rate_hz: float = DEFAULT_RATE_HZ) -> CycleWindow:
    """The cycle from heel strike ``strikes[index]`` to ``strikes[index + 1]`` on a uniform
    grid of ``1 / rate_hz`` (the period ``n / rate_hz`` is within half a sample of the stride)."""
    if index < 0 or index + 1 >= len(strikes):
        raise GaitDataError(
            f"cycle {index} needs heel strikes {index} and {index + 1}; found {len(strikes)} heel strike(s)"
        )
    dt = 1.0 / rate_hz
    stride = float(strikes[index + 1] - strikes[index])
    return CycleWindow(start_s=float(strikes[index]), stride_s=stride, n=int(round(stride / dt)), dt_s=dt)


def smoothstep(s: np.ndarray) -> np.ndarray:
    """Quintic step 0 -> 1 on s in [0, 1] with zero 1st and 2nd derivatives at both ends."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def periodic_blend(
    t: np.ndarray, values: np.ndarray, window: CycleWindow, fraction: float = BLEND_FRACTION, kind: str = "cubic"
) -> np.ndarray:
    """Values of the cycle ``window`` (n, ...) made periodic.

    ``values`` (m, ...) are samples of a smooth (filtered) signal at trial times ``t`` (s),
    interpolated with a cubic spline (``kind="linear"``: linearly, e.g. for 0/1 indicators).
    Over the last ``fraction`` of the period, the signal
    ``v(t0 + s)`` is blended with a quintic weight into ``v(t0 + s - T)`` (the stride that
    precedes the cycle); at ``s = T`` the blend equals ``v(t0)`` with matching first and second
    derivatives, so the periodic extension is C2. Elsewhere the data are untouched.
    """
    period = window.period_s
    first = window.start_s - fraction * period
    if first < t[0] or window.start_s + period > t[-1]:
        raise GaitDataError(
            f"the periodic blend needs data from {first:.3f} s to "
            f"{window.start_s + period:.3f} s; the trial covers {t[0]:.3f}-{t[-1]:.3f} s "
            "(choose a later cycle, or use remove_linear_drift)"
        )
    if kind == "cubic":
        spline = CubicSpline(t, values, axis=0)
    elif kind == "linear":

        def spline(x: np.ndarray) -> np.ndarray:
            flat = np.reshape(values, (len(t), -1))
            out = np.column_stack([np.interp(x, t, col) for col in flat.T])
            return out.reshape((len(x),) + np.shape(values)[1:])
    else:
        raise ValueError(f"kind must be 'cubic' or 'linear', got {kind!r}")
    s = window.t
    weight = smoothstep((s - (1.0 - fraction) * period) / (fraction * period))
    weight = weight.reshape((-1,) + (1,) * (np.ndim(values) - 1))
    current = spline(window.start_s + s)
    previous = spline(window.start_s + s - period)  # the stride before the cycle
    return (1.0 - weight) * current + weight * previous


def remove_linear_drift(values: np.ndarray, end_value: np.ndarray) -> np.ndarray:
    """A periodic version of one cycle without data before its start: subtracts the linear
    drift ``(end_value - values[0]) * i / n`` so that the value after the last sample equals
    the first (``end_value`` = the sample at t = T). Velocity stays discontinuous at the wrap;
    prefer :func:`periodic_blend` when the preceding stride is available."""
    n = values.shape[0]
    ramp = (np.arange(n) / n).reshape((-1,) + (1,) * (np.ndim(values) - 1))
    return values - ramp * (np.asarray(end_value) - values[0])


def overground_to_treadmill(
    t: np.ndarray, x: dict[str, np.ndarray], reference_x: np.ndarray, t_start: float, period_s: float
) -> tuple[dict[str, np.ndarray], float]:
    """Remove the mean forward progression: ``x - v (t - t_start)`` for every array in ``x``.

    ``v = (x_ref(t_start + T) - x_ref(t_start)) / T`` is the mean velocity, m/s, of the
    reference point (the hip, ``reference_x`` sampled at ``t``) over one period ``T``, so that
    the hip does not progress on average in the returned frame. For overground walking ``v``
    is the walking speed and becomes the belt speed; for treadmill data with a residual drift
    the belt speed of the new frame is the belt speed plus ``v``. Returns (shifted x, v).
    """
    spline = CubicSpline(t, reference_x)
    v = float((spline(t_start + period_s) - spline(t_start)) / period_s)
    return {k: a - v * (t - t_start) for k, a in x.items()}, v


def zero_swing(force: np.ndarray, contact: np.ndarray) -> np.ndarray:
    """Force (n, 2) with exact zeros where ``contact`` is False and a non-negative vertical
    component (the ground can only push)."""
    out = np.where(contact[:, None], force, 0.0)
    out[:, 1] = np.maximum(out[:, 1], 0.0)
    return out


def stance_fraction(force_y: np.ndarray, threshold_n: float = HEEL_STRIKE_THRESHOLD_N) -> float:
    """Fraction of the (uniformly sampled) cycle with ``force_y`` above ``threshold_n``."""
    return float(np.mean(force_y > threshold_n))


def belt_speed_from_foot(
    t: np.ndarray,
    x: np.ndarray,
    force_y: np.ndarray,
    window: tuple[float, float] = (0.25, 0.75),
    threshold_n: float = HEEL_STRIKE_THRESHOLD_N,
) -> float:
    """Belt speed, m/s, estimated as the mean backward velocity of a foot point (x, m, in the
    treadmill frame) over the middle of the stance phase.

    The stance phase is the first contiguous interval with ``force_y > threshold_n``; its
    fraction ``window`` (default 25-75 %, when the foot is flat or rolls about the MTP joint and
    the toe joint rests on the belt) is used. Mean velocity = -displacement / duration, so no
    differentiation noise enters.
    """
    contact = force_y > threshold_n
    if not contact.any():
        raise GaitDataError("no stance phase: the vertical force never exceeds the threshold")
    start = int(np.argmax(contact))
    stop = start + int(np.argmax(~contact[start:])) if (~contact[start:]).any() else len(t)
    t0, t1 = t[start], t[stop - 1]
    a, b = t0 + window[0] * (t1 - t0), t0 + window[1] * (t1 - t0)
    xa, xb = np.interp([a, b], t, x)
    return float(-(xb - xa) / (b - a))
