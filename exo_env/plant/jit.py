"""Compilation options shared by the plant's compiled functions."""

from __future__ import annotations

import numba

#: For the functions of the hot loop: compiled without numba's reference-counting runtime
#: (NRT). With it, every call of a function that keeps an array argument alive across a loop
#: pays an atomic increment and decrement per array argument, which made up about half of a
#: plant step's time (``docs/BENCHMARKS.md``). Such a function must not create arrays: no
#: ``np.empty``/``np.zeros``, no slice assignment ``a[:] = b`` (it may allocate; write a loop),
#: no array-valued expressions; views of its arguments (``S[i:j]``, ``W[k]``) are fine. Work
#: arrays come from the caller (``env_kernel.work_size``, ``kernel.step_scratch_size``).
#: Numba refuses to compile a violation ("NRT required but not enabled").
hot_njit = numba.njit(cache=True, error_model="numpy", _nrt=False)
