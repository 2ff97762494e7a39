"""Branches from a set of orbits (e.g. the periodic attractors a sweep
found): every orbit not already on a computed branch is continued both ways
across the range, and the PD points met are switched onto period-doubled
branches. This is what ``gearti continue ARCHIVE`` runs on the attractors
of a sweep."""
from __future__ import annotations

import numpy as np

from .branch import Branch, ContinuationError, continue_orbit, pd_branch
from .coexist import branch_guesses
from .shooting import Orbit, ShootingError, shoot

__all__ = ["on_branch", "continue_from_orbits"]


def on_branch(flow, orbit: Orbit, branch: Branch, tol: float = 1e-6) -> bool:
    """Whether ``orbit`` lies on ``branch`` (same period and fixed parameters,
    and Newton from the branch's interpolated state at the orbit's parameter
    value lands on the same orbit)."""
    if branch.n != orbit.n:
        return False
    for x in branch_guesses(branch, orbit.P):
        # cheap test first: near one of the orbit's section points at all?
        if np.min(np.linalg.norm(orbit.strobe - x[None], axis=1)) > 0.05:
            continue
        try:
            o = shoot(flow, x, orbit.P, n=orbit.n, extrema=False)
        except ShootingError:
            continue
        if o.same_as(orbit, tol):
            return True
    return False


def continue_from_orbits(flow, orbits, param: str, bounds, both_ways: bool = True, pd_levels: int = 1,
                         branches=(), **kw) -> list[Branch]:
    """Continue every orbit of ``orbits`` that is on none of ``branches`` (nor
    on a branch computed here) in ``param`` across ``bounds``, both ways when
    ``both_ways``; switch at the PD points found onto period-2n branches,
    ``pd_levels`` deep. Returns the new branches (``origin`` says where each
    started). Keywords go to :func:`continue_orbit`."""
    done: list[Branch] = list(branches)
    new: list[Branch] = []
    for orb in orbits:
        if any(on_branch(flow, orb, b) for b in done):
            continue
        for d in ((1, -1) if both_ways else (1,)):
            try:
                br = continue_orbit(flow, orb, param, bounds, direction=d,
                                    origin=f"{orb.label} at {param} = {orb.param(param):.10g}", **kw)
            except ContinuationError:
                continue
            done.append(br)
            new.append(br)
    frontier = list(new)
    for _ in range(pd_levels):
        nxt = []
        for br in frontier:
            for sp in br.special:
                if sp.kind != "PD" or any(b.origin == f"PD at {sp.param:.10g}" for b in done):
                    continue
                try:
                    b2 = pd_branch(flow, br, sp, bounds, **kw)
                except ContinuationError:
                    continue
                done.append(b2)
                new.append(b2)
                nxt.append(b2)
        frontier = nxt
    return new
