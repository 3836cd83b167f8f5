"""Run under mpirun: random particles, slabs with a narrow and an empty one, moves of up to one
halo margin per step; after each migration + halo build, checks ownership and ghosts against a
brute-force answer built from all particles. Exits 0 if every check held."""
import sys

import numpy as np
from mpi4py import MPI

from mps_petsc.parallel.slabs import Slabs
from mps_petsc.particles import FIELDS, Particles

comm = MPI.COMM_WORLD
rank, size = comm.Get_rank(), comm.Get_size()
L0, HALO, N = 0.01, 0.05, 3000
rng = np.random.default_rng(42)
# every rank draws the same global set and keeps its slab, as the scene builder does
x_all, y_all = rng.uniform(0, 1, N), rng.uniform(0, 0.3, N)
inner = np.sort(rng.uniform(0.2, 0.8, size - 1)) if size > 1 else np.zeros(0)
if size >= 3:
    inner[1] = inner[0]            # rank 1's slab is empty
if size >= 4:
    inner[2] = inner[1] + 0.3 * HALO  # rank 2's slab is narrower than the halo
edges = np.concatenate([[-np.inf], inner, [np.inf]])
slabs = Slabs(comm, edges, HALO)
mine = slabs.owner(x_all) == rank
arrays = {k: np.zeros(mine.sum(), t) for k, t in FIELDS.items()}
arrays["x"], arrays["y"], arrays["gid"] = x_all[mine], y_all[mine], np.flatnonzero(mine)
parts = Particles(arrays)
failures = []
for step in range(6):
    n = parts.n_owned
    # the fastest allowed move: one l0 per step (Courant number 1), mostly across slab edges
    parts.x[:n] += rng.choice([-1, 1], n) * L0 * rng.uniform(0.5, 1.0, n)
    if step == 3 and size > 1:
        # a rebalance: edges jump far, particles travel several slabs (same draw on every rank)
        new = np.sort(np.random.default_rng(7).uniform(0.1, 0.9, size - 1))
        slabs.set_edges(np.concatenate([[-np.inf], new, [np.inf]]))
    parts = slabs.build_halo(slabs.migrate(parts))
    n = parts.n_owned
    gids = comm.allgather(parts.gid[:n])
    xs = comm.allgather(parts.x[:n])
    every = np.concatenate(gids)
    if not np.array_equal(np.sort(every), np.arange(N)):
        failures.append(f"step {step}: particles lost or owned twice")
    if np.any(slabs.owner(parts.x[:n]) != rank):
        failures.append(f"step {step}: rank {rank} owns a particle outside its slab")
    x_glob, g_glob = np.concatenate(xs), every
    want = set(g_glob[(x_glob >= slabs.lo - HALO) & (x_glob < slabs.hi + HALO)
                      & (slabs.owner(x_glob) != rank)]) if slabs.hi > slabs.lo else set()
    have = list(parts.gid[n:])
    if len(have) != len(set(have)) or set(have) != want:
        failures.append(f"step {step}: rank {rank} ghosts {len(have)} != expected {len(want)}")
    # refresh: ghosts take their owner's new value
    parts.p[:n] = parts.gid[:n] * 2.0
    slabs.refresh(parts, ("p",))
    if not np.array_equal(parts.p[n:], parts.gid[n:] * 2.0):
        failures.append(f"step {step}: rank {rank} refresh gave stale ghosts")
failures = sum(comm.allgather(failures), [])
if rank == 0:
    print("\n".join(failures) if failures else f"ok on {size} ranks")
sys.exit(1 if failures else 0)
