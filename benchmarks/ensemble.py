"""Ensemble throughput and Poincare accuracy, seed 000 model, event location on.

    python benchmarks/ensemble.py [--quick] [--lanes 8,16] [--repeat 3] [--clock cpu]

Measures member-RK4-steps/s (members x steps_per_period x periods / wall
time, compile/JIT excluded: every variant is warmed up on the same problem
first, and the warm-up time is reported) of

* the Taichi kernel :func:`gearti.kernels.ensemble.run_ensemble`,
* the lane-grouped Taichi kernel :func:`gearti.kernels.lanes.run_ensemble_lanes`
  (one row per lane count),
* the same two kernels with the piecewise-affine step map off
  (``affine=False``: four RK4 stages in every smooth step; rows ``*_rk4stages``),
* a numba implementation of the same integrator written below (one member
  per ``numba.prange`` iteration; terms tabulated on the half-step grid,
  first-same-as-last RK4, Bezier-hull quick test, Hermite-cubic crossing
  search with 40 bisections, 4 Newton iterations on the true sub-step with
  direct ``cos``/``sin`` terms, restart of the step), which is the algorithm
  of :mod:`gearti.kernels.ensemble` line for line, hand-written for spur000,

all in the same process, interleaved, best of ``--repeat`` (the machine may
be shared: the load average is recorded). Then the Poincare-point
(stroboscopic sample) error of each against a tight ``scipy_flow``
reference (DOP853, rtol 1e-12, atol 1e-13) for a few members. Prints a
table and writes ``benchmarks/results/ensemble.json``. numba is the
optional ``bench`` extra; without it the numba rows are skipped.
"""
import argparse
import dataclasses
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
os.environ.setdefault("GEARTI_COMPILE", "full")  # time fully optimised kernels (small warm-up calls would compile light ones)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gearti.integrate import BISECT_ITERS, NEWTON_ITERS, THETA_MIN, Scheme, scipy_flow  # noqa: E402
from gearti.kernels.ensemble import run_ensemble, tabulate_terms  # noqa: E402
from gearti.models import get_model  # noqa: E402

MODEL = "spur000"
BASE = dict(kc1=0.1, D=0.2, Fm=0.1, E=0.2, xi=0.05)
ACCURACY_W = (0.5, 0.8, 1.5)


# --------------------------------------------------------------------------
# numba implementation of the same integrator (spur000, one member a thread)
# --------------------------------------------------------------------------
def build_numba(model):
    import numba
    from numba import njit, prange

    ix = model.ix
    iw, ixi, iFm, iE, iD = ix["w"], ix["xi"], ix["Fm"], ix["E"], ix["D"]
    ikc = np.array([ix[f"kc{k}"] for k in range(1, 9)])
    iks = np.array([ix[f"ks{k}"] for k in range(1, 9)])
    FE = 3  # FLAG_EVENTS
    FN, FD = 2, 1

    @njit(inline="always")
    def terms(t, p):
        w = p[iw]
        c1 = math.cos(w * t)
        s1 = math.sin(w * t)
        ck, sk = c1, s1
        K = 1.0 + p[ikc[0]] * c1 + p[iks[0]] * s1
        for k in range(1, 8):
            ck, sk = ck * c1 - sk * s1, sk * c1 + ck * s1
            K = K + p[ikc[k]] * ck + p[iks[k]] * sk
        return K, p[iFm] + p[iE] * w * w * c1

    @njit(inline="always")
    def acc(X, V, K, F, s0, s1, p):
        D = p[iD]
        f = X - D if s0 > 0 else (X + D if s1 < 0 else 0.0 * X)
        return F - 2.0 * p[ixi] * V - K * f

    @njit(inline="always")
    def rk4(X, V, a1, K0, F0, Kh, Fh, K1, F1, s0, s1, p, h):
        # k1 = (V, a1) given (first same as last)
        X2 = X + 0.5 * h * V
        V2 = V + 0.5 * h * a1
        a2 = acc(X2, V2, Kh, Fh, s0, s1, p)
        X3 = X + 0.5 * h * V2
        V3 = V + 0.5 * h * a2
        a3 = acc(X3, V3, Kh, Fh, s0, s1, p)
        X4 = X + h * V3
        V4 = V + h * a3
        a4 = acc(X4, V4, K1, F1, s0, s1, p)
        return (X + h / 6.0 * (V + 2.0 * V2 + 2.0 * V3 + V4),
                V + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4))

    @njit(inline="always")
    def rk4_direct(X, V, t, h, s0, s1, p):
        K0, F0 = terms(t, p)
        Kh, Fh = terms(t + 0.5 * h, p)
        K1, F1 = terms(t + h, p)
        return rk4(X, V, acc(X, V, K0, F0, s0, s1, p), K0, F0, Kh, Fh, K1, F1, s0, s1, p, h)

    @njit(inline="always")
    def herm(d0, m0, d1, m1, th):
        t2 = th * th
        t3 = t2 * th
        return (2 * t3 - 3 * t2 + 1) * d0 + (t3 - 2 * t2 + th) * m0 + (-2 * t3 + 3 * t2) * d1 + (t3 - t2) * m1

    @njit
    def bisect(d0, m0, d1, m1, lo, hi):
        for _ in range(BISECT_ITERS):
            mid = 0.5 * (lo + hi)
            if herm(d0, m0, d1, m1, mid) < 0.0:
                hi = mid
            else:
                lo = mid
        return max(0.5 * (lo + hi), THETA_MIN)

    @njit
    def first_negative(d0, m0, d1, m1):
        a = 6 * d0 + 3 * m0 - 6 * d1 + 3 * m1
        b = -6 * d0 - 4 * m0 + 6 * d1 - 2 * m1
        c = m0
        r1 = 2.0
        r2 = 2.0
        if abs(a) > 1e-300:
            disc = b * b - 4 * a * c
            if disc >= 0:
                sq = math.sqrt(disc)
                u = (-b - sq) / (2 * a)
                v = (-b + sq) / (2 * a)
                r1, r2 = min(u, v), max(u, v)
        elif abs(b) > 1e-300:
            r1 = -c / b
        lo = 0.0
        if THETA_MIN < r1 < 1.0:
            if herm(d0, m0, d1, m1, r1) < 0.0:
                return bisect(d0, m0, d1, m1, lo, r1)
            lo = r1
        if THETA_MIN < r2 < 1.0:
            if herm(d0, m0, d1, m1, r2) < 0.0:
                return bisect(d0, m0, d1, m1, lo, r2)
            lo = r2
        if d1 < 0.0:
            return bisect(d0, m0, d1, m1, lo, 1.0)
        return 2.0

    @njit
    def slow_step(X, V, sd, t, H, p, cross, mbr, rec, max_events):
        """Step [t, t+H] with crossing location; sd (2,) side flags, updated."""
        D = p[iD]
        rem, tc = H, t
        for _it in range(max_events + 1):
            X1, V1 = rk4_direct(X, V, tc, rem, sd[0], sd[1], p)
            K0, F0 = terms(tc, p)
            a0 = acc(X, V, K0, F0, sd[0], sd[1], p)
            K1, F1 = terms(tc + rem, p)
            a1 = acc(X1, V1, K1, F1, sd[0], sd[1], p)
            best, kb = 2.0, -1
            for k in range(2):
                sk = sd[k]
                off = -D if k == 0 else D
                d0 = max(sk * (X + off), 0.0)
                d1 = sk * (X1 + off)
                th = first_negative(d0, sk * V * rem, d1, sk * V1 * rem)
                if th < best:
                    best, kb = th, k
            if kb < 0:
                return X1, V1, 0
            off = -D if kb == 0 else D
            s = best * rem
            for _n in range(NEWTON_ITERS):
                Xs, Vs = rk4_direct(X, V, tc, s, sd[0], sd[1], p)
                r = Vs  # dg/dt = dX/dt
                if r != 0.0:
                    sn = s - (Xs + off) / r
                    if 0.0 < sn <= rem:
                        s = sn
            Xs, Vs = rk4_direct(X, V, tc, s, sd[0], sd[1], p)
            direction = -sd[kb]
            sd[kb] = direction  # on_cross default: keep the state, flip the side
            if rec >= 0:
                cross[mbr, rec, kb, 0 if direction < 0 else 1] += 1
            X, V = Xs, Vs
            tc += s
            rem -= s
            if rem <= 1e-14 * H:
                return X, V, 0
        return X, V, FE

    @njit(parallel=True)
    def run(P, tabK, tabF, Hs, pt, x0, s0, N, M, ntr, max_events, diverge_at,
            strobe, cross, xmin, xmax, flag, xf, sf):
        for mbr in prange(pt.shape[0]):
            q = pt[mbr]
            p = P[q]
            h = Hs[q]
            X, V = x0[mbr, 0], x0[mbr, 1]
            sd = np.empty(2)
            sd[0], sd[1] = s0[mbr, 0], s0[mbr, 1]
            D = p[iD]
            fl = 0
            lo, hi = math.inf, -math.inf
            a1 = acc(X, V, tabK[q, 0], tabF[q, 0], sd[0], sd[1], p)
            for per in range(ntr + M):
                if fl != 0:
                    break
                rec = per - ntr
                for j in range(N):
                    K0, F0 = tabK[q, 2 * j], tabF[q, 2 * j]
                    Kh, Fh = tabK[q, 2 * j + 1], tabF[q, 2 * j + 1]
                    K1, F1 = tabK[q, 2 * j + 2], tabF[q, 2 * j + 2]
                    X1, V1 = rk4(X, V, a1, K0, F0, Kh, Fh, K1, F1, sd[0], sd[1], p, h)
                    b1 = acc(X1, V1, K1, F1, sd[0], sd[1], p)
                    need = False
                    for k in range(2):
                        sk = sd[k]
                        off = -D if k == 0 else D
                        d0 = max(sk * (X + off), 0.0)
                        d1 = sk * (X1 + off)
                        if d1 < 0.0 or d0 + sk * V * h / 3.0 < 0.0 or d1 - sk * V1 * h / 3.0 < 0.0:
                            need = True
                    if need:
                        X1, V1, st = slow_step(X, V, sd, j * h, h, p, cross, mbr, rec, max_events)
                        if st != 0:
                            fl = st
                        b1 = acc(X1, V1, K1, F1, sd[0], sd[1], p)
                    X, V, a1 = X1, V1, b1
                    if not (X == X and V == V) or abs(X) > 1e300 or abs(V) > 1e300:
                        fl = FN
                    elif max(abs(X), abs(V)) > diverge_at:
                        fl = FD
                    if rec >= 0:
                        lo = min(lo, X)
                        hi = max(hi, X)
                    if fl != 0:
                        break
                if fl == 0 and rec >= 0:
                    strobe[mbr, rec, 0] = X
                    strobe[mbr, rec, 1] = V
            flag[mbr] = fl
            xmin[mbr] = lo
            xmax[mbr] = hi
            xf[mbr, 0], xf[mbr, 1] = X, V
            sf[mbr, 0], sf[mbr, 1] = sd[0], sd[1]

    def run_numba(P, x0, scheme, point_index):
        P = np.ascontiguousarray(P, dtype=np.float64)
        x0 = np.ascontiguousarray(x0, dtype=np.float64)
        pt = np.ascontiguousarray(point_index, dtype=np.int64)
        nmem = x0.shape[0]
        s0 = np.ascontiguousarray(model.initial_side(tuple(x0.T), [P[pt, i] for i in range(model.n_params)]).T)
        N, M = scheme.steps_per_period, scheme.record
        tab, H = tabulate_terms(model, P, N)
        out = dict(strobe=np.zeros((nmem, M, 2)), crossings=np.zeros((nmem, M, 2, 2), dtype=np.int32),
                   xmin=np.zeros(nmem), xmax=np.zeros(nmem), flag=np.zeros(nmem, dtype=np.int32),
                   x_final=np.zeros((nmem, 2)), side_final=np.zeros((nmem, 2)))
        run(P, np.ascontiguousarray(tab[:, :, 0]), np.ascontiguousarray(tab[:, :, 1]), H, pt, x0, s0, N, M,
            scheme.transient, scheme.max_events, float(scheme.diverge_at), out["strobe"], out["crossings"],
            out["xmin"], out["xmax"], out["flag"], out["x_final"], out["side_final"])
        out["strobe"][out["flag"] != 0] = np.nan
        return out

    return run_numba, numba.__version__


# --------------------------------------------------------------------------
def sweep_problem(model, npts, per_point, seed=0):
    rng = np.random.default_rng(seed)
    w = np.linspace(0.1, 2.1, npts)
    P = model.pack(dict(w=w, **BASE))
    x0 = rng.uniform(-1, 1, (npts * per_point, 2))
    pi = np.repeat(np.arange(npts), per_point)
    return P, x0, pi


CLOCK = {"wall": time.perf_counter, "cpu": time.process_time}


def timed(fn, clock=time.perf_counter):
    t = clock()
    out = fn()
    return clock() - t, out


def poincare_errors(model, variants, scheme, x0=(0.05, 0.0)):
    """Max |strobe - scipy| over the recorded periods, per w and variant."""
    rows = []
    P = model.pack(dict(w=np.array(ACCURACY_W), **BASE))
    X0 = np.tile(np.asarray(x0, float), (len(ACCURACY_W), 1))
    pi = np.arange(len(ACCURACY_W))
    res = {name: fn(P, X0, scheme, pi) for name, fn in variants.items()}
    for iw, w in enumerate(ACCURACY_W):
        T = 2 * math.pi / w
        te = T * np.arange(scheme.transient + 1, scheme.transient + scheme.record + 1)
        t0 = time.perf_counter()
        _, xs, _, cr = scipy_flow(model, dict(w=w, **BASE), x0, (0.0, te[-1]), t_eval=te)
        ref_t = time.perf_counter() - t0
        # contact loss: does the orbit leave X = +D over the recorded window
        cl = any(k == 0 and d < 0 and t > T * scheme.transient for t, k, d in cr)
        row = dict(w=w, contact_loss=bool(cl), crossings_per_period=len([c for c in cr if c[0] > T * scheme.transient])
                   / scheme.record, scipy_seconds=ref_t)
        for name, r in res.items():
            row[name] = float(np.max(np.abs(r["strobe"][iw] - xs)))
        rows.append(row)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller ensemble and shorter runs")
    ap.add_argument("--lanes", default="8,16", help="lane counts of the lane kernel (comma list, '' for none)")
    ap.add_argument("--repeat", type=int, default=3, help="timed repetitions (best is kept)")
    ap.add_argument("--no-numba", action="store_true")
    ap.add_argument("--cold", action="store_true",
                    help="disable Taichi's offline kernel cache, so the warm-up times are full compile times")
    ap.add_argument("--clock", choices=sorted(CLOCK), default="wall",
                    help="wall time (the default), or the process's CPU time: with GEARTI_THREADS=1 "
                         "NUMBA_NUM_THREADS=1, the figure that other programs on a shared machine disturb least")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "ensemble.json"))
    a = ap.parse_args(argv)
    clock = CLOCK[a.clock]
    if a.cold:
        # read when taichi is started (lazily, on the first run)
        os.environ["GEARTI_TI_CACHE"] = "0"
        os.environ["TI_OFFLINE_CACHE"] = "0"
    model = get_model(MODEL)
    if a.quick:
        npts, per, scheme = 50, 40, Scheme(steps_per_period=128, transient=20, record=8)
    else:
        npts, per, scheme = 200, 100, Scheme(steps_per_period=128, transient=100, record=28)
    # the same scheme, so the accuracy runs reuse the compiled kernels
    acc_scheme = scheme
    P, x0, pi = sweep_problem(model, npts, per)
    nmem = x0.shape[0]
    steps = nmem * scheme.steps_per_period * (scheme.transient + scheme.record)

    variants = {"taichi_ensemble": lambda P_, x_, s_, p_: run_ensemble(model, P_, x_, s_, point_index=p_)}
    lane_counts = [int(v) for v in a.lanes.split(",") if v.strip()]
    if lane_counts:
        from gearti.kernels.lanes import run_ensemble_lanes
        for L in lane_counts:
            variants[f"taichi_lanes{L}"] = (lambda L_: lambda P_, x_, s_, p_: run_ensemble_lanes(
                model, P_, x_, s_, point_index=p_, lanes=L_))(L)
    # the same kernels with the four RK4 stages in every smooth step (the piecewise-affine
    # step map off): the baseline of that change, in the same run
    variants["taichi_ensemble_rk4stages"] = lambda P_, x_, s_, p_: run_ensemble(
        model, P_, x_, s_, point_index=p_, lanes=0, affine=False)
    for L in lane_counts[:1]:
        variants[f"taichi_lanes{L}_rk4stages"] = (lambda L_: lambda P_, x_, s_, p_: run_ensemble_lanes(
            model, P_, x_, s_, point_index=p_, lanes=L_, affine=False))(L)
    # the location-off baselines: RK4 straight through the kinks (scheme.locate
    # = False, sides from the sign of g at each stage): the smooth step's price
    off = dataclasses.replace(scheme, locate=False)
    unlocated = {"taichi_ensemble_unlocated": lambda P_, x_, s_, p_: run_ensemble(
        model, P_, x_, off, point_index=p_, lanes=0)}
    for L in lane_counts[:1]:
        unlocated[f"taichi_lanes{L}_unlocated"] = (lambda L_: lambda P_, x_, s_, p_: run_ensemble_lanes(
            model, P_, x_, off, point_index=p_, lanes=L_))(L)
    numba_version = None
    if not a.no_numba:
        try:
            run_numba, numba_version = build_numba(model)
            variants["numba_prange"] = lambda P_, x_, s_, p_: run_numba(P_, x_, s_, p_)
        except ImportError:
            print("numba not installed (pip install gearti[bench]); numba rows skipped")

    timed_variants = {**variants, **unlocated}
    # warm-up (compile / JIT) on a small slice of the same problem
    sl = slice(0, min(nmem, 2 * per))
    warm = {}
    for name, fn in timed_variants.items():
        warm[name], _ = timed(lambda: fn(P, x0[sl], scheme, pi[sl]), clock)
    best = {name: math.inf for name in timed_variants}
    outs = {}
    loads = []
    for _ in range(a.repeat):
        for name, fn in timed_variants.items():
            loads.append(os.getloadavg()[0])
            dt, outs[name] = timed(lambda: fn(P, x0, scheme, pi), clock)
            best[name] = min(best[name], dt)
    ref = outs["taichi_ensemble"]
    agree = {}
    for name, o in ((n, outs[n]) for n in variants):
        ok = (o["flag"] == 0) & (ref["flag"] == 0)
        d = np.abs(o["strobe"][ok] - ref["strobe"][ok]).reshape(ok.sum(), -1).max(axis=1)
        agree[name] = dict(max_abs_vs_ensemble_median=float(np.median(d)) if d.size else 0.0,
                           frac_members_within_1e9=float(np.mean(d < 1e-9)) if d.size else 1.0,
                           crossings=int(o["crossings"].sum()))
    acc = poincare_errors(model, variants, acc_scheme)

    rate = {name: steps / best[name] for name in timed_variants}
    off_rate = {n: rate[n] for n in unlocated}
    print(f"\nseed 000 ({MODEL}), {nmem} members ({npts} points x {per}), N={scheme.steps_per_period}, "
          f"{scheme.transient}+{scheme.record} periods, event location on, {os.cpu_count()} cores, "
          f"load avg during timing {min(loads):.1f}..{max(loads):.1f}, "
          f"warm-up {'with full compiles' if a.cold else 'may be Taichi offline-cache loads (--cold: full compiles)'}")
    print(f"{'variant':24s} {'Msteps/s':>10s} {'best s':>8s} {'warm-up s':>10s} {'x numba':>8s} "
          f"{'crossings':>10s} {'|d| vs ens (median)':>20s}")
    nb = rate.get("numba_prange")
    for name in variants:
        ratio = f"{rate[name] / nb:8.2f}" if nb else "       -"
        print(f"{name:24s} {rate[name] / 1e6:10.1f} {best[name]:8.3f} {warm[name]:10.2f} {ratio} "
              f"{agree[name]['crossings']:10d} {agree[name]['max_abs_vs_ensemble_median']:20.2e}")
    for n, r in off_rate.items():
        print(f"{n:26s} {r / 1e6:10.1f} Msteps/s (location off: RK4 through the kinks, order ~2-3); "
              f"located/unlocated: ensemble {rate['taichi_ensemble'] / off_rate['taichi_ensemble_unlocated']:.2f}"
              + "".join(f", lanes{L} {rate[f'taichi_lanes{L}'] / r:.2f}" for L in lane_counts[:1]
                        if n == f"taichi_lanes{L}_unlocated"))
    print(f"\nPoincare-point error vs scipy_flow (DOP853 rtol 1e-12), x0=(0.05, 0), N={acc_scheme.steps_per_period}, "
          f"periods {acc_scheme.transient + 1}..{acc_scheme.transient + acc_scheme.record}")
    print(f"{'w':>5s} {'contact loss':>12s} {'cross/per':>9s} " + " ".join(f"{n:>16s}" for n in variants))
    for r in acc:
        print(f"{r['w']:5.2f} {str(r['contact_loss']):>12s} {r['crossings_per_period']:9.2f} "
              + " ".join(f"{r[n]:16.2e}" for n in variants))
    result = dict(
        model=MODEL, params=BASE, quick=a.quick, members=nmem, points=npts, per_point=per,
        scheme=scheme.to_dict(), member_steps=steps, cores=os.cpu_count(), machine=platform.processor() or
        platform.machine(), load_average_during_timing=[min(loads), max(loads)], repeat=a.repeat,
        numba_version=numba_version,
        taichi_offline_cache=not a.cold,
        warmup_note=("warm-up = first call on a small slice: Taichi compile (or offline-cache load when "
                     "taichi_offline_cache), numba JIT (no cache)"),
        throughput={n: dict(steps_per_s=rate[n], best_seconds=best[n], warmup_seconds=warm[n],
                            ratio_to_numba=(rate[n] / nb if nb else None), **agree[n]) for n in variants},
        unlocated={n: dict(steps_per_s=rate[n], best_seconds=best[n], warmup_seconds=warm[n]) for n in unlocated},
        threads=os.environ.get("GEARTI_THREADS", "all"), clock=a.clock,
        poincare=dict(scheme=acc_scheme.to_dict(), x0=[0.05, 0.0], reference="scipy_flow DOP853 rtol=1e-12 atol=1e-13",
                      rows=acc),
        command="python " + " ".join(["benchmarks/ensemble.py"] + (sys.argv[1:] if argv is None else list(argv))),
    )
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(result, indent=1))
    print(f"\nwrote {a.out}")
    return result


if __name__ == "__main__":
    main()
