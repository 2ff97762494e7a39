"""Continuation benchmarks (issue 16): ``gearti continue`` end to end with its
time split and the seed 000 Table 4 comparison, one long branch, a
500-point two-parameter curve, and the (w, E) regime map with continued curves.

    GEARTI_THREADS=1 .venv/bin/python benchmarks/continuation.py quickstart [--out out/bench_cont] [--max-period 8]
    GEARTI_THREADS=1 .venv/bin/python benchmarks/continuation.py branch [--steps 2048]
    GEARTI_THREADS=1 .venv/bin/python benchmarks/continuation.py curve [--points 500]
    GEARTI_THREADS=1 .venv/bin/python benchmarks/continuation.py figure [--out out/bench_cont]
    GEARTI_THREADS=1 .venv/bin/python benchmarks/continuation.py orbits [--max-period 8] [--w 1.08321547 1.46972633]

Results are merged into ``benchmarks/results/continuation.json``; the figure
goes to ``docs/figures/continuation_wE.png``.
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

RESULTS = ROOT / "benchmarks" / "results" / "continuation.json"
SEED = dict(D=0.2, Fm=0.1, E=0.2, xi=0.05, kappa=0.18)


def save(key, value):
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    data = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    data[key] = value
    RESULTS.write_text(json.dumps(data, indent=1, default=float) + "\n")


def archive(out, spec, name):
    """``out/name``, run from ``sweeps/spec`` unless it is there already."""
    from gearti.cli import main

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    arc = out / name
    if not arc.exists():
        assert main(["run", str(ROOT / "sweeps" / spec), "-o", str(arc), "--no-plot"]) == 0
    return out, arc


def cmd_quickstart(a):
    import csv
    import io

    from gearti.continuation import bifurcation_table
    from gearti.continuation.cli import continue_archive
    from gearti.continuation.tables import compare_table

    out, arc = archive(a.out, "quickstart.toml", "quickstart.zarr")
    t0 = time.perf_counter()
    branches, ds, info = continue_archive(str(arc), max_period=a.max_period, progress=False,
                                          scan=tuple(a.scan), steps=a.steps)
    wall = time.perf_counter() - t0
    rows = list(csv.DictReader(io.StringIO(bifurcation_table(branches, fmt="csv"))))
    (out / "quickstart_table.md").write_text(bifurcation_table(branches))
    cmp = compare_table(rows)
    res = dict(wall_s=wall, branches=len(branches), points=int(sum(len(b) for b in branches)), special=len(rows),
               max_period=a.max_period, scan=list(a.scan), steps=a.steps, info=info, table4=cmp)
    save(f"quickstart_maxp{a.max_period}" + ("_scan" if a.scan else ""), res)
    print(f"{len(branches)} branches, {res['points']} points, {len(rows)} special points, {wall:.1f} s")
    print("time split: " + ", ".join(f"{k[2:]} {v:.1f} s" for k, v in info.items() if k.startswith("t_")))
    print("| seed | w (seed) | ours | w (ours) | diff | lambda (seed) | lambda (ours) | transition |")
    print("|---|---|---|---|---|---|---|---|")
    for c in cmp:
        if c["ours"] is None:
            print(f"| {c['seed']} | {c['w_seed']} | - | - | - | | | |")
        else:
            print(f"| {c['seed']} | {c['w_seed']} | {c['ours']} | {c['w']!r} | {c['diff']:+.2e} | "
                  f"{c['lam_seed'] if c['lam_seed'] is not None else '—'} | {c['lam']} | {c['transition']} |")
    return 0


def cmd_orbits(a):
    """Every orbit we can find at given w (seed 000's unreached GR4, GR5):
    the quickstart branches (``gearti continue --max-period N``) where they
    cross w, shot there, plus a shooting scan (grid x grid starts, periods
    1..N) for orbits on no branch; label, multipliers, grazing distance to
    each surface (the extremum of g_k nearest zero)."""
    from gearti.continuation import TaichiFlow, coexisting_orbits, shoot
    from gearti.continuation.cli import continue_archive

    _out, arc = archive(a.out, "quickstart.toml", "quickstart.zarr")
    branches, _ds, _info = continue_archive(str(arc), max_period=a.max_period, progress=False)
    flow = TaichiFlow(branches[0].model, steps_per_period=2048)
    res = {}
    rng = np.random.default_rng(0)
    grid = rng.uniform(-0.6, 0.6, (a.grid * a.grid, 2))
    for w in a.w:
        P = branches[0].P_at(w)
        found = []
        for b, br in enumerate(branches):
            lam, x = np.asarray(br.lam), np.asarray(br.x)
            for j in np.nonzero((lam[:-1] - w) * (lam[1:] - w) <= 0)[0]:
                th = (w - lam[j]) / (lam[j + 1] - lam[j]) if lam[j + 1] != lam[j] else 0.0
                o = shoot(flow, x[j] + th * (x[j + 1] - x[j]), P, n=br.n, extrema=True)
                if not any(o.same_as(f, 1e-6) for _, f in found):
                    found.append((f"branch {b}", o))
        for o in coexisting_orbits(flow, P, seeds=grid, max_period=a.max_period, extrema=True):
            if not any(o.same_as(f, 1e-6) for _, f in found):
                found.append(("scan", o))
        rows = [dict(source=src, label=o.label, multipliers=[complex(m) for m in o.multipliers],
                     graze=[float(g) for g in o.graze]) for src, o in sorted(found, key=lambda t: (t[1].n, t[0]))]
        res[repr(w)] = [dict(r, multipliers=[(m.real, m.imag) for m in r["multipliers"]]) for r in rows]
        print(f"w = {w!r}: {len(rows)} distinct orbits of period <= {a.max_period}")
        for r in rows:
            mu = ", ".join(f"{m.real:.6g}" + (f"{m.imag:+.6g}j" if abs(m.imag) > 1e-12 else "") for m in r["multipliers"])
            print(f"  {r['source']:10s} {r['label']:10s} mu ({mu})  graze {np.round(r['graze'], 6).tolist()}")
    save(f"orbits_maxp{a.max_period}", res)
    return 0


def _main_branch(flow, w0=0.5, w1=0.95):
    from gearti.continuation import continue_orbit, shoot

    o = shoot(flow, [0.3, 0.0], {**SEED, "w": w0}, extrema=False)
    return continue_orbit(flow, o, "w", (w0, w1), ds=0.01, ds_max=0.02)


def cmd_branch(a):
    from gearti.continuation import ScipyFlow, TaichiFlow, continue_orbit, shoot
    from gearti.models import get_model

    m = get_model("spur000")
    flow = TaichiFlow(m, steps_per_period=a.steps)
    o = shoot(flow, [0.3, 0.0], {**SEED, "w": 0.1}, extrema=False)  # loads the kernel
    t0 = time.perf_counter()
    br = continue_orbit(flow, o, "w", (0.1, 2.1), ds=0.006, ds_max=0.006, max_points=1200)
    t1 = time.perf_counter()
    sf = ScipyFlow(m)
    idx = np.linspace(0, len(br) - 1, 4).astype(int)
    t2 = time.perf_counter()
    for i in idx:
        sf.evolve(br.x[i], None, br.P_at(br.lam[i]), 1, extrema=False)
    per = (time.perf_counter() - t2) / len(idx)
    res = dict(steps=a.steps, points=len(br), special=len(br.special), seconds=t1 - t0,
               ms_per_point=1e3 * (t1 - t0) / len(br), scipy_s_per_eval=per)
    save(f"branch_{a.steps}", res)
    print(res)
    return 0


def cmd_curve(a):
    from gearti.continuation import TaichiFlow
    from gearti.continuation.twopar import continue_point
    from gearti.models import get_model

    m = get_model("spur000")
    flow = TaichiFlow(m, steps_per_period=a.steps)
    br = _main_branch(flow)
    sp = next(q for q in br.special if q.kind == a.kind)
    t0 = time.perf_counter()
    cv = continue_point(flow, a.kind, sp.x0, br.P_at(sp.param), 1, ("w", "E"), (0.2, 2.1), (0.01, 2.0),
                        ds=0.005, ds_max=a.ds_max, max_points=a.points, surface=sp.surface, direction=a.direction)
    dt = time.perf_counter() - t0
    ab = np.asarray(cv.ab)
    res = dict(kind=a.kind, start=sp.param, direction=a.direction, steps=a.steps, points=len(cv), seconds=dt, ms_per_point=1e3 * dt / len(cv),
               stop=cv.stop_reason, w_range=[float(ab[:, 0].min()), float(ab[:, 0].max())],
               E_range=[float(ab[:, 1].min()), float(ab[:, 1].max())],
               codim2=[(q.kind, q.a, q.b, q.label_before, q.label_after) for q in cv.special])
    save(f"curve_{a.kind}_{a.points}_{'up' if a.direction > 0 else 'down'}", res)
    print(res)
    return 0


def cmd_figure(a):
    from gearti.cli import main

    out, arc = archive(a.out, "seed000_curves_wE.toml", "regime_wE.zarr")
    t0 = time.perf_counter()
    assert main(["continue", str(arc), "--at", "E=0.2", "--no-progress", "--max-period", "2",
                 "--csv", str(out / "wE.csv"), "--md", str(out / "wE.md")]) == 0
    t1 = time.perf_counter()
    times = {}
    for pt in a.points.split(","):
        t = time.perf_counter()
        rc = main(["continue2", str(arc), "--point", pt, "--params", "w,E", "--max-points", "400"])
        times[pt] = (rc, time.perf_counter() - t)
    png = ROOT / "docs" / "figures" / "continuation_wE.png"
    if png.exists():
        png.unlink()
    assert main(["regime", str(arc), "--x", "w", "--y", "E", "-o", str(png)]) == 0
    save("figure_wE", dict(continue_s=t1 - t0, continue2=times, figure=str(png.relative_to(ROOT))))
    print(times)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    q = sub.add_parser("quickstart")
    q.add_argument("--out", default="out/bench_cont")
    q.add_argument("--max-period", type=int, default=8)
    q.add_argument("--steps", type=int, default=2048)
    q.add_argument("--scan", type=float, nargs="*", default=[])
    b = sub.add_parser("branch")
    b.add_argument("--steps", type=int, default=2048)
    c = sub.add_parser("curve")
    c.add_argument("--points", type=int, default=500)
    c.add_argument("--kind", default="SN", choices=["SN", "PD", "GR"])
    c.add_argument("--steps", type=int, default=2048)
    c.add_argument("--ds-max", type=float, default=0.01)
    c.add_argument("--direction", type=int, default=-1, help="+1: increasing E first, -1: decreasing")
    o = sub.add_parser("orbits", help="every orbit found at given w (seed 000's unreached GR4, GR5)")
    o.add_argument("--out", default="out/bench_cont")
    o.add_argument("--max-period", type=int, default=8)
    o.add_argument("--grid", type=int, default=8)
    o.add_argument("--w", type=float, nargs="+", default=[1.08321547, 1.46972633])
    f = sub.add_parser("figure")
    f.add_argument("--out", default="out/bench_cont")
    f.add_argument("--points", default="GR1,SN1,PD1")
    a = ap.parse_args(argv)
    return {"quickstart": cmd_quickstart, "branch": cmd_branch, "curve": cmd_curve, "figure": cmd_figure,
            "orbits": cmd_orbits}[a.cmd](a)


if __name__ == "__main__":
    sys.exit(main())
