"""Coexisting periodic orbits at one parameter point (seed 000's statements
such as "at w = 0.919 four coexisting attractors are found: stable 1-1-1
and 2-2-1, unstable U1-1-1 and U3-3-2").

Stable and unstable orbits up to a chosen period are searched by batched
Newton (:func:`~.shooting.shoot_many`) from

* given initial states (ensemble attractors, a grid of states), optionally
  after a transient of the flow, for every period 1..max_period;
* branches passing through the parameter point: each crossing of the
  parameter value by a branch gives a guess (linear interpolation of the
  section state) corrected at the fixed parameter.

Orbits are reduced to their minimal period, deduplicated (the same set of
section points), and returned sorted by period, stable first.
"""
from __future__ import annotations

import numpy as np

from .flow import as_packed, section_side
from .shooting import Orbit, ShootingError, minimal_period, shoot, shoot_many

__all__ = ["coexisting_orbits", "describe_orbits", "branch_guesses"]


def _reduce(flow, orb: Orbit, tol) -> Orbit | None:
    d = minimal_period(orb)
    if d == orb.n:
        return orb
    try:
        return shoot(flow, orb.x0, orb.P, n=d, tol=tol)
    except ShootingError:
        return None


def branch_guesses(branch, P):
    """Section states interpolated linearly where ``branch`` crosses the
    parameter value of the packed parameters ``P`` (none if the branch's
    other parameters differ from ``P``)."""
    model = branch.model
    ip = branch.ip
    other = np.delete(np.arange(model.n_params), ip)
    if not np.allclose(np.asarray(branch.P0)[other], np.asarray(P)[other], rtol=0, atol=1e-12):
        return
    lam0 = P[ip]
    lam = np.asarray(branch.lam)
    xs = np.asarray(branch.x)
    for i in range(len(lam) - 1):
        a, b = lam[i] - lam0, lam[i + 1] - lam0
        if a == 0 or a * b < 0:
            th = 0.0 if a == 0 else a / (a - b)
            yield xs[i] + th * (xs[i + 1] - xs[i])


def coexisting_orbits(flow, params, seeds=(), max_period: int = 4, branches=(), transient: int = 0,
                      tol: float = 1e-10, dedupe_tol: float = 1e-6, extrema: bool = False) -> list[Orbit]:
    """Periodic orbits at the parameter point ``params`` (dict or packed).

    seeds: initial states (k, n_state); each is tried for every period
    1..max_period (after ``transient`` periods of the flow if > 0).
    branches: :class:`~.branch.Branch` objects; every point where a branch
    crosses the parameter value of ``params`` seeds a Newton solve with the
    branch's period. Returns distinct orbits (label with ``U`` for unstable,
    multipliers on each).
    """
    model = flow.model
    P = as_packed(model, params)
    X = np.array(seeds, dtype=float).reshape(-1, model.n_state)
    if transient and len(X):
        S = np.array([section_side(model, x, P) for x in X])
        X = flow.evolve_batch(X, S, np.repeat(P[None], len(X), 0), transient).x
        X = X[np.all(np.isfinite(X), axis=1)]
    found: list[Orbit] = []

    def add(o):
        if o is None:
            return
        o = _reduce(flow, o, tol)
        if o is None:
            return
        for f in found:
            if f.same_as(o, dedupe_tol):
                return
        found.append(o)

    if len(X):
        for n in range(1, max_period + 1):
            for o in shoot_many(flow, X, P, n=n, tol=tol, extrema=extrema):
                add(o)
    for br in branches:
        for x in branch_guesses(br, P):
            try:
                add(shoot(flow, x, P, n=br.n, tol=tol, extrema=extrema))
            except ShootingError:
                pass
    found.sort(key=lambda o: (o.n, not o.stable, o.label, float(o.x0[0])))
    return found


def describe_orbits(orbits, param_text: str = "") -> str:
    """One line per orbit: label, section state, multipliers (seed 000 style)."""
    st = [o.label for o in orbits if o.stable]
    un = [o.label for o in orbits if not o.stable]
    head = (f"{param_text}: " if param_text else "") + f"{len(orbits)} coexisting periodic orbits: " + \
        f"stable {', '.join(st) or 'none'}; unstable {', '.join(un) or 'none'}"
    return "\n".join([head] + ["  " + str(o) for o in orbits])
