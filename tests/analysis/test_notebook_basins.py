"""Execute notebooks/03_basins.ipynb headless on a small grid (GEARTI_SMALL=1)."""


def test_basins_notebook_runs(run_notebook):
    r = run_notebook("03_basins.ipynb")
    assert not r.errors
    assert len(r.images) >= 3  # the basin map and one trajectory per attractor
    assert "1-0-0" in r.text and "1-1-1" in r.text
    assert "agree True" in r.text and "agree False" not in r.text
