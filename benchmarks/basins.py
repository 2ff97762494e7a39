"""Basin-of-attraction benchmark: seed 000 model, 1000 x 1000 cells, two cases.

    python benchmarks/basins.py [--n 1000] [--off-n 250] [--check-n 32] [--check-periods 3000]

Seed 000 lubricated parameters (D = 0.2, Fm = 0.1, E = 0.2, xi = 0.05,
kappa = 0.18) with :func:`gearti.analysis.basins.basin` (defaults: confirmed
attractors, early stopping, basin-cell reuse):

* **w = 0.6** over (X, V) in [-1.5, 1.5]^2, between SN2 (0.5694) and GR1
  (0.6335): 1-0-0 and 1-1-1 coexist with spiral basins. Also run without
  basin-cell reuse (recurrence only, n x n) and with early stopping off
  (every member runs the fixed horizon ``max_periods``; measured on an
  ``--off-n`` square grid, wall time scaled to n x n by the member count);
* **w = 1.517** over [-3, 3]^2: 2-1-1 and 6-4-2 coexist with intertwined
  (fractal) basins and a long chaotic transient between them (issue 11).
  Labels are checked against long integrations (``--check-periods``
  periods, plain ensemble kernel and period detection) of a
  ``--check-n`` square subset of the cells.

Reports wall time (discovery + confirmation + early-stopping kernel +
resolution), kernel member-steps/s (RK4 grid steps of the kernel pass / its
wall time) and the fraction of cells decided by basin-cell reuse. The
kernels are compiled (warm-up, both cases) before timing. Writes
``benchmarks/results/basins.json``; the machine may be shared, so the load
average is recorded. ``GEARTI_THREADS`` sets the Taichi CPU threads.
"""
import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
os.environ.setdefault("GEARTI_COMPILE", "full")  # time fully optimised kernels (small warm-up calls would compile light ones)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gearti.analysis.basins import basin  # noqa: E402

PARAMS = dict(kappa=0.18, D=0.2, Fm=0.1, E=0.2, xi=0.05)
CASES = {0.6: 1.5, 1.517: 3.0}  # w -> half-width of the (X, V) square


def run(n, w, early_stop=True, max_periods=300, reuse=4):
    L = CASES[w]
    ds = basin("spur000", dict(PARAMS, w=w), ("X", -L, L, n), ("V", -L, L, n), early_stop=early_stop,
               max_periods=max_periods, reuse=reuse)
    st = json.loads(ds.attrs["stats"])
    fr = {str(ds["att_label"].values[a]): [float(ds["fraction"][a]), float(ds["fraction_err"][a])]
          for a in range(ds.sizes["attractor"])}
    cats = list(ds["category"].values)
    for c, name in ((-1, "diverged"), (-2, "unresolved")):
        fr[name] = [float(ds["fraction"][cats.index(c)]), float(ds["fraction_err"][cats.index(c)])]
    return dict(cells=n * n, wall_s=st["total_s"], kernel_s=st["kernel_s"], discovery_s=st["discovery_s"],
                confirm_s=st["confirm_s"], resolve_s=st["resolve_s"], kernel_member_steps=st["kernel_member_steps"],
                member_steps_per_s=st["kernel_member_steps"] / st["kernel_s"],
                decided_by_reuse=st["decided_by_reuse"] / (n * n),
                mean_settle_periods=float(ds["settle_periods"].mean()), unsettled=st["unsettled"],
                unresolved=st["unresolved"], rejected=st["rejected"], fractions=fr), ds


def check_labels(ds, w, m, periods):
    """Agreement of the basin labels with long integrations of a subset of cells."""
    from gearti.analysis.periods import MOTION_NAMES, classify, detect_period, npq_counts, npq_label
    from gearti.integrate import Scheme
    from gearti.kernels.ensemble import run_ensemble
    from gearti.models import get_model

    model = get_model("spur000")
    n = ds.sizes["x"]
    idx = np.unique(np.linspace(0, n - 1, m).round().astype(int))
    X, V = np.meshgrid(ds["x"].values[idx], ds["y"].values[idx])
    t = time.perf_counter()
    r = run_ensemble(model, model.pack(dict(PARAMS, w=w))[None], np.c_[X.ravel(), V.ravel()],
                     Scheme(steps_per_period=64, transient=periods, record=64, tangent=1),
                     point_index=np.zeros(X.size, np.int32))
    per = detect_period(r["strobe"], 1e-6, 24)
    mo = classify(per, r["flag"], r["lle"])
    p, q = npq_counts(r["crossings"], per, model.npq_surfaces)
    ref = np.array([npq_label(a, b, c) if a > 0 else MOTION_NAMES[int(k)] for a, b, c, k in zip(per, p, q, mo)])
    names = ds["att_label"].values
    lab = ds["label"].values[np.ix_(idx, idx)].ravel()
    got = np.where(lab >= 0, names[np.clip(lab, 0, None)], np.where(lab == -1, "diverged", "unresolved"))
    return dict(cells=int(X.size), periods=periods, wall_s=time.perf_counter() - t,
                agreement=float((got == ref).mean()), long_run_classes=sorted(set(ref.tolist())),
                reported=sorted(set(names.tolist())))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--off-n", type=int, default=250)
    ap.add_argument("--max-periods", type=int, default=300)
    ap.add_argument("--recurrence-only-n", type=int, default=1000,
                    help="grid of the w = 0.6 early-stopping run without basin-cell reuse (0: skip)")
    ap.add_argument("--check-n", type=int, default=32, help="cells per axis checked by long integration (w = 1.517)")
    ap.add_argument("--check-periods", type=int, default=3000)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "basins.json"))
    a = ap.parse_args()
    load0 = os.getloadavg()
    t = time.perf_counter()
    for w in CASES:
        run(20, w)  # warm-up: compile the kernels (and the shooting flow)
    warm = time.perf_counter() - t
    on, ds = run(a.n, 0.6, True, a.max_periods)
    print(f"w = 0.6   early stopping ON  {a.n}x{a.n}: wall {on['wall_s']:.1f} s (kernel {on['kernel_s']:.1f} s), "
          f"{on['member_steps_per_s'] / 1e6:.2f} M member-steps/s, mean settle {on['mean_settle_periods']:.1f} "
          f"periods, decided by reuse {on['decided_by_reuse']:.3f}")
    hard, ds_hard = run(a.n, 1.517, True, a.max_periods)
    hard["label_check"] = check_labels(ds_hard, 1.517, a.check_n, a.check_periods)
    print(f"w = 1.517 early stopping ON  {a.n}x{a.n}: wall {hard['wall_s']:.1f} s (kernel {hard['kernel_s']:.1f} s, "
          f"resolve {hard['resolve_s']:.1f} s), {hard['member_steps_per_s'] / 1e6:.2f} M member-steps/s, mean settle "
          f"{hard['mean_settle_periods']:.1f} periods, decided by reuse {hard['decided_by_reuse']:.3f}; "
          f"fractions {hard['fractions']}; labels vs {a.check_periods}-period runs of "
          f"{hard['label_check']['cells']} cells: {hard['label_check']['agreement']:.4f}")
    rec = None
    if a.recurrence_only_n:
        rec, ds_rec = run(a.recurrence_only_n, 0.6, True, a.max_periods, reuse=0)
        if a.recurrence_only_n == a.n:
            rec["label_agreement_with_on"] = float((ds_rec["label"].values == ds["label"].values).mean())
        print(f"w = 0.6   early stopping ON, recurrence only {a.recurrence_only_n}^2: wall {rec['wall_s']:.1f} s, "
              f"{rec['member_steps_per_s'] / 1e6:.2f} M member-steps/s, mean settle {rec['mean_settle_periods']:.1f}")
    off, ds_off = run(a.off_n, 0.6, False, a.max_periods)
    scale = (a.n / a.off_n) ** 2
    off["wall_s_scaled_to_n"] = off["discovery_s"] + off["confirm_s"] + off["kernel_s"] * scale
    step = (a.n - 1) / (a.off_n - 1)  # agreement of the two labelings on the common cells
    if float(step).is_integer():
        sub = ds["label"].values[::int(step), ::int(step)]
        off["label_agreement_with_on"] = float((sub == ds_off["label"].values).mean())
    print(f"w = 0.6   early stopping OFF {a.off_n}x{a.off_n} ({a.max_periods} periods): kernel {off['kernel_s']:.1f} s, "
          f"{off['member_steps_per_s'] / 1e6:.2f} M member-steps/s; scaled to {a.n}x{a.n}: "
          f"{off['wall_s_scaled_to_n']:.0f} s")
    out = dict(machine=dict(cpus=os.cpu_count(), threads=os.environ.get("GEARTI_THREADS", "all"),
                            platform=platform.platform(), python=platform.python_version(),
                            loadavg_start=load0, loadavg_end=os.getloadavg()),
               problem=dict(model="spur000", params=PARAMS, cases={str(w): f"X, V in [-{L}, {L}]^2" for w, L in
                                                                   CASES.items()},
                            steps_per_period=64, max_periods=a.max_periods),
               warmup_s=warm, early_stop_on=on, w1517=hard, early_stop_on_recurrence_only=rec, early_stop_off=off,
               speedup_kernel=off["wall_s_scaled_to_n"] / on["wall_s"])
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(out, indent=2))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
