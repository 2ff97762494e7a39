"""Taichi kernels. This package is the only place in gearti that imports taichi.

``init()`` starts Taichi once per process, float64, on the backend named
by ``$GEARTI_ARCH`` (``cpu``, the default, or ``cuda`` where a GPU is
present). The kernels are composed in :mod:`gearti.kernels.builder` from
shared pieces: :mod:`~gearti.kernels.ensemble` (one member per thread),
:mod:`~gearti.kernels.lanes` (members of a parameter point in SIMD lanes),
:mod:`~gearti.kernels.basins` (early-stopping basin members).
"""
from __future__ import annotations

import os
import types
import warnings

_STARTED = False


ARCHES = ("cpu", "cuda")


def arch_name() -> str:
    """The backend chosen by ``$GEARTI_ARCH``: ``cpu`` (default) or ``cuda``.

    Every gearti kernel runs on it, in float64. A value outside the list is
    refused with the valid ones named."""
    v = os.environ.get("GEARTI_ARCH", "cpu").strip().lower() or "cpu"
    if v not in ARCHES:
        raise ValueError(f"GEARTI_ARCH = {v!r}; valid values: {', '.join(ARCHES)}")
    return v


def init(num_threads: int | None = None, **taichi_options):
    """Initialise Taichi once (backend from ``$GEARTI_ARCH``, float64;
    ``$GEARTI_THREADS`` CPU threads). Idempotent.

    ``taichi_options``: further ``ti.init`` options for the first start (for
    example ``print_kernel_asm=True, offline_cache=False``, as
    ``benchmarks/lane_asm.py`` does); refused once Taichi has started."""
    global _STARTED
    import taichi as ti

    if _STARTED and taichi_options:
        raise RuntimeError(f"gearti.kernels.init: Taichi has already started; options {sorted(taichi_options)} "
                           "apply only to the first start (call init with them before any kernel runs)")
    if not _STARTED:
        name = arch_name()
        kw = dict(arch=getattr(ti, name), default_fp=ti.f64, default_ip=ti.i32, log_level=ti.WARN,
                  offline_cache=os.environ.get("GEARTI_TI_CACHE", "1") == "1",
                  # Taichi's default cap (100 MB, least recently used files cleaned beyond it) is
                  # reached by gearti's kernels of one test suite; 1 GiB keeps every model's
                  offline_cache_max_size_of_files=1 << 30)
        n = num_threads or int(os.environ.get("GEARTI_THREADS", "0") or 0)
        if n and name == "cpu":
            kw["cpu_max_num_threads"] = n
        kw.update(taichi_options)
        ti.init(**kw)
        if name != "cpu" and ti.lang.impl.current_cfg().arch != getattr(ti, name):
            raise RuntimeError(f"GEARTI_ARCH = {name!r}, but Taichi could not start that backend on this machine "
                               f"(it fell back to {ti.lang.impl.current_cfg().arch}); unset GEARTI_ARCH for the CPU")
        from . import _fastpos
        _fastpos.install()  # Taichi's position messages formatted once each (compile time)
        _STARTED = True
    return ti


def ti_ops():
    """The ``ops`` namespace bound to Taichi (see :mod:`gearti.ops`)."""
    import taichi as ti
    from taichi.lang.impl import expr_init

    # model functions are plain Python called at kernel-trace time; they only
    # build expressions, which is what this warning is about
    warnings.filterwarnings("ignore", message=".*Calling non-taichi function.*")
    return types.SimpleNamespace(
        name="taichi", where=ti.select, cos=ti.cos, sin=ti.sin, exp=ti.exp, sqrt=ti.sqrt,
        abs=ti.abs, tanh=ti.tanh, sign=lambda v: ti.select(v > 0, 1.0, ti.select(v < 0, -1.0, 0.0)),
        minimum=ti.min, maximum=ti.max,
        # materialise a value as a kernel-local variable: model code that
        # reuses an intermediate (recurrences) must not grow expression trees
        let=expr_init,
    )
