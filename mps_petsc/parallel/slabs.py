"""Slabs along x: ownership, migration, load balance and halo (ghost) exchange with mpi4py.

Rank r owns the particles with edges[r] <= x < edges[r+1]; a slab may be narrow or empty. Ghosts
of rank r are the other ranks' particles within `halo_width` of its slab, appended after the owned
rows in rank order; when slabs are narrower than the halo they come from ranks further away.
Every message is one packed float64 buffer (kind and gid are exact in float64), exchanged pairwise
with Sendrecv over rank offsets 1..K, K the largest offset any rank needs.
"""
import numpy as np
from mpi4py import MPI

from ..particles import DUMMY, FIELDS, Particles

NAMES = list(FIELDS)


def slab_edges(centres, work, size):
    """Edges (size+1, outer ones infinite) between bins of the given centres, ~equal work per slab."""
    edges = np.full(size + 1, np.inf)
    edges[0] = -np.inf
    cum = np.cumsum(work)
    total = cum[-1] if cum.size else 0.0
    for r in range(1, size):
        k = min(int(np.searchsorted(cum, total * r / size)), centres.size - 1)
        edges[r] = 0.5 * (centres[k] + centres[k + 1]) if k + 1 < centres.size else centres[k] + 1.0
    return np.maximum.accumulate(edges)


def particle_work(kind):
    """Work of a particle: its row in the operators, plus one for a PPE row (fluid and wall)."""
    return 1.0 + (kind != DUMMY)


def _pack(arrays, index, names):
    buf = np.empty((index.size, len(names)))
    for c, k in enumerate(names):
        buf[:, c] = arrays[k][index]
    return buf


def _unpack(buf, names):
    return {k: buf[:, c].astype(FIELDS[k]) for c, k in enumerate(names)}


class Slabs:
    def __init__(self, comm, edges, halo_width):
        self.comm = comm
        self.rank, self.size = comm.Get_rank(), comm.Get_size()
        self.halo_width = halo_width
        self.set_edges(edges)
        self._send = {}      # partner rank -> owned rows sent as its ghosts
        self._recv = []      # (partner rank, ghost count), in ghost order
        self._k_halo = 0

    def set_edges(self, edges):
        self.edges = np.asarray(edges, float)
        self.lo, self.hi = self.edges[self.rank], self.edges[self.rank + 1]

    def owner(self, x):
        return np.searchsorted(self.edges, x, side="right") - 1

    def _exchange(self, outgoing, width, k_max=None, expect=None):
        """Send outgoing[d] (rows x width) to rank d; returns {source: rows} of what arrived.
        `expect` {source: rows}, when the receiver knows the counts (a refresh), saves the count messages."""
        r, size = self.rank, self.size
        if k_max is None:
            local = max((abs(d - r) for d, b in outgoing.items() if b.shape[0]), default=0)
            k_max = self.comm.allreduce(local, op=MPI.MAX)
        empty = np.empty((0, width))
        got = {}
        for k in range(1, k_max + 1):
            for dest, src in ((r + k, r - k), (r - k, r + k)):
                d = dest if 0 <= dest < size else MPI.PROC_NULL
                s = src if 0 <= src < size else MPI.PROC_NULL
                buf = np.ascontiguousarray(outgoing.get(dest, empty))
                if expect is None:
                    n_in = np.zeros(1, np.int64)
                    self.comm.Sendrecv(np.array([buf.shape[0]], np.int64), dest=d, recvbuf=n_in, source=s)
                    n_in = int(n_in[0])
                else:
                    n_in = expect.get(s, 0)
                data = np.empty((n_in if s != MPI.PROC_NULL else 0, width))
                self.comm.Sendrecv(buf, dest=d, recvbuf=data, source=s)
                if s != MPI.PROC_NULL:
                    got[s] = data
        return got

    def migrate(self, parts):
        """Hand every owned particle outside the slab to its owner (any distance: also used to
        redistribute after the edges moved). Ghosts are dropped."""
        n = parts.n_owned
        a = {k: parts.a[k][:n] for k in NAMES}
        dest = self.owner(a["x"])
        leaving = dest != self.rank
        outgoing = {}
        if leaving.any():
            for d in np.unique(dest[leaving]):
                outgoing[int(d)] = _pack(a, np.flatnonzero(dest == d), NAMES)
        got = self._exchange(outgoing, len(NAMES))
        pieces = [{k: v[~leaving] for k, v in a.items()}] + [_unpack(got[s], NAMES) for s in sorted(got)]
        return Particles({k: np.concatenate([p[k] for p in pieces]) for k in NAMES})

    def _partners(self):
        """Ranks whose slab comes within the halo width of ours (symmetric)."""
        out = []
        for d in range(self.size):
            if d == self.rank:
                continue
            lo, hi = self.edges[d], self.edges[d + 1]
            gap = max(lo - self.hi, self.lo - hi, 0.0)
            if gap < self.halo_width and hi > lo and self.hi > self.lo:
                out.append(d)
        return out

    def build_halo(self, parts, chosen_at="x"):
        """Append ghosts from every partner to the owned particles; remembers the lists for refresh.
        Ghosts are the owned particles whose field `chosen_at` is within the halo of a partner's slab."""
        n = parts.n_owned
        a = {k: parts.a[k][:n] for k in NAMES}
        x, w = a[chosen_at], self.halo_width
        self._send = {}
        for d in self._partners():
            self._send[d] = np.flatnonzero((x >= self.edges[d] - w) & (x < self.edges[d + 1] + w))
        local = max((abs(d - self.rank) for d in self._send), default=0)
        self._k_halo = self.comm.allreduce(local, op=MPI.MAX)
        got = self._exchange({d: _pack(a, i, NAMES) for d, i in self._send.items()}, len(NAMES), self._k_halo)
        order = sorted(got)
        self._recv = [(s, got[s].shape[0]) for s in order]
        pieces = [a] + [_unpack(got[s], NAMES) for s in order]
        return Particles({k: np.concatenate([p[k] for p in pieces]) for k in NAMES}, n_owned=n)

    def refresh(self, parts, names, extra=None):
        """Copy the owners' current values of `names` (fields of parts, or arrays in `extra`) into the ghosts."""
        if self._k_halo == 0:
            return
        if parts.size != parts.n_owned + sum(c for _, c in self._recv):
            raise RuntimeError("refresh of particles that are not the last halo build's")
        src = dict(parts.a)
        if extra:
            src.update(extra)
        got = self._exchange({d: _pack(src, i, names) for d, i in self._send.items()}, len(names), self._k_halo,
                             dict(self._recv))
        start = parts.n_owned
        for s, count in self._recv:
            for c, k in enumerate(names):
                src[k][start:start + count] = got[s][:, c]
            start += count

    def balanced_edges(self, parts, bin_width):
        """Edges that give every rank about the same work, from an allreduced histogram of the
        owned particles' work along x (no rank gathers particles)."""
        n = parts.n_owned
        x = parts.x[:n]
        lo = self.comm.allreduce(float(x.min()) if n else np.inf, op=MPI.MIN)
        hi = self.comm.allreduce(float(x.max()) if n else -np.inf, op=MPI.MAX)
        nbins = max(int(np.ceil((hi - lo) / bin_width)), 1)
        hist, bounds = np.histogram(x, bins=nbins, range=(lo, lo + nbins * bin_width),
                                    weights=particle_work(parts.kind[:n]))
        total = np.zeros_like(hist)
        self.comm.Allreduce(hist, total, op=MPI.SUM)
        return slab_edges(0.5 * (bounds[1:] + bounds[:-1]), total, self.size)

    def sum(self, value):
        return self.comm.allreduce(value, op=MPI.SUM)

    def exscan(self, value):
        r = self.comm.exscan(value, op=MPI.SUM)
        return 0 if r is None else r
