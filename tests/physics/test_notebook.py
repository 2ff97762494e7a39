"""Execute notebooks/02_lubrication.ipynb headless on the small grid (GEARTI_SMALL=1)."""


def test_notebook_runs_top_to_bottom(run_notebook):
    r = run_notebook("02_lubrication.ipynb", timeout=300,
                     env={"MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1"})  # the kernel is a fresh process
    assert not r.errors
    assert "k_av" in r.text and "oil_deficient" in r.text
