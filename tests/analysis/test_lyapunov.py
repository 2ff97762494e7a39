"""LLE in the ensemble kernel against Floquet multipliers, the QR spectrum
against Liouville, a chaotic LLE against an independent scipy Benettin
computation, and NaN for diverged members."""
import math

import numpy as np
import pytest

from gearti.analysis.diagnostics import batch_error, lle_scipy, lyapunov_spectrum, settle
from gearti.continuation import ScipyFlow, shoot
from gearti.integrate import Scheme
from gearti.kernels.ensemble import run_ensemble

from .conftest import SEED000, W_CHAOS, W_COEXIST

# one scheme for every kernel LLE here (one compile); 50 periods align the tangent
# vector; 2000 periods: with a complex multiplier pair the renormalised norm
# oscillates and the finite-time error is O(1/record)
LLE_SCHEME = Scheme(steps_per_period=128, transient=50, record=2000, tangent=1)


def _kernel_lle(model, pd, x0, side0=None):
    P = model.pack(pd)[None]
    x0 = np.atleast_2d(x0)
    r = run_ensemble(model, P, x0, LLE_SCHEME, point_index=np.zeros(len(x0), np.int32),
                     side0=None if side0 is None else np.atleast_2d(side0))
    return r["lle"], r


@pytest.fixture(scope="module")
def orbits(model):
    """Stable periodic orbits by shooting on the scipy reference flow: the
    2-2-1 motion at w = 0.94 (real multipliers) and the 1-0-0 motion at
    w = 0.6 (a complex pair, |mu| = exp(-xi T))."""
    flow = ScipyFlow(model)
    out = []
    for w, guess, n, label in ((0.94, [1.0, 1.0], 2, "2-2-1"), (W_COEXIST, [0.3, 0.0], 1, "1-0-0")):
        pd = dict(SEED000, w=w)
        x, s, _ = settle(model, pd, guess, periods=300)
        orb = shoot(flow, x[0], pd, n=n, side0=s[0])
        assert orb.label == label
        out.append((pd, orb))
    assert abs(out[0][1].multipliers[0].imag) == 0.0
    return out


def test_periodic_lle_equals_floquet(model, orbits):
    for pd, orb in orbits:
        T = model.period(model.resolve(pd))
        expect = math.log(abs(orb.multipliers[0])) / (orb.n * T)
        lle, _ = _kernel_lle(model, pd, orb.x0, orb.side0)
        assert lle[0] == pytest.approx(expect, rel=1e-3), orb.label


def test_qr_spectrum_floquet_and_liouville(model, orbits):
    """Full spectrum (QR of the kernel's per-period monodromies): the
    exponents are log|mu_i| / (n T) for real multipliers, and they sum to the
    phase-volume contraction -2 xi (the dead zone is continuous: saltation =
    identity)."""
    for k, (pd, orb) in enumerate(orbits):
        T = model.period(model.resolve(pd))
        mu = np.abs(orb.multipliers)
        spec, flag = lyapunov_spectrum(model, pd, orb.x0, periods=120, transient=0)
        assert flag[0] == 0
        if k == 0:
            assert spec[0, 0] == pytest.approx(math.log(mu[0]) / (orb.n * T), rel=1e-3)
            assert spec[0, 1] == pytest.approx(math.log(mu[1]) / (orb.n * T), rel=1e-3)
        assert spec[0].sum() == pytest.approx(-2 * pd["xi"], rel=1e-5)  # RK4 truncation


def test_chaotic_lle_positive_and_confirmed_by_scipy(model):
    pd = dict(SEED000, w=W_CHAOS)
    rng = np.random.default_rng(1)
    x, s, _ = settle(model, pd, rng.uniform(-0.5, 0.5, (12, 2)), periods=300)
    lle, r = _kernel_lle(model, pd, x, s)
    assert np.all(r["flag"] == 0)
    k_mean = float(np.mean(lle))
    k_err = float(np.std(lle, ddof=1) / math.sqrt(len(lle)))
    assert k_mean > 10 * k_err > 0, "the case must be chaotic"
    s_mean, s_err = lle_scipy(model, pd, x[0], periods=150, transient=0, side0=s[0])
    assert s_mean > 0
    assert abs(k_mean - s_mean) < 3 * math.hypot(k_err, s_err), (k_mean, k_err, s_mean, s_err)


def test_diverged_member_has_no_lle(model):
    pd = dict(SEED000, w=W_COEXIST)
    sch = Scheme(steps_per_period=128, transient=0, record=600, tangent=1, diverge_at=3.0)
    r = run_ensemble(model, model.pack(pd)[None], np.array([[0.3, 0.0], [20.0, 0.0]]), sch,
                     point_index=np.zeros(2, np.int32))
    assert r["flag"][0] == 0 and np.isfinite(r["lle"][0])
    assert r["flag"][1] != 0 and np.isnan(r["lle"][1])


def test_batch_error():
    x = np.random.default_rng(0).normal(2.0, 1.0, 10000)
    m, e = batch_error(x, 20)
    assert abs(m - 2.0) < 4 * e and 0.003 < e < 0.03
