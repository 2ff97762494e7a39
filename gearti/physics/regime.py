"""Lubrication regime from the film ratio.

* seed 000 ("Oil-Deficient Condition Combined Stiffness"): lambda = h_min / sigma with
  sigma the composite roughness; full film lambda >= 3, mixed 1 <= lambda < 3,
  boundary lambda < 1. Oil-deficient: h_min < 0.1 um, lambda < 1, combined stiffness
  tends to the dry contact stiffness.
* seed 003 (section 2): Lambda from the *central* film (Dowson-Toyoda/Hamrock-Dowson
  H_c = 3.06 G^0.56 U^0.69 W^-0.10) over the composite roughness; EHL Lambda >= 4,
  mixed 1 < Lambda < 4, boundary/dry Lambda <= 1.

The composite roughness is sigma = sqrt(sigma1^2 + sigma2^2) (RMS values).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["classify_mesh", "composite_roughness", "film_ratio", "regime_seed000", "regime_seed003", "fluid_load_fraction",
           "REGIMES"]

REGIMES = ("boundary", "mixed", "full")


def composite_roughness(sigma1, sigma2):
    """sqrt(sigma1^2 + sigma2^2) [m]."""
    return math.hypot(sigma1, sigma2)


def film_ratio(h, sigma):
    """lambda = h / sigma (seed 000 with h = h_min; seed 003 with h = h_c)."""
    if sigma <= 0:
        raise ValueError(f"sigma={sigma} must be > 0")
    return np.asarray(h, dtype=float) / sigma


def regime_seed000(lam):
    """0 boundary (lambda < 1), 1 mixed (1 <= lambda < 3), 2 full film (lambda >= 3) (seed 000)."""
    lam = np.asarray(lam, dtype=float)
    return np.where(lam >= 3.0, 2, np.where(lam >= 1.0, 1, 0))


def regime_seed003(Lam):
    """0 boundary/dry (Lambda <= 1), 1 mixed (1 < Lambda < 4), 2 EHL (Lambda >= 4) (seed 003)."""
    Lam = np.asarray(Lam, dtype=float)
    return np.where(Lam >= 4.0, 2, np.where(Lam > 1.0, 1, 0))


def fluid_load_fraction(lam, lam_boundary=1.0, lam_full=3.0):
    """Fraction chi of the load carried by the fluid film, used to weight the oil-film
    compliance in the combined stiffness (gearti model choice, not from the seeds):
    chi = 1 for lambda >= 3 (full film), 0 for lambda < 1 (boundary: asperities carry
    the load and the stiffness tends to the dry contact stiffness, seed 000), linear in
    between. Asperity contact compliance is taken as already covered by Ishikawa's
    Hertzian term d_p (the seed's "additional stiffness from random asperity contacts"
    is not modelled)."""
    lam = np.asarray(lam, dtype=float)
    return np.clip((lam - lam_boundary) / (lam_full - lam_boundary), 0.0, 1.0)


def classify_mesh(mesh_ds, lub):
    """Add film ratios and regimes to an :func:`gearti.physics.mesh.ehl_along_mesh` Dataset:
    ``lambda_min`` = h_min/sigma with seed 000's regime (0 boundary, 1 mixed, 2 full film) and
    ``Lambda_c`` = h_c/sigma with seed 003's regime (0 dry, 1 mixed, 2 EHL)."""
    sigma = lub.sigma
    lam = film_ratio(mesh_ds["h_min"].values, sigma)
    Lam = film_ratio(mesh_ds["h_c"].values, sigma)
    d = mesh_ds.copy()
    d["lambda_min"] = ("position", lam, {"units": "1", "long_name": "h_min / sigma (seed 000)"})
    d["regime_seed000"] = ("position", regime_seed000(lam), {"units": "1", "long_name": "0 boundary, 1 mixed, 2 full"})
    d["Lambda_c"] = ("position", Lam, {"units": "1", "long_name": "h_c / sigma (seed 003)"})
    d["regime_seed003"] = ("position", regime_seed003(Lam), {"units": "1", "long_name": "0 dry, 1 mixed, 2 EHL"})
    d.attrs["sigma_m"] = sigma
    return d
