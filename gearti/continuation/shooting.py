"""Shooting for periodic orbits of the stroboscopic map.

A periodic orbit of period nT is a fixed point of the n-fold stroboscopic
map: ``G(x0) = phi_nT(x0) - x0 = 0`` (seed 000, "Continuation Shooting
Method"). Newton: ``x <- x - (M - I)^{-1} G(x)`` with ``M`` the monodromy of
the n periods from the variational equations of the flow (saltation at every
crossing; the identity for the continuous dead zone of seed 000, the reset
Jacobian's saltation for impact models). The Floquet multipliers are the
eigenvalues of ``M``.

The n-p-q label (seed 000): n the period, p and q the numbers of crossings
per n periods of the model's ``npq_surfaces`` (for spur000: X = +D with
X decreasing, leaving drive-side contact, and X = -D with X decreasing,
entering back-side contact), prefixed ``U`` when the orbit is unstable.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .flow import FlowResult, as_packed, section_side

__all__ = ["Orbit", "ShootingError", "shoot", "shoot_many", "npq", "npq_label", "minimal_period",
           "orbit_from_flow"]


class ShootingError(RuntimeError):
    """Newton on the stroboscopic map did not converge. Carries the last
    ``residual`` (|G|), ``iterations`` and the last iterate ``x``."""

    def __init__(self, message, residual=math.nan, iterations=0, x=None):
        super().__init__(f"{message} (residual {residual:.3e} after {iterations} iterations)")
        self.residual = residual
        self.iterations = iterations
        self.x = x


def npq(model, crossings, n) -> tuple[int, int, int]:
    """(n, p, q) from per-period crossing counts (n, n_surfaces, 2) or
    their sum over the periods (n_surfaces, 2)."""
    c = np.asarray(crossings)
    if c.ndim == 3:
        c = c.sum(axis=0)
    out = [int(n)]
    for k, d in model.npq_surfaces:
        out.append(int(c[k, 0 if d < 0 else 1]))
    return tuple(out)


def npq_label(model, crossings, n, stable=True) -> str:
    return ("" if stable else "U") + "-".join(str(v) for v in npq(model, crossings, n))


@dataclass
class Orbit:
    """A periodic orbit found by shooting.

    x0, side0: the section state (t = 0) and its side flags; P: packed
    parameters; n: the period in forcing periods; monodromy (n_state,
    n_state) of the n periods; crossings (n, n_surfaces, 2); graze
    (n_surfaces,) signed grazing distances (see :mod:`.flow`); strobe (n,
    n_state) the section points x(T), ..., x(nT) = x0.
    """

    model: object = field(repr=False)
    x0: np.ndarray
    side0: np.ndarray
    P: np.ndarray = field(repr=False)
    n: int
    monodromy: np.ndarray = field(repr=False)
    crossings: np.ndarray = field(repr=False)
    graze: np.ndarray
    strobe: np.ndarray = field(repr=False)
    residual: float = math.nan
    iterations: int = 0

    @property
    def multipliers(self) -> np.ndarray:
        """Floquet multipliers, sorted by decreasing modulus."""
        mu = np.linalg.eigvals(self.monodromy)
        return mu[np.argsort(-np.abs(mu), kind="stable")]

    @property
    def lam_max(self):
        """The multiplier of largest modulus (a real number when it is real)."""
        mu = self.multipliers[0]
        return float(mu.real) if abs(mu.imag) < 1e-12 else complex(mu)

    @property
    def stable(self) -> bool:
        return bool(np.max(np.abs(self.multipliers)) < 1.0)

    @property
    def npq(self):
        return npq(self.model, self.crossings, self.n)

    @property
    def label(self) -> str:
        return npq_label(self.model, self.crossings, self.n, self.stable)

    def param(self, name):
        return float(self.P[self.model.ix[self.model.canonical(name)]])

    @property
    def params(self) -> dict:
        return {p.name: float(self.P[i]) for i, p in enumerate(self.model.params)}

    def same_as(self, other: "Orbit", tol=1e-6) -> bool:
        """Same orbit (the same set of section points), regardless of the
        phase it was found at."""
        if self.n != other.n or not np.allclose(self.P, other.P, rtol=0, atol=1e-12):
            return False
        d = np.min(np.linalg.norm(other.strobe - self.x0[None, :], axis=1))
        return bool(d < tol)

    def __str__(self):
        mu = ", ".join(f"{m.real:.8g}{m.imag:+.8g}j" if abs(m.imag) > 1e-12 else f"{m.real:.8g}"
                       for m in self.multipliers)
        return f"{self.label}: x0 = {np.array2string(self.x0, precision=8)}, multipliers [{mu}]"


def orbit_from_flow(model, x0, s0, P, n, r: FlowResult, residual=math.nan, iterations=0) -> Orbit:
    return Orbit(model, np.array(x0, dtype=float), np.array(s0, dtype=float), np.array(P, dtype=float), int(n),
                 np.array(r.monodromy), np.array(r.crossings), np.array(r.graze), np.array(r.strobe),
                 float(residual), int(iterations))


def shoot(flow, x0, params, n: int = 1, side0=None, tol: float = 1e-10, max_iter: int = 40,
          max_step: float = 1.0, extrema: bool = True) -> Orbit:
    """Newton on ``G(x0) = phi_nT(x0) - x0`` with a backtracking line search.

    params: dict of parameter values or a packed vector. side0: side flags
    used where x0 lies on a surface (else :func:`~.flow.section_side`).
    Returns an :class:`Orbit` (residual, iterations); raises
    :class:`ShootingError` on failure.
    """
    model = flow.model
    P = as_packed(model, params)
    x = np.array(x0, dtype=float)
    n = int(n)
    ns = model.n_state
    I = np.eye(ns)

    def G(xx):
        s = section_side(model, xx, P, side0)
        r = flow.evolve_batch(xx[None], s[None], P[None], n)
        if r.flag[0] != 0 or not np.all(np.isfinite(r.x[0])):
            return None, None, s
        return r.x[0] - xx, r.monodromy[0], s

    g, M, s = G(x)
    if g is None:
        raise ShootingError("integration failed at the initial guess", math.inf, 0, x)
    res = float(np.linalg.norm(g))
    it = 0
    while res > tol:
        if it >= max_iter:
            raise ShootingError("Newton did not converge", res, it, x)
        it += 1
        try:
            dx = np.linalg.solve(M - I, -g)
        except np.linalg.LinAlgError:
            raise ShootingError("singular M - I (multiplier 1)", res, it, x) from None
        nrm = float(np.linalg.norm(dx))
        if nrm > max_step:
            dx *= max_step / nrm
        lam = 1.0
        for _ in range(12):
            xn = x + lam * dx
            gn, Mn, sn = G(xn)
            if gn is not None and (np.linalg.norm(gn) < (1 - 1e-4 * lam) * res or np.linalg.norm(gn) < tol):
                break
            lam *= 0.5
        else:
            raise ShootingError("line search failed", res, it, x)
        x, g, M, s = xn, gn, Mn, sn
        res = float(np.linalg.norm(g))
    r = flow.evolve_batch(x[None], s[None], P[None], n, extrema=extrema).member(0)
    return orbit_from_flow(model, x, s, P, n, r, res, it)


def shoot_many(flow, X0, P, n: int = 1, tol: float = 1e-10, max_iter: int = 40, max_step: float = 0.5,
               extrema: bool = True) -> list[Orbit | None]:
    """Batched Newton: one flow call per iteration for all members (undamped
    steps clipped to ``max_step``). ``P``: (n_params,) or (m, n_params)
    packed. Returns an Orbit or None per member."""
    model = flow.model
    X = np.array(X0, dtype=float).reshape(-1, model.n_state)
    m = X.shape[0]
    P = np.asarray(P, dtype=float).reshape(-1, model.n_params)
    if P.shape[0] == 1:
        P = np.repeat(P, m, axis=0)
    I = np.eye(model.n_state)
    active = np.ones(m, dtype=bool)
    done = np.zeros(m, dtype=bool)
    res = np.full(m, np.inf)
    iters = np.zeros(m, dtype=int)
    S = np.zeros((m, model.n_surfaces))
    for it in range(max_iter + 1):
        idx = np.nonzero(active & ~done)[0]
        if idx.size == 0:
            break
        S[idx] = np.array([section_side(model, X[i], P[i]) for i in idx])
        r = flow.evolve_batch(X[idx], S[idx], P[idx], n)
        for j, i in enumerate(idx):
            g = r.x[j] - X[i]
            if r.flag[j] != 0 or not np.all(np.isfinite(g)) or np.linalg.norm(X[i]) > 1e3:
                active[i] = False
                continue
            res[i] = float(np.linalg.norm(g))
            iters[i] = it
            if res[i] <= tol:
                done[i] = True
                continue
            if it == max_iter:
                active[i] = False
                continue
            try:
                dx = np.linalg.solve(r.monodromy[j] - I, -g)
            except np.linalg.LinAlgError:
                active[i] = False
                continue
            nrm = float(np.linalg.norm(dx))
            if nrm > max_step:
                dx *= max_step / nrm
            X[i] = X[i] + dx
    out: list[Orbit | None] = [None] * m
    idx = np.nonzero(done)[0]
    if idx.size:
        r = flow.evolve_batch(X[idx], S[idx], P[idx], n, extrema=extrema)
        for j, i in enumerate(idx):
            out[i] = orbit_from_flow(model, X[i], S[i], P[i], n, r.member(j), res[i], iters[i])
    return out


def minimal_period(orbit: Orbit, tol: float = 1e-7) -> int:
    """The smallest d dividing n with x(dT) = x0."""
    for d in range(1, orbit.n + 1):
        if orbit.n % d == 0 and np.linalg.norm(orbit.strobe[d - 1] - orbit.x0) < tol * (1 + np.linalg.norm(orbit.x0)):
            return d
    return orbit.n
