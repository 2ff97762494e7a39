"""EHL benchmark: seed 000 Table 1 case at 1000 and 2000 nodes, and a whole mesh cycle.

    python benchmarks/ehl.py            # writes benchmarks/results/ehl.json

OpenBLAS is pinned to one thread unless OPENBLAS_NUM_THREADS is set: on the 2 shared
cores used for development the threaded LU of a 1000x1000 Jacobian was up to 10x slower
than the single-threaded one.
"""
from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gearti.physics import geometry as geo  # noqa: E402
from gearti.physics.ehl import solve_ehl  # noqa: E402
from gearti.physics.mesh import ehl_along_mesh  # noqa: E402


def table1(N, repeats=5):
    # seed 000 Tables 1-2: w 5e5 N/m, u 1 m/s, R 0.015 m, E' 2.2e11 Pa, eta0 0.06 Pa s, alpha 22.6/GPa
    times, r = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        r = solve_ehl(5e5, 0.015, 1.0, 2.2e11, 0.06, 22.6e-9, N=N)
        times.append(time.perf_counter() - t)
    found, xs, ps = r.spike
    return {"case": f"seed000 Table 1, N={N}", "N": N, "t_min_s": min(times), "t_median_s": statistics.median(times),
            "iterations_fine": r.iterations, "iterations_coarse": r.extra["iterations_coarse"],
            "factorizations_fine": r.extra["factorizations"], "residual": r.residual,
            "h_c_um": r.h_c * 1e6, "h_min_um": r.h_min * 1e6, "X_min": r.X_min, "pH_GPa": r.pH / 1e9,
            "p_spike_over_pH": ps, "X_spike": xs}


def mesh_cycle(n=60, N=1000):
    g, lub, op = geo.seed000_table3(), geo.seed000_lubricant(), geo.seed000_operating()
    t = time.perf_counter()
    ds = ehl_along_mesh(g, lub, op, n=n, N=N, film_stiffness="global")
    dt = time.perf_counter() - t
    return {"case": f"seed000 Table 3 mesh, {n} positions A..E, N={N}", "positions": n, "N": N, "t_total_s": dt,
            "t_per_position_s": dt / n, "iterations_mean": float(ds["iterations"].mean()),
            "h_c_um_range": [float(ds["h_c"].min()) * 1e6, float(ds["h_c"].max()) * 1e6],
            "h_min_um_range": [float(ds["h_min"].min()) * 1e6, float(ds["h_min"].max()) * 1e6],
            "pH_GPa_max": float(ds["pH"].max()) / 1e9, "max_residual": float(ds["residual"].max())}


def main():
    load0 = os.getloadavg()[0]
    solve_ehl(5e5, 0.015, 1.0, 2.2e11, 0.06, 22.6e-9, N=300)      # warm-up (imports, kernels)
    rows = [table1(1000), table1(2000, repeats=3)]
    mc = mesh_cycle()
    print(f"{'case':44s} {'t_min [s]':>10s} {'t_med [s]':>10s} {'it':>4s} {'h_c [um]':>9s} {'h_min [um]':>10s}")
    for r in rows:
        print(f"{r['case']:44s} {r['t_min_s']:10.3f} {r['t_median_s']:10.3f} {r['iterations_fine']:4d} "
              f"{r['h_c_um']:9.4f} {r['h_min_um']:10.4f}")
    print(f"{mc['case']:44s} total {mc['t_total_s']:.2f} s, {mc['t_per_position_s']:.3f} s/position, "
          f"h_c {mc['h_c_um_range'][0]:.3f}-{mc['h_c_um_range'][1]:.3f} um")
    out = {"table1": rows, "mesh_cycle": mc,
           "env": {"python": platform.python_version(), "machine": platform.machine(), "cpus": os.cpu_count(),
                   "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS"),
                   "loadavg_1min_start": load0, "loadavg_1min_end": os.getloadavg()[0],
                   "time_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}}
    path = Path(__file__).resolve().parent / "results" / "ehl.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=2))
    print(f"wrote {path} (1-min load average {load0:.2f} -> {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs)")


if __name__ == "__main__":
    main()
