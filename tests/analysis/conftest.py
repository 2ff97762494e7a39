"""Shared settings of the dynamics-analysis tests (seed 000 lubricated parameters, kappa = 0.18)."""
import pytest

SEED000 = dict(kappa=0.18, D=0.2, Fm=0.1, E=0.2, xi=0.05)
W_COEXIST = 0.6     # between SN2 0.5694 and GR1 0.6335: 1-0-0 and 1-1-1 coexist
W_CHAOS = 1.05      # chaotic attractor (positive LLE)


@pytest.fixture(scope="session")
def model():
    from gearti.models import get_model

    return get_model("spur000")
