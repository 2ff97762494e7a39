"""Cost of one located crossing, in nanoseconds, for the engine on PYTHONPATH.

    python benchmarks/crossing_cost.py [--members 8000] [--repeat 3] [--lanes 8] [--clock cpu] [--affine off]
    PYTHONPATH=/path/to/old/checkout python benchmarks/crossing_cost.py   # the "before" figure

Two ensembles of seed 000 (spur000) with the same size, the same steps and
event location on: one whose orbits cross the backlash gap (E = 0.2, the
benchmark's parameters, w in [0.1, 2.1]) and one whose orbits never leave
drive-side contact (E = 0.01: the hull test clears every step). The
difference of their times, divided by the number of crossings of the first
(all periods recorded, so every crossing is counted), is the cost of a
crossing beyond a smooth located step. Also reported: the smooth step's own
cost (ns per member-step), so the crossing cost reads in smooth steps.
Interleaved runs, best of ``--repeat`` each; both kernels warmed up first.
Prints one JSON line (also written to ``--out`` when given).
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
os.environ.setdefault("GEARTI_COMPILE", "full")  # time fully optimised kernels (small warm-up calls would compile light ones)

if "PYTHONPATH" not in os.environ:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gearti.integrate import Scheme  # noqa: E402
from gearti.models import get_model  # noqa: E402


def problem(model, n, E, seed=0):
    rng = np.random.default_rng(seed)
    per = 40
    npts = max(n // per, 1)
    P = model.pack(dict(w=np.linspace(0.1, 2.1, npts), kc1=0.1, D=0.2, Fm=0.1, E=E, xi=0.05))
    # start on the contact side (X ~ Fm + D) so the smooth ensemble never crosses
    x0 = np.column_stack([0.3 + 0.01 * rng.uniform(-1, 1, npts * per), 0.01 * rng.uniform(-1, 1, npts * per)])
    return P, x0, np.repeat(np.arange(npts), per)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--members", type=int, default=8000)
    ap.add_argument("--periods", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--lanes", type=int, default=8, help="lane count (0: the one-member-per-thread kernel)")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="wall time, or the process's CPU time (with GEARTI_THREADS=1: steadier on a shared machine)")
    ap.add_argument("--affine", choices=("auto", "off"), default="auto",
                    help="off: RK4 stages for every smooth step (the piecewise-affine step map disabled)")
    ap.add_argument("--out", default="")
    a = ap.parse_args(argv)
    clock = time.process_time if a.clock == "cpu" else time.perf_counter
    from gearti.kernels.ensemble import run_ensemble
    from gearti.kernels.lanes import run_ensemble_lanes

    m = get_model("spur000")
    # the keyword only where the engine has it, so the script also measures older checkouts
    aff = {} if a.affine == "auto" else {"affine": False}
    sch = Scheme(steps_per_period=128, transient=0, record=a.periods)

    def run(P, x0, pi):
        if a.lanes:
            return run_ensemble_lanes(m, P, x0, sch, point_index=pi, lanes=a.lanes, **aff)
        return run_ensemble(m, P, x0, sch, point_index=pi, lanes=0, **aff)

    cross = problem(m, a.members, 0.2)
    smooth = problem(m, a.members, 0.01)
    t0 = time.perf_counter()
    run(*[v[:80] for v in cross])
    warm = time.perf_counter() - t0
    best = {"crossing": np.inf, "smooth": np.inf}
    out = {}
    for _ in range(a.repeat):
        for name, prob in (("crossing", cross), ("smooth", smooth)):
            t = clock()
            out[name] = run(*prob)
            best[name] = min(best[name], clock() - t)
    n_cross = int(out["crossing"]["crossings"].sum())
    assert int(out["smooth"]["crossings"].sum()) == 0, "the smooth ensemble crossed the gap"
    steps = len(cross[1]) * sch.steps_per_period * (sch.transient + sch.record)
    ns_step = best["smooth"] / steps * 1e9
    ns_cross = (best["crossing"] - best["smooth"]) / n_cross * 1e9
    import gearti

    res = dict(engine=str(Path(gearti.__file__).resolve().parents[1]), lanes=a.lanes, members=len(cross[1]),
               member_steps=steps, crossings=n_cross, crossings_per_member_step=n_cross / steps,
               seconds_crossing=best["crossing"], seconds_smooth=best["smooth"], warmup_seconds=warm,
               ns_per_smooth_step=ns_step, ns_per_crossing=ns_cross, crossing_in_smooth_steps=ns_cross / ns_step,
               member_steps_per_s_crossing=steps / best["crossing"], threads=os.environ.get("GEARTI_THREADS", "all"),
               clock=a.clock,
               load_average=os.getloadavg()[0])
    print(json.dumps(res))
    if a.out:
        Path(a.out).write_text(json.dumps(res, indent=1))
    return res


if __name__ == "__main__":
    main()
