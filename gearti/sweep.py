"""The sweep: a spec's grid of parameters times initial conditions, run chunk
by chunk through the ensemble kernel, analysed, written to a zarr archive.

``plan_sweep(spec)`` fixes the Dataset layout and the list of chunks;
``run_chunk(plan, i, carry)`` is a pure function from a chunk to its arrays
(the unit of work an executor hands out); ``run_sweep`` runs a spec on the
executor it names (:class:`Executor`: :class:`InProcessExecutor` here, with
progress bar and resume; the dask one in :mod:`gearti.distributed`, found
through the :data:`EXECUTORS` registry, so this module never imports it).

Dataset layout (dims): ``[sweep,] <axes...>, ic`` per member, with
``sample`` (recorded periods), ``state``, ``surface``, ``direction`` and
``attractor`` where relevant. ``sweep`` exists only in follow mode (values
``up``/``down``: the forward and backward branches of a multi-initial
diagram, the red and blue of seed 000's figures).
"""
from __future__ import annotations

import contextlib
import json
import platform
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np
import xarray as xr

from . import __version__
from .analysis import MOTION_CODES, classify, detect_period, find_attractors, npq_counts
from .spec import Spec
from .store import Archive, ArchiveLock, ArchiveMismatchError, check_output, open_archive

__all__ = ["plan_sweep", "run_chunk", "run_sweep", "SweepPlan", "provenance", "open_or_create", "writing",
           "carry_from_archive", "edge_carry", "Executor", "InProcessExecutor", "EXECUTORS", "get_executor"]


def _versions():
    from importlib.metadata import PackageNotFoundError, version

    out = {"gearti": __version__, "python": platform.python_version()}
    for pkg in ("taichi", "numpy", "scipy", "xarray", "zarr"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:  # pragma: no cover
            out[pkg] = "absent"
    return out


def _git_commit():
    here = Path(__file__).resolve().parent
    try:
        c = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5)
        if c.returncode != 0:
            return "unknown"
        d = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                           capture_output=True, text=True, timeout=5)
        return c.stdout.strip() + ("-dirty" if d.stdout.strip() else "")
    except Exception:  # pragma: no cover
        return "unknown"


#: the software whose version changes the numbers in an archive: a resume
#: across any change of these is refused unless allowed
NUMERIC = ("gearti", "taichi", "numpy", "scipy")


def numeric_versions() -> dict:
    """Versions of gearti and its numeric dependencies (see :data:`NUMERIC`),
    and ``gearti_code``: a fingerprint of gearti's own source files, so that
    a code change between two runs is seen even when the version string
    stays the same."""
    v = _versions()
    out = {k: v[k] for k in NUMERIC}
    out["gearti_code"] = code_fingerprint()
    return out


_FINGERPRINT = []


def code_fingerprint() -> str:
    """sha256 (16 hex digits) over the package's .py files, computed once per process."""
    if not _FINGERPRINT:
        import hashlib

        h = hashlib.sha256()
        root = Path(__file__).resolve().parent
        for f in sorted(root.rglob("*.py")):
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
        _FINGERPRINT.append(h.hexdigest()[:16])
    return _FINGERPRINT[0]


def provenance(spec_text: str | None = None) -> dict:
    """Provenance attrs for any Dataset gearti writes."""
    v = _versions()
    out = {"gearti_version": v["gearti"], "git_commit": _git_commit(), "versions": json.dumps(v)}
    if spec_text is not None:
        out["spec"] = spec_text
    return out


@dataclass
class SweepPlan:
    spec: Spec
    point_dims: tuple          # dims of a parameter point, e.g. ("sweep", "w") or ("w", "E")
    member_dims: tuple         # point_dims + ("ic",)
    chunk_len: int
    chunks: list               # list of (sweep_index or None, start, stop) along the first axis

    @property
    def model(self):
        return self.spec.model_obj

    def region(self, i):
        s, a, b = self.chunks[i]
        ax0 = self.spec.axis_names[0] if self.spec.axes else None
        reg = {}
        if s is not None:
            reg["sweep"] = slice(s, s + 1)
        if ax0:
            reg[ax0] = slice(a, b)
        return reg

    def order(self):
        """Chunk order honouring follow dependencies (up: ascending, down: descending)."""
        if not self.spec.follow:
            return list(range(len(self.chunks)))
        out = []
        for si, d in enumerate(self.spec.initial["directions"]):
            idx = [i for i, c in enumerate(self.chunks) if c[0] == si]
            out.extend(idx if d == "up" else idx[::-1])
        return out

    def predecessor(self, i):
        """The chunk whose final states seed chunk i (follow mode), or None."""
        if not self.spec.follow:
            return None
        s, a, b = self.chunks[i]
        d = self.spec.initial["directions"][s]
        same = [j for j, c in enumerate(self.chunks) if c[0] == s]
        pos = same.index(i)
        if d == "up":
            return same[pos - 1] if pos > 0 else None
        return same[pos + 1] if pos + 1 < len(same) else None

    def members_in(self, i):
        s, a, b = self.chunks[i]
        rest = int(np.prod(self.spec.shape[1:])) if len(self.spec.shape) > 1 else 1
        return (b - a) * rest * self.spec.n_ic

    @property
    def n_members(self):
        return sum(self.members_in(i) for i in range(len(self.chunks)))


def plan_sweep(spec: Spec) -> SweepPlan:
    from .spec import prepare_physical

    prepare_physical(spec)  # [physical] preprocessing (cached on disk), before any archive is written
    axes = spec.axis_names
    pdims = (("sweep",) if spec.follow else ()) + tuple(axes)
    n0 = spec.shape[0] if axes else 1
    c = min(spec.output["chunk"], n0)
    blocks = [(a, min(a + c, n0)) for a in range(0, n0, c)]
    if spec.follow:
        chunks = [(si, a, b) for si in range(len(spec.initial["directions"])) for a, b in blocks]
    else:
        chunks = [(None, a, b) for a, b in blocks]
    return SweepPlan(spec, pdims, pdims + ("ic",), c, chunks)


def _coords(plan: SweepPlan) -> xr.Dataset:
    spec, m = plan.spec, plan.model
    coords = {}
    if spec.follow:
        coords["sweep"] = ("sweep", list(spec.initial["directions"]),
                           {"long_name": "follow direction along the axis", "units": "1"})
    for k, v in spec.axes.items():
        coords[k] = (k, v, {"units": spec.axis_unit(k), "long_name": spec.axis_doc(k)})
    coords["ic"] = ("ic", np.arange(spec.n_ic), {"units": "1", "long_name": "initial condition index"})
    coords["sample"] = ("sample", np.arange(spec.scheme.record), {
        "units": "forcing periods", "long_name": "recorded period (after the transient)"})
    coords["state"] = ("state", list(m.state_names), {"units": "1"})
    coords["surface"] = ("surface", list(m.surfaces) or ["none"], {"units": "1"})
    coords["direction"] = ("direction", ["decreasing", "increasing"], {"units": "1",
                                                                      "long_name": "sign of dg/dt at the crossing"})
    coords["attractor"] = ("attractor", np.arange(spec.analysis["max_attractors"]), {"units": "1"})
    ds = xr.Dataset(coords=coords)
    ds = ds.assign_coords(state_units=("state", list(m.state_units), {"long_name": "units of each state"}))
    ds["ic_state"] = (("ic", "state"), np.asarray(spec.initial["states"], dtype=float),
                      {**state_units_attrs(m), "long_name": "initial states (follow: starting states)"})
    for k, v in spec.params.items():
        ds.attrs[f"param_{k}"] = v
    if spec.derived:
        dims = tuple(spec.axis_names)
        for k, arr in spec.derived.items():
            full = np.broadcast_to(arr, spec.shape)
            ds[f"model_{k}"] = (dims, np.array(full), {"units": m.param(k).unit,
                                                        "long_name": f"{k} from [physical] preprocessing"})
        units = spec.physical.get("extras_units", {})
        for k, arr in spec.physical["extras"].items():
            ds[f"phys_{k}"] = (dims, np.array(np.broadcast_to(arr, spec.shape)), {"units": units.get(k, "")})
        ds.attrs["physical"] = json.dumps({k: v for k, v in spec.physical.items() if k != "extras"}, default=str)
        ds.attrs["physical"] = ds.attrs["physical"].replace(str(spec.physical["kw"].get("cache_dir")), "<cache>")
    return ds


#: CF flag attributes of the integration flag (values written by the kernels)
FLAG_CODES = {"ok": 0, "diverged": 1, "non_finite": 2, "event_overflow": 3}


def cf_flags(codes: dict) -> dict:
    """CF ``flag_values`` / ``flag_meanings`` (CF 1.10 section 3.5) for a
    categorical variable with the code table ``codes`` (name -> int)."""
    items = sorted(codes.items(), key=lambda kv: kv[1])
    return {"flag_values": [int(v) for _, v in items],
            "flag_meanings": " ".join(k.replace("-", "_").replace(" ", "_") for k, _ in items)}


def state_units_attrs(m) -> dict:
    """Units of a variable over the ``state`` dimension: one string when
    every state has the same, else a list (a typed attribute) in the order of
    the ``state`` coordinate, as in the coordinate ``state_units``; never one
    joined string."""
    u = list(m.state_units)
    return {"units": u[0]} if len(set(u)) == 1 else {"units": u}


def _variables(plan: SweepPlan) -> dict:
    m, md, pdims = plan.model, plan.member_dims, plan.point_dims
    su = state_units_attrs(m)
    v = {
        "strobe": (md + ("sample", "state"), "f8", np.nan, {**su, "long_name": "stroboscopic Poincare samples"}),
        "crossings": (md + ("sample", "surface", "direction"), "i2", -1,
                      {"units": "count per period", "long_name": "switching-surface crossings"}),
        "xmin": (md, "f8", np.nan, {"units": m.state_units[m.display_state], "long_name": f"min {m.state_names[m.display_state]}"}),
        "xmax": (md, "f8", np.nan, {"units": m.state_units[m.display_state], "long_name": f"max {m.state_names[m.display_state]}"}),
        "flag": (md, "i1", -1, {"units": "1", "long_name": "integration flag (0 ok, 1 diverged, 2 non-finite, "
                                "3 event overflow)", **cf_flags(FLAG_CODES)}),
        "period": (md, "i4", -1, {"units": "forcing periods", "long_name": "detected period (0: none)"}),
        "p": (md, "i4", -2, {"units": "1", "long_name": "n-p-q: p"}),
        "q": (md, "i4", -2, {"units": "1", "long_name": "n-p-q: q"}),
        "motion": (md, "i1", -2, {"units": "1", "long_name": "motion class (-2: not analysed)",
                                  "codes": json.dumps(MOTION_CODES), **cf_flags(MOTION_CODES)}),
        "attractor_id": (md, "i2", -2, {"units": "1", "long_name": "index into the point's attractor table (-1 none)"}),
        "x0": (md + ("state",), "f8", np.nan, {**su, "long_name": "initial state"}),
        "x_final": (md + ("state",), "f8", np.nan, {**su, "long_name": "final state"}),
        "side_final": (md + ("surface",), "f8", np.nan, {"units": "1", "long_name": "final side flags"}),
        "att_n": (pdims + ("attractor",), "i4", -1, {"units": "forcing periods", "long_name": "attractor period"}),
        "att_p": (pdims + ("attractor",), "i4", -2, {"units": "1", "long_name": "attractor n-p-q: p"}),
        "att_q": (pdims + ("attractor",), "i4", -2, {"units": "1", "long_name": "attractor n-p-q: q"}),
        "att_motion": (pdims + ("attractor",), "i1", -2, {"units": "1", "long_name": "attractor motion class (-2: empty slot)",
                                                          "codes": json.dumps(MOTION_CODES), **cf_flags(MOTION_CODES)}),
        "att_count": (pdims + ("attractor",), "i4", -1, {"units": "members", "long_name": "basin count"}),
        "att_state": (pdims + ("attractor", "state"), "f8", np.nan, {**su, "long_name": "attractor section point"}),
        "att_overflow": (pdims, "i4", -1, {"units": "members", "long_name": "members whose attractor did not fit"}),
    }
    if plan.spec.scheme.tangent:
        v["lle"] = (md, "f8", np.nan, {"units": "1/tau", "long_name": "largest Lyapunov exponent"})
    return v


def run_chunk(plan: SweepPlan, i: int, carry: tuple | None = None) -> dict:
    """Integrate and analyse chunk ``i``; returns arrays shaped for its region.

    carry: (x, side) of shape (nic, n_state) / (nic, n_surfaces), the final
    states of the neighbouring point in follow mode (None: the spec's start).
    """
    from .kernels.builder import compile_light
    from .kernels.ensemble import run_ensemble

    spec, m = plan.spec, plan.model
    s, a, b = plan.chunks[i]
    # the kernel compiled light or full by the whole sweep's work, not this chunk's
    light = compile_light(m, plan.n_members * spec.scheme.steps_per_period
                          * (spec.scheme.transient + spec.scheme.record))
    nic = spec.n_ic
    ics = np.asarray(spec.initial["states"], dtype=float)
    axes = spec.axis_names
    ax_vals = [spec.axes[k][a:b] if j == 0 else spec.axes[k] for j, k in enumerate(axes)]
    pshape = tuple(len(v) for v in ax_vals)
    mesh = np.meshgrid(*ax_vals, indexing="ij") if axes else []
    vals = dict(spec.params)
    phys = set(spec.physical.get("axes", ()))
    for k, g in zip(axes, mesh):
        if k not in phys:
            vals[k] = g
    for k, arr in spec.derived.items():  # [physical] preprocessing, per point
        sub = arr[a:b] if arr.shape[0] > 1 else arr
        vals[k] = np.broadcast_to(sub, pshape)
    P = m.pack(vals, pshape).reshape(-1, m.n_params)
    npts = P.shape[0]
    if not spec.follow:
        x0 = np.tile(ics, (npts, 1))
        res = run_ensemble(m, P, x0, spec.scheme, point_index=np.repeat(np.arange(npts, dtype=np.int32), nic),
                           light=light)
        res["x0"] = x0
        shape = pshape + (nic,)
    else:
        direction = spec.initial["directions"][s]
        order = range(npts) if direction == "up" else range(npts - 1, -1, -1)
        parts = [None] * npts
        x, side = (ics, None) if carry is None else carry
        for j in order:
            x, side = _restart_flagged(m, x, side, ics, P[j])
            r = run_ensemble(m, P[j:j + 1], x, spec.scheme, point_index=np.zeros(nic, np.int32), side0=side,
                             light=light)
            r["x0"] = x
            parts[j] = r
            ok = r["flag"] == 0
            # a flagged member restarts the next point from its own start
            # (marked by NaN: the same rule inside a chunk and across chunks)
            x = np.where(ok[:, None], r["x_final"], np.nan)
            side = np.where(ok[:, None], r["side_final"], np.nan) if m.n_surfaces else r["side_final"]
        res = {k: np.stack([p[k] for p in parts]) for k in parts[0]}
        shape = (1,) + pshape + (nic,)
    res = {k: v.reshape(shape + v.shape[(1 if not spec.follow else 2):]) if v.ndim >= 1 else v for k, v in res.items()}
    return _analyse(plan, res, shape)


def _restart_flagged(m, x, side, ics, p):
    """Follow mode: members whose carried state is not finite (flagged at the
    previous point) start again from their initial state, on the side the
    model gives it at this point's parameters."""
    x = np.asarray(x, dtype=float)
    bad = ~np.isfinite(x).all(axis=1)
    if side is not None:
        side = np.asarray(side, dtype=float)
        bad |= ~np.isfinite(side).all(axis=1) if side.size else False
    if not bad.any():
        return x, side
    x = np.where(bad[:, None], ics, x)
    if side is not None and m.n_surfaces:
        s0 = np.asarray(m.initial_side(tuple(ics.T), [p[k] for k in range(m.n_params)])).T
        side = np.where(bad[:, None], s0, side)
    return x, side


def _analyse(plan, res, shape):
    spec, m = plan.spec, plan.model
    an = spec.analysis
    period = detect_period(res["strobe"], an["period_tol"], an["max_period"])
    lle = res.get("lle")
    motion = classify(period, res["flag"], lle, an["lle_tol"])
    p, q = npq_counts(res["crossings"], period, m.npq_surfaces)
    pts = int(np.prod(shape[:-1]))
    nic = shape[-1]
    M, ns = spec.scheme.record, m.n_state
    mem, tab, overflow = find_attractors(res["strobe"].reshape(pts, nic, M, ns), period.reshape(pts, nic),
                                         motion.reshape(pts, nic), p.reshape(pts, nic), q.reshape(pts, nic),
                                         an["max_attractors"], tol=max(1e3 * an["period_tol"], 1e-6))
    K = an["max_attractors"]
    pshape = shape[:-1]
    cross = res["crossings"]
    if m.n_surfaces == 0:
        cross = np.zeros(cross.shape[:-2] + (1, 2), np.int16)
    out = dict(strobe=res["strobe"], crossings=cross, xmin=res["xmin"], xmax=res["xmax"], flag=res["flag"],
               period=period, p=p, q=q, motion=motion, attractor_id=mem.reshape(shape), x0=res["x0"],
               x_final=res["x_final"], side_final=res["side_final"] if m.n_surfaces else
               np.zeros(shape + (1,)),
               att_n=tab["n"].reshape(pshape + (K,)), att_p=tab["p"].reshape(pshape + (K,)),
               att_q=tab["q"].reshape(pshape + (K,)), att_motion=tab["motion"].reshape(pshape + (K,)),
               att_count=tab["count"].reshape(pshape + (K,)), att_state=tab["state"].reshape(pshape + (K, ns)),
               att_overflow=overflow.reshape(pshape))
    if lle is not None:
        out["lle"] = lle
    _blank_flagged(out, m)
    return out


def _blank_flagged(out, m):
    """Members whose integration was flagged (diverged, non-finite, event
    overflow) keep their flag but no derived value: NaN for the final state,
    side flags, extrema, samples and LLE, -1 (no count) for crossings."""
    bad = np.asarray(out["flag"]) != 0
    if not bad.any():
        return
    for k in ("strobe", "x_final", "side_final", "xmin", "xmax", "lle"):
        if k in out:
            v = np.array(out[k], dtype=float)
            v[bad] = np.nan
            out[k] = v
    c = np.array(out["crossings"])
    c[bad] = -1
    out["crossings"] = c


def carry_from_archive(arc: Archive, plan: SweepPlan, i: int):
    """The seed of chunk ``i`` in follow mode read from the archive: the final
    states ``(x, side)`` at the edge point of its predecessor chunk (None when
    it has none)."""
    j = plan.predecessor(i)
    if j is None:
        return None
    s, a, b = plan.chunks[j]
    d = plan.spec.initial["directions"][s]
    edge = b - 1 if d == "up" else a
    x = np.asarray(arc.group["x_final"][s, edge])
    side = np.asarray(arc.group["side_final"][s, edge])
    return x, side[:, : plan.model.n_surfaces]


def edge_carry(res, plan: SweepPlan, i: int):
    """The seed chunk ``i``'s result ``res`` (from :func:`run_chunk`) hands to
    its successor in follow mode: the final states ``(x, side)`` at its edge
    point along the follow direction."""
    s, a, b = plan.chunks[i]
    d = plan.spec.initial["directions"][s]
    k = -1 if d == "up" else 0
    return res["x_final"][0, k], res["side_final"][0, k][:, : plan.model.n_surfaces]


def create_archive(plan: SweepPlan, path) -> Archive:
    spec = plan.spec
    m = plan.model
    units = {k: spec.axis_unit(k) for k in spec.axes}
    now = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    conv = dict(Conventions="CF-1.10", date_created=now, source=f"gearti {__version__}",
                history=f"{now} gearti {__version__}: created from spec {spec.name} (spec_hash {spec.hash})")
    attrs = dict(provenance(spec.text), **conv, title=f"gearti sweep {spec.name}", model=m.name, model_source=m.source,
                 spec_hash=spec.hash, description=spec.description, axes=json.dumps(spec.axis_names),
                 units=json.dumps(units), scheme=json.dumps(spec.scheme.to_dict()),
                 analysis=json.dumps(spec.analysis), initial_mode=spec.initial["mode"],
                 writers=json.dumps([numeric_versions()]), accuracy_warning=spec.accuracy_warning)
    chunks = {d: 1 for d in plan.point_dims}
    if spec.axes:
        chunks[spec.axis_names[0]] = plan.chunk_len
        for k in spec.axis_names[1:]:
            chunks[k] = len(spec.axes[k])
    return Archive.create(path, _coords(plan), _variables(plan), len(plan.chunks), attrs, chunks)


def _say(msg):
    print(f"gearti: {msg}", file=sys.stderr)


def open_or_create(plan: SweepPlan, path, allow_version_change: bool = False, log=_say) -> Archive:
    """The archive to write: a new one, or an existing one made by the same
    spec and software (resumed; its recorded chunks are verified and the
    damaged ones withdrawn, to be recomputed). Refuses anything else at
    ``path`` (:func:`gearti.store.check_output`). The caller holds the lock."""
    if path is None:
        import zarr

        return create_archive(plan, zarr.storage.MemoryStore())
    kind = check_output(path)
    if kind != "gearti":
        return create_archive(plan, path)
    arc = Archive.open(path)
    h = arc.attrs.get("spec_hash")
    if h != plan.spec.hash:
        raise ArchiveMismatchError(
            f"archive {path} was made from a different spec (hash {h}, this spec {plan.spec.hash}); "
            "choose another output path or delete it")
    try:
        writers = json.loads(arc.attrs.get("writers", "[]"))
    except (TypeError, ValueError):
        writers = []
    now = numeric_versions()
    last = writers[-1] if writers and isinstance(writers[-1], dict) else {}
    if last != now:
        diff = ", ".join(f"{k} {last.get(k, '?')} -> {now[k]}" for k in now if last.get(k) != now[k])
        if not allow_version_change:
            raise ArchiveMismatchError(
                f"archive {path} was written by other software or code ({diff}); resuming would mix their results: "
                "pass --allow-version-change to resume anyway (recorded in the archive's writers), or "
                "choose another output path")
        arc.group.attrs["writers"] = json.dumps(writers + [now])
        log(f"resuming {path} with changed software ({diff}); recorded in its 'writers' attribute")
    rep = arc.verify([plan.region(i) for i in range(len(plan.chunks))])
    if not rep.static_ok:
        raise ArchiveMismatchError(f"archive {path}: {rep.summary()}; choose another output path")
    if rep.damaged:
        log(f"archive {path}: {rep.summary()}; recomputing them")
        arc.mark_undone(list(rep.damaged))
    elif arc.complete and not rep.content_ok:
        log(f"archive {path}: content hash does not match its chunks; recomputing it")
        arc.mark_undone([])
        arc.group.attrs["complete"] = False
    return arc


@contextlib.contextmanager
def writing(path):
    """Hold the archive's lock (directory archives) while writing it, and
    remove the folders made for it if it was never created."""
    if path is None or not isinstance(path, (str, Path)) or "://" in str(path):
        yield
        return
    p = Path(path).absolute()
    made = []
    q = p.parent
    while not q.exists():
        made.append(q)
        q = q.parent
    try:
        with ArchiveLock(p):
            yield
    finally:
        if not p.exists():
            for d in made:  # innermost first
                try:
                    d.rmdir()
                except OSError:
                    break


# ---------------------------------------------------------------------------
# executors: where the chunks of a sweep run
# ---------------------------------------------------------------------------
@runtime_checkable
class Executor(Protocol):
    """Runs (or resumes) a sweep's missing chunks into an archive and returns
    its Dataset (None when stopped early by ``stop_after``).

    An executor is built from the public pieces of this module:
    :func:`plan_sweep`, :func:`run_chunk` (the unit of work, a pure function
    of the plan, the chunk index and its follow-mode seed), :func:`writing`
    (the archive's lock), :func:`open_or_create` (create or resume),
    :func:`carry_from_archive` / :func:`edge_carry` (follow-mode seeds), and
    the :class:`~gearti.store.Archive` it returns (``write_chunk``,
    ``finalize``). Every executor writes the same archive for the same spec.
    Registered by name in :data:`EXECUTORS`.
    """

    name: str

    def run(self, spec: Spec, archive, *, progress: bool = True, stop_after: int | None = None,
            allow_version_change: bool = False) -> xr.Dataset | None:
        ...


class InProcessExecutor:
    """The chunks one after the other in this process (follow mode: each
    direction in order, the seed handed on in memory)."""

    name = "inprocess"

    def run(self, spec: Spec, archive, *, progress: bool = True, stop_after: int | None = None,
            allow_version_change: bool = False) -> xr.Dataset | None:
        plan = plan_sweep(spec)
        if archive is not None:
            check_output(archive)  # before any folder or lock is made
        with writing(archive):
            arc = open_or_create(plan, archive, allow_version_change)
            done = arc.done()
            todo = [i for i in plan.order() if not done[i]]
            bar = None
            if progress:
                from tqdm.auto import tqdm

                bar = tqdm(total=plan.n_members, unit="member", unit_scale=True, desc=f"gearti {spec.name}",
                           # off when stderr is not a TTY (CI, pipes); a notebook shows its widget bar
                           disable=None if "ipykernel" not in sys.modules else False,
                           initial=sum(plan.members_in(i) for i in range(len(plan.chunks)) if done[i]),
                           smoothing=0.1)
            carry = {}
            ran = 0
            try:
                for i in todo:
                    if stop_after is not None and ran >= stop_after:
                        return None
                    c = None
                    if spec.follow:
                        j = plan.predecessor(i)
                        c = carry.get(j) if j in carry else carry_from_archive(arc, plan, i)
                    res = run_chunk(plan, i, c)
                    if spec.follow:
                        carry[i] = edge_carry(res, plan, i)
                    arc.write_chunk(i, plan.region(i), res)
                    ran += 1
                    if bar is not None:
                        bar.update(plan.members_in(i))
            finally:
                if bar is not None:
                    bar.close()
            arc.finalize()
        return open_archive(arc.path)


#: executor name (``[output] executor``) -> "module:class"; the module is
#: imported only when the executor is asked for, so this module never
#: imports an executor's dependencies (dask) itself
EXECUTORS: dict[str, str] = {
    "inprocess": "gearti.sweep:InProcessExecutor",
    "dask": "gearti.distributed:DaskExecutor",
}


def get_executor(name: str, **options) -> Executor:
    """The executor registered as ``name`` in :data:`EXECUTORS`, built with
    ``options`` (e.g. ``scheduler=`` for dask)."""
    import importlib

    if name not in EXECUTORS:
        raise ValueError(f"output.executor = {name!r:.40}; valid: {', '.join(map(repr, EXECUTORS))}")
    module, _, attr = EXECUTORS[name].partition(":")
    return getattr(importlib.import_module(module), attr)(**options)


def run_sweep(spec: Spec, archive=None, progress: bool = True, stop_after: int | None = None,
              allow_version_change: bool = False, scheduler: str | None = None) -> xr.Dataset | None:
    """Run (or resume) a sweep and return its Dataset.

    archive: output path (a directory store); None keeps it in memory.
    stop_after: test hook, stop after this many chunks of this call (the
    archive is then left incomplete, as after an interruption); returns None.
    allow_version_change: resume an archive written by other versions of
    gearti or its numeric dependencies (recorded in its ``writers``).
    The spec's ``[output] executor`` picks the executor (:func:`get_executor`):
    in-process by default; ``"dask"`` (or a ``scheduler`` address, which only
    the caller can give) runs on dask.distributed
    (:func:`gearti.distributed.run_sweep_dask`).
    """
    from .kernels import arch_name
    from .kernels.builder import compile_mode

    arch_name(), compile_mode()  # $GEARTI_ARCH and $GEARTI_COMPILE checked before any archive is made
    name = "dask" if scheduler else spec.output.get("executor", "inprocess")
    ex = get_executor(name, **({"scheduler": scheduler} if scheduler else {}))
    return ex.run(spec, archive, progress=progress, stop_after=stop_after,
                  allow_version_change=allow_version_change)


# old private names of the carry helpers
_carry_from_archive, _edge_carry = carry_from_archive, edge_carry
