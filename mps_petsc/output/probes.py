"""probes.h5: ProbeWriter (the time series of the pressure probes, gauges, front, wall force and
overtopping) and read_probes."""

from __future__ import annotations

import h5py
import numpy as np

from .atomic import fsync_path
from .json_attrs import get_attrs, set_attrs
from .writer_base import _Closing, _check_name

__all__ = ["ProbeWriter", "read_probes"]

# the far wall's force record (measure/wall_force.py): /force/<name>
FORCE_NAMES = ("Fx", "moment")
FORCE_UNITS = {"Fx": "N/m", "moment": "N m/m"}


class ProbeWriter(_Closing):
    """DIR/probes.h5: /time, /pressure/<name> (Pa), /eta/<name> (m), optional /front (m), optional
    /force/Fx (N/m) and /force/moment (N m/m) (the far wall's, measure/wall_force.py), optional
    /overtopping (m^3/m: the water in the basin behind the wall), resizable, chunked.

    Samples are buffered in fixed-size arrays and appended to the datasets every `buffer`
    samples, so memory stays bounded whatever the run length.

    resume_at=t (a restart): reopen the existing file, keep the samples with time <= t (after
    cutting every series to the common length a kill may have left) and append after them.
    """

    def __init__(self, path, pressure_names, gauge_names, front: bool, attrs: dict,
                 buffer: int = 200, resume_at: float | None = None, force: bool = False,
                 overtopping: bool = False):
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
        self.overtopping = bool(overtopping)
        self._cap = int(buffer)
        self._k = 0          # samples in the buffer
        self._written = 0    # samples in the datasets
        self._t = np.empty(self._cap)
        self._p = np.empty((self._cap, len(self.pressure_names)))
        self._e = np.empty((self._cap, len(self.gauge_names)))
        self._fr = np.empty(self._cap)
        self._ov = np.empty(self._cap)
        self._fo = np.empty((self._cap, len(FORCE_NAMES)))

        if resume_at is not None:
            self._reopen(path, attrs, resume_at)
            return
        self._f = h5py.File(path, "w")
        try:
            set_attrs(self._f, attrs or {})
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
            self._dov = mk(self._f, "overtopping") if self.overtopping else None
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
            if self._dov is not None:
                self._dov.attrs["units"] = "m3/m"
            self._f.flush()
        except BaseException:
            self._f.close()
            raise

    def _reopen(self, path, attrs, t_keep):
        self._f = h5py.File(path, "r+")
        try:
            f = self._f
            have = (list(f["pressure"]), list(f["eta"]), "front" in f, "force" in f, "overtopping" in f)
            want = (self.pressure_names, self.gauge_names, self.front, self.force, self.overtopping)
            if have != want:
                raise ValueError(f"{path}: holds probes {have[0]}, gauges {have[1]}, front {have[2]}, "
                                 f"force {have[3]}, overtopping {have[4]}, not {want[0]}, {want[1]}, "
                                 f"{want[2]}, {want[3]}, {want[4]}")
            self._dt, self._dfr = f["time"], f["front"] if self.front else None
            self._dov = f["overtopping"] if self.overtopping else None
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
            set_attrs(f, attrs or {})
            f.flush()
        except BaseException:
            self._f.close()
            raise

    @property
    def n_samples(self) -> int:
        return self._written + self._k

    def append(self, t: float, pressure: np.ndarray, eta: np.ndarray, front: float | None = None,
               force: np.ndarray | None = None, overtopping: float | None = None):
        """One sample; force: [Fx, moment] (required when the file has /force, ignored otherwise);
        overtopping: m^3/m (required when the file has /overtopping, ignored otherwise)."""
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
        if self.overtopping and overtopping is None:
            raise ValueError("expected the overtopping volume (the file has /overtopping)")
        k = self._k
        self._t[k] = t
        self._p[k] = p
        self._e[k] = e
        self._fr[k] = np.nan if front is None else front  # NaN = no front found
        if self.force:
            self._fo[k] = fo
        if self.overtopping:
            self._ov[k] = overtopping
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
        if self._dov is not None:
            pairs.append((self._dov, self._ov[:k]))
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
            set_attrs(self._f, final_attrs)
        finally:
            self._f.close()
            self._f = None


def probe_series(f):
    """Every series dataset of an open probes.h5 (time first), and their common length: a writer killed
    between two dataset resizes can leave unequal lengths, and only the common part holds."""
    every = [f["time"], *f["pressure"].values(), *f["eta"].values()] + ([f["front"]] if "front" in f else [])
    every += [f["overtopping"]] if "overtopping" in f else []
    every += list(f["force"].values()) if "force" in f else []
    return every, min(d.shape[0] for d in every)


def read_probes(path) -> dict:
    """{"time", "pressure": {name: arr}, "eta": {name: arr}, "front": arr or None,
    "force": {"Fx": arr, "moment": arr} or None, "overtopping": arr or None, "attrs": dict}."""
    with h5py.File(path, "r") as f:
        n = probe_series(f)[1]
        return {
            "time": f["time"][:n],
            "pressure": {k: d[:n] for k, d in f["pressure"].items()},
            "eta": {k: d[:n] for k, d in f["eta"].items()},
            "front": f["front"][:n] if "front" in f else None,
            "force": {k: d[:n] for k, d in f["force"].items()} if "force" in f else None,
            "overtopping": f["overtopping"][:n] if "overtopping" in f else None,
            "attrs": get_attrs(f),
        }
