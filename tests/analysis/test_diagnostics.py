"""Grassberger-Procaccia on the Henon map, the FFT amplitude spectrum, and
the one-point diagnostics Dataset."""
import numpy as np
import pytest

from gearti.analysis.diagnostics import (amplitude_spectrum, correlation_dimension, delay_embed, diagnose,
                                         henon)

from .conftest import SEED000, W_CHAOS, W_COEXIST


def test_henon_correlation_dimension():
    cd = correlation_dimension(henon(10000))
    assert cd["dimension"] == pytest.approx(1.21, abs=0.05)
    assert cd["fit"].sum() >= 5


def test_delay_embedding_of_a_circle_is_one_dimensional():
    t = np.random.default_rng(0).uniform(0, 2 * np.pi, 4000)
    cd = correlation_dimension(np.c_[np.cos(t), np.sin(t)])
    assert cd["dimension"] == pytest.approx(1.0, abs=0.05)
    e = delay_embed(np.arange(10.0), 3, 2)
    assert e.shape == (6, 3) and list(e[0]) == [0.0, 2.0, 4.0]


def test_amplitude_spectrum_in_mesh_orders():
    spp, n = 32, 64
    t = np.arange(spp * n) / spp  # forcing periods
    x = 0.5 + 0.3 * np.cos(2 * np.pi * 2 * t) + 0.1 * np.sin(2 * np.pi * 0.5 * t)
    f, a = amplitude_spectrum(x, spp)
    assert a[np.argmin(np.abs(f - 2.0))] == pytest.approx(0.3, rel=1e-9)
    assert a[np.argmin(np.abs(f - 0.5))] == pytest.approx(0.1, rel=1e-9)
    assert a[0] == pytest.approx(0.5)


@pytest.fixture(scope="module")
def periodic():
    return diagnose("spur000", dict(SEED000, w=W_COEXIST), x0=[1.0, 1.0], periods=64, section_periods=200,
                    lle_periods=100)


def test_diagnose_periodic(periodic):
    ds = periodic
    assert ds.attrs["label"] == "1-1-1"
    # a period-1 motion has lines at integer multiples of the mesh frequency only
    f, a = ds["freq"].values, ds["amplitude"].values
    off = np.abs(f - np.round(f)) > 1e-9
    assert a[off].max() < 1e-6 * a[~off][1:].max()
    assert ds["lyapunov"].values[0] < 0
    assert ds["lyapunov"].values.sum() == pytest.approx(-2 * SEED000["xi"], rel=1e-5)
    assert np.isnan(ds.attrs["correlation_dimension"])
    for v in ("X", "V", "section", "amplitude", "lyapunov"):
        assert ds[v].attrs["units"]
    assert ds["freq"].attrs["units"] == "mesh frequency"


def test_diagnose_chaotic():
    ds = diagnose("spur000", dict(SEED000, w=W_CHAOS), x0=[0.1, 0.1], periods=64, section_periods=3000,
                  lle_periods=100)
    assert ds.attrs["motion"] == "chaotic"
    assert ds.attrs["lle"] > 0
    # a strange attractor: fractal section, between a curve and the plane
    assert 1.0 < ds.attrs["correlation_dimension_section"] < 2.0


def test_panel_figure(periodic):
    import matplotlib

    matplotlib.use("Agg")
    from gearti.plot_dynamics import diagnostics_panel

    fig = diagnostics_panel(periodic)
    assert len(fig.axes) >= 6
