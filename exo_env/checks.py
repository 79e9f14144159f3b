"""Checks of scalar arguments shared by the environment, its parameter groups and the tools.

One rule for every numeric argument: Python and NumPy real numbers are accepted alike
(``np.float32`` wherever ``float`` is), booleans, strings, complex numbers and ``None`` never
are, and the value must be finite and inside its physical range. Integer arguments take
``int`` or ``np.integer`` only (``2.0`` is rejected like ``3.0``: a count is not a measurement).
Errors name the argument.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np


def is_real(value: Any) -> bool:
    """True for a real number (int, float, NumPy integer or floating scalar), not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def is_integer(value: Any) -> bool:
    """True for an integer (int or NumPy integer scalar), not a bool."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def real_in(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    unit: str = "",
) -> float:
    """``value`` as a float if it is a finite real number in [low, high] (or (low, high]);
    otherwise ``ValueError`` naming ``name``, the range and the value."""
    lo_br = "(" if low_open else "["
    units = f" {unit}" if unit else ""
    if not is_real(value) or not math.isfinite(float(value)):
        raise ValueError(f"{name} must be a finite number in {lo_br}{low:g}, {high:g}]{units}, got {value!r}")
    x = float(value)
    if x < low or (low_open and x == low) or x > high:
        raise ValueError(f"{name} must lie in {lo_br}{low:g}, {high:g}]{units}, got {value!r}")
    return x


def integer_in(name: str, value: Any, low: int, high: int, reason: str = "") -> int:
    """``value`` as an int if it is an integer in [low, high]; otherwise ``ValueError`` naming
    ``name`` (and ``reason`` for the bounds, when given)."""
    if not is_integer(value) or not low <= int(value) <= high:
        why = f" ({reason})" if reason else ""
        raise ValueError(f"{name} must be an integer in [{low}, {high}]{why}, got {value!r}")
    return int(value)
