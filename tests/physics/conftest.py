"""Physics tests run with single-threaded OpenBLAS (see gearti/physics/_blas.py)."""
import pytest


@pytest.fixture(scope="session", autouse=True)
def _single_thread_blas():
    from gearti.physics._blas import blas_threads
    with blas_threads(1):
        yield
