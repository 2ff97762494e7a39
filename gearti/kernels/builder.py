"""One kernel builder: the ``ti.func`` pieces every gearti kernel is composed of.

:func:`pieces` builds, once per (model, tangent columns, max_events, mode),
the model-dependent functions that the ensemble, lane and basin kernels
(:mod:`gearti.kernels.ensemble`, :mod:`~gearti.kernels.lanes`,
:mod:`~gearti.kernels.basins`) share:

* ``frhs`` / ``fjvp``: the model's right-hand side and tangent map (the
  tangent is the model's own ``jvp`` or the one derived from ``rhs`` by dual
  numbers, :func:`gearti.ops.derived_jvp`);
* ``row`` and ``terms_in_step``: the terms from the half-step table, and at
  any time inside step ``j`` by a 6-point Lagrange interpolant of the table
  (no ``cos``/``sin``; error ~ (pi k / N)^6 / 720 of harmonic k), used when
  :func:`use_direct_terms` measures its error below ``INTERP_TOL`` for the
  run's parameters (seed 000 at N >= 64: 2e-11; seed 003's 16 friction
  harmonics need N >= 256), else the model's ``terms`` (also when the model
  declares ``term_interpolation = "direct"``);
* ``rk4``: one RK4 step (first stage given: first-same-as-last) with the
  tangent columns; for models with at least ``STAGE_LOOP_STATES`` states the
  smooth step's stages run in a runtime loop (``rk4_looped``: the model's
  right-hand side and tangent inlined once, not three and four times;
  bearing004's kernel compiles in 4 s instead of 16 s, runs within 5 %), in
  the smooth step and the crossing path's sub-steps alike;
* ``affine_step``: the same RK4 step for a model whose right-hand side is
  affine in the state on each side of its surfaces (``affine_state``): one
  matrix-vector product with the step's map from a table
  (:func:`affine_tables`, see "Piecewise-affine models" below);
* ``hull_fails``: the Bezier-hull no-crossing test of a step;
* ``first_negative``: the earliest root of a Hermite cubic in (0, 1]
  (interior-extremum candidates, then Newton from regula falsi);
* ``cross_apply``: a crossing: ``on_cross`` reset, side flip, counts, and the
  saltation of the tangent columns;
* ``crossing_path``: a step that the hull test could not clear, as one loop
  with one sub-step per iteration (so the model is inlined once, not once
  per use): the root of the step's Hermite cubic, Newton on the true
  sub-step from there, the crossing, the remainder, up to ``max_events``
  times;
* ``step_member``: a fast step plus, when needed, the crossing path;
* deferred tangents (more than ``TANGENT_UNROLL`` columns: full tangent
  matrices, continuation's monodromies): in the crossing path the sub-steps
  move the state only (``rk4_stages``, which also keeps the stage states),
  and the columns follow a sub-step only once it is accepted
  (``tangent_along``, column by column): the sub-step that ends on the
  surface, and the last remainder. The Newton iterates then cost no tangent
  work and the loop carries one tangent matrix instead of two. From
  ``DEFER_SMOOTH_STATES`` states the smooth step's columns follow it too,
  after its hull test (``affine_state`` / ``affine_tangent`` for step maps).
  planetary001p, 16 x 16: a fifth less code to compile, a third less run
  time at 15 crossings per member-period (docs/engine.md);
* ``health``: the non-finite / diverged flag.

Cost of a crossing. The terms inside the step come from the table (no
trigonometric calls), the trial step is the fast path's, the cubic's root
is found by safeguarded Newton, and a Newton update on the true sub-step
below ``NEWTON_EXTRAP`` of the step is applied to first order,
``x(s + ds) = x(s) + ds f(x(s))`` (neglected: ds^2 |x''| / 2 < 1e-12 h^2),
so a crossing typically costs three RK4 sub-steps (to the root, one
correction, the remainder). The root of the cubic alone is not enough, even
where the field is continuous across the surface (a kink, where a time
error ds enters the state as ds^2): near a grazing crossing the cubic's
O(h^4) error in g turns into a state error of the same order, measured as
3e-5 at 64 steps per period on seed 000 transients, against 6e-14 after
one Newton correction. With tangents (Jacobian jumps at the crossing) and
in ``exact`` mode every update is a recomputed sub-step, and ``exact``
also evaluates the model's terms directly: the algorithm of
:mod:`gearti.integrate` step for step.

Piecewise-affine models. Where ``f(x) = A(t, side) x + b(t, side)`` (seed
000's and seed 003's single-DOF pairs: backlash dead zone, time-varying
stiffness), one RK4 step on fixed sides is the affine map ``x -> M x + v``
and the tangent step is ``Y -> M Y``, with ``M`` and ``v`` depending only on
the parameter point, the step index ``j`` in the period and the side flags.
:func:`affine_tables` computes them once per run with the kernels' own RK4
piece (applied to the zero state and the unit vectors), for every
combination of side flags, and the smooth step of every kernel becomes one
``M x + v`` (4 multiply-adds for 2 states against RK4's four stages). The
result is RK4's to rounding (not to the bit: the sums are associated
differently). :func:`use_affine` decides: the model declares
``affine_state = True`` (the conformance test checks it on random states),
the table has at most ``AFFINE_MAX_COEFS`` numbers per step, at most
``AFFINE_MAX_BYTES`` in all, and the run is not ``exact``.
"""

import math
import os
from contextlib import contextmanager
from functools import lru_cache

import numpy as np

from . import init, ti_ops
from ..integrate import NEWTON_ITERS, THETA_MIN, FLAG_DIVERGED, FLAG_EVENTS, FLAG_NONFINITE

__all__ = ["pieces", "tabulate_terms", "use_affine", "affine_tables", "step_maps", "AFFINE_MAX_COEFS", "AFFINE_MAX_BYTES", "prepare", "outputs", "finish", "LAGRANGE_NODES", "lagrange_weights", "interpolation_error", "use_direct_terms", "INTERP_TOL", "light_compile", "LIGHT_COMPILE_SIZE", "compile_light", "compile_mode", "always_light", "LIGHT_RUN_STEPS"]

ROOT_ITERS = 12      # safeguarded Newton iterations on the Hermite cubic
NEWTON_STOP = 1e-14  # true-step Newton stops below this fraction of the remaining step
NEWTON_EXTRAP = 1e-6  # smaller Newton updates are applied to first order (no further sub-step)
TANGENT_UNROLL = 2   # tangent columns unrolled at trace time; more run in a loop
STAGE_LOOP_STATES = 10  # from this many states the RK4 stages run in a loop (the model inlined once: compile time)
# from this many states a full tangent matrix follows the smooth step after its hull test (deferred), not
# beside its stages: full-tangent runs, bearing004 (20 states) 10-30 % faster, helical002 (10) 10 % and
# planetary001 (4) 16 % slower deferred (benchmarks/full_tangent.py, docs/engine.md)
DEFER_SMOOTH_STATES = 16
LAGRANGE_NODES = (-2, -1, 0, 1, 2, 3)  # half-step table rows around step j (row 2j + m)


def lagrange_weights(u2):
    """numpy twin of the kernel's interpolation weights at u2 = 2 (t - t_j) / h."""
    u2 = np.asarray(u2, dtype=float)
    out = []
    for m in LAGRANGE_NODES:
        w = np.ones_like(u2)
        for n in LAGRANGE_NODES:
            if n != m:
                w = w * (u2 - n) / (m - n)
        out.append(w)
    return np.stack(out)


def tabulate_terms(model, P: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray]:
    """Terms on the half-step grid: (npts, 2N+1, n_terms) and the step (npts,)."""
    from ..ops import np_ops

    T = model.period_array(P)
    H = T / N
    t = (np.arange(2 * N + 1) * 0.5)[None, :] * H[:, None]
    plist = [P[:, i, None] for i in range(model.n_params)]
    cols = model.terms(np_ops, t, plist)
    tab = np.stack([np.broadcast_to(np.asarray(c, dtype=np.float64), t.shape) for c in cols], axis=-1)
    return np.ascontiguousarray(tab), np.ascontiguousarray(H)


AFFINE_MAX_COEFS = 64          # numbers per step of the affine table (2^n_surfaces (n^2 + n)) above which RK4 stays
AFFINE_MAX_BYTES = 256 << 20   # largest affine table of one run (spur000, N = 128: 24.6 kB per point)


def affine_size(model) -> int:
    """Numbers per step of a model's affine table: ``2^n_surfaces`` side
    combinations times ``M`` (n x n) and ``v`` (n)."""
    return (2 ** model.n_surfaces) * (model.n_state ** 2 + model.n_state)


def use_affine(model, npts: int, N: int, exact: bool = False, affine="auto") -> bool:
    """Whether the smooth steps of a run use the piecewise-affine step map.

    ``affine``: ``"auto"`` (the rule in the module docstring), ``False``
    (always RK4 stages), ``True`` (required: refused with the reason when the
    model or the run does not allow it)."""
    if affine is False or affine == "off":
        return False
    why = None
    if not getattr(model, "affine_state", False):
        why = f"model {model.name!r} does not declare affine_state"
    elif exact:
        why = "exact mode recomputes every step"
    elif affine_size(model) > AFFINE_MAX_COEFS:
        why = f"its table has {affine_size(model)} numbers per step (at most {AFFINE_MAX_COEFS})"
    elif npts * N * affine_size(model) * 8 > AFFINE_MAX_BYTES:
        why = (f"the table would take {npts * N * affine_size(model) * 8 / 2**20:.0f} MiB "
               f"(at most {AFFINE_MAX_BYTES >> 20} MiB: fewer parameter points per call)")
    if why and affine is True:
        raise ValueError(f"affine = True, but the affine step cannot be used: {why}")
    return why is None


def affine_tables(model, P: np.ndarray, tab: np.ndarray, H: np.ndarray, N: int) -> np.ndarray:
    """The step maps of a piecewise-affine model, (npts, N, 2^n_surfaces, n^2 + n):
    for point q, step j and side combination c (bit k set: side k = +1),
    ``[..., i n + m]`` is ``M[i, m]`` and ``[..., n^2 + i]`` is ``v[i]`` of the RK4
    step ``x -> M x + v`` on the half-step table ``tab`` (from :func:`tabulate_terms`).
    Computed by the kernels' RK4 piece, in parallel over points and steps."""
    aff = np.zeros((P.shape[0], N, 2 ** model.n_surfaces, model.n_state ** 2 + model.n_state))
    if P.shape[0]:
        pieces(model, N, 0, 1).affine_kernel(tab, P, H, aff)
    return aff


def step_maps(model, P: np.ndarray, tab: np.ndarray, H: np.ndarray, N: int, nmem: int, locate: bool = True,
              exact: bool = False, affine="auto"):
    """The step-map setup of a kernel call: ``(on, table)``. ``on``: whether the
    smooth steps read the maps (only with event location and at least one
    surface, then :func:`use_affine`); ``table``: :func:`affine_tables`, or a
    1 x 1 x 1 x 1 placeholder for the kernel argument when off or when there
    are no members."""
    on = bool(locate) and model.n_surfaces > 0 and use_affine(model, P.shape[0], N, bool(exact), affine)
    table = affine_tables(model, P, tab, H, N) if (on and nmem) else np.zeros((1, 1, 1, 1))
    return on, table


LIGHT_COMPILE_SIZE = 64  # n_state * n_surfaces above which a kernel compiles without Taichi's whole-kernel passes
LIGHT_RUN_STEPS = 20_000_000  # member-steps below which a run's kernel compiles without them


def always_light(model) -> bool:
    """A model whose kernels always compile light: ``n_state * n_surfaces >
    LIGHT_COMPILE_SIZE`` (the rule of :func:`compile_light` and the default of
    :func:`light_compile`)."""
    return model.n_state * model.n_surfaces > LIGHT_COMPILE_SIZE


def compile_light(model, member_steps: int, light: bool | None = None) -> bool:
    """Whether a run's kernel compiles light (Taichi's ``advanced_optimization``
    off, see :func:`light_compile`).

    ``light`` True / False decides; else ``$GEARTI_COMPILE`` (``light``,
    ``full``; ``auto`` or unset: the rule). The rule: light for a model with
    ``n_state * n_surfaces > LIGHT_COMPILE_SIZE``, and for any model when the
    work is small (under ``LIGHT_RUN_STEPS`` member-steps), where a compile in
    a fraction of the time outweighs a kernel that runs up to 16 % slower
    (``benchmarks/compile_time.py --light``, docs/engine.md). A sweep passes
    the work of the whole sweep, not of one chunk. A light and a full kernel
    are separate kernels, each compiled once and cached."""
    if light is not None:
        return bool(light)
    env = compile_mode()
    if env != "auto":
        return env == "light"
    return always_light(model) or member_steps < LIGHT_RUN_STEPS


def compile_mode() -> str:
    """``$GEARTI_COMPILE``: ``auto`` (also when unset or empty), ``light`` or
    ``full``; another value is refused with the valid ones named."""
    env = os.environ.get("GEARTI_COMPILE", "auto").strip().lower() or "auto"
    if env not in ("auto", "light", "full"):
        raise ValueError(f"GEARTI_COMPILE = {env!r} must be one of auto, light, full")
    return env


@contextmanager
def light_compile(model, lanes: bool = False, light: bool | None = None):
    """Around a kernel call, the compile options of its first call (later calls
    and Taichi's offline cache reuse the compiled kernel):

    * ``light`` (by default: a model with ``n_state * n_surfaces >
      LIGHT_COMPILE_SIZE``; the kernels pass :func:`compile_light`) compiles with
      Taichi's ``advanced_optimization`` off. Taichi's whole-kernel passes
      (common subexpressions, control-flow simplification) grow faster than
      linearly with the kernel, LLVM's own optimisation stays. planetary001p
      (16 states, 16 surfaces), cold sweep kernel: 116 -> 13 s of CPU, 11 %
      slower to run (docs/seed001.md, ``benchmarks/compile_time.py
      planetary001p:t1``);
    * ``lanes``: the lane kernel compiles with Taichi's ``cfg_optimization``
      (store-to-load forwarding and dead-store elimination over the control-flow
      graph) off: on its lane-unrolled blocks that pass took most of the compile
      (spur000, 8 lanes, 1 thread: 38.6 -> 6.4 s), and LLVM's own passes do the
      same work, so the kernel runs as fast (smooth step 4.37 / 4.41 ns, crossing
      252 / 241 ns, same session; docs/engine.md). Results change at rounding
      level only (float reassociation under fast math).
    """
    changes = {}
    if always_light(model) if light is None else light:
        changes["advanced_optimization"] = False
    if lanes:
        changes["cfg_optimization"] = False
    if not changes:
        yield
        return
    import taichi as ti

    cfg = ti.lang.impl.current_cfg()
    old = {k: getattr(cfg, k) for k in changes}
    for k, v in changes.items():
        setattr(cfg, k, v)
    try:
        yield
    finally:
        for k, v in old.items():
            setattr(cfg, k, v)


def prepare(model, P, x0, scheme, point_index=None, side0=None):
    """Arguments of an ensemble run, checked and laid out for the kernels:
    ``(P, x0, point_index, side0, ntan)``."""
    P = np.ascontiguousarray(P, dtype=np.float64).reshape(-1, model.n_params)
    x0 = np.ascontiguousarray(x0, dtype=np.float64).reshape(-1, model.n_state)
    nmem = x0.shape[0]
    if point_index is None:
        if P.shape[0] != nmem:
            raise ValueError("without point_index, P and x0 must have the same number of rows")
        point_index = np.arange(nmem)
    point_index = np.ascontiguousarray(point_index, dtype=np.int32)
    if side0 is None:
        side0 = model.initial_side(tuple(x0.T), [P[point_index, i] for i in range(model.n_params)]).T
    side0 = np.ascontiguousarray(side0, dtype=np.float64).reshape(nmem, model.n_surfaces)
    ntan = int(scheme.tangent)
    if ntan not in (0, 1, model.n_state):
        raise ValueError(f"scheme.tangent must be 0, 1 or {model.n_state}")
    return P, x0, point_index, side0, ntan


def outputs(model, nmem, scheme, ntan) -> dict:
    """The result arrays an ensemble kernel fills."""
    ns, nsf, M = model.n_state, model.n_surfaces, scheme.record
    return dict(
        strobe=np.zeros((nmem, M, ns)), crossings=np.zeros((nmem, M, max(nsf, 1), 2), dtype=np.int32),
        xmin=np.zeros(nmem), xmax=np.zeros(nmem), flag=np.zeros(nmem, dtype=np.int32), lle=np.zeros(nmem),
        x_final=np.zeros((nmem, ns)), side_final=np.zeros((nmem, max(nsf, 1))),
        monodromy=np.zeros((nmem, ns, ns) if ntan == ns else (1, 1, 1)))


def finish(model, out, ntan) -> dict:
    """Flagged members' samples to NaN, unused outputs dropped, padding trimmed."""
    bad = out["flag"] != 0
    out["strobe"][bad] = np.nan
    if not ntan:
        del out["lle"]
    if ntan != model.n_state:
        del out["monodromy"]
    out["crossings"] = out["crossings"][:, :, :model.n_surfaces]
    out["side_final"] = out["side_final"][:, :model.n_surfaces]
    return out


INTERP_TOL = 1e-10  # interpolated terms are used when their error is below this (relative)


def interpolation_error(model, P, N, tab, H) -> float:
    """Largest relative error of the 6-point interpolant of the half-step
    table against the model's own terms, at the quarter points of every
    step and parameter point (``tab``, ``H`` from ``tabulate_terms``)."""
    from ..ops import np_ops

    j = np.arange(N)
    rows = (2 * j[:, None] + np.array(LAGRANGE_NODES)[None, :]) % (2 * N)
    scale = 1.0 + np.abs(tab).max(axis=1)                      # (npts, nt)
    plist = [P[:, i, None] for i in range(model.n_params)]
    worst = 0.0
    for u2 in (0.5, 1.5):
        interp = np.einsum("m,qjmt->qjt", lagrange_weights(u2), tab[:, rows, :])
        t = (j[None, :] + 0.5 * u2) * H[:, None]
        direct = np.stack(np.broadcast_arrays(*model.terms(np_ops, t, plist)), axis=-1)
        worst = max(worst, float((np.abs(interp - direct).max(axis=1) / scale).max()))
    return worst


_DIRECT_CACHE: dict = {}


def use_direct_terms(model, P, N, tab, H) -> bool:
    """Direct terms inside steps (model ``terms``, trigonometric calls) where the
    table's interpolant is not accurate to ``INTERP_TOL`` at this resolution
    (e.g. 16 friction harmonics at 64 steps per period) or the model asks for it.
    Decisions for small parameter sets (the many short runs of continuation)
    are remembered."""
    if getattr(model, "term_interpolation", "lagrange") == "direct":
        return True
    if P.shape[0] == 0:
        return False
    key = (type(model).__qualname__, model.name, N, P.tobytes()) if P.shape[0] <= 64 else None
    if key is not None and key in _DIRECT_CACHE:
        return _DIRECT_CACHE[key]
    out = interpolation_error(model, P, N, tab, H) > INTERP_TOL
    if key is not None:
        if len(_DIRECT_CACHE) > 4096:
            _DIRECT_CACHE.clear()
        _DIRECT_CACHE[key] = out
    return out


class _Elements:
    """The elements of a Taichi vector as a read-only sequence, each element's
    expression made when the model first reads it (``v[i]`` at trace time).

    The model pieces hand the model its state, terms, sides and parameters as
    these instead of lists built by a ``ti.static`` comprehension: Taichi's AST
    transformer then does not visit one subscript per element at every call site
    (planetary001p's surface tests read 2 of 63 parameters, 16 times a step), and
    an element nobody reads makes no expression. The same expressions otherwise."""

    __slots__ = ("_v", "_n", "_e")

    def __init__(self, v, n):
        self._v, self._n, self._e = v, n, [None] * n

    def __len__(self):
        return self._n

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(self._n))]
        i = int(i)
        if i < 0:
            i += self._n
        if not 0 <= i < self._n:
            raise IndexError(f"element {i} of a {self._n}-element vector")
        e = self._e[i]
        if e is None:
            from taichi.lang import impl
            e = self._e[i] = impl.subscript(None, self._v, i)
        return e

    def __iter__(self):
        return (self[i] for i in range(self._n))

    def __add__(self, other):
        return list(self) + list(other)

    def __radd__(self, other):
        return list(other) + list(self)


def _el(v, n):
    """``v``'s first ``n`` elements as an :class:`_Elements` view (called from ``ti.func`` code at trace time)."""
    return _Elements(v, n)


@lru_cache(maxsize=None)
def pieces(model, N: int, ntan: int, max_events: int, exact: bool = False, direct: bool = False):
    """The shared ``ti.func`` pieces for ``model`` with ``N`` steps per period,
    ``ntan`` tangent columns and at most ``max_events`` crossings in a step;
    ``direct``: terms inside a step from the model (else from the table)."""
    ti = init()
    ops = ti_ops()
    ns, nsf, nt, npar = model.n_state, model.n_surfaces, model.n_terms, model.n_params
    nY = max(ntan, 1)
    nsv = max(nsf, 1)
    # first-order end update below this fraction of the step (not with tangents:
    # they would need the same update; not in exact mode)
    extrap = 0.0 if (exact or ntan > 0) else NEWTON_EXTRAP
    # many tangent columns: the state steps first, the tangents follow accepted (sub-)steps only
    # (compile time and run time; "deferred tangents" in the module docstring)
    deferred = ntan > TANGENT_UNROLL
    # ... and from DEFER_SMOOTH_STATES states the smooth step's as well (after its hull test)
    defer_smooth = deferred and ns >= DEFER_SMOOTH_STATES
    direct = exact or direct
    reset = model.has_own("on_cross")   # else the reset is the identity
    den = [math.prod(m - n for n in LAGRANGE_NODES if n != m) for m in LAGRANGE_NODES]
    loop = (max_events + 1) * (NEWTON_ITERS + 3) + 1
    S = ti.static

    @ti.func
    def frhs(x, c, side, p):
        return ti.Vector(model.rhs(ops, _el(x, ns), _el(c, nt), _el(side, nsf), _el(p, npar)), dt=ti.f64)

    @ti.func
    def fjvp(x, y, c, side, p):
        return ti.Vector(model.jvp(ops, _el(x, ns), _el(y, ns), _el(c, nt), _el(side, nsf), _el(p, npar)), dt=ti.f64)

    @ti.func
    def terms_at(t, p):
        return ti.Vector(model.terms(ops, t, _el(p, npar)), dt=ti.f64)

    def gk(k, x, p):
        return model.surface(ops, k, _el(x, ns), _el(p, npar))

    def rk(k, x, f, p):
        return model.surface_rate(ops, k, _el(x, ns), _el(f, ns), _el(p, npar))

    @ti.func
    def row(tab: ti.template(), q, r):
        return ti.Vector([tab[q, r, i] for i in S(range(nt))], dt=ti.f64)

    @ti.func
    def terms_in_step(tab: ti.template(), q, j, u, h, p):
        """Terms at time j h + u (0 <= u <= h) without trigonometric calls."""
        c = ti.Vector([0.0 for _i in S(range(nt))], dt=ti.f64)
        if S(direct):
            c = terms_at(j * h + u, p)
        else:
            u2 = 2.0 * u / h
            for a in S(range(len(LAGRANGE_NODES))):
                w = 1.0 / den[a]
                for b in S(range(len(LAGRANGE_NODES))):
                    if S(a != b):
                        w *= u2 - LAGRANGE_NODES[b]
                r = 2 * j + LAGRANGE_NODES[a]
                if r < 0:
                    r += 2 * N
                if r > 2 * N:
                    r -= 2 * N
                c += w * row(tab, q, r)
        return c

    @ti.func
    def tangent_column(x, x2, x3, x4, y, c0, ch, c1, side, p, h):
        l1 = fjvp(x, y, c0, side, p)
        l2 = fjvp(x2, y + 0.5 * h * l1, ch, side, p)
        l3 = fjvp(x3, y + 0.5 * h * l2, ch, side, p)
        l4 = fjvp(x4, y + h * l3, c1, side, p)
        return y + h / 6.0 * (l1 + 2.0 * l2 + 2.0 * l3 + l4)

    @ti.func
    def tangent_step(x, x2, x3, x4, Y, c0, ch, c1, side, p, h):
        """RK4 of the tangent columns along the stages of the state step. Up to
        TANGENT_UNROLL columns are unrolled; more run in a loop, so the model's
        tangent is inlined 4 times, not 4 n_state times (compile time)."""
        Yn = Y
        if S(ntan <= TANGENT_UNROLL):
            for j in S(range(ntan)):
                yn = tangent_column(x, x2, x3, x4, ti.Vector([Y[i, j] for i in S(range(ns))], dt=ti.f64),
                                    c0, ch, c1, side, p, h)
                for i in S(range(ns)):
                    Yn[i, j] = yn[i]
        else:
            for j in range(ntan):
                yn = tangent_column(x, x2, x3, x4, ti.Vector([Y[i, j] for i in S(range(ns))], dt=ti.f64),
                                    c0, ch, c1, side, p, h)
                for i in S(range(ns)):
                    Yn[i, j] = yn[i]
        return Yn

    @ti.func
    def tangent_stage(j, xs, Y, Ys, accY, c, side, p, w, a):
        """One stage of tangent column j in :func:`rk4_looped`: its slope at the stage
        state ``xs`` added with weight ``w`` to ``accY``, and the column's next stage
        value ``Y + a * slope`` in ``Ys``."""
        lj = fjvp(xs, ti.Vector([Ys[i, j] for i in S(range(ns))], dt=ti.f64), c, side, p)
        for i in S(range(ns)):
            accY[i, j] += w * lj[i]
            Ys[i, j] = Y[i, j] + a * lj[i]
        return accY, Ys

    @ti.func
    def stage(st, c0, ch, c1, h):
        """RK4 stage st (a runtime index): its terms, its weight in the sum (1, 2, 2, 1) and
        the step fraction to the next stage's state (h/2, h/2, h, unused)."""
        c = ch
        if st == 0:
            c = c0
        elif st == 3:
            c = c1
        w = 2.0
        if st == 0 or st == 3:
            w = 1.0
        a = 0.5 * h
        if st == 2:
            a = h
        return c, w, a

    @ti.func
    def rk4_looped(x, k1, Y, c0, ch, c1, side, p, h):
        """:func:`rk4` with its stages in a runtime loop, so the model's right-hand side
        and tangent are inlined once each instead of three and four times: the kernel
        of a many-state model compiles in a fraction of the time. The same operations
        in the same order (the sums start from an exact zero, the weights 1 and 2 are
        exact)."""
        acc = ti.Vector([0.0 for _i in S(range(ns))], dt=ti.f64)
        accY = ti.Matrix([[0.0 for _j in S(range(nY))] for _i in S(range(ns))], dt=ti.f64)
        xs = x
        Ys = Y
        for st in range(4):
            c, w, a = stage(st, c0, ch, c1, h)
            k = k1
            if st > 0:
                k = frhs(xs, c, side, p)
            acc += w * k
            if S(0 < ntan <= TANGENT_UNROLL):
                for j in S(range(ntan)):  # static column index: no dynamically indexed local matrices
                    accY, Ys = tangent_stage(j, xs, Y, Ys, accY, c, side, p, w, a)
            elif S(ntan > TANGENT_UNROLL):
                for j in range(ntan):  # tangent_stage written out: no copies of the matrices in and out
                    lj = fjvp(xs, ti.Vector([Ys[i, j] for i in S(range(ns))], dt=ti.f64), c, side, p)
                    for i in S(range(ns)):
                        accY[i, j] += w * lj[i]
                        Ys[i, j] = Y[i, j] + a * lj[i]
            xs = x + a * k
        xn = x + h / 6.0 * acc
        Yn = Y
        if S(ntan > 0):
            Yn = Y + h / 6.0 * accY
        return xn, Yn

    @ti.func
    def rk4(x, k1, Y, c0, ch, c1, side, p, h):
        xn, Yn = x, Y
        if S(ns >= STAGE_LOOP_STATES):
            xn, Yn = rk4_looped(x, k1, Y, c0, ch, c1, side, p, h)
        else:
            xn, Yn = rk4_unrolled(x, k1, Y, c0, ch, c1, side, p, h)
        return xn, Yn

    @ti.func
    def rk4_unrolled(x, k1, Y, c0, ch, c1, side, p, h):
        """The four stages written out: models with fewer than STAGE_LOOP_STATES states."""
        xn, x2, x3, x4 = unrolled_stages(x, k1, ch, c1, side, p, h)
        Yn = Y
        if S(ntan > 0):
            Yn = tangent_step(x, x2, x3, x4, Y, c0, ch, c1, side, p, h)
        return xn, Yn

    @ti.func
    def unrolled_stages(x, k1, ch, c1, side, p, h):
        """The state part of :func:`rk4_unrolled`: the step's end and its stage states 2 to 4."""
        x2 = x + 0.5 * h * k1
        k2 = frhs(x2, ch, side, p)
        x3 = x + 0.5 * h * k2
        k3 = frhs(x3, ch, side, p)
        x4 = x + h * k3
        k4 = frhs(x4, c1, side, p)
        return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4), x2, x3, x4

    @ti.func
    def rk4_stages(x, k1, c0, ch, c1, side, p, h):
        """The state part of :func:`rk4` (the same operations in the same order) and its four
        stage states, rows of a 4 x ns matrix, for :func:`tangent_along` (deferred tangents)."""
        XS = ti.Matrix.zero(ti.f64, 4, ns)
        xn = x
        if S(ns >= STAGE_LOOP_STATES):
            acc = ti.Vector([0.0 for _i in S(range(ns))], dt=ti.f64)
            xs = x
            for st in range(4):
                c, w, a = stage(st, c0, ch, c1, h)
                k = k1
                if st > 0:
                    k = frhs(xs, c, side, p)
                for i in S(range(ns)):
                    XS[st, i] = xs[i]
                acc += w * k
                xs = x + a * k
            xn = x + h / 6.0 * acc
        else:
            xn, x2, x3, x4 = unrolled_stages(x, k1, ch, c1, side, p, h)
            for i in S(range(ns)):
                XS[0, i] = x[i]
                XS[1, i] = x2[i]
                XS[2, i] = x3[i]
                XS[3, i] = x4[i]
        return xn, XS

    @ti.func
    def tangent_along(XS, Y, c0, ch, c1, side, p, h):
        """RK4 of the tangent columns along a step whose stage states :func:`rk4_stages`
        returned: the columns of :func:`rk4`'s tangent step, column by column (one column's
        stage values at a time, no matrix temporaries; the model's tangent inlined once)."""
        Yn = Y
        if S(ns >= STAGE_LOOP_STATES):
            for j in range(ntan):
                y = ti.Vector([Y[i, j] for i in S(range(ns))], dt=ti.f64)
                acc = ti.Vector([0.0 for _i in S(range(ns))], dt=ti.f64)
                ys = y
                for st in range(4):
                    c, w, a = stage(st, c0, ch, c1, h)
                    lj = fjvp(ti.Vector([XS[st, i] for i in S(range(ns))], dt=ti.f64), ys, c, side, p)
                    acc += w * lj
                    ys = y + a * lj
                for i in S(range(ns)):
                    Yn[i, j] = Y[i, j] + h / 6.0 * acc[i]
        else:
            x = ti.Vector([XS[0, i] for i in S(range(ns))], dt=ti.f64)
            x2 = ti.Vector([XS[1, i] for i in S(range(ns))], dt=ti.f64)
            x3 = ti.Vector([XS[2, i] for i in S(range(ns))], dt=ti.f64)
            x4 = ti.Vector([XS[3, i] for i in S(range(ns))], dt=ti.f64)
            Yn = tangent_step(x, x2, x3, x4, Y, c0, ch, c1, side, p, h)
        return Yn

    @ti.func
    def side_of(x, p):
        sd = ti.Vector([0.0 for _k in S(range(max(nsf, 1)))], dt=ti.f64)
        for k in S(range(nsf)):
            sd[k] = 1.0 if gk(k, x, p) >= 0.0 else -1.0
        return sd

    @ti.func
    def rk4_plain(x, Y, c0, ch, c1, p, h):
        """RK4 with each stage's side from the sign of g at the stage: straight
        through the kinks (the locate = False baseline of the order test)."""
        k1 = frhs(x, c0, side_of(x, p), p)
        x2 = x + 0.5 * h * k1
        k2 = frhs(x2, ch, side_of(x2, p), p)
        x3 = x + 0.5 * h * k2
        k3 = frhs(x3, ch, side_of(x3, p), p)
        x4 = x + h * k3
        k4 = frhs(x4, c1, side_of(x4, p), p)
        xn = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        Yn = Y
        if S(ntan > 0):
            Yn = tangent_step(x, x2, x3, x4, Y, c0, ch, c1, side_of(x, p), p, h)
        return xn, Yn

    @ti.func
    def plain_step(x, Y, side, p, tab: ti.template(), q, j, h, cross: ti.template(), mbr, rec):
        """locate = False: RK4 straight through the kinks, then sides (and
        crossing counts) from the sign of g at the step end."""
        x1, Y1 = rk4_plain(x, Y, row(tab, q, 2 * j), row(tab, q, 2 * j + 1), row(tab, q, 2 * j + 2), p, h)
        sn = side_of(x1, p)
        for k in S(range(nsf)):
            if sn[k] != side[k]:
                if rec >= 0:
                    if sn[k] < 0:
                        cross[mbr, rec, k, 0] += 1
                    else:
                        cross[mbr, rec, k, 1] += 1
                side[k] = sn[k]
        return x1, Y1, side

    @ti.func
    def hull_fails(x, k1, x1, f1, side, p, h):
        """1 unless the Bezier control points of every surface's Hermite cubic
        lie on the current side (then the step provably crosses nothing)."""
        need = 0
        for k in S(range(nsf)):
            sk = side[k]
            d1 = sk * gk(k, x1, p)
            d0 = sk * gk(k, x, p)
            b1 = ti.select(d0 > 0.0, d0, 0.0) + sk * rk(k, x, k1, p) * h / 3.0
            b2 = d1 - sk * rk(k, x1, f1, p) * h / 3.0
            # (d1 < 0) | (b1 < 0) | (b2 < 0) is min(d1, b1, b2) < 0 for every input (a NaN compares
            # false either way), without min/max's NaN-ordering instructions
            need = need + ti.select((d1 < 0.0) | (b1 < 0.0) | (b2 < 0.0), 1, 0)
        return ti.min(need, 1)

    @ti.func
    def hpoly(d0, m0, d1, m1, th):
        A = -3.0 * d0 - 2.0 * m0 + 3.0 * d1 - m1
        B = 2.0 * d0 + m0 - 2.0 * d1 + m1
        return d0 + th * (m0 + th * (A + th * B)), m0 + th * (2.0 * A + th * 3.0 * B)

    @ti.func
    def root_in(d0, m0, d1, m1, lo0, hi0):
        """Root in [lo0, hi0] (>= 0 at lo0, < 0 at hi0, monotone): Newton from
        the regula-falsi point, kept inside the shrinking bracket."""
        lo, hi = lo0, hi0
        vlo, _a = hpoly(d0, m0, d1, m1, lo)
        vhi, _b = hpoly(d0, m0, d1, m1, hi)
        th = lo + (hi - lo) * ti.min(ti.max(vlo / (vlo - vhi), 0.0), 1.0)
        done = 0
        it = 0
        while it < ROOT_ITERS and done == 0:  # a while loop: no idle iterations after convergence
            it += 1
            v, dv = hpoly(d0, m0, d1, m1, th)
            if v < 0.0:
                hi = th
            else:
                lo = th
            tn = 0.5 * (lo + hi)
            if dv != 0.0:
                tn = th - v / dv
                if not (tn > lo and tn < hi):
                    tn = 0.5 * (lo + hi)
            if ti.abs(tn - th) <= 1e-15 or v == 0.0:
                done = 1
            th = tn
        return ti.max(th, THETA_MIN)

    @ti.func
    def first_negative(d0, m0, d1, m1):
        """Earliest theta in (0, 1] where the cubic goes negative (2.0: none);
        the candidates of gearti.integrate.first_negative."""
        a = 6 * d0 + 3 * m0 - 6 * d1 + 3 * m1
        b = -6 * d0 - 4 * m0 + 6 * d1 - 2 * m1
        r1, r2 = 2.0, 2.0
        if ti.abs(a) > 1e-300:
            disc = b * b - 4 * a * m0
            if disc >= 0:
                sq = ti.sqrt(disc)
                r1 = ti.min((-b - sq) / (2 * a), (-b + sq) / (2 * a))
                r2 = ti.max((-b - sq) / (2 * a), (-b + sq) / (2 * a))
        elif ti.abs(b) > 1e-300:
            r1 = -m0 / b
        lo, hi = 0.0, -1.0
        if r1 > THETA_MIN and r1 < 1.0:
            v1, _d = hpoly(d0, m0, d1, m1, r1)
            if v1 < 0.0:
                hi = r1
            else:
                lo = r1
        if hi < 0.0 and r2 > THETA_MIN and r2 < 1.0:
            v2, _d = hpoly(d0, m0, d1, m1, r2)
            if v2 < 0.0:
                hi = r2
            else:
                lo = r2
        if hi < 0.0 and d1 < 0.0:
            hi = 1.0
        res = 2.0
        if hi > 0.0:
            res = root_in(d0, m0, d1, m1, lo, hi)
        return res

    @ti.func
    def earliest(xo, fo, xt, ft, side, p, rem):
        """Earliest crossing (theta in (0, 1], surface) of the trial step; kb = -1: none.
        The cubics are set up per surface (unrolled: cheap), their roots found in a
        runtime loop, so the root finder is inlined once, not once per surface."""
        D0 = ti.Vector([0.0 for _k in S(range(nsv))], dt=ti.f64)
        M0, D1, M1 = D0, D0, D0
        hit = ti.Vector([0 for _k in S(range(nsv))], dt=ti.i32)
        for k in S(range(nsf)):
            sk = side[k]
            D0[k] = ti.max(sk * gk(k, xo, p), 0.0)
            D1[k] = sk * gk(k, xt, p)
            M0[k] = sk * rk(k, xo, fo, p) * rem
            M1[k] = sk * rk(k, xt, ft, p) * rem
            hit[k] = ti.select(ti.min(D1[k], ti.min(D0[k] + M0[k] / 3.0, D1[k] - M1[k] / 3.0)) < 0.0, 1, 0)
        best = 2.0
        kb = -1
        for k in range(nsf):
            if hit[k] == 1:
                th = first_negative(D0[k], M0[k], D1[k], M1[k])
                if th < best:
                    best = th
                    kb = k
        return best, kb

    @ti.func
    def surface_and_rate(kb, x, f, p):
        g = 0.0
        r = 0.0
        for k in S(range(nsf)):
            if k == kb:
                g = gk(k, x, p)
                r = rk(k, x, f, p)
        return g, r

    @ti.func
    def cross_apply(kb, xs, fm, cs, side, p, Ys, cross: ti.template(), mbr, rec):
        """Crossing of surface kb at xs: reset, side, counts, saltation; returns
        the new state, its field and the new side and tangents."""
        xn = xs
        Yn = Ys
        sd = side
        for k in S(range(nsf)):
            if k == kb:
                direction = -side[k]
                xr, snew = model.on_cross(ops, k, direction, _el(xs, ns), _el(p, npar))
                xn = ti.Vector(xr, dt=ti.f64)
                sd[k] = snew
                if rec >= 0:
                    if direction < 0:
                        cross[mbr, rec, k, 0] += 1
                    else:
                        cross[mbr, rec, k, 1] += 1
        fn = frhs(xn, cs, sd, p)
        if S(ntan > 0):
            # saltation S = R + (f+ - R f-) grad^T / (grad . f-), applied once (not once per
            # surface): the surface's gradient (and reset Jacobian) are selected first
            gr = ti.Vector([0.0 for _i in S(range(ns))], dt=ti.f64)
            for k in S(range(nsf)):
                if k == kb:
                    gr = ti.Vector(model.surface_grad(k, _el(xs, ns), _el(p, npar)), dt=ti.f64)
            Rm = ti.Matrix.identity(ti.f64, ns)
            if S(reset):
                for k in S(range(nsf)):
                    if k == kb:
                        Rm = ti.Matrix(model.reset_jacobian(ops, k, -side[k], _el(xs, ns), _el(p, npar)), dt=ti.f64)
            if S(ntan <= TANGENT_UNROLL):
                if S(reset):
                    RY = Rm @ Ys
                    Yn = RY + (fn - Rm @ fm).outer_product(gr @ Ys) / gr.dot(fm)
                else:
                    # identity reset: a rank-one update, O(n ntan) instead of a matrix product
                    Yn = Ys + (fn - fm).outer_product(gr @ Ys) / gr.dot(fm)
            else:
                # many columns: the same update column by column in a runtime loop (compile time)
                u = fn - fm
                if S(reset):
                    u = fn - Rm @ fm
                dd = gr.dot(fm)
                for c in range(ntan):
                    y = ti.Vector([Ys[i, c] for i in S(range(ns))], dt=ti.f64)
                    gy = gr.dot(y)
                    ry = y
                    if S(reset):
                        ry = Rm @ y
                    for i in S(range(ns)):
                        Yn[i, c] = ry[i] + u[i] * gy / dd
        return xn, fn, sd, Yn

    def _unless_deferred(M):
        # trace time: M, or a 1 x 1 placeholder where the deferred tangents need no copy of it
        return ti.Matrix.zero(ti.f64, 1, 1) if deferred else M

    @ti.func
    def crossing_path(x, f0, x1, f1, Y, Y1, side, p, tab: ti.template(), q, j, h, cross: ti.template(), mbr, rec):
        """Step j (state x, field f0, tangents Y; trial end x1, f1, Y1) with its crossings located."""
        xn, fn, Yn, sd, st, trial = crossing_loop(x, f0, x1, f1, Y, Y1, side, p, tab, q, j, h, cross, mbr, rec)
        if S(deferred):
            if trial == 1:  # the trial accepted as it was: its tangents (deferred, the loop left Y as it was)
                Yn = Y1
        return xn, fn, Yn, sd, st

    @ti.func
    def crossing_loop(x, f0, x1, f1, Y, Y1, side, p, tab: ti.template(), q, j, h, cross: ti.template(), mbr, rec):
        """:func:`crossing_path`, also returning 1 when the trial step was accepted as it was
        (the hull test failed, the cubics have no root); deferred, the tangents are then still
        ``Y``, the step's start (the caller moves them along the trial).

        One loop, one sub-step per iteration. phase 0: test the trial over the
        remainder; 1: sub-step to the candidate crossing time s, then a Newton
        update of s (or the crossing); 3: trial sub-step over the remainder.
        ``deferred`` (many tangent columns): the sub-steps move the state only; the
        tangents follow an accepted sub-step (to a crossing, or the last remainder)
        from its stage states, once, so rejected trials and Newton iterates cost no
        tangent work and the loop carries one matrix, not two."""
        xo, fo, Yo = x, f0, Y
        # the latest sub-step's end (at first the trial's): phase 0 tests it as the trial over the
        # remainder; phases 1 and 3 overwrite it first, so no separate trial copy is kept
        xs, fs = x1, f1
        Ys = _unless_deferred(Y1)  # the latest sub-step's tangents (deferred: none)
        # deferred: the latest sub-step's stage states, terms and length (its tangents follow it once accepted)
        XSl = ti.Matrix.zero(ti.f64, 4 if deferred else 1, ns if deferred else 1)
        cml = ti.Vector([0.0 for _i in S(range(nt))], dt=ti.f64)
        csl = cml
        lnl = 0.0
        nsub = 0
        trial = 0
        co = row(tab, q, 2 * j)
        cs = co
        tc = 0.0
        s = 0.0
        kb = -1
        phase = 0
        nit = 0
        nev = 0
        done = 0
        status = 0
        it = 0
        while it < loop and done == 0:  # a while loop: no idle iterations once the step is done
            it += 1
            if phase != 0:
                ln = s
                if phase == 3:
                    ln = h - tc
                cm = terms_in_step(tab, q, j, tc + 0.5 * ln, h, p)
                cs = terms_in_step(tab, q, j, tc + ln, h, p)
                if S(deferred):
                    xs, XSl = rk4_stages(xo, fo, co, cm, cs, side, p, ln)
                    cml, csl, lnl = cm, cs, ln
                    nsub += 1
                else:
                    xs, Ys = rk4(xo, fo, Yo, co, cm, cs, side, p, ln)
                fs = frhs(xs, cs, side, p)
                if phase == 3:
                    phase = 0
            cross_now = 0
            tan_now = 0
            if phase == 0:
                rem = h - tc
                th, kb = earliest(xo, fo, xs, fs, side, p, rem)
                if kb < 0:
                    if S(deferred):
                        xo, fo = xs, fs
                        if nsub > 0:
                            tan_now = 1
                        else:
                            trial = 1
                    else:
                        xo, fo, Yo = xs, fs, Ys
                    done = 1
                else:
                    s = th * rem
                    nit = 0
                    phase = 1
            elif phase == 1:
                g, r = surface_and_rate(kb, xs, fs, p)
                sn = s
                if r != 0.0:
                    sn = s - g / r
                dsn = ti.abs(sn - s)
                if nit < NEWTON_ITERS and sn > 0.0 and sn <= h - tc and dsn > NEWTON_STOP * (h - tc):
                    if dsn <= extrap * (h - tc):
                        # a small update moves the sub-step end to first order: the
                        # neglected term is ds^2 |x''| / 2, the location error ~ ds^2
                        xs = xs + (sn - s) * fs
                        s = sn
                        cs = terms_in_step(tab, q, j, tc + s, h, p)
                        cross_now = 1
                    else:
                        s = sn
                        nit += 1
                else:
                    cross_now = 1
            if S(deferred):
                if tan_now == 1 or cross_now == 1:  # (extrap is 0 with tangents: the accepted sub-step is the latest)
                    Yo = tangent_along(XSl, Yo, co, cml, csl, side, p, lnl)
            if cross_now == 1:
                if S(deferred):
                    xo, fo, side, Yo = cross_apply(kb, xs, fs, cs, side, p, Yo, cross, mbr, rec)
                else:
                    xo, fo, side, Yo = cross_apply(kb, xs, fs, cs, side, p, Ys, cross, mbr, rec)
                co = cs
                tc += s
                nev += 1
                phase = 3
                if h - tc <= 1e-14 * h:
                    done = 1
                elif nev > max_events:
                    done = 1
                    status = FLAG_EVENTS
        if done == 0:
            status = FLAG_EVENTS
        return xo, fo, Yo, side, status, trial

    @ti.func
    def step_member(x, k1, Y, side, p, tab: ti.template(), q, j, h, cross: ti.template(), mbr, rec,
                    aff: ti.template(), affine: ti.template()):
        """Step j of one member: RK4 on the table (or its affine map, ``affine``),
        hull test, crossing path if needed. ``defer_smooth``: the tangents after the
        hull test, from the stage states (or M Y), unless the crossing path moved them."""
        x1, Y1 = x, Y
        c0, ch, c1 = row(tab, q, 2 * j), row(tab, q, 2 * j + 1), row(tab, q, 2 * j + 2)
        XS = ti.Matrix.zero(ti.f64, 4 if defer_smooth else 1, ns if defer_smooth else 1)
        if S(defer_smooth):
            if S(affine):
                x1 = affine_state(aff, q, j, side, x)
            else:
                x1, XS = rk4_stages(x, k1, c0, ch, c1, side, p, h)
        elif S(affine):
            x1, Y1 = affine_step(aff, q, j, side, x, Y)
        else:
            x1, Y1 = rk4(x, k1, Y, c0, ch, c1, side, p, h)
        f1 = frhs(x1, c1, side, p)
        st = 0
        smooth = 1
        if S(nsf > 0):
            if hull_fails(x, k1, x1, f1, side, p, h) == 1:
                xc, fc, Yc, sc, st, trial = crossing_loop(x, k1, x1, f1, Y, Y1, side, p, tab, q, j, h, cross, mbr,
                                                          rec)
                smooth = trial
                if trial == 0:  # else the trial stands as the smooth step took it (deferred: its tangents below)
                    x1, f1, Y1, side = xc, fc, Yc, sc
        if S(defer_smooth):
            if smooth == 1:  # the step as the smooth path took it: its tangents (the side is unchanged)
                if S(affine):
                    Y1 = affine_tangent(aff, q, j, side, Y)
                else:
                    Y1 = tangent_along(XS, Y, c0, ch, c1, side, p, h)
        return x1, f1, Y1, side, st

    ncombo = 2 ** nsf
    naff = ns * ns + ns

    @ti.func
    def combo_of(side):
        """Index of a side-flag combination in the affine table (bit k: side k > 0)."""
        cb = 0
        for k in S(range(nsf)):
            cb += ti.select(side[k] > 0.0, 1 << k, 0)
        return cb

    @ti.func
    def affine_step(aff: ti.template(), q, j, side, x, Y):
        """RK4 step j of a piecewise-affine model from its table: M x + v, M Y."""
        Yn = Y
        if S(ntan > 0):
            Yn = affine_tangent(aff, q, j, side, Y)
        return affine_state(aff, q, j, side, x), Yn

    @ti.func
    def affine_state(aff: ti.template(), q, j, side, x):
        """The state part of :func:`affine_step`: M x + v."""
        cb = combo_of(side)
        xn = ti.Vector([aff[q, j, cb, ns * ns + _i] for _i in S(range(ns))], dt=ti.f64)
        for i, m in S(ti.ndrange(ns, ns)):
            xn[i] += aff[q, j, cb, i * ns + m] * x[m]
        return xn

    @ti.func
    def affine_tangent(aff: ti.template(), q, j, side, Y):
        """The tangent part of :func:`affine_step`: M Y."""
        cb = combo_of(side)
        Yn = Y
        for i, c in S(ti.ndrange(ns, nY)):
            acc = 0.0
            for m in S(range(ns)):
                acc += aff[q, j, cb, i * ns + m] * Y[m, c]
            Yn[i, c] = acc
        return Yn

    @ti.func
    def affine_row(aff: ti.template(), q, j):
        """Every side combination's map of step j (ncombo x naff), read once for a lane group."""
        return ti.Matrix([[aff[q, j, _c, _i] for _i in S(range(naff))] for _c in S(range(ncombo))], dt=ti.f64)

    def _pick(AR, side, i, k, base):
        # the coefficient i of the combination given by the side flags, as a tree of selects
        # (trace time): the same instructions for every lane of a group, no gathered loads
        if k < 0:
            return AR[base][i]
        return ti.select(side[k], _pick(AR, side, i, k - 1, base | (1 << k)), _pick(AR, side, i, k - 1, base))

    @ti.func
    def affine_coefs(AR, side):
        """The coefficients of the side combination of ``side`` from a row read by
        :func:`affine_row`, by the tree of selects (the same instructions in every lane)."""
        A = [[AR[_c, _i] for _i in S(range(naff))] for _c in S(range(ncombo))]
        up = [side[_k] > 0.0 for _k in S(range(nsf))]
        return ti.Vector([_pick(A, up, _i, nsf - 1, 0) for _i in S(range(naff))], dt=ti.f64)

    @ti.func
    def affine_by(cf, x, Y):
        """One step map from its coefficients ``cf`` (naff: M row by row, then v): M x + v, M Y."""
        xn = ti.Vector([cf[ns * ns + _i] for _i in S(range(ns))], dt=ti.f64)
        for i, m in S(ti.ndrange(ns, ns)):
            xn[i] += cf[i * ns + m] * x[m]
        Yn = Y
        if S(ntan > 0):
            for i, c in S(ti.ndrange(ns, nY)):
                acc = 0.0
                for m in S(range(ns)):
                    acc += cf[i * ns + m] * Y[m, c]
                Yn[i, c] = acc
        return xn, Yn

    @ti.kernel
    def affine_kernel(tab: ti.types.ndarray(), P: ti.types.ndarray(), Hs: ti.types.ndarray(),
                      aff: ti.types.ndarray()):
        # the kernels' own RK4 piece on the zero state (v) and the unit vectors (M e_m + v)
        for q, j, cb in ti.ndrange(aff.shape[0], aff.shape[1], aff.shape[2]):
            p = ti.Vector([P[q, i] for i in S(range(npar))], dt=ti.f64)
            h = Hs[q]
            sd = ti.Vector([0.0 for _k in S(range(nsv))], dt=ti.f64)
            for k in S(range(nsf)):
                sd[k] = ti.select((cb >> k) & 1 == 1, 1.0, -1.0)
            c0, ch, c1 = row(tab, q, 2 * j), row(tab, q, 2 * j + 1), row(tab, q, 2 * j + 2)
            Y0 = ti.Matrix([[0.0 for _c in S(range(nY))] for _i in S(range(ns))], dt=ti.f64)
            z = ti.Vector([0.0 for _i in S(range(ns))], dt=ti.f64)
            v, _y = rk4(z, frhs(z, c0, sd, p), Y0, c0, ch, c1, sd, p, h)
            for i in S(range(ns)):
                aff[q, j, cb, ns * ns + i] = v[i]
            for m in range(ns):
                e = ti.Vector([0.0 for _i in S(range(ns))], dt=ti.f64)
                for i in S(range(ns)):
                    e[i] = ti.select(i == m, 1.0, 0.0)
                xe, _y2 = rk4(e, frhs(e, c0, sd, p), Y0, c0, ch, c1, sd, p, h)
                for i in S(range(ns)):
                    aff[q, j, cb, i * ns + m] = xe[i] - v[i]

    @ti.func
    def health(x, fl, diverge_at):
        """Flag of a member after a step: non-finite, diverged, or ``fl``."""
        amax = 0.0
        finite = 1
        for i in S(range(ns)):
            finite = ti.select((x[i] == x[i]) and ti.abs(x[i]) <= 1e300, finite, 0)
            ax = ti.abs(x[i])
            amax = ti.select(ax > amax, ax, amax)  # max(amax, |x|) for every input (NaN: amax)
        return ti.select(finite == 0, FLAG_NONFINITE, ti.select(amax > diverge_at, FLAG_DIVERGED, fl))

    import types

    return types.SimpleNamespace(
        ti=ti, ops=ops, ns=ns, nsf=nsf, nt=nt, npar=npar, nY=nY, frhs=frhs, fjvp=fjvp, terms_at=terms_at,
        gk=gk, rk=rk, row=row, terms_in_step=terms_in_step, rk4=rk4, rk4_plain=rk4_plain, side_of=side_of,
        plain_step=plain_step,
        hull_fails=hull_fails, first_negative=first_negative, cross_apply=cross_apply,
        crossing_path=crossing_path, step_member=step_member, health=health, direct=direct, deferred=deferred,
        affine_step=affine_step, affine_row=affine_row, affine_coefs=affine_coefs, affine_by=affine_by,
        combo_of=combo_of, affine_kernel=affine_kernel, ncombo=ncombo, naff=naff)
