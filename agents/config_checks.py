"""Checks of one configuration value each, shared by the training configurations (PPO, its
learning from demonstrations, the MedSwing agents): a value of the wrong kind or out of range
raises ``ValueError`` naming where it is (the file, the section and the key)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any


def check_int(where: str, v: Any, lo: int) -> int:
    """``v`` if it is an integer (not a bool) >= ``lo``; else ``ValueError`` naming ``where``."""
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise ValueError(f"{where} must be an integer >= {lo}, got {v!r}")
    return v


def check_number(where: str, v: Any, lo: float, hi: float, lo_open: bool = False, hi_open: bool = False) -> float:
    """``v`` as a float if it is a finite number in [lo, hi] (ends open as asked); else
    ``ValueError`` naming ``where``."""
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    if not ok or not (lo < v if lo_open else lo <= v) or not (v < hi if hi_open else v <= hi):
        raise ValueError(
            f"{where} must be a number in {'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}, got {v!r}"
        )
    return float(v)


def check_section(where: str, raw: Any, valid: set[str]) -> dict[str, Any]:
    """``raw`` as a dict (None: empty) whose keys are all in ``valid``; else ``ValueError`` naming ``where``."""
    if raw is None:
        return {}
    if not isinstance(raw, Mapping):
        raise ValueError(f"{where} must be a mapping, got {type(raw).__name__}")
    unknown = sorted(set(map(str, raw)) - valid)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; valid keys: {sorted(valid)}")
    return dict(raw)
