"""Coexisting orbits at one parameter point; dataset and bifurcation table."""
import csv
import io

import numpy as np

from gearti.continuation import (bifurcation_table, branches_to_dataset, coexisting_orbits,
                                 describe_orbits, shoot)


def test_coexisting_orbits_kappa0(tflow, sflow, branch_k0):
    """kappa = 0, w = 0.6 (inside the hysteresis loop): stable and unstable
    orbits from random seeds and the branch. Independent checks: every
    orbit is a fixed point of the scipy flow's map, and the stable ones are
    exactly the attractors that long runs from the seeds settle on."""
    rng = np.random.default_rng(1)
    seeds = rng.uniform([-0.6, -0.6], [0.9, 0.6], (16, 2))
    P = tflow.model.pack({"w": 0.6, "kappa": 0.0})
    orbs = coexisting_orbits(tflow, P, seeds=seeds, max_period=2, branches=[branch_k0])
    labels = sorted(o.label for o in orbs)
    assert "1-1-1" in labels and labels.count("U1-1-0") >= 2
    assert any(not o.stable for o in orbs) and any(o.stable for o in orbs)
    for o in orbs:
        r = sflow.evolve(o.x0, o.side0, P, n_periods=o.n, extrema=False)
        assert np.linalg.norm(r.x - o.x0) < 1e-7
        assert (np.max(np.abs(r.monodromy - o.monodromy)) < 1e-6)
    # attractors of long runs
    ends = tflow.evolve_batch(seeds, None, P, 400).x
    stable = [o for o in orbs if o.stable]
    for x in ends:
        d = min(np.min(np.linalg.norm(o.strobe - x, axis=1)) for o in stable)
        assert d < 1e-6
    for o in stable:
        assert min(np.min(np.linalg.norm(o.strobe - x, axis=1)) for x in ends) < 1e-6
    text = describe_orbits(orbs, "w = 0.6")
    assert "U1-1-0" in text and "coexisting" in text


def test_dataset_and_table(tflow, branch_k0, tmp_path):
    pd = [sp for sp in branch_k0.special if sp.kind == "PD"][0]
    from gearti.continuation import pd_branch

    b2 = pd_branch(tflow, branch_k0, pd, (0.3, 0.75), ds=0.004, ds_max=0.01, max_points=30)
    brs = [branch_k0, b2]
    ds = branches_to_dataset(brs)
    assert ds.sizes["branch"] == 2 and ds.sizes["point"] == max(len(branch_k0), len(b2))
    assert list(ds.period.values) == [1, 2]
    k = len(b2)
    assert np.isnan(ds.param.values[1, k:]).all() and (ds.stable.values[1, k:] == -1).all()
    assert np.allclose(ds.param.values[0, : len(branch_k0)], branch_k0.lam)
    assert ds.attrs["parameter"] == "w" and ds.attrs["model"] == "spur000"
    names = list(ds.sp_name.values)
    assert "GR1" in names and "SN1" in names and "PD1" in names
    md = bifurcation_table(brs)
    assert md.splitlines()[0].startswith("| name | type | w | lambda_max")
    rows = list(csv.DictReader(io.StringIO(bifurcation_table(brs, fmt="csv"))))
    assert len(rows) == ds.sizes["special"]
    for r in rows:
        if r["type"] == "SN":
            assert abs(float(r["lambda_max"]) - 1) < 1e-6
        if r["type"] == "PD":
            assert abs(float(r["lambda_max"]) + 1) < 1e-6
        if r["type"] == "GR":
            assert r["lambda_max"] == "—"
    # the archive stores it as a zarr group: round trip
    import warnings

    import xarray as xr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds.to_zarr(tmp_path / "branches.zarr", mode="w")
        back = xr.open_zarr(tmp_path / "branches.zarr").load()
    xr.testing.assert_identical(ds, back)


def test_branches_from_orbits_seed000_pd2(tflow):
    """Seed 000 at w = 0.919 (kappa = 0.18) has an unstable U3-3-2 orbit;
    continued both ways from there it regains stability by a period doubling
    at seed 000's PD2 (w = 0.90242604, Table 4); a second call with the new
    branches finds the orbit already on them and adds nothing."""
    from gearti.continuation import continue_from_orbits, on_branch

    from .conftest import KAPPA_SEED

    o = shoot(tflow, [-0.24676878, 0.10792247], {"w": 0.919, "kappa": KAPPA_SEED}, n=3, extrema=False)
    assert o.label == "U3-3-2"
    new = continue_from_orbits(tflow, [o], "w", (0.895, 0.925), pd_levels=0, ds=0.005, ds_max=0.01,
                               max_points=80)
    assert len(new) == 2 and all(b.n == 3 for b in new)
    pds = [sp for b in new for sp in b.special if sp.kind == "PD"]
    assert len(pds) == 1
    assert abs(pds[0].param - 0.90242604) < 5e-7
    assert {pds[0].label_before, pds[0].label_after} == {"U3-3-2", "3-3-2"}
    assert on_branch(tflow, o, new[0])
    assert continue_from_orbits(tflow, [o], "w", (0.895, 0.925), branches=new, pd_levels=0) == []


def test_branch_segments(branch_k0):
    from gearti.continuation.tables import branch_segments

    ds = branches_to_dataset([branch_k0])
    assert np.allclose(ds.section.values[0, : len(branch_k0), 0], np.asarray(branch_k0.x))
    segs = branch_segments(ds)
    st = branch_k0.stable
    runs = 1 + int(np.sum(st[1:] != st[:-1]))
    assert len(segs) == runs
    assert segs[0]["stable"] and any(not s["stable"] for s in segs)
    assert sum(len(s["param"]) for s in segs) == len(branch_k0) + runs - 1
    for s in segs:
        assert s["values"].shape == (len(s["param"]), 1)
