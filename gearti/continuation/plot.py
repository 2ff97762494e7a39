"""Continued branches over the multi-initial bifurcation diagram (seed 000's
figures): stable runs solid, unstable dashed, special points marked and
named (SN1, PD1, GR1, ...). matplotlib is imported lazily."""
from __future__ import annotations

import numpy as np

from .tables import branch_segments

__all__ = ["overlay_branches", "archive_branches", "MARKERS"]

# marker per special-point kind: (marker, face colour)
MARKERS = {"SN": ("o", "#f1c40f"), "PD": ("s", "#27ae60"), "NS": ("D", "#8e44ad"), "GR": ("^", "#e67e22"),
           "BP": ("X", "#7f8c8d")}
LINE = "0.1"


def archive_branches(archive, axis=None, sweep=None, at=None):
    """The complete ``continuation`` group of a sweep archive when its
    parameter is ``axis`` (any, if None) and, given the ``sweep`` Dataset,
    it was continued at the values the diagram shows for the other swept
    axes (``at``, nearest; default their first values); else None."""
    import json

    from .cli import read_continuation

    br = read_continuation(archive)
    if br is None or int(br.sizes.get("branch", 0)) == 0:
        return None
    try:
        from gearti.models import get_model

        model = get_model(br.attrs["model"])
    except Exception:
        return None
    if axis is not None and model.canonical(axis) != model.canonical(str(br.attrs.get("parameter"))):
        return None
    if sweep is not None:
        fixed = json.loads(br.attrs.get("fixed_params", "{}"))
        axes = sweep.attrs.get("axes", [])
        axes = json.loads(axes) if isinstance(axes, str) else list(axes)
        for k in axes:
            if model.canonical(k) == model.canonical(str(br.attrs.get("parameter"))):
                continue
            v = float(sweep[k].sel({k: (at or {}).get(k, float(sweep[k].values[0]))}, method="nearest"))
            if model.canonical(k) in fixed and abs(fixed[model.canonical(k)] - v) > 1e-12 * max(1.0, abs(v)):
                return None
    return br


def overlay_branches(ax, branches_ds, state="X", names=True, color=LINE, lw=1.0, legend=True, max_names=40,
                     fontsize=7):
    """Draw the branches of a :func:`~.tables.branches_to_dataset` Dataset
    on ``ax``: the ``state`` component of every section point of each orbit
    against the parameter, stable runs solid, unstable dashed; special points
    marked by kind and labelled with their names. Returns the artists drawn
    (``lines``, ``points``, ``texts``)."""
    ds = branches_ds
    states = [str(s) for s in ds["state"].values]
    si = states.index(state) if isinstance(state, str) else int(state)
    lines, pts, texts = [], [], []
    seen = set()
    for seg in branch_segments(ds, state=si):
        style = "-" if seg["stable"] else "--"
        lab = None
        key = "stable" if seg["stable"] else "unstable"
        if legend and key not in seen:
            lab = f"{key} branch (continuation)"
            seen.add(key)
        v = np.asarray(seg["values"])
        for j in range(v.shape[1]):
            (ln,) = ax.plot(seg["param"], v[:, j], style, color=color, lw=lw, label=lab if j == 0 else None,
                            zorder=4)
            lines.append(ln)
    if int(ds.sizes.get("special", 0)):
        kinds = [str(k) for k in ds["sp_kind"].values]
        par = np.asarray(ds["sp_param"].values, dtype=float)
        y = np.asarray(ds["sp_x0"].values, dtype=float)[:, si]
        nm = [str(n) for n in ds["sp_name"].values]
        for kind in dict.fromkeys(kinds):
            m = np.array([k == kind for k in kinds])
            mk, fc = MARKERS.get(kind, ("*", "k"))
            pts.append(ax.scatter(par[m], y[m], marker=mk, s=34, facecolor=fc, edgecolor="k", lw=0.7, zorder=6,
                                  label=kind if legend else None))
        if names:
            for j in range(min(len(nm), max_names)):
                texts.append(ax.annotate(nm[j], (par[j], y[j]), xytext=(3, 4), textcoords="offset points",
                                         fontsize=fontsize, zorder=7,
                                         bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.6)))
    if legend and (lines or pts):
        ax.legend(markerscale=1.5, fontsize=7, loc="best", ncol=2)
    return dict(lines=lines, points=pts, texts=texts)
