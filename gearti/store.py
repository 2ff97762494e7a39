"""Zarr archives: one xarray Dataset per sweep, written chunk by chunk.

The store is created with its final shape, coordinates and metadata before
any work; each chunk of the sweep (a block of the first parameter axis) is
written into its own region, then marked done in the ``chunk_done`` array
(the completion record is written *after* the data). The group attribute
``complete`` becomes true only when every chunk is done, together with the
``content_hash`` (sha256 over the per-chunk data hashes). An archive that is
not complete is refused by :func:`open_archive` unless asked for, so an
interrupted run is never taken for a finished one; running the same spec on
it resumes with the missing chunks only.
"""
from __future__ import annotations

import hashlib
import json
import warnings
from pathlib import Path

import numpy as np
import xarray as xr
import zarr

__all__ = ["Archive", "open_archive", "IncompleteArchiveError", "ArchiveMismatchError"]

warnings.filterwarnings("ignore", message=".*not part of the Zarr format 3 specification.*")
warnings.filterwarnings("ignore", category=UserWarning, module="zarr.*")
try:  # zarr >= 3 warns about string dtypes in v3 stores
    from zarr.errors import UnstableSpecificationWarning  # type: ignore

    warnings.filterwarnings("ignore", category=UnstableSpecificationWarning)
except Exception:  # pragma: no cover
    pass


class IncompleteArchiveError(RuntimeError):
    """The archive exists but not all of its chunks are written."""


class ArchiveMismatchError(RuntimeError):
    """An existing archive was made from a different spec."""


def _store(path):
    return str(path) if isinstance(path, (str, Path)) else path


class Archive:
    """A sweep archive (directory store, fsspec URL or zarr store object)."""

    def __init__(self, path, group: zarr.Group):
        self.path = path
        self.group = group

    # -- creation ---------------------------------------------------------
    @classmethod
    def create(cls, path, coords: xr.Dataset, variables: dict, n_chunks: int, attrs: dict, chunks: dict):
        """Write coordinates and attrs, then empty data arrays of full shape.

        variables: name -> (dims, dtype, fill, attrs). chunks: dim -> chunk len.
        """
        ds = coords.copy()
        ds.attrs = dict(coords.attrs, **attrs, complete=False, chunks_done=0, n_chunks=n_chunks)
        ds.to_zarr(_store(path), mode="w", consolidated=False, zarr_format=3)
        g = zarr.open_group(_store(path), mode="a", zarr_format=3)
        sizes = dict(coords.sizes)
        for name, (dims, dtype, fill, vattrs) in variables.items():
            shape = tuple(sizes[d] for d in dims)
            ch = tuple(min(chunks.get(d, sizes[d]), sizes[d]) or 1 for d in dims)
            g.create_array(name, shape=shape, chunks=ch, dtype=dtype, fill_value=fill,
                           dimension_names=list(dims), attributes=dict(vattrs))
        g.create_array("chunk_done", shape=(n_chunks,), chunks=(n_chunks,), dtype="u1", fill_value=0,
                       dimension_names=["chunk"], attributes={"units": "1", "long_name": "chunk completion record"})
        g.create_array("chunk_hash", shape=(n_chunks,), chunks=(n_chunks,), dtype="u8", fill_value=0,
                       dimension_names=["chunk"], attributes={"units": "1", "long_name": "per-chunk data hash"})
        return cls(path, g)

    @classmethod
    def open(cls, path, mode="a"):
        g = zarr.open_group(_store(path), mode=mode)
        return cls(path, g)

    @staticmethod
    def exists(path) -> bool:
        if not isinstance(path, (str, Path)):
            return False
        p = Path(path)
        return p.exists() and ((p / "zarr.json").exists() or (p / ".zgroup").exists())

    # -- state ------------------------------------------------------------
    @property
    def attrs(self):
        return self.group.attrs

    def done(self) -> np.ndarray:
        return np.asarray(self.group["chunk_done"][:], dtype=bool)

    @property
    def complete(self) -> bool:
        return bool(self.attrs.get("complete", False))

    # -- writing ----------------------------------------------------------
    def write_chunk(self, index: int, region: dict, data: dict) -> None:
        """Write one chunk's arrays into ``region`` (dim -> slice), then mark
        it done. Data first, completion record last."""
        h = hashlib.sha256()
        for name in sorted(data):
            arr = self.group[name]
            dims = arr.metadata.dimension_names
            sel = tuple(region.get(d, slice(None)) for d in dims)
            val = np.asarray(data[name]).astype(arr.dtype.to_native_dtype() if hasattr(arr.dtype, "to_native_dtype") else arr.dtype)
            arr[sel] = val
            h.update(name.encode())
            h.update(np.ascontiguousarray(val).tobytes())
        self.group["chunk_hash"][index] = int.from_bytes(h.digest()[:8], "little")
        self.group["chunk_done"][index] = 1

    def finalize(self) -> str:
        done = self.done()
        if not done.all():
            raise IncompleteArchiveError(f"{int((~done).sum())} of {done.size} chunks missing")
        hashes = np.asarray(self.group["chunk_hash"][:], dtype="<u8")
        content = hashlib.sha256(hashes.tobytes()).hexdigest()
        self.group.attrs.update({"content_hash": content, "chunks_done": int(done.sum()), "complete": True})
        return content

    def mark_progress(self):
        self.group.attrs["chunks_done"] = int(self.done().sum())


def open_archive(path, allow_incomplete: bool = False) -> xr.Dataset:
    """Open a sweep archive as an xarray Dataset.

    Raises :class:`IncompleteArchiveError` for an archive whose run has not
    finished (resume it with ``gearti run SPEC -o ARCHIVE``), unless
    ``allow_incomplete``.
    """
    if isinstance(path, (str, Path)) and not Path(path).exists() and "://" not in str(path):
        raise FileNotFoundError(f"no archive at {path}")
    ds = xr.open_zarr(_store(path), consolidated=False, chunks=None)
    if not ds.attrs.get("complete", False) and not allow_incomplete:
        n = ds.attrs.get("n_chunks", "?")
        raise IncompleteArchiveError(
            f"archive {path} is incomplete ({int(np.asarray(ds['chunk_done']).sum())}/{n} chunks); "
            "resume it with `gearti run SPEC -o ARCHIVE` or pass allow_incomplete=True")
    for k in ("axes", "units"):
        if isinstance(ds.attrs.get(k), str):
            try:
                ds.attrs[k] = json.loads(ds.attrs[k])
            except ValueError:
                pass
    return ds
