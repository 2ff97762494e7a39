"""planetary001 benchmark: kernel throughput (N = 3 and N = 5) beside spur000, Poincare-map error
against a tight scipy reference, the step-size convergence of that error, compile times.

    GEARTI_THREADS=1 .venv/bin/python benchmarks/planetary001.py [--members 32] [-o benchmarks/results/planetary001.json]

* member-steps/s of the ensemble kernel with event location on and one tangent vector (the
  seed001 sweeps' Scheme: 192 steps per period, 200 + 64 periods) for planetary001 at N = 3 and
  N = 5 (N is a parameter of the registered in-phase form: one kernel serves both) and spur000
  (seed 000's Figure 5.1 parameters) in the same process; members at the seed 001 study
  parameters (Fs 0.4, E 0.2, b 0.2) spread over w in [1.0, 1.6], where the meshes separate and
  hit back sides every period (crossings per member-period reported);
* the one-period Poincare-map error: strobe k+1 of the kernel against the scipy reference flow
  (DOP853, rtol 1e-12, located crossings) started from strobe k, max over members and 3 periods;
* the same error at 96, 192 and 384 steps per period (kernel) and 32, 48, 64 (numpy reference) on a
  period-2 orbit (w = 1.0): the observed order, the error at the sweeps' step and near step_warn;
* the registered phased form planetary001p (16 states, 16 surfaces; sequential phasing of the
  default geometry) on the same members in the same process: member-steps/s, first call, and its
  one-period Poincare error against scipy (max over 4 members and 3 periods);
* first-call (compile + run) times; run times are the best of three (the machine is shared).
  First calls are cold only with GEARTI_TI_CACHE=0 (Taichi's offline cache off).
"""
from __future__ import annotations

import argparse
import json
import math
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

SCHEME = Scheme(steps_per_period=192, transient=200, record=64, tangent=1)  # = sweeps/seed001_w.toml
STUDY = dict(Fs=0.4, Es=0.2, Er=0.2, bs=0.2, br=0.2)


def timed(fn, *a, repeat=1, **k):
    """(result, best wall time of ``repeat`` calls)."""
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        r = fn(*a, **k)
        best = min(best, time.perf_counter() - t)
    return r, best


def poincare_errors(m, pdicts, r, periods=3):
    """max |strobe k+1 - scipy(strobe k, one period)| per member."""
    out = []
    for i, pd in enumerate(pdicts):
        T = m.period(pd)
        e = 0.0
        for k in range(periods):
            xa, xb = r["strobe"][i, k], r["strobe"][i, k + 1]
            _, X, _, _ = scipy_flow(m, pd, xa, (0.0, T), rtol=1e-12, atol=1e-13)
            e = max(e, float(np.max(np.abs(np.asarray(X).reshape(-1) - xb))))
        out.append(e)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--members", type=int, default=32)
    ap.add_argument("-o", "--output", default=str(ROOT / "benchmarks" / "results" / "planetary001.json"))
    a = ap.parse_args(argv)
    n = a.members
    m = get_model("planetary001")
    res = dict(members=n, scheme=SCHEME.to_dict())
    steps = n * SCHEME.steps_per_period * (SCHEME.transient + SCHEME.record)
    ws = np.linspace(1.0, 1.6, n)
    x0 = np.tile([0.3, 0.3, 0.0, 0.0], (n, 1))
    for N in (3, 5):
        pds = [dict(m.defaults(), **STUDY, w=float(w), N=float(N)) for w in ws]
        P = np.array([m.pack(pd) for pd in pds])
        _, tc = timed(run_ensemble, m, P[:1], x0[:1], SCHEME)
        r, tb = timed(run_ensemble, m, P, x0, SCHEME, repeat=3)
        cross = r["crossings"].sum(axis=(1, 2, 3)) / SCHEME.record
        res[f"planetary001_N{N}"] = dict(
            first_call_s=tc, run_s=tb, member_steps_per_s=steps / tb, flags=np.bincount(r["flag"], minlength=4).tolist(),
            crossings_per_member_period=float(cross.mean()), lle_max=float(np.nanmax(r["lle"])),
            poincare_error_max_abs=max(poincare_errors(m, pds[::max(1, n // 4)], {k: v[::max(1, n // 4)] for k, v in r.items()
                                                                                  if isinstance(v, np.ndarray)})))
    mp = get_model("planetary001p")
    pds = [dict(mp.defaults(), **STUDY, w=float(w)) for w in ws]
    Pp = np.array([mp.pack(pd) for pd in pds])
    xp = np.tile(np.r_[[0.3] * 8, [0.0] * 8], (n, 1))
    _, tc = timed(run_ensemble, mp, Pp[:1], xp[:1], SCHEME)
    r, tb = timed(run_ensemble, mp, Pp, xp, SCHEME, repeat=3)
    k = max(1, n // 4)
    res["planetary001p_sequential"] = dict(
        first_call_s=tc, run_s=tb, member_steps_per_s=steps / tb, flags=np.bincount(r["flag"], minlength=4).tolist(),
        crossings_per_member_period=float(r["crossings"].sum(axis=(1, 2, 3)).mean() / SCHEME.record),
        lle_max=float(np.nanmax(r["lle"])),
        poincare_error_max_abs=max(poincare_errors(mp, pds[::k], {kk: v[::k] for kk, v in r.items()
                                                                  if isinstance(v, np.ndarray)})))
    sp = get_model("spur000")
    Ps = np.repeat(sp.pack(dict(w=1.05, kappa=0.18, D=0.2, Fm=0.1, E=0.2, xi=0.05))[None], n, axis=0)
    xs = np.column_stack([np.linspace(-1, 1, n), np.zeros(n)])
    _, tcs = timed(run_ensemble, sp, Ps[:1], xs[:1], SCHEME)
    rs, ts = timed(run_ensemble, sp, Ps, xs, SCHEME, repeat=3)
    res["spur000"] = dict(first_call_s=tcs, run_s=ts, member_steps_per_s=steps / ts,
                          crossings_per_member_period=float(rs["crossings"].sum(axis=(1, 2, 3)).mean() / SCHEME.record))

    # step-size convergence of the Poincare error on the period-2 orbit at w = 1.0
    pd = dict(m.defaults(), **STUDY, w=1.0)
    P1 = m.pack(pd)[None]
    settle = run_ensemble(m, P1, np.array([[1.0, 1.0, 0.0, 0.0]]), Scheme(steps_per_period=384, transient=300, record=1))
    conv = {}
    for spp in (96, 192, 384):
        sch = Scheme(steps_per_period=spp, transient=0, record=4)
        r = run_ensemble(m, P1, settle["x_final"], sch, side0=settle["side_final"])
        conv[spp] = dict(step=m.period(pd) / spp, error=poincare_errors(m, [pd], r)[0])
    # coarser steps (up to step_warn = 0.2) on the numpy reference path (same RK4 with located
    # crossings; equal to the kernel to 1e-10 by the conformance test), no new kernel compiles
    from gearti.integrate import reference_run
    for spp in (32, 48, 64):
        r = reference_run(m, pd, settle["x_final"][0], Scheme(steps_per_period=spp, transient=0, record=4),
                          side0=settle["side_final"][0])
        conv[spp] = dict(step=m.period(pd) / spp, error=poincare_errors(m, [pd], {"strobe": r["strobe"][None]})[0],
                         path="numpy reference")
    res["convergence_w1"] = {str(k): conv[k] for k in sorted(conv)}
    e = [conv[k]["error"] for k in (96, 192, 384)]
    res["observed_order"] = [math.log2(e[0] / e[1]), math.log2(e[1] / e[2])]
    print(json.dumps(res, indent=1))
    Path(a.output).parent.mkdir(parents=True, exist_ok=True)
    Path(a.output).write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
