"""Seed 003 figures and the load-bifurcation numbers (grazing and period-doubling loads).

    .venv/bin/python benchmarks/seed003_figures.py [-o out/seed003] [--quick]

Runs sweeps/seed003_load.toml, seed003_friction.toml and seed003_friction_w02.toml
(in-process, archives under the output folder), adds the dynamic mesh force to the
friction archives, and writes:

* ``friction_tables.png``: Phi = g lambda mu over the mesh cycle per friction model
  (raw table and the smoothed Fourier series the model uses);
* ``load_bifurcation.png``: stroboscopic X against F (points by n-p-q), the branch's
  Floquet multipliers and the back-side impact count;
* ``friction_cases.png``: phase portraits and mesh-force histories, four friction
  models, seed 003 case 1 at the printed w = 0.2 and the three cases at w = 0.76;
* ``mesh_force_amplitude.png``: F_m amplitude per friction model and case;
* ``seed003_numbers.json``: grazing load (linear theory and sweep bracket), first
  period-doubling load (multiplier through -1 on the shot 1-1-0 branch, and the
  sweep bracket), mesh-force amplitudes.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gearti.integrate import Scheme  # noqa: E402
from gearti.kernels.ensemble import run_ensemble  # noqa: E402
from gearti.models import get_model  # noqa: E402
from gearti.models.multistate003 import add_mesh_force, linear_contact_orbit, mesh_force_trace  # noqa: E402
from gearti.physics.friction_tables import FRICTION_MODELS, friction_table  # noqa: E402
from gearti.spec import load_spec  # noqa: E402
from gearti.store import open_archive  # noqa: E402
from gearti.sweep import run_sweep  # noqa: E402

STUDY = dict(w=0.76, xi=0.05, kappa=0.25, E=0.12, D=1.0, R=0.9, friction=1, sepdamp=0.0)
TAN = Scheme(steps_per_period=256, transient=0, record=1, tangent=2)
NAMES = ["none", "EHL", "mixed", "dry"]


def shoot_branch(m, Fs, x0, side0=None, iters=12):
    """Newton shooting of the period-1 orbit along Fs (x_{k+1} = x_k - (M - I)^-1 (P(x_k) - x_k)),
    saltation-corrected monodromy from the kernel. Returns states, multipliers, p counts."""
    out = []
    x = np.array(x0, float)
    side = None if side0 is None else np.asarray(side0, float)
    for F in Fs:
        P = m.pack(dict(STUDY, F=F))
        for _ in range(iters):
            r = run_ensemble(m, P[None], x[None], TAN, side0=None if side is None else side[None])
            res = r["x_final"][0] - x
            M = r["monodromy"][0]
            dx = np.linalg.solve(M - np.eye(2), -res)
            x = x + dx
            side = None
            if np.abs(dx).max() < 1e-11:
                break
        r = run_ensemble(m, P[None], x[None], TAN)
        ev = np.linalg.eigvals(r["monodromy"][0])
        out.append(dict(F=F, x=x.copy(), ev=ev, res=float(np.abs(r["x_final"][0] - x).max()),
                        onsets=int(r["crossings"][0, 0, 0, 0])))
    return out


def period_doubling_load(m, F_hi=0.06, F_lo=0.042, dF=0.0005):
    """First period doubling on the 1-1-0 branch: the multiplier through -1 (linear interpolation)."""
    Fs = np.arange(F_hi, F_lo - 1e-12, -dF)
    # start on the attracting 1-1-0 orbit at F_hi
    P = m.pack(dict(STUDY, F=F_hi))
    x = np.array([[1.0 + F_hi, 0.0]])
    side = None
    for _ in range(300):
        r = run_ensemble(m, P[None], x, TAN, side0=side)
        x, side = r["x_final"], r["side_final"]
    br = shoot_branch(m, Fs, x[0], side[0])
    lam = np.array([min(e.real for e in b["ev"] if abs(e.imag) < 1e-9) if any(abs(e.imag) < 1e-9 for e in b["ev"])
                    else np.nan for b in br])
    F_pd = np.nan
    for i in range(1, len(Fs)):
        if lam[i - 1] > -1 >= lam[i] and all(b["onsets"] == 1 for b in br[i - 1:i + 1]):
            F_pd = Fs[i - 1] + (Fs[i] - Fs[i - 1]) * (-1 - lam[i - 1]) / (lam[i] - lam[i - 1])
            break
    return F_pd, Fs, br


def sweep_transitions(ds):
    """(last 1-0-0 F, first 1-1-0 F), (last period-1 F, first period-2 F) along the down branch."""
    F = ds["F"].values
    n, p = ds["period"].values[0], ds["p"].values[0]
    order = np.argsort(F)[::-1]
    graz = pd_ = None
    for a, b in zip(order[:-1], order[1:]):
        if graz is None and (n[a] == 1).all() and (p[a] == 0).all() and (p[b] >= 1).any():
            graz = (float(F[a]), float(F[b]))
        if graz is not None and pd_ is None and (n[a] == 1).all() and (p[a] == 1).all() and not (n[b] == 1).all():
            pd_ = (float(F[a]), float(F[b]))
    return graz, pd_


def fig_friction_tables(out):
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(1, 2, figsize=(11, 3.8))
    for kind, col in zip(FRICTION_MODELS[1:4], ("#2e86c1", "#27ae60", "#c0392b")):
        ft = friction_table(kind)
        th = ft.theta / (2 * math.pi)
        axs[0].plot(th, ft.phi_drive, color=col, lw=0.8, alpha=0.5)
        axs[0].plot(th, ft.drive(ft.theta), color=col, lw=1.6, label=f"{kind} (series)")
        mu = ft.data["mu_drive"].values
        axs[1].plot(th, np.nanmax(np.where(ft.data["frac_drive"].values > 0, mu, np.nan), axis=1), color=col,
                    label=kind)
    axs[0].set(xlabel="w tau / 2 pi", ylabel="Phi_m = sum f g lambda mu", title="friction factor (thin: raw table)")
    axs[1].set(xlabel="w tau / 2 pi", ylabel="mu (max over pairs in contact)", title="friction coefficient")
    axs[0].legend(fontsize=8)
    axs[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "friction_tables.png", dpi=130)
    plt.close(fig)


def fig_load(out, ds, br_F, br, F_g, F_pd):
    import matplotlib.pyplot as plt
    from gearti.analysis import npq_label
    F = ds["F"].values
    st = ds["strobe"].values[0]  # (F, ic, sample, state)
    n, p, q = (ds[k].values[0] for k in ("period", "p", "q"))
    fig, axs = plt.subplots(3, 1, figsize=(9, 9), sharex=True, gridspec_kw=dict(height_ratios=[3, 1.2, 1]))
    cols = {}
    palette = ["#2e86c1", "#c0392b", "#27ae60", "#8e44ad", "#d35400", "#16a085", "#7f8c8d"]
    for i in range(len(F)):
        for j in range(st.shape[1]):
            lab = npq_label(n[i, j], p[i, j], q[i, j]) if n[i, j] > 0 else "non-periodic"
            c = cols.setdefault(lab, palette[len(cols) % len(palette)] if lab != "non-periodic" else "k")
            axs[0].plot(np.full(st.shape[2], F[i]), st[i, j, :, 0], ".", ms=1.2, color=c)
    for lab, c in cols.items():
        axs[0].plot([], [], ".", color=c, label=lab)
    axs[0].axhline(1.0, color="0.5", lw=0.6, ls="--")
    axs[0].axhline(-1.0, color="0.5", lw=0.6, ls="--")
    axs[0].axvline(F_g, color="#2e86c1", lw=0.7, ls=":")
    axs[0].axvline(F_pd, color="#c0392b", lw=0.7, ls=":")
    axs[0].set(ylabel="X at tau = kT (Sigma_n)", title="seed 003 load bifurcation, EHL, w = 0.76, R = 0.9 (follow down)")
    axs[0].legend(fontsize=7, ncol=4, markerscale=6)
    ev = np.array([sorted(b["ev"], key=lambda e: e.real) for b in br])
    axs[1].plot(br_F, ev[:, 0].real, "-", color="#c0392b", label="Re lambda_1")
    axs[1].plot(br_F, np.abs(ev).max(axis=1), "-", color="#2e86c1", label="max |lambda|")
    axs[1].axhline(-1, color="0.5", lw=0.6)
    axs[1].set(ylabel="1-1-0 multipliers")
    axs[1].legend(fontsize=7)
    back = ds["crossings"].values[0][..., 1, 0].sum(-1)
    axs[2].plot(F, back.mean(axis=1), "k.-", ms=3)
    axs[2].set(xlabel="F", ylabel="back impacts / 128 T")
    fig.tight_layout()
    fig.savefig(out / "load_bifurcation.png", dpi=130)
    plt.close(fig)


def friction_cases(m, quick=False):
    """Mesh force / phase traces of the no-impact member per case and friction model."""
    cases = [("case 1, w = 0.2, F = 0.1", dict(w=0.2, F=0.1), (1.1, 0.0)),
             ("case 1, w = 0.76, F = 0.13", dict(w=0.76, F=0.13), None),
             ("case 2, w = 0.76, F = 0.07", dict(w=0.76, F=0.07), (1.07, 0.0)),
             ("case 3, w = 0.76, F = 0.025", dict(w=0.76, F=0.025), (1.025, 0.0))]
    res = []
    sch = Scheme(steps_per_period=128, transient=150, record=128, tangent=1)
    for title, pv, x0 in cases:
        pd = dict(STUDY, **pv)
        P = m.pack(dict(pd, friction=np.arange(4)))
        if x0 is None:  # on the 1-0-0 branch: start from the linear orbit (1-1-0 coexists)
            x0 = tuple(linear_contact_orbit(m, dict(pd, friction=0))[1](pv["F"]))
        r = run_ensemble(m, P, np.tile(x0, (4, 1)), sch)
        tr = mesh_force_trace(m, P, r["x_final"], r["side_final"], 4 if quick else 8, 128, record_states=True)
        res.append((title, pd, r, tr))
    return res


def fig_cases(out, res):
    import matplotlib.pyplot as plt
    cols = ("0.3", "#2e86c1", "#27ae60", "#c0392b")
    fig, axs = plt.subplots(2, len(res), figsize=(4.2 * len(res), 7))
    for c, (title, pd, r, tr) in enumerate(res):
        for k in range(4):
            axs[0, c].plot(tr["x"][k, :, 0], tr["x"][k, :, 1], lw=0.7, color=cols[k], label=NAMES[k])
            nper = 2
            npts = nper * 128
            axs[1, c].plot(tr["t"][:npts], tr["fm"][k, :npts], lw=0.8, color=cols[k], label=NAMES[k])
        for v in (-1, 1):
            axs[0, c].axvline(v, color="0.6", lw=0.5, ls="--")
        axs[0, c].set(title=title, xlabel="X", ylabel="X'")
        axs[1, c].set(xlabel="tau", ylabel="F_m")
        axs[0, c].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "friction_cases.png", dpi=130)
    plt.close(fig)


def fig_amplitude(out, res):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 3.8))
    width = 0.2
    table = {}
    for c, (title, pd, r, tr) in enumerate(res):
        amp = 0.5 * (tr["fm"].max(axis=1) - tr["fm"].min(axis=1))
        table[title] = dict(zip(NAMES, map(float, amp)))
        for k in range(4):
            ax.bar(c + (k - 1.5) * width, amp[k], width, color=("0.6", "#2e86c1", "#27ae60", "#c0392b")[k],
                   label=NAMES[k] if c == 0 else None)
    ax.set_xticks(range(len(res)), [t for t, *_ in res], fontsize=7)
    ax.set(ylabel="F_m amplitude (max - min)/2")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "mesh_force_amplitude.png", dpi=130)
    plt.close(fig)
    return table


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--out", default=str(ROOT / "out" / "seed003"))
    ap.add_argument("--quick", action="store_true", help="reduced sweeps (the shipped specs' reduce option)")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    m = get_model("multistate003")
    import matplotlib
    matplotlib.use("Agg")

    numbers = {}
    fig_friction_tables(out)
    F_g = linear_contact_orbit(m, STUDY)[0]
    numbers["grazing_load_linear_theory"] = F_g
    spec = load_spec(ROOT / "sweeps" / "seed003_load.toml", reduce=21 if a.quick else None)
    ds = run_sweep(spec, str(out / "load.zarr"), progress=False) if not (out / "load.zarr").exists() \
        else open_archive(str(out / "load.zarr"))
    graz, pdb = sweep_transitions(ds)
    numbers["grazing_sweep_bracket"] = graz
    numbers["period_doubling_sweep_bracket"] = pdb
    F_pd, br_F, br = period_doubling_load(m)
    numbers["period_doubling_load_multiplier"] = F_pd
    fig_load(out, ds, br_F, br, F_g, F_pd)
    for name in ("seed003_friction", "seed003_friction_w02"):
        path = out / f"{name}.zarr"
        if not path.exists():
            run_sweep(load_spec(ROOT / "sweeps" / f"{name}.toml"), str(path), progress=False)
            add_mesh_force(str(path), periods=8)
        d = open_archive(str(path))
        numbers[f"{name}_fm_amp"] = {f"friction={int(fr)}": np.nanmax(d["fm_amp"].sel(friction=fr).values,
                                                                       axis=-1).round(6).tolist()
                                     for fr in d["friction"].values}
    res = friction_cases(m, a.quick)
    fig_cases(out, res)
    numbers["mesh_force_amplitude"] = fig_amplitude(out, res)
    (out / "seed003_numbers.json").write_text(json.dumps(numbers, indent=2, default=float))
    print(json.dumps(numbers, indent=2, default=float))
    print(f"figures in {out}")


if __name__ == "__main__":
    main()
