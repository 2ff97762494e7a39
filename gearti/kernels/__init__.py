"""Taichi kernels. This package is the only place in gearti that imports taichi.

``init()`` starts Taichi once per process (CPU, float64); the ensemble
integrator lives in :mod:`gearti.kernels.ensemble`.
"""
from __future__ import annotations

import os
import types
import warnings

_STARTED = False


def init(num_threads: int | None = None):
    """Initialise Taichi once (CPU backend, float64). Idempotent."""
    global _STARTED
    import taichi as ti

    if not _STARTED:
        kw = dict(arch=ti.cpu, default_fp=ti.f64, default_ip=ti.i32, log_level=ti.WARN,
                  offline_cache=os.environ.get("GEARTI_TI_CACHE", "1") == "1")
        n = num_threads or int(os.environ.get("GEARTI_THREADS", "0") or 0)
        if n:
            kw["cpu_max_num_threads"] = n
        ti.init(**kw)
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
