"""Throughput of many-state models: synthetic geared chains with backlash.

    python benchmarks/many_state.py [--states 2,12,20] [--members 4000] [--repeat 2] [--cold]

A chain of ``n/2`` inertias (state: n/2 positions, n/2 velocities), the
first mesh a time-varying backlash spring (the seed 000 dead zone, two
switching surfaces), the others linear shafts, light damping, forced on the
first inertia (`gearti.models.synthetic.chain_model`). n = 2 is seed 000's equation. The model is
written once against ``ops`` and its tangent is derived by dual numbers
(no hand-written jvp). For each size: compile time of the first call
(cold when ``--cold``: Taichi's offline cache off), member-steps/s and
state-updates/s (member-steps x n_state) of the one-member-per-thread
kernel with event location on, best of ``--repeat``, all sizes in one run.
"""
import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
os.environ.setdefault("GEARTI_COMPILE", "full")  # time fully optimised kernels (small warm-up calls would compile light ones)

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gearti.integrate import Scheme  # noqa: E402
from gearti.models.synthetic import chain_model  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--states", default="2,12,20")
    ap.add_argument("--members", type=int, default=4000)
    ap.add_argument("--periods", type=int, default=32)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--cold", action="store_true", help="Taichi offline cache off: first-call times are compiles")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results" / "many_state.json"))
    a = ap.parse_args(argv)
    if a.cold:
        os.environ["GEARTI_TI_CACHE"] = "0"
    from gearti.kernels.ensemble import run_ensemble

    sch = Scheme(steps_per_period=128, transient=a.periods // 2, record=a.periods - a.periods // 2)
    rows = []
    for n in [int(v) for v in a.states.split(",")]:
        m = chain_model(n)
        rng = np.random.default_rng(0)
        npts = 50
        P = m.pack(dict(w=np.linspace(0.3, 2.0, npts)))
        per = max(a.members // npts, 1)
        x0 = rng.uniform(-0.5, 0.5, (npts * per, n))
        pi = np.repeat(np.arange(npts), per).astype(np.int32)
        t = time.perf_counter()
        run_ensemble(m, P, x0[:4], sch, point_index=pi[:4], lanes=0)
        first = time.perf_counter() - t
        best = math.inf
        for _ in range(a.repeat):
            t = time.perf_counter()
            r = run_ensemble(m, P, x0, sch, point_index=pi, lanes=0)
            best = min(best, time.perf_counter() - t)
        steps = len(pi) * sch.steps_per_period * (sch.transient + sch.record)
        row = dict(n_state=n, members=len(pi), first_call_seconds=first, best_seconds=best,
                   member_steps_per_s=steps / best, state_updates_per_s=steps * n / best,
                   crossings=int(r["crossings"].sum()), flagged=int((r["flag"] != 0).sum()))
        rows.append(row)
        print(json.dumps(row))
    res = dict(rows=rows, scheme=sch.to_dict(), cold=a.cold, cores=os.cpu_count(),
               threads=os.environ.get("GEARTI_THREADS", "all"), load_average=os.getloadavg()[0],
               command="python benchmarks/many_state.py " + " ".join(sys.argv[1:] if argv is None else argv))
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=1))
    return res


if __name__ == "__main__":
    main()
