"""Basin-of-attraction benchmark: seed 000 model, 1000 x 1000 cells, early stopping on and off.

    python benchmarks/basins.py [--n 1000] [--off-n 250] [--w 0.6]

Seed 000 lubricated parameters (D = 0.2, Fm = 0.1, E = 0.2, xi = 0.05,
kappa = 0.18) at w = 0.6, between SN2 (0.5694) and GR1 (0.6335), where the
1-0-0 and 1-1-1 period-1 motions coexist. The basin is taken over the
section plane (X, V) in [-1.5, 1.5]^2 with :func:`gearti.analysis.basins.basin`.

Reports wall time (discovery + early-stopping kernel + resolution) and
member-steps/s (RK4 grid steps of the kernel pass / its wall time) with
early stopping on (n x n cells; the default recurrence + basin-cell reuse, and
recurrence only) and off (every member runs the fixed
horizon ``max_periods``; measured on an ``--off-n`` square grid, wall time
scaled to n x n by the member count, since a fixed horizon costs the same
per member). The kernels are compiled (warm-up) before timing. Writes
``benchmarks/results/basins.json``; the machine may be shared, so the
load average is recorded.
"""
import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gearti.analysis.basins import basin  # noqa: E402

PARAMS = dict(kappa=0.18, D=0.2, Fm=0.1, E=0.2, xi=0.05)


def run(n, w, early_stop, max_periods, reuse=4):
    ds = basin("spur000", dict(PARAMS, w=w), ("X", -1.5, 1.5, n), ("V", -1.5, 1.5, n), early_stop=early_stop,
               max_periods=max_periods, reuse=reuse)
    st = json.loads(ds.attrs["stats"])
    fr = {str(ds["att_label"].values[a]): [float(ds["fraction"][a]), float(ds["fraction_err"][a])]
          for a in range(ds.sizes["attractor"])}
    fr["-1"] = [float(ds["fraction"][-1]), float(ds["fraction_err"][-1])]
    return dict(cells=n * n, wall_s=st["total_s"], kernel_s=st["kernel_s"], discovery_s=st["discovery_s"],
                resolve_s=st["resolve_s"], kernel_member_steps=st["kernel_member_steps"],
                member_steps_per_s=st["kernel_member_steps"] / st["kernel_s"],
                mean_settle_periods=float(ds["settle_periods"].mean()), unsettled=st["unsettled"],
                fractions=fr), ds


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--off-n", type=int, default=250)
    ap.add_argument("--w", type=float, default=0.6)
    ap.add_argument("--max-periods", type=int, default=300)
    ap.add_argument("--recurrence-only-n", type=int, default=1000,
                    help="grid of the early-stopping run without basin-cell reuse (0: skip)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "basins.json"))
    a = ap.parse_args()
    load0 = os.getloadavg()
    t = time.perf_counter()
    run(20, a.w, True, a.max_periods)  # warm-up: compile both kernels
    warm = time.perf_counter() - t
    on, ds = run(a.n, a.w, True, a.max_periods)
    print(f"early stopping ON  {a.n}x{a.n}: wall {on['wall_s']:.1f} s (kernel {on['kernel_s']:.1f} s), "
          f"{on['member_steps_per_s'] / 1e6:.2f} M member-steps/s, mean settle {on['mean_settle_periods']:.1f} periods")
    rec = None
    if a.recurrence_only_n:
        rec, ds_rec = run(a.recurrence_only_n, a.w, True, a.max_periods, reuse=0)
        if a.recurrence_only_n == a.n:
            rec["label_agreement_with_on"] = float((ds_rec["label"].values == ds["label"].values).mean())
        print(f"early stopping ON, recurrence only {a.recurrence_only_n}^2: wall {rec['wall_s']:.1f} s, "
              f"{rec['member_steps_per_s'] / 1e6:.2f} M member-steps/s, mean settle {rec['mean_settle_periods']:.1f}")
    off, ds_off = run(a.off_n, a.w, False, a.max_periods)
    scale = (a.n / a.off_n) ** 2
    off["wall_s_scaled_to_n"] = off["discovery_s"] + off["kernel_s"] * scale
    # agreement of the two labelings on the common cells
    step = (a.n - 1) / (a.off_n - 1)
    if float(step).is_integer():
        sub = ds["label"].values[::int(step), ::int(step)]
        off["label_agreement_with_on"] = float((sub == ds_off["label"].values).mean())
    print(f"early stopping OFF {a.off_n}x{a.off_n} ({a.max_periods} periods): kernel {off['kernel_s']:.1f} s, "
          f"{off['member_steps_per_s'] / 1e6:.2f} M member-steps/s; scaled to {a.n}x{a.n}: "
          f"{off['wall_s_scaled_to_n']:.0f} s")
    out = dict(machine=dict(cpus=os.cpu_count(), platform=platform.platform(), python=platform.python_version(),
                            loadavg_start=load0, loadavg_end=os.getloadavg()),
               problem=dict(model="spur000", params=dict(PARAMS, w=a.w), plane="X, V in [-1.5, 1.5]^2",
                            steps_per_period=64, max_periods=a.max_periods),
               warmup_s=warm, early_stop_on=on, early_stop_on_recurrence_only=rec, early_stop_off=off,
               speedup_kernel=off["wall_s_scaled_to_n"] / on["wall_s"])
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(out, indent=2))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
