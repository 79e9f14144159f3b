"""Run small dense problems with one BLAS thread.

SLSQP's subproblem (scipy's bundled OpenBLAS/LAPACK) is tiny at the NMPC's ~57 variables; with
OpenBLAS's default thread pool on a busy machine each call waits for its worker threads, which
made a 10 ms solve take 0.4 s in our measurements. :func:`single_blas_thread` sets scipy's
OpenBLAS to one thread for the duration of a block and restores it; where the library or its
entry points are not found it does nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import os
from collections.abc import Iterator

_API: tuple | None = None
_SEARCHED = False


def _openblas_api() -> tuple | None:
    """(get, set) of scipy's bundled OpenBLAS thread count, or None."""
    global _API, _SEARCHED
    if _SEARCHED:
        return _API
    _SEARCHED = True
    import scipy

    libs = os.path.join(os.path.dirname(os.path.dirname(scipy.__file__)), "scipy.libs")
    for path in sorted(glob.glob(os.path.join(libs, "libscipy_openblas*.so*"))):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for prefix in ("scipy_openblas", "openblas"):
            get = getattr(lib, f"{prefix}_get_num_threads", None)
            put = getattr(lib, f"{prefix}_set_num_threads", None)
            if get is not None and put is not None:
                get.restype, put.argtypes = ctypes.c_int, [ctypes.c_int]
                _API = (get, put)
                return _API
    return None


@contextlib.contextmanager
def single_blas_thread() -> Iterator[None]:
    api = _openblas_api()
    if api is None:
        yield
        return
    get, put = api
    before = int(get())
    if before != 1:
        put(1)
    try:
        yield
    finally:
        if before != 1:
            put(before)
