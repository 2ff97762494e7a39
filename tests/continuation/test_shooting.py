"""Shooting, multipliers, flows (acceptance items: kappa = 0 multipliers,
Taichi vs scipy flow agreement, Newton reports / errors)."""
import math

import numpy as np
import pytest

from gearti.continuation import ShootingError, section_side, shoot
from gearti.continuation.shooting import minimal_period

from .conftest import D, E, FM, XI


def _analytic_mu(w):
    T = 2 * math.pi / w
    m = np.exp((-XI + 1j * math.sqrt(1 - XI**2)) * T)
    return np.sort_complex(np.array([m, m.conjugate()]))


@pytest.mark.parametrize("which", ["scipy", "taichi"])
def test_multipliers_linear_orbit(which, tflow, sflow):
    """kappa = 0, 1-0-0 orbit (permanent drive-side contact): the multipliers
    are exp((-xi +/- i sqrt(1 - xi^2)) 2 pi / w) to 1e-9."""
    flow = sflow if which == "scipy" else tflow
    for w in (0.45, 0.55):
        o = shoot(flow, [0.35, 0.0], {"w": w, "kappa": 0.0}, tol=1e-12)
        assert o.label == "1-0-0"
        mu = np.sort_complex(o.multipliers)
        assert np.max(np.abs(mu - _analytic_mu(w))) < 1e-9
        # the orbit itself: X = Fm + D + A cos(w t + phase), grazing distance Fm - A
        A = E * w**2 / math.sqrt((1 - w**2) ** 2 + (2 * XI * w) ** 2)
        assert abs(o.graze[0] - (FM - A)) < 1e-9
        assert abs(o.graze[1] - (FM - A + 2 * D)) < 1e-9
        assert np.linalg.norm(o.x0 - [FM + D + A, 0.0]) < A + 1e-9  # on the circle about Fm + D


def test_newton_reports_and_fails(tflow):
    o = shoot(tflow, [0.5, 0.1], {"w": 0.7, "kappa": 0.2}, extrema=False)
    assert o.residual < 1e-10 and o.iterations >= 1
    with pytest.raises(ShootingError) as ei:
        shoot(tflow, [3.0, 2.0], {"w": 0.7, "kappa": 0.2}, max_iter=1)
    assert ei.value.residual > 1e-6 and ei.value.iterations == 1


def test_taichi_and_scipy_flows_agree(tflow, sflow):
    """The same orbits from both flows: section state, multipliers, crossing
    counts, grazing distances; period 1 (1-1-0, 1-1-1) and a period-2 map."""
    for w, x0 in ((0.64, [0.35, 0.0]), (0.7, [0.6, 0.2])):
        pr = {"w": w, "kappa": 0.2}
        a = shoot(tflow, x0, pr, tol=1e-12)
        b = shoot(sflow, a.x0, pr, tol=1e-11)
        assert a.label == b.label
        assert np.linalg.norm(a.x0 - b.x0) < 1e-8
        assert np.max(np.abs(np.sort_complex(a.multipliers) - np.sort_complex(b.multipliers))) < 1e-8
        assert np.array_equal(a.crossings, b.crossings)
        assert np.max(np.abs(a.graze - b.graze)) < 1e-8
    # the two-period map of the last orbit: monodromy M(T) squared in both
    ra = tflow.evolve(a.x0, None, a.P, n_periods=2)
    rb = sflow.evolve(a.x0, None, a.P, n_periods=2, extrema=False)
    assert np.max(np.abs(ra.monodromy - rb.monodromy)) < 1e-7
    assert np.max(np.abs(ra.monodromy - a.monodromy @ a.monodromy)) < 1e-9


def test_n_period_composition(tflow):
    """n-period monodromy is the product of the per-period ones along the orbit."""
    P = tflow.model.pack({"w": 0.9, "kappa": 0.2})
    x0 = np.array([0.1, -0.3])
    r2 = tflow.evolve(x0, None, P, n_periods=2, extrema=False)
    r1 = tflow.evolve(x0, None, P, n_periods=1, extrema=False)
    r1b = tflow.evolve(r1.x, r1.side, P, n_periods=1, extrema=False)
    assert np.allclose(r2.x, r1b.x, rtol=0, atol=1e-14)
    assert np.allclose(r2.monodromy, r1b.monodromy @ r1.monodromy, rtol=0, atol=1e-13)
    assert np.array_equal(r2.crossings[1], r1b.crossings[0])


def test_section_side_on_surface(model):
    P = model.pack({"w": 0.7})
    # on X = +D moving up: drive-side contact ahead
    assert section_side(model, [D, 0.3], P)[0] == 1.0
    assert section_side(model, [D, -0.3], P)[0] == -1.0
    assert list(section_side(model, [0.0, 0.0], P)) == [-1.0, 1.0]


def test_minimal_period(tflow):
    o = shoot(tflow, [0.35, 0.0], {"w": 0.5, "kappa": 0.0}, n=2, extrema=False)
    assert o.n == 2 and minimal_period(o) == 1
