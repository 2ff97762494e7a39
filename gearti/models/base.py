"""The contract every gear model follows.

A gear model is one file in :mod:`gearti.models` holding one subclass of
:class:`GearModel`, registered with :func:`gearti.models.register`. The same
model object drives three integrators: the Taichi ensemble kernel
(:mod:`gearti.kernels`), the numpy reference integrator
(:mod:`gearti.reference`) and the scipy reference flow. It therefore writes
its mathematics **once**, against a small ``ops`` namespace
(``ops.where``, ``ops.cos``, ``ops.sin``, ``ops.exp``, ``ops.sqrt``,
``ops.abs``, ``ops.let``) that is bound to numpy or to Taichi. Model
functions are plain Python run at kernel-trace time, so an intermediate used
more than once (a recurrence) must be wrapped in ``ops.let(...)``, which
materialises it as a kernel-local variable; otherwise the expression tree
grows exponentially and compilation stalls.

A model provides, exactly:

1. ``name`` (registry key), ``title``, ``source`` (paper and equation).
2. ``state_names`` and ``state_units``: the state vector ``x``.
3. ``params``: a tuple of :class:`Param` (name, default, unit, valid range).
   Inside model functions ``p[i]`` is parameter ``i`` (``self.ix["D"]``),
   a scalar in Taichi, an array over members in numpy.
4. ``period(pdict)``: the forcing period in model time (a float, from
   a dict of parameter values). The model is autonomous except through
   ``terms``.
5. ``term_names`` and ``terms(ops, t, p)``: the time-dependent
   coefficients (stiffness, forcing, friction, ...) as a tuple. They must
   be periodic in ``t`` with ``period``. With fixed steps the kernel
   tabulates them once per parameter point on the half-step grid, so the
   right-hand side never calls ``cos`` on the hot path.
6. ``surfaces``: names of the switching surfaces. ``surface(ops, k, x, p)``
   returns g_k(x), a smooth function whose sign marks the side;
   ``surface_rate(ops, k, x, f, p)`` returns dg_k/dt along the field ``f``;
   ``surface_grad(k, x, p)`` returns the gradient of g_k (for saltation).
7. ``rhs(ops, x, c, side, p)``: dx/dt as a tuple, with ``c`` the tuple of
   terms and ``side`` the tuple of side flags (+1.0 / -1.0 per surface).
   The field must be smooth while the side flags are fixed; all switching
   is expressed through ``side`` (never through the sign of g, which is
   ambiguous on the surface).
8. ``jvp(ops, x, dx, c, side, p)``: the directional derivative of ``rhs``
   in x along ``dx`` (tangent dynamics, LLE, monodromy). Optional: the
   default derives it from ``rhs`` with forward-mode dual numbers
   (:func:`gearti.ops.derived_jvp`); a hand-written one must agree with it
   to rounding (checked by the conformance test).
9. ``on_cross(ops, k, direction, x, p) -> (x_new, side_new)``: what happens
   when surface ``k`` is crossed in ``direction`` (+1: g increasing). The
   default keeps the state and flips the side. An impact model returns a
   velocity reset and the side it stays on. ``reset_jac(k, direction, x, p)``
   returns the Jacobian of the reset map (optional: by default derived from
   ``on_cross`` with dual numbers); the integrators build the saltation
   matrix from it.
10. Optionally ``outputs``: extra per-member diagnostics (not required).
11. Optionally ``physical``: the path of a preprocessing module (e.g.
    ``"gearti.physics.planetary"``) that maps physical inputs to parameters,
    so that a spec's ``[physical]`` table and physical axes work for the
    model. The module defines ``PHYSICAL_INPUTS`` (name -> (unit, low, high,
    default, doc); numeric, sweepable as axes), optionally
    ``PHYSICAL_CHOICES`` (name -> (default, allowed strings, doc)) and
    ``PHYSICAL_EXTRAS_UNITS`` (extra output -> unit), ``PHYSICAL_SETS`` (the
    model parameters it computes) and ``physical_to_params(*, cache_dir,
    **inputs) -> dict`` (every name of ``PHYSICAL_SETS`` plus float extras
    recorded in the archive as ``phys_<name>``; ``ValueError`` naming the
    input on bad input). :mod:`gearti.spec` checks ranges at parse time and
    calls the mapping once per point of the physical axes.

The kernel is generic over these functions: adding a model never changes
kernel code. :func:`tests.test_models_conformance` checks every registered
model against this contract.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

__all__ = ["Param", "GearModel", "ParameterError"]


class ParameterError(ValueError):
    """A parameter value outside its declared valid range."""


@dataclass(frozen=True)
class Param:
    """One model parameter.

    ``low``/``high`` bound the valid range; ``low_open``/``high_open`` make a
    bound exclusive (``w > 0`` is ``low=0, low_open=True``).
    """

    name: str
    default: float
    unit: str
    low: float = -math.inf
    high: float = math.inf
    doc: str = ""
    low_open: bool = False
    high_open: bool = False

    def range_text(self) -> str:
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open else "]"
        return f"{lo}{self.low:g}, {self.high:g}{hi}"

    def check(self, value, where: str = "") -> None:
        """Raise :class:`ParameterError` naming the field if ``value`` is invalid."""
        arr = np.asarray(value, dtype=float)
        label = f"{where}{self.name}"
        if not np.all(np.isfinite(arr)):
            raise ParameterError(f"{label}: non-finite value; valid range {self.range_text()} ({self.unit})")
        lo_bad = arr <= self.low if self.low_open else arr < self.low
        hi_bad = arr >= self.high if self.high_open else arr > self.high
        if np.any(lo_bad) or np.any(hi_bad):
            bad = arr[lo_bad | hi_bad].ravel()[0]
            raise ParameterError(
                f"{label} = {bad:g} is outside its valid range {self.range_text()} ({self.unit})"
            )


class GearModel:
    """Base class; see the module docstring for the contract."""

    name: str = ""
    title: str = ""
    source: str = ""
    state_names: tuple[str, ...] = ()
    state_units: tuple[str, ...] = ()
    params: tuple[Param, ...] = ()
    term_names: tuple[str, ...] = ()
    surfaces: tuple[str, ...] = ()
    # index of the state component used as "X" in diagrams and min/max records
    display_state: int = 0
    # alternative parameter names accepted in specs, e.g. {"kappa": "kc1"}
    aliases: dict = {}
    # (surface, direction) pairs counted as the p and q of an n-p-q label
    npq_surfaces: tuple = ()
    # surfaces across which the field is continuous when no reset applies
    # (None: all of them). A model whose force jumps at a switch (e.g. a
    # damping force switched off at separation) lists only the others.
    continuous_surfaces: tuple | None = None
    # the right-hand side is affine in the state on each side of the surfaces,
    # f = A(t, side, p) x + b(t, side, p): the kernels then take each smooth RK4
    # step as its map x -> M x + v from a table (gearti.kernels.builder, "Piecewise-
    # affine models"). The conformance test checks the claim on random states.
    affine_state: bool = False
    # accuracy floor of the fixed RK4 step h = period / steps_per_period, in
    # model time: a spec is refused above step_limit and its archive flagged
    # (attribute accuracy_warning) above step_warn. For models in time
    # units of 1/omega_n: measured on seed 000 (kappa 0.18, w 0.3-2), the
    # LLE is within ~1 % of its converged value at h <= 0.35 and off by 5 to
    # 600 % at h > 0.8 (gearti.spec.check_step).
    step_warn: float = 0.35
    step_limit: float = 0.8
    # preprocessing module for [physical] specs (contract item 11), or None
    physical: str | None = None

    def __init__(self) -> None:
        self.ix = {p.name: i for i, p in enumerate(self.params)}
        self.n_state = len(self.state_names)
        self.n_params = len(self.params)
        self.n_terms = len(self.term_names)
        self.n_surfaces = len(self.surfaces)

    # -- parameters ---------------------------------------------------------
    def defaults(self) -> dict[str, float]:
        return {p.name: p.default for p in self.params}

    def canonical(self, name: str) -> str:
        return self.aliases.get(name, name)

    def param(self, name: str) -> Param:
        try:
            return self.params[self.ix[self.canonical(name)]]
        except KeyError:
            raise ParameterError(
                f"unknown parameter {name!r} for model {self.name!r}; known: {', '.join(self.ix)}"
            ) from None

    def resolve(self, values: Mapping[str, float] | None = None, where: str = "") -> dict[str, float]:
        """Defaults updated by ``values``, each checked against its range."""
        out = self.defaults()
        for k, v in (values or {}).items():
            self.param(k).check(v, where)
            out[self.canonical(k)] = v
        return out

    def pack(self, values: Mapping[str, np.ndarray | float], shape: Sequence[int] | None = None) -> np.ndarray:
        """Parameter array of shape ``shape + (n_params,)`` from a mapping
        of broadcastable arrays (missing names take defaults; ``shape``
        defaults to the broadcast shape of the values)."""
        full = self.defaults()
        full.update({self.canonical(k): v for k, v in values.items()})
        if shape is None:
            shape = np.broadcast_shapes(*(np.shape(v) for v in full.values()))
        cols = [np.broadcast_to(np.asarray(full[p.name], dtype=np.float64), tuple(shape)) for p in self.params]
        return np.ascontiguousarray(np.stack(cols, axis=-1))

    # -- contract -----------------------------------------------------------
    def period(self, pdict: Mapping[str, float]) -> float:
        raise NotImplementedError

    def period_array(self, P: np.ndarray) -> np.ndarray:
        """Periods for a packed parameter array (..., n_params)."""
        flat = P.reshape(-1, self.n_params)
        out = np.array([self.period({p.name: row[i] for i, p in enumerate(self.params)}) for row in flat])
        return out.reshape(P.shape[:-1])

    def terms(self, ops, t, p):
        raise NotImplementedError

    def rhs(self, ops, x, c, side, p):
        raise NotImplementedError

    def jvp(self, ops, x, dx, c, side, p):
        """Tangent map: by default derived from :meth:`rhs` with forward-mode dual
        numbers (:func:`gearti.ops.derived_jvp`); a model may write its own."""
        from gearti.ops import derived_jvp

        return derived_jvp(self.rhs, ops, x, dx, c, side, p)

    def has_own(self, name: str) -> bool:
        """True if the model writes contract function ``name`` itself (``"jvp"``,
        ``"reset_jac"``) instead of inheriting the derived default."""
        return getattr(type(self), name) is not getattr(GearModel, name)

    def surface(self, ops, k, x, p):
        raise NotImplementedError

    def surface_rate(self, ops, k, x, f, p):
        raise NotImplementedError

    def surface_grad(self, k, x, p):
        raise NotImplementedError

    def on_cross(self, ops, k, direction, x, p):
        """Default: continuous switching, state kept, side flipped."""
        return tuple(x), direction

    def reset_jac(self, k, direction, x, p):
        """Jacobian of the reset map of :meth:`on_cross` (numpy values); by default
        derived from ``on_cross`` with dual numbers (the identity for the default
        reset). Kernels call :meth:`reset_jacobian`, which passes their ``ops``."""
        from gearti.ops import np_ops

        return self.reset_jacobian(np_ops, k, direction, x, p)

    def reset_jacobian(self, ops, k, direction, x, p):
        """:meth:`reset_jac` for any ``ops`` binding: the model's own if it writes
        one, else derived from :meth:`on_cross` (identity when that is the default)."""
        if self.has_own("reset_jac"):
            return self.reset_jac(k, direction, x, p)
        n = self.n_state
        if not self.has_own("on_cross"):
            return [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
        from gearti.ops import derived_reset_jac

        return derived_reset_jac(self.on_cross, ops, k, direction, x, p)

    def initial_side(self, x, p) -> np.ndarray:
        """Side flags (n_surfaces, ...) from the sign of each g at ``x``
        (g == 0 counts as +1)."""
        from gearti.ops import np_ops

        return np.stack([np.where(np.asarray(self.surface(np_ops, k, x, p)) >= 0, 1.0, -1.0)
                         for k in range(self.n_surfaces)]) if self.n_surfaces else np.zeros((0,))

    def describe(self) -> str:
        lines = [f"{self.name}: {self.title}", f"  source: {self.source}",
                 f"  state: {', '.join(f'{s} [{u}]' for s, u in zip(self.state_names, self.state_units))}",
                 f"  surfaces: {', '.join(self.surfaces)}", "  parameters:"]
        for p in self.params:
            lines.append(f"    {p.name:6s} default {p.default:<8g} {p.unit:14s} {p.range_text():18s} {p.doc}")
        return "\n".join(lines)
