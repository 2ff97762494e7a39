"""Shared test helpers."""
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def run_notebook(tmp_path, monkeypatch):
    """Execute a notebook of ``notebooks/`` headless on its small grid
    (GEARTI_SMALL=1, inline figures) in ``tmp_path``; returns its outputs,
    stream text, images and errors."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")

    def run(name, timeout=600, env=None):
        monkeypatch.setenv("GEARTI_SMALL", "1")
        monkeypatch.delenv("MPLBACKEND", raising=False)  # inline backend: figures become outputs
        for k, v in (env or {}).items():
            if v is None:
                monkeypatch.delenv(k, raising=False)
            else:
                monkeypatch.setenv(k, v)
        nb = nbformat.read(ROOT / "notebooks" / name, as_version=4)
        nbclient.NotebookClient(nb, timeout=timeout, kernel_name="python3",
                                resources={"metadata": {"path": str(tmp_path)}}).execute()
        outs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
        return SimpleNamespace(
            outputs=outs,
            errors=[f"{o['ename']}: {o['evalue']}" for o in outs if o.get("output_type") == "error"],
            images=[o for o in outs if "image/png" in o.get("data", {})],
            text="".join(o.get("text", "") for o in outs if o.get("output_type") == "stream")
            + "".join(o.get("data", {}).get("text/markdown", "") for o in outs),
        )

    return run
