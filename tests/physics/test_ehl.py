"""Line-contact EHL solver: Hertz limit, Pan-Hamrock fits, seed 000 Table 1-2 features,
grid refinement, trends, independent residual check."""
import math

import numpy as np
import pytest

from gearti.physics import ehl
from gearti.physics.ehl import solve_ehl, pan_hamrock, EHLConvergenceError

EP, R = 2.2e11, 0.01


def _solve(W, U, G, eta0=0.05, N=800, **kw):
    return solve_ehl(W * EP * R, R, U * EP * R / eta0, EP, eta0, G / EP, N=N, **kw)


@pytest.fixture(scope="module")
def table1():
    # seed 000 Tables 1 and 2
    return solve_ehl(5e5, 0.015, 1.0, 2.2e11, 0.06, 22.6e-9, N=1000)


def test_hertz_closed_forms_agree():
    w, Rr = 5e5, 0.015
    b, pH = ehl.hertz(w, Rr, 2.2e11)
    W = w / (2.2e11 * Rr)
    assert b == pytest.approx(Rr * math.sqrt(8 * W / math.pi), rel=1e-12)
    assert pH == pytest.approx(2.2e11 * math.sqrt(W / (2 * math.pi)), rel=1e-12)
    assert pH == pytest.approx(2.2e11 * b / (4 * Rr), rel=1e-12)


def test_kernel_hertz_pressure_gives_flat_film():
    # PV int sqrt(1-S^2)/(X-S) dS = pi X  ->  X^2/2 + V(X) is constant on |X| < 1 (tribology.md §3.4)
    X = np.linspace(-2, 2, 2001)
    P = np.sqrt(np.clip(1 - X**2, 0, None))
    H = X**2 / 2 + ehl.kernel_matrix(X) @ P
    inner = np.abs(X) < 0.9
    assert np.ptp(H[inner]) < 2e-3
    outer = np.abs(X) > 1.2
    assert np.all(H[outer] > H[inner].max())


def test_heavy_load_tends_to_hertz_and_flat_film():
    devs, flats = [], []
    for W in (5e-5, 2e-4, 8e-4):
        r = _solve(W, 1e-11, 4500)
        m = np.abs(r.X) <= 0.8
        devs.append(np.max(np.abs(r.P[m] - np.sqrt(1 - r.X[m] ** 2))))
        m7 = np.abs(r.X) <= 0.7
        flats.append(np.ptp(r.H[m7]) / r.H_c)
    assert devs[0] > devs[1] > devs[2]
    assert devs[2] < 0.01            # p -> Hertz ellipse at 2.5 GPa
    assert flats[0] > flats[2]
    assert flats[2] < 0.02           # film flat within 2 % in the contact


# Grid of (W, U, G) where the isothermal Newtonian solution is within 5 % of Pan & Hamrock
# (1989). Heavier loads (W >= 2e-4) and G = 5000 exceed 5 % (see the xfail below, docs/physics.md).
PH_GRID = [(W, U, 3500.0) for W in (5e-5, 1e-4) for U in (1e-11, 3e-11, 1e-10)]


@pytest.mark.parametrize("W,U,G", PH_GRID)
def test_pan_hamrock_within_5_percent(W, U, G):
    r = _solve(W, U, G, N=1000)
    ph = pan_hamrock(W, U, G)
    assert r.hc_over_R == pytest.approx(ph["Hc"], rel=0.05)
    assert r.hmin_over_R == pytest.approx(ph["Hmin"], rel=0.05)


@pytest.mark.xfail(strict=True, reason="documented: at W=4e-4, G=5000 h_c exceeds Pan-Hamrock by ~17-20 %")
def test_pan_hamrock_heavy_load_high_G_corner():
    W, U, G = 4e-4, 3e-11, 5000.0
    r = _solve(W, U, G, N=1000)
    assert r.hc_over_R == pytest.approx(pan_hamrock(W, U, G)["Hc"], rel=0.05)


def test_table1_second_peak_and_necking(table1):
    r = table1
    found, xs, ps = r.spike
    assert found
    assert 0.8 < xs < 1.0                      # near the outlet
    # a pressure minimum between the centre and the spike
    i_s = np.argmin(np.abs(r.X - xs))
    i_c = np.argmin(np.abs(r.X))
    assert r.P[i_c:i_s].min() < ps - 0.05
    # necking: h_min behind the spike, clearly below the flat central film
    assert r.X_min > xs - 0.05
    assert r.h_min < 0.92 * r.h_c
    # p_H of Table 1 about 1.08 GPa (Hertz > 1 GPa)
    assert r.pH == pytest.approx(1.0803e9, rel=1e-3)
    assert r.load_error < 1e-8
    assert r.residual < 1e-6
    assert r.rel_change <= 1e-6


def test_grid_refinement_changes_hc_below_1_percent(table1):
    fine = solve_ehl(5e5, 0.015, 1.0, 2.2e11, 0.06, 22.6e-9, N=2000)
    assert abs(fine.h_c - table1.h_c) / fine.h_c < 0.01
    assert abs(fine.h_min - table1.h_min) / fine.h_min < 0.01


def test_independent_reynolds_residual(table1):
    """Re-evaluate the discrete Reynolds equation from the returned P, H with the formulas
    written out here (Roelands, Dowson-Higginson, seed 000 scheme)."""
    r = table1
    p = r.P * r.pH
    A = math.log(0.06) + 9.67
    Z = 22.6e-9 / (5.1e-9 * A)
    eta = np.exp(A * ((1 + 5.1e-9 * p) ** Z - 1))
    rho = 1 + 0.6e-9 * p / (1 + 1.7e-9 * p)
    lam = 12 * 0.06 * 1.0 * 0.015**2 / (r.b**3 * r.pH)     # tribology.md: 12 eta0 u_m R^2/(b^3 p_H)
    eps = rho * r.H**3 / (eta * lam)
    dX = r.X[1] - r.X[0]
    em = 0.5 * (eps[1:-1] + eps[:-2])
    ep = 0.5 * (eps[1:-1] + eps[2:])
    lhs = (em * r.P[:-2] - (em + ep) * r.P[1:-1] + ep * r.P[2:]) / dX**2
    rhs = (rho[1:-1] * r.H[1:-1] - rho[:-2] * r.H[:-2]) / dX
    res = (lhs - rhs)[r.P[1:-1] > 0]
    scale = np.max(np.abs(np.diff(rho * r.H))) / dX
    assert np.max(np.abs(res)) / scale < 1e-5
    assert np.sum(r.P) * dX == pytest.approx(math.pi / 2, rel=1e-8)
    # independent check of the film: H recomputed by quadrature of the log kernel
    X = r.X
    S = np.linspace(X[0], X[-1], 6 * len(X) + 1)
    Ps = np.interp(S, X, r.P)
    dS = S[1] - S[0]
    idx = np.arange(len(X))[::50]
    V = np.array([-(1 / math.pi) * np.sum(Ps * np.log(np.abs(X[i] - S) + 1e-300 + (S == X[i]) * dS / 4)) * dS
                  for i in idx])
    d = r.H[idx] - X[idx] ** 2 / 2 - V
    assert np.ptp(d) < 0.02 * r.H_c       # equal up to the constant H0 (quadrature error)


def test_cavitation_pressure_nonnegative(table1):
    assert np.all(table1.P >= 0)
    assert table1.P[-1] == 0 and table1.P[0] == 0
    # Reynolds condition: pressure reaches zero smoothly downstream of the spike
    assert table1.P[table1.k_cav] == 0


def test_nonconvergence_raises_with_residual():
    with pytest.raises(EHLConvergenceError) as ei:
        solve_ehl(5e5, 0.015, 1.0, 2.2e11, 0.06, 22.6e-9, N=400, max_iter=1, coarse=False)
    assert np.isfinite(ei.value.residual)
    assert ei.value.iterations == 1


def test_dataset_units(table1):
    ds = table1.to_dataset()
    for v in list(ds.data_vars) + list(ds.coords):
        assert "units" in ds[v].attrs, v


from hypothesis import given, settings, strategies as st, HealthCheck  # noqa: E402


@given(st.floats(3e-5, 6e-4), st.floats(5e-12, 2e-10), st.floats(3000, 6000))
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_property_gear_range_converges(W, U, G):
    """Over gear-typical (W, U, G) the solver converges; P >= 0, load balance, h_min < h_c,
    and films within 0.85-1.4 x Pan-Hamrock (the documented deviation reaches ~1.3 at the
    heavy, fast, high-G corner on this coarse grid)."""
    r = _solve(W, U, G, N=300)
    assert np.all(r.P >= 0) and np.all(r.H > 0)
    assert r.load_error < 1e-8 and r.residual < 1e-6
    assert r.h_min < r.h_c
    ph = pan_hamrock(W, U, G)
    assert 0.85 < r.hc_over_R / ph["Hc"] < 1.4
    assert 0.85 < r.hmin_over_R / ph["Hmin"] < 1.4
