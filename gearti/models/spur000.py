"""Seed 000: dimensionless lubricated spur pair with backlash (1 DOF).

Source: seed 000, "Dynamic Model of Lubricated Spur Gear System",
dimensionless equation of motion

    X'' + 2 xi X' + K(tau) f(X) = Fm + E w^2 cos(w tau)

with the backlash dead-zone f(X) = X - D (X > D), 0 (|X| <= D), X + D
(X < -D) (seed 000, backlash function) and the combined stiffness
K(tau) = k_z / k_av written as a Fourier series in the mesh phase
(seed 000's first-order fit k_z = k_av + k_ha cos(w t + phi), extended to
order 8 as in seed 002):

    K(tau) = 1 + sum_{k=1..8} kc_k cos(k w tau) + ks_k sin(k w tau).

``kappa`` is accepted as an alias of ``kc1`` (the 1 + kappa cos(w tau)
default form).

Defaults: seed 000's lubricated setting (section "Effect of Meshing
Frequency Under Lubricated Conditions": D = 0.2, Fm = 0.1, epsilon = 0.2,
xi = 0.05) with kc1 = kappa = 0.18. The seed prints no value of k_ha/k_av;
0.18 is the value at which its Table 4 is reproduced (GR1 to 1.3e-7, the SN
points to 1e-8, docs/continuation.md), so a spec that sets nothing runs the
seed's case. The other harmonics default to 0 (the seed's first-order fit).
``gearti info`` lists every parameter an archive left at its default.
"""
from __future__ import annotations

import math

import numpy as np

from . import register
from .base import GearModel, Param

NH = 8  # stiffness harmonics
KAPPA_SEED = 0.18  # k_ha/k_av reproducing seed 000 Table 4 (module docstring)


def _zero(c) -> bool:
    """A coefficient known to be exactly zero here (a number or numpy array;
    never a Taichi expression or a dual number, which are kept)."""
    if isinstance(c, (int, float)):
        return c == 0
    return isinstance(c, np.ndarray) and c.dtype.kind == "f" and not np.any(c)


def _harmonic_params():
    out = []
    for k in range(1, NH + 1):
        out.append(Param(f"kc{k}", KAPPA_SEED if k == 1 else 0.0, "1", -1.0, 1.0,
                         f"stiffness harmonic {k}, cosine part (k_c{k}/k_av)"))
    for k in range(1, NH + 1):
        out.append(Param(f"ks{k}", 0.0, "1", -1.0, 1.0, f"stiffness harmonic {k}, sine part (k_s{k}/k_av)"))
    return out


@register
class Spur000(GearModel):
    name = "spur000"
    title = "Lubricated spur gear pair with backlash, 1 DOF (seed 000)"
    source = "seed 000, 'Dynamic Model of Lubricated Spur Gear System', dimensionless equation and f(X)"
    state_names = ("X", "V")
    state_units = ("b_c", "b_c*omega_n")
    params = (
        Param("w", 1.0, "omega_h/omega_n", 0.0, 50.0, "mesh frequency ratio", low_open=True),
        Param("xi", 0.05, "1", 0.0, 1.0, "damping ratio", high_open=True),
        Param("Fm", 0.1, "b_c*k_av", -1000.0, 1000.0, "mean load"),
        Param("E", 0.2, "b_c", 0.0, 100.0, "static transmission error amplitude (epsilon)"),
        Param("D", 0.2, "b_c", 0.0, 100.0, "backlash half-width"),
        *_harmonic_params(),
    )
    aliases = {"kappa": "kc1"}
    term_names = ("K", "F")
    surfaces = ("X=+D", "X=-D")
    # n-p-q: p counts X=+D crossings leaving drive-side contact (g0 decreasing),
    # q counts X=-D crossings entering back-side contact (g1 decreasing).
    npq_surfaces = ((0, -1), (1, -1))
    affine_state = True  # linear in (X, V) on each side of the gap: steps by table (gearti.kernels.builder)

    def period(self, pdict):
        return 2.0 * math.pi / pdict["w"]

    def terms(self, ops, t, p):
        w = p[self.ix["w"]]
        c1, s1 = ops.let(ops.cos(w * t)), ops.let(ops.sin(w * t))
        # harmonics by the angle-addition recurrence: two trig calls in all;
        # on the numpy path the recurrence stops after the last harmonic with a
        # nonzero coefficient (same values: the skipped terms are exact zeros)
        top = NH
        while top > 1 and all(_zero(p[self.ix[f"{cs}{top}"]]) for cs in ("kc", "ks")):
            top -= 1
        ck, sk = c1, s1
        K = 1.0 + p[self.ix["kc1"]] * c1 + p[self.ix["ks1"]] * s1
        for k in range(2, top + 1):
            ck, sk = ops.let(ck * c1 - sk * s1), ops.let(sk * c1 + ck * s1)
            K = K + p[self.ix[f"kc{k}"]] * ck + p[self.ix[f"ks{k}"]] * sk
        F = p[self.ix["Fm"]] + p[self.ix["E"]] * w * w * c1
        return (K, F)

    def _f(self, ops, X, side, p):
        D = p[self.ix["D"]]
        return ops.where(side[0] > 0, X - D, ops.where(side[1] < 0, X + D, 0.0 * X))

    def rhs(self, ops, x, c, side, p):
        X, V = x[0], x[1]
        K, F = c[0], c[1]
        return (V, F - 2.0 * p[self.ix["xi"]] * V - K * self._f(ops, X, side, p))

    def jvp(self, ops, x, dx, c, side, p):
        K = c[0]
        slope = ops.where(side[0] > 0, 1.0, ops.where(side[1] < 0, 1.0, 0.0))
        return (dx[1], -2.0 * p[self.ix["xi"]] * dx[1] - K * slope * dx[0])

    def surface(self, ops, k, x, p):
        D = p[self.ix["D"]]
        return x[0] - D if k == 0 else x[0] + D

    def surface_rate(self, ops, k, x, f, p):
        return f[0]

    def surface_grad(self, k, x, p):
        return (1.0, 0.0)

    # analytic results used by tests and continuation seeds --------------
    @staticmethod
    def linear_amplitude(w, xi, E):
        """Steady amplitude of X about Fm + D for kappa = 0 in permanent
        drive-side contact: E w^2 / sqrt((1 - w^2)^2 + (2 xi w)^2)."""
        return E * w**2 / math.sqrt((1 - w**2) ** 2 + (2 * xi * w) ** 2)
