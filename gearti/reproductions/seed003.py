"""Seed 003 reproductions: the multi-state spur pair, friction models and load study.

* ``003-friction``: Sec. 3.1, four friction models (0 none, 1 EHL, 2 mixed, 3 dry) for the three
  contact cases: case 1 at the printed parameters (sweeps/seed003_friction_w02.toml, w = 0.2,
  F = 0.1) and the three cases at w = 0.76 (sweeps/seed003_friction.toml: F = 0.13, 0.07, 0.025;
  at the printed w = 0.2 the response never separates, see that spec). Dynamic mesh force from
  gearti.studies.mesh_force.add_mesh_force. Both specs are small and never reduced (a reduced
  friction axis would drop a model the ordering needs).
* ``003-load``: Sec. 3.2, the load bifurcation with EHL friction (sweeps/seed003_load.toml, F from
  0.13 down to 0.03 at w = 0.76, follow mode) and the grazing load of the permanent-contact orbit
  (linear theory, gearti.models.multistate003.linear_contact_orbit, full precision).
"""
from __future__ import annotations

import numpy as np

from .core import Claim, Reproduction, Verdict, register

FRICTION = ("sweeps/seed003_friction_w02.toml", "sweeps/seed003_friction.toml")
LOAD = "sweeps/seed003_load.toml"
NAMES = ("none", "EHL", "mixed", "dry")
CHAOTIC = 3  # gearti.analysis.periods.MOTION_CODES["chaotic"]


def _labels(ds):
    n, p, q, mo = (np.asarray(ds[k].values) for k in ("period", "p", "q", "motion"))
    lab = np.empty(n.shape, dtype=object)
    for i in np.ndindex(n.shape):
        lab[i] = f"{n[i]}-{p[i]}-{q[i]}" if n[i] > 0 else {2: "quasi-periodic", 3: "chaotic"}.get(int(mo[i]), "other")
    return lab


def run_friction(ctx):
    """The two friction archives with the mesh force added."""
    from gearti.studies.mesh_force import add_mesh_force

    out = {}
    for spec in FRICTION:
        ds = ctx.sweep(spec, reduce=None)
        path = ctx.path(spec.split("/")[-1].replace(".toml", ".zarr"))
        if "fm_amp" not in ds:
            add_mesh_force(str(path), periods=8)
            from gearti.store import open_archive

            ds = open_archive(str(path))
        out[spec] = ds
    return out


def _amp(ds, F=None, want=None):
    """fm_amp per friction model (max over the initial states whose label is ``want``), and the labels."""
    d = ds if F is None else ds.sel(F=F)
    lab = _labels(d)
    amp = np.asarray(d["fm_amp"].values, float)  # (friction, ic)
    fr = [int(x) for x in d["friction"].values]
    res, labs = [], []
    for k in range(len(fr)):
        ok = np.ones(amp.shape[-1], bool) if want is None else np.array([want(x) for x in lab[k]])
        res.append(float(np.nanmax(np.where(ok, amp[k], np.nan))) if ok.any() else np.nan)
        labs.append(sorted(set(lab[k])))
    return fr, res, labs


def _ordering(spec, F, want, models, what):
    def check(ctx, res):
        fr, amp, labs = _amp(res[spec], F, want)
        a = [amp[fr.index(m)] for m in models]
        if not all(np.isfinite(a)):
            return Verdict("differs", f"no {what} member for every model", f"labels per model: {labs}")
        ok = all(x < y for x, y in zip(a[:-1], a[1:]))
        return Verdict("reproduced" if ok else "differs",
                       ", ".join(f"{NAMES[m]} {x:.5g}" for m, x in zip(models, a)),
                       f"F_m amplitude (max - min)/2 over 8 periods, {what} members")
    return check


def _case_labels(spec, F, pred, text):
    def check(ctx, res):
        d = res[spec] if F is None else res[spec].sel(F=F)
        lab = _labels(d)
        got = sorted(set(lab.ravel()))
        ok = any(pred(x) for x in lab.ravel())
        if F is None:  # case 1 literal: every member
            ok = all(pred(x) for x in lab.ravel())
        return Verdict("reproduced" if ok else "differs", "motions: " + ", ".join(got), text)
    return check


def _back_impacts(ctx, res):
    d = res[FRICTION[1]].sel(F=0.025)
    back = np.asarray(d["crossings"].values)[..., 1, 0].sum(-1) if "crossings" in d else None
    lab = sorted(set(_labels(d).ravel()))
    if back is None:
        return Verdict("not checked", "", "archive has no crossings variable")
    ok = bool((back > 0).all())
    return Verdict("reproduced" if ok else "differs",
                   f"back-side crossings per member {int(back.min())}..{int(back.max())}; motions {', '.join(lab)}",
                   "crossings of X = -D over the recorded 128 periods, all friction models and starts")


def fig_friction(ctx, res):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .report import save_figure

    cases = [("case 1, w = 0.2, F = 0.1", FRICTION[0], None, lambda x: x == "1-0-0"),
             ("case 1, w = 0.76, F = 0.13", FRICTION[1], 0.13, lambda x: x == "1-0-0"),
             ("case 2, w = 0.76, F = 0.07", FRICTION[1], 0.07, lambda x: x == "1-1-0"),
             ("case 3, w = 0.76, F = 0.025", FRICTION[1], 0.025, None)]
    fig, ax = plt.subplots(figsize=(8, 3.8))
    cols = ("0.6", "#2e86c1", "#27ae60", "#c0392b")
    for c, (title, spec, F, want) in enumerate(cases):
        fr, amp, _ = _amp(res[spec], F, want)
        for k, a in zip(fr, amp):
            ax.bar(c + (k - 1.5) * 0.2, a, 0.2, color=cols[k], label=NAMES[k] if c == 0 else None)
    ax.set_xticks(range(len(cases)), [t for t, *_ in cases], fontsize=7)
    ax.set(ylabel="F_m amplitude (max - min)/2", yscale="log", title="seed 003 Sec. 3.1: mesh force per friction model")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, ctx.path("003-friction.png"))


_contact = (lambda x: x == "1-0-0")
_impact = (lambda x: x == "1-1-0")
register(Reproduction(
    id="003-friction", seed="003", title="Sec. 3.1: friction models and the three contact cases (mesh force)",
    specs=FRICTION, run=run_friction, figure=fig_friction,
    claims=(Claim("003-F-case1-contact", "seed 003, Sec. 3.1, case 1", "at F = 0.1 (w = 0.2) the system remains "
                  "in perpetual drive-side contact", "every member (4 friction models x 2 starts) 1-0-0",
                  _case_labels(FRICTION[0], None, _contact, "printed parameters")),
            Claim("003-F-case1-order", "seed 003, Sec. 3.1, case 1", "friction increases the F_m amplitude: EHL "
                  "the smallest increase, ML more, dry the largest", "ordering none < EHL < mixed < dry",
                  _ordering(FRICTION[0], None, _contact, (0, 1, 2, 3), "1-0-0")),
            Claim("003-F-case1-order-w076", "seed 003, Sec. 3.1, case 1 (at w = 0.76, F = 0.13)", "as case 1: "
                  "none < EHL < ML < dry", "ordering none < EHL < mixed < dry of the 1-0-0 members",
                  _ordering(FRICTION[1], 0.13, _contact, (0, 1, 2, 3), "1-0-0")),
            Claim("003-F-case2-impact", "seed 003, Sec. 3.1, case 2 (at w = 0.76, F = 0.07)", "periodic loss of "
                  "contact and drive-side impacts", "a 1-1-0 member for every friction model",
                  _case_labels(FRICTION[1], 0.07, _impact, "w = 0.76 (no separation at the printed w = 0.2)")),
            Claim("003-F-case2-order", "seed 003, Sec. 3.1, case 2", "F_m amplitude follows the same trend as in "
                  "case 1: EHL < ML < dry", "ordering EHL < mixed < dry of the 1-1-0 members",
                  _ordering(FRICTION[1], 0.07, _impact, (1, 2, 3), "1-1-0")),
            Claim("003-F-case3-back", "seed 003, Sec. 3.1, case 3 (at w = 0.76, F = 0.025)", "under light load "
                  "drive-side contact, separation, back-side contact and back-side impacts (x = -D)",
                  "X = -D crossed by every member", _back_impacts)),
    not_reproducible=(("case 3 F_m trend and phase-trajectory statements", "the text of case 3's bullets is lost "
                       "in the extraction; the phase-portrait perturbation is a figure without numbers"),
                      ("cases 2 and 3 at the printed w = 0.2", "at w = 0.2 the response is quasi-static and never "
                       "separates for F > 0.005 (multistate003.quasi_static_min_gap), so the cases are taken at "
                       "w = 0.76")),
))


# --- load study --------------------------------------------------------------------------------

def run_load(ctx):
    """The follow-down load sweep and the linear-theory grazing load."""
    from gearti.models import get_model
    from gearti.models.multistate003 import linear_contact_orbit

    ds = ctx.sweep(LOAD)
    m = get_model("multistate003")
    pars = dict(w=0.76, xi=0.05, kappa=0.25, E=0.12, D=1.0, R=0.9, friction=1, sepdamp=0.0)
    F_g = float(linear_contact_orbit(m, pars)[0])
    light = None
    if ctx.reduce is None:
        # the light-load regime from 16 random starts: the follow chain's members all share one
        # orbit, and the attractor reaches X = -D intermittently (34-40 of 64 random starts cross
        # it within 128 periods), so one chain's window decides nothing
        light = ctx.sweep(LOAD, name="light", axes={"F": {"values": [0.03]}},
                          initial={"mode": "random", "n": 16, "seed": 3, "box": {"X": [-1.5, 1.5], "V": [-0.5, 0.5]}})
    return dict(sweep=ds, F_g=F_g, light=light)


def _load_table(ds):
    """(F descending, labels per F as sets, motion codes, back crossings) of the follow-down sweep."""
    F = ds["F"].values
    lab = _labels(ds)  # (direction, F, ic)
    order = np.argsort(F)[::-1]
    back = np.asarray(ds["crossings"].values)[..., 1, 0].sum(-1)
    return F[order], [sorted(set(lab[0, i].ravel())) for i in order], back[0][order]


def _high_load(ctx, res):
    F, labs, _ = _load_table(res["sweep"])
    got = sorted({x for f, l in zip(F, labs) if f > 0.11 for x in l})
    ok = got == ["1-0-0"]
    return Verdict("reproduced" if ok else "differs", "F > 0.11: " + ", ".join(got),
                   f"{int((F > 0.11).sum())} loads in (0.11, 0.13], follow down")


def _grazing(ctx, res):
    f = res["F_g"]
    ok = 0.10 <= f <= 0.11
    return Verdict("reproduced" if ok else "differs", f"F_g = {f:.8f}",
                   "min X = D on the permanent-contact orbit (linear theory, EHL friction, w = 0.76)")


def _below_grazing(ctx, res):
    F, labs, _ = _load_table(res["sweep"])
    below = [(f, l) for f, l in zip(F, labs) if f < res["F_g"]]
    if not below:
        return Verdict("not checked", "no sweep load below the grazing load", "")
    f, l = below[0]
    ok = l == ["1-1-0"]
    return Verdict("reproduced" if ok else "differs", f"F = {f:.4f}: " + ", ".join(l), "first load below F_g")


def _pd_then_chaos(ctx, res):
    F, labs, _ = _load_table(res["sweep"])
    seq, n_other = [], 0
    for f, l in zip(F, labs):
        if "other" in l:  # a member not resolved (motion code 0, slow transient at a bifurcation): no motion type
            n_other += 1
            l = [x for x in l if x != "other"]
            if not l:
                continue
        key = "chaotic" if "chaotic" in l else ("period-1" if all(x.startswith("1-") for x in l) else
                                                ("period-2" if all(x.startswith("2-") for x in l) else "/".join(l)))
        if not seq or seq[-1][1] != key:
            seq.append((f, key))
    kinds = [k for _, k in seq]
    try:
        i2 = kinds.index("period-2")
        ic = kinds.index("chaotic")
        ok = kinds[0] == "period-1" and all(k == "period-1" for k in kinds[:i2]) and ic > i2
    except ValueError:
        ok = False
    return Verdict("reproduced" if ok else "differs",
                   " -> ".join(f"{k} (F <= {f:.4f})" for f, k in seq[:6]) + (" ..." if len(seq) > 6 else ""),
                   f"sequence of motion kinds along decreasing F ({n_other} loads with unresolved members, "
                   "those members left out)")


def _light_load(ctx, res):
    F, labs, back = _load_table(res["sweep"])
    i = int(np.argmin(np.abs(F - 0.03)))
    lab, bk, where = labs[i], back[i], f"F = {F[i]:.4f} (follow chain)"
    if res.get("light") is not None:
        # the regime from 16 random starts (run_load): every member chaotic, X = -D reached
        lt = res["light"]
        lab = sorted(set(_labels(lt)[0].ravel()))                       # (F, ic)
        bk = np.asarray(lt["crossings"].values)[0, :, :, 1, 0].sum(-1)  # (F, ic, sample, surface, direction)
        where = f"F = 0.03, 16 random starts: {int((bk > 0).sum())} cross X = -D in the recorded periods"
    ok = lab == ["chaotic"] and bool((bk > 0).any())
    return Verdict("reproduced" if ok else "differs",
                   f"{where}; {', '.join(lab)}, back-side crossings {int(bk.min())}..{int(bk.max())}",
                   "chaotic rattling reaching X = -D")


def fig_load(ctx, res):
    import matplotlib

    matplotlib.use("Agg")
    from gearti.plot import bifurcation_diagram

    from .report import save_figure

    fig = bifurcation_diagram(res["sweep"], color_by="npq")
    ax = fig.axes[0]
    ax.axvline(res["F_g"], color="0.3", lw=0.7, ls=":")
    ax.set_title(f"seed 003 Sec. 3.2: load bifurcation, EHL, w = 0.76 (dotted: grazing load {res['F_g']:.4f})",
                 fontsize=8)
    return save_figure(fig, ctx.path("003-load.png"))


register(Reproduction(
    id="003-load", seed="003", title="Sec. 3.2: evolution of the meshing states with the load (EHL friction)",
    specs=(LOAD,), run=run_load, figure=fig_load,
    claims=(Claim("003-L-high", "seed 003, Sec. 3.2", "high load (F > 0.11): 1-0-0 motion",
                  "set of labels for F > 0.11 = {1-0-0}", _high_load),
            Claim("003-L-grazing", "seed 003, Sec. 3.2", "medium load (F ~ 0.10): a grazing bifurcation leads to "
                  "1-1-0 (1-0-0 above F = 0.11)", "grazing load F_g in [0.10, 0.11]", _grazing),
            Claim("003-L-110", "seed 003, Sec. 3.2", "below the grazing: 1-1-0 motion, single drive-side impact per "
                  "period", "labels at the first sweep load below F_g = {1-1-0}", _below_grazing),
            Claim("003-L-pd-chaos", "seed 003, Sec. 3.2", "decreasing the load, 1-1-0 undergoes period doubling "
                  "(e.g. 2-2-0) and eventually leads to chaotic motion", "ordering along decreasing F: period-1, "
                  "then period-2, then chaotic", _pd_then_chaos, reduced=False),
            Claim("003-L-light", "seed 003, Sec. 3.2", "light load (F = 0.03): chaotic regime reaching the back-side "
                  "boundary x = -D", "at F = 0.03, from 16 random starts: every member chaotic and X = -D "
                  "crossed in the recorded periods (by at least one: the attractor reaches it intermittently)",
                  _light_load)),
    not_reproducible=(("the printed w = 0.2 for the load study", "at w = 0.2 no separation occurs for any F > 0.005 "
                       "(quasi-static response), so the study runs at w = 0.76 (sweeps/seed003_load.toml)"),),
))
