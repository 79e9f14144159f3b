"""Identify the GRF model constants (:mod:`exo_env.plant.contact`) from a gait cycle's measured GRF.

Kinematics: the plant's own rigid chain evaluated on the reference motion — the knee K from
the gait data, the data's shank and foot angles phi2, phi1 and the leg's constant segment lengths
l2 (shank), l1 (foot):
``ankle G2 = K - l2 (cos phi2, sin phi2)``, ``toe G1 = G2 - l1 (cos phi1, sin phi1)``,
velocities by differentiating these (periodic derivatives of the data), computed by the same
functions the plant uses (``exo_env.plant.leg``). A model fitted on these points reproduces the
measured GRF when the simulated leg tracks the reference.

Objective: least squares on the three channels F_x, F_y (force of the ground on the foot) and
M_GRF (its moment about the knee, ``(x_C - x_K) F_y - (y_C - y_K) F_x``, with the data's centre
of pressure for the data moment). Each channel's residual is divided by the RMS of its measured
signal over the cycle (so the three are dimensionless and comparable) and multiplied by its
weight, :class:`FitWeights` (default 1, 1, 2: the knee moment is what the plant feels, the
forces keep the split between F_x and F_y physical).

Structure: for fixed thresholds, blend constants a1, a2 and ground height, the contact history
(which samples are in contact, the belt anchors) does not depend on the stiffnesses and
dampings, and the force and moment are linear in those eight constants (the F_y >= 0 clip is
inactive for non-negative constants). So the eight are found by a bounded (non-negative) linear
least-squares solve, whose regressor columns are the model itself evaluated with one constant set
to 1 and the others to 0, and only the four nonlinear constants (toe and ankle thresholds, a1,
a2) are searched (differential evolution, then a Nelder–Mead polish). The ground height is the
median height of the data's centre of pressure during stance.

Swing clearance: each threshold is kept a margin below the lowest mid-swing height of its point
(:func:`swing_heights`). Without that margin the best fit on real data puts the toe threshold
just under the toe joint's mid-swing dip (the model then uses the whole threshold height to
represent the roll onto the toes at push-off), and a simulated shank a fraction of a degree off
its reference would strike the ground in mid-swing. The margin is chosen from the data
(:func:`data_swing_clearance`): 1 cm (:data:`DEFAULT_SWING_CLEARANCE_M`), but at most half the
height the point rises from its lowest (stance) height to its mid-swing dip, so a walker who
lifts the foot little in swing still leaves the threshold the lower half of that range.

Steady state: the contact memory of a periodic gait is evaluated by running ``warmup_cycles``
cycles back to back before the cycle that enters the residual, so a contact that starts before
t = 0 (late swing of the previous cycle) has its anchor where a continuing simulation has it.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.params import ConfigError
from exo_env.plant.contact import (
    C_A1,
    C_A2,
    C_ANKLE_THRES,
    C_GROUND_Y,
    C_HEEL_COP,
    C_TOE_AFTER_HEEL,
    C_TOE_COP,
    C_TOE_THRES,
    CONTACT_ARRAY_FIELDS,
    LINEAR_FIELDS,
    ContactParams,
    evaluate_contact,
    knee_moment_series,
)
from exo_env.plant.leg import LegParams, chain_points_np, chain_velocities_np

# Indices of the linear constants in the packed array.
_LINEAR_INDEX = np.array([CONTACT_ARRAY_FIELDS.index(f) for f in LINEAR_FIELDS])
# Samples whose measured vertical force exceeds this fraction of its peak count as stance.
STANCE_FRACTION = 0.02
# Default margin between each contact threshold and its point's lowest mid-swing height. A shank
# angle error dphi2 moves the foot by l2 * dphi2 (7.5 mm per degree at l2 = 0.43 m), of which
# the vertical part in swing (shank ~30 deg off vertical) is about half, so 1 cm keeps a leg
# that tracks its reference within ~2.5 deg in swing off the ground; a smaller margin buys a
# slightly better fit of the data at the price of spurious swing contacts.
DEFAULT_SWING_CLEARANCE_M = 0.01
# Largest fraction of a point's rise from its lowest height to its mid-swing dip that the
# automatic clearance may take (the threshold keeps the rest as its search range).
SWING_CLEARANCE_FRACTION = 0.5
# Below this rise [m] the point is as low in swing as in stance (a scuffing foot or a wrong leg
# length): no threshold separates the two and the fit stops with an error.
MIN_SWING_RISE_M = 1e-3
# Search range of the roll-over structure's centre-of-pressure offsets along the foot line [m]:
# the heel's pressure centre lies 0-6 cm behind the ankle, the forefoot's up to ~8 cm ahead of the
# metatarsal heads (toes); a little on the other side of each joint is allowed.
COP_OFFSET_BOUNDS_M = (-0.03, 0.10)
# Upper bound on the fitted vertical stiffnesses k_y,G1 and k_y,G2 of the roll-over fits [N/m]. The
# vertical springs stand for the heel pad (and the shoe's sole) under the ankle and the forefoot pad
# under the metatarsal heads. The heel pad is about 16 mm thick unloaded (median 15.99 mm in gait,
# "Effect of loading history on material properties of human heel pad: an in-vivo pilot
# investigation during gait", BMC Musculoskelet Disord 2022, doi:10.1186/s12891-022-05197-w) and is
# compressed by tens of percent of that in the stance phase of walking (in vivo force-deformation
# measurements: Gefen et al. 2001, J Biomech 34:1661; Wearing et al. 2014, Med Sci Sports Exerc
# 46:1588, doi:10.1249/MSS.0000000000000281); a shoe's midsole
# adds its own compression in series, which only lowers the stiffness. 1.5e5 N/m means that one body
# weight (600-900 N on the library's subjects) compresses the contact by at least 4-6 mm, a strain of
# about 0.3 of the bare heel pad. Unbounded, the least-squares fit took 0.2-0.46 MN/m on several real
# cycles (1.3-2 mm per body weight): the fitted force is then so sensitive to the height that a shank
# 1 deg off its reference (l2 * 1 deg ~ 7 mm at the ankle) meets almost 3 body weights in closed loop.
ROLL_OVER_MAX_STIFFNESS_Y_N_M = 1.5e5
# Least distance [m] the fit keeps between each contact threshold and every sample height of its
# point (:func:`threshold_off_samples`). A point is in contact while y < y_thres, so the fitted
# contact history changes only where a threshold crosses a sample's height, and the cost jumps
# there (a touch-down sample more or less, with the dampers' full force at once): the search often
# ends on such a jump, within 1e-11 m of a sample height, where the threshold's last bits decide
# whether that sample touches down (up to 0.8 N·m of e_MGRF,rms on the library's cycles). 1e-6 m
# is far above any rounding (a float written with 9 significant digits moves by < 1e-10 m; the
# chain's kinematics differ between platforms in the last bit, ~1e-17 m) and far below anything
# physical (0.15 N of spring force at 1.5e5 N/m).
THRESHOLD_SAMPLE_MARGIN_M = 1e-6


@dataclasses.dataclass(frozen=True)
class FitWeights:
    """Weights of the residual channels (each already divided by its data RMS)."""

    force_x: float = 1.0
    force_y: float = 1.0
    moment: float = 2.0


# Weights with which the roll-over structure is fitted to the library cycles (exo gait import):
# the vertical force counts double, since with the centre-of-pressure offsets the model no longer
# has to trade F_y for the knee moment's lever arm.
ROLL_OVER_WEIGHTS = FitWeights(force_x=1.0, force_y=2.0, moment=2.0)
ROLL_OVER_OPTIONS = "--toe-contact after-heel --weight-force-y 2"


@dataclasses.dataclass(frozen=True)
class ContactKinematics:
    """Contact-point motion along one periodic gait cycle (n samples, uniform step, t[0] = 0)."""

    t: np.ndarray  # (n,) s
    toe: np.ndarray  # (n, 2) m: G1 from the rigid chain
    toe_v: np.ndarray  # (n, 2) m/s
    ankle: np.ndarray  # (n, 2) m: G2 from the rigid chain
    ankle_v: np.ndarray  # (n, 2) m/s
    knee: np.ndarray  # (n, 2) m: K (prescribed)
    hip_x: np.ndarray  # (n,) m
    belt_speed: float  # m/s, belt moving in -x
    period: float  # s, = n * dt

    def tiled(self, n_cycles: int, start_cycle: int = 0) -> ContactKinematics:
        """``n_cycles`` copies back to back, the first starting at ``start_cycle * period``."""
        k = np.arange(start_cycle, start_cycle + n_cycles)
        t = (self.t[None, :] + self.period * k[:, None]).ravel()

        def rep(a: np.ndarray) -> np.ndarray:
            return np.concatenate([a] * n_cycles, axis=0)

        return ContactKinematics(
            t,
            rep(self.toe),
            rep(self.toe_v),
            rep(self.ankle),
            rep(self.ankle_v),
            rep(self.knee),
            rep(self.hip_x),
            self.belt_speed,
            self.period,
        )

    def evaluate(self, params: ContactParams | np.ndarray, memory: np.ndarray | None = None):
        """:func:`~exo_env.plant.contact.evaluate_contact` along this motion."""
        return evaluate_contact(
            self.t,
            self.toe,
            self.toe_v,
            self.ankle,
            self.ankle_v,
            self.hip_x,
            self.belt_speed,
            params,
            memory=memory,
            knee=self.knee,
        )


def chain_kinematics(gait: Any, leg_params: LegParams) -> ContactKinematics:
    """Toe and ankle of the plant's rigid chain on the reference motion of ``gait``.

    ``gait``: a :class:`exo_env.gait.GaitCycle`; ``leg_params``: a
    :class:`~exo_env.plant.leg.LegParams` (its foot length l1 and shank length l2 are used).
    The points and velocities are those the plant computes (``leg.chain_points`` and
    ``leg.chain_velocities``) when the shank follows the reference phi2 exactly, with the
    angle rates from the gait's periodic derivative as in the plant's gait table.
    """
    angles = gait.segment_angles()
    phi1 = np.asarray(angles["phi1"], dtype=float)  # foot angle: direction G1 -> G2
    phi2 = np.asarray(angles["phi2"], dtype=float)  # shank angle: direction G2 -> K
    knee = np.asarray(gait.knee, dtype=float)
    knee_v = np.asarray(gait.derivative(knee), dtype=float)
    dphi1 = np.asarray(gait.derivative(phi1), dtype=float)
    dphi2 = np.asarray(gait.derivative(phi2), dtype=float)
    P = leg_params.to_array()
    ax, ay, tx, ty = chain_points_np(knee[:, 0], knee[:, 1], phi1, phi2, P)
    avx, avy, tvx, tvy = chain_velocities_np(knee_v[:, 0], knee_v[:, 1], phi1, dphi1, phi2, dphi2, P)
    t = np.asarray(gait.t, dtype=float)
    period = float(t.size * (t[1] - t[0]))
    return ContactKinematics(
        t - t[0],
        np.column_stack([tx, ty]),
        np.column_stack([tvx, tvy]),
        np.column_stack([ax, ay]),
        np.column_stack([avx, avy]),
        knee,
        np.asarray(gait.hip, dtype=float)[:, 0],
        float(gait.belt_speed_m_s),
        period,
    )


@dataclasses.dataclass(frozen=True)
class FitReport:
    """Quality of a contact-model fit over one steady-state cycle."""

    source: str
    leg: str
    e_mgrf_rms_nm: float  # RMS(model M_GRF - data M_GRF) over the cycle
    e_fx_rms_n: float
    e_fy_rms_n: float
    data_mgrf_rms_nm: float  # RMS of the data's M_GRF (scale of the error)
    data_fx_rms_n: float
    data_fy_rms_n: float
    weights: FitWeights
    warmup_cycles: int
    cost: float  # weighted, normalised sum of squares
    toe_swing_clearance_m: float  # lowest mid-swing height of the toe joint minus its threshold (inf: no dip)
    ankle_swing_clearance_m: float  # the same for the ankle
    n_evaluations: int
    t: np.ndarray  # (n,) s
    model_force: np.ndarray  # (n, 2) N
    model_moment: np.ndarray  # (n,) N·m
    model_contact_point: np.ndarray  # (n, 2) m
    data_force: np.ndarray  # (n, 2) N
    data_moment: np.ndarray  # (n,) N·m
    required_clearance_m: tuple[float, float] = (math.nan, math.nan)  # toe, ankle margins the search kept
    toe_after_heel: bool = False  # the roll-over structure: the toe clearance is taken at heel strike
    max_stiffness_y_n_m: float = math.inf  # upper bound of k_y,G1 and k_y,G2 in the fit (inf: the field's range)

    @property
    def fx_error_percent(self) -> float:
        """e_Fx,rms as a percentage of the data's F_x RMS."""
        return 100.0 * self.e_fx_rms_n / self.data_fx_rms_n

    @property
    def fy_error_percent(self) -> float:
        """e_Fy,rms as a percentage of the data's F_y RMS."""
        return 100.0 * self.e_fy_rms_n / self.data_fy_rms_n

    @property
    def mgrf_error_percent(self) -> float:
        """e_MGRF,rms as a percentage of the data's M_GRF RMS."""
        return 100.0 * self.e_mgrf_rms_nm / self.data_mgrf_rms_nm

    def summary(self) -> str:
        toe_req, ankle_req = self.required_clearance_m
        return (
            f"contact fit on gait '{self.source}' (leg '{self.leg}'):\n"
            f"  e_MGRF,rms = {self.e_mgrf_rms_nm:.3f} N·m = {self.mgrf_error_percent:.1f} % of the data's M_GRF rms "
            f"({self.data_mgrf_rms_nm:.2f} N·m)\n"
            f"  e_Fy,rms   = {self.e_fy_rms_n:.2f} N = {self.fy_error_percent:.1f} % of the data's vertical force rms "
            f"({self.data_fy_rms_n:.2f} N)\n"
            f"  e_Fx,rms   = {self.e_fx_rms_n:.2f} N = {self.fx_error_percent:.1f} % of the data's fore-aft force rms "
            f"({self.data_fx_rms_n:.2f} N)\n"
            f"  structure: {'toe contact after heel (roll-over)' if self.toe_after_heel else 'thesis (free toe)'}\n"
            f"  {'clearance' if self.toe_after_heel else 'swing clearance'} above the thresholds: toe "
            f"{1e3 * self.toe_swing_clearance_m:.1f} mm{' (at heel strike)' if self.toe_after_heel else ''}, "
            f"ankle {1e3 * self.ankle_swing_clearance_m:.1f} mm (required: toe {1e3 * toe_req:.1f} mm, "
            f"ankle {1e3 * ankle_req:.1f} mm)\n"
            f"  weights F_x/F_y/M = {self.weights.force_x:g}/{self.weights.force_y:g}/{self.weights.moment:g}, "
            f"warm-up cycles {self.warmup_cycles}, {self.n_evaluations} outer evaluations"
            + (
                f"\n  vertical stiffnesses bounded by {self.max_stiffness_y_n_m:.4g} N/m"
                if math.isfinite(self.max_stiffness_y_n_m)
                else ""
            )
        )


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(a))))


class _Problem:
    """The separable least-squares problem on one steady-state cycle."""

    def __init__(
        self,
        kin: ContactKinematics,
        grf: np.ndarray,
        cop: np.ndarray,
        ground_y: float,
        weights: FitWeights,
        warmup_cycles: int,
        upper: np.ndarray,
        toe_after_heel: bool = False,
    ) -> None:
        self.kin, self.n = kin, kin.t.size
        self.warmup = int(warmup_cycles)
        self.run = kin.tiled(self.warmup + 1)
        self.ground_y = ground_y
        self.data_force = grf
        self.data_moment = knee_moment_series(grf, cop, kin.knee)
        self.scale = np.array([_rms(grf[:, 0]), _rms(grf[:, 1]), _rms(self.data_moment)])
        if not np.all(self.scale > 0):
            raise ValueError("contact fit: the measured GRF (or its knee moment) is identically zero")
        self.w = np.array([weights.force_x, weights.force_y, weights.moment]) / self.scale
        self.target = np.concatenate([self.w[0] * grf[:, 0], self.w[1] * grf[:, 1], self.w[2] * self.data_moment])
        self.upper = upper
        self.toe_after_heel = bool(toe_after_heel)
        self.n_evaluations = 0

    def constants(self, outer: np.ndarray, linear: np.ndarray) -> np.ndarray:
        C = np.zeros(len(CONTACT_ARRAY_FIELDS))
        C[[C_TOE_THRES, C_ANKLE_THRES, C_A1, C_A2]] = outer[:4]
        if outer.size > 4:  # the roll-over structure's centre-of-pressure offsets
            C[[C_HEEL_COP, C_TOE_COP]] = outer[4:6]
        C[C_GROUND_Y] = self.ground_y
        C[C_TOE_AFTER_HEEL] = 1.0 if self.toe_after_heel else 0.0
        C[_LINEAR_INDEX] = linear
        return C

    def channels(self, C: np.ndarray):
        """Model F_x, F_y, M and contact point on the last (steady) cycle."""
        ev = self.run.evaluate(C)
        last = slice(self.warmup * self.n, None)
        return ev.force[last], ev.knee_moment[last], ev.contact_point[last]

    def regressor(self, outer: np.ndarray) -> np.ndarray:
        """Weighted columns d(residual)/d(linear constant): the model with one constant = 1."""
        cols = []
        for j in range(len(LINEAR_FIELDS)):
            unit = np.zeros(len(LINEAR_FIELDS))
            unit[j] = 1.0
            force, moment, _ = self.channels(self.constants(outer, unit))
            cols.append(np.concatenate([self.w[0] * force[:, 0], self.w[1] * force[:, 1], self.w[2] * moment]))
        return np.column_stack(cols)

    def solve_linear(self, outer: np.ndarray) -> tuple[np.ndarray, float]:
        """Best non-negative stiffnesses/dampings for the given nonlinear constants, and the cost."""
        from scipy import optimize  # here, not at import: the exo command line builds its parser from this module

        self.n_evaluations += 1
        A = self.regressor(outer)
        norms = np.linalg.norm(A, axis=0)
        active = norms > 1e-12 * max(norms.max(), 1e-300)
        linear = np.zeros(A.shape[1])
        if np.any(active):
            As = A[:, active] / norms[active]
            res = optimize.lsq_linear(As, self.target, bounds=(0.0, self.upper[active] * norms[active]), method="bvls")
            linear[active] = res.x / norms[active]
        r = A @ linear - self.target
        return linear, float(r @ r)

    def cost(self, outer: np.ndarray) -> float:
        return self.solve_linear(np.asarray(outer, dtype=float))[1]


def swing_heights(kin: ContactKinematics, grf: np.ndarray) -> tuple[float, float]:
    """Lowest mid-swing heights [m] of the toe and the ankle joint: the lowest local minimum of
    each point's height among the samples whose measured vertical GRF is ~0 (both neighbours
    in swing too). The descent into the next touch-down has no minimum and is not counted;
    a point without a mid-swing dip gives +inf."""
    swing = grf[:, 1] <= STANCE_FRACTION * grf[:, 1].max()
    if not swing.any():
        raise ValueError("contact fit: the measured vertical GRF has no swing phase")
    inner = swing & np.roll(swing, 1) & np.roll(swing, -1)

    def lowest_dip(y: np.ndarray) -> float:
        dip = inner & (y < np.roll(y, 1)) & (y <= np.roll(y, -1))
        return float(y[dip].min()) if dip.any() else math.inf

    return lowest_dip(kin.toe[:, 1]), lowest_dip(kin.ankle[:, 1])


def data_swing_clearance(kin: ContactKinematics, grf: np.ndarray) -> tuple[float, float]:
    """Swing clearances [m] of the toe and ankle thresholds chosen from the recorded heights:
    :data:`DEFAULT_SWING_CLEARANCE_M`, but at most :data:`SWING_CLEARANCE_FRACTION` of the rise
    of the point from its lowest height over the cycle (in stance) to its lowest mid-swing dip.
    A point without a mid-swing dip gets the default. ``ValueError`` if a point rises less than
    :data:`MIN_SWING_RISE_M` (its swing is as low as its stance: no threshold separates them)."""
    grf = np.asarray(grf, dtype=float)
    out = []
    for label, y, dip in zip(("toe", "ankle"), (kin.toe[:, 1], kin.ankle[:, 1]), swing_heights(kin, grf)):
        rise = dip - float(y.min())
        if rise < MIN_SWING_RISE_M:
            raise ValueError(
                f"contact fit: the {label} joint of the leg's rigid chain dips in mid-swing to {1e3 * dip:.1f} mm, "
                f"within {1e3 * max(rise, 0.0):.1f} mm of its lowest stance height: no contact threshold separates "
                "swing from stance; check the gait's foot heights and the leg's foot and shank lengths"
            )
        out.append(min(DEFAULT_SWING_CLEARANCE_M, SWING_CLEARANCE_FRACTION * rise))
    return out[0], out[1]


def threshold_off_samples(threshold: float, heights: np.ndarray, margin: float = THRESHOLD_SAMPLE_MARGIN_M) -> float:
    """``threshold`` [m] moved, if need be, to at least ``margin`` (at most half the gap between
    the two neighbouring sample heights) from every value of ``heights`` [m], without changing
    which samples lie below it (``y < threshold``: the contact history it gives is the same).

    The samples below a threshold in (h_k, h_k+1] (two consecutive distinct heights) are those at
    or below h_k, whatever its value in that interval; the threshold is clipped to
    [h_k + m, h_k+1 - m], m = min(margin, (h_k+1 - h_k) / 2)."""
    h = np.unique(np.asarray(heights, dtype=float))
    k = int(np.searchsorted(h, threshold, side="left"))  # h[k - 1] < threshold <= h[k]
    below = float(h[k - 1]) if k > 0 else -math.inf
    above = float(h[k]) if k < h.size else math.inf
    m = min(float(margin), 0.5 * (above - below))
    return float(min(max(threshold, below + m), above - m))


def _first_stance_sample(grf: np.ndarray) -> int:
    """Index of the recorded heel strike: the first sample of the (periodic) stance run."""
    stance = grf[:, 1] > STANCE_FRACTION * grf[:, 1].max()
    idx = np.flatnonzero(stance)
    gaps = np.flatnonzero(np.diff(idx) > 1)
    return int(idx[gaps[0] + 1] if gaps.size else idx[0])


def initial_guess(kin: ContactKinematics, grf: np.ndarray) -> np.ndarray:
    """Thesis §3.2.4: the ankle threshold is the ankle height when the GRF appears, the toe
    threshold the toe height when it vanishes; a1, a2 = the thesis's 10 1/m, 0.1 m."""
    stance = grf[:, 1] > STANCE_FRACTION * grf[:, 1].max()
    idx = np.flatnonzero(stance)
    # the stance phase as a contiguous (periodic) run: its first and last samples
    gaps = np.flatnonzero(np.diff(idx) > 1)
    first = idx[gaps[0] + 1] if gaps.size else idx[0]
    last = idx[gaps[0]] if gaps.size else idx[-1]
    return np.array([kin.toe[last, 1], kin.ankle[first, 1], 10.0, 0.1])


def fit_contact_kinematics(
    kin: ContactKinematics,
    grf: np.ndarray,
    cop: np.ndarray,
    *,
    source: str = "",
    leg: str = "",
    ground_y: float | None = None,
    weights: FitWeights = FitWeights(),
    warmup_cycles: int = 1,
    swing_clearance_m: float | None = None,
    bounds: Sequence[tuple[float, float]] | None = None,
    seed: int = 0,
    maxiter: int = 60,
    popsize: int = 12,
    toe_after_heel: bool = False,
    max_stiffness_y_n_m: float | None = None,
) -> tuple[ContactParams, FitReport]:
    """Fit the contact model to measured ``grf`` (n, 2) [N] and ``cop`` (n, 2) [m] along ``kin``.

    ``swing_clearance_m``: each threshold stays at least this far below its point's lowest
    mid-swing height (:func:`swing_heights`), so a simulated leg that deviates a little from the
    reference does not touch the ground in swing; default (None) from the data, per point
    (:func:`data_swing_clearance`).
    ``bounds``: search box for (toe threshold, ankle threshold, a1, a2); default: each threshold
    between its point's lowest height and the swing limit above (at most 0.15 m higher), a1 in
    [1, 200] 1/m, a2 in [-0.4, 0.4] m.
    ``ground_y``: default the median centre-of-pressure height in stance.
    ``toe_after_heel``: fit the heel-to-toe roll-over structure (docs/MODEL.md §5.1; the key
    ``toe_contact_after_heel``): the toe may touch down only while the ankle point is in contact,
    so the toe threshold is bounded by the toe's height at the recorded heel strike (minus the
    toe clearance: no toe impact at touch-down) instead of by its mid-swing dip.
    ``max_stiffness_y_n_m``: upper bound [N/m] of the two vertical stiffnesses k_y,G1, k_y,G2 in
    the linear solve (default None: the field's range, as before; the roll-over fits of the gait
    library use :data:`ROLL_OVER_MAX_STIFFNESS_Y_N_M`, the heel pad's stiffness).
    """
    grf = np.asarray(grf, dtype=float)
    cop = np.asarray(cop, dtype=float)
    n = kin.t.size
    for name, a in (("grf", grf), ("cop", cop)):
        if a.shape != (n, 2):
            raise ValueError(f"contact fit: '{name}' must have shape ({n}, 2), got {a.shape}")
    if not np.all(np.isfinite(grf)):
        raise ValueError("contact fit: 'grf' contains non-finite values")
    stance = grf[:, 1] > STANCE_FRACTION * grf[:, 1].max()
    if not stance.any():
        raise ValueError("contact fit: the measured vertical GRF is never positive")
    # the data moment needs the COP only where there is a force
    cop = np.where(np.isfinite(cop), cop, 0.0)
    if ground_y is None:
        ground_y = float(np.median(cop[stance, 1]))
    fields = {f.name: f for f in dataclasses.fields(ContactParams)}
    upper = np.array([fields[name].metadata["high"] for name in LINEAR_FIELDS], dtype=float)
    k_y_max = math.inf
    if max_stiffness_y_n_m is not None:
        k_y_max = float(max_stiffness_y_n_m)
        if not (math.isfinite(k_y_max) and k_y_max > 0.0):
            raise ValueError(
                f"contact fit: max_stiffness_y_n_m (--max-stiffness-y) must be a finite stiffness > 0 N/m, "
                f"got {max_stiffness_y_n_m!r}"
            )
        for name in ("toe_stiffness_y_n_m", "ankle_stiffness_y_n_m"):
            i = LINEAR_FIELDS.index(name)
            upper[i] = min(upper[i], k_y_max)
    problem = _Problem(kin, grf, cop, float(ground_y), weights, warmup_cycles, upper, toe_after_heel)

    x0 = initial_guess(kin, grf)
    toe_swing, ankle_swing = swing_heights(kin, grf)
    toe_lo, ankle_lo = float(kin.toe[:, 1].min()), float(kin.ankle[:, 1].min())
    if swing_clearance_m is None:
        toe_clear, ankle_clear = data_swing_clearance(kin, grf)
    else:
        toe_clear = ankle_clear = float(swing_clearance_m)
        if not (math.isfinite(toe_clear) and toe_clear >= 0.0):
            raise ValueError(f"contact fit: swing clearance must be a finite length >= 0 m, got {swing_clearance_m}")
    if toe_after_heel:
        # the toe cannot touch down in swing (the heel is up), only once the heel is on the ground:
        # its threshold must lie below the toe's height at heel strike, not below its swing dip
        toe_swing = float(kin.toe[_first_stance_sample(grf), 1])
        if swing_clearance_m is None:
            toe_clear = DEFAULT_SWING_CLEARANCE_M
    if bounds is None:
        bounds = [
            (toe_lo, min(toe_lo + 0.15, toe_swing - toe_clear)),
            (ankle_lo, min(ankle_lo + 0.15, ankle_swing - ankle_clear)),
            (1.0, 200.0),
            (-0.4, 0.4),
        ]
    bounds = [tuple(map(float, b)) for b in bounds]
    if toe_after_heel and len(bounds) == 4:
        bounds += [COP_OFFSET_BOUNDS_M, COP_OFFSET_BOUNDS_M]  # heel, toe centre-of-pressure offsets
    if len(bounds) != (6 if toe_after_heel else 4):
        raise ValueError(
            "contact fit: bounds must be 4 (low, high) pairs (toe, ankle threshold, a1, a2; the roll-over "
            f"structure adds the heel and toe centre-of-pressure offsets to the 4 given): {bounds}"
        )
    lo, hi = np.array(bounds).T
    if np.any(hi <= lo):
        raise ValueError(
            f"contact fit: empty search box {bounds}: a swing clearance of toe {1e3 * toe_clear:.1f} mm / "
            f"ankle {1e3 * ankle_clear:.1f} mm leaves no room between the lowest heights (toe {1e3 * toe_lo:.1f}, "
            f"ankle {1e3 * ankle_lo:.1f} mm) and the mid-swing dips (toe {1e3 * toe_swing:.1f}, ankle "
            f"{1e3 * ankle_swing:.1f} mm); use the automatic clearance or a smaller --swing-clearance"
        )
    if x0.size < lo.size:
        x0 = np.concatenate([x0, np.zeros(lo.size - x0.size)])  # offsets start at the joints
    x0 = lo + (hi - lo) * np.clip((x0 - lo) / (hi - lo), 1e-6, 1 - 1e-6)  # strictly inside
    from scipy import optimize

    de = optimize.differential_evolution(
        problem.cost,
        bounds,
        x0=x0,
        seed=seed,
        maxiter=maxiter,
        popsize=popsize,
        tol=1e-10,
        polish=False,
        init="sobol",
    )
    nm = optimize.minimize(
        problem.cost,
        de.x,
        method="Nelder-Mead",
        bounds=bounds,
        options=dict(xatol=1e-7, fatol=1e-12 * max(de.fun, 1e-12), maxiter=4000, adaptive=True),
    )
    outer = np.array(nm.x if nm.fun <= de.fun else de.x, dtype=float)
    # the thresholds off the sample heights: the same contact history, robust to any rounding
    outer[0] = threshold_off_samples(outer[0], kin.toe[:, 1])
    outer[1] = threshold_off_samples(outer[1], kin.ankle[:, 1])
    linear, cost = problem.solve_linear(outer)
    C = problem.constants(outer, linear)
    values = dict(zip(CONTACT_ARRAY_FIELDS, map(float, C)))
    values["toe_contact_after_heel"] = bool(toe_after_heel)
    params = ContactParams.from_mapping(values, source=f"contact fit of '{source}'")
    force, moment, point = problem.channels(params.to_array())
    report = FitReport(
        source=source,
        leg=leg,
        e_mgrf_rms_nm=_rms(moment - problem.data_moment),
        e_fx_rms_n=_rms(force[:, 0] - grf[:, 0]),
        e_fy_rms_n=_rms(force[:, 1] - grf[:, 1]),
        data_mgrf_rms_nm=float(problem.scale[2]),
        data_fx_rms_n=float(problem.scale[0]),
        data_fy_rms_n=float(problem.scale[1]),
        weights=weights,
        warmup_cycles=int(warmup_cycles),
        cost=cost,
        toe_swing_clearance_m=toe_swing - params.toe_threshold_y_m,
        ankle_swing_clearance_m=ankle_swing - params.ankle_threshold_y_m,
        n_evaluations=problem.n_evaluations,
        t=kin.t.copy(),
        model_force=force,
        model_moment=moment,
        model_contact_point=point,
        data_force=grf.copy(),
        data_moment=problem.data_moment,
        required_clearance_m=(toe_clear, ankle_clear),
        toe_after_heel=bool(toe_after_heel),
        max_stiffness_y_n_m=k_y_max,
    )
    return params, report


def fit_contact_model(gait: Any, leg_params: LegParams, **options: Any) -> tuple[ContactParams, FitReport]:
    """Identify :class:`ContactParams` from a :class:`~exo_env.gait.GaitCycle`'s measured GRF,
    with the toe/ankle of the rigid chain built from ``leg_params`` (options: see
    :func:`fit_contact_kinematics`)."""
    kin = chain_kinematics(gait, leg_params)
    options.setdefault("source", str(getattr(gait, "name", "") or ""))
    options.setdefault("leg", str(getattr(leg_params, "name", "") or ""))
    return fit_contact_kinematics(kin, np.asarray(gait.grf), np.asarray(gait.cop), **options)


def evaluate_fit(
    gait: Any, leg_params: LegParams, params: ContactParams, *, warmup_cycles: int = 1
) -> dict[str, float]:
    """RMS errors (N·m, N) of given constants on a gait cycle, measured like the fit's report."""
    kin = chain_kinematics(gait, leg_params)
    grf, cop = np.asarray(gait.grf, dtype=float), np.asarray(gait.cop, dtype=float)
    cop = np.where(np.isfinite(cop), cop, 0.0)
    ev = kin.tiled(warmup_cycles + 1).evaluate(params)
    last = slice(warmup_cycles * kin.t.size, None)
    data_moment = knee_moment_series(grf, cop, kin.knee)
    return {
        "e_mgrf_rms_nm": _rms(ev.knee_moment[last] - data_moment),
        "e_fx_rms_n": _rms(ev.force[last, 0] - grf[:, 0]),
        "e_fy_rms_n": _rms(ev.force[last, 1] - grf[:, 1]),
    }


def yaml_float(value: float, digits: int | None = None) -> str:
    """``value`` as a YAML scalar that reads back as the same float64: ``repr`` (the shortest
    round-tripping decimal), with a ``.0`` added to a bare mantissa, since YAML 1.1 (PyYAML)
    reads ``1e-05`` as a string but ``1.0e-05`` as a float. ``digits``: round to that many
    significant digits first (the leg files' 6)."""
    value = float(value) if digits is None else float(f"{float(value):.{digits}g}")
    if not math.isfinite(value):
        raise ValueError(f"not a finite number: {value!r}")
    text = repr(value)
    mantissa, e, exponent = text.partition("e")
    if e and "." not in mantissa:
        text = f"{mantissa}.0e{exponent}"
    return text


def write_contact_config(params: ContactParams, report: FitReport, path: str | Path) -> Path:
    """Write ``params`` as a contact YAML with a comment header describing the fit."""
    path = Path(path)
    w = report.weights
    header = [
        "# Ground-contact (GRF) model constants identified by exo_env.plant.contact_fit",
        f"# source gait: {report.source or '(unnamed)'}; leg parameters: {report.leg or '(unnamed)'}",
        "# kinematics: the rigid toe/ankle chain of the leg model on the reference motion",
        f"# objective: F_x, F_y, M_GRF residuals / data RMS, weights {w.force_x:g}/{w.force_y:g}/{w.moment:g}; "
        f"{report.warmup_cycles} warm-up cycle(s)",
        f"# e_MGRF,rms = {report.e_mgrf_rms_nm:.3f} N·m (data M_GRF rms {report.data_mgrf_rms_nm:.2f} N·m); "
        f"e_Fx,rms = {report.e_fx_rms_n:.2f} N ({report.fx_error_percent:.1f} % of the data's rms); "
        f"e_Fy,rms = {report.e_fy_rms_n:.2f} N ({report.fy_error_percent:.1f} % of the data's rms)",
        (
            f"# swing clearance above the thresholds: toe {1e3 * report.toe_swing_clearance_m:.1f} mm, "
            if not report.toe_after_heel
            else f"# structure: toe contact after heel (roll-over); toe {1e3 * report.toe_swing_clearance_m:.1f} mm "
            "below its height at heel strike, swing clearance "
        )
        + f"ankle {1e3 * report.ankle_swing_clearance_m:.1f} mm",
    ]
    if math.isfinite(report.max_stiffness_y_n_m):
        header.append(f"# vertical stiffnesses bounded by {report.max_stiffness_y_n_m:.4g} N/m (heel pad)")
    # the shortest decimal that reads back as the same float64, so a model loaded from the file is
    # the fitted one, bit for bit, and gives the errors recorded above and in the sidecar
    body = [f"{name}: {yaml_float(value)}" for name, value in params.to_dict().items() if not isinstance(value, bool)]
    if params.toe_contact_after_heel:  # the thesis structure is written as before: without the key
        body.append("toe_contact_after_heel: true")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(header + body) + "\n")
    return path


def _length_or_auto(text: str) -> float | None:
    if text.strip().lower() == "auto":
        return None
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected 'auto' or a length in metres, got {text!r}") from None
    if not (math.isfinite(value) and 0.0 <= value <= 0.1):
        raise argparse.ArgumentTypeError(f"swing clearance must be 'auto' or in [0, 0.1] m, got {text!r}")
    return value


def add_fit_arguments(parser: argparse.ArgumentParser) -> None:
    """The fit's options (shared by ``exo fit-grf`` and ``python -m exo_env.plant.contact_fit``)."""
    parser.add_argument("--gait", default="opensim_subject01", help="gait cycle name or CSV path")
    parser.add_argument(
        "--leg",
        default=None,
        help="leg parameter set name or YAML path (default: the gait sidecar's 'leg_params', "
        "relative to the sidecar's folder; without one the environment's default leg)",
    )
    parser.add_argument(
        "--swing-clearance",
        type=_length_or_auto,
        default=None,
        metavar="auto|METRES",
        help="margin [m] between each contact threshold and its point's lowest mid-swing height "
        f"(default auto: {DEFAULT_SWING_CLEARANCE_M:g} m, at most {SWING_CLEARANCE_FRACTION:g} of the "
        "point's rise from stance to mid-swing, per point)",
    )
    parser.add_argument(
        "--weight-force-x",
        type=float,
        default=FitWeights.force_x,
        help="weight of the fore-aft force residual (each channel divided by its data rms)",
    )
    parser.add_argument(
        "--weight-force-y", type=float, default=FitWeights.force_y, help="weight of the vertical force residual"
    )
    parser.add_argument("--weight-moment", type=float, default=FitWeights.moment, help="weight of the M_GRF residual")
    parser.add_argument(
        "--warmup-cycles", type=int, default=1, help="cycles run before the evaluated one (steady-state contact memory)"
    )
    parser.add_argument(
        "--ground-y",
        type=float,
        default=None,
        help="ground height [m] (default: median centre-of-pressure height in stance)",
    )
    parser.add_argument(
        "--bounds",
        type=float,
        nargs=8,
        default=None,
        metavar=("TOE_LO", "TOE_HI", "ANKLE_LO", "ANKLE_HI", "A1_LO", "A1_HI", "A2_LO", "A2_HI"),
        help="search box of the nonlinear constants: thresholds [m], a1 [1/m], a2 [m] "
        "(default: from the heights and the swing clearance)",
    )
    parser.add_argument(
        "--max-stiffness-y",
        type=float,
        default=None,
        metavar="N_PER_M",
        help="upper bound [N/m] of the fitted vertical stiffnesses k_y of toe and ankle (default: none; the "
        f"gait library's roll-over fits use {ROLL_OVER_MAX_STIFFNESS_Y_N_M:g}, the heel pad's, docs/MODEL.md §5.1)",
    )
    parser.add_argument("--maxiter", type=int, default=60, help="differential-evolution generations")
    parser.add_argument("--popsize", type=int, default=12, help="differential-evolution population per constant")
    parser.add_argument("--seed", type=int, default=0, help="seed of the differential evolution")
    add_toe_contact_argument(parser, default="free")


def add_toe_contact_argument(parser: argparse.ArgumentParser, default: str, note: str = "") -> None:
    """``--toe-contact``, the fitted model's structure (``exo fit-grf``, ``exo gait import``; they
    differ only in the default); ``note`` is added to the help."""
    parser.add_argument(
        "--toe-contact",
        choices=("free", "after-heel"),
        default=default,
        help="structure of the fitted contact model: 'free' = the thesis's independent toe and ankle "
        "thresholds; 'after-heel' = the toe may touch down only while the ankle point is in contact "
        f"(heel-to-toe roll-over, docs/MODEL.md §5.1; writes toe_contact_after_heel: true); default {default}"
        + (f"; {note}" if note else ""),
    )


def run_fit(args: argparse.Namespace) -> int:
    """Fit, print the report (which leg, errors as % of the data) and write ``args.out`` if given."""
    from exo_env.gait import load_gait
    from exo_env.plant.leg import resolve_gait_leg

    try:
        for name in ("warmup_cycles", "maxiter", "popsize"):
            if getattr(args, name) < (0 if name == "warmup_cycles" else 1):
                raise ValueError(f"--{name.replace('_', '-')} must be >= {0 if name == 'warmup_cycles' else 1}")
        gait = load_gait(args.gait)
        if args.leg:
            leg, leg_name = LegParams.load(args.leg), Path(str(args.leg)).stem
            leg_note = f"leg '{args.leg}' (--leg)"
        else:
            leg, leg_note = resolve_gait_leg(gait)
            leg_name = Path(str(gait.meta.get("leg_params", "thesis_humod"))).stem
        print(f"gait '{gait.name}', {leg_note}", flush=True)
        weights = FitWeights(args.weight_force_x, args.weight_force_y, args.weight_moment)
        bounds = None if args.bounds is None else list(zip(args.bounds[0::2], args.bounds[1::2]))
        params, report = fit_contact_model(
            gait,
            leg,
            source=gait.name,
            leg=leg_name,
            weights=weights,
            warmup_cycles=args.warmup_cycles,
            seed=args.seed,
            swing_clearance_m=args.swing_clearance,
            ground_y=args.ground_y,
            bounds=bounds,
            maxiter=args.maxiter,
            popsize=args.popsize,
            toe_after_heel=getattr(args, "toe_contact", "free") == "after-heel",
            max_stiffness_y_n_m=getattr(args, "max_stiffness_y", None),
        )
    except (ConfigError, ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(report.summary())
    for name, value in params.to_dict().items():
        print(f"  {name:24s} {value:.6g}")
    if args.out:
        print(f"wrote {write_contact_config(params, report, args.out)}")
        if "contact_params" not in gait.meta and gait.folder is not None:
            print(
                "  to use it with this gait by default (env, exo compare --gaits), add to its sidecar: "
                f'"contact_params": "{os.path.relpath(Path(args.out).resolve(), gait.folder)}"'
            )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m exo_env.plant.contact_fit --gait NAME [--leg NAME] [--out FILE] [options]``."""
    parser = argparse.ArgumentParser(
        prog="python -m exo_env.plant.contact_fit",
        description="Identify the ground-contact model constants from a gait cycle's measured GRF.",
    )
    add_fit_arguments(parser)
    parser.add_argument("--out", default=None, help="write the fitted constants to this YAML file")
    return run_fit(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
