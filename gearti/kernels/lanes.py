"""Lane-vectorized event-located RK4 ensemble kernel (Taichi, CPU, float64).

Same algorithm, signature and outputs as
:func:`gearti.kernels.ensemble.run_ensemble`; the members are laid out
differently. The members of one parameter point are grouped into ``L``
lanes (the last group of a point is padded with dead lanes), and one loop
iteration (one CPU task) integrates a whole group:

* the tabulated terms of the step are read once for the group; the RK4
  stages, the end-of-step field (first-same-as-last) and the Bezier-hull
  no-crossing test run over the lanes in a statically unrolled, branch-free
  block (lane state in registers: ``select`` instead of ``if``), which
  LLVM's SLP vectorizer packs into SIMD instructions;
* only the lanes whose hull test fails are spilled to a small per-group
  scratch buffer and sent, one by one, through the crossing path of
  :mod:`gearti.kernels.builder` (one inlined copy, a runtime loop over the
  spilled lanes; the other lanes are not held up by more than that loop).

Every piece (stage evaluation, step, hull test, crossing path, health
flag) is the builder's, so results agree with the one-member-per-thread
kernel to rounding; chaotic members separate at the rate of their largest
Lyapunov exponent, as they do for any rounding-level change.

Costs: the lane block is unrolled ``L`` times, so a kernel takes longer to
compile than the scalar one (see ``benchmarks/ensemble.py`` for cold and
warm times; Taichi's offline cache keeps it across processes), one per
(model, steps_per_period, tangent, max_events, lanes); the transient and
recorded periods are run-time arguments.
"""

import math
import warnings
from functools import lru_cache

import numpy as np

from .builder import finish, light_compile, outputs, pieces, prepare, step_maps, tabulate_terms, use_direct_terms

__all__ = ["run_ensemble_lanes", "group_members", "DEFAULT_LANES"]

DEFAULT_LANES = 8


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
def _build(model, N, ntan, locate, max_events, diverge_at, L, exact, direct=False, affine=False):
    # the transient and recorded periods are run-time values (one compiled kernel
    # serves every run length); the steps per period stay a compile-time constant:
    # read from the table at run time, the smooth lane step cost 1.4x
    # (benchmarks/crossing_cost.py --lanes 8, 1 thread: 18.7 against 13.4 ns)
    pc = pieces(model, N, ntan, max_events, exact, direct)
    ti = pc.ti
    warnings.filterwarnings("ignore", message=".*elements.*")  # large static lane matrices are intended
    ns, nsf, npar, nY = pc.ns, pc.nsf, pc.npar, pc.nY
    ds = model.display_state
    nd = ti.types.ndarray()
    S = ti.static

    @ti.func
    def lane(X, l: ti.template(), n: ti.template()):
        return ti.Vector([X[l, _i] for _i in S(range(n))], dt=ti.f64)

    @ti.func
    def lane_Y(Yl, l: ti.template()):
        return ti.Matrix([[Yl[l, _i * nY + _j] for _j in S(range(nY))] for _i in S(range(ns))], dt=ti.f64)

    @ti.func
    def store(X1: ti.template(), F1: ti.template(), Y1: ti.template(), l: ti.template(), x1, f1, y1):
        for i in S(range(ns)):
            X1[l, i] = x1[i]
            F1[l, i] = f1[i]
        if S(ntan > 0):
            for i, jj in S(ti.ndrange(ns, nY)):
                Y1[l, i * nY + jj] = y1[i, jj]

    @ti.func
    def spill(g, X, K1, X1, F1, S_, Yl, Y1, NEED, wx: ti.template(), wk: ti.template(), wx1: ti.template(),
              wf1: ti.template(), wside: ti.template(), wY: ti.template(), wY1: ti.template(), wst: ti.template()):
        for l in S(range(L)):
            wst[g, l] = -1
            if NEED[l] != 0:
                wst[g, l] = 0
                for i in S(range(ns)):
                    wx[g, l, i] = X[l, i]
                    wk[g, l, i] = K1[l, i]
                    wx1[g, l, i] = X1[l, i]
                    wf1[g, l, i] = F1[l, i]
                for k in S(range(nsf)):
                    wside[g, l, k] = S_[l, k]
                for i in S(range(ns * nY)):
                    wY[g, l, i] = Yl[l, i]
                    wY1[g, l, i] = Y1[l, i]

    @ti.func
    def located(g, j, h, p, q, rec, tab: ti.template(), gmem: ti.template(), cross: ti.template(),
                wx: ti.template(), wk: ti.template(), wx1: ti.template(), wf1: ti.template(), wside: ti.template(),
                wY: ti.template(), wY1: ti.template(), wst: ti.template()):
        """The crossing path for each spilled lane (one inlined copy, a runtime loop)."""
        n = 0
        for l in range(L):
            if wst[g, l] == 0:
                n += 1
                x = ti.Vector([wx[g, l, i] for i in S(range(ns))], dt=ti.f64)
                kx = ti.Vector([wk[g, l, i] for i in S(range(ns))], dt=ti.f64)
                x1 = ti.Vector([wx1[g, l, i] for i in S(range(ns))], dt=ti.f64)
                f1 = ti.Vector([wf1[g, l, i] for i in S(range(ns))], dt=ti.f64)
                sd = ti.Vector([wside[g, l, k] for k in S(range(nsf))], dt=ti.f64)
                Yv = ti.Matrix([[wY[g, l, i * nY + jj] for jj in S(range(nY))] for i in S(range(ns))], dt=ti.f64)
                Y1v = ti.Matrix([[wY1[g, l, i * nY + jj] for jj in S(range(nY))] for i in S(range(ns))], dt=ti.f64)
                xn, fn, Yn, sd, st = pc.crossing_path(x, kx, x1, f1, Yv, Y1v, sd, p, tab, q, j, h, cross,
                                                      gmem[g, l], rec)
                for i in S(range(ns)):
                    wx1[g, l, i] = xn[i]
                    wf1[g, l, i] = fn[i]
                for k in S(range(nsf)):
                    wside[g, l, k] = sd[k]
                for i, jj in S(ti.ndrange(ns, nY)):
                    wY1[g, l, i * nY + jj] = Yn[i, jj]
                wst[g, l] = 1 + st
        return n

    @ti.func
    def unspill(g, X1, F1, S_, Y1, FL, NEED, wx1: ti.template(), wf1: ti.template(), wside: ti.template(),
                wY1: ti.template(), wst: ti.template()):
        for l in S(range(L)):
            if NEED[l] != 0:
                for i in S(range(ns)):
                    X1[l, i] = wx1[g, l, i]
                    F1[l, i] = wf1[g, l, i]
                for k in S(range(nsf)):
                    S_[l, k] = wside[g, l, k]
                for i in S(range(ns * nY)):
                    Y1[l, i] = wY1[g, l, i]
                if wst[g, l] > 1:
                    FL[l] = wst[g, l] - 1
        return X1, F1, S_, Y1, FL

    @ti.func
    def period_end(Yl, LV, LS, FL, MB, rec, strobe: ti.template(), mono: ti.template(), X):
        for l in S(range(L)):
            if FL[l] == 0:
                mb = MB[l]
                if S(ntan > 0):
                    nrm = 0.0
                    if S(ntan == ns):
                        # this period's monodromy: carry one vector through the product (LLE)
                        wv = ti.Vector([0.0 for _i in S(range(ns))], dt=ti.f64)
                        for i, jj in S(ti.ndrange(ns, ns)):
                            wv[i] += Yl[l, i * nY + jj] * LV[l, jj]
                        nrm = wv.norm()
                        for i in S(range(ns)):
                            LV[l, i] = wv[i] / nrm
                        for i, jj in S(ti.ndrange(ns, ns)):
                            mono[mb, i, jj] = Yl[l, i * nY + jj]
                    else:
                        for i in S(range(ns)):
                            nrm += Yl[l, i * nY] * Yl[l, i * nY]
                        nrm = ti.sqrt(nrm)
                        for i in S(range(ns)):
                            Yl[l, i * nY] = Yl[l, i * nY] / nrm
                    if rec >= 0:
                        LS[l] += ti.log(nrm)
                if rec >= 0:
                    for i in S(range(ns)):
                        strobe[mb, rec, i] = X[l, i]
        return Yl, LV, LS

    @ti.kernel
    def run(P: nd, tab: nd, Hs: nd, gpt: nd, gmem: nd, gact: nd, x0: nd, s0: nd, strobe: nd, cross: nd,
            xmin: nd, xmax: nd, flag: nd, lle: nd, xf: nd, sf: nd, mono: nd,
            wx: nd, wk: nd, wx1: nd, wf1: nd, wside: nd, wY: nd, wY1: nd, wst: nd, diag: nd, aff: nd, ntr: ti.i32):
        M = strobe.shape[1]  # recorded periods
        for g in range(gpt.shape[0]):
            q = gpt[g]
            p = ti.Vector([P[q, i] for i in S(range(npar))], dt=ti.f64)
            h = Hs[q]
            MB = ti.Vector([gmem[g, l] for l in S(range(L))], dt=ti.i32)
            X = ti.Matrix([[x0[MB[l], i] for i in S(range(ns))] for l in S(range(L))], dt=ti.f64)
            S_ = ti.Matrix([[s0[MB[l], k] for k in S(range(max(nsf, 1)))] for l in S(range(L))], dt=ti.f64)
            Yl = ti.Matrix([[1.0 if (i == j) else 0.0 for i in S(range(ns)) for j in S(range(nY))]
                            for l in S(range(L))], dt=ti.f64)
            FL = ti.Vector([ti.select(gact[g, l] != 0, 0, -1) for l in S(range(L))], dt=ti.i32)
            LO = ti.Vector([math.inf for l in S(range(L))], dt=ti.f64)
            HI = ti.Vector([-math.inf for l in S(range(L))], dt=ti.f64)
            LS = ti.Vector([0.0 for l in S(range(L))], dt=ti.f64)
            c00 = pc.row(tab, q, 0)
            K1 = ti.Matrix.zero(ti.f64, L, ns)
            for l in S(range(L)):
                f = pc.frhs(lane(X, l, ns), c00, lane(S_, l, nsf), p)
                for i in S(range(ns)):
                    K1[l, i] = f[i]
            nslow = 0
            nneed = 0
            LV = ti.Matrix([[1.0 if i == 0 else 0.0 for i in S(range(ns))] for _l in S(range(L))], dt=ti.f64)
            for per in range(ntr + M):
                rec = per - ntr
                if S(ntan == ns):
                    for l in S(range(L)):
                        for i, j in S(ti.ndrange(ns, ns)):
                            Yl[l, i * nY + j] = 1.0 if i == j else 0.0
                for j in range(N):
                    # the smooth step of every lane, branch-free and inline: as a ti.func returning
                    # the lane matrices it ran 2x slower (benchmarks/crossing_cost.py, smooth rows)
                    c0, ch, c1 = pc.row(tab, q, 2 * j), pc.row(tab, q, 2 * j + 1), pc.row(tab, q, 2 * j + 2)
                    CF = ti.Matrix.zero(ti.f64, L if affine else 1, pc.naff if affine else 1)
                    if S(affine):
                        # every lane's step-map coefficients; when the lanes share one side combination
                        # (members of a point on one attractor mostly do) its row is read once for all,
                        # without the per-lane tree of selects (AVX2 blends: without AVX-512 the tree cost
                        # as much as the map, benchmarks/map_floor.py)
                        # (a lane that is done, flagged or padding, takes whatever it is given: its step is
                        # discarded)
                        cb0 = pc.combo_of(lane(S_, 0, nsf))
                        uni = 1
                        for l in S(range(1, L)):
                            uni = ti.select(pc.combo_of(lane(S_, l, nsf)) == cb0 or FL[l] != 0, uni, 0)
                        if uni == 1:
                            for i in S(range(pc.naff)):
                                v = aff[q, j, cb0, i]
                                for l in S(range(L)):
                                    CF[l, i] = v
                        else:
                            AR = pc.affine_row(aff, q, j)
                            for l in S(range(L)):
                                cf = pc.affine_coefs(AR, lane(S_, l, nsf))
                                for i in S(range(pc.naff)):
                                    CF[l, i] = cf[i]
                    X1 = ti.Matrix.zero(ti.f64, L, ns)
                    F1 = ti.Matrix.zero(ti.f64, L, ns)
                    Y1 = Yl
                    NEED = ti.Vector([0 for _l in S(range(L))], dt=ti.i32)
                    for l in S(range(L)):
                        x = lane(X, l, ns)
                        k1 = lane(K1, l, ns)
                        sd = lane(S_, l, nsf)
                        if S(locate or nsf == 0):
                            x1, y1 = x, lane_Y(Yl, l)
                            if S(affine):  # piecewise-affine model: the step's map from the table
                                x1, y1 = pc.affine_by(lane(CF, l, pc.naff), x, y1)
                            else:
                                x1, y1 = pc.rk4(x, k1, y1, c0, ch, c1, sd, p, h)
                            f1 = pc.frhs(x1, c1, sd, p)
                            if S(nsf > 0):
                                # the hull test inline (as a ti.func call it cost 1.3x here); compare and
                                # select, not ti.min/ti.max: the same decisions without min/max's NaN
                                # ordering (tests/engine/test_builder.py: equal on every special value;
                                # a NaN state differs only in d0 and is flagged by health anyway)
                                nd_ = 0
                                for k in S(range(nsf)):
                                    sk = sd[k]
                                    d0 = sk * pc.gk(k, x, p)
                                    d0 = ti.select(d0 > 0.0, d0, 0.0)
                                    d1 = sk * pc.gk(k, x1, p)
                                    b1 = d0 + sk * pc.rk(k, x, k1, p) * h / 3.0
                                    b2 = d1 - sk * pc.rk(k, x1, f1, p) * h / 3.0
                                    nd_ = nd_ + ti.select((d1 < 0.0) | (b1 < 0.0) | (b2 < 0.0), 1, 0)
                                NEED[l] = ti.select(FL[l] == 0, nd_, 0)
                            store(X1, F1, Y1, l, x1, f1, y1)
                        else:  # locate = False: RK4 through the kinks, sides from the sign of g
                            x1, y1 = x, lane_Y(Yl, l)
                            if FL[l] == 0:
                                x1, y1, sd = pc.plain_step(x, y1, sd, p, tab, q, j, h, cross, MB[l], rec)
                                for k in S(range(nsf)):
                                    S_[l, k] = sd[k]
                            store(X1, F1, Y1, l, x1, pc.frhs(x1, c1, sd, p), y1)
                    if S(locate and nsf > 0):
                        if NEED.sum() > 0:
                            nneed += NEED.sum()
                            spill(g, X, K1, X1, F1, S_, Yl, Y1, NEED, wx, wk, wx1, wf1, wside, wY, wY1, wst)
                            nslow += located(g, j, h, p, q, rec, tab, gmem, cross, wx, wk, wx1, wf1, wside, wY,
                                             wY1, wst)
                            X1, F1, S_, Y1, FL = unspill(g, X1, F1, S_, Y1, FL, NEED, wx1, wf1, wside, wY1, wst)
                    AL = ti.Vector([0 for _l in S(range(L))], dt=ti.i32)
                    for l in S(range(L)):
                        # alive at the step start: FL may have been set by this step's crossing path
                        alive = FL[l] == 0 or NEED[l] != 0
                        AL[l] = ti.select(alive, 1, 0)
                        for i in S(range(ns)):
                            X[l, i] = ti.select(alive, X1[l, i], X[l, i])
                            K1[l, i] = ti.select(alive, F1[l, i], K1[l, i])
                        if S(ntan > 0):
                            for i in S(range(ns * nY)):
                                Yl[l, i] = ti.select(alive, Y1[l, i], Yl[l, i])
                        FL[l] = ti.select(alive, pc.health(lane(X1, l, ns), FL[l], diverge_at), FL[l])
                    if rec >= 0:
                        # the range of the display state over the recorded periods: a uniform branch
                        # (the transient skips it) and compare-select, not ti.min/ti.max, whose NaN
                        # ordering kept this block scalar; inline in the lane loop above it ran 1.2x
                        # slower (benchmarks/crossing_cost.py --clock cpu, smooth 4.5 against 5.4 ns)
                        for l in S(range(L)):
                            xd = X1[l, ds]
                            LO[l] = ti.select(AL[l] != 0 and xd < LO[l], xd, LO[l])
                            HI[l] = ti.select(AL[l] != 0 and xd > HI[l], xd, HI[l])
                Yl, LV, LS = period_end(Yl, LV, LS, FL, MB, rec, strobe, mono, X)
            for l in S(range(L)):
                if gact[g, l] != 0:
                    mb = MB[l]
                    flag[mb] = FL[l]
                    xmin[mb] = LO[l]
                    xmax[mb] = HI[l]
                    lle[mb] = LS[l] / (M * h * N) if FL[l] == 0 else ti.math.nan
                    for i in S(range(ns)):
                        xf[mb, i] = X[l, i]
                    for k in S(range(nsf)):
                        sf[mb, k] = S_[l, k]
            diag[g, 0] = nneed
            diag[g, 1] = nslow

    return run


def run_ensemble_lanes(model, P: np.ndarray, x0: np.ndarray, scheme, point_index: np.ndarray | None = None,
                       side0: np.ndarray | None = None, lanes: int = DEFAULT_LANES, exact: bool = False,
                       diagnostics: bool = False, affine="auto") -> dict:
    """Integrate an ensemble with the lane-vectorized kernel.

    Same arguments and returned dict as
    :func:`gearti.kernels.ensemble.run_ensemble`. ``lanes``: members per
    group (one parameter point per group). ``exact``: every crossing
    refined by recomputed sub-steps with the model's direct terms (the
    algorithm of :mod:`gearti.integrate`). ``diagnostics``: add
    ``lane_steps_located`` (lane-steps sent to the crossing path).
    ``affine``: as in :func:`~gearti.kernels.ensemble.run_ensemble`.
    """
    P, x0, point_index, side0, ntan = prepare(model, P, x0, scheme, point_index, side0)
    nmem = x0.shape[0]
    L = int(lanes)
    if not 1 <= L <= 64:
        raise ValueError(f"lanes = {lanes!r} must be in [1, 64]")
    N = scheme.steps_per_period
    ns, nsf = model.n_state, model.n_surfaces
    tab, H = tabulate_terms(model, P, N)
    out = outputs(model, nmem, scheme, ntan)
    diag = None
    if nmem:
        aff_on, aff = step_maps(model, P, tab, H, N, nmem, scheme.locate, exact, affine)
        k = _build(model, N, ntan, bool(scheme.locate), scheme.max_events, float(scheme.diverge_at), L, bool(exact),
                   use_direct_terms(model, P, N, tab, H), aff_on)
        gpt, gmem, gact = group_members(point_index, L)
        ng = gpt.shape[0]
        nY = max(ntan, 1)
        nsf1 = max(nsf, 1)
        w = [np.zeros((ng, L, ns)) for _ in range(4)] + [np.zeros((ng, L, nsf1))] + \
            [np.zeros((ng, L, ns * nY)) for _ in range(2)] + [np.zeros((ng, L), dtype=np.int32)]
        diag = np.zeros((ng, 2), dtype=np.int64)
        with light_compile(model, lanes=True):
            k(P, tab, H, gpt, gmem, gact, x0, side0 if nsf else np.zeros((nmem, 1)), out["strobe"],
              out["crossings"], out["xmin"], out["xmax"], out["flag"], out["lle"], out["x_final"], out["side_final"],
              out["monodromy"], *w, diag, aff, int(scheme.transient))
    out = finish(model, out, ntan)
    if diagnostics and diag is not None:
        out["lane_steps_located"] = int(diag[:, 0].sum())
    return out
