"""Event-located RK4 ensemble kernel (Taichi, CPU, float64), one member per thread.

One kernel per (model, scheme) is built from the pieces of
:mod:`gearti.kernels.builder` and cached. It runs one member per loop
iteration, parallel over members: fixed-step RK4 on the half-step term
table, the Bezier-hull no-crossing test per step (the end-of-step field
``f(x1)`` is reused as the next step's first stage, first-same-as-last, so
event location costs one comparison block per step when nothing crosses),
and the builder's crossing path in the rare steps the test cannot clear
(cubic-Hermite root with interior-extremum check, Newton on the true
sub-step, restart at the crossing, ``on_cross`` resets, saltation of the
tangents). :func:`run_ensemble` hands large ensembles with several members
per parameter point to the lane kernel (:mod:`gearti.kernels.lanes`).

The period counts (``transient``, ``record``) are runtime arguments of the
kernel, so one compiled kernel serves every count (continuation evaluates
n-period maps for many n). With ``monodromies=True`` the kernel keeps the
monodromy of every recorded period (``monodromy_periods``, (nmem, record,
n, n)): an n-period map and its monodromy ``M_n ... M_1`` from one call.
"""


import math
from functools import lru_cache

import numpy as np

from .builder import compile_light, finish, light_compile, outputs, pieces, prepare, step_maps, tabulate_terms, use_direct_terms

__all__ = ["run_ensemble", "tabulate_terms"]


@lru_cache(maxsize=None)
def _build(model, N, ntan, locate, max_events, diverge_at, exact=False, direct=False, mono_all=False, affine=False,
           light=False):
    """The kernel for ``N`` steps per period; the transient and recorded
    periods are run-time arguments, so one compile serves every count (as
    compile-time constants the suite compiled ~40 spur000 variants that
    differed only in them, 4-6 s each cold; results are the same to the bit
    for spur000 and seeds 003/002, to rounding, 4e-15, for bearing004).
    ``mono_all``: the monodromy of every recorded period into ``mono``
    (nmem, record, n, n), else the last period's into ``mono`` (nmem, n, n).
    ``affine``: smooth steps from the table ``aff`` of :func:`affine_tables`.
    ``light``: the kernel compiled light (:func:`compile_light`), a kernel of its own."""
    pc = pieces(model, N, ntan, max_events, exact, direct)
    ti = pc.ti
    ns, nsf, npar = pc.ns, pc.nsf, pc.npar
    ds = model.display_state
    nd = ti.types.ndarray()
    S = ti.static

    @ti.func
    def end_of_period(Y, lv, mono: ti.template(), mbr, rec):
        """Tangent bookkeeping at a period end: log growth, renormalised
        tangent, this period's monodromy (ntan == ns)."""
        nrm = 1.0
        if S(ntan == ns and pc.deferred):
            # many columns: runtime loops over the matrix (the same sums in the same order as
            # Y @ lv; unrolled, these copies were a sixth of planetary001p's full-tangent kernel)
            lw = lv
            for i in range(ns):
                a = 0.0
                for jj in range(ns):
                    a += Y[i, jj] * lv[jj]
                lw[i] = a
            nrm = lw.norm()
            lv = lw / nrm
            if S(mono_all):
                if rec >= 0:
                    for i, jj in ti.ndrange(ns, ns):
                        mono[mbr, rec, i, jj] = Y[i, jj]
            else:
                for i, jj in ti.ndrange(ns, ns):
                    mono[mbr, i, jj] = Y[i, jj]
        elif S(ntan == ns):
            lv = Y @ lv
            nrm = lv.norm()
            lv = lv / nrm
            if S(mono_all):
                if rec >= 0:
                    for i, jj in S(ti.ndrange(ns, ns)):
                        mono[mbr, rec, i, jj] = Y[i, jj]
            else:
                for i, jj in S(ti.ndrange(ns, ns)):
                    mono[mbr, i, jj] = Y[i, jj]
        elif S(ntan > 0):
            n2 = 0.0
            for i in S(range(ns)):
                n2 += Y[i, 0] * Y[i, 0]
            nrm = ti.sqrt(n2)
            for i in S(range(ns)):
                Y[i, 0] = Y[i, 0] / nrm
        return Y, lv, ti.log(nrm)

    @ti.kernel
    def run(P: nd, tab: nd, Hs: nd, pt: nd, x0: nd, s0: nd, strobe: nd, cross: nd, xmin: nd, xmax: nd,
            flag: nd, lle: nd, xf: nd, sf: nd, mono: nd, aff: nd, ntr: ti.i32, M: ti.i32):
        for mbr in range(pt.shape[0]):
            q = pt[mbr]
            p = ti.Vector([P[q, i] for i in S(range(npar))], dt=ti.f64)
            h = Hs[q]
            x = ti.Vector([x0[mbr, i] for i in S(range(ns))], dt=ti.f64)
            side = ti.Vector([s0[mbr, k] for k in S(range(max(nsf, 1)))], dt=ti.f64)
            Y = ti.Matrix([[1.0 if i == j else 0.0 for j in S(range(pc.nY))] for i in S(range(ns))], dt=ti.f64)
            fl = 0
            lo = math.inf
            hi = -math.inf
            lsum = 0.0
            k1 = pc.frhs(x, pc.row(tab, q, 0), side, p)
            lv = ti.Vector([1.0 if i == 0 else 0.0 for i in S(range(ns))], dt=ti.f64)
            for per in range(ntr + M):
                if fl == 0:
                    rec = per - ntr
                    if S(ntan == ns and pc.deferred):
                        for i, jj in ti.ndrange(ns, ns):
                            Y[i, jj] = ti.select(i == jj, 1.0, 0.0)
                    elif S(ntan == ns):
                        Y = ti.Matrix.identity(ti.f64, ns)
                    for j in range(N):
                        if fl == 0:
                            if S(locate or nsf == 0):
                                x, k1, Y, side, fl = pc.step_member(x, k1, Y, side, p, tab, q, j, h, cross, mbr, rec,
                                                                          aff, affine)
                            else:
                                x, Y, side = pc.plain_step(x, Y, side, p, tab, q, j, h, cross, mbr, rec)
                            fl = pc.health(x, fl, diverge_at)
                            if rec >= 0:
                                xd = x[ds]  # compare-select: min/max without NaN ordering
                                lo = ti.select(xd < lo, xd, lo)
                                hi = ti.select(xd > hi, xd, hi)
                    if fl == 0:
                        if S(ntan > 0):
                            Y, lv, lg = end_of_period(Y, lv, mono, mbr, rec)
                            if rec >= 0:
                                lsum += lg
                        if rec >= 0:
                            for i in S(range(ns)):
                                strobe[mbr, rec, i] = x[i]
            flag[mbr] = fl
            xmin[mbr] = lo
            xmax[mbr] = hi
            lle[mbr] = lsum / (M * h * N) if fl == 0 else ti.math.nan
            for i in S(range(ns)):
                xf[mbr, i] = x[i]
            for k in S(range(nsf)):
                sf[mbr, k] = side[k]

    return run


LANES_AUTO_MIN_PER_POINT = 8
LANES_AUTO_MIN_STEPS = 2e9


def run_ensemble(model, P: np.ndarray, x0: np.ndarray, scheme, point_index: np.ndarray | None = None,
                 side0: np.ndarray | None = None, lanes="auto", monodromies: bool = False, affine="auto",
                 light: bool | None = None) -> dict:
    """Integrate an ensemble with the Taichi kernel.

    P: (npts, n_params) packed parameters; x0: (nmem, n_state) initial
    states; point_index: (nmem,) index into P for each member (default: one
    member per point). Returns a dict of numpy arrays: ``strobe`` (nmem,
    record, n_state), ``crossings`` (nmem, record, n_surfaces, 2), ``xmin``,
    ``xmax``, ``flag``, ``lle`` (if scheme.tangent), ``monodromy`` (if
    scheme.tangent == n_state), ``x_final``, ``side_final``.

    lanes: "auto" hands large event-located ensembles with at least 8
    members per parameter point (and 2e9 member-steps, enough to repay its
    20-30 s first compile) to the lane-vectorised kernel
    :func:`gearti.kernels.lanes.run_ensemble_lanes` (same results to
    rounding, ~3x faster); an int forces that lane count, 0/False disables.

    monodromies: also return ``monodromy_periods`` (nmem, record, n_state,
    n_state), the monodromy of each recorded period (the tangent matrix is
    reset at every period start; the monodromy over periods a..b is the
    product ``M_b ... M_a``); needs ``scheme.tangent == n_state``, runs on
    this kernel (not the lane kernel).

    affine: ``"auto"`` takes the smooth steps of a piecewise-affine model
    (``affine_state``) from its step maps (:func:`gearti.kernels.builder.use_affine`:
    RK4's results to rounding, one matrix-vector product a step); ``False``
    runs the four RK4 stages; ``True`` requires the maps.

    light: compile the kernel light (Taichi's whole-kernel passes off: a
    fraction of the compile time, up to 16 % slower to run) or full; None:
    by ``$GEARTI_COMPILE`` or this run's size
    (:func:`gearti.kernels.builder.compile_light`). Not for the lane kernel.
    """
    P, x0, point_index, side0, ntan = prepare(model, P, x0, scheme, point_index, side0)
    nmem = x0.shape[0]
    if monodromies and ntan != model.n_state:
        raise ValueError(f"monodromies=True needs scheme.tangent = n_state = {model.n_state}, got {ntan}")
    if lanes and scheme.locate and nmem and not monodromies:
        L = lanes
        if lanes == "auto":
            per_point = nmem / max(len(np.unique(point_index)), 1)
            steps = nmem * scheme.steps_per_period * (scheme.transient + scheme.record)
            L = 8 if (per_point >= LANES_AUTO_MIN_PER_POINT and steps >= LANES_AUTO_MIN_STEPS) else 0
        if L:
            from .lanes import run_ensemble_lanes

            return run_ensemble_lanes(model, P, x0, scheme, point_index, side0, lanes=int(L), affine=affine)
    N, M = scheme.steps_per_period, scheme.record
    tab, H = tabulate_terms(model, P, N)
    aff_on, aff = step_maps(model, P, tab, H, N, nmem, scheme.locate, affine=affine)
    light = compile_light(model, nmem * N * (scheme.transient + M), light)
    k = _build(model, N, ntan, bool(scheme.locate), scheme.max_events, float(scheme.diverge_at),
               False, use_direct_terms(model, P, N, tab, H), bool(monodromies), aff_on, light)
    nsf = model.n_surfaces
    out = outputs(model, nmem, scheme, ntan)
    mono = np.zeros((nmem, M, model.n_state, model.n_state)) if monodromies else out["monodromy"]
    if nmem:
        with light_compile(model, light=light):
            k(P, tab, H, point_index, x0, side0 if nsf else np.zeros((nmem, 1)), out["strobe"], out["crossings"],
              out["xmin"], out["xmax"], out["flag"], out["lle"], out["x_final"], out["side_final"], mono, aff,
              int(scheme.transient), int(M))
    if monodromies:
        out["monodromy_periods"] = mono
        if nmem:
            out["monodromy"] = mono[:, -1].copy()  # the last period's, as without monodromies
    return finish(model, out, ntan)
