"""Compilation options shared by the plant's compiled functions."""

from __future__ import annotations

import numba

#: For the functions of the hot loop that create no arrays (views of their arguments are
#: fine): compiled without numba's reference-counting runtime. With it, a call of a function
#: that keeps an array argument alive across a loop pays an atomic increment and decrement
#: per array argument, which made up about half of a plant step's time.
hot_njit = numba.njit(cache=True, error_model="numpy", _nrt=False)
