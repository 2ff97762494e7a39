"""Best-effort control of the OpenBLAS thread count of the numpy/scipy wheels (ctypes).

The dense EHL Jacobian LU (1000-2000 unknowns) ran up to 10x slower with threaded OpenBLAS
on 2 cores shared with other jobs than with one thread; the test suite and the benchmark
use :func:`blas_threads` (the solver itself never changes thread settings).
"""
from __future__ import annotations

import contextlib
import ctypes

__all__ = ["blas_threads", "openblas_libraries"]

_SET = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads", "openblas_set_num_threads64_",
        "openblas_set_num_threads")
_GET = ("scipy_openblas_get_num_threads64_", "scipy_openblas_get_num_threads", "openblas_get_num_threads64_",
        "openblas_get_num_threads")


def openblas_libraries():
    """[(path, set_fn, get_fn)] for the OpenBLAS libraries loaded in this process (Linux)."""
    import numpy  # noqa: F401  (load the libraries)
    import scipy.linalg  # noqa: F401
    paths = set()
    try:
        with open("/proc/self/maps") as fh:
            for line in fh:
                path = line.split()[-1]
                if "openblas" in path.lower() and ".so" in path:
                    paths.add(path)
    except OSError:
        return []
    out = []
    for p in sorted(paths):
        try:
            lib = ctypes.CDLL(p)
        except OSError:
            continue
        s = next((getattr(lib, n) for n in _SET if hasattr(lib, n)), None)
        g = next((getattr(lib, n) for n in _GET if hasattr(lib, n)), None)
        if s is not None:
            out.append((p, s, g))
    return out


@contextlib.contextmanager
def blas_threads(n=1):
    """Temporarily set the OpenBLAS thread count to ``n`` (no-op where not found)."""
    libs = openblas_libraries()
    old = []
    for p, s, g in libs:
        prev = int(g()) if g is not None else None
        old.append((s, prev))
        s(ctypes.c_int(int(n)))
    try:
        yield len(libs)
    finally:
        for s, prev in old:
            if prev is not None:
                s(ctypes.c_int(prev))
