"""Run time of the full-tangent kernel (continuation's monodromies, Floquet diagnostics):
member-steps/s of ``run_ensemble(..., Scheme(tangent=n_state), monodromies=True)``, one thread,
for the models with many tangent columns, at parameters where their orbits cross surfaces.

    GEARTI_THREADS=1 python benchmarks/full_tangent.py [--members M] [--periods 4] [--repeat 3] [CASES]
    GEARTI_THREADS=1 PYTHONPATH=/path/to/other/checkout python benchmarks/full_tangent.py   # another engine

A case is a model name (``planetary001p``, ``planetary001``, ``helical002``, ``bearing004``,
``multistate003``). Each case: one call to compile (not timed here: ``compile_time.py CASE:tn``),
then the best of ``--repeat`` CPU times of ``--members`` members (default: the case's own, for a
run of 0.1-3 s) x ``--periods`` (transient) +
``--periods`` (recorded) periods, the kernel compiled as a long run's (light only for the models
that always compile light). Reports member-steps/s, the crossings per member-period and the
flagged members, one JSON line per case; ``--out`` collects them.
"""
import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

# (steps per period, parameters over the defaults, members): orbits that cross every period where the
# model has surfaces; members for runs of about 0.1-3 s of CPU
CASES = {
    "planetary001p": (192, dict(Fs=0.4, Es=0.2, Er=0.2, bs=0.2, br=0.2, w=1.3), 16),
    "planetary001": (192, dict(Fs=0.4, Es=0.2, Er=0.2, bs=0.2, br=0.2, w=1.3), 512),
    "helical002": (128, dict(w=1.5, E=0.4, xi=0.02), 512),
    "bearing004": (2048, {}, 8),  # no surfaces: the smooth step's tangents only
    "multistate003": (256, dict(w=0.76, xi=0.05, kappa=0.25, E=0.12, D=1.0, R=0.9, friction=1, sepdamp=0.0,
                                F=0.02), 4096),
}


def run_case(name, members, periods, repeat):
    from gearti.integrate import Scheme
    from gearti.kernels.builder import always_light
    from gearti.kernels.ensemble import run_ensemble
    from gearti.models import get_model

    m = get_model(name)
    N, params, default_members = CASES[name]
    members = members or default_members
    P = m.pack(dict(m.defaults(), **params))[None]
    rng = np.random.default_rng(1)
    x0 = 0.3 * (1 + 0.2 * rng.standard_normal((members, m.n_state)))
    if name == "multistate003":
        x0 = np.column_stack([1.0 + 0.05 * rng.standard_normal(members), 0.1 * rng.standard_normal(members)])
    sch = Scheme(steps_per_period=N, transient=periods, record=periods, tangent=m.n_state)
    # compiled as a long run would be: fully optimised, light only where the model always is (planetary001p)
    kw = dict(point_index=np.zeros(members, dtype=np.int64), lanes=0, monodromies=True, light=always_light(m))
    r = run_ensemble(m, P, x0, sch, **kw)  # compile
    best = np.inf
    for _ in range(repeat):
        t = time.process_time()
        r = run_ensemble(m, P, x0, sch, **kw)
        best = min(best, time.process_time() - t)
    steps = members * N * 2 * periods
    return dict(model=name, n_state=m.n_state, steps_per_period=N, members=members, periods=2 * periods,
                cpu_seconds=best, member_steps_per_s=steps / best,
                crossings_per_member_period=float(r["crossings"].sum() / (members * periods)),
                flagged=int(np.count_nonzero(r["flag"])))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("cases", nargs="*", default=list(CASES))
    ap.add_argument("--members", type=int, default=0, help="members per case (default: the case's own)")
    ap.add_argument("--periods", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=None, help="write the rows as JSON here")
    a = ap.parse_args()
    bad = [c for c in a.cases if c not in CASES]
    if bad:
        ap.error(f"unknown case(s) {bad}; valid: {', '.join(CASES)}")
    for k, least in (("members", 0), ("periods", 1), ("repeat", 1)):
        if getattr(a, k) < least:
            ap.error(f"--{k} must be at least {least}, got {getattr(a, k)}")
    rows = []
    for c in a.cases:
        row = run_case(c, a.members, a.periods, a.repeat)
        rows.append(row)
        print(json.dumps(row), flush=True)
    if a.out:
        import gearti

        Path(a.out).write_text(json.dumps(dict(rows=rows, engine=str(Path(gearti.__file__).parent.parent),
                                               threads=os.environ.get("GEARTI_THREADS")), indent=1))


if __name__ == "__main__":
    main()
