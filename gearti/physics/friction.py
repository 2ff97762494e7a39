"""Tooth friction coefficients by lubrication regime (seed 003 section 2).

* EHL (Lambda >= 4): Xu, Kahraman et al. (2007), tribology.md §1 and seed 003:
  mu = e^f Ph^b2 |SR|^b3 Ve^b6 nu0^b7 R^b8,
  f = b1 + b4 |SR| Ph log10(nu0) + b5 exp(-|SR| Ph log10(nu0)) + b9 e^S.
  Units (tribology.md §1, magnitude test [D]): Ph in GPa, nu0 = dynamic inlet
  viscosity in cP (mPa s), Ve in m/s, R in m, S composite RMS roughness in um.
  Seed 003 writes (v_e/2)^b6 with v_e = u1 + u2 (it defines SR = 2 v_s / v_e), i.e. Ve
  is the mean entrainment velocity (u1+u2)/2; that is the default here
  (``ve="mean"``); ``ve="sum"`` uses u1+u2 (a <= 7 % effect, tribology.md). Seed 003
  prints "log" in f; log10 is used as in tribology.md §1.
* Mixed (1 < Lambda < 4): Benedict & Kelley (1961), tribology.md §2:
  mu = 0.0127 C_R log10(29.66 w' / (nu0 Vs Ve^2)), w' in N/m, nu0 in cP, Vs = |u1-u2|,
  Ve = u1+u2 (sum) in m/s. 29.66 is the SI/cP conversion of the original 3.17e8
  (lb/in, cP, in/s) [D]; seed 003 prints 29700, which equals 29.66e3, i.e. w' in N/mm.
  Roughness factor: seed 003 C_R = 1.13/(1.13 - S_avg) (S in um); the conversion of the
  original 50/(50 - S[uin]) gives 1.27/(1.27 - S) [D]. Default "1.13" (seed 003),
  selectable ``roughness_factor=1.27``.
* Boundary (Lambda <= 1): constant mu_B (seed 003), default 0.1.
* Lambda = h_c / sigma with Dowson-Toyoda h_c (seed 003) or a numerical h_c.

Friction arms: the friction force acts perpendicular to the line of action at the
contact point, so its arm about each gear centre is the distance from that gear's
base tangent point: S_p = s (= R1), S_g = N1N2 - s (= R2); direction lambda =
sgn(u1 - u2) (seed 003 lambda_m = sgn(v_ms)).
"""
from __future__ import annotations

import math

import numpy as np

from .regime import regime_seed003

__all__ = ["friction_mesh_cycle", "XU_B", "xu_kahraman", "benedict_kelley", "boundary_friction", "friction_coefficient",
           "friction_along_mesh", "friction_arms", "equivalent_friction_arm"]

# Xu et al. (2007) b1..b9 (tribology.md §1, Table)
XU_B = (-8.916465, 1.03303, 1.036077, -0.354068, 2.812084, -0.100601, 0.752755, -0.390958, 0.620305)


def xu_kahraman(SR, Ph_GPa, Ve, nu0_cP, R, S_um):
    """Xu-Kahraman EHL friction coefficient (units in the module docstring)."""
    b1, b2, b3, b4, b5, b6, b7, b8, b9 = XU_B
    SR = np.abs(np.asarray(SR, dtype=float))
    L = np.log10(nu0_cP)
    f = b1 + b4 * SR * Ph_GPa * L + b5 * np.exp(-SR * Ph_GPa * L) + b9 * np.exp(S_um)
    return np.exp(f) * Ph_GPa**b2 * SR**b3 * np.asarray(Ve, float) ** b6 * nu0_cP**b7 * np.asarray(R, float) ** b8


def benedict_kelley(w, nu0_cP, Vs, Ve_sum, S_avg_um, roughness_factor=1.13, constant=29.66):
    """Benedict-Kelley mixed friction 0.0127 C_R log10(29.66 w'/(nu0 Vs Ve^2)) (module docstring).

    C_R = c/(c - S_avg) with c = ``roughness_factor`` (1.13 seed 003, 1.27 original)."""
    c = float(roughness_factor)
    if not S_avg_um < c:
        raise ValueError(f"S_avg={S_avg_um} um must be < {c} um for the roughness factor")
    CR = c / (c - S_avg_um)
    Vs = np.maximum(np.abs(np.asarray(Vs, dtype=float)), 1e-12)
    return 0.0127 * CR * np.log10(constant * np.asarray(w, float) / (nu0_cP * Vs * np.asarray(Ve_sum, float) ** 2))


def boundary_friction(mu_B=0.1, shape=()):
    """Constant boundary/dry friction mu_B (seed 003)."""
    return np.full(shape, float(mu_B))


def friction_coefficient(Lam, SR, Ph_GPa, u_m, u_s, nu0_cP, R, w, S_um, S_avg_um, mu_B=0.1,
                         ve="mean", roughness_factor=1.13):
    """Regime-switched friction coefficient (seed 003): EHL for Lambda >= 4 (Xu), mixed for
    1 < Lambda < 4 (Benedict-Kelley), mu_B for Lambda <= 1. Returns (mu, regime)."""
    reg = regime_seed003(Lam)
    Ve = u_m if ve == "mean" else 2 * u_m
    mu_e = xu_kahraman(SR, Ph_GPa, Ve, nu0_cP, R, S_um)
    mu_m = benedict_kelley(w, nu0_cP, u_s, 2 * u_m, S_avg_um, roughness_factor=roughness_factor)
    mu = np.where(reg == 2, mu_e, np.where(reg == 1, mu_m, mu_B))
    return mu, reg


def friction_arms(gear, s):
    """Friction arms [m]: pinion S_p = s, gear S_g = N1N2 - s (module docstring)."""
    s = np.asarray(s, dtype=float)
    return s, gear.N1N2 - s


def equivalent_friction_arm(gear, s, I1=None, I2=None):
    """Dimensionless arm g(t) of seed 003's [1 + g lambda mu] factor for the relative coordinate
    x = R_bp th_p - R_bg th_g: g = (R_bp S_p/I_p + R_bg S_g/I_g)/(R_bp^2/I_p + R_bg^2/I_g)
    (derived from seed 003's drive-side equations of motion)."""
    if I1 is None or I2 is None:
        I1, I2 = gear.inertia()
    Sp, Sg = friction_arms(gear, s)
    return (gear.rb1 * Sp / I1 + gear.rb2 * Sg / I2) / (gear.rb1**2 / I1 + gear.rb2**2 / I2)


def friction_along_mesh(gear, lub, op, n=101, h_c=None, mu_B=0.1, ve="mean", roughness_factor=1.13,
                        sharing="stiffness", regime_override=None, s=None):
    """Friction coefficient along the path of contact A..E.

    Lambda from the Dowson-Toyoda central film (seed 003) unless ``h_c`` (array over the n
    positions, e.g. from :func:`gearti.physics.mesh.ehl_along_mesh`) is given.
    ``regime_override`` in {None, "ehl", "mixed", "boundary"} forces one model (seed 003's
    comparison of EHL / ML / dry); ``s`` overrides the positions. Returns Dataset over s with
    mu, regime, Lambda, lambda direction, arms S_p, S_g and the equivalent arm g."""
    import xarray as xr
    from .ehl import dimensionless_groups, dowson_toyoda, hertz
    from .mesh import pair_load
    from .geometry import kinematics
    s = np.linspace(gear.s_A, gear.s_E, int(n)) if s is None else np.asarray(s, dtype=float)
    w, R, ur = pair_load(gear, op, s, sharing=sharing)
    _, _, _, u1, u2, _, us, srr = kinematics(gear, op, s)
    W, U, G = dimensionless_groups(w, R, ur, gear.Ep, lub.eta0, lub.alpha_pv)
    hc = dowson_toyoda(W, U, G) * R if h_c is None else np.asarray(h_c, float)
    Lam = hc / lub.sigma
    pH = np.array([hertz(wi, Ri, gear.Ep)[1] for wi, Ri in zip(w, R)])
    S_um = lub.sigma * 1e6
    S_avg_um = 0.5 * (lub.sigma1 + lub.sigma2) * 1e6
    nu0 = lub.eta0 * 1e3
    if regime_override is not None:
        Lam = np.full_like(Lam, {"ehl": 10.0, "mixed": 2.0, "boundary": 0.5}[regime_override])
    mu, reg = friction_coefficient(Lam, srr, pH / 1e9, ur, us, nu0, R, w, S_um, S_avg_um, mu_B=mu_B, ve=ve,
                                   roughness_factor=roughness_factor)
    Sp, Sg = friction_arms(gear, s)
    g = equivalent_friction_arm(gear, s)
    return xr.Dataset(
        {"mu": ("s", mu, {"units": "1", "long_name": "friction coefficient"}),
         "regime": ("s", reg, {"units": "1", "long_name": "0 boundary, 1 mixed, 2 EHL (seed 003)"}),
         "Lambda": ("s", Lam, {"units": "1", "long_name": "h_c / sigma"}),
         "direction": ("s", np.sign(u1 - u2), {"units": "1", "long_name": "sgn(u1 - u2)"}),
         "S_p": ("s", Sp, {"units": "m", "long_name": "pinion friction arm"}),
         "S_g": ("s", Sg, {"units": "m", "long_name": "gear friction arm"}),
         "g": ("s", g, {"units": "1", "long_name": "equivalent dimensionless friction arm (seed 003)"}),
         "w": ("s", w, {"units": "N/m"}), "pH": ("s", pH, {"units": "Pa"}),
         "srr": ("s", srr, {"units": "1"}), "u_r": ("s", ur, {"units": "m/s"}), "u_s": ("s", us, {"units": "m/s"})},
        coords={"s": ("s", s, {"units": "m", "long_name": "contact point from N1"})},
        attrs={"mu_B": mu_B, "ve": ve, "roughness_factor": roughness_factor},
    )


def friction_mesh_cycle(gear, lub, op, n_phase=64, **kw):
    """Friction over one mesh period for each tooth pair (phase = t/T_m, t = 0 when a pair
    enters at A, as :func:`gearti.physics.stiffness.mesh_stiffness`). Returns Dataset over
    (phase, pair) with mu, direction, regime and the arms (NaN / 0 when out of contact)."""
    import xarray as xr
    phase = np.arange(int(n_phase)) / int(n_phase)
    sp = gear.s_A + (phase[:, None] + np.arange(2)[None, :]) * gear.pb
    inc = sp <= gear.s_E + 1e-15
    ds = friction_along_mesh(gear, lub, op, s=sp[inc], **kw)
    dims = ("phase", "pair")
    out = {}
    for k in ("mu", "direction", "regime", "S_p", "S_g", "Lambda"):
        a = np.full(sp.shape, np.nan)
        a[inc] = ds[k].values
        out[k] = (dims, a, dict(ds[k].attrs))
    out["in_contact"] = (dims, inc.astype(np.int8), {"units": "1"})
    return xr.Dataset(out, coords={"phase": ("phase", phase, {"units": "1", "long_name": "t / T_mesh"}),
                                   "pair": ("pair", np.arange(2), {"units": "1"})}, attrs=dict(ds.attrs))
