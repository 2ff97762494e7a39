"""bearing004 benchmark: kernel throughput beside spur000, film-force cost, Poincare-map error.

    GEARTI_THREADS=1 .venv/bin/python benchmarks/bearing004.py [--members 16] [-o benchmarks/results/bearing004.json]

* member-steps/s of the ensemble kernel (RK4 + one tangent vector, the seed004 sweeps' Scheme:
  2048 steps per period, 50 + 32 periods) for bearing004 (20 states, two journals with the 6-node
  film rule) and spur000 (2 states, located switching) in the same process;
* the film-force evaluation: numpy-vectorised cost of the two journals' integrals
  (``integrals_ops``) per member-evaluation against the whole right-hand side, and its share;
* the one-period Poincare-map error: strobe k+1 of the kernel run against the scipy reference
  flow (DOP853, rtol 1e-11) started from strobe k, for the first few recorded periods;
* compile times (first call) of both kernels.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
os.environ.setdefault("GEARTI_COMPILE", "full")  # time fully optimised kernels (small warm-up calls would compile light ones)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gearti.integrate import Scheme, scipy_flow  # noqa: E402
from gearti.kernels.ensemble import run_ensemble  # noqa: E402
from gearti.models import get_model  # noqa: E402
from gearti.models.bearing004 import N_QUAD  # noqa: E402
from gearti.ops import np_ops  # noqa: E402
from gearti.physics.bearing import integrals_ops  # noqa: E402

SCHEME = Scheme(steps_per_period=2048, transient=50, record=32, tangent=1)  # = sweeps/seed004_*.toml
X0 = dict(y1=-0.5, y2=-0.8, yp=-1.0, yg=-1.5, eps1=0.8, phi1=-1.2, eps2=0.85, phi2=-1.2)


def timed(fn, *a, **k):
    t = time.perf_counter()
    r = fn(*a, **k)
    return r, time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--members", type=int, default=16)
    ap.add_argument("--s", type=float, default=0.5, help="speed ratio of the bearing004 members")
    ap.add_argument("-o", "--output", default=str(ROOT / "benchmarks" / "results" / "bearing004.json"))
    a = ap.parse_args(argv)
    m = get_model("bearing004")
    res = dict(members=a.members, scheme=SCHEME.to_dict(), n_quad=N_QUAD)
    n = a.members
    steps = n * SCHEME.steps_per_period * (SCHEME.transient + SCHEME.record)

    pd = dict(m.defaults(), s=a.s)
    P = np.repeat(m.pack(pd)[None], n, axis=0)
    x0 = np.zeros((n, m.n_state))
    for k, v in X0.items():
        x0[:, m.state_names.index(k)] = v
    x0[:, m.state_names.index("phi1")] += np.linspace(0, 0.1, n)
    one = Scheme(steps_per_period=SCHEME.steps_per_period, transient=SCHEME.transient, record=SCHEME.record,
                 tangent=1)
    _, tc = timed(run_ensemble, m, P[:1], x0[:1], one)
    r, tb = timed(run_ensemble, m, P, x0, SCHEME)
    res["bearing004"] = dict(first_call_s=tc, run_s=tb, member_steps_per_s=steps / tb, s=a.s,
                             flags=np.bincount(r["flag"], minlength=4).tolist(), lle=float(np.nanmean(r["lle"])))

    sp = get_model("spur000")
    Ps = np.repeat(sp.pack(dict(w=1.05, kappa=0.18, D=0.2, Fm=0.1, E=0.2, xi=0.05))[None], n, axis=0)
    xs = np.column_stack([np.linspace(-1, 1, n), np.zeros(n)])
    _, tcs = timed(run_ensemble, sp, Ps[:1], xs[:1], SCHEME)
    _, ts = timed(run_ensemble, sp, Ps, xs, SCHEME)
    res["spur000"] = dict(first_call_s=tcs, run_s=ts, member_steps_per_s=steps / ts)

    # film-force cost, numpy-vectorised over many members
    N = 200_000
    rng = np.random.default_rng(0)
    X = np.zeros((m.n_state, N))
    X[16], X[18] = rng.uniform(0.05, 0.95, N), rng.uniform(0.05, 0.95, N)
    X[17], X[19] = rng.uniform(-3, 3, N), rng.uniform(-3, 3, N)
    X[:16] = rng.normal(0, 0.3, (16, N))
    plist = [np.full(N, v) for v in m.pack(pd)]
    c = m.terms(np_ops, 0.3, plist)
    _, t_rhs = timed(m.rhs, np_ops, list(X), c, (), plist)
    _, t_int = timed(lambda: [integrals_ops(np_ops, X[k], 0.3, N_QUAD) for k in (16, 18)])
    _, t_jvp = timed(m.jvp, np_ops, list(X), list(X), c, (), plist)
    _, t_intd = timed(lambda: [integrals_ops(np_ops, X[k], 0.3, N_QUAD, deriv=True) for k in (16, 18)])
    res["film_cost_numpy"] = dict(rhs_ns=1e9 * t_rhs / N, film_in_rhs_ns=1e9 * t_int / N, share_rhs=t_int / t_rhs,
                                  jvp_ns=1e9 * t_jvp / N, film_in_jvp_ns=1e9 * t_intd / N, share_jvp=t_intd / t_jvp)

    # one-period Poincare-map error against the scipy reference
    T = m.period(pd)
    errs = []
    for k in range(3):
        xa, xb = r["strobe"][0, k], r["strobe"][0, k + 1]
        _, Xr, _, _ = scipy_flow(m, pd, xa, (0.0, T), rtol=1e-11, atol=1e-12)
        errs.append(float(np.max(np.abs(np.asarray(Xr).reshape(-1) - xb))))
    res["poincare_error_max_abs"] = errs
    res["poincare_step"] = T / SCHEME.steps_per_period
    print(json.dumps(res, indent=1))
    Path(a.output).parent.mkdir(parents=True, exist_ok=True)
    Path(a.output).write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
