"""Gait cycles that differ from the shipped one by physically plausible transformations.

Used by the tests as stand-ins for a user's own recording: other cadence, a walker who lifts
the foot less in swing, another body mass. Each is a valid gait cycle (it passes
``GaitCycle.validate``) written as ``NAME.csv`` + ``NAME.json``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from exo_env.gait import GaitCycle, load_gait

SHIPPED = "opensim_subject01"


def time_scaled(factor: float, base: GaitCycle | None = None) -> GaitCycle:
    """Cadence / ``factor``: the same samples on the time base t * factor (0.85 = faster, 1.2 = slower)."""
    g = (base or load_gait(SHIPPED)).time_scaled(factor)
    return dataclasses.replace(g, name=f"{g.name}_t{factor:g}")


def swing_lowered(drop_m: float, base: GaitCycle | None = None) -> GaitCycle:
    """The whole leg (hip, knee, ankle, toe) lowered by up to ``drop_m`` during swing, with a
    raised-cosine window over the swing phase: a larger swing-side pelvic drop, so the foot
    clears the ground by ``drop_m`` less in mid-swing. Segment lengths and angles are unchanged,
    the stance phase (and so the GRF and centre of pressure) too."""
    g = base or load_gait(SHIPPED)
    swing = np.flatnonzero(np.asarray(g.grf[:, 1]) <= 0.0)
    start, stop = swing.min(), swing.max()  # one contiguous swing phase inside the cycle
    window = np.zeros(g.n_samples)
    k = np.arange(start, stop + 1)
    window[k] = 0.5 * (1.0 - np.cos(2.0 * np.pi * (k - start) / (stop - start)))
    offset = np.column_stack([np.zeros(g.n_samples), -drop_m * window])
    return dataclasses.replace(
        g,
        name=f"{g.name}_drop{1e3 * drop_m:g}mm",
        **{p: np.asarray(getattr(g, p)) + offset for p in ("hip", "knee", "ankle", "toe")},
    )


def mass_scaled(mass_kg: float, base: GaitCycle | None = None) -> GaitCycle:
    """Another body mass: the GRF scaled by mass_kg / original mass (kinematics unchanged)."""
    g = base or load_gait(SHIPPED)
    return dataclasses.replace(
        g, name=f"{g.name}_m{mass_kg:g}", grf=np.asarray(g.grf) * (mass_kg / g.subject_mass_kg), subject_mass_kg=mass_kg
    )


def write(gait: GaitCycle, folder: Path, meta: dict | None = None) -> Path:
    """``folder/NAME.csv`` + sidecar (validated on the way: it is loaded back)."""
    if meta is not None:
        gait = dataclasses.replace(gait, meta={**gait.meta, **meta})
    path = gait.to_csv(Path(folder) / f"{gait.name}.csv")
    load_gait(path)
    return path


def copy_without_fits(name: str, folder: Path, new_name: str = "mine") -> Path:
    """A shipped cycle copied to ``folder/new_name.csv`` with a sidecar that names none of the
    shipped fits (``cgb_params``, ``leg_params``, ``contact_params``): a user's own recording before
    any fit. Returns the CSV path."""
    import json
    import shutil

    from exo_env.gait.cycle import GAIT_DIR

    for suffix in (".csv", ".json"):
        shutil.copy(GAIT_DIR / f"{name}{suffix}", folder / f"{new_name}{suffix}")
    meta = json.loads((folder / f"{new_name}.json").read_text())
    for key in ("cgb_params", "leg_params", "contact_params"):
        meta.pop(key, None)
    (folder / f"{new_name}.json").write_text(json.dumps(meta))
    return folder / f"{new_name}.csv"
