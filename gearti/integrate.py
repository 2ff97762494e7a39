"""Integrator settings and the numpy reference integrator.

The algorithm (shared by the Taichi kernel in :mod:`gearti.kernels.ensemble`):

* classical RK4 at a fixed number ``steps_per_period`` of steps per forcing
  period, the side flags of the switching surfaces held fixed in a step;
* after each trial step, every surface g_k is checked for a crossing inside
  the step with the cubic Hermite interpolant of g built from its values and
  rates at both ends. Interior extrema of the cubic are checked too, so an
  excursion that enters and leaves within one step is found;
* the earliest crossing is bracketed and bisected on the cubic, then refined
  by Newton on the true RK4 sub-step from the step start (g and dg/dt of the
  sub-step end), which locates it to the accuracy of the integrator;
* the step is restarted there: sub-step to the crossing, ``on_cross`` (side
  flip or reset), saltation of the tangent vectors, then the rest of the step
  (which is checked again). Steps stay on the fixed grid, so stroboscopic
  samples fall exactly on period ends.

The reference path here is written for clarity (one member at a time, terms
evaluated directly rather than tabulated); tests compare it with the kernel.
:func:`scipy_flow` is an independent adaptive reference (``solve_ivp`` with
terminal events at every surface).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, asdict

import numpy as np

from .ops import np_ops

__all__ = ["Scheme", "reference_run", "scipy_flow", "FLAG_NAMES"]

FLAG_OK, FLAG_DIVERGED, FLAG_NONFINITE, FLAG_EVENTS = 0, 1, 2, 3
FLAG_NAMES = {0: "ok", 1: "diverged", 2: "non-finite", 3: "event overflow"}


@dataclass(frozen=True)
class Scheme:
    """Integration settings.

    steps_per_period: RK4 steps per forcing period.
    transient: periods integrated and discarded.
    record: periods recorded (stroboscopic samples, crossings, min/max).
    locate: locate crossings inside steps (off: plain RK4 through the kinks,
        only for the convergence-order comparison).
    tangent: 0 (none), 1 (one tangent vector: largest Lyapunov exponent) or
        n_state (full tangent matrix: monodromy, Lyapunov spectrum by QR).
    max_events: crossings handled inside one step before the member is
        flagged.
    diverge_at: |state| bound beyond which a member is flagged diverged.
    """

    steps_per_period: int = 128
    transient: int = 200
    record: int = 32
    locate: bool = True
    tangent: int = 0
    max_events: int = 8
    diverge_at: float = 1e6

    def __post_init__(self):
        checks = [
            ("steps_per_period", self.steps_per_period, 4, 100000),
            ("transient", self.transient, 0, 10**7),
            ("record", self.record, 1, 100000),
            ("max_events", self.max_events, 1, 64),
        ]
        for name, v, lo, hi in checks:
            if not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
                raise ValueError(f"integration.{name} = {v!r} must be an integer in [{lo}, {hi}]")
        if self.tangent not in (0, 1) and self.tangent < 0:
            raise ValueError(f"integration.tangent = {self.tangent!r} must be 0, 1 or the state dimension")
        if not (math.isfinite(self.diverge_at) and self.diverge_at > 0):
            raise ValueError(f"integration.diverge_at = {self.diverge_at!r} must be finite and > 0")

    def to_dict(self):
        return asdict(self)


# --------------------------------------------------------------------------
# Cubic Hermite crossing search (shared maths, also unrolled in the kernel)
# --------------------------------------------------------------------------
THETA_MIN = 1e-9
BISECT_ITERS = 40
NEWTON_ITERS = 4


def hermite(d0, m0, d1, m1, th):
    """Cubic Hermite on [0, 1] with values d0, d1 and slopes m0, m1 (per unit theta)."""
    t2, t3 = th * th, th * th * th
    return (2 * t3 - 3 * t2 + 1) * d0 + (t3 - 2 * t2 + th) * m0 + (-2 * t3 + 3 * t2) * d1 + (t3 - t2) * m1


def first_negative(d0, m0, d1, m1):
    """Earliest theta in (THETA_MIN, 1] where the Hermite cubic is < 0, or 2.0
    if none. d0 >= 0 is assumed (the current side)."""
    # derivative: a th^2 + b th + c
    a = 6 * d0 + 3 * m0 - 6 * d1 + 3 * m1
    b = -6 * d0 - 4 * m0 + 6 * d1 - 2 * m1
    c = m0
    cands = []
    if abs(a) > 1e-300:
        disc = b * b - 4 * a * c
        if disc >= 0:
            sq = math.sqrt(disc)
            for r in ((-b - sq) / (2 * a), (-b + sq) / (2 * a)):
                if THETA_MIN < r < 1.0:
                    cands.append(r)
    elif abs(b) > 1e-300:
        r = -c / b
        if THETA_MIN < r < 1.0:
            cands.append(r)
    cands.sort()
    cands.append(1.0)
    lo = 0.0
    for th in cands:
        if hermite(d0, m0, d1, m1, th) < 0.0:
            hi = th
            for _ in range(BISECT_ITERS):
                mid = 0.5 * (lo + hi)
                if hermite(d0, m0, d1, m1, mid) < 0.0:
                    hi = mid
                else:
                    lo = mid
            return max(0.5 * (lo + hi), THETA_MIN)
        lo = th
    return 2.0


# --------------------------------------------------------------------------
# numpy reference, one member at a time
# --------------------------------------------------------------------------
class _Member:
    def __init__(self, model, p, scheme):
        self.m, self.p, self.s = model, p, scheme
        self.n = model.n_state

    def f(self, x, t, side):
        c = self.m.terms(np_ops, t, self.p)
        return np.array(self.m.rhs(np_ops, x, c, side, self.p), dtype=float)

    def jv(self, x, dx, t, side):
        c = self.m.terms(np_ops, t, self.p)
        return np.array(self.m.jvp(np_ops, x, dx, c, side, self.p), dtype=float)

    def rk4(self, x, Y, t, h, side):
        """One RK4 step of the state and the tangent columns Y (n x k)."""
        f = self.f
        k1 = f(x, t, side)
        x2 = x + 0.5 * h * k1
        k2 = f(x2, t + 0.5 * h, side)
        x3 = x + 0.5 * h * k2
        k3 = f(x3, t + 0.5 * h, side)
        x4 = x + h * k3
        k4 = f(x4, t + h, side)
        xn = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if Y is None:
            return xn, None
        Yn = np.empty_like(Y)
        for j in range(Y.shape[1]):
            y = Y[:, j]
            l1 = self.jv(x, y, t, side)
            l2 = self.jv(x2, y + 0.5 * h * l1, t + 0.5 * h, side)
            l3 = self.jv(x3, y + 0.5 * h * l2, t + 0.5 * h, side)
            l4 = self.jv(x4, y + h * l3, t + h, side)
            Yn[:, j] = y + h / 6.0 * (l1 + 2 * l2 + 2 * l3 + l4)
        return xn, Yn

    def side_of(self, x):
        return np.array([1.0 if float(self.m.surface(np_ops, k, x, self.p)) >= 0 else -1.0
                         for k in range(self.m.n_surfaces)])

    def advance_plain(self, x, Y, side, t, H, counts):
        """RK4 straight through the kinks: each stage takes its side from the
        sign of g at the stage state (scheme.locate = False baseline)."""
        f = self.f
        k1 = f(x, t, self.side_of(x))
        x2 = x + 0.5 * H * k1
        k2 = f(x2, t + 0.5 * H, self.side_of(x2))
        x3 = x + 0.5 * H * k2
        k3 = f(x3, t + 0.5 * H, self.side_of(x3))
        x4 = x + H * k3
        k4 = f(x4, t + H, self.side_of(x4))
        xn = x + H / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if Y is not None:
            _, Y = self.rk4(x, Y, t, H, self.side_of(x))
        sn = self.side_of(xn)
        for k in range(self.m.n_surfaces):
            if sn[k] != side[k]:
                counts[k, 0 if sn[k] < 0 else 1] += 1
        return xn, Y, sn, FLAG_OK

    def advance(self, x, Y, side, t, H, counts):
        """Integrate over one grid step [t, t+H] with crossing location."""
        m, p = self.m, self.p
        if not self.s.locate and m.n_surfaces:
            return self.advance_plain(x, Y, side, t, H, counts)
        rem, tc = H, t
        for _ in range(self.s.max_events + 1):
            x1, Y1 = self.rk4(x, Y, tc, rem, side)
            if m.n_surfaces == 0:
                return x1, Y1, side, FLAG_OK
            f0 = self.f(x, tc, side)
            f1 = self.f(x1, tc + rem, side)
            best, kbest = 2.0, -1
            for k in range(m.n_surfaces):
                sk = side[k]
                d0 = max(sk * float(m.surface(np_ops, k, x, p)), 0.0)
                d1 = sk * float(m.surface(np_ops, k, x1, p))
                m0 = sk * float(m.surface_rate(np_ops, k, x, f0, p)) * rem
                m1 = sk * float(m.surface_rate(np_ops, k, x1, f1, p)) * rem
                th = first_negative(d0, m0, d1, m1)
                if th < best:
                    best, kbest = th, k
            if kbest < 0:
                return x1, Y1, side, FLAG_OK
            # Newton on the true sub-step
            k = kbest
            s = best * rem
            for _ in range(NEWTON_ITERS):
                xs, _ = self.rk4(x, None, tc, s, side)
                g = float(m.surface(np_ops, k, xs, p))
                r = float(m.surface_rate(np_ops, k, xs, self.f(xs, tc + s, side), p))
                if r != 0.0:
                    s_new = s - g / r
                    if 0.0 < s_new <= rem:
                        s = s_new
            xs, Ys = self.rk4(x, Y, tc, s, side)
            direction = -side[k]
            fm = self.f(xs, tc + s, side)
            xn, new_side_k = m.on_cross(np_ops, k, direction, tuple(xs), p)
            xn = np.array(xn, dtype=float)
            side = side.copy()
            side[k] = new_side_k
            if Ys is not None:
                fp = self.f(xn, tc + s, side)
                R = np.array(m.reset_jac(k, direction, xs, p), dtype=float)
                gr = np.array(m.surface_grad(k, xs, p), dtype=float)
                S = R + np.outer(fp - R @ fm, gr) / float(gr @ fm)
                Ys = S @ Ys
            counts[k, 0 if direction < 0 else 1] += 1
            x, Y = xn, Ys
            tc += s
            rem -= s
            if rem <= 1e-14 * H:
                return x, Y, side, FLAG_OK
        return x, Y, side, FLAG_EVENTS


def reference_run(model, params, x0, scheme: Scheme, side0=None):
    """Integrate one member with the numpy reference integrator.

    params: dict of parameter values (defaults filled in).
    Returns a dict with ``strobe`` (record, n_state), ``crossings``
    (record, n_surfaces, 2; direction index 0 = g decreasing), ``xmin``,
    ``xmax``, ``flag``, ``lle`` (if scheme.tangent), ``monodromy`` of the
    last period (if scheme.tangent == n_state), ``x_final``, ``side_final``.
    """
    pd = model.resolve(params)
    p = model.pack(pd)
    T = model.period(pd)
    N = scheme.steps_per_period
    H = T / N
    x = np.array(x0, dtype=float)
    side = np.array(model.initial_side(x, p) if side0 is None else side0, dtype=float).reshape(-1)
    mem = _Member(model, p, scheme)
    n = model.n_state
    Y = np.eye(n)[:, : scheme.tangent] if scheme.tangent else None
    lv = np.eye(n)[:, 0]
    M = scheme.record
    strobe = np.full((M, n), np.nan)
    cross = np.zeros((M, model.n_surfaces, 2), dtype=np.int32)
    xmin, xmax = math.inf, -math.inf
    lsum = 0.0
    flag = FLAG_OK
    ds = model.display_state
    mono = None
    for per in range(scheme.transient + M):
        rec = per - scheme.transient
        counts = cross[rec] if rec >= 0 else np.zeros((model.n_surfaces, 2), dtype=np.int32)
        if Y is not None and scheme.tangent == n:
            Y = np.eye(n)
        for j in range(N):
            x, Y, side, fl = mem.advance(x, Y, side, j * H, H, counts)
            if fl:
                flag = fl
            if not np.all(np.isfinite(x)):
                flag = FLAG_NONFINITE
            elif np.max(np.abs(x)) > scheme.diverge_at:
                flag = FLAG_DIVERGED
            if flag:
                break
            if rec >= 0:
                xmin, xmax = min(xmin, x[ds]), max(xmax, x[ds])
        if flag:
            break
        if Y is not None:
            if scheme.tangent == n:
                # Y is this period's monodromy: the LLE follows one vector
                # through the product of monodromies
                mono = Y.copy()
                lv = Y @ lv
                nrm = np.linalg.norm(lv)
                lv = lv / nrm
            else:
                nrm = np.linalg.norm(Y[:, 0])
                Y = Y / nrm
            if rec >= 0:
                lsum += math.log(nrm)
        if rec >= 0:
            strobe[rec] = x
    out = dict(strobe=strobe, crossings=cross, xmin=xmin, xmax=xmax, flag=flag,
               x_final=x, side_final=side)
    if scheme.tangent:
        out["lle"] = lsum / (M * T) if flag == FLAG_OK else math.nan
    if mono is not None:
        out["monodromy"] = mono
    return out


# --------------------------------------------------------------------------
# scipy reference flow (adaptive, events at every surface)
# --------------------------------------------------------------------------
def scipy_flow(model, params, x0, t_span, side0=None, rtol=1e-12, atol=1e-13,
               t_eval=None, method="DOP853", max_events=100000, max_step=np.inf):
    """Integrate with ``scipy.integrate.solve_ivp``, stopping at each surface
    crossing (terminal events), applying ``on_cross`` and restarting.

    Returns ``(t, x, side, crossings)`` where ``x`` holds the state at
    ``t_eval`` (or the final state if ``t_eval`` is None) and ``crossings``
    is a list of ``(t, k, direction)``. solve_ivp sees a sign change of g
    only between its steps; an excursion through a surface inside one solver
    step is found from the extrema of g (non-terminal events) and located
    on the dense output.
    """
    from scipy.integrate import solve_ivp

    pd = model.resolve(params)
    p = model.pack(pd)
    x = np.array(x0, dtype=float)
    side = np.array(model.initial_side(x, p) if side0 is None else side0, dtype=float).reshape(-1)
    t0, t1 = map(float, t_span)
    t_eval = None if t_eval is None else np.asarray(t_eval, dtype=float)
    out_x = [] if t_eval is not None else None
    crossings = []
    t = t0
    for _ in range(max_events):
        sd = side.copy()

        def fun(tt, xx, sd=sd):
            c = model.terms(np_ops, tt, p)
            return np.array(model.rhs(np_ops, xx, c, sd, p), dtype=float)

        events = []
        for k in range(model.n_surfaces):
            def ev(tt, xx, k=k, sd=sd):
                return float(model.surface(np_ops, k, xx, p))
            ev.terminal = True
            ev.direction = -sd[k]
            events.append(ev)
        # after a restart at a crossing, a sample exactly at the crossing time
        # was already taken by the previous segment
        te = None
        if t_eval is not None:
            lo_ok = (t_eval >= t) if t == t0 else (t_eval > t)
            te = t_eval[lo_ok & (t_eval <= t1)]
        nsf = model.n_surfaces
        for k in range(nsf):
            # extrema of g_k (non-terminal): an excursion through a surface
            # that starts and ends inside one solver step shows up as an
            # extremum on the far side
            def er(tt, xx, k=k, sd=sd):
                f = model.rhs(np_ops, xx, model.terms(np_ops, tt, p), sd, p)
                return float(model.surface_rate(np_ops, k, xx, f, p))
            er.terminal = False
            er.direction = 0
            events.append(er)
        sol = solve_ivp(fun, (t, t1), x, method=method, rtol=rtol, atol=atol, events=events or None,
                        t_eval=te, dense_output=bool(nsf), max_step=max_step)
        if not sol.success:
            raise RuntimeError(f"scipy reference flow failed at t={t}: {sol.message}")
        hit = None
        for k in range(nsf):
            # the direction filter (leaving the current side only) keeps a
            # restart on the surface from re-triggering the same crossing
            for j, tt in enumerate(sol.t_events[k]):
                if hit is None or tt < hit[0]:
                    hit = (tt, k, sol.y_events[k][j])
        for k in range(nsf):
            tex = sol.t_events[nsf + k]
            for j, tx in enumerate(tex):
                if hit is not None and tx >= hit[0]:
                    break
                def gside(s, k=k):
                    return side[k] * float(model.surface(np_ops, k, sol.sol(s), p))
                if gside(tx) < 0:
                    lo = t if j == 0 else tex[j - 1]
                    if gside(lo) > 0:
                        from scipy.optimize import brentq

                        tm = brentq(gside, lo, tx, xtol=1e-15, rtol=4 * np.finfo(float).eps)
                        if hit is None or tm < hit[0]:
                            hit = (tm, k, sol.sol(tm))
                    break
        if out_x is not None:
            ys = np.asarray(sol.y, dtype=float).reshape(len(x), -1)
            keep = np.asarray(sol.t) <= (hit[0] if hit else t1)
            out_x.extend(ys.T[keep])
        if hit is None:
            if t_eval is None:
                x = sol.y[:, -1]
            break
        tt, k, xs = hit
        direction = -side[k]
        xn, sk = model.on_cross(np_ops, k, direction, tuple(xs), p)
        side[k] = sk
        crossings.append((tt, k, direction))
        x = np.array(xn, dtype=float)
        t = tt
    else:
        raise RuntimeError("scipy reference flow: too many events")
    if out_x is not None:
        return t_eval, np.array(out_x), side, crossings
    return t1, x, side, crossings
