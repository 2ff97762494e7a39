"""Sweep specifications: TOML files in ``sweeps/``, validated before any work.

A spec describes a grid of model parameters times initial conditions::

    [sweep]
    model = "spur000"
    description = "..."

    [params]                 # fixed parameter values (others: model defaults)
    D = 0.2
    kappa = 0.1

    [axes.w]                 # one table per swept parameter; several = a grid
    linspace = [0.1, 2.1, 201]    # or logspace = [lo, hi, n] or values = [...]

    [initial]
    mode = "grid"            # "grid", "random" or "follow"
    X = [-1.0, 1.0, 3]       # grid: [lo, hi, n] per state
    V = [-1.0, 1.0, 3]
    # random: n = 64, seed = 0, box = { X = [-1, 1], V = [-1, 1] }
    # follow: start = [[0.3, 0.0], ...], directions = ["up", "down"]

    [integration]            # gearti.integrate.Scheme fields
    steps_per_period = 128
    transient = 200
    record = 32
    lle = true

    [analysis]
    period_tol = 1e-6
    max_period = 16
    lle_tol = 2e-3
    max_attractors = 8

    [output]
    chunk = 8                # values of the first axis per chunk
    max_memory_gb = 4.0
    # executor = "dask"      # "inprocess" (default) or "dask" (gearti.distributed)
    # workers = 8            # dask: a local cluster of 8 processes, or
    # scheduler = "tcp://host:8786"   # an existing scheduler

Every error is a :class:`SpecError` naming the field and its valid range.
``reduce(spec, n)`` shrinks every axis to at most ``n`` values and the
initial conditions to at most ``n`` per state (random: ``n**2`` members),
the documented option that runs every shipped spec quickly in the tests.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .integrate import Scheme
from .models import ParameterError, get_model, list_models

__all__ = ["SpecError", "Spec", "load_spec", "parse_spec", "reduce_spec"]


class SpecError(ValueError):
    """An invalid sweep specification; the message names the field."""


_TOP = {"sweep", "params", "axes", "initial", "integration", "analysis", "output", "physical"}
# [physical]: preprocessing from a gear, lubricant and operating point (gearti.physics)
_PHYSICAL = {"gear", "lubricant", "operating", "backlash_um", "error_um", "xi", "b_c_um", "film", "condition",
             "n_phase", "nodes", "order", "T1", "n1", "eta0", "alpha_pv", "sigma1", "sigma2", "cache_dir"}
# physical axes and their units / valid ranges
PHYSICAL_AXES = {"n1": ("rpm", 1.0, 1e5), "T1": ("N m", 1e-3, 1e5), "eta0": ("Pa s", 1e-4, 10.0),
                 "alpha_pv": ("1/Pa", 1e-10, 1e-7), "sigma1": ("m", 0.0, 1e-5), "sigma2": ("m", 0.0, 1e-5),
                 "backlash_um": ("um", 0.0, 1e4), "error_um": ("um", 0.0, 1e4)}
_SWEEP = {"model", "description", "name"}
_INITIAL = {"mode", "n", "seed", "box", "start", "directions"}
_INTEG = {"steps_per_period", "transient", "record", "locate", "lle", "max_events", "diverge_at"}
_ANALYSIS = {"period_tol", "max_period", "lle_tol", "max_attractors"}
_OUTPUT = {"chunk", "max_memory_gb", "executor", "workers", "scheduler"}
_EXECUTORS = ("inprocess", "dask")
_AXIS = {"linspace", "logspace", "values"}


def _unknown(keys, allowed, where):
    bad = sorted(set(keys) - set(allowed))
    if bad:
        raise SpecError(f"{where}: unknown key {bad[0]!r}; allowed keys: {', '.join(sorted(allowed))}")


def _num(v, where, lo=-math.inf, hi=math.inf, integer=False, lo_open=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SpecError(f"{where} = {v!r} must be a number")
    if not math.isfinite(v):
        raise SpecError(f"{where} = {v!r} must be finite")
    if integer and int(v) != v:
        raise SpecError(f"{where} = {v!r} must be an integer")
    if (v <= lo if lo_open else v < lo) or v > hi:
        lb = "(" if lo_open else "["
        raise SpecError(f"{where} = {v!r} is outside its valid range {lb}{lo:g}, {hi:g}]")
    return int(v) if integer else float(v)


@dataclass
class Spec:
    """A validated sweep specification (see the module docstring)."""

    model: str
    text: str
    params: dict[str, float]
    axes: dict[str, np.ndarray]
    initial: dict[str, Any]
    scheme: Scheme
    analysis: dict[str, Any]
    output: dict[str, Any]
    description: str = ""
    name: str = "sweep"
    raw: dict = field(default_factory=dict, repr=False)
    # [physical] preprocessing: model parameter -> array over the axes grid
    # (size 1 along non-physical axes), and the physical axis names
    derived: dict = field(default_factory=dict, repr=False)
    physical: dict = field(default_factory=dict, repr=False)

    def axis_unit(self, k):
        if k in self.physical.get("axes", ()):
            return PHYSICAL_AXES[k][0]
        return self.model_obj.param(k).unit

    def axis_doc(self, k):
        if k in self.physical.get("axes", ()):
            return f"physical axis {k} (preprocessed per value by gearti.physics)"
        return self.model_obj.param(k).doc

    @property
    def model_obj(self):
        return get_model(self.model)

    @property
    def axis_names(self) -> list[str]:
        return list(self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values())

    @property
    def n_points(self) -> int:
        return int(np.prod(self.shape)) if self.axes else 1

    @property
    def follow(self) -> bool:
        return self.initial["mode"] == "follow"

    @property
    def n_ic(self) -> int:
        return len(self.initial["states"])

    @property
    def hash(self) -> str:
        """Hash of the canonical content (not of comments or layout)."""
        canon = repr((self.model, sorted(self.params.items()), [(k, v.tolist()) for k, v in self.axes.items()],
                      self.initial["mode"], np.asarray(self.initial["states"]).tolist(),
                      self.initial.get("directions"), sorted(self.scheme.to_dict().items()),
                      sorted(self.analysis.items()), self.output["chunk"],
                      json.dumps(self.raw.get("physical", {}), sort_keys=True)))
        return hashlib.sha256(canon.encode()).hexdigest()[:16]


def load_spec(path: str | Path, reduce: int | None = None) -> Spec:
    path = Path(path)
    if not path.exists():
        raise SpecError(f"spec file {str(path)!r} does not exist")
    text = path.read_text()
    spec = parse_spec(text, name=path.stem)
    return reduce_spec(spec, reduce) if reduce else spec


def parse_spec(text: str, name: str = "sweep") -> Spec:
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"spec is not valid TOML: {e}") from None
    _unknown(raw, _TOP, "spec")
    sw = raw.get("sweep", {})
    _unknown(sw, _SWEEP, "sweep")
    if "model" not in sw:
        raise SpecError(f"sweep.model is required; registered models: {', '.join(list_models())}")
    if sw["model"] not in list_models():
        raise SpecError(f"sweep.model = {sw['model']!r} is not registered; registered models: {', '.join(list_models())}")
    model = get_model(sw["model"])

    params = {}
    for k, v in raw.get("params", {}).items():
        where = f"params.{k}"
        try:
            p = model.param(k)
        except ParameterError as e:
            raise SpecError(f"{where}: {e}") from None
        v = _num(v, where)
        try:
            p.check(v, "params.")
        except ParameterError as e:
            raise SpecError(str(e)) from None
        params[model.canonical(k)] = v

    axes: dict[str, np.ndarray] = {}
    phys_axes = []
    for k, ax in raw.get("axes", {}).items():
        where = f"axes.{k}"
        if k in PHYSICAL_AXES and "physical" in raw:
            phys_axes.append(k)
            p = None
        else:
            try:
                p = model.param(k)
            except ParameterError as e:
                hint = f" (physical axes need a [physical] table: {', '.join(PHYSICAL_AXES)})" \
                    if k in PHYSICAL_AXES else ""
                raise SpecError(f"{where}: {e}{hint}") from None
        if not isinstance(ax, dict):
            raise SpecError(f"{where} must be a table with one of: linspace, logspace, values")
        _unknown(ax, _AXIS, where)
        if len(ax) != 1:
            raise SpecError(f"{where} needs exactly one of linspace, logspace, values")
        kind, arg = next(iter(ax.items()))
        if kind in ("linspace", "logspace"):
            if not (isinstance(arg, list) and len(arg) == 3):
                raise SpecError(f"{where}.{kind} must be [start, stop, count]")
            a = _num(arg[0], f"{where}.{kind}[0]")
            b = _num(arg[1], f"{where}.{kind}[1]")
            n = _num(arg[2], f"{where}.{kind}[2] (count)", 1, 10**8, integer=True)
            if kind == "logspace":
                if a <= 0 or b <= 0:
                    raise SpecError(f"{where}.logspace bounds must be > 0 (got {a:g}, {b:g})")
                vals = np.geomspace(a, b, n)
            else:
                vals = np.linspace(a, b, n)
        else:
            if not isinstance(arg, list):
                raise SpecError(f"{where}.values must be a list of numbers")
            vals = np.array([_num(v, f"{where}.values[{i}]") for i, v in enumerate(arg)], dtype=float)
        if vals.size == 0:
            raise SpecError(f"{where} is empty; an axis needs at least 1 value")
        if p is None:
            unit, lo, hi = PHYSICAL_AXES[k]
            bad = vals[(vals < lo) | (vals > hi)]
            if bad.size:
                raise SpecError(f"axes.{k} = {bad[0]:g} is outside its valid range [{lo:g}, {hi:g}] ({unit})")
        else:
            try:
                p.check(vals, "axes.")
            except ParameterError as e:
                raise SpecError(str(e)) from None
        cname = model.canonical(k) if p is not None else k
        if cname in params:
            raise SpecError(f"{where}: parameter {cname!r} is both fixed in [params] and swept")
        if cname in axes:
            raise SpecError(f"{where}: parameter {cname!r} appears twice in [axes]")
        axes[cname] = vals.astype(float)

    initial = _parse_initial(raw.get("initial", {}), model, axes)

    it = dict(raw.get("integration", {}))
    _unknown(it, _INTEG, "integration")
    lle = it.pop("lle", True)
    if not isinstance(lle, bool):
        raise SpecError(f"integration.lle = {lle!r} must be true or false")
    kw = {}
    for key, (lo, hi) in dict(steps_per_period=(8, 100000), transient=(0, 10**7), record=(1, 100000),
                               max_events=(1, 64)).items():
        if key in it:
            kw[key] = _num(it[key], f"integration.{key}", lo, hi, integer=True)
    if "locate" in it:
        if not isinstance(it["locate"], bool):
            raise SpecError("integration.locate must be true or false")
        kw["locate"] = it["locate"]
    if "diverge_at" in it:
        kw["diverge_at"] = _num(it["diverge_at"], "integration.diverge_at", 0, 1e300, lo_open=True)
    scheme = Scheme(tangent=1 if lle else 0, **kw)

    an = dict(raw.get("analysis", {}))
    _unknown(an, _ANALYSIS, "analysis")
    analysis = dict(
        period_tol=_num(an.get("period_tol", 1e-6), "analysis.period_tol", 0, 1, lo_open=True),
        max_period=_num(an.get("max_period", 16), "analysis.max_period", 1, 10**4, integer=True),
        lle_tol=_num(an.get("lle_tol", 2e-3), "analysis.lle_tol", 0, 10, lo_open=True),
        max_attractors=_num(an.get("max_attractors", 8), "analysis.max_attractors", 1, 256, integer=True),
    )
    if analysis["max_period"] * 2 > scheme.record:
        raise SpecError(f"analysis.max_period = {analysis['max_period']} needs integration.record >= "
                        f"{2 * analysis['max_period']} (two full periods); got record = {scheme.record}")

    out = dict(raw.get("output", {}))
    _unknown(out, _OUTPUT, "output")
    first_len = len(next(iter(axes.values()))) if axes else 1
    output = dict(
        chunk=_num(out.get("chunk", max(1, min(first_len, 16))), "output.chunk", 1, 10**8, integer=True),
        max_memory_gb=_num(out.get("max_memory_gb", 4.0), "output.max_memory_gb", 0, 1e6, lo_open=True),
    )
    output.update(_parse_executor(out))
    spec = Spec(model=model.name, text=text, params=params, axes=axes, initial=initial, scheme=scheme,
                analysis=analysis, output=output, description=sw.get("description", ""),
                name=sw.get("name", name), raw=raw)
    _check_size(spec)
    if "physical" in raw:
        spec.physical = _check_physical(spec, raw["physical"], phys_axes)
    return spec


def _check_physical(spec: Spec, ph: dict, phys_axes: list) -> dict:
    """Validate [physical] (cheap, at parse time); the preprocessing itself
    runs in :func:`prepare_physical` once the axes are final."""
    from .physics import geometry as G
    from .physics.mapping import SPUR000_PARAMS

    _unknown(ph, _PHYSICAL, "physical")
    if spec.model != "spur000":
        raise SpecError(f"physical: preprocessing maps to the spur000 model only (sweep.model = {spec.model!r})")
    presets = {"seed000_table3": (G.seed000_table3, G.seed000_lubricant, G.seed000_operating),
               "seed003_table1": (G.seed003_table1, G.seed003_lubricant, G.seed003_operating)}
    gname = ph.get("gear", "seed000_table3")
    if gname not in presets:
        raise SpecError(f"physical.gear = {gname!r}; valid presets: {', '.join(presets)}")
    mk_gear, mk_lub, mk_op = presets[gname]
    lname = ph.get("lubricant", gname)
    if lname not in presets:
        raise SpecError(f"physical.lubricant = {lname!r}; valid presets: {', '.join(presets)}")
    lub_kw = {k: _num(ph[k], f"physical.{k}") for k in ("eta0", "alpha_pv", "sigma1", "sigma2") if k in ph}
    op_kw = {k: _num(ph[k], f"physical.{k}") for k in ("T1", "n1") if k in ph}
    kw = dict(backlash_um=_num(ph.get("backlash_um", 0.4), "physical.backlash_um", 0, 1e4),
              error_um=_num(ph.get("error_um", 0.2), "physical.error_um", 0, 1e4),
              xi=_num(ph.get("xi", spec.params.get("xi", 0.05)), "physical.xi", 0, 1),
              b_c=_num(ph.get("b_c_um", 1.0), "physical.b_c_um", 0, 1e6, lo_open=True) * 1e-6,
              film=ph.get("film", "global"), condition=ph.get("condition", "lubricated"),
              n_phase=_num(ph.get("n_phase", 64), "physical.n_phase", 8, 4096, integer=True),
              N=_num(ph.get("nodes", 600), "physical.nodes", 50, 5000, integer=True),
              order=_num(ph.get("order", 8), "physical.order", 1, 8, integer=True),
              cache_dir=ph.get("cache_dir"))
    clash = sorted((set(spec.params) | set(spec.axes)) & set(SPUR000_PARAMS) - {"xi"})
    if clash:
        raise SpecError(f"params/axes: {clash[0]!r} is set by [physical] preprocessing; remove it")
    try:
        mk_gear(), presets[lname][1](**lub_kw), mk_op(**op_kw)
    except ValueError as e:
        raise SpecError(f"physical: {e}") from None
    if kw["cache_dir"] is None:
        import os

        kw["cache_dir"] = os.environ.get("GEARTI_CACHE", os.path.join(os.path.expanduser("~"), ".cache", "gearti"))
    return dict(axes=phys_axes, gear=gname, lubricant=lname, lub_kw=lub_kw, op_kw=op_kw, kw=kw)


def prepare_physical(spec: Spec) -> None:
    """Run the preprocessing (cached on disk) for every combination of the
    physical axes and store the derived model parameters on the spec
    (``spec.derived``). Idempotent; a no-op without [physical]."""
    import dataclasses
    import itertools

    from .physics import geometry as G
    from .physics.mapping import SPUR000_PARAMS, to_spur000

    if not spec.physical or spec.derived:
        return
    ph = spec.physical
    presets = {"seed000_table3": (G.seed000_table3, G.seed000_lubricant, G.seed000_operating),
               "seed003_table1": (G.seed003_table1, G.seed003_lubricant, G.seed003_operating)}
    gear = presets[ph["gear"]][0]()
    lub0 = presets[ph["lubricant"]][1](**ph["lub_kw"])
    op0 = presets[ph["gear"]][2](**ph["op_kw"])
    kw, phys_axes = ph["kw"], ph["axes"]
    names = spec.axis_names
    grids = [spec.axes[k] if k in phys_axes else [None] for k in names]
    shape = tuple(len(g) for g in grids)
    derived = {k: np.zeros(shape) for k in SPUR000_PARAMS}
    extras = {k: np.zeros(shape) for k in ("k_av", "omega_n", "m_e", "k_ha_over_k_av")}
    for idx in itertools.product(*[range(n) for n in shape]):
        lub, op, kk = lub0, op0, dict(kw)
        for k, i in zip(names, idx):
            v = grids[names.index(k)][i]
            if v is None:
                continue
            if k in ("n1", "T1"):
                op = dataclasses.replace(op, **{k: float(v)})
            elif k in ("eta0", "alpha_pv", "sigma1", "sigma2"):
                lub = dataclasses.replace(lub, **{k: float(v)})
            else:
                kk[k] = float(v)
        try:
            d = to_spur000(gear, lub, op, **kk)
        except ValueError as e:
            raise SpecError(f"physical preprocessing failed at {dict(zip(names, idx))}: {e}") from None
        for k in SPUR000_PARAMS:
            derived[k][idx] = d[k]
        for k in extras:
            extras[k][idx] = d[k]
    m = spec.model_obj
    for k, arr in derived.items():
        try:
            m.param(k).check(arr, "physical -> ")
        except ParameterError as e:
            raise SpecError(f"{e}; adjust physical.b_c_um or the axes") from None
    spec.derived = derived
    spec.physical["extras"] = extras


def _parse_executor(out):
    """output.executor / workers / scheduler (not part of the spec hash: where
    a sweep runs does not change its archive)."""
    ex = out.get("executor", "dask" if ("workers" in out or "scheduler" in out) else "inprocess")
    if ex not in _EXECUTORS:
        raise SpecError(f"output.executor = {ex!r}; valid: {', '.join(map(repr, _EXECUTORS))}")
    workers = out.get("workers")
    if workers is not None:
        workers = _num(workers, "output.workers", 1, 10**5, integer=True)
    sched = out.get("scheduler")
    if sched is not None and not (isinstance(sched, str) and "://" in sched):
        raise SpecError(f"output.scheduler = {sched!r} must be a scheduler address like 'tcp://host:8786'")
    if ex == "inprocess" and (workers is not None or sched is not None):
        raise SpecError("output.workers / output.scheduler need output.executor = 'dask' (got 'inprocess')")
    if workers is not None and sched is not None:
        raise SpecError("output.workers and output.scheduler exclude each other: workers starts a local "
                        "cluster, scheduler connects to an existing one")
    return dict(executor=ex, workers=workers, scheduler=sched)


def _parse_initial(ini, model, axes):
    ini = dict(ini)
    mode = ini.pop("mode", "grid")
    states = list(model.state_names)
    allowed = _INITIAL | set(states)
    _unknown(ini, allowed, "initial")
    if mode == "grid":
        grids = []
        for s in states:
            spec = ini.get(s, [0.0, 0.0, 1])
            if not (isinstance(spec, list) and len(spec) == 3):
                raise SpecError(f"initial.{s} must be [lo, hi, n] in grid mode")
            lo = _num(spec[0], f"initial.{s}[0]")
            hi = _num(spec[1], f"initial.{s}[1]")
            n = _num(spec[2], f"initial.{s}[2] (count)", 1, 10**6, integer=True)
            grids.append(np.linspace(lo, hi, n))
        mesh = np.meshgrid(*grids, indexing="ij")
        st = np.stack([m.ravel() for m in mesh], axis=-1)
        return dict(mode="grid", states=st, grid=[g.tolist() for g in grids])
    if mode == "random":
        n = _num(ini.get("n", 16), "initial.n", 1, 10**8, integer=True)
        seed = _num(ini.get("seed", 0), "initial.seed", 0, 2**32 - 1, integer=True)
        box = ini.get("box", {})
        if not isinstance(box, dict):
            raise SpecError("initial.box must be a table of state = [lo, hi]")
        _unknown(box, states, "initial.box")
        lohi = []
        for s in states:
            b = box.get(s, [0.0, 0.0])
            if not (isinstance(b, list) and len(b) == 2):
                raise SpecError(f"initial.box.{s} must be [lo, hi]")
            lo, hi = _num(b[0], f"initial.box.{s}[0]"), _num(b[1], f"initial.box.{s}[1]")
            if hi < lo:
                raise SpecError(f"initial.box.{s}: hi ({hi:g}) < lo ({lo:g})")
            lohi.append((lo, hi))
        rng = np.random.default_rng(seed)
        st = np.stack([rng.uniform(lo, hi, n) for lo, hi in lohi], axis=-1)
        return dict(mode="random", states=st, seed=seed, box={s: list(b) for s, b in zip(states, lohi)})
    if mode == "follow":
        if len(axes) != 1:
            raise SpecError(f"initial.mode = 'follow' needs exactly one axis (got {len(axes)})")
        start = ini.get("start", [[0.0] * len(states)])
        if not (isinstance(start, list) and start and all(isinstance(r, list) and len(r) == len(states) for r in start)):
            raise SpecError(f"initial.start must be a non-empty list of states [{', '.join(states)}]")
        st = np.array([[_num(v, f"initial.start[{i}][{j}]") for j, v in enumerate(r)] for i, r in enumerate(start)])
        dirs = ini.get("directions", ["up", "down"])
        if not (isinstance(dirs, list) and dirs and set(dirs) <= {"up", "down"} and len(set(dirs)) == len(dirs)):
            raise SpecError("initial.directions must be a list drawn from ['up', 'down']")
        return dict(mode="follow", states=st, directions=list(dirs))
    raise SpecError(f"initial.mode = {mode!r}; valid: 'grid', 'random', 'follow'")


def _check_size(spec: Spec) -> None:
    """Refuse a grid whose arrays would not fit in memory."""
    m = spec.model_obj
    nsweep = len(spec.initial.get("directions", [None])) if spec.follow else 1
    members = spec.n_points * spec.n_ic * nsweep
    per_member = 8 * spec.scheme.record * m.n_state + 2 * spec.scheme.record * max(m.n_surfaces, 1) * 2 + 8 * 12
    gb = members * per_member / 1e9
    if gb > spec.output["max_memory_gb"]:
        raise SpecError(
            f"grid too large: {members:,} members need about {gb:.1f} GB of results; output.max_memory_gb = "
            f"{spec.output['max_memory_gb']:g} (valid range (0, 1e6]); reduce the axes, the initial conditions "
            f"or integration.record, or raise output.max_memory_gb")
    chunk_members = min(spec.output["chunk"], spec.shape[0] if spec.axes else 1) * members // max(
        spec.shape[0] if spec.axes else 1, 1)
    if chunk_members * per_member / 1e9 > spec.output["max_memory_gb"]:
        raise SpecError("output.chunk too large for output.max_memory_gb")


def reduce_spec(spec: Spec, n: int) -> Spec:
    """The documented shrink option: every axis to at most ``n`` values (same
    bounds), grid initial conditions to at most ``n`` per state, random to
    at most ``n*n`` members, follow starts to at most ``n``."""
    if n < 1:
        raise SpecError(f"reduce = {n} must be >= 1")
    s = copy.deepcopy(spec)
    for k, v in s.axes.items():
        if len(v) > n:
            idx = np.unique(np.round(np.linspace(0, len(v) - 1, n)).astype(int))
            s.axes[k] = v[idx]
    ini = s.initial
    if ini["mode"] == "grid":
        grids = [np.asarray(g) for g in ini["grid"]]
        grids = [g[np.unique(np.round(np.linspace(0, len(g) - 1, min(n, len(g)))).astype(int))] for g in grids]
        mesh = np.meshgrid(*grids, indexing="ij")
        ini["states"] = np.stack([m.ravel() for m in mesh], axis=-1)
        ini["grid"] = [g.tolist() for g in grids]
    elif ini["mode"] == "random":
        ini["states"] = ini["states"][: n * n]
    else:
        ini["states"] = ini["states"][:n]
    s.output["chunk"] = min(s.output["chunk"], max(1, n // 2))
    s.name = f"{spec.name}-reduced{n}"
    s.text = spec.text + f"\n# reduced with reduce={n}\n"
    return s
