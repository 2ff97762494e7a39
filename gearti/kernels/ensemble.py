"""Event-located RK4 ensemble kernel (Taichi, CPU, float64).

One kernel per (model, scheme) is built and cached. It runs one member per
loop iteration, parallel over members; the algorithm is the one described in
:mod:`gearti.integrate` (fixed-step RK4, cubic-Hermite crossing search with
interior-extremum check, Newton refinement on the true sub-step, restart of
the step at the crossing, ``on_cross`` resets and saltation of tangents).

Speed: the time-dependent terms (stiffness, forcing) are periodic in the
step index, so they are tabulated once per parameter point on the half-step
grid (``2N + 1`` rows) and read from the table on the hot path; ``cos`` is
only called inside a step that contains a crossing. The end-of-step field
``f(x1)`` that the crossing test needs is reused as the next step's first
stage (first-same-as-last), so event location costs one comparison block per
step when nothing crosses: the Bezier control points of the Hermite cubic
are all on the current side, which proves no crossing (convex hull).
"""


import math
from functools import lru_cache

import numpy as np
import taichi as ti

from . import init, ti_ops
from ..integrate import BISECT_ITERS, NEWTON_ITERS, THETA_MIN, FLAG_DIVERGED, FLAG_EVENTS, FLAG_NONFINITE
from ..ops import np_ops

__all__ = ["run_ensemble", "tabulate_terms"]


@ti.func
def hermite_critical_points(d0, m0, d1, m1):
    """Roots r1 <= r2 of the derivative of the Hermite cubic on [0, 1]
    (2.0 where there is none): the interior-extremum candidates of the
    crossing search (as in gearti.integrate.first_negative). Shared by the
    ensemble and lane kernels."""
    a = 6 * d0 + 3 * m0 - 6 * d1 + 3 * m1
    b = -6 * d0 - 4 * m0 + 6 * d1 - 2 * m1
    c = m0
    r1 = 2.0
    r2 = 2.0
    if ti.abs(a) > 1e-300:
        disc = b * b - 4 * a * c
        if disc >= 0:
            sq = ti.sqrt(disc)
            u = (-b - sq) / (2 * a)
            v = (-b + sq) / (2 * a)
            r1 = ti.min(u, v)
            r2 = ti.max(u, v)
    elif ti.abs(b) > 1e-300:
        r1 = -c / b
    return r1, r2


def tabulate_terms(model, P: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray]:
    """Terms on the half-step grid: (npts, 2N+1, n_terms) and the step (npts,)."""
    T = model.period_array(P)
    H = T / N
    t = (np.arange(2 * N + 1) * 0.5)[None, :] * H[:, None]
    plist = [P[:, i, None] for i in range(model.n_params)]
    cols = model.terms(np_ops, t, plist)
    tab = np.stack([np.broadcast_to(np.asarray(c, dtype=np.float64), t.shape) for c in cols], axis=-1)
    return np.ascontiguousarray(tab), np.ascontiguousarray(H)


@lru_cache(maxsize=None)
def _build(model, N, M, ntr, ntan, locate, max_events, diverge_at):
    ti = init()
    ops = ti_ops()
    ns, nsf, nt, npar = model.n_state, model.n_surfaces, model.n_terms, model.n_params
    ds = model.display_state
    nd = ti.types.ndarray()
    R_ = range  # noqa

    @ti.func
    def frhs(x, c, side, p):
        return ti.Vector(model.rhs(ops, [x[_i] for _i in ti.static(range(ns))], [c[_i] for _i in ti.static(range(nt))], [side[_i] for _i in ti.static(range(nsf))], [p[_i] for _i in ti.static(range(npar))]), dt=ti.f64)

    @ti.func
    def fjvp(x, y, c, side, p):
        return ti.Vector(model.jvp(ops, [x[_i] for _i in ti.static(range(ns))], [y[_i] for _i in ti.static(range(ns))], [c[_i] for _i in ti.static(range(nt))], [side[_i] for _i in ti.static(range(nsf))], [p[_i] for _i in ti.static(range(npar))]), dt=ti.f64)

    @ti.func
    def terms_at(t, p):
        return ti.Vector(model.terms(ops, t, [p[_i] for _i in ti.static(range(npar))]), dt=ti.f64)

    @ti.func
    def tangent_step(x, x2, x3, x4, Y, c0, ch, c1, side, p, h):
        Yn = Y
        for j in ti.static(range(ntan)):
            y = ti.Vector([Y[i, j] for i in ti.static(range(ns))], dt=ti.f64)
            l1 = fjvp(x, y, c0, side, p)
            l2 = fjvp(x2, y + 0.5 * h * l1, ch, side, p)
            l3 = fjvp(x3, y + 0.5 * h * l2, ch, side, p)
            l4 = fjvp(x4, y + h * l3, c1, side, p)
            yn = y + h / 6.0 * (l1 + 2.0 * l2 + 2.0 * l3 + l4)
            for i in ti.static(range(ns)):
                Yn[i, j] = yn[i]
        return Yn

    @ti.func
    def rk4(x, k1, Y, c0, ch, c1, side, p, h):
        x2 = x + 0.5 * h * k1
        k2 = frhs(x2, ch, side, p)
        x3 = x + 0.5 * h * k2
        k3 = frhs(x3, ch, side, p)
        x4 = x + h * k3
        k4 = frhs(x4, c1, side, p)
        xn = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        Yn = Y
        if ti.static(ntan > 0):
            Yn = tangent_step(x, x2, x3, x4, Y, c0, ch, c1, side, p, h)
        return xn, Yn

    @ti.func
    def herm(d0, m0, d1, m1, th):
        t2 = th * th
        t3 = t2 * th
        return (2 * t3 - 3 * t2 + 1) * d0 + (t3 - 2 * t2 + th) * m0 + (-2 * t3 + 3 * t2) * d1 + (t3 - t2) * m1

    @ti.func
    def bisect(d0, m0, d1, m1, lo0, hi0):
        lo, hi = lo0, hi0
        for _ in range(BISECT_ITERS):
            mid = 0.5 * (lo + hi)
            if herm(d0, m0, d1, m1, mid) < 0.0:
                hi = mid
            else:
                lo = mid
        return ti.max(0.5 * (lo + hi), THETA_MIN)

    @ti.func
    def first_negative(d0, m0, d1, m1):
        # same as gearti.integrate.first_negative
        r1, r2 = hermite_critical_points(d0, m0, d1, m1)
        res = 2.0
        lo = 0.0
        found = 0
        # candidates r1, r2 (if inside (THETA_MIN, 1)), then 1
        if r1 > THETA_MIN and r1 < 1.0:
            if herm(d0, m0, d1, m1, r1) < 0.0:
                res = bisect(d0, m0, d1, m1, lo, r1)
                found = 1
            else:
                lo = r1
        if found == 0 and r2 > THETA_MIN and r2 < 1.0:
            if herm(d0, m0, d1, m1, r2) < 0.0:
                res = bisect(d0, m0, d1, m1, lo, r2)
                found = 1
            else:
                lo = r2
        if found == 0 and d1 < 0.0:
            res = bisect(d0, m0, d1, m1, lo, 1.0)
        return res

    @ti.func
    def gk(k: ti.template(), x, p):
        return model.surface(ops, k, [x[_i] for _i in ti.static(range(ns))], [p[_i] for _i in ti.static(range(npar))])

    @ti.func
    def rk(k: ti.template(), x, f, p):
        return model.surface_rate(ops, k, [x[_i] for _i in ti.static(range(ns))], [f[_i] for _i in ti.static(range(ns))], [p[_i] for _i in ti.static(range(npar))])

    @ti.func
    def side_of(x, p):
        sd = ti.Vector([0.0 for _k in ti.static(range(max(nsf, 1)))], dt=ti.f64)
        for k in ti.static(range(nsf)):
            sd[k] = 1.0 if gk(k, x, p) >= 0.0 else -1.0
        return sd

    @ti.func
    def rk4_plain(x, Y, c0, ch, c1, p, h):
        """RK4 with the side of every stage taken from the sign of g at the
        stage state: integration straight through the kinks (baseline for
        the convergence-order comparison, scheme.locate = False)."""
        k1 = frhs(x, c0, side_of(x, p), p)
        x2 = x + 0.5 * h * k1
        k2 = frhs(x2, ch, side_of(x2, p), p)
        x3 = x + 0.5 * h * k2
        k3 = frhs(x3, ch, side_of(x3, p), p)
        x4 = x + h * k3
        k4 = frhs(x4, c1, side_of(x4, p), p)
        xn = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        Yn = Y
        if ti.static(ntan > 0):
            Yn = tangent_step(x, x2, x3, x4, Y, c0, ch, c1, side_of(x, p), p, h)
        return xn, Yn

    @ti.func
    def rk4_direct(x, Y, t, h, side, p):
        c0 = terms_at(t, p)
        ch = terms_at(t + 0.5 * h, p)
        c1 = terms_at(t + h, p)
        return rk4(x, frhs(x, c0, side, p), Y, c0, ch, c1, side, p, h)

    @ti.func
    def slow_step(x, Y, side, t, H, p, cross: ti.template(), mbr, rec):
        """Step [t, t+H] with crossing location (the rare path)."""
        rem = H
        tc = t
        status = 0
        done = 0
        xo = x
        Yo = Y
        for _it in range(max_events + 1):
            if done == 0:
                x1, Y1 = rk4_direct(xo, Yo, tc, rem, side, p)
                f0 = frhs(xo, terms_at(tc, p), side, p)
                f1 = frhs(x1, terms_at(tc + rem, p), side, p)
                best = 2.0
                kb = -1
                for k in ti.static(range(nsf)):
                    sk = side[k]
                    d0 = ti.max(sk * gk(k, xo, p), 0.0)
                    d1 = sk * gk(k, x1, p)
                    m0 = sk * rk(k, xo, f0, p) * rem
                    m1 = sk * rk(k, x1, f1, p) * rem
                    th = first_negative(d0, m0, d1, m1)
                    if th < best:
                        best = th
                        kb = k
                if kb < 0:
                    xo = x1
                    Yo = Y1
                    done = 1
                else:
                    s = best * rem
                    for _n in range(NEWTON_ITERS):
                        xs, _Ys = rk4_direct(xo, Yo, tc, s, side, p)
                        fs = frhs(xs, terms_at(tc + s, p), side, p)
                        g = 0.0
                        r = 0.0
                        for k in ti.static(range(nsf)):
                            if k == kb:
                                g = gk(k, xs, p)
                                r = rk(k, xs, fs, p)
                        if r != 0.0:
                            sn = s - g / r
                            if sn > 0.0 and sn <= rem:
                                s = sn
                    xs, Ys = rk4_direct(xo, Yo, tc, s, side, p)
                    cs = terms_at(tc + s, p)
                    fm = frhs(xs, cs, side, p)
                    xn = xs
                    for k in ti.static(range(nsf)):
                        if k == kb:
                            direction = -side[k]
                            xr, snew = model.on_cross(ops, k, direction, [xs[_i] for _i in ti.static(range(ns))], [p[_i] for _i in ti.static(range(npar))])
                            xn = ti.Vector(xr, dt=ti.f64)
                            side[k] = snew
                            if rec >= 0:
                                if direction < 0:
                                    cross[mbr, rec, k, 0] += 1
                                else:
                                    cross[mbr, rec, k, 1] += 1
                            if ti.static(ntan > 0):
                                fp = frhs(xn, cs, side, p)
                                Rm = ti.Matrix(model.reset_jac(k, direction, [xs[_i] for _i in ti.static(range(ns))], [p[_i] for _i in ti.static(range(npar))]), dt=ti.f64)
                                gr = ti.Vector(model.surface_grad(k, [xs[_i] for _i in ti.static(range(ns))], [p[_i] for _i in ti.static(range(npar))]), dt=ti.f64)
                                den = gr.dot(fm)
                                Sm = Rm + (fp - Rm @ fm).outer_product(gr) / den
                                Ys = Sm @ Ys
                    xo = xn
                    Yo = Ys
                    tc += s
                    rem -= s
                    if rem <= 1e-14 * H:
                        done = 1
        if done == 0:
            status = FLAG_EVENTS
        return xo, Yo, side, status

    @ti.kernel
    def run(P: nd, tab: nd, Hs: nd, pt: nd, x0: nd, s0: nd, strobe: nd, cross: nd, xmin: nd, xmax: nd,
            flag: nd, lle: nd, xf: nd, sf: nd, mono: nd):
        for mbr in range(pt.shape[0]):
            q = pt[mbr]
            p = ti.Vector([P[q, i] for i in ti.static(range(npar))], dt=ti.f64)
            h = Hs[q]
            x = ti.Vector([x0[mbr, i] for i in ti.static(range(ns))], dt=ti.f64)
            side = ti.Vector([s0[mbr, k] for k in ti.static(range(nsf))], dt=ti.f64)
            Y = ti.Matrix([[1.0 if i == j else 0.0 for j in ti.static(range(max(ntan, 1)))]
                           for i in ti.static(range(ns))], dt=ti.f64)
            fl = 0
            lo = math.inf
            hi = -math.inf
            lsum = 0.0
            c0 = ti.Vector([tab[q, 0, i] for i in ti.static(range(nt))], dt=ti.f64)
            k1 = frhs(x, c0, side, p)
            lv = ti.Vector([1.0 if i == 0 else 0.0 for i in ti.static(range(ns))], dt=ti.f64)
            for per in range(ntr + M):
                if fl == 0:
                    rec = per - ntr
                    if ti.static(ntan == ns):
                        for i, j in ti.static(ti.ndrange(ns, ns)):
                            Y[i, j] = 1.0 if i == j else 0.0
                    for j in range(N):
                        if fl == 0:
                            c0 = ti.Vector([tab[q, 2 * j, i] for i in ti.static(range(nt))], dt=ti.f64)
                            ch = ti.Vector([tab[q, 2 * j + 1, i] for i in ti.static(range(nt))], dt=ti.f64)
                            c1 = ti.Vector([tab[q, 2 * j + 2, i] for i in ti.static(range(nt))], dt=ti.f64)
                            x1 = x
                            Y1 = Y
                            if ti.static(locate or nsf == 0):
                                x1, Y1 = rk4(x, k1, Y, c0, ch, c1, side, p, h)
                            else:
                                x1, Y1 = rk4_plain(x, Y, c0, ch, c1, p, h)
                                sn = side_of(x1, p)
                                for k in ti.static(range(nsf)):
                                    if sn[k] != side[k]:
                                        if rec >= 0:
                                            if sn[k] < 0:
                                                cross[mbr, rec, k, 0] += 1
                                            else:
                                                cross[mbr, rec, k, 1] += 1
                                        side[k] = sn[k]
                            f1 = frhs(x1, c1, side, p)
                            need = 0
                            if ti.static(locate and nsf > 0):
                                for k in ti.static(range(nsf)):
                                    sk = side[k]
                                    d0 = ti.max(sk * gk(k, x, p), 0.0)
                                    d1 = sk * gk(k, x1, p)
                                    b1 = d0 + sk * rk(k, x, k1, p) * h / 3.0
                                    b2 = d1 - sk * rk(k, x1, f1, p) * h / 3.0
                                    if d1 < 0.0 or b1 < 0.0 or b2 < 0.0:
                                        need = 1
                            if need == 1:
                                x1, Y1, side, st = slow_step(x, Y, side, j * h, h, p, cross, mbr, rec)
                                if st != 0:
                                    fl = st
                                f1 = frhs(x1, c1, side, p)
                            x = x1
                            Y = Y1
                            k1 = f1
                            amax = 0.0
                            finite = 1
                            for i in ti.static(range(ns)):
                                if not (x[i] == x[i]) or ti.abs(x[i]) > 1e300:
                                    finite = 0
                                amax = ti.max(amax, ti.abs(x[i]))
                            if finite == 0:
                                fl = FLAG_NONFINITE
                            elif amax > diverge_at:
                                fl = FLAG_DIVERGED
                            if rec >= 0:
                                lo = ti.min(lo, x[ds])
                                hi = ti.max(hi, x[ds])
                    if fl == 0:
                        if ti.static(ntan > 0):
                            nrm = 0.0
                            if ti.static(ntan == ns):
                                # Y is this period's monodromy (reset each
                                # period): carry one vector through the
                                # product of monodromies for the LLE
                                lv = Y @ lv
                                for i in ti.static(range(ns)):
                                    nrm += lv[i] * lv[i]
                                nrm = ti.sqrt(nrm)
                                lv = lv / nrm
                                for i, jj in ti.static(ti.ndrange(ns, ns)):
                                    mono[mbr, i, jj] = Y[i, jj]
                            else:
                                for i in ti.static(range(ns)):
                                    nrm += Y[i, 0] * Y[i, 0]
                                nrm = ti.sqrt(nrm)
                                for i in ti.static(range(ns)):
                                    Y[i, 0] = Y[i, 0] / nrm
                            if rec >= 0:
                                lsum += ti.log(nrm)
                        if rec >= 0:
                            for i in ti.static(range(ns)):
                                strobe[mbr, rec, i] = x[i]
            flag[mbr] = fl
            xmin[mbr] = lo
            xmax[mbr] = hi
            lle[mbr] = lsum / (M * h * N) if fl == 0 else ti.math.nan
            for i in ti.static(range(ns)):
                xf[mbr, i] = x[i]
            for k in ti.static(range(nsf)):
                sf[mbr, k] = side[k]

    return run


LANES_AUTO_MIN_PER_POINT = 8
LANES_AUTO_MIN_STEPS = 2e9


def run_ensemble(model, P: np.ndarray, x0: np.ndarray, scheme, point_index: np.ndarray | None = None,
                 side0: np.ndarray | None = None, lanes="auto") -> dict:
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
    """
    P = np.ascontiguousarray(P, dtype=np.float64).reshape(-1, model.n_params)
    x0 = np.ascontiguousarray(x0, dtype=np.float64).reshape(-1, model.n_state)
    nmem = x0.shape[0]
    if point_index is None:
        if P.shape[0] != nmem:
            raise ValueError("without point_index, P and x0 must have the same number of rows")
        point_index = np.arange(nmem)
    point_index = np.ascontiguousarray(point_index, dtype=np.int32)
    if lanes and scheme.locate and nmem:
        L = lanes
        if lanes == "auto":
            per_point = nmem / max(len(np.unique(point_index)), 1)
            steps = nmem * scheme.steps_per_period * (scheme.transient + scheme.record)
            L = 8 if (per_point >= LANES_AUTO_MIN_PER_POINT and steps >= LANES_AUTO_MIN_STEPS) else 0
        if L:
            from .lanes import run_ensemble_lanes

            return run_ensemble_lanes(model, P, x0, scheme, point_index, side0, lanes=int(L))
    if side0 is None:
        side0 = model.initial_side(tuple(x0.T), [P[point_index, i] for i in range(model.n_params)]).T
    side0 = np.ascontiguousarray(side0, dtype=np.float64).reshape(nmem, model.n_surfaces)
    ntan = int(scheme.tangent)
    if ntan not in (0, 1, model.n_state):
        raise ValueError(f"scheme.tangent must be 0, 1 or {model.n_state}")
    N, M = scheme.steps_per_period, scheme.record
    tab, H = tabulate_terms(model, P, N)
    k = _build(model, N, M, scheme.transient, ntan, bool(scheme.locate), scheme.max_events, float(scheme.diverge_at))
    ns, nsf = model.n_state, model.n_surfaces
    out = dict(
        strobe=np.zeros((nmem, M, ns)), crossings=np.zeros((nmem, M, max(nsf, 1), 2), dtype=np.int32),
        xmin=np.zeros(nmem), xmax=np.zeros(nmem), flag=np.zeros(nmem, dtype=np.int32), lle=np.zeros(nmem),
        x_final=np.zeros((nmem, ns)), side_final=np.zeros((nmem, max(nsf, 1))),
        monodromy=np.zeros((nmem, ns, ns) if ntan == ns else (1, 1, 1)),
    )
    if nmem:
        k(P, tab, H, point_index, x0, side0 if nsf else np.zeros((nmem, 1)), out["strobe"], out["crossings"],
          out["xmin"], out["xmax"], out["flag"], out["lle"], out["x_final"], out["side_final"], out["monodromy"])
    bad = out["flag"] != 0
    out["strobe"][bad] = np.nan
    if not ntan:
        del out["lle"]
    if ntan != ns:
        del out["monodromy"]
    out["crossings"] = out["crossings"][:, :, :nsf]
    out["side_final"] = out["side_final"][:, :nsf]
    return out
