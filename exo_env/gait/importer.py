"""``exo gait import``: one gait cycle (CSV + sidecar + scaled leg + fitted contact model) from a
marker + force-plate recording (``.c3d``, or ``.trc`` + ``.mot``).

Recipe (every step a flag of :func:`add_arguments`; defaults in brackets):

1. Read markers and forces (:mod:`exo_env.gait.recording`); with ``--osim MODEL``, place the
   model's markers the recording lacks from the tracked ones on their body
   (:mod:`exo_env.gait.virtual_markers`; ``--osim-body MARKER=BODY`` makes one follow another
   body, e.g. the femoral epicondyles the tibia); fill marker gaps linearly; low-pass
   markers [6 Hz] and forces [20 Hz] with the zero-lag Butterworth of
   :func:`exo_env.gait.processing.lowpass`.
2. Joint centres of the chosen side [right]: hip by the Harrington et al. (2007) regression from
   the four pelvis markers (ASIS, PSIS; one sacral marker stands for both PSIS) [or
   ``--hip-method markers``: the mean of the ``hip`` markers]; knee = mean of the femoral
   epicondyles; ankle = mean of the malleoli; toe (MTP) = mean of the first and fifth metatarsal
   heads (markers on the skin above the joints); a lateral marker alone stands for its joint (its
   lateral offset is out of the sagittal plane). Markers are found by name in the schemes of
   :data:`MARKER_SCHEMES` (ISB, Plug-in Gait, OpenSim example models, Human Body Model; a subject
   prefix ``Name:`` and letter case ignored), medial + lateral pairs before lateral markers alone
   [or ``--marker ROLE=NAME[,NAME]``]; the choice is printed, one line per role.
3. Sagittal frame: the vertical is the laboratory axis along which the hip lies above the ankle,
   the walking direction the horizontal axis along which the toe lies ahead of the ankle [auto,
   or ``--up`` / ``--forward``]; x forward, y up, viewed from the right.
4. Events: right heel strikes = onsets of the side's plate contacts (vertical force rising
   through 20 N; a contact belongs to the foot whose heel-toe segment is within 0.15 m of its
   centre of pressure at touch-down) and, where no plate saw the foot, the file's own foot-strike
   events (c3d EVENT group) or else markers (Zeni et al. 2008: the heel's foremost position
   relative to the hip) [``--events auto|plates|file|markers``]. The stride
   ends at the next heel strike; when that one is off the plates, the stride time is the
   marker-to-marker interval (the marker method's bias cancels).
5. Cycle: the first strike [``--cycle auto``] whose stance lies entirely on plates and whose
   stride is complete (0.5-4 s, ``STRIDE_RANGE_S``), or the N-th such strike.
6. Uniform grid [200 Hz]: n = round(stride / dt) samples, t = 0 at heel strike.
7. Treadmill frame [auto: overground if the hip progresses faster than 0.2 m/s]: the hip's mean
   progression over the cycle is subtracted from every x (and from the centre of pressure); for
   an overground walk that speed is the belt speed, for a treadmill it is removed as drift and the
   belt speed is the stance foot's backward speed.
8. Periodic blend of the kinematics over the last 10 % of the cycle (late swing)
   [``--blend auto|previous|next``]: ``previous`` blends into the stride before the cycle
   (:func:`~exo_env.gait.processing.periodic_blend`); ``next`` (auto when the recording starts
   too close to the heel strike, as overground trials often do) adds the stride-to-stride offset
   of the next heel strike (:func:`periodic_offset_blend`). Forces are not blended: the foot is in
   swing there.
9. Leg parameters scaled to the subject: masses and inertias with body mass, lengths and mass
   centres with the measured foot (toe-ankle) and shank (ankle-knee) lengths, from a template
   [``--leg-template opensim_subject01``, whose subject mass is its gait's]; written beside the
   cycle (``NAME_leg.yaml``) and referenced relative to it.
10. ``load_gait`` validation (``exo gait check``) and the contact model fit (``exo fit-grf``,
    default options; ``--no-fit`` to skip) written as ``NAME_contact.yaml``, its errors stored in
    the sidecar (``contact_fit``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from exo_env.gait import processing as proc
from exo_env.gait.cycle import GaitCycle, GaitDataError, load_gait
from exo_env.gait.recording import Plate, Recording, read_c3d, read_trc_mot

# Marker naming schemes the importer recognises, per role ("{S}" = the side letter R/L). A
# spelling "A,B" averages its markers (lateral and medial epicondyles or malleoli, first and fifth
# metatarsal heads); a spelling of one lateral marker stands for the joint in the sagittal plane
# (its lateral offset is out of the plane). Spellings of more markers are tried first, across all
# schemes, then those of fewer: the first whose markers all exist is used.
MARKER_SCHEMES: dict[str, dict[str, tuple[str, ...]]] = {
    "ISB": {  # e.g. Schreiber & Moissenet 2019
        "asis": ("{S}_IAS", "{S}IAS"),
        "psis": ("{S}_IPS", "{S}IPS"),
        "knee": ("{S}_FLE,{S}_FME", "{S}FLE,{S}FME", "{S}_FLE", "{S}FLE"),
        "ankle": ("{S}_FAL,{S}_TAM", "{S}FAL,{S}TAM", "{S}_FAL", "{S}FAL"),
        "toe": ("{S}_FM1,{S}_FM5", "{S}FM1,{S}FM5", "{S}_FM2", "{S}FM2", "{S}_FM5", "{S}FM5"),
        "heel": ("{S}_FCC", "{S}FCC"),
        "hip": ("{S}_FTC", "{S}FTC"),
    },
    "Plug-in Gait": {
        "asis": ("{S}ASI",),
        "psis": ("{S}PSI", "SACR"),
        "knee": ("{S}KNE,{S}KNM", "{S}KNE,{S}MKNE", "{S}KNE,{S}KNEM", "{S}KNEL,{S}KNEM", "{S}KNE", "{S}KNEL"),
        "ankle": ("{S}ANK,{S}MED", "{S}ANK,{S}MMA", "{S}ANK,{S}ANKM", "{S}ANKL,{S}ANKM", "{S}ANK", "{S}ANKL"),
        "toe": ("{S}MT1,{S}MT5", "{S}TOE"),
        "heel": ("{S}HEE", "{S}HEEL"),
        "hip": ("{S}GTR", "{S}TRO"),
    },
    "OpenSim example models": {
        "asis": ("{S}.ASIS",),
        "psis": ("{S}.PSIS", "V.Sacral", "Sacral"),
        "knee": ("{S}.Knee.Lat,{S}.Knee.Med", "{S}.Knee,{S}.MKnee", "{S}.Knee.Lat", "{S}.Knee"),
        "ankle": ("{S}.Ankle.Lat,{S}.Ankle.Med", "{S}.Ankle,{S}.MAnkle", "{S}.Ankle.Lat", "{S}.Ankle"),
        "toe": ("{S}.Toe.Lat,{S}.Toe.Med", "{S}.MT1,{S}.MT5", "{S}.Toe,{S}.MT5", "{S}.Toe", "{S}.MT5"),
        "heel": ("{S}.Heel",),
        "hip": ("{S}.GTR",),
    },
    "Human Body Model": {
        "asis": ("{S}ASIS",),
        "psis": ("{S}PSIS",),
        "knee": ("{S}LEK,{S}MEK", "{S}LEK"),
        "ankle": ("{S}LM,{S}MM", "{S}LM"),
        "toe": ("{S}MT2,{S}MT5", "{S}MT5"),
        "heel": ("{S}HEE",),
        "hip": ("{S}GTRO",),
    },
}
MARKER_ROLES = ("knee", "ankle", "toe", "heel", "hip", "asis", "psis")
# --marker roles: the side's joints, and the four pelvis markers of the Harrington hip
FLAG_ROLES = ("knee", "ankle", "toe", "heel", "hip", "asis_r", "asis_l", "psis_r", "psis_l")
ROLE_TEXT = {
    "knee": "knee: femoral epicondyles",
    "ankle": "ankle: malleoli",
    "toe": "toe (MTP joint): metatarsal heads",
    "heel": "heel: calcaneus",
    "hip": "hip (--hip-method markers): greater trochanter",
    "asis": "anterior superior iliac spine",
    "psis": "posterior superior iliac spine (or one sacral marker)",
}
CONTACT_RADIUS_M = 0.15  # a plate contact belongs to a foot whose heel-toe segment is this close
OVERGROUND_SPEED_M_S = 0.2  # mean hip progression above which the walk is overground
MATCH_WINDOW_S = 0.15  # a plate onset and a marker heel strike this close are the same event
# Accepted stride durations, s: fast walking takes ~0.9 s, very slow walking (0.2-0.4 m/s, e.g. the
# 0-0.4 m/s condition of Schreiber & Moissenet 2019) up to ~2.6 s; beyond 4 s the "stride" is two
# strides with a missed heel strike between them.
STRIDE_RANGE_S = (0.5, 4.0)
HARRINGTON = ((-0.24, -0.0099), (-0.30, -0.0109), (0.33, 0.0073))  # x = a*PD + b; y,z: a*PW + b (m)


@dataclasses.dataclass(frozen=True)
class ImportResult:
    cycle: GaitCycle
    leg: dict[str, float]
    notes: dict[str, Any]


# ------------------------------------------------------------------ markers and joint centres
def _fill_gaps(path: Path, name: str, xyz: np.ndarray) -> np.ndarray:
    out = np.array(xyz, dtype=float)
    good = np.all(np.isfinite(out), axis=1)
    if good.sum() < 2:
        raise GaitDataError(f"{path}: marker '{name}' has no valid samples")
    idx = np.arange(len(out))
    for k in range(3):
        out[:, k] = np.interp(idx, idx[good], out[good, k])
    return out


@dataclasses.dataclass(frozen=True)
class MarkerChoice:
    """The markers the import uses for one role: their names in the recording, the scheme whose
    spelling matched (or ``--marker``)."""

    role: str
    names: tuple[str, ...]
    scheme: str

    def describe(self) -> str:
        """One line for the import's report, e.g. ``markers knee: RKNE (Plug-in Gait, one marker)``."""
        how = f"mean of {len(self.names)}" if len(self.names) > 1 else "one marker"
        return f"markers {self.role}: {', '.join(self.names)} ({self.scheme}, {how})"


def find_marker(rec: Recording, name: str) -> str | None:
    """The recording's marker called ``name``: the same name, else the one whose name after a
    subject prefix (``Subject:RKNE``, as Vicon and Motive write them) is ``name``, else one that
    matches it ignoring case; None when there is none or more than one."""
    if name in rec.markers:
        return name
    for same in (str.__eq__, lambda a, b: a.lower() == b.lower()):
        hits = [m for m in rec.markers if same(m.rsplit(":", 1)[-1].strip(), name)]
        if len(hits) == 1:
            return hits[0]
        if hits:
            return None
    return None


def _marker_list(rec: Recording, limit: int = 60) -> str:
    names = sorted(rec.markers)
    more = f", ... ({len(names)} in all)" if len(names) > limit else ""
    return ", ".join(names[:limit]) + more


def choose_markers(rec: Recording, role: str, side: str, given: str | None, flag: str | None = None) -> MarkerChoice:
    """The markers of ``role`` (see :data:`MARKER_SCHEMES`) for ``side`` ("R"/"L"): those named by
    ``given`` (``--marker``: a comma-separated list, all of which must exist), else the first
    spelling of the schemes whose markers all exist (spellings of more markers first).
    ``flag`` is the ``--marker`` role to name in the errors (default ``role``)."""
    flag = flag or role
    if given:
        names = [n.strip() for n in given.split(",") if n.strip()]
        found = [find_marker(rec, n) for n in names]
        missing = [n for n, f in zip(names, found) if f is None]
        if missing or not names:
            raise GaitDataError(
                f"{rec.path}: --marker {flag}={given}: no marker {', '.join(repr(m) for m in missing)} in the "
                f"recording (its markers: {_marker_list(rec)})"
            )
        return MarkerChoice(flag, tuple(found), "given by --marker")
    candidates = [
        (scheme, [n.replace("{S}", side) for n in spelling.split(",")])
        for scheme, roles in MARKER_SCHEMES.items()
        for spelling in roles[role]
    ]
    candidates.sort(key=lambda c: -len(c[1]))  # stable: pairs before single markers, schemes in order
    for scheme, names in candidates:
        found = [find_marker(rec, n) for n in names]
        if all(found):
            return MarkerChoice(flag, tuple(found), scheme)
    tried = "; ".join(",".join(names) for _, names in candidates)
    raise GaitDataError(
        f"{rec.path}: no markers for '{flag}' ({ROLE_TEXT[role]}): none of the spellings {tried} is in the recording "
        f"(its markers: {_marker_list(rec)}); name them with --marker {flag}=NAME[,NAME]"
    )


def resolve_markers(rec: Recording, role: str, side: str, given: str | None) -> list[str]:
    """The names of :func:`choose_markers` (the recording's spelling)."""
    return list(choose_markers(rec, role, side, given).names)


def harrington_hip(rasis: np.ndarray, lasis: np.ndarray, rpsis: np.ndarray, lpsis: np.ndarray, side: str) -> np.ndarray:
    """Hip joint centre (n, 3), m, by the Harrington et al. (2007) regression: in the pelvis frame
    (origin mid-ASIS; x anterior, z toward the right ASIS, y up) x = -0.24 PD - 9.9 mm,
    y = -0.30 PW - 10.9 mm, z = +-(0.33 PW + 7.3 mm), PW = inter-ASIS and PD = mid-ASIS to
    mid-PSIS distances (their means over the trial)."""
    origin = 0.5 * (rasis + lasis)
    mid_psis = 0.5 * (rpsis + lpsis)
    z = rasis - lasis
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    x = origin - mid_psis
    x -= np.sum(x * z, axis=1, keepdims=True) * z
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    pw = float(np.mean(np.linalg.norm(rasis - lasis, axis=1)))
    pd = float(np.mean(np.linalg.norm(origin - mid_psis, axis=1)))
    (ax, bx), (ay, by), (az, bz) = HARRINGTON
    sign = 1.0 if side == "R" else -1.0
    local = (ax * pd + bx, ay * pw + by, sign * (az * pw + bz))
    return origin + local[0] * x + local[1] * y + local[2] * z


def _axis(text: str) -> np.ndarray:
    text = text.strip().lower()
    if len(text) != 2 or text[0] not in "+-" or text[1] not in "xyz":
        raise GaitDataError(f"axis must be one of +x -x +y -y +z -z, got {text!r}")
    v = np.zeros(3)
    v["xyz".index(text[1])] = 1.0 if text[0] == "+" else -1.0
    return v


def _dominant(v: np.ndarray, exclude: np.ndarray | None = None) -> np.ndarray:
    v = np.array(v, dtype=float)
    if exclude is not None:
        v[np.argmax(np.abs(exclude))] = 0.0
    out = np.zeros(3)
    k = int(np.argmax(np.abs(v)))
    out[k] = math.copysign(1.0, v[k])
    return out


# ------------------------------------------------------------------------------- events
@dataclasses.dataclass(frozen=True)
class Contact:
    """One plate contact of the chosen foot: ``on_s``/``off_s`` (vertical force through the
    threshold), the plate."""

    on_s: float
    off_s: float
    plate: Plate


def foot_contacts(
    rec: Recording, up: np.ndarray, heel: np.ndarray, toe: np.ndarray, threshold_n: float
) -> list[Contact]:
    """Plate contacts whose centre of pressure, early in the contact (10 % of it), lies within
    :data:`CONTACT_RADIUS_M` of the foot's heel-toe segment."""
    out = []
    for plate in rec.plates:
        fz = plate.force @ up
        t = plate.time
        ons = proc.heel_strikes(t, fz, threshold_n)
        offs = proc.toe_offs(t, fz, threshold_n)
        for on in ons:
            later = offs[offs > on]
            if not later.size:
                continue  # contact runs past the end of the recording
            off = float(later[0])
            # at touch-down the centre of pressure lies under the striking foot (mid-stance
            # would not do: the swinging foot passes the stance foot there)
            early = on + 0.1 * (off - on)
            i = int(np.clip(np.searchsorted(t, early), 0, len(t) - 1))
            cop = plate.cop[i]
            h = np.array([np.interp(early, rec.time, heel[:, k]) for k in range(3)])
            p = np.array([np.interp(early, rec.time, toe[:, k]) for k in range(3)])
            seg = p - h
            seg -= (seg @ up) * up
            rel = cop - h
            rel -= (rel @ up) * up
            s = float(np.clip((rel @ seg) / max(seg @ seg, 1e-12), 0.0, 1.0))
            if np.linalg.norm(rel - s * seg) <= CONTACT_RADIUS_M:
                out.append(Contact(on_s=float(on), off_s=off, plate=plate))
    return sorted(out, key=lambda c: c.on_s)


def marker_heel_strikes(t: np.ndarray, heel_x: np.ndarray, hip_x: np.ndarray) -> np.ndarray:
    """Heel strikes, s, from markers (Zeni et al. 2008): local maxima of the heel's position
    ahead of the hip, refined by a parabola through the three samples."""
    d = heel_x - hip_x
    i = np.flatnonzero((d[1:-1] > d[:-2]) & (d[1:-1] >= d[2:])) + 1
    i = i[d[i] > 0]  # the heel is ahead of the hip at heel strike
    dt = t[1] - t[0]
    den = d[i - 1] - 2 * d[i] + d[i + 1]
    frac = np.where(den != 0, 0.5 * (d[i - 1] - d[i + 1]) / np.where(den != 0, den, 1.0), 0.0)
    return t[i] + frac * dt


# ------------------------------------------------------------------------------- blend
def periodic_offset_blend(
    t: np.ndarray, values: np.ndarray, window: proc.CycleWindow, fraction: float = proc.BLEND_FRACTION
) -> np.ndarray:
    """The cycle ``window`` made periodic without data before its start.

    ``u(s) = v(t0 + s) + w(s) d(s - T)``, ``d(sigma) = v(t0 + sigma) - v(t0 + T + sigma)``
    expanded to second order about sigma = 0 (value, slope and curvature of the stride-to-stride
    offset at the heel strikes t0 and t0 + T), ``w`` the quintic step over the last ``fraction``.
    At s = T, u and its first two derivatives equal those of v at t0: the periodic extension is
    C2, and the data are untouched before the blend zone."""
    from scipy.interpolate import CubicSpline

    period = window.period_s
    if window.start_s < t[0] or window.start_s + period > t[-1]:
        raise GaitDataError(
            f"the cycle needs data from {window.start_s:.3f} s to {window.start_s + period:.3f} s; "
            f"the recording covers {t[0]:.3f}-{t[-1]:.3f} s"
        )
    spline = CubicSpline(t, values, axis=0)
    a, b = window.start_s, window.start_s + period
    d0 = spline(a) - spline(b)
    d1 = spline(a, 1) - spline(b, 1)
    d2 = spline(a, 2) - spline(b, 2)
    s = window.t
    sigma = (s - period).reshape((-1,) + (1,) * (np.ndim(values) - 1))
    weight = proc.smoothstep((s - (1.0 - fraction) * period) / (fraction * period))
    weight = weight.reshape(sigma.shape)
    return spline(a + s) + weight * (d0 + d1 * sigma + 0.5 * d2 * sigma**2)


# ------------------------------------------------------------------------------- leg
LEG_LENGTH_KEYS = {"foot": "foot_length_m", "shank": "shank_length_m"}


def scaled_leg(template: dict[str, float], template_mass_kg: float, mass_kg: float, foot_m: float, shank_m: float):
    """Leg parameters of a subject from a template: masses x (m / m_tpl); lengths and mass-centre
    offsets x (l / l_tpl) per segment; inertias x (m / m_tpl)(l / l_tpl)^2; other keys kept."""
    out = dict(template)
    rm = mass_kg / template_mass_kg
    for seg, length in (("foot", foot_m), ("shank", shank_m)):
        rl = length / float(template[LEG_LENGTH_KEYS[seg]])
        out[f"{seg}_mass_kg"] = float(template[f"{seg}_mass_kg"]) * rm
        out[LEG_LENGTH_KEYS[seg]] = float(length)
        out[f"{seg}_inertia_kg_m2"] = float(template[f"{seg}_inertia_kg_m2"]) * rm * rl**2
        for k in ("along", "normal"):
            out[f"{seg}_cm_{k}_m"] = float(template[f"{seg}_cm_{k}_m"]) * rl
    return out


def _template_leg(name: str) -> tuple[dict[str, float], float, str]:
    """(leg parameters, subject mass kg, description) of a shipped gait's leg."""
    import yaml

    from exo_env.gait.sidecar import sidecar_config
    from exo_env.paths import CONFIG_DIR

    g = load_gait(name)
    target = sidecar_config(g, "leg_params", "leg")
    if target is None:
        raise GaitDataError(f"--leg-template {name}: the gait's sidecar has no 'leg_params'")
    path = CONFIG_DIR / "leg" / f"{target}.yaml" if isinstance(target, str) else Path(target)
    data = yaml.safe_load(path.read_text())
    return {k: float(v) for k, v in data.items()}, g.subject_mass_kg, f"{name} ({path.name}, {g.subject_mass_kg:g} kg)"


# ------------------------------------------------------------------------------- pipeline
def import_recording(
    rec: Recording, args: argparse.Namespace, report: Callable[[str], None] | None = None
) -> ImportResult:
    """The gait cycle of ``rec`` by the recipe of the module docstring (options: ``args``).
    ``report`` (e.g. ``print``) gets one line per marker role: the markers chosen and why."""
    side = args.side[0].upper()
    virtual: dict[str, str] = {}
    attached: dict[str, str] = {}
    if getattr(args, "osim", None):
        from exo_env.gait.opensim import read_osim
        from exo_env.gait.virtual_markers import add_virtual_markers, attach_to_body

        model = read_osim(args.osim)
        recorded = set(rec.markers)
        rec, virtual = add_virtual_markers(rec, model)
        attach = dict(_parse_body_flag(m) for m in (getattr(args, "osim_body", None) or []))
        if attach:
            rec, attached = attach_to_body(rec, model, attach, recorded)
    elif getattr(args, "osim_body", None):
        raise GaitDataError("--osim-body needs --osim (the model whose bodies the markers follow)")
    given = dict(_parse_marker_flag(m) for m in (args.marker or []))
    if not rec.plates:
        where = "FORCE_PLATFORM group" if rec.path.suffix.lower() == ".c3d" else "force file"
        raise GaitDataError(
            f"{rec.path}: no force plates in the {where}: the import needs the ground reaction force of at least "
            "one stance of the leg on a plate"
        )
    mass = args.mass if args.mass is not None else rec.mass_kg
    if mass is None:
        raise GaitDataError(f"{rec.path}: the file states no subject mass (c3d SUBJECT:weight); pass --mass KG")

    chosen: list[MarkerChoice] = []

    def choose(role: str, s: str, flag: str) -> MarkerChoice:
        choice = choose_markers(rec, role, s, given.get(flag), flag)
        chosen.append(choice)
        if report is not None:
            report(choice.describe())
        return choice

    def centre(role: str) -> np.ndarray:
        pts = [_fill_gaps(rec.path, n, rec.marker(n)) for n in choose(role, side, role).names]
        return np.mean(pts, axis=0)

    rate = rec.rate_hz
    raw = {r: centre(r) for r in ("knee", "ankle", "toe", "heel")}
    if args.hip_method == "harrington":
        other = "L" if side == "R" else "R"
        pel = {}
        for role in ("asis", "psis"):
            for s in (side, other):
                name = choose(role, s, f"{role}_{s.lower()}").names[0]
                pel[(role, s)] = _fill_gaps(rec.path, name, rec.marker(name))
        r, l_ = (side, other) if side == "R" else (other, side)
        raw["hip"] = harrington_hip(pel[("asis", r)], pel[("asis", l_)], pel[("psis", r)], pel[("psis", l_)], side)
    else:
        raw["hip"] = centre("hip")
    pts = {k: proc.lowpass(v, rate, args.lowpass_hz) for k, v in raw.items()}

    # sagittal axes
    up = _axis(args.up) if args.up != "auto" else _dominant(np.mean(pts["hip"] - pts["ankle"], axis=0))
    fwd = (
        _axis(args.forward)
        if args.forward != "auto"
        else _dominant(np.mean(pts["toe"] - pts["ankle"], axis=0), exclude=up)
    )
    if abs(fwd @ up) > 0:
        raise GaitDataError(f"{rec.path}: --forward and --up must be different axes")
    sag = {k: np.column_stack([v @ fwd, v @ up]) for k, v in pts.items()}
    t = rec.time

    # frame
    hip_speed = float((sag["hip"][-1, 0] - sag["hip"][0, 0]) / (t[-1] - t[0]))
    overground = args.frame == "overground" or (args.frame == "auto" and abs(hip_speed) > OVERGROUND_SPEED_M_S)

    # events
    contacts = foot_contacts(rec, up, pts["heel"], pts["toe"], args.heel_strike_n) if args.events != "markers" else []
    if args.events == "plates" and not contacts:
        raise GaitDataError(f"{rec.path}: --events plates: no plate contact of the {args.side} foot")
    if args.events in ("auto", "file") and len(rec.strikes.get(side, [])):
        marker_hs = np.asarray(rec.strikes[side])  # the file's own foot-strike events
        event_source = "file events"
    elif args.events == "file":
        raise GaitDataError(f"{rec.path}: --events file: the file states no {args.side} foot strikes (EVENT group)")
    else:
        marker_hs = marker_heel_strikes(t, sag["heel"][:, 0], sag["hip"][:, 0])
        event_source = "markers (Zeni et al. 2008)"
    strikes = []  # (time, plate contact or None, marker time or None)
    for m in marker_hs:
        near = [c for c in contacts if abs(c.on_s - m) <= MATCH_WINDOW_S]
        strikes.append((near[0].on_s if near else float(m), near[0] if near else None, float(m)))
    for c in contacts:
        if not any(s[1] is c for s in strikes):
            strikes.append((c.on_s, c, None))
    strikes.sort(key=lambda s: s[0])
    candidates = []
    for k in range(len(strikes) - 1):
        t0, contact, m0 = strikes[k]
        t1, c1, m1 = strikes[k + 1]
        if contact is None:
            continue
        stride = (t1 - t0) if (c1 is not None or m0 is None or m1 is None) else (m1 - m0)
        if not (STRIDE_RANGE_S[0] <= stride <= STRIDE_RANGE_S[1]):
            continue
        if contact.off_s >= t0 + stride:
            continue  # the plate must hold the whole stance (a foot across two plates is not summed)
        candidates.append((t0, stride, contact))
    if not candidates:
        raise GaitDataError(
            f"{rec.path}: no complete stride of the {args.side} foot starting with a plate contact "
            f"({len(contacts)} plate contact(s), {len(marker_hs)} marker heel strike(s))"
        )
    if args.cycle == "auto":
        chosen = candidates[0]
    else:
        k = int(args.cycle)
        if not 0 <= k < len(candidates):
            raise GaitDataError(f"{rec.path}: --cycle {k}: only {len(candidates)} complete plate stride(s)")
        chosen = candidates[k]
    t0, stride, contact = chosen
    dt = 1.0 / args.rate_hz
    window = proc.CycleWindow(start_s=t0, stride_s=stride, n=int(round(stride / dt)), dt_s=dt)

    # treadmill frame
    xs = {k: v[:, 0] for k, v in sag.items()}
    shifted, drift = proc.overground_to_treadmill(t, xs, xs["hip"], window.start_s, window.period_s)
    for k in sag:
        sag[k] = np.column_stack([shifted[k], sag[k][:, 1]])

    # periodic kinematics
    names = ("hip", "knee", "ankle", "toe", "heel")
    stack = np.stack([sag[k] for k in names], axis=1)  # (n, 5, 2)
    blend = args.blend
    if blend == "auto":
        blend = "previous" if window.start_s - args.blend_fraction * window.period_s >= t[0] else "next"
    if blend == "previous":
        cyc = proc.periodic_blend(t, stack, window, fraction=args.blend_fraction)
    else:
        cyc = periodic_offset_blend(t, stack, window, fraction=args.blend_fraction)
    kin = {k: cyc[:, i, :] for i, k in enumerate(names)}

    # forces of the foot's contact on the cycle grid (swing: zero)
    plate = contact.plate
    tp = plate.time
    f_lab = proc.lowpass(plate.force, plate.rate_hz, args.grf_lowpass_hz)
    fz_raw = plate.force @ up
    loaded = fz_raw > proc.CONTACT_THRESHOLD_N
    in_stance = (tp >= contact.on_s - 0.05) & (tp <= contact.off_s + 0.05) & loaded
    ts = window.trial_times
    f_sag = np.column_stack([f_lab @ fwd, f_lab @ up])
    grf = np.column_stack([np.interp(ts, tp, f_sag[:, k]) for k in range(2)])
    contact_c = np.interp(ts, tp, in_stance.astype(float)) > 0.5
    cop_lab = np.where(loaded[:, None], plate.cop, np.nan)
    cop_sag = np.column_stack([cop_lab @ fwd, cop_lab @ up])
    cop_sag[:, 0] -= drift * (tp - window.start_s)
    cop = np.column_stack([np.interp(ts, tp[loaded], cop_sag[loaded, k]) for k in range(2)])
    grf = proc.zero_swing(grf, contact_c)
    if not contact_c.any():
        raise GaitDataError(f"{rec.path}: {plate.name}: no loaded sample inside the chosen cycle")
    ground_y = float(np.median(cop[contact_c, 1]))
    # swing: the (irrelevant) centre of pressure runs linearly from toe-off to the next heel strike
    # so that it is finite and periodic
    s_st = window.t[contact_c]
    for k in range(2):
        xp = np.append(s_st, s_st[0] + window.period_s)
        fp = np.append(cop[contact_c, k], cop[contact_c, k][0])
        cop[~contact_c, k] = np.interp(window.t[~contact_c], xp, fp)
    cop[~contact_c, 1] = ground_y

    s = window.t
    if overground:
        belt = drift
        belt_method = "overground walk: mean progression speed of the hip over the cycle"
    else:
        belt = proc.belt_speed_from_foot(s, kin["toe"][:, 0], grf[:, 1])
        belt_method = "treadmill: mean backward velocity of the toe (MTP) markers over 25-75 % of stance"

    meta = {
        "description": f"One {args.side}-leg gait cycle imported by exo gait import from {rec.path.name}",
        "side": args.side,
        "lowpass_hz": args.lowpass_hz,
        "grf_lowpass_hz": args.grf_lowpass_hz,
        "sampling_hz": args.rate_hz,
        "trial_window_s": [round(window.start_s, 6), round(window.start_s + window.period_s, 6)],
        "trial_stride_s": round(stride, 6),
        "heel_strike_threshold_n": args.heel_strike_n,
        "events": f"heel strike at t = 0 from the plate; stride end from {event_source}",
        "periodic_blend": blend,
        "periodic_blend_fraction": args.blend_fraction,
        "frame": "overground walk moved into a treadmill frame" if overground else "treadmill",
        "progression_removed_m_s": round(drift, 6),
        "belt_speed_method": belt_method,
        "hip_method": args.hip_method,
        "axes": {"forward": _axis_name(fwd), "up": _axis_name(up)},
        "stance_fraction": round(proc.stance_fraction(grf[:, 1]), 4),
        "ground_height_m": round(ground_y, 6),
        "walking_speed_m_s": round(abs(drift) if overground else belt, 4),
    }
    if virtual:
        meta["virtual_markers"] = {
            "markers": sorted(virtual),
            "method": f"placed from {Path(args.osim).name}'s marker set by a rigid fit of each body's tracked markers",
        }
        if attached:
            meta["virtual_markers"]["attached"] = {
                "markers": dict(sorted(attached.items())),
                "method": "follow the named body: location in its frame = the trial mean of the marker's placement "
                "from its own body (exo_env.gait.virtual_markers.attach_to_body)",
            }
    for item in args.meta or []:
        key, _, value = item.partition("=")
        if not key or not _:
            raise GaitDataError(f"--meta {item!r}: expected KEY=VALUE")
        try:
            meta[key] = json.loads(value)
        except json.JSONDecodeError:
            meta[key] = value
    r6 = _round
    cycle = GaitCycle(
        name=args.name,
        t=s,
        hip=r6(kin["hip"]),
        knee=r6(kin["knee"]),
        ankle=r6(kin["ankle"]),
        toe=r6(kin["toe"]),
        grf=r6(grf),
        cop=r6(cop),
        belt_speed_m_s=round(float(belt), 4),
        subject_mass_kg=float(mass),
        source=args.source or f"{rec.path.name} (user recording)",
        license=args.license,
        meta=meta,
    )
    cycle.validate(where=f"{args.name} (imported from {rec.path})")
    template, template_mass, template_note = _template_leg(args.leg_template)
    foot = float(np.mean(np.linalg.norm(cycle.toe - cycle.ankle, axis=1)))
    shank = float(np.mean(np.linalg.norm(cycle.knee - cycle.ankle, axis=1)))
    leg = scaled_leg(template, template_mass, float(mass), foot, shank)
    notes = {
        "leg_template": template_note,
        "contacts": len(contacts),
        "marker_heel_strikes": len(marker_hs),
        "markers": chosen,
    }
    return ImportResult(cycle=cycle, leg=leg, notes=notes)


def _axis_name(v: np.ndarray) -> str:
    k = int(np.argmax(np.abs(v)))
    return ("+" if v[k] > 0 else "-") + "xyz"[k]


def _round(a: np.ndarray) -> np.ndarray:
    """Round to 0.01 mm / 0.01 N (keeps the CSV small; far below marker accuracy)."""
    return np.round(np.asarray(a, dtype=float), 5)


def _parse_marker_flag(text: str) -> tuple[str, str]:
    role, sep, names = text.partition("=")
    role = role.strip()
    if not sep or role not in FLAG_ROLES or not names.strip():
        raise GaitDataError(
            f"--marker {text!r}: expected ROLE=NAME[,NAME] with ROLE one of {', '.join(FLAG_ROLES)} "
            "(e.g. --marker knee=RKNE,RKNM)"
        )
    return role, names.strip()


def _parse_body_flag(text: str) -> tuple[str, str]:
    marker, sep, body = text.partition("=")
    if not sep or not marker.strip() or not body.strip() or "," in body:
        raise GaitDataError(f"--osim-body {text!r}: expected MARKER=BODY (one model marker, one body of the model)")
    return marker.strip(), body.strip()


def leg_yaml(result: ImportResult, args: argparse.Namespace) -> str:
    c = result.cycle
    lines = [
        f"# Foot and shank parameters of the subject of gait '{c.name}' ({c.subject_mass_kg:g} kg),",
        f"# scaled by exo gait import from the template leg {result.notes['leg_template']}:",
        "# masses x body-mass ratio; lengths = the cycle's mean toe-ankle and ankle-knee distances;",
        "# mass-centre offsets x length ratio; inertias x mass ratio x length ratio^2.",
    ]
    from exo_env.plant.contact_fit import yaml_float  # 6 significant digits, read back as floats by YAML

    lines += [f"{k}: {yaml_float(v, digits=6)}" for k, v in result.leg.items()]
    return "\n".join(lines) + "\n"


def _fit_weights(args: argparse.Namespace):
    """The contact fit's weights: exo fit-grf's defaults, F_y's replaced by ``--weight-force-y``."""
    from exo_env.plant.contact_fit import FitWeights

    base = FitWeights()
    w = getattr(args, "weight_force_y", None)
    if w is None:
        return base
    if not (math.isfinite(w) and w > 0):
        raise GaitDataError(f"--weight-force-y must be a finite weight > 0, got {w!r}")
    return dataclasses.replace(base, force_y=float(w))


def _fit_command(args: argparse.Namespace, name: str, roll_over: bool) -> str:
    """The ``exo fit-grf`` command of the import's fit (for the sidecar's record): the default
    command plus the options the import was given that differ from exo fit-grf's defaults."""
    from exo_env.plant.contact_fit import fit_options

    options = fit_options(
        toe_after_heel=roll_over,
        weights=_fit_weights(args),
        max_stiffness_y_n_m=args.max_stiffness_y,
        maxiter=args.fit_maxiter,
        seed=args.seed,
    )
    return " ".join(["exo fit-grf --gait", f"{name}.csv", *options, "--out", f"{name}_contact.yaml"])


def write_result(result: ImportResult, args: argparse.Namespace) -> dict[str, Any]:
    """Write NAME.csv/.json, NAME_leg.yaml and (unless --no-fit) NAME_contact.yaml; returns the
    fit summary (empty without a fit)."""
    from exo_env.plant.contact_fit import (
        fit_contact_model,
        fit_record,
        write_contact_config,
    )
    from exo_env.plant.leg import LegParams

    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    name = args.name
    leg_path = out / f"{name}_leg.yaml"
    leg_path.write_text(leg_yaml(result, args))
    meta = dict(result.cycle.meta)
    meta["leg_params"] = leg_path.name
    summary: dict[str, Any] = {}
    roll_over = getattr(args, "toe_contact", "after-heel") == "after-heel"
    if not args.no_fit:
        cycle = dataclasses.replace(result.cycle, meta=meta)
        try:
            params, report = fit_contact_model(
                cycle,
                LegParams.load(leg_path),
                source=name,
                leg=leg_path.stem,
                seed=args.seed,
                maxiter=args.fit_maxiter,
                toe_after_heel=roll_over,
                weights=_fit_weights(args),
                max_stiffness_y_n_m=args.max_stiffness_y,
            )
        except ValueError:
            leg_path.unlink()  # nothing half-written is left behind
            raise
        contact_path = write_contact_config(params, report, out / f"{name}_contact.yaml")
        meta["contact_params"] = contact_path.name
        summary = fit_record(report, _fit_command(args, name, roll_over))
        meta["contact_fit"] = summary
    cycle = dataclasses.replace(result.cycle, meta=meta)
    path = cycle.to_csv(out / f"{name}.csv")
    load_gait(path)  # exactly what exo gait check reads
    return summary


def marker_help() -> str:
    """The ``--help`` text on marker names: the recognised schemes (right side) and examples."""
    lines = [
        "markers: each role's markers are found by name in these schemes (right side shown; L for the left; a",
        "subject prefix 'Name:' and letter case are ignored); spellings of two markers (averaged: lateral + medial,",
        "metatarsal heads 1 + 5) are tried before one lateral marker; the import prints the markers it chose:",
    ]
    for scheme, roles in MARKER_SCHEMES.items():
        lines.append(f"  {scheme}:")
        for role in MARKER_ROLES:
            spellings = " | ".join(s.replace("{S}", "R").replace(",", "+") for s in roles[role])
            lines.append(f"    {role:<6} {spellings}")
    lines += [
        "other names: --marker ROLE=NAME[,NAME] for each role the schemes miss, e.g. a set with lateral markers only:",
        "  exo gait import --c3d walk.c3d --name walker --marker knee=RLKN --marker ankle=RLMA --marker toe=RMH2",
        "  exo gait import --trc walk.trc --mot walk_grf.mot --mass 70 --name walker --marker psis_r=S1 "
        "--marker psis_l=S1",
    ]
    return "\n".join(lines)


def add_arguments(p: argparse.ArgumentParser) -> None:
    from exo_env.plant.contact_fit import (
        DEFAULT_MAXITER,
        DEFAULT_SEED,
        DEFAULT_TOE_CONTACT,
        ROLL_OVER_MAX_STIFFNESS_Y_N_M,
        FitWeights,
        add_toe_contact_argument,
    )

    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.epilog = marker_help()

    src = p.add_argument_group("input")
    src.add_argument("--c3d", help="marker + force-plate recording (.c3d, read with ezc3d)")
    src.add_argument("--trc", help="OpenSim marker file (.trc), with --mot")
    src.add_argument("--mot", help="OpenSim external-loads file (.mot) with <prefix>vx..pz force columns")
    src.add_argument(
        "--osim",
        help="OpenSim model (.osim) of the subject: markers of its marker set missing from the recording "
        "(e.g. epicondyles, malleoli of the static trial) are placed from the tracked markers on the same body",
    )
    src.add_argument(
        "--osim-body",
        action="append",
        metavar="MARKER=BODY",
        help="with --osim: make a model marker follow another body of the model (its location in that body's "
        "frame calibrated as the trial mean), e.g. the femoral epicondyles the tibia, so that the knee keeps a "
        "constant distance to the malleoli (the plant's rigid shank)",
    )
    p.add_argument("--name", required=True, help="name of the gait cycle (files NAME.csv, NAME.json, ...)")
    p.add_argument("--out-dir", default=".", help="folder to write into (default: current folder)")
    p.add_argument("--mass", type=float, default=None, help="subject mass, kg (default: stated in the c3d)")
    p.add_argument("--side", choices=["right", "left"], default="right", help="leg to import (default right)")
    p.add_argument(
        "--marker",
        action="append",
        metavar="ROLE=NAME[,NAME]",
        help=f"the recording's marker(s) of a role, averaged if several; ROLE one of {', '.join(FLAG_ROLES)} "
        "(knee, ankle, toe, heel, hip: the --side leg; asis_r/l, psis_r/l: the pelvis of the Harrington hip). "
        "Repeatable; overrides the recognised schemes (below) for that role",
    )
    p.add_argument("--hip-method", choices=["harrington", "markers"], default="harrington")
    p.add_argument("--up", default="auto", help="laboratory vertical axis, e.g. +z (default auto)")
    p.add_argument("--forward", default="auto", help="laboratory walking axis, e.g. -x (default auto)")
    p.add_argument("--frame", choices=["auto", "overground", "treadmill"], default="auto")
    p.add_argument(
        "--events",
        choices=["auto", "plates", "file", "markers"],
        default="auto",
        help="heel strikes: auto = plate onsets, else the file's EVENT foot strikes, else markers",
    )
    p.add_argument("--cycle", default="auto", help="'auto' (first complete plate stride) or its index N")
    p.add_argument("--rate-hz", type=float, default=proc.DEFAULT_RATE_HZ, help="cycle sampling rate (200)")
    p.add_argument("--lowpass-hz", type=float, default=proc.KINEMATICS_LOWPASS_HZ, help="marker low-pass (6)")
    p.add_argument("--grf-lowpass-hz", type=float, default=proc.GRF_LOWPASS_HZ, help="force low-pass (20)")
    p.add_argument("--heel-strike-n", type=float, default=proc.HEEL_STRIKE_THRESHOLD_N, help="contact threshold (20 N)")
    p.add_argument("--blend", choices=["auto", "previous", "next"], default="auto")
    p.add_argument("--blend-fraction", type=float, default=proc.BLEND_FRACTION, help="blend zone (0.1 of the period)")
    p.add_argument("--leg-template", default="opensim_subject01", help="shipped gait whose leg is scaled")
    p.add_argument("--source", default=None, help="provenance text for the sidecar")
    p.add_argument("--license", default="unspecified (user recording)", help="licence text for the sidecar")
    p.add_argument("--meta", action="append", metavar="KEY=VALUE", help="extra sidecar entry (JSON value or text)")
    p.add_argument("--no-fit", action="store_true", help="skip the contact-model fit")
    p.add_argument(
        "--max-stiffness-y",
        type=float,
        default=ROLL_OVER_MAX_STIFFNESS_Y_N_M,
        metavar="N_PER_M",
        help="upper bound [N/m] of the fitted vertical contact stiffnesses (exo fit-grf --max-stiffness-y; default "
        f"{ROLL_OVER_MAX_STIFFNESS_Y_N_M:g}, the heel pad's; inf: no bound)",
    )
    p.add_argument(
        "--weight-force-y",
        type=float,
        default=None,
        help="weight of the vertical force residual in the contact fit (exo fit-grf --weight-force-y; default "
        f"{FitWeights.force_y:g}, exo fit-grf's)",
    )
    p.add_argument(
        "--fit-maxiter", type=int, default=DEFAULT_MAXITER, help="differential-evolution generations of the fit"
    )
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help="seed of the contact fit")
    add_toe_contact_argument(p, default=DEFAULT_TOE_CONTACT, note="the fit is exo fit-grf's with its default options")


def run(args: argparse.Namespace) -> int:
    from exo_env.params import ConfigError

    try:
        if bool(args.c3d) == bool(args.trc):
            raise GaitDataError("give either --c3d FILE or --trc FILE --mot FILE")
        if args.trc and not args.mot:
            raise GaitDataError(f"{args.trc}: --trc needs --mot (the force file)")
        rec = read_c3d(args.c3d) if args.c3d else read_trc_mot(args.trc, args.mot)
        result = import_recording(rec, args, report=print)
        summary = write_result(result, args)
    except (GaitDataError, ConfigError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    c = result.cycle
    ang = np.degrees(c.segment_angles()["psi"])
    print(
        f"ok: {c.name}: {c.n_samples} samples, period {c.period_s:.3f} s, belt {c.belt_speed_m_s:.3f} m/s, "
        f"{c.subject_mass_kg:g} kg, knee {ang.min():.0f}-{ang.max():.0f} deg, blend {c.meta['periodic_blend']}, "
        f"written to {Path(args.out_dir) / (c.name + '.csv')}"
    )
    if summary:
        print(
            f"contact fit: e_MGRF,rms {summary['e_mgrf_rms_nm']:.2f} N·m, F_y error {summary['e_fy_percent']:.1f} %, "
            f"F_x error {summary['e_fx_percent']:.1f} % of the data's rms, vertical impulse "
            f"{summary['e_impulse_percent']:+.1f} % of the data's"
        )
    return 0
