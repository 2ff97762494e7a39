"""The floor of a located seed 000 sweep step on this machine: what the step maps alone cost.

    GEARTI_THREADS=1 python benchmarks/map_floor.py [--members 20000] [--periods 32] [--repeat 3]

The engine issue's target is 1e9 member-steps/s on 2 cores for the seed 000 sweep workload
(``benchmarks/ensemble.py``), that is 2 ns of CPU per member-step. This benchmark times two
Taichi kernels that do less than any located step can: 8 members of a parameter point per lane
group (the lane kernel's layout), seed 000's own RK4 step maps from ``affine_tables``, and
nothing else (no hull test, no end-of-step field, no crossing, no health flag, no recording):

* ``map``: every lane on the contact side, ``x <- M_j x + v_j`` (4 + 2 multiply-adds a member);
* ``map+select``: each lane picks its side combination's coefficients from the group's row by
  the tree of selects the lane kernel uses (the sides fixed per lane, so nothing ever crosses).

Reports ns of CPU per member-step (one thread: ``GEARTI_THREADS=1``, ``--clock`` CPU time) and
the member-steps/s two such threads would reach, beside the 2 ns budget. Best of ``--repeat``.
"""
import argparse
import json
import time

import numpy as np

from gearti.kernels import init
from gearti.kernels.builder import affine_tables, tabulate_terms
from gearti.models import get_model

L = 8  # lanes per group, as benchmarks/ensemble.py --lanes 8


def build(ti, select: bool):
    S = ti.static

    @ti.kernel
    def run(aff: ti.types.ndarray(), X0: ti.types.ndarray(), up: ti.types.ndarray(), Xf: ti.types.ndarray(),
            M: ti.i32):
        for g in range(X0.shape[0]):
            q = g  # one parameter point per group
            X = ti.Matrix([[X0[g, l, i] for i in S(range(2))] for l in S(range(L))], dt=ti.f64)
            U = ti.Vector([up[g, l] for l in S(range(L))], dt=ti.i32)
            for _per in range(M):
                for j in range(aff.shape[1]):
                    # the group's row: every combination's 6 coefficients (the lane kernel reads the same)
                    A = ti.Matrix([[aff[q, j, c, i] for i in S(range(6))] for c in S(range(4))], dt=ti.f64)
                    for l in S(range(L)):
                        c = ti.Vector([A[3, i] for i in S(range(6))], dt=ti.f64)  # drive-side contact
                        if S(select):
                            u0 = U[l] & 1
                            u1 = (U[l] >> 1) & 1
                            for i in S(range(6)):
                                c[i] = ti.select(u1 == 1, ti.select(u0 == 1, A[3, i], A[2, i]),
                                                 ti.select(u0 == 1, A[1, i], A[0, i]))
                        x0 = X[l, 0]
                        x1 = X[l, 1]
                        X[l, 0] = c[0] * x0 + c[1] * x1 + c[4]
                        X[l, 1] = c[2] * x0 + c[3] * x1 + c[5]
            for l in S(range(L)):
                for i in S(range(2)):
                    Xf[g, l, i] = X[l, i]

    return run


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--members", type=int, default=20000)
    ap.add_argument("--periods", type=int, default=32)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    for k in ("members", "periods", "repeat"):
        if getattr(a, k) < 1:
            ap.error(f"--{k} must be at least 1, got {getattr(a, k)}")
    ti = init()
    m = get_model("spur000")
    N = 128
    ng = max(a.members // L, 1)
    # the benchmark workload's parameters (benchmarks/ensemble.py): D 0.2, Fm 0.1, E 0.2, xi 0.05, w over [0.1, 2.1]
    P = m.pack(dict(w=np.linspace(0.1, 2.1, ng), kc1=0.1, D=0.2, Fm=0.1, E=0.2, xi=0.05))
    tab, H = tabulate_terms(m, P, N)
    aff = affine_tables(m, P, tab, H, N)
    rng = np.random.default_rng(0)
    X0 = 0.3 + 0.01 * rng.standard_normal((ng, L, 2))
    up = np.full((ng, L), 3, dtype=np.int32)  # both flags up: the drive-side contact combination
    rows = []
    for name, sel in (("map", False), ("map+select", True)):
        k = build(ti, sel)
        Xf = np.zeros_like(X0)
        k(aff, X0, up, Xf, 1)  # compile
        best = np.inf
        for _ in range(a.repeat):
            t = time.process_time()
            k(aff, X0, up, Xf, a.periods)
            best = min(best, time.process_time() - t)
        steps = ng * L * N * a.periods
        ns = best / steps * 1e9
        rows.append(dict(kernel=name, members=ng * L, periods=a.periods, cpu_seconds=best,
                         ns_per_member_step=ns, two_threads_member_steps_per_s=2e9 / ns,
                         finite=bool(np.isfinite(Xf).all())))
        print(json.dumps(rows[-1]), flush=True)
    print(f"budget of 1e9 member-steps/s on 2 cores: 2.0 ns of CPU per member-step; the maps alone: "
          + ", ".join(f"{r['kernel']} {r['ns_per_member_step']:.2f} ns" for r in rows))


if __name__ == "__main__":
    main()
