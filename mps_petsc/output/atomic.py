"""Files written atomically (a temp file, fsync, os.replace: readers see the old file or the new one):
text, JSON and small HDF5 files; read_h5 reads the HDF5 ones back; fsync_path."""

from __future__ import annotations

import os
from contextlib import contextmanager

import h5py
import numpy as np

from .json_attrs import _dumps, get_attrs, set_attrs

__all__ = ["write_json_atomic", "write_h5_atomic", "read_h5", "fsync_path"]


@contextmanager
def _atomic_target(path):
    """The temp file next to `path` to write; once the block ends it is fsynced and os.replace'd onto
    `path` (readers see the old file or the new one, never half), and removed if the block fails."""
    path = os.fspath(path)
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        yield tmp
        fsync_path(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _replace_atomic(path, text: str):
    with _atomic_target(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        f.write(text)


def fsync_path(path):
    """Push a file's (or folder's) written pages to the disk: h5py's flush only reaches the OS."""
    fd = os.open(os.fspath(path), os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_text_atomic(path, text: str):
    """A text file written atomically (readers see the old file or the new one, never half)."""
    _replace_atomic(path, text)


def write_json_atomic(path, data: dict):
    """JSON (indent 2) written atomically; numpy scalars/arrays become plain numbers/lists."""
    _replace_atomic(path, _dumps(data, indent=2) + "\n")


def write_h5_atomic(path, datasets: dict, attrs: dict | None = None, units: dict | None = None):
    """An HDF5 file written atomically: {"/group/name": array} to a temp file, fsync, os.replace.
    units: {"/group/name": "m"} stored as each dataset's `units` attribute; attrs as set_attrs."""
    with _atomic_target(path) as tmp, h5py.File(tmp, "w", track_order=True) as f:
        set_attrs(f, attrs or {})
        for name, data in datasets.items():
            grp = f
            *parents, leaf = name.strip("/").split("/")
            for p in parents:      # groups keep the caller's order (track_order), as ProbeWriter's
                grp = grp[p] if p in grp else grp.create_group(p, track_order=True)
            d = grp.create_dataset(leaf, data=np.asarray(data))
            if units and name in units:
                d.attrs["units"] = units[name]


def read_h5(path) -> tuple[dict, dict]:
    """A file of write_h5_atomic's, back: ({"/group/name": array}, the root attributes as get_attrs)."""
    data = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: data.__setitem__("/" + name, obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
        return data, get_attrs(f)
