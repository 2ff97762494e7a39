"""Bifurcation table for seed 000's meshing-frequency setting.

    python -m gearti.continuation --kappa 0.2 [--wmin 0.1 --wmax 2.1 --steps 512 --pd-levels 1
                                              --seeds-at 0.919,1.517 --csv out.csv]

Continues the 1-0-0 orbit from ``wmin`` across ``[wmin, wmax]`` (D = 0.2,
Fm = 0.1, E = 0.2, xi = 0.05, K = 1 + kappa cos(w tau)), switches at every
PD point onto the period-doubled branch (``--pd-levels`` deep), optionally
seeds further branches from coexisting orbits found from random initial
states at the ``--seeds-at`` frequencies, and prints the bifurcation table
(seed 000 Table 4 format) with timings.
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def main(argv=None):
    from gearti.models import get_model

    from . import (ContinuationError, TaichiFlow, bifurcation_table, coexisting_orbits, continue_orbit,
                   describe_orbits, pd_branch, shoot)

    ap = argparse.ArgumentParser(prog="python -m gearti.continuation", description=__doc__.split("\n\n")[0])
    ap.add_argument("--kappa", type=float, default=0.2)
    ap.add_argument("--wmin", type=float, default=0.1)
    ap.add_argument("--wmax", type=float, default=2.1)
    ap.add_argument("--steps", type=int, default=512)
    ap.add_argument("--pd-levels", type=int, default=1)
    ap.add_argument("--max-points", type=int, default=4000)
    ap.add_argument("--seeds-at", type=str, default="")
    ap.add_argument("--csv", type=str, default="")
    a = ap.parse_args(argv)

    m = get_model("spur000")
    flow = TaichiFlow(m, steps_per_period=a.steps)
    base = {"D": 0.2, "Fm": 0.1, "E": 0.2, "xi": 0.05, "kappa": a.kappa}
    bounds = (a.wmin, a.wmax)
    kw = dict(ds=0.01, ds_max=0.02, max_points=a.max_points)
    t0 = time.perf_counter()
    o = shoot(flow, [base["Fm"] + base["D"], 0.0], {**base, "w": a.wmin}, extrema=False)
    t1 = time.perf_counter()
    main_br = continue_orbit(flow, o, "w", bounds, origin=f"1-0-0 at w = {a.wmin}", **kw)
    t2 = time.perf_counter()
    print(f"main branch: {len(main_br)} points in {t2 - t1:.2f} s ({main_br.stop_reason}); "
          f"first Taichi call incl. kernel load {t1 - t0:.1f} s", file=sys.stderr)
    branches = [main_br]
    frontier = [main_br]
    for _level in range(a.pd_levels):
        nxt = []
        for br in frontier:
            for sp in br.special:
                if sp.kind != "PD":
                    continue
                if any(b.origin == f"PD at {sp.param:.10g}" for b in branches):
                    continue
                try:
                    b2 = pd_branch(flow, br, sp, bounds, ds=0.004, ds_max=0.02, max_points=a.max_points // 2)
                except ContinuationError as e:
                    print(f"  PD {sp.param:.8f}: {e}", file=sys.stderr)
                    continue
                print(f"  period-{b2.n} branch from PD {sp.param:.8f}: {len(b2)} points ({b2.stop_reason})",
                      file=sys.stderr)
                branches.append(b2)
                nxt.append(b2)
        frontier = nxt
    if a.seeds_at:
        rng = np.random.default_rng(0)
        seeds = rng.uniform([-1.0, -1.0], [1.0, 1.0], (24, 2))
        for w in (float(v) for v in a.seeds_at.split(",")):
            orbs = coexisting_orbits(flow, {**base, "w": w}, seeds=seeds, max_period=3, branches=branches)
            print(describe_orbits(orbs, f"w = {w}"))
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


if __name__ == "__main__":
    sys.exit(main())
