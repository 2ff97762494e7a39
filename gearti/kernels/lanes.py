"""Lane-vectorized event-located RK4 ensemble kernel (Taichi, CPU, float64).

Same algorithm, signature and outputs as
:func:`gearti.kernels.ensemble.run_ensemble`; the members are laid out
differently. The members of one parameter point are grouped into ``L``
lanes (the last group of a point is padded with dead lanes), and one loop
iteration (one CPU task) integrates a whole group:

* the tabulated terms of the step (``c0``, ``c_half``, ``c1``) are read once
  for the group; the RK4 stages, the end-of-step field (first-same-as-last)
  and the Bezier-hull no-crossing test run over the lanes in a statically
  unrolled, branch-free block (lane state in registers: ``select`` instead of
  ``if``), which LLVM's SLP vectorizer packs into SIMD instructions;
* only the lanes whose hull test fails are spilled to a small per-group
  scratch buffer and sent, one by one, to the scalar crossing path;
* the scalar crossing path is the one of :mod:`gearti.integrate` with cost
  cuts that change its result by rounding only: (1) the first trial step
  is the fast path's (tabulated terms) instead of a recomputation with
  direct ``terms`` calls, and step-end terms come from the table; (2) a
  surface whose Bezier hull is on its side skips the cubic search; (3) the
  root of the Hermite cubic in its bracket is found by Newton from the
  regula-falsi point, safeguarded by bisection, instead of 40 bisections
  (same root to ~1e-15); (4) the Newton refinement on the true RK4 sub-step
  stops once its update is below ``1e-14`` of the step, keeping the
  sub-step it has instead of recomputing it, and (without tangents) an
  update below ``1e-11`` of the step is applied to first order,
  ``x(s + ds) = x(s) + ds f(x(s))``, instead of one more sub-step (the
  neglected term is ~``ds (|ds| + (lambda h)^4 / 24)``). ``exact=True``
  uses the crossing path of :mod:`gearti.kernels.ensemble` unchanged.

Results agree with :func:`~gearti.kernels.ensemble.run_ensemble` to
~1e-14 on regular members; chaotic members separate at the rate of their
largest Lyapunov exponent, as they do for any rounding-level change.

Costs: the lane block is unrolled ``L`` times, so a kernel takes longer to
compile (about 20 s for ``L = 8``, 60 s for ``L = 16``, against about 9 s
for the scalar kernel, on 2 busy cores; Taichi's offline cache keeps it
across processes), one per (model, steps_per_period, transient, record,
tangent, max_events). Throughput: see ``benchmarks/ensemble.py``; with
event location on, the scalar crossing path (a handful of direct ``terms``
evaluations and RK4 sub-steps per crossing, about 2 crossings per member
and period in the seed 000 sweep) dominates the time.

The model-dependent ``ti.func`` pieces (right-hand side, RK4 stage block,
surfaces, terms) are the ones that :mod:`gearti.kernels.ensemble` builds;
they are taken from its kernel closure so both kernels evaluate the model
with the same code.
"""

import inspect
import math
import warnings
from functools import lru_cache

import numpy as np

from . import init, ti_ops
from ..integrate import NEWTON_ITERS, THETA_MIN, FLAG_DIVERGED, FLAG_EVENTS, FLAG_NONFINITE
from . import ensemble as _ens

__all__ = ["run_ensemble_lanes", "group_members", "DEFAULT_LANES"]

DEFAULT_LANES = 8
ROOT_ITERS = 12  # safeguarded Newton iterations on the Hermite cubic (in its bracket)
NEWTON_STOP = 1e-14  # true-step Newton stops below this fraction of the step
NEWTON_EXTRAP = 1e-11  # below this, the last Newton update moves the sub-step end to first order


def _closure(fn) -> dict:
    """The nonlocal names of a taichi kernel or ``ti.func`` (or a plain function)."""
    raw = fn
    if hasattr(raw, "_primal"):  # ti.kernel wrapper -> Kernel -> python function
        raw = raw._primal.func
    elif hasattr(raw, "func"):  # ti.func wrapper -> Func -> python function
        raw = raw.func
        raw = getattr(raw, "func", raw)
    return inspect.getclosurevars(raw).nonlocals


def _ensemble_pieces(model, ntan, max_events):
    """The model ``ti.func`` pieces built by :func:`gearti.kernels.ensemble._build`."""
    try:
        k = _ens._build(model, 4, 1, 0, ntan, True, max_events, 1e6)
        top = _closure(k)
        slow = top["slow_step"]
        inner = _closure(slow)
        pieces = dict(frhs=top["frhs"], rk4=top["rk4"], gk=top["gk"], rk=top["rk"], slow_step=slow,
                      terms_at=inner["terms_at"])
    except (KeyError, AttributeError, TypeError) as e:  # pragma: no cover - guards a refactor of ensemble.py
        raise RuntimeError("gearti.kernels.lanes: could not take the model ti.func pieces from "
                           f"gearti.kernels.ensemble._build ({e!r}); update _ensemble_pieces") from e
    return pieces


def group_members(point_index: np.ndarray, L: int):
    """Groups of ``L`` lanes, each holding members of one parameter point.

    Returns ``(gpt, gmem, gact)``: the point of each group (ngroups,), the
    member in each lane (ngroups, L; padded lanes repeat a member of the
    group) and the active mask (ngroups, L; 0 for padding).
    """
    point_index = np.asarray(point_index)
    order = np.argsort(point_index, kind="stable")
    pts, starts, counts = np.unique(point_index[order], return_index=True, return_counts=True)
    ng_per = (counts + L - 1) // L
    ng = int(ng_per.sum())
    gpt = np.repeat(pts, ng_per).astype(np.int32)
    gmem = np.empty((ng, L), dtype=np.int32)
    gact = np.zeros((ng, L), dtype=np.int32)
    g = 0
    for q, s, c, n in zip(pts, starts, counts, ng_per):
        mem = order[s:s + c]
        for b in range(n):
            chunk = mem[b * L:(b + 1) * L]
            gmem[g, :len(chunk)] = chunk
            gmem[g, len(chunk):] = chunk[0]
            gact[g, :len(chunk)] = 1
            g += 1
    return np.ascontiguousarray(gpt), np.ascontiguousarray(gmem), np.ascontiguousarray(gact)


@lru_cache(maxsize=None)
def _build(model, N, M, ntr, ntan, locate, max_events, diverge_at, L, exact):
    ti = init()
    ops = ti_ops()
    warnings.filterwarnings("ignore", message=".*elements.*")  # large static lane matrices are intended
    ns, nsf, nt, npar = model.n_state, model.n_surfaces, model.n_terms, model.n_params
    ds = model.display_state
    nd = ti.types.ndarray()
    pc = _ensemble_pieces(model, ntan, max_events)
    frhs, rk4, gk, rk, terms_at, slow_exact = (pc["frhs"], pc["rk4"], pc["gk"], pc["rk"], pc["terms_at"],
                                               pc["slow_step"])
    nY = max(ntan, 1)

    @ti.func
    def hpoly(d0, m0, d1, m1, th):
        # the Hermite cubic in Horner form, and its derivative
        A = -3.0 * d0 - 2.0 * m0 + 3.0 * d1 - m1
        B = 2.0 * d0 + m0 - 2.0 * d1 + m1
        v = d0 + th * (m0 + th * (A + th * B))
        dv = m0 + th * (2.0 * A + th * 3.0 * B)
        return v, dv

    @ti.func
    def root_in(d0, m0, d1, m1, lo0, hi0):
        """Root of the cubic in [lo0, hi0] (value >= 0 at lo0, < 0 at hi0, no
        extremum inside): Newton from the regula-falsi point, kept in the
        shrinking bracket (a bisection where Newton would leave it)."""
        lo, hi = lo0, hi0
        vlo, _a = hpoly(d0, m0, d1, m1, lo)
        vhi, _b = hpoly(d0, m0, d1, m1, hi)
        th = lo + (hi - lo) * ti.min(ti.max(vlo / (vlo - vhi), 0.0), 1.0)
        done = 0
        for _ in range(ROOT_ITERS):
            if done == 0:
                v, dv = hpoly(d0, m0, d1, m1, th)
                if v < 0.0:
                    hi = th
                else:
                    lo = th
                tn = 0.5 * (lo + hi)
                if dv != 0.0:
                    tn = th - v / dv
                    if not (tn > lo and tn < hi):
                        tn = 0.5 * (lo + hi)
                if ti.abs(tn - th) <= 1e-15 or v == 0.0:
                    done = 1
                th = tn
        return ti.max(th, THETA_MIN)

    @ti.func
    def first_negative(d0, m0, d1, m1):
        # same candidates as gearti.integrate.first_negative
        r1, r2 = _ens.hermite_critical_points(d0, m0, d1, m1)
        # bracket of the earliest root, then one root search (one inlined copy)
        lo = 0.0
        hi = -1.0
        if r1 > THETA_MIN and r1 < 1.0:
            v1, _d = hpoly(d0, m0, d1, m1, r1)
            if v1 < 0.0:
                hi = r1
            else:
                lo = r1
        if hi < 0.0 and r2 > THETA_MIN and r2 < 1.0:
            v2, _d = hpoly(d0, m0, d1, m1, r2)
            if v2 < 0.0:
                hi = r2
            else:
                lo = r2
        if hi < 0.0 and d1 < 0.0:
            hi = 1.0
        res = 2.0
        if hi > 0.0:
            res = root_in(d0, m0, d1, m1, lo, hi)
        return res

    @ti.func
    def slow_lane(x, f0, x1, f1, Y, Y1, side, t, H, p, c0, c1, cross: ti.template(), mbr, rec):
        """Step [t, t+H] with crossing location, given the fast path's trial step."""
        rem = H
        tc = t
        cst = c0
        done = 0
        status = 0
        xo = x
        Yo = Y
        fo = f0
        xt = x1
        Yt = Y1
        ft = f1
        for it in range(max_events + 1):
            if done == 0:
                if it > 0:
                    fo = frhs(xo, cst, side, p)
                    xt, Yt = rk4(xo, fo, Yo, cst, terms_at(tc + 0.5 * rem, p), c1, side, p, rem)
                    ft = frhs(xt, c1, side, p)
                best = 2.0
                kb = -1
                for k in ti.static(range(nsf)):
                    sk = side[k]
                    d0 = ti.max(sk * gk(k, xo, p), 0.0)
                    d1 = sk * gk(k, xt, p)
                    m0 = sk * rk(k, xo, fo, p) * rem
                    m1 = sk * rk(k, xt, ft, p) * rem
                    th = 2.0
                    # Bezier hull all on this side: the cubic has no root (first_negative would say so)
                    if ti.min(d1, ti.min(d0 + m0 / 3.0, d1 - m1 / 3.0)) < 0.0:
                        th = first_negative(d0, m0, d1, m1)
                    if th < best:
                        best = th
                        kb = k
                if kb < 0:
                    xo = xt
                    Yo = Yt
                    done = 1
                else:
                    s = best * rem
                    xs = xo
                    Ys = Yo
                    cs = cst
                    conv = 0
                    # NEWTON_ITERS updates, then the sub-step at the last s (one inlined copy)
                    for _n in range(NEWTON_ITERS + 1):
                        if conv == 0:
                            cs = terms_at(tc + s, p)
                            xs, Ys = rk4(xo, fo, Yo, cst, terms_at(tc + 0.5 * s, p), cs, side, p, s)
                            conv = 1
                            if _n < NEWTON_ITERS:
                                fs = frhs(xs, cs, side, p)
                                g = 0.0
                                r = 0.0
                                for k in ti.static(range(nsf)):
                                    if k == kb:
                                        g = gk(k, xs, p)
                                        r = rk(k, xs, fs, p)
                                if r != 0.0:
                                    sn = s - g / r
                                    ds = sn - s
                                    if sn > 0.0 and sn <= rem and ti.abs(ds) > NEWTON_STOP * rem:
                                        s = sn
                                        conv = 0
                                        if ti.static(ntan == 0):
                                            if ti.abs(ds) <= NEWTON_EXTRAP * rem:
                                                # another sub-step would land within ~|ds| (|ds| + (lambda h)^4/24)
                                                # of the first-order update: take that instead
                                                xs = xs + ds * fs
                                                cs = terms_at(tc + s, p)
                                                conv = 1
                    fm = frhs(xs, cs, side, p)
                    xn = xs
                    for k in ti.static(range(nsf)):
                        if k == kb:
                            direction = -side[k]
                            xr, snew = model.on_cross(ops, k, direction, [xs[_i] for _i in ti.static(range(ns))],
                                                      [p[_i] for _i in ti.static(range(npar))])
                            xn = ti.Vector(xr, dt=ti.f64)
                            side[k] = snew
                            if rec >= 0:
                                if direction < 0:
                                    cross[mbr, rec, k, 0] += 1
                                else:
                                    cross[mbr, rec, k, 1] += 1
                            if ti.static(ntan > 0):
                                fp = frhs(xn, cs, side, p)
                                Rm = ti.Matrix(model.reset_jac(k, direction, [xs[_i] for _i in ti.static(range(ns))],
                                                               [p[_i] for _i in ti.static(range(npar))]), dt=ti.f64)
                                gr = ti.Vector(model.surface_grad(k, [xs[_i] for _i in ti.static(range(ns))],
                                                                  [p[_i] for _i in ti.static(range(npar))]), dt=ti.f64)
                                Sm = Rm + (fp - Rm @ fm).outer_product(gr) / gr.dot(fm)
                                Ys = Sm @ Ys
                    xo = xn
                    Yo = Ys
                    cst = cs
                    tc += s
                    rem -= s
                    if rem <= 1e-14 * H:
                        done = 1
        if done == 0:
            status = FLAG_EVENTS
        return xo, Yo, side, status

    @ti.kernel
    def run(P: nd, tab: nd, Hs: nd, gpt: nd, gmem: nd, gact: nd, x0: nd, s0: nd, strobe: nd, cross: nd,
            xmin: nd, xmax: nd, flag: nd, lle: nd, xf: nd, sf: nd, mono: nd,
            wx: nd, wk: nd, wx1: nd, wf1: nd, wside: nd, wY: nd, wY1: nd, wst: nd, diag: nd):
        for g in range(gpt.shape[0]):
            q = gpt[g]
            p = ti.Vector([P[q, i] for i in ti.static(range(npar))], dt=ti.f64)
            h = Hs[q]
            MB = ti.Vector([gmem[g, l] for l in ti.static(range(L))], dt=ti.i32)
            X = ti.Matrix([[x0[MB[l], i] for i in ti.static(range(ns))] for l in ti.static(range(L))], dt=ti.f64)
            S = ti.Matrix([[s0[MB[l], k] for k in ti.static(range(max(nsf, 1)))] for l in ti.static(range(L))],
                          dt=ti.f64)
            Yl = ti.Matrix([[1.0 if (i == j) else 0.0 for i in ti.static(range(ns)) for j in ti.static(range(nY))]
                            for l in ti.static(range(L))], dt=ti.f64)
            FL = ti.Vector([ti.select(gact[g, l] != 0, 0, -1) for l in ti.static(range(L))], dt=ti.i32)
            LO = ti.Vector([math.inf for l in ti.static(range(L))], dt=ti.f64)
            HI = ti.Vector([-math.inf for l in ti.static(range(L))], dt=ti.f64)
            LS = ti.Vector([0.0 for l in ti.static(range(L))], dt=ti.f64)
            c00 = ti.Vector([tab[q, 0, i] for i in ti.static(range(nt))], dt=ti.f64)
            K1 = ti.Matrix.zero(ti.f64, L, ns)
            for l in ti.static(range(L)):
                f = frhs(ti.Vector([X[l, _i] for _i in ti.static(range(ns))], dt=ti.f64), c00, ti.Vector([S[l, _i] for _i in ti.static(range(nsf))], dt=ti.f64), p)
                for i in ti.static(range(ns)):
                    K1[l, i] = f[i]
            nslow = 0
            nneed = 0
            LV = ti.Matrix([[1.0 if i == 0 else 0.0 for i in ti.static(range(ns))] for _l in ti.static(range(L))],
                           dt=ti.f64)
            for per in range(ntr + M):
                rec = per - ntr
                if ti.static(ntan == ns):
                    for l in ti.static(range(L)):
                        for i, j in ti.static(ti.ndrange(ns, ns)):
                            Yl[l, i * nY + j] = 1.0 if i == j else 0.0
                for j in range(N):
                    c0 = ti.Vector([tab[q, 2 * j, i] for i in ti.static(range(nt))], dt=ti.f64)
                    ch = ti.Vector([tab[q, 2 * j + 1, i] for i in ti.static(range(nt))], dt=ti.f64)
                    c1 = ti.Vector([tab[q, 2 * j + 2, i] for i in ti.static(range(nt))], dt=ti.f64)
                    X1 = ti.Matrix.zero(ti.f64, L, ns)
                    F1 = ti.Matrix.zero(ti.f64, L, ns)
                    Y1 = Yl
                    NEED = ti.Vector([0 for l in ti.static(range(L))], dt=ti.i32)
                    anyneed = 0
                    # fast path: branch-free over the lanes
                    for l in ti.static(range(L)):
                        x = ti.Vector([X[l, _i] for _i in ti.static(range(ns))], dt=ti.f64)
                        sd = ti.Vector([S[l, _i] for _i in ti.static(range(nsf))], dt=ti.f64)
                        x1, y1 = rk4(x, ti.Vector([K1[l, _i] for _i in ti.static(range(ns))], dt=ti.f64), ti.Matrix([[Yl[l, _i * nY + _j] for _j in ti.static(range(nY))] for _i in ti.static(range(ns))], dt=ti.f64), c0, ch, c1, sd, p, h)
                        f1 = frhs(x1, c1, sd, p)
                        nd_ = 0
                        if ti.static(locate and nsf > 0):
                            for k in ti.static(range(nsf)):
                                sk = sd[k]
                                d0 = ti.max(sk * gk(k, x, p), 0.0)
                                d1 = sk * gk(k, x1, p)
                                b1 = d0 + sk * rk(k, x, ti.Vector([K1[l, _i] for _i in ti.static(range(ns))], dt=ti.f64), p) * h / 3.0
                                b2 = d1 - sk * rk(k, x1, f1, p) * h / 3.0
                                nd_ = nd_ + ti.select(ti.min(d1, ti.min(b1, b2)) < 0.0, 1, 0)
                            nd_ = ti.select(FL[l] == 0, nd_, 0)
                        NEED[l] = nd_
                        anyneed += nd_
                        for i in ti.static(range(ns)):
                            X1[l, i] = x1[i]
                            F1[l, i] = f1[i]
                        if ti.static(ntan > 0):
                            for i, jj in ti.static(ti.ndrange(ns, nY)):
                                Y1[l, i * nY + jj] = y1[i, jj]
                    if ti.static(locate and nsf > 0):
                        if anyneed > 0:
                            # spill the lanes that need the crossing path
                            for l in ti.static(range(L)):
                                wst[g, l] = -1
                                if NEED[l] != 0:
                                    wst[g, l] = 0
                                    for i in ti.static(range(ns)):
                                        wx[g, l, i] = X[l, i]
                                        wk[g, l, i] = K1[l, i]
                                        wx1[g, l, i] = X1[l, i]
                                        wf1[g, l, i] = F1[l, i]
                                    for k in ti.static(range(nsf)):
                                        wside[g, l, k] = S[l, k]
                                    for i in ti.static(range(ns * nY)):
                                        wY[g, l, i] = Yl[l, i]
                                        wY1[g, l, i] = Y1[l, i]
                            for l in range(L):
                                if wst[g, l] == 0:
                                    nslow += 1
                                    x = ti.Vector([wx[g, l, i] for i in ti.static(range(ns))], dt=ti.f64)
                                    sd = ti.Vector([wside[g, l, k] for k in ti.static(range(nsf))], dt=ti.f64)
                                    Yv = ti.Matrix([[wY[g, l, i * nY + jj] for jj in ti.static(range(nY))]
                                                    for i in ti.static(range(ns))], dt=ti.f64)
                                    xn = x
                                    Yn = Yv
                                    st = 0
                                    if ti.static(exact):
                                        xn, Yn, sd, st = slow_exact(x, Yv, sd, j * h, h, p, cross, gmem[g, l], rec)
                                    else:
                                        kx = ti.Vector([wk[g, l, i] for i in ti.static(range(ns))], dt=ti.f64)
                                        x1 = ti.Vector([wx1[g, l, i] for i in ti.static(range(ns))], dt=ti.f64)
                                        f1 = ti.Vector([wf1[g, l, i] for i in ti.static(range(ns))], dt=ti.f64)
                                        Y1v = ti.Matrix([[wY1[g, l, i * nY + jj] for jj in ti.static(range(nY))]
                                                         for i in ti.static(range(ns))], dt=ti.f64)
                                        xn, Yn, sd, st = slow_lane(x, kx, x1, f1, Yv, Y1v, sd, j * h, h, p, c0, c1,
                                                                   cross, gmem[g, l], rec)
                                    fn = frhs(xn, c1, sd, p)
                                    for i in ti.static(range(ns)):
                                        wx1[g, l, i] = xn[i]
                                        wf1[g, l, i] = fn[i]
                                    for k in ti.static(range(nsf)):
                                        wside[g, l, k] = sd[k]
                                    for i, jj in ti.static(ti.ndrange(ns, nY)):
                                        wY1[g, l, i * nY + jj] = Yn[i, jj]
                                    wst[g, l] = 1 + st
                            for l in ti.static(range(L)):
                                if NEED[l] != 0:
                                    nneed += 1
                                    for i in ti.static(range(ns)):
                                        X1[l, i] = wx1[g, l, i]
                                        F1[l, i] = wf1[g, l, i]
                                    for k in ti.static(range(nsf)):
                                        S[l, k] = wside[g, l, k]
                                    for i in ti.static(range(ns * nY)):
                                        Y1[l, i] = wY1[g, l, i]
                                    if wst[g, l] > 1:
                                        FL[l] = wst[g, l] - 1
                    # commit, branch-free over the lanes
                    for l in ti.static(range(L)):
                        # alive at the step start: FL may have been set by the crossing path
                        # of this step (NEED is only set for lanes alive at the start)
                        alive = FL[l] == 0 or NEED[l] != 0
                        amax = 0.0
                        finite = 1
                        for i in ti.static(range(ns)):
                            X[l, i] = ti.select(alive, X1[l, i], X[l, i])
                            K1[l, i] = ti.select(alive, F1[l, i], K1[l, i])
                            v = X1[l, i]
                            finite = ti.select((v == v) and ti.abs(v) <= 1e300, finite, 0)
                            amax = ti.max(amax, ti.abs(v))
                        if ti.static(ntan > 0):
                            for i in ti.static(range(ns * nY)):
                                Yl[l, i] = ti.select(alive, Y1[l, i], Yl[l, i])
                        fl_new = ti.select(finite == 0, FLAG_NONFINITE, ti.select(amax > diverge_at, FLAG_DIVERGED,
                                                                                  FL[l]))
                        FL[l] = ti.select(alive, fl_new, FL[l])
                        rc = alive and rec >= 0
                        LO[l] = ti.select(rc, ti.min(LO[l], X1[l, ds]), LO[l])
                        HI[l] = ti.select(rc, ti.max(HI[l], X1[l, ds]), HI[l])
                # end of period
                for l in ti.static(range(L)):
                    if FL[l] == 0:
                        mb = MB[l]
                        if ti.static(ntan > 0):
                            nrm = 0.0
                            if ti.static(ntan == ns):
                                # this period's monodromy: carry one vector
                                # through the product for the LLE (as ensemble.py)
                                wv = ti.Vector([0.0 for _i in ti.static(range(ns))], dt=ti.f64)
                                for i, jj in ti.static(ti.ndrange(ns, ns)):
                                    wv[i] += Yl[l, i * nY + jj] * LV[l, jj]
                                for i in ti.static(range(ns)):
                                    nrm += wv[i] * wv[i]
                                nrm = ti.sqrt(nrm)
                                for i in ti.static(range(ns)):
                                    LV[l, i] = wv[i] / nrm
                                for i, jj in ti.static(ti.ndrange(ns, ns)):
                                    mono[mb, i, jj] = Yl[l, i * nY + jj]
                            else:
                                for i in ti.static(range(ns)):
                                    nrm += Yl[l, i * nY] * Yl[l, i * nY]
                                nrm = ti.sqrt(nrm)
                                for i in ti.static(range(ns)):
                                    Yl[l, i * nY] = Yl[l, i * nY] / nrm
                            if rec >= 0:
                                LS[l] += ti.log(nrm)
                        if rec >= 0:
                            for i in ti.static(range(ns)):
                                strobe[mb, rec, i] = X[l, i]
            for l in ti.static(range(L)):
                if gact[g, l] != 0:
                    mb = MB[l]
                    flag[mb] = FL[l]
                    xmin[mb] = LO[l]
                    xmax[mb] = HI[l]
                    lle[mb] = LS[l] / (M * h * N) if FL[l] == 0 else ti.math.nan
                    for i in ti.static(range(ns)):
                        xf[mb, i] = X[l, i]
                    for k in ti.static(range(nsf)):
                        sf[mb, k] = S[l, k]
            diag[g, 0] = nneed
            diag[g, 1] = nslow

    return run


def run_ensemble_lanes(model, P: np.ndarray, x0: np.ndarray, scheme, point_index: np.ndarray | None = None,
                       side0: np.ndarray | None = None, lanes: int = DEFAULT_LANES, exact: bool = False,
                       diagnostics: bool = False) -> dict:
    """Integrate an ensemble with the lane-vectorized kernel.

    Same arguments and returned dict as
    :func:`gearti.kernels.ensemble.run_ensemble`. ``lanes``: members per
    group (one parameter point per group). ``exact``: use the unchanged
    scalar crossing path of the ensemble kernel. ``diagnostics``: add
    ``lane_steps_located`` (lane-steps sent to the crossing path).
    ``scheme.locate = False`` (and a model without surfaces) is handed to
    :func:`~gearti.kernels.ensemble.run_ensemble` unchanged.
    """
    if not scheme.locate or model.n_surfaces == 0:
        # the unlocated baseline (sides from the sign of g at every stage) and
        # surface-free models have no crossing path to vectorize around
        return _ens.run_ensemble(model, P, x0, scheme, point_index=point_index, side0=side0)
    P = np.ascontiguousarray(P, dtype=np.float64).reshape(-1, model.n_params)
    x0 = np.ascontiguousarray(x0, dtype=np.float64).reshape(-1, model.n_state)
    nmem = x0.shape[0]
    if point_index is None:
        if P.shape[0] != nmem:
            raise ValueError("without point_index, P and x0 must have the same number of rows")
        point_index = np.arange(nmem)
    point_index = np.ascontiguousarray(point_index, dtype=np.int32)
    if side0 is None:
        side0 = model.initial_side(tuple(x0.T), [P[point_index, i] for i in range(model.n_params)]).T
    side0 = np.ascontiguousarray(side0, dtype=np.float64).reshape(nmem, model.n_surfaces)
    ntan = int(scheme.tangent)
    if ntan not in (0, 1, model.n_state):
        raise ValueError(f"scheme.tangent must be 0, 1 or {model.n_state}")
    L = int(lanes)
    if not 1 <= L <= 64:
        raise ValueError(f"lanes = {lanes!r} must be in [1, 64]")
    N, M = scheme.steps_per_period, scheme.record
    tab, H = _ens.tabulate_terms(model, P, N)
    ns, nsf = model.n_state, model.n_surfaces
    out = dict(
        strobe=np.zeros((nmem, M, ns)), crossings=np.zeros((nmem, M, max(nsf, 1), 2), dtype=np.int32),
        xmin=np.zeros(nmem), xmax=np.zeros(nmem), flag=np.zeros(nmem, dtype=np.int32), lle=np.zeros(nmem),
        x_final=np.zeros((nmem, ns)), side_final=np.zeros((nmem, max(nsf, 1))),
        monodromy=np.zeros((nmem, ns, ns) if ntan == ns else (1, 1, 1)),
    )
    diag = None
    if nmem:
        k = _build(model, N, M, scheme.transient, ntan, bool(scheme.locate), scheme.max_events,
                   float(scheme.diverge_at), L, bool(exact))
        gpt, gmem, gact = group_members(point_index, L)
        ng = gpt.shape[0]
        nY = max(ntan, 1)
        nsf1 = max(nsf, 1)
        w = [np.zeros((ng, L, ns)) for _ in range(4)] + [np.zeros((ng, L, nsf1))] + \
            [np.zeros((ng, L, ns * nY)) for _ in range(2)] + [np.zeros((ng, L), dtype=np.int32)]
        diag = np.zeros((ng, 2), dtype=np.int64)
        k(P, tab, H, gpt, gmem, gact, x0, side0 if nsf else np.zeros((nmem, 1)), out["strobe"], out["crossings"],
          out["xmin"], out["xmax"], out["flag"], out["lle"], out["x_final"], out["side_final"], out["monodromy"],
          *w, diag)
    bad = out["flag"] != 0
    out["strobe"][bad] = np.nan
    if not ntan:
        del out["lle"]
    if ntan != ns:
        del out["monodromy"]
    out["crossings"] = out["crossings"][:, :, :nsf]
    out["side_final"] = out["side_final"][:, :nsf]
    if diagnostics and diag is not None:
        out["lane_steps_located"] = int(diag[:, 0].sum())
    return out
