"""Shared fixtures for the continuation tests.

Every Taichi flow here uses ONE integration scheme (steps_per_period NSTEPS,
tangent = 2), so the suite compiles one kernel. The RK4 error of a
period-1 multiplier is about T h^4 / 120, below 1e-10 at w = 0.5 with 2048
steps per period (the 1e-9 multiplier acceptance test needs this).
"""
import math
import os

import pytest

from gearti.continuation import ScipyFlow, TaichiFlow, continue_orbit, shoot
from gearti.models import get_model

NSTEPS = int(os.environ.get("GEARTI_TEST_CONT_STEPS", "2048"))
XI, FM, E, D = 0.05, 0.1, 0.2, 0.2
KAPPA_SEED = 0.18


@pytest.fixture(scope="session")
def model():
    return get_model("spur000")


@pytest.fixture(scope="session")
def tflow(model):
    return TaichiFlow(model, steps_per_period=NSTEPS)


@pytest.fixture(scope="session")
def sflow(model):
    return ScipyFlow(model)


def grazing_root():
    """kappa = 0: the w where the linear amplitude equals Fm (w < 1)."""
    from scipy.optimize import brentq

    f = lambda w: E * w**2 / math.sqrt((1 - w**2) ** 2 + (2 * XI * w) ** 2) - FM  # noqa: E731
    return brentq(f, 0.3, 0.9, xtol=1e-15, rtol=1e-15)


@pytest.fixture(scope="session")
def branch_k0(tflow):
    """kappa = 0, the 1-0-0 orbit at w = 0.3 continued up to w = 0.75:
    GR, a PD bubble, SN, the unstable branch back, GR + SN, then 1-1-1."""
    o = shoot(tflow, [0.3, 0.0], {"w": 0.3, "kappa": 0.0}, extrema=False)
    return continue_orbit(tflow, o, "w", (0.3, 0.75), ds=0.01, ds_max=0.02, max_points=400)


@pytest.fixture(scope="session")
def branch_k02(tflow):
    """Seed 000 lubricated setting with kappa = 0.18 (the stiffness
    fluctuation that reproduces seed 000's Table 4), w from 0.5 up to 0.95:
    GR1, SN1, the unstable U1-1-0 branch back to GR2 + SN2, 1-1-1 up to SN3,
    back to SN4 and on."""
    o = shoot(tflow, [0.3, 0.0], {"w": 0.5, "kappa": KAPPA_SEED}, extrema=False)
    return continue_orbit(tflow, o, "w", (0.5, 0.95), ds=0.01, ds_max=0.02, max_points=400)
