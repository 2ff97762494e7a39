"""The explorer driven headless: its click callbacks called directly, each
panel's data checked against the archive (attractor table = the archive's
attractor table, the member picked = the nearest section point computed
here, its trajectory restarts from the archive's final state and returns to
the archive's section points by an independent integrator (scipy vs the
Taichi kernel), a period-1 response peaks at mesh order 1, legend counts =
labels counted here from the raw arrays), the basin panel and its cache,
the two-axis map, two linked archives; one n-p-q label has one colour in
the diagram, the basin map and the regime map of one archive."""
import re
import time

import numpy as np
import pytest
from matplotlib.colors import to_hex

from gearti.explore import open as explore_open
from gearti.spec import parse_spec
from gearti.store import open_archive
from gearti.sweep import run_sweep

from .conftest import EXPLORE_SPEC

NAMES = {-1: "diverged", 0: "unresolved", 2: "quasi-periodic", 3: "chaotic"}


def _labels_here(n, p, q, motion):
    """Member labels from the raw arrays (written here, not gearti.plot's)."""
    out = np.empty(n.shape, dtype=object)
    for idx in np.ndindex(n.shape):
        m = int(motion[idx])
        out[idx] = f"{n[idx]}-{p[idx]}-{q[idx]}" if m == 1 and n[idx] > 0 else NAMES.get(m, "unresolved")
    return out


@pytest.fixture(scope="module")
def app(explore_archive, tmp_path_factory):
    return explore_open(str(explore_archive), sync=True, interactive=False, basin_n=6,
                        cache_dir=tmp_path_factory.mktemp("cache"))


def _isolated_member(ds, want=None):
    X = ds["strobe"].sel(state="X").values
    best = (-1.0, 0, 0)
    for k in range(X.shape[0]):
        for i in range(X.shape[1]):
            lab = _labels_here(ds["period"].values, ds["p"].values, ds["q"].values, ds["motion"].values)[k, i]
            if want and lab != want:
                continue
            others = np.delete(X[k], i, axis=0)
            gap = float(np.nanmin(np.abs(others - X[k, i, -1])))
            if gap > best[0]:
                best = (gap, k, i)
    return best


def test_diagram_click_panels_match_archive(app, explore_archive):
    ds = open_archive(str(explore_archive))
    v = app.view
    gap, k, ic = _isolated_member(ds, want="1-0-0")
    w = float(ds["w"].values[k])
    X = ds["strobe"].sel(state="X").values[k]  # (ic, sample)
    y = float(X[ic, -1]) + 1e-4
    d = np.nanmin(np.abs(X - y), axis=-1)
    nearest = set(np.nonzero(d <= d.min() + 1e-9)[0].tolist())  # members on one attractor share their points
    t0 = time.perf_counter()
    atts = v.click_diagram(w + 1e-3, y)
    click_s = time.perf_counter() - t0
    assert v.value == w
    # the attractor table is the archive's at that point
    cnt = ds["att_count"].values[k]
    assert sorted((a["attractor"], a["count"]) for a in atts) == [(a, int(c)) for a, c in enumerate(cnt) if c > 0]
    for a in atts:
        j = a["attractor"]
        if int(ds["att_motion"].values[k, j]) == 1:
            assert a["label"] == f"{ds['att_n'].values[k, j]}-{ds['att_p'].values[k, j]}-{ds['att_q'].values[k, j]}"
        else:  # a chaotic / quasi-periodic attractor never carries an n-p-q label
            assert not re.fullmatch(r"U?\d+-\d+-\d+", a["label"])
    assert f"data-value='{w:.6g}'" in v.att_html.value
    # the member picked is the nearest section point; its trajectory restarts from its final state
    assert v.member["ic"] in nearest and v.member["label"] == "1-0-0"
    ic = v.member["ic"]
    assert f"data-member='w={w:.6g};sweep=;ic={ic}'" in v.traj_title.value
    xf = ds["x_final"].values[k, ic]
    np.testing.assert_allclose([v.traj_data["x"][0], v.traj_data["v"][0]], xf, atol=1e-12)
    # a period-1 member returns to its section point (scipy reference flow vs the Taichi kernel's strobe)
    st = v.traj_data["strobe"]
    assert np.max(np.abs(st[1:] - ds["strobe"].values[k, ic, -1])) < 2e-3
    # its response peaks at mesh order 1
    orders, amp = v.traj_data["spectrum"]
    assert orders[1 + int(np.argmax(amp[1:]))] == pytest.approx(1.0)
    # legend counts = members per label, counted here
    line_lab = _labels_here(ds["period"].values, ds["p"].values, ds["q"].values, ds["motion"].values)
    u, c = np.unique(line_lab.astype(str), return_counts=True)
    assert v.legend_counts == dict(zip(u, c.tolist()))
    texts = [t.get_text() for t in v.ax_diag.get_legend().get_texts()]
    assert sorted(texts) == sorted(f"{a} ({b})" for a, b in zip(u, c))
    assert v.timings["click_diagram_ui"] < 1.0 and click_s < 10


def test_attractor_select_and_basin_cell(app, explore_archive):
    ds = open_archive(str(explore_archive))
    v = app.view
    gap, k, ic = _isolated_member(ds, want="1-0-0")
    v.click_diagram(float(ds["w"].values[k]), None)
    v.select_attractor(0)
    assert v.member["kind"] == "attractor" and v.member["ic"] in v._atts[0]["members"]
    v.compute_basin()
    b = v.basin
    assert b.sizes["x"] == b.sizes["y"] == 6
    assert float(b["fraction"].sum()) == pytest.approx(1.0)
    # a click on a cell: that cell's label and a trajectory from that cell's state
    i, j = 2, 3
    name = v.click_basin(float(b["x"].values[j]), float(b["y"].values[i]))
    lab = int(b["label"].values[i, j])
    assert name == (str(b["att_label"].values[lab]) if lab >= 0 else {-1: "diverged", -2: "unresolved"}[lab])
    assert v.traj_data["x"][0] == pytest.approx(float(b["x"].values[j]))
    assert v.traj_data["v"][0] == pytest.approx(float(b["y"].values[i]))
    assert f"data-member='cell={i},{j};" in v.traj_title.value
    # cached beside the archive: the same basin again, read back (not timed: with the step maps the 6 x 6
    # basin computes in about the time the cache takes to read, 0.14 against 0.15 s in one CI run)
    v.compute_basin()
    assert "cached" in v.basin_text.value
    np.testing.assert_array_equal(v.basin["label"].values, b["label"].values)


@pytest.fixture(scope="module")
def grid_archive(tmp_path_factory):
    text = EXPLORE_SPEC.replace("linspace = [0.5, 1.6, 8]", "linspace = [0.5, 1.3, 4]").replace(
        "[initial]", "[axes.E]\nvalues = [0.1, 0.2, 0.3]\n[initial]").replace("E = 0.2\n", "")
    out = tmp_path_factory.mktemp("grid") / "grid.zarr"
    run_sweep(parse_spec(text), str(out), progress=False)
    return out


def test_map_click_and_linked_archives(grid_archive, explore_archive):
    ds = open_archive(str(grid_archive))
    app = explore_open(str(grid_archive), sync=True, interactive=False)
    v = app.view
    assert v.map_x.value == "w" and v.map_y.value == "E"
    xv, yv, arr, lab = v.map_data()
    want = _labels_here(*(ds[n].isel(ic=0).transpose("E", "w").values for n in ("period", "p", "q", "motion")))
    assert (lab.astype(str) == want.astype(str)).all()
    v.map_q.value = "attractors"
    _, _, cnt, _ = v.map_data()
    np.testing.assert_array_equal(cnt, (ds["att_count"] > 0).sum("attractor").transpose("E", "w").values)
    cell, atts = v.click_map(0.8, 0.29)
    assert cell["E"] == 0.3 and v.at == {"E": 0.3} and v.value == float(ds["w"].sel(w=0.8, method="nearest"))
    # every member with an attractor is counted once in the table of that cell
    assert sum(a["count"] for a in atts) == int((ds["attractor_id"].sel(E=0.3, w=v.value) >= 0).sum())
    assert v.line()["E"].size == 1 and float(v.line()["E"]) == 0.3
    # two archives side by side: a zoom and a click on one follow on the other
    two = explore_open(str(explore_archive), str(explore_archive), sync=True, interactive=False)
    a, b = two.views
    a.ax_diag.set_xlim(0.6, 1.0)
    assert b.ax_diag.get_xlim() == pytest.approx((0.6, 1.0))
    a.click_diagram(1.1, None)
    assert b.value == a.value


def test_one_colour_per_label_across_figures(grid_archive, tmp_path):
    from gearti.analysis.basins import basin
    from gearti.plot import bifurcation_diagram, npq_color
    from gearti.plot_dynamics import basin_map, regime_map

    ds = open_archive(str(grid_archive))
    fig_d = bifurcation_diagram(ds, axis="w", at={"E": 0.1}, color_by="npq")
    fig_r = regime_map(ds, x="w", y="E")
    m = ds.attrs
    params = {k[len("param_"):]: v for k, v in m.items() if k.startswith("param_")}
    params.update(w=0.5, E=0.1)
    b = basin("spur000", params, ("X", -0.6, 0.6, 6), ("V", -0.6, 0.6, 6), max_periods=200, chaos_periods=600,
              confirm_periods=128, reuse=0)
    fig_b = basin_map(b)

    def colours(fig, pattern):
        out = {}
        for ax in fig.axes:
            leg = ax.get_legend()
            if leg is None:
                continue
            for h, t in zip(leg.legend_handles, leg.get_texts()):
                mt = re.match(pattern, t.get_text())
                if mt:
                    fc = h.get_markerfacecolor() if hasattr(h, "get_markerfacecolor") else h.get_facecolor()
                    out[mt.group(1)] = to_hex(np.asarray(fc).reshape(-1, 4)[0] if np.ndim(fc) else fc)
        return out

    cd = colours(fig_d, r"(\d+-\d+-\d+) \(")
    cr = colours(fig_r, r"(\d+-\d+-\d+) \(")
    cb = colours(fig_b, r"(\d+-\d+-\d+):")
    common = set(cd) & set(cr) & set(cb)
    assert "1-0-0" in common
    for lab in common:
        assert cd[lab] == cr[lab] == cb[lab] == npq_color(lab), lab
    # chaotic / quasi-periodic members never carry an n-p-q entry
    mo = ds["motion"].values
    periodic = set(_labels_here(ds["period"].values, ds["p"].values, ds["q"].values, mo)[mo == 1].astype(str))
    assert set(cd) <= periodic and set(cr) <= periodic


def test_grid4d_spec_in_the_explorer(tmp_path):
    """sweeps/seed000_grid4d.toml (--reduce 2): the four axes of the design
    card; any two as a map, sliders for the others, a click opens that
    point's diagram along the speed and its attractors."""
    from pathlib import Path

    from gearti.spec import load_spec

    spec = load_spec(str(Path(__file__).resolve().parents[2] / "sweeps" / "seed000_grid4d.toml"), reduce=2)
    assert spec.axis_names == ["n1", "error_um", "backlash_um", "eta0"]
    out = tmp_path / "g.zarr"
    run_sweep(spec, str(out), progress=False)
    v = explore_open(str(out), sync=True, interactive=False).view
    v.map_x.value, v.map_y.value = "error_um", "backlash_um"
    v.map_sliders["eta0"].value = float(v.ds["eta0"].values[-1])
    xv, yv, arr, lab = v.map_data()
    ds = open_archive(str(out)).sel(eta0=float(v.ds["eta0"].values[-1]), n1=float(v.ds["n1"].values[0]))
    want = _labels_here(*(ds[n].isel(ic=0).transpose("backlash_um", "error_um").values
                          for n in ("period", "p", "q", "motion")))
    assert (lab.astype(str) == want.astype(str)).all()
    cell, atts = v.click_map(float(xv[-1]), float(yv[0]))
    assert v.at == {"error_um": float(xv[-1]), "backlash_um": float(yv[0]), "eta0": float(v.ds["eta0"].values[-1])}
    assert v.line().sizes["n1"] == 2 and atts and all(a["count"] > 0 for a in atts)
