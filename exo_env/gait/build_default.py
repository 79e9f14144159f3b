"""Build the embedded default gait cycle and leg parameters from the shipped OpenSim trial.

Run ``python -m exo_env.gait.build_default``. Inputs: ``data/opensim-gait10dof18musc/``
(subject01.osim, subject01_walk_IK.mot, subject01_walk_grf.mot, subject01_walk.trc). Outputs:

- ``data/gait/opensim_subject01.csv`` + ``.json``: one right-leg cycle in the interchange
  format (see :mod:`exo_env.gait.cycle`);
- ``configs/leg/opensim_subject01.yaml``: the subject's foot and shank parameters.

Pipeline (the choices and why):

1. Forward kinematics check: the model markers R.Heel and R.Toe.Tip, placed by forward
   kinematics of the raw IK angles, are compared with the measured markers (RMS, stored in the
   JSON).
2. Kinematics: the IK coordinates (60 Hz) are low-passed at 6 Hz (zero-lag 4th-order
   Butterworth), the usual cut-off for walking kinematics (Winter 2009). Filtering the
   generalized coordinates rather than the joint positions keeps the segments rigid.
3. GRF and COP (600 Hz): low-passed at 20 Hz. The plate data are already smooth (the filter
   changes the vertical force by < 4 N, 0.5 % of its peak); 20 Hz keeps the loading transient of
   heel strike and band-limits the data for resampling to 200 Hz. This matches the OpenSim
   inverse dynamics shipped with the trial (coordinates at 6 Hz, GRF unfiltered), so the
   project's inverse dynamics can be compared with it. The force is set exactly to zero where the
   plate reports no contact (the filter would otherwise leak < 2 N into swing).
4. Cycle: right heel strike (vertical GRF rising through 20 N) to the next one, sampled at
   200 Hz: n = round(stride / 5 ms) samples, t = 0 at heel strike.
5. Treadmill frame: the small residual drift of the pelvis over the cycle is subtracted from
   all x positions (the hip does not progress on average).
6. Periodicity: the last 10 % of the cycle (late swing) is blended into the stride that precedes
   it, so positions, velocities and accelerations are continuous across the wrap.
7. Belt speed: mean backward velocity of the toe (MTP) joint over 25-75 % of stance, when the
   toe joint rests on the belt; the heel marker gives a cross-check.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from exo_env.gait import processing as proc
from exo_env.gait.cycle import DATA_DIR, GAIT_DIR, GaitCycle, load_gait
from exo_env.gait.kinematics import (
    coordinates_si,
    right_leg_points,
    validate_against_markers,
)
from exo_env.gait.opensim import read_mot, read_osim, read_trc
from exo_env.gait.segments import segment_parameters
from exo_env.plant.contact_fit import yaml_float

NAME = "opensim_subject01"
SOURCE_DIR = DATA_DIR / "opensim-gait10dof18musc"
CONFIG_PATH = DATA_DIR.parent / "configs" / "leg" / f"{NAME}.yaml"
SIGNIFICANT_DIGITS = 7
COORDINATES = ("pelvis_tilt", "pelvis_tx", "pelvis_ty", "hip_flexion_r", "knee_angle_r", "ankle_angle_r")
GRF_COLUMNS = ("ground_force_vx", "ground_force_vy", "ground_force_px", "ground_force_py")
SOURCE = (
    "OpenSim Gait10dof18musc example walking trial 'subject01_walk' and scaled model "
    "subject01.osim (opensim-org/opensim-models, Pipelines/Gait10dof18musc); "
    "split-belt instrumented treadmill"
)
LICENSE = (
    "CC BY 3.0 (https://creativecommons.org/licenses/by/3.0/). Credit: Delp et al. "
    "(1990); A. Seth, F. C. Anderson, D. G. Thelen, S. L. Delp, Stanford University / "
    "OpenSim. Processed (filtered, resampled, one periodic cycle) for this project."
)

LIBRARY_META = {
    "subject": "OpenSim subject01",
    "sex": "-",
    "speed_condition": "treadmill",
    "split": "train",
    "source_short": "OpenSim Gait10dof18musc",
    "license_short": "CC BY 3.0",
    "citation": "Delp SL et al. (2007) OpenSim: open-source software to create and analyze dynamic simulations "
    "of movement. IEEE Trans Biomed Eng 54:1940-1950; Gait10dof18musc example (opensim-org/opensim-models)",
    # the errors of the shipped contact model configs/contact/opensim_subject01.yaml, exo fit-grf's
    # default fit (exo_env.plant.contact_fit.fit_record; tests/test_gait_library.py checks them)
    "contact_fit": {
        "e_mgrf_rms_nm": 4.606,
        "data_mgrf_rms_nm": 25.953,
        "e_fy_percent": 15.4,
        "e_fx_percent": 24.4,
        "e_impulse_percent": -1.3,
        "data_impulse_ns": 445.23,
        "command": "exo fit-grf --gait opensim_subject01 --out configs/contact/opensim_subject01.yaml",
    },
}


@dataclasses.dataclass(frozen=True)
class BuildResult:
    cycle: GaitCycle
    leg: dict[str, float]
    fk_rms_m: dict[str, float]
    belt_speed_heel_m_s: float


def _round(values: np.ndarray, digits: int = SIGNIFICANT_DIGITS) -> np.ndarray:
    """Round to ``digits`` significant digits (keeps the CSV small)."""
    return np.array([float(f"{v:.{digits - 1}e}") for v in np.ravel(values)]).reshape(np.shape(values))


def build_cycle(source_dir: Path = SOURCE_DIR) -> BuildResult:
    """Compute the default cycle (not written) from the OpenSim files in ``source_dir``."""
    model = read_osim(source_dir / "subject01.osim")
    ik = read_mot(source_dir / "subject01_walk_IK.mot")
    grf = read_mot(source_dir / "subject01_walk_grf.mot")
    trc = read_trc(source_dir / "subject01_walk.trc")
    fk_rms = validate_against_markers(model, ik, trc)

    # 2. kinematics: filtered generalized coordinates (rad, m)
    coords = coordinates_si(model, ik)
    t_ik = ik.time
    rate_ik = 1.0 / np.mean(np.diff(t_ik))
    q = proc.lowpass(np.column_stack([coords[c] for c in COORDINATES]), rate_ik, proc.KINEMATICS_LOWPASS_HZ)

    # 3. ground reaction force on the right foot and its centre of pressure
    t_grf = grf.time
    rate_grf = (len(t_grf) - 1) / (t_grf[-1] - t_grf[0])
    raw = np.column_stack([grf.column(c) for c in GRF_COLUMNS])
    forces = proc.lowpass(raw, rate_grf, proc.GRF_LOWPASS_HZ)
    contact = (raw[:, 1] > proc.CONTACT_THRESHOLD_N).astype(float)

    # 4. the cycle: first right heel strike with a full stride and a preceding blend zone
    strikes = proc.heel_strikes(t_grf, raw[:, 1])
    window = proc.cycle_window(strikes, 0)

    # 5. treadmill frame: remove the pelvis drift from every x position
    i_tx = COORDINATES.index("pelvis_tx")
    shifted, drift = proc.overground_to_treadmill(
        t_ik, {"pelvis_tx": q[:, i_tx]}, q[:, i_tx], window.start_s, window.period_s
    )
    q[:, i_tx] = shifted["pelvis_tx"]
    forces[:, 2] -= drift * (t_grf - window.start_s)

    # 6. periodic cycle
    qc = proc.periodic_blend(t_ik, q, window)
    fc = proc.periodic_blend(t_grf, forces, window)
    in_contact = proc.periodic_blend(t_grf, contact, window, kind="linear") > 0.5
    grf_xy = proc.zero_swing(fc[:, :2], in_contact)
    cop_xy = fc[:, 2:]

    t = window.t
    legs = right_leg_points(model, dict(zip(COORDINATES, qc.T)), t)
    belt = proc.belt_speed_from_foot(t, legs.toe[:, 0], grf_xy[:, 1])
    belt_heel = proc.belt_speed_from_foot(t, legs.markers["R.Heel"][:, 0], grf_xy[:, 1], window=(0.15, 0.35))

    mass = model.total_mass
    meta = {
        "description": "One right-leg gait cycle (heel strike to heel strike) of treadmill "
        "walking, from the OpenSim Gait10dof18musc example trial: forward "
        "kinematics of the inverse-kinematics angles with the scaled model, "
        "right-foot ground reaction force and centre of pressure.",
        "leg_params": NAME,
        "lowpass_hz": proc.KINEMATICS_LOWPASS_HZ,
        "grf_lowpass_hz": proc.GRF_LOWPASS_HZ,
        "filter": "Butterworth 2nd order run forward and backward (zero lag, effective 4th "
        "order); cut-offs are the -3 dB frequencies of the combined filter",
        "sampling_hz": proc.DEFAULT_RATE_HZ,
        "trial_window_s": [round(window.start_s, 6), round(window.start_s + window.period_s, 6)],
        "trial_stride_s": round(window.stride_s, 6),
        "heel_strike_threshold_n": proc.HEEL_STRIKE_THRESHOLD_N,
        "periodic_blend_fraction": proc.BLEND_FRACTION,
        "pelvis_drift_removed_m_s": round(drift, 6),
        "belt_speed_method": "mean backward velocity of the toe (MTP) joint over 25-75 % of "
        "stance in the treadmill frame",
        "belt_speed_heel_check_m_s": round(belt_heel, 4),
        "stance_fraction": round(proc.stance_fraction(grf_xy[:, 1]), 4),
        "ground_height_m": round(float(np.median(cop_xy[in_contact, 1])), 6),
        "fk_validation_rms_m": {k: round(v, 5) for k, v in fk_rms.items()},
        "frame": "x walking direction, y up (OpenSim ground frame, viewed from the right); "
        "treadmill frame; force of the ground on the right foot",
        # the gait library's index (exo gait list): subject, split, short provenance
        **LIBRARY_META,
    }
    cycle = GaitCycle(
        name=NAME,
        t=_round(t),
        hip=_round(legs.hip),
        knee=_round(legs.knee),
        ankle=_round(legs.ankle),
        toe=_round(legs.toe),
        grf=_round(grf_xy),
        cop=_round(cop_xy),
        belt_speed_m_s=round(belt, 4),
        subject_mass_kg=round(mass, 4),
        source=SOURCE,
        license=LICENSE,
        meta=meta,
    )
    cycle.validate()
    knee_ankle = np.linalg.norm(cycle.knee - cycle.ankle, axis=1).mean()
    leg = segment_parameters(model, shank_length_m=float(knee_ankle)).to_dict()
    return BuildResult(cycle=cycle, leg=leg, fk_rms_m=fk_rms, belt_speed_heel_m_s=belt_heel)


def leg_yaml(leg: dict[str, float], source_dir_name: str = SOURCE_DIR.name) -> str:
    """The leg-parameter YAML text with its provenance header."""
    lines = [
        "# Foot and shank parameters of OpenSim subject01 (scaled Gait10dof18musc model,",
        f"# data/{source_dir_name}/subject01.osim, 72.6 kg), in the project's limb frames:",
        "# foot frame at the toe (MTP) joint G1, zeta toward the ankle G2; shank frame at the",
        "# ankle G2, zeta toward the knee G3; eta = zeta rotated +90 deg (CCW, x forward, y up).",
        "# foot = talus + calcn + toes (rigid, neutral MTP); shank = tibia; inertias about each",
        "# segment's own CM, sagittal axis (parallel-axis theorem for the foot);",
        "# shank length = mean knee-ankle distance over the opensim_subject01 gait cycle.",
        "# Model licence: CC BY 3.0 (Delp et al. 1990; Seth, Anderson, Thelen, Delp / OpenSim).",
        "# Generated by: python -m exo_env.gait.build_default",
    ]
    for key, value in leg.items():
        lines.append(f"{key}: {yaml_float(value, digits=6)}")  # 6 digits, read back as a float
    return "\n".join(lines) + "\n"


def write_outputs(result: BuildResult, out_dir: Path = GAIT_DIR, config_path: Path = CONFIG_PATH) -> Path:
    """Write the cycle (CSV + JSON) and the leg YAML; check the CSV reads back exactly."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = result.cycle.to_csv(out_dir / f"{NAME}.csv")
    loaded = load_gait(path)
    for field in ("t", "hip", "knee", "ankle", "toe", "grf", "cop"):
        if not np.array_equal(getattr(loaded, field), getattr(result.cycle, field)):
            raise RuntimeError(f"{path}: '{field}' does not read back exactly")
    config_path.parent.mkdir(parents=True, exist_ok=True)
    config_path.write_text(leg_yaml(result.leg))
    return path


def summary(result: BuildResult) -> str:
    c = result.cycle
    angles = c.segment_angles()
    psi = np.degrees(angles["psi"])
    hip_v = c.derivative(c.hip)[:, 0]
    lines = [
        f"cycle {c.name}: {c.n_samples} samples at {1 / c.dt_s:g} Hz, period {c.period_s:.3f} s, "
        f"trial window {c.meta['trial_window_s'][0]:.4f}-{c.meta['trial_window_s'][1]:.4f} s "
        f"(stride {c.meta['trial_stride_s']:.4f} s)",
        f"stance fraction {c.meta['stance_fraction']:.3f}; peak grf_y {c.grf[:, 1].max():.1f} N; "
        f"subject mass {c.subject_mass_kg:g} kg",
        f"belt speed {c.belt_speed_m_s:.4f} m/s (toe joint), heel check "
        f"{result.belt_speed_heel_m_s:.4f} m/s; pelvis drift removed "
        f"{c.meta['pelvis_drift_removed_m_s']:.4f} m/s",
        f"psi range {psi.min():.1f}-{psi.max():.1f} deg; mean hip x velocity {hip_v.mean():.2e} m/s",
        "FK vs markers RMS: " + ", ".join(f"{k} {v * 1000:.1f} mm" for k, v in result.fk_rms_m.items()),
        "leg: " + ", ".join(f"{k}={v:.5g}" for k, v in result.leg.items()),
    ]
    return "\n".join(lines)


def main() -> None:
    result = build_cycle()
    path = write_outputs(result)
    print(
        f"wrote {path.relative_to(DATA_DIR.parent)}, {path.with_suffix('.json').name}, "
        f"{CONFIG_PATH.relative_to(DATA_DIR.parent)}"
    )
    print(summary(result))
    print(json.dumps(result.cycle.meta["fk_validation_rms_m"]))


if __name__ == "__main__":
    main()
