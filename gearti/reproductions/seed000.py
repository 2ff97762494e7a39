"""Seed 000 reproductions: the lubricated spur pair (1 DOF).

* ``000-T1-3``: the EHL case of Tables 1-2 (second pressure peak, necking) and
  the Table 3 gear's combined stiffness (which seed 000 does not print).
* ``000-fig5.1``: Figure 5.1 / Table 4, the multi-initial bifurcation diagram in
  w (sweeps/quickstart.toml, the quickstart-size archive) continued by the
  ``gearti continue`` machinery; Table 4's points against the located points
  (mapping of docs/continuation.md: our numbering differs after the main branch
  because we list points seed 000 does not print). At ``--reduce`` the sweep is
  a 12-point window w in [0.52, 0.74] (never reduced) whose continuation gives
  GR1, SN1, GR2, SN2 at full precision; the other rows need the full archive.
* ``000-coexist``: the coexistence statements at w = 0.919 and 1.517
  (stable set from the basin machinery, unstable orbits by batched shooting).
* ``000-T5``: oil-deficient Table 5 (D = 1.0), first two points.
* Tables 6 and 7 (E continuation): not reproducible (w not given).
"""
from __future__ import annotations

import math

import numpy as np

from .core import Claim, Reproduction, Verdict, number_claim, register

SPEC = "sweeps/quickstart.toml"
T4_SRC = "seed 000, Table 4"
# Table 4 as printed (name, w, lambda_max) and the name of our point of the same type nearest it
# (docs/continuation.md, seed 000 section); None: not reached (see there).
TABLE4 = [("SN1", 0.65557596, 1.00000065, "SN1"), ("PD1", 0.88725248, -0.9999994, "PD1"),
          ("PD2", 0.90242604, -1.0000021, "PD2"), ("SN2", 0.56940263, 1.00000034, "SN2"),
          ("GR1", 0.63353412, None, "GR1"), ("GR2", 0.56952955, None, "GR2"),
          ("SN3", 0.93419943, 1.0001455, "SN4"), ("SN4", 0.86923587, 1.0000008, "SN5"),
          ("PD3", 0.95019521, -1.0000004, "PD3"), ("GR3", 0.88725248, None, "GR4"),
          ("PD5", 1.09119357, -0.9999992, "PD6"), ("PD6", 1.14252145, -0.9999947, "PD8"),
          ("GR4", 1.08321547, None, None), ("PD7", 1.2045962, -1.0000019, "PD14"),
          ("PD8", 1.2512534, -1.0000035, "PD17"), ("SN5", 1.1860005, 1.0000007, "SN8"),
          ("SN6", 1.165994, 1.0000026, "SN9"), ("SN7", 1.5831638, 0.9999981, "SN14"),
          ("SN8", 1.4524049, 1.0000004, "SN15"), ("PD9", 1.466991, 1.0000035, "PD19"),
          ("GR5", 1.4697263, None, None), ("PD10", 1.4709945, -0.9999935, "PD20"),
          ("PD11", 1.637245, -1.0000023, "PD31"), ("GR6", 1.5242661, None, "GR28"),
          ("GR7", 1.5654795, None, "GR33"), ("PD12", 1.648435, -0.9999984, "PD32"),
          ("SN9", 1.6484037, 0.9999998, "SN17"), ("SN10", 1.648332, 1.0000076, "SN16"),
          ("GR10", 1.6483564, None, "GR37")]
SEED_GRID = {"mode": "grid", "X": [-1.2, 1.2, 4], "V": [-1.0, 1.0, 4]}  # the continuation's seed sweep (run_fig51)
WINDOW = (0.52, 0.74)   # the reduced run's window: GR1, SN1, GR2, SN2 (notebook 04's short branch)
# tolerance on a Table 4 parameter: seed 000 prints 7-9 digits; 1e-5 is the "found" level of
# docs/continuation.md (24 of its 26 found points are within it, most within 1e-7)
W_TOL = 1e-5


def _specials(ds):
    """Located special points of a branches Dataset: list of (kind, param, lam, name)."""
    if ds is None or "special" not in ds.sizes:
        return []
    kinds = ds["sp_kind"].values.astype(str)
    return [(k.strip(), float(p), float(l), str(n).strip()) for k, p, l, n in
            zip(kinds, ds["sp_param"].values, ds["sp_lam"].values, ds["sp_name"].values.astype(str))]


def nearest_special(ds, kind, w):
    """(param, lam, name) of the located point of ``kind`` nearest ``w`` (None if none)."""
    pts = [s for s in _specials(ds) if s[0] == kind]
    if not pts:
        return None
    k, p, l, n = min(pts, key=lambda s: abs(s[1] - w))
    return p, l, n


def run_fig51(ctx):
    """The quickstart archive (or at --reduce the window sweep) and its continuation."""
    if ctx.reduce is None:
        ds = ctx.sweep(SPEC, name="quickstart", reduce=None)
        # the continuation's seeds: the same parameters from a 4 x 4 grid of starting states at
        # every w (independent, not followed) with 1000 transient periods. The quickstart's
        # follow chains give one orbit a w and direction, and which of the branches coexisting
        # near the period-doubling cascade at w = 1.09-1.19 they land on depends on rounding: a
        # rounding-level change of the engine (sixth session) sent the up chain into chaos there
        # and lost the seeds of 5 of Table 4's points (continuation from the earlier archive
        # still finds all of them; from the same states both engines settle alike)
        ctx.sweep(SPEC, name="seeds", reduce=None, initial=SEED_GRID, integration={"transient": 1000})
        arc = ctx.path("seeds.zarr")
        br = ctx.continuation(arc)
    else:
        n = 12
        ds = ctx.sweep(SPEC, name="window", reduce=None, axes={"w": {"linspace": [WINDOW[0], WINDOW[1], n]}},
                       integration={"transient": 100})
        arc = ctx.path("window.zarr")
        br = ctx.continuation(arc, max_period=2)
    return dict(sweep=ds, branches=br, window=None if ctx.reduce is None else WINDOW)


def _t4_claim(name, w, lam, ours):
    in_window = WINDOW[0] < w < WINDOW[1]
    kind = name[:2]
    stmt = f"{name} at w = {w}" + (f", lambda_max = {lam}" if lam is not None else "")

    def get(ctx, res):
        sp = nearest_special(res["branches"], kind, w)
        if sp is None:
            return None, f"no {kind} point located"
        p, l, n = sp
        note = f"our {n}" + (f", lambda = {l:.8f}" if lam is not None and math.isfinite(l) else "")
        if ours is None:
            note += f" (nearest {kind}; docs/continuation.md: not reached, presumably on a branch of period > 8)"
        elif n != ours:
            note += f" (docs/continuation.md maps it to {ours})"
        if name in ("PD1", "GR3"):
            note += "; seed 000 prints the same w for PD1 and GR3, past the PD (multiplier there -1.00007)"
        if name == "PD9":
            note += "; printed multiplier +1.0000035 contradicts the type PD"
        return p, note

    return number_claim(f"000-T4-{name}", T4_SRC, stmt, w, W_TOL, get, reduced=in_window)


def _motion_below_gr1(ctx, res):
    ds = res["sweep"]
    w = ds["w"].values
    lab = _labels(ds)
    up = 0  # the first follow direction is "up" (quickstart / window spec)
    sel = w < 0.63353412
    got = sorted({lab[0, i, j] for i in np.flatnonzero(sel) for j in range(lab.shape[2])}) if sel.any() else []
    if not got:
        return Verdict("not checked", "no sweep point below GR1", "")
    ok = got == ["1-0-0"]
    return Verdict("reproduced" if ok else "differs", "up-branch motions below GR1: " + ", ".join(got),
                   f"{int(sel.sum())} w values in [{w[sel].min():.3f}, {w[sel].max():.3f}]" + ("" if up == 0 else ""))


def _labels(ds):
    """n-p-q labels of every member, (direction, w, start) for a follow sweep."""
    n, p, q = (np.asarray(ds[k].values) for k in ("period", "p", "q"))
    mo = np.asarray(ds["motion"].values)
    out = np.empty(n.shape, dtype=object)
    for idx in np.ndindex(n.shape):
        out[idx] = f"{n[idx]}-{p[idx]}-{q[idx]}" if n[idx] > 0 else f"motion{int(mo[idx])}"
    return out


def _hysteresis(ctx, res):
    """Period-1 orbits on the branches over the hysteresis region (SN2, SN1)."""
    ws = np.linspace(0.5695, 0.6550, 18)  # inside (SN2, SN1) = (0.56940, 0.65558)
    n_stable, unstable = [], set()
    for w0 in ws:
        labs = branch_labels_at(res["branches"], w0, max_period=1)
        n_stable.append(sum(not x.startswith("U") for x in labs))
        unstable |= {x for x in labs if x.startswith("U")}
    ok = all(k == 2 for k in n_stable) and unstable == {"U1-1-0", "U1-1-1"}
    return Verdict("reproduced" if ok else "differs",
                   f"stable period-1 per w: {min(n_stable)}..{max(n_stable)}; unstable: {', '.join(sorted(unstable))}",
                   f"{len(ws)} w values in [0.5695, 0.6550]")


def _at_05906(ctx, res):
    labs = sorted(branch_labels_at(res["branches"], 0.5906, max_period=1))
    st = [x for x in labs if not x.startswith("U")]
    un = [x for x in labs if x.startswith("U")]
    ok = len(st) == 2 and all(x.startswith("1-1-") for x in st) and un == ["U1-1-0"]
    return Verdict("reproduced" if ok else "differs", "w = 0.5906: " + ", ".join(labs),
                   "" if ok else "the lower stable orbit is 1-0-0: GR1 (0.6335) lies above 0.5906, so it has no "
                   "impact there")


def branch_labels_at(ds, w0, max_period=99):
    """Labels of the continued orbits at w0: each crossing of w0 by a branch of period <=
    ``max_period``; where the label changes inside the crossing segment, the side of the
    located special point of that segment (its label before / after) that holds w0."""
    out = []
    lam = ds["param"].values
    labels = ds["label"].values.astype(str)
    per = ds["period"].values
    sp = list(zip(ds["sp_branch"].values, ds["sp_param"].values, ds["sp_label_before"].values.astype(str),
                  ds["sp_label_after"].values.astype(str))) if "special" in ds.sizes else []
    for b in range(lam.shape[0]):
        if per[b] > max_period:
            continue
        L = lam[b]
        n = int(np.isfinite(L).sum())
        for i in range(n - 1):
            if (L[i] - w0) * (L[i + 1] - w0) > 0 or L[i] == L[i + 1]:
                continue
            la, lb = labels[b, i].strip(), labels[b, i + 1].strip()
            if la == lb:
                out.append(la)
                continue
            inside = [(p, bef, aft) for (bb, p, bef, aft) in sp
                      if bb == b and min(L[i], L[i + 1]) <= p <= max(L[i], L[i + 1])]
            if len(inside) != 1:  # several changes in one segment: the nearer end's label
                out.append(la if abs(L[i] - w0) <= abs(L[i + 1] - w0) else lb)
                continue
            p, bef, aft = inside[0]
            out.append((bef if (w0 - p) * (L[i] - p) > 0 else aft).strip())
    return out


def fig51(ctx, res):
    import matplotlib

    matplotlib.use("Agg")
    from gearti.continuation.plot import overlay_branches
    from gearti.plot import bifurcation_diagram

    from .report import save_figure

    fig = bifurcation_diagram(res["sweep"], color_by="npq")
    if res["branches"] is not None:
        overlay_branches(fig.axes[0], res["branches"], max_names=30, fontsize=5)
    fig.axes[0].set_title("seed 000 Fig. 5.1: D = 0.2, Fm = 0.1, E = 0.2, xi = 0.05, kappa = 0.18"
                          + ("" if res["window"] is None else f" (window {res['window']})"), fontsize=8)
    return save_figure(fig, ctx.path("000-fig5.1.png"))


FIG51 = register(Reproduction(
    id="000-fig5.1", seed="000",
    title="Figure 5.1 and Table 4: bifurcation diagram in w (lubricated), special points by continuation",
    specs=(SPEC,), run=run_fig51, figure=fig51,
    claims=(Claim("000-F5.1-100", "seed 000, Sec. 5.1", "as w increases from the start the response is 1-0-0 "
                  "motion (up to GR1)", "set of n-p-q labels of the up branch for w < GR1 = {1-0-0}",
                  _motion_below_gr1),
            Claim("000-F5.1-hyst", "seed 000, Sec. 5.1", "the hysteresis region [SN2, SN1] exhibits coexistence "
                  "of two stable period-1 motions, one unstable U1-1-0 and one unstable U1-1-1 motion",
                  "2 stable period-1 orbits at each of 18 w in [0.5695, 0.6550]; unstable labels there = "
                  "{U1-1-0, U1-1-1}", _hysteresis),
            Claim("000-F5.1-0.5906", "seed 000, Sec. 5.1", "at w = 0.5906 two stable 1-1 motions and one unstable "
                  "U1-1-0 motion coexist", "period-1 orbits at w = 0.5906: 2 stable 1-1-x, unstable = {U1-1-0}",
                  _at_05906),
            ) + tuple(_t4_claim(*row) for row in TABLE4),
    not_reproducible=(("Figure 5.1 LLE spectrum", "shown only as a curve; no number to check (our LLE is in "
                       "the archive's lle variable and the figure's lower panel)"),),
))


_FLOWS = {}


def flow2048():
    """One shared Taichi shooting flow of spur000 at 2048 steps per period (one compile)."""
    if "f" not in _FLOWS:
        from gearti.continuation import TaichiFlow
        from gearti.models import get_model

        _FLOWS["f"] = TaichiFlow(get_model("spur000"), steps_per_period=2048)
    return _FLOWS["f"]


# --- Tables 1-3: EHL case and gear -------------------------------------------------------------

def run_ehl(ctx):
    """Seed 000 Tables 1-2 line contact (w 5e5 N/m, u 1 m/s, R 15 mm, E' 2.2e11 Pa, eta0 0.06 Pa s,
    alpha 22.6 /GPa): gearti.physics.ehl.solve_ehl (Reynolds, Roelands, Dowson-Higginson; seed 000 Sec. 2)."""
    from gearti.physics.ehl import solve_ehl

    r = solve_ehl(5e5, 0.015, 1.0, 2.2e11, 0.06, 22.6e-9)
    X, P = r.X, r.P
    i_main = int(np.argmax(P))
    # second peak: the largest interior local maximum of P downstream of the main one
    loc = [i for i in range(i_main + 2, len(P) - 1) if P[i] >= P[i - 1] and P[i] > P[i + 1]]
    i_spike = max(loc, key=lambda i: P[i]) if loc else None
    return dict(r=r, X_main=float(X[i_main]), X_spike=None if i_spike is None else float(X[i_spike]),
                P_spike=None if i_spike is None else float(P[i_spike]), X_hmin=float(X[r.i_min]),
                H_c=float(r.H_c), H_min=float(r.H_min))


def _spike(ctx, res):
    if res["X_spike"] is None:
        return Verdict("differs", "no second pressure maximum downstream of the main peak", "")
    ok = res["X_spike"] > 0.5
    return Verdict("reproduced" if ok else "differs",
                   f"second peak p = {res['P_spike']:.3f} p_H at X = {res['X_spike']:.3f}",
                   f"main peak at X = {res['X_main']:.3f}; p_H = {res['r'].pH / 1e9:.3f} GPa")


def _necking(ctx, res):
    if res["X_spike"] is None:
        return Verdict("differs", "no second pressure peak to compare with", "")
    d = res["X_hmin"] - res["X_spike"]
    ok = res["H_min"] < res["H_c"] and 0 <= d <= 0.1
    return Verdict("reproduced" if ok else "differs",
                   f"h_min/h_c = {res['H_min'] / res['H_c']:.3f}, X(h_min) - X(spike) = {d:+.3f}",
                   f"h_c = {res['r'].h_c * 1e6:.4f} um, h_min = {res['r'].h_min * 1e6:.4f} um")


def fig_ehl(ctx, res):
    import matplotlib

    matplotlib.use("Agg")
    from gearti.physics import plots

    from .report import save_figure

    return save_figure(plots.plot_ehl(res["r"]), ctx.path("000-T1-3.png"))


register(Reproduction(
    id="000-T1-3", seed="000", title="Tables 1-3: EHL line contact (pressure spike, necking) and the gear data",
    specs=(), run=run_ehl, figure=fig_ehl,
    claims=(Claim("000-T1-spike", "seed 000, Tables 1-2 and Sec. 2", "the oil film pressure shows the second "
                  "pressure peak near the outlet", "a local maximum of p downstream of the main peak, at X > 0.5 "
                  "(X = x / b)", _spike),
            Claim("000-T1-neck", "seed 000, Tables 1-2 and Sec. 2", "necking: a contraction of the film at the "
                  "second pressure peak, the minimum film just after it",
                  "h_min < h_c and 0 <= X(h_min) - X(spike) <= 0.1", _necking)),
    not_reproducible=(("Table 3 combined stiffness", "seed 000 prints no stiffness values (no k_av, k_ha/k_av); "
                       "gearti's preprocessing of the Table 3 gear gives k_ha/k_av = 0.189 (docs/physics.md), the "
                       "dynamics use 0.18, the value that reproduces Table 4"),
                      ("Tables 1-2 profiles", "the pressure and film figures are curves without printed values; "
                       "only their features (spike, necking) are checked")),
))


# --- coexistence at w = 0.919 and 1.517 (basins and shooting) ------------------------------------

COEXIST = {0.919: dict(stable=["1-1-1", "2-2-1"], unstable=["U1-1-1", "U3-3-2"], period=3, grid=(4, 1.5)),
           1.517: dict(stable=["2-1-1", "6-4-2"], unstable=["U2-1-0", "U2-1-1"], period=2, grid=(10, 3.0))}


def run_coexist(ctx):
    """Basins over (X, V) in [-3, 3]^2 (gearti.analysis.basins.basin, defaults) give the stable set; batched
    Newton from a grid of section states (continuation.coexisting_orbits, 2048 steps) the unstable orbits."""
    from gearti.analysis.basins import basin
    from gearti.continuation import coexisting_orbits
    from gearti.models import get_model

    m = get_model("spur000")
    n = 100 if ctx.reduce is None else 32
    out = {}
    for w, c in COEXIST.items():
        b = basin(m, {"w": w}, ("X", -3, 3, n), ("V", -3, 3, n))
        k, box = c["grid"]
        g = np.linspace(-box, box, k)
        orbs = coexisting_orbits(flow2048(), {"w": w}, seeds=[[x, v] for x in g for v in g], max_period=c["period"])
        out[w] = dict(basin=b, orbits=orbs, n=n)
    return out


def _coexist_stable(w):
    def check(ctx, res):
        b = res[w]["basin"]
        got = sorted(str(x) for x in b["att_label"].values)
        fr = {str(l): float(f) for l, f in zip(b["att_label"].values, b["fraction"].values)}
        ok = got == sorted(COEXIST[w]["stable"])
        return Verdict("reproduced" if ok else "differs", ", ".join(got),
                       f"basin {res[w]['n']}^2 over [-3, 3]^2, fractions " +
                       ", ".join(f"{k} {v:.3f}" for k, v in fr.items()))
    return check


def _coexist_unstable(w):
    def check(ctx, res):
        orbs = res[w]["orbits"]
        un = sorted(o.label for o in orbs if not o.stable)
        st = sorted(o.label for o in orbs if o.stable)
        want = sorted(COEXIST[w]["unstable"])
        ok = un == want
        extra = sorted(set(un) - set(want))
        det = f"period <= {COEXIST[w]['period']}; stable found too: {', '.join(st)}"
        if extra and set(want) <= set(un):
            det += f"; also {', '.join(extra)}" + (" (the main period-1 branch, unstable past PD1 = 0.8872 of "
                                                    "seed 000's own Table 4)" if "U1-1-0" in extra else "")
        return Verdict("reproduced" if ok else "differs", ", ".join(un), det)
    return check


def fig_coexist(ctx, res):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .report import save_figure

    fig, axs = plt.subplots(1, 2, figsize=(10, 4.4))
    for ax, (w, r) in zip(axs, res.items()):
        b = r["basin"]
        lab = b["label"].values
        ax.imshow(lab, origin="lower", extent=(-3, 3, -3, 3), cmap="tab10", vmin=-2, vmax=7, interpolation="nearest")
        for o in r["orbits"]:
            st = np.asarray(o.strobe) if getattr(o, "strobe", None) is not None else np.asarray(o.x0)[None]
            st = st.reshape(-1, 2)
            ax.plot(st[:, 0], st[:, 1], "o" if o.stable else "x", ms=5, mfc="none" if o.stable else None,
                    color="k", label=o.label)
        ax.set(title=f"w = {w}: basins ({', '.join(map(str, b['att_label'].values))}) and orbits", xlabel="X",
               ylabel="V")
        ax.legend(fontsize=6, loc="upper right")
    fig.tight_layout()
    return save_figure(fig, ctx.path("000-coexist.png"))


register(Reproduction(
    id="000-coexist", seed="000", title="Coexisting attractors at w = 0.919 and w = 1.517 (basins, shooting)",
    specs=(), run=run_coexist, figure=fig_coexist,
    claims=(Claim("000-C-0.919-stable", "seed 000, Sec. 4", "at w = 0.919 ... two stable attractors 1-1-1 and "
                  "2-2-1", "set equality of the basin attractors over [-3, 3]^2", _coexist_stable(0.919)),
            Claim("000-C-0.919-unstable", "seed 000, Sec. 4", "at w = 0.919 ... two unstable attractors U1-1-1 "
                  "and U3-3-2 (four coexisting in all)", "set equality of the unstable orbits of period <= 3 found "
                  "by Newton from a 4 x 4 grid over [-1.5, 1.5]^2", _coexist_unstable(0.919)),
            Claim("000-C-1.517-stable", "seed 000, Sec. 4", "at w = 1.517 the coexisting attractors are stable "
                  "2-1-1 and 6-4-2", "set equality of the basin attractors over [-3, 3]^2", _coexist_stable(1.517)),
            Claim("000-C-1.517-unstable", "seed 000, Sec. 4", "at w = 1.517 ... with unstable U2-1-1 and U2-1-0",
                  "set equality of the unstable orbits of period <= 2 found by Newton from a 10 x 10 grid over "
                  "[-3, 3]^2", _coexist_unstable(1.517))),
    not_reproducible=(("attraction-domain figures", "basin maps are figures without printed fractions; the "
                       "attractor sets are checked"),),
))


# --- Table 5 (oil-deficient) and Tables 6-7 (E continuation) -------------------------------------

KAPPA_OIL_DEFICIENT = 0.1988   # docs/physics.md: Table 3 gear, oil-deficient (= dry Ishikawa) k_ha/k_av


def run_t5(ctx):
    """Main branch from w = 0.3 (1-0-0) with D = 1.0 and the oil-deficient stiffness ratio, continued up
    to its first SN (continuation.continue_orbit, 2048 steps)."""
    from gearti.continuation import continue_orbit, shoot

    P = {"w": 0.3, "D": 1.0, "kappa": KAPPA_OIL_DEFICIENT}
    orb = shoot(flow2048(), [1.1, 0.0], P)
    br = continue_orbit(flow2048(), orb, "w", (0.3, 1.6), ds=0.01, ds_max=0.02, max_points=400,
                        until=lambda b: any(s.kind == "SN" for s in b.special))
    first = {}
    for s in br.special:
        first.setdefault(s.kind, s)
    return dict(branch=br, first=first, start=orb.label)


def _t5_get(kind):
    def get(ctx, res):
        s = res["first"].get(kind)
        if s is None:
            return None, f"no {kind} on the main branch up to w = 1.6"
        return s.param, (f"first {kind} on the main branch from w = 0.3 ({res['start']}), {s.label_before} -> "
                         f"{s.label_after}; k_ha/k_av = {KAPPA_OIL_DEFICIENT} (gearti's oil-deficient = dry "
                         "stiffness; seed 000 adds an asperity-contact stiffness it does not print)")
    return get


def _t5_gap(ctx, res):
    g, s = res["first"].get("GR"), res["first"].get("SN")
    if g is None or s is None:
        return Verdict("differs", "GR1 or SN1 not found", "")
    d = s.param - g.param
    ok = 0 < d <= 1e-5
    return Verdict("reproduced" if ok else "differs", f"SN1 - GR1 = {d:.3g}", "the inputs differ, see 000-T5-GR1")


register(Reproduction(
    id="000-T5", seed="000", title="Table 5: oil-deficient meshing-frequency continuation (D = 1.0)",
    specs=(), run=run_t5,
    claims=(number_claim("000-T5-GR1", "seed 000, Table 5", "GR1 at w = 0.43701486 (1-0-0 -> 1-1-0)", 0.43701486,
                         1e-5, _t5_get("GR")),
            number_claim("000-T5-SN1", "seed 000, Table 5", "SN1 at w = 0.43701657, lambda = 0.99999947", 0.43701657,
                         1e-5, _t5_get("SN")),
            Claim("000-T5-gap", "seed 000, Sec. 5.2", "grazing-induced saddle-node: SN1 follows GR1 at "
                  "delta w = 0.000002", "0 < SN1 - GR1 <= 1e-5", _t5_gap)),
    not_reproducible=(("Table 5 rows after SN1", "seed 000 does not print the oil-deficient stiffness (Sec. 3.3.4's "
                       "asperity-contact stiffness is not modelled); with gearti's oil-deficient stiffness the "
                       "first points already differ (000-T5-GR1), so the other 36 rows are not compared"),
                      ("Table 6 (E continuation, lubricated, D = 0.8)", "seed 000 does not give the meshing "
                       "frequency w of the E continuation"),
                      ("Table 7 (E continuation, oil-deficient, D = 0.4)", "the meshing frequency w is not given, "
                       "nor the oil-deficient stiffness")),
))
