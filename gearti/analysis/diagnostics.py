"""Lyapunov exponents and trajectory diagnostics at one parameter point.

* :func:`lyapunov_spectrum`: the full Lyapunov spectrum by QR (Benettin /
  Shimada-Nagashima) from the per-period monodromies of the Taichi ensemble
  kernel (``Scheme(tangent=n_state)``, saltation at every located
  crossing), for any number of members at once;
* :func:`lle_scipy`: an independent largest exponent, Benettin on the scipy
  reference flow (:class:`gearti.continuation.ScipyFlow`: DOP853 on the
  state and its variational equations, events and saltation), with its
  statistical error from batch means;
* :func:`diagnose`: time history, phase portrait, Poincare map, FFT
  amplitude spectrum (frequency in units of the mesh frequency) and the
  Grassberger-Procaccia correlation dimension, as one Dataset with units;
* :func:`correlation_sum`, :func:`correlation_dimension`,
  :func:`delay_embed`: Grassberger-Procaccia on any point set.
"""
from __future__ import annotations

import json
import math

import numpy as np
import xarray as xr

__all__ = ["lyapunov_spectrum", "lle_scipy", "batch_error", "settle", "diagnose", "amplitude_spectrum",
           "correlation_sum", "correlation_dimension", "delay_embed", "henon"]


def _setup(model, params):
    from ..models import get_model

    m = get_model(model) if isinstance(model, str) else model
    pd = m.resolve(params)
    return m, pd, m.pack(pd)


def settle(model, params, x0, periods=300, steps_per_period=128):
    """Final state and side flags after ``periods`` forcing periods (ensemble kernel)."""
    from ..integrate import Scheme
    from ..kernels.ensemble import run_ensemble

    m, pd, P = _setup(model, params)
    X0 = np.asarray(x0, float).reshape(-1, m.n_state)
    r = run_ensemble(m, P[None], X0, Scheme(steps_per_period=steps_per_period, transient=max(periods - 1, 0),
                                            record=1), point_index=np.zeros(len(X0), np.int32))
    return r["x_final"], r["side_final"], r["flag"]


def batch_error(samples, batches=10):
    """Mean and standard error of the mean from ``batches`` batch means."""
    s = np.asarray(samples, float)
    b = np.array_split(s, batches)
    means = np.array([x.mean() for x in b])
    return float(s.mean()), float(means.std(ddof=1) / math.sqrt(len(means)))


def lyapunov_spectrum(model, params, x0, periods=400, transient=200, steps_per_period=128, per_period=False,
                      align=20):
    """Lyapunov spectrum by QR of the per-period monodromies.

    x0: (n_state,) or (nmem, n_state); the first ``align`` of the ``periods``
    only align the QR frame and are left out of the average (their O(1)
    contribution would bias a short average). Returns ``(spectrum (nmem, n_state),
    flag (nmem,))`` in 1/tau, sorted decreasing; diverged members get NaN.
    ``per_period=True`` also returns the per-period log growth (nmem,
    periods, n_state) for error estimates.
    """
    from ..integrate import Scheme
    from ..kernels.ensemble import run_ensemble

    m, pd, P = _setup(model, params)
    T = m.period(pd)
    ns = m.n_state
    X = np.asarray(x0, float).reshape(-1, ns)
    nm = len(X)
    x, s, flag = settle(m, pd, X, transient, steps_per_period) if transient else (X, None, np.zeros(nm, int))
    sch = Scheme(steps_per_period=steps_per_period, transient=0, record=1, tangent=ns)
    Q = np.repeat(np.eye(ns)[None], nm, axis=0)
    logs = np.zeros((nm, periods, ns))
    flag = flag.copy()
    for k in range(periods):
        r = run_ensemble(m, P[None], x, sch, point_index=np.zeros(nm, np.int32), side0=s)
        flag = np.where(flag == 0, r["flag"], flag)
        ok = flag == 0
        A = np.einsum("bij,bjk->bik", np.where(ok[:, None, None], r["monodromy"], np.eye(ns)), Q)
        Q, R = np.linalg.qr(A)
        d = np.diagonal(R, axis1=1, axis2=2)
        sg = np.sign(d)
        sg[sg == 0] = 1
        Q = Q * sg[:, None, :]
        logs[:, k] = np.log(np.abs(d))
        x = np.where(ok[:, None], r["x_final"], x)
        s = np.where(ok[:, None], r["side_final"], r["side_final"] if s is None else s)
    spec = logs[:, min(align, periods - 1):].mean(axis=1) / T
    spec = -np.sort(-spec, axis=1)
    spec[flag != 0] = np.nan
    if per_period:
        return spec, flag, logs / T
    return spec, flag


def lle_scipy(model, params, x0, periods=200, transient=100, side0=None, rtol=1e-10, atol=1e-12, batches=10):
    """Largest Lyapunov exponent by Benettin on the scipy reference flow
    (one renormalisation per period). ``x0`` is integrated ``transient``
    periods first (with the same flow). Returns ``(lle, stderr)`` in 1/tau."""
    from ..continuation import ScipyFlow
    from ..continuation.flow import section_side

    m, pd, P = _setup(model, params)
    T = m.period(pd)
    flow = ScipyFlow(m, rtol=rtol, atol=atol)
    x = np.asarray(x0, float)
    s = np.asarray(side0, float) if side0 is not None else section_side(m, x, P)
    if transient:
        r = flow.evolve_batch(x[None], s[None], P[None], transient)
        x, s = r.x[0], r.side[0]
    v = np.ones(m.n_state) / math.sqrt(m.n_state)
    logs = np.zeros(periods)
    for k in range(periods):
        r = flow.evolve_batch(x[None], s[None], P[None], 1)
        if r.flag[0] != 0:
            return math.nan, math.nan
        v = r.monodromy[0] @ v
        nrm = np.linalg.norm(v)
        logs[k] = math.log(nrm)
        v /= nrm
        x, s = r.x[0], r.side[0]
    mean, err = batch_error(logs / T, batches)
    return mean, err


# --------------------------------------------------------------------------
# Grassberger-Procaccia
# --------------------------------------------------------------------------
def henon(n, a=1.4, b=0.3, x0=(0.1, 0.1), discard=1000):
    """``n`` points of the Henon map (after ``discard`` iterations)."""
    x, y = x0
    out = np.empty((n, 2))
    for i in range(n + discard):
        x, y = 1.0 - a * x * x + y, b * x
        if i >= discard:
            out[i - discard] = (x, y)
    return out


def delay_embed(x, dim, delay):
    """Delay vectors (x_i, x_{i+d}, ..., x_{i+(m-1)d}) of a scalar series."""
    x = np.asarray(x, float)
    n = len(x) - (dim - 1) * delay
    return np.stack([x[i * delay:i * delay + n] for i in range(dim)], axis=1)


def correlation_sum(points, radii, theiler=0, max_points=20000, seed=0):
    """C(r): the fraction of distinct pairs closer than r (max norm), pairs
    closer in index than ``theiler`` excluded (time series)."""
    from scipy.spatial import cKDTree

    pts = np.asarray(points, float)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    idx = np.arange(len(pts))
    if len(pts) > max_points:
        keep = np.sort(np.random.default_rng(seed).choice(len(pts), max_points, replace=False))
        pts, idx = pts[keep], idx[keep]
    n = len(pts)
    tree = cKDTree(pts)
    radii = np.asarray(radii, float)
    counts = tree.count_neighbors(tree, radii, p=np.inf).astype(float) - n  # self pairs out
    npairs = n * (n - 1)
    if theiler > 0:
        # remove close-in-time pairs (original index distance <= theiler); the
        # kept indices are increasing, so such pairs are at most theiler apart here too
        for lag in range(1, theiler + 1):
            a = pts[:-lag]
            b = pts[lag:]
            ok = (idx[lag:] - idx[:-lag]) <= theiler
            d = np.max(np.abs(a - b), axis=1)
            counts -= 2 * ((d[None, :] < radii[:, None]) & ok[None, :]).sum(axis=1)
            npairs -= 2 * ok.sum()
    return counts / npairs


def correlation_dimension(points, radii=None, fit=None, theiler=0, max_points=20000):
    """Slope of log C(r) against log r in the scaling range.

    radii: default 24 values log-spaced over [1e-3, 0.3] of the attractor's
    extent; fit: (r_lo, r_hi) range of the least-squares fit (default: the
    radii with more than 200 pairs, above the small-r noise floor, and
    C < 0.05, below the attractor size). Returns a dict with
    ``dimension``, ``stderr`` (of the slope), ``radii``, ``C``, ``fit``.
    """
    pts = np.asarray(points, float)
    ext = float(np.nanmax(np.nanmax(pts, axis=0) - np.nanmin(pts, axis=0)))
    if radii is None:
        radii = ext * np.logspace(-3, math.log10(0.3), 24)
    C = correlation_sum(pts, radii, theiler, max_points)
    n = min(len(pts), max_points)
    if fit is None:
        ok = (C * n * (n - 1) > 200) & (C < 0.05)
    else:
        ok = (radii >= fit[0]) & (radii <= fit[1]) & (C > 0)
    if ok.sum() < 3:
        return dict(dimension=math.nan, stderr=math.nan, radii=radii, C=C, fit=ok)
    A = np.vstack([np.log(radii[ok]), np.ones(ok.sum())]).T
    coef, res, *_ = np.linalg.lstsq(A, np.log(C[ok]), rcond=None)
    resid = np.log(C[ok]) - A @ coef
    dof = max(ok.sum() - 2, 1)
    se = math.sqrt(float(resid @ resid) / dof / float(((A[:, 0] - A[:, 0].mean()) ** 2).sum()))
    return dict(dimension=float(coef[0]), stderr=se, radii=radii, C=C, fit=ok)


# --------------------------------------------------------------------------
# one-point diagnostics
# --------------------------------------------------------------------------
def amplitude_spectrum(x, samples_per_period, window=False):
    """One-sided amplitude spectrum of a series sampled ``samples_per_period``
    times per forcing period; frequency in units of the forcing (mesh)
    frequency. An integer number of periods keeps periodic lines exact."""
    x = np.asarray(x, float)
    n = len(x)
    w = np.hanning(n) if window else np.ones(n)
    X = np.fft.rfft((x - x.mean()) * w)
    amp = 2.0 * np.abs(X) / w.sum()
    amp[0] = abs(x.mean())
    f = np.fft.rfftfreq(n, d=1.0 / samples_per_period)
    return f, amp


def diagnose(model, params, x0=None, side0=None, periods=256, transient=300, samples_per_period=64,
             section_periods=2000, lle_periods=400, steps_per_period=128, dimension=True):
    """All diagnostics at one parameter point, as one Dataset.

    The member starts at ``x0`` (default: the model's zero state), settles
    for ``transient`` periods on the ensemble kernel, then:

    * ``t`` series (scipy reference flow, ``periods`` periods sampled
      ``samples_per_period`` per period): every state (time history, phase
      portrait);
    * ``section`` points (``section_periods`` periods, ensemble kernel):
      the Poincare map;
    * ``freq`` (units of the mesh frequency) and ``amplitude`` of the
      display state;
    * ``lyapunov`` (the QR spectrum), ``lle`` attrs;
    * ``corr_r``/``corr_C`` and the ``correlation_dimension`` attr (of the
      Poincare points plus one, the flow's dimension; NaN when the section
      points are a finite set, periodic motion).
    """
    from ..integrate import Scheme, scipy_flow
    from ..kernels.ensemble import run_ensemble
    from .periods import MOTION_NAMES, classify, detect_period, npq_counts, npq_label

    m, pd, P = _setup(model, params)
    T = m.period(pd)
    ns = m.n_state
    x = np.zeros(ns) if x0 is None else np.asarray(x0, float)
    sch = Scheme(steps_per_period=steps_per_period, transient=transient, record=section_periods, tangent=1)
    r = run_ensemble(m, P[None], x[None], sch, point_index=np.zeros(1, np.int32),
                     side0=None if side0 is None else np.asarray(side0, float)[None])
    sec = r["strobe"][0]
    per = detect_period(r["strobe"], 1e-6, 24)
    mo = classify(per, r["flag"], r["lle"])
    p, q = npq_counts(r["crossings"], per, m.npq_surfaces)
    motion = MOTION_NAMES[int(mo[0])]
    label = npq_label(per[0], p[0], q[0]) if per[0] > 0 else motion
    xs, ss = r["x_final"][0], r["side_final"][0]
    t = np.arange(periods * samples_per_period + 1) * (T / samples_per_period)
    _, X, _, cr = scipy_flow(m, pd, xs, (0.0, t[-1]), side0=ss, t_eval=t, rtol=1e-10, atol=1e-12, max_step=T / 50)
    ds = xr.Dataset(coords={
        "t": ("t", t / T, {"units": "forcing periods", "long_name": "time (after the transient)"}),
        "section_k": ("section_k", np.arange(section_periods), {"units": "forcing periods"}),
        "state": ("state", list(m.state_names), {"units": "1"}),
    })
    for i, (sn, u) in enumerate(zip(m.state_names, m.state_units)):
        ds[sn] = ("t", X[:, i], {"units": u, "long_name": f"time history of {sn}"})
    ds["section"] = (("section_k", "state"), sec, {"units": ",".join(m.state_units),
                                                   "long_name": "Poincare (stroboscopic) points"})
    dsi = m.display_state
    f, amp = amplitude_spectrum(X[:-1, dsi], samples_per_period)
    ds = ds.assign_coords(freq=("freq", f, {"units": "mesh frequency", "long_name": "frequency / mesh frequency"}))
    ds["amplitude"] = ("freq", amp, {"units": m.state_units[dsi], "long_name": f"FFT amplitude of {m.state_names[dsi]}"})
    spec, fl = lyapunov_spectrum(m, pd, xs, periods=lle_periods, transient=0, steps_per_period=steps_per_period)
    ds = ds.assign_coords(exponent=("exponent", np.arange(ns), {"units": "1"}))
    ds["lyapunov"] = ("exponent", spec[0], {"units": "1/tau", "long_name": "Lyapunov spectrum (QR)"})
    cd = dict(dimension=math.nan, stderr=math.nan, radii=np.full(24, np.nan), C=np.full(24, np.nan))
    if dimension and per[0] == 0:
        cd = correlation_dimension(sec)
    ds = ds.assign_coords(corr_r=("corr_r", cd["radii"], {"units": "state units (max norm)"}))
    ds["corr_C"] = ("corr_r", cd["C"], {"units": "1", "long_name": "correlation sum of the Poincare points"})
    ds.attrs.update(model=m.name, params=json.dumps(pd), motion=motion, label=label, period=int(per[0]),
                    lle=float(r["lle"][0]), lle_units="1/tau",
                    correlation_dimension_section=float(cd["dimension"]),
                    correlation_dimension=float(cd["dimension"] + 1.0),
                    correlation_dimension_stderr=float(cd["stderr"]), crossings=len(cr))
    return ds
