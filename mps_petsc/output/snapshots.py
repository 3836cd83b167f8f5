"""particles.h5 + particles.xdmf: SnapshotWriter, the particle snapshots and their XDMF for ParaView."""

from __future__ import annotations

import os
from xml.sax.saxutils import quoteattr, escape

import h5py
import numpy as np

from .atomic import _replace_atomic, fsync_path
from .json_attrs import set_attrs
from .writer_base import _Closing, _check_name

__all__ = ["SnapshotWriter"]


def _xdmf_number_type(dtype: np.dtype) -> tuple[str, int]:
    kind, size = dtype.kind, dtype.itemsize
    if kind == "f":
        return "Float", size
    if kind == "i":
        return ("Char", 1) if size == 1 else ("Int", size)
    if kind == "u":
        return ("UChar", 1) if size == 1 else ("UInt", size)
    raise TypeError(f"unsupported dtype for XDMF: {dtype}")


_RESERVED = ("xyz", "connectivity")


class SnapshotWriter(_Closing):
    """DIR/particles.h5 + DIR/particles.xdmf (ParaView: a temporal collection of Polyvertex grids).

    Layout: /snapshots/<NNNNNN>/{x, y, <fields>..., xyz (n,3), connectivity (n,)} with attrs time, step.
    `connectivity` (0..n-1) is required because ParaView's XDMF3 reader reads Polyvertex point
    ids from the Topology data (it does not generate them); it is hard-linked to the previous
    snapshot's when the particle count is unchanged, so it usually costs nothing.

    resume_at=t (a restart): reopen the existing file, drop the snapshots after t (and any a kill
    left incomplete), rewrite the XDMF and add new snapshots after the kept ones. HDF5 does not
    reclaim the space of dropped snapshots; `h5repack` does if it matters.
    """

    def __init__(self, h5_path, xdmf_path, attrs: dict, compression=None, resume_at: float | None = None):
        self.h5_path = os.fspath(h5_path)
        self.xdmf_path = os.fspath(xdmf_path)
        # XDMF references the h5 relative to its own folder so the run folder can be moved
        rel = os.path.relpath(os.path.abspath(self.h5_path),
                              os.path.dirname(os.path.abspath(self.xdmf_path)))
        self._h5_ref = rel.replace(os.sep, "/")
        self._compression = compression
        # light per-snapshot description for regenerating the XDMF (no array data kept)
        self._index: list[dict] = []
        self._last_conn = None  # (n, dataset path) for hard-linking
        self._f = h5py.File(self.h5_path, "w" if resume_at is None else "r+")
        try:
            set_attrs(self._f, attrs or {})
            if resume_at is None:
                self._f.create_group("snapshots")
            else:
                self._keep_until(resume_at)
            self._f.flush()
            self._write_xdmf()
        except BaseException:
            self._f.close()
            raise

    def _keep_until(self, t_keep):
        snaps = self._f["snapshots"]
        for name in sorted(snaps):
            g = snaps[name]
            complete = "time" in g.attrs and "step" in g.attrs and all(
                k in g for k in ("x", "y", "xyz", "connectivity"))
            if not complete or g.attrs["time"] > t_keep or name != f"{len(self._index):06d}":
                del snaps[name]
                continue
            conn = g["connectivity"]
            fields = [(k, _xdmf_number_type(d.dtype)) for k, d in g.items() if k not in ("x", "y") + _RESERVED]
            self._index.append({"name": name, "time": float(g.attrs["time"]), "step": int(g.attrs["step"]),
                                "n": g["x"].shape[0], "conn": _xdmf_number_type(conn.dtype), "fields": fields})
            self._last_conn = (g["x"].shape[0], f"{g.name}/connectivity")

    @property
    def n_snapshots(self) -> int:
        return len(self._index)

    def write(self, t: float, step: int, fields: dict[str, np.ndarray]):
        if self._f is None:
            raise RuntimeError("SnapshotWriter is closed")
        if "x" not in fields or "y" not in fields:
            raise ValueError("fields must contain 'x' and 'y'")
        arrays = {}
        for name, val in fields.items():
            _check_name(name, "field")
            if name in _RESERVED:
                raise ValueError(f"field name {name!r} is reserved")
            a = np.asarray(val)
            if a.dtype == bool:
                a = a.astype(np.uint8)  # XDMF has no boolean type
            if a.ndim != 1:
                raise ValueError(f"field {name!r} must be 1-D, got shape {a.shape}")
            _xdmf_number_type(a.dtype)  # fail before touching the file
            arrays[name] = a
        n = arrays["x"].shape[0]
        bad = {k: a.shape[0] for k, a in arrays.items() if a.shape[0] != n}
        if bad:
            raise ValueError(f"fields differ in length from x ({n}): {bad}")

        gname = f"{len(self._index):06d}"
        g = self._f["snapshots"].create_group(gname, track_order=True)  # fields keep their order
        g.attrs["time"] = float(t)
        g.attrs["step"] = int(step)
        ds = lambda name, a: g.create_dataset(name, data=a, compression=self._compression)  # noqa: E731
        for name, a in arrays.items():
            ds(name, a)
        xyz = np.zeros((n, 3))
        xyz[:, 0] = arrays["x"]
        xyz[:, 1] = arrays["y"]
        ds("xyz", xyz)
        if self._last_conn is not None and self._last_conn[0] == n:
            g["connectivity"] = self._f[self._last_conn[1]]  # hard link, no new storage
        else:
            ds("connectivity", np.arange(n, dtype=np.int32 if n < 2**31 else np.int64))
        conn = g["connectivity"]
        self._last_conn = (n, f"{g.name}/connectivity")  # either link names the same dataset
        self._f.flush()  # data on disk before the XDMF points at it

        self._index.append({
            "name": gname, "time": float(t), "step": int(step), "n": n,
            "conn": _xdmf_number_type(conn.dtype),
            "fields": [(k, _xdmf_number_type(a.dtype)) for k, a in arrays.items() if k not in ("x", "y")],
        })
        self._write_xdmf()

    def _write_xdmf(self):
        def item(path, dims, ntype):
            nt, prec = ntype
            return (f'<DataItem Dimensions="{dims}" NumberType="{nt}" Precision="{prec}" '
                    f'Format="HDF">{escape(self._h5_ref)}:{escape(path)}</DataItem>')

        out = ['<?xml version="1.0" ?>',
               '<Xdmf Version="3.0">',
               ' <Domain>',
               '  <Grid Name="particles" GridType="Collection" CollectionType="Temporal">']
        for s in self._index:
            base, n = f"/snapshots/{s['name']}", s["n"]
            out += [f'   <Grid Name="{s["name"]}" GridType="Uniform">',
                    f'    <Time Value="{s["time"]!r}"/>',
                    f'    <Topology TopologyType="Polyvertex" NumberOfElements="{n}" NodesPerElement="1">',
                    '     ' + item(f"{base}/connectivity", n, s["conn"]),
                    '    </Topology>',
                    '    <Geometry GeometryType="XYZ">',
                    '     ' + item(f"{base}/xyz", f"{n} 3", ("Float", 8)),
                    '    </Geometry>']
            for name, ntype in s["fields"]:
                out += [f'    <Attribute Name={quoteattr(name)} AttributeType="Scalar" Center="Node">',
                        '     ' + item(f"{base}/{name}", n, ntype),
                        '    </Attribute>']
            out.append('   </Grid>')
        out += ['  </Grid>', ' </Domain>', '</Xdmf>', '']
        _replace_atomic(self.xdmf_path, "\n".join(out))

    def sync(self):
        """Every snapshot so far on the disk (each write already flushed it to the OS)."""
        if self._f is not None:
            fsync_path(self.h5_path)

    def close(self):
        if self._f is None:
            return
        try:
            self._f.flush()
        finally:
            self._f.close()
            self._f = None
