"""The shipped gait library and its train / validation / test split by subject.

Each shipped cycle's sidecar states its ``subject``, ``sex``, ``speed_condition`` and ``split``
(``train``, ``validation`` or ``test``); all cycles of one subject are in the same split, so a
controller trained on ``train`` and tuned or selected on ``validation`` is evaluated on people
it has not seen (docs/PROTOCOL.md). ``exo gait list`` prints the table; :func:`gaits_in_split`
feeds ``exo compare --gaits train|validation|test|all``.
"""

from __future__ import annotations

import dataclasses

from exo_env.gait.cycle import GaitDataError, list_shipped_gaits, load_sidecar

SPLITS = ("train", "validation", "test")


@dataclasses.dataclass(frozen=True)
class LibraryEntry:
    name: str
    subject: str
    sex: str
    mass_kg: float
    speed_m_s: float
    condition: str
    source: str
    licence: str
    split: str
    fit: dict  # the contact fit's errors stored by exo gait import (empty if none)


def _short(text: str, n: int) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= n else text[: n - 1] + "…"


def library_entries() -> list[LibraryEntry]:
    """One entry per shipped cycle (sidecar values; '-' where a key is absent). Only the
    sidecars are read (checked as :func:`~exo_env.gait.load_gait` checks them), not the cycles'
    CSVs: ``exo gait check`` validates those."""
    out = []
    for name in list_shipped_gaits():
        m = load_sidecar(name)
        split = m.get("split", "-")
        if split not in (*SPLITS, "-"):
            raise GaitDataError(f"{name}.json: 'split' must be one of {', '.join(SPLITS)}, got {split!r}")
        out.append(
            LibraryEntry(
                name=name,
                subject=str(m.get("subject", "-")),
                sex=str(m.get("sex", "-")),
                mass_kg=float(m["subject_mass_kg"]),
                speed_m_s=float(m.get("walking_speed_m_s", m["belt_speed_m_s"])),
                condition=str(m.get("speed_condition", "-")),
                source=str(m.get("source_short", m["source"])),
                licence=str(m.get("license_short", m["license"])),
                split=split,
                fit=dict(m.get("contact_fit", {})),
            )
        )
    return out


def gaits_in_split(split: str) -> list[str]:
    """Names of the shipped cycles in ``split`` ('train', 'validation', 'test' or 'all')."""
    entries = library_entries()
    if split == "all":
        return [e.name for e in entries]
    if split not in SPLITS:
        raise ValueError(f"split must be one of {', '.join(SPLITS)} or 'all', got {split!r}")
    names = [e.name for e in entries if e.split == split]
    if not names:
        raise ValueError(f"no shipped gait cycle is in the '{split}' split")
    return names


GAIT_SETS = {split: (lambda split=split: gaits_in_split(split)) for split in SPLITS}


def check_split(entries: list[LibraryEntry]) -> None:
    """Every subject in exactly one split (raises ``GaitDataError`` naming the subject)."""
    seen: dict[str, str] = {}
    for e in entries:
        if e.subject in seen and seen[e.subject] != e.split:
            raise GaitDataError(f"subject {e.subject} is in both '{seen[e.subject]}' and '{e.split}' ({e.name})")
        seen[e.subject] = e.split


def format_table(entries: list[LibraryEntry]) -> str:
    """The library as a Markdown table: subject, sex, mass, speed, split, provenance and the
    contact fit's errors (e_MGRF,rms in N·m; F_y and F_x rms errors in % of the data's rms; the
    vertical impulse per cycle, model minus data, in % of the data's)."""
    check_split(entries)
    lines = [
        "| name | subject | sex | mass kg | speed m/s | condition | split | e_MGRF N·m | F_y % | F_x % "
        "| impulse % | source | licence |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    def fit(e: LibraryEntry, key: str, fmt: str) -> str:
        return format(e.fit[key], fmt) if key in e.fit else "-"

    for e in entries:
        lines.append(
            f"| {e.name} | {e.subject} | {e.sex} | {e.mass_kg:.1f} | {e.speed_m_s:.2f} | {e.condition} | {e.split} | "
            f"{fit(e, 'e_mgrf_rms_nm', '.2f')} | {fit(e, 'e_fy_percent', '.0f')} | {fit(e, 'e_fx_percent', '.0f')} | "
            f"{fit(e, 'e_impulse_percent', '+.1f')} | "
            f"{_short(e.source, 32)} | {_short(e.licence, 16)} |"
        )
    counts = ", ".join(f"{sum(e.split == split for e in entries)} {split}" for split in SPLITS)
    subjects = {e.subject for e in entries}
    lines.append("")
    lines.append(f"{len(entries)} cycles of {len(subjects)} subjects: {counts}")
    return "\n".join(lines)
