"""Mesh stiffness (Ishikawa), ISO 6336-1, oil film, combined stiffness, Fourier fit."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.integrate import quad

from gearti.physics import geometry as geo
from gearti.physics import stiffness as stf
from gearti.physics.ehl import solve_ehl


@pytest.fixture(scope="module")
def g000():
    return geo.seed000_table3()


def test_ishikawa_closed_forms_match_beam_integrals(g000):
    g = g000
    tc = stf.tooth_construction(g, 1)
    h_r, s_f, h_i = tc["h_r"], tc["s_f"], tc["h_i"]
    assert 0 < h_r < tc["h_k"] < h_i and tc["s_k"] < s_f
    for s in (g.s_A, g.s_pitch, g.s_E):
        c = stf.tooth_compliance(g, 1, s)
        hx, mu = float(c["h_x"]), float(c["mu"])
        k = math.cos(mu) ** 2 / (g.E1 * g.B)
        thick = lambda y: s_f * (h_i - y) / (h_i - h_r)  # noqa: E731
        br = k * quad(lambda y: 12 * (hx - y) ** 2 / s_f**3, 0, h_r)[0]
        bt = k * quad(lambda y: 12 * (hx - y) ** 2 / thick(y) ** 3, h_r, hx)[0]
        sh = 2 * (1 + g.nu1) * k * (h_r / s_f + quad(lambda y: 1 / thick(y), h_r, hx)[0])
        assert float(c["bending_rect"]) == pytest.approx(br, rel=1e-9)
        assert float(c["bending_trap"]) == pytest.approx(bt, rel=1e-7)
        assert float(c["shear"]) == pytest.approx(sh, rel=1e-9)
    # contact term of seed 000: 4 (1 - nu^2)/(pi b E)
    assert stf.contact_compliance(g) == pytest.approx(4 * 0.91 / (math.pi * 0.04 * 206e9))


@pytest.mark.parametrize("preset", [geo.seed000_table3, geo.seed003_table1])
def test_single_tooth_zone_softer_than_double(preset):
    g = preset()
    ms = stf.mesh_stiffness(g, n=200)
    k, n = ms["k_mesh"].values, ms["n_pairs"].values
    assert k[n == 1].max() < k[n == 2].min()
    assert set(np.unique(n)) == {1, 2}


def test_iso6336_worked_examples():
    # tribology.md §5.2 worked examples (c'_th, c' in N/(mm um))
    for (z1, z2), cth, cp in (((20, 40), 16.3, 12.7), ((25, 50), 17.1, 13.3)):
        g = geo.SpurPair(z1=z1, z2=z2)
        iso = stf.iso6336_stiffness(g)
        assert iso["c_th"] == pytest.approx(cth, abs=0.06)
        assert iso["c_prime"] == pytest.approx(cp, abs=0.06)
        assert iso["c_gamma_alpha"] == pytest.approx(iso["c_prime"] * (0.75 * g.eps_alpha + 0.25))


@pytest.mark.parametrize("preset", [geo.seed000_table3, geo.seed003_table1])
def test_mean_stiffness_within_documented_iso_range(preset):
    """Documented range (docs/physics.md): ISO c_gamma_alpha B <= Ishikawa mean <= 1.5 x the
    theoretical c'_th (0.75 eps + 0.25) B (measured: 1.65 x c_gamma_alpha, 1.28-1.29 x theory)."""
    g = preset()
    iso = stf.iso6336_stiffness(g)
    kmean = float(stf.mesh_stiffness(g, n=200)["k_mesh"].mean())
    theory = iso["c_th"] * (0.75 * g.eps_alpha + 0.25) * g.B * 1e9
    assert iso["c_gamma_alpha_N_per_m"] <= kmean <= 1.5 * theory


@given(st.integers(0, 8), st.lists(st.floats(-1, 1), min_size=17, max_size=17), st.floats(0.5, 5))
@settings(max_examples=50, deadline=None)
def test_fourier_fit_reproduces_synthetic_signal(order, c, a0):
    t = np.arange(64) / 64
    y = np.full_like(t, a0)
    for k in range(1, order + 1):
        y += c[2 * k - 2] * np.cos(2 * np.pi * k * t) + c[2 * k - 1] * np.sin(2 * np.pi * k * t)
    fit = stf.fourier_fit(t, y, order=order, period=1.0)
    assert fit["k_av"] == pytest.approx(a0, abs=1e-10)
    np.testing.assert_allclose(fit["a"], c[0:2 * order:2], atol=1e-10)
    np.testing.assert_allclose(fit["b"], c[1:2 * order:2], atol=1e-10)
    assert fit["residual_max"] < 1e-10
    np.testing.assert_allclose(stf.fourier_eval(fit, t), y, atol=1e-10)
    if order:
        A, phi = fit["amplitude"][0], fit["phase"][0]
        # a cos + b sin = A cos(w t + phi)
        np.testing.assert_allclose(A * np.cos(2 * np.pi * t + phi),
                                   c[0] * np.cos(2 * np.pi * t) + c[1] * np.sin(2 * np.pi * t), atol=1e-10)


def test_fourier_fit_residual_of_truncated_fit():
    t = np.arange(100) / 100
    y = 1 + 0.3 * np.cos(2 * np.pi * t) + 0.1 * np.cos(6 * np.pi * t)
    fit = stf.fourier_fit(t, y, order=1)
    assert fit["residual_rms"] == pytest.approx(0.1 / math.sqrt(2), rel=1e-9)


def test_tangent_film_stiffness_formula():
    w, R, u, Ep, eta0, alpha, B = 4e5, 0.006, 2.5, 2.2e11, 0.075, 1.96e-8, 0.04
    W, U, G = w / (Ep * R), eta0 * u / (Ep * R), alpha * Ep
    hc = 3.06 * U**0.69 * G**0.56 * W**-0.10 * R
    k, h = stf.film_stiffness_tangent(w, R, u, Ep, eta0, alpha, B)
    assert h == pytest.approx(hc, rel=1e-12)
    assert k == pytest.approx(10 * w * B / hc, rel=1e-9)
    k2, h2 = stf.film_stiffness_tangent(w, R, u, Ep, eta0, alpha, B, fit="dowson_higginson")
    assert k2 == pytest.approx(w * B / (0.13 * 2.65 * U**0.7 * G**0.54 * W**-0.13 * R), rel=1e-12)


def test_global_film_stiffness_is_secant_fd_is_tangent():
    w, R, u, Ep, eta0, alpha, B = 4e5, 0.006, 2.5, 2.2e11, 0.075, 1.96e-8, 0.04
    r = solve_ehl(w, R, u, Ep, eta0, alpha, N=500)
    kg = r.film_stiffness_global(B)
    F = w * B
    assert kg == pytest.approx(F / r.h_c, rel=0.15)          # secant ~ F/h_c (tribology.md §6)
    kfd, hc = stf.film_stiffness_fd(w, R, u, Ep, eta0, alpha, B, base=r, N=500)
    assert 5 < kfd / kg < 15                                    # tangent ~ 1/n times the secant


@pytest.fixture(scope="module")
def combined(g000):
    lub, op = geo.seed000_lubricant(), geo.seed000_operating()
    return {c: stf.combined_stiffness(g000, lub, op, n_phase=32, film="global", condition=c, N=300)
            for c in ("lubricated", "oil_deficient")}


def test_combined_stiffness_series_and_oil_deficient_dry(combined):
    lub_, dry = combined["lubricated"], combined["oil_deficient"]
    kz, km = lub_["k_z"].values, lub_["k_mesh"].values
    assert np.all(kz < km)
    # series per pair, summed (seed 000 k_z)
    with np.errstate(divide="ignore"):
        kp = 1 / (1 / lub_["k_j"].values + 1 / lub_["k_c"].values)
    np.testing.assert_allclose(kz, np.nansum(np.where(np.isfinite(kp), kp, 0), axis=1), rtol=1e-12)
    # lambda = 0.1 um / 0.283 um < 1: boundary, combined -> dry contact stiffness
    np.testing.assert_allclose(dry["k_z"].values, dry["k_mesh"].values, rtol=1e-12)
    assert lub_.attrs["k_av_N_per_m"] < dry.attrs["k_av_N_per_m"]
    for v in list(lub_.data_vars) + list(lub_.coords):
        assert "units" in lub_[v].attrs, v


def test_starved_stiffness_tends_to_dry(g000):
    lub, op = geo.seed000_lubricant(), geo.seed000_operating()
    kav = [stf.combined_stiffness(g000, lub, op, n_phase=32, film="tangent", condition="oil_deficient",
                                  h_min_starved=h).attrs["k_av_N_per_m"] for h in (1e-6, 0.6e-6, 0.4e-6, 0.1e-6)]
    assert kav[0] < kav[1] < kav[2] <= kav[3]
    dry = stf.combined_stiffness(g000, lub, op, n_phase=32, film="none").attrs["k_av_N_per_m"]
    assert kav[3] == pytest.approx(dry, rel=1e-12)
