"""The ``gearti`` command line.

    gearti run SPEC [-o ARCHIVE] [--reduce N]   run or resume a sweep, write its figure
        [--workers N | --scheduler tcp://HOST:PORT]  ... on dask.distributed
    gearti info ARCHIVE                         what an archive holds, complete or not
    gearti plot ARCHIVE [-o PNG] [--color-by npq] [--axis w] [--at E=0.2]
    gearti models                               registered models and their parameters
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

__all__ = ["main"]


def _at(values):
    out = {}
    for item in values or []:
        if "=" not in item:
            raise SystemExit(f"--at expects NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        out[k] = float(v)
    return out


def cmd_run(a):
    from .spec import load_spec
    from .sweep import run_sweep

    spec = load_spec(a.spec, reduce=a.reduce)
    if a.workers or a.scheduler:  # the dask executor, gearti.distributed
        spec.output.update(executor="dask", workers=a.workers, scheduler=a.scheduler)
    out = Path(a.output) if a.output else Path("out") / f"{spec.name}.zarr"
    out.parent.mkdir(parents=True, exist_ok=True)
    ds = run_sweep(spec, str(out), progress=not a.no_progress)
    print(f"archive: {out}  ({ds.attrs['chunks_done']}/{ds.attrs['n_chunks']} chunks, "
          f"content hash {ds.attrs['content_hash'][:12]})")
    if not a.no_plot:
        png = Path(a.plot) if a.plot else out.with_suffix(".png")
        _plot(ds, png, a.color_by, None, None)
        print(f"figure:  {png}")
    return 0


def _plot(ds, png, color_by, axis, at, branches=None):
    import matplotlib

    matplotlib.use("Agg")  # files only, no display needed
    from .plot import bifurcation_diagram

    fig = bifurcation_diagram(ds, axis=axis, at=at, color_by=color_by)
    if branches is not None:  # continued branches (gearti continue) over the diagram
        from .continuation.plot import overlay_branches

        overlay_branches(fig.axes[0], branches)
    fig.savefig(png, dpi=150)


def cmd_plot(a):
    from .store import open_archive

    ds = open_archive(a.archive)
    png = Path(a.output) if a.output else Path(a.archive).with_suffix(".png")
    br = None
    if not a.no_branches:  # the archive's complete continuation group, if any
        from .continuation.plot import archive_branches

        br = archive_branches(a.archive, axis=a.axis or ds.attrs["axes"][0], sweep=ds, at=_at(a.at))
    _plot(ds, png, a.color_by, a.axis, _at(a.at), branches=br)
    print(f"figure: {png}")
    return 0


def cmd_info(a):
    import numpy as np

    from .store import open_archive

    ds = open_archive(a.archive, allow_incomplete=True)
    at = ds.attrs
    done = int(np.asarray(ds["chunk_done"]).sum())
    state = "complete" if at.get("complete") else f"INCOMPLETE ({done}/{at.get('n_chunks')} chunks; resume with gearti run)"
    print(f"{a.archive}: {at.get('title', '')}  [{state}]")
    print(f"  model {at.get('model')}  spec hash {at.get('spec_hash')}  content hash {at.get('content_hash', '-')}")
    print(f"  gearti {at.get('gearti_version')}  commit {at.get('git_commit')}")
    print(f"  versions {at.get('versions')}")
    dims = {k: v for k, v in ds.sizes.items() if k != "chunk"}
    print("  dims: " + ", ".join(f"{k}={v}" for k, v in dims.items()))
    axes = at.get("axes", [])
    for k in (json.loads(axes) if isinstance(axes, str) else axes):
        v = ds[k].values
        print(f"  axis {k} [{ds[k].attrs.get('units', '')}]: {v.min():g} .. {v.max():g} ({v.size} values)")
    if at.get("complete"):
        from .analysis import MOTION_NAMES

        mo = ds["motion"].values
        parts = [f"{MOTION_NAMES.get(int(c), c)} {int((mo == c).sum())}" for c in np.unique(mo)]
        print("  members by motion: " + ", ".join(parts))
        n = ds["att_n"].values
        c = ds["att_count"].values
        per = ds["att_motion"].values == 1
        labs = {}
        for nn, pp, qq, cc in zip(n[per], ds["att_p"].values[per], ds["att_q"].values[per], c[per]):
            labs[f"{nn}-{pp}-{qq}"] = labs.get(f"{nn}-{pp}-{qq}", 0) + 1
        top = sorted(labs.items(), key=lambda kv: -kv[1])[:12]
        print("  periodic attractors (label: parameter points): " + ", ".join(f"{k}: {v}" for k, v in top))
    print("  variables: " + ", ".join(k for k in ds.data_vars if k not in ("chunk_done", "chunk_hash")))
    try:
        from .continuation.cli import read_continuation

        br = read_continuation(a.archive, allow_incomplete=True)
    except ImportError:  # pragma: no cover
        br = None
    if br is not None:
        state = "complete" if br.attrs.get("complete") else "INCOMPLETE"
        nsp = int(br.sizes.get("special", 0)) if "special" in br.sizes else "?"
        print(f"  continuation group [{state}]: {int(br.sizes.get('branch', 0))} branches, "
              f"{int(br.sizes.get('point', 0))} points per branch (max), special points: {nsp}")
    return 0


def cmd_models(a):
    from .models import get_model, list_models

    for name in list_models():
        print(get_model(name).describe())
        print()
    return 0


def build_parser():
    ap = argparse.ArgumentParser(prog="gearti", description="Nonlinear dynamics of lubricated gear transmissions")
    from . import __version__

    ap.add_argument("--version", action="version", version=f"gearti {__version__}")
    sub = ap.add_subparsers(dest="cmd", required=True)

    r = sub.add_parser("run", help="run or resume a sweep spec into a zarr archive")
    r.add_argument("spec")
    r.add_argument("-o", "--output", help="archive path (default out/<name>.zarr)")
    r.add_argument("--reduce", type=int, default=None,
                   help="shrink every axis to at most N values and the initial conditions to N per state")
    r.add_argument("--no-progress", action="store_true")
    ex = r.add_mutually_exclusive_group()
    ex.add_argument("--workers", type=int, metavar="N",
                    help="run on a local dask cluster of N worker processes (1 thread each); needs gearti[dask]")
    ex.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on an existing dask scheduler")
    r.add_argument("--no-plot", action="store_true", help="do not write the figure")
    r.add_argument("--plot", help="figure path (default <archive>.png)")
    r.add_argument("--color-by", choices=["sweep", "npq"], default="sweep")
    r.set_defaults(func=cmd_run)

    i = sub.add_parser("info", help="describe an archive")
    i.add_argument("archive")
    i.set_defaults(func=cmd_info)

    p = sub.add_parser("plot", help="multi-initial bifurcation diagram of an archive")
    p.add_argument("archive")
    p.add_argument("-o", "--output")
    p.add_argument("--color-by", choices=["sweep", "npq"], default="sweep")
    p.add_argument("--axis", help="swept axis on the x axis (default: the first)")
    p.add_argument("--at", action="append", help="NAME=VALUE for the other axes (nearest value)")
    p.add_argument("--no-branches", action="store_true", help="do not overlay the archive's continued branches")
    p.set_defaults(func=cmd_plot)

    m = sub.add_parser("models", help="list registered models")
    m.set_defaults(func=cmd_models)

    for modname in ("gearti.physics.cli", "gearti.continuation.cli", "gearti.analysis.cli"):
        try:
            mod = __import__(modname, fromlist=["add_subcommands"])
        except ImportError:
            continue
        if hasattr(mod, "add_subcommands"):
            mod.add_subcommands(sub)
    return ap


def main(argv=None):
    ap = build_parser()
    a = ap.parse_args(argv)
    from .spec import SpecError
    from .store import ArchiveMismatchError, IncompleteArchiveError

    try:
        return a.func(a)
    except (SpecError, IncompleteArchiveError, ArchiveMismatchError, FileNotFoundError) as e:
        print(f"gearti: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
