"""Bifurcation table for seed 000's meshing-frequency setting.

    python -m gearti.continuation --kappa 0.2 [--wmin 0.1 --wmax 2.1 --steps 512 --pd-levels 1
                                              --seeds-at 0.919,1.517 --csv out.csv]

Continues the 1-0-0 orbit from ``wmin`` across ``[wmin, wmax]`` (D = 0.2,
Fm = 0.1, E = 0.2, xi = 0.05, K = 1 + kappa cos(w tau)), switches at every
PD point onto the period-doubled branch (``--pd-levels`` deep), optionally
seeds further branches from coexisting orbits found from random initial
states at the ``--seeds-at`` frequencies, and prints the bifurcation table
(seed 000 Table 4 format) with timings. ``--bench`` times a >= 1000-point
branch against the scipy reference flow.
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def main(argv=None):
    from gearti.models import get_model

    from . import TaichiFlow, bifurcation_table, coexisting_orbits, describe_orbits, shoot
    from .seeding import continue_from_orbits

    ap = argparse.ArgumentParser(prog="python -m gearti.continuation", description=__doc__.split("\n\n")[0])
    ap.add_argument("--kappa", type=float, default=0.2)
    ap.add_argument("--wmin", type=float, default=0.1)
    ap.add_argument("--wmax", type=float, default=2.1)
    ap.add_argument("--steps", type=int, default=512)
    ap.add_argument("--pd-levels", type=int, default=1)
    ap.add_argument("--max-points", type=int, default=4000)
    ap.add_argument("--seeds-at", type=str, default="",
                    help="comma-separated w values: coexisting orbits from 24 random states there, each not on "
                         "a branch yet continued both ways")
    ap.add_argument("--max-period", type=int, default=3)
    ap.add_argument("--csv", type=str, default="")
    ap.add_argument("--bench", action="store_true",
                    help="benchmark: one branch of >= 1000 points across [wmin, wmax], timed against the "
                         "scipy reference flow on a sample of its points")
    a = ap.parse_args(argv)
    if a.bench:
        return bench(a)

    m = get_model("spur000")
    flow = TaichiFlow(m, steps_per_period=a.steps)
    base = {"D": 0.2, "Fm": 0.1, "E": 0.2, "xi": 0.05, "kappa": a.kappa}
    bounds = (a.wmin, a.wmax)
    kw = dict(ds=0.01, ds_max=0.02, max_points=a.max_points)
    t0 = time.perf_counter()
    o = shoot(flow, [base["Fm"] + base["D"], 0.0], {**base, "w": a.wmin}, extrema=False)
    t1 = time.perf_counter()
    branches = continue_from_orbits(flow, [o], "w", bounds, both_ways=False, pd_levels=a.pd_levels, **kw)
    t2 = time.perf_counter()
    for b in branches:
        print(f"  period-{b.n} branch from {b.origin}: {len(b)} points ({b.stop_reason})", file=sys.stderr)
    print(f"{len(branches)} branches in {t2 - t1:.1f} s; first Taichi call incl. kernel load {t1 - t0:.1f} s",
          file=sys.stderr)
    if a.seeds_at:
        rng = np.random.default_rng(0)
        seeds = rng.uniform([-1.0, -1.0], [1.0, 1.0], (24, 2))
        for w in (float(v) for v in a.seeds_at.split(",")):
            orbs = coexisting_orbits(flow, {**base, "w": w}, seeds=seeds, max_period=a.max_period,
                                     branches=branches)
            print(describe_orbits(orbs, f"w = {w}"))
            more = continue_from_orbits(flow, orbs, "w", bounds, pd_levels=a.pd_levels, branches=branches, **kw)
            for b in more:
                print(f"  period-{b.n} branch from {b.origin}: {len(b)} points ({b.stop_reason})",
                      file=sys.stderr)
            branches += more
    t3 = time.perf_counter()
    print(f"total {t3 - t0:.1f} s, {sum(len(b) for b in branches)} branch points, "
          f"{flow.calls} Taichi calls", file=sys.stderr)
    print(f"\nseed 000 setting D=0.2 Fm=0.1 E=0.2 xi=0.05, K = 1 + {a.kappa} cos(w tau), "
          f"{a.steps} RK4 steps per period\n")
    print(bifurcation_table(branches))
    if a.csv:
        with open(a.csv, "w") as fh:
            fh.write(bifurcation_table(branches, fmt="csv"))
    return 0


def bench(a):
    """A >= 1000-point branch with multipliers (Taichi flow) and the scipy
    reference flow's cost per point on a sample of the same points."""
    from gearti.models import get_model

    from . import ScipyFlow, TaichiFlow, continue_orbit, shoot

    m = get_model("spur000")
    flow = TaichiFlow(m, steps_per_period=a.steps)
    base = {"D": 0.2, "Fm": 0.1, "E": 0.2, "xi": 0.05, "kappa": a.kappa}
    o = shoot(flow, [0.3, 0.0], {**base, "w": a.wmin}, extrema=False)  # loads the kernel
    t0 = time.perf_counter()
    br = continue_orbit(flow, o, "w", (a.wmin, a.wmax), ds=0.006, ds_max=0.006, max_points=a.max_points)
    t1 = time.perf_counter()
    mu = br.multipliers
    print(f"Taichi flow ({a.steps} steps/period): {len(br)} points, w {min(br.lam):.3f}..{max(br.lam):.3f}, "
          f"{len(br.special)} special points, {t1 - t0:.2f} s ({1e3 * (t1 - t0) / len(br):.2f} ms/point)")
    sf = ScipyFlow(m)
    idx = np.linspace(0, len(br) - 1, 8).astype(int)
    t2 = time.perf_counter()
    err = 0.0
    for i in idx:
        r = sf.evolve(br.x[i], None, br.P_at(br.lam[i]), 1, extrema=False)
        mus = np.linalg.eigvals(r.monodromy)
        err = max(err, float(np.max(np.abs(np.sort_complex(mus) - np.sort_complex(mu[i])))))
    t3 = time.perf_counter()
    per = (t3 - t2) / len(idx)
    # a corrector step needs 3 flow evaluations (lam, lam +/- h) and ~3 iterations per point
    print(f"scipy reference flow: {per:.3f} s per one-period evaluation with monodromy; a {len(br)}-point "
          f"branch at ~3 corrector iterations x 3 evaluations would take ~{per * 9 * len(br):.0f} s; "
          f"max multiplier difference on the sample {err:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
