"""Compilation options shared by the plant's compiled functions, and the direct entry point
the environments call them through."""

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


def entry_point(dispatcher, args: tuple):
    """The compiled function of ``dispatcher`` for exactly these argument types, callable
    without numba's per-call type resolution (which costs a tenth of a step). Falls back to the
    dispatcher if it cannot be found. The caller guarantees the argument types stay the same."""
    sig = tuple(numba.typeof(a) for a in args)
    if sig not in dispatcher.overloads:
        dispatcher.compile(sig)
    cres = dispatcher.overloads.get(sig)
    return cres.entry_point if cres is not None else dispatcher
