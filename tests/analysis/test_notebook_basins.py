"""Execute notebooks/03_basins.ipynb headless on a small grid (GEARTI_SMALL=1)."""
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NB = Path(__file__).resolve().parents[2] / "notebooks" / "03_basins.ipynb"


def test_basins_notebook_runs(tmp_path, monkeypatch):
    monkeypatch.setenv("GEARTI_SMALL", "1")
    monkeypatch.delenv("MPLBACKEND", raising=False)
    nb = nbformat.read(NB, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    outs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    errors = [f"{o['ename']}: {o['evalue']}" for o in outs if o.get("output_type") == "error"]
    assert not errors
    images = [o for o in outs if "image/png" in o.get("data", {})]
    assert len(images) >= 3  # the basin map and one trajectory per attractor
    text = "".join(o.get("text", "") for o in outs if o.get("output_type") == "stream")
    assert "1-0-0" in text and "1-1-1" in text
    assert "agree True" in text and "agree False" not in text
