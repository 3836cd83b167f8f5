"""Output files of a run: probe time series, particle snapshots (+XDMF for ParaView), JSON.

Plain serial h5py code, used on MPI rank 0 only (the caller gathers the data).
Crash safety: HDF5 without SWMR gives no guarantee for a file whose writer dies in the
middle of a write, so every writer calls ``File.flush()`` after each batch it writes;
a process killed between batches leaves a complete file. Readers truncate all probe
series to the shortest one in case a kill landed between two dataset resizes.
"""

from __future__ import annotations

import json
import os
from xml.sax.saxutils import quoteattr, escape

import h5py
import numpy as np

__all__ = ["ProbeWriter", "SnapshotWriter", "write_json_atomic", "write_h5_atomic", "read_h5", "read_probes",
           "fsync_path"]

# the far wall's force record (measure/wall_force.py): /force/<name>
FORCE_NAMES = ("Fx", "moment")
FORCE_UNITS = {"Fx": "N/m", "moment": "N m/m"}

# Root attribute listing which attributes were JSON-encoded, so decoding is exact
# (a user string that happens to look like JSON stays a string).
_JSON_KEYS = "__json_keys__"


# ---------------------------------------------------------------- helpers
def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _dumps(obj, **kw) -> str:
    return json.dumps(obj, default=_json_default, **kw)


def _replace_atomic(path, text: str):
    """Write text to a temp file next to `path`, fsync, os.replace: readers see old or new, never half."""
    path = os.fspath(path)
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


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
    units: {"/group/name": "m"} stored as each dataset's `units` attribute; attrs as _set_attrs."""
    path = os.fspath(path)
    tmp = f"{path}.tmp{os.getpid()}"
    try:
        with h5py.File(tmp, "w", track_order=True) as f:
            _set_attrs(f, attrs or {})
            for name, data in datasets.items():
                grp = f
                *parents, leaf = name.strip("/").split("/")
                for p in parents:      # groups keep the caller's order (track_order), as ProbeWriter's
                    grp = grp[p] if p in grp else grp.create_group(p, track_order=True)
                d = grp.create_dataset(leaf, data=np.asarray(data))
                if units and name in units:
                    d.attrs["units"] = units[name]
        fsync_path(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def read_h5(path) -> tuple[dict, dict]:
    """A file of write_h5_atomic's, back: ({"/group/name": array}, the root attributes as _get_attrs)."""
    data = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: data.__setitem__("/" + name, obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
        return data, _get_attrs(f)


def _set_attrs(h5obj, attrs: dict):
    """dict/list/tuple/None -> JSON string (recorded in __json_keys__); scalars, str, arrays as-is."""
    json_keys = set(json.loads(h5obj.attrs.get(_JSON_KEYS, "[]")))
    for key, val in attrs.items():
        if key == _JSON_KEYS:
            raise ValueError(f"attribute name {key!r} is reserved")
        if isinstance(val, (dict, list, tuple)) or val is None:
            h5obj.attrs[key] = _dumps(val)
            json_keys.add(key)
        else:
            if isinstance(val, os.PathLike):
                val = os.fspath(val)
            h5obj.attrs[key] = val
            json_keys.discard(key)
    h5obj.attrs[_JSON_KEYS] = _dumps(sorted(json_keys))


def _get_attrs(h5obj) -> dict:
    json_keys = set(json.loads(h5obj.attrs.get(_JSON_KEYS, "[]")))
    out = {}
    for key, val in h5obj.attrs.items():
        if key == _JSON_KEYS:
            continue
        if isinstance(val, bytes):
            val = val.decode("utf-8")
        if key in json_keys:
            val = json.loads(val)
        elif isinstance(val, np.generic):
            val = val.item()  # plain Python scalars for the caller
        out[key] = val
    return out


def _check_name(name: str, what: str):
    # names become HDF5 link names: '/' would silently create subgroups
    if not isinstance(name, str) or not name or "/" in name or name in (".", ".."):
        raise ValueError(f"invalid {what} name {name!r}")


# ---------------------------------------------------------------- probes
class _Closing:
    """`with Writer(...) as w:` closes the file however the block ends."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class ProbeWriter(_Closing):
    """DIR/probes.h5: /time, /pressure/<name> (Pa), /eta/<name> (m), optional /front (m), optional
    /force/Fx (N/m) and /force/moment (N m/m) (the far wall's, measure/wall_force.py), resizable, chunked.

    Samples are buffered in fixed-size arrays and appended to the datasets every `buffer`
    samples, so memory stays bounded whatever the run length.

    resume_at=t (a restart): reopen the existing file, keep the samples with time <= t (after
    cutting every series to the common length a kill may have left) and append after them.
    """

    def __init__(self, path, pressure_names, gauge_names, front: bool, attrs: dict,
                 buffer: int = 200, resume_at: float | None = None, force: bool = False):
        self.pressure_names = [str(n) for n in pressure_names]
        self.gauge_names = [str(n) for n in gauge_names]
        for names, what in ((self.pressure_names, "pressure probe"), (self.gauge_names, "gauge")):
            for n in names:
                _check_name(n, what)
            if len(set(names)) != len(names):
                raise ValueError(f"duplicate {what} names: {names}")
        if int(buffer) < 1:
            raise ValueError("buffer must be >= 1")
        self.front = bool(front)
        self.force = bool(force)
        self._cap = int(buffer)
        self._k = 0          # samples in the buffer
        self._written = 0    # samples in the datasets
        self._t = np.empty(self._cap)
        self._p = np.empty((self._cap, len(self.pressure_names)))
        self._e = np.empty((self._cap, len(self.gauge_names)))
        self._fr = np.empty(self._cap)
        self._fo = np.empty((self._cap, len(FORCE_NAMES)))

        if resume_at is not None:
            self._reopen(path, attrs, resume_at)
            return
        self._f = h5py.File(path, "w")
        try:
            _set_attrs(self._f, attrs or {})
            # ~8-128 KiB chunks: large enough for efficient appends, small enough for cheap partial reads
            chunk = (int(np.clip(self._cap, 1024, 16384)),)
            mk = lambda grp, name: grp.create_dataset(  # noqa: E731
                name, shape=(0,), maxshape=(None,), chunks=chunk, dtype="f8")
            self._dt = mk(self._f, "time")
            # track_order keeps the caller's probe order when reading back
            gp = self._f.create_group("pressure", track_order=True)
            ge = self._f.create_group("eta", track_order=True)
            self._dp = [mk(gp, n) for n in self.pressure_names]
            self._de = [mk(ge, n) for n in self.gauge_names]
            self._dfr = mk(self._f, "front") if self.front else None
            self._dfo = []
            if self.force:
                gf = self._f.create_group("force", track_order=True)
                self._dfo = [mk(gf, n) for n in FORCE_NAMES]
                for d, n in zip(self._dfo, FORCE_NAMES):
                    d.attrs["units"] = FORCE_UNITS[n]
            self._dt.attrs["units"] = "s"
            gp.attrs["units"] = "Pa"
            ge.attrs["units"] = "m"
            if self._dfr is not None:
                self._dfr.attrs["units"] = "m"
            self._f.flush()
        except BaseException:
            self._f.close()
            raise

    def _reopen(self, path, attrs, t_keep):
        self._f = h5py.File(path, "r+")
        try:
            f = self._f
            have = (list(f["pressure"]), list(f["eta"]), "front" in f, "force" in f)
            if have != (self.pressure_names, self.gauge_names, self.front, self.force):
                raise ValueError(f"{path}: holds probes {have[0]}, gauges {have[1]}, front {have[2]}, "
                                 f"force {have[3]}, not {self.pressure_names}, {self.gauge_names}, "
                                 f"{self.front}, {self.force}")
            self._dt, self._dfr = f["time"], f["front"] if self.front else None
            self._dfo = [f["force"][n] for n in FORCE_NAMES] if self.force else []
            self._dp = [f["pressure"][n] for n in self.pressure_names]
            self._de = [f["eta"][n] for n in self.gauge_names]
            every, n = probe_series(f)
            keep = int(np.searchsorted(self._dt[:n], t_keep, side="right"))  # time is increasing
            for d in every:
                d.resize((keep,))
            self._written = keep
            for k in list(f.attrs):  # the last segment's closing attributes no longer hold
                del f.attrs[k]
            _set_attrs(f, attrs or {})
            f.flush()
        except BaseException:
            self._f.close()
            raise

    @property
    def n_samples(self) -> int:
        return self._written + self._k

    def append(self, t: float, pressure: np.ndarray, eta: np.ndarray, front: float | None = None,
               force: np.ndarray | None = None):
        """One sample; force: [Fx, moment] (required when the file has /force, ignored otherwise)."""
        if self._f is None:
            raise RuntimeError("ProbeWriter is closed")
        p = np.asarray(pressure, dtype=float).reshape(-1)
        e = np.asarray(eta, dtype=float).reshape(-1)
        if p.size != len(self.pressure_names) or e.size != len(self.gauge_names):
            raise ValueError(f"expected {len(self.pressure_names)} pressures and "
                             f"{len(self.gauge_names)} elevations, got {p.size} and {e.size}")
        if self.force:
            fo = np.asarray([] if force is None else force, dtype=float).reshape(-1)
            if fo.size != len(FORCE_NAMES):
                raise ValueError(f"expected {len(FORCE_NAMES)} force values {FORCE_NAMES}, got {fo.size}")
        k = self._k
        self._t[k] = t
        self._p[k] = p
        self._e[k] = e
        self._fr[k] = np.nan if front is None else front  # NaN = no front found
        if self.force:
            self._fo[k] = fo
        self._k = k + 1
        if self._k == self._cap:
            self._write_buffer()

    def _write_buffer(self):
        k = self._k
        if k == 0:
            return
        a, b = self._written, self._written + k
        pairs = [(self._dt, self._t[:k])]
        pairs += [(d, self._p[:k, j]) for j, d in enumerate(self._dp)]
        pairs += [(d, self._e[:k, j]) for j, d in enumerate(self._de)]
        if self._dfr is not None:
            pairs.append((self._dfr, self._fr[:k]))
        pairs += [(d, self._fo[:k, j]) for j, d in enumerate(self._dfo)]
        for d, vals in pairs:
            d.resize((b,))
            d[a:b] = vals
        # flush per batch: a kill between batches then leaves a consistent file
        self._f.flush()
        self._written, self._k = b, 0

    def flush(self, sync=False):
        """Write buffered samples and flush HDF5: the file on disk then holds every sample so far
        (sync: also on the disk, not only in the OS's cache)."""
        if self._f is None:
            return
        self._write_buffer()
        self._f.flush()
        if sync:
            fsync_path(self._f.filename)

    def close(self, **final_attrs):
        if self._f is None:
            return
        try:
            self._write_buffer()
            _set_attrs(self._f, final_attrs)
        finally:
            self._f.close()
            self._f = None


def probe_series(f):
    """Every series dataset of an open probes.h5 (time first), and their common length: a writer killed
    between two dataset resizes can leave unequal lengths, and only the common part holds."""
    every = [f["time"], *f["pressure"].values(), *f["eta"].values()] + ([f["front"]] if "front" in f else [])
    every += list(f["force"].values()) if "force" in f else []
    return every, min(d.shape[0] for d in every)


def read_probes(path) -> dict:
    """{"time", "pressure": {name: arr}, "eta": {name: arr}, "front": arr or None,
    "force": {"Fx": arr, "moment": arr} or None, "attrs": dict}."""
    with h5py.File(path, "r") as f:
        n = probe_series(f)[1]
        return {
            "time": f["time"][:n],
            "pressure": {k: d[:n] for k, d in f["pressure"].items()},
            "eta": {k: d[:n] for k, d in f["eta"].items()},
            "front": f["front"][:n] if "front" in f else None,
            "force": {k: d[:n] for k, d in f["force"].items()} if "force" in f else None,
            "attrs": _get_attrs(f),
        }


# ---------------------------------------------------------------- snapshots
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
            _set_attrs(self._f, attrs or {})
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
