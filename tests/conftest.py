"""Shared test helpers."""
from pathlib import Path
from queue import Empty
from time import monotonic
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: longest single wait on a kernel channel, seconds (see ``_sliced_get_msg``)
POLL_SLICE = 1.0


def _sliced_get_msg(get_msg, rescued, clock=monotonic):
    """Wrap an async channel's ``get_msg`` so that it waits in slices of at
    most ``POLL_SLICE`` seconds.

    Why: pyzmq's asyncio poll can miss the wake-up of a message that has
    arrived; the poll then sleeps its whole timeout, and on that timeout it
    polls once more without blocking, finds the message and returns it as if
    nothing had happened (zmq/_future.py, ``_AsyncPoller.poll``:
    ``trigger_timeout`` then ``poll(0)``).  nbclient waits for a cell's reply
    with one poll of the whole cell timeout, so one missed wake-up stalled the
    basins notebook test for exactly its 600 s timeout, in about one full
    suite run in four, and the test then passed.  In slices a missed wake-up
    costs at most one slice.  ``rescued`` counts the slices that waited their
    full length and then found a message (missed wake-ups, or a message that
    came just then)."""

    async def sliced(timeout=None):
        deadline = None if timeout is None else clock() + timeout
        while True:
            left = POLL_SLICE if deadline is None else max(0.0, min(POLL_SLICE, deadline - clock()))
            t0 = clock()
            try:
                msg = await get_msg(timeout=left)
            except Empty:
                if deadline is not None and clock() >= deadline:
                    raise
                continue
            if left > 0 and clock() - t0 >= left:
                rescued.append(clock())
            return msg

    return sliced


def _notebook_client(nbclient):
    class SlicedPollClient(nbclient.NotebookClient):
        """nbclient's client with its shell and iopub waits in slices."""

        rescued: list

        async def async_start_new_kernel_client(self):
            kc = await super().async_start_new_kernel_client()
            self.rescued = []
            for channel in (kc.shell_channel, kc.iopub_channel):
                channel.get_msg = _sliced_get_msg(channel.get_msg, self.rescued)
            return kc

    return SlicedPollClient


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
        client = _notebook_client(nbclient)(nb, timeout=timeout, kernel_name="python3",
                                            resources={"metadata": {"path": str(tmp_path)}})
        client.execute()
        outs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
        return SimpleNamespace(
            rescued=len(client.rescued),
            outputs=outs,
            errors=[f"{o['ename']}: {o['evalue']}" for o in outs if o.get("output_type") == "error"],
            images=[o for o in outs if "image/png" in o.get("data", {})],
            text="".join(o.get("text", "") for o in outs if o.get("output_type") == "stream")
            + "".join(o.get("data", {}).get("text/markdown", "") for o in outs),
        )

    return run
