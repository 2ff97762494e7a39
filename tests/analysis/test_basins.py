"""Basins at w = 0.6 (1-0-0 and 1-1-1 coexist): fractions, resolution
independence, early stopping against the fixed horizon, labels against
shooting, the hash table against its numpy twin, diverged members."""
import json

import numpy as np
import pytest

from gearti.analysis.basins import basin, build_table, lookup_cells
from gearti.kernels.basins import run_basin_kernel

from .conftest import SEED000, W_COEXIST

AX = (("X", -1.5, 1.5), ("V", -1.5, 1.5))


def _basin(n, **kw):
    return basin("spur000", dict(SEED000, w=W_COEXIST), AX[0] + (n,), AX[1] + (n,), **kw)


@pytest.fixture(scope="module")
def coarse():
    return _basin(61)


@pytest.fixture(scope="module")
def fine():
    return _basin(121)


def test_fractions_sum_to_one(coarse, fine):
    for ds in (coarse, fine):
        assert float(ds["fraction"].sum()) == pytest.approx(1.0, abs=1e-12)
        assert set(ds["att_label"].values) == {"1-0-0", "1-1-1"}
        assert float(ds["fraction"][-1]) == 0.0  # nothing diverged or unresolved


def test_fractions_agree_between_resolutions(coarse, fine):
    for lab in ("1-0-0", "1-1-1"):
        a = list(coarse["att_label"].values).index(lab)
        b = list(fine["att_label"].values).index(lab)
        fa, ea = float(coarse["fraction"][a]), float(coarse["fraction_err"][a])
        fb, eb = float(fine["fraction"][b]), float(fine["fraction_err"][b])
        assert abs(fa - fb) < 2 * np.hypot(ea, eb), (lab, fa, ea, fb, eb)
        assert eb < ea  # finer grid, smaller uncertainty


def test_early_stopping_matches_fixed_horizon(coarse):
    off = _basin(61, early_stop=False, max_periods=150)
    agree = (off["label"].values == coarse["label"].values).mean()
    assert agree > 0.995
    assert float(coarse["settle_periods"].mean()) < 0.1 * float(off["settle_periods"].mean())


def test_basin_cell_reuse_matches_recurrence_only():
    """The two-pass basin-cell reuse (on at 257 cells a side, lattice 65)
    against the plain recurrence pass."""
    on = _basin(257)
    off = _basin(257, reuse=0)
    assert json.loads(on.attrs["settings"])["reuse"] == 4 and json.loads(off.attrs["settings"])["reuse"] == 0
    assert (on["label"].values == off["label"].values).mean() > 0.995
    assert np.allclose(on["fraction"].values, off["fraction"].values, atol=float(off["fraction_err"].max()))
    assert float(on["settle_periods"].mean()) < 0.5 * float(off["settle_periods"].mean())


def test_labels_agree_with_continuation(coarse):
    from gearti.analysis.basins import continuation_check

    rows = continuation_check(coarse)
    assert len(rows) == 2
    for r in rows:
        assert r["agree"], r
        assert np.all(np.abs(r["multipliers"]) < 1)  # stable: same attractor, same label


def test_table_lookup_matches_kernel(model):
    pd = dict(SEED000, w=W_COEXIST)
    pts = [np.array([[0.1, 0.2]]), np.array([[-0.5, 0.4], [0.7, -0.3]])]
    tab = build_table(pts, 0.05, np.array([-10.0, -10.0]))
    probe = np.array([[0.1, 0.2], [0.14, 0.24], [0.3, 0.3], [0.71, -0.31], [-0.5, 0.45]])
    assert list(lookup_cells(tab, probe)) == [0, 0, -1, 1, 1]
    # members starting on those points settle at once (k_settle = 1) iff the point is in a cell
    P = model.pack(pd)[None]
    r = run_basin_kernel(model, P, probe, np.zeros(len(probe), np.int32), tab, k_settle=1, max_periods=1)
    T_x = r["x_final"]
    assert list(r["label"]) == list(np.where(lookup_cells(tab, T_x) >= 0, lookup_cells(tab, T_x), -2))


def test_diverged_member_labelled_minus_one(model, coarse):
    pd = dict(SEED000, w=W_COEXIST)
    pts = [coarse["att_points"].values[a][:1] for a in range(2)]
    tab = build_table(pts, 0.02, np.array([-10.0, -10.0]))
    r = run_basin_kernel(model, model.pack(pd)[None], np.array([[0.3, 0.0], [30.0, 0.0]]),
                         np.zeros(2, np.int32), tab, diverge_at=5.0)
    assert r["label"][0] >= 0 and r["label"][1] == -1


def test_dataset_units(coarse):
    for v in ("label", "settle_periods", "fraction", "fraction_err", "att_points"):
        assert "units" in coarse[v].attrs
    st = json.loads(coarse.attrs["stats"])
    assert st["table_clashes"] == 0


def test_parameter_axis_basin_matches_state_plane():
    """A w x X basin (every w its own attractors, keyed by parameter point in
    the hash table): the hysteresis between SN2 (0.5694) and SN1 (0.6556) of
    seed 000, and its w = 0.6 column equals the (X, V = 0) line of the state
    basin."""
    import matplotlib

    matplotlib.use("Agg")
    from gearti.plot_dynamics import basin_map

    pd = dict(SEED000, w=W_COEXIST)
    ds = basin("spur000", pd, ("w", 0.5, 0.7, 21), ("X", -1.5, 1.5, 41), base_state=[0.0, 0.0])
    names = list(ds["att_label"].values)
    lab = ds["att_label"].values[ds["label"].values]
    w = ds["x"].values
    assert (lab[:, w < 0.565] == "1-0-0").all()      # below SN2: only 1-0-0
    assert (lab[:, w > 0.66] == "1-1-1").all()       # above SN1: only 1-1-1
    assert {"1-0-0", "1-1-1"} <= set(lab[:, np.argmin(np.abs(w - 0.6))])
    ref = basin("spur000", pd, ("X", -1.5, 1.5, 41), ("V", 0.0, 0.0, 1), reuse=0)
    col = lab[:, np.argmin(np.abs(w - 0.6))]
    assert (col == ref["att_label"].values[ref["label"].values[0]]).mean() > 0.97
    assert float(ds["fraction"].sum()) == pytest.approx(1.0)
    assert "1-0-0" in names
    basin_map(ds)
