"""Precomputed friction factors of seed 003's multi-state model over one mesh cycle.

Seed 003 multiplies the mesh force by ``[1 + g_m(t) lambda_m(t) mu_m(t)]`` in
drive-side contact and by ``[1 + g_i(t) lambda_i(t) mu_i(t)]`` in back-side
contact. This module tabulates the products

    Phi_m(theta) = sum_j  f_j  g(s_j)  lambda(s_j)  mu(s_j)        (drive side)
    Phi_i(theta) = sum_j  f_j' g(s_j') lambda_i(s_j') mu(s_j')     (back side)

over the mesh angle theta = w tau (mod 2 pi) for each friction model of seed 003
section 2 and returns them as truncated Fourier series, whose coefficients are
model parameters of :mod:`gearti.models.multistate003`: the kernel evaluates a
cosine series (tabulated once per parameter point), it never re-evaluates the
friction physics.

Friction models (``FRICTION_MODELS``, numeric id in brackets)
-------------------------------------------------------------
* ``none`` [0]: Phi = 0.
* ``ehl`` [1]: Xu-Kahraman everywhere (:func:`gearti.physics.friction.xu_kahraman`).
* ``mixed`` [2]: Benedict-Kelley everywhere, capped at ``mu_cap`` (default
  ``mu_B``): the Benedict-Kelley log(1/V_s) is singular at the pitch point
  (V_s = 0), where a mixed film carries no more than boundary friction.
* ``dry`` [3]: the constant boundary coefficient mu_B (default 0.1).
* ``auto`` [4]: regime by the film parameter Lambda = h_c / sigma from the
  Dowson-Toyoda central film along the path of contact (seed 003: EHL for
  Lambda >= 4, mixed for 1 < Lambda < 4, dry for Lambda <= 1), mixed capped as above.
  With the assumed seed 003 lubricant and operating point
  (:func:`gearti.physics.geometry.seed003_lubricant`, ``seed003_operating``)
  Lambda is about 3.1-3.3 along the whole path, so ``auto`` selects mixed friction.

Choices stated here (seed 003 gives none of them)
------------------------------------------------
* Several pairs in contact: each pair j carries the load fraction f_j of the
  Ishikawa stiffness sharing (:func:`gearti.physics.mesh.pair_load`); its friction
  torque adds with its own direction and arm, so the factor is the
  load-weighted sum above (seed 003 writes one mu_m(t) for "the mesh point").
* Arm: g = (r_b1 S_p/I_1 + r_b2 S_g/I_2)/(r_b1^2/I_1 + r_b2^2/I_2)
  (:func:`gearti.physics.friction.equivalent_friction_arm`); for the identical
  gears of seed 003 Table 1 it is constant, g = N1N2 / (2 r_b) = tan(alpha_w) = 0.364.
* Direction: lambda = sgn(u1 - u2) on the drive side (seed 003's sgn(v_ms)):
  -1 before the pitch point, +1 after it. The back-side path is traversed from the
  pinion tip to the gear tip (mirror image of the drive side with reversed
  rotation), s'(t) = s_E - (phase + j) p_b; with the normal force of seed 003's
  back-side equations the friction torques enter its [1 + g_i lambda_i mu_i] with
  lambda_i = -sgn(u1 - u2) (derivation in the model docstring). For identical gears
  Phi_i = Phi_m at the same mesh phase.
* Mesh phase: theta = w tau, the stiffness 1 + kappa cos(w tau) is largest at
  theta = 0, placed at the middle of the double-tooth zone: mesh phase
  phase = theta / 2 pi + (eps_alpha - 1)/2, phase = 0 when a pair enters at A
  (``phase0`` overrides). The back-side mesh phase lags by ``back_phase`` (fraction
  of a mesh period; it depends on tooth thickness and backlash, default 0).
* Friction coefficients at the nominal operating load (T1 of the operating point);
  their variation with the dynamic load is not modelled.

Discontinuity and smoothing
---------------------------
lambda flips sign where a pair passes the pitch point, and pairs enter and leave
contact with a finite load fraction, so Phi(theta) jumps several times per mesh
cycle; a Fourier series of the jumps converges as 1/k with Gibbs overshoot. The
tables are therefore *smoothed honestly*: Phi is tabulated on ``n_phase`` points,
convolved with a periodic Gaussian of standard deviation ``smooth`` (a fraction
of the mesh period; default 0.025, i.e. each jump becomes an erf ramp of about 6 %
of the mesh period, 10 % - 90 %), and the Fourier coefficients of the smoothed
function are kept up to ``n_harm`` (default 16; each harmonic costs Taichi
compile time at every inlined evaluation of the terms). With these defaults the
truncated tail is at most 1.3e-4 (dry; 9e-5 mixed, 2e-5 EHL) against jumps of up
to 0.07, reported as ``truncation_error`` and checked against a 400-harmonic
series in the tests; ``smooth = 0`` returns the raw (Gibbs-ringing) series.
Smoothing lowers the sharp Benedict-Kelley peak at the pitch point (raw max
0.035, series 0.023) and the EHL one (0.0105 -> 0.0079); dry friction (pure
jumps) keeps its plateaus (0.0364).
The equivalent physical reading is a
regularised friction direction near zero sliding (a common tanh(v_s/v_0) law)
and a short load transfer at pair entry and exit.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

__all__ = ["FRICTION_MODELS", "N_HARM", "FrictionTable", "friction_table", "fourier_coefficients",
           "fourier_eval", "model_friction_params", "friction_id"]

FRICTION_MODELS = ("none", "ehl", "mixed", "dry", "auto")
N_HARM = 16         # harmonics kept per side (the model's parameter layout)
SMOOTH = 0.025       # default Gaussian smoothing, fraction of the mesh period


def friction_id(kind) -> int:
    """Numeric id of a friction model name (or a valid id)."""
    if isinstance(kind, str):
        if kind not in FRICTION_MODELS:
            raise ValueError(f"friction model {kind!r}; valid: {', '.join(FRICTION_MODELS)}")
        return FRICTION_MODELS.index(kind)
    i = int(round(float(kind)))
    if i != float(kind) or not 0 <= i < len(FRICTION_MODELS):
        raise ValueError(f"friction id {kind!r} must be an integer 0..{len(FRICTION_MODELS) - 1} "
                         f"({', '.join(f'{k}={n}' for k, n in enumerate(FRICTION_MODELS))})")
    return i


def fourier_coefficients(y, n_harm=N_HARM, smooth=SMOOTH):
    """Coefficients (a0, a[1..n], b[1..n]) of y(theta) ~ a0 + sum a_k cos k theta + b_k sin k theta
    from samples y on theta = 2 pi i / n (i = 0..n-1), after convolution with a periodic
    Gaussian of standard deviation ``smooth`` (fraction of the period).

    The sampled signal is treated as piecewise constant on its cells (the coefficients of the
    cell-averaged step function, sinc factor), so a tabulated jump lands where it is and not
    half a cell off. Returns also the truncation bound sum_{k > n_harm} |c_k| of the smoothed
    series estimated from the sampled spectrum."""
    y = np.asarray(y, dtype=float)
    n = y.size
    c = np.fft.rfft(y) / n                                   # c_k, k = 0..n/2
    k = np.arange(c.size)
    # sample i holds the cell [i, i+1)/n: coefficient of the step function = c_k e^{-i pi k/n} sinc(k/n)
    c = c * np.exp(-1j * np.pi * k / n) * np.sinc(k / n)
    if smooth > 0:
        c = c * np.exp(-2.0 * (np.pi * k * smooth) ** 2)
    a0 = c[0].real
    a = 2.0 * c[1:n_harm + 1].real
    b = -2.0 * c[1:n_harm + 1].imag
    tail = float(2.0 * np.abs(c[n_harm + 1:]).sum())
    return a0, a, b, tail


def fourier_eval(a0, a, b, theta):
    """a0 + sum_k a_k cos k theta + b_k sin k theta."""
    theta = np.asarray(theta, dtype=float)
    k = np.arange(1, len(a) + 1)
    ang = theta[..., None] * k
    return a0 + (np.cos(ang) * a).sum(-1) + (np.sin(ang) * b).sum(-1)


@dataclass
class FrictionTable:
    """One friction model over a mesh cycle: tabulated and Fourier form.

    theta: mesh angle grid (n_phase,), 0..2 pi; phi_drive / phi_back: the tabulated
    factors g lambda mu summed over pairs (raw, before smoothing); coef_drive /
    coef_back: (a0, a, b) of the smoothed series; truncation_error: bound of the
    series tail beyond n_harm; data: xarray Dataset with the per-pair mu, lambda,
    load fraction, arm and regime for plots."""

    kind: str
    theta: np.ndarray
    phi_drive: np.ndarray
    phi_back: np.ndarray
    coef_drive: tuple
    coef_back: tuple
    smooth: float
    n_harm: int
    truncation_error: float
    data: object = field(repr=False, default=None)

    def drive(self, theta):
        return fourier_eval(*self.coef_drive, theta)

    def back(self, theta):
        return fourier_eval(*self.coef_back, theta)

    def params(self) -> dict:
        """Model parameters of :mod:`gearti.models.multistate003` (fm*, fb*)."""
        out = {}
        for tag, (a0, a, b) in (("fm", self.coef_drive), ("fb", self.coef_back)):
            out[f"{tag}0"] = float(a0)
            for k in range(1, self.n_harm + 1):
                out[f"{tag}c{k}"] = float(a[k - 1])
                out[f"{tag}s{k}"] = float(b[k - 1])
        return out


def _side_profile(kind, gear, lub, op, phase, back, mu_B, mu_cap, sharing):
    """Per-pair (s, in_contact, frac, mu, lam, g, regime) at mesh phases ``phase`` (n,)."""
    from .friction import friction_along_mesh

    j = np.arange(2)[None, :]
    if not back:
        s = gear.s_A + (phase[:, None] + j) * gear.pb
        inc = s <= gear.s_E + 1e-15
    else:
        s = gear.s_E - (phase[:, None] + j) * gear.pb
        inc = s >= gear.s_A - 1e-15
    shape = s.shape
    mu = np.zeros(shape)
    lam = np.zeros(shape)
    frac = np.zeros(shape)
    g = np.zeros(shape)
    reg = np.full(shape, -1)
    if kind != "none":
        override = {"ehl": "ehl", "mixed": "mixed", "dry": "boundary", "auto": None}[kind]
        ds = friction_along_mesh(gear, lub, op, s=s[inc], mu_B=mu_B, sharing=sharing, regime_override=override)
        m = ds["mu"].values
        if kind in ("mixed", "auto"):
            cap = mu_B if mu_cap is None else mu_cap
            m = np.where(ds["regime"].values == 1, np.minimum(m, cap), m)
        mu[inc] = m
        d = ds["direction"].values
        lam[inc] = -d if back else d
        g[inc] = ds["g"].values
        reg[inc] = ds["regime"].values
    # load sharing between the pairs in contact (Ishikawa pair stiffness or equal)
    from .stiffness import ishikawa_pair_stiffness
    if sharing == "stiffness":
        k = np.where(inc, ishikawa_pair_stiffness(gear, np.where(inc, s, gear.s_pitch)), 0.0)
    else:
        k = inc.astype(float)
    frac = k / k.sum(axis=1, keepdims=True)
    return s, inc, frac, mu, lam, g, reg


def friction_table(kind="ehl", gear=None, lub=None, op=None, n_phase=2048, n_harm=N_HARM, smooth=SMOOTH,
                   phase0=None, back_phase=0.0, mu_B=0.1, mu_cap=None, sharing="stiffness") -> FrictionTable:
    """Tabulate Phi_m and Phi_i for friction model ``kind`` (module docstring).

    gear / lub / op default to seed 003 Table 1 with the assumed lubricant and
    operating point (:mod:`gearti.physics.geometry`)."""
    import xarray as xr
    from .geometry import seed003_lubricant, seed003_operating, seed003_table1

    kind = FRICTION_MODELS[friction_id(kind)]
    gear = seed003_table1() if gear is None else gear
    lub = seed003_lubricant() if lub is None else lub
    op = seed003_operating() if op is None else op
    if phase0 is None:
        phase0 = 0.5 * (gear.eps_alpha - 1.0)
    theta = 2.0 * np.pi * np.arange(int(n_phase)) / int(n_phase)
    out = {}
    phis = {}
    for back in (False, True):
        ph = np.mod(theta / (2 * np.pi) + phase0 + (back_phase if back else 0.0), 1.0)
        s, inc, frac, mu, lam, g, reg = _side_profile(kind, gear, lub, op, ph, back, mu_B, mu_cap, sharing)
        tag = "back" if back else "drive"
        phis[tag] = (frac * g * lam * mu).sum(axis=1)
        dims = ("theta", "pair")
        out.update({f"s_{tag}": (dims, np.where(inc, s, np.nan), {"units": "m"}),
                    f"frac_{tag}": (dims, frac, {"units": "1", "long_name": "load fraction"}),
                    f"mu_{tag}": (dims, np.where(inc, mu, np.nan), {"units": "1"}),
                    f"lambda_{tag}": (dims, lam, {"units": "1", "long_name": "friction direction"}),
                    f"g_{tag}": (dims, g, {"units": "1", "long_name": "equivalent friction arm"}),
                    f"regime_{tag}": (dims, reg, {"units": "1", "long_name": "0 dry, 1 mixed, 2 EHL, -1 none"}),
                    f"phi_{tag}": ("theta", phis[tag], {"units": "1", "long_name": "g lambda mu (raw)"})})
    cd = fourier_coefficients(phis["drive"], n_harm, smooth)
    cb = fourier_coefficients(phis["back"], n_harm, smooth)
    ds = xr.Dataset(out, coords={"theta": ("theta", theta, {"units": "rad", "long_name": "mesh angle w tau"}),
                                 "pair": ("pair", np.arange(2))},
                    attrs={"kind": kind, "phase0": phase0, "back_phase": back_phase, "mu_B": mu_B,
                           "smooth": smooth, "n_harm": n_harm, "gear": gear.name, "lubricant": lub.name,
                           "T1": op.T1, "n1": op.n1})
    return FrictionTable(kind, theta, phis["drive"], phis["back"], cd[:3], cb[:3], smooth, n_harm,
                         max(cd[3], cb[3]), ds)


@lru_cache(maxsize=None)
def _cached_params(kid: int) -> tuple:
    return tuple(sorted(friction_table(FRICTION_MODELS[kid]).params().items()))


def model_friction_params(kind) -> dict:
    """The fm*/fb* parameter values of the default seed 003 table for ``kind`` (cached)."""
    return dict(_cached_params(friction_id(kind)))
