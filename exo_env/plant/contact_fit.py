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
of pressure for the data moment), and on the vertical impulse per cycle (integral of F_y over the
cycle). Each channel's residual is divided by the RMS of its measured signal over the cycle, the
impulse's by the data's impulse (so all are dimensionless and comparable), and multiplied by its
weight, :class:`FitWeights` (default 1, 3, 3, 6: docs/MODEL.md §5.3).

Quality targets (:class:`FitTargets`, default F_y error <= 30 % of the data's rms, e_MGRF <= 8 N·m,
impulse within 5 %): a fit that misses one is repeated with that channel's weight raised
(:func:`reweighted`, at most :data:`MAX_REWEIGHTS` times) and the fit closest to the targets is
kept. Seed-reproducible: the same options give the same constants bit for bit.

Defaults (``exo fit-grf`` and ``exo gait import``): the heel-to-toe roll-over structure
(docs/MODEL.md §5.1), the vertical stiffnesses bounded by the heel pad's
(:data:`ROLL_OVER_MAX_STIFFNESS_Y_N_M`) and the vertical dampings by :data:`MAX_DAMPING_Y_NS_M`.

Structure: for fixed thresholds, blend constants a1, a2 and ground height, the contact history
(which samples are in contact, the belt anchors) does not depend on the stiffnesses and
dampings, and the force and moment (and so the impulse) are linear in those eight constants (the
F_y >= 0 clip is inactive for non-negative constants). So the eight are found by a bounded
(non-negative) linear least-squares solve, whose regressor columns are the model itself
(:func:`~exo_env.plant.contact.contact_force`, in one compiled loop) evaluated with one constant
set to 1 and the others to 0, reduced to its 8 x 8 triangle before the bounded solver runs, and
only the four nonlinear constants (toe and ankle thresholds, a1, a2; the roll-over structure adds
the two centre-of-pressure offsets) are searched (differential evolution, then a Nelder–Mead
polish). The ground height is the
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

import numba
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
    MEMORY_SIZE,
    ContactParams,
    contact_force_along,
    evaluate_contact,
    knee_moment,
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
# Upper bound on the fitted vertical dampings c_y,G1 and c_y,G2 [N·s/m] (default fit). A damper
# pushes on a point's downward speed, which in closed loop is the reference's plus the shank's rate
# error: at heel strike, with the shank 10-20 deg off vertical, a rate error of 0.5 rad/s (the
# library controllers' e_phi2_dot,rms are 0.2-0.4 rad/s) moves the ankle down by up to
# l2 * 0.5 rad/s * sin 20 deg ~ 0.07 m/s, which at 1e4 N·s/m adds 740 N, about one body weight
# (the same margin as the stiffness bound's 1 deg). Unbounded, the fit with the impulse term put
# 5.7e4 N·s/m on the ankle of sm2019_2014004_c4: its force jumped by 2 body weights at touch-down
# on the reference motion and reached 2.6 body weights in closed loop (PD + FSA2, nominal; recorded
# peak 1.09). The library's earlier fits stayed below 7.4e3 N·s/m, the thesis's below 1e3.
MAX_DAMPING_Y_NS_M = 1.0e4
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


# Largest weight of a residual channel: the channels are normalised by their data scale, so a
# weight states how many times more a relative error of that channel counts than one of weight 1;
# beyond 1000 the other channels would be negligible and the least-squares problem ill-conditioned.
MAX_FIT_WEIGHT = 1000.0


@dataclasses.dataclass(frozen=True)
class FitWeights:
    """Weights of the residual channels (each already divided by its data scale; dimensionless,
    each in [0, :data:`MAX_FIT_WEIGHT`], not all zero).

    ``force_x``, ``force_y``, ``moment``: the sample residuals of F_x, F_y and M_GRF over the
    cycle, each divided by the RMS of its measured signal. ``impulse``: the vertical impulse per
    cycle, ``(I_model - I_data) / I_data`` with ``I = integral of F_y dt`` over the cycle [N·s],
    counted as one residual on each of the cycle's n samples (times sqrt(n)), so a weight w on a
    relative impulse error e costs as much as the same weight on an F_y rms error of e.

    Defaults 1/3/3/6, the first fit of every library cycle (docs/MODEL.md §5.3): F_y and M_GRF count
    three times F_x (the fit is judged on them; the model's F_x, a belt-anchored spring and a
    damper, leaves 20-95 % of the data's rms), the impulse six times: at 3 the vertical impulse per
    cycle of single fits fell up to 12-13 % short, at 10 it was within 2 % but e_MGRF exceeded
    8 N·m on three fast walks."""

    force_x: float = 1.0
    force_y: float = 3.0
    moment: float = 3.0
    impulse: float = 6.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
            if not (ok and math.isfinite(value) and 0.0 <= value <= MAX_FIT_WEIGHT):
                raise ValueError(
                    f"contact fit: weight '{f.name}' (--weight-{f.name.replace('_', '-')}) must be a finite number "
                    f"in [0, {MAX_FIT_WEIGHT:g}], got {value!r}"
                )
        if self.force_x == self.force_y == self.moment == 0.0:
            raise ValueError("contact fit: the weights of F_x, F_y and M_GRF are all 0: nothing to fit the model to")


@dataclasses.dataclass(frozen=True)
class FitTargets:
    """Quality the fit aims for (:func:`fit_contact_kinematics`): e_Fy,rms at most ``fy_percent`` %
    of the data's F_y rms (in (0, 100]), e_MGRF,rms at most ``mgrf_nm`` N·m (in (0, 100]) and the
    vertical impulse per cycle within ``impulse_percent`` % of the data's (in (0, 100]). A fit
    that misses one is repeated with that channel's weight raised (:func:`reweighted`)."""

    fy_percent: float = 30.0
    mgrf_nm: float = 8.0
    impulse_percent: float = 5.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
            if not (ok and math.isfinite(value) and 0.0 < value <= 100.0):
                raise ValueError(
                    f"contact fit: target '{f.name}' (--target-{f.name.split('_')[0]}) must be a number in (0, 100], "
                    f"got {value!r}"
                )

    def ratios(self, report: FitReport) -> tuple[float, float, float]:
        """Each channel's error over its target (F_y, M_GRF, impulse): <= 1 where the target is met."""
        return (
            report.fy_error_percent / self.fy_percent,
            report.e_mgrf_rms_nm / self.mgrf_nm,
            abs(report.impulse_error_percent) / self.impulse_percent,
        )

    def met(self, report: FitReport) -> bool:
        return max(self.ratios(report)) <= 1.0


# At most this many fits after the first with raised weights (each takes as long as the first).
MAX_REWEIGHTS = 4
# Least factor by which a missed target's weight is raised: a channel 5 % over its target is
# pulled in by raising its weight by about half (the library's cycles: F_y weight 3 -> 4 moves
# e_Fy by 1.5-2 points of the data's rms), so a smaller step would mostly repeat the fit.
MIN_REWEIGHT_FACTOR = 1.5


# The search's defaults. Differential evolution: 30 generations of 12 members per nonlinear
# constant (scipy's Sobol initialisation rounds the population up to a power of two: 128 for the
# roll-over structure's 6 constants). On the library cycles 30 generations end on the same cost
# as 60 (and on the hardest ones as 150 generations of 25 members per constant), and seeds 0, 1, 2
# within 0.4 %: the search is not what limits the fit, and its time grows with the generations.
DEFAULT_MAXITER = 30
DEFAULT_POPSIZE = 12
# Nelder–Mead iterations of the polish after the differential evolution (0: no polish)
DEFAULT_POLISH_MAXITER = 4000
DEFAULT_SEED = 0
# The structure fitted by default: the heel-to-toe roll-over (docs/MODEL.md §5.1), which fits every
# library cycle better than the thesis's independent thresholds (on the default gait F_y 15 % of the
# data's rms against 34 %; on the overground cycles 30-79 % with the thesis's).
DEFAULT_TOE_CONTACT = "after-heel"


def weights_between(a: FitWeights, b: FitWeights) -> FitWeights:
    """Halfway between two weight sets on a logarithmic scale: each channel's geometric mean (to
    3 significant digits; a channel of weight 0 in either stays 0)."""
    values = {}
    for f in dataclasses.fields(FitWeights):
        wa, wb = getattr(a, f.name), getattr(b, f.name)
        values[f.name] = float(f"{math.sqrt(wa * wb):.3g}") if wa > 0.0 and wb > 0.0 else 0.0
    return FitWeights(**values)


def reweighted(weights: FitWeights, targets: FitTargets, report: FitReport) -> FitWeights:
    """``weights`` with the weight of each channel that misses its target in ``report``
    multiplied by max(:data:`MIN_REWEIGHT_FACTOR`, (error / target)^2) (the factor to 2
    significant digits and the product to 3, so the recorded weights read as they are), at most
    :data:`MAX_FIT_WEIGHT`; a channel of weight 0 stays out of the fit."""
    ratios = dict(zip(("force_y", "moment", "impulse"), targets.ratios(report)))
    changes = {}
    for name, r in ratios.items():
        w = getattr(weights, name)
        if r > 1.0 and w > 0.0:
            factor = float(f"{max(MIN_REWEIGHT_FACTOR, r * r):.2g}")
            changes[name] = min(MAX_FIT_WEIGHT, float(f"{w * factor:.3g}"))
    return dataclasses.replace(weights, **changes)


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
    max_damping_y_ns_m: float = math.inf  # upper bound of c_y,G1 and c_y,G2 in the fit (inf: the field's range)
    data_impulse_ns: float = math.nan  # integral of the data's F_y over the cycle [N·s]
    model_impulse_ns: float = math.nan  # the same of the model's F_y [N·s]
    targets: FitTargets | None = None  # the quality targets the weights were raised for (None: one fit)
    initial_weights: FitWeights | None = None  # the weights of the first fit (``weights``: of this one)
    reweights: int = 0  # refits that led to this fit (0: the first fit, with the initial weights)
    n_fits: int = 1  # fits made in all (the first and its refits for the targets)

    @property
    def fx_error_percent(self) -> float:
        """e_Fx,rms as a percentage of the data's F_x RMS."""
        return 100.0 * self.e_fx_rms_n / self.data_fx_rms_n

    @property
    def fy_error_percent(self) -> float:
        """e_Fy,rms as a percentage of the data's F_y RMS."""
        return 100.0 * self.e_fy_rms_n / self.data_fy_rms_n

    @property
    def impulse_error_percent(self) -> float:
        """Vertical impulse per cycle of the model minus the data's, as a percentage of the data's
        (signed: negative = the model's F_y carries less impulse than the recorded one)."""
        return 100.0 * (self.model_impulse_ns - self.data_impulse_ns) / self.data_impulse_ns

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
            f"  impulse    = {self.model_impulse_ns - self.data_impulse_ns:+.2f} N·s = "
            f"{self.impulse_error_percent:+.1f} % of the data's vertical impulse per cycle "
            f"({self.data_impulse_ns:.2f} N·s)\n"
            f"  structure: {'toe contact after heel (roll-over)' if self.toe_after_heel else 'thesis (free toe)'}\n"
            f"  {'clearance' if self.toe_after_heel else 'swing clearance'} above the thresholds: toe "
            f"{1e3 * self.toe_swing_clearance_m:.1f} mm{' (at heel strike)' if self.toe_after_heel else ''}, "
            f"ankle {1e3 * self.ankle_swing_clearance_m:.1f} mm (required: toe {1e3 * toe_req:.1f} mm, "
            f"ankle {1e3 * ankle_req:.1f} mm)\n"
            f"  weights F_x/F_y/M/impulse = {_weights_text(self.weights)}, "
            f"warm-up cycles {self.warmup_cycles}, {self.n_evaluations} outer evaluations"
            + (f"\n  {self.targets_text()}" if self.targets is not None else "")
            + (
                f"\n  vertical stiffnesses bounded by {self.max_stiffness_y_n_m:.4g} N/m"
                if math.isfinite(self.max_stiffness_y_n_m)
                else ""
            )
            + (
                f"\n  vertical dampings bounded by {self.max_damping_y_ns_m:.4g} N·s/m"
                if math.isfinite(self.max_damping_y_ns_m)
                else ""
            )
        )

    def targets_text(self) -> str:
        """The quality targets, whether they are met, and the weights raised for them."""
        t = self.targets
        if t is None:
            return "no quality targets (one fit with the given weights)"
        missed = [name for name, r in zip(("F_y", "e_MGRF", "impulse"), t.ratios(self)) if r > 1.0]
        text = (
            f"targets F_y <= {t.fy_percent:g} %, e_MGRF <= {t.mgrf_nm:g} N·m, |impulse| <= {t.impulse_percent:g} %: "
            + ("met" if not missed else f"missed ({', '.join(missed)})")
        )
        if self.reweights and self.initial_weights is not None:
            text += f"; weights raised from {_weights_text(self.initial_weights)} in {self.reweights} refit(s)"
        if self.n_fits > 1:
            text += f"; the closest of {self.n_fits} fits"
        return text


def _weights_text(w: FitWeights) -> str:
    return f"{w.force_x:g}/{w.force_y:g}/{w.moment:g}/{w.impulse:g}"


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(a))))


# The tall (3n + 1) x 8 products of the linear solve are compiled loops, not BLAS calls: a
# multithreaded BLAS spreads these small products over every core and, on a machine whose cores
# are busy, then waits for them (a 50-fold slower fit was measured on two shared cores).
@numba.njit(cache=True)
def _householder_reduce(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """QR of the tall ``a`` (m, p) by Householder reflections: (R (p, p), Q^T b (p,)), so that
    ``|a x - b|^2 = |R x - Q^T b|^2 + const`` for every x."""
    m, p = a.shape
    w = a.copy()
    v = b.copy()
    for j in range(p):
        norm = 0.0
        for i in range(j, m):
            norm += w[i, j] * w[i, j]
        norm = math.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if w[j, j] >= 0.0 else norm
        # reflector u = x - alpha e_j, stored in place of column j below the diagonal
        w[j, j] -= alpha
        unorm2 = 0.0
        for i in range(j, m):
            unorm2 += w[i, j] * w[i, j]
        for c in range(j + 1, p):
            dot = 0.0
            for i in range(j, m):
                dot += w[i, j] * w[i, c]
            f = 2.0 * dot / unorm2
            for i in range(j, m):
                w[i, c] -= f * w[i, j]
        dot = 0.0
        for i in range(j, m):
            dot += w[i, j] * v[i]
        f = 2.0 * dot / unorm2
        for i in range(j, m):
            v[i] -= f * w[i, j]
        w[j, j] = alpha
    r = np.zeros((p, p))
    for i in range(p):
        for c in range(i, p):
            r[i, c] = w[i, c]
    return r, v[:p].copy()


@numba.njit(cache=True)
def _residual_sq(a: np.ndarray, x: np.ndarray, b: np.ndarray) -> float:
    """``|a x - b|^2``."""
    total = 0.0
    for i in range(a.shape[0]):
        s = -b[i]
        for j in range(a.shape[1]):
            s += a[i, j] * x[j]
        total += s * s
    return total


@numba.njit(cache=True, error_model="numpy")
def _unit_channels(t, toe, toe_v, ankle, ankle_v, hip_x, knee, belt_speed, units, skip, out):
    """F_x, F_y and M_GRF of the model itself (:func:`~exo_env.plant.contact.contact_force`) with
    each row of ``units`` as its constants (one linear constant 1, the others 0), along the motion:
    ``out[k - skip, j]`` = (F_x, F_y, M) of row j at sample k >= skip. Every row runs its own
    contact memory; the contact history depends on the nonlinear constants only, so the rows'
    histories are the same and the columns are those of the model with the fitted constants."""
    n_units = units.shape[0]
    memory = np.full((n_units, MEMORY_SIZE), np.nan)
    for k in range(t.shape[0]):
        for j in range(n_units):
            fx, fy, xc, yc = contact_force_along(
                k, t, toe, toe_v, ankle, ankle_v, hip_x, belt_speed, memory[j], units[j]
            )
            if k >= skip:
                out[k - skip, j, 0] = fx
                out[k - skip, j, 1] = fy
                out[k - skip, j, 2] = knee_moment(fx, fy, xc, yc, knee[k, 0], knee[k, 1])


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
        if not np.sum(grf[:, 1]) > 0.0:
            raise ValueError("contact fit: the measured vertical GRF has no positive impulse over the cycle")
        self.w = np.array([weights.force_x, weights.force_y, weights.moment]) / self.scale
        # vertical impulse per cycle [N·s]: the periodic trapezoidal rule (sample n is sample 0)
        self.dt = kin.period / self.n
        self.data_impulse = self.dt * float(np.sum(grf[:, 1]))
        # one row for the impulse, worth n sample rows (sqrt(n)), relative to the data's impulse
        self.w_impulse = weights.impulse * math.sqrt(self.n) / self.data_impulse
        self.target = np.concatenate(
            [
                self.w[0] * grf[:, 0],
                self.w[1] * grf[:, 1],
                self.w[2] * self.data_moment,
                [self.w_impulse * self.data_impulse],
            ]
        )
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
        C = self.constants(outer, np.zeros(len(LINEAR_FIELDS)))
        units = np.repeat(C[None, :], len(LINEAR_FIELDS), axis=0)
        units[np.arange(len(LINEAR_FIELDS)), _LINEAR_INDEX] = 1.0
        cols = np.empty((self.n, len(LINEAR_FIELDS), 3))
        r = self.run
        _unit_channels(
            r.t, r.toe, r.toe_v, r.ankle, r.ankle_v, r.hip_x, r.knee, r.belt_speed, units, self.warmup * self.n, cols
        )
        impulse = self.w_impulse * self.dt * np.sum(cols[:, :, 1], axis=0)
        return np.concatenate(
            [self.w[0] * cols[:, :, 0], self.w[1] * cols[:, :, 1], self.w[2] * cols[:, :, 2], impulse[None, :]]
        )

    def solve_linear(self, outer: np.ndarray) -> tuple[np.ndarray, float]:
        """Best non-negative stiffnesses/dampings for the given nonlinear constants, and the cost."""
        from scipy import optimize  # here, not at import: the exo command line builds its parser from this module

        self.n_evaluations += 1
        A = self.regressor(outer)
        norms = np.sqrt(np.sum(A * A, axis=0))
        active = norms > 1e-12 * max(norms.max(), 1e-300)
        linear = np.zeros(A.shape[1])
        if np.any(active):
            As = np.ascontiguousarray(A[:, active] / norms[active])
            # the same least-squares problem on the triangle of As = Q R: |As x - b|^2 =
            # |R x - Q^T b|^2 + |b|^2 - |Q^T b|^2, so the bounded solver iterates on 8 rows, not 3n
            r, z = _householder_reduce(As, self.target)
            upper = self.upper[active] * norms[active]
            res = optimize.lsq_linear(r, z, bounds=(0.0, upper), method="bvls")
            # bvls may return a bound's value off by a rounding (-1e-13): the constants' ranges are closed
            linear[active] = np.clip(res.x, 0.0, upper) / norms[active]
        return linear, _residual_sq(A, linear, self.target)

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


def _cap(upper: np.ndarray, names: Sequence[str], bound: float | None, option: str, what: str) -> float:
    """Lower the upper bounds of the linear constants ``names`` to ``bound``; returns the bound
    (inf for None: no bound)."""
    if bound is None:
        return math.inf
    value = float(bound)
    if not (value > 0.0):  # also refuses NaN; inf = no bound
        raise ValueError(f"contact fit: {option} must be {what} (inf: no bound), got {bound!r}")
    for name in names:
        i = LINEAR_FIELDS.index(name)
        upper[i] = min(upper[i], value)
    return value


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
    seed: int = DEFAULT_SEED,
    maxiter: int = DEFAULT_MAXITER,
    popsize: int = DEFAULT_POPSIZE,
    polish_maxiter: int = DEFAULT_POLISH_MAXITER,
    toe_after_heel: bool = True,
    max_stiffness_y_n_m: float | None = ROLL_OVER_MAX_STIFFNESS_Y_N_M,
    max_damping_y_ns_m: float | None = MAX_DAMPING_Y_NS_M,
    targets: FitTargets | None = FitTargets(),
) -> tuple[ContactParams, FitReport]:
    """Fit the contact model to measured ``grf`` (n, 2) [N] and ``cop`` (n, 2) [m] along ``kin``.

    ``weights``: of the residual channels (:class:`FitWeights`; default the library's).
    ``targets``: the fit's quality targets (:class:`FitTargets`); a fit that misses one is
    repeated with that channel's weight raised, at most :data:`MAX_REWEIGHTS` times, and the fit
    closest to the targets is kept (:func:`reweighted`); None: one fit with ``weights``.
    ``swing_clearance_m``: each threshold stays at least this far below its point's lowest
    mid-swing height (:func:`swing_heights`), so a simulated leg that deviates a little from the
    reference does not touch the ground in swing; default (None) from the data, per point
    (:func:`data_swing_clearance`).
    ``bounds``: search box for (toe threshold, ankle threshold, a1, a2); default: each threshold
    between its point's lowest height and the swing limit above (at most 0.15 m higher), a1 in
    [1, 200] 1/m, a2 in [-0.4, 0.4] m.
    ``ground_y``: default the median centre-of-pressure height in stance.
    ``maxiter``, ``popsize``: the differential evolution's generations and population per
    constant; ``polish_maxiter``: the Nelder–Mead polish's iterations after it (0: none; the
    polish takes most of a fit's evaluations and the last digits of the constants).
    ``toe_after_heel``: fit the heel-to-toe roll-over structure (default; docs/MODEL.md §5.1; the
    key ``toe_contact_after_heel``): the toe may touch down only while the ankle point is in
    contact, so the toe threshold is bounded by the toe's height at the recorded heel strike
    (minus the toe clearance: no toe impact at touch-down) instead of by its mid-swing dip.
    False: the thesis's independent thresholds.
    ``max_stiffness_y_n_m``: upper bound [N/m] of the two vertical stiffnesses k_y,G1, k_y,G2 in
    the linear solve (default :data:`ROLL_OVER_MAX_STIFFNESS_Y_N_M`, the heel pad's stiffness;
    None or inf: the field's range).
    ``max_damping_y_ns_m``: the same for the two vertical dampings c_y,G1, c_y,G2 [N·s/m] (default
    :data:`MAX_DAMPING_Y_NS_M`).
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
    if not isinstance(weights, FitWeights):
        raise ValueError(f"contact fit: 'weights' must be a FitWeights, got {weights!r}")
    if targets is not None and not isinstance(targets, FitTargets):
        raise ValueError(f"contact fit: 'targets' must be a FitTargets or None, got {targets!r}")
    for name, value, least in (("maxiter", maxiter, 1), ("popsize", popsize, 1), ("polish_maxiter", polish_maxiter, 0)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least:
            raise ValueError(f"contact fit: '{name}' must be an integer >= {least}, got {value!r}")
    # the data moment needs the COP only where there is a force
    cop = np.where(np.isfinite(cop), cop, 0.0)
    if ground_y is None:
        ground_y = float(np.median(cop[stance, 1]))
    fields = {f.name: f for f in dataclasses.fields(ContactParams)}
    upper = np.array([fields[name].metadata["high"] for name in LINEAR_FIELDS], dtype=float)
    k_y_max = _cap(
        upper,
        ("toe_stiffness_y_n_m", "ankle_stiffness_y_n_m"),
        max_stiffness_y_n_m,
        "max_stiffness_y_n_m (--max-stiffness-y)",
        "a stiffness > 0 N/m",
    )
    c_y_max = _cap(
        upper,
        ("toe_damping_y_ns_m", "ankle_damping_y_ns_m"),
        max_damping_y_ns_m,
        "max_damping_y_ns_m (--max-damping-y)",
        "a damping > 0 N·s/m",
    )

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

    def fit_once(w: FitWeights, start: np.ndarray) -> tuple[ContactParams, FitReport, np.ndarray]:
        problem = _Problem(kin, grf, cop, float(ground_y), w, warmup_cycles, upper, toe_after_heel)
        outer = _search(
            problem, bounds, start, seed=seed, maxiter=maxiter, popsize=popsize, polish_maxiter=polish_maxiter
        )
        # the thresholds off the sample heights: the same contact history, robust to any rounding
        outer[0] = threshold_off_samples(outer[0], kin.toe[:, 1])
        outer[1] = threshold_off_samples(outer[1], kin.ankle[:, 1])
        linear, cost = problem.solve_linear(outer)
        values = dict(zip(CONTACT_ARRAY_FIELDS, map(float, problem.constants(outer, linear))))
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
            weights=w,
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
            max_damping_y_ns_m=c_y_max,
            data_impulse_ns=problem.data_impulse,
            model_impulse_ns=problem.dt * float(np.sum(force[:, 1])),
        )
        return params, report, outer

    params, report, outer = fit_once(weights, x0)
    if targets is None:
        return params, report
    tried = [(params, report)]
    for _ in range(MAX_REWEIGHTS):
        if targets.met(report):
            break
        w = reweighted(report.weights, targets, report)
        if len(tried) >= 2:
            before, now = targets.ratios(tried[-2][1]), targets.ratios(report)
            if any(r_now > 1.0 >= r_before for r_now, r_before in zip(now, before)):
                # the last step overshot (a target the fit before it met is missed now): try halfway
                w = weights_between(tried[-2][1].weights, report.weights)
        if w == report.weights:  # every missed channel is already at the largest weight
            break
        params, report, outer = fit_once(w, outer)  # the last optimum is a member of the new search
        tried.append((params, report))
    # the fit closest to the targets (the first of equals: the fewest reweights)
    k = min(range(len(tried)), key=lambda i: max(targets.ratios(tried[i][1])))
    params, report = tried[k]
    return params, dataclasses.replace(
        report,
        targets=targets,
        initial_weights=weights,
        reweights=k,
        n_fits=len(tried),
        n_evaluations=sum(r.n_evaluations for _, r in tried),
    )


def _search(
    problem: _Problem,
    bounds: list[tuple[float, float]],
    x0: np.ndarray,
    *,
    seed: int,
    maxiter: int,
    popsize: int,
    polish_maxiter: int,
) -> np.ndarray:
    """The nonlinear constants minimising ``problem.cost`` in the box ``bounds``: differential
    evolution (``x0`` one of its members) then a Nelder–Mead polish of at most ``polish_maxiter``
    iterations; the better of the two."""
    from scipy import optimize

    lo, hi = np.array(bounds).T
    x0 = lo + (hi - lo) * np.clip((np.asarray(x0, dtype=float) - lo) / (hi - lo), 1e-6, 1 - 1e-6)  # strictly inside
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
    if polish_maxiter == 0:
        return np.array(de.x, dtype=float)
    nm = optimize.minimize(
        problem.cost,
        de.x,
        method="Nelder-Mead",
        bounds=bounds,
        options=dict(xatol=1e-7, fatol=1e-12 * max(de.fun, 1e-12), maxiter=polish_maxiter, adaptive=True),
    )
    return np.array(nm.x if nm.fun <= de.fun else de.x, dtype=float)


def compile_kernels() -> None:
    """Compile the fit's kernels into numba's cache (``exo compile``): the cost of the default
    gait's fit problem at its initial guess, and the model's channels there; no search."""
    from exo_env.gait import DEFAULT_GAIT, load_gait

    gait = load_gait(DEFAULT_GAIT)
    kin = chain_kinematics(gait, LegParams())
    grf, cop = np.asarray(gait.grf, dtype=float), np.asarray(gait.cop, dtype=float)
    cop = np.where(np.isfinite(cop), cop, 0.0)
    upper = np.full(len(LINEAR_FIELDS), np.inf)
    problem = _Problem(kin, grf, cop, 0.0, FitWeights(), 1, upper, toe_after_heel=True)
    x0 = np.concatenate([initial_guess(kin, grf), np.zeros(2)])  # with the roll-over's two offsets
    linear, _ = problem.solve_linear(x0)
    problem.channels(problem.constants(x0, linear))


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
    """RMS errors (N·m, N) of given constants on a gait cycle, measured like the fit's report, and
    the vertical impulse per cycle [N·s] of the model and the data (``model_impulse_ns``,
    ``data_impulse_ns``: the periodic trapezoidal integral of F_y over the cycle)."""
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
        "model_impulse_ns": kin.period / kin.t.size * float(np.sum(ev.force[last, 1])),
        "data_impulse_ns": kin.period / kin.t.size * float(np.sum(grf[:, 1])),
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
        f"# objective: F_x, F_y, M_GRF residuals / data RMS, vertical impulse / data impulse, weights "
        f"{w.force_x:g}/{w.force_y:g}/{w.moment:g}/{w.impulse:g}; {report.warmup_cycles} warm-up cycle(s)",
        f"# e_MGRF,rms = {report.e_mgrf_rms_nm:.3f} N·m (data M_GRF rms {report.data_mgrf_rms_nm:.2f} N·m); "
        f"e_Fx,rms = {report.e_fx_rms_n:.2f} N ({report.fx_error_percent:.1f} % of the data's rms); "
        f"e_Fy,rms = {report.e_fy_rms_n:.2f} N ({report.fy_error_percent:.1f} % of the data's rms); "
        f"impulse {report.impulse_error_percent:+.1f} % of the data's ({report.data_impulse_ns:.1f} N·s per cycle)",
        (
            f"# swing clearance above the thresholds: toe {1e3 * report.toe_swing_clearance_m:.1f} mm, "
            if not report.toe_after_heel
            else f"# structure: toe contact after heel (roll-over); toe {1e3 * report.toe_swing_clearance_m:.1f} mm "
            "below its height at heel strike, swing clearance "
        )
        + f"ankle {1e3 * report.ankle_swing_clearance_m:.1f} mm",
    ]
    if report.targets is not None:
        header.append(f"# {report.targets_text()}")
    if math.isfinite(report.max_stiffness_y_n_m):
        header.append(f"# vertical stiffnesses bounded by {report.max_stiffness_y_n_m:.4g} N/m (heel pad)")
    if math.isfinite(report.max_damping_y_ns_m):
        header.append(f"# vertical dampings bounded by {report.max_damping_y_ns_m:.4g} N·s/m")
    # the shortest decimal that reads back as the same float64, so a model loaded from the file is
    # the fitted one, bit for bit, and gives the errors recorded above and in the sidecar
    body = [f"{name}: {yaml_float(value)}" for name, value in params.to_dict().items() if not isinstance(value, bool)]
    if params.toe_contact_after_heel:  # the thesis structure is written as before: without the key
        body.append("toe_contact_after_heel: true")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(header + body) + "\n")
    return path


def fit_options(
    *,
    toe_after_heel: bool = True,
    weights: FitWeights = FitWeights(),
    max_stiffness_y_n_m: float | None = ROLL_OVER_MAX_STIFFNESS_Y_N_M,
    max_damping_y_ns_m: float | None = MAX_DAMPING_Y_NS_M,
    maxiter: int = DEFAULT_MAXITER,
    polish_maxiter: int = DEFAULT_POLISH_MAXITER,
    seed: int = DEFAULT_SEED,
    targets: FitTargets | None = FitTargets(),
) -> list[str]:
    """The ``exo fit-grf`` options that give a fit with these settings: only those that differ
    from the defaults (an empty list for the default fit)."""
    out: list[str] = []
    if not toe_after_heel:
        out += ["--toe-contact", "free"]
    default = FitWeights()
    for f in dataclasses.fields(FitWeights):
        if getattr(weights, f.name) != getattr(default, f.name):
            out += [f"--weight-{f.name.replace('_', '-')}", f"{getattr(weights, f.name):g}"]
    k = math.inf if max_stiffness_y_n_m is None else float(max_stiffness_y_n_m)
    if k != ROLL_OVER_MAX_STIFFNESS_Y_N_M:
        out += ["--max-stiffness-y", f"{k:g}"]
    c = math.inf if max_damping_y_ns_m is None else float(max_damping_y_ns_m)
    if c != MAX_DAMPING_Y_NS_M:
        out += ["--max-damping-y", f"{c:g}"]
    if maxiter != DEFAULT_MAXITER:
        out += ["--maxiter", str(maxiter)]
    if polish_maxiter != DEFAULT_POLISH_MAXITER:
        out += ["--polish-maxiter", str(polish_maxiter)]
    if seed != DEFAULT_SEED:
        out += ["--seed", str(seed)]
    if targets is None:
        out += ["--no-targets"]
    elif targets != FitTargets():
        out += ["--targets", f"{targets.fy_percent:g}", f"{targets.mgrf_nm:g}", f"{targets.impulse_percent:g}"]
    return out


def fit_record(report: FitReport, command: str) -> dict[str, Any]:
    """The fit's errors as recorded in a gait sidecar's ``contact_fit`` (``exo gait import``;
    ``exo gait list`` prints them): e_MGRF,rms [N·m, 3 decimals], the F_y and F_x rms errors [% of
    the data's rms] and the vertical impulse error [% of the data's, signed] to 0.1, the data's
    M_GRF rms and impulse per cycle [N·s], and ``command``, the ``exo fit-grf`` command of the fit."""
    return {
        "e_mgrf_rms_nm": round(report.e_mgrf_rms_nm, 3),
        "data_mgrf_rms_nm": round(report.data_mgrf_rms_nm, 3),
        "e_fy_percent": round(report.fy_error_percent, 1),
        "e_fx_percent": round(report.fx_error_percent, 1),
        "e_impulse_percent": round(report.impulse_error_percent, 1),
        "data_impulse_ns": round(report.data_impulse_ns, 2),
        "command": command,
    }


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
        "--weight-impulse",
        type=float,
        default=FitWeights.impulse,
        help="weight of the vertical impulse per cycle (its error relative to the data's impulse, counted on every "
        "sample: weight w on an impulse error e costs as much as w on an F_y rms error e)",
    )
    parser.add_argument(
        "--targets",
        type=float,
        nargs=3,
        default=None,
        metavar=("FY_PERCENT", "MGRF_NM", "IMPULSE_PERCENT"),
        help="quality targets: a fit that misses one is repeated (up to "
        f"{MAX_REWEIGHTS} times) with the missed channels' weights raised, keeping the fit closest to them (default "
        f"{FitTargets.fy_percent:g} %% of the data's F_y rms, {FitTargets.mgrf_nm:g} N·m, "
        f"{FitTargets.impulse_percent:g} %% of the data's vertical impulse)",
    )
    parser.add_argument(
        "--no-targets", action="store_true", help="one fit with the given weights (no refits for the targets)"
    )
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
        default=ROLL_OVER_MAX_STIFFNESS_Y_N_M,
        metavar="N_PER_M",
        help="upper bound [N/m] of the fitted vertical stiffnesses k_y of toe and ankle (default "
        f"{ROLL_OVER_MAX_STIFFNESS_Y_N_M:g}, the heel pad's, docs/MODEL.md §5.2; inf: no bound)",
    )
    parser.add_argument(
        "--max-damping-y",
        type=float,
        default=MAX_DAMPING_Y_NS_M,
        metavar="NS_PER_M",
        help="upper bound [N·s/m] of the fitted vertical dampings c_y of toe and ankle (default "
        f"{MAX_DAMPING_Y_NS_M:g}, docs/MODEL.md §5.3; inf: no bound)",
    )
    parser.add_argument("--maxiter", type=int, default=DEFAULT_MAXITER, help="differential-evolution generations")
    parser.add_argument(
        "--popsize", type=int, default=DEFAULT_POPSIZE, help="differential-evolution population per constant"
    )
    parser.add_argument(
        "--polish-maxiter",
        type=int,
        default=DEFAULT_POLISH_MAXITER,
        help=f"Nelder-Mead iterations polishing the evolution's best (0: none; default {DEFAULT_POLISH_MAXITER})",
    )
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED, help="seed of the differential evolution")
    add_toe_contact_argument(parser, default=DEFAULT_TOE_CONTACT)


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
        for name, least in (("warmup_cycles", 0), ("maxiter", 1), ("popsize", 1), ("polish_maxiter", 0)):
            if getattr(args, name) < least:
                raise ValueError(f"--{name.replace('_', '-')} must be >= {least}")
        gait = load_gait(args.gait)
        if args.leg:
            leg, leg_name = LegParams.load(args.leg), Path(str(args.leg)).stem
            leg_note = f"leg '{args.leg}' (--leg)"
        else:
            leg, leg_note = resolve_gait_leg(gait)
            leg_name = Path(str(gait.meta.get("leg_params", "thesis_humod"))).stem
        print(f"gait '{gait.name}', {leg_note}", flush=True)
        weights = FitWeights(args.weight_force_x, args.weight_force_y, args.weight_moment, args.weight_impulse)
        if getattr(args, "no_targets", False):
            targets = None
        else:
            targets = FitTargets() if getattr(args, "targets", None) is None else FitTargets(*args.targets)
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
            polish_maxiter=args.polish_maxiter,
            toe_after_heel=getattr(args, "toe_contact", DEFAULT_TOE_CONTACT) == "after-heel",
            max_stiffness_y_n_m=getattr(args, "max_stiffness_y", ROLL_OVER_MAX_STIFFNESS_Y_N_M),
            max_damping_y_ns_m=getattr(args, "max_damping_y", MAX_DAMPING_Y_NS_M),
            targets=targets,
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
