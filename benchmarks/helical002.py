"""helical002 benchmark: ensemble throughput beside spur000, compile times, Poincare-map error,
and the cost of the physical mapping (dry / isothermal / thermal excitations).

    GEARTI_THREADS=1 GEARTI_TI_CACHE=0 .venv/bin/python benchmarks/helical002.py [--members 64]
        [--no-mapping] [-o benchmarks/results/helical002.json]

* member-steps/s of the ensemble kernel (RK4 + one tangent vector, the seed002 sweeps' Scheme:
  128 steps per period, 300 + 64 periods) for helical002 (10 states) and spur000 (2 states) in
  the same process, at Omega = 1.5 (chaotic at the sweep parameters) with the parameters of
  sweeps/seed002_omega_isothermal.toml;
* compile time: the first call of each kernel (with GEARTI_TI_CACHE=0 the offline cache is off,
  so it is the Taichi compile);
* the one-period Poincare-map error of the kernel against the scipy reference flow (DOP853,
  rtol 1e-11) started from the kernel's strobe k, at a periodic point (Omega = 0.8);
* the mapping: wall time of physical_to_params for each lubrication case (no disk cache).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
os.environ.setdefault("GEARTI_COMPILE", "full")  # time fully optimised kernels (small warm-up calls would compile light ones)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gearti.integrate import Scheme, scipy_flow  # noqa: E402
from gearti.kernels.ensemble import run_ensemble  # noqa: E402
from gearti.models import get_model  # noqa: E402

SCHEME = Scheme(steps_per_period=128, transient=300, record=64, tangent=1)  # = sweeps/seed002_omega_*.toml


def timed(fn, *a, **k):
    t = time.perf_counter()
    r = fn(*a, **k)
    return r, time.perf_counter() - t


def sweep_params(case="isothermal"):
    with open(ROOT / "sweeps" / f"seed002_omega_{case}.toml", "rb") as f:
        return tomllib.load(f)["params"]


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--members", type=int, default=64)
    ap.add_argument("--no-mapping", action="store_true")
    ap.add_argument("-o", "--output", default=str(ROOT / "benchmarks" / "results" / "helical002.json"))
    a = ap.parse_args(argv)
    m = get_model("helical002")
    n = a.members
    res = dict(members=n, scheme=SCHEME.to_dict())
    steps = n * SCHEME.steps_per_period * (SCHEME.transient + SCHEME.record)
    pd = dict(m.defaults(), **sweep_params(), w=1.5)
    P = np.repeat(m.pack(pd)[None], n, axis=0)
    x0 = np.zeros((n, m.n_state))
    x0[:, 8] = np.linspace(0.5, 2.0, n)
    _, tc = timed(run_ensemble, m, P[:1], x0[:1], SCHEME)
    r, tb = timed(run_ensemble, m, P, x0, SCHEME)
    res["helical002"] = dict(first_call_s=tc, run_s=tb, member_steps_per_s=steps / tb,
                             lle_mean=float(np.nanmean(r["lle"])), flags=np.bincount(r["flag"], minlength=4).tolist())
    sp = get_model("spur000")
    Ps = np.repeat(sp.pack(dict(w=1.05, kappa=0.18, D=0.2, Fm=0.1, E=0.2, xi=0.05))[None], n, axis=0)
    xs = np.column_stack([np.linspace(-1, 1, n), np.zeros(n)])
    _, tcs = timed(run_ensemble, sp, Ps[:1], xs[:1], SCHEME)
    _, ts = timed(run_ensemble, sp, Ps, xs, SCHEME)
    res["spur000"] = dict(first_call_s=tcs, run_s=ts, member_steps_per_s=steps / ts)
    res["throughput_ratio_spur_over_helical"] = res["spur000"]["member_steps_per_s"] / res["helical002"]["member_steps_per_s"]

    # Poincare-map error at a periodic point
    pp = dict(pd, w=0.8)
    sch = Scheme(steps_per_period=128, transient=300, record=4)
    rk = run_ensemble(m, m.pack(pp)[None], np.array([[0, 0, 0, 0, 0, 0, 0, 0, 1.3, 0.0]]), sch)
    S = rk["strobe"][0]
    T = m.period(pp)
    errs = []
    for k in range(3):
        _, X, _, _ = scipy_flow(m, pp, S[k], (0.0, T), rtol=1e-11, atol=1e-12)
        errs.append(float(np.max(np.abs(np.asarray(X).ravel() - S[k + 1]))))
    res["poincare_error_per_period"] = errs

    if not a.no_mapping:
        from gearti.physics.helical import physical_to_params
        res["mapping_s"] = {}
        for case in ("dry", "isothermal", "thermal"):
            try:
                _, t = timed(physical_to_params, lubrication=case, cache_dir="")
            except ValueError as e:
                res["mapping_s"][case] = str(e)
                continue
            res["mapping_s"][case] = t
    out = Path(a.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1))
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
