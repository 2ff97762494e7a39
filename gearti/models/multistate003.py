"""Seed 003: multi-state meshing spur pair with friction and impacts (1 DOF).

Source: seed 003, "Multi-State Meshing Dynamic Model for Spur Gears", section 1
(drive-side / separation / back-side equations, impact condition) and section 3
(dynamic mesh force, Poincare sections Sigma_n, Sigma_p, Sigma_q).

Equations (dimensionless, tau = omega_n t, ``x = X``, ``V = dX/dtau``)
--------------------------------------------------------------------

    drive side  (X > D):  X'' + [1 + Phi_m(tau)] H_m = F_h,  H_m = K (X - D) + xi X'
    separation (|X| < D): X'' + c_s xi X' = F_h
    back side   (X < -D): X'' - [1 + Phi_i(tau)] H_i = F_h,  H_i = K (-X - D) - xi X'

with K = 1 + kappa cos(w tau), F_h = F + E w^2 cos(w tau) (seed 003's epsilon is
``E``), damping ``xi X'`` exactly as seed 003 writes it (not 2 xi), and the
friction factors Phi = g lambda mu of seed 003 (``g_m lambda_m mu_m`` and
``g_i lambda_i mu_i``) as Fourier series in w tau whose coefficients are
parameters (``fm0, fmc1.., fms1..`` drive side, ``fb0, fbc1.., fbs1..`` back
side), precomputed by :mod:`gearti.physics.friction_tables`. ``friction``
selects a precomputed table (0 none, 1 EHL / Xu-Kahraman, 2 mixed /
Benedict-Kelley, 3 dry mu_B, 4 automatic by the film parameter) and overwrites
the coefficients when packing parameters; ``friction = -1`` uses the
coefficients as given. ``c_s`` (parameter ``sepdamp``) is 0 in seed 003: the
mesh damping c_g acts only in contact (F_N = 0 in separation). ``sepdamp = 1``
is seed 000's dead-zone convention (damping in free flight too); with it,
friction off and R = 1 this model *is* seed 000's ``spur000`` with
xi_000 = xi_003 / 2 (tested). Without separation, the two agree for any
``sepdamp``.

Back-side friction sign (derived; seed 003 gives the equation, not the sign of
lambda_i): on the back line of action the contact point runs from the pinion
tip to the gear tip, the friction force on the pinion is -sgn(u1 - u2) mu |F_N|
perpendicular to the line of action with arm S_p = s', the normal force now
drives the pinion forward, so in the relative coordinate the friction torques
enter as [1 + g lambda_i mu] H_i with lambda_i = -sgn(u1 - u2) at s'.

Impact law (seed 003 section 1.4; the extraction garbled it)
------------------------------------------------------------
The paper writes X'+ = R X'- at X = +-D. Implemented reading: at the *onset*
of contact (the state enters drive-side contact through X = +D, or back-side
contact through X = -D) the velocity is scaled by the restitution coefficient,
X'+ = R X'-, and the state continues into the contact region; leaving contact
(the load drops the teeth apart) is no impact and keeps the state. Why not
X'+ = -R X'- (a rigid-wall rebound)? The contact here is compliant (the mesh
spring), so the rebound is produced by the spring itself; a velocity reversal
at onset would make the tooth bounce off before the spring is loaded and never
reduce to the dead-zone model. With R = 1 the crossing is the identity and the
model reduces to seed 000's continuous dead zone (acceptance test); with R < 1
each onset removes (1 - R^2) X'^2 / 2 of kinetic energy (tested), the only
energy loss of the impact. ``reset_jac`` returns diag(1, R) at onset (identity
when leaving) for the saltation matrix of the tangent dynamics.

Note (seed 003's Kelvin-Voigt contact): the mesh force H_m = K (X - D) + xi X'
jumps at the boundaries, by xi X' (times the friction factor): at onset it is
positive, while leaving it is slightly tensile just before X = D. The field is
therefore discontinuous across both surfaces, also where no reset happens; the
kernel locates every crossing and its saltation matrix S = R + (f+ - R f-)
grad^T / (grad . f-) carries the jump f+ - f- (multipliers against finite
differences, tested).

Surfaces and n-p-q
------------------
g_0 = D - X (boundary of drive-side contact), g_1 = X + D (of back-side
contact): both positive on the gap side, so side flag +1 = free flight at that
boundary and a crossing with g decreasing (direction -1) is a contact onset,
i.e. an impact. seed 003's Sigma_p (X = +D, drive-side impacts) and Sigma_q
(X = -D, back-side impacts) count those: ``npq_surfaces = ((0, -1), (1, -1))``;
Sigma_n is the stroboscopic section.

Parameters and seed 003's numbers (findings)
---------------------------------------------
Defaults are seed 003 section 3.1 as printed (w = 0.2, F = 0.1, kappa = 0.25,
xi = 0.05, E = 0.12, D = 1), EHL friction, R = 0.9 (seed 003 gives no value),
``sepdamp = 0``. At w = 0.2 the response is quasi-static: X - D stays above
about (F - E w^2) / (1 + kappa) (:meth:`MultiState003.quasi_static_min_gap`), so
the printed parameters give permanent contact for every F > 0.005 and no impact
case at all; there the mesh-force amplitude ranks none < EHL < mixed < dry as
seed 003 says (0.0042, 0.0051, 0.0127, 0.0175). The load sequence of section
3.2 appears at w = 0.76 (sweeps/seed003_load.toml, benchmarks/seed003_figures.py):
1-0-0 down to the grazing load F = 0.1080 (linear theory,
:func:`linear_contact_orbit`; the follow-down sweep switches to 1-1-0 between
0.1080 and 0.1075), 1-1-0 down to the first period doubling at F = 0.0466
(multiplier through -1 on the shot 1-1-0 branch; sweep bracket 0.0470-0.0465),
4-4-0 / 4-2-0 / 8-4-0 windows and chaos below F = 0.035, back-side impacts at
F = 0.03. Near this resonance the friction model barely changes the mesh-force
amplitude of the 1-0-0 and 1-1-0 motions (< 3 %, not in seed 003's order).

Dynamic mesh force
------------------
F_m = [1 + Phi_m] H_m in drive-side contact, -[1 + Phi_i] H_i in back-side
contact, 0 in separation (seed 003 section 3). The ensemble kernel records no
extra outputs, so :func:`mesh_force_stats` integrates ``periods`` further
forcing periods from the members' final states (numpy, fixed-step RK4 on the
same grid as the kernel; steps with a possible crossing go through the
reference integrator's located step) and returns min, max and amplitude
(max - min)/2 of F_m, sampled at every grid step. For a periodic member this is
the same orbit as the recorded periods (the run ends on a period boundary);
for a chaotic one it is a further stretch of the same attractor.
:func:`gearti.studies.mesh_force.add_mesh_force` appends ``fm_min``, ``fm_max``,
``fm_amp`` to a sweep archive (``add_mesh_force`` here is its alias).
"""
from __future__ import annotations

import math

import numpy as np

from . import register
from .base import GearModel, Param, ParameterError
from ..physics.friction_tables import FRICTION_MODELS, N_HARM, model_friction_params

__all__ = ["MultiState003", "mesh_force_stats", "add_mesh_force", "mesh_force_trace", "linear_contact_orbit"]


def _friction_params():
    out = []
    for tag, side in (("fm", "drive-side"), ("fb", "back-side")):
        out.append(Param(f"{tag}0", 0.0, "1", -1.0, 1.0, f"{side} friction factor g lambda mu: mean"))
        for k in range(1, N_HARM + 1):
            out.append(Param(f"{tag}c{k}", 0.0, "1", -1.0, 1.0, f"{side} g lambda mu: cos {k} w tau"))
        for k in range(1, N_HARM + 1):
            out.append(Param(f"{tag}s{k}", 0.0, "1", -1.0, 1.0, f"{side} g lambda mu: sin {k} w tau"))
    return out


@register
class MultiState003(GearModel):
    name = "multistate003"
    title = "Multi-state meshing spur pair with friction and impacts, 1 DOF (seed 003)"
    source = ("seed 003, 'Multi-State Meshing Dynamic Model for Spur Gears', sections 1-3: drive-side, "
              "separation and back-side equations, impact condition, friction models")
    state_names = ("X", "V")
    state_units = ("D_c", "D_c*omega_n")
    params = (
        Param("w", 0.2, "omega_h/omega_n", 0.0, 50.0, "mesh frequency ratio", low_open=True),
        Param("xi", 0.05, "1", 0.0, 2.0, "mesh damping (seed 003: xi X', not 2 xi)", high_open=True),
        Param("F", 0.1, "D_c*k_av", -10.0, 10.0, "mean load"),
        Param("kappa", 0.25, "1", 0.0, 1.0, "stiffness fluctuation k_a/k_av", high_open=True),
        Param("E", 0.12, "D_c", 0.0, 100.0, "error excitation ratio (epsilon)"),
        Param("D", 1.0, "D_c", 0.0, 100.0, "backlash half-width"),
        Param("R", 0.9, "1", 0.0, 1.0, "restitution at contact onset, X'+ = R X'-", low_open=True),
        Param("sepdamp", 0.0, "1", 0.0, 1.0, "fraction of xi acting in separation (0 seed 003, 1 seed 000)"),
        Param("friction", 1.0, "1", -1.0, len(FRICTION_MODELS) - 1.0,
              "friction table: -1 custom fm*/fb*, " + ", ".join(f"{i} {n}" for i, n in enumerate(FRICTION_MODELS))),
        *_friction_params(),
    )
    aliases = {"Fm": "F", "eps": "E", "epsilon": "E"}
    term_names = ("K", "F_h", "A_m", "A_i")
    surfaces = ("X=+D", "X=-D")
    # Sigma_p: onsets of drive-side contact, Sigma_q: onsets of back-side contact
    npq_surfaces = ((0, -1), (1, -1))
    affine_state = True  # linear in (X, V) on each side of the gap: steps by table (gearti.kernels.builder)
    # the contact force jumps by xi*V (times the friction factor) when the
    # teeth separate, so the field is discontinuous at both surfaces
    continuous_surfaces = ()

    def period(self, pdict):
        return 2.0 * math.pi / pdict["w"]

    # -- parameters: friction tables -------------------------------------
    def pack(self, values, shape=None):
        full = self.defaults()
        full.update({self.canonical(k): v for k, v in values.items()})
        fr = np.asarray(full["friction"], dtype=float)
        if np.any((fr != np.round(fr)) | (fr < -1) | (fr > len(FRICTION_MODELS) - 1)):
            bad = fr[(fr != np.round(fr)) | (fr < -1) | (fr > len(FRICTION_MODELS) - 1)].ravel()[0]
            raise ParameterError(f"friction = {bad:g} must be an integer in [-1, {len(FRICTION_MODELS) - 1}]: "
                                 "-1 custom, " + ", ".join(f"{i} {n}" for i, n in enumerate(FRICTION_MODELS)))
        ids = [int(u) for u in np.unique(fr) if u >= 0]
        if ids:
            names = list(model_friction_params(0))
            for name in names:
                col = np.asarray(full[name], dtype=float)
                for u in ids:
                    col = np.where(fr == u, model_friction_params(u)[name], col)
                full[name] = col
        return super().pack(full, shape)

    # -- contract ----------------------------------------------------------
    def terms(self, ops, t, p):
        ix = self.ix
        w = p[ix["w"]]
        c1, s1 = ops.let(ops.cos(w * t)), ops.let(ops.sin(w * t))
        K = 1.0 + p[ix["kappa"]] * c1
        Fh = p[ix["F"]] + p[ix["E"]] * w * w * c1
        Am = 1.0 + p[ix["fm0"]] + p[ix["fmc1"]] * c1 + p[ix["fms1"]] * s1
        Ai = 1.0 + p[ix["fb0"]] + p[ix["fbc1"]] * c1 + p[ix["fbs1"]] * s1
        ck, sk = c1, s1
        for k in range(2, N_HARM + 1):
            ck, sk = ops.let(ck * c1 - sk * s1), ops.let(sk * c1 + ck * s1)
            Am = Am + p[ix[f"fmc{k}"]] * ck + p[ix[f"fms{k}"]] * sk
            Ai = Ai + p[ix[f"fbc{k}"]] * ck + p[ix[f"fbs{k}"]] * sk
        return (K, Fh, Am, Ai)

    def rhs(self, ops, x, c, side, p):
        X, V = x[0], x[1]
        K, Fh, Am, Ai = c
        xi = p[self.ix["xi"]]
        D = p[self.ix["D"]]
        drive = Fh - Am * (K * (X - D) + xi * V)
        back = Fh + Ai * (K * (-X - D) - xi * V)
        free = Fh - p[self.ix["sepdamp"]] * xi * V
        return (V, ops.where(side[0] < 0, drive, ops.where(side[1] < 0, back, free)))

    def jvp(self, ops, x, dx, c, side, p):
        K, Fh, Am, Ai = c
        xi = p[self.ix["xi"]]
        lin = K * dx[0] + xi * dx[1]
        return (dx[1], ops.where(side[0] < 0, -Am * lin,
                                 ops.where(side[1] < 0, -Ai * lin, -p[self.ix["sepdamp"]] * xi * dx[1])))

    def surface(self, ops, k, x, p):
        D = p[self.ix["D"]]
        return D - x[0] if k == 0 else x[0] + D

    def surface_rate(self, ops, k, x, f, p):
        return -f[0] if k == 0 else f[0]

    def surface_grad(self, k, x, p):
        return (-1.0, 0.0) if k == 0 else (1.0, 0.0)

    def _onset_factor(self, direction, p):
        # direction -1 (g decreasing) is a contact onset on both surfaces: factor R; else 1
        return 1.0 + (p[self.ix["R"]] - 1.0) * 0.5 * (1.0 - direction)

    def on_cross(self, ops, k, direction, x, p):
        return (x[0], self._onset_factor(direction, p) * x[1]), direction

    def reset_jac(self, k, direction, x, p):
        return [[1.0, 0.0], [0.0, self._onset_factor(direction, p)]]

    # -- outputs -------------------------------------------------------------
    def mesh_force(self, ops, x, c, side, p):
        """Dynamic mesh force F_m (seed 003 section 3)."""
        X, V = x[0], x[1]
        K, Fh, Am, Ai = c
        xi = p[self.ix["xi"]]
        D = p[self.ix["D"]]
        Hm = K * (X - D) + xi * V
        Hi = K * (-X - D) - xi * V
        return ops.where(side[0] < 0, Am * Hm, ops.where(side[1] < 0, -Ai * Hi, 0.0 * X))

    @staticmethod
    def quasi_static_min_gap(F, w, kappa, E):
        """Lower bound of X - D on the slow (w << 1) permanent-contact orbit:
        (F - E w^2) / (1 + kappa) (inertia and damping neglected)."""
        return (F - E * w * w) / (1.0 + kappa)


# --------------------------------------------------------------------------
# permanent drive-side contact: the linear problem (grazing load, 1-0-0 orbit)
# --------------------------------------------------------------------------
def linear_contact_orbit(model, params, n=8001):
    """The periodic orbit of permanent drive-side contact, from scipy alone (no events).

    In contact the equation is linear in (X - D, X') with periodic coefficients, so
    X - D = F a(tau) + E b(tau) with a, b the periodic responses to unit load and unit
    excitation (linear shooting over one period, DOP853 at rtol 1e-11). Returns
    (F_g, start) where F_g is the grazing load (the F at which min X = D, for the other
    parameters of ``params``) and start(F) the orbit's state (X, X') at tau = 0. Above F_g
    this orbit is the 1-0-0 motion of seed 003."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq
    from ..ops import np_ops

    pd = model.resolve(params)
    P = model.pack(pd)
    w, xi, E, D = pd["w"], pd["xi"], pd["E"], pd["D"]
    T = 2 * math.pi / w

    def field(t, z, load, exc):
        K, _, Am, _ = model.terms(np_ops, t, list(P))
        return [z[1], load + exc * w * w * math.cos(w * t) - Am * (K * z[0] + xi * z[1])]

    kw = dict(rtol=1e-11, atol=1e-13, method="DOP853")
    sols, z0 = [], []
    for load, exc in ((1.0, 0.0), (0.0, 1.0)):
        zp = solve_ivp(field, (0, T), np.zeros(2), args=(load, exc), **kw).y[:, -1]
        Phi = np.column_stack([solve_ivp(field, (0, T), e, args=(0.0, 0.0), **kw).y[:, -1] for e in np.eye(2)])
        zs = np.linalg.solve(np.eye(2) - Phi, zp)
        z0.append(zs)
        sols.append(solve_ivp(field, (0, T), zs, args=(load, exc), t_eval=np.linspace(0, T, n), **kw).y[0])
    Fg = brentq(lambda F: (F * sols[0] + E * sols[1]).min(), 1e-6, 10.0, xtol=1e-12)
    return Fg, lambda F: np.array([D, 0.0]) + F * z0[0] + E * z0[1]


# --------------------------------------------------------------------------
# dynamic mesh force: post-processing integrator (numpy, vectorised)
# --------------------------------------------------------------------------
def _vec_terms(m, t, plist):
    from ..ops import np_ops
    return m.terms(np_ops, t, plist)


def mesh_force_trace(model, P, x0, side0, periods, steps_per_period, record_states=False):
    """Integrate members from (x0, side0) at t = 0 for ``periods`` forcing periods with
    fixed-step RK4 on the kernel's grid and return F_m at every step end.

    P: (n, n_params) packed parameters (one row per member); x0: (n, 2); side0: (n, 2).
    Steps in which a member may cross a surface (the kernel's convex-hull test on the cubic
    Hermite interpolant of g) are redone for that member with the reference integrator's
    located step (:class:`gearti.integrate._Member`), which applies the impact resets.
    Returns dict(t (nsteps,), fm (n, nsteps), x (n, nsteps, 2) if record_states,
    x_final, side_final, crossings (n, n_surfaces, 2))."""
    from ..integrate import Scheme, _Member
    from ..ops import np_ops

    m = model
    P = np.asarray(P, dtype=float).reshape(-1, m.n_params)
    x = np.array(x0, dtype=float).reshape(-1, m.n_state).copy()
    side = np.array(side0, dtype=float).reshape(-1, m.n_surfaces).copy()
    n = x.shape[0]
    plist = [P[:, i] for i in range(m.n_params)]
    T = np.asarray(m.period_array(P), dtype=float)
    if not np.allclose(T, T[0]):
        raise ValueError("mesh_force_trace: members must share the forcing period (group them by w)")
    N = int(steps_per_period)
    h = T[0] / N
    scheme = Scheme(steps_per_period=N, transient=0, record=1)
    members = {}
    counts = np.zeros((n, m.n_surfaces, 2), dtype=np.int32)
    nsteps = int(periods) * N
    fm = np.empty((n, nsteps))
    xs = np.empty((n, nsteps, m.n_state)) if record_states else None

    def f(xv, c, sd):
        return np.array(m.rhs(np_ops, tuple(xv.T), c, tuple(sd.T), plist), dtype=float).T

    for j in range(nsteps):
        t = (j % N) * h
        c0 = _vec_terms(m, t, plist)
        ch = _vec_terms(m, t + 0.5 * h, plist)
        c1 = _vec_terms(m, t + h, plist)
        k1 = f(x, c0, side)
        k2 = f(x + 0.5 * h * k1, ch, side)
        k3 = f(x + 0.5 * h * k2, ch, side)
        k4 = f(x + h * k3, c1, side)
        x1 = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        f1 = f(x1, c1, side)
        need = np.zeros(n, dtype=bool)
        for k in range(m.n_surfaces):
            sk = side[:, k]
            g0 = np.asarray(m.surface(np_ops, k, tuple(x.T), plist), dtype=float)
            g1 = np.asarray(m.surface(np_ops, k, tuple(x1.T), plist), dtype=float)
            r0 = np.asarray(m.surface_rate(np_ops, k, tuple(x.T), tuple(k1.T), plist), dtype=float)
            r1 = np.asarray(m.surface_rate(np_ops, k, tuple(x1.T), tuple(f1.T), plist), dtype=float)
            d0 = np.maximum(sk * g0, 0.0)
            d1 = sk * g1
            need |= (d1 < 0) | (d0 + sk * r0 * h / 3.0 < 0) | (d1 - sk * r1 * h / 3.0 < 0)
        for i in np.flatnonzero(need):
            if i not in members:
                members[i] = _Member(m, P[i], scheme)
            xi_, _, si_, _ = members[i].advance(x[i].copy(), None, side[i].copy(), t, h, counts[i])
            x1[i] = xi_
            side[i] = si_
        x = x1
        cend = tuple(np.broadcast_to(np.asarray(cc, dtype=float), (n,)) for cc in c1)
        fm[:, j] = np.asarray(m.mesh_force(np_ops, tuple(x.T), cend, tuple(side.T), plist), dtype=float)
        if record_states:
            xs[:, j] = x
    out = dict(t=h * (np.arange(nsteps) + 1), fm=fm, x_final=x, side_final=side, crossings=counts)
    if record_states:
        out["x"] = xs
    return out


def mesh_force_stats(model, P, x0, side0, periods=16, steps_per_period=256):
    """min, max and amplitude (max - min)/2 of the dynamic mesh force per member over
    ``periods`` periods integrated from (x0, side0) (see :func:`mesh_force_trace`).
    Members with a non-finite state get NaN."""
    P = np.asarray(P, dtype=float).reshape(-1, model.n_params)
    x0 = np.asarray(x0, dtype=float).reshape(-1, model.n_state)
    side0 = np.asarray(side0, dtype=float).reshape(-1, model.n_surfaces)
    ok = np.all(np.isfinite(x0), axis=1)
    n = x0.shape[0]
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    T = np.asarray(model.period_array(P))
    for Tv in np.unique(T[ok]):
        sel = np.flatnonzero(ok & (T == Tv))
        r = mesh_force_trace(model, P[sel], x0[sel], side0[sel], periods, steps_per_period)
        lo[sel] = r["fm"].min(axis=1)
        hi[sel] = r["fm"].max(axis=1)
    return dict(fm_min=lo, fm_max=hi, fm_amp=0.5 * (hi - lo))


def add_mesh_force(path, periods=16, steps_per_period=None):
    """Alias of :func:`gearti.studies.mesh_force.add_mesh_force` (the archive driver
    moved there: model code does not read or write archives); kept for old callers."""
    from ..studies.mesh_force import add_mesh_force as add

    return add(path, periods, steps_per_period)
