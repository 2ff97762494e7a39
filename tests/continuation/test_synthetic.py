"""The continuation on maps with known bifurcations, through the Flow
protocol (no gear model, no integrator): NS, SN and PD at exactly known
parameters and multipliers."""
import math

import numpy as np

from gearti.continuation import FlowResult, continue_orbit, pd_branch, shoot
from gearti.models.base import Param


class MapModel:
    name = "map"
    state_names = ("a", "b")
    surfaces = ()
    npq_surfaces = ()
    params = (Param("r", 0.5, "1"),)

    def __init__(self, f, jac):
        self.f, self.jac = f, jac
        self.n_state, self.n_surfaces, self.n_params = 2, 0, 1
        self.ix = {"r": 0}

    def canonical(self, name):
        return name

    def initial_side(self, x, p):
        return np.zeros((0,))


class MapFlow:
    """A 'flow' whose period map is f(x; r)."""

    name = "map"

    def __init__(self, model):
        self.model = model

    def evolve_batch(self, X0, S0, P, n_periods, extrema=False):
        X0 = np.atleast_2d(X0)
        m = len(X0)
        xs, Ms, strobe = [], [], np.zeros((m, n_periods, 2))
        for i in range(m):
            x, M = np.array(X0[i], float), np.eye(2)
            for k in range(n_periods):
                M = self.model.jac(x, P[i, 0]) @ M
                x = self.model.f(x, P[i, 0])
                strobe[i, k] = x
            xs.append(x)
            Ms.append(M)
        z = np.zeros((m, 0))
        return FlowResult(np.array(xs), z, np.array(Ms), np.zeros((m, n_periods, 0, 2), int),
                          np.full((m, 0), np.nan), strobe, np.zeros(m, int))

    def evolve(self, x0, side0, params, n_periods=1, extrema=True):
        return self.evolve_batch(np.atleast_2d(x0), None, np.atleast_2d(params), n_periods).member(0)


TH = 0.7


def test_neimark_sacker_located():
    """x -> c + r R(theta) (x - c): NS at r = 1, multipliers exp(+/- i theta)."""
    c = np.array([0.3, -0.2])
    R = np.array([[math.cos(TH), -math.sin(TH)], [math.sin(TH), math.cos(TH)]])
    mdl = MapModel(lambda x, r: c + r * R @ (x - c), lambda x, r: r * R)
    fl = MapFlow(mdl)
    o = shoot(fl, [0.0, 0.0], np.array([0.8]), extrema=False)
    br = continue_orbit(fl, o, "r", (0.8, 1.2), ds=0.03, ds_max=0.03)
    ns = [sp for sp in br.special if sp.kind == "NS"]
    assert len(ns) == 1 and not [sp for sp in br.special if sp.kind != "NS"]
    assert abs(ns[0].param - 1.0) < 1e-9
    assert abs(abs(ns[0].lam) - 1) < 1e-9 and abs(abs(np.angle(ns[0].lam)) - TH) < 1e-9
    assert br.stable[0] and not br.stable[-1]


def test_fold_located_and_passed():
    """(x, y) -> (x + r - x^2, y / 2): fixed points x = +/- sqrt(r), fold at
    r = 0 (multiplier 1 - 2x = 1); the branch turns and follows the unstable
    half x = -sqrt(r)."""
    mdl = MapModel(lambda x, r: np.array([x[0] + r - x[0] ** 2, 0.5 * x[1]]),
                   lambda x, r: np.array([[1 - 2 * x[0], 0.0], [0.0, 0.5]]))
    fl = MapFlow(mdl)
    o = shoot(fl, [0.7, 0.1], np.array([0.25]), extrema=False)
    assert abs(o.x0[0] - 0.5) < 1e-10 and o.stable
    br = continue_orbit(fl, o, "r", (-0.1, 0.3), ds=0.02, ds_max=0.05, direction=-1, max_points=60)
    sn = [sp for sp in br.special if sp.kind == "SN"]
    assert len(sn) == 1 and abs(sn[0].param) < 1e-9 and abs(sn[0].lam - 1) < 1e-6
    assert br.lam[-1] > 0.29 and br.x[-1][0] < -0.5 and not br.stable[-1]
    for x, r in zip(br.x, br.lam):
        assert abs(x[0] ** 2 - r) < 1e-9


def test_period_doubling_switch():
    """Quadratic map x -> r - x^2 (y -> y/2): the fixed point has multiplier
    -2x = -1 at x = 1/2, r = 3/4; the 2-cycle born there has x1 + x2 = 1,
    i.e. both points solve x^2 - x + 1 - r = 0."""
    mdl = MapModel(lambda x, r: np.array([r - x[0] ** 2, 0.5 * x[1]]),
                   lambda x, r: np.array([[-2 * x[0], 0.0], [0.0, 0.5]]))
    fl = MapFlow(mdl)
    o = shoot(fl, [0.4, 0.0], np.array([0.5]), extrema=False)
    br = continue_orbit(fl, o, "r", (0.5, 1.0), ds=0.02, ds_max=0.05)
    pd = [sp for sp in br.special if sp.kind == "PD"]
    assert len(pd) == 1 and abs(pd[0].param - 0.75) < 1e-9 and abs(pd[0].lam + 1) < 1e-6
    b2 = pd_branch(fl, br, pd[0], (0.5, 1.0), ds=0.01, ds_max=0.03, max_points=100)
    assert b2.n == 2
    for x, r in zip(b2.x, b2.lam):
        # 2-cycle of r - x^2: x^2 - x + 1 - r = 0 for both points
        assert abs(x[0] ** 2 - x[0] + 1 - r) < 1e-9
    assert max(b2.lam) > 0.99
