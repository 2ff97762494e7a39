"""Early-stopping basin kernel (Taichi, CPU, float64).

The lesson of Attractors.jl (Datseris & Wagemakers 2022, recurrences on a
cell grid): a member of a basin ensemble need not run a fixed horizon; it
stops as soon as its stroboscopic point has settled on a *known* attractor,
so the cost of a basin follows the settling time of each initial condition.

Known attractors are given as a hashed set of section cells: the state
space at the section is cut into boxes of side ``cell`` (per state); every
cell that an attractor's section points occupy (and its neighbours, see
:func:`gearti.analysis.basins.attractor_cells`) maps to that attractor's
index. After each forcing period the member looks up the cell of its
section point; ``k`` consecutive periods in cells of the same attractor
assign it. Members that have not settled after ``max_periods`` stop with
label ``-2`` (the driver resolves them); diverged members get ``-1``.

The table is an open-addressing hash (linear probing) of
``(parameter point, cell index per state) -> attractor``, so one kernel
call can hold members of many parameter points. :func:`cell_hash` is the
numpy twin of the kernel's hash (both use 32-bit wrapping arithmetic).

Integration is the event-located RK4 step of :mod:`gearti.kernels.builder`
(``step_member``, the same piece the ensemble kernel uses): fixed steps on
the tabulated terms, Bezier-hull no-crossing test, the crossing path when
it fails.
"""

from functools import lru_cache

import numpy as np

from .builder import compile_light, light_compile, pieces, step_maps, tabulate_terms, use_direct_terms

__all__ = ["run_basin_kernel", "cell_hash", "cell_index", "HASH_PRIMES", "EMPTY", "UNSETTLED"]

HASH_PRIMES = (2654435761, 73856093, 19349663, 83492791, 49979687, 3331333, 1645333507, 805306457, 1226959)
EMPTY = -1       # empty hash slot
UNSETTLED = -2   # label of a member that did not settle within max_periods
MAX_PROBE = 64
CELL_LIMIT = 1 << 29  # section points beyond this many cells from the origin are never looked up


def cell_index(x, lo, inv_h):
    """Integer cell of each state (..., ns) -> (..., ns) int64."""
    return np.floor((np.asarray(x, float) - lo) * inv_h).astype(np.int64)


def cell_hash(point, cells):
    """32-bit hash of (point, cells (..., ns)) as in the kernel."""
    cells = np.asarray(cells, dtype=np.int64)
    m32 = np.uint64(0xFFFFFFFF)
    h = (np.asarray(point, dtype=np.int64).astype(np.uint64) * np.uint64(HASH_PRIMES[0])) & m32
    for i in range(cells.shape[-1]):
        c = cells[..., i].astype(np.uint64) & m32
        h = h ^ ((c * np.uint64(HASH_PRIMES[1 + i % (len(HASH_PRIMES) - 1)])) & m32)
    return h


@lru_cache(maxsize=None)
def _build(model, N, max_events, diverge_at, direct=False, affine=False, light=False):
    pc = pieces(model, N, 0, max_events, False, direct)
    ti = pc.ti
    ns, nsf, npar = pc.ns, pc.nsf, pc.npar
    nd = ti.types.ndarray()
    p0 = int(HASH_PRIMES[0])
    pr = [int(HASH_PRIMES[1 + i % (len(HASH_PRIMES) - 1)]) for i in range(ns)]  # per state, as cell_hash

    @ti.func
    def lookup(q, x, lo: ti.template(), ih: ti.template(), hkey: ti.template(), hval: ti.template()):
        ok = 1
        c = ti.Vector([0 for _ in ti.static(range(ns))], dt=ti.i32)
        for i in ti.static(range(ns)):
            v = ti.floor((x[i] - lo[i]) * ih[i])
            if not (ti.abs(v) < CELL_LIMIT):
                ok = 0
            else:
                c[i] = ti.cast(v, ti.i32)
        a = -1
        if ok == 1:
            hh = ti.cast(q, ti.u32) * ti.u32(p0)
            for i in ti.static(range(ns)):
                hh = hh ^ (ti.cast(c[i], ti.u32) * ti.u32(pr[i]))
            mask = ti.cast(hval.shape[0] - 1, ti.u32)
            searching = 1
            for probe in range(MAX_PROBE):
                if searching == 1:
                    slot = ti.cast((hh + ti.cast(probe, ti.u32)) & mask, ti.i32)
                    v = hval[slot]
                    if v == EMPTY:
                        searching = 0
                    else:
                        same = 1 if hkey[slot, 0] == q else 0
                        for i in ti.static(range(ns)):
                            if hkey[slot, 1 + i] != c[i]:
                                same = 0
                        if same == 1:
                            a = v
                            searching = 0
        return a

    @ti.func
    def streak(a, last, cnt):
        # consecutive-period counter: +1 when label a repeats, 1 on a new label, 0 on none
        out = 0
        if a >= 0 and a == last:
            out = cnt + 1
        elif a >= 0:
            out = 1
        return out

    @ti.kernel
    def run(P: nd, tab: nd, Hs: nd, pt: nd, x0: nd, s0: nd, lo: nd, ih: nd, hkey: nd, hval: nd,
            kreq: nd, sticky: nd, maxp: ti.i32, stop: ti.i32, label: nd, nper: nd, xf: nd, sf: nd, dummy: nd, byg: nd,
            grid: nd, geo: nd, gix: ti.i32, giy: ti.i32, use_grid: ti.i32, kgrid: ti.i32, aff: nd):
        for mbr in range(pt.shape[0]):
            q = pt[mbr]
            p = ti.Vector([P[q, i] for i in ti.static(range(npar))], dt=ti.f64)
            h = Hs[q]
            x = ti.Vector([x0[mbr, i] for i in ti.static(range(ns))], dt=ti.f64)
            side = ti.Vector([s0[mbr, k] for k in ti.static(range(max(nsf, 1)))], dt=ti.f64)
            Y = ti.Matrix.zero(ti.f64, ns, 1)
            k1 = pc.frhs(x, pc.row(tab, q, 0), side, p)
            lab = UNSETTLED
            last = -1
            cnt = 0
            clast = -1
            ccnt = 0
            gcnt = 0
            glast = -1
            per = 0
            for _per in range(maxp):
                if lab != UNSETTLED:
                    continue
                for j in range(N):
                    if lab == UNSETTLED:
                        x, k1, Y, side, st = pc.step_member(x, k1, Y, side, p, tab, q, j, h, dummy, mbr, -1,
                                                                      aff, affine)
                        if st != 0:
                            lab = -1
                        for i in ti.static(range(ns)):
                            if not (x[i] == x[i]) or ti.abs(x[i]) > diverge_at:
                                lab = -1
                per += 1
                if lab == UNSETTLED:
                    a = lookup(q, x, lo, ih, hkey, hval)
                    cnt = streak(a, last, cnt)
                    last = a
                    # streak of a sticky (chaotic) attractor: cells of other, non-sticky
                    # attractors (periodic orbits inside its band) neither break nor extend it
                    if a < 0:
                        ccnt = 0
                        clast = -1
                    elif sticky[a] == 1:
                        ccnt = streak(a, clast, ccnt)
                        clast = a
                    if stop == 1 and a >= 0 and cnt >= kreq[a]:
                        lab = a
                    if stop == 1 and lab == UNSETTLED and clast >= 0:
                        if ccnt >= kreq[clast]:
                            lab = clast
                    if stop == 1 and use_grid == 1 and lab == UNSETTLED:
                        # basin-cell reuse: the section point lies in a square of the
                        # labelled coarse grid whose four corners share one attractor
                        xu = 0.0
                        xv = 0.0
                        for i in ti.static(range(ns)):
                            if i == gix:
                                xu = x[i]
                            if i == giy:
                                xv = x[i]
                        u = (xu - geo[0]) / geo[1]
                        v = (xv - geo[2]) / geo[3]
                        g = -1
                        if u >= 0.0 and v >= 0.0 and u < grid.shape[1] - 1 and v < grid.shape[0] - 1:
                            j0 = ti.cast(ti.floor(u), ti.i32)
                            i0 = ti.cast(ti.floor(v), ti.i32)
                            g = grid[i0, j0]
                            if not (grid[i0 + 1, j0] == g and grid[i0, j0 + 1] == g and grid[i0 + 1, j0 + 1] == g):
                                g = -1
                        gcnt = streak(g, glast, gcnt)
                        glast = g
                        if gcnt >= kgrid:
                            lab = g
                            byg[mbr] = 1
            if lab == UNSETTLED and last >= 0:  # early stopping off: label at the horizon
                if cnt >= kreq[last]:
                    lab = last
            label[mbr] = lab
            nper[mbr] = per
            for i in ti.static(range(ns)):
                xf[mbr, i] = x[i]
            for k in ti.static(range(nsf)):
                sf[mbr, k] = side[k]

    return run


def _grid_args(label_grid, k_reuse):
    if label_grid is None:
        return np.full((2, 2), -1, np.int32), np.array([0.0, 1.0, 0.0, 1.0]), 0, 1, 0, 1
    g, geo, (ix, iy) = label_grid
    return (np.ascontiguousarray(g, dtype=np.int32), np.ascontiguousarray(geo, dtype=np.float64), int(ix), int(iy), 1,
            int(k_reuse))


def run_basin_kernel(model, P, x0, point_index, table, *, steps_per_period=64, k_settle=4, max_periods=400,
                     early_stop=True, max_events=8, diverge_at=1e6, side0=None, label_grid=None, k_reuse=1,
                     sticky=None, affine="auto", light=None):
    """Integrate members until each settles on an attractor of ``table``.

    P: (npts, n_params) packed; x0: (nmem, n_state); point_index: (nmem,);
    table: dict with ``lo``, ``inv_h`` (n_state,), ``keys`` (H, 1 + n_state)
    int32 and ``values`` (H,) int32 (H a power of two; see
    :func:`gearti.analysis.basins.build_table`).
    k_settle: consecutive periods in one attractor's cells that settle a
    member, an int or one per attractor index (e.g. longer for chaotic
    attractors). early_stop False: every member runs ``max_periods`` and is
    labelled by its last ``k_settle`` periods (the fixed-horizon baseline).
    sticky: per attractor, 1 for a chaotic one whose consecutive count is
    neither broken nor advanced by cells of non-sticky (periodic)
    attractors, which take precedence in shared cells.
    label_grid: optional ``(labels (ny, nx) int, (x0, dx, y0, dy), (ix, iy))``,
    a labelled grid of initial conditions in state coordinates ix, iy (all
    other states equal to the grid's): a member whose section point lies,
    ``k_reuse`` periods in a row, in grid squares whose four corners carry
    one attractor takes that label (Attractors.jl's reuse of labelled
    cells, ``consecutive_basin_steps``; only meaningful when the grid spans
    the whole section, n_state = 2).

    Returns ``label`` (nmem,) int32 (attractor index, -1 diverged / event
    overflow, -2 not settled), ``periods`` (nmem,) periods integrated,
    ``x_final``, ``side_final``, ``by_reuse`` (1 where the label came from
    ``label_grid``), ``member_steps`` (total RK4 grid steps).
    """
    P = np.ascontiguousarray(P, dtype=np.float64).reshape(-1, model.n_params)
    x0 = np.ascontiguousarray(x0, dtype=np.float64).reshape(-1, model.n_state)
    nmem, ns, nsf = x0.shape[0], model.n_state, model.n_surfaces
    pi = np.ascontiguousarray(point_index, dtype=np.int32).reshape(nmem)
    if side0 is None:
        side0 = model.initial_side(tuple(x0.T), [P[pi, i] for i in range(model.n_params)]).T
    s0 = np.ascontiguousarray(np.asarray(side0, dtype=np.float64).reshape(nmem, nsf) if nsf else np.zeros((nmem, 1)))
    tab, H = tabulate_terms(model, P, steps_per_period)
    N = int(steps_per_period)
    aff_on, aff = step_maps(model, P, tab, H, N, nmem, affine=affine)
    light = compile_light(model, nmem * N * int(max_periods), light)  # the most it can run
    k = _build(model, N, int(max_events), float(diverge_at), use_direct_terms(model, P, N, tab, H), aff_on, light)
    out = dict(label=np.zeros(nmem, np.int32), periods=np.zeros(nmem, np.int32), x_final=np.zeros((nmem, ns)),
               side_final=np.zeros((nmem, max(nsf, 1))), by_reuse=np.zeros(nmem, np.int32))
    keys = np.ascontiguousarray(table["keys"], dtype=np.int32)
    vals = np.ascontiguousarray(table["values"], dtype=np.int32)
    if vals.shape[0] & (vals.shape[0] - 1):
        raise ValueError("hash table size must be a power of two")
    n_att = int(max(vals.max(initial=-1) + 1, 1))
    kreq = np.ascontiguousarray(np.broadcast_to(np.asarray(k_settle, dtype=np.int32), (n_att,)) if np.ndim(k_settle) == 0
                                else np.asarray(k_settle, dtype=np.int32))
    if len(kreq) < n_att:
        raise ValueError(f"k_settle: {len(kreq)} values for {n_att} attractors")
    stk = np.zeros(len(kreq), np.int32) if sticky is None else np.ascontiguousarray(sticky, dtype=np.int32)
    if nmem:
        with light_compile(model, light=light):
            k(P, tab, H, pi, x0, s0, np.ascontiguousarray(table["lo"], dtype=np.float64),
              np.ascontiguousarray(table["inv_h"], dtype=np.float64), keys, vals, kreq, stk, int(max_periods),
              1 if early_stop else 0, out["label"], out["periods"], out["x_final"], out["side_final"],
              np.zeros((1, 1, max(nsf, 1), 2), dtype=np.int32), out["by_reuse"], *_grid_args(label_grid, k_reuse), aff)
    out["side_final"] = out["side_final"][:, :nsf]
    out["member_steps"] = int(out["periods"].astype(np.int64).sum()) * int(steps_per_period)
    return out
