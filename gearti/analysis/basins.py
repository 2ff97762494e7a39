"""Basins of attraction at the stroboscopic section, with early stopping.

``basin(model, params, x_axis, y_axis)`` labels every cell of a grid of
initial conditions in two state coordinates (the others fixed at
``base_state``) with the attractor it settles on:

1. **discovery**: a strided sub-grid of members (``sample`` per axis) runs
   the ensemble kernel over a full transient with the LLE; the existing
   period detection, n-p-q counts and :func:`~gearti.analysis.periods.find_attractors`
   give the attractor list (periodic with n-p-q, chaotic);
2. **recurrence table**: the section cells (side ``cell``) that each
   attractor's section points occupy, with their neighbours (periodic) or
   the cells its recorded points visit (chaotic), go into a hash table
   (:func:`build_table`);
3. **early-stopping pass**: every member runs
   :func:`gearti.kernels.basins.run_basin_kernel` and stops once it has
   spent ``k_settle`` consecutive periods in cells of one attractor. For a
   2-state model (the section is the grid plane) this runs in two passes:
   a coarse lattice (every ``reuse``-th cell) first, then the rest, where a
   member also stops when its section point falls in a lattice square whose
   four corners carry the same label (Attractors.jl's reuse of labelled
   cells: a trajectory that enters a basin's interior is in that basin);
4. **resolution**: members that did not settle run on with the ensemble
   kernel (LLE, period detection); a periodic one whose section points
   fall in a known attractor's cells takes that label, otherwise it adds a
   new attractor (found late); a chaotic one joins the chaotic attractor.
   What is still unresolved, and every diverged member, is ``-1``.

Basin fractions come with two uncertainties: ``binomial`` (the cells as
independent samples, sqrt(f (1 - f) / N)) and ``boundary`` (half the
fraction of the attractor's cells that touch another label: the
pixelisation error of a smooth boundary, large for a fractal one);
``fraction_err`` is their quadrature sum.
"""
from __future__ import annotations

import json
import math
import time

import numpy as np
import xarray as xr

from .periods import MOTION_CODES, MOTION_NAMES, classify, detect_period, find_attractors, npq_counts, npq_label

__all__ = ["basin", "build_table", "attractor_points", "basin_fractions", "continuation_check",
           "lookup_cells"]


def _stencil(ns, r=1):
    g = np.meshgrid(*[np.arange(-r, r + 1)] * ns, indexing="ij")
    return np.stack([a.ravel() for a in g], axis=-1)


def build_table(points_by_attractor, cell, lo, point=0, neighbours=1, load=0.25, owners=None):
    """Hash table of section cells -> attractor index.

    points_by_attractor: list of (m_a, ns) arrays of section points. Each
    point marks its cell and the ``(2 neighbours + 1)**ns`` block around it.
    owners: the attractor index of each entry (default 0, 1, ...); point:
    the parameter-point index of the table, or one per entry (tables of
    several parameter points in one). A cell claimed by two attractors
    keeps the first (the count of such clashes is returned in ``clashes``).
    """
    from ..kernels.basins import EMPTY, MAX_PROBE, cell_hash, cell_index

    ns = len(lo)
    h = np.broadcast_to(np.asarray(cell, float), (ns,))
    inv_h = 1.0 / h
    st = _stencil(ns, neighbours)
    n_e = len(points_by_attractor)
    owners = list(range(n_e)) if owners is None else list(owners)
    pts_of = list(np.broadcast_to(np.asarray(point), (n_e,))) if n_e else []
    cells, owner, where = [], [], []
    for a, q, pts in zip(owners, pts_of, points_by_attractor):
        pts = np.asarray(pts, float).reshape(-1, ns)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if not len(pts):
            continue
        c = cell_index(pts, lo, inv_h)
        c = np.unique((c[:, None, :] + st[None]).reshape(-1, ns), axis=0)
        cells.append(c)
        owner.append(np.full(len(c), a, np.int32))
        where.append(np.full(len(c), q, np.int64))
    cells = np.concatenate(cells) if cells else np.zeros((0, ns), np.int64)
    owner = np.concatenate(owner) if owner else np.zeros(0, np.int32)
    where = np.concatenate(where) if where else np.zeros(0, np.int64)
    size = 1 << max(8, int(math.ceil(math.log2(max(len(cells), 1) / load))))
    keys = np.zeros((size, 1 + ns), np.int32)
    vals = np.full(size, EMPTY, np.int32)
    hs = cell_hash(where, cells).astype(np.int64)
    clashes = 0
    for c, a, q, hh in zip(cells, owner, where, hs):
        for probe in range(MAX_PROBE):
            s = (hh + probe) & (size - 1)
            if vals[s] == EMPTY:
                keys[s, 0] = q
                keys[s, 1:] = c
                vals[s] = a
                break
            if keys[s, 0] == q and np.array_equal(keys[s, 1:], c):
                clashes += int(vals[s] != a)
                break
        else:  # pragma: no cover - load factor 0.25 never fills a probe run
            raise RuntimeError("basin hash table: probe run full")
    return dict(lo=np.asarray(lo, float), inv_h=inv_h, keys=keys, values=vals, n_cells=len(cells), clashes=clashes)


def lookup_cells(table, x, point=0):
    """Attractor index of the cell of each point x (..., ns) (-1: none) at
    parameter point(s) ``point`` (scalar or one per point); the numpy twin of
    the kernel lookup."""
    from ..kernels.basins import EMPTY, MAX_PROBE, cell_hash, cell_index

    x = np.asarray(x, float)
    flat = x.reshape(-1, x.shape[-1])
    out = np.full(len(flat), -1, np.int32)
    ok = np.all(np.isfinite(flat), axis=1)
    c = np.zeros(flat.shape, np.int64)
    c[ok] = cell_index(flat[ok], table["lo"], table["inv_h"])
    qs = np.broadcast_to(np.asarray(point, np.int64), (len(flat),))
    hs = cell_hash(qs, c).astype(np.int64)
    size = len(table["values"])
    for i in np.nonzero(ok)[0]:
        for probe in range(MAX_PROBE):
            s = (hs[i] + probe) & (size - 1)
            v = table["values"][s]
            if v == EMPTY:
                break
            if table["keys"][s, 0] == qs[i] and np.array_equal(table["keys"][s, 1:], c[i]):
                out[i] = v
                break
    return out.reshape(x.shape[:-1])


def attractor_points(strobe, member_att, table, n_att):
    """Section points of each attractor: the last n samples of its first
    member (periodic), all recorded samples of its members (chaotic /
    quasi-periodic)."""
    out = []
    for a in range(n_att):
        idx = np.nonzero(member_att == a)[0]
        if table["motion"][a] == MOTION_CODES["periodic"]:
            n = int(table["n"][a])
            out.append(strobe[idx[0], -n:])
        else:
            out.append(strobe[idx].reshape(-1, strobe.shape[-1]))
    return out


def _analyse(res, an, model):
    period = detect_period(res["strobe"], an["period_tol"], an["max_period"])
    motion = classify(period, res["flag"], res.get("lle"), an["lle_tol"])
    p, q = npq_counts(res["crossings"], period, model.npq_surfaces)
    return period, motion, p, q


def basin_fractions(labels, n_att):
    """Fractions and uncertainties per label (attractors 0..n_att-1, then -1)."""
    lab = np.asarray(labels)
    N = lab.size
    cats = list(range(n_att)) + [-1]
    # cells with a 4-neighbour of another label
    diff = np.zeros(lab.shape, bool)
    if lab.ndim == 2:
        dx = lab[1:, :] != lab[:-1, :]
        dy = lab[:, 1:] != lab[:, :-1]
        diff[1:, :] |= dx
        diff[:-1, :] |= dx
        diff[:, 1:] |= dy
        diff[:, :-1] |= dy
    f = np.array([(lab == c).sum() / N for c in cats])
    binom = np.sqrt(f * (1 - f) / N)
    bnd = np.array([0.5 * (diff & (lab == c)).sum() / N for c in cats])
    return cats, f, binom, bnd, np.sqrt(binom ** 2 + bnd ** 2)


def basin(model, params, x_axis, y_axis, base_state=None, *, steps_per_period=64, cell=0.02, k_settle=4,
          max_periods=300, sample=24, transient=300, record=64, early_stop=True, period_tol=1e-6,
          max_period=24, lle_tol=2e-3, max_attractors=12, resolve_periods=200, reuse=4):
    """Basin of attraction over two state coordinates at the section.

    model: a GearModel or its name; params: dict of parameter values;
    x_axis, y_axis: ``(name, lo, hi, n)``, a state (initial state at the
    section) or a parameter (see :func:`_basin_with_params`); base_state:
    the other state components (default zeros). reuse: stride of the coarse lattice whose
    labels later members reuse (0: off; only for a 2-state model, whose
    section is the whole grid plane, and a lattice of at least 64 nodes per
    axis: a coarser one mislabels thin basin arms). Returns an ``xarray.Dataset`` (see the
    module docstring): ``label`` (y, x), ``settle_periods`` (y, x), the
    attractor table over ``attractor`` (``att_label``, ``att_n``, ``att_p``,
    ``att_q``, ``att_motion``, ``att_points`` (attractor, point, state),
    ``fraction``, ``fraction_err``, ...) and timing attrs.
    """
    from ..integrate import Scheme
    from ..kernels.basins import UNSETTLED, run_basin_kernel
    from ..kernels.ensemble import run_ensemble
    from ..models import get_model

    m = get_model(model) if isinstance(model, str) else model
    pd = m.resolve(params)
    P = m.pack(pd)[None]
    ns = m.n_state
    names = list(m.state_names)
    (xn, x0lo, x0hi, nx), (yn, y0lo, y0hi, ny) = x_axis, y_axis
    if xn not in names or yn not in names:
        return _basin_with_params(m, pd, x_axis, y_axis, base_state, steps_per_period=steps_per_period, cell=cell,
                                  k_settle=k_settle, max_periods=max_periods, sample=sample, transient=transient,
                                  record=record, early_stop=early_stop, period_tol=period_tol,
                                  max_period=max_period, lle_tol=lle_tol, max_attractors=max_attractors,
                                  resolve_periods=resolve_periods)
    ix, iy = names.index(xn), names.index(yn)
    xs, ys = np.linspace(x0lo, x0hi, int(nx)), np.linspace(y0lo, y0hi, int(ny))
    base = np.zeros(ns) if base_state is None else np.asarray(base_state, float)
    X0 = np.tile(base, (ny * nx, 1))
    X0[:, ix] = np.tile(xs, ny)
    X0[:, iy] = np.repeat(ys, nx)
    an = dict(period_tol=period_tol, max_period=max_period, lle_tol=lle_tol)
    timing = {}

    # 1. discovery on a strided sub-grid
    t0 = time.perf_counter()
    si = np.unique(np.linspace(0, ny - 1, min(sample, ny)).round().astype(int))
    sj = np.unique(np.linspace(0, nx - 1, min(sample, nx)).round().astype(int))
    sidx = (si[:, None] * nx + sj[None, :]).ravel()
    sch = Scheme(steps_per_period=steps_per_period, transient=transient, record=record, tangent=1)
    res = run_ensemble(m, P, X0[sidx], sch, point_index=np.zeros(len(sidx), np.int32))
    period, motion, p, q = _analyse(res, an, m)
    mem, tab, overflow = find_attractors(res["strobe"][None], period[None], motion[None], p[None], q[None],
                                         max_attractors, tol=max(1e3 * period_tol, 1e-6))
    mem, tab = mem[0], {k: v[0] for k, v in tab.items()}
    n_att = int((tab["motion"] != MOTION_CODES["unresolved"]).sum())
    att = dict(n=list(tab["n"][:n_att]), p=list(tab["p"][:n_att]), q=list(tab["q"][:n_att]),
               motion=list(tab["motion"][:n_att]), found=["discovery"] * n_att)
    pts = attractor_points(res["strobe"], mem, tab, n_att)
    lle_att = [float(np.nanmean(res["lle"][mem == a])) for a in range(n_att)]
    timing["discovery_s"] = time.perf_counter() - t0
    disc_steps = len(sidx) * steps_per_period * (transient + record)

    # 2. recurrence table
    lo = np.minimum(X0.min(axis=0), 0.0) - 10.0
    table = build_table(pts, cell, lo)

    # 3. early-stopping pass
    t0 = time.perf_counter()
    kw = dict(steps_per_period=steps_per_period, k_settle=k_settle, max_periods=max_periods, early_stop=early_stop)
    # the lattice must resolve the basins' structure itself: >= 64 nodes per axis
    use_grid = bool(reuse and early_stop and ns == 2 and reuse > 1 and min(nx, ny) >= 64 * reuse)
    if use_grid:
        # pass A: the coarse lattice (every reuse-th cell); pass B: the rest,
        # reusing A's labels (basin-cell reuse, see run_basin_kernel)
        ci, cj = np.arange(0, ny, reuse), np.arange(0, nx, reuse)
        coarse = np.zeros((ny, nx), bool)
        coarse[np.ix_(ci, cj)] = True
        A = np.nonzero(coarse.ravel())[0]
        B = np.nonzero(~coarse.ravel())[0]
        rA = run_basin_kernel(m, P, X0[A], np.zeros(len(A), np.int32), table, **kw)
        g = np.where(rA["label"] >= 0, rA["label"], -1).reshape(len(ci), len(cj))
        geo = (xs[0], reuse * (xs[1] - xs[0]), ys[0], reuse * (ys[1] - ys[0]))
        rB = run_basin_kernel(m, P, X0[B], np.zeros(len(B), np.int32), table, label_grid=(g, geo, (ix, iy)), **kw)
        r = {k: np.zeros((len(X0),) + v.shape[1:], v.dtype) for k, v in rA.items() if k != "member_steps"}
        for k in r:
            r[k][A], r[k][B] = rA[k], rB[k]
        r["member_steps"] = rA["member_steps"] + rB["member_steps"]
    else:
        r = run_basin_kernel(m, P, X0, np.zeros(len(X0), np.int32), table, **kw)
    timing["kernel_s"] = time.perf_counter() - t0
    label = r["label"].copy()
    settle = r["periods"].copy()

    # 4. resolve the members that did not settle
    t0 = time.perf_counter()
    left = np.nonzero(label == UNSETTLED)[0]
    res_steps = 0
    if len(left):
        sch2 = Scheme(steps_per_period=steps_per_period, transient=resolve_periods, record=record, tangent=1)
        r2 = run_ensemble(m, P, r["x_final"][left], sch2, point_index=np.zeros(len(left), np.int32),
                          side0=r["side_final"][left])
        res_steps = len(left) * steps_per_period * (resolve_periods + record)
        per2, mo2, p2, q2 = _analyse(r2, an, m)
        hit = lookup_cells(table, r2["strobe"][:, -1])
        new = []  # late attractors: (n, p, q, motion, points)
        for j, i in enumerate(left):
            settle[i] += resolve_periods + record
            if mo2[j] == MOTION_CODES["periodic"]:
                n = int(per2[j])
                a = int(hit[j])
                if a >= 0 and att["motion"][a] == MOTION_CODES["periodic"] and att["n"][a] == n:
                    label[i] = a
                    continue
                pt = r2["strobe"][j, -n:]
                for k, (nn, pp, qq, mc, pts_k) in enumerate(new):
                    if nn == n and pp == p2[j] and qq == q2[j] and np.min(np.abs(pts_k - pt[:1]).max(axis=1)) < cell:
                        label[i] = n_att + k
                        break
                else:
                    if n_att + len(new) < max_attractors:
                        new.append((n, int(p2[j]), int(q2[j]), MOTION_CODES["periodic"], pt))
                        label[i] = n_att + len(new) - 1
                    else:
                        label[i] = -1
            elif mo2[j] == MOTION_CODES["chaotic"]:
                ca = [a for a in range(n_att) if att["motion"][a] == MOTION_CODES["chaotic"]]
                ck = [k for k, e in enumerate(new) if e[3] == MOTION_CODES["chaotic"]]
                if ca:
                    label[i] = ca[0]
                elif ck:
                    label[i] = n_att + ck[0]
                elif n_att + len(new) < max_attractors:
                    new.append((0, -1, -1, MOTION_CODES["chaotic"], r2["strobe"][j]))
                    label[i] = n_att + len(new) - 1
                else:
                    label[i] = -1
            else:
                label[i] = -1
        for nn, pp, qq, mc, pts_k in new:
            att["n"].append(nn), att["p"].append(pp), att["q"].append(qq), att["motion"].append(mc)
            att["found"].append("resolution")
            pts.append(pts_k)
            lle_att.append(math.nan)
        n_att += len(new)
    timing["resolve_s"] = time.perf_counter() - t0
    label[label < 0] = -1
    timing["total_s"] = timing["discovery_s"] + timing["kernel_s"] + timing["resolve_s"]
    return _dataset(m, pd, xn, yn, xs, ys, label.reshape(ny, nx), settle.reshape(ny, nx), att, pts, lle_att,
                    n_att, dict(timing, kernel_member_steps=r["member_steps"], discovery_member_steps=disc_steps,
                                resolve_member_steps=res_steps, unsettled=len(left), table_cells=table["n_cells"],
                                table_clashes=table["clashes"]),
                    dict(steps_per_period=steps_per_period, cell=cell, k_settle=k_settle, max_periods=max_periods,
                         sample=sample, transient=transient, record=record, early_stop=early_stop,
                         reuse=reuse if use_grid else 0,
                         period_tol=period_tol, lle_tol=lle_tol, resolve_periods=resolve_periods), base)


def _dataset(m, pd, xn, yn, xs, ys, label, settle, att, pts, lle_att, n_att, stats, settings, base):
    ns = m.n_state
    units = dict(zip(m.state_names, m.state_units))
    cats, f, binom, bnd, err = basin_fractions(label, n_att)
    npt = max([len(p) for p in pts] + [1])
    pts_arr = np.full((n_att, npt, ns), np.nan)
    for a, p in enumerate(pts):
        pts_arr[a, :len(p)] = p
    labs = [npq_label(att["n"][a], att["p"][a], att["q"][a]) if att["motion"][a] == MOTION_CODES["periodic"]
            else MOTION_NAMES[int(att["motion"][a])] for a in range(n_att)]
    ds = xr.Dataset(coords={
        "y": ("y", ys, {"units": units.get(yn, ""), "long_name": f"initial {yn}"}),
        "x": ("x", xs, {"units": units.get(xn, ""), "long_name": f"initial {xn}"}),
        "attractor": ("attractor", np.arange(n_att), {"units": "1"}),
        "category": ("category", np.array(cats), {"units": "1", "long_name": "attractor index, -1 diverged/unresolved"}),
        "point": ("point", np.arange(npt), {"units": "1"}),
        "state": ("state", list(m.state_names), {"units": "1"}),
    })
    ds["label"] = (("y", "x"), label.astype(np.int16), {
        "units": "1", "long_name": "attractor index of the cell (-1 diverged / unresolved)"})
    ds["settle_periods"] = (("y", "x"), settle.astype(np.int32), {
        "units": "forcing periods", "long_name": "periods integrated before the member settled"})
    ds["att_label"] = ("attractor", np.array(labs, dtype=object).astype(str), {"units": "1", "long_name": "n-p-q or class"})
    ds["att_n"] = ("attractor", np.array(att["n"], np.int32), {"units": "forcing periods"})
    ds["att_p"] = ("attractor", np.array(att["p"], np.int32), {"units": "1"})
    ds["att_q"] = ("attractor", np.array(att["q"], np.int32), {"units": "1"})
    ds["att_motion"] = ("attractor", np.array(att["motion"], np.int8), {"units": "1", "codes": json.dumps(MOTION_CODES)})
    ds["att_found"] = ("attractor", np.array(att["found"]).astype(str), {"units": "1"})
    ds["att_lle"] = ("attractor", np.array(lle_att, float), {"units": "1/tau", "long_name": "mean LLE of the discovery members"})
    ds["att_points"] = (("attractor", "point", "state"), pts_arr, {
        "units": ",".join(m.state_units), "long_name": "section points of the attractor"})
    ds["fraction"] = ("category", f, {"units": "1", "long_name": "basin fraction"})
    ds["fraction_binomial"] = ("category", binom, {"units": "1", "long_name": "binomial std of the fraction"})
    ds["fraction_boundary"] = ("category", bnd, {"units": "1", "long_name": "half the boundary-cell fraction"})
    ds["fraction_err"] = ("category", err, {"units": "1", "long_name": "fraction uncertainty (quadrature sum)"})
    ds.attrs.update(model=m.name, params=json.dumps(pd), x_state=xn, y_state=yn, base_state=json.dumps(list(base)),
                    settings=json.dumps(settings), stats=json.dumps(stats))
    return ds


def _basin_with_params(m, pd, x_axis, y_axis, base_state, *, steps_per_period, cell, k_settle, max_periods,
                       sample, transient, record, early_stop, period_tol, max_period, lle_tol, max_attractors,
                       resolve_periods):
    """Basin over a state and a parameter, or two parameters (one start).

    Every parameter value has its own attractors: discovery runs ``sample``
    starts (strided along the state axis) at *every* parameter point, the
    hash table is keyed by the point, and the label of a cell is its
    attractor's class, n-p-q or chaotic, shared across parameter values (two
    coexisting attractors with the same n-p-q at one point share a label).
    """
    from ..integrate import Scheme
    from ..kernels.basins import UNSETTLED, run_basin_kernel
    from ..kernels.ensemble import run_ensemble

    ns, names = m.n_state, list(m.state_names)
    axes = []
    for ax in (x_axis, y_axis):
        name, lo_, hi_, n = ax
        kind = "state" if name in names else "param"
        if kind == "param":
            m.param(name).check([lo_, hi_], "basin axis ")
            name = m.canonical(name)
        axes.append((kind, name, np.linspace(lo_, hi_, int(n))))
    (kx, xn, xs), (ky, yn, ys) = axes
    nx, ny = len(xs), len(ys)
    base = np.zeros(ns) if base_state is None else np.asarray(base_state, float)
    jj, ii = np.meshgrid(np.arange(nx), np.arange(ny))
    # parameter point of each cell
    if kx == "param" and ky == "param":
        qcell = (ii * nx + jj).ravel()
        Yg, Xg = np.meshgrid(ys, xs, indexing="ij")
        P = m.pack(dict(pd, **{xn: Xg.ravel(), yn: Yg.ravel()}))
        svals, sidx_axis = np.array([np.nan]), None
    else:
        (pn, pv, pidx), (sn, sv, sidx_axis) = ((xn, xs, jj), (yn, ys, ii)) if kx == "param" else ((yn, ys, ii), (xn, xs, jj))
        qcell = pidx.ravel()
        P = m.pack(dict(pd, **{pn: pv}))
        svals = sv
    nq = P.shape[0]
    X0 = np.tile(base, (nx * ny, 1))
    if sidx_axis is not None:
        X0[:, names.index(sn)] = svals[sidx_axis.ravel()]
    an = dict(period_tol=period_tol, max_period=max_period, lle_tol=lle_tol)
    timing = {}
    t0 = time.perf_counter()
    pick = np.unique(np.linspace(0, len(svals) - 1, min(sample, len(svals))).round().astype(int))
    ns_ = len(pick)
    Xd = np.tile(base, (nq * ns_, 1))
    if sidx_axis is not None:
        Xd[:, names.index(sn)] = np.tile(svals[pick], nq)
    qd = np.repeat(np.arange(nq, dtype=np.int32), ns_)
    sch = Scheme(steps_per_period=steps_per_period, transient=transient, record=record, tangent=1)
    res = run_ensemble(m, P, Xd, sch, point_index=qd)
    period, motion, p, q = _analyse(res, an, m)
    M = res["strobe"].shape[1]
    mem, tab, _ = find_attractors(res["strobe"].reshape(nq, ns_, M, ns), period.reshape(nq, ns_),
                                  motion.reshape(nq, ns_), p.reshape(nq, ns_), q.reshape(nq, ns_), max_attractors,
                                  tol=max(1e3 * period_tol, 1e-6))
    gid, att = {}, dict(n=[], p=[], q=[], motion=[], found=[])

    def glob(n_, p_, q_, mc, found):
        lab = npq_label(n_, p_, q_) if mc == MOTION_CODES["periodic"] else MOTION_NAMES[int(mc)]
        if lab not in gid:
            gid[lab] = len(gid)
            for k, v in zip(("n", "p", "q", "motion", "found"), (n_, p_, q_, mc, found)):
                att[k].append(v)
        return gid[lab]

    entries, owners, where = [], [], []
    strobe = res["strobe"].reshape(nq, ns_, M, ns)
    for k in range(nq):
        tk = {kk: v[k] for kk, v in tab.items()}
        na = int((tk["motion"] != MOTION_CODES["unresolved"]).sum())
        pts = attractor_points(strobe[k], mem[k], tk, na)
        for a in range(na):
            entries.append(pts[a])
            owners.append(glob(int(tk["n"][a]), int(tk["p"][a]), int(tk["q"][a]), int(tk["motion"][a]), "discovery"))
            where.append(k)
    timing["discovery_s"] = time.perf_counter() - t0
    lo = np.minimum(np.nanmin(np.r_[X0, Xd], axis=0), 0.0) - 10.0
    table = build_table(entries, cell, lo, point=where, owners=owners)
    t0 = time.perf_counter()
    r = run_basin_kernel(m, P, X0, qcell, table, steps_per_period=steps_per_period, k_settle=k_settle,
                         max_periods=max_periods, early_stop=early_stop)
    timing["kernel_s"] = time.perf_counter() - t0
    label, settle = r["label"].copy(), r["periods"].copy()
    t0 = time.perf_counter()
    left = np.nonzero(label == UNSETTLED)[0]
    if len(left):
        sch2 = Scheme(steps_per_period=steps_per_period, transient=resolve_periods, record=record, tangent=1)
        r2 = run_ensemble(m, P, r["x_final"][left], sch2, point_index=qcell[left].astype(np.int32),
                          side0=r["side_final"][left])
        per2, mo2, p2, q2 = _analyse(r2, an, m)
        settle[left] += resolve_periods + record
        for j, i in enumerate(left):
            if mo2[j] in (MOTION_CODES["periodic"], MOTION_CODES["chaotic"]):
                label[i] = glob(int(per2[j]), int(p2[j]), int(q2[j]), int(mo2[j]), "resolution")
            else:
                label[i] = -1
    timing["resolve_s"] = time.perf_counter() - t0
    label[label < 0] = -1
    timing["total_s"] = timing["discovery_s"] + timing["kernel_s"] + timing["resolve_s"]
    n_att = len(gid)
    ds = _dataset(m, pd, xn, yn, xs, ys, label.reshape(ny, nx), settle.reshape(ny, nx), att,
                  [np.full((1, ns), np.nan)] * n_att, [math.nan] * n_att, n_att,
                  dict(timing, kernel_member_steps=r["member_steps"], unsettled=len(left), table_cells=table["n_cells"],
                       table_clashes=table["clashes"], parameter_points=nq),
                  dict(steps_per_period=steps_per_period, cell=cell, k_settle=k_settle, max_periods=max_periods,
                       sample=sample, transient=transient, record=record, early_stop=early_stop, reuse=0,
                       period_tol=period_tol, lle_tol=lle_tol, resolve_periods=resolve_periods), base)
    for name, kind, c in ((xn, kx, "x"), (yn, ky, "y")):
        if kind == "param":
            ds[c].attrs.update(units=m.param(name).unit, long_name=name)
    ds.attrs.update(x_kind=kx, y_kind=ky)
    return ds


def continuation_check(ds, flow=None, tol=1e-6):
    """Shoot from each periodic attractor's section point; returns a list of
    dicts (attractor, basin label, continuation label, distance, agree)."""
    from ..continuation import ScipyFlow, shoot
    from ..models import get_model

    m = get_model(ds.attrs["model"])
    flow = flow or ScipyFlow(m)
    pd = json.loads(ds.attrs["params"])
    out = []
    for a in range(ds.sizes["attractor"]):
        if int(ds["att_motion"][a]) != MOTION_CODES["periodic"]:
            continue
        n = int(ds["att_n"][a])
        x = ds["att_points"].values[a, n - 1]
        orb = shoot(flow, x, pd, n=n)
        d = float(np.min(np.linalg.norm(orb.strobe - x[None], axis=1)))
        lab = str(ds["att_label"].values[a])
        out.append(dict(attractor=a, basin_label=lab, continuation_label=orb.label, distance=d,
                        multipliers=orb.multipliers, agree=(orb.label == lab and d < 1e-3)))
    return out
