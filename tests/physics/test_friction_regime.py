"""Friction models against hand-computed values; regime thresholds."""
import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from gearti.physics import friction as fr
from gearti.physics import regime as rg
from gearti.physics import geometry as geo


def _xu_hand(SR, Ph, Ve, nu0, R, S):
    b = (-8.916465, 1.03303, 1.036077, -0.354068, 2.812084, -0.100601, 0.752755, -0.390958, 0.620305)
    f = b[0] + b[3] * abs(SR) * Ph * math.log10(nu0) + b[4] * math.exp(-abs(SR) * Ph * math.log10(nu0)) \
        + b[8] * math.exp(S)
    return math.exp(f) * Ph ** b[1] * abs(SR) ** b[2] * Ve ** b[5] * nu0 ** b[6] * R ** b[7]


def test_xu_kahraman_reference_magnitude():
    # tribology.md §1 magnitude test: SR 0.2, Ph 1 GPa, Ve 10 m/s, nu0 10 cP, R 0.01 m, S 0.3 um -> 0.0148
    mu = float(fr.xu_kahraman(0.2, 1.0, 10.0, 10.0, 0.01, 0.3))
    assert mu == pytest.approx(0.0148, abs=5e-5)
    assert mu == pytest.approx(_xu_hand(0.2, 1.0, 10.0, 10.0, 0.01, 0.3), rel=1e-12)


@given(st.floats(0.01, 1.0), st.floats(0.3, 2.5), st.floats(0.5, 20), st.floats(5, 200), st.floats(0.002, 0.05),
       st.floats(0.05, 1.0))
def test_xu_kahraman_matches_hand_formula(SR, Ph, Ve, nu0, R, S):
    assert float(fr.xu_kahraman(SR, Ph, Ve, nu0, R, S)) == pytest.approx(_xu_hand(SR, Ph, Ve, nu0, R, S), rel=1e-10)
    assert float(fr.xu_kahraman(-SR, Ph, Ve, nu0, R, S)) == pytest.approx(_xu_hand(SR, Ph, Ve, nu0, R, S), rel=1e-10)


def test_benedict_kelley_hand_values():
    w, nu0, Vs, Ve, S = 4e5, 75.0, 1.5, 5.0, 0.2
    hand113 = 0.0127 * (1.13 / (1.13 - S)) * math.log10(29.66 * w / (nu0 * Vs * Ve**2))
    hand127 = 0.0127 * (1.27 / (1.27 - S)) * math.log10(29.66 * w / (nu0 * Vs * Ve**2))
    assert float(fr.benedict_kelley(w, nu0, Vs, Ve, S)) == pytest.approx(hand113, rel=1e-12)
    assert float(fr.benedict_kelley(w, nu0, Vs, Ve, S, roughness_factor=1.27)) == pytest.approx(hand127, rel=1e-12)
    assert hand113 == pytest.approx(0.05594, abs=2e-5)
    # the SI/cP constant is the conversion of 3.17e8 (lb/in, cP, in/s)
    lbin, ins = 4.4482216152605 / 0.0254, 1 / 0.0254
    assert 3.17e8 / (lbin * ins**3) == pytest.approx(29.66, abs=0.01)
    with pytest.raises(ValueError):
        fr.benedict_kelley(w, nu0, Vs, Ve, 1.2)


def test_regime_thresholds():
    lam = np.array([0.5, 0.999, 1.0, 2.9, 3.0, 5.0])
    np.testing.assert_array_equal(rg.regime_seed000(lam), [0, 0, 1, 1, 2, 2])
    Lam = np.array([0.5, 1.0, 1.01, 3.99, 4.0, 6.0])
    np.testing.assert_array_equal(rg.regime_seed003(Lam), [0, 0, 1, 1, 2, 2])
    assert rg.composite_roughness(0.3e-6, 0.4e-6) == pytest.approx(0.5e-6)
    np.testing.assert_allclose(rg.fluid_load_fraction([0.5, 1, 2, 3, 4]), [0, 0, 0.5, 1, 1])


def test_friction_coefficient_switches_models():
    args = dict(SR=0.3, Ph_GPa=1.2, u_m=3.0, u_s=0.9, nu0_cP=60.0, R=0.007, w=4e5, S_um=0.28, S_avg_um=0.2)
    mu, reg = fr.friction_coefficient(np.array([5.0, 2.0, 0.5]), **args, mu_B=0.12)
    np.testing.assert_array_equal(reg, [2, 1, 0])
    assert mu[0] == pytest.approx(_xu_hand(0.3, 1.2, 3.0, 60.0, 0.007, 0.28), rel=1e-12)   # Ve = mean
    hand = 0.0127 * 1.13 / (1.13 - 0.2) * math.log10(29.66 * 4e5 / (60 * 0.9 * 6.0**2))    # Ve = sum
    assert mu[1] == pytest.approx(hand, rel=1e-12)
    assert mu[2] == 0.12


def test_friction_along_mesh_and_arms():
    g, lub, op = geo.seed000_table3(), geo.seed000_lubricant(), geo.seed000_operating()
    ds = fr.friction_along_mesh(g, lub, op, n=21)
    np.testing.assert_allclose(ds["S_p"] + ds["S_g"], g.N1N2, rtol=1e-12)
    d = ds["direction"].values
    s = ds["s"].values
    assert np.all(d[s < g.s_pitch - 1e-6] == -1) and np.all(d[s > g.s_pitch + 1e-6] == 1)
    assert np.all((ds["mu"] > 0) & (ds["mu"] < 0.2))
    for v in list(ds.data_vars) + list(ds.coords):
        assert "units" in ds[v].attrs, v
    # seed 003 comparison: boundary > mixed > EHL friction on average (seed 003 Case 1 ordering)
    m = {r: float(fr.friction_along_mesh(g, lub, op, n=21, regime_override=r)["mu"].mean())
         for r in ("ehl", "mixed", "boundary")}
    assert m["ehl"] < m["mixed"] < m["boundary"]


def test_friction_mesh_cycle_and_classify_mesh():
    from gearti.physics.mesh import ehl_along_mesh
    g, lub, op = geo.seed000_table3(), geo.seed000_lubricant(), geo.seed000_operating()
    fc = fr.friction_mesh_cycle(g, lub, op, n_phase=20)
    inc = fc["in_contact"].values.astype(bool)
    assert np.all(np.isfinite(fc["mu"].values[inc])) and np.all(np.isnan(fc["mu"].values[~inc]))
    me = ehl_along_mesh(g, lub, op, n=8, N=200, keep_profiles=False)
    cl = rg.classify_mesh(me, lub)
    np.testing.assert_allclose(cl["lambda_min"], me["h_min"] / lub.sigma)
    np.testing.assert_array_equal(cl["regime_seed000"], rg.regime_seed000(cl["lambda_min"].values))
