"""Loader for HuMoD Database trials (.mat files) -> one right-leg :class:`GaitCycle`.

HuMoD (Wojtusch & von Stryk, TU Darmstadt) stores each trial as MATLAB structs; the fields used
here follow the database's processing scripts:

- ``motion.frameRate`` (Hz, 500 in the database), ``motion.jointX.<set>``,
  ``motion.jointY.<set>`` (joints x frames, mm) with ``motion.jointLabels.<set>`` (names such
  as ``HJ_R``, ``KJ_R``, ``AJ_R``, ``TJ_R``), ``<set>`` = ``estimated`` (or ``smoothed``);
  plain arrays ``motion.jointX`` with a cell ``motion.jointLabels`` are accepted too;
- ``force.frameRate`` (Hz, 1000 in the database), ``force.grfX_R``, ``force.grfY_R`` (N, force
  on the right foot; vertical >= 0, zero in swing), ``force.copX_R``, ``force.copY_R`` (mm,
  NaN while the foot is off the ground), optionally ``force.treadmillVelocity`` (m/s);
- optionally ``meta.subject``, ``meta.experiment``, ``meta.license``.

HuMoD's x axis points against the walking direction; by default x is mirrored (x -> -x for
positions, centre of pressure and the horizontal force) into the project frame, and the result
is checked: the stance foot must move backward (with the belt). The subject's body mass is not
part of a trial file; pass ``subject_mass_kg`` (or store ``parameters.bodyMass`` in the file).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import scipy.io

from exo_env.gait import processing as proc
from exo_env.gait.cycle import GaitCycle, GaitDataError

JOINTS = {"hip": "HJ_R", "knee": "KJ_R", "ankle": "AJ_R", "toe": "TJ_R"}
HUMOD_LICENSE = "HuMoD Database: Open Database License (ODbL v1.0); contents: Database Contents License (DbCL v1.0)"
MM = 1e-3


def _field(path: Path, struct: Any, name: str, where: str) -> Any:
    if not isinstance(struct, dict) or name not in struct:
        available = ", ".join(sorted(struct)) if isinstance(struct, dict) else "none"
        raise GaitDataError(f"{path}: missing field '{where}.{name}' (available in {where}: {available})")
    return struct[name]


def _array(path: Path, value: Any, where: str, ndim: int) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise GaitDataError(f"{path}: field '{where}' is not numeric") from None
    if a.ndim != ndim:
        raise GaitDataError(f"{path}: field '{where}' must be {ndim}-D, got shape {a.shape}")
    return a


def _scalar(path: Path, value: Any, where: str) -> float:
    a = np.asarray(value, dtype=float).ravel()
    if a.size != 1 or not np.isfinite(a[0]) or a[0] <= 0:
        raise GaitDataError(f"{path}: field '{where}' must be one positive number, got {value!r}")
    return float(a[0])


def _joint_table(path: Path, motion: dict, joint_set: str) -> tuple[np.ndarray, np.ndarray, list]:
    x, y = _field(path, motion, "jointX", "motion"), _field(path, motion, "jointY", "motion")
    labels = _field(path, motion, "jointLabels", "motion")
    if isinstance(x, dict):
        x = _field(path, x, joint_set, "motion.jointX")
        y = _field(path, y, joint_set, "motion.jointY")
        labels = _field(path, labels, joint_set, "motion.jointLabels")
        where = f".{joint_set}"
    else:
        where = ""
    labels = [str(v) for v in np.atleast_1d(np.asarray(labels, dtype=object)).ravel()]
    x = _array(path, x, f"motion.jointX{where}", 2)
    y = _array(path, y, f"motion.jointY{where}", 2)
    if x.shape != y.shape or x.shape[0] != len(labels):
        raise GaitDataError(
            f"{path}: motion.jointX/jointY{where} ({x.shape}, {y.shape}) do not match {len(labels)} joint labels"
        )
    return x, y, labels


def load_humod(
    path: str | Path,
    subject_mass_kg: float | None = None,
    cycle: int = 0,
    joint_set: str = "estimated",
    mirror_x: bool = True,
    rate_hz: float = proc.DEFAULT_RATE_HZ,
    lowpass_hz: float | None = proc.KINEMATICS_LOWPASS_HZ,
    grf_lowpass_hz: float | None = proc.GRF_LOWPASS_HZ,
    name: str | None = None,
) -> GaitCycle:
    """One periodic right-leg cycle from a HuMoD trial file.

    ``cycle`` counts the complete right strides (heel strike to heel strike) that have enough
    data before them for the periodic blend (see :mod:`exo_env.gait.processing`). Joint
    positions are low-passed at ``lowpass_hz`` and the GRF/COP at ``grf_lowpass_hz`` (None: no
    filtering), then resampled to ``rate_hz``. Raises :class:`GaitDataError` naming the file and
    the field on malformed input.
    """
    path = Path(path)
    if not path.is_file():
        raise GaitDataError(f"{path}: HuMoD file not found")
    try:
        content = scipy.io.loadmat(path, simplify_cells=True)
    except Exception as exc:  # scipy raises several types for corrupt files
        raise GaitDataError(f"{path}: not a readable MATLAB .mat file ({exc})") from None
    motion = _field(path, content, "motion", "file")
    force = _field(path, content, "force", "file")
    meta = content.get("meta", {}) if isinstance(content.get("meta"), dict) else {}
    mass = subject_mass_kg
    if mass is None:
        parameters = content.get("parameters")
        if isinstance(parameters, dict) and "bodyMass" in parameters:
            mass = _scalar(path, parameters["bodyMass"], "parameters.bodyMass")
        else:
            raise GaitDataError(f"{path}: no subject mass in the file (parameters.bodyMass); pass subject_mass_kg")
    sign = -1.0 if mirror_x else 1.0

    # joint centres (mm -> m), mirrored into the project frame
    rate_m = _scalar(path, _field(path, motion, "frameRate", "motion"), "motion.frameRate")
    jx, jy, labels = _joint_table(path, motion, joint_set)
    t_m = np.arange(jx.shape[1]) / rate_m
    points = {}
    for key, label in JOINTS.items():
        if label not in labels:
            raise GaitDataError(f"{path}: joint '{label}' not in motion.jointLabels (has {', '.join(labels)})")
        k = labels.index(label)
        xy = np.column_stack([sign * jx[k] * MM, jy[k] * MM])
        if not np.all(np.isfinite(xy)):
            raise GaitDataError(f"{path}: joint '{label}' has NaN/inf coordinates (gaps)")
        points[key] = xy
    stacked = np.column_stack([points[k] for k in JOINTS])
    if lowpass_hz:
        stacked = proc.lowpass(stacked, rate_m, lowpass_hz)

    # right-foot GRF (N) and COP (mm -> m; NaN in swing)
    rate_f = _scalar(path, _field(path, force, "frameRate", "force"), "force.frameRate")
    channels = {}
    for key in ("grfX_R", "grfY_R", "copX_R", "copY_R"):
        channels[key] = _array(path, _field(path, force, key, "force"), f"force.{key}", 1)
    sizes = {a.size for a in channels.values()}
    if len(sizes) != 1:
        raise GaitDataError(f"{path}: force.grf*_R / cop*_R have different lengths {sizes}")
    t_f = np.arange(sizes.pop()) / rate_f
    fy_raw = channels["grfY_R"]
    if not np.all(np.isfinite(fy_raw)) or not np.all(np.isfinite(channels["grfX_R"])):
        raise GaitDataError(f"{path}: force.grfX_R/grfY_R contain NaN/inf")
    contact = fy_raw > proc.CONTACT_THRESHOLD_N
    cop = []
    for key in ("copX_R", "copY_R"):
        c = channels[key] * MM
        valid = np.isfinite(c)
        if np.any(~valid & (fy_raw > proc.HEEL_STRIKE_THRESHOLD_N)):
            raise GaitDataError(f"{path}: force.{key} is NaN while the right foot is loaded")
        if valid.sum() < 2:
            raise GaitDataError(f"{path}: force.{key} has no valid samples")
        # the COP is undefined in swing (force zero): interpolate across the gaps
        cop.append(np.interp(t_f, t_f[valid], c[valid]))
    forces = np.column_stack([sign * channels["grfX_R"], fy_raw, sign * cop[0], cop[1]])
    if grf_lowpass_hz:
        forces = proc.lowpass(forces, rate_f, grf_lowpass_hz)

    # the cycle
    strikes = proc.heel_strikes(t_f, fy_raw)
    usable = [
        i
        for i in range(len(strikes) - 1)
        if strikes[i] - proc.BLEND_FRACTION * (strikes[i + 1] - strikes[i]) - 0.01 >= t_m[0]
        and strikes[i + 1] + 0.01 <= min(t_m[-1], t_f[-1])
    ]
    if cycle < 0 or cycle >= len(usable):
        raise GaitDataError(
            f"{path}: right cycle {cycle} not available: {len(usable)} complete right "
            f"stride(s) with data before them ({len(strikes)} heel strikes in force.grfY_R)"
        )
    window = proc.cycle_window(strikes, usable[cycle], rate_hz)

    # treadmill frame: no mean progression of the hip
    hip_column = 0
    x_columns = {f"p{j}": stacked[:, 2 * j] for j in range(len(JOINTS))}
    shifted, drift = proc.overground_to_treadmill(
        t_m, x_columns, stacked[:, hip_column], window.start_s, window.period_s
    )
    for j in range(len(JOINTS)):
        stacked[:, 2 * j] = shifted[f"p{j}"]
    forces[:, 2] -= drift * (t_f - window.start_s)

    pc = proc.periodic_blend(t_m, stacked, window)
    fc = proc.periodic_blend(t_f, forces, window)
    in_contact = proc.periodic_blend(t_f, contact.astype(float), window, kind="linear") > 0.5
    grf = proc.zero_swing(fc[:, :2], in_contact)
    toe_x = pc[:, 2 * list(JOINTS).index("toe")]
    foot_speed = proc.belt_speed_from_foot(window.t, toe_x, grf[:, 1])
    if foot_speed < 0.05:
        raise GaitDataError(
            f"{path}: the stance foot moves forward ({-foot_speed:.2f} m/s) in the treadmill "
            f"frame: the x axis does not point {'against' if mirror_x else 'along'} the walking "
            f"direction; try mirror_x={not mirror_x}"
        )
    if "treadmillVelocity" in force:
        belt_raw = _array(path, force["treadmillVelocity"], "force.treadmillVelocity", 1)
        t_belt = np.arange(belt_raw.size) / rate_f
        belt = float(np.mean(np.abs(np.interp(window.trial_times, t_belt, belt_raw)))) + drift
        method = "force.treadmillVelocity (mean over the cycle) plus the removed hip drift"
    else:
        belt = foot_speed
        method = "mean backward velocity of the toe joint over 25-75 % of stance"

    experiment = str(meta.get("experiment", path.stem))
    subject = str(meta.get("subject", "?"))
    result = GaitCycle(
        name=name or path.stem,
        t=window.t,
        **{key: pc[:, 2 * j : 2 * j + 2] for j, key in enumerate(JOINTS)},
        grf=grf,
        cop=fc[:, 2:],
        belt_speed_m_s=max(belt, 0.0),
        subject_mass_kg=float(mass),
        source=f"HuMoD Database, subject {subject}, experiment {experiment} ({path.name})",
        license=str(meta.get("license", HUMOD_LICENSE)),
        meta={
            "lowpass_hz": lowpass_hz,
            "grf_lowpass_hz": grf_lowpass_hz,
            "sampling_hz": rate_hz,
            "trial_window_s": [window.start_s, window.start_s + window.period_s],
            "trial_stride_s": window.stride_s,
            "joint_set": joint_set,
            "mirrored_x": mirror_x,
            "belt_speed_method": method,
            "belt_speed_foot_estimate_m_s": foot_speed,
            "hip_drift_removed_m_s": drift,
        },
    )
    result.validate(where=str(path))
    return result
