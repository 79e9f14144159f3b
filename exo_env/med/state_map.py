"""CGB state from body positions (thesis Eqs. 4-6) and the recorded swing of a gait cycle.

This is the only place where the project's gait frame (x forward, y up, angles counter-clockwise
from +x, ``docs/MODEL.md`` §1) meets the thesis's CGB angles (from the vertical, clockwise
positive, θ1 stance = left leg, θ2 swing = right leg):

    θ1 = arcsin((p_x,hip - p_x,ankle,L) / L)                                   (4)
    θ2 = arcsin((p_x,hip - p_x,ankle,R) / L)                                   (5)
    p_x,hip = (p_x,hip,L + p_x,hip,R) / 2 - c_hip                              (6)

The ankle is the foot point (thesis §III-A). c_hip puts the hip midway between the ankles at the
right heel strike, so that the CGB's heel-strike condition θ1 + θ2 = 0 holds there.

The project's gait files hold the right leg only. For v0 the left leg is the right leg half a
cycle later (a symmetric gait; docs/MODEL-MED.md §4); in the sagittal projection both hip joint centres
share the one recorded hip x.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from exo_env.gait import GaitCycle
from exo_env.gait.cycle import GaitDataError

HEEL_STRIKE_THRESHOLD_N = 20.0  # N; the gait pipeline's contact threshold (gait.processing)


def cgb_angles(
    hip_x: np.ndarray, ankle_left_x: np.ndarray, ankle_right_x: np.ndarray, c_hip: float, leg_length_m: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """(θ1, θ2), rad, from the hip and ankle x positions (m) by Eqs. 4-6 (hip_x is the mean of
    both hip joint centres). Raises ValueError when a leg would be longer than L horizontally."""
    ph = np.asarray(hip_x, dtype=np.float64) - c_hip
    r1 = (ph - np.asarray(ankle_left_x)) / leg_length_m
    r2 = (ph - np.asarray(ankle_right_x)) / leg_length_m
    if np.any(np.abs(r1) > 1) or np.any(np.abs(r2) > 1):
        raise ValueError("hip-ankle horizontal distance exceeds the CGB leg length L (Eqs. 4-5 undefined)")
    return np.arcsin(r1), np.arcsin(r2)


def hip_correction(hip_x_hs: float, ankle_left_x_hs: float, ankle_right_x_hs: float) -> float:
    """c_hip, m: hip x minus the midpoint of the ankles at the right heel strike (Eq. 6)."""
    return float(hip_x_hs - 0.5 * (ankle_left_x_hs + ankle_right_x_hs))


def half_cycle_shift(cycle: GaitCycle, values: np.ndarray) -> np.ndarray:
    """``values`` (one per sample) half a period later: the other leg of a symmetric gait.
    Periodic linear interpolation (an odd sample count puts the shift between two samples)."""
    n = cycle.n_samples
    idx = (np.arange(n) + 0.5 * n) % n
    lo = np.floor(idx).astype(int)
    frac = idx - lo
    v = np.asarray(values, dtype=np.float64)
    return (1.0 - frac) * v[lo] + frac * v[(lo + 1) % n]


@dataclasses.dataclass(frozen=True)
class RecordedSwing:
    """The right swing of a gait cycle in CGB coordinates (from right toe-off to heel strike)."""

    gait: str
    t: np.ndarray  # s since toe-off, (k,), the last sample is the heel strike
    x: np.ndarray  # (k, 4): θ1, θ2 (rad), θ̇1, θ̇2 (rad/s)
    c_hip_m: float
    toe_off_index: int  # sample of the cycle at toe-off (first sample without contact)
    toe_off_fraction: float  # toe-off time / period
    z_hs_m: float  # recorded ankle-to-ankle distance at heel strike
    leg_length_m: float
    subject_mass_kg: float

    @property
    def duration_s(self) -> float:
        """Recorded swing duration, s."""
        return float(self.t[-1])

    def state_at(self, phase: float) -> np.ndarray:
        """CGB state at a fraction ``phase`` in [0, 1) of the recorded swing (linear interpolation)."""
        if not 0.0 <= phase < 1.0:
            raise ValueError(f"start_phase must lie in [0, 1), got {phase!r}")
        tq = phase * self.duration_s
        return np.array([np.interp(tq, self.t, self.x[:, j]) for j in range(4)])


def recorded_swing(cycle: GaitCycle, leg_length_m: float = 1.0, threshold_n: float | None = None) -> RecordedSwing:
    """The right swing of ``cycle`` mapped to the CGB (Eqs. 4-6, left ankle by half-cycle shift).

    Toe-off is the first sample after stance with the vertical GRF at or below the contact
    threshold (the sidecar's ``heel_strike_threshold_n``, default 20 N); the swing ends at the
    cycle's end, the next right heel strike (t = period). Rates are periodic central differences,
    (θ[i+1] - θ[i-1]) / (2 dt), as docs/MODEL-MED.md §4 prescribes for 200 Hz data.
    """
    thr = float(
        cycle.meta.get("heel_strike_threshold_n", HEEL_STRIKE_THRESHOLD_N) if threshold_n is None else threshold_n
    )
    fy = cycle.grf[:, 1]
    contact = fy > thr
    # a cycle cut exactly at heel strike may open with a few samples of force still rising
    # through the threshold: they are stance (at most 5 % of the cycle)
    first = int(np.argmax(contact))
    if not contact.any() or contact[first:].all() or first > 0.05 * len(contact):
        raise GaitDataError(f"{cycle.name}: a cycle must start in stance (heel strike) and contain a swing")
    contact[:first] = True
    to = int(np.argmax(~contact))
    if contact[to:].any():
        raise GaitDataError(f"{cycle.name}: contact again after toe-off (sample {to}); expected one swing")
    hip = cycle.hip[:, 0]
    ank_r = cycle.ankle[:, 0]
    ank_l = half_cycle_shift(cycle, ank_r)
    c_hip = hip_correction(hip[0], ank_l[0], ank_r[0])
    th1, th2 = cgb_angles(hip, ank_l, ank_r, c_hip, leg_length_m)
    dt = cycle.dt_s
    w1, w2 = ((np.roll(v, -1) - np.roll(v, 1)) / (2.0 * dt) for v in (th1, th2))
    idx = np.r_[np.arange(to, cycle.n_samples), 0]  # the heel strike is sample 0 of the next cycle
    x = np.column_stack([th1[idx], th2[idx], w1[idx], w2[idx]])
    t = np.arange(idx.size) * dt
    z_hs = float(ank_r[0] - ank_l[0])
    return RecordedSwing(
        gait=cycle.name,
        t=t,
        x=x,
        c_hip_m=c_hip,
        toe_off_index=to,
        toe_off_fraction=to * dt / cycle.period_s,
        z_hs_m=z_hs,
        leg_length_m=leg_length_m,
        subject_mass_kg=cycle.subject_mass_kg,
    )
